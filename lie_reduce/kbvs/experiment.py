"""A KBVS experiment from a spec's ``kbvs:`` block, and one servo trial (6.4).

A trial: the goal image is taken once (with noise, like a real goal image), the camera is put
at a start offset, and each frame is rendered, measured, turned into a camera twist by the
controller and applied exactly on SE(3) (``g <- g exp(u^)``, the kinematic robot of (6.2));
it stops when the stopping rule holds for ``stop.hold`` frames in a row (the DOF error read
from ``xi - xi0`` through the goal Jacobian below ``stop.position_cm`` / ``stop.roll_deg``),
or after ``steps`` frames.

Example
-------
>>> from lie_reduce.kbvs.experiment import read_experiment
>>> ex = read_experiment({"camera": {"height": 48, "width": 64, "focal_px": 60},
...     "dofs": ["vx"], "kernels": {"g": {"domain": "image", "k": "exp(-(w1**2 + w2**2)/200)"}},
...     "kernel_sets": {"default": [{"kernels": ["g"], "dofs": ["vx"], "rate": 0.3}]}})
>>> ex.camera.width, [t.dofs for t in ex.kernel_sets["default"]]
(64, [('vx',)])
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import expm

from lie_reduce.kbvs.camera import Camera, render
from lie_reduce.kbvs.controllers import GradientController, Term
from lie_reduce.kbvs.kernels import Kernel
from lie_reduce.kbvs.measure import FourierOptions, MeasurementModel
from lie_reduce.kbvs.motion import DOFS, TRANSLATIONS
from lie_reduce.kbvs.scene import load_scene

__all__ = ["Experiment", "read_experiment", "Servo", "Trajectory", "start_pose", "pose_error",
           "jacobian_mode"]

FIELDS = ("camera", "scene", "noise", "brightness", "fourier", "kernels", "kernel_sets",
          "dofs", "initial", "stop", "steps", "max_step", "success", "thesis", "jacobian")


@dataclass(frozen=True, eq=False)
class Experiment:
    """Everything a set of trials needs; see ``derivations/README.md`` (``kbvs:``)."""

    camera: Camera
    scene_block: dict
    kernels: dict                     # name -> Kernel
    kernel_sets: dict                 # name -> list of Term
    dofs: tuple                       # the DOFs the robot moves (the others held at zero)
    noise: float = 2.0
    brightness: float = 1.0
    fourier: FourierOptions = FourierOptions()
    initial: dict = field(default_factory=dict)   # position_cm / roll_deg: (mean, std)
    stop: dict = field(default_factory=dict)
    steps: int = 300
    max_step: dict = field(default_factory=dict)
    success: dict = field(default_factory=dict)
    thesis: dict = field(default_factory=dict)
    jacobian: str = "finite"          # "infinite": without the border flux, as (6.4), (6.7)

    def scene(self):
        """The scene, blurred by the optics at this camera's pixel footprint."""
        depth = float(self.scene_block.get("depth_cm", 60.0)) / 100
        return load_scene(self.scene_block, pixel_m=depth / self.camera.focal)


def _mapping(value, where) -> dict:
    if value is None:
        return {}
    if not hasattr(value, "items"):
        raise ValueError(f"kbvs.{where}: expected a mapping")
    return dict(value.items())


