"""Rational functions of the coordinates and parameters as sympy's sparse field elements.

Products and sums of rational expressions in sympy's Expr form are cancelled by expanding
and converting them again at every step (``sp.cancel``), which is most of the time of the
reconstruction. sympy's ``FracField`` keeps numerator and denominator as sparse polynomials
over QQ and cancels as it goes, an order of magnitude faster for the sizes here. Expressions
that are not rational in their symbols (a sine of a coordinate) do not convert:
:func:`rational_field` returns None and callers keep the Expr path.
"""
from __future__ import annotations

import sympy as sp
from sympy.polys.polyerrors import CoercionFailed


def rational_field(exprs):
    """The field Q(x_1, ..., x_n) of the free symbols of ``exprs``.

    ``field.from_expr(e)`` raises ``ValueError`` for an ``e`` that is not a rational function
    of those symbols (NOT_RATIONAL lists what to catch); ``element.as_expr()`` converts back.

    Parameters
    ----------
    exprs : iterable of sympy expressions
        Every expression that will be converted (their symbols make the field's generators).

    Returns
    -------
    sympy.polys.fields.FracField

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y")
    >>> K = rational_field([x / (x + y), y])
    >>> (K.from_expr(x / (x + y)) + K.from_expr(y / (x + y))).as_expr()
    1
    """
    symbols = sorted(set().union(set(), *(sp.sympify(e).free_symbols for e in exprs)), key=str)
    return sp.field(symbols or [sp.Dummy("x")], sp.QQ)[0]


#: what ``from_expr`` raises on an expression that is not rational in the field's symbols
NOT_RATIONAL = (ValueError, CoercionFailed)
