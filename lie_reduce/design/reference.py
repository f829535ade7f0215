"""The discrete observer-based controller of a design, in Python: the reference implementation.

One object per controller, with the shape of the generated C API (issue 5): ``init(y0)`` gives
the controller memory, ``step(memory, y)`` updates the observer with one measurement and
returns the input to hold over the next sample. Two observers, as the spec chooses:

* ``luenberger``: the thesis's observer on the linearised state s (3.8), discrete predictor
  form, with the estimator saturation of 3.4.1: each s_j is clipped so that the inverse map's
  arcsine arguments stay within ``s_limit`` (derived from the inverse map, not typed);
* ``ekf``: an extended Kalman filter on the reduced state q, propagated with the input that was
  actually commanded; s = s(q_hat), saturated the same way.

Then nu = -K_d s_sat and u = (nu - a(q)) / b(q) through the inverse maps, clipped to
``input_limit``. A non-finite measurement leaves the memory unchanged and returns code 1.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from lie_reduce.bridge import numeric_function
from lie_reduce.design import DesignError
from lie_reduce.design.observers import ExtendedKalmanFilter, uniform_noise_variance


@dataclass
class Memory:
    """What the controller keeps between samples (the C API's ``state`` array)."""

    estimate: np.ndarray        # s_hat (luenberger) or q_hat (ekf)
    covariance: np.ndarray | None
    u: float                    # the input held over the current sample


def bound_expressions(fl, limit: float) -> list:
    """For each s_j, sympy ``(lo, hi)`` in s_1..s_{j-1} keeping the inverse map defined, or None.

    Each arcsine / arccosine argument in q(s) must stay within [-limit, limit]; the argument
    that involves s_j last is solved for s_j at +-limit (it is monotone in s_j for the chain's
    triangular inverse, e.g. s3 / (kappa sqrt(1 - s2^2))). Code generation uses the same
    expressions, so the C and the reference saturate alike.
    """
    return list(_bound_expressions(tuple(fl.inverse), fl.s_symbols, limit))


@lru_cache(maxsize=64)
def _bound_expressions(inverse: tuple, S: tuple, limit: float) -> tuple:
    # memoised: code generation asks for the bounds of the design it has just built the
    # reference controller of (the same solves twice), and sympy's solve is slow
    out = []
    for j, s in enumerate(S):
        lo = hi = None
        for q in inverse:
            for atom in sp.preorder_traversal(q):
                if isinstance(atom, (sp.asin, sp.acos)) and s in atom.args[0].free_symbols \
                        and not (atom.args[0].free_symbols & set(S[j + 1:])):
                    ends = [sp.solve(sp.Eq(atom.args[0], side * limit), s) for side in (-1, 1)]
                    if all(len(e) == 1 for e in ends):
                        lo, hi = ends[0][0], ends[1][0]
        out.append(None if lo is None else (lo, hi))
    return tuple(out)


def _bounds(fl, limit: float, values: dict, theta=()) -> list:
    """:func:`bound_expressions` as numpy callables of s_1..s_{j-1} (then ``theta``, the
    parameters the observer estimates)."""
    S = fl.s_symbols
    return [None if b is None else numeric_function(list(b), list(S[:j]) + list(theta), values)
            for j, b in enumerate(bound_expressions(fl, limit))]


def estimated_parameters(design, observer: str) -> tuple:
    """The parameter symbols the EKF estimates (``design.ekf_estimate``), in spec order."""
    names = design.options.ekf_estimate if observer == "ekf" else ()
    return tuple(sym for sym in design.values if str(sym) in names)


def ekf_noise(design, theta) -> tuple[np.ndarray, np.ndarray]:
    """The EKF's initial and per-sample process standard deviations, estimated parameters last.

    Defaults: the output known to the measurement noise, the other coordinates to about 30
    degrees, process 1e-4; an estimated parameter starts at its nominal value with the spread
    of its ``uncertain:`` interval (uniform: width / sqrt(12)), else 10 % of it, and no process
    noise (a constant).
    """
    opt, n = design.options, len(design.linearization.state)
    p0 = list(opt.ekf_initial_std or [opt.noise] + [0.5] * (n - 1))
    qn = list(opt.ekf_process_std or [1e-4] * n)
    for sym in theta[len(p0) - n:] if len(p0) > n else theta:
        unc = opt.uncertain
        if unc is not None and unc[0] == str(sym):
            p0.append((unc[2] - unc[1]) / np.sqrt(12.0))
        else:
            p0.append(0.1 * abs(design.values[sym]))
    qn += [0.0] * (n + len(theta) - len(qn))
    return np.asarray(p0, dtype=float), np.asarray(qn, dtype=float)


class ReferenceController:
    """The discrete controller of a :class:`~lie_reduce.design.Design`, in numpy."""

    def __init__(self, design, observer: str | None = None):
        fl, opt = design.linearization, design.options
        if fl.inverse is None:
            # the controller turns demanded s into states through q(s) (3.9); without it there
            # is no discrete controller to run or generate
            raise DesignError(
                f"the observer-based controller needs the inverse map q(s), which exists only "
                f"when the output's relative degree equals the number of chart coordinates "
                f"(here {fl.relative_degree} < {len(fl.state)}); choose such an output, or drop "
                f"'design:' to use the reduce controller", file=design.reduction.spec.file,
                field="output")
        self.observer = observer or opt.observer
        self.fl = fl
        values = design.values
        self.Ad = np.array(design.discrete["Ad"], dtype=float)
        self.Bd = np.array(design.discrete["Bd"], dtype=float).ravel()
        self.Cd = np.array(design.discrete["Cd"], dtype=float).ravel()
        self.Kd = np.array(design.discrete["K"], dtype=float).ravel()
        self.Ld = np.array(design.discrete["L"], dtype=float).ravel()
        self.input_limit = opt.input_limit or np.inf
        self.demand_limits = opt.demand_limits
        # parameters the EKF estimates are arguments of every map below, after the state
        self.estimated = theta = estimated_parameters(design, self.observer)
        self.theta0 = np.array([values[t] for t in theta], dtype=float)
        fixed = {k: v for k, v in values.items() if k not in theta}
        self.s_of_q = numeric_function(list(fl.coordinates), list(fl.state) + list(theta), fixed)
        self.q_of_s = numeric_function(list(fl.inverse), list(fl.s_symbols) + list(theta), fixed)
        self.ab = numeric_function(list(fl.nu_terms), list(fl.state) + list(theta), fixed)
        self.bounds = _bounds(fl, opt.s_limit, fixed, theta)
        if self.observer == "ekf":
            sys = design.system
            noise_var = uniform_noise_variance(opt.noise)
            p0, qn = ekf_noise(design, theta)
            zeros = [0] * len(theta)                   # constant parameters: random walks
            self.ekf = ExtendedKalmanFilter(list(fl.state) + list(theta),
                                            list(sys[0]) + zeros, list(sys[1]) + zeros,
                                            fl.output, fixed, opt.step,
                                            measurement_variance=noise_var,
                                            process_covariance=np.diag(qn ** 2),
                                            initial_covariance=np.diag(p0 ** 2),
                                            substeps=opt.ekf_substeps,
                                            integrator=opt.ekf_integrator)

    # -- the two calls of the C API --------------------------------------------------------
    def init(self, y0: float) -> Memory:
        """Memory seeded from the first measurement, the other states zero (3.4.1)."""
        n = len(self.fl.state)
        if self.observer == "ekf":
            q = np.concatenate([np.zeros(n), self.theta0])   # parameters at their nominal
            q[0] = y0 if np.isfinite(y0) else 0.0
            return Memory(q, self.ekf.initial_covariance.copy(), 0.0)
        s = np.zeros(self.fl.relative_degree)
        s[0] = y0 if np.isfinite(y0) else 0.0
        return Memory(s, None, 0.0)

    def step(self, memory: Memory, y: float) -> tuple[Memory, float, int]:
        """One sample: update with ``y``, return (memory, input to hold, code)."""
        if not np.isfinite(y):
            return memory, memory.u, 1
        if self.observer == "ekf":
            q, P, ok = self.ekf.step_checked(memory.estimate, memory.covariance, memory.u, y)
            if not ok:
                return memory, memory.u, 1
            theta = q[len(self.fl.state):]
            s = self.saturate(self.s_of_q(*q), theta)
            u = self.input(s, q, theta)
            return Memory(q, P, u), u, 0
        # predictor form (the gains of control.dlqe): s_hat is the prediction for this sample
        s = self.saturate(memory.estimate)
        u = self.input(s)
        # the observer is driven by the nu of the input actually applied (after the nested
        # saturation and the clip), not by the unsaturated -K s
        a, b = self.ab(*self.q_of_s(*s))
        s_next = self.Ad @ s + self.Bd * (a + b * u) + self.Ld * (y - self.Cd @ s)
        return Memory(s_next, None, u), u, 0

    # -- pieces ----------------------------------------------------------------------------
    def saturate(self, s, theta=()) -> np.ndarray:
        """Clip each s_j into the range where the inverse map stays defined (3.4.1).

        ``theta``: the estimated parameters' current values (the EKF's), if any."""
        s = np.array(s, dtype=float)
        for j, f in enumerate(self.bounds):
            if f is not None:
                lo, hi = f(*s[:j], *theta)
                s[j] = np.clip(s[j], min(lo, hi), max(lo, hi))
        return s

    def input(self, s, q=None, theta=()) -> float:
        """u = (nu - a(q)) / b(q) with nu = -K_d s, clipped to the input limit.

        ``q`` is the state estimate (the EKF's): the input transform at the estimate keeps
        the right sign beyond 90 degrees of roll, where the inverse map's principal branch
        would flip it. Without it (the s-observer) q = q(s) on the principal branch, as 3.3.
        """
        q = self.q_of_s(*s, *theta) if q is None else q
        a, b = self.ab(*q)            # q carries the estimated parameters after the state
        u = (self.nu(s, theta) - a) / b
        return float(np.clip(u, -self.input_limit, self.input_limit))

    def nu(self, s, theta=()) -> float:
        """nu = -K_d s written as a cascade of demands, each saturated (nested saturation).

        With D_j = k_1 s_1 + ... + k_j s_j, the demand on s_{j+1} is d_{j+1} = -D_j / k_{j+1}
        = -k_j (s_j - d_j) / k_{j+1} (d_1 = 0), and -K s = -k_n (s_n - d_n). Each demand is
        limited to the range where the inverse map stays defined (``s_limit`` of it) and to the
        spec's ``demand_limits``; inside all limits this is exactly -K_d s, so the linear
        analysis (poles, region of attraction) holds there. The last limit keeps the loop from
        asking for a roll the chart cannot represent (the needle notes' 0.95 kappa
        cos(beta)); a bound on an intermediate demand (the needle's pitch) keeps the
        approach slow enough to brake with the curvature actually available.
        """
        s = np.asarray(s, dtype=float)
        K, n = self.Kd, len(self.Kd)
        if np.any(K[1:] == 0):
            return float(-K @ s)
        demand = 0.0
        for j in range(1, n):
            demand = -K[j - 1] * (s[j - 1] - demand) / K[j]
            lo, hi = self.demand_range(j, s, theta)
            demand = min(max(demand, lo), hi)
        return float(-K[-1] * (s[-1] - demand))

    def demand_range(self, j: int, s, theta=()) -> tuple[float, float]:
        """(lo, hi) for the demanded s_{j+1} (0-based ``j``) at the current s_1..s_j."""
        lo, hi = -np.inf, np.inf
        if self.bounds[j] is not None:
            a, b = self.bounds[j](*s[:j], *theta)
            lo, hi = min(a, b), max(a, b)
        if self.demand_limits is not None and self.demand_limits[j] is not None:
            lo, hi = max(lo, -self.demand_limits[j]), min(hi, self.demand_limits[j])
        return lo, hi
