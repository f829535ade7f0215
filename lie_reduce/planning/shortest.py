"""The deterministic planner: A* over arc sequences (a hybrid-A* lattice) with bevel flips.

From a state (y, z, alpha) the needle may insert ``lattice_step`` mm with its bevel or flip
first and then insert; so headings stay on the lattice alpha0 + n kappa step exactly and
positions stay exact (no snapping: the plan is the exact model's). States are merged when
they fall in the same cell of (y, z) (half a step wide), heading and bevel. The cost is the
insertion length plus ``flip_cost`` per flip; the heuristic, the straight distance to the
target circle, never overestimates, so the first goal taken off the queue is the cheapest
the lattice has. The last arc ends where it comes closest to the target's centre.
Collisions are looked up in the scenario's :class:`~lie_reduce.planning.geometry.Occupancy`
(obstacles grown by the clearance), samples at most 1 mm apart along each arc.
"""
from __future__ import annotations

import heapq
import math

import numpy as np

from lie_reduce.planning.geometry import LENGTH_SLACK, arc_end

__all__ = ["search", "MAX_EXPANSIONS"]

MAX_EXPANSIONS = 200_000
TWO_PI = 2 * math.pi


def search(sc, occupancy, state, bevel, remaining, guided=True):
    """Cheapest arc sequence to the target: ``(segments, nodes_expanded)`` or ``(None, n)``.

    ``segments`` is a list of (bevel, length); ``remaining`` the insertion left (mm);
    ``guided=False`` drops the heuristic (Dijkstra: the benchmark's baseline).
    ``(None, n)`` means the lattice has no path; ``(None, -n)`` that the search stopped at
    :data:`MAX_EXPANSIONS`.
    """
    step, kappa = sc.lattice_step, sc.kappa
    count = max(2, int(math.ceil(step / 1.0)) + 1)     # samples at most 1 mm apart
    s = np.linspace(0.0, step, count)
    d_heading = kappa * step
    n_headings = max(1, int(round(TWO_PI / d_heading)))
    cell = step / 2
    cy, cz = sc.target_center
    radius = sc.target_radius
    y0, z0, a0 = (float(v) for v in state)
    shapes = {}

    def shape(h, b):
        # the arc's samples relative to its start: they depend on heading and bevel only
        key = (h, b)
        if key not in shapes:
            ys, zs, _ = arc_end(0.0, 0.0, a0 + h * d_heading, b * kappa, s)
            shapes[key] = np.column_stack([ys, zs])
        return shapes[key]

    def heuristic(y, z):
        return max(0.0, math.hypot(y - cy, z - cz) - radius) if guided else 0.0

    # node arrays: parent, bevel used to reach it, length of its last arc
    parents, bevels, lengths = [-1], [bevel], [0.0]
    positions, headings = [(y0, z0)], [0]
    heap = [(heuristic(y0, z0), 0.0, 0.0, 0, False)]   # f, cost, length, node, is_goal
    closed = set()
    expanded = 0
    while heap:
        _f, cost, length, node, is_goal = heapq.heappop(heap)
        if is_goal:
            return _segments(node, parents, bevels, lengths), expanded
        y, z = positions[node]
        h, b = headings[node], bevels[node]
        alpha = (a0 + h * d_heading) % TWO_PI
        key = (int(math.floor(y / cell)), int(math.floor(z / cell)),
               int(round(alpha / d_heading)) % n_headings, b)
        if key in closed:
            continue
        closed.add(key)
        expanded += 1
        if expanded > MAX_EXPANSIONS:
            return None, -expanded
        for new_b in (b, -b):
            pts = shape(h, new_b) + (y, z)
            if node == 0:     # the real state may sit within the clearance: exact test
                hit = sc.collides(pts[1:])
            else:
                hit = occupancy.blocked(pts[1:])
            first_hit = int(np.argmax(hit)) + 1 if hit.any() else count
            flip = sc.flip_cost if new_b != b else 0.0
            dist = np.hypot(pts[:first_hit, 0] - cy, pts[:first_hit, 1] - cz)
            best = int(np.argmin(dist))
            if dist[best] <= radius and best > 0 and length + s[best] <= remaining + LENGTH_SLACK:
                goal = _add(parents, bevels, lengths, positions, headings, node, new_b,
                            float(s[best]), tuple(pts[best]), h)
                heapq.heappush(heap, (cost + flip + s[best], cost + flip + s[best],
                                      length + s[best], goal, True))
            if first_hit < count or length + step > remaining + LENGTH_SLACK:
                continue
            end = pts[-1]
            child = _add(parents, bevels, lengths, positions, headings, node, new_b, step,
                         (float(end[0]), float(end[1])), h + new_b)
            g = cost + flip + step
            heapq.heappush(heap, (g + heuristic(*end), g, length + step, child, False))
    return None, expanded


def _add(parents, bevels, lengths, positions, headings, parent, bevel, length, position,
         heading):
    parents.append(parent)
    bevels.append(bevel)
    lengths.append(length)
    positions.append(position)
    headings.append(heading)
    return len(parents) - 1


def _segments(node, parents, bevels, lengths):
    """The (bevel, length) runs from the root to ``node``, equal bevels merged."""
    arcs = []
    while parents[node] >= 0:
        arcs.append((bevels[node], lengths[node]))
        node = parents[node]
    segments = []
    for b, length in reversed(arcs):
        if segments and segments[-1][0] == b:
            segments[-1] = (b, segments[-1][1] + length)
        else:
            segments.append((b, length))
    return segments
