"""A section s: B -> G with pi(s(r)) = r, and the reconstruction equation (5.4) for the fiber.

The section is built from the structure of the invariants, for any task, not per example:
the rotation part R(r) from the invariants that depend on R alone (none: R = I; all entries:
R read off linearly; a direction R^T a fixed by rotations about a: the half turn about the
bisector of a and R^T a, as in 5.4.1, which is singular only at R^T a = -a), then the
translation p(r) from the invariants affine in p, by the least-norm solution. The result is
proven: pi(s(r)) = r and R^T R = I hold modulo the constraints of B.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lie_reduce.reduction._exact import generic_value
from lie_reduce.reduction.on_group import group_symbols
from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.parameters import parameter_atoms, plain_atoms
from lie_reduce.reduction.dynamics import ReducedSystem
from lie_reduce.reduction.fractions import NOT_RATIONAL, rational_field
from lie_reduce.reduction.restrict import on_section
from lie_reduce.reduction.subgroup import Subgroup


@dataclass(frozen=True)
class Section:
    """s(r) as a matrix in r, where it is defined, and how it was checked."""

    element: sp.ImmutableMatrix
    singular: tuple             # expressions in r whose zeros the section excludes
    verified: bool

    @property
    def is_global(self) -> bool:
        return not self.singular

    def to_json(self) -> dict:
        return {"element": [[str(x) for x in row] for row in self.element.tolist()],
                "global": self.is_global, "excludes": [f"{e} = 0" for e in self.singular],
                "verified": self.verified}


def _rotation_part(group, subgroup, base, R_syms):
    """R(r) from the invariants that involve R alone, or None when no rule applies."""
    n = group.space_dim
    t = n if group.has_translation else 0
    entries = list(R_syms)
    rows, values = [], []
    for expr, r in zip(base.projection, base.coordinates):
        if expr.free_symbols <= set(entries):
            if sp.Poly(expr, *entries).total_degree() > 1:
                return None
            rows.append([expr.coeff(e) for e in entries])
            values.append(r)
    if not rows:
        return sp.eye(n)
    A, rv = sp.Matrix(rows), sp.Matrix(values)
    if n == 2:
        c, s = sp.symbols("c s")
        R = sp.Matrix([[c, -s], [s, c]])
        M = sp.Matrix([[sum(A[i, k] * sp.diff(R[k // 2, k % 2], v) for k in range(4))
                        for v in (c, s)] for i in range(A.rows)])
        if M.rank() < 2:
            return None
        cs = (M.T * M).inv() * M.T * rv
        return R.subs({c: cs[0], s: cs[1]})
    if A.rank() == 9:                       # no rotational symmetry: R is read off
        vec = (A.T * A).inv() * A.T * rv
        return sp.Matrix(3, 3, list(vec))
    if not any(any(x != 0 for x in b[t:, 0]) for b in subgroup.basis):
        # no rotational symmetry but fewer than 9 invariants: the third row (or column) was
        # pruned as the cross product of two others; read those off and complete R
        return _complete_rotation(A, rv)
    axes = [sp.Matrix(b[t:, 0]) for b in subgroup.basis if any(x != 0 for x in b[t:, 0])]
    if len({tuple(sp.Matrix(a) / a.norm()) for a in axes}) != 1:
        return None
    a = axes[0] / axes[0].norm()
    # each invariant is a^T R b_j = b_j . u with u = R^T a; recover b_j from the coefficients
    C = sp.Matrix([[sum(A[i, 3 * k + j] * a[k] for k in range(3)) for j in range(3)]
                   for i in range(A.rows)])
    if C.rank() < 3:
        return None
    u = (C.T * C).inv() * C.T * rv
    w = a + u
    # the half turn about the bisector of a and u maps u to a: R u = a, so R^T a = u
    # cancel, not simplify: simplify rewrites parameters' trig functions (sin(2a)) into forms
    # the exact verification below would have to undo
    return (w * w.T / (1 + (a.T * u)[0])).applyfunc(sp.cancel) - sp.eye(3)


def _complete_rotation(A, rv):
    """R from invariants that fix two of its rows or columns linearly, or None."""
    sol = sp.linsolve((A, rv), sp.symbols("x0:9"))
    if not sol:
        return None
    (vec,) = sol
    R = sp.Matrix(3, 3, list(vec))
    known = [[not R[i, j].free_symbols & set(sp.symbols("x0:9")) for j in range(3)]
             for i in range(3)]
    rows = [i for i in range(3) if all(known[i])]
    cols = [j for j in range(3) if all(known[i][j] for i in range(3))]
    if len(rows) >= 2:
        i, j = rows[:2]
        k = 3 - i - j
        # rows of a rotation: row_k = +-(row_i x row_j), + for (i, j, k) cyclic
        sign = 1 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1
        R[k, :] = sign * R[i, :].cross(R[j, :])
        return R
    if len(cols) >= 2:
        i, j = cols[:2]
        k = 3 - i - j
        sign = 1 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1
        R[:, k] = sign * R[:, i].cross(R[:, j])
        return R
    return None


def build_section(group, subgroup: Subgroup, base: BaseSpace) -> Section | None:
    """A section of pi, proven, or None when the invariants fit no rule here."""
    symbols, g = group_symbols(group)
    n = group.space_dim
    R_syms = symbols[:n * n]
    R = _rotation_part(group, subgroup, base, R_syms)
    if R is None:
        return None
    p = sp.zeros(n, 1)
    if group.has_translation:
        p_syms = symbols[n * n:]
        sub_R = dict(zip(R_syms, list(R)))
        rows, rhs = [], []
        for expr, r in zip(base.projection, base.coordinates):
            if expr.free_symbols.isdisjoint(p_syms):
                continue
            if sp.Poly(expr, *p_syms).total_degree() > 1:
                return None
            lin = [expr.coeff(q) for q in p_syms]
            const = sp.sympify(expr.xreplace({q: 0 for q in p_syms}))
            rows.append([sp.expand(x.xreplace(sub_R)) for x in lin])
            rhs.append(r - const.xreplace(sub_R))
        if rows:
            A = sp.Matrix(rows)
            gram = (A * A.T).applyfunc(sp.cancel)
            if sp.cancel(gram.det()) != 0:
                p = (A.T * gram.inv() * sp.Matrix(rhs)).applyfunc(sp.cancel)
            else:
                # rank-deficient (R^T P p is blind to translations along H): A p = r has a
                # solution only on B, so solve the normal equations A^T A p = A^T r (always
                # consistent; exact on B), free translation components set to zero
                normal = (A.T * A).applyfunc(base.simplify)
                sol = sp.linsolve((normal, (A.T * sp.Matrix(rhs)).applyfunc(base.simplify)),
                                  list(p_syms))
                if not sol:
                    return None
                (values,) = sol
                free = set().union(*(v.free_symbols for v in values)) & set(p_syms)
                p = sp.Matrix([base.simplify(v.xreplace({f: 0 for f in free}))
                               for v in values])
    element = sp.ImmutableMatrix(group.from_rotation_translation(R, p) if group.has_translation
                                 else R)
    # a factor of the parameters alone (m**2 + 1) vanishes nowhere on B: it excludes nothing
    coords = set(base.coordinates)
    singular = sorted({f for e in element for f, _m in sp.factor_list(sp.denom(sp.together(e)))[1]
                       if f.free_symbols & coords}, key=sp.default_sort_key)
    verified = _verify(element, group, base)
    return Section(element, tuple(singular), verified)


def frame_section(group, base: BaseSpace, frame) -> Section:
    """The moving frame's cross-section as the section of pi, proven as any other."""
    return Section(frame.section, frame.singular, _verify(frame.section, group, base))


