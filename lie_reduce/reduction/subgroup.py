"""The task-invariant subgroup H = {h : phi(h g) = phi(g) for all g} of (5.2), via its algebra.

A twist eta is in the Lie algebra of H exactly when the right-invariant field g -> eta^ g
annihilates phi everywhere: sum_k eta_k c_k(g) = 0 for all g, where c_k(g) is the derivative of
phi along E_k g. Sampling that linear condition at exact rational points of G gives an exact
linear system; its null space is the candidate algebra, which is then proven by showing that
sum_k eta_k c_k vanishes on all of G (not only at the samples).
"""
from __future__ import annotations

import random
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from lie_reduce.bridge import numeric_function
from lie_reduce.reduction._exact import normalise_vector, nullspace, row_basis
from lie_reduce.reduction.on_group import group_symbols, rational_points, vanishes_on_group
from lie_reduce.reduction.parameters import simplify_parameters


@dataclass(frozen=True)
class Subgroup:
    """The algebra of H: a basis of twists, how it was verified, and a description."""

    dim: int
    basis: tuple            # of sympy column twists, exact
    description: str
    verified: str           # "symbolic" or "numeric"
    finite_error: float | None = None   # max |phi(exp(eta) g) - phi(g)| over random samples

    def to_json(self) -> dict:
        return {"dim": self.dim, "basis": [[str(x) for x in b] for b in self.basis],
                "description": self.description, "verified": self.verified,
                "finite_invariance_error": self.finite_error}


@lru_cache(maxsize=None)
def _velocity(group, twist: tuple, side: str) -> tuple:
    """(symbol, rate) pairs of the field eta^ g (right-invariant) or g eta^ (left-invariant).

    Only the top rows of g carry symbols; cached because every monomial and every invariant
    is differentiated along the same few fields.
    """
    symbols, g = group_symbols(group)
    X = sp.Matrix(group.hat(sp.Matrix(twist)))
    field = X * g if side == "right" else g * X
    rates = group.flatten(field)     # d/dt of the entries, in the order of the symbols
    return tuple((s, v) for s, v in zip(symbols, rates) if v != 0)


def right_derivative(expr, group, twist) -> sp.Expr:
    """d/dt expr(exp(t twist^) g) at t = 0, as an expression in the group symbols."""
    return sp.Add(*[sp.diff(expr, s) * v
                    for s, v in _velocity(group, tuple(twist), "right")])


def left_derivative(expr, group, twist) -> sp.Expr:
    """d/dt expr(g exp(t twist^)) at t = 0: the derivative along the left-invariant field."""
    return sp.Add(*[sp.diff(expr, s) * v for s, v in _velocity(group, tuple(twist), "left")])


def task_subgroup(phi, group, samples: int = 0) -> Subgroup:
    """Derive the algebra of the subgroup of G that leaves ``phi`` invariant.

    Parameters
    ----------
    phi : sympy.Expr
        The task functional in the group symbols (R11.., p1..) and parameters.
    group : MatrixLieGroup subclass
    samples : int
        Rational points to sample the condition at (default 3 dim G + 6).

    Examples
    --------
    >>> import sympy as sp
    >>> from lie_reduce.groups import SE2
    >>> R11, p2 = sp.symbols("R11 p2", real=True)
    >>> H = task_subgroup(1 - R11 + p2**2 / 2, SE2)
    >>> H.dim, list(H.basis[0]), H.description
    (1, [1, 0, 0], 'translations along the world x axis')
    """
    n_dim = group.tangent_dim
    units = [sp.eye(n_dim)[:, k] for k in range(n_dim)]
    phi, back = _half_angles(phi, group)
    c = [sp.expand(right_derivative(phi, group, e)) for e in units]
    c, atom_values = _atoms_as_symbols(c, group)
    count = samples or 3 * n_dim + 6
    for attempt in range(3):
        points = rational_points(group, count, seed=attempt)
        rows = [[ck.xreplace({**pt, **atom_values(pt, i, attempt)}) for ck in c]
                for i, pt in enumerate(points)]   # exact already
        candidates = row_basis(nullspace(sp.Matrix(rows)))
        checks = [vanishes_on_group(sum(e * ck for e, ck in zip(eta, c)), group)
                  for eta in candidates]
        if all(ch is not False for ch in checks):
            verified = "symbolic" if all(checks) else "numeric"
            basis = tuple(sp.ImmutableMatrix(_from_half_angles(b, back)) for b in candidates)
            return Subgroup(len(basis), basis, describe(basis, group), verified)
        count *= 2  # an unlucky sample set admitted a false direction: sample more
    raise RuntimeError("the invariance condition could not be solved consistently")


