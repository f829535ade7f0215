"""``lie_reduce.reduce`` against the thesis's Chapter 5 (and Chapter 3 for the planar needle).

Each bundled spec is reduced once (module cache). The tool's base coordinates r are compared with
the thesis's coordinates (called t here) through the projections: the table ``THESIS`` states,
for each spec, which thesis coordinate each r_i is (``match``: r_i = sign * t_j), that statement is
checked on G (symbolically, through a rational parametrisation of the rotations, and at random
elements), and then the reduced fields, controllers, Lyapunov rates and reconstruction equations
are compared symbolically after substituting t = t(r).

Below: the CLI's JSON document, the shared contract checker, the degenerate cases of the issue
(constant task, trivial H, projections from the spec), and regression tests for bugs found.
"""
from __future__ import annotations

import functools
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import lie_reduce
from lie_reduce.__main__ import main
from lie_reduce.errors import SpecError

ROOT = Path(__file__).resolve().parent.parent
DERIV = ROOT / "derivations"
SPECS = ROOT / "tests" / "specs"
THESIS_SPECS = ["cart_line", "cart_circle", "needle_plane_parallel", "needle_sphere",
                "needle_planar"]
WITH_CONTROLLER = ["cart_line", "cart_circle", "needle_plane_parallel", "needle_sphere"]


@functools.cache
def reduced(name: str):
    return lie_reduce.reduce(str(DERIV / f"{name}.yaml"))


def sym(name: str) -> sp.Symbol:
    return sp.Symbol(name, real=True)


K = sym("k")
t1, t2, t3, t4 = (sym(f"t{i}") for i in range(1, 5))        # the thesis's base coordinates


def G_(name):
    """Group symbols and parameter symbols of a spec, by name."""
    red = reduced(name)
    g = red.spec.group.symbolic_element("sympy")[1]
    return {**g, **red.spec.parameter_symbols()}


# ----------------------------------------------------------------------------- the thesis
def _thesis():
    """Projection, reduced fields, controller, rate and reconstruction of the thesis, in t."""
    line = G_("cart_line")
    circ = G_("cart_circle")
    plane = G_("needle_plane_parallel")
    sph = G_("needle_sphere")
    plan = G_("needle_planar")
    kappa_p, kappa_s = plane["kappa"], sph["kappa"]
    rho_c, rho_s = circ["rho"], sph["rho"]
    varrho = 1 / kappa_s                                       # the needle's circle radius
    d = sp.sqrt(rho_s**2 - varrho**2)
    return {
        # 5.3.1: pi = (R^T e1, e2^T p), (5.7), (5.8), (5.9)
        "cart_line": dict(
            pi=[line["R11"], line["R12"], line["p2"]], match=[(0, 1), (1, 1), (2, 1)],
            f0=[0, 0, -t2], f={"w": [t2, -t1, 0]},
            u={"w": K * t2 - t3}, gain_scale=1, rate=-K * t2**2,
            phi_B=1 - t1 + t3**2 / 2, phi_scale=1,
            rec_basis=[[1, 0, 0]], rec_drift=[t1], rec_inputs={"w": [0]},
            equilibria=[((1, 0, 0), "stable"), ((-1, 0, 0), "saddle")]),
        # 5.3.2: pi = R^T p, (5.10), (5.11), (5.12)
        "cart_circle": dict(
            pi=[circ["R11"] * circ["p1"] + circ["R21"] * circ["p2"],
                circ["R12"] * circ["p1"] + circ["R22"] * circ["p2"]], match=[(0, 1), (1, 1)],
            f0=[1, 0], f={"w": [t2, -t1]},
            u={"w": -(1 + t1 * K) / rho_c}, gain_scale=rho_c**2, rate=-K * t1**2,
            phi_B=t1**2 / 2 + (t2 - rho_c)**2 / 2, phi_scale=1,
            rec_basis=[[0, 0, 1]], rec_drift=[0], rec_inputs={"w": [1]},
            equilibria=[((0, rho_c), "stable")]),
        # 5.4.1: pi = R^T e1, (5.13), (5.15); the other equilibrium is unstable
        "needle_plane_parallel": dict(
            pi=[plane["R11"], plane["R12"], plane["R13"]], match=[(0, 1), (1, 1), (2, 1)],
            f0=[0, kappa_p * t3, -kappa_p * t2], f={"w": [t2, -t1, 0]},
            u={"w": K * t2}, gain_scale=1, rate=-K * t2**2, phi_B=1 - t1, phi_scale=1,
            equilibria=[((1, 0, 0), "stable"), ((-1, 0, 0), "unstable")]),
        # 5.4.2: pi = R^T p, (5.16), (5.17), (5.18). The thesis prints (5.18) as
        # -k(d r2 + rho r1) but its own rate, omega (d r2 + varrho r1), has varrho = 1/kappa,
        # the circle radius (a typo in the thesis); the law below is the one its proof needs.
        "needle_sphere": dict(
            pi=[sum(sph[f"R{i}{j}"] * sph[f"p{i}"] for i in (1, 2, 3)) for j in (1, 2, 3)],
            match=[(0, 1), (1, 1), (2, 1)],
            f0=[0, kappa_s * t3, 1 - kappa_s * t2], f={"w": [t2, -t1, 0]},
            u={"w": -K * (d * t2 + varrho * t1)}, gain_scale=2,
            rate=-K * (d * t2 + varrho * t1)**2,
            phi_B=(t1 + d)**2 / 2 + (t2 - varrho)**2 / 2 + t3**2 / 2, phi_scale=2,
            rec_basis=[[0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]],
            rec_drift=[kappa_s, 0, 0], rec_inputs={"w": [0, 0, 1]},
            equilibria=[((-d, varrho, 0), "stable")]),
        # Chapter 3: pi = (R^T e1, e1^T p) (3.2 and 5.4.1)
        "needle_planar": dict(
            pi=[plan["R11"], plan["R12"], plan["R13"], plan["p1"]],
            match=[(0, 1), (1, 1), (2, 1), (3, 1)],
            f0=[0, plan["kappa"] * t3, -plan["kappa"] * t2, t3], f={"w": [t2, -t1, 0, 0]}),
    }


