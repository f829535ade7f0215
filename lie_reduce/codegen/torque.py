"""The backstepping torque controller of a mechanical spec (thesis 5.5.3) as generated C, on
the reduce path's files and API.

The measurement is the pose g (R row-major then p, as every reduce-path controller reads it),
then the shape sigma and the shape velocities sigma_dot; the input is the torques in the order
of ``mechanics.torques``. ``step`` is one CasADi Function ``(meas) -> (torque)`` built by
:func:`lie_reduce.bridge.casadi_function` from the same sympy expression the Python reference
(:class:`~lie_reduce.mechanics.reference.TorqueLaw`) evaluates: the torque law with
``r = pi(g)`` substituted. Files, wrapper, loader and the ``init``/``step`` API are those of
:mod:`lie_reduce.codegen.pose` (one unused state double: the law has no memory).

Example
-------
Skipped in the doctest run for its time (``tests/test_mechanics_loop.py`` runs the same):

>>> import tempfile, lie_reduce
>>> from lie_reduce.codegen import codegen
>>> result = codegen("derivations/diffdrive_circle.yaml", tempfile.mkdtemp())  # doctest: +SKIP
>>> result.n_meas, result.n_input  # doctest: +SKIP
(10, 2)
"""
from __future__ import annotations

import casadi
import sympy as sp

from lie_reduce.bridge import casadi_function
from lie_reduce.codegen.pose import STATIC, CodegenError, PoseFunctions
from lie_reduce.codegen.templates import HEADER_TORQUE, SOURCE_POSE

TEMPLATES = (HEADER_TORQUE, SOURCE_POSE)


def torque_functions(reduction, name: str | None = None) -> PoseFunctions:
    """``init`` and ``step`` of ``reduction``'s backstepping torque law (CasADi).

    Parameters
    ----------
    reduction : Reduction
        The reduction of a mechanical spec (:func:`lie_reduce.mechanics.reduce`) whose shape
        stage certified a backstepping law (``reduction.shape.backstepping``).
    name : str, optional
        The controller's C name (default: the spec's name).

    Returns
    -------
    PoseFunctions
        ``step`` ``(meas) -> (torque)`` with ``meas`` the pose (R row-major, then p), the
        shape and the shape velocities; ``init`` ``(meas0) -> (state)``, one unused double.

    Raises
    ------
    CodegenError
        When the reduction has no certified kinematic controller to backstep.

    Examples
    --------
    >>> from lie_reduce.design.cache import per_file
    >>> from lie_reduce.mechanics import reduce
    >>> spec = "derivations/diffdrive_circle.yaml"
    >>> reduction = per_file(spec, "reduction", lambda: reduce(spec))   # one per process
    >>> functions = torque_functions(reduction)
    >>> functions.n_meas, functions.n_input, functions.step.name()
    (10, 2, 'diffdrive_circle_none_step')
    >>> functions.inputs
    ('tau1', 'tau2')
    """
    spec = reduction.spec
    shape = reduction.shape
    if shape is None or shape.backstepping is None:
        raise CodegenError("nothing to generate: the task reduction of the mechanical "
                           "system gave no certified kinematic controller to backstep; "
                           "change the task or the 'nominal:' inputs until `lie-reduce "
                           "reduce SPEC` certifies one", file=spec.file, field="mechanics")
    name = name or spec.name
    model = shape.model
    _g, symbols = spec.group.symbolic_element("sympy")
    pose = tuple(symbols.values())
    meas = pose + tuple(model.shape) + tuple(model.shape_velocity)
    on_pose = dict(zip(reduction.base.coordinates, reduction.base.projection))
    torque = [sp.sympify(e).xreplace(on_pose) for e in shape.backstepping.torque]
    _gain, values = spec.gain_and_values()
    law = casadi_function(f"{name}_tau", torque, meas, values)
    g = casadi.SX.sym("meas", len(meas))
    step = casadi.Function(f"{name}_{STATIC}_step", [g], [casadi.cse(law(g))], ["meas"],
                           ["input"])
    g0 = casadi.SX.sym("meas0", len(meas))
    init = casadi.Function(f"{name}_{STATIC}_init", [g0], [casadi.SX.zeros(1, 1)], ["meas0"],
                           ["state"])
    return PoseFunctions(name, STATIC, init, step, len(meas), 1, len(model.torques),
                         ("unused (the feedback has no memory)",), reduction, meas,
                         tuple(model.torques))


