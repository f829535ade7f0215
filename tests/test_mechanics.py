"""Lagrangian reduction, change of inputs and backstepping of ``mechanics:`` specs (thesis 5.5).

The thesis's formulas (5.25), (5.26), (5.27) are compared symbolically with what the tool
derives from the spec's kinetic energy and constraints; the derived shape dynamics are also
checked against an independent computation, the Euler-Lagrange equations with multipliers in
the chart coordinates (x, y, theta, sigma), at random states and torques, for the thesis's
robot and for one the thesis does not treat (mass centre ahead of the axle, where the
curvature term of the reduced equations does not vanish).
"""
import functools
import json

import numpy as np
import pytest
import sympy as sp

import lie_reduce
from lie_reduce.__main__ import main
from lie_reduce.errors import SpecError
from lie_reduce.mechanics.plant import ConstrainedPlant
from lie_reduce.reduction.render import to_text

SPEC = "derivations/diffdrive_circle.yaml"
S = {n: sp.Symbol(n, real=True) for n in
     "m J J_w rho_w w sigma1_dot sigma2_dot k k_b rho r1 r2 vx omega".split()}

#: a differential drive whose mass centre is d ahead of the wheel axle (not in the thesis)
OFFSET = """
name: diffdrive_offset
group: SE2
parameters: {m: 2, J_c: 0.3, J_w: 0.04, rho_w: 0.15, w: 0.4, d: 0.25, rho: 1.5, k: 1, k_b: 3}
mechanics:
  shape: [a, b]
  body_velocity: [u1, u2, om]
  kinetic_energy: 0.5*m*(u1**2 + (u2 + d*om)**2) + 0.5*J_c*om**2 + 0.5*J_w*(a_dot**2 + b_dot**2)
  constraints: [u2, u1 + w*om - rho_w*a_dot, u1 - w*om - rho_w*b_dot]
  torques: [ta, tb]
  nominal: {u1: 0.5}
  gain: k_b
task: 0.5 * norm(rho * e2 - R.T @ p)**2
"""


@functools.cache
def reduction(source=SPEC):
    return lie_reduce.reduce(source)


def test_mass_matrix_is_the_thesis_5_25():
    m, J, J_w, rho_w, w = (S[n] for n in ("m", "J", "J_w", "rho_w", "w"))
    diagonal = J_w + m * rho_w ** 2 / 4 + J * rho_w ** 2 / (4 * w ** 2)
    off = m * rho_w ** 2 / 4 - J * rho_w ** 2 / (4 * w ** 2)
    thesis = sp.Matrix([[diagonal, off], [off, diagonal]])
    shape = reduction().shape
    assert sp.simplify(shape.mass_matrix - thesis) == sp.zeros(2, 2)
    assert list(shape.bias) == [0, 0]           # (5.25) has no velocity terms: M sigma'' = tau


def test_reconstruction_is_the_thesis_5_26_and_inputs_5_27():
    rho_w, w = S["rho_w"], S["w"]
    s1, s2 = S["sigma1_dot"], S["sigma2_dot"]
    varsigma1_dot = rho_w / 2 * (s1 + s2)             # forward velocity
    varsigma2_dot = rho_w / (2 * w) * (s1 - s2)       # angular velocity
    shape = reduction().shape
    # g^-1 dg/dt = [[0, -vs2', vs1'], [vs2', 0, 0], [0, 0, 0]]: twist (vs1', 0, vs2')
    thesis = sp.Matrix([varsigma1_dot, 0, varsigma2_dot])
    assert sp.simplify(sp.Matrix(shape.reconstruction) - thesis) == sp.zeros(3, 1)
    nu = shape.virtual_inputs
    assert list(nu) == ["vx", "omega"]
    assert sp.simplify(nu["vx"] - varsigma1_dot) == 0
    assert sp.simplify(nu["omega"] - varsigma2_dot) == 0
    # (5.27): u = Bm M^-1 tau; tau(u) inverts it
    u = sp.Matrix(sp.symbols("u1 u2", real=True))
    tau = shape.torque(u)
    e1, e2 = sp.Matrix([1, 0]), sp.Matrix([0, 1])
    Minv_tau = shape.mass_matrix.inv() * tau
    assert sp.simplify((rho_w / 2 * (e1 + e2).T * Minv_tau)[0] - u[0]) == 0
    assert sp.simplify((rho_w / (2 * w) * (e1 - e2).T * Minv_tau)[0] - u[1]) == 0


def test_reduced_base_dynamics_are_5_28():
    bs = reduction().shape.backstepping
    r1, r2 = S["r1"], S["r2"]
    assert [sp.simplify(e) for e in bs.fields["vx"]] == [1, 0]
    assert [sp.simplify(e) for e in bs.fields["omega"]] == [r2, -r1]


