"""Exact linear algebra for the reduction: null spaces, ranks and particular solutions of
systems sampled at the rational points of :mod:`~lie_reduce.reduction.on_group`, over QQ,
over the field of the parameters, or modulo a prime at generic parameter values.
"""
from __future__ import annotations

import zlib
from functools import reduce

import flint
import sympy as sp
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from lie_reduce.reduction.on_group import is_opaque

def _domain_matrix(matrix, field: bool = True):
    """``(DomainMatrix over a field, back-substitution)`` for exact elimination (over the
    ring of its entries when not ``field``, for fraction-free elimination).

    Opaque parameter expressions such as ``sqrt(rho**2 - 1/kappa**2)`` are replaced by fresh
    symbols, so the matrix lives in a rational function field, where sympy's fraction-free
    elimination is fast, instead of the slow general expression domain. (Treating them as
    independent can only make a kernel smaller, never admit a false vector; every result is
    proven afterwards anyway.)
    """
    matrix = sp.Matrix(matrix)
    rows = matrix.tolist()
    if all(x.is_Rational for row in rows for x in row):
        # the common case (sampled values): build over QQ directly, skipping domain detection
        rows = [[QQ(int(x.p), int(x.q)) for x in row] for row in rows]
        return DomainMatrix(rows, matrix.shape, QQ), {}
    opaque = set()
    for entry in matrix:
        opaque |= {x for x in sp.preorder_traversal(entry) if is_opaque(x)}
    replace = {x: sp.Dummy(f"a{i}") for i, x in enumerate(sorted(opaque, key=sp.default_sort_key))}
    dm = DomainMatrix.from_Matrix(matrix.xreplace(replace) if replace else matrix)
    back = {v: k for k, v in replace.items()}
    return (dm.to_field() if field else dm), back


def _back(matrix, back):
    return matrix.xreplace(back) if back else matrix


def nullspace(matrix: sp.Matrix) -> list:
    """Exact null space basis (list of column vectors), normalised.

    Uses sympy's DomainMatrix, which picks an exact domain (QQ, QQ(params), ...) and runs
    fraction-free elimination: much faster than ``Matrix.nullspace`` on sampled systems.
    """
    if matrix.rows == 0:
        return [sp.eye(matrix.cols)[:, j] for j in range(matrix.cols)]
    matrix = sp.Matrix(matrix)
    if not all(x.is_Rational for x in matrix):
        found = _nullspace_by_structure(matrix)
        if found is not None:
            return [normalise_vector(v) for v in found]
    else:
        return _rational_nullspace(matrix)
    dm, back = _domain_matrix(matrix)
    ns = _back(dm.nullspace().to_Matrix(), back)
    return [normalise_vector(ns[i, :].T) for i in range(ns.rows)]


def _rational_nullspace(matrix: sp.Matrix) -> list:
    """The null space of a rational matrix from python-flint's reduced row echelon form: one
    vector per free column (1 there, minus the column's RREF entries at the pivots), the
    basis DomainMatrix.nullspace gives, several times faster on sampled systems."""
    rows, cols = matrix.shape
    M = flint.fmpq_mat(rows, cols, [flint.fmpq(int(x.p), int(x.q)) for x in matrix])
    rref, rank = M.rref()
    pivots = [next(j for j in range(cols) if rref[i, j] != 0) for i in range(rank)]
    out = []
    for j in (c for c in range(cols) if c not in set(pivots)):
        v = [sp.Integer(0)] * cols
        v[j] = sp.Integer(1)
        for i, col in enumerate(pivots):
            x = rref[i, j]
            if x != 0:
                v[col] = -sp.Rational(int(x.p), int(x.q))
        out.append(normalise_vector(sp.Matrix(v)))
    return out


#: a Mersenne prime: ranks and reduced row echelon forms of sampled values and of generic
#: specialisations, modulo p (python-flint's nmod_mat)
PRIME = 2 ** 61 - 1


