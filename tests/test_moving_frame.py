"""The moving frame of every kind of subgroup, checked numerically on the group itself.

One case per class of connected subgroups of SO(2), SO(3), SE(2), SE(3) up to conjugacy
(translations along a line, a plane, all; rotations about a point; about an axis, with the
translations along it, across it or all; screws with and without translations across the axis;
the trivial one), each also moved off the origin or tilted by a parameter. For each: pi(h g) =
pi(g) for h in H, pi(s(r)) = r, the constraints hold at pi(g), and d pi has rank dim G - dim H.
These are facts about G, independent of how the frame was built.
"""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from lie_reduce.bridge import numeric_function
from lie_reduce.groups import SE2, SE3, SO2, SO3
from lie_reduce.reduction.moving_frame import is_algebraic, moving_frame

a = sp.Symbol("a", real=True)
HALF = sp.Rational(1, 2)
CASES = {
    "se2_translation_x": (SE2, [[1, 0, 0]], True),
    "se2_translation_line": (SE2, [[3, 4, 0]], True),
    "se2_translation_angle": (SE2, [[sp.cos(a), sp.sin(a), 0]], True),
    "se2_rotation_point": (SE2, [[1, -2, 1]], True),
    "se2_trivial": (SE2, [], True),
    "se3_translation_x": (SE3, [[1, 0, 0, 0, 0, 0]], True),
    "se3_translation_plane": (SE3, [[1, 0, 0, 0, 0, 0], [0, 1, 1, 0, 0, 0]], True),
    "se3_translation_all": (SE3, [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0],
                                  [0, 0, 1, 0, 0, 0]], True),
    "se3_trivial": (SE3, [], True),
    "se3_rotations_point": (SE3, [[0, 15, 0, 0, 0, -1], [0, 0, 15, 0, 1, 0],
                                  [0, 0, 0, 1, 0, 0]], True),
    "se3_rotation_axis_offset": (SE3, [[0, 2, 0, 0, 0, 1]], True),
    "se3_rotation_axis_tilted": (SE3, [[0, 0, 0, 0, sp.sin(a), sp.cos(a)]], True),
    "se3_cylinder": (SE3, [[0, 0, 0, 1, 0, 0], [1, 0, 0, 0, 0, 0]], True),
    "se3_planar": (SE3, [[0, 0, 0, 0, 0, 1], [1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0]], True),
    "se3_schoenflies": (SE3, [[0, 0, 0, 0, 0, 1], [1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0],
                              [0, 0, 1, 0, 0, 0]], True),
    "se3_screw": (SE3, [[0, 0, HALF, 0, 0, 1]], False),
    "se3_screw_skew": (SE3, [[1, 2, 3, 0, 1, 1]], False),
    "se3_screw_planar": (SE3, [[0, 0, 2, 0, 0, 1], [1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0]], False),
    "so3_axis": (SO3, [[0, 0, 1]], True),
    "so3_axis_angle": (SO3, [[0, sp.sin(a), sp.cos(a)]], True),
    "so3_trivial": (SO3, [], True),
    "so2_trivial": (SO2, [], True),
}
VALUES = {a: 0.4}


def _flat(G, g) -> list:
    n = G.space_dim
    out = list(g[:n, :n].ravel())
    if G.has_translation:
        out += list(g[:n, n])
    return out


@pytest.mark.parametrize("name", sorted(CASES))
def test_frame_is_a_frame(name):
    G, basis, algebraic = CASES[name]
    basis = [sp.Matrix(b) for b in basis]
    frame = moving_frame(G, basis)
    assert frame.algebraic is algebraic is is_algebraic(G, basis)
    symbols = list(G.symbolic_element("sympy")[1].values())
    pi = numeric_function(list(frame.projection), symbols, VALUES)
    section = numeric_function(list(frame.section), list(frame.coordinates), VALUES)
    constraints = (numeric_function(list(frame.constraints), list(frame.coordinates), VALUES)
                   if frame.constraints else None)
    twists = [np.array([float(x.subs(VALUES)) for x in b]) for b in basis]
    rng = np.random.default_rng(7)
    n, m = G.space_dim, G.matrix_dim
    for _ in range(15):
        g = G.sample(rng)
        if G.has_translation:
            g[:n, n] = 3 * rng.normal(size=n)
        r = pi(*_flat(G, g))
        for twist in twists:
            h = G.exp(rng.normal() * twist)
            np.testing.assert_allclose(pi(*_flat(G, G.compose(h, g))), r, atol=1e-9)
        s = section(*r).reshape(m, m)
        np.testing.assert_allclose(s[:n, :n].T @ s[:n, :n], np.eye(n), atol=1e-9)
        np.testing.assert_allclose(pi(*_flat(G, s)), r, atol=1e-9)
        if constraints:
            np.testing.assert_allclose(constraints(*r), 0, atol=1e-9)
    g = G.sample(rng)
    steps = []
    for k in range(G.tangent_dim):
        e = np.zeros(G.tangent_dim)
        e[k] = 1e-6
        steps.append((pi(*_flat(G, g @ G.exp(e))) - pi(*_flat(G, g @ G.exp(-e)))) / 2e-6)
    assert np.linalg.matrix_rank(np.array(steps), tol=1e-6) == G.tangent_dim - len(basis)


def test_screw_frame_is_global_and_carries_trig():
    frame = moving_frame(SE3, [sp.Matrix([0, 0, HALF, 0, 0, 1])])
    assert frame.validity == ()
    assert any(e.atoms(sp.cos) for e in frame.projection)
    # on the cross-section the normalising angle is zero: p3 = 0 there
    assert frame.section[2, 3] == 0


def test_tilted_axis_keeps_its_parameter_out_of_the_normal_form():
    frame = moving_frame(SO3, [sp.Matrix([0, sp.sin(a), sp.cos(a)])])
    assert frame.normal is not None and frame.shift is not None
    assert not any(x.has(a) for x in frame.normal.section)
    assert frame.constraints == (frame.coordinates[0] ** 2 + frame.coordinates[1] ** 2
                                 + frame.coordinates[2] ** 2 - 1,)