@pytest.fixture(scope="module")
def thesis():
    return _thesis()


TS = (t1, t2, t3, t4)


def to_thesis(name, thesis):
    """t_j in terms of the tool's r: r_i = s t_j  =>  t_j = s r_i."""
    r = reduced(name).base.coordinates
    return {TS[j]: s * r[i] for i, (j, s) in enumerate(thesis[name]["match"])}


_QA, _QB, _QC, _QD, _TH = sp.symbols("qa qb qc qd th", real=True)


def vanishes_on_group(expr, group) -> bool:
    """expr(R, p) == 0 on all of G: substitute a rational parametrisation of the rotations
    (quaternions for SO(3), the half-angle tangent for SO(2)) and expand the numerator."""
    names = group.symbolic_element("sympy")[1]
    if group.space_dim == 3:
        a, b, c, e = _QA, _QB, _QC, _QD
        n = a * a + b * b + c * c + e * e
        R = sp.Matrix([[a * a + b * b - c * c - e * e, 2 * (b * c - a * e), 2 * (b * e + a * c)],
                       [2 * (b * c + a * e), a * a - b * b + c * c - e * e, 2 * (c * e - a * b)],
                       [2 * (b * e - a * c), 2 * (c * e + a * b), a * a - b * b - c * c + e * e]])
        R = R / n
    else:
        q = 1 + _TH**2
        R = sp.Matrix([[(1 - _TH**2) / q, -2 * _TH / q], [2 * _TH / q, (1 - _TH**2) / q]])
    m = group.space_dim
    sub = {names[f"R{i + 1}{j + 1}"]: R[i, j] for i in range(m) for j in range(m)}
    return sp.expand(sp.numer(sp.together(sp.sympify(expr).xreplace(sub)))) == 0


def equal_on_B(a, b, red) -> bool:
    """a == b on B: exactly, or modulo the constraints of B (the tool's normal form), and then
    also numerically at points pi(g) of B (an independent check of the reduction modulo)."""
    diff = sp.sympify(a) - sp.sympify(b)
    if sp.expand(diff) == 0:
        return True
    if not red.base.vanishes(diff):
        return False
    from lie_reduce.bridge import numeric_function
    symbols = list(red.spec.group.symbolic_element("sympy")[1].values())
    values = {s: sp.Float(v) for s, v in red.spec.parameter_values().items()}
    values.setdefault(K, sp.Float(1))
    f = numeric_function([diff.xreplace(dict(zip(red.base.coordinates, red.base.projection)))],
                         symbols, values)
    rng = np.random.default_rng(0)
    G = red.spec.group
    n = G.space_dim
    for _ in range(10):
        g = G.sample(rng)
        flat = [g[i, j] for i in range(n) for j in range(n)]
        flat += [g[i, n] for i in range(n)] if G.has_translation else []
        if abs(float(f(*flat)[0])) > 1e-9:
            return False
    return True


# ----------------------------------------------------------------------------- dimensions
@pytest.mark.parametrize("name, dim_h, dim_b", [
    ("cart_line", 1, 2), ("cart_circle", 1, 2), ("needle_plane_parallel", 4, 2),
    ("needle_sphere", 3, 3), ("needle_planar", 3, 3)])
def test_dimensions(name, dim_h, dim_b):
    red = reduced(name)
    assert red.subgroup.dim == dim_h == len(red.subgroup.basis)
    assert red.base.dim == dim_b == red.spec.group.tangent_dim - dim_h
    assert red.subgroup.verified == "symbolic"


