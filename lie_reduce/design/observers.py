"""Sampled-data gains and observers for a reduced single-input system.

The reduced system is ``dq/dl = f(q) + g(q) u`` with output ``y = h(q)``; ``l`` plays the role
of time (for the needle: insertion length), ``u`` is held over each sample interval ``step``.
Two estimation routes are offered:

* the thesis's Luenberger observer on the feedback-linearised state ``s`` (3.8), with gains
  tuned as a Kalman filter (:func:`luenberger_lqg`) and the estimator saturation of 3.4.1
  (:func:`saturate_estimate`);
* an :class:`ExtendedKalmanFilter` on ``q`` itself, propagating the nonlinear model with the
  commanded input. It keeps the roll estimate moving with the true roll, which is why it
  worked where the ``s``-observer lost the branch of the inverse map (needle campaign notes).

Symbolic expressions become numbers only through :mod:`lie_reduce.bridge`. Every result is
a frozen dataclass with ``to_json()``.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Mapping, Sequence

import casadi
import numpy as np

from lie_reduce.bridge import casadi_function
from lie_reduce.design import _linear
from lie_reduce.design._control import control
from lie_reduce.integrators import integrate

__all__ = ["DiscreteModel", "FeedbackGain", "ObserverGains", "ExtendedKalmanFilter",
           "discretize", "state_feedback", "discrete_feedback", "luenberger_lqg",
           "saturate_estimate", "uniform_noise_variance"]


def _jsonable(value):
    if isinstance(value, np.ndarray):
        if np.iscomplexobj(value):  # eigenvalues: [re, im] pairs, JSON has no complex numbers
            return [[float(v.real), float(v.imag)] for v in value.ravel()]
        return value.astype(float).tolist()
    if isinstance(value, (np.floating, np.integer)):
        return float(value)
    return value


class _Json:
    def to_json(self) -> dict:
        """The fields as a dict of plain floats, lists and strings (``json.dumps``-ready)."""
        return {f.name: _jsonable(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True)
class DiscreteModel(_Json):
    """Zero-order-hold discretisation; unpacks as ``Ad, Bd, Cd = model``.

    Attributes
    ----------
    Ad, Bd, Cd : numpy.ndarray
        The sampled ``x[k+1] = Ad x[k] + Bd u[k]``, ``y[k] = Cd x[k]``.
    step : float
        The sample interval.

    Examples
    --------
    >>> model = discretize([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], 0.5)
    >>> model.step, model.to_json()["Bd"]
    (0.5, [[0.125], [0.5]])
    """

    Ad: np.ndarray
    Bd: np.ndarray
    Cd: np.ndarray
    step: float

    def __iter__(self):
        return iter((self.Ad, self.Bd, self.Cd))


@dataclass(frozen=True)
class FeedbackGain(_Json):
    """``u = -K x``; ``poles`` are the closed-loop eigenvalues, ``step`` is None if continuous.

    Attributes
    ----------
    K : numpy.ndarray
        The gain, ``(inputs, states)``.
    poles : numpy.ndarray
        The closed-loop eigenvalues (of ``A - B K``, or ``Ad - Bd K`` when discrete).
    method : str
        How ``K`` was found: ``"place"``, ``"acker"``, ``"lqr"`` or ``"dlqr"``.
    step : float or None
        The sample interval of a discrete gain; None for a continuous one.

    Examples
    --------
    >>> state_feedback([[0.0]], [[1.0]], poles=[-2.0]).to_json()
    {'K': [[2.0]], 'poles': [-2.0], 'method': 'place', 'step': None}
    """

    K: np.ndarray
    poles: np.ndarray
    method: str
    step: float | None = None


@dataclass(frozen=True)
class ObserverGains(_Json):
    """Kalman-tuned Luenberger gains; unpacks as ``L, Ld = gains``.

    ``L`` is for ``ds~/dl = A s~ + B nu + L (y - C s~)``; ``Ld`` for the predictor
    ``s~[k+1] = Ad s~[k] + Bd nu[k] + Ld (y[k] - Cd s~[k])``.

    Attributes
    ----------
    L, Ld : numpy.ndarray
        The continuous and the discrete (predictor) gains.
    poles, poles_discrete : numpy.ndarray
        Eigenvalues of ``A - L C`` and of ``Ad - Ld Cd``.
    measurement_variance : float
        The variance of the uniform measurement noise, ``noise_bound**2 / 3``.
    process_density : numpy.ndarray
        ``Qc``, the process noise density.
    process_covariance_discrete : numpy.ndarray
        ``Qd``, the covariance the process noise adds over one sample.
    step : float
        The sample interval.

    Examples
    --------
    >>> gains = luenberger_lqg(np.diag([1.0], 1), np.eye(1, 2), noise_bound=1.0, step=1.0,
    ...                        process=1e-6)
    >>> gains.L.round(4).tolist(), round(gains.measurement_variance, 6)
    ([[0.0589], [0.0017]], 0.333333)
    """

    L: np.ndarray
    Ld: np.ndarray
    poles: np.ndarray
    poles_discrete: np.ndarray
    measurement_variance: float
    process_density: np.ndarray
    process_covariance_discrete: np.ndarray
    step: float

    def __iter__(self):
        return iter((self.L, self.Ld))


def _linalg():
    """scipy.linalg, loaded on first use (it is slow to import and only design needs it)."""
    import scipy.linalg     # heavy: loaded on first use
    return scipy.linalg


def _mat(a) -> np.ndarray:
    return np.atleast_2d(np.asarray(a, dtype=float))


def discretize(A, B, C, step: float) -> DiscreteModel:
    """Zero-order-hold discretisation of ``(A, B, C)`` (as ``control.c2d(..., "zoh")``).

    Parameters
    ----------
    A, B, C : array_like
        The continuous system ``dx/dt = A x + B u``, ``y = C x``.
    step : float
        The sample interval over which ``u`` is held.

    Returns
    -------
    DiscreteModel
        ``(Ad, Bd, Cd)`` and the step.

    Examples
    --------
    >>> Ad, Bd, Cd = discretize([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], 0.5)
    >>> Ad.tolist(), Bd.ravel().tolist()
    ([[1.0, 0.5], [0.0, 1.0]], [0.125, 0.5])
    """
    A, B, C = _mat(A), _mat(B), _mat(C)
    Ad, Bd = _linear.zoh(A, B, step)
    return DiscreteModel(Ad, Bd, np.array(C), float(step))


def _place(A, B, poles) -> tuple[np.ndarray, str]:
    try:
        if B.shape[1] == 1:     # what control.place computes, without importing control
            return _linear.place_one_input(A, B, poles), "place"
        return np.asarray(control.place(A, B, poles)), "place"
    except ValueError:
        # scipy's place_poles refuses poles repeated more than rank(B) times; Ackermann's
        # formula has no such limit for one input (it is ill-conditioned, but n is small here)
        if B.shape[1] != 1:
            raise
        return np.asarray(control.acker(A, B, poles)).reshape(1, -1), "acker"


def state_feedback(A, B, poles: Sequence | None = None, lqr: tuple | None = None
                   ) -> FeedbackGain:
    """Continuous gain ``K`` by pole placement (``poles``) or LQR (``lqr=(Q, R)``).

    Parameters
    ----------
    A, B : array_like
        The continuous system ``dx/dt = A x + B u``.
    poles : sequence of complex, optional
        The closed-loop poles to place (Ackermann's formula when repeated).
    lqr : tuple (Q, R), optional
        State and input weights of an LQR design. Give exactly one of ``poles`` and ``lqr``.

    Returns
    -------
    FeedbackGain
        ``K`` with ``u = -K x``, the closed-loop poles and the method.

    Raises
    ------
    ValueError
        Unless exactly one of ``poles`` and ``lqr`` is given.

    Examples
    --------
    >>> A = [[0.0, 1.0], [0.0, 0.0]]; B = [[0.0], [1.0]]
    >>> state_feedback(A, B, poles=[-1.0, -1.0]).K.round(6).tolist()
    [[1.0, 2.0]]
    >>> g = state_feedback(A, B, lqr=([[1.0, 0.0], [0.0, 0.0]], [[1.0]]))
    >>> g.method, g.K.round(6).tolist()
    ('lqr', [[1.0, 1.414214]])
    """
    A, B = _mat(A), _mat(B)
    if (poles is None) == (lqr is None):
        raise ValueError("give exactly one of poles= or lqr=(Q, R)")
    if poles is not None:
        K, method = _place(A, B, poles)
    else:
        K, method = np.asarray(control.lqr(A, B, *map(_mat, lqr))[0]), "lqr"
    return FeedbackGain(K, np.linalg.eigvals(A - B @ K), method)


def discrete_feedback(Ad, Bd, poles_continuous: Sequence | None = None,
                      step: float | None = None, dlqr: tuple | None = None) -> FeedbackGain:
    """Discrete gain ``Kd`` for ``x[k+1] = (Ad - Bd Kd) x[k]``.

    Continuous poles ``p`` are mapped to ``exp(p * step)`` (what the zero-order hold does to
    the open-loop poles), so the sampled loop has the time constants designed in continuous
    time; or ``dlqr=(Q, R)`` for a discrete LQR.

    Parameters
    ----------
    Ad, Bd : array_like
        The sampled system ``x[k+1] = Ad x[k] + Bd u[k]``.
    poles_continuous : sequence of complex, optional
        Continuous-time poles, mapped to ``exp(p * step)``; needs ``step``.
    step : float, optional
        The sample interval.
    dlqr : tuple (Q, R), optional
        Weights of a discrete LQR instead of poles.

    Returns
    -------
    FeedbackGain
        ``Kd``, the poles of ``Ad - Bd Kd``, the method and the step.

    Raises
    ------
    ValueError
        Unless exactly one of ``poles_continuous`` (with ``step``) and ``dlqr`` is given.

    Examples
    --------
    >>> Ad, Bd, _ = discretize([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], 1.0)
    >>> g = discrete_feedback(Ad, Bd, [-0.1, -0.2], step=1.0)
    >>> np.allclose(sorted(g.poles.real), np.exp([-0.2, -0.1]))
    True
    """
    Ad, Bd = _mat(Ad), _mat(Bd)
    if (poles_continuous is None) == (dlqr is None):
        raise ValueError("give exactly one of poles_continuous= (with step=) or dlqr=(Q, R)")
    if dlqr is not None:
        K, method = np.asarray(control.dlqr(Ad, Bd, *map(_mat, dlqr))[0]), "dlqr"
    elif step is None:
        raise ValueError("mapping continuous poles needs step=")
    else:
        K, method = _place(Ad, Bd, np.exp(np.asarray(poles_continuous, dtype=complex) * step))
    return FeedbackGain(K, np.linalg.eigvals(Ad - Bd @ K), method, float(step) if step else None)


def _van_loan(A, Qc, step):
    """Covariance ``int_0^step e^{At} Qc e^{A't} dt`` added by white noise over one sample."""
    n = A.shape[0]
    M = _linalg().expm(np.block([[-A, Qc], [np.zeros((n, n)), A.T]]) * step)
    Qd = M[n:, n:].T @ M[:n, n:]  # e^{A step} times the upper-right block
    return (Qd + Qd.T) / 2


def uniform_noise_variance(bound: float) -> float:
    """The variance ``bound**2 / 3`` of noise uniform on ``[-bound, bound]``.

    The measurement noise of a spec (``design.noise``) is a bound: every Kalman filter of the
    package (the EKF, the stationary gains of (3.8), the coupled observer's fiber gains)
    takes this variance for it.

    Parameters
    ----------
    bound : float
        The noise bound ``b``.

    Returns
    -------
    float
        ``b**2 / 3``.

    Examples
    --------
    >>> uniform_noise_variance(3.0)
    3.0
    """
    return bound ** 2 / 3


def luenberger_lqg(A, C, noise_bound: float, step: float, process, G=None) -> ObserverGains:
    """Observer gains for (3.8) as a stationary Kalman filter.

    Parameters
    ----------
    A, C : array_like
        The (linearised) dynamics and output, e.g. the chain integrator (3.7).
    noise_bound : float
        Measurement noise is uniform on ``[-noise_bound, noise_bound]``: variance ``b^2 / 3``.
    step : float
        Sample interval. The continuous filter sees the sampled measurement as white noise
        of density ``variance * step``; the discrete one sees ``variance`` per sample.
    process : float or array_like
        Process noise density ``Qc`` on ``G w`` (a float means ``Qc = process * I``).
    G : array_like, optional
        Noise input matrix, identity by default.

    Returns
    -------
    ObserverGains
        ``L`` and ``Ld`` with their poles and the noise model used.

    Examples
    --------
    >>> A = np.diag([1.0, 1.0], 1); C = np.eye(1, 3)
    >>> L, Ld = luenberger_lqg(A, C, noise_bound=1.0, step=1.0, process=1e-6)
    >>> Ad = discretize(A, np.zeros((3, 1)), C, 1.0).Ad
    >>> bool(max(abs(np.linalg.eigvals(Ad - Ld @ C))) < 1)
    True
    """
    A, C = _mat(A), _mat(C)
    n = A.shape[0]
    G = np.eye(n) if G is None else _mat(G)
    Qc = np.atleast_2d(np.asarray(process, dtype=float))
    if Qc.size == 1:
        Qc = float(Qc.ravel()[0]) * np.eye(G.shape[1])
    var = uniform_noise_variance(noise_bound)
    Rd = var * np.eye(C.shape[0])
    L = _linear.lqe(A, G, C, Qc, Rd * step)
    model = discretize(A, np.zeros((n, 1)), C, step)
    Qd = _van_loan(A, G @ Qc @ G.T, step)
    Ld = _linear.dlqe(model.Ad, np.eye(n), model.Cd, Qd, Rd)
    return ObserverGains(L, Ld, np.linalg.eigvals(A - L @ C),
                         np.linalg.eigvals(model.Ad - Ld @ model.Cd), float(var), Qc, Qd,
                         float(step))


def saturate_estimate(s, lower, upper) -> np.ndarray:
    """Project an estimate onto the box ``lower <= s <= upper`` (estimator saturation, 3.4.1).

    The box is where the inverse of the linearising change of coordinates is defined; for
    a box the Euclidean projection is the entry-wise clip, and it keeps each entry's sign,
    so feedback on the saturated estimate changes the input's size and not its direction.

    Parameters
    ----------
    s : array_like
        The estimate.
    lower, upper : array_like
        The box, entry-wise (``-inf``/``inf`` where an entry is free).

    Returns
    -------
    numpy.ndarray
        ``s`` clipped to the box.

    Raises
    ------
    ValueError
        When some ``lower`` entry exceeds its ``upper``.

    Examples
    --------
    >>> saturate_estimate([0.0, 1.5, 0.0], [-np.inf, -1.0, -1.0], [np.inf, 1.0, 1.0]).tolist()
    [0.0, 1.0, 0.0]
    """
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if np.any(lower > upper):
        raise ValueError("saturation box has lower > upper")
    return np.clip(np.asarray(s, dtype=float), lower, upper)


def _solve(S, B):
    """S^-1 B; for one measurement a division, as generated code does it."""
    return B / S if S.shape == (1, 1) else casadi.solve(S, B)


def _joseph(q, P, innovation, H, R, solve, eye):
    """Kalman update in Joseph form (stays symmetric PSD under rounding); numpy or CasADi."""
    K = solve(H @ P @ H.T + R, H @ P).T
    IKH = eye - K @ H
    return q + K @ innovation, IKH @ P @ IKH.T + K @ R @ K.T


class ExtendedKalmanFilter:
    """EKF on the reduced coordinates ``q`` of ``dq/dl = f(q) + g(q) u``, ``y = h(q)``.

    The one-sample model is a fixed-step integrator (RK4 by default) built in CasADi, so code generation can reuse
    :attr:`step_function` ``(q, u) -> q+``, :attr:`jacobian_function` ``(q, u) -> dq+/dq``,
    :attr:`output_function` ``q -> y``, :attr:`output_jacobian_function` ``q -> dy/dq`` and
    :attr:`filter_function` ``(q, P, u, y) -> (q+, P+)`` (a whole step, no NaN guard).

    Parameters
    ----------
    coordinates : sequence of sympy.Symbol
        The reduced coordinates q.
    drift, input_field : sequences of sympy expressions
        ``f`` and ``g``, one entry per coordinate.
    output : sympy expression (or a sequence of them)
        ``h``, the measured function(s) of q.
    params : mapping
        Parameter symbol -> value, substituted through :mod:`lie_reduce.bridge`.
    step : float
        The sample interval over which ``u`` is held.
    measurement_variance, process_covariance, initial_covariance : array_like
        ``R``, ``Q`` (added per step), ``P0`` (kept as :attr:`initial_covariance`).
    substeps : int
        Integrator steps per sample.
    integrator : {"rk4", "midpoint", "euler"}
        The one-step method of the model (default ``rk4``).
        A stage costs one evaluation of ``f`` and ``g`` (for the needle, its sines and cosines);
        over a sample short against the loop's time constants, the lower orders' error is far
        below the measurement noise, and their generated step is cheaper.

    Examples
    --------
    >>> import sympy as sp
    >>> x, b, c, k = sp.symbols("x beta gamma kappa", real=True)
    >>> f = (sp.sin(b), k * sp.sin(c), -k * sp.cos(c) * sp.tan(b))
    >>> ekf = ExtendedKalmanFilter((x, b, c), f, (0, 0, 1), x, {k: 1 / 122}, 1.0,
    ...                            measurement_variance=1 / 3, process_covariance=np.zeros((3, 3)),
    ...                            initial_covariance=np.diag([9.0, 0.03, 0.3]))
    >>> q, P = ekf.step(np.zeros(3), ekf.initial_covariance, 0.01, 0.2)
    >>> q.shape, bool(P[0, 0] < 9.0)
    ((3,), True)
    >>> ekf.step_checked(q, P, 0.01, float("nan"))[2]     # a NaN measurement is rejected
    False
    """

    def __init__(self, coordinates, drift, input_field, output, params: Mapping, step: float,
                 *, measurement_variance, process_covariance, initial_covariance,
                 substeps: int = 4, integrator: str = "rk4"):
        coordinates = list(coordinates)
        outputs = list(output) if isinstance(output, (list, tuple)) else [output]
        n, m = len(coordinates), len(outputs)
        self.n, self.m, self.step_size, self.substeps = n, m, float(step), int(substeps)
        self.R = np.asarray(measurement_variance, dtype=float).reshape(m, m)
        self.Q = np.asarray(process_covariance, dtype=float).reshape(n, n)
        self.initial_covariance = np.asarray(initial_covariance, dtype=float).reshape(n, n)
        self.rejections = 0  # measurements or steps refused since construction

        f = casadi_function("drift", drift, coordinates, params)
        g = casadi_function("input_field", input_field, coordinates, params)
        h = casadi_function("output", outputs, coordinates, params)
        q, u = casadi.SX.sym("q", n), casadi.SX.sym("u")
        rhs = lambda z: f(z) + g(z) * u  # noqa: E731  (u constant over the step: ZOH)
        z = integrate(rhs, q, self.step_size, self.substeps, integrator)
        self.integrator = integrator
        A, y = casadi.jacobian(z, q), h(q)
        H = casadi.jacobian(y, q)
        F = casadi.Function
        self.step_function = F("ekf_model", [q, u], [z], ["q", "u"], ["q_next"])
        self.jacobian_function = F("ekf_model_jacobian", [q, u], [A], ["q", "u"], ["dq_next_dq"])
        self.output_function = F("ekf_output", [q], [y], ["q"], ["y"])
        self.output_jacobian_function = F("ekf_output_jacobian", [q], [H], ["q"], ["dy_dq"])
        # model and Jacobian in one call: from Python the cost is mostly call overhead
        self.predict_function = F("ekf_predict", [q, u], [z, A])
        self.observe_function = F("ekf_observe", [q], [y, H])
        P, ym = casadi.SX.sym("P", n, n), casadi.SX.sym("y", m)
        zP = A @ P @ A.T + self.Q
        yz, Hz = self.observe_function(z)
        qn, Pn = _joseph(z, zP, ym - yz, Hz, self.R, casadi.solve, casadi.SX.eye(n))
        self.filter_function = F("ekf_step", [q, P, u, ym], [qn, Pn], ["q", "P", "u", "y"],
                                 ["q_next", "P_next"])
        # the same step as generated code evaluates it (scalar order, 1 x 1 solve as a
        # division, symmetrised): step_checked uses it, so the Python reference and the C
        # agree to rounding (numpy's BLAS orders the sums differently)
        Ps = casadi.SX.sym("P", n, n)
        qp_s, A_s = self.predict_function(q, u)
        Pp_s = casadi.mtimes(casadi.mtimes(A_s, Ps), A_s.T) + casadi.DM(self.Q)
        yp_s, H_s = self.observe_function(qp_s)
        qn_s, Pn_s = _joseph(qp_s, Pp_s, ym - yp_s, H_s, casadi.DM(self.R), _solve,
                             casadi.DM.eye(n))
        self._full_step = F("ekf_full_step", [q, Ps, u, ym], [qp_s, Pp_s, qn_s,
                                                              (Pn_s + Pn_s.T) / 2])

    def predict(self, q, P, u: float) -> tuple[np.ndarray, np.ndarray]:
        """Propagate the estimate over one sample with the commanded ``u``.

        Parameters
        ----------
        q : array_like
            The estimate, length ``n``.
        P : array_like
            Its covariance, ``(n, n)``.
        u : float
            The input held over the sample.

        Returns
        -------
        q : numpy.ndarray
            The predicted estimate.
        P : numpy.ndarray
            The predicted covariance (``Q`` added).

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x", real=True)
        >>> ekf = ExtendedKalmanFilter((x,), (0,), (1,), x, {}, 1.0, measurement_variance=1.0,
        ...                            process_covariance=[[0.0]], initial_covariance=[[1.0]])
        >>> ekf.predict(np.zeros(1), ekf.initial_covariance, 0.5)
        (array([0.5]), array([[1.]]))
        """
        qp, A = self.predict_function(np.asarray(q, dtype=float), float(u))
        A = np.asarray(A)
        return np.asarray(qp).ravel(), A @ np.asarray(P, dtype=float) @ A.T + self.Q

    def update(self, q, P, y) -> tuple[np.ndarray, np.ndarray, bool]:
        """Correct with measurement ``y``; a non-finite ``y`` is rejected: ``(q, P, False)``.

        Parameters
        ----------
        q : array_like
            The (predicted) estimate, length ``n``.
        P : array_like
            Its covariance, ``(n, n)``.
        y : array_like
            The measurement, length ``m``.

        Returns
        -------
        q : numpy.ndarray
            The corrected estimate.
        P : numpy.ndarray
            Its covariance (Joseph form, symmetrised).
        accepted : bool
            False when ``y`` or the result is not finite (``q``, ``P`` returned unchanged).

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x", real=True)
        >>> ekf = ExtendedKalmanFilter((x,), (0,), (1,), x, {}, 1.0, measurement_variance=1.0,
        ...                            process_covariance=[[0.0]], initial_covariance=[[1.0]])
        >>> ekf.update(np.array([0.5]), np.eye(1), [1.5])
        (array([1.]), array([[0.5]]), True)
        >>> ekf.update(np.array([0.5]), np.eye(1), [float("nan")])
        (array([0.5]), array([[1.]]), False)
        """
        q, P = np.asarray(q, dtype=float), np.asarray(P, dtype=float)
        y = np.asarray(y, dtype=float).ravel()
        if y.size != self.m or not np.all(np.isfinite(y)):
            return q, P, False
        yp, H = self.observe_function(q)
        qn, Pn = _joseph(q, P, y - np.asarray(yp).ravel(), np.asarray(H), self.R,
                         np.linalg.solve, np.eye(self.n))
        if not (np.all(np.isfinite(qn)) and np.all(np.isfinite(Pn))):
            return q, P, False
        return qn, (Pn + Pn.T) / 2, True

    def step_checked(self, q, P, u: float, y) -> tuple[np.ndarray, np.ndarray, bool]:
        """Predict with ``u``, then update with ``y`` (measured at the new sample).

        A non-finite ``y`` is skipped (prediction only, as for a
        missed frame); a non-finite input, estimate or prediction returns ``(q, P)``
        unchanged. Either way ``accepted`` is False and :attr:`rejections` counts it.

        Parameters
        ----------
        q : array_like
            The estimate, length ``n``.
        P : array_like
            Its covariance, ``(n, n)``.
        u : float
            The input held over the sample.
        y : array_like
            The measurement at the new sample, length ``m``.

        Returns
        -------
        q : numpy.ndarray
            The new estimate.
        P : numpy.ndarray
            Its covariance.
        accepted : bool
            Whether the measurement was used.

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x", real=True)
        >>> ekf = ExtendedKalmanFilter((x,), (0,), (1,), x, {}, 1.0, measurement_variance=1.0,
        ...                            process_covariance=[[0.0]], initial_covariance=[[1.0]])
        >>> ekf.step_checked(np.zeros(1), ekf.initial_covariance, 0.5, [1.5])
        (array([1.]), array([[0.5]]), True)
        """
        q, P = np.asarray(q, dtype=float), np.asarray(P, dtype=float)
        ok = bool(np.isfinite(u) and np.all(np.isfinite(q)) and np.all(np.isfinite(P)))
        y_arr = np.asarray(y, dtype=float).ravel()
        if ok and y_arr.size == self.m and np.all(np.isfinite(y_arr)):
            qp, Pp, qn, Pn = (np.asarray(v) for v in self._full_step(q, P, float(u), y_arr))
            qp = qp.ravel()
            if np.all(np.isfinite(qn)) and np.all(np.isfinite(Pn)):
                return qn.ravel(), Pn, True
            if not (np.all(np.isfinite(qp)) and np.all(np.isfinite(Pp))):
                self.rejections += 1
                return q, P, False
            self.rejections += 1       # the update failed: keep the prediction
            return qp, Pp, False
        if ok:
            qp, Pp = self.predict(q, P, u)
            ok = bool(np.all(np.isfinite(qp)) and np.all(np.isfinite(Pp)))
        if not ok:
            self.rejections += 1
            return q, P, False
        self.rejections += 1           # a missed measurement: prediction only
        return qp, Pp, False

    def step(self, q, P, u: float, y) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`step_checked` without the flag.

        Parameters
        ----------
        q : array_like
            The estimate, length ``n``.
        P : array_like
            Its covariance, ``(n, n)``.
        u : float
            The input held over the sample.
        y : array_like
            The measurement at the new sample, length ``m``.

        Returns
        -------
        q : numpy.ndarray
            The new estimate.
        P : numpy.ndarray
            Its covariance.

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x", real=True)
        >>> ekf = ExtendedKalmanFilter((x,), (0,), (1,), x, {}, 1.0, measurement_variance=1.0,
        ...                            process_covariance=[[0.0]], initial_covariance=[[1.0]])
        >>> ekf.step(np.zeros(1), ekf.initial_covariance, 0.5, [1.5])
        (array([1.]), array([[0.5]]))
        """
        return self.step_checked(q, P, u, y)[:2]
