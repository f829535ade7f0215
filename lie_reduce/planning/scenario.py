"""The spec's ``planner:`` block: a planar scenario of polygon obstacles and a circular target.

::

    planner:
      method: roadmap            # roadmap (stochastic motion roadmap, default) or shortest
      start: [0, 0, 0]           # y (mm), z (mm), alpha (deg)
      bevel: 1                   # +1 or -1, the initial bevel
      target: {center: [20, 90], radius: 3}      # mm
      obstacles:                 # polygons of (y, z) vertices in mm
        - [[-5, 30], [10, 30], [10, 40], [-5, 40]]
      workspace: [[-60, 60], [0, 140]]           # y range, z range (mm)
      replan_every: 10           # mm of insertion between planner calls
      max_length: 200            # mm of insertion at most
      uncertainty: {kappa_std: 0.05, heading_std_deg: 1.0}

kappa is the spec's parameter ``kappa`` (1/mm). Every number may be a constant expression of
the parameters. The other fields and their defaults are in ``derivations/README.md``.

>>> import lie_reduce
>>> from lie_reduce.planning import read_scenario
>>> spec = lie_reduce.load_spec("derivations/needle_planar.yaml")
>>> sc = read_scenario(spec, {"target": {"center": [0, 60], "radius": 3},
...                           "workspace": [[-40, 40], [-2, 100]]})
>>> round(1 / sc.kappa), sc.method, sc.collides([[0, 60], [0, -5]]).tolist()
(122, 'roadmap', [False, True])
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from matplotlib.path import Path as PolygonPath

from lie_reduce.errors import SpecError
from lie_reduce.spec import TaskSpec, constant, load_spec

__all__ = ["Scenario", "read_scenario", "PLANNER_FIELDS", "METHODS"]

METHODS = ("roadmap", "shortest")
PLANNER_FIELDS = ("method", "start", "bevel", "target", "obstacles", "workspace",
                  "replan_every", "max_length", "uncertainty", "clearance", "flip_cost",
                  "lattice_step", "nodes", "samples", "seed")
UNCERTAINTY_FIELDS = ("kappa_std", "heading_std_deg")
MAX_INTERVALS = 1000      # max_length / replan_every: the roadmap's horizon
MIN_LATTICE_STEP = 0.5    # mm
MAX_REPLAN_EVERY = 100.0  # mm: the roadmap samples each action's arc every 1 mm


@dataclass(frozen=True, eq=False)
class Scenario:
    """A planning problem in the nominal plane (lengths in mm, angles in rad).

    ``start`` is (y, z, alpha); ``obstacles`` a tuple of (N, 2) vertex arrays; ``workspace``
    ((y_min, y_max), (z_min, z_max)); ``uncertainty`` (kappa_std as a fraction of kappa,
    heading_std in rad), both per replan interval. ``clearance`` is the distance planners keep
    from obstacles; ``flip_cost`` the mm of insertion a flip is worth to ``shortest``.
    """

    kappa: float
    start: tuple
    bevel: int
    target_center: tuple
    target_radius: float
    obstacles: tuple
    workspace: tuple
    replan_every: float = 10.0
    max_length: float = 200.0
    uncertainty: tuple = (0.05, math.radians(1.0))
    method: str = "roadmap"
    clearance: float = 1.0
    flip_cost: float = 2.0
    lattice_step: float = 5.0
    nodes: int = 10000
    samples: int = 16
    seed: int = 0
    name: str = "scenario"
    _paths: tuple = field(default=(), repr=False)

    def __post_init__(self):
        object.__setattr__(self, "_paths", tuple(PolygonPath(p) for p in self.obstacles))

    @property
    def key(self) -> tuple:
        """Every number of the scenario, hashable: equal keys plan the same."""
        return (self.kappa, self.start, self.bevel, self.target_center, self.target_radius,
                tuple(tuple(map(tuple, p)) for p in self.obstacles), self.workspace,
                self.replan_every, self.max_length, self.uncertainty, self.clearance,
                self.flip_cost, self.lattice_step, self.nodes, self.samples, self.seed)

    def in_obstacle(self, points) -> np.ndarray:
        """Boolean (N,): the point is inside (or on the edge of) an obstacle polygon."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        out = np.zeros(len(p), dtype=bool)
        for path in self._paths:
            # a tiny positive and negative radius: points on the boundary count as inside
            # whatever the polygon's orientation
            out |= path.contains_points(p, radius=1e-9) | path.contains_points(p, radius=-1e-9)
        return out

    def in_workspace(self, points) -> np.ndarray:
        p = np.atleast_2d(np.asarray(points, dtype=float))
        (y0, y1), (z0, z1) = self.workspace
        return (p[:, 0] >= y0) & (p[:, 0] <= y1) & (p[:, 1] >= z0) & (p[:, 1] <= z1)

    def collides(self, points) -> np.ndarray:
        """Boolean (N,): the point (y, z) is inside an obstacle or outside the workspace.

        Exact polygon tests, independent of the planners' rasters.
        """
        return self.in_obstacle(points) | ~self.in_workspace(points)

    def reached(self, point) -> bool:
        """The point (y, z) is inside the target circle."""
        d = np.hypot(point[0] - self.target_center[0], point[1] - self.target_center[1])
        return bool(d <= self.target_radius)

    def to_json(self) -> dict:
        return {"kappa": self.kappa, "start": [self.start[0], self.start[1],
                                               math.degrees(self.start[2])],
                "bevel": self.bevel, "target": {"center": list(self.target_center),
                                                "radius": self.target_radius},
                "obstacles": [p.tolist() for p in self.obstacles],
                "workspace": [list(r) for r in self.workspace], "method": self.method,
                "replan_every": self.replan_every, "max_length": self.max_length,
                "uncertainty": {"kappa_std": self.uncertainty[0],
                                "heading_std_deg": math.degrees(self.uncertainty[1])}}


