"""The coupled pose observer with the planar controller as generated C (thesis 4.3.3, issue 7).

``codegen_observer(spec, out_dir)`` writes the same files and API as the design's controller
(:mod:`lie_reduce.codegen.writer`, templates ``HEADER_OBSERVER`` / ``SOURCE_OBSERVER``) for
:class:`~lie_reduce.observers.coupled.CoupledObserver`: measurement the spec's
``observer.measurement`` (the tip position x, y, z), input the planar controller's, and one
more function::

    void <name>_estimate(const double state[<NAME>_N_STATE], double pose[12]);

The CasADi functions are built from the pieces the Python reference uses: the planar
controller's generated step (:func:`~lie_reduce.codegen.functions.controller_functions`), the
observer's fiber prediction (``predict_function``) and gains, and the chart element. The
``state`` array is the planar controller's state, then the immersed fiber ``hbar``, then the
reduced estimate the input was computed from.

Example
-------
>>> import tempfile
>>> from lie_reduce.codegen.observer import codegen_observer, load_observer
>>> out = codegen_observer("derivations/needle_observer.yaml", tempfile.mkdtemp())
>>> c = load_observer(out)
>>> state = c.init([-3.0, 0.0, 0.0])
>>> state, u, code = c.step(state, [-2.99, 0.01, 1.0])
>>> code, c.pose(state).shape
(0, (12,))
"""
from __future__ import annotations

import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

import casadi
import numpy as np

from lie_reduce.codegen.config import CFLAGS, CodegenConfig, CodegenResult
from lie_reduce.codegen.functions import controller_functions
from lie_reduce.codegen.loader import CompiledController, compile_result
from lie_reduce.codegen.templates import (FLIP_DECLARATION, FLIP_DEFINITION, HEADER_OBSERVER,
                                          SOURCE_OBSERVER)
from lie_reduce.codegen.writer import _docs as planar_docs
from lie_reduce.codegen.writer import write
from lie_reduce.design.cache import per_file
from lie_reduce.integrators import METHOD_NAMES
from lie_reduce.observers.coupled import CoupledObserver, coupled_observer
from lie_reduce.observers.flip import flip_state_function, read_flip

__all__ = ["ObserverFunctions", "observer_functions", "codegen_observer", "load_observer",
           "compiled_observer", "CompiledObserver", "memory_to_state"]


@dataclass(frozen=True)
class ObserverFunctions:
    """The CasADi functions of the coupled observer-controller (as ControllerFunctions)."""

    name: str
    observer: str
    init: casadi.Function          # (meas0) -> state
    step: casadi.Function          # (state, meas) -> (state_next, input)
    estimate: casadi.Function      # (state) -> pose (12)
    n_meas: int
    n_state: int
    n_input: int
    state_layout: tuple
    planar: object                 # the planar controller's ControllerFunctions
    reference: object              # the CoupledObserver
    flip: casadi.Function | None = None   # (state) -> state over a bevel flip (flip: block)
    flip_map: object = None               # the verified BevelFlip

    @property
    def extra_functions(self) -> tuple:
        return (self.estimate,) + ((self.flip,) if self.flip is not None else ())


def memory_to_state(functions: ObserverFunctions, memory) -> np.ndarray:
    """The reference's :class:`~lie_reduce.observers.coupled.CoupledMemory` as a state array."""
    return np.concatenate([functions.planar.memory_to_state(memory.planar),
                           np.asarray(memory.hbar, dtype=float),
                           np.asarray(memory.reduced, dtype=float)])