def _verify(element, group, base) -> bool:
    """pi(s(r)) = r and s(r) in G, exactly, modulo the constraints of B."""
    ok = all(base.vanishes(on_section(e, element, group) - r)
             for e, r in zip(base.projection, base.coordinates))
    n = group.space_dim
    R = sp.Matrix(element[:n, :n])
    return ok and all(base.vanishes(x) for x in R.T * R - sp.eye(n))


@dataclass(frozen=True)
class Reconstruction:
    """h^-1 dh/dt = sum_l c_l(r, u) eta_l over the basis eta_l of the algebra of H (5.4)."""

    drift: tuple                # coefficients on the H basis, expressions in r
    inputs: dict                # input name -> coefficients
    verified: bool              # the twist lies in the algebra of H (modulo the constraints)

    def to_json(self) -> dict:
        return {"equation": "h^-1 dh/dt = sum_l c_l eta_l, with c = drift + sum_i inputs_i u_i",
                "drift": [str(e) for e in self.drift],
                "inputs": {n: [str(e) for e in c] for n, c in self.inputs.items()},
                "verified": self.verified}


def reconstruction(group, subgroup: Subgroup, base: BaseSpace, section: Section,
                   reduced: ReducedSystem, drift, inputs: dict) -> Reconstruction:
    """The fiber equation (5.4): Ad_s(xi - s^-1 Ts . dr/dt), split by input, on H's basis.

    Computed with the parameters' functions as plain symbols, as rational functions in
    sympy's sparse field (ten times faster than cancelling Expr), and each coefficient
    simplified on B once. The residual (the part of the twist outside
    the algebra of H, zero in theory) is checked at points pi(g) of random g, in floats: the
    exact test on these rational functions costs more than the rest of the reduction.
    """
    if not subgroup.basis:               # H trivial: g = s(r), there is no fiber
        return Reconstruction((), {name: () for name in inputs}, True)
    atoms = parameter_atoms(sp.Matrix(section.element), base.coordinates)
    plain, back = plain_atoms(sp.Matrix(section.element), atoms)
    s = sp.Matrix(plain)
    s_inv = sp.Matrix(group.inverse(s))
    Ad = sp.Matrix(group.adjoint(s))
    to_plain = {atom: symbol for symbol, atom in back.items()}
    H = sp.Matrix.hstack(*subgroup.basis).xreplace(to_plain)
    twists = [sp.Matrix(drift).xreplace(to_plain)] + [sp.Matrix(t).xreplace(to_plain)
                                                       for t in inputs.values()]
    fields = [[sp.sympify(f).xreplace(to_plain) for f in field]
              for field in [reduced.drift] + [reduced.inputs[name] for name in inputs]]
    # the coefficients need only (H^T H)^-1 H^T Ad_s, and the body twists of the section's
    # partial derivatives: both once, before any field is multiplied in
    projector = (H.T * H).inv() * H.T
    body = [s_inv * sp.diff(s, r) for r in base.coordinates]
    try:
        coefficients, residuals = _fiber_fractions(group, projector, Ad, H, body, twists,
                                                   fields)
    except NOT_RATIONAL:         # a sine of a coordinate: the same in Expr form, slower
        coefficients, residuals = _fiber_exprs(group, projector, Ad, H, body, twists, fields)
    coefficients = [tuple(base.simplify(c.xreplace(back)) for c in cs) for cs in coefficients]
    residuals = [[x.xreplace(back) for x in res] for res in residuals]
    return Reconstruction(coefficients[0], dict(zip(inputs, coefficients[1:])),
                          _residual_free(residuals, group, base))