def read_scenario(spec, block=None) -> Scenario:
    """The :class:`Scenario` of a spec (a TaskSpec or a path) from its ``planner:`` block,
    or from ``block`` (a mapping of the same fields) when given.

    Raises :class:`~lie_reduce.errors.SpecError` naming the field and the fix.
    """
    if not isinstance(spec, TaskSpec):
        spec = load_spec(spec)
    if block is None:
        if spec.blocks.get("planner") is None:
            raise SpecError("the spec has no 'planner:' block (start, target, obstacles, ...; "
                            "see derivations/README.md)", file=spec.file, field="planner")
        block = spec.blocks["planner"]
    return _Reader(spec).read(block)


class _Reader:
    def __init__(self, spec):
        self.spec = spec

    def fail(self, where, message):
        return SpecError(message, file=self.spec.file, field=f"planner.{where}" if where
                         else "planner")

    def number(self, value, where, unit=""):
        if isinstance(value, bool) or value is None:
            raise self.fail(where, f"expected a number{unit}, got {value!r}")
        if isinstance(value, (int, float)):
            out = float(value)
        else:
            out = constant(self.spec, value, f"planner.{where}")
        if not math.isfinite(out):
            raise self.fail(where, f"must be a finite number{unit}")
        return out

    def positive(self, value, where, unit):
        out = self.number(value, where, f" ({unit})")
        if not out > 0:
            raise self.fail(where, f"must be a positive number ({unit})")
        return out

    def pair(self, value, where, what):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise self.fail(where, f"expected {what}, a list of two numbers")
        return tuple(self.number(v, f"{where}.{i}") for i, v in enumerate(value))

    def count(self, value, where, low, high):
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise self.fail(where, f"must be a whole number from {low} to {high}")
        return value

    def read(self, block) -> Scenario:
        if not hasattr(block, "items"):
            raise self.fail("", "expected a mapping of " + ", ".join(PLANNER_FIELDS))
        block = dict(block)
        for key in block:
            if key not in PLANNER_FIELDS:
                raise self.fail(key, f"unknown field '{key}' (known: {', '.join(PLANNER_FIELDS)})")
        if "kappa" not in self.spec.parameters:
            raise SpecError("the planner needs the needle's curvature: add 'kappa' (1/mm) to "
                            "parameters", file=self.spec.file, field="parameters")
        kappa = float(self.spec.parameters["kappa"].value)
        if not (math.isfinite(kappa) and kappa > 0):
            raise SpecError("kappa must be a positive number (1/mm) for the planner",
                            file=self.spec.file, field="parameters.kappa")
        out = {"kappa": kappa, "name": self.spec.name}
        method = block.get("method", "roadmap")
        if method not in METHODS:
            raise self.fail("method", f"{method!r} is not one of {', '.join(METHODS)}")
        out["method"] = method
        start = block.get("start", [0, 0, 0])
        if not isinstance(start, (list, tuple)) or len(start) != 3:
            raise self.fail("start", "expected [y, z, alpha]: mm, mm, degrees")
        y, z, a = (self.number(v, f"start.{i}") for i, v in enumerate(start))
        out["start"] = (y, z, math.radians(a))
        bevel = block.get("bevel", 1)
        if bevel not in (1, -1) or isinstance(bevel, bool):
            raise self.fail("bevel", "must be 1 or -1 (the initial turning direction)")
        out["bevel"] = int(bevel)
        out.update(self.target(block.get("target")))
        out["obstacles"] = self.obstacles(block.get("obstacles", []))
        ws = block.get("workspace")
        if ws is None:
            raise self.fail("workspace", "missing: give [[y_min, y_max], [z_min, z_max]] (mm)")
        if not isinstance(ws, (list, tuple)) or len(ws) != 2:
            raise self.fail("workspace", "expected [[y_min, y_max], [z_min, z_max]] (mm)")
        ranges = tuple(self.pair(r, f"workspace.{i}", "a range [min, max]")
                       for i, r in enumerate(ws))
        for i, (lo, hi) in enumerate(ranges):
            if not lo < hi:
                raise self.fail(f"workspace.{i}", "the range's min must be below its max")
        out["workspace"] = ranges
        out["replan_every"] = self.positive(block.get("replan_every", 10), "replan_every", "mm")
        out["max_length"] = self.positive(block.get("max_length", 200), "max_length", "mm")
        out["uncertainty"] = self.uncertainty(block.get("uncertainty", {}))
        clearance = self.number(block.get("clearance", 1.0), "clearance", " (mm)")
        if clearance < 0:
            raise self.fail("clearance", "must be a number >= 0 (mm)")
        out["clearance"] = clearance
        flip = self.number(block.get("flip_cost", 2.0), "flip_cost", " (mm)")
        if flip < 0:
            raise self.fail("flip_cost", "must be a number >= 0 (mm of insertion per flip)")
        out["flip_cost"] = flip
        if out["replan_every"] > min(out["max_length"], MAX_REPLAN_EVERY):
            raise self.fail("replan_every", f"must be at most max_length and at most "
                                            f"{MAX_REPLAN_EVERY:g} mm")
        if out["max_length"] / out["replan_every"] > MAX_INTERVALS:
            raise self.fail("max_length", f"at most {MAX_INTERVALS} replan intervals: raise "
                                          f"replan_every or lower max_length")
        step = self.positive(block.get("lattice_step", out["replan_every"] / 2),
                             "lattice_step", "mm")
        if not MIN_LATTICE_STEP <= step <= out["max_length"]:
            raise self.fail("lattice_step", f"must be from {MIN_LATTICE_STEP} mm to max_length")
        out["lattice_step"] = step
        out["nodes"] = self.count(block.get("nodes", 10000), "nodes", 100, 1_000_000)
        out["samples"] = self.count(block.get("samples", 16), "samples", 1, 200)
        out["seed"] = self.count(block.get("seed", 0), "seed", 0, 2**32 - 1)
        sc = Scenario(**out)
        if sc.collides([sc.start[:2]])[0]:
            where = "inside an obstacle" if sc.in_obstacle([sc.start[:2]])[0] else \
                "outside the workspace"
            raise self.fail("start", f"the start ({y:g}, {z:g}) is {where}; move it or the "
                                     f"obstacle")
        return sc

    def target(self, target):
        if target is None:
            raise self.fail("target", "missing: give {center: [y, z], radius: r} (mm)")
        if not hasattr(target, "items"):
            raise self.fail("target", "expected {center: [y, z], radius: r} (mm)")
        for key in target:
            if key not in ("center", "radius"):
                raise self.fail(f"target.{key}", f"unknown field '{key}' (known: center, "
                                                 f"radius)")
        if "center" not in target:
            raise self.fail("target.center", "missing: give [y, z] (mm)")
        if "radius" not in target:
            raise self.fail("target.radius", "missing: give the target's radius (mm)")
        return {"target_center": self.pair(target["center"], "target.center", "[y, z] (mm)"),
                "target_radius": self.positive(target["radius"], "target.radius", "mm")}

    def obstacles(self, items):
        if not isinstance(items, (list, tuple)):
            raise self.fail("obstacles", "expected a list of polygons, each a list of [y, z] "
                                         "vertices (mm)")
        out = []
        for i, poly in enumerate(items):
            if not isinstance(poly, (list, tuple)) or len(poly) < 3:
                raise self.fail(f"obstacles.{i}", "a polygon needs at least 3 vertices [y, z] "
                                                  "(mm)")
            vertices = np.array([self.pair(v, f"obstacles.{i}.{j}", "a vertex [y, z] (mm)")
                                 for j, v in enumerate(poly)], dtype=float)
            edges = np.roll(vertices, -1, axis=0) - vertices
            area = 0.5 * abs(np.sum(vertices[:, 0] * np.roll(vertices[:, 1], -1)
                                    - np.roll(vertices[:, 0], -1) * vertices[:, 1]))
            if area <= 0 or np.any(np.hypot(*edges.T) == 0):
                raise self.fail(f"obstacles.{i}", "the polygon has no area or repeats a "
                                                  "vertex; give distinct vertices in order")
            vertices.setflags(write=False)
            out.append(vertices)
        return tuple(out)

    def uncertainty(self, block):
        if not hasattr(block, "items"):
            raise self.fail("uncertainty", "expected {kappa_std: fraction, heading_std_deg: "
                                           "degrees}")
        for key in block:
            if key not in UNCERTAINTY_FIELDS:
                raise self.fail(f"uncertainty.{key}", f"unknown field '{key}' (known: "
                                                      f"{', '.join(UNCERTAINTY_FIELDS)})")
        k = self.number(block.get("kappa_std", 0.05), "uncertainty.kappa_std")
        h = self.number(block.get("heading_std_deg", 1.0), "uncertainty.heading_std_deg")
        if k < 0 or h < 0:
            raise self.fail("uncertainty", "standard deviations must be >= 0")
        return (k, math.radians(h))