def _half_angles(phi, group) -> tuple:
    """sin(x), cos(x) of parameters alone as rational functions of t = tan(x/2), and the way back.

    Exact elimination treats sin(a) and cos(a) as unrelated numbers, which loses every
    direction whose invariance needs sin(a)**2 + cos(a)**2 = 1 (a translation along the unit
    axis (0, sin a, cos a) of a line task). In t the identity holds by construction.
    """
    group_syms = set(group_symbols(group)[0])
    args = sorted({f.args[0] for f in phi.atoms(sp.sin, sp.cos)
                   if f.free_symbols and not f.free_symbols & group_syms},
                  key=sp.default_sort_key)
    if not args:
        return phi, {}
    t = {x: sp.Dummy(f"t{i}") for i, x in enumerate(args)}
    rational = {}
    for x, ti in t.items():
        rational[sp.sin(x)] = 2 * ti / (1 + ti ** 2)
        rational[sp.cos(x)] = (1 - ti ** 2) / (1 + ti ** 2)
    return phi.xreplace(rational), {ti: sp.sin(x) / (1 + sp.cos(x)) for x, ti in t.items()}


def _from_half_angles(vector, back: dict):
    """A twist in t = tan(x/2) written in sin(x), cos(x) again, in canonical form."""
    if not back:
        return vector
    return normalise_vector(sp.Matrix([simplify_parameters(x.xreplace(back)) for x in vector]))


#: functions whose values at a rational point are transcendental numbers
_TRANSCENDENTAL = (sp.sin, sp.cos, sp.tan, sp.exp, sp.log, sp.atan2, sp.atan, sp.asin, sp.acos)


def _atoms_as_symbols(exprs: list, group) -> tuple:
    """Transcendental functions of g (cos(p3/c)) as symbols of their own, and their values.

    At a rational point cos(p3/c) is a new transcendental number for every point, and exact
    elimination over the field they generate is hopeless. Sampling each such atom at an
    independent rational value instead (sin and cos of one argument at a rational point of the
    unit circle, so their identity still holds) asks the condition on a larger set than G: its
    solutions are still invariant directions, so nothing false is admitted, and the proof on G
    that follows decides the rest. Returns the rewritten expressions and
    ``values(point, index, attempt) -> {symbol: Rational}``.
    """
    group_syms = set(group_symbols(group)[0])
    found = sorted({a for e in exprs for a in e.atoms(*_TRANSCENDENTAL)
                    if a.free_symbols & group_syms}, key=sp.default_sort_key)
    if not found:
        return exprs, lambda point, index, attempt: {}
    symbol = {a: sp.Dummy(f"t{i}") for i, a in enumerate(found)}
    rewritten = [sp.expand(e.xreplace(symbol)) for e in exprs]

    def values(point, index, attempt) -> dict:
        rng = random.Random(1009 * attempt + index)
        out, circle = {}, {}
        for atom, sym in symbol.items():
            if atom.func in (sp.sin, sp.cos):
                if atom.args not in circle:
                    m, k = rng.randint(1, 9), rng.randint(-9, 9)
                    q = m * m + k * k
                    circle[atom.args] = (sp.Rational(2 * m * k, q), sp.Rational(m * m - k * k, q))
                out[sym] = circle[atom.args][0 if atom.func is sp.sin else 1]
            else:
                out[sym] = sp.Rational(rng.randint(1, 97), rng.randint(1, 13))
        return out

    return rewritten, values


# ----------------------------------------------------------------------------- description
_AXES = {(1, 0, 0): "x", (0, 1, 0): "y", (0, 0, 1): "z", (1, 0): "x", (0, 1): "y"}
_PLANES = {frozenset("xy"): "x-y", frozenset("yz"): "y-z", frozenset("xz"): "x-z"}


def _direction_text(vectors) -> str:
    """Words for the span of some 2- or 3-vectors: 'the world x axis', 'the y-z plane'."""
    size = len(vectors[0])
    span = row_basis([sp.Matrix(v) for v in vectors])
    if len(span) == size:
        return "all"
    names = [_AXES.get(tuple(int(x) if x.is_Integer else None for x in v)) for v in span]
    if len(span) == 1:
        return f"the world {names[0]} axis" if names[0] else \
            f"the direction ({', '.join(str(x) for x in span[0])})"
    if all(names):
        return f"the {_PLANES[frozenset(names)]} plane"
    return "a plane spanned by " + " and ".join(f"({', '.join(map(str, v))})" for v in span)


