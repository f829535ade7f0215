"""Reduced dynamics (5.3) and the reduced task: H-invariant functions written in r = pi(g).

A function F on G that H leaves invariant is F = P(pi(g)) for a function P on B. We look for P
as a polynomial in r of increasing degree, fitting its coefficients exactly at rational points
(with the parameters kept symbolic), and then prove P(pi(g)) - F(g) = 0 on all of G. The
reduced vector fields are f_i = T pi . g xi_i (Proposition 5.2.1): the derivative of each r_j
along the left-invariant field of xi_i, which is H-invariant because left and right
translations commute, so it must be a function of r alone; the proof checks that it is.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lie_reduce.reduction._exact import solve_linear, vanishes_on_group
from lie_reduce.reduction._sampled import SamplePoints, monomial_products
from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.subgroup import left_derivative

MAX_FIT_DEGREE = 4


class NotInBase(ValueError):
    """A function could not be written as a polynomial in r (it may not be H-invariant)."""


def express_in_base(F, base: BaseSpace, group, max_degree: int = MAX_FIT_DEGREE):
    """The polynomial P(r) of lowest degree with P(pi(g)) = F(g) on G, proven; or NotInBase.

    Among the polynomials that agree on B (they may differ by multiples of the constraints)
    the one returned has the free coefficients of the highest monomials set to zero.
    """
    F = sp.expand(F)
    if F.free_symbols.isdisjoint(set(_group_syms(group))):
        return F                                # a constant: nothing to fit
    for degree in range(_lowest_degree(F, base, group), max_degree + 1):
        monos = [sp.Integer(1)] + monomial_products(list(base.coordinates), degree)
        samples = SamplePoints.make(group, (), len(monos) + 12, seed=11 + degree)
        rows, rhs = [], []
        for pt in samples.points:
            r_values = dict(zip(base.coordinates, [e.xreplace(pt) for e in base.projection]))
            rows.append([m.xreplace(r_values) for m in monos])
            rhs.append(F.xreplace(pt))
        coeffs = solve_linear(sp.Matrix(rows), sp.Matrix(rhs))
        if coeffs is None:
            continue
        P = sp.expand(sum(c * m for c, m in zip(coeffs, monos)))
        back = P.xreplace(dict(zip(base.coordinates, base.projection)))
        if vanishes_on_group(back - F, group):
            return P
    raise NotInBase(f"{F} is not a polynomial of degree <= {max_degree} in r")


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


def reduce_fields(base: BaseSpace, group, drift, inputs: dict) -> ReducedSystem:
    """The reduced vector fields of Proposition 5.2.1 for a drift twist and input twists."""
    def push(twist):
        return tuple(express_in_base(left_derivative(r, group, twist), base, group)
                     for r in base.projection)
    try:
        return ReducedSystem(push(drift), {name: push(t) for name, t in inputs.items()})
    except NotInBase as exc:   # cannot happen for a projection that is truly H-invariant
        raise RuntimeError(f"a reduced field is not a function of r: {exc}") from None
