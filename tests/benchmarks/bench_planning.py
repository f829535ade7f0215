#!/usr/bin/env python3
"""Speed and success of the bevel-flip planners on a Figure 4.5-like scenario.

    python tests/benchmarks/bench_planning.py [--spec tests/planning/fig45.yaml] [--runs 100]

In one run:

* ``shortest_s``: ``plan(method="shortest")`` from the start with a cold cache (the obstacle
  raster included), and the same search without its heuristic (Dijkstra, the baseline):
  ``astar_speedup`` is Dijkstra's time over A*'s (both find the same cost);
* ``roadmap_build_s``: the stochastic motion roadmap of the spec (its ``nodes``);
  ``query_ms``: one policy query (``next_bevel``) at states along the plan, the cost of a
  replanning call; ``plan_ms``: a whole ``plan`` (the nominal path, one query per interval);
* ``replanned`` and ``open_loop``: the fraction of ``--runs`` noisy insertions (the roadmap's
  own motion model: kappa and heading errors per interval) that reach the target without a
  collision, replanning every interval with the roadmap's policy against executing the
  initial roadmap plan's bevel sequence unchanged.

The table is for people; the LAST line is one JSON object with these keys. Targets (issue 8
brief): shortest well under 1-2 s, the roadmap built in a few seconds. Not collected by
pytest.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from lie_reduce.planning import next_bevel, plan, read_scenario, trace  # noqa: E402
from lie_reduce.planning.cache import _CACHE, occupancy  # noqa: E402
from lie_reduce.planning.geometry import arc_end  # noqa: E402
from lie_reduce.planning.roadmap import roadmap  # noqa: E402
from lie_reduce.planning.shortest import search  # noqa: E402


def noisy_run(sc, rng, choose):
    """One insertion under the motion model; ``choose(state, bevel, travelled, k)`` gives the
    bevel of interval k. Returns 'reached', 'collided' (an obstacle), 'left' (the workspace)
    or 'missed'."""
    state, bevel, travelled, k = sc.start, sc.bevel, 0.0, 0
    while travelled < sc.max_length - 1e-9:
        bevel = choose(state, bevel, travelled, k)
        kappa = sc.kappa * max(1 + sc.uncertainty[0] * rng.standard_normal(), 0.0)
        alpha = state[2] + sc.uncertainty[1] * rng.standard_normal()
        length = min(sc.replan_every, sc.max_length - travelled)
        s = np.linspace(0, length, int(np.ceil(length / 0.25)) + 1)
        y, z, a = arc_end(state[0], state[1], alpha, bevel * kappa, s)
        points = np.column_stack([y, z])
        hits = np.hypot(y - sc.target_center[0], z - sc.target_center[1]) <= sc.target_radius
        bad = sc.collides(points)
        if hits.any() and (not bad.any() or hits.argmax() < bad.argmax()):
            return "reached"
        if bad.any():
            return "collided" if sc.in_obstacle(points[bad]).any() else "left"
        state, travelled, k = (y[-1], z[-1], a[-1]), travelled + length, k + 1
    return "missed"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", default=str(ROOT / "tests/planning/fig45.yaml"))
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    sc = read_scenario(args.spec)

    _CACHE.clear()
    t0 = time.perf_counter()
    short = plan(sc, method="shortest")
    shortest_s = time.perf_counter() - t0
    occ = occupancy(sc)
    t0 = time.perf_counter()
    _, expanded = search(sc, occ, sc.start, sc.bevel, sc.max_length)
    astar_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    baseline, dijkstra_expanded = search(sc, occ, sc.start, sc.bevel, sc.max_length,
                                         guided=False)
    dijkstra_s = time.perf_counter() - t0
    same_cost = baseline is not None and abs(
        sum(length for _, length in baseline) + sc.flip_cost * (len(baseline) - 1)
        - short.length - sc.flip_cost * (len(short.segments) - 1)) < 1e-6

    t0 = time.perf_counter()
    rm = roadmap(sc)
    build_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    first = plan(sc, method="roadmap")
    plan_ms = 1000 * (time.perf_counter() - t0)
    states, travelled = [], 0.0
    for b, length in first.segments:
        _, end = trace(states[-1][0] if states else sc.start, [(b, length)], sc.kappa)
        travelled += length
        states.append((end, b, travelled))
    t0 = time.perf_counter()
    for state, b, done in states[:-1]:
        next_bevel(sc, state, b, done)
    query_ms = 1000 * (time.perf_counter() - t0) / max(1, len(states) - 1)

    # the initial plan's bevel per interval, for the open-loop runs
    schedule = []
    for b, length in first.segments:
        schedule += [b] * int(round(length / sc.replan_every))
    schedule = schedule or [sc.bevel]

    def replanned(state, bevel, travelled, k):
        try:
            return rm.action(state, bevel, travelled)[0]
        except ValueError:
            return bevel

    def open_loop(state, bevel, travelled, k):
        return schedule[min(k, len(schedule) - 1)]

    rates = {}
    for name, choose in (("replanned", replanned), ("open_loop", open_loop)):
        rng = np.random.default_rng(args.seed)
        outcomes = [noisy_run(sc, rng, choose) for _ in range(args.runs)]
        rates[name] = outcomes.count("reached") / args.runs
        rates[name + "_collided"] = outcomes.count("collided") / args.runs

    doc = {"spec": args.spec, "shortest_s": round(shortest_s, 4),
           "astar_s": round(astar_s, 4), "dijkstra_s": round(dijkstra_s, 4),
           "astar_expanded": expanded, "dijkstra_expanded": dijkstra_expanded,
           "astar_speedup": round(dijkstra_s / astar_s, 2), "same_cost": bool(same_cost),
           "roadmap_nodes": int(len(rm.nodes)), "roadmap_build_s": round(build_s, 3),
           "query_ms": round(query_ms, 2), "plan_ms": round(plan_ms, 1),
           "probability": round(first.probability, 4), "runs": args.runs, **rates}
    print(f"{'measure':<22} value")
    for key, value in doc.items():
        print(f"{key:<22} {value}")
    print(json.dumps(doc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
