"""Kernel-based visual servoing (thesis Part II, Chapter 6), in simulation.

A 6-DOF kinematic robot carries a pinhole camera that looks at a textured plane
(:mod:`~lie_reduce.kbvs.camera`, :mod:`~lie_reduce.kbvs.scene`); kernels named in the spec are
differentiated by CasADi and sampled once (:mod:`~lie_reduce.kbvs.kernels`); measurements and
their Jacobians are dot products (:mod:`~lie_reduce.kbvs.measure`, fields from
:mod:`~lie_reduce.kbvs.motion`); the controllers (6.4), (6.7), (6.10), (6.14) and their sums
are Lyapunov-gradient terms (:mod:`~lie_reduce.kbvs.controllers`); trials
(:mod:`~lie_reduce.kbvs.experiment`) run as the study kind ``kbvs`` of ``lie-reduce simulate``
(:mod:`~lie_reduce.kbvs.runner`).
"""
from lie_reduce.kbvs.experiment import Experiment, Servo, read_experiment
from lie_reduce.kbvs.runner import KbvsResult, run

__all__ = ["Experiment", "Servo", "read_experiment", "run", "KbvsResult"]
