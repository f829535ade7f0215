"""Exact normal forms for expressions in sin and cos of coordinates (charts, Lie derivatives).

Chart elements are polynomial in sin/cos of the angles, so Lie derivatives of chart systems are
rational functions in S_q = sin q, C_q = cos q and other symbols. Reducing modulo
S_q^2 + C_q^2 - 1 gives an exact zero test, much faster than trigsimp.
"""
from __future__ import annotations

from typing import Sequence

import sympy as sp

from lie_reduce.errors import SpecError


def only_through_trig(expr, a) -> bool:
    """True when ``a`` appears in ``expr`` only inside sin(a) and cos(a) (an angle of it).

    Parameters
    ----------
    expr : sympy expression
        The expression to inspect (expanded with ``expand_trig`` first, so sin(2 a) counts).
    a : sympy Symbol
        The coordinate.

    Returns
    -------
    bool

    Examples
    --------
    >>> import sympy as sp
    >>> a = sp.Symbol("a")
    >>> only_through_trig(sp.sin(a)**2 + sp.cos(a), a), only_through_trig(a * sp.sin(a), a)
    (True, False)
    """
    s, c = sp.Dummy(), sp.Dummy()
    e = sp.expand_trig(sp.sympify(expr)).xreplace({sp.sin(a): s, sp.cos(a): c})
    return a not in e.free_symbols


# Rational points on the unit circle (S, C) and plain values, tried in turn when an expression
# that provably does not depend on a coordinate still mentions it and the coordinate must go.
_CIRCLE_POINTS = ((0, 1), (1, 0), (sp.Rational(3, 5), sp.Rational(4, 5)),
                  (sp.Rational(5, 13), sp.Rational(12, 13)))


