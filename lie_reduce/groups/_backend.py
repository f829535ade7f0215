"""Backend namespaces so each group formula is written once.

Group code never calls numpy, casadi or sympy directly; it receives one of
the namespaces below (``B``) and calls ``B.sin``, ``B.matrix``, ``B.where`` ...
The namespace is picked from the type of the arguments by :func:`backend_of`:

* numpy arrays, lists and floats -> :data:`NUMPY` (float arrays out),
* ``casadi.SX`` / ``casadi.MX`` / ``casadi.DM`` -> a :class:`CasadiBackend`
  producing the same casadi type (MX wins over SX wins over DM),
* ``sympy.Matrix`` / ``sympy.Expr`` -> :data:`SYMPY` (exact, no floats).

Conventions shared by all backends:

* ``matrix(rows)`` builds a 2-D matrix from nested lists of scalars,
* ``vector(entries)`` builds a twist: a 1-D array for numpy, a column for
  casadi and sympy,
* ``where(cond, a, b)`` chooses a branch. ``a`` and ``b`` may be values or
  zero-argument callables; numpy and sympy only evaluate the chosen one,
  casadi evaluates both and combines them with ``casadi.if_else``. Group code
  therefore keeps *every* branch finite (the "safe argument" trick) so that the
  unused branch of an ``if_else`` never produces a NaN.
* ``small(x, tol)`` is the branch condition "x is too small for the generic
  formula". For numpy and casadi it is ``x < tol``. For sympy, which is exact,
  it is true only when ``x`` is exactly zero: the generic closed form is exact
  everywhere except at the removable singularity itself, where the Taylor
  polynomial evaluated at 0 is exact too.
"""
from __future__ import annotations

from typing import Any, Sequence

import casadi
import numpy as np
import sympy

from lie_reduce.errors import GroupError

__all__ = ["NUMPY", "SYMPY", "CasadiBackend", "backend_of", "get_backend"]


def _value(x: Any) -> Any:
    """Evaluate a lazily given branch."""
    return x() if callable(x) else x


class NumpyBackend:
    """Float64 numpy evaluation; twists are 1-D arrays."""

    name = "numpy"
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    sqrt = staticmethod(np.sqrt)
    atan2 = staticmethod(np.arctan2)

    @staticmethod
    def zeros(rows: int, cols: int) -> np.ndarray:
        return np.zeros((rows, cols))

    @staticmethod
    def eye(n: int) -> np.ndarray:
        return np.eye(n)

    @staticmethod
    def matrix(rows: Sequence[Sequence[Any]]) -> np.ndarray:
        return np.array(rows, dtype=float)

    @staticmethod
    def vector(entries: Sequence[Any]) -> np.ndarray:
        return np.array(entries, dtype=float).reshape(-1)

    @staticmethod
    def matmul(a: Any, b: Any) -> np.ndarray:
        return a @ b

    @staticmethod
    def transpose(a: np.ndarray) -> np.ndarray:
        return a.T

    @staticmethod
    def vertcat(*blocks: Any) -> np.ndarray:
        return np.vstack(blocks)

    @staticmethod
    def horzcat(*blocks: Any) -> np.ndarray:
        return np.hstack(blocks)

    @staticmethod
    def where(cond: Any, a: Any, b: Any) -> Any:
        if np.ndim(cond) == 0:
            return _value(a) if bool(cond) else _value(b)
        return np.where(cond, _value(a), _value(b))

    @staticmethod
    def small(x: Any, tol: float) -> Any:
        return x < tol

    @staticmethod
    def asarray(x: Any) -> np.ndarray:
        try:
            return np.array(x, dtype=float)  # a copy: results never alias inputs
        except (TypeError, ValueError) as exc:
            raise GroupError(f"cannot convert {type(x).__name__} to a float array: {exc}") \
                from None

    @staticmethod
    def shape(x: np.ndarray) -> tuple[int, ...]:
        return tuple(x.shape)


