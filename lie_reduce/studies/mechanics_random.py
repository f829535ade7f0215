"""``simulate --study NAME`` for a mechanical spec: random starts of the full dynamics.

A study entry of kind ``mechanics_random`` (see ``derivations/README.md``) draws random initial
poses, shapes and shape velocities, makes the initial velocity admissible by solving the
constraints for the group velocities, and integrates the full constrained Euler-Lagrange
equations (:mod:`~lie_reduce.mechanics.plant`, independent of the reduction) in closed loop
with the backstepping torque law (:class:`~lie_reduce.mechanics.reference.TorqueLaw`). It
reports how many runs reach the task (V below ``tolerance`` at the end), whether V decreased
along every run, and the largest constraint violation. With ``save`` the trajectories go to
an ``.npz`` file and a figure (paths and V(t)) beside it as ``.png``.

Example
-------
Skipped in the doctest run for its time (``tests/test_mechanics_loop.py`` runs the same):

>>> from lie_reduce.studies import simulate
>>> result = simulate("derivations/diffdrive_circle.yaml", study="random", runs=2, seed=1)  # doctest: +SKIP
>>> result.to_json()["converged"]  # doctest: +SKIP
2
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lie_reduce.errors import SpecError
from lie_reduce.mechanics import reduce
from lie_reduce.mechanics.plant import ConstrainedPlant, simulate_batch
from lie_reduce.mechanics.reference import TorqueLaw
from lie_reduce.plotting import pyplot

DEFAULTS = {"runs": 100, "horizon": 40.0, "position_range": 3.0, "speed_range": 10.0,
            "tolerance": 1e-3, "samples_per_second": 10.0}
CHUNK = 100                     # runs integrated together as one batch
MONOTONE_TOL = 1e-9             # V(t_next) - V(t) allowed, relative to max(1, V(0))


@dataclass
class MechanicsStudyResult:
    """What ``lie-reduce simulate ... --study NAME --json`` prints for a mechanical spec."""

    study: str
    seed: int
    options: dict
    V: np.ndarray                  # (runs, samples)
    task: np.ndarray               # phi_B at the end, per run
    constraint_violation: np.ndarray
    wall_s: float
    times: np.ndarray = field(repr=False, default=None)
    saved: str | None = None

    @property
    def converged(self) -> np.ndarray:
        return self.V[:, -1] < self.options["tolerance"]

    @property
    def V_increase(self) -> np.ndarray:
        """Largest V(t_next) - V(t) along each run (<= 0 when V never rose)."""
        return np.max(np.diff(self.V, axis=1), axis=1)

    @property
    def monotone(self) -> np.ndarray:
        return self.V_increase <= MONOTONE_TOL * np.maximum(1.0, self.V[:, 0])

    def to_json(self) -> dict:
        runs = len(self.V)
        return {"study": self.study, "kind": "mechanics_random", "seed": self.seed,
                "runs": runs, "converged": int(self.converged.sum()),
                "converged_fraction": float(self.converged.mean()) if runs else 0.0,
                "V_monotone": int(self.monotone.sum()),
                "max_V_increase": float(self.V_increase.max()),
                "max_V_initial": float(self.V[:, 0].max()),
                "max_V_final": float(self.V[:, -1].max()),
                "max_task_final": float(self.task.max()),
                "max_constraint_violation": float(self.constraint_violation.max()),
                "options": dict(self.options), "wall_s": self.wall_s, "saved": self.saved}

    def summary(self) -> str:
        d = self.to_json()
        return (f"{d['study']}: {d['runs']} runs of the full constrained dynamics, converged "
                f"{d['converged']} ({d['converged_fraction']:.4f}), V non-increasing on "
                f"{d['V_monotone']} (largest rise {d['max_V_increase']:.2e}), final V <= "
                f"{d['max_V_final']:.2e}, constraints kept to {d['max_constraint_violation']:.1e}"
                f", {d['wall_s']:.1f} s")


def _options(spec, name, entry, runs) -> dict:
    out = dict(DEFAULTS)
    for key, value in (entry or {}).items():
        if key == "kind":
            continue
        if key not in DEFAULTS:
            raise SpecError(f"unknown field '{key}' (known: kind, {', '.join(DEFAULTS)})",
                            file=spec.file, field=f"study.{name}.{key}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise SpecError(f"expected a number, got {value!r}", file=spec.file,
                            field=f"study.{name}.{key}") from None
        if not np.isfinite(number) or number <= 0:
            raise SpecError(f"expected a positive number, got {value!r}", file=spec.file,
                            field=f"study.{name}.{key}")
        out[key] = number
    out["runs"] = int(runs if runs is not None else out["runs"])
    return out


def initial_conditions(plant, options, rng):
    """Random chart coordinates (translations within +-position_range, angles within +-pi),
    shapes within +-pi, shape velocities within +-speed_range; admissible velocities."""
    n = options["runs"]
    translations = {"x", "y", "z"}
    cols = []
    for name in plant.coordinates[:plant.n_group]:
        bound = options["position_range"] if name in translations else np.pi
        cols.append(rng.uniform(-bound, bound, n))
    cols += [rng.uniform(-np.pi, np.pi, n) for _ in range(plant.n_shape)]
    q0 = np.column_stack(cols)
    speeds = rng.uniform(-options["speed_range"], options["speed_range"], (n, plant.n_shape))
    return q0, plant.admissible_velocity(q0, speeds)


def run(spec, name, entry, *, runs=None, seed=0, progress=None, save=None, reduction=None):
    """The ``mechanics_random`` study runner (registered in ``studies.registry``).

    ``reduction`` is ``lie_reduce.reduce(spec)`` if already computed. ``progress(done, total)``
    is called as the integration advances (runs done, counted in proportion to time reached).
    """
    options = _options(spec, name, entry, runs)
    t0 = time.perf_counter()
    reduction = reduction or reduce(spec)
    law = TorqueLaw(reduction)
    plant = ConstrainedPlant(spec)
    rng = np.random.default_rng(seed)
    q0, qdot0 = initial_conditions(plant, options, rng)
    samples = max(2, int(round(options["horizon"] * options["samples_per_second"])) + 1)
    times = np.linspace(0.0, options["horizon"], samples)
    n = options["runs"]
    V = np.zeros((n, samples))
    task = np.zeros(n)
    violation = np.zeros(n)
    q_all, qdot_all = np.zeros((n, samples, plant.n_q)), np.zeros((n, samples, plant.n_q))
    for start in range(0, n, CHUNK):
        idx = slice(start, min(n, start + CHUNK))
        size = min(n, start + CHUNK) - start
        reached = [0]

        def on_time(t, start=start, size=size, reached=reached):
            done = start + int(size * min(t, times[-1]) / times[-1])
            if progress is not None and done > reached[0]:
                reached[0] = done
                progress(done, n)
        q, qdot = simulate_batch(plant, law, q0[idx], qdot0[idx], times, on_time=on_time)
        q_all[idx], qdot_all[idx] = q, qdot
        for j in range(samples):
            meas = plant.measurement(q[:, j], qdot[:, j])
            V[idx, j] = law.lyapunov(meas)
            violation[idx] = np.maximum(violation[idx],
                                        plant.constraint_violation(q[:, j], qdot[:, j]))
        task[idx] = law.task(plant.measurement(q[:, -1], qdot[:, -1]))
    if progress is not None:
        progress(n, n)
    result = MechanicsStudyResult(name, seed, options, V, task, violation,
                                  time.perf_counter() - t0, times)
    if save is not None:
        np.savez_compressed(save, t=times, q=q_all, qdot=qdot_all, V=V,
                            coordinates=np.array(plant.coordinates), seed=seed, study=name)
        _plot(Path(save).with_suffix(".png"), times, q_all, V, plant, result)
        result.saved = str(save)
    return result


def _plot(path, times, q, V, plant, result) -> None:
    """Paths in the first two chart coordinates and V(t) on a log scale, all runs."""
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 5))
    for i in range(len(q)):
        ax1.plot(q[i, :, 0], q[i, :, 1], lw=0.6, color="C0" if result.converged[i] else "C3")
        ax2.semilogy(times, np.maximum(V[i], 1e-16), lw=0.6, color="C0")
    ax1.set_xlabel(plant.coordinates[0])
    ax1.set_ylabel(plant.coordinates[1])
    ax1.set_aspect("equal")
    ax1.set_title(f"{len(q)} runs, {int(result.converged.sum())} converged")
    ax2.set_xlabel("t")
    ax2.set_ylabel("V = phi_B + |nu - phi_kin|^2 / 2")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
