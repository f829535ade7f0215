"""A smooth Lyapunov controller on B for the reduced task, and its LaSalle argument, automated.

With V = phi_B(r) the rate along dr/dt = f0 + sum_i f_i u_i is L0 + sum_i L_i u_i, where
L_i = L_{f_i} V. When the drift term lies in the ideal of the L_i (L0 = sum_i a_i L_i on B,
found by polynomial division modulo the constraints of B) the smooth feedback
u_i = -a_i - k L_i gives dV/dt = -k sum_i L_i^2 <= 0. LaSalle: on E = {dV/dt = 0} all L_i
vanish; the largest invariant subset of E is cut out by the L_i and their derivatives along
the closed loop. When sympy's exact solve gives finitely many real points, those are the
equilibria, classified by the eigenvalues of the linearisation restricted to the tangent space
of B (a local chart). Otherwise the set's dimension is measured at real points found
numerically, and a set of positive dimension is described by its equations, not by points.
At the task points the controller also tests Brockett's necessary condition for smooth static
stabilisation (:func:`brockett_notes`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.dynamics import ReducedSystem

STABILITY_TOL = 1e-9
RESIDUAL_TOL = 1e-9     # a numeric point is on a set when each scaled equation is below this
RANK_TOL = 1e-8         # singular values below this times the largest one count as zero
SET_STARTS = 40         # random starts of the Gauss-Newton search for real points of a set
MAX_LOCAL_CHECKS = 24   # points of a set at which its local dimension is measured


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
class InvariantSet:
    """The real set where ``equations`` and the constraints of B vanish.

    Attributes
    ----------
    dimension : int
        Its dimension near its points (the largest local dimension found); 0 when it is a
        finite set of points.
    equations : tuple
        Sympy expressions in r and the parameters, each = 0; B's constraints not repeated.
    points : tuple
        Its isolated points as tuples of sympy numbers (all of it when ``dimension`` is 0).
    exact : bool
        The dimension and points come from sympy's exact solve (else from numerics).
    evidence : str
        How the dimension was decided, in words.
    stationary : bool
        The closed loop vanishes at every point found on it (a set of equilibria).
    """

    dimension: int
    equations: tuple
    points: tuple = ()
    exact: bool = True
    evidence: str = ""
    stationary: bool = True

    def to_json(self) -> dict:
        return {"dimension": self.dimension,
                "equations": [f"{e} = 0" for e in self.equations]}


@dataclass(frozen=True)
class Controller:
    """u(r) with its Lyapunov function, rate, and the LaSalle conclusion."""

    gain: sp.Symbol
    inputs: dict                 # input name -> expression in r, parameters and k
    lyapunov: sp.Expr            # phi_B
    lyapunov_rate: sp.Expr       # along the closed loop, simplified on B
    certified: bool              # the rate is proven <= 0 on B
    invariant_set: InvariantSet  # the largest invariant set in E = {dV/dt = 0}
    equilibria: tuple            # of Equilibrium: the isolated points of invariant_set
    argument: str                # the LaSalle argument in words
    method: str = "damping"      # how u was constructed
    singular_set: tuple = ()     # expressions whose zeros the feedback excludes
    notes: tuple = ()            # strings, e.g. Brockett's condition at the task points

    def to_json(self) -> dict:
        return {"method": self.method, "gain": str(self.gain),
                "inputs": {n: str(e) for n, e in self.inputs.items()},
                "lyapunov": str(self.lyapunov), "lyapunov_rate": str(self.lyapunov_rate),
                "certified": self.certified,
                "invariant_set": self.invariant_set.to_json(),
                "equilibria": [e.to_json() for e in self.equilibria],
                "singular_set": [f"{e} = 0" for e in self.singular_set],
                "argument": self.argument, "notes": list(self.notes)}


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
    if not all(sp.sympify(x).is_polynomial(*coords) for x in [L0, *divisors]):
        return None             # rational rates (a task with norms in a quotient): no division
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
    polys = _lasalle_polynomials(base, reduced, a, Ls)
    # sympy's solve gets the full list: on SO(3) it takes 3x longer on the shorter one
    invariant = describe_set(_drop_redundant(polys, base, values), base, values, closed,
                             solve_with=polys)
    equilibria = tuple(_classify(p, closed, base, values, phi_B) for p in invariant.points)
    targets, target_dim = _task_points(invariant, polys, base, values, phi_B, closed)
    notes = brockett_notes(base, reduced, targets, values, target_dim=target_dim)
    argument = _argument(phi_B, rate, Ls, invariant, equilibria, base, certified, targets)
    return Controller(gain, controls, phi_B, rate, certified, invariant, equilibria,
                      argument, notes=notes)


def _lasalle_polynomials(base, reduced, a, Ls) -> list:
    """Polynomials cutting out the largest invariant set in E = {L_i = 0}: the L_i and their
    derivatives along the closed loop (u = -a on E) vanish."""
    coords = base.coordinates
    on_E = reduced.field({n: -ai for n, ai in zip(reduced.inputs, a)})   # u = -a on E
    polys = [L for L in Ls if not base.vanishes(L)]
    frontier = list(polys)
    for _ in range(len(coords)):
        frontier = [base.normal_form(_lie(P, on_E, coords)) for P in frontier]
        frontier = [P for P in frontier if P != 0]
        if any(len(sp.Add.make_args(P)) > MAX_LASALLE_TERMS for P in frontier):
            # each derivative squares the size; the equations so far cut out a superset of
            # the invariant set, which is still where LaSalle says trajectories converge
            break
        polys += frontier
    return polys


#: derivatives along the closed loop with more terms than this are not added (see above)
MAX_LASALLE_TERMS = 120


# ----------------------------------------------------------------------------- the equations
def _drop_redundant(polys, base: BaseSpace, values: dict) -> list:
    """The equations less those that cut out nothing more, each in a short form.

    An equation goes when it is a constant multiple of one kept, or when it has numeric
    coefficients and division by the others with numeric coefficients and B's constraints
    leaves no remainder; one whose remainder is shorter is replaced by it (the same set: the
    difference is a combination of the others). Division is left out where parameters appear:
    sympy's domains make it slow there (seconds for the sloped line), and a denominator of a
    quotient could vanish at some parameter value.
    """
    coords = base.coordinates
    kept: list = []
    for P in polys:
        if not any(_constant_multiple(P, Q, coords, values) for Q in kept):
            kept.append(P)
    constraints = [C for C in base.constraints if _numeric_polynomial(C, coords)]
    for _ in range(3):                  # each pass can shorten what the next divides by
        changed = False
        i = len(kept) - 1
        while i >= 0:
            if _numeric_polynomial(kept[i], coords):
                others = [Q for j, Q in enumerate(kept)
                          if j != i and _numeric_polynomial(Q, coords)] + constraints
                rest = sp.expand(sp.reduced(kept[i], others, *coords)[1]) if others else None
                if rest == 0 and len(kept) > 1:
                    del kept[i]
                    changed = True
                elif rest is not None and sp.count_ops(rest) < sp.count_ops(kept[i]):
                    kept[i] = rest
                    changed = True
            i -= 1
        if not changed:
            break
    return [-P if P.could_extract_minus_sign() else P for P in kept]


def _numeric_polynomial(P, coords) -> bool:
    """A polynomial in r with rational coefficients (no parameters)."""
    return P.free_symbols <= set(coords) and P.is_polynomial(*coords)


def _constant_multiple(P, Q, coords, values) -> bool:
    """P = c Q with c free of r and defined at the parameter values: P = 0 wherever Q = 0."""
    if _support(P, coords) != _support(Q, coords):
        return False                    # cheap test first: cancel is slow on long polynomials
    c = sp.cancel(P / Q)
    return (c.free_symbols.isdisjoint(coords)
            and sp.simplify(sp.denom(c).xreplace(values)) != 0)


def _support(P, coords) -> frozenset:
    """The exponent vectors in r of the terms of an expanded expression."""
    out = set()
    for term in sp.Add.make_args(sp.expand(P)):
        powers = term.as_powers_dict()
        out.add(tuple(powers.get(r, 0) for r in coords))
    return frozenset(out)


# ----------------------------------------------------------------------------- the set
def describe_set(equations, base: BaseSpace, values: dict, closed,
                 solve_with=None) -> InvariantSet:
    """The real set where ``equations`` and B's constraints vanish: dimension and points.

    Parameters
    ----------
    equations : sequence of sympy expressions in r and the parameters (each = 0)
    base : BaseSpace
    values : dict
        Exact parameter values (including the gain); the set is the one at these values.
    closed : sympy Matrix
        The closed-loop field, to tell whether the set is made of equilibria.
    solve_with : sequence of sympy expressions, optional
        Equations of the same set given to sympy's exact solve instead of ``equations`` (a
        longer, redundant list can be faster for it).

    Returns
    -------
    InvariantSet
        Exact when sympy's solve gives finitely many real points. Otherwise the dimension is
        the largest local dimension at real points found by Gauss-Newton, and the points are
        the isolated ones among those and among sympy's real solutions.
    """
    coords = base.coordinates
    equations = tuple(equations)
    system = _numeric_system(list(equations) + list(base.constraints), values)
    if not system:
        # nothing to satisfy (B has no constraints then): the set is all of B
        stationary = all(sp.simplify(e.xreplace(values)) == 0 for e in closed)
        return InvariantSet(base.dim, equations, (), True, "no equation: all of B", stationary)
    exact_system = (system if solve_with is None else
                    _numeric_system(list(solve_with) + list(base.constraints), values))
    points, free, solved = _exact_solutions(exact_system, coords)
    if solved and not free and points:
        return InvariantSet(0, equations, tuple(_sorted(points)), True,
                            "sympy's exact solve gives finitely many real points")
    numeric = NumericSet(system, coords)
    found = numeric.sample(SET_STARTS)
    exact_dims = [numeric.local_dimension(np.array([float(x) for x in p])) for p in points]
    checked = [(x, numeric.local_dimension(x)) for x in found[:MAX_LOCAL_CHECKS]]
    isolated = [p for p, d in zip(points, exact_dims) if d == 0]
    for x, d in checked:
        if d == 0 and not any(np.allclose(x, [float(v) for v in q], atol=1e-5)
                              for q in isolated):
            isolated.append(_snap(x, system, coords))
    dims = exact_dims + [d for _x, d in checked]
    dimension = max(dims, default=0)
    on_continuum = [x for x, d in checked if d > 0]
    evidence = (f"measured at {len(dims)} real points of it found by Gauss-Newton from "
                f"{SET_STARTS} random starts: the kernel of the Jacobian of its equations and "
                f"B's constraints, checked by steps along it, gives local dimension "
                f"{', '.join(map(str, sorted(set(dims))))}"
                if dims else f"none of {SET_STARTS} Gauss-Newton searches from random starts "
                             f"found a real point of it")
    if free:
        evidence += "; sympy's exact solve gives " + "; ".join(
            _free_solution(sol, coords) for sol in free)
    elif not solved:
        evidence += "; sympy's exact solve did not finish"
    elif not points:
        evidence += "; sympy's exact solve returned no real point"
    return InvariantSet(dimension, equations, tuple(_sorted(isolated)), False, evidence,
                        _stationary(closed, coords, values, on_continuum))


def _numeric_system(exprs, values) -> list:
    """The numerators at the parameter values, expanded, zero ones dropped."""
    system = [sp.expand(sp.numer(sp.together(sp.sympify(P).xreplace(values)))) for P in exprs]
    return [P for P in system if P != 0]


def _exact_solutions(system, coords):
    """sympy's solve: (real points, solutions that leave coordinates free, whether it ran)."""
    try:
        solutions = sp.solve(system, coords, dict=True)
    except NotImplementedError:
        return [], [], False
    points, free = [], []
    for sol in solutions:
        point = tuple(sp.nsimplify(sol.get(r, r)) for r in coords)
        if not all(x.is_number for x in point):
            free.append(sol)
        elif all(x.is_real for x in point) and point not in points:
            points.append(point)
    return points, free, True