def modular_values(values: list, prime: int = PRIME) -> list:
    """Rational values as residues modulo ``prime``."""
    out = []
    for x in values:
        x = sp.Rational(x)
        out.append(int(x.p) % prime * pow(int(x.q), -1, prime) % prime)
    return out


def generic_value(x) -> sp.Rational:
    """A fixed generic rational for a parameter or an opaque expression (the same in every
    call, so decisions made at generic values are reproducible)."""
    h = zlib.crc32(sp.srepr(x).encode())
    return sp.Rational(101 + h % 887, 37 + (h >> 12) % 173)


def _generic_residues(matrix: sp.Matrix):
    """The matrix with its parameters and opaque functions of them at generic values,
    modulo a prime (a flint ``nmod_mat``); None when those values do not give rationals."""
    atoms = {x for entry in matrix for x in sp.preorder_traversal(entry)
             if x.free_symbols and (x.is_Symbol or is_opaque(x))}
    generic = matrix.xreplace({x: generic_value(x) for x in atoms})
    if not all(x.is_Rational for x in generic):
        return None
    return flint.nmod_mat(matrix.rows, matrix.cols, modular_values(list(generic)), PRIME)


def _nullspace_by_structure(matrix: sp.Matrix):
    """The null space of a matrix with parameters, from the structure of a generic one.

    With the parameters at generic values the reduced row echelon form (modulo a prime, in
    milliseconds) says which columns are free and which pivot columns each kernel vector
    uses. Each vector is then solved exactly, with the parameters symbolic, on those few
    columns only (all rows kept, so it is an exact kernel vector). None when the generic
    values do not give rationals, or a special case makes an exact solve fail; the caller
    then eliminates over the parameters' field.
    """
    generic = _generic_residues(matrix)
    if generic is None:
        return None
    rref, rank = generic.rref()
    pivots = []
    for i in range(rank):
        pivots.append(next(j for j in range(matrix.cols) if int(rref[i, j]) != 0))
    out = []
    for j in (c for c in range(matrix.cols) if c not in pivots):
        support = [pivots[i] for i in range(rank) if int(rref[i, j]) != 0]
        v = sp.zeros(matrix.cols, 1)
        v[j] = 1
        if support:
            x = solve_linear(matrix.extract(list(range(matrix.rows)), support), -matrix[:, j])
            if x is None:
                return None
            for col, value in zip(support, x):
                v[col] = value
        elif any(x != 0 for x in matrix[:, j]):
            return None
        out.append(v)
    return out


def sparse_nullspace(entries: dict, shape: tuple) -> list:
    """``nullspace`` of the matrix given as {(row, col): value}."""
    values = [sp.sympify(v) for v in entries.values()]
    M = sp.zeros(*shape)
    for (i, j), v in zip(entries, values):
        M[i, j] = v
    return nullspace(M)


def rank(matrix: sp.Matrix) -> int:
    """Exact rank."""
    if matrix.rows == 0 or matrix.cols == 0:
        return 0
    return _domain_matrix(matrix)[0].rank()


def row_basis(vectors: list) -> list:
    """A sparse basis of the span of ``vectors``: the nonzero rows of the RREF."""
    if not vectors:
        return []
    dm, back = _domain_matrix(sp.Matrix.hstack(*vectors).T)
    rref, pivots = dm.rref()
    rref = _back(rref.to_Matrix(), back)
    return [normalise_vector(rref[i, :].T) for i in range(len(pivots))]


