"""Needle pose from tip positions (thesis Chapter 4, issue 7).

* :mod:`~lie_reduce.observers.deadbeat`: the dead-beat SO(3) observer (4.2)-(4.4) and the
  geodesic error (the corrected (4.5));
* :mod:`~lie_reduce.observers.immersion`: the fiber of a chart reduction immersed linearly
  (4.7)-(4.11), derived from the spec;
* :mod:`~lie_reduce.observers.coupled`: the coupled reduced/fiber observer (4.12)-(4.13) with
  the planar controller, the Python reference of the generated observer-controller
  (:mod:`lie_reduce.codegen.observer`);
* :mod:`~lie_reduce.observers.flip`: the bevel flip ``g -> F g G`` as a verified symmetry of
  the observer-controller (4.5);
* :mod:`~lie_reduce.observers.options`, :mod:`~lie_reduce.observers.system`: the spec's
  ``observer:`` block, and its system stepped exactly by the group exponential.

Their studies (``lie-reduce simulate SPEC --study NAME``: ``deadbeat``, Figure 4.1;
``figure4_3`` / ``figure4_4``; ``observer_loop``) are in :mod:`lie_reduce.studies`.

Layer: one of the three algorithm packages (observers, planning, kbvs), above design, below
codegen. It may import design, mechanics, reduction, spec, check and the base modules; it
never imports planning or kbvs (the algorithm packages are independent), codegen, simulation,
studies, report or the ``lie_reduce`` facade.

Example
-------
>>> import numpy as np
>>> from lie_reduce.observers import geodesic_angle
>>> round(geodesic_angle(np.eye(3), np.eye(3)), 12)
0.0
"""
from lie_reduce.observers.coupled import CoupledObserver, coupled_observer
from lie_reduce.observers.deadbeat import (DegenerateSamples, estimate_initial_rotation,
                                           geodesic_angle)
from lie_reduce.observers.immersion import FiberImmersion, ImmersionError, derive_immersion

__all__ = ["CoupledObserver", "coupled_observer", "DegenerateSamples",
           "estimate_initial_rotation", "geodesic_angle", "FiberImmersion", "ImmersionError",
           "derive_immersion"]
