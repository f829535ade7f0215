"""The campaigns of Chapter 3 (3.4): named studies, defaults overridable by the spec's ``study:``.

A study expands to a table of runs: start pose (x0 mm, pitch and roll in radians), the plant's
curvature, open or closed loop, the run index that seeds its noise, and a group label
(``kappa``: the two sides; ``figure3_4``: open and closed loop).

``study:`` block (all keys optional, each study a mapping of the fields of :class:`Study`)::

    study:
      grid: {x0: [-3, 3], pitch_deg: [-10, 10], roll_deg: [-30, 30], levels: 10, repeats: 10}
      kappa: {controller_kappa_ratio: [1.2, 0.8]}
      figure3_4: {start: [-3, 2, 15]}
      sluggish: {kind: grid, hardware: {rotary_stage: {torsion_lag: 3}}}

``hardware`` overrides the spec's ``hardware:`` block for that study
(:mod:`~lie_reduce.simulation.hardware`); ``noise`` overrides the tracker's noise.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

import numpy as np

from scipy.spatial.transform import Rotation

__all__ = ["Study", "RunTable", "STUDIES", "get_study", "expand"]


@dataclass(frozen=True)
class Study:
    """What to run. ``kind``: ``grid`` (levels^3 starts x repeats), ``kappa`` (the grid once per
    ratio of the controller's kappa to the plant's) or ``single`` (one start, each loop)."""

    name: str
    kind: str = "grid"
    x0: tuple = (-3.0, 3.0)               # mm
    pitch_deg: tuple = (-10.0, 10.0)
    roll_deg: tuple = (-30.0, 30.0)
    levels: int = 10                      # per axis of the grid
    repeats: int = 10                     # noise repeats per start
    length: int = 120                     # samples (mm of insertion at step 1 mm)
    noise: float | None = None            # mm, uniform +-noise; None: the design's
    converged_tol: float = 1.0            # mm, |x_end| <= tol
    diverged_tol: float = 3.0             # mm, |x_end| > tol
    controller_kappa_ratio: tuple = (1.2, 0.8)    # kappa: controller kappa / plant kappa
    vary: str = "plant"                   # kappa: "plant" (the designed controller, plant
    #   kappa = kappa / ratio) or "controller" (redesigned with kappa * ratio, plant as spec)
    start: tuple = (-3.0, 2.0, 15.0)      # single: (x0 mm, pitch deg, roll deg)
    loops: tuple = ("open", "closed")     # single
    hardware: dict | None = None          # overrides of the spec's hardware: block
    design: dict | None = None            # overrides of the spec's design: block (a variant)

    def to_json(self) -> dict:
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v)
                for f in fields(self)}


STUDIES = {
    "grid": Study("grid"),
    "kappa": Study("kappa", kind="kappa"),
    "figure3_4": Study("figure3_4", kind="single"),
}


def get_study(name: str, block=None) -> Study:
    """The named study, with the spec's ``study:`` entry of that name laid over the defaults."""
    block = dict(block or {})
    entry = dict(block.get(name) or {})
    base = STUDIES.get(name)
    if base is None:
        if name not in block:
            known = sorted(set(STUDIES) | set(block))
            raise ValueError(f"unknown study {name!r} (known: {', '.join(known)})")
        base = Study(name, kind=str(entry.get("kind", "grid")))
    known = {f.name for f in fields(Study)} - {"name"}
    bad = set(entry) - known
    if bad:
        raise ValueError(f"study {name!r}: unknown field(s) {', '.join(sorted(bad))} "
                         f"(known: {', '.join(sorted(known))})")
    values = {k: (tuple(float(x) if not isinstance(x, str) else x for x in v)
                  if isinstance(v, (list, tuple)) else v) for k, v in entry.items()}
    for key in ("hardware", "design"):
        if key in values:
            values[key] = _thaw(values[key])
            if not isinstance(values[key], dict):
                raise ValueError(f"study {name!r}: {key}: expected a mapping of "
                                 f"{'components (tracker, rotary_stage)' if key == 'hardware' else 'design fields'}")
    for k in ("levels", "repeats", "length"):
        if k in values:
            values[k] = int(values[k])
    study = replace(base, **values)
    if study.vary not in ("plant", "controller"):
        raise ValueError(f"study {name!r}: vary must be 'plant' or 'controller'")
    if study.kind not in ("grid", "kappa", "single"):
        raise ValueError(f"study {name!r}: unknown kind {study.kind!r} (grid, kappa, single)")
    return study