def observer_functions(obs, name: str | None = None) -> ObserverFunctions:
    """Build ``init``, ``step`` and ``estimate`` of a CoupledObserver ``obs``."""
    name = name or obs.spec.name
    planar = controller_functions(obs.design, obs.planar.observer, name)
    im = obs.immersion
    n_p, n_z, n_r = planar.n_state, len(im.symbols), len(obs.state_symbols)
    n_meas = obs.n_meas
    L, C = casadi.DM(obs.L), casadi.DM(obs.C)
    state = casadi.SX.sym("state", n_p + n_z + n_r)
    meas = casadi.SX.sym("meas", n_meas)
    P, hbar, used = state[:n_p], state[n_p:n_p + n_z], state[n_p + n_z:]
    y_r = meas[obs.reduced_row]
    y_f = casadi.vertcat(*[meas[int(i)] for i in obs.fiber_rows])
    hp = obs.predict_function(used, hbar, P[n_p - 1])       # P[-1]: the held input
    hn = hp + casadi.mtimes(L, y_f - casadi.mtimes(C, hp))
    P_next, u = planar.step(P, y_r)
    # the Luenberger observer's estimate for this sample is the one before its update
    r_used = planar.estimate(P) if planar.observer == "luenberger" else planar.estimate(P_next)
    state_next = casadi.vertcat(P_next, hn, r_used)
    merged = casadi.cse(casadi.vertcat(state_next, u))
    n_state = n_p + n_z + n_r
    prefix = f"{name}_coupled_{planar.observer}"
    step = casadi.Function(f"{prefix}_step", [state, meas], [merged[:n_state], merged[n_state]],
                           ["state", "meas"], ["state_next", "input"])
    meas0 = casadi.SX.sym("meas0", n_meas)
    P0 = planar.init(meas0[obs.reduced_row])
    z0 = casadi.DM(obs.initial_fiber(np.zeros(len(obs.fiber_rows))))
    pinv = casadi.DM(np.linalg.pinv(obs.C))
    y0_f = casadi.vertcat(*[meas0[int(i)] for i in obs.fiber_rows])
    h0 = z0 + casadi.mtimes(pinv, y0_f - casadi.mtimes(C, z0))
    init = casadi.Function(f"{prefix}_init", [meas0], [casadi.vertcat(P0, h0,
                                                                      planar.estimate(P0))],
                           ["meas0"], ["state"])
    # the pose: chart element at (r, phi^-1(hbar)), angles by atan2 (4.11)
    fiber, j = [], 0
    for is_angle in im.angular:
        if is_angle:
            fiber.append(casadi.atan2(hbar[j + 1], hbar[j]))
            j += 2
        else:
            fiber.append(hbar[j])
            j += 1
    q = [None] * len(im.coordinates)
    for k, idx in enumerate(obs.r_index):
        q[idx] = used[k]
    for k, idx in enumerate(obs.h_index):
        q[idx] = fiber[k]
    pose = obs.chart_pose(casadi.vertcat(*q))
    estimate = casadi.Function(f"{prefix}_estimate", [state], [pose], ["state"], ["pose"])
    layout = tuple([f"planar: {s}" for s in planar.state_layout]
                   + [f"hbar[{nm}]" for nm in im.names]
                   + [f"r_used[{s}]" for s in obs.state_symbols])
    functions = ObserverFunctions(name, f"coupled_{planar.observer}", init, step, estimate,
                                  n_meas, n_state, 1, layout, planar, obs)
    flip = read_flip(obs.spec, obs)
    if flip is not None:
        functions = replace(functions, flip=flip_state_function(functions, flip,
                                                                f"{prefix}_flip"),
                            flip_map=flip)
    return functions


def _docs(functions: ObserverFunctions, config: CodegenConfig) -> dict:
    obs = functions.reference
    base = planar_docs(obs.design, functions.planar, config)
    im = obs.immersion
    meas = "\n".join(f" *   measurement  meas[{i}] = {m} in {config.length_unit}"
                     for i, m in enumerate(im.measurement))
    poles = obs.options.fiber_poles
    gains = (f"poles {', '.join(f'{p:.4g}' for p in poles)} per {config.length_unit}"
             if poles else "steady-state Kalman gains")
    observer_doc = (f"coupled reduced/fiber observer (thesis 4.3.3). Reduced: the planar "
                    f"controller's {base['observer_doc']} Fiber: ({', '.join(im.fiber)}) "
                    f"immersed as hbar = ({', '.join(im.names)}), d hbar/dl = A(r) hbar; one "
                    f"sample predicts hbar with the reduced estimate and held input "
                    f"({METHOD_NAMES[obs.integrator]}), then "
                    f"hbar += L (y_fiber - C hbar), L from {gains}; the pose is the chart "
                    f"element at (r_hat, phi^-1(hbar)), angles by atan2.")
    return {**base, "observer_doc": observer_doc, "meas_doc": meas,
            "length_unit": config.length_unit,
            "init_doc": base["init_doc"] + " hbar: the measured fiber entries from meas0, "
                        "angles 0.",
            "state_doc": "\n".join(f" *   state[{i}] = {nm}" for i, nm in
                                   enumerate(functions.state_layout)),
            "estimate_fn": functions.estimate.name(), **_flip_docs(functions, config)}


