"""The base space B = G/H by a moving frame: normalise g onto a cross-section K of the H-orbits.

Fels and Olver's method for the left action g -> h g: pick a cross-section K (a submanifold of
G that meets each orbit once), solve rho(g) g in K for rho(g) in H, and read the invariants off
rho(g) g. The section is then K itself, so pi(s(r)) = r holds by construction. Here the tool
picks K from the structure of the algebra of H, which any subgroup of SO(n), SE(n) has:

- its translation ideal T (the pure translations in H) and its rotation image W (the rotation
  parts of its twists): W is 0, the rotations about one axis w, or all rotations;
- W = 0: K = {p orthogonal to T}, rho(g) translates by -P_T p (invariants R and N^T p);
- W = all rotations (then T = 0, H the rotations about a point q): K = {R = I}, invariants
  R^T (p - q);
- W = the rotations about w, generator (v0, w) reduced modulo T, with axis point q and pitch c:
  where the pitch is 0 or absorbed by T (w in T), H is algebraic and the invariants are
  u = R^T w with R^T (p - q), its part across the axis, or w.p, as T allows; K is
  R = (the half turn taking u to w), valid where w.u != -|w|^2;
- a screw (c != 0, w not in T) is not algebraic (its Zariski closure is one dimension bigger),
  so no polynomial separates its orbits: K = {w.(p - q) = 0}, rho(g) = exp(theta(g) (v0, w))
  with theta(g) = -w.(p - q) / (c |w|^2), and the invariants carry cos and sin of theta(g);
  the frame is global, since theta(g) is unique.

Example
-------
>>> import sympy as sp
>>> from lie_reduce.groups import SE3
>>> c = sp.Symbol("c", positive=True)
>>> frame = moving_frame(SE3, (sp.Matrix([0, 0, c, 0, 0, 1]),))   # a screw about z
>>> frame.algebraic, frame.cross_section
(False, 'p3 = 0 (the axial coordinate of the screw, normalised by theta(g) = -p3/c)')
>>> frame.section[:3, 3].T
Matrix([[r7, r8, 0]])
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lie_reduce.reduction._exact import nullspace
from lie_reduce.reduction.on_group import group_symbols
from lie_reduce.reduction.parameters import simplify_coefficients, simplify_parameters
from lie_reduce.reduction.restrict import section_values

__all__ = ["MovingFrame", "moving_frame", "split_algebra", "is_algebraic"]


@dataclass(frozen=True)
class MovingFrame:
    """Invariants read off rho(g) g, the cross-section K as a section, and where they hold.

    Attributes
    ----------
    projection : tuple of sympy.Expr
        r = pi(g), in the group symbols and parameters.
    coordinates : tuple of sympy.Symbol
        r1..rm.
    constraints : tuple of sympy.Expr
        Polynomials in r (and parameters) that are zero on B.
    section : sympy.ImmutableMatrix
        s(r), a point of K; pi(s(r)) = r.
    validity : tuple of sympy.Expr
        Expressions in the group symbols whose zeros the frame excludes (``()``: global).
    singular : tuple of sympy.Expr
        The same exclusions in r, for the section.
    cross_section : str
        K in words.
    algebraic : bool
        False when the invariants are not polynomial (a screw).
    """

    projection: tuple
    coordinates: tuple
    constraints: tuple
    section: sp.ImmutableMatrix
    validity: tuple
    singular: tuple
    cross_section: str
    algebraic: bool
    #: for an axis moved to the z axis: the frame of H0 = g0^-1 H g0 and g0 (else None)
    normal: "MovingFrame | None" = None
    shift: sp.ImmutableMatrix | None = None


# ----------------------------------------------------------------------------- structure
def _cancel(v):
    return sp.Matrix([sp.factor(sp.cancel(x)) for x in v])


def _norm2(v) -> sp.Expr:
    """|v|^2 with the identities of the parameters' functions (sin^2 + cos^2 = 1) applied."""
    return simplify_parameters(sp.expand(sum(x * x for x in v)))


