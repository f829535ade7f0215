"""The studies: runs of a spec's controllers, observers, planners and servo loops that drive
many runs, aggregate them and draw the thesis's figures (``lie-reduce simulate``, ``servo``).

``simulate(spec, study="grid", runs=None, seed=0, progress=None, save=None)`` runs the study
named in the spec's ``study:`` block (:mod:`~lie_reduce.studies.campaign`); its kind says
which runner (:mod:`~lie_reduce.studies.registry`, the index of this package):

* ``grid``, ``kappa``, ``single`` -- the needle campaigns of Chapter 3 (3.4): the design's
  observer-based controller against the needle on SE(3), in the C loop or the Python one
  (:mod:`~lie_reduce.studies.campaign`, :mod:`~lie_reduce.studies.campaign_studies`,
  figures :mod:`~lie_reduce.studies.campaign_figures`);
* ``deadbeat`` (Figure 4.1), ``asymptotic`` and ``generated`` (Figures 4.3 and 4.4, the
  generated C beside the Python reference) -- the pose observers of Chapter 4
  (:mod:`~lie_reduce.studies.deadbeat`, :mod:`~lie_reduce.studies.asymptotic`, figures
  :mod:`~lie_reduce.studies.observer_figures`);
* ``integrated``, ``open_loop`` -- the planner, the observer-controller, the bevel flips and
  the torsion compensator in one loop (4.5, :mod:`~lie_reduce.studies.integrated`);
* ``mechanics_random`` -- random starts of a mechanical system's full dynamics under the
  backstepping torques (5.5, :mod:`~lie_reduce.studies.mechanics_random`);
* ``kbvs``, ``kbvs_domain``, ``kbvs_sweep`` -- visual-servoing trials (Chapter 6,
  :mod:`~lie_reduce.studies.kbvs`, :mod:`~lie_reduce.studies.kbvs_grids`, figures
  :mod:`~lie_reduce.studies.kbvs_figures`); :func:`lie_reduce.servo` is
  :func:`~lie_reduce.studies.servo.servo`.

Layer: above simulation (the plants and the C loop) and codegen, below report. It may import
simulation, codegen, the algorithm packages (observers, planning, kbvs), design, mechanics,
reduction, spec, check and the base modules; it never imports report, ``__main__`` or the
``lie_reduce`` facade. The algorithm packages keep the algorithms; what drives runs of them,
aggregates and plots is here.
"""
from lie_reduce.studies.campaign import StudyResult, simulate
from lie_reduce.studies.campaign_studies import STUDIES, Study, get_study

__all__ = ["simulate", "StudyResult", "Study", "STUDIES", "get_study"]