@pytest.mark.parametrize("name, words", [
    ("cart_line", ["translations", "x axis"]),
    ("cart_circle", ["rotations"]),
    ("needle_plane_parallel", ["rotations about the world x axis", "all translations"]),
    ("needle_sphere", ["all rotations"]),
    ("needle_planar", ["rotations about the world x axis", "y-z plane"])])
def test_subgroup_description(name, words):
    description = reduced(name).subgroup.description
    assert all(w in description for w in words), description


@pytest.mark.parametrize("name, algebra", [
    ("cart_line", [[1, 0, 0]]),                                 # translations along x
    ("cart_circle", [[0, 0, 1]]),                               # rotations about the origin
    ("needle_plane_parallel", [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],
                               [0, 0, 0, 1, 0, 0]]),
    ("needle_sphere", [[0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]),
    ("needle_planar", [[0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0]])])
def test_subgroup_algebra_is_the_thesis_one(name, algebra):
    basis = sp.Matrix.hstack(*reduced(name).subgroup.basis)
    expected = sp.Matrix(algebra).T
    assert basis.rank() == expected.rank() == sp.Matrix.hstack(basis, expected).rank()


# ----------------------------------------------------------------------------- projection
@pytest.mark.parametrize("name", THESIS_SPECS)
def test_projection_is_the_thesis_one_up_to_the_stated_matching(name, thesis):
    red = reduced(name)
    T = thesis[name]
    assert red.base.source == "derived"
    assert len(red.base.projection) == len(T["match"])
    for e, (j, s) in zip(red.base.projection, T["match"]):
        assert vanishes_on_group(e - s * T["pi"][j], red.spec.group), (e, T["pi"][j])


@pytest.mark.parametrize("name, constraints", [
    ("cart_line", [t1**2 + t2**2 - 1]), ("cart_circle", []),
    ("needle_plane_parallel", [t1**2 + t2**2 + t3**2 - 1]), ("needle_sphere", []),
    ("needle_planar", [t1**2 + t2**2 + t3**2 - 1])])
def test_constraints_of_the_base(name, constraints, thesis):
    red = reduced(name)
    sub = to_thesis(name, thesis)
    assert len(red.base.constraints) == len(constraints)
    ideal = [c.xreplace(sub) for c in constraints]
    for c in red.base.constraints:   # each relation is a multiple of the thesis's (here: one each)
        assert any(sp.simplify(c / e).is_number for e in ideal), c


# ----------------------------------------------------------------------------- reduced fields
@pytest.mark.parametrize("name", THESIS_SPECS)
def test_reduced_fields_are_the_thesis_ones(name, thesis):
    """(5.7), (5.10), (5.13), (5.16), and the r-form of (3.4): r_i' = s t_j'(t(r))."""
    red = reduced(name)
    T = thesis[name]
    sub = to_thesis(name, thesis)
    fields = [("drift", red.reduced.drift, T["f0"])]
    assert set(red.reduced.inputs) == set(T["f"])
    fields += [(n, red.reduced.inputs[n], T["f"][n]) for n in T["f"]]
    for label, tool, expected in fields:
        for i, (j, s) in enumerate(T["match"]):
            want = s * sp.sympify(expected[j]).xreplace(sub)
            assert equal_on_B(tool[i], want, red), (name, label, i, tool[i], want)
        for e in tool:   # fields on B: functions of r and the parameters only
            assert sp.sympify(e).free_symbols <= set(red.base.coordinates) | set(
                red.spec.parameter_symbols().values())


@pytest.mark.parametrize("name", ["cart_line", "cart_circle", "needle_sphere"])
def test_reconstruction_is_the_thesis_one(name, thesis):
    """(5.8) x' = r1, (5.11) theta' = omega, (5.17) R^-1 R' = kappa e1^ + e3^ omega."""
    red = reduced(name)
    T = thesis[name]
    sub = to_thesis(name, thesis)
    assert red.section is not None and red.section.verified and red.section.is_global
    rec = red.reconstruction
    assert rec is not None and rec.verified
    tool_basis = sp.Matrix.hstack(*red.subgroup.basis)
    thesis_basis = sp.Matrix(T["rec_basis"]).T
    assert tool_basis == thesis_basis, "the comparison below assumes the thesis's basis"
    for tool, want in [(rec.drift, T["rec_drift"])] + [
            (rec.inputs[n], T["rec_inputs"][n]) for n in T["rec_inputs"]]:
        for a, b in zip(tool, want, strict=True):
            assert equal_on_B(a, sp.sympify(b).xreplace(sub), red)


@pytest.mark.parametrize("name, element", [
    ("cart_line", [[t1, t2, 0], [-t2, t1, t3], [0, 0, 1]]),        # 5.3.1
    ("cart_circle", [[1, 0, t1], [0, 1, t2], [0, 0, 1]]),          # 5.3.2
    ("needle_sphere", [[1, 0, 0, t1], [0, 1, 0, t2], [0, 0, 1, t3], [0, 0, 0, 1]])])  # 5.4.2
