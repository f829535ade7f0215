"""The ``check`` stage: a spec as the tool understood it, before any derivation.

Example
-------
>>> import lie_reduce
>>> summary = lie_reduce.check("derivations/cart_line.yaml")
>>> summary.group, summary.dimension
('SE2', 3)
"""
from __future__ import annotations

from dataclasses import dataclass

from lie_reduce.spec import TaskSpec, load_spec


def as_spec(spec) -> TaskSpec:
    """Normalise a spec argument: a ``TaskSpec``, a path, or YAML text."""
    if isinstance(spec, TaskSpec):
        return spec
    return load_spec(spec)


@dataclass(frozen=True)
class CheckSummary:
    """What :func:`check` read from a spec: plain strings and numbers, ready to print."""

    name: str
    file: str
    group: str
    dimension: int
    parameters: dict      # name -> {"value", "unit"}
    drift: list           # twist entries as text (after ``time: insertion``)
    inputs: dict          # name -> twist entries as text
    task: str             # phi(R, p) as sympy prints it
    time: str
    chart: str | None
    output: list | None
    projection: list | None
    blocks: list

    def to_dict(self) -> dict:
        return dict(self.__dict__)

    def text(self) -> str:
        """A short human-readable summary."""
        lines = [f"{self.name} ({self.file})",
                 f"  group       {self.group}, dimension {self.dimension}"]
        if self.parameters:
            params = ", ".join(f"{n} = {p['value']:g}" + (f" [{p['unit']}]" if p["unit"] else "")
                               for n, p in self.parameters.items())
            lines.append(f"  parameters  {params}")
        lines.append(f"  time        {self.time}")
        lines.append(f"  drift       [{', '.join(self.drift)}]")
        for name, twist in self.inputs.items():
            lines.append(f"  input {name:<5} [{', '.join(twist)}]")
        lines.append(f"  task        phi = {self.task}")
        if self.chart:
            lines.append(f"  chart       {self.chart}")
        if self.output:
            lines.append(f"  output      {', '.join(self.output)}")
        if self.projection:
            lines.append(f"  projection  [{', '.join(self.projection)}]")
        if self.blocks:
            lines.append(f"  blocks      {', '.join(self.blocks)} (read by later stages)")
        return "\n".join(lines)


def check(spec) -> CheckSummary:
    """Parse and validate a spec and summarise it.

    Parameters
    ----------
    spec : TaskSpec, path or YAML text

    Returns
    -------
    CheckSummary

    Raises
    ------
    SpecError
        If the spec is malformed; the message names the file, field and line.
    """
    spec = as_spec(spec)
    env = spec.environment()
    drift, inputs = spec.effective_system()
    if spec.insertion_input:
        time = f"insertion (arc length; input '{spec.insertion_input}' = 1, rates per unit length)"
    else:
        time = "time"
    return CheckSummary(
        name=spec.name, file=spec.file, group=spec.group.name,
        dimension=spec.group.tangent_dim,
        parameters={n: {"value": p.value, "unit": p.unit} for n, p in spec.parameters.items()},
        drift=[str(e) for e in drift], inputs={n: [str(e) for e in t] for n, t in inputs.items()},
        task=str(spec.task_sympy()), time=time,
        chart=(f"{spec.chart.name} ({', '.join(spec.chart.coordinates)}; {spec.chart.domain})"
               if spec.chart else None),
        output=[str(e.to_sympy(env)) for e in spec.output] if spec.output else None,
        projection=[str(e.to_sympy(env)) for e in spec.projection] if spec.projection else None,
        blocks=sorted(spec.blocks))
