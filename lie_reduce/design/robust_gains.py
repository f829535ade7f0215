"""Gains that keep stability conditions true for every value of a parameter in [a, b], exactly.

``certify`` decides, with exact real-root isolation and no sampling, whether numeric gains
satisfy conditions ``expr > 0`` (e.g. from ``hurwitz_conditions``) on the whole closed
interval; ``gain_region`` eliminates the parameter; ``propose_gains`` finds certified gains.

For the needle (3.12) the binding condition is K2*K3 - K1 + K3*kappa > 0, which is hardest at
the SMALLEST kappa: gains must be chosen with kappa <- kappa_min (not kappa_max as the thesis
says), and then they are robust for every kappa >= kappa_min.

>>> import sympy as sp
>>> from lie_reduce.design.routh import hurwitz_conditions
>>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
>>> conds = hurwitz_conditions(lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k, lam)
>>> gain_region(conds, k, (0.5, 2), [K1, K2, K3]).conditions
(K1 > 0, K3 > 0, -2*K1 + 2*K2*K3 + K3 > 0)
>>> c = certify(conds, k, (0.5, 2), {K1: 1, K2: -0.9, K3: 1})   # (3.13) met at kappa_max = 2
>>> c.certified, c.failing_value, c.failing_set
(False, 0.5, ((0.5, 1.9),))
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import sympy as sp

from lie_reduce.design.routh import (FALSE, _factorize, divided_condition, hurwitz_conditions,
                                     known_sign, simplify_conjunction)
from lie_reduce.errors import LieReduceError


@lru_cache(maxsize=4096)
def _from_float(x: float):
    return sp.nsimplify(x, rational=True)


def _exact(x):
    """Exact rational of a number. A float is read as sympy.nsimplify(x, rational=True) reads
    it: the simplest rational agreeing to ~15 digits (0.1 -> 1/10), not its binary value;
    pass ints, Fractions or sympy Rationals for values that are exact as given."""
    x = _from_float(float(x)) if isinstance(x, (float, sp.Float)) else sp.sympify(x)
    if not x.is_Rational:
        raise ValueError(f"{x} is not a rational number or float")
    return x


def _exactify(expr):
    """expr with its Float atoms read as by ``_exact``."""
    expr = sp.sympify(expr)
    return expr.xreplace({f: _exact(f) for f in expr.atoms(sp.Float)})


def _interval(interval):
    a, b = (_exact(v) for v in interval)
    if a > b:
        raise ValueError(f"empty interval [{a}, {b}]")
    return a, b


def _lhs(cond):
    """expr with cond <=> expr > 0, or True/False for decided conditions."""
    if cond in (True, False) or isinstance(cond, sp.logic.boolalg.BooleanAtom):
        return bool(cond)
    if isinstance(cond, sp.StrictGreaterThan):
        return cond.lhs - cond.rhs
    if isinstance(cond, sp.StrictLessThan):
        return cond.rhs - cond.lhs
    raise TypeError(f"{cond}: conditions must be strict inequalities expr > 0")


def _between(u, v):
    """A rational strictly between the real algebraic numbers u < v (checked exactly)."""
    digits = 30
    while True:
        q = sp.Rational(str(sp.N((u + v) / 2, digits)))
        if u < q < v:
            return q
        digits *= 2


def _bad_set(expr, p, a, b) -> list:
    """Closed sub-intervals of [a, b] (exact ends) where expr <= 0 or is undefined.

    expr = N/D has the sign of the polynomial N*D, which can change sign only at its real
    roots; so between consecutive roots in [a, b] one exact evaluation gives the sign."""
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    if not num.has(p) and not den.has(p):
        return [] if (num * den) > 0 else [(a, b)]
    Q = sp.Poly(num, p, domain="QQ") * sp.Poly(den, p, domain="QQ")
    roots = []
    for r in Q.real_roots():
        if a <= r <= b and r not in roots:
            roots.append(r)                                 # each: value 0 or a pole
    points = [a] + [r for r in roots if r != a and r != b] + [b]
    bad = [(r, r) for r in roots]
    for u, v in zip(points, points[1:]):
        if u != v and Q.eval(_between(u, v)) < 0:
            bad.append((u, v))
    if a == b and Q.eval(a) < 0:
        bad.append((a, a))
    bad.sort(key=lambda iv: (iv[0], iv[1]))
    merged = []
    for u, v in bad:                                        # pieces touch at shared roots
        if merged and u <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], v))
        else:
            merged.append((u, v))
    return merged


@dataclass(frozen=True)
class Certificate:
    """Whether ``conditions`` hold for every parameter value in the closed ``interval``.

    The result of :func:`certify`.

    Attributes
    ----------
    certified : bool
        True iff every condition is > 0 on the whole interval.
    failing_value : float or None
        The least value in [a, b] where a condition is <= 0 or undefined.
    failing_condition : sympy relational or None
        That condition (gains symbolic).
    failing_set : tuple of (float, float)
        The closed intervals where some condition fails.
    exact_failing_value : sympy.Expr or None
        ``failing_value`` exactly (a Rational endpoint or a CRootOf).
    parameter : sympy.Symbol
        The uncertain parameter.
    interval : tuple
        The interval's exact ends.
    gains : tuple
        (symbol, exact value) pairs that were certified.

    Examples
    --------
    >>> import sympy as sp
    >>> from lie_reduce.design.routh import hurwitz_conditions
    >>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
    >>> conds = hurwitz_conditions(lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k, lam)
    >>> certify(conds, k, (0.5, 2), {K1: 1, K2: 1, K3: 1}).certified
    True
    """

    certified: bool
    failing_value: float | None          # least value in [a, b] where a condition is <= 0
    failing_condition: sp.Basic | None   # that condition (gains symbolic)
    failing_set: tuple                   # closed intervals (floats) where some condition fails
    exact_failing_value: sp.Expr | None  # Rational endpoint or CRootOf
    parameter: sp.Symbol
    interval: tuple                      # exact ends
    gains: tuple                         # (symbol, exact value) pairs

    def to_json(self) -> dict:
        """The certificate as JSON-ready data (expressions and exact numbers as strings).

        Returns
        -------
        dict
            ``certified``, ``failing_value``, ``failing_condition``, ``failing_set``,
            ``parameter``, ``interval``, ``gains``.

        Examples
        --------
        >>> import sympy as sp
        >>> from lie_reduce.design.routh import hurwitz_conditions
        >>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
        >>> conds = hurwitz_conditions(lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k, lam)
        >>> certify(conds, k, (0.5, 2), {K1: 1, K2: -0.9, K3: 1}).to_json()
        {'certified': False, 'failing_value': 0.5,
         'failing_condition': 'kappa*(-K1 + K2*K3 + K3*kappa) > 0', 'failing_set': [[0.5, 1.9]],
         'parameter': 'kappa', 'interval': ['1/2', '2'],
         'gains': {'K1': '1', 'K2': '-9/10', 'K3': '1'}}
        """
        return {"certified": self.certified, "failing_value": self.failing_value,
                "failing_condition": None if self.failing_condition is None
                else str(self.failing_condition),
                "failing_set": [list(iv) for iv in self.failing_set],
                "parameter": str(self.parameter), "interval": [str(x) for x in self.interval],
                "gains": {str(k): str(v) for k, v in self.gains}}


def _values(gains, conditions):
    """gains as {symbol: exact Rational}; string keys name a symbol of the conditions."""
    names = {str(x): x for c in conditions if isinstance(c, sp.Basic) for x in c.free_symbols}
    return {names.get(k, sp.Symbol(k)) if isinstance(k, str) else k: _exact(v)
            for k, v in dict(gains).items()}


def certify(conditions, parameter, interval, gains) -> Certificate:
    """Decide exactly whether all ``conditions`` hold on [a, b] for the numeric ``gains``.

    Each condition becomes, with the gains substituted as exact rationals, a univariate
    rational function N/D of the parameter, with the sign of the polynomial N*D. Its real
    roots in [a, b] (exact: rationals or CRootOf) cut [a, b] into pieces of constant sign,
    and an exact evaluation at a rational point inside each piece gives that sign.

    Parameters
    ----------
    conditions : iterable of sympy relationals ``expr > 0`` (or ``expr < 0``)
        The stability conditions, in the gains and the parameter.
    parameter : sympy.Symbol
        The uncertain parameter.
    interval : (a, b)
        Closed interval, a <= b; numbers as for ``gains``.
    gains : dict
        Symbol (or its name) -> number. Ints, Fractions and sympy Rationals are exact; a
        float x is read as ``sympy.nsimplify(x, rational=True)`` (0.1 -> 1/10: the simplest
        rational agreeing to ~15 digits, not the binary value).

    Returns
    -------
    Certificate
        ``certified`` is True iff every condition is > 0 at every point of [a, b]; else
        ``failing_value`` is the least point of [a, b] where a condition is <= 0 (or
        undefined), ``failing_condition`` that condition, ``failing_set`` all such points.

    Examples
    --------
    >>> import sympy as sp
    >>> p, K = sp.symbols("p K")
    >>> certify([K + (p - 1)**2 > 0], p, (0, 2), {K: sp.Rational(-1, 100)}).failing_set
    ((0.9, 1.1),)
    """
    a, b = _interval(interval)
    conditions = list(conditions)
    values = _values(gains, conditions)
    worst, union = None, []
    for cond in conditions:
        e = _lhs(cond)
        if isinstance(e, bool):
            bad = [] if e else [(a, b)]
        else:
            e = _exactify(sp.sympify(e).xreplace(values))
            extra = e.free_symbols - {parameter}
            if extra:
                raise ValueError(f"{cond}: no value given for {sorted(map(str, extra))}")
            bad = _bad_set(e, parameter, a, b)
        union += bad
        if bad and (worst is None or bad[0][0] < worst[0]):
            worst = (bad[0][0], cond)
    union.sort(key=lambda iv: iv[0])
    merged = []
    for u, v in union:
        if merged and u <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], v))
        else:
            merged.append((u, v))
    return Certificate(worst is None, None if worst is None else float(worst[0]),
                       None if worst is None else worst[1],
                       tuple((float(u), float(v)) for u, v in merged),
                       None if worst is None else worst[0], parameter, (a, b),
                       tuple(values.items()))


@dataclass(frozen=True)
class GainRegion:
    """Gains for which the conditions hold for every parameter value in ``interval``.

    ``conditions`` are in the gains only: ``expr > 0``, or an ``Or`` of such for a condition
    convex-quadratic in the parameter. ``empty`` is True when it is provably empty (only
    found when a condition reduces to false; a non-empty-looking region may still be empty).

    Attributes
    ----------
    conditions : tuple
        The conditions in the gains only.
    parameter : sympy.Symbol
        The eliminated parameter.
    interval : tuple
        Its interval's exact ends.
    gains : tuple of sympy.Symbol
        The gain symbols.
    empty : bool
        True when the region is provably empty.

    Examples
    --------
    >>> import sympy as sp
    >>> from lie_reduce.design.routh import hurwitz_conditions
    >>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
    >>> conds = hurwitz_conditions(lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k, lam)
    >>> gain_region(conds, k, (0.5, 2), [K1, K2, K3]).conditions
    (K1 > 0, K3 > 0, -2*K1 + 2*K2*K3 + K3 > 0)
    """

    conditions: tuple
    parameter: sp.Symbol
    interval: tuple
    gains: tuple
    empty: bool = False

    def contains(self, values) -> bool:
        """Exact membership of numeric gains (floats read as by ``certify``).

        Parameters
        ----------
        values : mapping
            Gain symbol (or its name) -> number.

        Returns
        -------
        bool
            True when every condition of the region holds for these gains.

        Examples
        --------
        >>> import sympy as sp
        >>> from lie_reduce.design.routh import hurwitz_conditions
        >>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
        >>> conds = hurwitz_conditions(lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k, lam)
        >>> region = gain_region(conds, k, (0.5, 2), [K1, K2, K3])
        >>> region.contains({K1: 1, K2: 1, K3: 1}), region.contains({K1: 1, K2: -0.9, K3: 1})
        (True, False)
        """
        sub = {sp.sympify(k): _exact(v) for k, v in dict(values).items()}
        return all(bool(c.xreplace(sub)) for c in self.conditions)

    def to_json(self) -> dict:
        """The region as JSON-ready data.

        Returns
        -------
        dict
            ``conditions``, ``empty``, ``parameter``, ``interval``, ``gains`` (as strings).

        Examples
        --------
        >>> import sympy as sp
        >>> from lie_reduce.design.routh import hurwitz_conditions
        >>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
        >>> conds = hurwitz_conditions(lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k, lam)
        >>> gain_region(conds, k, (0.5, 2), [K1, K2, K3]).to_json()["conditions"]
        ['K1 > 0', 'K3 > 0', '-2*K1 + 2*K2*K3 + K3 > 0']
        """
        return {"conditions": [str(c) for c in self.conditions], "empty": self.empty,
                "parameter": str(self.parameter), "interval": [str(x) for x in self.interval],
                "gains": [str(g) for g in self.gains]}


def gain_region(conditions, parameter, interval, gains) -> GainRegion:
    """The gains for which every condition holds for every parameter value in [a, b].

    Per condition (factorised): factors free of the gains are divided out when they have
    one sign on [a, b] (exact, as in ``certify``); if one vanishes in [a, b] no gains work.
    The rest g(K, p) is handled exactly by its degree in p: 0 as is; 1 at both ends (one
    end if the slope's sign is implied); 2 at both ends, plus the vertex when convex.

    Parameters
    ----------
    conditions : iterable of sympy relationals ``expr > 0``
        In the gains and the parameter only.
    parameter : sympy.Symbol
        The uncertain parameter, eliminated.
    interval : (a, b)
        Its closed interval (numbers read exactly as by :func:`certify`).
    gains : list of sympy.Symbol
        The gain symbols the region is described in.

    Returns
    -------
    GainRegion
        ``conditions`` in the gains only, equivalent to "for all p in [a, b]".

    Raises
    ------
    NotImplementedError
        A condition of degree > 2 in the parameter, or of degree 2 whose leading
        coefficient has no sign implied by the other conditions (the message names it).

    Examples
    --------
    >>> import sympy as sp
    >>> p, K1, K2 = sp.symbols("p K1 K2", real=True)
    >>> gain_region([K1 > 0, K2 + K1*p > 0, K1 - p > 0], p, (1, 3), [K1, K2]).conditions
    (K1 > 0, K1 + K2 > 0, K1 - 3 > 0)
    """
    a, b = _interval(interval)
    gains = tuple(sp.sympify(g) for g in gains)
    p = parameter
    plain, affine, quadratic = [], [], []
    for cond in conditions:
        e = _lhs(cond)
        if isinstance(e, bool):
            if not e:
                return GainRegion((FALSE,), p, (a, b), gains, True)
            continue
        extra = sp.sympify(e).free_symbols - set(gains) - {p}
        if extra:
            raise ValueError(f"{cond}: symbols {sorted(map(str, extra))} are neither gains "
                             f"nor the parameter")
        fac = _factorize(_exactify(e))
        if fac is None:
            return GainRegion((FALSE,), p, (a, b), gains, True)
        sign, kept = fac[0], {}
        for f, m in fac[1].items():
            if f.free_symbols & set(gains):
                kept[f] = m
            elif _bad_set(f, p, a, b):     # vanishes somewhere in [a, b]: fails for all gains
                return GainRegion((FALSE,), p, (a, b), gains, True)
            else:                          # one sign on [a, b]: divide it out
                sign *= int(sp.sign(f.subs(p, a)))**m
        g = sp.expand(sign * sp.Mul(*[f**m for f, m in kept.items()]))
        coeffs = sp.Poly(g, p).all_coeffs()[::-1] if g.has(p) else [g]
        if len(coeffs) > 3:
            raise NotImplementedError(f"{cond}: degree {len(coeffs) - 1} in {p} (only <= 2)")
        if len(coeffs) == 1:
            plain.append(g)
            continue
        plain += [g.subs(p, a), g.subs(p, b)]
        if len(coeffs) == 2:
            # An affine function of p is monotone, so its minimum over [a, b] is at an end;
            # g(b) = g(a) + slope*(b - a): one end suffices when the slope's sign is known.
            affine.append((len(plain) - 2, len(plain) - 1, coeffs[1]))
        elif len(coeffs) == 3:
            quadratic.append((cond, *coeffs))
    alive = list(range(len(plain)))
    for ia, ib, slope in affine:
        # Each removal is implied by what is alive at that time, so (by induction over later
        # removals) by the final set.
        for keep, drop, want in ((ia, ib, 1), (ib, ia, -1)):
            if keep in alive and drop in alive:
                others = [plain[j] for j in alive if j != drop]
                if known_sign(slope, others) == want:
                    alive.remove(drop)
    plain = [plain[j] for j in alive]
    out = simplify_conjunction(plain)
    if out == [FALSE]:
        return GainRegion((FALSE,), p, (a, b), gains, True)
    for cond, alpha, beta, gamma in quadratic:
        anchors = [c.lhs for c in out if isinstance(c, sp.StrictGreaterThan)]
        s = known_sign(gamma, anchors)
        if s is None:
            raise NotImplementedError(f"{cond}: quadratic in {p} with leading coefficient "
                                      f"{gamma} of undetermined sign")
        if s == 1:
            # Convex: the minimum over [a, b] is at an end (both required above) unless the
            # vertex -beta/(2 gamma) lies in [a, b], where it is alpha - beta^2/(4 gamma).
            # Vertex left of a, right of b, or a positive minimum; at vertex = a the third
            # branch is g(a) > 0, so strict inequalities suffice.
            branch = [divided_condition(beta + 2 * gamma * a, anchors),
                      divided_condition(-(beta + 2 * gamma * b), anchors),
                      divided_condition(4 * alpha * gamma - beta**2, anchors)]
            either = sp.Or(*branch)
            if either is sp.false:
                return GainRegion((FALSE,), p, (a, b), gains, True)
            if either is not sp.true:
                out.append(either)
        # s == -1: concave, the minimum over [a, b] is at an end: nothing to add
    return GainRegion(tuple(out), p, (a, b), gains, False)


class NoCertifiedGains(LieReduceError, RuntimeError):
    """No candidate gains passed ``certify``; ``certificate`` is the last attempt's."""

    def __init__(self, message, certificate=None):
        super().__init__(message)
        self.certificate = certificate


@dataclass(frozen=True)
class Proposal:
    """Certified gains from :func:`propose_gains` and how they were found.

    Attributes
    ----------
    gains : dict
        Symbol -> exact Rational, certified on the interval.
    certificate : Certificate
        The certificate that passed.
    strategy : str
        ``"nominal"``, ``"scaled nominal"`` or ``"pole placement"``.
    omega : sympy.Rational or None
        For pole placement, the -omega at which all poles were put at the midpoint.

    Examples
    --------
    >>> import sympy as sp
    >>> from lie_reduce.design.routh import hurwitz_conditions
    >>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
    >>> conds = hurwitz_conditions(lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k, lam)
    >>> p = propose_gains(conds, k, (0.5, 2), [K1, K2, K3], nominal={K1: 1, K2: 1, K3: 1})
    >>> p.strategy, p.gains, p.certificate.certified
    ('nominal', {K1: 1, K2: 1, K3: 1}, True)
    """
    gains: dict = field(hash=False)      # symbol -> exact Rational, certified
    certificate: Certificate = None
    strategy: str = ""                   # "nominal", "scaled nominal" or "pole placement"
    omega: sp.Rational | None = None     # all closed-loop poles at -omega at the midpoint

    def to_json(self) -> dict:
        """The proposal as JSON-ready data.

        Returns
        -------
        dict
            ``gains`` (name -> exact value as a string), ``certificate`` (its ``to_json()``),
            ``strategy``, ``omega``.

        Examples
        --------
        >>> import sympy as sp
        >>> from lie_reduce.design.routh import hurwitz_conditions
        >>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
        >>> conds = hurwitz_conditions(lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k, lam)
        >>> p = propose_gains(conds, k, (0.5, 2), [K1, K2, K3], nominal={K1: 1, K2: 1, K3: 1})
        >>> p.to_json()["gains"], p.to_json()["strategy"]
        ({'K1': '1', 'K2': '1', 'K3': '1'}, 'nominal')
        """
        return {"gains": {str(k): str(v) for k, v in self.gains.items()},
                "certificate": self.certificate.to_json(), "strategy": self.strategy,
                "omega": None if self.omega is None else str(self.omega)}


def _round(x, digits=6):
    return sp.nsimplify(float(f"{float(x):.{digits}g}"), rational=True)


def propose_gains(conditions, parameter, interval, gains, nominal=None, *, poly=None,
                  variable=None, omegas=None) -> Proposal:
    """Gains that ``certify`` accepts on [a, b].

    Candidates, in order: ``nominal``, then nominal * 2**k (k = 1, -1, ..., +-10); then, with
    ``poly``, pole placement of ``poly`` at the interval's midpoint with all poles at -omega
    for each omega in ``omegas`` (default max(|a|, |b|) * 2**k, same k). Each candidate is
    rounded to 6 significant digits (then tried unrounded) and certified exactly.

    Parameters
    ----------
    conditions : list of sympy relationals, or None
        None means ``hurwitz_conditions(poly, variable)``.
    parameter : sympy.Symbol
        The uncertain parameter.
    interval : (a, b)
        Its closed interval.
    gains : list of sympy.Symbol
        The gain symbols to choose values for.
    nominal : dict, optional
        Symbol -> number to start from.
    poly, variable : sympy expression and Symbol, optional
        The characteristic polynomial, for pole placement.
    omegas : iterable of numbers, optional
        The pole magnitudes to try (default max(|a|, |b|) * 2**k).

    Returns
    -------
    Proposal
        ``gains`` (symbol -> exact Rational) with the ``certificate`` that passed.

    Raises
    ------
    NoCertifiedGains
        No candidate passed (its ``certificate`` is the last attempt's).

    Examples
    --------
    >>> import sympy as sp
    >>> lam, k, K1, K2, K3 = sp.symbols("lambda kappa K1 K2 K3", real=True)
    >>> poly = lam**3 + K3*lam**2 + (k**2 + K2*k)*lam + K1*k
    >>> prop = propose_gains(None, k, (0.5, 2), [K1, K2, K3], poly=poly, variable=lam)
    >>> prop.gains, prop.certificate.certified
    ({K1: 32/5, K2: 167/20, K3: 6}, True)
    """
    a, b = _interval(interval)
    gains = [sp.sympify(g) for g in gains]
    if conditions is None:
        conditions = hurwitz_conditions(poly, variable)
    last = None
    factors = [sp.Integer(2)**k for j in range(11) for k in ((j, -j) if j else (0,))]
    if nominal is None and poly is None:
        raise ValueError("give a nominal gain or the polynomial (poly=, variable=)")
    if nominal is not None:
        base = _values(nominal, conditions)
        for f in factors:
            cand = {g: base[g] * f for g in gains}
            last = certify(conditions, parameter, (a, b), cand)
            if last.certified:
                return Proposal(cand, last, "nominal" if f == 1 else "scaled nominal")
    if poly is not None:
        omega = sp.Symbol("omega", positive=True)
        c = sp.Poly(sp.expand(sp.sympify(poly).subs(parameter, (a + b) / 2)), variable)
        coeffs = c.all_coeffs()
        n = len(coeffs) - 1
        eqs = [coeffs[i] - sp.binomial(n, i) * omega**i * coeffs[0] for i in range(1, n + 1)]
        try:
            sols = sp.solve(eqs, gains, dict=True)
        except NotImplementedError:
            sols = []
        scale = max(abs(a), abs(b)) or sp.Integer(1)
        for w in omegas or [scale * f for f in factors]:
            w = _exact(w)
            for sol in sols:
                free = {g: 0 for g in gains if g not in sol}     # underdetermined: set to 0
                exact = {g: sp.sympify(sol.get(g, 0)).subs(free).subs(omega, w) for g in gains}
                if not all(v.is_real for v in exact.values()):
                    continue
                for cand in ({g: _round(v) for g, v in exact.items()}, exact):
                    if not all(v.is_Rational for v in cand.values()):
                        continue
                    last = certify(conditions, parameter, (a, b), cand)
                    if last.certified:
                        return Proposal(cand, last, "pole placement", w)
    raise NoCertifiedGains("no candidate gains were certified on "
                           f"[{float(a)}, {float(b)}]", last)
