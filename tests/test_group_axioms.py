"""Properties of lie_reduce.groups: axioms, exp/log, adjoints, and backend agreement.

Every numeric property is checked on three sample kinds per group: Haar-random
elements, elements within 1e-9..1e-4 of the identity, and rotations within
1e-9..1e-4 of a half turn (the two places where closed forms lose accuracy).
"""
from __future__ import annotations

import functools

import casadi
import numpy as np
import pytest
import scipy.linalg
import sympy

from lie_reduce.errors import GroupError
from lie_reduce.groups import GROUPS, SE2, SE3, SO2, SO3, MatrixLieGroup, get_group

ALL_GROUPS = [SO2, SE2, SO3, SE3]
KINDS = ["random", "identity", "half_turn"]
SEEDS = [0, 1, 2]
PER_SEED = 4
TOL = 1e-12

group_param = pytest.mark.parametrize("G", ALL_GROUPS, ids=lambda G: G.name)
kind_param = pytest.mark.parametrize("kind", KINDS)


# ------------------------------------------------------------------ helpers
def err(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))))


def assert_close(a, b, tol=TOL, what=""):
    e = err(a, b)
    assert e <= tol, f"{what}: error {e:.3e} > {tol:.0e}"


def elements(G, kind, seed_offset=0):
    """Numpy elements of the given kind, a few per seed."""
    near = None if kind == "random" else kind
    out = []
    for seed in SEEDS:
        rng = np.random.default_rng(1000 * seed + seed_offset)
        out += [G.sample(rng, near=near) for _ in range(PER_SEED)]
    return out


def sample_twist(G, rng, kind):
    """A twist whose rotation angle is below pi (so log(exp(xi)) == xi)."""
    if kind == "identity":
        d = rng.standard_normal(G.tangent_dim)
        return d / np.linalg.norm(d) * 10.0 ** rng.uniform(-9, -4)
    r = G.rotation_group.tangent_dim
    axis = rng.standard_normal(r)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0, np.pi) if kind == "random" else np.pi - 10.0 ** rng.uniform(-9, -4)
    return np.concatenate([rng.standard_normal(G.tangent_dim - r), angle * axis])


def twists(G, kind, seed_offset=0):
    out = []
    for seed in SEEDS:
        rng = np.random.default_rng(1000 * seed + 7 + seed_offset)
        out += [sample_twist(G, rng, kind) for _ in range(PER_SEED)]
    return out


def rot_part(G, xi):
    return xi[G.tangent_dim - G.rotation_group.tangent_dim:]


def assert_in_group(G, g, tol=TOL):
    n = G.space_dim
    R = g[:n, :n]
    assert g.shape == (G.matrix_dim, G.matrix_dim)
    assert_close(R.T @ R, np.eye(n), tol, "R^T R")
    assert abs(np.linalg.det(R) - 1) <= tol
    if G.has_translation:
        assert np.array_equal(g[n, :], np.r_[np.zeros(n), 1.0])


# ------------------------------------------------------------------ group axioms
@group_param
@kind_param
def test_associativity(G, kind):
    a, b, c = elements(G, kind, 0), elements(G, kind, 1), elements(G, kind, 2)
    for x, y, z in zip(a, b, c):
        assert_close(G.compose(G.compose(x, y), z), G.compose(x, G.compose(y, z)))


@group_param
@kind_param
def test_identity_element(G, kind):
    e = G.identity()
    assert np.array_equal(e, np.eye(G.matrix_dim))
    for g in elements(G, kind):
        assert_close(G.compose(e, g), g, 0.0)
        assert_close(G.compose(g, e), g, 0.0)


@group_param
@kind_param
def test_inverse(G, kind):
    for g in elements(G, kind):
        gi = G.inverse(g)
        assert_close(G.compose(g, gi), np.eye(G.matrix_dim))
        assert_close(G.compose(gi, g), np.eye(G.matrix_dim))
        assert_close(gi, np.linalg.inv(g))


