"""The spec's expression language: parsed by an AST whitelist, never ``eval``ed.

An expression such as ``(1 - e1.T @ R.T @ e1) + 0.5 * (e2.T @ p)**2`` is parsed with
:func:`ast.parse` and every node is checked against a short whitelist (numbers, names, ``+ - * /
** @``, ``.T``, constant indexing and a fixed set of functions). The checked tree is kept and
evaluated by one interpreter over an *algebra*: the sympy algebra gives exact expressions, the
CasADi algebra gives SX graphs, and the shape algebra checks shapes at parse time. So a spec
cannot run code, and each operator's meaning is written once.

Shapes are ``()`` for a scalar and ``(rows, cols)`` otherwise; vectors are columns ``(n, 1)``.
A ``1 x 1`` result of ``@`` is a scalar, so ``e1.T @ R.T @ e1`` is a number.

Example
-------
>>> from lie_reduce.expressions import parse_expression, SympyAlgebra
>>> import sympy as sp
>>> e = parse_expression("0.5 * x**2 + sin(y)", {"x": (), "y": ()})
>>> e.evaluate(SympyAlgebra(), {"x": sp.Symbol("x"), "y": sp.Symbol("y")})
x**2/2 + sin(y)
"""
from __future__ import annotations

import ast
import math
import warnings
from dataclasses import dataclass
from typing import Any, Callable, Mapping

import casadi
import sympy as sp

from lie_reduce._algebras import CasadiAlgebra, ShapeAlgebra, SympyAlgebra
from lie_reduce.errors import SpecError

Shape = tuple  # () or (rows, cols)

MAX_LENGTH = 4000        # characters of one expression
MAX_NODES = 2000         # AST nodes of one expression
MAX_EXPONENT = 64        # |n| for a numeric exponent: x**99999999 is a typo or an attack
MAX_DIM = 16             # no spec needs bigger matrices; stops shape blow-ups

#: function name -> (arity, kind); kind says how shapes combine.
FUNCTIONS: dict[str, tuple[int, str]] = {
    "sin": (1, "scalar"), "cos": (1, "scalar"), "tan": (1, "scalar"), "sqrt": (1, "scalar"),
    "exp": (1, "scalar"), "log": (1, "scalar"), "abs": (1, "scalar"), "atan2": (2, "scalar2"),
    "dot": (2, "dot"), "cross": (2, "cross"), "norm": (1, "norm"),
}
CONSTANTS = {"pi"}

_OPERATOR_WORDS = {
    ast.Lambda: "a lambda", ast.Attribute: "attribute access", ast.Compare: "a comparison",
    ast.BoolOp: "'and'/'or'", ast.IfExp: "'if ... else'", ast.ListComp: "a comprehension",
    ast.GeneratorExp: "a comprehension", ast.DictComp: "a comprehension",
    ast.SetComp: "a comprehension", ast.Dict: "a dict", ast.Set: "a set", ast.List: "a list",
    ast.Tuple: "a tuple", ast.Starred: "'*'", ast.NamedExpr: "':='", ast.JoinedStr: "a string",
    ast.Await: "'await'", ast.Yield: "'yield'", ast.Slice: "a slice",
}
_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**", ast.MatMult: "@"}


class ExpressionError(SpecError):
    """An expression is not in the language, or its shapes do not fit."""


def _is_scalar(shape: Shape) -> bool:
    return shape == ()


def _shape_text(shape: Shape) -> str:
    if shape == ():
        return "a scalar"
    rows, cols = shape
    if cols == 1:
        return f"a {rows}-vector"
    if rows == 1:
        return f"a row {cols}-vector"
    return f"a {rows}x{cols} matrix"


