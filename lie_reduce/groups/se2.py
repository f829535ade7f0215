"""SE(2): planar rigid motions, twist ``[vx, vy, w]`` (translation first)."""
from __future__ import annotations

from typing import Any

from lie_reduce.groups import _coefficients as coef
from lie_reduce.groups._base import MatrixLieGroup
from lie_reduce.groups.so2 import SO2, rotation_angle, rotation_matrix

__all__ = ["SE2"]


class SE2(MatrixLieGroup):
    """The rigid-motion group SE(2).

    ``hat([vx, vy, w]) = [[0, -w, vx], [w, 0, vy], [0, 0, 0]]``. With
    ``J = [[0, -1], [1, 0]]`` the exponential is ``p = V v`` with
    ``V = sinc(w) I + ((1 - cos w) / w) J`` and the log uses
    ``V^{-1} = (w/2) cot(w/2) I - (w/2) J``.

    Examples
    --------
    >>> import numpy as np
    >>> from lie_reduce.groups import SE2
    >>> xi = np.array([1.0, 2.0, 0.5])
    >>> np.allclose(SE2.log(SE2.exp(xi)), xi)
    True
    """

    name = "SE2"
    matrix_dim = 3
    tangent_dim = 3
    space_dim = 2
    has_translation = True
    rotation_group = SO2

    @classmethod
    def _hat(cls, B: Any, xi: list) -> Any:
        vx, vy, w = xi
        return B.matrix([[0, -w, vx], [w, 0, vy], [0, 0, 0]])

    @classmethod
    def _vee(cls, B: Any, X: Any) -> list:
        return [X[0, 2], X[1, 2], X[1, 0]]

    @classmethod
    def _exp(cls, B: Any, xi: list) -> Any:
        vx, vy, w = xi
        w2 = w * w
        a = coef.sinc(B, w2)                  # sin(w) / w
        b = coef.one_minus_cos(B, w2) * w     # (1 - cos w) / w, odd in w
        p = [a * vx - b * vy, b * vx + a * vy]
        return cls._from_rt(B, rotation_matrix(B, w), p)

    @classmethod
    def _log(cls, B: Any, g: Any) -> list:
        R, (px, py) = cls._rt(g)
        w = rotation_angle(B, R)
        # (w/2) cot(w/2) is even in w and finite on [-pi, pi] (0 at a half turn);
        # only w = 0 needs its Taylor branch.
        h = coef.half_cot(B, w * w)
        return [h * px + w / 2 * py, -w / 2 * px + h * py, w]

    @classmethod
    def _adjoint(cls, B: Any, g: Any) -> Any:
        # g hat(v, w) g^{-1} has rotation part w J and translation R v - w J p.
        R, (px, py) = cls._rt(g)
        return B.matrix([[R[0, 0], R[0, 1], py],
                         [R[1, 0], R[1, 1], -px],
                         [0, 0, 1]])