def _free_solution(sol: dict, coords) -> str:
    """'r1 = 0 with r2 free' for sympy's {r1: 0} in (r1, r2)."""
    free = [r for r in coords if r not in sol]
    return (", ".join(f"{r} = {v}" for r, v in sol.items())
            + (f" with {', '.join(map(str, free))} free" if free else ""))


def _sorted(points) -> list:
    return sorted(points, key=lambda p: [float(x) for x in p], reverse=True)


def _snap(x, system, coords) -> tuple:
    """A numeric point as sympy numbers: the nearby point with small-denominator rational
    coordinates when the system vanishes there exactly, else 15-digit floats."""
    exact = tuple(sp.nsimplify(float(v), rational=True, tolerance=1e-9) for v in x)
    if all(q.q <= 1000 for q in exact):
        at = dict(zip(coords, exact))
        if all(sp.simplify(P.xreplace(at)) == 0 for P in system):
            return exact
    return tuple(sp.Float(float(v), 15) if abs(v) > 1e-12 else sp.Integer(0) for v in x)


def _stationary(closed, coords, values, points) -> bool:
    """The closed loop vanishes (numerically) at each of ``points``."""
    from lie_reduce.bridge import numeric_function
    if not points:
        return True
    field = numeric_function(list(closed), coords, values)
    return all(np.max(np.abs(field(*x))) < 1e-7 for x in points)


