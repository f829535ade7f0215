"""The coupled reduced-space and fiber-space observer of thesis 4.3.3 with the planar controller.

The planar controller (the design's EKF on ``r``, or with ``observer.reduced: luenberger`` the
thesis's observer (3.8) on ``s``, and its feedback, Chapter 3) estimates the reduced state
from the reduced measurement; the fiber observer (the immersion of
:mod:`~lie_reduce.observers.immersion`, a Luenberger observer (4.10)/(4.13)) estimates
``hbar`` from the fiber measurements, its model driven by the reduced estimate. One sample:

1. predict ``hbar`` over the sample with the reduced model and the fiber rates together
   (by the EKF's method, ``design.ekf_integrator`` in ``design.ekf_substeps`` steps), from
   the reduced estimate and input of the previous sample:
   this is (4.13) with the time-varying ``T(r~)`` (derived, in its correct row-scaled form);
2. correct ``hbar += L (y_fiber - C hbar)`` with the fiber measurements of this sample;
3. the planar controller's step with the reduced measurement: its estimate and the input.

``L`` is designed at the controller's target (``s = 0``), where the fiber model is the
linear time-invariant (4.8)-(4.9): poles placed (``observer.fiber_poles``) for
``hbar+ = (I - L C) Phi hbar``, or steady-state Kalman gains. The full pose estimate is the
chart element at ``(r~, phi^-1(hbar))`` with angles ``atan2(sin, cos)`` (4.11).

Example
-------
>>> obs = coupled_observer("derivations/needle_observer.yaml")
>>> m = obs.init([-3.0, 0.0, 0.0])
>>> m, u, code = obs.step(m, [-2.99, 0.01, 1.0])
>>> code, obs.pose(m).shape
(0, (12,))
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import casadi
import numpy as np
import sympy as sp

from lie_reduce.bridge import casadi_function, numeric_function
from lie_reduce.check import as_spec
from lie_reduce.design import cached
from lie_reduce.design.cache import per_file
from lie_reduce.design.observers import uniform_noise_variance
from lie_reduce.design.reference import ReferenceController
from lie_reduce.errors import SpecError
from lie_reduce.integrators import integrate
from lie_reduce.observers.immersion import derive_immersion
from lie_reduce.observers.options import read_observer_options

__all__ = ["CoupledObserver", "CoupledMemory", "coupled_observer", "fiber_gains"]


@dataclass
class CoupledMemory:
    """The planar controller's memory and the immersed fiber estimate."""

    planar: object
    hbar: np.ndarray
    reduced: np.ndarray      # the reduced estimate the controller used at this sample


def _expm(M):
    import scipy.linalg     # heavy: loaded on first use (spec checks and reductions never need it)
    return scipy.linalg.expm(M)


def fiber_gains(Phi, C, poles_continuous=None, step=1.0, noise_variance=1.0,
                process_std=1e-3) -> np.ndarray:
    """Filter-form gain ``L`` with ``eig((I - L C) Phi) = exp(poles * step)`` (or Kalman).

    ``(I - L C) Phi`` has the eigenvalues of ``Phi - (Phi L) C``, so ``M = Phi L`` is placed
    on the pair ``(Phi, C)`` and ``L = Phi^-1 M``.

    >>> Phi, C = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[1.0, 0.0]])
    >>> L = fiber_gains(Phi, C, [-0.5, -0.6])
    >>> np.allclose(sorted(np.linalg.eigvals((np.eye(2) - L @ C) @ Phi).real),
    ...             sorted(np.exp([-0.6, -0.5])))
    True
    """
    Phi, C = np.atleast_2d(Phi), np.atleast_2d(C)
    if poles_continuous is not None:
        import control      # heavy (python-control, about 3 s): only for placed fiber poles
        discrete = np.exp(np.asarray(poles_continuous, dtype=float) * step)
        M = np.asarray(control.place(Phi.T, C.T, discrete)).T
        return np.linalg.solve(Phi, M)
    import scipy.linalg     # heavy: loaded on first use
    n, m = Phi.shape[0], C.shape[0]
    Q = process_std ** 2 * np.eye(n)
    R = noise_variance * np.eye(m)
    P = scipy.linalg.solve_discrete_are(Phi.T, C.T, Q, R)     # prior covariance
    return P @ C.T @ np.linalg.inv(C @ P @ C.T + R)