def test_backstepping_certificate_and_the_thesis_law():
    red = reduction()
    bs = red.shape.backstepping
    assert bs.certified
    k_b, k, rho = S["k_b"], S["k"], S["rho"]
    r1, r2, vx, om = S["r1"], S["r2"], S["vx"], S["omega"]
    # the rate along the closed loop, recomputed here from the law (not from the tool's proof)
    F = sp.Matrix([[1, r2], [0, -r1]])
    nu = sp.Matrix([vx, om])
    phi_kin = sp.Matrix([bs.kinematic_law["vx"], bs.kinematic_law["omega"]])
    V = bs.lyapunov
    u = sp.Matrix(bs.virtual_rate)
    V_dot = (sp.Matrix([V]).jacobian([r1, r2]) * F * nu)[0] + \
        (sp.Matrix([V]).jacobian([vx, om]) * u)[0]
    z = nu - phi_kin
    phi_B = sp.Rational(1, 2) * r1 ** 2 + sp.Rational(1, 2) * (r2 - rho) ** 2
    assert sp.simplify(V - phi_B - (z.T * z)[0] / 2) == 0
    assert sp.simplify(V_dot - (-k * rho ** 2 * r1 ** 2 - k_b * (z.T * z)[0])) == 0
    # with the thesis's kinematic law phi = (1, -(1 + r1)/rho) (k = 1, rho = 1 where they
    # coincide) the tool's u is the thesis's u = dphi/dr A nu - (dvarphi/dr A)^T - k (nu - phi)
    thesis_phi = sp.Matrix([1, -(1 + r1) / rho])
    grad = sp.Matrix([phi_B]).jacobian([r1, r2])
    thesis_u = thesis_phi.jacobian([r1, r2]) * F * nu - (grad * F).T - k_b * (nu - thesis_phi)
    at = {k: 1, rho: 1}
    assert sp.simplify((u - thesis_u).xreplace(at)) == sp.zeros(2, 1)
    # and the thesis's own claim, for every rho: with its law dV/dt = -r1^2 - k_b |z|^2
    z_t = nu - thesis_phi
    V_t = phi_B + (z_t.T * z_t)[0] / 2
    rate_t = (sp.Matrix([V_t]).jacobian([r1, r2]) * F * nu)[0] + \
        (sp.Matrix([V_t]).jacobian([vx, om]) * thesis_u)[0]
    assert sp.simplify(rate_t - (-r1 ** 2 - k_b * (z_t.T * z_t)[0])) == 0
    stable = [e for e in bs.equilibria if e["stability"] == "stable"]
    assert [e["point"] for e in stable] == [[0.0, 1.0]]
    assert stable[0]["nu"] == [1.0, -1.0]      # clockwise at unit speed on the unit circle


def _independent_check(red, seed):
    """sigma'' from the multiplier equations in chart coordinates vs M^-1 (tau - h)."""
    plant = ConstrainedPlant(red.spec)
    shape = red.shape
    model = shape.model
    values = red.spec.parameter_values()
    rng = np.random.default_rng(seed)
    n = 6
    q = rng.uniform(-2, 2, (n, plant.n_q))
    qdot = plant.admissible_velocity(q, rng.uniform(-3, 3, (n, plant.n_shape)))
    tau = rng.uniform(-1, 1, (n, plant.n_shape))
    qddot, _lam = plant.acceleration(q, qdot, tau)
    syms = list(model.shape) + list(model.shape_velocity)
    M = sp.lambdify(syms, shape.mass_matrix.xreplace(values))
    h = sp.lambdify(syms, sp.Matrix(shape.bias).xreplace(values))
    rec = sp.lambdify(syms, sp.Matrix(shape.reconstruction).xreplace(values))
    for i in range(n):
        args = list(q[i, plant.n_group:]) + list(qdot[i, plant.n_group:])
        reduced = np.linalg.solve(np.array(M(*args), dtype=float),
                                  tau[i] - np.array(h(*args), dtype=float).ravel())
        np.testing.assert_allclose(qddot[i, plant.n_group:], reduced, rtol=1e-9, atol=1e-11)
        # the body velocity of the admissible chart velocity is the reconstruction
        theta = q[i, 2]
        Rt = np.array([[np.cos(theta), np.sin(theta)], [-np.sin(theta), np.cos(theta)]])
        xi = np.concatenate([Rt @ qdot[i, :2], [qdot[i, 2]]])
        np.testing.assert_allclose(xi, np.array(rec(*args), dtype=float).ravel(), atol=1e-12)
    return shape


def test_shape_dynamics_agree_with_the_multiplier_equations():
    _independent_check(reduction(), seed=3)


def test_a_robot_the_thesis_does_not_treat_needs_the_curvature_term():
    red = reduction(OFFSET)
    shape = _independent_check(red, seed=4)
    a_dot, b_dot = sp.symbols("a_dot b_dot", real=True)
    # the mass centre ahead of the axle adds velocity terms: M sigma'' + h = tau with h != 0,
    # and dropping the curvature term A^T ad*_xi mu would change h (so the check above sees it)
    assert any(sp.simplify(e) != 0 for e in shape.bias)
    assert shape.bias[0].has(a_dot) and shape.bias[0].has(b_dot)
    assert red.shape.backstepping.certified
    assert list(red.shape.backstepping.kinematic_law) == ["u1", "om"]