@group_param
@kind_param
def test_closure(G, kind):
    for x, y in zip(elements(G, kind, 0), elements(G, kind, 1)):
        assert_in_group(G, x)
        assert_in_group(G, G.compose(x, y))
        assert_in_group(G, G.inverse(x))
    for xi in twists(G, kind):
        assert_in_group(G, G.exp(xi))


# ------------------------------------------------------------------ exp / log
@group_param
@kind_param
def test_log_exp_roundtrip(G, kind):
    for xi in twists(G, kind):
        assert_close(G.log(G.exp(xi)), xi, what=f"log(exp({xi}))")


@group_param
@kind_param
def test_exp_log_roundtrip(G, kind):
    for g in elements(G, kind):
        xi = G.log(g)
        assert xi.shape == (G.tangent_dim,)
        assert np.linalg.norm(rot_part(G, xi)) <= np.pi + 1e-15
        assert_close(G.exp(xi), g, what="exp(log(g))")


@group_param
def test_exact_half_turn(G):
    """exp of a rotation by exactly pi, then log: the same twist up to the axis sign."""
    rng = np.random.default_rng(5)
    for _ in range(8):
        xi = sample_twist(G, rng, "random")
        w = rot_part(G, xi)
        w *= np.pi / np.linalg.norm(w)
        g = G.exp(xi)
        back = G.log(g)
        wb = rot_part(G, back)
        assert min(err(wb, w), err(wb, -w)) <= TOL
        assert_close(G.exp(back), g, what="exp(log(g)) at a half turn")


@group_param
def test_branch_boundaries(G):
    """Angles on both sides of the Taylor switch (1e-2) and the SO(3) log switch (pi/2)."""
    rng = np.random.default_rng(11)
    for angle in [1e-2 * (1 - 1e-9), 1e-2, 1e-2 * (1 + 1e-9), 1e-3, 3e-2,
                  np.pi / 2 - 1e-12, np.pi / 2, np.pi / 2 + 1e-12]:
        xi = sample_twist(G, rng, "random")
        w = rot_part(G, xi)
        w *= angle / np.linalg.norm(w)
        assert_close(G.log(G.exp(xi)), xi, what=f"angle {angle}")
        assert_close(G.exp(xi), scipy.linalg.expm(G.hat(xi)), what=f"angle {angle}")


@group_param
@kind_param
def test_exp_matches_expm(G, kind):
    for xi in twists(G, kind):
        assert_close(G.exp(xi), scipy.linalg.expm(G.hat(xi)))


# ------------------------------------------------------------------ hat / vee, adjoints
@group_param
@kind_param
def test_hat_vee_inverse(G, kind):
    basis = G.basis()
    assert len(basis) == G.tangent_dim
    for xi in twists(G, kind):
        X = G.hat(xi)
        assert X.shape == (G.matrix_dim, G.matrix_dim)
        assert np.array_equal(G.vee(X), xi)
        assert_close(X, sum(c * E for c, E in zip(xi, basis)), 1e-15)
        assert np.array_equal(G.hat(G.vee(X)), X)


@group_param
@kind_param
def test_conjugation_is_adjoint(G, kind):
    for g, xi in zip(elements(G, kind), twists(G, kind)):
        Ad = G.adjoint(g)
        assert Ad.shape == (G.tangent_dim, G.tangent_dim)
        lhs = g @ G.exp(xi) @ G.inverse(g)
        assert_close(lhs, G.exp(Ad @ xi))
        assert_close(G.hat(Ad @ xi), g @ G.hat(xi) @ G.inverse(g))


@group_param
@kind_param
def test_ad_and_bracket_are_commutator(G, kind):
    for x, y in zip(twists(G, kind, 0), twists(G, kind, 1)):
        comm = G.hat(x) @ G.hat(y) - G.hat(y) @ G.hat(x)
        assert_close(G.hat(G.bracket(x, y)), comm, 1e-14)
        assert_close(G.ad(x) @ y, G.bracket(x, y), 1e-14)
        assert_close(G.bracket(x, y), -G.bracket(y, x), 0.0)


