"""The studies of Figures 4.3 and 4.4: the coupled observer in the loop, six estimation errors.

``lie-reduce simulate derivations/needle_observer.yaml --study figure4_3`` (no noise) or
``--study figure4_4`` (uniform noise, several seeds), ``--save F.png`` for the figure. The
needle starts at the chart coordinates ``start`` (angles in degrees), is stepped exactly by
the group exponential of the spec's system with the controller's input held per sample, its
measured entries (the tip position) get uniform noise (counter-based, per seed), and the
observer is seeded from the first measurement plus ``seed_offset``. The errors are estimate
minus truth in chart coordinates (angles wrapped to (-pi, pi]); the true coordinates are found
from the true pose by Newton's method on the chart map, started at the previous sample's.

Kind ``generated`` (study ``observer_loop``) runs the generated C observer-controller
(:mod:`lie_reduce.codegen.observer`) and the Python reference side by side on the same
noise, each in its own closed loop, and reports the largest differences of the inputs and
of the pose estimates.

Entry fields: ``start``, ``seed_offset``, ``length`` (mm, an expression), ``noise`` (mm),
``seeds``, ``window`` (mm at the end for the steady-state statistics, default 1/kappa or a
quarter of the length).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import casadi
import numpy as np

from lie_reduce.bridge import numeric_function
from lie_reduce.codegen.observer import compiled_observer
from lie_reduce.errors import SpecError, reject_unknown
from lie_reduce.observers.coupled import coupled_observer
from lie_reduce.observers.system import SampledSystem, counter_uniform
from lie_reduce.simulation.plant import pose_vector
from lie_reduce.spec import constant
from lie_reduce.studies.observer_figures import figure_asymptotic

__all__ = ["AsymptoticResult", "run_asymptotic", "run_generated", "closed_loop",
           "ChartInverse", "SETTLE_TOLERANCE"]

FIELDS = ("kind", "start", "seed_offset", "length", "noise", "seeds", "window")
#: error below which a coordinate counts as converged in the no-noise study (mm, rad)
SETTLE_TOLERANCE = 1e-6


class ChartInverse:
    """Chart coordinates of a pose (12 numbers) by Newton's method from a nearby guess."""

    def __init__(self, observer):
        q = casadi.SX.sym("q", len(observer.immersion.coordinates))
        pose = observer.chart_pose(q)
        self._f = casadi.Function("chart_newton", [q], [pose, casadi.jacobian(pose, q)])

    def __call__(self, pose, guess) -> np.ndarray:
        q = np.array(guess, dtype=float)
        pose = np.asarray(pose, dtype=float).ravel()
        for _ in range(20):
            g, J = (np.asarray(v, dtype=float) for v in self._f(q))
            dq = np.linalg.solve(J.T @ J, J.T @ (pose - g.ravel()))   # J has full rank
            q += dq
            if np.max(np.abs(dq)) < 1e-12:   # quadratic: the next step would be ~1e-24
                break
        return q


def _settings(spec, name, entry, observer):
    entry = dict(entry or {})
    where = f"study.{name}"
    reject_unknown(entry, FIELDS, file=spec.file, field=where)
    coords = observer.immersion.coordinates
    angular = spec.chart.angular()
    start = [constant(spec, v, f"{where}.start.{i}") for i, v in
             enumerate(entry.get("start", [0] * len(coords)))]
    if len(start) != len(coords):
        raise SpecError(f"start needs {len(coords)} values ({', '.join(coords)}; angles in "
                        f"degrees), got {len(start)}", file=spec.file, field=f"{where}.start")
    start = np.array([np.radians(v) if a else v for v, a in zip(start, angular)])
    offset = np.array([constant(spec, v, f"{where}.seed_offset.{i}") for i, v in
                       enumerate(entry.get("seed_offset", [0] * observer.n_meas))])
    if offset.size != observer.n_meas:
        raise SpecError(f"seed_offset needs {observer.n_meas} values (one per measured entry)",
                        file=spec.file, field=f"{where}.seed_offset")
    default_length = "2/kappa" if "kappa" in spec.parameters else 200
    length_mm = constant(spec, entry.get("length", default_length), f"{where}.length")
    length = max(1, int(round(length_mm / observer.step_size)))
    noise = constant(spec, entry.get("noise", 0), f"{where}.noise")
    if noise < 0:
        raise SpecError("noise must be >= 0", file=spec.file, field=f"{where}.noise")
    seeds = int(entry.get("seeds", 1))
    default_window = "1/kappa" if "kappa" in spec.parameters else length_mm / 4
    window = constant(spec, entry.get("window", default_window), f"{where}.window")
    window = min(length, max(1, int(round(window / observer.step_size))))
    return start, offset, length, noise, seeds, window, angular


