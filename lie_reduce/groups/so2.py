"""SO(2): planar rotations, twist ``[w]``."""
from __future__ import annotations

from typing import Any

import numpy as np

from lie_reduce.groups._base import MatrixLieGroup

__all__ = ["SO2"]


def rotation_matrix(B: Any, angle: Any) -> Any:
    """``[[cos, -sin], [sin, cos]]`` (shared with SE(2)).

    Parameters
    ----------
    B : backend namespace
        From :func:`lie_reduce.groups._backend.get_backend` (numpy, casadi or sympy).
    angle : float or a scalar of that backend
        The rotation angle in radians.

    Returns
    -------
    matrix
        The 2x2 rotation matrix in backend ``B``.

    Examples
    --------
    >>> import numpy as np, sympy
    >>> from lie_reduce.groups._backend import get_backend
    >>> rotation_matrix(get_backend("numpy"), np.pi / 2).round(12)
    array([[ 0., -1.],
           [ 1.,  0.]])
    >>> rotation_matrix(get_backend("sympy"), sympy.Symbol("t"))
    Matrix([
    [cos(t), -sin(t)],
    [sin(t),  cos(t)]])
    """
    c, s = B.cos(angle), B.sin(angle)
    return B.matrix([[c, -s], [s, c]])


def rotation_angle(B: Any, R: Any) -> Any:
    """Angle in (-pi, pi] of a rotation matrix; ``atan2`` is accurate everywhere,
    including at the identity and at a half turn (unlike ``acos`` of the trace).

    Parameters
    ----------
    B : backend namespace
        From :func:`lie_reduce.groups._backend.get_backend`.
    R : matrix
        A 2x2 rotation matrix in backend ``B`` (only its first column is read).

    Returns
    -------
    scalar
        The angle in (-pi, pi].

    Examples
    --------
    >>> from lie_reduce.groups._backend import get_backend
    >>> B = get_backend("numpy")
    >>> float(rotation_angle(B, rotation_matrix(B, 3.0)))
    3.0
    """
    return B.atan2(R[1, 0], R[0, 0])


class SO2(MatrixLieGroup):
    """The rotation group SO(2); ``hat(w) = [[0, -w], [w, 0]]``.

    Examples
    --------
    >>> import numpy as np
    >>> from lie_reduce.groups import SO2
    >>> float(SO2.log(SO2.exp(0.3))[0])
    0.3
    """

    name = "SO2"
    matrix_dim = 2
    tangent_dim = 1
    space_dim = 2
    has_translation = False

    @classmethod
    def _hat(cls, B: Any, xi: list) -> Any:
        (w,) = xi
        return B.matrix([[0, -w], [w, 0]])

    @classmethod
    def _vee(cls, B: Any, X: Any) -> list:
        return [X[1, 0]]

    @classmethod
    def _exp(cls, B: Any, xi: list) -> Any:
        return rotation_matrix(B, xi[0])

    @classmethod
    def _log(cls, B: Any, g: Any) -> list:
        return [rotation_angle(B, g)]

    @classmethod
    def _adjoint(cls, B: Any, g: Any) -> Any:
        # SO(2) is abelian: conjugation acts trivially on the algebra.
        return B.eye(1)

    @classmethod
    def _haar_rotation(cls, rng: np.random.Generator) -> np.ndarray:
        return cls.exp(rng.uniform(-np.pi, np.pi))


SO2.rotation_group = SO2