@group_param
@kind_param
def test_Ad_exp_is_expm_ad(G, kind):
    for xi in twists(G, kind):
        assert_close(G.adjoint(G.exp(xi)), scipy.linalg.expm(G.ad(xi)))


# ------------------------------------------------------------------ casadi backend
@functools.cache
def casadi_functions(G):
    n, m = G.tangent_dim, G.matrix_dim
    xi = casadi.SX.sym("xi", n)
    g = casadi.SX.sym("g", m, m)
    h = casadi.SX.sym("h", m, m)
    exp = G.exp(xi)
    log = G.log(g)
    assert isinstance(exp, casadi.SX) and isinstance(log, casadi.SX)
    assert log.shape == (n, 1)
    return {
        "exp": casadi.Function("exp", [xi], [exp]),
        "log": casadi.Function("log", [g], [log]),
        "adjoint": casadi.Function("adjoint", [g], [G.adjoint(g)]),
        "compose": casadi.Function("compose", [g, h], [G.compose(g, h)]),
        "inverse": casadi.Function("inverse", [g], [G.inverse(g)]),
        "jac_exp": casadi.Function("jac_exp", [xi], [casadi.jacobian(exp, xi)]),
        "jac_log": casadi.Function("jac_log", [g], [casadi.jacobian(log, g)]),
    }


def ev(f, *args):
    return np.array(f(*args), dtype=float)


@group_param
@kind_param
def test_casadi_matches_numpy(G, kind):
    F = casadi_functions(G)
    for g, h, xi in zip(elements(G, kind, 0), elements(G, kind, 1), twists(G, kind)):
        assert_close(ev(F["exp"], xi), G.exp(xi), what="exp")
        assert_close(ev(F["log"], g).ravel(), G.log(g), what="log")
        assert_close(ev(F["adjoint"], g), G.adjoint(g), what="adjoint")
        assert_close(ev(F["compose"], g, h), G.compose(g, h), what="compose")
        assert_close(ev(F["inverse"], g), G.inverse(g), what="inverse")


@group_param
def test_casadi_no_nan_from_unused_branch(G):
    """At the identity and at an exact half turn the unused if_else branch is singular."""
    F = casadi_functions(G)
    zero = np.zeros(G.tangent_dim)
    half = sample_twist(G, np.random.default_rng(3), "random")
    w = rot_part(G, half)
    w *= np.pi / np.linalg.norm(w)
    for xi in (zero, half):
        g = G.exp(xi)
        assert_close(ev(F["exp"], xi), g)
        out = ev(F["log"], g).ravel()
        assert np.all(np.isfinite(out))
        assert_close(G.exp(out), g)
        assert np.all(np.isfinite(ev(F["jac_exp"], xi)))
    # derivatives of log are finite at the identity too (Taylor branches in t^2)
    assert np.all(np.isfinite(ev(F["jac_log"], np.eye(G.matrix_dim))))
    assert_close(ev(F["log"], np.eye(G.matrix_dim)).ravel(), zero, 0.0)


@group_param
def test_casadi_kinds_are_preserved(G):
    xi_mx = casadi.MX.sym("xi", G.tangent_dim)
    assert isinstance(G.exp(xi_mx), casadi.MX)
    f = casadi.Function("f", [xi_mx], [G.log(G.exp(xi_mx))])
    xi = twists(G, "random")[0]
    assert_close(ev(f, xi).ravel(), xi)
    dm = G.exp(casadi.DM(xi))
    assert isinstance(dm, casadi.DM)
    assert_close(np.array(dm), G.exp(xi))
    assert isinstance(G.identity("casadi"), casadi.DM)


# ------------------------------------------------------------------ sympy backend
def rational_twist(G, rng):
    return sympy.Matrix([sympy.Rational(int(k), 7) for k in rng.integers(-9, 10, G.tangent_dim)])


