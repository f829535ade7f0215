"""Matrix Lie groups SO(2), SE(2), SO(3), SE(3) with numpy, casadi and sympy backends.

Elements are homogeneous matrices, twists are vectors (translation first).
Every operation is a classmethod; the backend follows the argument type.

Layer: base, the bottom of the layers with errors, expressions, trig, charts and bridge. It
imports only :mod:`lie_reduce.errors`; it never imports spec or anything above it.

Examples
--------
>>> import numpy as np
>>> from lie_reduce.groups import get_group
>>> G = get_group("SE(3)")
>>> xi = np.array([0.1, 0.2, 0.3, 0.0, 0.0, 1.0])
>>> np.allclose(G.log(G.exp(xi)), xi)
True
"""
from __future__ import annotations

from lie_reduce.errors import GroupError
from lie_reduce.groups._base import MatrixLieGroup
from lie_reduce.groups.se2 import SE2
from lie_reduce.groups.se3 import SE3
from lie_reduce.groups.so2 import SO2
from lie_reduce.groups.so3 import SO3

__all__ = ["GROUPS", "MatrixLieGroup", "SE2", "SE3", "SO2", "SO3", "get_group"]

#: name -> group class
GROUPS: dict[str, type[MatrixLieGroup]] = {"SO2": SO2, "SE2": SE2, "SO3": SO3, "SE3": SE3}


def get_group(name: str | type[MatrixLieGroup]) -> type[MatrixLieGroup]:
    """The group class for a name such as ``"SE3"``, ``"SE(3)"`` or ``"se3"``.

    Parameters
    ----------
    name : str or MatrixLieGroup subclass
        Case, spaces, underscores and parentheses are ignored. A group class
        is returned unchanged.

    Returns
    -------
    type
        The :class:`MatrixLieGroup` subclass (:class:`SO2`, :class:`SE2`, :class:`SO3` or
        :class:`SE3`).

    Raises
    ------
    GroupError
        For an unknown name.

    Examples
    --------
    >>> get_group("so(2)").name
    'SO2'
    """
    if isinstance(name, type) and issubclass(name, MatrixLieGroup) and name in GROUPS.values():
        return name
    key = str(name).upper()
    for ch in " _()":
        key = key.replace(ch, "")
    if key not in GROUPS:
        raise GroupError(f"unknown group {name!r} (known: {', '.join(sorted(GROUPS))})")
    return GROUPS[key]
