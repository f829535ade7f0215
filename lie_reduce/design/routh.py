"""Routh arrays and Hurwitz (Lienard-Chipart) stability conditions with symbolic gains.

The closed-loop characteristic polynomial of a linear design holds gains and uncertain
parameters symbolically, e.g. (3.12) of the needle-steering thesis. The conditions returned
here are polynomial inequalities ``expr > 0`` that were never divided by an expression of
unknown sign, so they stay exact for every value of the symbols.

>>> import sympy as sp
>>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
>>> p = lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k
>>> hurwitz_conditions(p, lam)
[K1*kappa > 0, K3 > 0, kappa*(-K1 + K2*K3 + K3*kappa) > 0]
>>> hurwitz_conditions(p, lam, positive=[k])
[K1 > 0, K3 > 0, -K1 + K2*K3 + K3*kappa > 0]
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np
import sympy as sp

EPS = sp.Symbol("epsilon", positive=True)     # stands for a zero pivot, taken to 0+
FALSE = sp.Gt(sp.Integer(0), 0, evaluate=False)  # "0 > 0": a condition no value satisfies


@dataclass(frozen=True)
class RouthArray:
    """The Routh array of ``coefficients`` (highest power first) in ``variable``.

    ``rows[i]`` is the row of power n - i. ``zero_pivot_rows`` lists rows whose zero pivot
    was replaced by ``epsilon`` (-> 0+); ``auxiliary`` lists (row, A(s)) for each all-zero row,
    replaced by the coefficients of A'(s). ``signs`` holds, per first-column entry, +1/-1 (or,
    with symbolic coefficients, an expression of that sign) of its limit as epsilon -> 0+.
    The root counts are those of the sign changes, except where the epsilon method is not
    valid (see ``_counts``). Build one with :func:`routh_array`.

    Attributes
    ----------
    variable : sympy.Symbol
        The polynomial's variable.
    coefficients : tuple of sympy.Expr
        The coefficients, highest power first, floats read as exact rationals.
    rows : tuple of tuple
        The array's rows, ``rows[i]`` the row of power n - i.
    zero_pivot_rows : tuple of int
        The rows whose zero pivot was replaced by ``epsilon``.
    auxiliary : tuple of (int, sympy.Expr)
        For each all-zero row, its index and the auxiliary polynomial A(s).
    signs : tuple
        Per first-column entry, +1/-1 or an expression of that sign, as epsilon -> 0+.
    rhp_roots : int or None
        Roots with Re > 0 (None when the signs are symbolic).
    imaginary_axis_roots : int or None
        Roots with Re = 0, with multiplicity.
    symmetric_factor : sympy.Expr or None
        gcd(P(s), P(-s)): the factor whose roots are symmetric about 0.

    Examples
    --------
    >>> import sympy as sp
    >>> s = sp.Symbol("s")
    >>> r = routh_array(s**3 + 2*s**2 + 3*s + 1, s)
    >>> r.first_column, r.rhp_roots
    ((1, 2, 5/2, 1), 0)
    """

    variable: sp.Symbol
    coefficients: tuple
    rows: tuple
    zero_pivot_rows: tuple
    auxiliary: tuple
    signs: tuple
    rhp_roots: int | None            # roots with Re > 0 (None: symbolic signs)
    imaginary_axis_roots: int | None  # roots with Re = 0, with multiplicity
    symmetric_factor: sp.Expr | None  # gcd(P(s), P(-s)): the roots symmetric about 0

    @property
    def first_column(self) -> tuple:
        return tuple(row[0] for row in self.rows)

    @property
    def symmetric_roots(self) -> tuple:
        """Numeric roots of ``symmetric_factor`` (the roots that come in pairs r, -r)."""
        g = self.symmetric_factor
        if g is None or sp.degree(g, self.variable) < 1:
            return ()
        return tuple(complex(r) for r in sp.Poly(g, self.variable).nroots())

    @property
    def marginally_stable(self) -> bool | None:
        """No right-half-plane roots and simple (non-repeated) imaginary-axis roots only."""
        if self.rhp_roots is None or self.imaginary_axis_roots is None:
            return None
        g = self.symmetric_factor
        return (self.rhp_roots == 0 and self.imaginary_axis_roots > 0
                and sp.degree(sp.gcd(g, g.diff(self.variable)), self.variable) == 0)

    def to_json(self) -> dict:
        """The array as JSON-ready data (every expression as its string).

        Returns
        -------
        dict
            ``variable``, ``coefficients``, ``rows``, ``zero_pivot_rows``, ``auxiliary``,
            ``signs``, ``rhp_roots``, ``imaginary_axis_roots``.

        Examples
        --------
        >>> import sympy as sp
        >>> s = sp.Symbol("s")
        >>> routh_array(s**2 + 3*s + 2, s).to_json()["rows"]
        [['1', '2'], ['3'], ['2']]
        """
        return {"variable": str(self.variable),
                "coefficients": [str(c) for c in self.coefficients],
                "rows": [[str(x) for x in row] for row in self.rows],
                "zero_pivot_rows": list(self.zero_pivot_rows),
                "auxiliary": [[i, str(a)] for i, a in self.auxiliary],
                "signs": [str(s) for s in self.signs],
                "rhp_roots": self.rhp_roots, "imaginary_axis_roots": self.imaginary_axis_roots}


def _coefficients(poly, variable) -> list:
    """Coefficients, highest power first; floats read as exact rationals (nsimplify), so that
    "zero" pivots are decided exactly and not up to round-off."""
    expr = poly.as_expr() if isinstance(poly, sp.Poly) else sp.sympify(poly)
    expr = expr.xreplace({f: sp.nsimplify(f, rational=True) for f in expr.atoms(sp.Float)})
    coeffs = [sp.cancel(c) for c in sp.Poly(sp.expand(expr), variable).all_coeffs()]
    if len(coeffs) < 2:
        raise ValueError(f"{expr} has degree < 1 in {variable}: nothing to decide")
    return coeffs


def _sign_near_zero(entry):
    """Sign of ``entry`` as epsilon -> 0+: of the product of the lowest-order coefficients of
    numerator and denominator in epsilon (which is exactly the limit of the sign)."""
    num, den = sp.fraction(sp.cancel(entry))
    low = sp.expand(sp.Poly(num, EPS).terms()[-1][1] * sp.Poly(den, EPS).terms()[-1][1])
    return int(sp.sign(low)) if low.is_number else sp.factor(low)


def _changes(signs):
    if not all(x in (1, -1) for x in signs):
        return None                           # symbolic signs: no count without values
    return sum(1 for u, v in zip(signs, signs[1:]) if u != v)


def _counts(a, variable, zero_pivots, aux, signs):
    """(right-half-plane roots, imaginary-axis roots, symmetric factor) of the polynomial.

    Without a zero pivot the array is Euclid's algorithm on the even and odd parts, so the
    first auxiliary polynomial A is gcd(P(s), P(-s)); the sign changes of the whole column
    count the right-half-plane roots, and as A's roots are symmetric about 0, deg A - 2 (sign
    changes from A's row on) of them lie on the axis. The epsilon method is not valid with
    roots on the axis (it miscounts (s^2+1)(s^4+s^3+2s^2+2s+3)), so after a zero pivot
    (numeric coefficients only) P = G Q with G = gcd(P(s), P(-s)): Q has no root pair r, -r,
    hence none on the axis, and its own array counts its roots; G is even or odd, and its
    axis roots are the real roots of G(i w), counted exactly with multiplicity.
    """
    if not zero_pivots:
        if not aux:
            rhp = _changes(signs)
            return rhp, (None if rhp is None else 0), sp.Integer(1)
        row, A = aux[0]
        tail = _changes(signs[row - 1:])
        jw = None if tail is None else int(sp.degree(A, variable)) - 2 * tail
        return _changes(signs), jw, A
    if not all(c.is_Rational for c in a):
        return None, None, None
    P = sp.Poly(a, variable, domain="QQ")
    G = sp.gcd(P, sp.Poly(P.as_expr().subs(variable, -variable), variable, domain="QQ"))
    if G.degree() == 0:
        return _changes(signs), 0, sp.Integer(1)
    w = sp.Dummy("w", real=True)
    R = sp.Poly(sp.expand(G.as_expr().subs(variable, sp.I * w) / sp.I**G.degree()), w)
    jw = len(R.real_roots())
    q = routh_array(sp.quo(P, G).as_expr(), variable) if sp.quo(P, G).degree() > 0 else None
    return (q.rhp_roots if q else 0) + (G.degree() - jw) // 2, jw, G.as_expr()


def routh_array(poly, variable) -> RouthArray:
    """Routh array of ``poly`` in ``variable``; coefficients may hold gains and parameters.

    Parameters
    ----------
    poly : sympy expression or Poly
        Polynomial in ``variable`` of degree >= 1.
    variable : sympy.Symbol
        The polynomial's variable.

    Returns
    -------
    RouthArray
        A pivot is "zero" when it is identically zero (after cancelling): it is replaced by
        ``epsilon`` -> 0+; an identically zero row by the derivative of the auxiliary
        polynomial above it. Symbolic pivots that vanish only for some values are left as
        they are (the root counts are then ``None``).

    Examples
    --------
    >>> import sympy as sp
    >>> s = sp.Symbol("s")
    >>> r = routh_array(s**4 + s**3 + 2*s**2 + 2*s + 3, s)
    >>> r.first_column, r.signs, r.rhp_roots
    ((1, 1, epsilon, (2*epsilon - 3)/epsilon, 3), (1, 1, 1, -1, 1), 2)
    >>> r = routh_array(s**3 + s**2 + s + 1, s)
    >>> r.auxiliary, r.rhp_roots, r.imaginary_axis_roots, r.marginally_stable
    (((2, s**2 + 1),), 0, 2, True)
    """
    a = _coefficients(poly, variable)
    n = len(a) - 1
    rows, zero_pivots, aux = [], [], []
    for i in range(n + 1):
        k = n - i                                          # this row is the s^k row
        if i < 2:
            row = list(a[i::2])
        else:
            r0, r1 = rows[i - 2], rows[i - 1]
            at = lambda r, j: r[j] if j < len(r) else 0    # noqa: E731 - missing entries are 0
            row = [sp.cancel((r1[0] * at(r0, j + 1) - r0[0] * at(r1, j + 1)) / r1[0])
                   for j in range(k // 2 + 1)]
        if all(x == 0 for x in row):
            # The row above is an auxiliary polynomial A(s) dividing the polynomial; its roots
            # are symmetric about 0. Continuing with A'(s) counts A's right-half-plane roots.
            prev = rows[-1]
            A = sp.Add(*[c * variable**(k + 1 - 2 * j) for j, c in enumerate(prev)])
            aux.append((i, A))
            row = [sp.cancel(c * (k + 1 - 2 * j)) for j, c in enumerate(prev) if k + 1 - 2 * j >= 1]
        if row[0] == 0:
            zero_pivots.append(i)                          # epsilon method
            row[0] = EPS
        rows.append(tuple(row))
    signs = tuple(_sign_near_zero(r[0]) for r in rows)
    counts = _counts(a, variable, zero_pivots, aux, signs)
    return RouthArray(variable, tuple(a), tuple(rows), tuple(zero_pivots), tuple(aux), signs,
                      *counts)


# --- exact simplification of a conjunction of "expr > 0" -------------------------------------

def _canonical(f):
    return (-f, -1) if f.could_extract_minus_sign() else (f, 1)


def _factorize(expr):
    """(sign, {factor: 1 or 2}) with expr > 0 <=> sign * prod f**m > 0, or None if expr == 0.

    N/D > 0 <=> N*D > 0 (times D**2 > 0). An odd power keeps its factor's sign (f**3 -> f);
    an even power only says f != 0 (f**4 -> f**2). Positive constants are dropped."""
    num, den = sp.fraction(sp.cancel(sp.together(sp.sympify(expr))))
    if num == 0:
        return None
    sign, mult = 1, {}
    for part in (num, den):
        c, fl = sp.factor_list(part)
        sign *= int(sp.sign(c))
        for f, m in fl:
            f, s = _canonical(f)
            sign *= s**m
            mult[f] = mult.get(f, 0) + m
    return sign, {f: (1 if m % 2 else 2) for f, m in mult.items()}


def _as_expr(sign, factors):
    parts = [[f, m] for f, m in factors.items()]
    odd = [q for q in parts if q[1] == 1]
    if sign < 0 and odd:               # print -(x)*(y) as x*(-y): same expression
        odd[-1][0], sign = -odd[-1][0], 1
    return sign * sp.Mul(*[f**m for f, m in parts])


def _reduce(cond, pos, neg):
    """Divide a factorised condition by factors of known sign (valid: the conjunction holds
    them, or sympy's assumptions say so); returns (sign, factors)."""
    sign, out = cond[0], {}
    for f, m in cond[1].items():
        if f in pos or f.is_positive:
            continue
        if f in neg or f.is_negative:
            sign *= -1 if m == 1 else 1
            continue
        out[f] = m
    return sign, out


def _single(cond):
    """The factor f of a condition f > 0 or -f > 0, else None."""
    fs = cond[1]
    return next(iter(fs)) if len(fs) == 1 and 1 in fs.values() else None


def _anchors(required):
    """Factors f with f > 0 (pos) or -f > 0 (neg) among the conditions ``required > 0``."""
    pos, neg = set(), set()
    for r in required:
        c = _factorize(r)
        if c and _single(c) is not None:
            (pos if c[0] == 1 else neg).add(_single(c))
    return pos, neg


def known_sign(expr, required=()):
    """+1 or -1 when the sign of ``expr`` follows from its factors and the single-factor
    conditions among ``required`` (each meaning r > 0), else None.

    Parameters
    ----------
    expr : sympy.Expr
        The expression whose sign is asked.
    required : iterable of sympy.Expr
        Conditions ``r > 0`` already required; those that are a single factor fix its sign.

    Returns
    -------
    int or None
        +1 or -1, or None when the sign does not follow.

    Examples
    --------
    >>> import sympy as sp
    >>> a, b = sp.symbols("a b")
    >>> known_sign(-3*a**3*b, [a, -b]), known_sign(a + b, [a, b])
    (1, None)
    """
    c = _factorize(expr)
    if c is None:
        return None
    s, rest = _reduce(c, *_anchors(required))
    return None if rest else s


def divided_condition(expr, required=()):
    """``expr > 0`` divided by the factors whose sign ``required`` implies (or true/false).

    Parameters
    ----------
    expr : sympy.Expr
        The left side of the condition ``expr > 0``.
    required : iterable of sympy.Expr
        Conditions ``r > 0`` already required; their single factors are divided out.

    Returns
    -------
    sympy relational or boolean
        The shorter equivalent condition, ``sympy.true``/``sympy.false`` when it is decided,
        ``false`` also when ``expr`` cannot be factorised.

    Examples
    --------
    >>> import sympy as sp
    >>> a, b = sp.symbols("a b", real=True)
    >>> divided_condition(a*b, [a]), divided_condition(-a, [a])
    (b > 0, False)
    """
    c = _factorize(expr)
    if c is None:
        return sp.false
    s, rest = _reduce(c, *_anchors(required))
    return sp.Gt(_as_expr(s, rest), 0) if rest else sp.sympify(s > 0)


def _implied(cond, others) -> bool:
    """cond follows from others when its sign-and-factor parity is that of a product of at
    most three of them (a product of positive quantities is positive; the factors that
    differ are squared and nonzero, as every factor of a condition > 0 is), and every factor
    it needs nonzero is a factor of some other condition."""
    sign, factors = cond
    nonzero = {f for _, fs in others for f in fs}
    if any(m == 2 and f not in nonzero for f, m in factors.items()):
        return False
    target = {f for f, m in factors.items() if m == 1}
    for size in (1, 2, 3):
        for group in combinations(others, size):
            odd, s = set(), 1
            for gs, gf in group:
                s *= gs
                odd ^= {f for f, m in gf.items() if m == 1}
            if s == sign and odd == target:
                return True
    return False


def simplify_conjunction(exprs, positive=()) -> list:
    """Equivalent, shorter list of ``expr > 0`` for the conjunction of all ``e > 0``.

    Steps, each an equivalence: factor; drop positive constants and factors known positive
    (sympy assumptions or ``positive``); divide other conditions by single-factor conditions
    already required; drop duplicates and conditions implied by others (see ``_implied``).
    Returns ``[0 > 0]`` if the conjunction is found false.

    Parameters
    ----------
    exprs : iterable of sympy.Expr
        The left sides ``e`` of the conditions ``e > 0``.
    positive : iterable of sympy.Expr
        Factors assumed > 0.

    Returns
    -------
    list of sympy relationals
        ``expr > 0`` conditions whose conjunction is equivalent; ``[0 > 0]`` if false.

    Examples
    --------
    >>> import sympy as sp
    >>> a, b = sp.symbols("a b", real=True)
    >>> simplify_conjunction([a, 2*a*b, a**3*b**3, a*b*(a+1)**2])
    [a > 0, b > 0, (a + 1)**2 > 0]
    """
    given = _anchors(positive)[0]
    conds = [_factorize(e) for e in exprs]
    if None in conds:
        return [FALSE]
    while True:
        singles = [(c[0], _single(c)) for c in conds if _single(c) is not None]
        pos = given | {f for s, f in singles if s == 1}
        neg = {f for s, f in singles if s == -1}
        if pos & neg:
            return [FALSE]
        new = []
        for c in conds:
            f = _single(c)
            anchor = f is not None and f not in given and not (f.is_positive or f.is_negative)
            c = c if anchor else _reduce(c, pos, neg)     # an anchor is not divided by itself
            if not c[1]:
                if c[0] < 0:
                    return [FALSE]
                continue                                   # reduced to "1 > 0"
            if c not in new:
                new.append(c)
        if new == conds:
            break
        conds = new
    for c in list(reversed(conds)):                        # later (bigger) conditions first
        rest = [d for d in conds if d is not c]
        if rest and _implied(c, rest):
            conds = rest
    return [sp.Gt(_as_expr(*c), 0) for c in conds]


def hurwitz_determinants(coefficients) -> list:
    """Leading principal minors Delta_1..Delta_n of the Hurwitz matrix h_ij = a_(2j-i).

    Parameters
    ----------
    coefficients : sequence of sympy.Expr or numbers
        a_0 .. a_n, highest power first.

    Returns
    -------
    list of sympy.Expr
        Delta_1 .. Delta_n, expanded.

    Examples
    --------
    >>> import sympy as sp
    >>> a, b = sp.symbols("a b")
    >>> hurwitz_determinants([1, a, 1, b])
    [a, a - b, a*b - b**2]
    """
    a = list(coefficients)
    n = len(a) - 1
    coef = lambda k: a[k] if 0 <= k <= n else 0            # noqa: E731
    H = sp.Matrix(n, n, lambda i, j: coef(2 * j - i + 1))
    return [sp.expand(H[:k, :k].det(method="berkowitz")) for k in range(1, n + 1)]


def hurwitz_conditions(poly, variable, positive=()) -> list:
    """Hurwitz stability of ``poly`` as polynomial conditions ``expr > 0`` (Lienard-Chipart).

    With a0 > 0 the real polynomial a0 s^n + ... + an is Hurwitz iff a_n, a_(n-2), ... > 0
    and Delta_(n-1), Delta_(n-3), ... > 0 (the Lienard-Chipart criterion; Gantmacher, The
    Theory of Matrices II, ch. XV). If the sign of a0 is not known, P/a0 is used:
    Delta_k(P/a0) = Delta_k(P)/a0**k has the sign of a0**(k mod 2) Delta_k(P), and a_i/a0
    that of a0 a_i, so nothing is divided. The list is then simplified exactly
    (``simplify_conjunction``).

    Parameters
    ----------
    poly : sympy expression or Poly
        Real polynomial in ``variable``; coefficients may hold gains and parameters.
    variable : sympy.Symbol
        The polynomial's variable.
    positive : iterable of sympy expressions, optional
        Single factors assumed > 0 (e.g. an uncertain parameter known to be positive).

    Returns
    -------
    list of sympy relationals ``expr > 0``
        Their conjunction holds iff ``poly`` is Hurwitz; ``[]`` if always, ``[0 > 0]`` never.

    Examples
    --------
    >>> import sympy as sp
    >>> s, a, b = sp.symbols("s a b", real=True)
    >>> hurwitz_conditions(s**4 + s**3 + a*s**2 + s + b, s)
    [b > 0, a > 0, a - b - 1 > 0]
    """
    a = _coefficients(poly, variable)
    n = len(a) - 1
    s0 = known_sign(a[0], positive) or a[0]
    delta = hurwitz_determinants(a)
    raw = [s0 * a[i] for i in range(n, 0, -2)]
    raw += [s0**(k % 2) * delta[k - 1] for k in range(n - 1, 0, -2)]
    return simplify_conjunction(raw, positive)


def routh_conditions(poly, variable, positive=()) -> list:
    """Conditions from the Routh array's first column, for comparison with the Hurwitz form.

    c_0 c_i > 0 for every i; each rational c_i = N/D is multiplied by D**2 > 0 (never divided
    by anything of unknown sign) and then only divided by pivots already required positive.
    An identically zero pivot or row means the polynomial is never Hurwitz: ``[0 > 0]``.

    Parameters
    ----------
    poly : sympy expression or Poly
        Real polynomial in ``variable``; coefficients may hold gains and parameters.
    variable : sympy.Symbol
        The polynomial's variable.
    positive : iterable of sympy expressions, optional
        Single factors assumed > 0.

    Returns
    -------
    list of sympy relationals ``expr > 0``
        Their conjunction holds iff ``poly`` is Hurwitz; ``[0 > 0]`` never.

    Examples
    --------
    >>> import sympy as sp
    >>> s, a, b = sp.symbols("s a b", real=True)
    >>> routh_conditions(s**3 + a*s**2 + s + b, s)
    [a > 0, a - b > 0, b > 0]
    """
    r = routh_array(poly, variable)
    if r.zero_pivot_rows or r.auxiliary:
        return [FALSE]
    col = r.first_column
    s0 = known_sign(col[0], positive) or col[0]
    return simplify_conjunction([s0 * c for c in col[1:]], positive)


def is_hurwitz_numeric(coeffs, margin: float = 0.0) -> bool:
    """All roots of the polynomial (coefficients highest power first) have Re < -margin.

    Parameters
    ----------
    coeffs : sequence of float
        The coefficients, highest power first (leading zeros are dropped).
    margin : float
        The stability margin: roots must have real part below ``-margin``.

    Returns
    -------
    bool
        True when every root has Re < -margin (a constant polynomial counts as stable).

    Examples
    --------
    >>> is_hurwitz_numeric([1, 2, 1]), is_hurwitz_numeric([1, 0, 1])
    (True, False)
    """
    c = np.trim_zeros(np.asarray(coeffs, dtype=float), "f")
    return bool(np.all(np.roots(c).real < -margin)) if c.size > 1 else True