def exact_half_turn(G):
    """An exact rotation by pi (about (2, 3, 6)/7 in 3-D) with a rational translation."""
    if G.space_dim == 2:
        R = -sympy.eye(2)
    else:
        a = sympy.Matrix([2, 3, 6]) / 7
        R = 2 * a * a.T - sympy.eye(3)
    p = sympy.Matrix([sympy.Rational(k, 3) for k in (1, -2, 4)[:G.space_dim]])
    return G.from_rotation_translation(R, p if G.has_translation else None)


def no_floats(M):
    return not any(e.atoms(sympy.Float) for e in M)


def to_float(M):
    return np.array(sympy.Matrix(M).evalf(30).tolist(), dtype=float)


@group_param
@kind_param
def test_sympy_matches_numpy(G, kind):
    rng = np.random.default_rng(17)
    if kind == "identity":
        zero = sympy.zeros(G.tangent_dim, 1)
        assert G.exp(zero) == sympy.eye(G.matrix_dim)
        assert G.log(sympy.eye(G.matrix_dim)) == zero
        assert G.adjoint(sympy.eye(G.matrix_dim)) == sympy.eye(G.tangent_dim)
        return
    if kind == "half_turn":
        g = exact_half_turn(G)
        xi = G.log(g)
        assert no_floats(xi)
        assert sympy.simplify(G.exp(xi) - g) == sympy.zeros(G.matrix_dim, G.matrix_dim)
        assert_close(to_float(xi).ravel(), G.log(to_float(g)))  # same sign as numpy
        return
    for _ in range(2):
        xi, eta = rational_twist(G, rng), rational_twist(G, rng)
        xf, ef = to_float(xi).ravel(), to_float(eta).ravel()
        g, h = G.exp(xi), G.exp(eta)
        assert isinstance(g, sympy.MatrixBase) and no_floats(g)
        assert_close(to_float(g), G.exp(xf), what="exp")
        assert_close(to_float(G.log(g)).ravel(), xf, what="log")
        assert_close(to_float(G.adjoint(g)), G.adjoint(G.exp(xf)), what="adjoint")
        assert_close(to_float(G.compose(g, h)), G.compose(G.exp(xf), G.exp(ef)),
                     what="compose")


@group_param
def test_sympy_symbolic_twist(G):
    """A symbolic twist takes the generic branches; substituting values matches numpy."""
    syms = sympy.symbols(f"x0:{G.tangent_dim}", real=True)
    g = G.exp(sympy.Matrix(syms))
    assert no_floats(g)
    assert g.free_symbols <= set(syms)
    xf = twists(G, "random")[0]
    vals = {s: sympy.Rational(float(v)).limit_denominator(10 ** 6) for s, v in zip(syms, xf)}
    approx = np.array([float(vals[s]) for s in syms])
    assert_close(to_float(g.subs(vals)), G.exp(approx))


@group_param
@pytest.mark.parametrize("backend", ["sympy", "casadi"])
def test_symbolic_element(G, backend):
    g, syms = G.symbolic_element(backend)
    n = G.space_dim
    names = [f"R{i}{j}" for i in range(1, n + 1) for j in range(1, n + 1)]
    if G.has_translation:
        names += [f"p{i}" for i in range(1, n + 1)]
    assert list(syms) == names
    assert tuple(g.shape) == (G.matrix_dim, G.matrix_dim)
    for i in range(n):
        for j in range(n):
            assert str(g[i, j]) == f"R{i + 1}{j + 1}"
        if G.has_translation:
            assert str(g[i, n]) == f"p{i + 1}"
    bottom = [0] * n + [1]
    if backend == "sympy":
        if G.has_translation:
            assert list(g[n, :]) == bottom
        assert all(isinstance(s, sympy.Symbol) for s in syms.values())
        assert G.compose(g, g) == g * g
        h = G.exp(rational_twist(G, np.random.default_rng(2)))
        assert G.compose(g, h) == g * h
        # the closed-form inverse is the true inverse once g is in the group
        k = exact_half_turn(G)
        vals = {syms[f"R{i + 1}{j + 1}"]: k[i, j] for i in range(n) for j in range(n)}
        vals.update({syms[f"p{i + 1}"]: k[i, n] for i in range(n) if G.has_translation})
        assert G.inverse(g).subs(vals) * k == sympy.eye(G.matrix_dim)
    else:
        assert isinstance(g, casadi.SX)
        assert all(isinstance(s, casadi.SX) for s in syms.values())
        f = casadi.Function("f", list(syms.values()), [G.compose(g, g)])
        x = elements(G, "random")[0]
        vals = [x[i, j] for i in range(n) for j in range(n)]
        vals += [x[i, n] for i in range(n)] if G.has_translation else []
        assert_close(ev(f, *vals), x @ x)
        if G.has_translation:
            assert np.array_equal(casadi.evalf(g[n, :]).full().ravel(), bottom)


