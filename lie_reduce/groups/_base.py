"""The shared base class of the matrix Lie groups SO(2), SE(2), SO(3), SE(3).

In the style of jaxlie's ``_base.py``: the dimensions are class variables and
every operation that does not depend on the particular group (argument
checking, backend dispatch, compose, inverse, ad, bracket, basis, symbolic
elements, sampling) is written here once. A group module only supplies the
formulas ``_hat``, ``_vee``, ``_exp``, ``_log``, ``_adjoint`` and a Haar sampler.

Elements are always homogeneous matrices ``g`` of shape
``(matrix_dim, matrix_dim)``; twists are vectors of length ``tangent_dim``,
translation part first (``xi^ = [[w^, v], [0, 0]]``). The backend (numpy,
casadi, sympy) is chosen from the argument types, see :mod:`._backend`.
"""
from __future__ import annotations

from typing import Any, ClassVar

import casadi
import numpy as np
import sympy

from lie_reduce.errors import GroupError
from lie_reduce.groups._backend import SYMPY, backend_of, get_backend

__all__ = ["MatrixLieGroup"]


class MatrixLieGroup:
    """Base class: a matrix Lie group whose elements are plain matrices.

    The classes are namespaces of classmethods; they are never instantiated.

    Attributes
    ----------
    name : str
        ``"SO2"``, ``"SE2"``, ``"SO3"`` or ``"SE3"``.
    matrix_dim : int
        Size of the (homogeneous) matrix representing an element.
    tangent_dim : int
        Dimension of the Lie algebra (length of a twist).
    space_dim : int
        The ``n`` of SO(n) / SE(n).
    has_translation : bool
        True for SE(n).

    Examples
    --------
    >>> from lie_reduce.groups import SE3, MatrixLieGroup
    >>> issubclass(SE3, MatrixLieGroup), SE3.matrix_dim, SE3.tangent_dim
    (True, 4, 6)
    """

    name: ClassVar[str]
    matrix_dim: ClassVar[int]
    tangent_dim: ClassVar[int]
    space_dim: ClassVar[int]
    has_translation: ClassVar[bool]
    #: the rotation subgroup SO(n) (the class itself for SO groups)
    rotation_group: ClassVar[type["MatrixLieGroup"]]

    def __init__(self) -> None:
        raise TypeError(f"{type(self).__name__} is a namespace of classmethods; "
                        "elements are plain matrices")

    # ------------------------------------------------------------ argument checks
    @classmethod
    def _twist_in(cls, xi: Any, B: Any = None) -> tuple[Any, list]:
        """Backend and the list of scalar entries of a twist; checks the length."""
        B = B or backend_of(xi)
        arr = B.asarray(xi)
        shape = B.shape(arr)
        n = cls.tangent_dim
        if shape not in {(n,), (n, 1), (1, n)} and not (n == 1 and shape in {(), (1,)}):
            raise GroupError(f"{cls.name} twist must have length {n}, got shape {shape}")
        if B.name == "numpy":
            arr = arr.reshape(-1)
        elif shape == (1, n):
            arr = B.transpose(arr)
        return B, [arr[i] for i in range(n)]

    @classmethod
    def _square_in(cls, X: Any, what: str, B: Any = None) -> tuple[Any, Any]:
        """Backend and matrix of shape (matrix_dim, matrix_dim)."""
        B = B or backend_of(X)
        arr = B.asarray(X)
        m = cls.matrix_dim
        if B.shape(arr) != (m, m):
            raise GroupError(f"{cls.name} {what} must have shape ({m}, {m}), "
                             f"got {B.shape(arr)}")
        return B, arr

    @classmethod
    def _element_in(cls, g: Any, B: Any = None) -> tuple[Any, Any]:
        return cls._square_in(g, "element", B)

    @classmethod
    def _from_rt(cls, B: Any, R: Any, p: list | None) -> Any:
        """Element from a rotation matrix and translation entries (no checks)."""
        n = cls.space_dim
        if not cls.has_translation:
            return R
        rows = [[R[i, j] for j in range(n)] + [p[i]] for i in range(n)]
        rows.append([0] * n + [1])
        return B.matrix(rows)

    @classmethod
    def _rt(cls, g: Any) -> tuple[Any, list]:
        """Rotation block and translation entries of an element (no checks)."""
        n = cls.space_dim
        R = g[0:n, 0:n]
        p = [g[i, n] for i in range(n)] if cls.has_translation else []
        return R, p

    # ------------------------------------------------------------ group-specific
    @classmethod
    def _hat(cls, B: Any, xi: list) -> Any:
        raise NotImplementedError

    @classmethod
    def _vee(cls, B: Any, X: Any) -> list:
        raise NotImplementedError

    @classmethod
    def _exp(cls, B: Any, xi: list) -> Any:
        raise NotImplementedError

    @classmethod
    def _log(cls, B: Any, g: Any) -> list:
        raise NotImplementedError

    @classmethod
    def _adjoint(cls, B: Any, g: Any) -> Any:
        raise NotImplementedError

    @classmethod
    def _haar_rotation(cls, rng: np.random.Generator) -> np.ndarray:
        raise NotImplementedError

    # ------------------------------------------------------------ public API
    @classmethod
    def identity(cls, backend: str = "numpy") -> Any:
        """The identity element.

        Parameters
        ----------
        backend : {"numpy", "casadi", "sympy"}
            ``"casadi"`` gives a ``casadi.DM`` (``"casadi.SX"``/``"casadi.MX"``
            are accepted too).

        Returns
        -------
        numpy.ndarray, casadi.DM or sympy.Matrix
            The ``(matrix_dim, matrix_dim)`` identity matrix in that backend.

        Examples
        --------
        >>> from lie_reduce.groups import SE2
        >>> SE2.identity().shape
        (3, 3)
        """
        return get_backend(backend).eye(cls.matrix_dim)

    @classmethod
    def compose(cls, a: Any, b: Any) -> Any:
        """Group product ``a b`` (matrix product).

        Parameters
        ----------
        a, b : array_like, casadi or sympy matrix
            Elements, ``(matrix_dim, matrix_dim)`` matrices; the backend is that of the
            arguments (casadi or sympy if either is).

        Returns
        -------
        matrix
            The product ``a @ b`` in that backend.

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SO2
        >>> np.allclose(SO2.compose(SO2.exp(0.5), SO2.exp(0.25)), SO2.exp(0.75))
        True
        """
        B = backend_of(a, b)
        _, a = cls._element_in(a, B)
        _, b = cls._element_in(b, B)
        return B.matmul(a, b)

    @classmethod
    def inverse(cls, g: Any) -> Any:
        """Inverse in closed form, ``[[R^T, -R^T p], [0, 1]]`` (no matrix inversion).

        Parameters
        ----------
        g : array_like, casadi or sympy matrix
            An element, ``(matrix_dim, matrix_dim)``.

        Returns
        -------
        matrix
            ``g^{-1}`` in the backend of ``g``.

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SE3
        >>> g = SE3.sample(np.random.default_rng(0))
        >>> np.allclose(SE3.compose(g, SE3.inverse(g)), np.eye(4))
        True
        """
        B, g = cls._element_in(g)
        R, p = cls._rt(g)
        Rt = B.transpose(R)
        if not cls.has_translation:
            return Rt
        q = -B.matmul(Rt, B.vector(p))
        return cls._from_rt(B, Rt, [q[i] for i in range(cls.space_dim)])

    @classmethod
    def hat(cls, xi: Any) -> Any:
        """Lie algebra matrix of a twist (translation part first).

        Parameters
        ----------
        xi : array_like, casadi or sympy vector
            A twist of length ``tangent_dim``, translation part first.

        Returns
        -------
        matrix
            The ``(matrix_dim, matrix_dim)`` algebra element ``xi^``.

        Examples
        --------
        >>> from lie_reduce.groups import SO3
        >>> SO3.hat([1.0, 2.0, 3.0])
        array([[ 0., -3.,  2.],
               [ 3.,  0., -1.],
               [-2.,  1.,  0.]])
        """
        B, x = cls._twist_in(xi)
        return cls._hat(B, x)

    @classmethod
    def vee(cls, X: Any) -> Any:
        """Twist of a Lie algebra matrix (inverse of :meth:`hat`).

        Reads the independent entries; ``X`` is assumed to lie in the algebra.

        Parameters
        ----------
        X : array_like, casadi or sympy matrix
            A ``(matrix_dim, matrix_dim)`` matrix of the Lie algebra.

        Returns
        -------
        vector
            The twist of length ``tangent_dim`` (1-D for numpy, a column otherwise).

        Examples
        --------
        >>> from lie_reduce.groups import SE2
        >>> SE2.vee(SE2.hat([1.0, 2.0, 3.0]))
        array([1., 2., 3.])
        """
        B, X = cls._square_in(X, "algebra matrix")
        return B.vector(cls._vee(B, X))

    @classmethod
    def exp(cls, xi: Any) -> Any:
        """Exponential map, closed form with Taylor branches near the identity.

        Parameters
        ----------
        xi : array_like, casadi or sympy vector
            A twist of length ``tangent_dim`` (a scalar for SO(2)).

        Returns
        -------
        matrix
            The element ``exp(xi^)``, ``(matrix_dim, matrix_dim)``.

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SO2
        >>> np.allclose(SO2.exp(np.pi / 2), [[0, -1], [1, 0]])
        True
        """
        B, x = cls._twist_in(xi)
        return cls._exp(B, x)

    @classmethod
    def log(cls, g: Any) -> Any:
        """Logarithm (rotation angle in [0, pi]), inverse of :meth:`exp`.

        Parameters
        ----------
        g : array_like, casadi or sympy matrix
            An element, ``(matrix_dim, matrix_dim)``.

        Returns
        -------
        vector
            The twist ``xi`` with ``exp(xi) == g``, length ``tangent_dim``.

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SE3
        >>> xi = np.array([0.1, 0.2, 0.3, 0.4, -0.5, 0.6])
        >>> np.allclose(SE3.log(SE3.exp(xi)), xi)
        True
        """
        B, g = cls._element_in(g)
        return B.vector(cls._log(B, g))

    @classmethod
    def adjoint(cls, g: Any) -> Any:
        """Adjoint matrix ``Ad_g`` with ``hat(Ad_g xi) = g hat(xi) g^{-1}``.

        Parameters
        ----------
        g : array_like, casadi or sympy matrix
            An element, ``(matrix_dim, matrix_dim)``.

        Returns
        -------
        matrix
            ``Ad_g``, ``(tangent_dim, tangent_dim)``.

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SO3
        >>> R = SO3.exp([0.0, 0.0, 1.0])
        >>> np.allclose(SO3.adjoint(R), R)
        True
        """
        B, g = cls._element_in(g)
        return cls._adjoint(B, g)

    @classmethod
    def bracket(cls, x: Any, y: Any) -> Any:
        """Lie bracket ``vee(hat(x) hat(y) - hat(y) hat(x))``.

        Parameters
        ----------
        x, y : array_like, casadi or sympy vector
            Twists of length ``tangent_dim``.

        Returns
        -------
        vector
            The twist ``[x, y]``.

        Examples
        --------
        >>> from lie_reduce.groups import SO3
        >>> SO3.bracket([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        array([0., 0., 1.])
        """
        B = backend_of(x, y)
        X = cls._hat(*cls._twist_in(x, B))
        Y = cls._hat(*cls._twist_in(y, B))
        return B.vector(cls._vee(B, B.matmul(X, Y) - B.matmul(Y, X)))

    @classmethod
    def ad(cls, xi: Any) -> Any:
        """Matrix of ``ad_xi``: ``ad(x) @ y == bracket(x, y)``.

        Built column by column from the brackets with the basis, so it is
        correct for every group by construction.

        Parameters
        ----------
        xi : array_like, casadi or sympy vector
            A twist of length ``tangent_dim``.

        Returns
        -------
        matrix
            ``ad_xi``, ``(tangent_dim, tangent_dim)``.

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SO3
        >>> np.allclose(SO3.ad([1.0, 2.0, 3.0]), SO3.hat([1.0, 2.0, 3.0]))
        True
        """
        B, x = cls._twist_in(xi)
        X = cls._hat(B, x)
        n = cls.tangent_dim
        cols = []
        for j in range(n):
            E = cls._hat(B, [1 if i == j else 0 for i in range(n)])
            cols.append(cls._vee(B, B.matmul(X, E) - B.matmul(E, X)))
        return B.matrix([[cols[j][i] for j in range(n)] for i in range(n)])

    @classmethod
    def basis(cls, backend: str = "numpy") -> list:
        """The algebra basis ``[hat(e_1), ..., hat(e_n)]``.

        Parameters
        ----------
        backend : {"numpy", "casadi", "sympy"}
            The backend of the matrices.

        Returns
        -------
        list
            ``tangent_dim`` algebra matrices, ``(matrix_dim, matrix_dim)`` each.

        Examples
        --------
        >>> from lie_reduce.groups import SE3
        >>> len(SE3.basis())
        6
        """
        B = get_backend(backend)
        n = cls.tangent_dim
        return [cls._hat(B, [1 if i == j else 0 for i in range(n)]) for j in range(n)]

    @classmethod
    def rotation(cls, g: Any) -> Any:
        """Rotation block ``R`` of an element (``g`` itself for SO groups).

        Parameters
        ----------
        g : array_like, casadi or sympy matrix
            An element, ``(matrix_dim, matrix_dim)``.

        Returns
        -------
        matrix
            The ``(space_dim, space_dim)`` rotation block.

        Examples
        --------
        >>> from lie_reduce.groups import SE2
        >>> SE2.rotation(SE2.identity()).shape
        (2, 2)
        """
        B, g = cls._element_in(g)
        n = cls.space_dim
        return B.matrix([[g[i, j] for j in range(n)] for i in range(n)])

    @classmethod
    def flatten(cls, g: Any) -> list:
        """The entries of an element, ``R`` row-major then ``p`` (``R`` alone for SO groups).

        The order of :meth:`symbolic_element`'s symbols, of a pose measurement and of the
        generated controllers' ``pose`` arrays.

        Parameters
        ----------
        g : array_like, casadi or sympy matrix
            An element, ``(matrix_dim, matrix_dim)``; indexed as it is (no conversion), so
            the entries keep its type.

        Returns
        -------
        list
            ``space_dim**2`` rotation entries, then ``space_dim`` translation entries for SE
            groups.

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SE2, SO2
        >>> [float(v) for v in SE2.flatten(np.array([[0, -1, 5], [1, 0, 6], [0, 0, 1]]))]
        [0.0, -1.0, 1.0, 0.0, 5.0, 6.0]
        >>> len(SO2.flatten(SO2.identity()))
        4
        """
        n = cls.space_dim
        entries = [g[i, j] for i in range(n) for j in range(n)]
        if cls.has_translation:
            entries += [g[i, n] for i in range(n)]
        return entries

    @classmethod
    def translation(cls, g: Any) -> Any:
        """Translation ``p`` of an SE element (1-D for numpy, a column otherwise).

        Parameters
        ----------
        g : array_like, casadi or sympy matrix
            An element of SE(2) or SE(3).

        Returns
        -------
        vector
            The translation, length ``space_dim``.

        Raises
        ------
        GroupError
            For an SO group (its elements have no translation).

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SE2
        >>> SE2.translation(SE2.from_rotation_translation(np.eye(2), [1.0, 2.0]))
        array([1., 2.])
        """
        if not cls.has_translation:
            raise GroupError(f"{cls.name} elements have no translation")
        B, g = cls._element_in(g)
        return B.vector(cls._rt(g)[1])

    @classmethod
    def from_rotation_translation(cls, R: Any, p: Any = None) -> Any:
        """Element from a rotation matrix and (for SE groups) a translation.

        Parameters
        ----------
        R : array_like, casadi or sympy matrix
            A ``(space_dim, space_dim)`` rotation matrix (not checked to be orthogonal).
        p : array_like, optional
            The translation, length ``space_dim``; required for SE groups, refused for SO groups.

        Returns
        -------
        matrix
            The element, ``(matrix_dim, matrix_dim)``.

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SE2
        >>> SE2.from_rotation_translation(np.eye(2), [1.0, 2.0])[:, 2]
        array([1., 2., 1.])
        """
        n = cls.space_dim
        if cls.has_translation and p is None:
            raise GroupError(f"{cls.name} needs a translation p of length {n}")
        if not cls.has_translation and p is not None:
            raise GroupError(f"{cls.name} elements have no translation")
        B = backend_of(R, p)
        R = B.asarray(R)
        if B.shape(R) != (n, n):
            raise GroupError(f"{cls.name} rotation must have shape ({n}, {n}), "
                             f"got {B.shape(R)}")
        if not cls.has_translation:
            return B.matrix([[R[i, j] for j in range(n)] for i in range(n)])
        p = B.asarray(p)
        if B.shape(p) not in {(n,), (n, 1), (1, n)}:
            raise GroupError(f"{cls.name} translation must have length {n}, "
                             f"got shape {B.shape(p)}")
        if B.name == "numpy":
            p = p.reshape(-1)
        return cls._from_rt(B, R, [p[i] for i in range(n)])

    @classmethod
    def symbolic_element(cls, backend: str = "sympy") -> tuple[Any, dict]:
        """An element made of named symbols, and the symbols by name.

        Rotation entries are ``R11`` ... ``Rnn`` (row, column, 1-based),
        translations ``p1`` ... ``pn``; SE elements get the constant bottom row
        ``[0 ... 0 1]``. sympy symbols are created with ``real=True``.

        Parameters
        ----------
        backend : {"sympy", "casadi"}
            ``"casadi"`` gives ``casadi.SX`` symbols.

        Returns
        -------
        g : sympy.Matrix or casadi.SX
            The symbolic element.
        symbols : dict
            Ordered name -> symbol (rotation row-major, then translation).

        Examples
        --------
        >>> from lie_reduce.groups import SE2
        >>> g, syms = SE2.symbolic_element()
        >>> list(syms)
        ['R11', 'R12', 'R21', 'R22', 'p1', 'p2']
        """
        key = str(backend).strip().lower()
        if key == "sympy":
            B = SYMPY
            make = lambda name: sympy.Symbol(name, real=True)  # noqa: E731
        elif key in {"casadi", "casadi.sx"}:
            B = get_backend("casadi.sx")
            make = casadi.SX.sym
        else:
            raise GroupError(f"unknown symbolic backend {backend!r} (known: sympy, casadi)")
        n = cls.space_dim
        symbols = {f"R{i + 1}{j + 1}": make(f"R{i + 1}{j + 1}")
                   for i in range(n) for j in range(n)}
        if cls.has_translation:
            symbols.update({f"p{i + 1}": make(f"p{i + 1}") for i in range(n)})
        R = B.matrix([[symbols[f"R{i + 1}{j + 1}"] for j in range(n)] for i in range(n)])
        p = [symbols[f"p{i + 1}"] for i in range(n)] if cls.has_translation else None
        return cls._from_rt(B, R, p), symbols

    @classmethod
    def sample(cls, rng: np.random.Generator, near: str | None = None) -> np.ndarray:
        """A random numpy element.

        Parameters
        ----------
        rng : numpy.random.Generator
            The source of randomness.
        near : {None, "identity", "half_turn"}
            ``None``: Haar-uniform rotation, standard normal translation.
            ``"identity"``: ``exp(xi)`` with ``|xi|`` log-uniform in
            [1e-9, 1e-4] and a random direction.
            ``"half_turn"``: rotation by ``pi - d`` (``d`` log-uniform in
            [1e-9, 1e-4]) about a random axis, standard normal translation.

        Returns
        -------
        numpy.ndarray
            An element, ``(matrix_dim, matrix_dim)``.

        Examples
        --------
        >>> import numpy as np
        >>> from lie_reduce.groups import SO3
        >>> R = SO3.sample(np.random.default_rng(1), near="half_turn")
        >>> bool(abs(np.trace(R) + 1) < 1e-7)
        True
        """
        n = cls.space_dim
        if near is None:
            R = cls.rotation_group._haar_rotation(rng)
        elif near == "identity":
            direction = rng.standard_normal(cls.tangent_dim)
            direction /= np.linalg.norm(direction)
            return cls.exp(direction * 10.0 ** rng.uniform(-9, -4))
        elif near == "half_turn":
            rot = cls.rotation_group
            axis = rng.standard_normal(rot.tangent_dim)
            axis /= np.linalg.norm(axis)
            R = rot.exp(axis * (np.pi - 10.0 ** rng.uniform(-9, -4)))
        else:
            raise GroupError(f"unknown sample kind near={near!r} "
                             "(known: None, 'identity', 'half_turn')")
        p = rng.standard_normal(n) if cls.has_translation else None
        return cls.from_rotation_translation(R, p)