class NumericSet:
    """A real algebraic set {F = 0} for Gauss-Newton searches of its points.

    Each equation is scaled so that its largest coefficient is 1: a tiny coefficient (kappa**3
    for the needle) would otherwise pass the residual test far from the set.
    """

    def __init__(self, system, coords):
        from lie_reduce.bridge import numeric_function
        scaled = [P / _largest_coefficient(P, coords) for P in system]
        self.n, self.m = len(coords), len(scaled)
        self._f = numeric_function(scaled, coords)
        self._jac = numeric_function(list(sp.Matrix(scaled).jacobian(list(coords))), coords)

    def residual(self, x) -> np.ndarray:
        return self._f(*x)

    def jacobian(self, x) -> np.ndarray:
        return self._jac(*x).reshape(self.m, self.n)

    def project(self, start, iterations: int = 80):
        """A point of the set reached from ``start`` by Gauss-Newton with minimum-norm steps,
        or None.

        Minimum-norm steps work for any number of equations (Levenberg-Marquardt refuses fewer
        equations than unknowns: a curve or surface of solutions) and move across the set, not
        along it, so the point reached is near ``start`` when ``start`` is near the set.
        Steps are halved until the residual decreases; where the equations are not reduced
        (r1**2 = 0) convergence is linear, hence the iteration budget.
        """
        x = np.asarray(start, dtype=float)
        size = float(np.max(np.abs(self.residual(x))))
        for _ in range(iterations):
            if size <= 1e-3 * RESIDUAL_TOL:
                break
            step = np.linalg.lstsq(self.jacobian(x), -self.residual(x), rcond=None)[0]
            t = 1.0
            while t > 1e-6:
                y = x + t * step
                new = float(np.max(np.abs(self.residual(y))))
                if np.isfinite(new) and new < size:
                    break
                t /= 2
            else:
                break                      # no descent: a local minimum of |F| off the set
            x, size = y, new
        return x if size <= RESIDUAL_TOL and np.all(np.isfinite(x)) else None

    def sample(self, starts: int, seed: int = 0) -> list:
        """Points of the set reached from ``starts`` random starts (N(0, 1.5^2) each)."""
        rng = np.random.default_rng(seed)
        found = (self.project(rng.normal(scale=1.5, size=self.n)) for _ in range(starts))
        return [x for x in found if x is not None]

    def local_dimension(self, x) -> int:
        """The dimension of the set near its point ``x``.

        n - rank J(x) bounds it from above; where the equations are not reduced (r1**2 = 0)
        that bound is too high, so a kernel direction counts only if a step along it,
        projected back onto the set, is still a step along it. At a generic point (random
        starts give those) both agree for reduced equations.
        """
        J = self.jacobian(x)
        s = np.linalg.svd(J, compute_uv=False)
        rank = int(np.sum(s > RANK_TOL * max(1.0, s[0]))) if s.size else 0
        kernel = np.linalg.svd(J)[2][rank:] if rank else np.eye(self.n)
        if not len(kernel):
            return 0
        eps = 1e-3 * max(1.0, float(np.linalg.norm(x)))
        moves = []
        for v in kernel:
            y = self.project(x + eps * v)
            moves.append((y - x) / eps if y is not None else np.zeros(self.n))
        return int(np.sum(np.linalg.svd(np.array(moves), compute_uv=False) > 0.5))


