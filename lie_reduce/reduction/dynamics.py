"""Reduced dynamics (5.3) and the reduced task: H-invariant functions written in r = pi(g).

A function F on G that H leaves invariant is F = P(pi(g)) for a function P on B. We look for P
as a polynomial in r of increasing degree, fitting its coefficients exactly at rational points
(with the parameters kept symbolic), and then prove P(pi(g)) - F(g) = 0 on all of G. The
reduced vector fields are f_i = T pi . g xi_i (Proposition 5.2.1): the derivative of each r_j
along the left-invariant field of xi_i, which is H-invariant because left and right
translations commute, so it must be a function of r alone; the proof checks that it is.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import flint
import sympy as sp

from lie_reduce.reduction._exact import PRIME, generic_value, modular_values, solve_linear
from lie_reduce.reduction.on_group import is_opaque, vanishes_on_group
from lie_reduce.reduction._sampled import SamplePoints
from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.restrict import on_section
from lie_reduce.reduction.subgroup import left_derivative

MAX_FIT_DEGREE = 4


class NotInBase(ValueError):
    """A function could not be written as a polynomial in r (it may not be H-invariant)."""


def express_in_base(F, base: BaseSpace, group, max_degree: int = MAX_FIT_DEGREE):
    """The polynomial P(r) of lowest degree with P(pi(g)) = F(g) on G, proven; or NotInBase.

    Among the polynomials that agree on B (they may differ by multiples of the constraints)
    the one returned has the free coefficients of the highest monomials set to zero.

    The fit is sampled at rational points of G. Which monomials it needs (and whether a
    degree fits at all) is decided modulo a large prime with the parameters at generic
    values, where a system of a few hundred monomials takes milliseconds; the coefficients
    of those monomials are then solved exactly with the parameters symbolic.
    """
    F = sp.expand(F)
    if F.free_symbols.isdisjoint(set(_group_syms(group))):
        return F                                # a constant: nothing to fit
    coords = list(base.coordinates)
    for degree in range(_lowest_degree(F, base, group), max_degree + 1):
        exponents = _exponents(len(coords), degree)
        samples = SamplePoints.make(group, (), len(exponents) + 12, seed=11 + degree)
        r_points = [[e.xreplace(pt) for e in base.projection] for pt in samples.points]
        values = [F.xreplace(pt) for pt in samples.points]
        support = _support(exponents, r_points, values)
        if support is None:
            continue
        monos = [sp.Mul(*[x ** k for x, k in zip(coords, exponents[j])]) for j in support]
        rows = sp.Matrix([[m.xreplace(dict(zip(coords, rv))) for m in monos]
                          for rv in r_points])
        coeffs = solve_linear(rows, sp.Matrix(values)) if monos else sp.zeros(0, 1)
        if coeffs is None:
            continue
        P = sp.expand(sum(c * m for c, m in zip(coeffs, monos)))
        back = P.xreplace(dict(zip(base.coordinates, base.projection)))
        if vanishes_on_group(back - F, group):
            return P
    raise NotInBase(f"{F} is not a polynomial of degree <= {max_degree} in r")


def _exponents(m: int, degree: int) -> list:
    """Exponent tuples of the monomials of degree <= ``degree`` in m variables, the constant
    first and then by degree (the order of ``monomial_products``)."""
    out = [(0,) * m]
    for d in range(1, degree + 1):
        for combo in itertools.combinations_with_replacement(range(m), d):
            e = [0] * m
            for i in combo:
                e[i] += 1
            out.append(tuple(e))
    return out


def _support(exponents, r_points, values):
    """Indices of the monomials of the particular solution (free ones zero), or None when no
    polynomial of these monomials fits; decided modulo PRIME at generic parameter values."""
    opaque = {x for e in [*values, *(v for rv in r_points for v in rv)]
              for x in sp.preorder_traversal(e) if is_opaque(x) and x.free_symbols}
    free = set().union(*(sp.sympify(v).free_symbols for v in values),
                       *(sp.sympify(v).free_symbols for rv in r_points for v in rv))
    generic = {**{x: generic_value(x) for x in opaque}, **{p: generic_value(p) for p in free}}
    try:
        r_mod = [modular_values([sp.sympify(v).xreplace(generic) for v in rv])
                 for rv in r_points]
        f_mod = modular_values([sp.sympify(v).xreplace(generic) for v in values])
    except TypeError:           # values that are not rational at generic parameters
        return list(range(len(exponents)))
    cols = len(exponents)
    entries = []
    top = max((max(e) for e in exponents), default=0)
    for rv, fv in zip(r_mod, f_mod):
        powers = [[1] for _ in rv]
        for i, x in enumerate(rv):
            for _ in range(top):
                powers[i].append(powers[i][-1] * x % PRIME)
        for e in exponents:
            value = 1
            for i, k in enumerate(e):
                if k:
                    value = value * powers[i][k] % PRIME
            entries.append(value)
        entries.append(fv)
    M = flint.nmod_mat(len(r_mod), cols + 1, entries, PRIME)
    rref, rank = M.rref()
    pivots = []
    for i in range(rank):
        j = next(j for j in range(cols + 1) if int(rref[i, j]) != 0)
        if j == cols:
            return None         # the right-hand side is a pivot: inconsistent
        pivots.append((i, j))
    return [j for i, j in pivots if int(rref[i, cols]) != 0]


def _lowest_degree(F, base: BaseSpace, group) -> int:
    """P(pi(g)) has degree <= deg P * deg pi in g, so lower degrees of P cannot fit F."""
    symbols = list(_group_syms(group))
    if not F.is_polynomial(*symbols) or base.degree < 1:
        return 1
    return max(1, -(-sp.Poly(F, *symbols).total_degree() // (2 * base.degree)))


def _group_syms(group):
    _g, symbols = group.symbolic_element("sympy")
    return symbols.values()


@dataclass(frozen=True)
class ReducedSystem:
    """dr/dt = f0(r) + sum_i f_i(r) u_i on B, each field proven equal to T pi . g xi."""

    drift: tuple                 # sympy expressions in r
    inputs: dict                 # input name -> tuple of sympy expressions in r

    def to_json(self) -> dict:
        return {"drift": [str(e) for e in self.drift],
                "inputs": {n: [str(e) for e in f] for n, f in self.inputs.items()}}

    def field(self, controls: dict) -> sp.Matrix:
        """The vector field for given input expressions (name -> expr in r)."""
        total = sp.Matrix(self.drift)
        for name, f in self.inputs.items():
            total += sp.Matrix(f) * controls.get(name, 0)
        return total


def reduce_fields(base: BaseSpace, group, drift, inputs: dict, section=None) -> ReducedSystem:
    """The reduced vector fields of Proposition 5.2.1 for a drift twist and input twists.

    With ``section`` (a moving frame's, whose invariants are not polynomials) each field is
    read on it, f(r) = (T pi . g xi)(s(r)): the pushed-forward field is H-invariant, so its
    value on the cross-section is its value on the whole orbit.
    """
    def push(twist):
        if section is not None:
            return tuple(base.simplify(on_section(left_derivative(r, group, twist),
                                                  section.element, group))
                         for r in base.projection)
        return tuple(express_in_base(left_derivative(r, group, twist), base, group)
                     for r in base.projection)
    try:
        return ReducedSystem(push(drift), {name: push(t) for name, t in inputs.items()})
    except NotInBase as exc:   # cannot happen for a projection that is truly H-invariant
        raise RuntimeError(f"a reduced field is not a function of r: {exc}") from None