def test_global_sections_are_the_thesis_ones(name, element, thesis):
    red = reduced(name)
    sub = to_thesis(name, thesis)
    assert red.section.is_global
    assert sp.Matrix(red.section.element) == sp.Matrix(element).xreplace(sub)


def test_plane_parallel_section_is_singular_only_at_minus_e1(thesis):
    """5.4.1: the half turn about the bisector of e1 and r, singular at r = (-1, 0, 0)."""
    red = reduced("needle_plane_parallel")
    sec = red.section
    assert sec.verified and not sec.is_global
    r1, r2, r3 = red.base.coordinates
    assert len(sec.singular) == 1 and sp.expand(sec.singular[0] - (r1 + 1)) == 0
    # s(r) = (exp(pi varpi^), 0) with varpi = (e1 + r)/|e1 + r|: 2 varpi varpi^T - I
    w = sp.Matrix([1 + r1, r2, r3])
    R = 2 * w * w.T / (w.T * w)[0] - sp.eye(3)
    for a, b in zip(sp.Matrix(sec.element)[:3, :3], R):
        assert equal_on_B(a, b, red)


# ----------------------------------------------------------------------------- chart (3.4)
def test_planar_needle_chart_system_is_3_4():
    red = reduced("needle_planar")
    ch = red.chart
    assert ch is not None
    beta, gamma = sym("beta"), sym("gamma")
    kappa = red.spec.parameter_symbols()["kappa"]
    assert tuple(ch.coordinates) == ("x", "y", "z", "alpha", "beta", "gamma")
    assert tuple(ch.reduced_coordinates) == ("x", "beta", "gamma")
    want = [sp.sin(beta), kappa * sp.sin(gamma), -kappa * sp.cos(gamma) * sp.tan(beta)]
    for a, b in zip(ch.drift, want, strict=True):
        assert sp.simplify(sp.sympify(a) - b) == 0
    assert set(ch.inputs) == {"w"}
    assert [sp.sympify(e) for e in ch.inputs["w"]] == [0, 0, 1]
    assert len(ch.singular_set) == 1 and sp.simplify(sp.sympify(ch.singular_set[0])
                                                      - sp.cos(beta)) == 0


def test_planar_needle_chart_system_agrees_with_the_reduced_system():
    """r = pi(g(q)) = (first row of Rx(alpha) Ry(beta) Rz(gamma), x): the chain rule maps the
    chart system (3.4) onto the tool's reduced fields in r."""
    red = reduced("needle_planar")
    x, beta, gamma = sym("x"), sym("beta"), sym("gamma")
    q = [x, beta, gamma]
    r_of_q = sp.Matrix([sp.cos(beta) * sp.cos(gamma), -sp.cos(beta) * sp.sin(gamma),
                        sp.sin(beta), x])
    J = r_of_q.jacobian(q)
    on_chart = dict(zip(red.base.coordinates, r_of_q))
    for tool_r, chart_q in [(red.reduced.drift, red.chart.drift),
                            (red.reduced.inputs["w"], red.chart.inputs["w"])]:
        lhs = J * sp.Matrix([sp.sympify(e) for e in chart_q])
        rhs = sp.Matrix([sp.sympify(e).xreplace(on_chart) for e in tool_r])
        assert all(sp.simplify(a - b) == 0 for a, b in zip(lhs, rhs))


# ----------------------------------------------------------------------------- controllers
def _affine_in_gain(expr):
    expr = sp.sympify(expr)
    assert sp.simplify(sp.diff(expr, K, 2)) == 0, f"{expr} is not affine in k"
    return expr.xreplace({K: 0}), sp.diff(expr, K)


@pytest.mark.parametrize("name", WITH_CONTROLLER)
def test_controller_is_the_thesis_one_up_to_the_gain_scale(name, thesis):
    """(5.9), (5.12), (5.15), (5.18): u_tool(k) = u_thesis(c k) with c > 0 the stated constant
    (1 for the line and the plane; rho^2 for the circle, whose thesis law carries k/rho; 2 for
    the sphere, whose spec has no 1/2 in phi, so phi_B and its rate are twice the thesis's)."""
    red = reduced(name)
    T = thesis[name]
    sub = to_thesis(name, thesis)
    ctrl = red.controller
    assert ctrl is not None and ctrl.gain == K
    assert set(ctrl.inputs) == set(T["u"])
    c = sp.sympify(T["gain_scale"])
    for n, law in T["u"].items():
        a0, a1 = _affine_in_gain(ctrl.inputs[n])
        b0, b1 = _affine_in_gain(law.xreplace(sub))
        assert equal_on_B(a0, b0, red), (n, a0, b0)
        assert equal_on_B(a1, c * b1, red), (n, a1, c * b1)
    assert float(c.xreplace(red.spec.parameter_values(exact=True))) > 0
    # the Lyapunov function is the thesis's reduced task (times phi_scale) ...
    scale = T["phi_scale"]
    assert equal_on_B(ctrl.lyapunov, scale * T["phi_B"].xreplace(sub), red)
    assert equal_on_B(red.task_reduced, scale * T["phi_B"].xreplace(sub), red)
    # ... and its rate the thesis's, with the thesis's gain c k
    assert ctrl.certified
    assert equal_on_B(ctrl.lyapunov_rate,
                      scale * T["rate"].xreplace(sub).xreplace({K: c * K}), red)


