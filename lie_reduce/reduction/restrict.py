"""H-invariant functions written on B through a section: F_B(r) = F(s(r)).

A function F on G that H leaves invariant is constant on the orbits, and s(r) lies on the
orbit pi^-1(r), so F_B = F o s is the function on B with F = F_B o pi wherever the section is
defined. No fitting is needed, and it works for invariants that are not polynomials: on a
moving frame's cross-section the normalising angle theta(s(r)) is exactly zero, so the sines
and cosines it carries become numbers once their arguments are put in normal form.

Example
-------
>>> import sympy as sp
>>> from lie_reduce.groups import SE2
>>> r1, r2 = sp.symbols("r1 r2", real=True)
>>> s = sp.Matrix([[1, 0, r1], [0, 1, r2], [0, 0, 1]])
>>> p1, p2 = sp.symbols("p1 p2", real=True)
>>> on_section(sp.cos(p2 - r2) * p1, s, SE2)
r1
"""
from __future__ import annotations

import sympy as sp

from lie_reduce.reduction.on_group import group_symbols

__all__ = ["on_section", "section_values"]


def section_values(element, group) -> dict:
    """group symbol -> entry of the section s(r) (R row-major, then p)."""
    symbols, _g = group_symbols(group)
    return dict(zip(symbols, group.flatten(element)))


def _tidy_arguments(expr):
    """sin(...), cos(...) with their arguments expanded and cancelled: sin(r1 - r1) -> 0."""
    def tidy(f):
        return f.func(*[sp.cancel(sp.expand(a)) for a in f.args])
    return expr.replace(lambda x: isinstance(x, sp.Function) and x.args, tidy)


def on_section(expr, element, group):
    """``expr`` (in the group symbols) evaluated on the section ``element`` (a matrix in r)."""
    restricted = sp.sympify(expr).xreplace(section_values(element, group))
    if restricted.atoms(sp.Function):
        restricted = _tidy_arguments(restricted)
    return restricted