class TrigPolynomials:
    """sin q, cos q of each coordinate as variables S_q, C_q modulo S_q^2 + C_q^2 - 1.

    Chart elements are polynomial in sin/cos of the angles, so every expression of the
    derivation is a rational function in S, C and the other symbols. Reducing numerator and
    denominator modulo the circle relations (a Groebner basis, one relation per coordinate)
    gives a normal form: an expression is identically zero iff its reduced numerator is 0.
    That is exact and much faster than trigsimp on the 6 x 6 Jacobian.

    Parameters
    ----------
    coordinates : sequence of sympy.Symbol
        The chart coordinates q whose sin and cos become the variables S_q, C_q (sympy
        ``Dummy`` symbols, printed ``_S_q`` and ``_C_q``).

    Examples
    --------
    >>> import sympy as sp
    >>> q = sp.Symbol("q", real=True)
    >>> T = TrigPolynomials([q])
    >>> T.poly(sp.sin(2 * q))
    2*_C_q*_S_q
    >>> T.is_zero(T.poly(sp.sin(q)**2 + sp.cos(q)**2 - 1))
    True
    """

    def __init__(self, coordinates: Sequence[sp.Symbol]):
        self.coordinates = tuple(coordinates)
        self.S = {q: sp.Dummy(f"S_{q.name}", real=True) for q in self.coordinates}
        self.C = {q: sp.Dummy(f"C_{q.name}", real=True) for q in self.coordinates}
        self.forward, self.backward = {}, {}
        for q in self.coordinates:
            s, c = self.S[q], self.C[q]
            self.forward.update({sp.sin(q): s, sp.cos(q): c, sp.tan(q): s / c, sp.cot(q): c / s,
                                 sp.sec(q): 1 / c, sp.csc(q): 1 / s})
            self.backward.update({s: sp.sin(q), c: sp.cos(q)})

    def poly(self, expr) -> sp.Expr:
        """The expression in S, C (sin(2q) etc. expanded first).

        Parameters
        ----------
        expr : sympy expression or number
            An expression in sin, cos, tan, cot, sec, csc of the coordinates and other symbols.

        Returns
        -------
        sympy.Expr
            Its normal form (:meth:`reduce`) in S_q, C_q.

        Examples
        --------
        >>> import sympy as sp
        >>> q, a = sp.symbols("q a", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.poly(sp.sin(q)**2 + sp.cos(q)**2)
        1
        """
        return self.reduce(sp.expand_trig(sp.sympify(expr)).xreplace(self.forward))

    def exact(self, expr: sp.Expr) -> bool:
        """True when no function of a coordinate is left, so the normal form is canonical.

        Parameters
        ----------
        expr : sympy.Expr
            An expression, usually from :meth:`poly`.

        Returns
        -------
        bool
            False when a non-polynomial function (``exp(q)``, ``sqrt(q)``...) of a coordinate
            remains, where :meth:`is_zero` must fall back to sympy.

        Examples
        --------
        >>> import sympy as sp
        >>> q, a = sp.symbols("q a", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.exact(T.poly(a * sp.sin(q))), T.exact(sp.exp(q))
        (True, False)
        """
        return not any(f.free_symbols & set(self.coordinates)
                       for f in expr.atoms(sp.Function, sp.Pow) if not f.is_polynomial())

    def _reduce_polynomial(self, p: sp.Expr) -> sp.Expr:
        for q in self.coordinates:
            s, c = self.S[q], self.C[q]
            if p.has(s):
                p = sp.rem(sp.expand(p), s**2 + c**2 - 1, s)
        return sp.expand(p)

    def reduce(self, expr: sp.Expr) -> sp.Expr:
        """Normal form: reduced numerator over reduced denominator, common factors cancelled.

        Parameters
        ----------
        expr : sympy.Expr
            A rational function in S_q, C_q and other symbols.

        Returns
        -------
        sympy.Expr
            The normal form: S_q appears at most to the first power in numerator and denominator.

        Examples
        --------
        >>> import sympy as sp
        >>> q, a = sp.symbols("q a", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.reduce(T.S[q]**2)
        1 - _C_q**2
        """
        if expr.is_polynomial():
            # no fraction to bring together (most chart Jacobian entries): the same normal
            # form without the two rational-function passes
            return sp.cancel(self._reduce_polynomial(expr))
        return self._reduce_rational(expr)

    def _reduce_rational(self, expr: sp.Expr) -> sp.Expr:
        num, den = sp.fraction(sp.cancel(sp.together(expr)))
        return sp.cancel(self._reduce_polynomial(num) / self._reduce_polynomial(den))

    def is_zero(self, expr: sp.Expr) -> bool:
        """Whether ``expr`` is identically zero on the chart.

        Parameters
        ----------
        expr : sympy.Expr
            A rational function in S, C and other symbols.

        Returns
        -------
        bool
            True when its reduced numerator is 0 (exact), or, when a non-polynomial function
            of a coordinate remains, when sympy simplifies it to 0.

        Examples
        --------
        >>> import sympy as sp
        >>> q = sp.Symbol("q", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.is_zero(T.poly(sp.sin(q)**2 + sp.cos(q)**2 - 1)), T.is_zero(T.poly(sp.sin(q)))
        (True, False)
        """
        num = self._reduce_polynomial(sp.fraction(sp.together(expr))[0])
        if num == 0:
            return True
        # Outside the polynomial setting the normal form is not canonical: ask sympy.
        return not self.exact(num) and sp.simplify(self.trig(num)) == 0

    def derivative(self, expr: sp.Expr, q: sp.Symbol) -> sp.Expr:
        """d/dq by the chain rule, with dS/dq = C and dC/dq = -S.

        Parameters
        ----------
        expr : sympy.Expr
            An expression in S, C and the coordinates.
        q : sympy.Symbol
            One of the coordinates.

        Returns
        -------
        sympy.Expr
            The derivative, not reduced.

        Examples
        --------
        >>> import sympy as sp
        >>> q, a = sp.symbols("q a", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.derivative(T.poly(sp.sin(q)), q)
        _C_q
        """
        s, c = self.S[q], self.C[q]
        return sp.diff(expr, q) + c * sp.diff(expr, s) - s * sp.diff(expr, c)

    def depends_on(self, expr: sp.Expr, q: sp.Symbol) -> bool:
        """Whether ``expr`` varies with the coordinate ``q`` (its derivative is not zero).

        Parameters
        ----------
        expr : sympy.Expr
            An expression in S, C and the coordinates.
        q : sympy.Symbol
            One of the coordinates.

        Returns
        -------
        bool
            False when d expr / dq is identically zero, even if ``expr`` mentions q.

        Examples
        --------
        >>> import sympy as sp
        >>> q = sp.Symbol("q", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.depends_on(T.S[q]**2 + T.C[q]**2, q), T.depends_on(T.S[q], q)
        (False, True)
        """
        return not self.is_zero(self.derivative(expr, q))

    def mentions(self, expr: sp.Expr, q: sp.Symbol) -> bool:
        """Whether ``expr`` contains q, S_q or C_q (syntactically; see :meth:`depends_on`).

        Parameters
        ----------
        expr : sympy.Expr
            An expression in S, C and the coordinates.
        q : sympy.Symbol
            One of the coordinates.

        Returns
        -------
        bool
            True when one of the three symbols of ``q`` is among its free symbols.

        Examples
        --------
        >>> import sympy as sp
        >>> q, a = sp.symbols("q a", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.mentions(T.S[q] + a, q), T.mentions(a, q)
        (True, False)
        """
        return bool(expr.free_symbols & {q, self.S[q], self.C[q]})

    def drop(self, expr: sp.Expr, q: sp.Symbol) -> sp.Expr:
        """``expr`` (known not to depend on q) with q removed, at a point where it is defined.

        Parameters
        ----------
        expr : sympy.Expr
            An expression in S_q, C_q (and q) that :meth:`depends_on` says does not depend on q.
        q : sympy.Symbol
            The coordinate to remove.

        Returns
        -------
        sympy.Expr
            ``expr`` evaluated at the first rational point of the circle where it is defined.

        Raises
        ------
        SpecError
            When it is undefined at every point tried.

        Examples
        --------
        >>> import sympy as sp
        >>> q, a = sp.symbols("q a", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.drop(T.poly(a * (sp.sin(q)**2 + sp.cos(q)**2)), q)
        a
        """
        for s_val, c_val in _CIRCLE_POINTS:
            at = self.reduce(expr.xreplace({self.S[q]: s_val, self.C[q]: c_val, q: c_val}))
            if not at.has(sp.zoo, sp.nan) and sp.fraction(at)[1] != 0:
                return at
        raise SpecError(f"cannot evaluate {self.trig(expr)} away from {q}", field="chart")

    def trig(self, expr: sp.Expr) -> sp.Expr:
        """Back to sin/cos, tidied by trigsimp (cheap: the expressions are small by now).

        Parameters
        ----------
        expr : sympy.Expr
            An expression in S, C.

        Returns
        -------
        sympy.Expr
            The same in ``sin(q)``, ``cos(q)``.

        Examples
        --------
        >>> import sympy as sp
        >>> q, a = sp.symbols("q a", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.trig(T.poly(sp.tan(q)))
        tan(q)
        """
        return sp.trigsimp(sp.factor(expr).xreplace(self.backward))

    def factors(self, expr: sp.Expr) -> list:
        """Non-constant factors of a polynomial in normal form, sign normalised, in sin/cos.

        Parameters
        ----------
        expr : sympy.Expr
            A polynomial in S, C and other symbols.

        Returns
        -------
        list of sympy.Expr
            Its factors that mention a coordinate, in sin/cos (constant and parameter factors,
            which vanish nowhere in the chart, are left out).

        Examples
        --------
        >>> import sympy as sp
        >>> q, a = sp.symbols("q a", real=True)
        >>> T = TrigPolynomials([q])
        >>> T.factors(T.poly(a * sp.sin(q) * sp.cos(q)**2 - 2 * sp.sin(q)))
        [sin(q), a*cos(q)**2 - 2]
        """
        out = []
        for f, _mult in sp.factor_list(self._reduce_polynomial(expr))[1]:
            if not any(self.mentions(f, q) for q in self.coordinates):
                continue  # a constant (or parameter) factor vanishes nowhere in the chart
            out.append(self.trig(-f if f.could_extract_minus_sign() else f))
        return out
