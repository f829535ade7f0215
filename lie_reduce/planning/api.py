"""``lie_reduce.plan(spec)``: read the spec's scenario and plan from its start (``lie-reduce plan``).

>>> import lie_reduce
>>> result = lie_reduce.plan("tests/planning/wall.yaml", method="shortest")
>>> doc = result.to_json()
>>> doc["method"], doc["reached_nominal"], doc["flips"] >= 1
('shortest', True, True)
"""
from __future__ import annotations

import time
from dataclasses import dataclass

from lie_reduce.errors import SpecError
from lie_reduce.planning.planner import Plan, plan
from lie_reduce.planning.roadmap import roadmap
from lie_reduce.planning.scenario import Scenario, read_scenario
from lie_reduce.spec import TaskSpec, load_spec

__all__ = ["PlanResult", "plan_spec"]


@dataclass(frozen=True, eq=False)
class PlanResult:
    """The plan of a spec's scenario from its start, and how long it took."""

    spec: str
    scenario: Scenario
    plan: Plan
    wall_s: float

    def to_json(self) -> dict:
        p = self.plan
        return {"spec": self.spec, "method": p.method,
                "segments": [[b, round(length, 6)] for b, length in p.segments],
                "length": round(p.length, 6), "flips": p.flips,
                "probability": None if p.probability is None else round(p.probability, 6),
                "reached_nominal": p.reached_nominal, "wall_s": round(self.wall_s, 4)}

    def summary(self) -> str:
        p = self.plan
        prob = "" if p.probability is None else f", probability {p.probability:.3f}"
        reached = "reaches" if p.reached_nominal else "does NOT reach"
        return (f"{self.spec}: {p.method} plan of {p.length:.1f} mm in {len(p.segments)} arcs, "
                f"{p.flips} flips{prob}; the nominal path {reached} the target "
                f"({self.wall_s:.2f} s)")


def plan_spec(spec, method=None, *, save=None, progress=None) -> PlanResult:
    """Plan the spec's ``planner:`` scenario from its start and bevel.

    ``method``: roadmap or shortest (default: the spec's); ``save``: write the figure of the
    plan there (PNG by suffix); ``progress(done, total)`` is told how the roadmap's build goes.
    Raises SpecError for a bad block and PlanError when the target cannot be reached.
    """
    start = time.perf_counter()
    task = spec if isinstance(spec, TaskSpec) else load_spec(spec)
    sc = read_scenario(task)
    if method is not None and method not in ("roadmap", "shortest"):
        raise SpecError(f"unknown planner method {method!r} (known: roadmap, shortest)")
    if (method or sc.method) == "roadmap" and progress is not None:
        roadmap(sc, progress=progress)
    result = plan(sc, method=method)
    wall = time.perf_counter() - start
    if save:
        from lie_reduce.planning.plots import save_plan_figure   # heavy: matplotlib.pyplot
        save_plan_figure(save, sc, result, title=f"{task.name}: {result.method}")
    return PlanResult(spec=task.file if task.file != "<string>" else task.name, scenario=sc,
                      plan=result, wall_s=wall)