def split_algebra(group, basis) -> tuple:
    """(T, generator): a basis of the translation ideal and a rotation generator or None.

    The generator is (v0, w) with v0 reduced modulo T (orthogonal to it), for an algebra whose
    rotation image is one axis; for all rotations it is the list of (v, w) of the basis.
    """
    n = group.space_dim
    if not group.has_translation:
        return [], [sp.Matrix(b) for b in basis]
    t = n
    if not basis:
        return [], []
    H = sp.Matrix.hstack(*[sp.Matrix(b) for b in basis])
    W = H[t:, :]
    # twists of h whose rotation part vanishes: the translation ideal T
    combos = nullspace(W) if W.cols else []
    T = [_cancel(H[:t, :] * c) for c in combos]
    T = [v for v in T if any(x != 0 for x in v)]
    rotational = []
    for j in range(H.cols):
        w = W[:, j]
        if any(x != 0 for x in w):
            rotational.append((sp.Matrix(H[:t, j]), sp.Matrix(w)))
    return T, rotational


def _project_out(v, T):
    """v minus its orthogonal projection on span T (exact)."""
    if not T:
        return sp.Matrix(v)
    A = sp.Matrix.hstack(*T)
    gram = (A.T * A).applyfunc(lambda x: sp.trigsimp(sp.expand(x)))
    return _cancel(sp.Matrix(v) - A * gram.inv() * A.T * sp.Matrix(v))


def _independent(vectors) -> list:
    out = []
    for v in vectors:
        trial = out + [v]
        if sp.Matrix.hstack(*trial).rank(simplify=True) == len(trial):
            out = trial
    return out


def _screw(T, rotational):
    """The rotation generator reduced modulo T: (w, axis point q, pitch c)."""
    v0, w = rotational[0]
    v0 = _project_out(v0, T)
    w2 = _norm2(w)
    q = _cancel(w.cross(v0) / w2)
    c = sp.factor(sp.trigsimp(sp.expand((w.T * v0)[0])) / w2)
    return w, w2, q, c


def is_algebraic(group, basis) -> bool:
    """Whether H is an algebraic subgroup: no screw of non-zero pitch outside its translations.

    Examples
    --------
    >>> import sympy as sp
    >>> from lie_reduce.groups import SE3
    >>> is_algebraic(SE3, (sp.Matrix([0, 0, 2, 0, 0, 1]),)), is_algebraic(SE3, ())
    (False, True)
    """
    if not group.has_translation or group.space_dim != 3:
        return True
    T, rotational = split_algebra(group, basis)
    if len(_independent([w for _v, w in rotational])) != 1:
        return True
    _w, _w2, _q, c = _screw(T, rotational)
    return c == 0


# ----------------------------------------------------------------------------- rotation parts
def _coords(offset: int, count: int) -> list:
    return [sp.Symbol(f"r{offset + i + 1}", real=True) for i in range(count)]


def _rotation_block(R, offset: int):
    """Coordinates of a full rotation: SO(2) its first column, SO(3) its first two rows.

    Returns (projection, coordinates, constraints, R(r)).
    """
    n = R.shape[0]
    if n == 2:
        r = _coords(offset, 2)
        return [R[0, 0], R[1, 0]], r, [r[0] ** 2 + r[1] ** 2 - 1], \
            sp.Matrix([[r[0], -r[1]], [r[1], r[0]]])
    r = _coords(offset, 6)
    a, b = sp.Matrix(r[:3]), sp.Matrix(r[3:])
    constraints = [sp.expand((a.T * a)[0] - 1), sp.expand((b.T * b)[0] - 1),
                   sp.expand((a.T * b)[0])]
    Rr = sp.Matrix.vstack(a.T, b.T, a.cross(b).T)
    return [R[i, j] for i in range(2) for j in range(3)], r, constraints, Rr


