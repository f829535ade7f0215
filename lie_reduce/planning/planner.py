"""``plan``: one planner call from the needle's current state, by either method.

>>> import lie_reduce
>>> from lie_reduce.planning import read_scenario, plan
>>> spec = lie_reduce.load_spec("derivations/needle_planar.yaml")
>>> sc = read_scenario(spec, {"target": {"center": [0, 60], "radius": 3},
...                           "workspace": [[-40, 40], [-5, 100]], "method": "shortest"})
>>> p = plan(sc)
>>> sc.reached(p.path[-1]), bool(sc.collides(p.path).any()), 57 <= p.length <= 62
(True, False, True)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from lie_reduce.errors import LieReduceError
from lie_reduce.planning.cache import occupancy
from lie_reduce.planning.geometry import LENGTH_SLACK, arc_end
from lie_reduce.planning.roadmap import roadmap
from lie_reduce.planning.scenario import METHODS
from lie_reduce.planning.shortest import search

__all__ = ["Plan", "PlanError", "plan", "next_bevel", "trace"]


class PlanError(LieReduceError, ValueError):
    """The planner cannot reach the target from the given state (one line, with the fix)."""


@dataclass(frozen=True, eq=False)
class Plan:
    """A planned arc sequence.

    ``segments``: tuple of (bevel, length mm) in order; ``bevel_now``: the bevel for the next
    replan interval (``segments[0][0]``; differs from the current bevel: flip now); ``path``:
    (N, 2) points (y, z) every 1 mm along the plan, the state's position first;
    ``probability``: the roadmap's estimated probability of reaching the target (None for
    shortest); ``reached_nominal``: the nominal path ends inside the target.
    """

    segments: tuple
    bevel_now: int
    path: np.ndarray
    length: float
    probability: float | None
    method: str
    state: tuple
    bevel: int
    reached_nominal: bool
    end_heading: float

    @property
    def flips(self) -> int:
        """Number of flips the plan makes, the one before its first segment included."""
        bevels = [self.bevel] + [b for b, _ in self.segments]
        return sum(1 for a, b in zip(bevels, bevels[1:]) if a != b)


def trace(state, segments, kappa, spacing=1.0):
    """Points (N, 2) along the arcs of ``segments`` from ``state``, at most ``spacing`` mm
    apart (each segment's ends included), and the final (y, z, alpha)."""
    y, z, a = (float(v) for v in state)
    points = [np.array([[y, z]])]
    for b, length in segments:
        n = max(1, int(math.ceil(length / spacing - LENGTH_SLACK)))
        s = np.linspace(0.0, length, n + 1)[1:]
        ys, zs, alphas = arc_end(y, z, a, b * kappa, s)
        points.append(np.column_stack([ys, zs]))
        y, z, a = float(ys[-1]), float(zs[-1]), float(alphas[-1])
    return np.concatenate(points), (y, z, a)


def _where(state) -> str:
    return f"({state[0]:.1f}, {state[1]:.1f}, {math.degrees(state[2]):.0f} deg)"


def _check_reachable(sc, state, remaining):
    """Quick refusals before any search: collision, distance, enclosed target."""
    where = _where(state)
    if sc.collides([state[:2]])[0]:
        raise PlanError(f"planner: the state {where} is inside an obstacle or outside the "
                        f"workspace; no plan from there")
    if sc.reached(state[:2]):
        return
    gap = math.hypot(state[0] - sc.target_center[0], state[1] - sc.target_center[1]) \
        - sc.target_radius
    if gap > remaining:
        raise PlanError(f"planner: the target is {gap:.1f} mm from {where}, beyond the "
                        f"{remaining:.1f} mm of insertion left (max_length {sc.max_length:g} "
                        f"mm); move the target or enlarge max_length")
    occ = occupancy(sc)
    labels, _ = ndimage.label(occ.free)
    (i, j), = occ.cells([state[:2]])
    ny, nz = occ.free.shape
    centres_y = occ.y0 + (np.arange(ny) + 0.5) * occ.cell
    centres_z = occ.z0 + (np.arange(nz) + 0.5) * occ.cell
    # the cells that touch the target circle
    in_target = (np.hypot(centres_y[:, None] - sc.target_center[0],
                          centres_z[None, :] - sc.target_center[1])
                 <= sc.target_radius + occ.cell * math.sqrt(0.5))
    target_labels = set(np.unique(labels[in_target & occ.free]).tolist())
    if not target_labels:
        raise PlanError(f"planner: the target lies within {sc.clearance:g} mm (clearance) of "
                        f"the obstacles or outside the workspace; move the target or lower "
                        f"planner.clearance")
    # the state's own cell may be blocked (within the clearance): use its free neighbours
    near = labels[max(i - 4, 0):i + 5, max(j - 4, 0):j + 5]
    if not set(np.unique(near[near > 0]).tolist()) & target_labels:
        raise PlanError(f"planner: the target is enclosed by obstacles: no free way from "
                        f"{where} to it; move the target or open the obstacles")


def plan(sc, state=None, bevel=None, travelled=0.0, method=None) -> Plan:
    """Plan from ``state`` = (y, z, alpha rad) with the current ``bevel`` after ``travelled``
    mm of insertion (defaults: the scenario's start, its bevel, 0); ``method`` None: the
    scenario's. Raises :class:`PlanError` when the target cannot be reached.

    The roadmap's plan follows its policy on the nominal model to the target, one policy
    query per interval (about 1 s in all on the 2-core test machine); a loop that replans
    every interval and needs only the next bevel should call :func:`next_bevel` instead.
    """
    state = tuple(float(v) for v in (sc.start if state is None else state))
    bevel = sc.bevel if bevel is None else int(bevel)
    if bevel not in (1, -1):
        raise ValueError("plan: bevel must be 1 or -1")
    method = method or sc.method
    if method not in METHODS:
        raise ValueError(f"plan: method {method!r} is not one of {', '.join(METHODS)}")
    remaining = sc.max_length - float(travelled)
    if sc.reached(state[:2]):
        return _plan(sc, state, bevel, [], None if method == "shortest" else 1.0, method)
    if remaining <= 0:
        raise PlanError(f"planner: no insertion left at {_where(state)} (max_length "
                        f"{sc.max_length:g} mm); enlarge max_length")
    _check_reachable(sc, state, remaining)
    if method == "shortest":
        segments, expanded = search(sc, occupancy(sc), state, bevel, remaining)
        if segments is None:
            why = (f"the search stopped after {-expanded} lattice states" if expanded < 0
                   else f"within max_length {sc.max_length:g} mm")
            raise PlanError(f"planner: no path from {_where(state)} to the target {why} "
                            f"avoiding the obstacles (turn radius {1 / sc.kappa:.0f} mm); move "
                            f"the target or enlarge max_length")
        return _plan(sc, state, bevel, segments, None, method)
    rm = roadmap(sc)
    segments, probability = rm.most_likely(state, bevel, travelled)
    if probability <= 0:
        raise PlanError(f"planner: no path from {_where(state)} to the target within "
                        f"max_length {sc.max_length:g} mm avoiding the obstacles (roadmap of "
                        f"{sc.nodes} nodes: probability 0); move the target or enlarge "
                        f"max_length")
    return _plan(sc, state, bevel, segments, probability, method)


def next_bevel(sc, state, bevel, travelled=0.0, method=None) -> tuple:
    """``(bevel, probability)`` for the next replan interval from ``state`` with ``bevel``:
    ``plan(...).bevel_now`` and ``.probability`` without the rest of the plan. For the roadmap
    only the policy is queried (tens of ms instead of a whole nominal path); for shortest it
    is a full plan. Raises :class:`PlanError` like :func:`plan`."""
    method = method or sc.method
    if method != "roadmap":
        p = plan(sc, state, bevel, travelled, method)
        return p.bevel_now, p.probability
    state = tuple(float(v) for v in state)
    if sc.reached(state[:2]):
        return int(bevel), 1.0
    remaining = sc.max_length - float(travelled)
    if remaining <= 0:
        raise PlanError(f"planner: no insertion left at {_where(state)} (max_length "
                        f"{sc.max_length:g} mm); enlarge max_length")
    _check_reachable(sc, state, remaining)
    best, probability = roadmap(sc).action(state, int(bevel), travelled)
    if probability <= 0:
        raise PlanError(f"planner: no path from {_where(state)} to the target within "
                        f"max_length {sc.max_length:g} mm avoiding the obstacles (roadmap: "
                        f"probability 0); move the target or enlarge max_length")
    return best, probability


def _plan(sc, state, bevel, segments, probability, method) -> Plan:
    segments = tuple((int(b), float(length)) for b, length in segments)
    path, end = trace(state, segments, sc.kappa)
    path.setflags(write=False)
    return Plan(segments=segments, bevel_now=segments[0][0] if segments else bevel, path=path,
                length=float(sum(length for _, length in segments)), probability=probability,
                method=method, state=state, bevel=bevel, reached_nominal=sc.reached(end[:2]),
                end_heading=end[2])
