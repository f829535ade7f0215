"""A smooth Lyapunov controller on B for the reduced task, and its LaSalle argument, automated.

With V = phi_B(r) the rate along dr/dt = f0 + sum_i f_i u_i is L0 + sum_i L_i u_i, where
L_i = L_{f_i} V. When the drift term lies in the ideal of the L_i (L0 = sum_i a_i L_i on B,
found by polynomial division modulo the constraints of B) the smooth feedback
u_i = -a_i - k L_i gives dV/dt = -k sum_i L_i^2 <= 0. LaSalle: on E = {dV/dt = 0} all L_i
vanish; the largest invariant subset of E is cut out by the L_i and their derivatives along
the closed loop, solved exactly. Its points are the equilibria, classified by the eigenvalues
of the linearisation restricted to the tangent space of B (a local chart).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.dynamics import ReducedSystem

STABILITY_TOL = 1e-9


@dataclass(frozen=True)
class Equilibrium:
    point: tuple                 # floats, at the spec's parameter values
    exact: tuple                 # sympy numbers
    eigenvalues: tuple           # complex, of the linearisation on the tangent space of B
    stability: str               # "stable", "unstable" or "saddle"

    def to_json(self) -> dict:
        return {"point": [float(x) for x in self.point],
                "exact": [str(x) for x in self.exact],
                "eigenvalues": [[float(np.real(e)), float(np.imag(e))] for e in self.eigenvalues],
                "stability": self.stability}


@dataclass(frozen=True)
class Controller:
    """u(r) with its Lyapunov function, rate, and the LaSalle conclusion."""

    gain: sp.Symbol
    inputs: dict                 # input name -> expression in r, parameters and k
    lyapunov: sp.Expr            # phi_B
    lyapunov_rate: sp.Expr       # along the closed loop, simplified on B
    certified: bool              # the rate is proven <= 0 on B
    invariant_set: tuple         # polynomials cutting out the largest invariant set in E
    equilibria: tuple            # of Equilibrium
    argument: str                # the LaSalle argument in words
    method: str = "damping"      # how u was constructed
    singular_set: tuple = ()     # expressions whose zeros the feedback excludes

    def to_json(self) -> dict:
        return {"method": self.method, "gain": str(self.gain),
                "inputs": {n: str(e) for n, e in self.inputs.items()},
                "lyapunov": str(self.lyapunov), "lyapunov_rate": str(self.lyapunov_rate),
                "certified": self.certified,
                "invariant_set": [f"{e} = 0" for e in self.invariant_set],
                "equilibria": [e.to_json() for e in self.equilibria],
                "singular_set": [f"{e} = 0" for e in self.singular_set],
                "argument": self.argument}


class NoController(ValueError):
    """The construction does not apply: say why, so the user can change the task."""


def _lie(V, field, coords):
    return sp.expand(sum(sp.diff(V, r) * f for r, f in zip(coords, field)))


def _divide(L0, Ls, base: BaseSpace):
    """Smooth a_i with L0 = sum a_i L_i on B, or None."""
    coords = base.coordinates
    nonzero = [(i, L) for i, L in enumerate(Ls) if not base.vanishes(L)]
    if base.vanishes(L0):
        return [sp.Integer(0)] * len(Ls)
    if not nonzero:
        return None
    if len(nonzero) == 1:            # exact division, e.g. L0 / L1 = 1/rho for the circle
        i, L = nonzero[0]
        q = sp.cancel(L0 / L)
        if sp.denom(q).free_symbols.isdisjoint(coords):
            a = [sp.Integer(0)] * len(Ls)
            a[i] = q
            return a
    divisors = [L for _, L in nonzero] + list(base.constraints)
    quotients, remainder = sp.reduced(L0, divisors, *coords)
    if base.vanishes(remainder):
        a = [sp.Integer(0)] * len(Ls)
        for (i, _L), q in zip(nonzero, quotients):
            a[i] = sp.expand(q)
        return a
    return None


def design_controller(base: BaseSpace, reduced: ReducedSystem, phi_B, gain: sp.Symbol,
                      values: dict) -> Controller:
    """The controller and certificate; ``values`` are exact parameter values (incl. the gain)."""
    coords = base.coordinates
    L0 = _lie(phi_B, reduced.drift, coords)
    Ls = [_lie(phi_B, f, coords) for f in reduced.inputs.values()]
    a = _divide(L0, Ls, base)
    if a is None:
        raise NoController(f"the drift's rate L_f0 phi_B = {base.simplify(L0)} is not a "
                           f"combination of the inputs' rates {[base.simplify(L) for L in Ls]} "
                           f"on B, so no smooth feedback here makes phi_B decrease")
    controls = {name: base.simplify(-ai - gain * Li)
                for name, ai, Li in zip(reduced.inputs, a, Ls)}
    closed = reduced.field(controls)
    rate = base.simplify(_lie(phi_B, closed, coords))
    expected = -gain * sum(base.simplify(L) ** 2 for L in Ls)
    certified = base.vanishes(rate - expected)
    if certified:
        rate = expected        # the rate as a sum of squares shows the sign at a glance
    invariant, points, exact = _lasalle(base, reduced, a, Ls, values)
    equilibria = tuple(_classify(p, closed, base, values, phi_B) for p in points)
    argument = _argument(phi_B, rate, Ls, invariant, equilibria, base, certified, exact)
    return Controller(gain, controls, phi_B, rate, certified, tuple(invariant), equilibria,
                      argument)


def _lasalle(base, reduced, a, Ls, values):
    """The largest invariant set in E = {L_i = 0}: the L_i and their derivatives vanish."""
    coords = base.coordinates
    on_E = reduced.field({n: -ai for n, ai in zip(reduced.inputs, a)})   # u = -a on E
    polys = [L for L in Ls if not base.vanishes(L)]
    frontier = list(polys)
    for _ in range(len(coords)):
        frontier = [base.normal_form(_lie(P, on_E, coords)) for P in frontier]
        frontier = [P for P in frontier if P != 0]
        polys += frontier
    system = [sp.numer(sp.together(P.xreplace(values))) for P in polys + list(base.constraints)]
    system = [sp.expand(P) for P in system if sp.expand(P) != 0]
    try:
        solutions = sp.solve(system, coords, dict=True)
    except NotImplementedError:
        solutions = []
    points = []
    for sol in solutions:
        point = tuple(sp.nsimplify(sol.get(r, r)) for r in coords)
        if all(x.is_number and x.is_real for x in point) and point not in points:
            points.append(point)
    exact = bool(points)
    if not points:
        points = _isolated_roots(system, coords)
    points.sort(key=lambda p: [float(x) for x in p], reverse=True)
    return polys, points, exact


def _isolated_roots(system, coords, starts: int = 60, seed: int = 0) -> list:
    """Isolated real roots of a polynomial system, numerically (Levenberg-Marquardt from many
    starts), for systems sympy's solve does not finish. Roots where the Jacobian is rank
    deficient are dropped: they lie on a continuum, not at isolated points."""
    from scipy.optimize import least_squares

    from lie_reduce.bridge import numeric_function
    if not system:
        return []
    f = numeric_function(system, coords)
    jac = numeric_function(list(sp.Matrix(system).jacobian(coords)), coords)
    m = len(coords)
    rng = np.random.default_rng(seed)
    found: list = []
    for _ in range(starts):
        res = least_squares(lambda z: f(*z), rng.normal(size=m), method="lm", xtol=1e-15,
                            ftol=1e-15, gtol=1e-15, max_nfev=2000)
        if np.max(np.abs(f(*res.x))) > 1e-10:
            continue
        J = jac(*res.x).reshape(len(system), m)
        if np.linalg.matrix_rank(J, tol=1e-8) < m:
            continue
        if not any(np.allclose(res.x, q, atol=1e-7) for q in found):
            found.append(res.x)
    return [tuple(sp.Float(float(x), 15) if abs(x) > 1e-12 else sp.Integer(0) for x in q)
            for q in found]


def _classify(point, closed, base, values, phi_B) -> Equilibrium:
    coords = base.coordinates
    subs = {**values, **dict(zip(coords, point))}
    on_task = sp.simplify(phi_B.xreplace(subs)) == 0
    J = np.array(sp.Matrix(closed).jacobian(coords).xreplace(subs).evalf(), dtype=float)
    if base.constraints:
        grads = np.array(sp.Matrix(base.constraints).jacobian(coords).xreplace(subs).evalf(),
                         dtype=float)
        _u, s, vt = np.linalg.svd(grads)
        T = vt[np.sum(s > 1e-12):].T          # tangent space of B at the point
    else:
        T = np.eye(len(coords))
    A = np.linalg.pinv(T) @ J @ T
    eig = np.linalg.eigvals(A)
    re = np.real(eig)
    if np.all(re < -STABILITY_TOL):
        kind = "stable"
    elif np.any(re < -STABILITY_TOL) and np.any(re > STABILITY_TOL):
        kind = "saddle"
    elif np.any(re > STABILITY_TOL):
        kind = "unstable"
    else:
        # not hyperbolic: the linearisation decides nothing. V is a Lyapunov function with
        # dV/dt <= 0 whose invariant set near the point is the point itself, so where V
        # attains its minimum 0 (the task) the point is asymptotically stable (Krasovskii-
        # LaSalle); elsewhere V decreases away from it.
        kind = "stable" if on_task else "unstable"
    return Equilibrium(tuple(float(sp.N(x)) for x in point), point, tuple(eig), kind)


def _argument(phi_B, rate, Ls, invariant, equilibria, base, certified, exact=True) -> str:
    pts = ", ".join(f"({', '.join(f'{x:.6g}' for x in e.point)}) {e.stability}"
                    for e in equilibria) or "none found"
    return (f"V = phi_B = {phi_B} >= 0 is zero exactly on the task. Along the closed loop "
            f"dV/dt = {rate}" + (" <= 0 (proven on B). " if certified else ". ")
            + f"E = {{dV/dt = 0}} = {{{', '.join(f'{base.simplify(L)} = 0' for L in Ls)}}}. "
            + (f"The largest invariant subset of E contains only the points {pts}. "
               if exact else
               f"The exact solve did not finish; its isolated points, found numerically, are "
               f"{pts}, and parts of it that are not isolated points are not listed. ")
            + "By LaSalle's invariance principle every trajectory that stays bounded (in "
              "particular every one in a bounded sublevel set of V, which is positively "
              "invariant) converges to them; only the stable ones attract an open set.")