def read_experiment(block, parameters=None) -> Experiment:
    """The :class:`Experiment` of a ``kbvs:`` block (plain data); ValueError names the field.

    ``parameters`` (name -> number) are the names kernel expressions may use besides their
    coordinates (the spec's ``parameters:``).
    """
    block = _mapping(block, "")
    values = tuple(sorted((str(k), float(getattr(v, "value", v)))
                          for k, v in dict(parameters or {}).items()))
    bad = set(block) - set(FIELDS)
    if bad:
        raise ValueError(f"kbvs: unknown field(s) {', '.join(sorted(bad))} "
                         f"(known: {', '.join(FIELDS)})")
    cam = _mapping(block.get("camera"), "camera")
    camera = Camera(int(cam.get("height", 480)), int(cam.get("width", 640)),
                    float(cam.get("focal_px", 600.0)))
    kernels = {}
    for name, entry in _mapping(block.get("kernels"), "kernels").items():
        entry = _mapping(entry, f"kernels.{name}")
        if set(entry) - {"domain", "k"} or "k" not in entry:
            raise ValueError(f"kbvs.kernels.{name}: expected {{domain: image|fourier, k: EXPR}}")
        kernels[name] = Kernel(str(name), str(entry.get("domain", "image")), str(entry["k"]),
                               values)
    dofs = tuple(block.get("dofs") or ())
    for d in dofs:
        if d not in DOFS:
            raise ValueError(f"kbvs.dofs: unknown degree of freedom {d!r} "
                             f"(known: {', '.join(DOFS)})")
    sets = {}
    for set_name, terms in _mapping(block.get("kernel_sets"), "kernel_sets").items():
        sets[set_name] = []
        for i, term in enumerate(terms or ()):
            term = _mapping(term, f"kernel_sets.{set_name}[{i}]")
            names, term_dofs = tuple(term.get("kernels") or ()), tuple(term.get("dofs") or ())
            where = f"kbvs.kernel_sets.{set_name}[{i}]"
            if not names or not term_dofs:
                raise ValueError(f"{where}: a term needs kernels and dofs")
            unknown = [k for k in names if k not in kernels]
            if unknown:
                raise ValueError(f"{where}: unknown kernel(s) {', '.join(unknown)} "
                                 f"(kernels: {', '.join(kernels)})")
            outside = [d for d in term_dofs if d not in dofs]
            if outside:
                raise ValueError(f"{where}: DOF(s) {', '.join(outside)} are not in kbvs.dofs")
            sets[set_name].append(Term(names, term_dofs, float(term.get("rate", 0.2))))
    if "default" not in sets:
        raise ValueError("kbvs.kernel_sets: needs a 'default' set (the kernels trials use)")
    four = _mapping(block.get("fourier"), "fourier")
    fourier = FourierOptions(int(four.get("size", 0)), float(four.get("threshold", 0.0)))
    initial = {k: tuple(float(x) for x in v)
               for k, v in _mapping(block.get("initial"), "initial").items()}
    return Experiment(camera, _mapping(block.get("scene"), "scene"), kernels, sets, dofs,
                      noise=float(block.get("noise", 2.0)),
                      brightness=float(block.get("brightness", 1.0)), fourier=fourier,
                      initial=initial, stop=_mapping(block.get("stop"), "stop"),
                      steps=int(block.get("steps", 300)),
                      max_step=_mapping(block.get("max_step"), "max_step"),
                      success=_mapping(block.get("success"), "success"),
                      thesis=_mapping(block.get("thesis"), "thesis"),
                      jacobian=jacobian_mode(block.get("jacobian", "finite")))


def jacobian_mode(value) -> str:
    """``value`` checked: ``finite`` or ``infinite`` (see :class:`Experiment`)."""
    if value not in ("finite", "infinite"):
        raise ValueError(f"kbvs.jacobian: expected finite or infinite, got {value!r}")
    return value


def _hat(twist) -> np.ndarray:
    v, w = twist[:3], twist[3:]
    return np.array([[0, -w[2], w[1], v[0]], [w[2], 0, -w[0], v[1]],
                     [-w[1], w[0], 0, v[2]], [0, 0, 0, 0.0]])


def start_pose(experiment: Experiment, rng: np.random.Generator) -> np.ndarray:
    """A random start: a translation of |p| ~ N(mean, std) cm in a random direction of the
    translational DOFs moved, a roll of |theta| ~ N(mean, std) deg of random sign (when wz is
    moved), as the thesis's initial offsets."""
    g = np.eye(4)
    moved = [DOFS.index(d) for d in experiment.dofs if d in TRANSLATIONS]
    if moved and "position_cm" in experiment.initial:
        mean, std = experiment.initial["position_cm"]
        direction = rng.standard_normal(len(moved))
        direction /= np.linalg.norm(direction)
        g[moved, 3] = abs(rng.normal(mean, std)) / 100 * direction
    if "wz" in experiment.dofs and "roll_deg" in experiment.initial:
        mean, std = experiment.initial["roll_deg"]
        theta = np.radians(abs(rng.normal(mean, std))) * rng.choice([-1.0, 1.0])
        c, s = np.cos(theta), np.sin(theta)
        g[:2, :2] = [[c, -s], [s, c]]
    return g


def pose_error(g: np.ndarray) -> tuple:
    """(position error cm, rotation angle deg) of a camera pose against the goal."""
    cos = np.clip((np.trace(g[:3, :3]) - 1) / 2, -1.0, 1.0)
    return 100 * float(np.linalg.norm(g[:3, 3])), float(np.degrees(np.arccos(cos)))


