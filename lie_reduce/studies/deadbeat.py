"""The study of Figure 4.1: the dead-beat R(0) error against measurement noise, per insertion.

``lie-reduce simulate derivations/needle_observer.yaml --study deadbeat [--runs N] [--save F]``

For each insertion distance (one curve) and each noise bound (log-spaced), ``runs`` Monte
Carlo runs: a random true R(0) (uniform on SO(3), Shoemake's method), the needle stepped by the
spec's system with the spin ``rotation_deg`` per sample held, the N + 1 tip positions plus
uniform noise in each coordinate (the counter-based noise of the campaigns), the dead-beat
estimate of :mod:`~lie_reduce.observers.deadbeat`, and the geodesic angle to the truth. The
mean over the runs is reported in degrees. Entry fields (``study: deadbeat:``)::

    noise_mm: [0.01, 10]     # range of the noise bound, log-spaced
    noise_levels: 13
    insertion: [1/(4*kappa), ..., 2/kappa]   # mm, rounded to whole samples
    rotation_deg: 2          # spin per sample
    runs: 200                # Monte Carlo runs per point (--runs overrides)
    method: projected        # or constrained (least squares on SO(3) itself)
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from lie_reduce.errors import SpecError, reject_unknown
from lie_reduce.observers.deadbeat import (cumulative, estimate_initial_rotation,
                                           geodesic_angle, translations)
from lie_reduce.observers.system import SampledSystem, counter_uniform
from lie_reduce.spec import constant
from lie_reduce.studies.observer_figures import figure_4_1

__all__ = ["DeadbeatResult", "run_deadbeat", "random_rotations"]

FIELDS = ("kind", "noise_mm", "noise_levels", "insertion", "rotation_deg", "runs", "method")


@dataclass
class DeadbeatResult:
    noise_mm: list
    insertion_mm: list
    error_deg: list                 # [insertion][noise], mean over runs
    runs: int
    seed: int
    wall_s: float
    saved: list = field(default_factory=list)
    spread_deg: list = field(default_factory=list)   # std over runs, same shape
    method: str = "projected"

    def to_json(self) -> dict:
        out = {"study": "deadbeat", "noise_mm": self.noise_mm, "insertion_mm": self.insertion_mm,
               "error_deg": self.error_deg, "error_std_deg": self.spread_deg,
               "runs": self.runs, "seed": self.seed, "method": self.method,
               "wall_s": self.wall_s}
        if self.saved:
            out["saved"] = self.saved
        return out

    def error_at(self, noise: float, insertion: float) -> float:
        i = int(np.argmin(np.abs(np.array(self.insertion_mm) - insertion)))
        j = int(np.argmin(np.abs(np.log(self.noise_mm) - np.log(noise))))
        return self.error_deg[i][j]

    def summary(self) -> str:
        last = self.insertion_mm[-1]
        return (f"deadbeat: {len(self.insertion_mm)} insertions x {len(self.noise_mm)} noise "
                f"levels x {self.runs} runs; mean R(0) error at +-1 mm over {last:g} mm: "
                f"{self.error_at(1.0, last):.4g} deg; at +-{self.noise_mm[-1]:g} mm over "
                f"{self.insertion_mm[0]:g} mm: {self.error_deg[0][-1]:.4g} deg "
                f"({self.wall_s:.2f} s)")


def random_rotations(seed: int, count: int) -> np.ndarray:
    """``count`` rotations uniform on SO(3) from the counter-based draws (Shoemake)."""
    u = (counter_uniform(seed, np.arange(count), 3, first=10 ** 9) + 1) / 2
    a, b, c = u[:, 0], 2 * np.pi * u[:, 1], 2 * np.pi * u[:, 2]
    qx, qy = np.sqrt(1 - a) * np.sin(b), np.sqrt(1 - a) * np.cos(b)
    qz, qw = np.sqrt(a) * np.sin(c), np.sqrt(a) * np.cos(c)
    return Rotation.from_quat(np.stack([qx, qy, qz, qw], axis=1)).as_matrix()


def _settings(spec, entry):
    entry = dict(entry or {})
    reject_unknown(entry, FIELDS, file=spec.file, field="study.deadbeat")
    kappa = [p for p in spec.parameters if p == "kappa"]
    lo, hi = (constant(spec, v, "study.deadbeat.noise_mm") for v in entry.get("noise_mm",
                                                                               [0.01, 10]))
    levels = int(entry.get("noise_levels", 13))
    if not 0 < lo < hi or levels < 2:
        raise SpecError("noise_mm must be [low, high] with 0 < low < high, noise_levels >= 2",
                        file=spec.file, field="study.deadbeat.noise_mm")
    default = ["1/(4*kappa)", "1/(2*kappa)", "1/kappa", "3/(2*kappa)", "2/kappa"] if kappa \
        else [10, 50, 100]
    insertion = [constant(spec, v, f"study.deadbeat.insertion.{i}")
                 for i, v in enumerate(entry.get("insertion", default))]
    rotation = np.radians(constant(spec, entry.get("rotation_deg", 2), "study.deadbeat."
                                   "rotation_deg"))
    runs = int(entry.get("runs", 200))
    method = entry.get("method", "projected")
    if method not in ("projected", "constrained"):
        raise SpecError(f"unknown method {method!r} (projected, constrained)", file=spec.file,
                        field="study.deadbeat.method")
    return np.logspace(np.log10(lo), np.log10(hi), levels), insertion, rotation, runs, method


def run_deadbeat(spec, name, entry, *, runs=None, seed=0, progress=None, save=None):
    """The registered runner of study kind ``deadbeat``."""
    t0 = time.perf_counter()
    noises, insertion, rotation, default_runs, method = _settings(spec, entry)
    runs = int(runs or default_runs)
    system = SampledSystem.from_spec(spec)
    if len(system.inputs) != 1:
        raise SpecError("the dead-beat study spins the one non-insertion input; this system "
                        f"has {', '.join(system.inputs) or 'none'}", file=spec.file,
                        field="system.inputs")
    n = spec.group.space_dim
    samples = [max(1, int(round(d / system.step))) for d in insertion]
    U = system.increment([rotation / system.step])     # the spin rate that turns `rotation`
    Ubar = cumulative([U] * max(samples))
    Q_all = translations(Ubar)
    R0 = random_rotations(seed, runs)
    p0 = np.zeros(n)
    # positions of every run: p(k) = p0 + R0 q(k), q(0) = 0
    clean = p0 + np.einsum("rij,jk->rki", R0, np.column_stack([np.zeros(n), Q_all]))
    total = len(samples) * len(noises)
    errors, spreads, done = [], [], 0
    unit = counter_uniform(seed, np.arange(runs), n * (max(samples) + 1)).reshape(
        runs, max(samples) + 1, n)
    for N in samples:
        row, srow = [], []
        for amp in noises:
            e = np.empty(runs)
            for r in range(runs):
                p = clean[r, :N + 1] + amp * unit[r, :N + 1]
                R = estimate_initial_rotation((p[1:] - p[0]).T, Q_all[:, :N],
                                              method=method)
                e[r] = geodesic_angle(R0[r], R)
            row.append(float(np.degrees(e.mean())))
            srow.append(float(np.degrees(e.std())))
            done += 1
            if progress is not None:
                progress(done, total)
        errors.append(row)
        spreads.append(srow)
    result = DeadbeatResult([float(v) for v in noises], [N * system.step for N in samples],
                            errors, runs, seed, time.perf_counter() - t0, spread_deg=spreads,
                            method=method)
    if save is not None:
        result.saved = _save(result, save)
    return result


def _save(result: DeadbeatResult, save) -> list:
    """The figure at ``save`` (.png/.pdf/.svg), or the data there (.npz) and the figure beside."""
    path = Path(save)
    written = []
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        np.savez_compressed(path, noise_mm=result.noise_mm, insertion_mm=result.insertion_mm,
                            error_deg=result.error_deg, error_std_deg=result.spread_deg)
        written.append(str(path))
        path = path.with_suffix(".png")
    figure_4_1(result, path)
    written.append(str(path))
    return written
