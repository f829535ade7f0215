"""Scalar coefficient functions of exp/log, as functions of ``t2 = theta**2``.

Every closed form of exp/log on SO(3), SE(2), SE(3) is a polynomial in the
algebra matrix with coefficients like ``sin(t)/t``. Those have removable
singularities at ``t = 0``: evaluated directly they give ``0/0 = NaN`` at the
identity and lose digits (cancellation) close to it. Below ``TAYLOR_T2`` the
Taylor polynomial is used instead; its truncation error there is below 1e-24.

The functions take ``t2`` rather than ``t`` because ``t = sqrt(t2)`` is not
differentiable at 0: keeping the Taylor branch polynomial in ``t2`` gives
casadi finite derivatives at the identity. The generic branch uses a "safe"
``t2`` (replaced by 1 where the Taylor branch is active) so that its unused
value stays finite inside ``casadi.if_else`` (no NaN leaks into values or
derivatives).
"""
from __future__ import annotations

from typing import Any

# theta < 1e-2: the next neglected Taylor term is ~1e-16 * t^8 / 3.6e5 < 1e-24,
# and for theta >= 1e-2 the generic formulas lose at most ~1e-12 relative
# accuracy to cancellation, which the W, W^2 factors (size theta, theta^2)
# then shrink below 1e-16 absolute.
TAYLOR_T2 = 1e-4


def _branch(B: Any, t2: Any, taylor: Any, generic: Any) -> Any:
    small = B.small(t2, TAYLOR_T2)
    t = B.sqrt(B.where(small, 1, t2))  # safe: never sqrt(0), never 0 / 0
    return B.where(small, lambda: taylor(t2), lambda: generic(t))


def sinc(B: Any, t2: Any) -> Any:
    """``sin(t) / t``."""
    return _branch(B, t2,
                   lambda s: 1 - s / 6 + s * s / 120 - s ** 3 / 5040,
                   lambda t: B.sin(t) / t)


def one_minus_cos(B: Any, t2: Any) -> Any:
    """``(1 - cos t) / t^2``.

    Written as ``sinc(t/2)^2 / 2`` (from ``1 - cos t = 2 sin^2(t/2)``), which has
    no cancellation at all.
    """
    return sinc(B, t2 / 4) ** 2 / 2


def t_minus_sin(B: Any, t2: Any) -> Any:
    """``(t - sin t) / t^3``."""
    return _branch(B, t2,
                   # 1/6 - s/120 + s^2/5040 - s^3/362880, factored so that
                   # sympy gets the exact Rational(1, 6) rather than a float
                   lambda s: (1 - s / 20 + s * s / 840 - s ** 3 / 60480) / 6,
                   lambda t: (t - B.sin(t)) / (t * t * t))


def half_cot(B: Any, t2: Any) -> Any:
    """``(t/2) cot(t/2)``, the diagonal of the SE(2) ``V^{-1}``."""
    return _branch(B, t2,
                   lambda s: 1 - s / 12 - s * s / 720 - s ** 3 / 30240,
                   lambda t: (t / 2) * B.cos(t / 2) / B.sin(t / 2))


def inv_v(B: Any, t2: Any) -> Any:
    """``(1 - (t/2) cot(t/2)) / t^2``, the ``W^2`` coefficient of SE(3) ``V^{-1}``.

    Equal to ``(1 - t sin t / (2 (1 - cos t))) / t^2``; finite up to t = pi
    (where it is ``1/pi^2``) and singular only at t = 2 pi, which a log never
    reaches.
    """
    return _branch(B, t2,
                   # 1/12 + s/720 + s^2/30240 + s^3/1209600 (factored, see above)
                   lambda s: (1 + s / 60 + s * s / 2520 + s ** 3 / 100800) / 12,
                   lambda t: (1 - (t / 2) * B.cos(t / 2) / B.sin(t / 2)) / (t * t))


def asin_ratio(B: Any, u: Any, ratio: Any) -> Any:
    """``theta / sin(theta)`` given ``u = sin(theta)^2``, for theta <= pi/2.

    ``ratio`` is a zero-argument callable giving the generic value
    (``atan2(sin, cos) / sin``); below the threshold the Taylor series of
    ``asin(x)/x`` in ``u = x^2`` replaces it, so the identity is not 0/0.
    """
    return B.where(B.small(u, TAYLOR_T2),
                   lambda: 1 + u / 6 + 3 * u * u / 40 + 5 * u ** 3 / 112 + 35 * u ** 4 / 1152,
                   ratio)

