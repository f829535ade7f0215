"""Exact rational points of a group and identities on all of it.

Why rational points: a rotation built from an integer quaternion is an exactly rational
orthogonal matrix, so conditions "for all g in G" sampled at such points give exact linear
systems whose null spaces are exact (no tolerance to tune when a task mixes radians and
millimetres). Every result found this way is then *proven* with :func:`vanishes_on_group`,
which substitutes a rational parametrisation of the whole group and expands (or, for
identities of high degree, evaluates exactly at random rational points).
"""
from __future__ import annotations

import random
from functools import lru_cache

import sympy as sp

def is_opaque(x) -> bool:
    """A non-rational building block (sqrt(rho**2 - 1/kappa**2), sin(a), ...)."""
    if isinstance(x, sp.Pow):
        return not x.exp.is_Integer
    return isinstance(x, sp.Function)


#: quaternion / half-angle parameters of the rational parametrisation of SO(n)
_Q = sp.symbols("qa qb qc qd", real=True)
_T = sp.Symbol("qt", real=True)


def group_symbols(group) -> tuple:
    """The group's sympy symbols (R11.., p1..) in order, and the element made of them."""
    g, symbols = group.symbolic_element("sympy")
    return tuple(symbols.values()), sp.ImmutableMatrix(g)


def _rotation_from_quaternion(a, b, c, d):
    n = a * a + b * b + c * c + d * d
    return sp.Matrix([
        [a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
        [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
        [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d]]) / n


def _rotation_2d(m, n):
    q = m * m + n * n
    c, s = (m * m - n * n) / q, 2 * m * n / q
    return sp.Matrix([[c, -s], [s, c]])


def rational_points(group, count: int, seed: int = 0) -> list:
    """``count`` exact rational elements of ``group`` as dicts symbol -> Rational.

    The points of a seed are a fixed stream (the first ``count`` of it), kept per group and
    seed: the fits ask for the same points again for every field and degree.
    """
    stream = _point_stream(group, seed)
    while len(stream.points) < count:
        stream.extend()
    return [dict(point) for point in stream.points[:count]]


class _PointStream:
    """The rational points of one group and seed, drawn as far as asked so far."""

    def __init__(self, group, seed: int):
        self.group, self.rng, self.points = group, random.Random(seed), []

    def extend(self) -> None:
        self.points.extend(_draw_points(self.group, self.rng, 16))


@lru_cache(maxsize=None)
def _point_stream(group, seed: int) -> _PointStream:
    return _PointStream(group, seed)


def _draw_points(group, rng, count: int) -> list:
    symbols, _g = group_symbols(group)
    n = group.space_dim
    points = []
    while len(points) < count:
        if n == 3:
            q = [rng.randint(-4, 4) for _ in range(4)]
            if not any(q):
                continue
            R = _rotation_from_quaternion(*map(sp.Integer, q))
        else:
            m, k = rng.randint(-5, 5), rng.randint(-5, 5)
            if m == 0 and k == 0:
                continue
            R = _rotation_2d(sp.Integer(m), sp.Integer(k))
        values = list(R)
        if group.has_translation:
            values += [sp.Rational(rng.randint(-9, 9), rng.randint(1, 3)) for _ in range(n)]
        points.append(dict(zip(symbols, values)))
    return points


@lru_cache(maxsize=None)
def _parametrisation(group) -> dict:
    """symbol -> expression covering a dense subset of G (so zero there means zero on G)."""
    symbols, _g = group_symbols(group)
    n = group.space_dim
    # quaternions cover all of SO(3); the half-angle chart misses only the half turn of SO(2)
    R = _rotation_from_quaternion(*_Q) if n == 3 else _rotation_2d(_T, sp.Integer(1))
    values = list(R)
    if group.has_translation:
        values += list(symbols[n * n:])
    return dict(zip(symbols, values))


def vanishes_on_group(expr, group) -> bool | None:
    """Whether ``expr`` (in the group symbols and parameters) is zero at every point of G.

    True is a proof: the expression becomes a rational function of the parametrisation's
    variables whose numerator expands to zero. False means a rational point where it is not
    zero was found. None means the zero test was inconclusive (non-algebraic expressions).
    """
    expr = sp.sympify(expr)
    if expr == 0:
        return True
    # opaque parameter expressions (sqrt(rho**2 - 1/kappa**2)) as plain symbols first: an
    # identity in independent symbols holds for every value, and expands much faster
    opaque = {x for x in sp.preorder_traversal(expr) if is_opaque(x) and x.free_symbols}
    if opaque:
        plain = expr.xreplace({x: sp.Dummy() for x in opaque})
        if vanishes_on_group(plain, group):
            return True
    if _expansion_cost(expr, group) > EXPANSION_LIMIT:
        return vanishes_at_random_points(expr, group)
    substituted = expr.xreplace(_parametrisation(group))
    numerator = sp.expand(sp.numer(sp.together(substituted)))
    if numerator == 0:
        return True
    if numerator.atoms(sp.Function) and sp.simplify(numerator) == 0:
        return True   # an identity of the parameters' functions, e.g. sin(a)**2 + cos(a)**2
    for point in rational_points(group, 6, seed=99):
        value = sp.simplify(expr.xreplace(point))
        if value.is_number and value != 0:
            return False
        if not value.is_number and sp.expand(value) != 0:
            return False
    return None


#: above this many (terms x degree) the expansion of the parametrised expression is slower
#: than identity testing at random points (an SE(3) task of degree 8 takes minutes)
EXPANSION_LIMIT = 150
#: random points of the identity test, and the bits of their integer quaternions
IDENTITY_TRIALS = 3
IDENTITY_BITS = 48


def _expansion_cost(expr, group) -> int:
    symbols = set(group_symbols(group)[0])
    terms = len(sp.Add.make_args(sp.expand(expr))) if expr.is_polynomial(*symbols) else 10**6
    try:
        degree = sp.Poly(expr, *symbols).total_degree()
    except sp.PolynomialError:
        return 10**6
    return terms * max(degree, 1)


def vanishes_at_random_points(expr, group) -> bool | None:
    """Polynomial identity testing (Schwartz-Zippel) on the rational parametrisation of G.

    In the parametrisation's variables the numerator is a polynomial of degree D; if it is
    not identically zero, a point with independent uniform integer coordinates of 48 bits
    is a root with probability at most D / 2**48. Exact rational evaluation at three such
    points (parameters and their functions at random values too) that all give 0 therefore
    proves the identity except with probability below (D / 2**48)**3, about 1e-40 here; a
    non-zero value is a proof that it fails.
    """
    rng = random.Random(20261218)
    symbols, _g = group_symbols(group)
    group_set = set(symbols)
    opaque = sorted({x for x in sp.preorder_traversal(expr) if is_opaque(x)
                     and x.free_symbols and not x.free_symbols & group_set},
                    key=sp.default_sort_key)
    plain = expr.xreplace({x: sp.Dummy() for x in opaque}) if opaque else expr
    free = sorted(plain.free_symbols - group_set, key=sp.default_sort_key)
    if any(isinstance(x, sp.Function) or (isinstance(x, sp.Pow) and not x.exp.is_Integer)
           for x in sp.preorder_traversal(plain) if x.free_symbols & group_set):
        return None              # not a rational function of g: this test does not apply
    params = _parametrisation(group)
    # quaternion (or half-angle) variables and the translations, which map to themselves
    variables = sorted(set().union(*(v.free_symbols for v in params.values())),
                       key=sp.default_sort_key)
    substituted = plain.xreplace(params)
    bound = 2 ** IDENTITY_BITS
    for _ in range(IDENTITY_TRIALS):
        point = {v: sp.Integer(rng.randrange(-bound, bound)) for v in variables + free}
        value = substituted.xreplace(point)
        if value.is_zero is False or (value.is_number and value != 0):
            return False
        if not value.is_number:
            return None
    return True
