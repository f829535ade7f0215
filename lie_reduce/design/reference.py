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

import numpy as np
import sympy as sp

from lie_reduce.bridge import numeric_function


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
    S = fl.s_symbols
    out = []
    for j, s in enumerate(S):
        lo = hi = None
        for q in fl.inverse:
            for atom in sp.preorder_traversal(q):
                if isinstance(atom, (sp.asin, sp.acos)) and s in atom.args[0].free_symbols \
                        and not (atom.args[0].free_symbols & set(S[j + 1:])):
                    ends = [sp.solve(sp.Eq(atom.args[0], side * limit), s) for side in (-1, 1)]
                    if all(len(e) == 1 for e in ends):
                        lo, hi = ends[0][0], ends[1][0]
        out.append(None if lo is None else (lo, hi))
    return out


def _bounds(fl, limit: float, values: dict) -> list:
    """:func:`bound_expressions` as numpy callables of s_1..s_{j-1}."""
    S = fl.s_symbols
    return [None if b is None else numeric_function(list(b), S[:j], values)
            for j, b in enumerate(bound_expressions(fl, limit))]


class ReferenceController:
    """The discrete controller of a :class:`~lie_reduce.design.Design`, in numpy."""

    def __init__(self, design, observer: str | None = None):
        from lie_reduce.design.observers import ExtendedKalmanFilter
        fl, opt = design.linearization, design.options
        self.observer = observer or opt.observer
        self.fl = fl
        values = design.values
        self.Ad = np.array(design.discrete["Ad"], dtype=float)
        self.Bd = np.array(design.discrete["Bd"], dtype=float).ravel()
        self.Cd = np.array(design.discrete["Cd"], dtype=float).ravel()
        self.Kd = np.array(design.discrete["K"], dtype=float).ravel()
        self.Ld = np.array(design.discrete["L"], dtype=float).ravel()
        self.input_limit = opt.input_limit or np.inf
        self.s_of_q = numeric_function(list(fl.coordinates), fl.state, values)
        self.q_of_s = numeric_function(list(fl.inverse), fl.s_symbols, values)
        self.ab = numeric_function(list(fl.nu_terms), fl.state, values)
        self.bounds = _bounds(fl, opt.s_limit, values)
        n = len(fl.state)
        if self.observer == "ekf":
            sys = design.system
            noise_var = opt.noise ** 2 / 3             # uniform +-noise
            # defaults: the output known to the noise, the rest to about 30 degrees
            p0 = np.asarray(opt.ekf_initial_std or [opt.noise] + [0.5] * (n - 1),
                            dtype=float) ** 2
            qn = np.asarray(opt.ekf_process_std or [1e-4] * n, dtype=float) ** 2
            self.ekf = ExtendedKalmanFilter(fl.state, sys[0], sys[1], fl.output, values,
                                            opt.step, measurement_variance=noise_var,
                                            process_covariance=np.diag(qn),
                                            initial_covariance=np.diag(p0),
                                            substeps=opt.ekf_substeps,
                                            integrator=opt.ekf_integrator)

    # -- the two calls of the C API --------------------------------------------------------
    def init(self, y0: float) -> Memory:
        """Memory seeded from the first measurement, the other states zero (3.4.1)."""
        n = len(self.fl.state)
        if self.observer == "ekf":
            q = np.zeros(n)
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
            s = self.saturate(self.s_of_q(*q))
            u = self.input(s, q)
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
    def saturate(self, s) -> np.ndarray:
        """Clip each s_j into the range where the inverse map stays defined (3.4.1)."""
        s = np.array(s, dtype=float)
        for j, f in enumerate(self.bounds):
            if f is not None:
                lo, hi = f(*s[:j])
                s[j] = np.clip(s[j], min(lo, hi), max(lo, hi))
        return s

    def input(self, s, q=None) -> float:
        """u = (nu - a(q)) / b(q) with nu = -K_d s, clipped to the input limit.

        ``q`` is the state estimate (the EKF's): the input transform at the estimate keeps
        the right sign beyond 90 degrees of roll, where the inverse map's principal branch
        would flip it. Without it (the s-observer) q = q(s) on the principal branch, as 3.3.
        """
        q = self.q_of_s(*s) if q is None else q
        a, b = self.ab(*q)
        u = (self.nu(s) - a) / b
        return float(np.clip(u, -self.input_limit, self.input_limit))

    def nu(self, s) -> float:
        """nu = -K_d s with the demanded last state saturated (a nested saturation).

        -K s = -k_n (s_n - d) with the demand d = -(k_1 s_1 + ... ) / k_n; d is limited to
        the range where the inverse map stays defined (s_limit of it), so the loop never asks
        for a roll the chart cannot represent (the needle notes' 0.95 kappa cos(beta)).
        """
        s = np.asarray(s, dtype=float)
        kn, bound = self.Kd[-1], self.bounds[-1]
        if bound is None or kn == 0:
            return float(-self.Kd @ s)
        demand = -(self.Kd[:-1] @ s[:-1]) / kn
        lo, hi = bound(*s[:-1])
        demand = min(max(demand, min(lo, hi)), max(lo, hi))
        return float(-kn * (s[-1] - demand))
