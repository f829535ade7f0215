"""Brockett's necessary condition for smooth static stabilisation, tested at the task points.

The map (r, u) -> f0(r) + sum_i f_i(r) u_i near (r*, u*) must be onto a neighbourhood of 0 in
T_{r*} B. It holds where that map's Jacobian, restricted to the tangent space of B, has full
rank at some u* with f(r*, u*) = 0; it fails for a driftless system whose input fields have
constant rank below dim B near r* (then no continuous static feedback makes r* asymptotically
stable); otherwise these tests do not decide it, and the note says so.
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from lie_reduce.bridge import numeric_function
from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.dynamics import ReducedSystem
from lie_reduce.reduction.invariant_set import (RANK_TOL, NumericSet, null_columns,
                                                numeric_system, tangent_basis)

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

    T = tangent_basis(base, subs)
    f0 = at(reduced.drift).ravel()
    G = np.column_stack([at(f).ravel() for f in reduced.inputs.values()])
    name = (f"the {what} r* = ({', '.join(short_number(x) for x in point)})"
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
    kernel = null_columns(G, G.shape[1])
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
    coords = base.coordinates
    x0 = np.array([float(sp.N(x)) for x in point])
    fields = numeric_function([e for f in reduced.inputs.values() for e in f], coords, values)
    on_B = NumericSet(numeric_system(base.constraints, values), coords) \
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
        T = null_columns(grads(*x), len(coords)) if grads is not None else np.eye(len(coords))
        G = fields(*x).reshape(len(reduced.inputs), len(coords)).T
        ranks.append(_rank(T.T @ G))
    return ranks


def _number(u: float) -> str:
    """An input value for a note: a fraction with a small denominator when it is one."""
    q = sp.nsimplify(float(u), rational=True, tolerance=1e-10)
    return str(q) if q.q <= 100 else f"{float(u):.6g}"


def short_number(x) -> str:
    """A number for a note: exact when short, else 6 significant digits."""
    text = str(x)
    return text if len(text) <= 16 and not isinstance(x, sp.Float) else f"{float(sp.N(x)):.6g}"
