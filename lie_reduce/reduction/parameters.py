"""Functions of the parameters alone (sin(a), cos(a), sqrt(rho**2 - 1/kappa**2)) and their identities.

sympy treats sin(a) and cos(a) as unrelated, so sin(a)**2 + cos(a)**2 survives every
cancellation and a constraint comes out as 40758962671616*r1**2/19408872017266875 + ...
Here each such atom becomes a plain symbol, with its identity (sin^2 + cos^2 = 1 for each
argument, root^2 = radicand) as a relation to reduce by; sympy is also far faster on plain
symbols than on function objects.

Example
-------
>>> import sympy as sp
>>> a = sp.Symbol("a", real=True)
>>> simplify_parameters(sp.sin(a)**2 / (1 + sp.cos(a)))
1 - cos(a)
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp

__all__ = ["parameter_atoms", "atoms_symbols", "parameter_relations", "plain_atoms",
           "simplify_parameters", "simplify_coefficients"]


def plain_atoms(expr, atoms: tuple) -> tuple:
    """``expr`` with its parameter atoms as plain symbols, and the map back."""
    if not atoms:
        return expr, {}
    symbols = atoms_symbols(atoms)
    return expr.xreplace(dict(zip(atoms, symbols))), dict(zip(symbols, atoms))


def parameter_atoms(expr, coords) -> tuple:
    """The functions of parameters alone in ``expr`` with identities to reduce by: sin and
    cos (both, when either appears) and square roots, in a fixed order."""
    coords = set(coords)
    found = set()
    for x in sp.preorder_traversal(expr):
        if x.free_symbols & coords or not x.free_symbols:
            continue
        if isinstance(x, (sp.sin, sp.cos)):
            found |= {sp.sin(x.args[0]), sp.cos(x.args[0])}
        elif isinstance(x, sp.Pow) and x.exp == sp.Rational(1, 2):
            found.add(x)
    return tuple(sorted(found, key=sp.default_sort_key))


@lru_cache(maxsize=None)
def atoms_symbols(atoms: tuple) -> tuple:
    """One plain symbol per atom (the same symbols for the same atoms, so caches agree)."""
    return tuple(sp.Symbol(f"_atom{i}_{abs(hash(a)) % 10**8}") for i, a in enumerate(atoms))


def parameter_relations(atoms: tuple) -> list:
    """sin(x)**2 + cos(x)**2 - 1 for each argument, root**2 - radicand for each root."""
    symbol = dict(zip(atoms, atoms_symbols(atoms)))
    out = []
    for a in atoms:
        if isinstance(a, sp.sin):
            out.append(symbol[a] ** 2 + symbol[sp.cos(a.args[0])] ** 2 - 1)
        elif isinstance(a, sp.Pow):
            out.append(symbol[a] ** 2 - a.base)
    return out


def simplify_coefficients(expr, gens):
    """A polynomial in ``gens`` with each coefficient put through :func:`simplify_parameters`
    (``expr`` expanded and returned as it is when it is not a polynomial in them)."""
    value = sp.expand(expr)
    if not value.is_polynomial(*gens):
        return value
    return sp.expand(sum(simplify_parameters(c) * sp.Mul(*[x ** k for x, k in zip(gens, m)])
                         for m, c in sp.Poly(value, *gens).terms()))


def simplify_parameters(expr):
    """A short form of an expression in the parameters, with sin^2 + cos^2 = 1 and the squares
    of roots applied (both orders of elimination tried, the shortest kept)."""
    expr = sp.sympify(expr)
    atoms = parameter_atoms(expr, ())
    if not atoms:
        return sp.cancel(expr)
    plain, back = plain_atoms(expr, atoms)
    num, den = sp.fraction(sp.cancel(sp.together(plain)))
    symbols = atoms_symbols(atoms)
    best = num / den
    for gens in (symbols, symbols[::-1]):
        basis = list(sp.groebner(parameter_relations(atoms), *gens, order="grevlex").exprs)
        reduce = lambda x: sp.reduced(sp.expand(x), basis, *gens)[1]   # noqa: E731
        out = sp.cancel(reduce(num) / reduce(den))
        if sp.count_ops(out) < sp.count_ops(best):
            best = out
    return best.xreplace(back)
