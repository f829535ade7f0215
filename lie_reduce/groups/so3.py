"""SO(3): spatial rotations, twist ``[w1, w2, w3]``."""
from __future__ import annotations

from typing import Any

import numpy as np

from lie_reduce.groups import _coefficients as coef
from lie_reduce.groups._base import MatrixLieGroup

__all__ = ["SO3"]


def skew(B: Any, w: list) -> Any:
    """``w^ = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]]`` (shared with SE(3)).

    Parameters
    ----------
    B : backend namespace
        From :func:`lie_reduce.groups._backend.get_backend` (numpy, casadi or sympy).
    w : list
        The three entries of the vector, scalars of that backend.

    Returns
    -------
    matrix
        The 3x3 skew-symmetric matrix ``w^`` with ``w^ v = w x v``.

    Examples
    --------
    >>> from lie_reduce.groups._backend import get_backend
    >>> skew(get_backend("numpy"), [1.0, 2.0, 3.0])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    """
    w1, w2, w3 = w
    return B.matrix([[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]])


def rotation_exp(B: Any, w: list) -> Any:
    """Rodrigues: ``R = I + sinc(t) W + ((1 - cos t) / t^2) W^2``, ``t = |w|``.

    Parameters
    ----------
    B : backend namespace
        From :func:`lie_reduce.groups._backend.get_backend`.
    w : list
        The rotation vector (axis times angle in radians), three scalars of that backend.

    Returns
    -------
    matrix
        The 3x3 rotation matrix ``exp(w^)``.

    Examples
    --------
    >>> import numpy as np
    >>> from lie_reduce.groups._backend import get_backend
    >>> rotation_exp(get_backend("numpy"), [0.0, 0.0, np.pi / 2]).round(12)
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    W = skew(B, w)
    t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    return B.eye(3) + coef.sinc(B, t2) * W + coef.one_minus_cos(B, t2) * B.matmul(W, W)


def rotation_log(B: Any, R: Any) -> list:
    """Rotation vector ``w`` (``|w|`` in [0, pi]) of a rotation matrix.

    With ``c = cos t = (tr R - 1) / 2`` and ``s = vee(R - R^T) / 2 = sin(t) a``,
    ``t = atan2(|s|, c)`` is accurate for every angle. The axis is obtained in
    two ways:

    * ``t <= pi/2`` (``c >= 0``): ``w = (t / sin t) s``; ``t / sin t`` is at most
      pi/2 here, and near the identity its Taylor series in ``sin^2 t`` avoids
      ``0/0``.
    * ``t > pi/2``: dividing by ``sin t`` would amplify the rounding error of
      ``s`` by ``1/sin t`` (1e-7 at ``pi - 1e-9``). Instead use the symmetric
      part ``(R + R^T)/2 - c I = (1 - c) a a^T`` (with ``1 - c >= 1``): its
      column with the largest diagonal entry is parallel to ``a`` and has norm
      at least 1/3, so normalising it is well conditioned. The sign is fixed
      by the skew part (``a . s = sin t >= 0``); at exactly pi both signs are
      valid logs.

    Parameters
    ----------
    B : backend namespace
        From :func:`lie_reduce.groups._backend.get_backend`.
    R : matrix
        A 3x3 rotation matrix in that backend.

    Returns
    -------
    list
        The three entries of ``w``, scalars of that backend.

    Examples
    --------
    >>> import numpy as np
    >>> from lie_reduce.groups._backend import get_backend
    >>> B = get_backend("numpy")
    >>> np.round(rotation_log(B, rotation_exp(B, [0.1, 0.2, 0.3])), 12)
    array([0.1, 0.2, 0.3])
    """
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    c = (tr - 1) / 2
    s = [(R[2, 1] - R[1, 2]) / 2, (R[0, 2] - R[2, 0]) / 2, (R[1, 0] - R[0, 1]) / 2]
    u = s[0] * s[0] + s[1] * s[1] + s[2] * s[2]     # sin^2 t
    half = B.small(1 + c, 1)                          # c < 0, i.e. t > pi/2

    def generic() -> Any:
        small = B.small(u, coef.TAYLOR_T2)
        sin_t = B.sqrt(B.where(small, 1, u))         # safe: finite in both branches
        f = coef.asin_ratio(B, u, lambda: B.atan2(sin_t, c) / sin_t)
        return B.vector([f * si for si in s])

    def near_half_turn() -> Any:
        sym = [[(R[i, j] + R[j, i]) / 2 - (c if i == j else 0) for j in range(3)]
               for i in range(3)]
        cols = [B.vector([sym[i][j] for i in range(3)]) for j in range(3)]
        d = [sym[0][0], sym[1][1], sym[2][2]]
        col = B.where(d[0] >= d[1],
                      lambda: B.where(d[0] >= d[2], cols[0], cols[2]),
                      lambda: B.where(d[1] >= d[2], cols[1], cols[2]))
        k = [col[i] for i in range(3)]
        n2 = B.where(half, k[0] * k[0] + k[1] * k[1] + k[2] * k[2], 1)  # safe off-branch
        sign = B.where(k[0] * s[0] + k[1] * s[1] + k[2] * s[2] < 0, -1, 1)
        theta = B.atan2(B.sqrt(B.where(half, u, 1)), c)
        scale = sign * theta / B.sqrt(n2)
        return B.vector([scale * ki for ki in k])

    w = B.where(half, near_half_turn, generic)
    return [w[i] for i in range(3)]


class SO3(MatrixLieGroup):
    """The rotation group SO(3); ``hat(w) = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]]``.

    Examples
    --------
    >>> import numpy as np
    >>> from lie_reduce.groups import SO3
    >>> w = np.array([0.0, 0.0, np.pi - 1e-9])
    >>> bool(np.abs(SO3.log(SO3.exp(w)) - w).max() < 1e-12)
    True
    """

    name = "SO3"
    matrix_dim = 3
    tangent_dim = 3
    space_dim = 3
    has_translation = False

    @classmethod
    def _hat(cls, B: Any, xi: list) -> Any:
        return skew(B, xi)

    @classmethod
    def _vee(cls, B: Any, X: Any) -> list:
        return [X[2, 1], X[0, 2], X[1, 0]]

    @classmethod
    def _exp(cls, B: Any, xi: list) -> Any:
        return rotation_exp(B, xi)

    @classmethod
    def _log(cls, B: Any, g: Any) -> list:
        return rotation_log(B, g)

    @classmethod
    def _adjoint(cls, B: Any, g: Any) -> Any:
        return g  # R w^ R^T = (R w)^

    @classmethod
    def _haar_rotation(cls, rng: np.random.Generator) -> np.ndarray:
        # A normalised standard normal 4-vector is uniform on S^3, and the
        # unit quaternion -> rotation map pushes that to the Haar measure.
        q = rng.standard_normal(4)
        w, x, y, z = q / np.linalg.norm(q)
        return np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])


SO3.rotation_group = SO3