class CoupledObserver:
    """Reference implementation (numpy + the CasADi model functions) of the coupled observer.

    ``reduced`` (``ekf`` or ``luenberger``) overrides the spec's ``observer.reduced``.
    """

    def __init__(self, spec, design=None, reduced: str | None = None):
        spec = as_spec(spec)
        self.spec = spec
        if design is None:
            # memoised by path and modification time: studies and codegen share one design
            design = cached(spec.file if Path(spec.file).is_file() else spec)
        self.design = design
        self.options = read_observer_options(spec)
        # reduced: ekf or luenberger overriding observer.reduced (itself design.observer's)
        self.planar = ReferenceController(self.design, reduced or self.options.reduced)
        self.immersion = im = derive_immersion(spec, self.design.reduction,
                                               self.options.measurement)
        fl, values = self.design.linearization, self.design.values
        self.state_symbols = tuple(fl.state)
        if tuple(map(str, fl.state)) != im.reduced:
            raise SpecError(f"the design's state {fl.state} is not the chart's reduced "
                            f"coordinates {im.reduced}", file=spec.file, field="chart")
        if len(im.reduced_rows) != 1 or sp.simplify(im.measurement[im.reduced_rows[0]]
                                                    - fl.output) != 0:
            raise SpecError(f"the measurement must contain the design's output {fl.output} "
                            f"exactly once as its only entry on the reduced space (it has "
                            f"{[str(im.measurement[i]) for i in im.reduced_rows]})",
                            file=spec.file, field="observer.measurement")
        extra = set(map(str, im.inputs)) - {self.design.input_name}
        if extra:
            raise SpecError(f"the fiber depends on inputs the planar controller does not set: "
                            f"{', '.join(sorted(extra))}", file=spec.file, field="system.inputs")
        self.n_meas = len(im.measurement)
        self.reduced_row = im.reduced_rows[0]
        self.fiber_rows = np.array(im.fiber_rows)
        self.C = np.array(im.C, dtype=float)
        u = sp.Symbol(self.design.input_name, real=True)
        r = list(fl.state)
        Z = list(im.symbols)
        rates = list(im.A * sp.Matrix(Z) + im.b)
        drift, field = self.design.system
        opt = self.design.options
        step, substeps, self.integrator = opt.step, opt.ekf_substeps, opt.ekf_integrator
        self.step_size = step
        joint = casadi_function("coupled_rates", list(drift) + rates, r + Z + [u], values)
        fieldf = casadi_function("coupled_field", list(field), r, values)
        rq, hz, uu = casadi.SX.sym("r", len(r)), casadi.SX.sym("hbar", len(Z)), casadi.SX.sym("u")

        def rhs(x):
            out = joint(casadi.vertcat(x, uu))
            return casadi.vertcat(out[:len(r)] + fieldf(x[:len(r)]) * uu, out[len(r):])
        # the EKF's integrator (design.ekf_integrator): reduced and fiber models step together
        x = integrate(rhs, casadi.vertcat(rq, hz), step, substeps, self.integrator)
        self.predict_function = casadi.Function("fiber_predict", [rq, hz, uu], [x[len(r):]],
                                                ["r", "hbar", "u"], ["hbar_next"])
        # the gains at the controller's target s = 0 (r*, u* with nu = 0)
        r_star, u_star = self.target()
        A_star = np.array(numeric_function(list(im.A), r + [u], values)(*r_star, u_star),
                          dtype=float).reshape(len(Z), len(Z))
        self.Phi = _expm(A_star * step)
        obs = np.linalg.matrix_rank(np.vstack([self.C @ np.linalg.matrix_power(self.Phi, k)
                                               for k in range(len(Z))]))
        if obs < len(Z):
            raise SpecError(f"the fiber ({', '.join(im.names)}) is not observable from "
                            f"{[str(im.measurement[i]) for i in im.fiber_rows]} at the target",
                            file=spec.file, field="observer.measurement")
        if self.options.fiber_poles is not None and len(self.options.fiber_poles) != len(Z):
            raise SpecError(f"observer.fiber_poles has {len(self.options.fiber_poles)} poles, "
                            f"the immersed fiber has {len(Z)} coordinates ({', '.join(im.names)})",
                            file=spec.file, field="observer.fiber_poles")
        self.L = fiber_gains(self.Phi, self.C, self.options.fiber_poles, step,
                             uniform_noise_variance(self.design.options.noise),
                             self.options.fiber_process_std)
        # chart element at (r, h): the pose estimate, R row-major then p
        q = spec.chart.symbols()
        entries = spec.group.flatten(spec.chart.element())
        self.chart_pose = casadi_function("chart_pose", entries, list(q), values)
        self.chart_pose_np = numeric_function(entries, list(q), values)   # numpy twin
        self.r_index = [im.coordinates.index(c) for c in im.reduced]
        self.h_index = [im.coordinates.index(c) for c in im.fiber]

    # -- derived pieces ---------------------------------------------------------------
    def target(self) -> tuple:
        """(r*, u*): the reduced state where s = 0 and the input holding it there (nu = 0)."""
        fl, values = self.design.linearization, self.design.values
        if fl.inverse is None:
            r_star = np.zeros(len(fl.state))
        else:
            r_star = np.array(numeric_function(list(fl.inverse), fl.s_symbols, values)(
                *np.zeros(fl.relative_degree)), dtype=float)
        a, b = numeric_function(list(fl.nu_terms), fl.state, values)(*r_star)
        return r_star, float(-a / b)

    def fiber_coordinates(self, hbar) -> np.ndarray:
        """phi^-1 on the immersed estimate: linear entries as they are, angles atan2 (4.11)."""
        out, j = [], 0
        for is_angle in self.immersion.angular:
            if is_angle:
                out.append(np.arctan2(hbar[j + 1], hbar[j]))
                j += 2
            else:
                out.append(hbar[j])
                j += 1
        return np.array(out)

    def initial_fiber(self, y_fiber) -> np.ndarray:
        """hbar at angle 0 and unmeasured entries 0, the measured ones set by least squares."""
        z0 = []
        for is_angle in self.immersion.angular:
            z0 += [1.0, 0.0] if is_angle else [0.0]
        z0 = np.array(z0)
        y = np.where(np.isfinite(y_fiber), y_fiber, 0.0)
        return z0 + np.linalg.pinv(self.C) @ (y - self.C @ z0)

    # -- the API ---------------------------------------------------------------------
    def init(self, meas0) -> CoupledMemory:
        y = np.asarray(meas0, dtype=float).ravel()
        planar = self.planar.init(float(y[self.reduced_row]))
        return CoupledMemory(planar, self.initial_fiber(y[self.fiber_rows]),
                             self.reduced_estimate(planar))

    def reduced_estimate(self, planar_memory) -> np.ndarray:
        """r~ of the planar memory: the EKF's q_hat, or q(s_hat saturated) (Luenberger)."""
        if self.planar.observer == "ekf":
            return np.array(planar_memory.estimate, dtype=float)
        return np.asarray(self.planar.q_of_s(*self.planar.saturate(planar_memory.estimate)),
                          dtype=float).ravel()

    def step(self, memory: CoupledMemory, meas):
        """One sample: (memory, input to hold, code); a non-finite meas gives code 1."""
        y = np.asarray(meas, dtype=float).ravel()
        if y.size != self.n_meas or not np.all(np.isfinite(y)):
            return memory, memory.planar.u, 1
        hp = np.asarray(self.predict_function(memory.reduced, memory.hbar, memory.planar.u),
                        dtype=float).ravel()
        hn = hp + self.L @ (y[self.fiber_rows] - self.C @ hp)
        # the Luenberger observer is in predictor form: its estimate for this sample is the
        # one it holds before the update (the one its input is computed from)
        used = None if self.planar.observer == "ekf" else self.reduced_estimate(memory.planar)
        planar, u, code = self.planar.step(memory.planar, float(y[self.reduced_row]))
        if code or not np.all(np.isfinite(hn)):
            return memory, memory.planar.u, code or 2
        used = self.reduced_estimate(planar) if used is None else used
        return CoupledMemory(planar, hn, used), u, 0

    def coordinates(self, memory: CoupledMemory) -> np.ndarray:
        """The estimated chart coordinates, in chart order."""
        q = np.zeros(len(self.immersion.coordinates))
        q[self.r_index] = memory.reduced
        q[self.h_index] = self.fiber_coordinates(memory.hbar)
        return q

    def pose(self, memory: CoupledMemory) -> np.ndarray:
        """The estimated pose, R row-major then p."""
        return np.asarray(self.chart_pose_np(*self.coordinates(memory)), dtype=float).ravel()


def coupled_observer(spec, design=None) -> CoupledObserver:
    """The coupled observer-controller of ``spec`` (path, YAML text or TaskSpec).

    Memoised for a spec read from a file (by path and modification time,
    :func:`lie_reduce.design.cache.per_file`), so the studies, ``codegen`` and tests build the
    design once per process; with a ``design`` given it is built anew.
    """
    spec = as_spec(spec)
    if design is not None:
        return CoupledObserver(spec, design)
    return per_file(spec.file, "coupled observer", lambda: CoupledObserver(spec))
