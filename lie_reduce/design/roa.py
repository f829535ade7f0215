"""Region of attraction of the observer-based controller (thesis 3.3.2), derived and checked.

The feedback-linearising change of coordinates s = s(q) is valid on a ball ||s|| <= 2d that
stays off the singular set; d is derived as half the distance, in s, from 0 to the image of the
singular set (a constrained minimisation, not a typed formula). With (A - BK)^T P + P(A - BK) =
-I, (A - LC)^T R + R(A - LC) = -I and Q = K^T B^T P^2 B K, V = a s^T P s + b e^T R e
decreases for b > a lambda_max(Q); with eps = min(a lambda_min(P), b lambda_min(R)) and
c = eps d^2 the set S = {V <= c} keeps s and its estimate in the valid ball. The bounds on
each coordinate alone (the others at the task point q*, the estimate seeded with the measured
output and zeros, as in 3.4.1) state S in physical units: the largest |q_i - q*_i|, in either
direction. q* is the zero of s(q) nearest the chart's origin (for the needle q* = 0; for a
task such as a line off the origin it is not).
"""
from __future__ import annotations

from dataclasses import dataclass

from lie_reduce.design._control import control
import numpy as np

from lie_reduce.bridge import numeric_function

#: an optimiser's residual below this is a zero (of s, or of a singular factor at the optimum)
_ZERO_RESIDUAL = 1e-9


class NoTaskPoint(ValueError):
    """The linearising coordinates s(q) have no zero near the chart's origin."""


def task_point(fl, values: dict, starts: int = 16, seed: int = 0) -> np.ndarray:
    """q* with s(q*) = 0 (where the designed loop comes to rest): 0 itself when s(0) = 0, else
    the zero nearest the chart's origin that least squares finds from 0 and from ``starts``
    random points in [-1, 1]^n (a zero where |s| is flat at 0 needs the others). Raises
    :class:`NoTaskPoint` if none is found."""
    from scipy.optimize import least_squares     # heavy: loaded on first use
    s_of_q = numeric_function(list(fl.coordinates), fl.state, values)
    n = len(fl.state)
    if np.all(np.abs(s_of_q(*np.zeros(n))) <= 1e-12):
        return np.zeros(n)
    rng = np.random.default_rng(seed)
    found, least = [], np.inf
    for q0 in [np.zeros(n)] + [rng.uniform(-1.0, 1.0, n) for _ in range(starts)]:
        sol = least_squares(lambda q: np.asarray(s_of_q(*q), dtype=float).ravel(), q0,
                            xtol=1e-15, ftol=1e-15, gtol=1e-15)
        residual = float(np.max(np.abs(sol.fun)))
        least = min(least, residual)
        if residual <= _ZERO_RESIDUAL:
            found.append(np.asarray(sol.x, dtype=float))
    if not found:
        raise NoTaskPoint(f"the linearising coordinates s = ({', '.join(map(str, fl.coordinates))}) "
                          f"have no zero near the chart's origin (the smallest |s| found from "
                          f"{starts + 1} starts is {least:.3g}): the output cannot be held at "
                          f"zero")
    return min(found, key=lambda q: float(np.linalg.norm(q)))


def _along(center, i, t) -> np.ndarray:
    q = np.array(center, dtype=float)
    q[i] += t
    return q


@dataclass(frozen=True)
class RegionOfAttraction:
    d: float
    d_bound: float              # the supremum of admissible d: half the singular distance
    a: float
    b: float
    c: float
    epsilon: float
    P: np.ndarray
    R: np.ndarray
    bounds: dict                # coordinate -> largest |q_i - q*_i| alone that starts in S
    scale: tuple                # T = diag(scale): the analysis is in T s (1s: the thesis's s)
    center: dict | None = None  # coordinate -> q*_i, the task point the bounds are about

    def to_json(self) -> dict:
        return {"d": self.d, "d_bound": self.d_bound, "a": self.a, "b": self.b, "c": self.c,
                "epsilon": self.epsilon, "P": self.P.tolist(), "R": self.R.tolist(),
                "bounds": self.bounds, "scale": list(self.scale),
                "center": dict(self.center or {})}


