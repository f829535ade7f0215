"""The LaSalle invariant set of the damping controller, described honestly, and Brockett's test.

A unicycle asked to reach a point (no heading) has a whole line of equilibria {r1 = 0} in
r = R^T p: the invariant set has dimension 1, checked here against closed-loop trajectories
integrated on SE(2) with a model written out by hand (not the engine's reduced fields). Parking
with heading (B = SE(2), driftless, two inputs) fails Brockett's necessary condition; the
omnidirectional robot (three inputs) passes it; the thesis's cart on a line keeps its two
isolated, classified equilibria, and so does the planar needle's feedback-linearising one.
"""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from lie_reduce.bridge import numeric_function
from lie_reduce.reduction import reduce
from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.brockett import brockett_notes
from lie_reduce.reduction.invariant_set import NumericSet
from lie_reduce.reduction.dynamics import ReducedSystem

ROOT = Path(__file__).resolve().parent.parent

SPECS = ROOT / "tests" / "specs"
#: the corpus's unicycles: reaching a point (heading free) and parking with heading
UNICYCLE_POINT = str(SPECS / "se2_unicycle_point.yaml")
UNICYCLE_PARK = str(SPECS / "se2_unicycle_pose.yaml")


@functools.cache
def _reduced(source: str):
    return reduce(source)


def _values(red) -> dict:
    values = {s: sp.Float(v) for s, v in red.spec.parameter_values().items()}
    values.setdefault(sp.Symbol("k", real=True), sp.Float(1))
    return values


def _same_set(equations, expected, coords) -> bool:
    """The same equations up to order and nonzero constant factors."""
    def normal(e):
        return sp.Poly(e, *coords).monic().as_expr()
    return {normal(e) for e in equations} == {normal(e) for e in expected}


# ----------------------------------------------------------------------------- a line of equilibria
def test_unicycle_point_reduces_to_a_line_of_equilibria():
    red = _reduced(UNICYCLE_POINT)
    inv = red.controller.invariant_set
    r1, _r2 = red.base.coordinates
    assert red.base.dim == 2 and not red.base.constraints
    assert inv.dimension == 1
    assert _same_set(inv.equations, [r1], red.base.coordinates)
    assert inv.stationary and inv.points == () and red.controller.equilibria == ()
    assert red.controller.to_json()["invariant_set"] == {"dimension": 1, "equations": ["r1 = 0"]}
    assert "dimension 1" in red.controller.argument
    assert "isolated" in red.controller.argument


def _unicycle_closed_loop(red):
    """dx/dt for (x, y, theta) under the controller, with pi evaluated by the engine's
    projection: the kinematics are written out here, independent of the reduced fields."""
    G = red.spec.group
    symbols = list(G.symbolic_element("sympy")[1].values())
    values = _values(red)
    pi = numeric_function(list(red.base.projection), symbols, values)
    law = numeric_function([red.controller.inputs[n] for n in ("v", "w")],
                           list(red.base.coordinates), values)

    def r_of(state):
        x, y, th = state
        c, s = np.cos(th), np.sin(th)
        flat = {"R11": c, "R12": -s, "R21": s, "R22": c, "p1": x, "p2": y}
        return pi(*[flat[str(sym)] for sym in symbols])

    def rhs(_t, state):
        v, w = law(*r_of(state))
        return [v * np.cos(state[2]), v * np.sin(state[2]), w]

    return rhs, r_of


def test_unicycle_point_trajectories_end_spread_along_the_line():
    """From random starts the end points satisfy the reported equations, have dV/dt = 0 and
    are equilibria, but lie at different places of the line (mostly off the task point)."""
    red = _reduced(UNICYCLE_POINT)
    coords = list(red.base.coordinates)
    values = _values(red)
    equations = numeric_function(list(red.controller.invariant_set.equations), coords, values)
    rate = numeric_function([red.controller.lyapunov_rate], coords, values)
    phi_B = numeric_function([red.task_reduced], coords, values)
    rhs, r_of = _unicycle_closed_loop(red)
    rng = np.random.default_rng(5)
    ends = []
    for _ in range(8):
        start = [*rng.uniform(-3, 3, 2), rng.uniform(-np.pi, np.pi)]
        sol = solve_ivp(rhs, (0, 25), start, rtol=1e-9, atol=1e-12)
        assert sol.success, sol.message
        r = r_of(sol.y[:, -1])
        assert np.max(np.abs(equations(*r))) < 1e-6, r
        assert abs(rate(*r)[0]) < 1e-10
        assert np.max(np.abs(rhs(0, sol.y[:, -1]))) < 1e-6      # an equilibrium
        ends.append(r)
    ends = np.array(ends)
    assert np.std(ends[:, 1]) > 0.3                  # spread along the line r1 = 0
    assert sum(phi_B(*r)[0] > 1e-3 for r in ends) >= 6          # not at the task point


def test_unicycle_point_brockett_holds():
    """Turning on the spot at the origin (u* = (0, w), w != 0) makes dF onto."""
    notes = _reduced(UNICYCLE_POINT).controller.notes
    assert len(notes) == 1
    assert "holds at the task point r* = (0, 0)" in notes[0]


