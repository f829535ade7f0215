"""Beyond the thesis (its Chapter 7 asks for these): the convergence domain per degree of
freedom, and a sweep of a kernel parameter (the kernel-width trade-off).

``study:`` entries::

    study:
      domain: {kind: kbvs_domain, kernels: default, trials: 4,
               offsets: {vx: [2, 4, 8, 12, 16], wz: [5, 10, 20, 30]}}   # cm or deg
      width: {kind: kbvs_sweep, parameter: sigma, values: [40, 55, 70, 85, 100], trials: 5,
              initial: {position_cm: [10, 1]}}

``kbvs_domain``: for each DOF and offset, ``trials`` starts displaced along that DOF only
(random sign); the success rate (the trial's ``success`` rule) against the offset.
``kbvs_sweep``: the spec's parameter ``parameter`` set to each value (kernels written over
it, e.g. a width), the same random starts for every value; success rate, frames to stop and
final error against the value. With ``--save F.npz`` the figure is written as ``F.png``.

Example
-------
>>> from lie_reduce.studies.kbvs_grids import default_offsets
>>> default_offsets(("vx", "wz"))
{'vx': [2.0, 4.0, 8.0, 12.0, 16.0], 'wz': [5.0, 10.0, 20.0, 30.0, 45.0]}
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from lie_reduce.errors import SpecError, reject_unknown
from lie_reduce.kbvs.experiment import Servo, read_experiment, start_pose
from lie_reduce.kbvs.motion import DOFS, TRANSLATIONS
from lie_reduce.plotting import pyplot
from lie_reduce.studies.kbvs import KbvsResult

__all__ = ["run_domain", "run_sweep", "default_offsets", "GridResult", "grid_figure"]


def default_offsets(dofs) -> dict:
    """Offsets tried per DOF when the study gives none: cm for translations, deg for roll."""
    return {d: ([2.0, 4.0, 8.0, 12.0, 16.0] if d in TRANSLATIONS else
                [5.0, 10.0, 20.0, 30.0, 45.0]) for d in dofs}


@dataclass
class GridResult:
    """Success rates over a grid of (label, value) cells."""

    experiment: str
    study: str
    axis: str                       # what the values are
    cells: list                     # dicts: label, value, trials, converged, frames, final
    wall_s: float
    saved: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"experiment": self.experiment, "study": self.study, "axis": self.axis,
                "cells": self.cells, "wall_s": self.wall_s, "saved": dict(self.saved)}

    def figures(self) -> list:
        """``[(caption, matplotlib figure)]`` for the report (:func:`grid_figure`)."""
        trials = sorted({c["trials"] for c in self.cells})
        return [(f"Study {self.study}: success rate, frames to stop and final position error "
                 f"against the {self.axis} ({'/'.join(map(str, trials))} trials per point; "
                 f"beyond the thesis, which asks for it in Chapter 7)", grid_figure(self))]

    def summary(self) -> str:
        parts = [f"{c['label']}={c['value']:g}: {c['converged']}/{c['trials']}"
                 for c in self.cells]
        return f"{self.experiment} {self.study} ({self.axis}): " + ", ".join(parts)


def _cell(label, value, result: KbvsResult) -> dict:
    doc = result.to_json()
    return {"label": label, "value": float(value), "trials": doc["trials"],
            "converged": doc["converged"], "success_rate": doc["converged"] / doc["trials"],
            "frames": doc["frames"], "final_error": doc["final_error"]}


def _prepare(spec, name, entry, allowed):
    entry = dict(entry or {})
    reject_unknown(entry, allowed, file=spec.file, field=f"study.{name}")
    if "kbvs" not in spec.blocks:
        raise SpecError("a kbvs study needs a 'kbvs:' block", file=spec.file, field="kbvs")
    return entry


def _trials(servo, starts, seed, offset_index, progress, done, total):
    trajectories = []
    for i, g0 in enumerate(starts):
        trajectories.append(servo.run(g0, np.random.default_rng([seed, offset_index, i])))
        if progress is not None:
            progress(done + i + 1, total)
    return trajectories


def run_domain(spec, name, entry, *, runs=None, seed=0, progress=None, save=None):
    """Success rate against the initial offset, one DOF at a time (kind ``kbvs_domain``)."""
    entry = _prepare(spec, name, entry, ("kind", "kernels", "trials", "offsets"))
    started = time.perf_counter()
    try:
        experiment = read_experiment(spec.blocks["kbvs"], spec.parameters)
        kernel_set = str(entry.get("kernels", "default"))
        servo = Servo(experiment, kernel_set, seed=seed)
    except ValueError as exc:
        raise SpecError(str(exc), file=spec.file, field="kbvs") from None
    offsets = {str(k): [float(x) for x in v]
               for k, v in dict(entry.get("offsets") or default_offsets(experiment.dofs)).items()}
    for d in offsets:
        if d not in experiment.dofs or d not in DOFS:
            raise SpecError(f"offset DOF {d!r} is not moved (kbvs.dofs: "
                            f"{', '.join(experiment.dofs)})", file=spec.file, field=f"study.{name}")
    trials = int(runs if runs is not None else entry.get("trials", 4))
    total = trials * sum(len(v) for v in offsets.values())
    rng = np.random.default_rng(seed)
    cells, done = [], 0
    for d, values in offsets.items():
        for value in values:
            one = replace(experiment, dofs=(d,), initial=(
                {"position_cm": (value, 0.0)} if d in TRANSLATIONS else
                {"roll_deg": (value, 0.0)}))
            starts = [start_pose(one, rng) for _ in range(trials)]
            trajectories = _trials(servo, starts, seed, len(cells), progress, done, total)
            done += trials
            result = KbvsResult(spec.name, kernel_set, seed, trajectories,
                                experiment.success, {}, 0.0)
            cells.append(_cell(d, value, result))
    out = GridResult(spec.name, name, "initial offset per DOF (cm; deg for wz)", cells,
                     time.perf_counter() - started)
    if save is not None:
        out.saved = _save_grid(out, Path(save))
    return out


def run_sweep(spec, name, entry, *, runs=None, seed=0, progress=None, save=None):
    """Success rate, frames and final error against a spec parameter (kind ``kbvs_sweep``)."""
    entry = _prepare(spec, name, entry, ("kind", "kernels", "trials", "parameter", "values",
                                         "initial"))
    parameter = entry.get("parameter")
    if parameter not in spec.parameters:
        raise SpecError(f"parameter {parameter!r} is not in the spec's parameters "
                        f"({', '.join(spec.parameters) or 'none'})", file=spec.file,
                        field=f"study.{name}.parameter")
    values = [float(v) for v in entry.get("values") or ()]
    if not values:
        raise SpecError("expected a list of values", file=spec.file, field=f"study.{name}.values")
    started = time.perf_counter()
    trials = int(runs if runs is not None else entry.get("trials", 5))
    kernel_set = str(entry.get("kernels", "default"))
    cells = []
    for index, value in enumerate(values):
        params = {k: p.value for k, p in spec.parameters.items()}
        params[parameter] = value
        try:
            experiment = read_experiment(spec.blocks["kbvs"], params)
            if entry.get("initial"):
                experiment = replace(experiment, initial={
                    k: tuple(float(x) for x in v) for k, v in dict(entry["initial"]).items()})
            servo = Servo(experiment, kernel_set, seed=seed)
        except ValueError as exc:
            raise SpecError(str(exc), file=spec.file, field="kbvs") from None
        rng = np.random.default_rng(seed)            # the same starts for every value
        starts = [start_pose(experiment, rng) for _ in range(trials)]
        trajectories = _trials(servo, starts, seed, 0, progress, index * trials,
                               trials * len(values))
        result = KbvsResult(spec.name, kernel_set, seed, trajectories, experiment.success,
                            {}, 0.0)
        cells.append(_cell(parameter, value, result))
    out = GridResult(spec.name, name, f"parameter {parameter}", cells,
                     time.perf_counter() - started)
    if save is not None:
        out.saved = _save_grid(out, Path(save))
    return out


def grid_figure(result: GridResult):
    """Success rate, mean frames to stop and mean final position error against the values,
    one line per DOF (domain) or one line (sweep)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4))
    for label in dict.fromkeys(c["label"] for c in result.cells):
        cells = [c for c in result.cells if c["label"] == label]
        x = np.array([c["value"] for c in cells])
        axes[0].plot(x, [c["success_rate"] for c in cells], "o-", label=label)
        axes[1].plot(x, [c["frames"]["mean"] for c in cells], "o-", label=label)
        axes[2].semilogy(x, [max(c["final_error"]["position_cm"]["mean"], 1e-6) for c in cells],
                         "o-", label=label)
    for ax, ylabel in zip(axes, ("success rate", "frames to stop (mean)",
                                 "final position error (cm, mean)")):
        ax.set_xlabel(result.axis)
        ax.set_ylabel(ylabel)
    axes[0].set_ylim(-0.05, 1.05)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def _save_grid(result: GridResult, path: Path) -> dict:
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {}
    for label in dict.fromkeys(c["label"] for c in result.cells):
        cells = [c for c in result.cells if c["label"] == label]
        arrays[f"{label}_values"] = np.array([c["value"] for c in cells])
        arrays[f"{label}_success"] = np.array([c["success_rate"] for c in cells])
        arrays[f"{label}_frames"] = np.array([c["frames"]["mean"] for c in cells])
    np.savez_compressed(path, **arrays)
    fig = grid_figure(result)
    fig.suptitle(f"{result.experiment}: {result.study}", fontsize=10)
    fig.tight_layout()
    figure = path.with_suffix(".png")
    fig.savefig(figure, dpi=110)
    pyplot().close(fig)
    return {"npz": str(path), "figure": str(figure)}