def _flip_docs(functions: ObserverFunctions, config: CodegenConfig) -> dict:
    if functions.flip is None:
        return {"flip_decl": "", "flip_def": ""}
    flip, spec = functions.flip_map, functions.reference.spec
    coords = spec.chart.coordinates
    image = ", ".join(_affine_text(row, c, coords) for row, c in
                      zip(flip.coordinate_matrix, flip.coordinate_offset))
    meas = ", ".join(_affine_text(row, 0.0, [f"y{i}" for i in range(len(row))])
                     for row in flip.measurement_map)
    subst = {"name": functions.name, "NAME": functions.name.upper(),
             "flip_fn": functions.flip.name(),
             "flip_doc": f"({', '.join(coords)}) -> ({image}); the measurement y -> ({meas}); "
                         f"the EKF covariance P -> J P J^T."}
    return {"flip_decl": FLIP_DECLARATION.substitute(subst),
            "flip_def": FLIP_DEFINITION.substitute(subst)}


#: a coefficient this close to 0 (or to +-1) is written as absent (or as a bare sign)
_PRINTED_EXACT = 1e-12


def _affine_text(row, offset, names) -> str:
    terms = []
    for a, nm in zip(row, names):
        if abs(a) < _PRINTED_EXACT:
            continue
        terms.append(("-" if a < 0 else "+") + ("" if abs(abs(a) - 1) < _PRINTED_EXACT else
                                                f"{abs(a):.6g} ") + nm)
    if abs(offset) > _PRINTED_EXACT:
        terms.append(f"{offset:+.6g}")
    text = " ".join(terms).lstrip("+").strip() or "0"
    return text.replace(" +", " + ").replace(" -", " - ")


def codegen_observer(spec, out_dir, config: CodegenConfig | None = None, *, observer=None,
                     **options) -> CodegenResult:
    """Generate the coupled observer-controller of ``spec`` into ``out_dir``.

    ``observer`` is an already built :class:`~lie_reduce.observers.coupled.CoupledObserver`
    (saves the design's seconds); ``options`` override :class:`CodegenConfig` fields, and
    ``config.observer`` (``ekf`` / ``luenberger``) chooses the reduced observer.
    """
    config = replace(config or CodegenConfig(), **options)
    obs = observer or coupled_observer(spec)
    if config.observer is not None and config.observer != obs.planar.observer:
        obs = CoupledObserver(obs.spec, obs.design, reduced=config.observer)
    functions = observer_functions(obs, config.name)
    return write(obs.design, functions, out_dir, config, docs=_docs(functions, config),
                 templates=(HEADER_OBSERVER, SOURCE_OBSERVER))


class CompiledObserver(CompiledController):
    """:class:`CompiledController` with ``estimate(state) -> pose`` (``pose`` an alias)."""

    def __init__(self, library, result):
        super().__init__(library, result)
        self._estimate = getattr(self._lib, f"{result.name}_estimate")
        self._estimate.argtypes, self._estimate.restype = [self._dbl, self._dbl], None
        self._flip = getattr(self._lib, f"{result.name}_flip", None)
        if self._flip is not None:
            self._flip.argtypes, self._flip.restype = [self._dbl], None

    def estimate(self, state) -> np.ndarray:
        s = self._vector(state, self.n_state, "state")
        pose = np.zeros(12)
        self._estimate(s.ctypes.data_as(self._dbl), pose.ctypes.data_as(self._dbl))
        return pose

    pose = estimate

    def flip(self, state) -> np.ndarray:
        """``<name>_flip`` on a copy of ``state`` (needs the spec's ``flip:`` block)."""
        if self._flip is None:
            raise ValueError(f"{self.result.name} was generated without a flip: block")
        s = self._vector(state, self.n_state, "state")
        self._flip(s.ctypes.data_as(self._dbl))
        return s


def load_observer(result: CodegenResult, build_dir=None, flags=CFLAGS) -> CompiledObserver:
    """Compile and load a :func:`codegen_observer` result."""
    return CompiledObserver(compile_result(result, build_dir, flags, "lie_reduce_obs_"), result)


def compiled_observer(obs) -> CompiledObserver:
    """The generated C observer-controller of ``obs`` (a
    :class:`~lie_reduce.observers.coupled.CoupledObserver`), compiled once per spec file
    (path, modification time; :func:`lie_reduce.design.cache.per_file`) and reduced observer,
    so that every study of a process that runs it in the loop shares one library; a spec not
    read from a file is compiled each time."""
    def build() -> CompiledObserver:
        tmp = tempfile.TemporaryDirectory(prefix="lie_reduce_observer_")
        compiled = load_observer(codegen_observer(obs.spec, Path(tmp.name) / "src",
                                                  observer=obs), Path(tmp.name) / "build")
        compiled.workdir = tmp      # the directory lives as long as the library object
        return compiled
    return per_file(obs.spec.file, ("compiled observer", obs.planar.observer), build)