# ----------------------------------------------------------------------------- the expression
@dataclass(frozen=True)
class Expression:
    """A checked expression: its text, its shape, and the names it uses.

    Build one with :func:`parse_expression`; evaluate it with :meth:`evaluate`.

    Attributes
    ----------
    text : str
        The expression as parsed (stripped; line breaks joined by spaces).
    shape : tuple
        ``()`` for a scalar, ``(rows, cols)`` otherwise.
    names : frozenset of str
        The known names the expression uses.
    tree : ast.Expression
        The checked syntax tree that :meth:`evaluate` interprets.

    Examples
    --------
    >>> e = parse_expression("x * y + 1", {"x": (), "y": (), "z": ()})
    >>> e.shape, sorted(e.names)
    ((), ['x', 'y'])
    """

    text: str
    shape: Shape
    names: frozenset
    tree: ast.Expression

    def evaluate(self, algebra, env: Mapping[str, Any]):
        """Evaluate in ``algebra`` with ``env`` mapping every used name to a value.

        Parameters
        ----------
        algebra : SympyAlgebra, CasadiAlgebra or ShapeAlgebra
            What the operators mean (from :mod:`lie_reduce._algebras`).
        env : mapping
            Name -> value for every name in :attr:`names`: numbers, or matrices and symbols
            of the algebra.

        Returns
        -------
        object
            The value in that algebra: a sympy expression or matrix, a CasADi SX, or a shape.

        Raises
        ------
        ExpressionError
            When ``env`` lacks a name the expression uses.

        Examples
        --------
        >>> import sympy as sp
        >>> e = parse_expression("dot(a, a)", {"a": (2, 1)})
        >>> e.evaluate(SympyAlgebra(), {"a": sp.ImmutableMatrix([1, 2])})
        5
        """
        missing = self.names - set(env)
        if missing:
            raise ExpressionError(f"no value for {sorted(missing)} in {self.text!r}")
        value, _shape = _Interpreter(algebra, env, self.text).run(self.tree.body)
        return value

    def to_sympy(self, env: Mapping[str, Any]):
        """Shorthand for ``evaluate(SympyAlgebra(), env)``.

        Parameters
        ----------
        env : mapping
            Name -> value (numbers, sympy symbols, expressions or matrices) for every used
            name.

        Returns
        -------
        sympy.Expr or sympy.ImmutableMatrix
            The exact value.

        Examples
        --------
        >>> import sympy as sp
        >>> e = parse_expression("x * y + 1", {"x": (), "y": ()})
        >>> e.to_sympy({"x": sp.Symbol("x"), "y": 2})
        2*x + 1
        """
        return self.evaluate(SympyAlgebra(), env)

    def to_casadi(self, env: Mapping[str, Any]):
        """Shorthand for ``evaluate(CasadiAlgebra(), env)``.

        Parameters
        ----------
        env : mapping
            Name -> value (numbers or ``casadi.SX``) for every used name.

        Returns
        -------
        casadi.SX
            The expression graph.

        Examples
        --------
        >>> import casadi
        >>> e = parse_expression("x * y + 1", {"x": (), "y": ()})
        >>> e.to_casadi({"x": casadi.SX.sym("x"), "y": casadi.SX.sym("y")})
        SX(((x*y)+1))
        """
        return self.evaluate(CasadiAlgebra(), env)