def _thaw(value):
    """Plain dicts and lists from the spec's read-only YAML data."""
    if hasattr(value, "items"):
        return {k: _thaw(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_thaw(v) for v in value]
    return value


@dataclass
class RunTable:
    """One row per run (numpy arrays of equal length)."""

    g0: np.ndarray            # (n, 12) start pose, R row-major then p
    start: np.ndarray         # (n, 3) x0 mm, pitch rad, roll rad
    plant_kappa: np.ndarray   # (n,)
    open_loop: np.ndarray     # (n,) int32, 1: u = 0
    run_index: np.ndarray     # (n,) uint64, seeds the run's noise
    group: np.ndarray         # (n,) int32, index into ``groups``
    groups: list = field(default_factory=list)

    def __len__(self):
        return len(self.plant_kappa)

    def take(self, rows) -> "RunTable":
        """The rows ``rows`` (indices or a slice), same groups."""
        return RunTable(self.g0[rows], self.start[rows], self.plant_kappa[rows],
                        self.open_loop[rows], self.run_index[rows], self.group[rows],
                        self.groups)


def _grid_starts(study: Study) -> np.ndarray:
    """(levels^3 * repeats, 3): repeats outermost, then x0, pitch, roll (roll fastest), so the
    first levels^3 runs cover every start once."""
    n = study.levels
    x = np.linspace(*study.x0, n)
    b = np.radians(np.linspace(*study.pitch_deg, n))
    c = np.radians(np.linspace(*study.roll_deg, n))
    X, B, C = np.meshgrid(x, b, c, indexing="ij")
    starts = np.stack([X.ravel(), B.ravel(), C.ravel()], axis=1)
    return np.tile(starts, (study.repeats, 1))


def start_poses(starts: np.ndarray) -> np.ndarray:
    """(n, 12) poses of :func:`~lie_reduce.simulation.plant.start_pose`, vectorised."""
    starts = np.asarray(starts, dtype=float).reshape(-1, 3)
    angles = np.stack([np.zeros(len(starts)), starts[:, 1], starts[:, 2]], axis=1)
    R = Rotation.from_euler("XYZ", angles).as_matrix().reshape(-1, 9)
    p = np.zeros((len(starts), 3))
    p[:, 0] = starts[:, 0]
    return np.ascontiguousarray(np.concatenate([R, p], axis=1))


def expand(study: Study, kappa: float, runs: int | None = None) -> RunTable:
    """The runs of ``study`` for a controller designed with curvature ``kappa`` (the spec's).

    ``runs=N`` keeps the first N runs of the grid (for ``kappa``: of each side).
    """
    if study.kind == "single":
        x0, pitch, roll = study.start
        starts = np.array([[x0, np.radians(pitch), np.radians(roll)]] * len(study.loops))
        open_loop = np.array([loop == "open" for loop in study.loops], dtype=np.int32)
        plant = np.full(len(starts), kappa)
        index = np.zeros(len(starts), dtype=np.uint64)    # the same noise for both loops
        group = np.arange(len(starts), dtype=np.int32)
        groups = [f"{loop}_loop" for loop in study.loops]
    else:
        base = _grid_starts(study)
        if runs is not None:
            base = base[:runs]
        ratios = study.controller_kappa_ratio if study.kind == "kappa" else (1.0,)
        m = len(base)
        starts = np.tile(base, (len(ratios), 1))
        per_side = [kappa if study.vary == "controller" else kappa / r for r in ratios]
        plant = np.repeat(per_side, m)
        open_loop = np.zeros(len(starts), dtype=np.int32)
        index = np.tile(np.arange(m, dtype=np.uint64), len(ratios))   # paired noise
        group = np.repeat(np.arange(len(ratios), dtype=np.int32), m)
        groups = ([f"controller_kappa_{r:g}x_plant" for r in ratios]
                  if study.kind == "kappa" else ["all"])
    g0 = start_poses(starts)
    return RunTable(g0, starts, plant, open_loop, index, group, groups)