def _largest_coefficient(P, coords) -> float:
    coeffs = [abs(complex(c)) for c in sp.Poly(P, *coords).coeffs()]
    return max(max(coeffs), 1e-300)


# ----------------------------------------------------------------------------- equilibria
def _tangent_basis(base: BaseSpace, subs: dict) -> np.ndarray:
    """An orthonormal basis (columns) of the tangent space of B at the point in ``subs``."""
    coords = base.coordinates
    if not base.constraints:
        return np.eye(len(coords))
    grads = np.array(sp.Matrix(base.constraints).jacobian(coords).xreplace(subs).evalf(),
                     dtype=float)
    return _null_columns(grads, len(coords))


def _null_columns(grads: np.ndarray, n: int) -> np.ndarray:
    _u, s, vt = np.linalg.svd(grads.reshape(-1, n))
    return vt[np.sum(s > 1e-12):].T


def _classify(point, closed, base, values, phi_B) -> Equilibrium:
    coords = base.coordinates
    subs = {**values, **dict(zip(coords, point))}
    on_task = sp.simplify(phi_B.xreplace(subs)) == 0
    J = np.array(sp.Matrix(closed).jacobian(coords).xreplace(subs).evalf(), dtype=float)
    T = _tangent_basis(base, subs)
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


def _task_points(invariant: InvariantSet, polys, base, values, phi_B, closed):
    """The task points r* (phi_B = 0) in the invariant set, and the dimension of that set.

    V = phi_B >= 0 cannot decrease below 0, so the task set is positively invariant and lies
    in E: it is part of the largest invariant set, and is found by adding phi_B = 0 to it.
    """
    coords = base.coordinates
    if invariant.dimension == 0:
        def on_task(p):
            value = sp.sympify(phi_B).xreplace({**values, **dict(zip(coords, p))})
            if any(isinstance(x, sp.Float) for x in p):
                return abs(complex(sp.N(value))) < 1e-9
            return sp.simplify(value) == 0
        return [p for p in invariant.points if on_task(p)], 0
    task = describe_set(list(invariant.equations) + [phi_B], base, values, closed,
                        solve_with=list(polys) + [phi_B])
    return list(task.points), task.dimension