@pytest.mark.parametrize("name", WITH_CONTROLLER)
def test_lyapunov_function_is_the_reduced_task(name):
    red = reduced(name)
    assert red.controller.lyapunov == red.task_reduced
    # phi_B(pi(g)) == phi(g) on G
    back = sp.sympify(red.task_reduced).xreplace(dict(zip(red.base.coordinates,
                                                          red.base.projection)))
    assert vanishes_on_group(back - red.spec.task_sympy(), red.spec.group)


@pytest.mark.parametrize("name", WITH_CONTROLLER)
def test_lyapunov_rate_is_nonpositive(name):
    """Symbolically -k sum of squares (so <= 0 for k > 0), and numerically at points of B."""
    red = reduced(name)
    rate = sp.sympify(red.controller.lyapunov_rate)
    q = -rate / K                  # a sum of positive multiples of even powers
    assert K not in q.free_symbols
    for term in sp.Add.make_args(q):
        coeff, rest = term.as_coeff_Mul()
        assert coeff > 0, term
        for f in sp.Mul.make_args(rest):
            assert f.is_Pow and f.exp.is_even, (term, f)
    from lie_reduce.bridge import numeric_function
    values = {s: sp.Float(v) for s, v in red.spec.parameter_values().items()}
    f = numeric_function([rate], list(red.base.coordinates), values)
    rng = np.random.default_rng(1)
    for r in rng.normal(0, 2, (50, len(red.base.coordinates))):
        assert float(f(*r)[0]) <= 0


def _eq_points(red):
    return {tuple(float(x) for x in e.point): e.stability for e in red.controller.equilibria}


def _same_points(got: dict, want: dict, tol=1e-9) -> bool:
    if len(got) != len(want):
        return False
    for p, kind in want.items():
        hits = [k for q, k in got.items() if np.allclose(q, p, atol=tol, rtol=tol)]
        if hits != [kind]:
            return False
    return True


@pytest.mark.parametrize("name", WITH_CONTROLLER)
def test_equilibria_and_their_stability(name, thesis):
    """5.3.1: (1, 0, 0) stable, (-1, 0, 0) saddle; 5.3.2: (0, rho) stable (global);
    5.4.1: (1, 0, 0) stable, (-1, 0, 0) unstable; 5.4.2: (-d, 1/kappa, 0) stable."""
    red = reduced(name)
    values = red.spec.parameter_values(exact=True)
    want = {tuple(float(sp.sympify(x).xreplace(values)) for x in point): kind
            for point, kind in thesis[name]["equilibria"]}
    match = thesis[name]["match"]                      # in the tool's coordinates
    want = {tuple(s * p[j] for j, s in match): kind for p, kind in want.items()}
    assert _same_points(_eq_points(red), want), (_eq_points(red), want)


def test_cart_line_equilibria():
    """5.3.1: r = (1, 0, 0) is stable and r = (-1, 0, 0) a saddle."""
    assert _same_points(_eq_points(reduced("cart_line")), {(1.0, 0.0, 0.0): "stable",
                                                           (-1.0, 0.0, 0.0): "saddle"})
    red = reduced("cart_line")
    for e in red.controller.equilibria:
        re = np.real(np.array(e.eigenvalues, dtype=complex))
        assert len(re) == red.base.dim
        if e.stability == "stable":
            assert np.all(re < 0)
        else:
            assert np.any(re > 0) and np.any(re < 0)


# ----------------------------------------------------------------------------- CLI JSON
def _allowed(red):
    spec = red.spec
    group = list(spec.group.symbolic_element("sympy")[1])
    params = list(spec.parameter_symbols()) + ["k"]
    coords = [str(r) for r in red.base.coordinates]
    inputs = list(red.reduced.inputs)
    chart = list(red.chart.coordinates) if red.chart else []
    return group, params, coords, inputs, chart


def _parse(text, allowed):
    """sympify with exactly the allowed names (as real symbols); anything else is an error."""
    if isinstance(text, (int, float)):
        return sp.sympify(text)
    names = set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", text))
    funcs = {"sin", "cos", "tan", "sqrt", "exp", "log", "atan2", "Abs", "pi", "sec", "csc",
             "cot", "asin", "acos", "atan", "sign", "Rational"}
    assert names - funcs <= set(allowed), (text, names - funcs - set(allowed))
    expr = sp.sympify(text, locals={n: sym(n) for n in allowed})
    assert {str(s) for s in expr.free_symbols} <= set(allowed)
    return expr


