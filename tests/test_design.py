"""The design stage on the thesis's planar needle (Chapter 3) and on bad design specs."""
import functools

import numpy as np
import pytest
import sympy as sp

import lie_reduce
from lie_reduce.__main__ import main
from lie_reduce.design.roa import ClosedLoop

x, beta, gamma, kappa, w = sp.symbols("x beta gamma kappa w", real=True)
KAPPA = 1 / 122


@functools.cache
def planar():
    return lie_reduce.design("derivations/needle_planar.yaml")


def same(a, b):
    return sp.simplify(sp.sympify(a) - sp.sympify(b)) == 0


def test_relative_degree_and_coordinates_are_3_5():
    fl = planar().linearization
    assert fl.state == (x, beta, gamma)
    assert fl.relative_degree == 3
    expected = (x, sp.sin(beta), kappa * sp.cos(beta) * sp.sin(gamma))
    assert all(same(s, e) for s, e in zip(fl.coordinates, expected))


def test_input_transform_is_3_6():
    a, b = planar().linearization.nu_terms
    assert same(a, -kappa ** 2 * sp.sin(beta))
    assert same(b, kappa * sp.cos(beta) * sp.cos(gamma))


def test_singular_set_is_cos_beta_cos_gamma():
    singular = planar().linearization.singular_set
    assert same(sp.Mul(*singular) ** 2, (sp.cos(beta) * sp.cos(gamma)) ** 2)


def test_linear_model_is_3_7():
    fl = planar().linearization
    assert fl.A == sp.Matrix([[0, 1, 0], [0, 0, 1], [0, 0, 0]])
    assert fl.B == sp.Matrix([0, 0, 1]) and fl.C == sp.Matrix([[1, 0, 0]])
    assert fl.controllable and fl.observable


def test_inverse_map_inverts_s_numerically():
    from lie_reduce.bridge import numeric_function
    fl = planar().linearization
    values = {kappa: KAPPA}
    s_of_q = numeric_function(list(fl.coordinates), fl.state, values)
    q_of_s = numeric_function(list(fl.inverse), fl.s_symbols, values)
    rng = np.random.default_rng(0)
    for _ in range(50):
        q = rng.uniform([-5, -1.2, -1.2], [5, 1.2, 1.2])
        assert np.allclose(q_of_s(*s_of_q(*q)), q, atol=1e-9)


def test_lie_derivatives_chain_numerically():
    """ds/dl along the reduced system equals A s + B nu, by finite differences of (3.4)."""
    from lie_reduce.bridge import numeric_function
    d = planar()
    fl, chart = d.linearization, d.reduction.chart
    values = {kappa: KAPPA}
    f = numeric_function(list(chart.drift), fl.state, values)
    g = numeric_function(list(chart.inputs["w"]), fl.state, values)
    s_of_q = numeric_function(list(fl.coordinates), fl.state, values)
    ab = numeric_function(list(fl.nu_terms), fl.state, values)
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, u, h = rng.uniform(-1, 1, 3), rng.uniform(-0.3, 0.3), 1e-6
        dq = f(*q) + g(*q) * u
        ds = (s_of_q(*(q + h * dq)) - s_of_q(*(q - h * dq))) / (2 * h)
        s = s_of_q(*q)
        a, b = ab(*q)
        expected = np.array([s[1], s[2], a + b * u])
        assert np.allclose(ds, expected, rtol=1e-6, atol=1e-10)


def test_gains_place_the_requested_poles():
    d = planar()
    A, B = np.array(d.linearization.A, dtype=float), np.array(d.linearization.B, dtype=float)
    poles = np.sort(np.linalg.eigvals(A - B @ d.K).real)
    # the spec's poles, read independently of the design's options
    import yaml
    text = yaml.safe_load(open("derivations/needle_planar.yaml").read())["design"]["poles"]
    wanted = [float(sp.sympify(p).subs(sp.Symbol("kappa"), KAPPA)) for p in text]
    assert np.allclose(poles, np.sort(wanted), rtol=1e-6)
    Ad = np.array(d.discrete["Ad"])
    Bd = np.array(d.discrete["Bd"])
    assert np.all(np.abs(np.linalg.eigvals(Ad - Bd @ np.array(d.discrete["K"]))) < 1)


def test_d_is_derived_from_the_singular_set():
    """The ball ||s|| <= 2d must avoid cos(gamma) = 0, where |s3| = kappa cos(beta): so
    2d <= min(1, kappa). (The thesis writes min(1, 1/kappa); the verified bound is kappa.)"""
    region = planar().region
    assert region.d_bound == pytest.approx(min(1, KAPPA) / 2, rel=1e-6)
    assert region.d < region.d_bound
    assert region.b > region.a * np.linalg.eigvalsh(
        planar().K.T @ np.array([[0], [0], [1.0]]).T @ region.P @ region.P
        @ np.array([[0], [0], [1.0]]) @ planar().K).max()


