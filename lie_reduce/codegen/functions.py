"""The CasADi functions of a design's discrete controller: ``init`` and one whole ``step``.

One sample of :class:`~lie_reduce.design.reference.ReferenceController` (observer update,
estimator saturation, input transform, input clip) is built as ONE CasADi ``Function``
``step(state, y) -> (state_next, u)`` from the same pieces the reference uses: its gains,
covariances and EKF model (``ExtendedKalmanFilter.predict_function`` /
``observe_function``, the Joseph update of :func:`~lie_reduce.design.observers._joseph` with
only the upper triangles of the symmetric products computed), and the sympy expressions of the
feedback linearisation through :func:`lie_reduce.bridge.casadi_function`. The generated C
calls this function; :class:`CasadiController` calls it from Python.

The ``state`` array (the C API's controller memory) is

* ``ekf``: ``q_hat`` (n), the upper triangle of ``P`` row by row (n (n + 1) / 2), the held ``u``;
* ``luenberger``: ``s_hat`` (the predictor-form estimate, k entries), the held ``u``.

The finiteness guards are not part of the function: the C wrapper (and
:class:`CasadiController`) reject a non-finite measurement before the call and a non-finite
result after it, leaving the memory untouched.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi
import numpy as np

from lie_reduce.bridge import casadi_function
from lie_reduce.codegen.rewrite import cheapen
from lie_reduce.design.reference import ReferenceController, bound_expressions

__all__ = ["ControllerFunctions", "controller_functions", "bound_expressions",
           "CasadiController"]


def _triangle_indices(n):
    return [(i, j) for i in range(n) for j in range(i, n)]


def _congruence(M, P):
    """``M P M^T`` for a symmetric ``P``: the upper triangle computed, the lower its mirror.

    The same sums as the full product for the upper entries; the full product computes each
    off-diagonal entry twice (and the reference averages the two, equal to rounding).
    """
    MP = casadi.mtimes(M, P)
    n = M.shape[0]
    out = casadi.SX(n, n)
    for i, j in _triangle_indices(n):
        out[i, j] = casadi.mtimes(MP[i, :], M[j, :].T)
        out[j, i] = out[i, j]
    return out


def _joseph_symmetric(q, P, innovation, H, R):
    """The Joseph-form update of :func:`~lie_reduce.design.observers._joseph`, symmetric.

    ``(I - K H) P (I - K H)^T + K R K^T`` by :func:`_congruence` (upper triangles only), and
    for one measurement the gain by one division (as LAPACK solves a 1 x 1 system).
    """
    S = casadi.mtimes(casadi.mtimes(H, P), H.T) + R
    PHt = casadi.mtimes(P, H.T)
    K = PHt / S if S.shape == (1, 1) else casadi.solve(S, PHt.T).T
    IKH = casadi.DM.eye(P.shape[0]) - casadi.mtimes(K, H)
    return (q + casadi.mtimes(K, innovation),
            _congruence(IKH, P) + _congruence(K, R))


@dataclass(frozen=True)
class ControllerFunctions:
    """The CasADi functions of one controller and the layout of its memory."""

    name: str
    observer: str
    init: casadi.Function          # (y0) -> state, y0 finite (the C wrapper maps NaN to 0)
    step: casadi.Function          # (state, y) -> (state_next, u)
    n_meas: int
    n_state: int
    n_input: int
    state_layout: tuple            # a name per state entry
    reference: ReferenceController
    estimate: casadi.Function | None = None   # (state) -> the reduced estimate q the input uses

    def memory_to_state(self, memory) -> np.ndarray:
        """The reference's :class:`~lie_reduce.design.reference.Memory` as a state array."""
        parts = [np.asarray(memory.estimate, dtype=float).ravel()]
        if self.observer == "ekf":
            P = np.asarray(memory.covariance, dtype=float)
            parts.append(np.array([P[i, j] for i, j in _triangle_indices(P.shape[0])]))
        parts.append([memory.u])
        return np.concatenate(parts)


