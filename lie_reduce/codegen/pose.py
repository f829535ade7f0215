"""The ``reduce`` controllers as generated code: measurement the full pose, static feedback.

For a spec without ``output:`` / ``design:`` the controller to generate is the certified one
of :func:`lie_reduce.reduce` (the Chapter 5 specs): ``u = u(r)`` with ``r = pi(g)``. The
measurement is the whole pose ``g = (R, p)``, R row-major then p (the order of
``group.symbolic_element``: SE(2) 6 entries, SE(3) 12); the input is the spec's effective
inputs (after ``time: insertion``) in the order of the spec.

``step`` is ONE CasADi Function ``(meas) -> (input)``: ``pi`` and ``u`` built by
:func:`lie_reduce.bridge.casadi_function` from the sympy expressions with the parameter
values (and the gain's default 1) substituted, composed and merged. The feedback has no
memory; C99 has no zero-length arrays, so the state is one unused double that ``init``
zeroes. ``init`` is kept as a Function ``(meas0) -> (state)`` for the ``.casadi`` users.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi
import sympy as sp

from lie_reduce.bridge import casadi_function
from lie_reduce.errors import SpecError

__all__ = ["CodegenError", "PoseFunctions", "pose_functions", "pose_docs", "certified"]

#: the ``observer`` of a :class:`~lie_reduce.codegen.config.CodegenResult` of this path
STATIC = "none"


class CodegenError(SpecError):
    """The spec gives ``codegen`` nothing to generate (no design and no certified controller)."""


@dataclass(frozen=True)
class PoseFunctions:
    """The CasADi functions of a ``reduce`` controller; attributes as ControllerFunctions."""

    name: str
    observer: str
    init: casadi.Function          # (meas0) -> state (a zero)
    step: casadi.Function          # (meas) -> input
    n_meas: int
    n_state: int
    n_input: int
    state_layout: tuple
    reduction: object
    measurement: tuple             # the pose symbols, in the order of meas
    inputs: tuple                  # the input names, in the order of input


def certified(reduction) -> bool:
    return reduction.controller is not None and bool(reduction.controller.certified)


def require_controller(reduction):
    """CodegenError naming the fix when ``reduction`` has no certified controller."""
    if certified(reduction):
        return
    spec = reduction.spec
    why = ("reduce found no controller" if reduction.controller is None else
           "reduce's controller is not certified (its Lyapunov rate is not proven <= 0)")
    notes = "; ".join(n for n in reduction.notes if "controller" in n)
    raise CodegenError(
        f"nothing to generate: the spec has no 'output:' with a 'design:' block, and {why}"
        + (f" ({notes})" if notes else "")
        + ". Add 'output:' and 'design:' for the observer-based design, or change the task "
          "or inputs until `lie-reduce reduce SPEC` certifies a controller",
        file=spec.file, field="design")


def _values(reduction) -> dict:
    gain, values = reduction.spec.gain_and_values()
    if reduction.controller.gain != gain and reduction.controller.gain not in values:
        values[reduction.controller.gain] = sp.Integer(1)
    return values


def pose_functions(reduction, name: str | None = None) -> PoseFunctions:
    """Build ``init`` and ``step`` of ``reduction``'s certified controller."""
    require_controller(reduction)
    spec = reduction.spec
    name = name or spec.name
    group = spec.group
    _g, symbols = group.symbolic_element("sympy")
    meas = tuple(symbols.values())
    base = reduction.base
    values = _values(reduction)
    _drift, effective = spec.effective_system()
    names = tuple(effective)
    controls = reduction.controller.inputs
    missing = [n for n in names if n not in controls]
    if missing:
        raise CodegenError(f"reduce's controller gives no law for input(s) "
                           f"{', '.join(missing)}", file=spec.file, field="system.inputs")
    pi = casadi_function(f"{name}_pi", list(base.projection), meas, values)
    law = casadi_function(f"{name}_u", [controls[n] for n in names], list(base.coordinates),
                          values)
    g = casadi.SX.sym("meas", len(meas))
    u = casadi.cse(law(pi(g)))
    step = casadi.Function(f"{name}_{STATIC}_step", [g], [u], ["meas"], ["input"])
    g0 = casadi.SX.sym("meas0", len(meas))
    init = casadi.Function(f"{name}_{STATIC}_init", [g0], [casadi.SX.zeros(1, 1)], ["meas0"],
                           ["state"])
    return PoseFunctions(name, STATIC, init, step, len(meas), 1, len(names),
                         ("unused (the feedback has no memory)",), reduction, meas, names)


def _twist(twist) -> str:
    return "[" + ", ".join(twist.text) + "]"


def pose_docs(functions: PoseFunctions, config) -> dict:
    """The header's documentation: measurement and input layout, units, the law."""
    red = functions.reduction
    spec = red.spec
    ctl = red.controller
    insertion = spec.insertion_input is not None
    length = config.length_unit if insertion else "the spec's length unit"
    per = f"{config.length_unit} of insertion" if insertion else config.time_unit
    n = spec.group.space_dim
    meas_doc = "\n".join(f" *   meas[{i}] = {s}" for i, s in enumerate(functions.measurement))
    meas_doc += (f"\n *   R (entries R11 .. R{n}{n}, dimensionless) rotates body into world "
                 f"coordinates, p (in {length}) is the body origin in the world frame: g = (R, p).")
    lines = []
    for i, nm in enumerate(functions.inputs):
        twist = _twist(spec.inputs[nm])
        if insertion:
            what = (f"u = {nm}/{spec.insertion_input}, the rate of the twist {twist} per "
                    f"{per} (rad per {config.length_unit} for a unit rotation twist)")
        else:
            what = f"{nm}, the rate of the twist {twist} per {per}"
        lines.append(f" *   input[{i}] = {what}")
    if insertion:
        drift = _twist(spec.inputs[spec.insertion_input])
        lines.append(f" *   (time is insertion: the twist {drift} of "
                     f"'{spec.insertion_input}' at unit rate, one {config.length_unit} per "
                     f"unit of time)")
    elif spec.drift is not None:
        lines.append(f" *   (plus the drift {_twist(spec.drift)} at unit rate)")
    coords = ", ".join(f"{r} = {e}" for r, e in zip(red.base.coordinates, red.base.projection))
    law = "\n".join(f" *   {nm} = {ctl.inputs[nm]}" for nm in functions.inputs)
    params = [f" *   {p.name} = {p.value!r}" + (f"  ({p.unit})" if p.unit else "")
              for p in spec.parameters.values()]
    if ctl.gain.name not in spec.parameters:
        params.append(f" *   {ctl.gain} = 1  (the gain; the spec gives none)")
    observer_doc = (f"no observer; static feedback from reduce ({ctl.method}, certified), "
                    f"r = pi(g) with {coords}, then\n{law}\n *   with the Lyapunov function "
                    f"phi_B = {ctl.lyapunov} non-increasing along the closed loop.")
    return {"description": spec.description or spec.name, "observer_doc": observer_doc,
            "meas_doc": meas_doc, "input_doc": "\n".join(lines),
            "sample_doc": (f"any rate: a static map meas -> input of the continuous-time law, "
                           f"applied as a zero-order hold, so sample fast against the closed "
                           f"loop's rates (time in {per})"),
            "parameter_doc": "\n".join(params) or " *   (none)",
            "state_doc": " *   state[0] unused: the feedback has no memory (C99 has no "
                         "zero-length arrays); init sets it to 0 and step never reads it",
            "init_doc": "state[0] = 0; meas0 is not read."}