def test_certificate_inside_the_empirical_region():
    d = planar()
    assert d.certificate_consistent
    for name, bound in d.region.bounds.items():
        assert 0 < bound <= d.empirical[name]


def test_closed_loop_from_inside_the_certified_set_converges():
    d = planar()
    fl, region = d.linearization, d.region
    loop = ClosedLoop(fl, (d.reduction.chart.drift, d.reduction.chart.inputs["w"]), d.K, d.L,
                      d.values)
    rng = np.random.default_rng(2)
    started = 0
    while started < 8:
        q0 = rng.uniform(-1, 1, 3) * np.array(list(region.bounds.values()))
        s0 = loop.s_of_q(*q0)
        e0 = s0 - loop.seeded(q0)
        V = region.a * s0 @ region.P @ s0 + region.b * e0 @ region.R @ e0
        if V > region.c:
            continue
        started += 1
        assert loop.final_s(q0, horizon=300.0) <= 1e-3 * np.linalg.norm(s0) + 1e-12


def test_design_cli_json(capsys, monkeypatch):
    # the CLI layer over the design planar() already made (the whole command, design
    # included, runs in a fresh process in test_shared_contract_check_design)
    calls = []

    def designed(spec, regions=True):
        calls.append((spec, regions))
        return planar()
    monkeypatch.setattr(lie_reduce, "design", designed)
    assert main(["design", "derivations/needle_planar.yaml", "--json"]) == 0
    import json
    doc = json.loads(capsys.readouterr().out)
    assert calls == [("derivations/needle_planar.yaml", True)]
    assert doc == json.loads(json.dumps(planar().to_json()))
    assert doc["feedback_linearization"]["relative_degree"] == 3
    assert doc["region_of_attraction"]["consistent"] is True