def test_reduce_json_has_the_shape_block(capsys):
    assert main(["reduce", SPEC, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    shape = doc["shape"]
    assert shape["coordinates"] == ["sigma1", "sigma2"]
    assert len(shape["mass_matrix"]) == 2 and len(shape["mass_matrix"][0]) == 2
    names = {n: sp.Symbol(n, real=True) for n in S}
    M = sp.Matrix([[sp.sympify(e, locals=names) for e in row] for row in shape["mass_matrix"]])
    assert sp.simplify(M - reduction().shape.mass_matrix) == sp.zeros(2, 2)
    assert shape["reconstruction"]["twist"][1] == "0"
    assert shape["backstepping"]["certified"] is True
    assert doc["controller"]["inputs"].keys() == {"omega"}


def test_reduce_text_shows_the_mechanics():
    out = to_text(reduction())
    assert "mass matrix" in out and "backstepping" in out and "proven" in out


BAD = [
    ("constraints: [u2, u1 + w*om - rho_w*a_dot]", "not principally kinematic"),
    ("constraints: [u2, u1**2 - rho_w*a_dot, u1 - w*om - rho_w*b_dot]", "linear"),
    ("constraints: [u2, u1 - rho_w*a_dot, u1 - rho_w*b_dot]", "not principally kinematic"),
    ("nominal: {u2: 1}", "not a virtual input"),
    ("nominal: {u1: 1, om: 1}", "none is left"),
    ("shape: [a, w]", "already used or reserved"),
    ("body_velocity: [u1, u2]", "3 components"),
    ("torques: [ta]", "one torque per shape coordinate"),
    ("kinetic_energy: 0.5*m*q**2", "unknown name 'q'"),
    ("colour: red", "unknown field 'colour'"),
]


@pytest.mark.parametrize("line, message", BAD, ids=[m for _l, m in BAD])
def test_bad_mechanics_blocks_are_named(line, message):
    key = line.split(":")[0]
    lines = [ln for ln in OFFSET.splitlines() if not ln.strip().startswith(f"{key}:")]
    at = lines.index("mechanics:") + 1
    text = "\n".join(lines[:at] + [f"  {line}"] + lines[at:])
    with pytest.raises(SpecError, match=message) as info:
        lie_reduce.reduce(text)
    assert "mechanics" in str(info.value)


def test_system_is_required_without_mechanics():
    text = "\n".join(ln for ln in OFFSET.splitlines()
                     if not ln.startswith("  ") and not ln.startswith("mechanics"))
    with pytest.raises(SpecError, match="missing field 'system'"):
        lie_reduce.load_spec(text)


def test_system_and_mechanics_together_is_an_error():
    text = OFFSET + "system:\n  inputs: {v: [1, 0, 0]}\n"
    with pytest.raises(SpecError, match="remove 'system:'"):
        lie_reduce.reduce(text)


SIDEWAYS = """
name: diffdrive_sideways
group: SE2
parameters: {m: 1.5, J: 0.2, J_w: 0.02, rho_w: 0.1, w: 0.3, rho: 1, k: 1, k_b: 2}
mechanics:
  shape: [left, right]
  body_velocity: [a, b, c]
  kinetic_energy: 0.5*m*(a**2 + b**2) + 0.5*J*c**2 + 0.5*J_w*(left_dot**2 + right_dot**2)
  constraints: [a, b - w*c - rho_w*left_dot, b + w*c - rho_w*right_dot]
  nominal: {b: 1}
  gain: k_b
task: 0.5 * norm(rho * e1 - R.T @ p)**2
"""


def test_a_robot_driving_along_its_body_y_axis():
    # forward is the body y axis and the left wheel comes first: the virtual inputs are the
    # body velocity components at the echelon pivots (b, c), the circle is to the body's right
    red = reduction(SIDEWAYS)
    shape = red.shape
    assert list(shape.virtual_twists) == ["b", "c"]
    assert shape.virtual_twists["b"] == (0, 1, 0) and shape.virtual_twists["c"] == (0, 0, 1)
    rho_w, w = sp.Symbol("rho_w", real=True), sp.Symbol("w", real=True)
    left, right = sp.symbols("left_dot right_dot", real=True)
    assert sp.simplify(shape.virtual_inputs["c"] - rho_w * (right - left) / (2 * w)) == 0
    bs = shape.backstepping
    assert bs.certified
    stable = [e for e in bs.equilibria if e["stability"] == "stable"]
    assert [e["point"] for e in stable] == [[1.0, 0.0]] and stable[0]["nu"] == [1.0, 1.0]
    assert all(e[0] < 0 for e in stable[0]["eigenvalues"])