@pytest.mark.parametrize("name", THESIS_SPECS)
def test_cli_json_parses_with_the_allowed_names(name, capsys):
    code = main(["reduce", f"derivations/{name}.yaml", "--json"])
    out = capsys.readouterr().out
    assert code == 0
    J = json.loads(out)
    red = reduced(name)
    group, params, coords, inputs, chart = _allowed(red)
    assert J["name"] == name and J["group"] == red.spec.group.name
    assert J["subgroup"]["dim"] == red.subgroup.dim
    assert J["base"]["dim"] == red.base.dim
    assert J["base"]["coordinates"] == coords == [f"r{i}" for i in range(1, len(coords) + 1)]
    on_group, on_base = group + params, coords + params
    for text, e in zip(J["base"]["projection"], red.base.projection, strict=True):
        assert sp.expand(_parse(text, on_group) - e) == 0
    for text, e in zip(J["base"]["constraints"], red.base.constraints, strict=True):
        assert sp.expand(_parse(text, on_base) - e) == 0
    for basis, b in zip(J["subgroup"]["basis"], red.subgroup.basis, strict=True):
        assert [_parse(x, params) for x in basis] == list(b)
    for text, e in zip(J["reduced"]["drift"], red.reduced.drift, strict=True):
        assert sp.simplify(_parse(text, on_base) - e) == 0
    assert set(J["reduced"]["inputs"]) == set(inputs) <= set(red.spec.inputs)
    for n in inputs:
        for text, e in zip(J["reduced"]["inputs"][n], red.reduced.inputs[n], strict=True):
            assert sp.simplify(_parse(text, on_base) - e) == 0
    assert sp.simplify(_parse(J["task_reduced"], on_base) - red.task_reduced) == 0
    if red.controller is not None and name != "needle_planar":
        C = J["controller"]
        for n, text in C["inputs"].items():
            assert sp.simplify(_parse(text, on_base) - red.controller.inputs[n]) == 0
        assert sp.simplify(_parse(C["lyapunov_rate"], on_base)
                           - red.controller.lyapunov_rate) == 0
        assert [e["stability"] for e in C["equilibria"]] == [
            e.stability for e in red.controller.equilibria]
        assert all(e["stability"] in ("stable", "unstable", "saddle") for e in C["equilibria"])
    if red.section is not None:
        for row in J["base"]["section"]["element"]:
            for text in row:
                _parse(text, on_base)
    if red.reconstruction is not None:
        for text in J["reconstruction"]["drift"]:
            _parse(text, on_base)
    if red.chart is not None:
        ch = J["chart"]
        assert ch["coordinates"] == chart
        assert ch["reduced_coordinates"] == list(red.chart.reduced_coordinates)
        for text in ch["reduced"]["drift"] + [x for col in ch["reduced"]["inputs"].values()
                                               for x in col]:
            _parse(text, chart + params)
        for text in ch["singular_set"]:
            _parse(text, chart + params)
    else:
        assert "chart" not in J


def test_cli_latex_and_text(capsys):
    assert main(["reduce", "derivations/cart_line.yaml", "--latex"]) == 0
    latex = capsys.readouterr().out
    assert "\\" in latex and "r_{3}" in latex
    assert main(["reduce", "derivations/cart_line.yaml"]) == 0
    text = capsys.readouterr().out
    assert "translations along the world x axis" in text and "k*r2 - r3" in text


