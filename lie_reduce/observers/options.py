"""The spec's ``observer:`` block: what the coupled pose observer measures and its fiber gains.

::

    observer:
      measurement: p                       # measured entries (default p: the tip position)
      reduced: luenberger                  # the reduced observer (default: design.observer)
      fiber_poles: [-6*kappa, -7*kappa, -8*kappa, -9*kappa]   # 1/mm, of the fiber observer
      fiber_process_std: 1e-3              # per sample, for Kalman gains when no poles given

Numbers may be constant expressions of the parameters. Without ``fiber_poles`` the gains are
the steady-state Kalman gains for the design's measurement noise (uniform, variance
noise^2/3) and ``fiber_process_std``.
"""
from __future__ import annotations

from dataclasses import dataclass

from lie_reduce.design.options import OBSERVERS
from lie_reduce.errors import SpecError
from lie_reduce.expressions import parse_expression
from lie_reduce.spec import constant, group_environment

__all__ = ["ObserverOptions", "read_observer_options", "OBSERVER_FIELDS"]

OBSERVER_FIELDS = ("measurement", "reduced", "fiber_poles", "fiber_process_std")


@dataclass(frozen=True)
class ObserverOptions:
    measurement: tuple | None = None     # of Expression; None: the position p
    fiber_poles: tuple | None = None     # continuous-time, one per immersed coordinate
    fiber_process_std: float = 1e-3
    reduced: str | None = None           # ekf or luenberger; None: design.observer


def read_observer_options(spec) -> ObserverOptions:
    """Read and check ``observer:`` of ``spec``."""
    block = dict(spec.blocks.get("observer", {}))
    for key in block:
        if key not in OBSERVER_FIELDS:
            raise SpecError(f"unknown field '{key}' (known: {', '.join(OBSERVER_FIELDS)})",
                            file=spec.file, field=f"observer.{key}")
    out = {}
    if "measurement" in block:
        shapes = {**group_environment(spec.group)[1], **{p: () for p in spec.parameters}}
        value = block["measurement"]
        items = list(value) if isinstance(value, (list, tuple)) else [value]
        exprs = []
        for i, item in enumerate(items):
            where = f"observer.measurement.{i}" if isinstance(value, (list, tuple)) else \
                "observer.measurement"
            try:
                e = parse_expression(item, shapes, field=where)
            except SpecError as exc:
                raise exc.located(file=spec.file) from None
            if e.shape == ():
                exprs.append(e)
            elif e.shape[1] == 1:
                exprs += [parse_expression(f"({e.text})[{j}]", shapes, field=where)
                          for j in range(e.shape[0])]
            else:
                raise SpecError("expected scalar or vector expressions", file=spec.file,
                                field=where)
        out["measurement"] = tuple(exprs)
    if "reduced" in block:
        if block["reduced"] not in OBSERVERS:
            raise SpecError(f"unknown reduced observer {block['reduced']!r} (known: "
                            f"{', '.join(OBSERVERS)})", file=spec.file, field="observer.reduced")
        out["reduced"] = block["reduced"]
    if "fiber_poles" in block:
        poles = block["fiber_poles"]
        if not isinstance(poles, (list, tuple)) or not poles:
            raise SpecError("expected a list of poles", file=spec.file,
                            field="observer.fiber_poles")
        values = tuple(constant(spec, p, f"observer.fiber_poles.{i}")
                       for i, p in enumerate(poles))
        if any(v >= 0 for v in values) or len(set(values)) != len(values):
            raise SpecError("poles must be negative and distinct (1/time units)",
                            file=spec.file, field="observer.fiber_poles")
        out["fiber_poles"] = values
    if "fiber_process_std" in block:
        v = constant(spec, block["fiber_process_std"], "observer.fiber_process_std")
        if v <= 0:
            raise SpecError("must be positive", file=spec.file, field="observer.fiber_process_std")
        out["fiber_process_std"] = v
    return ObserverOptions(**out)