@dataclass
class Trajectory:
    """One trial: per frame the pose error and each term's Lyapunov function."""

    position_cm: np.ndarray
    roll_deg: np.ndarray
    lyapunov: np.ndarray          # (frames, terms)
    dof_error: np.ndarray         # (frames, 4): x, y, z (cm) and roll about the axis (deg)
    stopped: bool
    start: np.ndarray | None = None   # the first and the last camera pose (4x4)
    end: np.ndarray | None = None

    @property
    def frames(self) -> int:
        return len(self.position_cm) - 1


class Servo:
    """An experiment with a chosen kernel set: the measurement model, the goal and the
    controller, built once and reused by every trial."""

    def __init__(self, experiment: Experiment, kernel_set: str = "default", *, seed: int = 0):
        if kernel_set not in experiment.kernel_sets:
            raise ValueError(f"no kernel set {kernel_set!r} (sets: "
                             f"{', '.join(experiment.kernel_sets)})")
        self.experiment = experiment
        self.terms = experiment.kernel_sets[kernel_set]
        self.scene = experiment.scene()
        used = sorted({k for t in self.terms for k in t.kernels})
        asked = {k: tuple(d for t in self.terms if k in t.kernels for d in t.dofs) for k in used}
        self.model = MeasurementModel(experiment.camera, [experiment.kernels[k] for k in used],
                                      asked, depth=self.scene.depth, fourier=experiment.fourier,
                                      finite_image=experiment.jacobian == "finite")
        goal = self.frame(np.eye(4), np.random.default_rng([seed, 2 ** 31]), brightness=1.0)
        self.goal_image = goal
        xi0, J0 = self.model.measure(goal)
        self.controller = GradientController(self.terms, self.model.names, self.model.dofs,
                                             xi0=xi0, J0=J0)
        self._estimate_units = [100.0 if d in TRANSLATIONS else np.degrees(1.0)
                                for t in self.terms for d in t.dofs]
        self._estimate_tol = [float(self.experiment.stop.get(
            "position_cm" if d in TRANSLATIONS else "roll_deg", 0.05))
            for t in self.terms for d in t.dofs]

    def frame(self, g, rng, brightness=None) -> np.ndarray:
        ex = self.experiment
        return render(self.scene, g, ex.camera, noise=ex.noise, rng=rng,
                      brightness=ex.brightness if brightness is None else brightness)

    def _limit(self, u: np.ndarray) -> np.ndarray:
        """Scale the twist down to the robot's largest step per frame, if one is given."""
        limits = self.experiment.max_step
        scale = 1.0
        v, w = np.linalg.norm(u[:3]) * 100, np.degrees(np.linalg.norm(u[3:]))
        if "position_cm" in limits and v > float(limits["position_cm"]):
            scale = min(scale, float(limits["position_cm"]) / v)
        if "roll_deg" in limits and w > float(limits["roll_deg"]):
            scale = min(scale, float(limits["roll_deg"]) / w)
        return u * scale

    def run(self, g0: np.ndarray, rng: np.random.Generator, steps: int | None = None):
        """Servo from ``g0``; returns a :class:`Trajectory`."""
        steps = self.experiment.steps if steps is None else steps
        hold = int(self.experiment.stop.get("hold", 3))
        moved = [DOFS.index(d) for d in self.experiment.dofs]
        g = np.array(g0, dtype=float)
        pos, rot, lyap, dof_err = [], [], [], []
        calm, stopped = 0, False
        for _ in range(steps + 1):
            p_cm, r_deg = pose_error(g)
            pos.append(p_cm)
            rot.append(r_deg)
            dof_err.append(np.concatenate([100 * g[:3, 3],
                                           [np.degrees(np.arctan2(g[1, 0], g[0, 0]))]]))
            try:
                image = self.frame(g, rng)
            except ValueError:      # the camera has left the scene: a failed trial
                lyap.append(np.full(len(self.terms), np.nan))
                break
            xi, J = self.model.measure(image)
            u, V, estimate = self.controller(xi, J)
            lyap.append(V)
            within = np.all(np.abs(estimate) * self._estimate_units <= self._estimate_tol)
            calm = calm + 1 if within else 0
            if calm >= hold:
                stopped = True
                break
            twist = np.zeros(6)
            twist[moved] = self._limit(u)[moved]
            g = g @ expm(_hat(twist))
        return Trajectory(np.array(pos), np.array(rot), np.array(lyap), np.array(dof_err),
                          stopped, start=np.array(g0, dtype=float), end=g)