def _axis_block(R, w, w2, offset: int):
    """u = R^T w (the axis seen from the body) and the half turn R(u) with R(u)^T w = u.

    Returns (projection, coordinates, constraints, R(r), validity in g, singular in r).
    """
    u_g = sp.Matrix(R).T * w
    r = _coords(offset, 3)
    u = sp.Matrix(r)
    denom = w2 + (w.T * u)[0]
    Rr = ((w + u) * (w + u).T / denom) - sp.eye(3)
    validity = sp.expand(w2 + (w.T * u_g)[0])
    return [sp.expand(x) for x in u_g], r, [sp.expand((u.T * u)[0] - w2)], Rr, \
        [validity], [sp.expand(denom)]


def _dual(vectors) -> sp.Matrix:
    """D with N^T D = I for N = [vectors], columns in their span: x -> D x solves N^T p = x."""
    N = sp.Matrix.hstack(*vectors)
    return (N * (N.T * N).applyfunc(lambda x: sp.trigsimp(sp.expand(x))).inv()).applyfunc(
        sp.cancel)


def _perpendicular_basis(w) -> list:
    """Two vectors spanning the plane orthogonal to w, exact."""
    return [_cancel(v) for v in nullspace(sp.Matrix(w).T)]


def _rodrigues(w, w2, theta):
    """exp(theta hat(w)) for a rotation axis w (|w|^2 = w2), exact in theta."""
    W = sp.Matrix([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    norm = sp.sqrt(w2)
    return sp.eye(3) + sp.sin(norm * theta) / norm * W \
        + (1 - sp.cos(norm * theta)) / w2 * W * W


# ----------------------------------------------------------------------------- the frame
def moving_frame(group, basis) -> MovingFrame:
    """Invariants, constraints and section of G/H from a cross-section picked by the tool.

    Where H turns about an axis that is not the z axis through the origin, the frame is
    built for the conjugate H0 = g0^-1 H g0 whose axis is (equivariance: pi(g) = pi0(g0^-1 g),
    s(r) = g0 s0(r)), so the parameters of the axis stay in g0 and out of the fields.

    Parameters
    ----------
    group : MatrixLieGroup subclass
    basis : sequence of sympy column twists
        A basis of the algebra of H (exact; parameters allowed). H must be a proper subgroup.

    Returns
    -------
    MovingFrame

    Examples
    --------
    >>> import sympy as sp
    >>> from lie_reduce.groups import SE2
    >>> frame = moving_frame(SE2, (sp.Matrix([1, 0, 0]),))    # translations along x
    >>> frame.projection, frame.constraints, frame.validity
    ((R11, R21, p2), (r1**2 + r2**2 - 1,), ())
    """
    basis = [sp.Matrix(b) for b in basis]
    shift = _normalising_shift(group, basis)
    if shift is not None:
        inverse = sp.Matrix(group.inverse(shift))
        Ad = sp.Matrix(group.adjoint(inverse))
        frame0 = _frame_of(group, [(Ad * b).applyfunc(simplify_parameters) for b in basis])
        return _moved(group, frame0, shift)
    return _frame_of(group, basis)


def _frame_of(group, basis) -> MovingFrame:
    """The frame for an algebra in the form the cases below read."""
    symbols, g = group_symbols(group)
    n = group.space_dim
    R = sp.Matrix(g[:n, :n])
    p = sp.Matrix(g[:n, n]) if group.has_translation else None
    T, rotational = split_algebra(group, basis)
    axes = _independent([w for _v, w in rotational]) if group.has_translation else \
        _independent(basis)
    rot_dim = 1 if n == 2 else 3
    if not group.has_translation:
        return _rotations_only(R, axes, rot_dim)
    if not axes:
        return _translations(R, p, T)
    if len(axes) == rot_dim:
        return _about_point(R, p, rotational, n)
    return _about_axis(R, p, T, rotational)


def _normalising_shift(group, basis):
    """g0 = (Q, q) with Q e3 along the axis of H and q on it, or None where H needs none.

    Only the rotations about one axis of SO(3), SE(3) are moved: the other cases read their
    invariants off linear algebra that parameters do not complicate.
    """
    if group.space_dim != 3 or not basis:
        return None
    if group.has_translation:
        T, rotational = split_algebra(group, basis)
        if len(_independent([w for _v, w in rotational])) != 1:
            return None
        w, w2, q, _c = _screw(T, rotational)
        if len(T) == 2:
            q = sp.zeros(3, 1)              # translations across w: any point of the axis
    else:
        axes = _independent(basis)
        if len(axes) != 1:
            return None
        w, w2, q = sp.Matrix(axes[0]), _norm2(axes[0]), sp.zeros(3, 1)
    if w[0] == 0 and w[1] == 0 and not any(q):
        return None
    unit = (w / sp.sqrt(w2)).applyfunc(simplify_parameters)
    e3 = sp.Matrix([0, 0, 1])
    if unit[0] == 0 and unit[1] == 0:
        Q = sp.eye(3) if unit[2].is_positive is not False else sp.diag(1, -1, -1)
    else:
        # the half turn about the bisector of e3 and the axis: Q e3 = unit, Q = Q^T = Q^-1
        Q = ((e3 + unit) * (e3 + unit).T / (1 + unit[2]) - sp.eye(3)).applyfunc(
            simplify_parameters)
    if not group.has_translation:
        return Q
    return sp.Matrix(group.from_rotation_translation(Q, q))


def _moved(group, frame0: MovingFrame, shift) -> MovingFrame:
    """The frame of H = g0 H0 g0^-1 from that of H0: pi(g) = pi0(g0^-1 g), s(r) = g0 s0(r)."""
    symbols, g = group_symbols(group)
    moved = sp.Matrix(group.inverse(shift)) * sp.Matrix(g)
    on_moved = section_values(moved, group)
    gens = list(symbols)
    projection = tuple(simplify_coefficients(e.xreplace(on_moved), gens)
                       for e in frame0.projection)
    validity = tuple(simplify_coefficients(e.xreplace(on_moved), gens) for e in frame0.validity)
    section = sp.ImmutableMatrix((sp.Matrix(shift) * sp.Matrix(frame0.section)).applyfunc(
        sp.cancel))
    return MovingFrame(projection, frame0.coordinates, frame0.constraints, section, validity,
                       frame0.singular, frame0.cross_section + f", moved by g0 = {sp.sstr(shift.tolist())}",
                       frame0.algebraic, frame0, sp.ImmutableMatrix(shift))


def _frame(projection, coords, constraints, R_r, p_r, validity, singular, words, algebraic):
    element = R_r if p_r is None else sp.Matrix.vstack(
        sp.Matrix.hstack(R_r, p_r), sp.Matrix([[0] * R_r.shape[0] + [1]]))
    return MovingFrame(tuple(sp.expand(e) for e in projection), tuple(coords),
                       tuple(constraints), sp.ImmutableMatrix(element.applyfunc(sp.cancel)),
                       tuple(validity), tuple(singular), words, algebraic)


def _rotations_only(R, axes, rot_dim):
    if not axes:
        proj, r, cons, Rr = _rotation_block(R, 0)
        return _frame(proj, r, cons, Rr, None, (), (), "none needed: H is trivial", True)
    # SO(3) with the rotations about one axis w (all rotations is H = G, refused earlier)
    w = sp.Matrix(axes[0])
    proj, r, cons, Rr, validity, singular = _axis_block(R, w, _norm2(w), 0)
    return _frame(proj, r, cons, Rr, None, validity, singular,
                  f"R = the half turn taking R^T w to w, w = {tuple(w)}", True)


def _translations(R, p, T):
    """H = translations along T: K = {p orthogonal to T}."""
    proj, r, cons, Rr = _rotation_block(R, 0)
    normals = [_cancel(v) for v in nullspace(sp.Matrix.hstack(*T).T)] if T else \
        [sp.eye(len(p))[:, i] for i in range(len(p))]
    rp = _coords(len(r), len(normals))
    proj += [(nv.T * p)[0] for nv in normals]
    if normals:
        # the least-norm p with N^T p = r: a point of K
        p_r = _dual(normals) * sp.Matrix(rp)
    else:
        p_r = sp.zeros(len(p), 1)
    words = "p orthogonal to the translations of H" if T else "none needed: H is trivial"
    return _frame(proj, r + rp, cons, Rr, p_r, (), (), words, True)


def _about_point(R, p, rotational, n):
    """H = the rotations about a point q: K = {R = I}, invariants R^T (p - q)."""
    # each twist (v, w) of rotations about q has v = q x w (v = -J w q in the plane)
    q_syms = sp.symbols(f"q0:{n}")
    qv = sp.Matrix(q_syms)
    equations = []
    for v, w in rotational:
        if n == 3:
            equations += list(v - qv.cross(w))
        else:
            equations += list(v - w[0] * sp.Matrix([qv[1], -qv[0]]))
    sol = sp.solve(equations, q_syms, dict=True)
    q = sp.Matrix([sp.cancel(sol[0].get(s, 0)) for s in q_syms])
    y = R.T * (p - q)
    r = _coords(0, n)
    words = "R = I" + (f" (rotations about the point {tuple(q)})" if any(q) else "")
    return _frame(list(y), r, (), sp.eye(n), q + sp.Matrix(r), (), (), words, True)


def _about_axis(R, p, T, rotational):
    """SE(3), the rotations about one axis, with the translations T (0, w, w-perp or all)."""
    w, w2, q, c = _screw(T, rotational)
    along = [v for v in T if sp.Matrix.hstack(v, w).rank(simplify=True) == 1]
    if c != 0 and not along and len(T) in (0, 2):
        return _screw_frame(R, p, T, w, w2, q, c)
    proj, r, cons, Rr, validity, singular = _axis_block(R, w, w2, 0)
    cons = list(cons)
    offset = len(r)
    y = p - q
    if not T:                                   # the rotations about the axis through q
        rp = _coords(offset, 3)
        proj += list(R.T * y)
        p_r = q + Rr * sp.Matrix(rp)
        words = "R = the half turn taking R^T w to w; R^T (p - q) free"
    elif len(T) == 1:                           # cylinder: rotation and translation along w
        rp = _coords(offset, 3)
        across = y - (w.T * y)[0] / w2 * w
        proj += list(R.T * across)
        u = sp.Matrix(r)
        cons.append(sp.expand((u.T * sp.Matrix(rp))[0]))
        p_r = q + Rr * sp.Matrix(rp)
        words = "R = the half turn taking R^T w to w; p on the plane through q across w"
    elif len(T) == 2:                           # planar motions across w: w.p is invariant
        rp = _coords(offset, 1)
        proj.append((w.T * p)[0])
        p_r = rp[0] / w2 * w
        words = "R = the half turn taking R^T w to w; p on the axis w through 0"
    else:                                       # every translation: only the axis direction
        rp = []
        p_r = sp.zeros(3, 1)
        words = "R = the half turn taking R^T w to w; p = 0"
    return _frame(proj, r + rp, cons, Rr, p_r, validity, singular, words + f", w = {tuple(w)}",
                  True)


def _screw_frame(R, p, T, w, w2, q, c):
    """A screw of pitch c != 0 about the axis (q, w), with translations T (0 or across w)."""
    axial = (w.T * (p - q))[0]
    theta = -axial / (c * w2)
    rho = _rodrigues(w, w2, theta)
    R_hat = rho * R
    proj, r, cons, Rr = _rotation_block(R_hat, 0)
    offset = len(r)
    if T:                                       # translations across w remove the rest of p
        rp, p_r = [], sp.zeros(3, 1)
    else:
        across = _perpendicular_basis(w)
        rp = _coords(offset, 2)
        y_hat = rho * (p - q)                   # the axial part is cancelled by c theta w
        proj += [(e.T * y_hat)[0] for e in across]
        p_r = q + _dual(across) * sp.Matrix(rp)
    axial_text = sp.sstr(sp.expand(axial))
    theta_text = sp.sstr(sp.factor(theta))
    words = (f"{axial_text} = 0 (the axial coordinate of the screw, normalised by "
             f"theta(g) = {theta_text})")
    if T:
        words += "; p = 0 by the translations across the axis"
    return _frame(proj, r + rp, cons, Rr, p_r, (), (), words, False)