# ----------------------------------------------------------------------------- Brockett
def brockett_notes(base: BaseSpace, reduced: ReducedSystem, targets, values: dict,
                   what: str = "task point", target_dim: int = 0) -> tuple:
    """Brockett's necessary condition for smooth static stabilisation at each target point.

    The map F(r, u) = f0(r) + sum_i f_i(r) u_i must send every neighbourhood of (r*, u*)
    (with F(r*, u*) = 0) onto a neighbourhood of 0 in T_{r*}B. Decided as:

    - holds: for some u* the Jacobian of F w.r.t. (r, u), on the tangent space of B, has
      rank dim B (F is then a submersion there, so open);
    - fails: f0 = 0 on B and the input fields span m' < dim B directions at r* and at random
      points near it (constant rank: the image lies in a rank-m' distribution), or f0(r*) is
      not in the span of the f_i(r*) (r* is an equilibrium for no input);
    - otherwise: not decided by these tests.

    Parameters
    ----------
    base, reduced : the base space and the reduced system
    targets : sequence of points (tuples of sympy numbers) in r
    values : dict of exact parameter values
    what : str
        How the notes name a target ("task point").
    target_dim : int
        Dimension of the set of targets; > 0 means they are not isolated points.

    Returns
    -------
    tuple of str
    """
    if target_dim > 0:
        return (f"Brockett's condition is not tested: the {what}s in the invariant set form a "
                f"set of dimension {target_dim}, not isolated points to stabilise",)
    if not targets:
        return (f"Brockett's condition is not tested: no {what} was found in the invariant "
                f"set",)
    driftless = all(base.vanishes(e) for e in reduced.drift)
    return tuple(_brockett(p, base, reduced, values, what, driftless) for p in targets)