# ------------------------------------------------------------------ names and errors
@pytest.mark.parametrize("name, expected", [
    ("SO2", SO2), ("SO(2)", SO2), ("so2", SO2), ("so(2)", SO2), ("SE(2)", SE2),
    ("se2", SE2), ("SO3", SO3), ("So(3)", SO3), (" SE(3) ", SE3), ("se_3", SE3), (SE3, SE3),
])
def test_get_group_normalises_names(name, expected):
    assert get_group(name) is expected


def test_get_group_unknown_name():
    with pytest.raises(GroupError, match=r"unknown group 'XY3' \(known: SE2, SE3, SO2, SO3\)"):
        get_group("XY3")
    with pytest.raises(ValueError):  # GroupError is a ValueError
        get_group("SO4")


def test_groups_table_and_class_variables():
    assert GROUPS == {"SO2": SO2, "SE2": SE2, "SO3": SO3, "SE3": SE3}
    dims = {G.name: (G.matrix_dim, G.tangent_dim, G.space_dim, G.has_translation)
            for G in ALL_GROUPS}
    assert dims == {"SO2": (2, 1, 2, False), "SE2": (3, 3, 2, True),
                    "SO3": (3, 3, 3, False), "SE3": (4, 6, 3, True)}
    assert all(issubclass(G, MatrixLieGroup) for G in ALL_GROUPS)


@group_param
def test_wrong_shapes_raise_group_error(G):
    n, m = G.tangent_dim, G.matrix_dim
    for bad in (np.zeros(n + 1), casadi.SX.sym("x", n + 1), sympy.zeros(n + 1, 1)):
        with pytest.raises(GroupError, match=f"{G.name} twist must have length {n}"):
            G.exp(bad)
        with pytest.raises(GroupError, match=f"length {n}"):
            G.hat(bad)
    with pytest.raises(GroupError, match=rf"shape \({m}, {m}\)"):
        G.log(np.eye(m + 1))
    with pytest.raises(GroupError, match="shape"):
        G.compose(np.eye(m), np.eye(m + 1))
    with pytest.raises(GroupError, match="unknown backend"):
        G.identity("jax")
    with pytest.raises(GroupError, match="near="):
        G.sample(np.random.default_rng(0), near="somewhere")


def test_translation_helpers():
    rng = np.random.default_rng(4)
    for G in (SE2, SE3):
        g = G.sample(rng)
        R, p = G.rotation(g), G.translation(g)
        assert p.shape == (G.space_dim,)
        assert np.array_equal(G.from_rotation_translation(R, p), g)
    for G in (SO2, SO3):
        R = G.sample(rng)
        assert np.array_equal(G.rotation(R), R)
        with pytest.raises(GroupError, match="no translation"):
            G.translation(R)


@group_param
def test_sample_kinds_are_where_promised(G):
    rng = np.random.default_rng(9)
    for _ in range(20):
        near_id = np.linalg.norm(G.log(G.sample(rng, near="identity")))
        assert 1e-9 * (1 - 1e-6) <= near_id <= 1e-4 * (1 + 1e-6)
        gap = np.pi - np.linalg.norm(rot_part(G, G.log(G.sample(rng, near="half_turn"))))
        assert 1e-9 * (1 - 1e-5) <= gap <= 1e-4 * (1 + 1e-6)
