"""Algebras for the expression interpreter: what each operator means in each target.

The interpreter in :mod:`lie_reduce.expressions` walks a checked tree once; these classes say
what a number, a sum, a product, ... is in sympy (exact), in CasADi (SX graphs) and in the
shape algebra (shapes only, to check an expression before any symbolic work).
"""
from __future__ import annotations

import math

import casadi
import sympy as sp


class ShapeAlgebra:
    """Values are shapes; used to check an expression before any symbolic work."""

    def number(self, value):  # noqa: D102 - protocol methods, documented on the class
        return ()

    def constant_pi(self):
        return ()

    def lift(self, value, shape):
        return shape


class SympyAlgebra:
    """Exact evaluation: scalars are ``sympy.Expr``, arrays ``sympy.ImmutableMatrix``.

    Floats in the spec become exact decimals (``0.1`` -> ``1/10``) so that exact null spaces
    and zero tests downstream are not fooled by rounding.
    """

    def number(self, value):
        if isinstance(value, int):
            return sp.Integer(value)
        return sp.Rational(repr(value))

    def constant_pi(self):
        return sp.pi

    def add(self, a, b):
        return a + b

    def sub(self, a, b):
        return a - b

    def neg(self, a):
        return -a

    def scale(self, a, b):
        return a * b

    def elementwise(self, a, b):
        return sp.ImmutableMatrix(a.multiply_elementwise(b))

    def div(self, a, b):
        return a / b

    def power(self, a, b):
        return a ** b

    def matmul(self, a, b):
        return sp.ImmutableMatrix(a * b)

    def to_scalar(self, a):
        return a[0, 0]

    def transpose(self, a):
        return sp.ImmutableMatrix(a.T)

    def index(self, a, i, j):
        return a[i, j]

    def block(self, a, rows, cols):
        return sp.ImmutableMatrix(a.extract(list(rows), list(cols)))

    def call(self, name, args):
        f = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "sqrt": sp.sqrt, "exp": sp.exp,
             "log": sp.log, "abs": sp.Abs, "atan2": sp.atan2}.get(name)
        if f is not None:
            return f(*args)
        a = args[0]
        if name == "dot":
            return (a.T * args[1])[0, 0]
        if name == "cross":
            return sp.ImmutableMatrix(a.cross(args[1]))
        if name == "norm":
            return sp.sqrt((a.T * a)[0, 0])
        raise KeyError(name)


class CasadiAlgebra:
    """Symbolic CasADi evaluation: every value is an ``SX`` (scalars are 1x1)."""

    def number(self, value):
        return casadi.SX(float(value))

    def constant_pi(self):
        return casadi.SX(math.pi)

    def add(self, a, b):
        return a + b

    def sub(self, a, b):
        return a - b

    def neg(self, a):
        return -a

    def scale(self, a, b):
        return a * b

    def elementwise(self, a, b):
        return a * b

    def div(self, a, b):
        return a / b

    def power(self, a, b):
        return a ** b

    def matmul(self, a, b):
        return casadi.mtimes(a, b)

    def to_scalar(self, a):
        return a[0, 0]

    def transpose(self, a):
        return a.T

    def index(self, a, i, j):
        return a[i, j]

    def block(self, a, rows, cols):
        return a[list(rows), list(cols)]

    def call(self, name, args):
        f = {"sin": casadi.sin, "cos": casadi.cos, "tan": casadi.tan, "sqrt": casadi.sqrt,
             "exp": casadi.exp, "log": casadi.log, "abs": casadi.fabs,
             "atan2": casadi.atan2}.get(name)
        if f is not None:
            return f(*args)
        if name == "dot":
            return casadi.dot(args[0], args[1])
        if name == "cross":
            return casadi.cross(args[0], args[1])
        if name == "norm":
            return casadi.norm_2(args[0])
        raise KeyError(name)