class CasadiBackend:
    """CasADi evaluation producing ``kind`` (``casadi.SX``, ``MX`` or ``DM``).

    Branches use ``casadi.if_else`` so the result stays one expression graph.
    """

    name = "casadi"
    sin = staticmethod(casadi.sin)
    cos = staticmethod(casadi.cos)
    sqrt = staticmethod(casadi.sqrt)
    atan2 = staticmethod(casadi.atan2)

    def __init__(self, kind: type):
        self.kind = kind

    def __repr__(self) -> str:
        return f"CasadiBackend({self.kind.__name__})"

    def _cast(self, x: Any) -> Any:
        return x if isinstance(x, self.kind) else self.kind(x)

    def zeros(self, rows: int, cols: int) -> Any:
        return self.kind.zeros(rows, cols)

    def eye(self, n: int) -> Any:
        return self.kind.eye(n)

    def matrix(self, rows: Sequence[Sequence[Any]]) -> Any:
        return self._cast(casadi.vertcat(*[casadi.horzcat(*row) for row in rows]))

    def vector(self, entries: Sequence[Any]) -> Any:
        return self._cast(casadi.vertcat(*entries))

    @staticmethod
    def matmul(a: Any, b: Any) -> Any:
        return casadi.mtimes(a, b)

    @staticmethod
    def transpose(a: Any) -> Any:
        return a.T

    def vertcat(self, *blocks: Any) -> Any:
        return self._cast(casadi.vertcat(*blocks))

    def horzcat(self, *blocks: Any) -> Any:
        return self._cast(casadi.horzcat(*blocks))

    @staticmethod
    def where(cond: Any, a: Any, b: Any) -> Any:
        return casadi.if_else(cond, _value(a), _value(b))

    @staticmethod
    def small(x: Any, tol: float) -> Any:
        return x < tol

    def asarray(self, x: Any) -> Any:
        if isinstance(x, (list, tuple)):
            if x and all(isinstance(row, (list, tuple)) for row in x):
                return self.matrix(x)
            return self.vector(x)
        try:
            return self._cast(x)
        except (NotImplementedError, TypeError, RuntimeError) as exc:
            raise GroupError(f"cannot convert {type(x).__name__} to casadi."
                             f"{self.kind.__name__}: {exc}") from None

    @staticmethod
    def shape(x: Any) -> tuple[int, ...]:
        return tuple(x.shape)


def _sympy_is_zero(x: Any) -> bool:
    """Exactly zero? Symbolic expressions count as non-zero (generic branch)."""
    x = sympy.sympify(x)
    if x.free_symbols:
        return False
    known = x.is_zero
    if known is not None:
        return bool(known)
    try:  # cheap numeric rejection before the expensive exact test
        if abs(complex(x.evalf(30))) > 1e-20:
            return False
    except (TypeError, ValueError):
        return False
    return x.equals(0) is True


class SympyBackend:
    """Exact sympy evaluation; twists are column ``sympy.Matrix``."""

    name = "sympy"
    sin = staticmethod(sympy.sin)
    cos = staticmethod(sympy.cos)
    sqrt = staticmethod(sympy.sqrt)
    atan2 = staticmethod(sympy.atan2)

    @staticmethod
    def zeros(rows: int, cols: int) -> sympy.Matrix:
        return sympy.zeros(rows, cols)

    @staticmethod
    def eye(n: int) -> sympy.Matrix:
        return sympy.eye(n)

    @staticmethod
    def matrix(rows: Sequence[Sequence[Any]]) -> sympy.Matrix:
        return sympy.Matrix([[sympy.sympify(e) for e in row] for row in rows])

    @staticmethod
    def vector(entries: Sequence[Any]) -> sympy.Matrix:
        return sympy.Matrix([sympy.sympify(e) for e in entries])

    @staticmethod
    def matmul(a: Any, b: Any) -> sympy.Matrix:
        return a * b

    @staticmethod
    def transpose(a: sympy.Matrix) -> sympy.Matrix:
        return a.T

    @staticmethod
    def vertcat(*blocks: Any) -> sympy.Matrix:
        return sympy.Matrix.vstack(*blocks)

    @staticmethod
    def horzcat(*blocks: Any) -> sympy.Matrix:
        return sympy.Matrix.hstack(*blocks)

    @staticmethod
    def where(cond: Any, a: Any, b: Any) -> Any:
        # Only a decided-true condition selects ``a``; an undecidable
        # (symbolic) one takes the generic branch ``b``.
        return _value(a) if (cond is True or cond is sympy.true) else _value(b)

    @staticmethod
    def small(x: Any, tol: float) -> bool:
        return _sympy_is_zero(x)

    @staticmethod
    def asarray(x: Any) -> sympy.Matrix:
        if isinstance(x, sympy.MatrixBase):
            return sympy.Matrix(x)
        if isinstance(x, sympy.Basic) or np.ndim(x) == 0:
            return sympy.Matrix([[sympy.sympify(x)]])
        try:
            return sympy.Matrix(x)
        except (TypeError, ValueError, sympy.SympifyError) as exc:
            raise GroupError(f"cannot convert {type(x).__name__} to sympy.Matrix: {exc}") \
                from None

    @staticmethod
    def shape(x: sympy.Matrix) -> tuple[int, ...]:
        return tuple(x.shape)