def singular_distance(fl, values: dict, scale=None, starts: int = 24, seed: int = 0) -> float:
    """min ||T s(q)|| over q on the singular set (each factor = 0), by multi-start SLSQP."""
    from scipy.optimize import minimize   # heavy: here, not at import (slow to load)
    state = fl.state
    s_of_q = numeric_function(list(fl.coordinates), state, values)
    T = np.ones(fl.relative_degree) if scale is None else np.asarray(scale, dtype=float)
    rng = np.random.default_rng(seed)
    best = np.inf
    for factor in fl.singular_set:
        f = numeric_function([factor], state, values)
        for _ in range(starts):
            q0 = rng.uniform(-2.0, 2.0, size=len(state))
            res = minimize(lambda q: float(np.sum((T * s_of_q(*q)) ** 2)), q0, method="SLSQP",
                           constraints=[{"type": "eq", "fun": lambda q: f(*q)[0]}],
                           options={"maxiter": 200, "ftol": 1e-14})
            if res.success and abs(f(*res.x)[0]) < _ZERO_RESIDUAL:
                best = min(best, float(np.sqrt(res.fun)))
    return best


def region_of_attraction(fl, K, L, values: dict, d_fraction: float = 0.99, a: float = 1.0,
                         scale=None, starts: int = 24, center=None) -> RegionOfAttraction:
    """The certified set S of 3.3.2 for gains K (1 x k) and L (k x 1), at ``values``.

    With ``scale`` the same argument runs in the coordinates T s, T = diag(scale): a change of
    coordinates of the linear closed loop (A -> T A T^-1, B -> T B, C -> C T^-1, K -> K T^-1,
    L -> T L), so the certificate is as rigorous, but the ball ||T s|| <= 2d no longer mixes
    millimetres with radians per millimetre. ``center`` is the task point q* if the caller
    has it (:func:`task_point`, found here otherwise).
    """
    from scipy.optimize import brentq     # heavy: loaded on first use
    k = fl.relative_degree
    T = np.ones(k) if scale is None else np.asarray(scale, dtype=float)
    Ti = np.diag(1 / T)
    A = np.diag(T) @ np.array(fl.A, dtype=float) @ Ti
    B = np.diag(T) @ np.array(fl.B, dtype=float)
    C = np.array(fl.C, dtype=float) @ Ti
    K = np.atleast_2d(np.asarray(K, dtype=float)) @ Ti
    L = np.diag(T) @ np.asarray(L, dtype=float).reshape(-1, 1)
    # python-control's lyap(A, Q) solves A X + X A^T + Q = 0: pass the transpose
    P = control.lyap((A - B @ K).T, np.eye(k))
    R = control.lyap((A - L @ C).T, np.eye(k))
    Q = K.T @ B.T @ P @ P @ B @ K
    b = 1.01 * a * max(np.linalg.eigvalsh(Q).max(), 1e-12)
    eps = min(a * np.linalg.eigvalsh(P).min(), b * np.linalg.eigvalsh(R).min())
    d_bound = singular_distance(fl, values, T, starts=starts) / 2
    d = d_fraction * d_bound
    c = eps * d ** 2
    s_of_q = numeric_function(list(fl.coordinates), fl.state, values)

    def V(q):
        s = T * s_of_q(*q)
        e = s.copy()
        e[0] = 0.0                 # the estimate seeded with the measured output, as 3.4.1
        return a * s @ P @ s + b * e @ R @ e

    center = task_point(fl, values) if center is None else np.asarray(center, dtype=float)
    bounds = {}
    for i, name in enumerate(fl.state):
        reach = []
        for sign in (1.0, -1.0):
            def excess(t, i=i, sign=sign):
                return V(_along(center, i, sign * t)) - c
            hi = 1.0
            while excess(hi) < 0 and hi < 1e6:
                hi *= 2
            reach.append(float(brentq(excess, 0.0, hi)) if excess(hi) > 0 else float(hi))
        bounds[str(name)] = min(reach)
    return RegionOfAttraction(float(d), float(d_bound), a, float(b), float(c), float(eps),
                              P, R, bounds, tuple(float(t) for t in T),
                              {str(n): float(v) for n, v in zip(fl.state, center)})


def best_scaled_region(fl, K, L, values, rate: float, reference: dict | None = None,
                       center=None):
    """The certificate in T s with T = diag(1, 1/w, ..., 1/w^(k-1)), the rate w chosen on a
    log grid around ``rate`` to make the certified bounds largest (relative to ``reference``,
    the empirical bounds, when given). Each candidate is a valid certificate; we keep one.
    """
    k = fl.relative_degree
    center = task_point(fl, values) if center is None else center   # once for all candidates
    best, best_score = None, -np.inf
    for w in rate * np.logspace(-2, 2, 17):
        scale = [w ** -j for j in range(k)]
        region = region_of_attraction(fl, K, L, values, scale=scale, starts=6, center=center)
        ratios = [region.bounds[c] / (reference[c] if reference else 1.0)
                  for c in region.bounds]
        score = float(np.sum(np.log(np.maximum(ratios, 1e-300))))
        if score > best_score:
            best, best_score = scale, score
    return region_of_attraction(fl, K, L, values, scale=best, center=center)