def controller_functions(design, observer: str | None = None, name: str | None = None
                         ) -> ControllerFunctions:
    """Build ``init`` and ``step`` for ``design`` with ``observer`` (default: the design's)."""
    ref = ReferenceController(design, observer)
    observer = ref.observer
    name = name or design.reduction.spec.name
    fl, opt = design.linearization, design.options
    theta = list(ref.estimated)        # estimated parameters: arguments after the state
    values = {key: v for key, v in design.values.items() if key not in ref.estimated}
    n, k = len(fl.state) + len(theta), fl.relative_degree
    s_of_q = casadi_function("s_of_q", list(fl.coordinates), list(fl.state) + theta, values)
    q_of_s = casadi_function("q_of_s", list(fl.inverse), list(fl.s_symbols) + theta, values)
    ab = casadi_function("ab", list(fl.nu_terms), list(fl.state) + theta, values)
    bounds = [None if b is None else casadi_function(
        f"bound_{j}", list(b), list(fl.s_symbols[:j]) + theta, values)
        for j, b in enumerate(bound_expressions(fl, opt.s_limit))]
    Kd = casadi.DM(ref.Kd.reshape(1, -1))
    limit = float(ref.input_limit)

    def saturate(s, th):
        out = []
        for j in range(k):
            sj = s[j]
            if bounds[j] is not None:
                args = casadi.vertcat(*out, th) if (j or th.numel()) else casadi.SX(0, 1)
                lohi = bounds[j](args)
                lo, hi = lohi[0], lohi[1]
                sj = casadi.fmin(casadi.fmax(sj, casadi.fmin(lo, hi)), casadi.fmax(lo, hi))
            out.append(sj)
        return casadi.vertcat(*out)

    def nu(s, th):
        # the reference's cascade of saturated demands (ReferenceController.nu)
        K = [float(v) for v in ref.Kd]
        if any(v == 0 for v in K[1:]):
            return casadi.mtimes(-Kd, s)
        demand = 0.0
        for j in range(1, k):
            demand = -K[j - 1] * (s[j - 1] - demand) / K[j]
            lo = hi = None
            if bounds[j] is not None:
                lohi = bounds[j](casadi.vertcat(s[:j], th))
                lo, hi = casadi.fmin(lohi[0], lohi[1]), casadi.fmax(lohi[0], lohi[1])
            limit_j = None if ref.demand_limits is None else ref.demand_limits[j]
            if limit_j is not None:   # the reference's max(lo, -L), min(hi, L), one clip
                lo = -limit_j if lo is None else casadi.fmax(lo, -limit_j)
                hi = limit_j if hi is None else casadi.fmin(hi, limit_j)
            if lo is not None:
                demand = casadi.fmin(casadi.fmax(demand, lo), hi)
        return -K[-1] * (s[k - 1] - demand)

    def control(s, q, th):
        a_b = ab(q)                   # q carries the estimated parameters after the state
        u = (nu(s, th) - a_b[0]) / a_b[1]
        if np.isfinite(limit):
            u = casadi.fmin(casadi.fmax(u, -limit), limit)
        return u

    y = casadi.SX.sym("y", 1)
    y0 = casadi.SX.sym("y0", 1)
    if observer == "ekf":
        ekf = ref.ekf
        tri = _triangle_indices(n)
        n_state = n + len(tri) + 1
        state = casadi.SX.sym("state", n_state)
        q, u_held = state[:n], state[n_state - 1]
        P = casadi.SX(n, n)
        for idx, (i, j) in enumerate(tri):
            P[i, j] = state[n + idx]
            P[j, i] = state[n + idx]
        qp, A = ekf.predict_function(q, u_held)
        Pp = _congruence(A, P) + casadi.DM(ekf.Q)
        yp, H = ekf.observe_function(qp)
        qn, Pn = _joseph_symmetric(qp, Pp, y - yp, H, casadi.DM(ekf.R))
        th = qn[len(fl.state):]
        s = saturate(s_of_q(qn), th)
        u = control(s, qn, th)
        state_next = casadi.vertcat(qn, *[Pn[i, j] for i, j in tri], u)
        P0 = ekf.initial_covariance
        init_state = casadi.vertcat(y0, casadi.DM.zeros(len(fl.state) - 1, 1),
                                    casadi.DM(ref.theta0.reshape(-1, 1)),
                                    casadi.DM([P0[i, j] for i, j in tri]), 0.0)
        layout = tuple([f"q_hat[{sym}]" for sym in list(fl.state) + theta]
                       + [f"P[{i}][{j}]" for i, j in tri] + ["u_held"])
        estimate = state[:n]
    else:
        Ad, Bd = casadi.DM(ref.Ad), casadi.DM(ref.Bd.reshape(-1, 1))
        Cd, Ld = casadi.DM(ref.Cd.reshape(1, -1)), casadi.DM(ref.Ld.reshape(-1, 1))
        n_state = k + 1
        state = casadi.SX.sym("state", n_state)
        none = casadi.SX(0, 1)
        s = saturate(state[:k], none)
        q_hat = q_of_s(s)
        u = control(s, q_hat, none)
        a_b = ab(q_hat)
        nu_applied = a_b[0] + a_b[1] * u      # the nu of the input actually applied
        s_next = casadi.mtimes(Ad, s) + Bd * nu_applied + Ld * (y - casadi.mtimes(Cd, s))
        state_next = casadi.vertcat(s_next, u)
        init_state = casadi.vertcat(y0, casadi.DM.zeros(k - 1, 1), 0.0)
        layout = tuple([f"s_hat[{sym}]" for sym in fl.s_symbols] + ["u_held"])
        estimate = q_hat
    prefix = f"{name}_{observer}"
    # merge the subexpressions built twice (the model's sin/cos and its Jacobian's): the
    # same operations on the same numbers, about half the trigonometric calls
    merged = casadi.cse(casadi.vertcat(state_next, u))
    state_next, u = merged[:n_state], merged[n_state]
    # tan as sin/cos and shared denominators as one reciprocal: fewer libm calls and divisions
    step = cheapen(casadi.Function(f"{prefix}_step", [state, y], [state_next, u],
                                   ["state", "meas"], ["state_next", "input"]))
    init = casadi.Function(f"{prefix}_init", [y0], [init_state], ["meas0"], ["state"])
    estimate_fn = casadi.Function(f"{prefix}_reduced_estimate", [state], [estimate], ["state"],
                                  ["q_hat"])
    return ControllerFunctions(name, observer, init, step, 1, n_state, 1, layout, ref,
                               estimate_fn)


class CasadiController:
    """The generated step called from Python through CasADi: the C API's semantics.

    ``init(y0) -> state``; ``step(state, y) -> (state, u, code)``, code 1 for a non-finite
    measurement and 2 for a non-finite result, the state returned untouched in both cases.
    """

    def __init__(self, functions: ControllerFunctions):
        self.functions = functions
        self._step, self._init = functions.step, functions.init

    def init(self, y0: float) -> np.ndarray:
        y0 = float(y0) if np.isfinite(y0) else 0.0
        return np.asarray(self._init(y0), dtype=float).ravel()

    def step(self, state, y: float):
        state = np.asarray(state, dtype=float)
        if not np.isfinite(y):
            return state, float(state[-1]), 1
        nxt, u = self._step(state, float(y))
        nxt = np.asarray(nxt, dtype=float).ravel()
        u = float(u)
        if not (np.all(np.isfinite(nxt)) and np.isfinite(u)):
            return state, float(state[-1]), 2
        return nxt, u, 0