def test_cli_error_is_one_line(capsys, tmp_path):
    spec = tmp_path / "constant.yaml"
    spec.write_text("name: c\ngroup: SE2\nsystem:\n  inputs:\n    w: [0, 0, 1]\ntask: 1\n")
    assert main(["reduce", str(spec), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert len(captured.err.strip().splitlines()) == 1 and "constant" in captured.err


CONTRACT = ROOT.parent / "shared" / "contract" / "check.py"


@pytest.mark.parametrize("name", WITH_CONTROLLER + ["needle_planar"])
def test_shared_contract_check(name):
    if not CONTRACT.exists():   # the workplace lays shared/ beside the checkout, also in CI
        pytest.skip(f"no contract checker at {CONTRACT}")
    env = {**os.environ,
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    out = subprocess.run([sys.executable, str(CONTRACT), "reduce",
                          f"derivations/{name}.yaml"], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "contract: ok" in out.stdout


# ----------------------------------------------------------------------------- degenerate cases
CART = (DERIV / "cart_line.yaml").read_text()


def _spec(group, task, inputs="    w: [0, 0, 1]\n", drift="[1, 0, 0]"):
    return (f"name: degenerate\ngroup: {group}\nsystem:\n  drift: {drift}\n  inputs:\n"
            f"{inputs}task: {task}\n")


@pytest.mark.parametrize("group, task", [
    ("SE2", "1"), ("SE2", "R[0, 0]**2 + R[1, 0]**2"),
    ("SE2", "2 * (R[0, 0] * R[1, 1] - R[0, 1] * R[1, 0])"),        # 2 det R
    ("SE3", "norm(R @ e3)**2 + 3")])
def test_constant_task_is_an_error(group, task):
    drift = "[1, 0, 0]" if group == "SE2" else "[1, 0, 0, 0, 0, 0]"
    inputs = "    w: [0, 0, 1]\n" if group == "SE2" else "    w: [0, 0, 0, 0, 0, 1]\n"
    with pytest.raises(SpecError, match="constant"):
        lie_reduce.reduce(_spec(group, task, inputs, drift))


def test_trivial_subgroup_is_reported_and_still_reduced():
    """phi = |p|^2 + 1 - R11 on SE(2) breaks every symmetry: B = G, r = (R11, R12, p1, p2)."""
    red = lie_reduce.reduce(_spec("SE2", "p[0]**2 + p[1]**2 + (1 - R[0, 0])"))
    assert red.subgroup.dim == 0 and red.subgroup.basis == ()
    assert "trivial" in red.subgroup.description
    assert any("trivial" in n for n in red.notes)
    assert red.base.dim == 3
    s = red.spec.group.symbolic_element("sympy")[1]
    # the projection covers SE(2): R11, R12 (the heading) and p
    assert [vanishes_on_group(a - b, red.spec.group) for a, b in zip(
        red.base.projection, [s["R11"], s["R12"], s["p1"], s["p2"]])] == [True] * 4
    r1, r2, r3, r4 = red.base.coordinates
    assert [sp.expand(e) for e in red.reduced.drift] == [0, 0, r1, -r2]       # p' = R e1
    assert [sp.expand(e) for e in red.reduced.inputs["w"]] == [r2, -r1, 0, 0]
    assert sp.expand(red.task_reduced - (r3**2 + r4**2 + 1 - r1)) == 0
    # no controller here (the drift's rate is not in the inputs' span): said in the notes
    assert red.controller is None and any("controller" in n for n in red.notes)
    # and how to get one
    assert any("no controller" in n and "name an 'output:'" in n for n in red.notes)


def _with_projection(*items):
    return CART + "projection:\n" + "".join(f"  - {i}\n" for i in items)


def test_projection_not_invariant_is_an_error():
    with pytest.raises(SpecError, match="not invariant"):
        lie_reduce.reduce(_with_projection("R[0, 0]", "R[0, 1]", "p[0]"))


@pytest.mark.parametrize("block", [
    "projection:\n  - p[1]\n",                        # misses the heading
    "projection:\n  - R[0, 0]\n",                     # misses the offset
    "projection: R.T @ e1\n",                          # one vector expression, rank 1
])
def test_projection_of_wrong_rank_is_an_error(block):
    with pytest.raises(SpecError, match="rank"):
        lie_reduce.reduce(CART + block)


def test_good_projection_from_the_spec_is_used():
    """(R21, R11, -p2): H-invariant and of rank 2; the fields follow it."""
    red = lie_reduce.reduce(_with_projection("R[1, 0]", "R[0, 0]", "-p[1]"))
    assert red.base.source == "spec"
    s = red.spec.group.symbolic_element("sympy")[1]
    assert list(red.base.projection) == [s["R21"], s["R11"], -s["p2"]]
    r1, r2, r3 = red.base.coordinates
    assert [sp.expand(e) for e in red.reduced.drift] == [0, 0, -r1]           # -p2' = -R21
    assert [sp.expand(e) for e in red.reduced.inputs["w"]] == [r2, -r1, 0]
    assert sp.expand(red.task_reduced - (1 - r2 + r3**2 / 2)) == 0
    assert red.controller is not None and red.controller.certified
    # the thesis's law (5.9) in these coordinates: t = (r2, -r1, -r3)
    assert sp.expand(red.controller.inputs["w"] - (K * (-r1) - (-r3))) == 0
    pts = {tuple(round(float(x), 9) for x in e.point): e.stability
           for e in red.controller.equilibria}
    assert pts == {(0.0, 1.0, 0.0): "stable", (0.0, -1.0, 0.0): "saddle"}


def test_spec_projection_equal_to_derived_gives_the_same_reduction():
    red = lie_reduce.reduce(_with_projection("R[0, 0]", "R[0, 1]", "p[1]"))
    ref = reduced("cart_line")
    assert red.base.source == "spec"
    assert red.base.projection == ref.base.projection
    assert red.reduced == ref.reduced
    assert red.controller.inputs == ref.controller.inputs


def test_reduction_is_frozen_and_json_round_trips():
    red = reduced("cart_line")
    with pytest.raises(Exception):
        red.task_reduced = 0
    doc = red.to_json()
    assert json.loads(json.dumps(doc)) == doc


def test_accepts_path_yaml_text_and_taskspec():
    path = DERIV / "cart_circle.yaml"
    a = lie_reduce.reduce(path)
    b = lie_reduce.reduce(path.read_text())
    c = lie_reduce.reduce(lie_reduce.load_spec(path))
    assert a.reduced == b.reduced == c.reduced
    assert a.controller.inputs == b.controller.inputs == c.controller.inputs


# ----------------------------------------------------------------------------- bugs found
def test_offset_rotation_is_described_about_its_centre():
    red = lie_reduce.reduce(SPECS / "se2_circle_offset.yaml")
    eta = np.array([float(x) for x in red.subgroup.basis[0]])
    from lie_reduce.groups import SE2
    h = SE2.exp(0.8 * eta)
    assert np.allclose(h @ [2, -1, 1], [2, -1, 1])          # H fixes the centre (2, -1) ...
    assert "(2, -1)" in red.subgroup.description             # ... and should say so


CIRCLE_PARAMS = """\
name: circle_about_a_parameter_point
group: SE2
parameters:
  rho: 1.5
  cx: 2
  cy: -1
  k: 1
system:
  drift: [1, 0, 0]
  inputs:
    w: [0, 0, 1]
task: 0.5 * norm(rho * e2 - R.T @ (p - (cx * e1 + cy * e2)))**2
"""
SLOPE = (SPECS / "se2_line_slope.yaml").read_text()
SLOPE_ZERO = SLOPE.replace("m: 0.75 ", "m: 0    ")

@pytest.mark.parametrize("text", [CIRCLE_PARAMS, SLOPE], ids=["circle_centre", "line_slope"])
def test_subgroup_depending_on_bare_parameters(text):
    red = lie_reduce.reduce(text)
    assert (red.subgroup.dim, red.base.dim) == (1, 2)
    assert red.controller is not None and red.controller.certified


def test_line_slope_zero_is_the_cart_line_shifted():
    """m = 0: the line y = b, the thesis's 5.3.1 shifted; the result must hold at m = 0."""
    red = lie_reduce.reduce(SLOPE_ZERO)
    values = red.spec.parameter_values(exact=True)
    fields = [red.reduced.drift] + list(red.reduced.inputs.values())
    assert all(sp.sympify(e).xreplace(values).is_finite is not False
               and not sp.sympify(e).xreplace(values).has(sp.zoo, sp.nan)
               for f in fields for e in f)
    kinds = sorted(e.stability for e in red.controller.equilibria)
    assert kinds == ["saddle", "stable"]
    stable = next(e for e in red.controller.equilibria if e.stability == "stable")
    phi_B = sp.sympify(red.task_reduced).xreplace(values)
    assert abs(float(phi_B.xreplace(dict(zip(red.base.coordinates, stable.exact))))) < 1e-12


def test_circle_about_a_parameter_point_gets_a_minimal_projection():
    from lie_reduce.reduction.base_space import base_space
    from lie_reduce.reduction.section import build_section
    from lie_reduce.reduction.subgroup import task_subgroup
    spec = lie_reduce.load_spec(CIRCLE_PARAMS)
    H = task_subgroup(spec.task_sympy(), spec.group)
    B = base_space(spec.group, H, tuple(spec.parameter_symbols().values()))
    assert len(B.projection) == 2 and B.constraints == ()
    section = build_section(spec.group, H, B)
    assert section is not None and section.is_global


def test_section_with_parameter_denominator_is_global():
    from lie_reduce.reduction.base_space import base_space
    from lie_reduce.reduction.section import build_section
    from lie_reduce.reduction.subgroup import task_subgroup
    spec = lie_reduce.load_spec(SLOPE)
    H = task_subgroup(spec.task_sympy(), spec.group)
    B = base_space(spec.group, H, tuple(spec.parameter_symbols().values()))
    section = build_section(spec.group, H, B)
    assert section is not None and section.verified
    assert section.is_global, section.singular


SO3_TRACE = """\
name: so3_trace
group: SO3
system:
  inputs:
    wx: [1, 0, 0]
    wy: [0, 1, 0]
    wz: [0, 0, 1]
task: 3 - R[0, 0] - R[1, 1] - R[2, 2]
"""


@functools.cache
def so3_trace():
    """Reduced once for the two tests below (about 40 s each time)."""
    return lie_reduce.reduce(SO3_TRACE)


def test_fully_actuated_so3_finds_the_identity():
    red = so3_trace()
    assert red.controller is not None and red.controller.certified
    points = {tuple(round(float(x), 9) for x in e.point): e.stability
              for e in red.controller.equilibria}
    assert points.get((1.0, 0.0, 0.0, 0.0, 1.0, 0.0)) == "stable"


def test_trivial_subgroup_on_so3_gets_a_global_section():
    """No symmetry: R is read off two rows and completed by their cross product."""
    red = so3_trace()
    assert red.subgroup.dim == 0 and red.section is not None
    assert red.section.verified and red.section.is_global
    R = sp.Matrix(red.section.element)
    assert all(red.base.vanishes(x) for x in R.T * R - sp.eye(3))
