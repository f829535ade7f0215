"""Functions on G compared through their values at exact rational points.

Two polynomials in the entries of g can differ as polynomials yet be the same function on G
(R11 and R22 on SE(2)). Independence, membership and relations "on G" are therefore decided
from values at many rational points of G. Decisions (which invariants to keep) use generic
rational values for the parameters too, so they are plain exact rational linear algebra;
results that are reported (constraints, reduced fields) keep the parameters symbolic.
"""
from __future__ import annotations

import itertools
import random
from dataclasses import dataclass

import flint
import sympy as sp

from lie_reduce.reduction._exact import PRIME, generic_value, modular_values, rank
from lie_reduce.reduction.on_group import is_opaque, rational_points


@dataclass(frozen=True)
class SamplePoints:
    """Rational points of G and generic rational parameter values, reused by every test."""

    points: tuple          # dicts symbol -> Rational (group entries and parameters)

    @classmethod
    def make(cls, group, parameters, count: int, seed: int = 1) -> "SamplePoints":
        rng = random.Random(seed + 7)
        # one generic value per parameter, the same at every point: a function of the
        # parameters alone (cx**2 + cy**2) must stay a constant across the points; values
        # avoid small integers that could hit special cases
        values = {s: sp.Rational(rng.randint(101, 997), rng.randint(37, 211))
                  for s in parameters}
        return cls(tuple({**point, **values}
                         for point in rational_points(group, count, seed=seed)))

    def values(self, expr) -> list:
        """Exact rational values of ``expr`` at every point.

        Opaque functions of parameters (sin(a), sqrt(rho**2 - 1/kappa**2)) get generic
        rational values of their own, consistent with the exact algebra, which treats them
        as independent symbols too; so decisions stay in fast rational arithmetic.
        """
        expr = sp.sympify(expr)
        opaque = {x: generic_value(x) for x in sp.preorder_traversal(expr)
                  if is_opaque(x) and x.free_symbols}
        if opaque:
            expr = expr.xreplace(opaque)
        return [expr.xreplace(pt) for pt in self.points]


def independent_subset(candidates: list, basis_values: list, samples: SamplePoints) -> list:
    """Indices of candidates, taken in order, whose values extend the span of basis_values."""
    try:
        current = [modular_values(v) for v in basis_values]
        values = lambda e: modular_values(samples.values(e))   # noqa: E731
        measure = modular_rank
    except TypeError:           # values that are not rational: exact rank over their field
        current = [list(v) for v in basis_values]
        values = samples.values   # noqa: E731
        measure = lambda cols: rank(sp.Matrix(cols).T) if cols else 0   # noqa: E731
    chosen = []
    r = measure(current)
    for i, expr in enumerate(candidates):
        trial = current + [values(expr)]
        new_rank = measure(trial)
        if new_rank > r:
            current, r = trial, new_rank
            chosen.append(i)
    return chosen


def monomial_products(exprs: list, degree: int) -> list:
    """All products of at most ``degree`` factors from ``exprs`` (without the empty one)."""
    out = []
    for d in range(1, degree + 1):
        for combo in itertools.combinations_with_replacement(range(len(exprs)), d):
            out.append(sp.Mul(*[exprs[i] for i in combo]))
    return out


#: a prime below 2**31: products of two residues fit in int64 (numpy's fast first tests)
SMALL_PRIME = 2 ** 31 - 1


def array_rank(matrix, prime: int = SMALL_PRIME) -> int:
    """Rank over GF(prime) of an integer numpy matrix of residues."""
    rows, cols = matrix.shape
    if rows == 0 or cols == 0:
        return 0
    return flint.nmod_mat(rows, cols, matrix.ravel().tolist(), prime).rank()


def modular_rank(columns: list) -> int:
    """Rank of the matrix with these columns (lists of residues) over GF(PRIME)."""
    if not columns:
        return 0
    rows = len(columns[0])
    entries = [columns[j][i] for i in range(rows) for j in range(len(columns))]
    return flint.nmod_mat(rows, len(columns), entries, PRIME).rank()