def normalise_vector(v) -> sp.Matrix:
    """Clear denominators and common factors, first nonzero entry positive: a canonical form.

    (1, tan a) becomes (cos a, sin a): no entry is singular for a special parameter value.
    """
    v = sp.Matrix([sp.cancel(sp.together(x)) for x in v])
    nonzero = [x for x in v if x != 0]
    if not nonzero:
        return v
    if not all(x.is_Rational for x in nonzero):
        v = (v * sp.lcm_list([sp.denom(x) for x in nonzero])).applyfunc(sp.cancel)
        common = sp.gcd_list([x for x in v if x != 0])
        v = (v / common).applyfunc(sp.cancel)
        nonzero = [x for x in v if x != 0]
    if all(x.is_Rational for x in nonzero):   # also after a common polynomial factor went
        v = v * reduce(sp.ilcm, [x.q for x in nonzero], 1)
        v = v / reduce(sp.igcd, [int(x) for x in v if x != 0])
    if next(x for x in v if x != 0).could_extract_minus_sign():
        v = -v
    return v


def solve_linear(matrix: sp.Matrix, rhs: sp.Matrix):
    """A particular exact solution x of ``matrix x = rhs`` (free variables zero), or None.

    Parameters
    ----------
    matrix : sympy Matrix
        Entries rational or rational in parameters (and opaque functions of them).
    rhs : sympy Matrix
        One column, of any expressions in the parameters.

    Returns
    -------
    sympy Matrix or None
        The solution with the free variables zero, or None when the system is inconsistent.

    Notes
    -----
    The right-hand side is split as ``rhs = C m`` over the monomials m of the symbols that
    the matrix does not have (a radius rho, sqrt(rho**2 - 1/kappa**2)), so elimination runs
    over the smallest field, with one right-hand side per monomial: over QQ alone for a
    sampled fit with symbolic parameters (milliseconds against seconds). A matrix with
    parameters is solved on rows that are independent at generic values of them, and the
    other rows are then checked exactly.

    Examples
    --------
    >>> import sympy as sp
    >>> a = sp.Symbol("a")
    >>> solve_linear(sp.Matrix([[1, 1], [1, -1], [2, 0]]), sp.Matrix([a + 1, a - 1, 2 * a])).T
    Matrix([[a, 1]])
    """
    matrix, rhs = sp.Matrix(matrix), sp.Matrix(rhs)
    C, monos = _split_by_monomials(rhs, matrix)
    x = _solve_split(matrix, C, monos)
    if x is None and not all(_independent_monomial(m) for m in monos):
        # monomials of functions of parameters can be dependent (sin(a)**2, cos(a)**2, 1):
        # an inconsistent split is then no proof, the whole right-hand side decides
        x = _solve_split(matrix, rhs, [sp.Integer(1)])
    return x


def _independent_monomial(m) -> bool:
    """A monomial of parameters and of square roots of rationals: such monomials (sympy keeps
    the radicands square-free) are linearly independent over the rationals."""
    return all(x.is_Symbol or x.is_Rational or (x.is_Pow and x.exp == sp.Rational(1, 2)
                                                  and x.base.is_Rational)
               or (x.is_Pow and x.base.is_Symbol and x.exp.is_Integer)
               for x in sp.Mul.make_args(m))


def _solve_split(matrix: sp.Matrix, C: sp.Matrix, monos: list):
    """The solution of ``matrix x = C m`` (see :func:`solve_linear`), or None."""
    n, k = matrix.cols, C.cols
    augmented = sp.Matrix.hstack(matrix, C)
    dm, back = _domain_matrix(augmented, field=False)
    rows = list(range(matrix.rows))
    if matrix.rows > n and dm.domain not in (QQ, sp.ZZ):
        rows = _generic_rows(augmented) or rows
    X = _solve_columns(dm.extract(rows, list(range(n + k))), n)
    if X is None:
        return None
    rest = [i for i in range(matrix.rows) if i not in set(rows)]
    if rest:
        # the other rows exactly: generic values chose the rows, a special case could differ
        others = dm.extract(rest, list(range(n + k))).convert_to(X.domain)
        if not (others[:, :n] * X - others[:, n:]).is_zero_matrix:
            return None
    x = _back(X.to_Matrix(), back) * sp.Matrix(monos)
    return x.applyfunc(sp.expand)