def closed_loop(controller, system, chart, g0_pose, q0, offset, length, noise, seed, run,
                measured, coordinates=None):
    """One insertion with ``controller`` (init/step API on the measurement vector).

    Returns (truth (length + 1, n), estimate poses (length + 1, 12; only without
    ``coordinates``), inputs (length,), estimated coordinates (with ``coordinates``, a
    function of the memory) or None, flags). Measurement k is taken at sample k; the observer
    is stepped with it and its input held until sample k + 1.
    """
    n_meas = len(offset)
    eta = counter_uniform(seed, [run], n_meas * (length + 1), noise)[0].reshape(length + 1,
                                                                                n_meas)
    g = np.eye(4)
    pose = np.asarray(g0_pose, dtype=float).ravel()
    g[:3, :3], g[:3, 3] = pose[:9].reshape(3, 3), pose[9:12]
    truth = np.empty((length + 1, len(q0)))
    poses = np.empty((length + 1, 12))
    est = np.empty((length + 1, len(q0))) if coordinates is not None else None
    inputs = np.empty(length)
    q, flags = np.array(q0, dtype=float), 0
    for k in range(length + 1):
        vec = pose_vector(g)
        guess = q if k < 2 else 2 * truth[k - 1] - truth[k - 2]    # extrapolated: fewer steps
        q = chart(vec, guess)
        truth[k] = q
        y = measured(q) + eta[k]
        if k == 0:
            memory = controller.init(y + offset)
        memory, u, code = controller.step(memory, y)
        flags |= int(code != 0)
        if est is not None:
            est[k] = coordinates(memory)
        else:
            poses[k] = controller.pose(memory)
        if k < length:
            inputs[k] = u
            g = g @ system.increment([u])
    return truth, poses, inputs, est, flags


@dataclass
class AsymptoticResult:
    study: str
    coordinates: tuple
    reduced: tuple
    angular: tuple
    noise: float
    step: float
    seeds: int
    errors: np.ndarray              # (seeds, samples, coordinates)
    window: int
    wall_s: float
    flags: int
    saved: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    def settle_mm(self, tol: float = SETTLE_TOLERANCE) -> list:
        """Per coordinate, the insertion after which |error| < tol in every seed (None: never)."""
        out = []
        for i in range(len(self.coordinates)):
            bad = np.flatnonzero(np.any(np.abs(self.errors[:, :, i]) >= tol, axis=0))
            k = 0 if bad.size == 0 else bad[-1] + 1
            out.append(None if k >= self.errors.shape[1] else float(k * self.step))
        return out

    def to_json(self) -> dict:
        e = self.errors
        tail = e[:, -self.window:, :]
        units = ["rad" if a else "mm" for a in self.angular]
        out = {"study": self.study, "coordinates": list(self.coordinates), "units": units,
               "noise_mm": self.noise, "seeds": self.seeds,
               "length_mm": (e.shape[1] - 1) * self.step,
               "initial_error": e[0, 0].tolist(),
               "final_abs_error_max": np.abs(e[:, -1]).max(axis=0).tolist(),
               "max_abs_error": np.abs(e).max(axis=(0, 1)).tolist(),
               "steady_state": {"window_mm": self.window * self.step,
                                "mean": tail.mean(axis=(0, 1)).tolist(),
                                "std": tail.std(axis=(0, 1)).tolist(),
                                "max_abs": np.abs(tail).max(axis=(0, 1)).tolist()},
               "settle_mm": self.settle_mm(), "settle_tolerance": SETTLE_TOLERANCE,
               "all_below_tolerance_at_end": bool(np.all(np.abs(e[:, -1]) < SETTLE_TOLERANCE)),
               "bounded": bool(np.all(np.isfinite(e))), "controller_codes": self.flags,
               "wall_s": self.wall_s}
        out.update(self.extra)
        if self.saved:
            out["saved"] = self.saved
        return out

    def summary(self) -> str:
        doc = self.to_json()
        ss = doc["steady_state"]
        parts = [f"{c} {s:.3g} {u}" for c, s, u in zip(self.coordinates, ss["std"],
                                                        doc["units"])]
        head = (f"{self.study}: {self.seeds} seed(s), noise +-{self.noise:g} mm, "
                f"{doc['length_mm']:g} mm; final |error| max "
                f"{max(doc['final_abs_error_max']):.3g}; steady-state std (last "
                f"{ss['window_mm']:g} mm): " + ", ".join(parts))
        extra = "".join(f"; {k} {v:.3g}" for k, v in self.extra.items()
                        if isinstance(v, float))
        return head + extra + f" ({self.wall_s:.2f} s)"


