"""The study kinds ``simulate`` hands to a runner of their own (observers, planners, mechanics,
KBVS): the index of :mod:`lie_reduce.studies`.

The needle campaigns of Chapter 3 (kinds ``grid``, ``kappa``, ``single``) are run by
:func:`~lie_reduce.studies.campaign.simulate` itself. A study whose ``kind`` (in the spec's
``study:`` entry, or the default kind of a study name listed here) is registered below is handed
to its runner instead, so a spec without a Chapter 3 design (a camera, a robot) can still be
simulated. A runner is ``run(spec, name, entry, *, runs, seed, progress, save)`` returning an
object with ``to_json()`` (a dict) and ``summary()`` (one line for people); targets are
``"module:function"`` strings, imported only when used (the imaging stack of the KBVS studies
and the planner's matplotlib are loaded only by the studies that need them).
"""
from __future__ import annotations

import importlib

__all__ = ["STUDY_KINDS", "DEFAULT_KINDS", "runner_for"]

#: kind -> "module:function"
STUDY_KINDS: dict[str, str] = {
    # random starts of a mechanical system's full constrained dynamics (thesis 5.5)
    "mechanics_random": "lie_reduce.studies.mechanics_random:run",
    # Chapter 4 (issue 7): the pose observers
    "deadbeat": "lie_reduce.studies.deadbeat:run_deadbeat",
    "asymptotic": "lie_reduce.studies.asymptotic:run_asymptotic",
    "generated": "lie_reduce.studies.asymptotic:run_generated",
    "kbvs": "lie_reduce.studies.kbvs:run",         # kernel-based visual servoing trials (Ch. 6)
    "kbvs_domain": "lie_reduce.studies.kbvs_grids:run_domain",   # success rate against offset
    "kbvs_sweep": "lie_reduce.studies.kbvs_grids:run_sweep",     # against a kernel parameter
    # issue 8: planner + observer-controller + bevel flips + torsion compensator (thesis 4.5)
    "integrated": "lie_reduce.studies.integrated:run_integrated",
    "open_loop": "lie_reduce.studies.integrated:run_open_loop",
}

#: study name -> kind, for studies a spec may name without giving ``kind:``
DEFAULT_KINDS: dict[str, str] = {
    "deadbeat": "deadbeat", "figure4_3": "asymptotic", "figure4_4": "asymptotic",
    "observer_loop": "generated",
    "trials": "kbvs",
    "integrated": "integrated", "open_loop": "open_loop",
}


def runner_for(name: str, entry) -> object | None:
    """The registered runner for study ``name`` with spec entry ``entry``, or None."""
    kind = None
    if isinstance(entry, dict) or hasattr(entry, "get"):
        kind = entry.get("kind") if entry is not None else None
    kind = kind or DEFAULT_KINDS.get(name)
    target = STUDY_KINDS.get(kind) if kind else None
    if target is None:
        return None
    module, function = target.split(":")
    return getattr(importlib.import_module(module), function)