def torque_docs(functions: PoseFunctions, config) -> dict:
    """The header's documentation: measurement and torque layout, units, the law.

    Parameters
    ----------
    functions : PoseFunctions
        What :func:`torque_functions` built.
    config : CodegenConfig
        Its ``time_unit`` names the rates' unit.

    Returns
    -------
    dict
        The fields of :data:`~lie_reduce.codegen.templates.HEADER_TORQUE` that describe this
        controller (``observer_doc``, ``meas_doc``, ``input_doc``, ``parameter_doc``, ...).

    Examples
    --------
    >>> from lie_reduce.codegen.config import CodegenConfig
    >>> from lie_reduce.design.cache import per_file
    >>> from lie_reduce.mechanics import reduce
    >>> spec = "derivations/diffdrive_circle.yaml"
    >>> reduction = per_file(spec, "reduction", lambda: reduce(spec))   # one per process
    >>> docs = torque_docs(torque_functions(reduction), CodegenConfig())
    >>> print(docs["input_doc"].splitlines()[0])
     *   input[0] = tau1, the generalized force on sigma1
    >>> docs["init_doc"]
    'state[0] = 0; meas0 is not read.'
    """
    red = functions.reduction
    spec, shape = red.spec, red.shape
    bs, model = shape.backstepping, shape.model
    n = spec.group.space_dim
    meas = [f" *   meas[{i}] = {s}" for i, s in enumerate(functions.measurement)]
    meas.append(f" *   R (entries R11 .. R{n}{n}) rotates body into world coordinates, p is "
                f"the body origin in the world frame, g = (R, p); then the shape "
                f"({', '.join(map(str, model.shape))}) and its velocities per {config.time_unit}.")
    inputs = [f" *   input[{i}] = {t}, the generalized force on {s}"
              for i, (t, s) in enumerate(zip(model.torques, model.shape))]
    coords = ", ".join(f"{r} = {e}" for r, e in zip(red.base.coordinates, red.base.projection))
    nus = ", ".join(f"{k} = {v}" for k, v in shape.virtual_inputs.items())
    law = ", ".join(f"{k} = {v}" for k, v in bs.kinematic_law.items())
    params = [f" *   {p.name} = {p.value!r}" + (f"  ({p.unit})" if p.unit else "")
              for p in spec.parameters.values()]
    for gain in (red.controller.gain,):
        if gain.name not in spec.parameters:
            params.append(f" *   {gain} = 1  (the gain; the spec gives none)")
    observer_doc = (f"no observer; the backstepping torque law of reduce (thesis 5.5.3): "
                    f"r = pi(g) with {coords}; the virtual inputs {nus}; the kinematic law "
                    f"{law}; u = d nu/dt = (dphi_kin/dr) F(r) nu - F(r)^T grad phi_B - "
                    f"{bs.gain} (nu - phi_kin) and tau = M Bm^-1 (u - dBm/dt sigma_dot) + h, "
                    f"with V = {bs.lyapunov} non-increasing along the closed loop "
                    f"(dV/dt = {bs.lyapunov_rate}).")
    return {"description": spec.description or spec.name, "observer_doc": observer_doc,
            "meas_doc": "\n".join(meas), "input_doc": "\n".join(inputs),
            "sample_doc": (f"any rate: a static map meas -> torque of the continuous-time "
                           f"law, applied as a zero-order hold, so sample fast against the "
                           f"closed loop's rates (time in {config.time_unit})"),
            "parameter_doc": "\n".join(params) or " *   (none)",
            "state_doc": " *   state[0] unused: the feedback has no memory (C99 has no "
                         "zero-length arrays); init sets it to 0 and step never reads it",
            "init_doc": "state[0] = 0; meas0 is not read."}