def _wrap(err, angular):
    err = np.array(err, dtype=float)
    idx = np.array(angular)
    err[..., idx] = (err[..., idx] + np.pi) % (2 * np.pi) - np.pi
    return err


def _prepare(spec, name, entry):
    obs = coupled_observer(spec)
    settings = _settings(spec, name, entry, obs)
    system = SampledSystem.from_spec(spec, obs.step_size)
    chart = ChartInverse(obs)
    measured_np = numeric_function(list(obs.immersion.measurement), list(spec.chart.symbols()),
                                   obs.design.values)
    return obs, settings, system, chart, (lambda q: np.asarray(measured_np(*q), dtype=float))


def _save(result, save):
    path = Path(save)
    written = []
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        np.savez_compressed(path, errors=result.errors, coordinates=list(result.coordinates))
        written.append(str(path))
        path = path.with_suffix(".png")
    figure_asymptotic(result, path)
    return written + [str(path)]


def run_asymptotic(spec, name, entry, *, runs=None, seed=0, progress=None, save=None):
    """The registered runner of kind ``asymptotic`` (Figures 4.3 and 4.4)."""
    t0 = time.perf_counter()
    obs, (start, offset, length, noise, seeds, window, angular), system, chart, measured = \
        _prepare(spec, name, entry)
    seeds = int(runs or seeds)
    g0 = obs.chart_pose_np(*start)
    errors, flags = [], 0
    for s in range(seeds):
        truth, _poses, _u, est, f = closed_loop(obs, system, chart, g0, start, offset, length,
                                                noise, seed, s, measured, obs.coordinates)
        errors.append(_wrap(est - truth, angular))
        flags |= f
        if progress is not None:
            progress(s + 1, seeds)
    im = obs.immersion
    result = AsymptoticResult(name, im.coordinates, im.reduced, angular, noise, obs.step_size,
                              seeds, np.array(errors), window, time.perf_counter() - t0, flags)
    if save is not None:
        result.saved = _save(result, save)
    return result


def run_generated(spec, name, entry, *, runs=None, seed=0, progress=None, save=None):
    """Kind ``generated``: the generated C observer-controller in the loop beside Python."""
    t0 = time.perf_counter()
    obs, (start, offset, length, noise, seeds, window, angular), system, chart, measured = \
        _prepare(spec, name, entry)
    seeds = int(runs or seeds)
    compiled = compiled_observer(obs)
    g0 = obs.chart_pose_np(*start)
    errors, du, dpose, flags = [], 0.0, 0.0, 0
    for s in range(seeds):
        truth, poses_c, u_c, _e, f = closed_loop(compiled, system, chart, g0, start, offset,
                                                 length, noise, seed, s, measured)
        _t, poses_p, u_p, _e2, f2 = closed_loop(obs, system, chart, g0, start, offset,
                                                length, noise, seed, s, measured)
        du = max(du, float(np.max(np.abs(u_c - u_p))))
        dpose = max(dpose, float(np.max(np.abs(poses_c - poses_p))))
        est = np.array([chart(p, t) for p, t in zip(poses_c, truth)])
        errors.append(_wrap(est - truth, angular))
        flags |= f | f2
        if progress is not None:
            progress(s + 1, seeds)
    im = obs.immersion
    result = AsymptoticResult(name, im.coordinates, im.reduced, angular, noise, obs.step_size,
                              seeds, np.array(errors), window, time.perf_counter() - t0, flags,
                              extra={"max_input_difference": du,
                                     "max_pose_difference": dpose})
    if save is not None:
        result.saved = _save(result, save)
    return result
