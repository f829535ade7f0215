"""Task-induced reduction of mechanical systems (thesis 5.5): Lagrangian reduction, then the
task reduction of :func:`lie_reduce.reduce`, then integrator backstepping to torques.

A spec with a ``mechanics:`` block (and no ``system:``) describes a principally kinematic
system on Q = G x S. :func:`lie_reduce.reduce` sees the block and

1. reads it (:mod:`~lie_reduce.mechanics.model`) and derives the reconstruction
   ``g^-1 dg/dt = -A(sigma) sigma_dot`` (5.21), the shape dynamics ``M(sigma) sigma'' + h =
   tau`` (5.25) and the change of inputs (5.27) (:mod:`~lie_reduce.mechanics.lagrangian`);
2. writes the kinematics ``xi = X nu`` as an ordinary kinematic spec (the virtual inputs held
   at ``nominal:`` values form the drift, the others are its inputs) and reduces it by the task
   with the usual machinery;
3. backsteps the certified kinematic controller to torques with
   ``V = phi_B + |nu - phi_kin|^2 / 2`` (:mod:`~lie_reduce.mechanics.backstepping`).

The result is an ordinary :class:`~lie_reduce.reduction.Reduction` of the kinematic spec whose
``shape`` holds the mechanical part. :mod:`~lie_reduce.mechanics.plant` simulates the full
constrained Lagrangian dynamics independently of all this, :mod:`~lie_reduce.mechanics.codegen`
generates the C torque controller and :mod:`~lie_reduce.mechanics.study` runs random studies.

Example
-------
>>> import lie_reduce
>>> red = lie_reduce.reduce("derivations/diffdrive_circle.yaml")
>>> red.shape.mass_matrix[0, 1]
rho_w**2*(-J + m*w**2)/(4*w**2)
>>> red.shape.backstepping.certified
True
"""
from __future__ import annotations

from dataclasses import replace
from types import MappingProxyType

import sympy as sp

from lie_reduce.expressions import parse_expression
from lie_reduce.mechanics.backstepping import Backstepping, backstep
from lie_reduce.mechanics.lagrangian import ShapeReduction, lagrangian_reduction
from lie_reduce.mechanics.model import MechanicalModel, read_model
from lie_reduce.spec import Twist

__all__ = ["Backstepping", "MechanicalModel", "ShapeReduction", "backstep", "kinematic_spec",
           "lagrangian_reduction", "mechanical_reduction", "read_model"]


def _twist(entries, spec) -> Twist:
    shapes = {n: () for n in spec.parameters}
    return Twist(tuple(parse_expression(str(e), shapes) for e in entries))


def kinematic_spec(spec, shape: ShapeReduction):
    """The spec with the derived kinematics ``xi = X nu`` as its ``system``.

    Virtual inputs named in ``nominal:`` are held at their values (their twists join the
    drift); the other virtual inputs are the inputs the task reduction controls.
    """
    model = shape.model
    n = spec.group.tangent_dim
    drift = sp.zeros(n, 1)
    inputs = {}
    for name, twist in shape.virtual_twists.items():
        if name in model.nominal:
            drift += sp.Matrix(twist) * model.nominal[name]
        else:
            inputs[name] = _twist(twist, spec)
    missing = [nm for nm in model.nominal if nm not in shape.virtual_twists]
    if missing:
        raise model.error(f"{', '.join(missing)} is not a virtual input (the virtual inputs "
                          f"are {', '.join(shape.virtual_twists)})", "nominal")
    if not inputs:
        raise model.error("every virtual input is held nominal: none is left for the task's "
                          "controller", "nominal")
    drift_twist = _twist(list(drift), spec) if any(e != 0 for e in drift) else None
    return replace(spec, drift=drift_twist, inputs=MappingProxyType(inputs))


def mechanical_reduction(spec, reduce_task):
    """Lagrangian reduction, task reduction (``reduce_task`` of the kinematic spec) and
    backstepping; the Reduction of the kinematic spec with ``shape`` set."""
    from lie_reduce.errors import SpecError
    from lie_reduce.reduction import _gain_and_values
    if spec.inputs or spec.drift is not None:
        raise SpecError("a spec with 'mechanics:' derives its kinematics from the Lagrangian "
                        "and the constraints; remove 'system:'", file=spec.file, field="system")
    model = read_model(spec)
    shape = lagrangian_reduction(model)
    kinematic = kinematic_spec(spec, shape)
    red = reduce_task(kinematic)
    notes = list(red.notes)
    if red.controller is None or not red.controller.certified:
        notes.append("no backstepping: the task reduction gave no certified kinematic "
                     "controller for the virtual inputs")
        return replace(red, shape=shape, notes=tuple(notes))
    _gain, values = _gain_and_values(kinematic)
    bs = backstep(shape, red, values)
    if not bs.certified:
        notes.append("warning: the backstepping rate dV/dt was not proven <= 0")
    return replace(red, shape=replace(shape, backstepping=bs), notes=tuple(notes))
