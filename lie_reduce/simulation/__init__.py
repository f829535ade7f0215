"""The plants and the loops the studies run: the needle on SE(3) and its hardware, in C and in
Python (issue 6).

* :mod:`~lie_reduce.simulation.plant`: the needle in tissue, stepped exactly by the group
  exponential of (2.2) per sample (numpy and CasADi);
* :mod:`~lie_reduce.simulation.native`: the campaign loop in C -- the design's generated
  controller, the generated plant and a threaded driver in one shared library;
* :mod:`~lie_reduce.simulation.reference`: the same loop in Python, run by run;
* :mod:`~lie_reduce.simulation.hardware`, :mod:`~lie_reduce.simulation.torsion`: the tip
  tracker and the rotary stage (rate limit, torsional lag) and the dead-beat torsion
  compensator;
* :mod:`~lie_reduce.simulation.flip_loop`: one insertion with the coupled observer-controller
  and bevel flips;
* :mod:`~lie_reduce.simulation.rng`: the counter-based noise, the same in C and numpy.

The studies that drive these loops (``lie-reduce simulate``) are in :mod:`lie_reduce.studies`.

Layer: above codegen (its C loop compiles the generated controller), below studies. It may
import codegen, the algorithm packages (observers, planning, kbvs), design and every layer
below; it never imports studies, report or the ``lie_reduce`` facade.
"""
