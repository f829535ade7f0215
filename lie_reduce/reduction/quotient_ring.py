"""Polynomials on B in sympy's sparse polynomial ring: the coordinate ring of B, computed fast.

:meth:`BaseSpace.normal_form` works on Expr, converting every polynomial to sympy's internal
form and back at every call; iterated Lie derivatives (the LaSalle equations) differentiate and
expand Expr trees whose size doubles at each step, which takes tens of seconds on SE(3). Here
the polynomials stay in a :class:`~sympy.polys.rings.PolyRing` over the field of the
parameters, with the constraints of B (and the identities of the parameters' functions, as
:mod:`~lie_reduce.reduction.parameters` writes them) as a Groebner basis in the same grevlex
order as :meth:`BaseSpace.normal_form`, so the normal forms are the same polynomials.
"""
from __future__ import annotations

import sympy as sp
from sympy.polys.groebnertools import groebner
from sympy.polys.orderings import grevlex
from sympy.polys.rings import sring

from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.parameters import (atoms_symbols, parameter_atoms,
                                             parameter_relations, plain_atoms)


class CoordinateRing:
    """The polynomials in r (and plain parameter atoms) modulo the constraints of B.

    Parameters
    ----------
    base : BaseSpace
    exprs : sequence of sympy expressions
        Every expression that will be converted with :meth:`of` (they fix the ring's domain:
        the field of the parameters they have). Raises ``sympy.PolynomialError`` (or
        ``CoercionFailed``) when one is not a polynomial in r and the parameter atoms.

    Examples
    --------
    >>> import sympy as sp
    >>> from lie_reduce.reduction.base_space import BaseSpace, coordinates
    >>> r1, r2 = coordinates(2)
    >>> B = BaseSpace(1, (r1, r2), (), (r1**2 + r2**2 - 1,), "spec", 1)
    >>> ring = CoordinateRing(B, [r1 * r2])
    >>> P = ring.of(r1 * r2)
    >>> ring.expr(ring.normal_form(P**2))          # r1**2 r2**2 with r1**2 = 1 - r2**2
    -r2**4 + r2**2
    """

    def __init__(self, base: BaseSpace, exprs):
        exprs = [sp.sympify(e) for e in exprs]
        self.atoms = parameter_atoms(sp.Matrix(exprs + list(base.constraints) or [0]),
                                     base.coordinates)
        plain = [plain_atoms(e, self.atoms)[0] for e in exprs]
        self._back = plain_atoms(sp.Integer(0), self.atoms)[1]
        self._to_plain = {atom: s for s, atom in self._back.items()}
        ideal = list(base.constraints) + parameter_relations(self.atoms)
        ideal = [plain_atoms(e, self.atoms)[0] for e in ideal]
        gens = tuple(base.coordinates) + atoms_symbols(self.atoms)
        ring, _polys = sring(plain + ideal + [sp.Integer(1)], *gens, order=grevlex)
        self.ring = ring.clone(domain=ring.domain.get_field())
        self.gens = self.ring.gens[:len(base.coordinates)]
        self.basis = groebner([self.ring.from_expr(e) for e in ideal], self.ring) if ideal else []

    def of(self, expr):
        """``expr`` (a polynomial in r over the parameters) as an element of the ring."""
        return self.ring.from_expr(sp.sympify(expr).xreplace(self._to_plain))

    def normal_form(self, P):
        """P modulo the constraints (zero iff P vanishes on B)."""
        return P.rem(self.basis) if self.basis else P

    def expr(self, P):
        """P as an expanded sympy expression, parameter atoms restored."""
        return sp.expand(P.as_expr().xreplace(self._back))