def _fiber_fractions(group, projector, Ad, H, body, twists, fields):
    """The coefficients c = (H^T H)^-1 H^T Ad_s (xi - sum_j s^-1 ds/dr_j f_j) of each twist
    xi with its reduced field f, and the residuals Ad_s(...) - H c, as Expr; computed in
    the field of rational functions (raises NOT_RATIONAL where that does not apply)."""
    K = rational_field(list(projector) + list(Ad) + list(H)
                       + [x for b in body for x in b] + [x for t in twists for x in t]
                       + [f for field in fields for f in field])
    to_basis = _product(_fractions(K, projector), _fractions(K, Ad))
    Ad_K, H_K = _fractions(K, Ad), _fractions(K, H)
    partials = [[K.from_expr(x) for x in group.vee(b)] for b in body]
    coefficients, residuals = [], []
    for twist, field in zip(twists, fields):
        f = [K.from_expr(x) for x in field]
        relative = [K.from_expr(x) - sum((P[i] * fj for P, fj in zip(partials, f)), K.zero)
                    for i, x in enumerate(twist)]
        coeffs = [sum((a * b for a, b in zip(row, relative)), K.zero) for row in to_basis]
        moved = [sum((a * b for a, b in zip(row, relative)), K.zero) for row in Ad_K]
        along = [sum((a * b for a, b in zip(row, coeffs)), K.zero) for row in H_K]
        coefficients.append([c.as_expr() for c in coeffs])
        residuals.append([(m - a).as_expr() for m, a in zip(moved, along)])
    return coefficients, residuals


def _fractions(K, M) -> list:
    return [[K.from_expr(x) for x in M.row(i)] for i in range(M.rows)]


def _product(A: list, B: list) -> list:
    return [[sum((a * B[k][j] for k, a in enumerate(row)), A[0][0].field.zero)
             for j in range(len(B[0]))] for row in A]


def _fiber_exprs(group, projector, Ad, H, body, twists, fields):
    """:func:`_fiber_fractions` on Expr, cancelled step by step (any expressions)."""
    to_basis = (projector * Ad).applyfunc(sp.cancel)
    partials = [sp.Matrix(group.vee(b)).applyfunc(sp.cancel) for b in body]
    coefficients, residuals = [], []
    for twist, field in zip(twists, fields):
        relative = twist - sum((P * f for P, f in zip(partials, field)),
                               sp.zeros(group.tangent_dim, 1))
        coeffs = (to_basis * relative).applyfunc(sp.cancel)
        coefficients.append(list(coeffs))
        residuals.append(list(Ad * relative - H * coeffs))
    return coefficients, residuals


def _residual_free(residuals, group, base, samples: int = 6, seed: int = 5) -> bool:
    """Whether every residual is zero, in floats, at r = pi(g) for random g (generic
    parameter values; points where it cannot be evaluated are skipped)."""
    exprs = [x for res in residuals for x in res if x != 0]
    if not exprs:
        return True
    symbols, _g = group_symbols(group)
    params = sorted(set().union(*(e.free_symbols for e in exprs + list(base.projection)))
                    - set(base.coordinates) - set(symbols), key=str)
    values = {p: generic_value(p) / 10 for p in params}
    pi = sp.lambdify(symbols, [e.xreplace(values) for e in base.projection], "numpy")
    f = sp.lambdify(base.coordinates, [e.xreplace(values) for e in exprs], "numpy")
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        g = group.sample(rng)
        flat = group.flatten(g)
        with np.errstate(all="ignore"):
            value = np.abs(np.asarray(f(*pi(*flat)), dtype=float))
        if np.all(np.isfinite(value)):
            worst = max(worst, float(np.max(value)))
    return worst < 1e-8
