"""Studies ``integrated`` and ``open_loop``: reaching a target around obstacles (thesis 4.5).

``lie-reduce simulate derivations/needle_obstacles.yaml --study integrated`` runs, per run, the
loop of thesis Figure 3.3: the tip tracker (noise on x, y and z), the generated coupled
observer-controller (compiled C through ctypes) every sample with the bevel flip of the
spec's ``flip:`` block, the rotary stage with its torsional lag and the dead-beat torsion
compensator (:mod:`~lie_reduce.simulation.flip_loop`), and the planner
(:func:`lie_reduce.planning.plan`) every ``planner.replan_every`` mm from the estimate's
(y, z, alpha) and the current bevel. Between planner calls the loop follows the last plan's
arcs (a flip at each change of bevel along it).

Stop rule: each plan ends where its nominal path comes closest to the target's centre; the
insertion stops at the end of the last plan made (a plan from inside the target changes
nothing), or at ``planner.max_length``. The run is then judged on the TRUE tip: reached =
inside the target at the end, the target being the ball of the circle's radius about its
centre in the plane (inside the circle in (y, z) and within the radius of it in 3-D: a tip far
out of the plane has missed it); collided = the true (y, z) path entered an obstacle (a prism
across the plane) or left the workspace at any sample.

``open_loop``: the initial plan from the nominal start, executed with no planner after it and
no planar control (u = 0; the flips at the planned distances, with the same compensator).

Randomness per run (``seed``, run index; reproducible): the tracker noise (counter-based, the
campaign's), the start's out-of-plane error (uniform +- ``start_error``: x mm, pitch and roll
in degrees) and the plant's curvature ``kappa (1 + U(-kappa_spread, kappa_spread))``.

Entry fields: ``kind``, ``runs``, ``start_error`` {x, pitch_deg, roll_deg}, ``kappa_spread``,
``hardware`` (overrides of ``hardware:``), ``method`` (the planner's, default the scenario's),
``plotted_runs`` (runs drawn in the saved figure, default 5).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from lie_reduce.check import as_spec
from lie_reduce.codegen.observer import compiled_observer
from lie_reduce.errors import SpecError, reject_unknown
from lie_reduce.observers.coupled import coupled_observer
from lie_reduce.observers.flip import measurement_function, read_flip
from lie_reduce.observers.system import SampledSystem
from lie_reduce.planning import PlanError, plan, read_scenario
from lie_reduce.planning.geometry import LENGTH_SLACK
from lie_reduce.planning.plots import plot_plan, save_plan_figure
from lie_reduce.plotting import pyplot
from lie_reduce.simulation.flip_loop import flip_angle, insert
from lie_reduce.simulation.hardware import read_hardware
from lie_reduce.simulation.torsion import TorsionCompensator
from lie_reduce.spec import constant
from lie_reduce.studies.asymptotic import ChartInverse

__all__ = ["IntegratedResult", "run_integrated", "run_open_loop", "FIELDS"]

FIELDS = ("kind", "runs", "start_error", "kappa_spread", "hardware", "method", "plotted_runs",
          "compensation")
COMPENSATION = ("full", "flips")
START_FIELDS = ("x", "pitch_deg", "roll_deg")


@dataclass
class IntegratedResult:
    """The runs of one study: counts for ``to_json`` and the paths for ``--save``."""

    study: str
    kind: str
    method: str
    seed: int
    reached: np.ndarray               # bool per run
    collided: np.ndarray
    final_distance: np.ndarray        # mm, true tip to the target's centre at the end
    flips: np.ndarray                 # flips per run
    lengths: np.ndarray               # mm inserted per run
    plan_failures: np.ndarray         # planner calls that raised PlanError, per run
    reduced_clearance: np.ndarray     # plans found only with a smaller clearance, per run
    max_abs_x: np.ndarray             # mm, out of the plane, per run
    codes: np.ndarray
    wall_s: float
    paths: list = field(default_factory=list)        # (n, 3) true tip per run (x, y, z)
    initial_plan: object = None
    scenario: object = None
    hardware: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    saved: list = field(default_factory=list)

    @property
    def runs(self) -> int:
        return int(self.reached.size)

    def to_json(self) -> dict:
        out = {"study": self.study, "kind": self.kind, "method": self.method,
               "runs": self.runs, "seed": self.seed,
               "reached": int(self.reached.sum()), "collided": int(self.collided.sum()),
               "reached_fraction": float(self.reached.mean()) if self.runs else 0.0,
               "collided_fraction": float(self.collided.mean()) if self.runs else 0.0,
               "reached_without_collision": int((self.reached & ~self.collided).sum()),
               "mean_final_distance_mm": float(self.final_distance.mean()),
               "max_final_distance_mm": float(self.final_distance.max()),
               "flips_per_run": float(self.flips.mean()),
               "mean_length_mm": float(self.lengths.mean()),
               "plan_failures": int(self.plan_failures.sum()),
               "plans_with_reduced_clearance": int(self.reduced_clearance.sum()),
               "max_abs_x_mm": float(self.max_abs_x.max()),
               "controller_codes": int(np.bitwise_or.reduce(self.codes)) if self.runs else 0,
               # the campaign's names (the simulate contract): converged = reached without
               # collision, diverged = collided, nonfinite = runs with a controller code
               "converged": int((self.reached & ~self.collided).sum()),
               "diverged": int(self.collided.sum()),
               "nonfinite": int(np.count_nonzero(self.codes)),
               "converged_fraction": float((self.reached & ~self.collided).mean())
               if self.runs else 0.0,
               "target": {"center": list(self.scenario.target_center),
                          "radius": self.scenario.target_radius},
               "hardware": self.hardware, "settings": self.settings, "wall_s": self.wall_s}
        if self.saved:
            out["saved"] = self.saved
        return out

    def figures(self) -> list:
        """``[(caption, matplotlib figure)]`` for the report: Figure 4.5 (the plan, the
        executed paths of the first runs as a dot per mm, obstacles and target) and each run's
        distance from the plane along the insertion, where the open loop loses the target."""
        plt = pyplot()
        d = self.to_json()
        shown = min(self.settings.get("plotted_runs", 5), self.runs)
        fig, ax = plt.subplots(figsize=(5, 6))
        plot_plan(self.scenario, self.initial_plan,
                  executed=[p[:, 1:3] for p in self.paths[:shown]], ax=ax)
        plan_fig = (f"Study {self.study} ({self.kind}, {self.method} planner): the initial plan "
                    f"and the true tip of the first {shown} runs, a dot per mm (as Figure 4.5); "
                    f"reached {d['reached']}/{d['runs']}, collided {d['collided']}", fig)
        fig2, ax2 = plt.subplots(figsize=(6.4, 3.4))
        for p, length in zip(self.paths, self.lengths):
            ax2.plot(np.linspace(0.0, length, len(p)), np.abs(p[:, 0]), lw=0.6,
                     color="tab:blue", alpha=0.4)
        ax2.axhline(self.scenario.target_radius, color="tab:red", lw=1, ls="--",
                    label="target radius")
        ax2.set_xlabel("insertion (mm)")
        ax2.set_ylabel("|x|, out of the plane (mm)")
        ax2.legend(loc="upper left", fontsize=8)
        drift = (f"Study {self.study}: the true tip's distance from the plane over the insertion, "
                 f"all {self.runs} runs (largest {d['max_abs_x_mm']:.2f} mm)", fig2)
        return [plan_fig, drift]

    def summary(self) -> str:
        d = self.to_json()
        return (f"{self.study}: {d['runs']} runs, reached {d['reached']} "
                f"({d['reached_fraction']:.2f}), collided {d['collided']}, mean final distance "
                f"{d['mean_final_distance_mm']:.2f} mm, {d['flips_per_run']:.1f} flips per run "
                f"({self.method}, {self.wall_s:.1f} s)")


def _settings(spec, name, entry):
    entry = dict(entry or {})
    where = f"study.{name}"
    reject_unknown(entry, FIELDS, file=spec.file, field=where)
    err = dict(entry.get("start_error") or {})
    reject_unknown(err, START_FIELDS, file=spec.file, field=f"{where}.start_error")
    start = [constant(spec, err.get(k, 0), f"{where}.start_error.{k}") for k in START_FIELDS]
    spread = constant(spec, entry.get("kappa_spread", 0), f"{where}.kappa_spread")
    if any(v < 0 for v in start) or not 0 <= spread < 1:
        raise SpecError("start_error entries must be >= 0 and kappa_spread in [0, 1)",
                        file=spec.file, field=where)
    runs = entry.get("runs", 100)
    if not isinstance(runs, int) or isinstance(runs, bool) or runs < 1:
        raise SpecError("runs must be a whole number >= 1", file=spec.file, field=f"{where}.runs")
    method = entry.get("method")
    plotted = entry.get("plotted_runs", 5)
    compensation = entry.get("compensation", "full")
    if compensation not in COMPENSATION:
        raise SpecError(f"compensation must be one of {', '.join(COMPENSATION)} (full: the lag "
                        f"on the controller's spin too; flips: only the flips)",
                        file=spec.file, field=f"{where}.compensation")
    return {"runs": runs, "start_error": dict(zip(START_FIELDS, start)),
            "kappa_spread": spread, "method": method, "plotted_runs": int(plotted),
            "compensation": compensation,
            "hardware": entry.get("hardware")}


class _Context:
    """What every run of a study shares: observer, flip, scenario, hardware, first plan."""

    def __init__(self, spec, name, entry, kind):
        spec = as_spec(spec)
        self.spec, self.name, self.kind = spec, name, kind
        self.settings = _settings(spec, name, entry)
        self.obs = obs = coupled_observer(spec)
        self.flip = read_flip(spec, obs)
        if self.flip is None:
            raise SpecError("the integrated loop needs a flip: block (the bevel flip g -> F g G)",
                            file=spec.file, field="flip")
        self.scenario = read_scenario(spec)
        self.method = self.settings["method"] or self.scenario.method
        c = self.scenario.clearance
        self.fallbacks = [self.scenario] + [replace(self.scenario, clearance=c * f)
                                            for f in (0.5, 1 / 6) if c * f > 0]
        try:
            self.hardware = read_hardware(spec.blocks.get("hardware"),
                                          self.settings["hardware"], obs.design.options.noise)
        except ValueError as exc:
            raise SpecError(str(exc), file=spec.file, field=f"study.{name}.hardware") from None
        self.stage = self.hardware.rotary_stage
        self.step = obs.step_size
        self.compensator = TorsionCompensator(self.stage, self.step)
        system = SampledSystem.from_spec(spec, self.step)
        spin = system.twists[system.inputs.index(obs.design.input_name)]
        self.angle = flip_angle(self.flip, spec.group, spin)
        self.measure = measurement_function(spec, obs)
        self.chart = ChartInverse(obs)
        coords = obs.immersion.coordinates
        self.index = {c: coords.index(c) for c in coords}
        self.kappa = self.scenario.kappa
        self.samples = int(math.floor(self.scenario.max_length / self.step + LENGTH_SLACK))
        self.initial_plan = plan(self.scenario, method=self.method)
        self.controller = compiled_observer(obs) if kind == "integrated" else None

    def start(self, run: int, seed: int):
        """(true start pose, plant kappa, initial mode) of run ``run``."""
        rng = np.random.default_rng([int(seed), int(run), 8])
        err = self.settings["start_error"]
        x0 = rng.uniform(-1, 1) * err["x"]
        pitch = math.radians(rng.uniform(-1, 1) * err["pitch_deg"])
        roll = math.radians(rng.uniform(-1, 1) * err["roll_deg"])
        kappa = self.kappa * (1 + rng.uniform(-1, 1) * self.settings["kappa_spread"])
        sc = self.scenario
        mode = 0 if sc.bevel == 1 else 1
        q = np.zeros(len(self.index))
        i = self.index
        q[i["x"]], q[i["y"]], q[i["z"]] = x0, sc.start[0], sc.start[1]
        q[i["alpha"]], q[i["beta"]], q[i["gamma"]] = sc.start[2], pitch, roll + mode * self.angle
        return np.asarray(self.obs.chart_pose_np(*q), dtype=float).ravel(), kappa, mode


def _closest(plan, scenario) -> int:
    """Samples along ``plan`` (1 mm spacing) to where it comes closest to the target centre."""
    d = np.hypot(plan.path[:, 0] - scenario.target_center[0],
                 plan.path[:, 1] - scenario.target_center[1])
    return int(np.argmin(d))


def _schedule(plan, k, bevel, step):
    """Sample indices of the flips along ``plan`` made at sample ``k`` with bevel ``bevel``."""
    flips, s, current = set(), float(k), bevel
    for b, length in plan.segments:
        if b != current:
            flips.add(int(round(s)))
            current = b
        s += length / step
    return flips


class _Planner:
    """The ``decide`` callback of the integrated loop: replan, follow the plan, stop."""

    def __init__(self, ctx, plan0, k0=0, replan=True):
        self.ctx, self.replan = ctx, replan
        self.every = max(1, int(round(ctx.scenario.replan_every / ctx.step)))
        self.flips = _schedule(plan0, k0, ctx.scenario.bevel, ctx.step)
        self.stop_at = k0 + _closest(plan0, ctx.scenario)
        self.failures, self.reduced, self.guess = 0, 0, None

    def true_state(self, estimate, mode):
        ctx = self.ctx
        i = ctx.index
        if self.guess is None:
            self.guess = np.zeros(len(i))
            self.guess[[i["x"], i["y"], i["z"]]] = estimate[9:12]
        q = ctx.chart(estimate, self.guess)
        self.guess = q
        true = ctx.flip.untranslated(q, mode)
        return (float(true[i["y"]]), float(true[i["z"]]),
                float((true[i["alpha"]] + math.pi) % (2 * math.pi) - math.pi))

    def __call__(self, k, estimate, mode, _g):
        ctx = self.ctx
        bevel = 1 if mode == 0 else -1         # the design's bevel (task gamma = 0) is +1
        if self.replan and k > 0 and k % self.every == 0:
            state = self.true_state(estimate, mode)
            p = None
            # the planner's clearance first; if no plan keeps it (the needle came closer to
            # an obstacle than planned), the largest smaller clearance that has one
            for sc in ctx.fallbacks:
                try:
                    p = plan(sc, state=state, bevel=bevel, travelled=k * ctx.step,
                             method=ctx.method)
                    break
                except PlanError:
                    continue
            self.failures += p is None
            self.reduced += p is not None and sc is not ctx.scenario
            if p is not None and p.segments:
                self.flips = _schedule(p, k, bevel, ctx.step)
                self.stop_at = k + _closest(p, ctx.scenario)
        if k >= self.stop_at:
            return "stop"
        return "flip" if k in self.flips else None


def _run(spec, name, entry, kind, runs, seed, progress, save):
    t0 = time.perf_counter()
    ctx = _Context(spec, name, entry, kind)
    n = int(runs or ctx.settings["runs"])
    sc = ctx.scenario
    reached, collided = np.zeros(n, bool), np.zeros(n, bool)
    dist, flips, lengths = np.zeros(n), np.zeros(n, int), np.zeros(n)
    failures, max_x, codes, paths = np.zeros(n, int), np.zeros(n), np.zeros(n, int), []
    reduced = np.zeros(n, int)
    n_meas = ctx.obs.n_meas
    for r in range(n):
        g0, kappa, mode = ctx.start(r, seed)
        noise = ctx.hardware.tracker.noise_sequence(seed, r, n_meas * (ctx.samples + 1))
        noise = noise.reshape(ctx.samples + 1, n_meas)
        decide = _Planner(ctx, ctx.initial_plan, replan=(kind == "integrated"))
        run = insert(ctx.controller, ctx.flip, ctx.stage, ctx.compensator, g0, kappa,
                     ctx.samples, noise, ctx.measure, step=ctx.step, mode=mode, decide=decide,
                     control=(kind == "integrated"), angle=ctx.angle,
                     lead=ctx.settings["compensation"] == "full")
        tip = run.positions
        yz = tip[:, 1:3]
        # the target is the ball of the circle's radius about its centre in the plane: a tip
        # inside the circle in (y, z) but far out of the plane has not reached it
        dist[r] = float(np.linalg.norm(tip[-1] - np.r_[0.0, sc.target_center]))
        reached[r] = bool(sc.reached(yz[-1])) and dist[r] <= sc.target_radius
        collided[r] = bool(np.any(sc.collides(yz)))
        flips[r], lengths[r] = len(run.flips), (len(tip) - 1) * ctx.step
        failures[r], max_x[r], codes[r] = decide.failures, np.max(np.abs(tip[:, 0])), run.codes
        reduced[r] = decide.reduced
        paths.append(tip)
        if progress is not None:
            progress(r + 1, n)
    result = IntegratedResult(name, kind, ctx.method, int(seed), reached, collided, dist, flips,
                              lengths, failures, reduced, max_x, codes,
                              time.perf_counter() - t0, paths,
                              ctx.initial_plan, sc, ctx.hardware.to_json(),
                              {k: v for k, v in ctx.settings.items() if k != "hardware"})
    if save is not None:
        result.saved = _save(result, save)
    return result


def run_integrated(spec, name, entry, *, runs=None, seed=0, progress=None, save=None):
    """Kind ``integrated``: planner every replan interval, observer-controller every sample."""
    return _run(spec, name, entry, "integrated", runs, seed, progress, save)


def run_open_loop(spec, name, entry, *, runs=None, seed=0, progress=None, save=None):
    """Kind ``open_loop``: the initial plan executed blind (no replanning, u = 0)."""
    return _run(spec, name, entry, "open_loop", runs, seed, progress, save)


def _save(result, save) -> list:
    """``F.npz`` (true paths, NaN-padded, and the initial plan) and ``F.png`` (Figure 4.5)."""
    path = Path(save)
    written = []
    if path.suffix.lower() != ".png":
        longest = max(len(p) for p in result.paths)
        padded = np.full((len(result.paths), longest, 3), np.nan)
        for i, p in enumerate(result.paths):
            padded[i, :len(p)] = p
        npz = path if path.suffix == ".npz" else path.with_suffix(".npz")
        np.savez_compressed(npz, paths=padded, plan=np.asarray(result.initial_plan.path),
                            reached=result.reached, collided=result.collided,
                            final_distance=result.final_distance)
        written.append(str(npz))
        path = path.with_suffix(".png")
    shown = result.settings.get("plotted_runs", 5)
    executed = [p[:, 1:3] for p in result.paths[:shown]]
    d = result.to_json()
    save_plan_figure(path, result.scenario, result.initial_plan, executed=executed,
                     title=f"{result.study}: reached {d['reached']}/{d['runs']}, collided "
                           f"{d['collided']} (first {len(executed)} runs, a dot per mm)")
    return written + [str(path)]
