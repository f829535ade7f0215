"""The base space B = G/H: a projection r = pi(g) made of H-invariant functions, and its relations.

The invariants are found among polynomials in the entries of g = (R, p). The derivative along a
right-invariant field eta^ g maps polynomials of degree <= d to themselves, so the polynomials
that every eta in the algebra of H annihilates form the null space of a finite exact linear
map on monomial coefficients. We keep every invariant of the lowest degree that has any (modulo
functions that are constant on G), go up in degree until the invariants have rank dim B, and
then drop an invariant only when it is a polynomial in the others (|p|^2 = |R^T p|^2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lie_reduce.errors import SpecError
from lie_reduce.reduction._exact import PRIME, modular_values, nullspace, rank, sparse_nullspace
from lie_reduce.reduction.on_group import group_symbols, vanishes_on_group
from lie_reduce.reduction.parameters import (atoms_symbols, parameter_atoms,
                                             parameter_relations, plain_atoms)
from lie_reduce.reduction._sampled import (SMALL_PRIME, SamplePoints, array_rank,
                                           independent_subset, modular_rank, monomial_products)
from lie_reduce.reduction.subgroup import (Subgroup, _velocity, left_derivative,
                                           right_derivative)

MAX_DEGREE = 3


@dataclass(frozen=True)
class BaseSpace:
    """r = pi(g) in coordinates r1..rm with ``constraints`` (each = 0) cutting out B."""

    dim: int
    coordinates: tuple          # sympy symbols r1..rm
    projection: tuple           # sympy expressions in the group symbols
    constraints: tuple          # sympy expressions in r, zero on B
    source: str                 # "derived", "spec" or "moving frame"
    degree: int                 # highest polynomial degree of the projection (0: not one)
    #: expressions in the group symbols whose zeros the projection or section excludes
    validity: tuple = ()

    def _groebner(self, reverse: bool, atoms: tuple = ()) -> tuple:
        """The Groebner basis of the constraints and of the relations of the parameters'
        functions among ``atoms`` (computed once per order and atom set: it is the cost)."""
        cache = self.__dict__.setdefault("_groebner_cache", {})
        key = (reverse, atoms)
        if key not in cache:
            gens = (self.coordinates[::-1] if reverse else self.coordinates) + atoms_symbols(atoms)
            ideal = list(self.constraints) + parameter_relations(atoms)
            cache[key] = tuple(sp.groebner(ideal, *gens, order="grevlex").exprs)
        return cache[key]

    def normal_form(self, expr, reverse: bool = False):
        """A polynomial's normal form modulo the constraints (zero iff it vanishes on B).

        ``reverse`` orders the coordinates the other way, which eliminates the last ones
        first; simplification tries both and keeps the shorter result. Functions of the
        parameters alone (sin(a), cos(a), sqrt(rho**2 - 1/kappa**2)) are reduced with their
        identities (sin(a)**2 + cos(a)**2 = 1, the square of a root), as generators of their own.
        """
        expr = sp.expand(expr)
        atoms = parameter_atoms(expr, self.coordinates)
        plain, back = plain_atoms(expr, atoms)
        return sp.expand(self._reduce_plain(plain, reverse, atoms).xreplace(back))

    def _reduce_plain(self, plain, reverse: bool, atoms: tuple):
        """The normal form of a polynomial whose parameter atoms are already plain symbols."""
        plain = sp.expand(plain)
        if plain == 0 or not (self.constraints or atoms):
            return plain
        gens = (self.coordinates[::-1] if reverse else self.coordinates) + atoms_symbols(atoms)
        den = sp.Integer(1)
        if atoms and not plain.is_polynomial(*atoms_symbols(atoms)):
            # a denominator of the parameters alone (1/sqrt(m**2 + 1)): reduce the numerator
            plain, den = sp.fraction(sp.together(plain))
            plain = sp.expand(plain)
        # the division must use the basis's own order: a grevlex basis divided in lex order
        # leaves remainders that are not unique, and vanishes() could miss a zero on B
        basis = list(self._groebner(reverse, atoms))
        return sp.reduced(plain, basis, *gens, order="grevlex")[1] / den

    def vanishes(self, expr) -> bool:
        """Whether a rational function of r is zero on B (its numerator reduces to 0)."""
        expr = sp.sympify(expr)
        atoms = parameter_atoms(expr, self.coordinates)
        plain, _back = plain_atoms(expr, atoms)
        return sp.expand(self._reduce_plain(sp.numer(sp.together(plain)), False, atoms)) == 0

    def simplify(self, expr):
        """A short form of a rational function of r that is equal to it on B.

        Candidates: the cancelled form, and the normal forms of numerator and denominator in
        either order of the coordinates (each factored when that is shorter); the shortest
        wins. Parameter atoms are plain symbols throughout (sympy is far faster on them).
        """
        expr = sp.sympify(expr)
        atoms = parameter_atoms(expr, self.coordinates)
        plain, back = plain_atoms(expr, atoms)
        num, den = sp.fraction(sp.cancel(sp.together(plain)))
        candidates = [num / den]
        for reverse in ((False, True) if self.constraints or atoms else ()):
            candidates.append(sp.cancel(self._reduce_plain(num, reverse, atoms)
                                        / self._reduce_plain(den, reverse, atoms)))
        best = None
        for out in candidates:
            factored = sp.factor(out)
            out = factored if sp.count_ops(factored) < sp.count_ops(out) else out
            if best is None or sp.count_ops(out) < sp.count_ops(best):
                best = out
        return best.xreplace(back)

    def to_json(self) -> dict:
        return {"dim": self.dim, "coordinates": [str(c) for c in self.coordinates],
                "projection": [str(e) for e in self.projection],
                "constraints": [str(c) for c in self.constraints], "source": self.source,
                "validity": [str(e) for e in self.validity]}


def coordinates(m: int) -> tuple:
    return tuple(sp.Symbol(f"r{i + 1}", real=True) for i in range(m))


def jacobian_rank(exprs, group, samples: SamplePoints) -> int:
    """Rank of d pi along G at a generic sample: the dimension of the image of pi."""
    units = [sp.eye(group.tangent_dim)[:, k] for k in range(group.tangent_dim)]
    point = samples.points[0]
    rows = [[left_derivative(e, group, u).xreplace(point) for u in units] for e in exprs]
    return rank(sp.Matrix(rows)) if rows else 0


def _formal_invariants(group, subgroup: Subgroup, degree: int) -> list:
    """Polynomials of degree <= ``degree`` (no constant term) annihilated by every eta^ g."""
    symbols, _g = group_symbols(group)
    monos = [m for d in range(1, degree + 1)
             for m in sorted(sp.itermonomials(symbols, d, d), key=sp.default_sort_key)]
    # the image of each monomial under each generator, as {exponent tuple: coefficient}
    gens = [sp.Poly(m, *symbols).monoms()[0] for m in monos]
    images = [[_derive_monomial(exps, group, eta, symbols) for eta in subgroup.basis]
              for exps in gens]
    keys = sorted({(k, mono) for col in images for k, img in enumerate(col) for mono in img})
    if not keys:
        return list(monos)
    index = {key: i for i, key in enumerate(keys)}
    entries = {}
    for j, col in enumerate(images):
        for k, img in enumerate(col):
            for mono, coeff in img.items():
                entries[(index[(k, mono)], j)] = coeff
    return [sp.expand(sum(c * m for c, m in zip(v, monos)))
            for v in sparse_nullspace(entries, (len(keys), len(monos)))]


def _derive_monomial(exps, group, eta, symbols) -> dict:
    """The derivative of prod x_i^e_i along eta^ g, as {exponents: coefficient}.

    Each rate of the field is linear (affine for p) in the entries, so this is a short sum;
    done on exponent tuples it avoids building sympy expressions for every monomial.
    """
    index = {s: i for i, s in enumerate(symbols)}
    out: dict = {}
    for s, rate in _velocity(group, tuple(eta), "right"):
        i = index[s]
        if exps[i] == 0:
            continue
        base = list(exps)
        base[i] -= 1
        for term_exps, c in _linear_terms(rate, symbols):
            mono = tuple(a + b for a, b in zip(base, term_exps))
            out[mono] = out.get(mono, 0) + exps[i] * c
    return {m: c for m, c in out.items() if c != 0}


def _linear_terms(rate, symbols) -> list:
    return list(sp.Poly(rate, *symbols).as_dict().items())


def _complexity(expr, group) -> tuple:
    """Sort key: lower degree in g, then fewer terms, then a fixed order."""
    return (sp.Poly(expr, *group_symbols(group)[0]).total_degree(),
            len(sp.Add.make_args(expr)), sp.default_sort_key(expr))


def derive_projection(group, subgroup: Subgroup, parameters) -> tuple:
    """The invariants that make up pi, and the highest degree used."""
    target = group.tangent_dim - subgroup.dim
    symbols = group_symbols(group)[0]
    chosen: list = []
    for degree in range(1, MAX_DEGREE + 1):
        formal = sorted(_formal_invariants(group, subgroup, degree),
                        key=lambda e: _complexity(e, group))
        # what the invariants kept so far already generate at this degree is not new
        generated = [e for e in monomial_products(chosen, degree)
                     if sp.Poly(e, *symbols).total_degree() <= degree]
        # more points than functions compared, so equal values mean equal functions on G
        samples = SamplePoints.make(group, parameters, len(formal) + len(generated) + 24)
        ones = [sp.Integer(1)] * len(samples.points)
        base = [ones] + [samples.values(e) for e in generated]
        new = independent_subset(formal, base, samples)
        chosen += [formal[i] for i in new]
        if jacobian_rank(chosen, group, samples) >= target:
            return _prune(chosen, target, group, parameters), degree
    raise SpecError(f"found no polynomial invariants of degree <= {MAX_DEGREE} that separate "
                    f"the orbits of H ({subgroup.description}); give 'projection:' in the spec",
                    field="task")


def _prune(invariants: list, target: int, group, parameters) -> list:
    """Drop invariants that are polynomials (degree <= 2) in the others.

    Which one goes first matters: with u = R^T e1, q = R^T P p and J = u x q all present,
    dropping a component of q first leaves |P p|^2 and J stuck, while dropping |P p|^2 and J
    leaves the minimal (u, q). So each round drops the removable invariant whose removal
    keeps the most others removable (one step of look-ahead), most complex first on ties.
    """
    order = {id(e): i for i, e in enumerate(invariants)}
    kept = sorted(invariants, key=lambda e: _complexity(e, group), reverse=True)
    samples = SamplePoints.make(group, parameters,
                                len(monomial_products(kept, 2)) + 24)
    # values at the samples, computed once and reduced modulo a large prime: products of
    # invariants are then products of residues, and ranks are exact over GF(p) (equal to
    # the rational ranks unless p divides a minor: a decision, proven later anyway)
    exact = {id(e): samples.values(e) for e in kept}
    values = {i: modular_values(vals) for i, vals in exact.items()}
    ones = [1] * len(samples.points)
    # a first test with numpy modulo a 31-bit prime (products fit in int64), ten times faster
    # than lists of 61-bit residues; only its "in the products" answers, which drop an
    # invariant, are confirmed modulo the large prime
    small = {i: np.array(modular_values(vals, SMALL_PRIME), dtype=np.int64)
             for i, vals in exact.items()}

    def in_products(e, pool) -> bool:
        others = np.stack([np.ones(len(ones), dtype=np.int64)]
                          + [small[id(o)] for o in pool if o is not e], axis=1)
        i, j = np.triu_indices(others.shape[1] - 1)
        columns = np.hstack([others, others[:, 1 + i] * others[:, 1 + j] % SMALL_PRIME])
        if (array_rank(np.hstack([columns, small[id(e)][:, None]]), SMALL_PRIME)
                > array_rank(columns, SMALL_PRIME)):
            return False
        residues = [values[id(o)] for o in pool if o is not e]
        columns = [ones] + residues + [[a * b % PRIME for a, b in zip(x, y)]
                                       for i, x in enumerate(residues) for y in residues[i:]]
        return modular_rank(columns + [values[id(e)]]) == modular_rank(columns)

    def removable(pool) -> list:
        return [e for e in pool if in_products(e, pool)] if len(pool) > target else []

    while True:
        candidates = removable(kept)
        if not candidates:
            break
        choice = candidates[0] if len(candidates) == 1 else max(
            candidates, key=lambda e: len(removable([o for o in kept if o is not e])))
        rest = [e for e in kept if e is not choice]
        if jacobian_rank(rest, group, samples) < target:
            break
        kept = rest
    return sorted(kept, key=lambda e: order[id(e)])


def find_constraints(projection, coords, parameters, group, degree: int = 2) -> tuple:
    """Polynomial relations of degree <= ``degree`` among r = pi(g) that hold on all of G."""
    monos = [sp.Integer(1)] + monomial_products(list(coords), degree)
    samples = SamplePoints.make(group, (), len(monos) + 8, seed=3)
    subs = [dict(zip(coords, [e.xreplace(pt) for e in projection])) for pt in samples.points]
    powers = [mono.as_powers_dict() for mono in monos]
    # products of the values (rational, or with the parameters) rather than an xreplace per
    # monomial and point
    M = sp.Matrix([[sp.Mul(*[s[x] ** k for x, k in pw.items() if x in s]) for pw in powers]
                   for s in subs])
    relations = [sp.expand(sum(c * mono for c, mono in zip(v, monos))) for v in nullspace(M)]
    # r1**2 + r2**2 - 1 rather than a multiple of it, or a form with sin(a)**2 + cos(a)**2
    return tuple(_tidy_relation(e, coords) for e in relations)


def base_space(group, subgroup: Subgroup, parameters=(), projection=None) -> BaseSpace:
    """Derive (or check a given) projection pi: G -> G/H with its coordinates and constraints.

    Examples
    --------
    >>> import sympy as sp
    >>> from lie_reduce.groups import SE2
    >>> from lie_reduce.reduction.subgroup import task_subgroup
    >>> R11, p2 = sp.symbols("R11 p2", real=True)
    >>> H = task_subgroup(1 - R11 + p2**2 / 2, SE2)
    >>> B = base_space(SE2, H)
    >>> B.projection, B.constraints
    ((R11, R12, p2), (r1**2 + r2**2 - 1,))
    """
    target = group.tangent_dim - subgroup.dim
    symbols, _g = group_symbols(group)
    if projection is None:
        exprs, degree = derive_projection(group, subgroup, parameters)
        source = "derived"
    else:
        exprs = [sp.expand(e) for e in projection]
        check_projection(exprs, group, subgroup, SamplePoints.make(group, parameters, 4), target)
        degree = max(sp.Poly(e, *symbols).total_degree() if e.is_polynomial(*symbols) else 0
                     for e in exprs)
        source = "spec"
    coords = coordinates(len(exprs))
    constraints = find_constraints(exprs, coords, parameters, group)
    return BaseSpace(target, coords, tuple(exprs), constraints, source, degree)


def base_from_frame(group, subgroup: Subgroup, frame) -> BaseSpace:
    """The base space read off a moving frame (its invariants, constraints and validity)."""
    symbols = group_symbols(group)[0]
    polynomial = all(e.is_polynomial(*symbols) for e in frame.projection)
    degree = max((sp.Poly(e, *symbols).total_degree() for e in frame.projection),
                 default=0) if polynomial else 0
    return BaseSpace(group.tangent_dim - subgroup.dim, frame.coordinates, frame.projection,
                     tuple(_tidy_relation(c, frame.coordinates) for c in frame.constraints),
                     "moving frame", degree, frame.validity)


def _tidy_relation(expr, coords):
    """A relation among r with its coefficients simplified by the identities of the parameters'
    functions (sin(a)**2 + cos(a)**2 = 1), its content divided out, leading term positive."""
    expr = sp.expand(expr)
    if expr == 0:
        return expr
    poly = sp.Poly(expr, *coords)
    terms = {}
    for monom, coeff in poly.terms():
        coeff = sp.trigsimp(sp.factor(coeff)) if coeff.atoms(sp.Function) else coeff
        coeff = sp.cancel(coeff)
        if coeff != 0:
            terms[monom] = coeff
    if not terms:
        return sp.Integer(0)
    lead = terms[max(terms)]
    if not lead.free_symbols:      # divide by the rational leading coefficient
        terms = {m: sp.cancel(c / abs(lead)) for m, c in terms.items()}
    else:
        content = sp.gcd_list(list(terms.values()))
        terms = {m: sp.cancel(c / content) for m, c in terms.items()}
    out = sp.expand(sum(c * sp.Mul(*[x ** k for x, k in zip(coords, m)])
                        for m, c in terms.items()))
    return -out if sp.Poly(out, *coords).LC().could_extract_minus_sign() else out


def check_projection(exprs, group, subgroup, samples, target) -> None:
    """A projection from the spec must be H-invariant and have rank dim G - dim H."""
    for j, e in enumerate(exprs):
        for eta in subgroup.basis:
            if vanishes_on_group(right_derivative(e, group, eta), group) is False:
                raise SpecError(f"projection[{j}] = {e} is not invariant under H: it changes "
                                f"along the twist {list(eta)} of H ({subgroup.description}); "
                                f"use functions that H leaves unchanged", field="projection")
    got = jacobian_rank(exprs, group, samples)
    if got != target:
        raise SpecError(f"projection has rank {got} but dim G/H = {target}: it "
                        f"{'misses directions of' if got < target else 'is not constant on'} "
                        f"the orbits of H; give {target} independent invariants",
                        field="projection")