# ----------------------------------------------------------------------------- Brockett
def test_parking_with_heading_fails_brockett():
    red = _reduced(UNICYCLE_PARK)
    assert red.subgroup.dim == 0 and red.base.dim == 3
    inv = red.controller.invariant_set
    assert inv.dimension == 1                        # the lines heading +-x on the y axis
    r1, r2, r3, _r4 = red.base.coordinates
    assert _same_set(inv.equations, [r1 * r3, r2], red.base.coordinates)
    (note,) = red.controller.notes
    assert "fails at the task point r* = (1, 0, 0, 0)" in note
    assert "driftless" in note and "2 < dim B = 3" in note
    assert "no smooth (even continuous) static feedback u(r) makes the task point " \
           "asymptotically stable" in note
    assert "time-varying or discontinuous feedback" in note


def test_omnidirectional_parking_passes_brockett():
    red = _reduced(str(ROOT / "tests" / "specs" / "se2_park_omni.yaml"))
    (note,) = red.controller.notes
    assert "holds at the task point r* = (1, 0, 0, 0)" in note
    assert "rank 3 = dim B" in note
    assert red.controller.invariant_set.dimension == 0


def _plane_system(drift, inputs):
    """B = R^2 (no constraints) with the given fields, for Brockett's test by itself."""
    x, y = sp.symbols("r1 r2", real=True)
    base = BaseSpace(2, (x, y), (), (), "spec", 1)
    fields = {n: tuple(sp.sympify(e).subs({"x": x, "y": y}) for e in f)
              for n, f in inputs.items()}
    return base, ReducedSystem(tuple(sp.sympify(e).subs({"x": x, "y": y}) for e in drift),
                               fields)


@pytest.mark.parametrize("drift, inputs, verdict", [
    # dx = u, dy = x^2: the linear test cannot show the map onto, and there is drift
    (("0", "x**2"), {"u": ("1", "0")}, "not decided by these tests: the Jacobian"),
    # driftless, fields of rank 1 at 0 and 2 around it: the classic result does not apply
    (("0", "0"), {"u": ("1", "0"), "v": ("0", "x**2")}, "rank is 1 at r* but 2 near it"),
    # dy = 1 whatever u: the origin is an equilibrium for no input
    (("0", "1"), {"u": ("1", "0")}, "equilibrium for no input value"),
])
def test_brockett_verdicts_on_the_plane(drift, inputs, verdict):
    base, reduced = _plane_system(drift, inputs)
    (note,) = brockett_notes(base, reduced, [(sp.Integer(0), sp.Integer(0))], {})
    assert verdict in note, note


# ----------------------------------------------------------------------------- finite sets
def test_cart_line_keeps_its_two_classified_points():
    red = _reduced(str(ROOT / "derivations" / "cart_line.yaml"))
    c = red.controller
    inv = c.invariant_set
    assert inv.dimension == 0 and inv.exact
    assert set(inv.points) == {(1, 0, 0), (-1, 0, 0)}
    assert {tuple(e.point): e.stability for e in c.equilibria} == {
        (1.0, 0.0, 0.0): "stable", (-1.0, 0.0, 0.0): "saddle"}
    shape = c.to_json()["invariant_set"]
    assert set(shape) == {"dimension", "equations"} and shape["dimension"] == 0
    assert all(isinstance(e, str) and e.endswith(" = 0") for e in shape["equations"])
    # the equations, with the circle r1^2 + r2^2 = 1, cut out exactly the two points
    coords = red.base.coordinates
    system = list(inv.equations) + list(red.base.constraints)
    solutions = sp.solve(system, coords, dict=True)
    assert {tuple(s[r] for r in coords) for s in solutions} == {(1, 0, 0), (-1, 0, 0)}
    assert "holds at the task point r* = (1, 0, 0)" in c.notes[0]


def test_linearising_controller_has_a_finite_target_set():
    """linearizing.py builds its Controller with the set s = 0: two points, classified."""
    red = _reduced(str(ROOT / "derivations" / "needle_planar.yaml"))
    c = red.controller
    assert c.method == "feedback linearisation"
    assert c.invariant_set.dimension == 0
    assert len(c.invariant_set.points) == len(c.equilibria) == 2
    assert c.to_json()["invariant_set"]["dimension"] == 0
    assert c.notes and all("target point (s = 0)" in n for n in c.notes)


# ----------------------------------------------------------------------------- the numerics
r1, r2, r3 = sp.symbols("r1:4", real=True)


@pytest.mark.parametrize("system, coords, dimension", [
    ([r1], (r1, r2), 1),                                   # a line
    ([r1 ** 2], (r1, r2), 1),                              # the same line, not reduced
    ([r1 ** 2 + r2 ** 2], (r1, r2), 0),                    # a point, not reduced
    ([r1 * r2], (r1, r2), 1),                              # two crossing lines
    ([r1 ** 2 + r2 ** 2 + r3 ** 2 - 1], (r1, r2, r3), 2),  # a sphere
    ([r1 ** 2 + r2 ** 2 - 1, r3], (r1, r2, r3), 1),        # a circle
    ([r1 * r3 - r2, r2, r1 ** 2 + r2 ** 2 - 1], (r1, r2, r3), 0),   # two points
])
def test_local_dimension_of_known_sets(system, coords, dimension):
    numeric = NumericSet(system, coords)
    points = numeric.sample(20)
    assert len(points) >= 10
    assert max(numeric.local_dimension(x) for x in points) == dimension


def test_a_set_without_real_points_has_none():
    assert NumericSet([r1 ** 2 + r2 ** 2 + 1], (r1, r2)).sample(10) == []