def _brockett(point, base, reduced, values, what, driftless) -> str:
    """The note for one target point (see :func:`brockett_notes`)."""
    coords = base.coordinates
    subs = {**values, **dict(zip(coords, point))}

    def at(M):
        return np.array(sp.Matrix(M).xreplace(subs).evalf(), dtype=float)

    T = _tangent_basis(base, subs)
    f0 = at(reduced.drift).ravel()
    G = np.column_stack([at(f).ravel() for f in reduced.inputs.values()])
    name = (f"the {what} r* = ({', '.join(_short(x) for x in point)})"
            + (" (found numerically)" if any(isinstance(x, sp.Float) for x in point) else ""))
    u0 = np.linalg.lstsq(G, -f0, rcond=None)[0]
    # a point found numerically is off by ~1e-8, and so is f0 there
    tol = 1e-6 if any(isinstance(x, sp.Float) for x in point) else 1e-9
    if np.linalg.norm(f0 + G @ u0) > tol * max(1.0, np.linalg.norm(f0)):
        return (f"Brockett's condition fails at {name}: f0(r*) is not a combination of the "
                f"input fields there, so r* is an equilibrium for no input value. "
                f"Consequence: no feedback makes the {what} an equilibrium, let alone "
                f"asymptotically stable")
    u_star, full = _submersion(u0, G, T, reduced, coords, subs, base.dim)
    inputs = ", ".join(f"{n} = {_number(u)}" for n, u in zip(reduced.inputs, u_star))
    if full:
        return (f"Brockett's necessary condition holds at {name}: with u* = ({inputs}), "
                f"where f(r*, u*) = 0, the Jacobian of (r, u) -> f0(r) + sum_i f_i(r) u_i "
                f"restricted to T_r*B has rank {base.dim} = dim B, so the map is onto a "
                f"neighbourhood of 0 in T_r*B. Consequence: the obstruction does not apply; "
                f"the condition is necessary, not sufficient, for a smooth static feedback to "
                f"make the {what} asymptotically stable")
    rank_here = _rank(T.T @ G)
    nearby = _input_ranks_near(point, base, reduced, values) if driftless else []
    if driftless and rank_here < base.dim and nearby and all(r == rank_here for r in nearby):
        return (f"Brockett's necessary condition fails at {name}: the system is driftless "
                f"(f0 = 0) and its input fields span {rank_here} < dim B = {base.dim} "
                f"directions at r* and at {len(nearby)} random points of B near it (constant "
                f"rank), so the image of (r, u) -> sum_i f_i(r) u_i near (r*, u*) misses a "
                f"neighbourhood of 0 in T_r*B. Consequence: no smooth (even continuous) static "
                f"feedback u(r) makes the {what} asymptotically stable; the damping controller "
                f"still makes V non-increasing; use a time-varying or discontinuous feedback")
    why = ("the system has drift" if not driftless else
           f"the input fields' rank is {rank_here} at r* but {max(nearby)} near it" if nearby
           else "no point of B near r* was found to test the input fields' rank")
    return (f"Brockett's necessary condition at {name} is not decided by these tests: the "
            f"Jacobian of (r, u) -> f0(r) + sum_i f_i(r) u_i on T_r*B has rank < dim B = "
            f"{base.dim} at every u* tried with f(r*, u*) = 0, and {why}")


def _submersion(u0, G, T, reduced, coords, subs, dim):
    """A u* with F(r*, u*) = 0 at which dF on the tangent space has rank dim B, if one is
    found: u0, u0 plus each basis vector of the kernel of G(r*), then plus random elements of
    it (the rank is generic in u*, so random ones find it when any does). Returns (u*, found)."""
    jacobians = [np.array(sp.Matrix(f).jacobian(coords).xreplace(subs).evalf(), dtype=float)
                 for f in [reduced.drift] + list(reduced.inputs.values())]
    kernel = _null_columns(G, G.shape[1])
    rng = np.random.default_rng(2)
    candidates = [u0] + [u0 + k for k in kernel.T] + [
        u0 + kernel @ rng.normal(size=kernel.shape[1]) for _ in range(3 if kernel.size else 0)]
    for u in candidates:
        Jr = jacobians[0] + sum(ui * Ji for ui, Ji in zip(u, jacobians[1:]))
        if _rank(np.hstack([T.T @ Jr @ T, T.T @ G])) == dim:
            return u, True
    return u0, False