@pytest.mark.parametrize("patch, match", [
    ({"output": None}, "needs one 'output:'"),
    ({"design": "  poles: [-1, -2]\n"}, "has 2 poles"),
    ({"design": "  pols: [-1, -2, -3]\n"}, "unknown field 'pols'"),
    ({"design": "  poles: [-1, 2, -3]\n"}, "must be negative"),
    ({"design": "  observer: magic\n"}, "unknown observer"),
])
def test_bad_design_specs(tmp_path, patch, match, capsys):
    text = open("derivations/needle_planar.yaml").read()
    head, _design = text.split("design:\n")
    if patch.get("output", 1) is None:
        head = head.replace("output: p[0]", "")
        body = _design
    else:
        body = patch["design"]
    bad = tmp_path / "bad.yaml"
    bad.write_text(head + "design:\n" + body)
    assert main(["design", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err


@functools.cache
def robust():
    # the tests below read the robust form and the Routh analysis only; the regions of
    # attraction (most of design's cost) are checked on the planar needle above
    return lie_reduce.design("derivations/needle_robust.yaml", regions=False)


def test_robust_coordinates_are_3_10_and_3_11():
    form = robust().robust
    expected = (x, sp.sin(beta), sp.cos(beta) * sp.sin(gamma))
    assert all(same(s, e) for s, e in zip(form.coordinates, expected))
    assert form.A == sp.Matrix([[0, 1, 0], [0, 0, kappa], [0, -kappa, 0]])
    assert same(form.nu, sp.cos(beta) * sp.cos(gamma) * sp.Symbol("u"))


def test_robust_polynomial_is_3_12():
    form = robust().robust
    lam = form.variable
    K1, K2, K3 = form.gains
    assert sp.expand(form.polynomial - (lam ** 3 + K3 * lam ** 2 + (kappa ** 2 + K2 * kappa) * lam
                                        + K1 * kappa)) == 0


def test_conditions_are_equivalent_to_3_13_for_positive_kappa():
    analysis = robust().routh
    K1, K2, K3 = analysis.form.gains
    rng = np.random.default_rng(3)
    for _ in range(2000):
        k1, k2, k3 = rng.uniform(-2, 2, 3)
        kap = rng.uniform(1e-3, 2)
        values = {K1: k1, K2: k2, K3: k3, kappa: kap}
        ours = all(bool(c.xreplace(values)) for c in analysis.conditions)
        thesis = k1 > 0 and k3 > 0 and k2 > k1 / k3 - kap
        assert ours == thesis


def test_spec_gains_are_certified_and_region_binds_at_the_smallest_kappa():
    """(3.13) is hardest at the smallest kappa: the thesis's 'kappa <- kappa_max' is wrong."""
    from lie_reduce.design.robust_gains import certify
    analysis = robust().routh
    assert analysis.certificate.certified
    K1, K2, K3 = analysis.form.gains
    low, high = analysis.interval
    # satisfies (3.13) at kappa_max but not at kappa_min
    gains = {K1: 1.0, K2: 1.0 - (low + high) / 2, K3: 1.0}
    bounds = (sp.Rational(2, 305), sp.Rational(3, 305))
    cert = certify(analysis.conditions, kappa, bounds, gains)
    assert not cert.certified
    assert low <= cert.failing_value < (low + high) / 2
    assert not analysis.region.contains(gains)


@pytest.mark.parametrize("name", ["needle_planar", "needle_robust"])
def test_shared_contract_check_design(name):
    import os
    import subprocess
    import sys
    from pathlib import Path
    contract = Path.cwd().parent / "shared" / "contract" / "check.py"
    if not contract.exists():   # the workplace lays shared/ beside the checkout, also in CI
        pytest.skip(f"no contract checker at {contract}")
    env = {**os.environ,
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    out = subprocess.run([sys.executable, str(contract), "design", f"derivations/{name}.yaml"],
                         env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and "contract: ok" in out.stdout, out.stdout + out.stderr


LINE = """name: slanted
group: SE2
parameters: {a: 0.5, c: 1}
system: {drift: [1, 0, 0], inputs: {w: [0, 0, 1]}}
chart: planar
output: OUTPUT
task: 0.5 * (sin(a) * p[0] - cos(a) * p[1] + c)**2 + (1 - (cos(a) * e1 + sin(a) * e2).T @ R @ e1)
design: {step: 0.05, poles: POLES, observer: luenberger, observer_poles: OBS, noise: 0.01}
"""


def test_region_is_about_the_task_point_off_the_chart_origin():
    """A line that misses the origin: the loop rests where s(q*) = 0, not at q = 0, and the
    certified bounds are the exact reach of S = {V <= c} from q* in each direction."""
    d = lie_reduce.design(LINE.replace("OUTPUT", "sin(a) * p[0] - cos(a) * p[1] + c")
                          .replace("POLES", "[-1, -2]").replace("OBS", "[-6, -7]"))
    fl, region = d.linearization, d.region
    from lie_reduce.bridge import numeric_function
    s_of_q = numeric_function(list(fl.coordinates), fl.state, d.values)
    q_star = np.array([region.center[str(n)] for n in fl.state])
    assert np.max(np.abs(s_of_q(*q_star))) < 1e-9
    a, c = 0.5, 1.0
    assert np.sin(a) * q_star[0] - np.cos(a) * q_star[1] + c == pytest.approx(0, abs=1e-9)
    assert np.cos(q_star[2] - a) == pytest.approx(1)          # heading along the line

    def V(q):
        s = np.asarray(region.scale) * s_of_q(*q)
        e = s.copy()
        e[0] = 0.0
        return region.a * s @ region.P @ s + region.b * e @ region.R @ e
    for i, name in enumerate(fl.state):
        b = region.bounds[str(name)]
        assert b > 0
        inside = [V(q_star + sign * b * np.eye(3)[i]) for sign in (1, -1)]
        beyond = [V(q_star + sign * 1.001 * b * np.eye(3)[i]) for sign in (1, -1)]
        assert max(inside) <= region.c * (1 + 1e-9) and max(beyond) > region.c


def test_an_output_that_cannot_be_zero_is_a_one_line_design_error(tmp_path, capsys):
    bad = tmp_path / "never_zero.yaml"
    # 2 + cos(theta): relative degree 1 almost everywhere, and never zero
    bad.write_text(LINE.replace("OUTPUT", "2 + R[0, 0]").replace("POLES", "[-1]")
                   .replace("OBS", "[-5]"))
    assert main(["design", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "output" in err and "have no zero" in err


def test_codegen_without_the_inverse_map_is_a_one_line_error(tmp_path, capsys):
    """The line's output has relative degree 2 in 3 chart coordinates: a design and its
    regions exist, but no discrete controller through q(s); said so, nothing written."""
    spec = tmp_path / "line.yaml"
    spec.write_text(LINE.replace("OUTPUT", "sin(a) * p[0] - cos(a) * p[1] + c")
                    .replace("POLES", "[-1, -2]").replace("OBS", "[-6, -7]"))
    out = tmp_path / "gen"
    assert main(["codegen", str(spec), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "needs the inverse map q(s)" in err and "2 < 3" in err
    assert not out.exists()