def parse_expression(text: Any, names: Mapping[str, Shape], *, field: str | None = None,
                     line: int | None = None) -> Expression:
    """Parse and check ``text`` over ``names`` (name -> shape).

    Never runs any of the text.

    Parameters
    ----------
    text : str, int or float
        The expression; a number is taken as its ``repr``.
    names : mapping
        Every name the expression may use -> its shape (``()`` or ``(rows, cols)``).
    field : str, optional
        The spec field it comes from, named in the error message.
    line : int, optional
        The spec line it comes from, named in the error message.

    Returns
    -------
    Expression
        The checked expression, with its shape and the names it uses.

    Raises
    ------
    ExpressionError
        (a ``SpecError``, so a ``ValueError``) naming the problem and the field.

    Examples
    --------
    >>> parse_expression("R.T @ p", {"R": (3, 3), "p": (3, 1)}).shape
    (3, 1)
    >>> parse_expression("__import__('os')", {})
    Traceback (most recent call last):
    ...
    lie_reduce.expressions.ExpressionError: unknown function '__import__' ...
    """
    def fail(msg):
        return ExpressionError(msg, field=field, line=line)

    if isinstance(text, bool) or text is None:
        raise fail(f"expected a number or an expression, got {text!r}")
    if isinstance(text, (int, float)):
        if not math.isfinite(text):
            raise fail(f"{text!r} is not a finite number")
        text = repr(text)
    if not isinstance(text, str):
        raise fail(f"expected a number or an expression, got {type(text).__name__}")
    source = text.strip()
    if not source:
        raise fail("empty expression")
    if len(source) > MAX_LENGTH:
        raise fail(f"expression longer than {MAX_LENGTH} characters; split it or simplify it")
    if "\n" in source or "\r" in source:
        source = " ".join(source.split())
    try:
        with warnings.catch_warnings():   # e.g. "invalid decimal literal": we report our own
            warnings.simplefilter("ignore")
            tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        raise fail(f"cannot parse {source!r}: {exc.msg}") from None
    except (ValueError, RecursionError, MemoryError, OverflowError):
        raise fail(f"cannot parse {source[:60]!r}: too deeply nested or invalid") from None
    count = sum(1 for _ in ast.walk(tree))
    if count > MAX_NODES:
        raise fail(f"expression has {count} parts (limit {MAX_NODES}); simplify it")
    used = frozenset(n.id for n in ast.walk(tree) if isinstance(n, ast.Name))
    try:
        _value, shape = _Interpreter(ShapeAlgebra(), dict(names), source).run(tree.body)
    except ExpressionError as exc:
        raise exc.located(field=field, line=line) from None
    except RecursionError:
        raise fail(f"{source[:60]!r} is too deeply nested") from None
    used = frozenset(u for u in used if u in names)
    return Expression(text=source, shape=shape, names=used, tree=tree)