def _rank(M: np.ndarray) -> int:
    s = np.linalg.svd(M, compute_uv=False)
    return int(np.sum(s > RANK_TOL * max(1.0, s[0]))) if s.size else 0


def _input_ranks_near(point, base, reduced, values, count: int = 6,
                      radius: float = 1e-2) -> list:
    """The rank of the input fields (on the tangent space) at random points of B near r*."""
    from lie_reduce.bridge import numeric_function
    coords = base.coordinates
    x0 = np.array([float(sp.N(x)) for x in point])
    fields = numeric_function([e for f in reduced.inputs.values() for e in f], coords, values)
    on_B = NumericSet(_numeric_system(base.constraints, values), coords) \
        if base.constraints else None
    grads = (numeric_function(list(sp.Matrix(base.constraints).jacobian(list(coords))), coords)
             if base.constraints else None)
    rng = np.random.default_rng(3)
    ranks = []
    for _ in range(count):
        x = x0 + radius * rng.normal(size=len(coords))
        if on_B is not None:
            x = on_B.project(x)
            if x is None:
                continue
        T = _null_columns(grads(*x), len(coords)) if grads is not None else np.eye(len(coords))
        G = fields(*x).reshape(len(reduced.inputs), len(coords)).T
        ranks.append(_rank(T.T @ G))
    return ranks


def _number(u: float) -> str:
    """An input value for a note: a fraction with a small denominator when it is one."""
    q = sp.nsimplify(float(u), rational=True, tolerance=1e-10)
    return str(q) if q.q <= 100 else f"{float(u):.6g}"


def _short(x) -> str:
    """A number for a note: exact when short, else 6 significant digits."""
    text = str(x)
    return text if len(text) <= 16 and not isinstance(x, sp.Float) else f"{float(sp.N(x)):.6g}"


# ----------------------------------------------------------------------------- the argument
def _argument(phi_B, rate, Ls, invariant: InvariantSet, equilibria, base, certified,
              targets=()) -> str:
    pts = ", ".join(f"({', '.join(f'{x:.6g}' for x in e.point)}) {e.stability}"
                    for e in equilibria) or "none found"
    rates = ", ".join(f"{base.simplify(L)} = 0" for L in Ls if not base.vanishes(L))
    head = (f"V = phi_B = {phi_B} >= 0 is zero exactly on the task. Along the closed loop "
            f"dV/dt = {rate}" + (" <= 0 (proven on B). " if certified else ". ")
            + f"E = {{dV/dt = 0}} = {{{rates}}}. ")
    lasalle = ("By LaSalle's invariance principle every trajectory that stays bounded (in "
               "particular every one in a bounded sublevel set of V, which is positively "
               "invariant) converges to ")
    if invariant.dimension == 0:
        return head + (f"The largest invariant subset of E contains only the points {pts}. "
                       if invariant.exact else
                       f"sympy's exact solve gives no finite list of real points; numerically "
                       f"({invariant.evidence}) it is made of the isolated points {pts}, and "
                       f"parts that no search reached are not listed. ") \
            + lasalle + "them; only the stable ones attract an open set."
    eqs = ", ".join(f"{e} = 0" for e in invariant.equations)
    task = ", ".join(f"({', '.join(_short(x) for x in p)})" for p in targets) or "none found"
    where = (f"{{{eqs}}}" + (" on B" if base.constraints else "")) if eqs else "all of B"
    return (head + f"The largest invariant subset of E is {where}"
            + f", a set of dimension {invariant.dimension} ({invariant.evidence}); "
            + ("each point found on its part of positive dimension is an equilibrium of the "
               "closed loop" if invariant.stationary else
               "the closed loop moves along its part of positive dimension (not all of it "
               "is equilibria)")
            + "; those points are not isolated, so none is classified by linearisation"
            + (f"; besides, it has the isolated points {pts}" if equilibria else "") + ". "
            + lasalle + f"this set, not necessarily to a point of it; the task points in it "
              f"are {task}, so this shows convergence to the task only where the set lies in "
              f"{{phi_B = 0}}.")
