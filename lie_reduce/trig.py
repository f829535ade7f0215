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
    """True when ``a`` appears in ``expr`` only inside sin(a) and cos(a) (an angle of it)."""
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
        """The expression in S, C (sin(2q) etc. expanded first)."""
        return self.reduce(sp.expand_trig(sp.sympify(expr)).xreplace(self.forward))

    def exact(self, expr: sp.Expr) -> bool:
        """True when no function of a coordinate is left, so the normal form is canonical."""
        return not any(f.free_symbols & set(self.coordinates)
                       for f in expr.atoms(sp.Function, sp.Pow) if not f.is_polynomial())

    def _reduce_polynomial(self, p: sp.Expr) -> sp.Expr:
        for q in self.coordinates:
            s, c = self.S[q], self.C[q]
            if p.has(s):
                p = sp.rem(sp.expand(p), s**2 + c**2 - 1, s)
        return sp.expand(p)

    def reduce(self, expr: sp.Expr) -> sp.Expr:
        """Normal form: reduced numerator over reduced denominator, common factors cancelled."""
        if expr.is_polynomial():
            # no fraction to bring together (most chart Jacobian entries): the same normal
            # form without the two rational-function passes
            return sp.cancel(self._reduce_polynomial(expr))
        return self._reduce_rational(expr)

    def _reduce_rational(self, expr: sp.Expr) -> sp.Expr:
        num, den = sp.fraction(sp.cancel(sp.together(expr)))
        return sp.cancel(self._reduce_polynomial(num) / self._reduce_polynomial(den))

    def is_zero(self, expr: sp.Expr) -> bool:
        num = self._reduce_polynomial(sp.fraction(sp.together(expr))[0])
        if num == 0:
            return True
        # Outside the polynomial setting the normal form is not canonical: ask sympy.
        return not self.exact(num) and sp.simplify(self.trig(num)) == 0

    def derivative(self, expr: sp.Expr, q: sp.Symbol) -> sp.Expr:
        """d/dq by the chain rule, with dS/dq = C and dC/dq = -S."""
        s, c = self.S[q], self.C[q]
        return sp.diff(expr, q) + c * sp.diff(expr, s) - s * sp.diff(expr, c)

    def depends_on(self, expr: sp.Expr, q: sp.Symbol) -> bool:
        return not self.is_zero(self.derivative(expr, q))

    def mentions(self, expr: sp.Expr, q: sp.Symbol) -> bool:
        return bool(expr.free_symbols & {q, self.S[q], self.C[q]})

    def drop(self, expr: sp.Expr, q: sp.Symbol) -> sp.Expr:
        """``expr`` (known not to depend on q) with q removed, at a point where it is defined."""
        for s_val, c_val in _CIRCLE_POINTS:
            at = self.reduce(expr.xreplace({self.S[q]: s_val, self.C[q]: c_val, q: c_val}))
            if not at.has(sp.zoo, sp.nan) and sp.fraction(at)[1] != 0:
                return at
        raise SpecError(f"cannot evaluate {self.trig(expr)} away from {q}", field="chart")

    def trig(self, expr: sp.Expr) -> sp.Expr:
        """Back to sin/cos, tidied by trigsimp (cheap: the expressions are small by now)."""
        return sp.trigsimp(sp.factor(expr).xreplace(self.backward))

    def factors(self, expr: sp.Expr) -> list:
        """Non-constant factors of a polynomial in normal form, sign normalised, in sin/cos."""
        out = []
        for f, _mult in sp.factor_list(self._reduce_polynomial(expr))[1]:
            if not any(self.mentions(f, q) for q in self.coordinates):
                continue  # a constant (or parameter) factor vanishes nowhere in the chart
            out.append(self.trig(-f if f.could_extract_minus_sign() else f))
        return out
