"""The largest invariant set of a closed loop on B, described: dimension, equations, points.

LaSalle's principle needs the largest invariant subset of E = {dV/dt = 0}. When sympy's exact
solve gives finitely many real points, those are the equilibria, classified by the eigenvalues
of the linearisation restricted to the tangent space of B (a local chart). Otherwise the set's
dimension is measured at real points found numerically (Gauss-Newton with minimum-norm steps
from many starts, each kernel direction of the Jacobian checked by stepping along it), and a
set of positive dimension is described by its equations, not by points.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import sympy as sp

from lie_reduce.bridge import numeric_function
from lie_reduce.reduction.base_space import BaseSpace

STABILITY_TOL = 1e-9    # an eigenvalue's real part beyond +-this decides (in)stability
NULL_SPACE_TOL = 1e-12  # singular values above this span the row space (null_columns)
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


# ----------------------------------------------------------------------------- the equations
def drop_redundant(polys, base: BaseSpace, values: dict) -> list:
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
    system = numeric_system(list(equations) + list(base.constraints), values)
    if not system:
        # nothing to satisfy (B has no constraints then): the set is all of B
        stationary = all(sp.simplify(e.xreplace(values)) == 0 for e in closed)
        return InvariantSet(base.dim, equations, (), True, "no equation: all of B", stationary)
    exact_system = (system if solve_with is None else
                    numeric_system(list(solve_with) + list(base.constraints), values))
    points, complex_dim, solved = _exact_solutions(exact_system, coords)
    if solved and complex_dim == 0 and points:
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
    if not solved:
        evidence += "; its exact Groebner basis or solve did not finish"
    elif complex_dim < 0:
        evidence += "; its exact Groebner basis is {1}: it has no point, real or complex"
    elif complex_dim > 0:
        evidence += (f"; its exact Groebner basis gives complex dimension {complex_dim} "
                     f"(an upper bound of the real one)")
    else:
        evidence += "; sympy's exact solve of its zero-dimensional ideal gives no real point"
    return InvariantSet(dimension, equations, tuple(_sorted(isolated)), False, evidence,
                        _stationary(closed, coords, values, on_continuum))


def numeric_system(exprs, values) -> list:
    """The numerators at the parameter values, expanded, zero ones dropped."""
    system = [sp.expand(sp.numer(sp.together(sp.sympify(P).xreplace(values)))) for P in exprs]
    return [P for P in system if P != 0]


def _exact_solutions(system, coords):
    """Exact real points of the system: (points, complex dimension, whether it was decided).

    A Groebner basis (grevlex, the cheap order) decides first: the basis {1} has no point, a
    positive-dimensional ideal has no finite list of points (its complex dimension is read off
    the leading monomials), and only a zero-dimensional one goes to sympy's solve, which is
    fast there (on SO(3) it spends seconds on a positive-dimensional system to return nothing).
    """
    try:
        basis = sp.groebner(system, *coords, order="grevlex")
    except (NotImplementedError, sp.PolificationFailed):
        return [], None, False
    if basis.exprs == [1]:
        return [], -1, True
    if not basis.is_zero_dimensional:
        return [], _complex_dimension(basis, coords), True
    try:
        solutions = sp.solve(system, coords, dict=True)
    except NotImplementedError:
        return [], 0, False
    points = []
    for sol in solutions:
        point = tuple(sp.nsimplify(sol.get(r, r)) for r in coords)
        if all(x.is_number and x.is_real for x in point) and point not in points:
            points.append(point)
    return points, 0, True


def _complex_dimension(basis, coords) -> int:
    """The Krull dimension of the ideal: the largest set of variables that contains the
    variables of no leading monomial (of a Groebner basis in a degree order)."""
    leads = [frozenset(x for x, k in zip(coords, sp.Poly(g, *coords).monoms(order="grevlex")[0])
                       if k) for g in basis.exprs]
    for size in range(len(coords), 0, -1):
        if any(not any(lead <= set(chosen) for lead in leads)
               for chosen in itertools.combinations(coords, size)):
            return size
    return 0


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
        self.n, self.m = len(coords), len(system)
        # all terms of all equations as one exponent array with float coefficients and the
        # row each belongs to, evaluated by numpy at once, and so the Jacobian's columns: the
        # symbolic Jacobian and lambdify of the LaSalle equations cost seconds on SE(3)
        exponents, coeffs, rows = [], [], []
        for i, P in enumerate(system):
            poly = sp.Poly(P, *coords)
            c = np.array([float(x) for x in poly.coeffs()])
            exponents += poly.monoms()
            coeffs.append(c / max(np.max(np.abs(c)), 1e-300))
            rows += [i] * len(c)
        E = np.array(exponents, dtype=float).reshape(-1, self.n)
        c, rows = np.concatenate(coeffs) if coeffs else np.zeros(0), np.array(rows, dtype=int)
        self._value = (E, c, rows)
        self._columns = []
        for j in range(self.n):
            has = E[:, j] > 0
            lowered = E[has].copy()
            lowered[:, j] -= 1
            self._columns.append((lowered, c[has] * E[has, j], rows[has]))

    def _sum(self, terms, x) -> np.ndarray:
        E, c, rows = terms
        return np.bincount(rows, weights=c * np.prod(x ** E, axis=1), minlength=self.m)

    def residual(self, x) -> np.ndarray:
        return self._sum(self._value, np.asarray(x, dtype=float))

    def jacobian(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return np.stack([self._sum(col, x) for col in self._columns], axis=1)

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


# ----------------------------------------------------------------------------- equilibria
def tangent_basis(base: BaseSpace, subs: dict) -> np.ndarray:
    """An orthonormal basis (columns) of the tangent space of B at the point in ``subs``."""
    coords = base.coordinates
    if not base.constraints:
        return np.eye(len(coords))
    grads = np.array(sp.Matrix(base.constraints).jacobian(coords).xreplace(subs).evalf(),
                     dtype=float)
    return null_columns(grads, len(coords))


def null_columns(grads: np.ndarray, n: int) -> np.ndarray:
    _u, s, vt = np.linalg.svd(grads.reshape(-1, n))
    return vt[np.sum(s > NULL_SPACE_TOL):].T


def classify(point, closed, base, values, phi_B) -> Equilibrium:
    coords = base.coordinates
    subs = {**values, **dict(zip(coords, point))}
    on_task = sp.simplify(phi_B.xreplace(subs)) == 0
    J = np.array(sp.Matrix(closed).jacobian(coords).xreplace(subs).evalf(), dtype=float)
    T = tangent_basis(base, subs)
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


def task_points(invariant: InvariantSet, polys, base, values, phi_B, closed):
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