def describe(basis, group) -> str:
    """A plain description of the subgroup generated by ``basis``."""
    if not basis:
        return "trivial: the task breaks every symmetry (no reduction)"
    n = group.space_dim
    t = n if group.has_translation else 0
    centre = _common_centre(basis, group)
    if centre is not None:
        return f"all rotations about the point ({', '.join(map(str, centre))})"
    pure_rot = [b for b in basis if not t or all(x == 0 for x in b[:t])]
    pure_trans = [b for b in basis if t and all(x == 0 for x in b[t:])]
    if t and len(pure_rot) + len(pure_trans) != len(basis):
        return _describe_coupled(basis, group)
    parts = []
    if pure_rot:
        rot_vectors = [b[t:, 0] for b in pure_rot]
        if n == 2:
            parts.append("rotations about the origin")
        else:
            where = _direction_text(rot_vectors)
            parts.append("all rotations about the origin" if where == "all"
                         else f"rotations about {where}")
    if pure_trans:
        where = _direction_text([b[:t, 0] for b in pure_trans])
        if where == "all":
            parts.append("all translations")
        elif "plane" in where:
            parts.append(f"translations in {where}")
        else:
            parts.append(f"translations along {where}")
    return " and ".join(parts)


def _common_centre(basis, group):
    """The point q when the algebra is all rotations about q (off the origin), else None."""
    n = group.space_dim
    if not group.has_translation or len(basis) != (1 if n == 2 else 3):
        return None
    W = sp.Matrix.hstack(*[sp.Matrix(b[n:, 0]) for b in basis])
    if W.rank(simplify=True) != W.shape[0]:
        return None
    q = sp.Matrix(sp.symbols(f"q0:{n}"))
    equations = []
    for b in basis:
        v, w = sp.Matrix(b[:n, 0]), sp.Matrix(b[n:, 0])
        equations += list(v - (q.cross(w) if n == 3 else w[0] * sp.Matrix([q[1], -q[0]])))
    solution = sp.solve(equations, list(q), dict=True)
    if not solution:
        return None
    centre = [sp.factor(solution[0].get(x, x)) for x in q]
    return None if all(c == 0 for c in centre) or any(c in q for c in centre) else centre


def _describe_coupled(basis, group) -> str:
    """Generators mixing rotation and translation: rotations about offset axes, screws."""
    n = group.space_dim
    words = []
    for b in basis:
        v, w = sp.Matrix(b[:n, 0]), sp.Matrix(b[n:, 0])
        if all(x == 0 for x in w):
            words.append(f"translation along ({', '.join(map(str, v))})")
            continue
        if n == 2:
            # the field w J (x - q) has v = -w J q at the origin, so q = J v / w
            q = sp.Matrix([-v[1], v[0]]) / w[0]
            words.append(f"rotation about the point ({', '.join(map(str, q))})")
            continue
        w2 = (w.T * w)[0]
        point = sp.simplify(w.cross(v) / w2)
        pitch = sp.simplify((w.T * v)[0] / w2)
        axis = f"the axis along ({', '.join(map(str, w))}) through ({', '.join(map(str, point))})"
        words.append(f"rotation about {axis}" if pitch == 0 else
                     f"screw motion of pitch {pitch} about {axis}")
    return "generated by " + "; ".join(words)


def finite_invariance_error(phi, group, subgroup: Subgroup, values: dict, samples: int = 20,
                            seed: int = 0) -> float:
    """max |phi(exp(eta) g) - phi(g)| / (1 + |phi(g)|) for random g and eta in the algebra.

    The algebra is proven invariant infinitesimally; this checks the finite statement, with
    the spec's parameter values, as the thesis defines H in (5.2).
    """
    symbols, _g = group_symbols(group)
    f = numeric_function([phi], symbols, values)
    basis = [numeric_function(list(b), [], values)() for b in subgroup.basis]
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        g = group.sample(rng)
        eta = sum((c * b for c, b in zip(rng.normal(size=len(basis)), basis)),
                  np.zeros(group.tangent_dim))
        h = group.exp(eta)
        before, after = f(*group.flatten(g))[0], f(*group.flatten(group.compose(h, g)))[0]
        worst = max(worst, abs(after - before) / (1 + abs(before)))
    return float(worst)