NUMPY = NumpyBackend()
SYMPY = SympyBackend()
_CASADI = {kind: CasadiBackend(kind) for kind in (casadi.SX, casadi.MX, casadi.DM)}


def _kinds(obj: Any, found: set) -> None:
    """Collect the backend-relevant types inside ``obj`` (recursing into lists)."""
    if isinstance(obj, (casadi.SX, casadi.MX, casadi.DM)):
        found.add(type(obj))
    elif isinstance(obj, (sympy.Basic, sympy.MatrixBase)):
        found.add(sympy.Basic)
    elif isinstance(obj, (list, tuple)):
        for item in obj:
            _kinds(item, found)
    elif isinstance(obj, np.ndarray) and obj.dtype == object:
        for item in obj.flat:
            _kinds(item, found)


def backend_of(*objs: Any) -> Any:
    """The backend namespace for a set of arguments.

    Parameters
    ----------
    *objs
        Arguments of one group operation.

    Returns
    -------
    backend
        :data:`NUMPY`, :data:`SYMPY` or a :class:`CasadiBackend`.

    Raises
    ------
    GroupError
        If sympy and casadi objects (or casadi SX and MX) are mixed.

    Examples
    --------
    >>> import casadi
    >>> backend_of(casadi.SX.sym("x"), 1.0)
    CasadiBackend(SX)
    >>> backend_of([1.0, 2.0]).name
    'numpy'
    """
    found: set = set()
    for obj in objs:
        _kinds(obj, found)
    has_casadi = found & {casadi.SX, casadi.MX, casadi.DM}
    if sympy.Basic in found:
        if has_casadi:
            raise GroupError("cannot mix sympy and casadi arguments")
        return SYMPY
    if casadi.SX in found and casadi.MX in found:
        raise GroupError("cannot mix casadi.SX and casadi.MX arguments")
    for kind in (casadi.MX, casadi.SX, casadi.DM):
        if kind in found:
            return _CASADI[kind]
    return NUMPY


def get_backend(name: str) -> Any:
    """Backend namespace by name: ``"numpy"``, ``"casadi"`` (``DM``) or ``"sympy"``.

    ``"casadi.SX"``, ``"casadi.MX"`` and ``"casadi.DM"`` are accepted too.

    Examples
    --------
    >>> get_backend("sympy").name
    'sympy'
    """
    key = str(name).strip().lower()
    table: dict[str, Any] = {
        "numpy": NUMPY, "sympy": SYMPY, "casadi": _CASADI[casadi.DM],
        "casadi.dm": _CASADI[casadi.DM], "casadi.sx": _CASADI[casadi.SX],
        "casadi.mx": _CASADI[casadi.MX],
    }
    if key not in table:
        raise GroupError(f"unknown backend {name!r} (known: numpy, casadi, sympy)")
    return table[key]
