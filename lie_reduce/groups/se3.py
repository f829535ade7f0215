"""SE(3): rigid motions, twist ``[vx, vy, vz, wx, wy, wz]`` (translation first)."""
from __future__ import annotations

from typing import Any

from lie_reduce.groups import _coefficients as coef
from lie_reduce.groups._base import MatrixLieGroup
from lie_reduce.groups.so3 import SO3, rotation_exp, rotation_log, skew

__all__ = ["SE3"]


class SE3(MatrixLieGroup):
    """The rigid-motion group SE(3), ``hat([v, w]) = [[w^, v], [0, 0]]``.

    ``exp`` gives ``R = exp(w^)`` and ``p = V v`` with
    ``V = I + ((1 - cos t)/t^2) W + ((t - sin t)/t^3) W^2``; ``log`` uses
    ``V^{-1} = I - W/2 + ((1 - (t/2) cot(t/2)) / t^2) W^2``, finite for
    ``t <= pi``.

    Examples
    --------
    >>> import numpy as np
    >>> from lie_reduce.groups import SE3
    >>> g = SE3.exp([1.0, 0.0, 0.0, 0.0, 0.0, np.pi / 2])
    >>> np.allclose(g[:3, 3], [2 / np.pi, 2 / np.pi, 0.0])
    True
    """

    name = "SE3"
    matrix_dim = 4
    tangent_dim = 6
    space_dim = 3
    has_translation = True
    rotation_group = SO3

    @classmethod
    def _hat(cls, B: Any, xi: list) -> Any:
        v, w = xi[:3], xi[3:]
        W = skew(B, w)
        rows = [[W[i, j] for j in range(3)] + [v[i]] for i in range(3)]
        return B.matrix(rows + [[0, 0, 0, 0]])

    @classmethod
    def _vee(cls, B: Any, X: Any) -> list:
        return [X[0, 3], X[1, 3], X[2, 3], X[2, 1], X[0, 2], X[1, 0]]

    @classmethod
    def _exp(cls, B: Any, xi: list) -> Any:
        v, w = xi[:3], xi[3:]
        W = skew(B, w)
        W2 = B.matmul(W, W)
        t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
        V = B.eye(3) + coef.one_minus_cos(B, t2) * W + coef.t_minus_sin(B, t2) * W2
        p = B.matmul(V, B.vector(v))
        return cls._from_rt(B, rotation_exp(B, w), [p[i] for i in range(3)])

    @classmethod
    def _log(cls, B: Any, g: Any) -> list:
        R, p = cls._rt(g)
        w = rotation_log(B, R)
        W = skew(B, w)
        t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
        V_inv = B.eye(3) - W / 2 + coef.inv_v(B, t2) * B.matmul(W, W)
        v = B.matmul(V_inv, B.vector(p))
        return [v[i] for i in range(3)] + w

    @classmethod
    def _adjoint(cls, B: Any, g: Any) -> Any:
        # g hat(v, w) g^{-1} = hat(R v + p^ R w, R w)
        R, p = cls._rt(g)
        PR = B.matmul(skew(B, p), R)
        rows = [[R[i, j] for j in range(3)] + [PR[i, j] for j in range(3)] for i in range(3)]
        rows += [[0, 0, 0] + [R[i, j] for j in range(3)] for i in range(3)]
        return B.matrix(rows)