def _split_by_monomials(rhs: sp.Matrix, matrix: sp.Matrix) -> tuple:
    """``(C, m)`` with ``rhs = C m``: m the distinct monomials (any powers, as products) of
    the symbols and opaque functions that ``matrix`` does not contain, C free of them."""
    inside = matrix.free_symbols | {x for e in matrix for x in sp.preorder_traversal(e)
                                    if is_opaque(x)}
    # radicals of numbers too (sqrt(898) from a norm at a sample point): each is a column
    # over QQ instead of a generator of the field the elimination runs in
    opaque = sorted({x for e in rhs for x in sp.preorder_traversal(e)
                     if is_opaque(x) and x not in inside}, key=sp.default_sort_key)
    replace = {x: sp.Dummy(f"a{i}") for i, x in enumerate(opaque)}
    entries = [e.xreplace(replace) for e in rhs]
    gens = sorted(set().union(set(), *(e.free_symbols for e in entries)) - inside,
                  key=sp.default_sort_key)
    if not gens:
        return rhs, [sp.Integer(1)]
    entries = [sp.expand(e) for e in entries]
    terms: list = []
    for e in entries:
        collected: dict = {}
        for term in sp.Add.make_args(e):
            coeff, mono = term.as_independent(*gens, as_Add=False)
            collected[mono] = collected.get(mono, 0) + coeff
        terms.append(collected)
    monos = sorted(set().union(*terms), key=sp.default_sort_key)
    back = {v: k for k, v in replace.items()}
    C = sp.Matrix(len(entries), len(monos),
                  lambda i, k: terms[i].get(monos[k], sp.Integer(0)))
    return C, [sp.sympify(m).xreplace(back) for m in monos]


def _generic_rows(matrix: sp.Matrix):
    """Indices of rows independent at generic values of the parameters (None when those
    values do not give rationals): elimination over the parameters' field costs more with
    every extra row (8 s for a 22 x 6 fit with a centre, a fraction of that on its 6 rows)."""
    generic = _generic_residues(matrix.T)
    if generic is None:
        return None
    rref, rank = generic.rref()
    return [next(j for j in range(generic.ncols()) if int(rref[i, j]) != 0)
            for i in range(rank)]


def _solve_columns(augmented, n: int):
    """X (a DomainMatrix over the field of the entries) with ``A X = C`` for the
    DomainMatrix ``[A | C]`` whose first ``n`` columns are A, free variables zero; None when
    a column is inconsistent.

    Fraction-free (``rref_den``): with parameters in the entries, Gauss-Jordan over their
    field cancels a gcd at every step (six times slower on a 6 x 6 fit with a centre);
    here the right-hand sides are divided by the common denominator once, at the end.
    """
    ring = augmented.domain
    K = ring.get_field()
    if ring in (QQ, sp.ZZ):     # rationals alone: python-flint's Gauss-Jordan is fastest
        augmented, ring = augmented.convert_to(QQ), QQ
        rref, pivots = augmented.rref()
        den = QQ.one
    else:
        rref, den, pivots = augmented.rref_den()
        den = K.convert_from(den, ring)
    if any(col >= n for col in pivots):
        return None  # inconsistent for some monomial, hence for the parameters
    k = augmented.shape[1] - n
    entries = [[K.zero] * k for _ in range(n)]
    for row, col in enumerate(pivots):
        for j in range(k):
            entries[col][j] = K.convert_from(rref.rep.getitem(row, n + j), ring) / den
    return DomainMatrix(entries, (n, k), K)


def monomials(variables, degree: int, include_constant: bool = True) -> list:
    """All monomials of total degree <= ``degree``, lowest degree first."""
    out = []
    for d in range(0 if include_constant else 1, degree + 1):
        out.extend(sorted(sp.itermonomials(variables, d, d),
                          key=lambda m: sp.Poly(m, *variables).monoms()[0], reverse=True))
    return out
