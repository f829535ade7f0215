"""Kernel-based visual servoing (thesis Part II, Chapter 6), in simulation.

A 6-DOF kinematic robot carries a pinhole camera that looks at a textured plane
(:mod:`~lie_reduce.kbvs.camera`, :mod:`~lie_reduce.kbvs.scene`); kernels named in the spec are
differentiated by CasADi and sampled once (:mod:`~lie_reduce.kbvs.kernels`); measurements and
their Jacobians are dot products (:mod:`~lie_reduce.kbvs.measure`, fields from
:mod:`~lie_reduce.kbvs.motion`); the controllers (6.4), (6.7), (6.10), (6.14) and their sums
are Lyapunov-gradient terms (:mod:`~lie_reduce.kbvs.controllers`); one servo trial is
:class:`~lie_reduce.kbvs.experiment.Servo`. The trials from random starts (``lie-reduce
servo``, the study kinds ``kbvs``, ``kbvs_domain``, ``kbvs_sweep``) and their figures are in
:mod:`lie_reduce.studies`.

Layer: one of the three algorithm packages (observers, planning, kbvs), above design, below
codegen. It may import design, mechanics, reduction, spec, check and the base modules (it needs
only spec and the base); it never imports observers or planning (the algorithm packages are
independent), codegen, simulation, studies, report or the ``lie_reduce`` facade.
"""
from lie_reduce.kbvs.experiment import Experiment, Servo, read_experiment

__all__ = ["Experiment", "Servo", "read_experiment"]
