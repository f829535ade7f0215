"""Planning in the needle's nominal plane (thesis 3, 4.5): when to flip the bevel by 180 degrees
so that arcs of radius 1/kappa reach a circular target around polygon obstacles.

* :func:`read_scenario`: the spec's ``planner:`` block as a :class:`Scenario` (obstacles,
  target, workspace, the exact collision tests ``collides`` and ``reached``);
* :func:`plan`: one planner call from a state (y, z, alpha) and bevel, by ``shortest`` (A* on
  an arc lattice) or ``roadmap`` (the stochastic motion roadmap of Alterovitz et al.);
* :func:`next_bevel`: only the bevel for the next interval (the roadmap's policy, cheap);
* :func:`plan_spec`: the whole job for a spec (``lie_reduce.plan``, ``lie-reduce plan``);
* :func:`~lie_reduce.planning.plots.plot_plan`: obstacles, target, planned and executed paths.

The loop that replans while the needle is steered (studies ``integrated``, ``open_loop``) is
:mod:`lie_reduce.studies.integrated`.

Layer: one of the three algorithm packages (observers, planning, kbvs), above design, below
codegen. It may import design, mechanics, reduction, spec, check and the base modules (it
needs only spec and the base); it never imports observers or kbvs (the algorithm packages are
independent), codegen, simulation, studies, report or the ``lie_reduce`` facade.
"""
from lie_reduce.planning.api import PlanResult, plan_spec
from lie_reduce.planning.planner import Plan, PlanError, next_bevel, plan, trace
from lie_reduce.planning.scenario import METHODS, PLANNER_FIELDS, Scenario, read_scenario

__all__ = ["METHODS", "PLANNER_FIELDS", "Plan", "PlanError", "PlanResult", "Scenario",
           "next_bevel", "plan", "plan_spec", "read_scenario", "trace"]