# ----------------------------------------------------------------------------- interpreter
class _Interpreter:
    """Walks a parsed tree once; every node kind outside the whitelist is an error."""

    def __init__(self, algebra, env: Mapping[str, Any], text: str):
        self.alg = algebra
        self.env = env
        self.text = text
        self.shapes_only = isinstance(algebra, ShapeAlgebra)

    def error(self, msg: str) -> ExpressionError:
        return ExpressionError(f"{msg} in {self.text!r}")

    def run(self, node) -> tuple[Any, Shape]:
        method: Callable | None = getattr(self, "_" + type(node).__name__, None)
        if method is None:
            word = _OPERATOR_WORDS.get(type(node), f"'{type(node).__name__}'")
            raise self.error(f"{word} is not allowed")
        return method(node)

    # values ---------------------------------------------------------------
    def _Constant(self, node):
        v = node.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.error(f"{v!r} is not a number")
        if isinstance(v, float) and not math.isfinite(v):
            raise self.error(f"{v!r} is not a finite number")
        return (() if self.shapes_only else self.alg.number(v)), ()

    def _Name(self, node):
        name = node.id
        if name in CONSTANTS and name not in self.env:
            return (() if self.shapes_only else self.alg.constant_pi()), ()
        if name not in self.env:
            if name in FUNCTIONS:
                raise self.error(f"function '{name}' used without a call")
            known = ", ".join(sorted(self.env, key=_name_order))
            raise self.error(f"unknown name '{name}' (known: {known})")
        value = self.env[name]
        if self.shapes_only:
            return value, value
        return value, _value_shape(value)

    # operators ------------------------------------------------------------
    def _UnaryOp(self, node):
        value, shape = self.run(node.operand)
        if isinstance(node.op, ast.UAdd):
            return value, shape
        if isinstance(node.op, ast.USub):
            return (shape if self.shapes_only else self.alg.neg(value)), shape
        raise self.error(f"'{type(node.op).__name__}' is not allowed")

    def _BinOp(self, node):
        op = _BINOPS.get(type(node.op))
        if op is None:
            raise self.error(f"operator '{type(node.op).__name__}' is not allowed "
                             f"(allowed: + - * / ** @)")
        if op == "**":
            self._check_exponent(node.right)
        if op == "/" and _constant_value(node.right) == 0:
            raise self.error("division by zero")
        a, sa = self.run(node.left)
        b, sb = self.run(node.right)
        shape = self._result_shape(op, sa, sb)
        if self.shapes_only:
            return shape, shape
        alg = self.alg
        if op == "+":
            return alg.add(a, b), shape
        if op == "-":
            return alg.sub(a, b), shape
        if op == "*":
            if _is_scalar(sa) or _is_scalar(sb):
                return alg.scale(a, b), shape
            return alg.elementwise(a, b), shape
        if op == "/":
            return alg.div(a, b), shape
        if op == "**":
            return alg.power(a, b), shape
        product = alg.matmul(a, b)
        return (alg.to_scalar(product) if shape == () else product), shape

    def _result_shape(self, op, sa, sb) -> Shape:
        if op in "+-":
            if sa != sb:
                raise self.error(f"cannot {'add' if op == '+' else 'subtract'} "
                                 f"{_shape_text(sb)} {'to' if op == '+' else 'from'} "
                                 f"{_shape_text(sa)}")
            return sa
        if op == "*":
            if _is_scalar(sa):
                return sb
            if _is_scalar(sb) or sa == sb:
                return sa
            raise self.error(f"cannot multiply {_shape_text(sa)} by {_shape_text(sb)} "
                             f"elementwise; use @ for a matrix product")
        if op == "/":
            if not _is_scalar(sb):
                raise self.error(f"cannot divide by {_shape_text(sb)}")
            return sa
        if op == "**":
            if not (_is_scalar(sa) and _is_scalar(sb)):
                raise self.error("** needs a scalar base and exponent")
            return ()
        # matrix product
        if _is_scalar(sa) or _is_scalar(sb):
            raise self.error("@ needs two matrices or vectors; use * to scale")
        if sa[1] != sb[0]:
            raise self.error(f"cannot form {_shape_text(sa)} @ {_shape_text(sb)}: "
                             f"inner sizes {sa[1]} and {sb[0]} differ (transpose with .T?)")
        shape = (sa[0], sb[1])
        return () if shape == (1, 1) else shape

    def _check_exponent(self, node):
        """A numeric exponent must be small: ``x**10**10`` would hang any simplifier."""
        value = _constant_value(node)
        if value is not None and abs(value) > MAX_EXPONENT:
            raise self.error(f"exponent {value:g} is too large (|exponent| <= {MAX_EXPONENT})")

    # attribute, indexing, calls ------------------------------------------
    def _Attribute(self, node):
        if node.attr != "T":
            raise self.error(f"attribute access '.{node.attr}' is not allowed (only .T)")
        value, shape = self.run(node.value)
        if _is_scalar(shape):
            return value, shape
        new = (shape[1], shape[0])
        return (new if self.shapes_only else self.alg.transpose(value)), new

    def _Subscript(self, node):
        value, shape = self.run(node.value)
        if _is_scalar(shape):
            raise self.error("cannot index a scalar")
        keys = node.slice.elts if isinstance(node.slice, ast.Tuple) else [node.slice]
        if len(keys) > 2:
            raise self.error("at most two indices, e.g. R[0, 1]")
        rows, cols = shape
        if len(keys) == 1:
            if cols == 1:      # column vector: p[i] is an entry
                keys = [keys[0], None]
            elif rows == 1:    # row vector
                keys = [None, keys[0]]
            else:              # matrix: R[i] is row i, as in numpy
                keys = [keys[0], _FULL]
        picks = [self._index_range(k, n) for k, n in zip(keys, (rows, cols))]
        new = (len(picks[0]), len(picks[1]))
        new = () if new == (1, 1) else new
        if self.shapes_only:
            return new, new
        if new == ():
            return self.alg.index(value, picks[0][0], picks[1][0]), ()
        return self.alg.block(value, picks[0], picks[1]), new

    def _index_range(self, key, size) -> range:
        if key is None:
            return range(0, 1)
        if key is _FULL or (isinstance(key, ast.Slice) and key.lower is None
                            and key.upper is None and key.step is None):
            return range(size)
        if isinstance(key, ast.Slice):
            raise self.error("only the full slice ':' is allowed in an index")
        value = _constant_value(key)
        if value is None or value != int(value) or isinstance(value, float):
            raise self.error("an index must be a whole number, e.g. p[0]")
        value = int(value)
        if not 0 <= value < size:
            raise self.error(f"index {value} out of range 0..{size - 1} (indices are 0-based)")
        return range(value, value + 1)

    def _Call(self, node):
        if not isinstance(node.func, ast.Name):
            if not isinstance(node.func, ast.Attribute):
                self.run(node.func)   # names the construct, e.g. "a lambda is not allowed"
            raise self.error("only plain function calls like sin(x) are allowed")
        name = node.func.id
        if name not in FUNCTIONS:
            raise self.error(f"unknown function '{name}' "
                             f"(allowed: {', '.join(sorted(FUNCTIONS))})")
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise self.error(f"{name}() takes plain arguments only")
        arity, kind = FUNCTIONS[name]
        if len(node.args) != arity:
            raise self.error(f"{name}() takes {arity} argument{'s' * (arity > 1)}, "
                             f"got {len(node.args)}")
        values, shapes = zip(*(self.run(a) for a in node.args))
        shape = self._call_shape(name, kind, shapes)
        if self.shapes_only:
            return shape, shape
        return self.alg.call(name, list(values)), shape

    def _call_shape(self, name, kind, shapes) -> Shape:
        if kind in ("scalar", "scalar2"):
            if any(s != () for s in shapes):
                raise self.error(f"{name}() takes scalars, got "
                                 f"{', '.join(_shape_text(s) for s in shapes)}")
            return ()
        if any(s == () or s[1] != 1 for s in shapes):
            raise self.error(f"{name}() takes column vectors")
        if kind == "norm":
            return ()
        if shapes[0] != shapes[1]:
            raise self.error(f"{name}() of vectors of different lengths")
        if kind == "cross":
            if shapes[0] != (3, 1):
                raise self.error("cross() takes 3-vectors")
            return (3, 1)
        return ()


