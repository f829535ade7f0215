"""The needle-steering hardware simulator and the Chapter 3 campaigns (issue 6).

``simulate(spec, study="grid", runs=None, seed=0, progress=None, save=None)`` runs a named
study of the design's observer-based controller against the needle on SE(3) (stepped exactly
by the exponential of (2.2) per sample) with the tip's x measured under uniform noise, and
returns a :class:`StudyResult` (``to_json()``: study, runs, converged, diverged, nonfinite,
converged_fraction, wall_s, ...). Studies: ``grid`` (10x10x10 starts x 10 noise repeats),
``kappa`` (the grid with the controller's kappa 20 % above and below the plant's),
``figure3_4`` (one open- and one closed-loop run from (-3 mm, 2 deg, 15 deg)).

The loop runs in C (:mod:`~lie_reduce.simulation.native`: generated controller, generated
plant, pthreads) or in Python (:mod:`~lie_reduce.simulation.reference`), with the same
counter-based noise (:mod:`~lie_reduce.simulation.rng`).
"""
from lie_reduce.simulation.campaign import StudyResult, load_design, simulate
from lie_reduce.simulation.studies import STUDIES, Study, get_study

__all__ = ["simulate", "StudyResult", "Study", "STUDIES", "get_study", "load_design"]
