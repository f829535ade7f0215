"""The ``kbvs`` study kind: a set of servo trials, run by ``lie-reduce simulate``.

``study:`` entry (all optional)::

    study:
      trials: {kind: kbvs, kernels: default, trials: 10}
      thesis: {kind: kbvs, kernels: thesis}
      literal: {kind: kbvs, kernels: thesis, jacobian: infinite}

``kernels`` names a kernel set of ``kbvs.kernel_sets``; ``trials`` the number of random starts
(``--runs`` overrides it); ``jacobian: infinite`` drops the flux through the image border
from the Jacobians, as (6.4) and (6.7) are written; the seed (``--seed``) fixes the starts and the pixel noise. With
``--save F.npz`` the trajectories are written there and the figure of the Lyapunov functions
and errors against time (as Figures 6.3 to 6.11) next to it as ``F.png``. The result's
``figures()`` draws the thesis's figures for a report (:mod:`lie_reduce.studies.kbvs_figures`).

Example
-------
>>> from lie_reduce.studies.kbvs import summarise
>>> summarise([1.0, 3.0])
{'mean': 2.0, 'std': 1.0}
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from lie_reduce.errors import SpecError, reject_unknown
from lie_reduce.kbvs.experiment import Servo, jacobian_mode, read_experiment, start_pose
from lie_reduce.studies.kbvs_figures import (convergence_figure, extreme_trials,
                                             final_error_figure, image_figure, plot_trials)

__all__ = ["run", "KbvsResult", "summarise"]

STUDY_FIELDS = ("kind", "kernels", "trials", "jacobian")


def summarise(values) -> dict:
    """``{"mean", "std"}`` of ``values`` (population std, as the thesis's figures)."""
    values = np.asarray(values, dtype=float)
    return {"mean": float(values.mean()), "std": float(values.std())}


@dataclass
class KbvsResult:
    """The trials of one experiment with one kernel set."""

    experiment: str
    kernels: str
    seed: int
    trajectories: list
    success: dict
    thesis: dict
    wall_s: float
    term_names: list = field(default_factory=list)
    saved: dict = field(default_factory=dict)
    study: str = ""
    # goal, initial and final frame of the trial that started farthest (float32 images)
    images: dict = field(default_factory=dict)
    image_trial: int | None = None

    def converged_flags(self) -> list:
        """Per trial: the stopping rule fired and the final error is within ``success``."""
        flags = []
        for t in self.trajectories:
            ok = t.stopped
            if "position_cm" in self.success:
                ok = ok and t.position_cm[-1] <= float(self.success["position_cm"])
            if "roll_deg" in self.success:
                ok = ok and t.roll_deg[-1] <= float(self.success["roll_deg"])
            flags.append(bool(ok))
        return flags

    def to_json(self) -> dict:
        flags = self.converged_flags()
        rows = [{"trial": i, "frames": t.frames, "stopped": bool(t.stopped), "converged": ok,
                 "initial_position_cm": float(t.position_cm[0]),
                 "initial_roll_deg": float(t.roll_deg[0]),
                 "final_position_cm": float(t.position_cm[-1]),
                 "final_roll_deg": float(t.roll_deg[-1])}
                for i, (t, ok) in enumerate(zip(self.trajectories, flags))]

        def errors(which):
            return {kind: summarise([t.__dict__[kind][which] for t in self.trajectories])
                    for kind in ("position_cm", "roll_deg")}
        return {"experiment": self.experiment, "kernels": self.kernels, "seed": self.seed,
                "trials": len(self.trajectories), "converged": int(sum(flags)),
                "initial_error": errors(0), "final_error": errors(-1),
                "frames": summarise([t.frames for t in self.trajectories]),
                "success": dict(self.success), "thesis": dict(self.thesis),
                "wall_s": self.wall_s, "saved": dict(self.saved), "rows": rows}

    def figures(self) -> list:
        """``[(caption, matplotlib figure)]`` for the report: the two extreme trials' Lyapunov
        functions and errors over the frames (as Figures 6.3, 6.5, 6.7, 6.9, 6.11), every
        trial's final error beside the thesis's, and the goal and difference images of the
        trial that started farthest (as Figures 6.2, 6.4, 6.6, 6.8, 6.10)."""
        if not self.trajectories:
            return []
        doc = self.to_json()
        name = f"Study {self.study or self.kernels} ({self.kernels} kernels)"
        shown = extreme_trials(self.trajectories)

        def start(i):
            t = self.trajectories[i]
            parts = [f"{t.position_cm[0]:.2f} cm"] if t.position_cm[0] > 0 else []
            parts += [f"{t.roll_deg[0]:.2f} deg"] if t.roll_deg[0] > 0 else []
            return f"trial {i} from {' and '.join(parts) or 'the goal'}"
        which = " (solid) and ".join(start(i) for i in shown) + (" (dashed)" if len(shown) > 1
                                                                 else "")
        out = [(f"{name}: Lyapunov function of each controller term (left) and the errors of "
                f"its DOFs relative to the goal (right) against the frames, for {which}, the "
                f"farthest and the nearest start of {doc['trials']} (as the thesis's Figures "
                f"6.3, 6.5, 6.7, 6.9, 6.11)", convergence_figure(self)),
               (f"{name}: every trial's initial and final error ({doc['converged']} of "
                f"{doc['trials']} converged), with the thesis's mean (dashed) and mean +- "
                f"standard deviation (band) where it states them", final_error_figure(self))]
        if self.images:
            out.append((f"{name}: the goal image, and the goal minus the first and minus the "
                        f"last frame of {start(self.image_trial)}, on one colour scale (as the "
                        f"thesis's Figures 6.2, 6.4, 6.6, 6.8, 6.10)", image_figure(self.images)))
        return out

    def summary(self) -> str:
        doc = self.to_json()
        f, i = doc["final_error"], doc["initial_error"]
        return (f"{self.experiment} [{self.kernels}]: {doc['converged']}/{doc['trials']} "
                f"converged; position {i['position_cm']['mean']:.2f} -> "
                f"{f['position_cm']['mean']:.3f} +- {f['position_cm']['std']:.3f} cm, roll "
                f"{i['roll_deg']['mean']:.2f} -> {f['roll_deg']['mean']:.3f} +- "
                f"{f['roll_deg']['std']:.3f} deg; {doc['frames']['mean']:.0f} frames on "
                f"average, {self.wall_s:.1f} s")


def run(spec, name, entry, *, runs=None, seed=0, progress=None, save=None) -> KbvsResult:
    """Run the study ``name`` (entry ``entry``) of a spec with a ``kbvs:`` block."""
    entry = dict(entry or {})
    reject_unknown(entry, STUDY_FIELDS, file=spec.file, field=f"study.{name}")
    if "kbvs" not in spec.blocks:
        raise SpecError("a kbvs study needs a 'kbvs:' block (camera, scene, kernels, ...)",
                        file=spec.file, field="kbvs")
    try:
        experiment = read_experiment(spec.blocks["kbvs"], spec.parameters)
        if "jacobian" in entry:
            experiment = replace(experiment, jacobian=jacobian_mode(entry["jacobian"]))
        kernel_set = str(entry.get("kernels", "default"))
        trials = int(runs if runs is not None else entry.get("trials", 10))
        started = time.perf_counter()
        servo = Servo(experiment, kernel_set, seed=seed)
    except ValueError as exc:
        raise SpecError(str(exc), file=spec.file, field="kbvs") from None
    rng = np.random.default_rng(seed)
    starts = [start_pose(experiment, rng) for _ in range(trials)]
    trajectories = []
    for i, g0 in enumerate(starts):
        trajectories.append(servo.run(g0, np.random.default_rng([seed, i])))
        if progress is not None:
            progress(i + 1, trials)
    result = KbvsResult(spec.name, kernel_set, seed, trajectories, experiment.success,
                        experiment.thesis, time.perf_counter() - started,
                        term_names=[" + ".join(t.kernels) + " -> " + ",".join(t.dofs)
                                    for t in servo.terms], study=name)
    if trajectories:
        result.image_trial = extreme_trials(trajectories)[0]
        result.images = _images(servo, trajectories[result.image_trial], seed,
                                result.image_trial)
    if save is not None:
        result.saved = _save(result, Path(save))
    return result


def _images(servo: Servo, trajectory, seed: int, index: int) -> dict:
    """The goal image and the trial's first and last frames (the first with the trial's own
    pixel noise); empty when the last pose no longer sees the scene."""
    if trajectory.start is None or trajectory.end is None:
        return {}
    try:
        first = servo.frame(trajectory.start, np.random.default_rng([seed, index]))
        last = servo.frame(trajectory.end, np.random.default_rng([seed, index, 1]))
    except ValueError:           # the camera left the scene: no final image to show
        return {}
    return {"goal": servo.goal_image.astype(np.float32), "initial": first.astype(np.float32),
            "final": last.astype(np.float32)}


def _save(result: KbvsResult, path: Path) -> dict:
    arrays = {f"{k}_image": v for k, v in result.images.items()}
    for i, t in enumerate(result.trajectories):
        arrays[f"trial{i}_position_cm"] = t.position_cm
        arrays[f"trial{i}_roll_deg"] = t.roll_deg
        arrays[f"trial{i}_lyapunov"] = t.lyapunov
        arrays[f"trial{i}_dof_error"] = t.dof_error
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrays)
    figure = path.with_suffix(".png")
    plot_trials(result, figure)
    return {"npz": str(path), "figure": str(figure)}