_FULL = object()  # marker: the whole row or column


def _constant_value(node) -> float | None:
    """The value of a node made only of number literals, + - * /, or None."""
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) \
            and not isinstance(node.value, bool):
        return node.value
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        inner = _constant_value(node.operand)
        if inner is None:
            return None
        return -inner if isinstance(node.op, ast.USub) else inner
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult,
                                                             ast.Div, ast.Pow)):
        a, b = _constant_value(node.left), _constant_value(node.right)
        if a is None or b is None:
            return None
        try:
            if isinstance(node.op, ast.Pow):
                if abs(b) > MAX_EXPONENT:
                    return float("inf")
                return float(a) ** float(b)
            if isinstance(node.op, ast.Div):
                return a / b
            if isinstance(node.op, ast.Mult):
                return a * b
            return a + b if isinstance(node.op, ast.Add) else a - b
        except (ZeroDivisionError, OverflowError, ValueError):
            return None
    return None


def _value_shape(value) -> Shape:
    """Shape of a concrete value given in an environment."""
    if isinstance(value, (casadi.SX, casadi.MX, casadi.DM)):
        return () if value.shape == (1, 1) else tuple(value.shape)
    if isinstance(value, sp.MatrixBase):
        return () if value.shape == (1, 1) else tuple(value.shape)
    return ()


def _name_order(name: str):
    """Sort known names as a reader expects: R, p, e1.., then the rest alphabetically."""
    first = {"R": 0, "p": 1}
    if name in first:
        return (first[name], name)
    if name[:1] == "e" and name[1:].isdigit():
        return (2, name)
    return (3, name)