class ClosedLoop:
    """The observer-based closed loop of 3.3 as an ODE in (q, s_hat), numeric.

    Plant dq/dt = f(q) + g(q) u; Luenberger observer on s (3.8) driven by y = h(q) = s1; the
    input from nu = -K s_hat through the inverse maps at q_hat = q(s_hat) (3.9).
    """

    def __init__(self, fl, system, K, L, values):
        if fl.inverse is None:
            raise ValueError("the closed loop needs the inverse map q(s)")
        self.n, self.k = len(fl.state), fl.relative_degree
        self.f = numeric_function(list(system[0]), fl.state, values)
        self.g = numeric_function(list(system[1]), fl.state, values)
        self.s_of_q = numeric_function(list(fl.coordinates), fl.state, values)
        self.inverse = numeric_function(list(fl.inverse), fl.s_symbols, values)
        self.ab = numeric_function(list(fl.nu_terms), fl.state, values)
        self.A = np.array(fl.A, dtype=float)
        self.B = np.array(fl.B, dtype=float).ravel()
        self.C = np.array(fl.C, dtype=float).ravel()
        self.K = np.asarray(K, dtype=float).ravel()
        self.L = np.asarray(L, dtype=float).ravel()

    def rhs(self, _t, z):
        q, s_hat = z[:self.n], z[self.n:]
        a_hat, b_hat = self.ab(*self.inverse(*s_hat))
        nu = -self.K @ s_hat
        y = self.s_of_q(*q)[0]
        return np.concatenate([self.f(*q) + self.g(*q) * (nu - a_hat) / b_hat,
                               self.A @ s_hat + self.B * nu + self.L * (y - self.C @ s_hat)])

    def seeded(self, q0):
        """The estimate seeded with the measured output and zeros, as in 3.4.1."""
        s_hat0 = np.zeros(self.k)
        s_hat0[0] = self.s_of_q(*q0)[0]
        return s_hat0

    def final_s(self, q0, horizon: float, s_hat0=None):
        """||s|| at the end of a simulation from q0, or inf if it failed or hit a singularity."""
        from scipy.integrate import solve_ivp     # heavy: loaded on first use
        s_hat0 = self.seeded(q0) if s_hat0 is None else s_hat0
        with np.errstate(all="ignore"):
            try:
                sol = solve_ivp(self.rhs, (0, horizon), np.concatenate([q0, s_hat0]),
                                rtol=1e-8, atol=1e-11)
            except (ValueError, ZeroDivisionError):
                return np.inf
        if not sol.success or not np.all(np.isfinite(sol.y)):
            return np.inf
        return float(np.linalg.norm(self.s_of_q(*sol.y[:self.n, -1])))


def empirical_bounds(fl, system, K, L, values, horizon: float, tol: float = 1e-3,
                     steps: int = 12, center=None) -> dict:
    """Largest |q_i - q*_i| alone, in either direction (the others at the task point q*,
    estimate seeded as 3.4.1) from which the simulated closed loop converges: ||s|| falls
    below ``tol`` of its start by ``horizon``, with no singularity on the way. ``system`` is
    (drift, input_field) in the state of ``fl``.
    """
    loop = ClosedLoop(fl, system, K, L, values)
    center = task_point(fl, values) if center is None else np.asarray(center, dtype=float)

    def converges(i, t) -> bool:
        q = _along(center, i, t)
        start = max(float(np.linalg.norm(loop.s_of_q(*q))), 1e-6)
        return loop.final_s(q, horizon) <= tol * start

    bounds = {}
    for i, name in enumerate(fl.state):
        lo, hi = 0.0, 1.0
        while converges(i, hi) and hi < 1e4:
            lo, hi = hi, hi * 2
        plus = _bisect(lambda t: converges(i, t), lo, hi, steps)
        # the other direction only needs checking up to the first's reach
        if plus == 0.0 or converges(i, -plus):
            bounds[str(name)] = plus
        else:
            bounds[str(name)] = _bisect(lambda t: converges(i, -t), 0.0, plus, steps)
    return bounds


def _bisect(holds, lo: float, hi: float, steps: int) -> float:
    """The last ``lo`` of ``steps`` bisections of [lo, hi] where ``holds`` is true at lo."""
    for _ in range(steps):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if holds(mid) else (lo, mid)
    return lo
