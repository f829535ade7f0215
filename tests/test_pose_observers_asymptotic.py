"""The coupled asymptotic 6-DOF observer (thesis 4.3) and its generated C, issue 7.

One design of ``derivations/needle_observer.yaml`` is built for the whole module (the
observer is memoised by path). The immersion is checked against the exact SE(3) motion by
finite differences, the thesis's (4.13) against the derived rates, the closed loop against
the issue's targets, and the generated C against the Python reference in the loop.
"""
import numpy as np
import pytest
import sympy as sp

import lie_reduce
from c_helpers import assert_compiles_strictly
from lie_reduce.errors import SpecError
from lie_reduce.studies import asymptotic as study
from lie_reduce.observers.coupled import CoupledObserver, coupled_observer
from lie_reduce.observers.immersion import ImmersionError, derive_immersion
from lie_reduce.observers.options import read_observer_options
from lie_reduce.observers.system import SampledSystem

SPEC = "derivations/needle_observer.yaml"


@pytest.fixture(scope="module")
def obs():
    return coupled_observer(SPEC)


@pytest.fixture(scope="module")
def spec():
    return lie_reduce.load_spec(SPEC)


def _numeric(obs, exprs, args):
    from lie_reduce.bridge import numeric_function
    return numeric_function(list(exprs), list(args), obs.design.values)


def test_immersion_rates_match_the_exact_motion(obs, spec):
    """d phi(h)/dl of the true needle (SE(3) exponential, central differences) = A(r, u) hbar + b."""
    im = obs.immersion
    system = SampledSystem.from_spec(spec, step=1e-4)
    chart = study.ChartInverse(obs)
    q = spec.chart.symbols()
    phi = _numeric(obs, im.immersion, [q[i] for i in obs.h_index])
    rates = _numeric(obs, list(im.A * sp.Matrix(im.symbols) + im.b),
                     [*obs.state_symbols, *im.symbols, *im.inputs])
    gen = np.random.default_rng(5)
    for _ in range(5):
        q0 = gen.uniform(-1, 1, 6) * [3, 20, 20, 3, 0.6, 2]
        u = gen.uniform(-0.3, 0.3)
        g0 = obs.chart_pose_np(*q0)
        G = np.eye(4)
        G[:3, :3], G[:3, 3] = g0[:9].reshape(3, 3), g0[9:]
        ends = []
        for sign in (-1, 1):
            Ue = system.increment([u]) if sign > 0 else np.linalg.inv(system.increment([u]))
            g = G @ Ue
            qe = chart(np.concatenate([g[:3, :3].ravel(), g[:3, 3]]), q0)
            ends.append(phi(*qe[obs.h_index]))
        fd = (ends[1] - ends[0]) / (2 * system.step)
        hbar = phi(*q0[obs.h_index])
        model = rates(*q0[obs.r_index], *hbar, u)
        assert np.allclose(fd, model, atol=1e-7), (fd, model)


def test_fiber_prediction_uses_the_ekfs_integrator(obs):
    """design.ekf_integrator steps the fiber model too (it was RK4 whatever the spec said)."""
    text = open(SPEC).read().replace("  ekf_substeps: 1 ",
                                     "  ekf_integrator: euler\n  ekf_substeps: 1 ")
    euler = CoupledObserver(lie_reduce.parse_spec(text))
    assert (euler.integrator, euler.planar.ekf.integrator) == ("euler", "euler")
    assert obs.integrator == "rk4"
    im = obs.immersion
    rates = _numeric(obs, list(im.A * sp.Matrix(im.symbols) + im.b),
                     [*obs.state_symbols, *im.symbols, *im.inputs])
    r, hbar, u = np.array([1.0, 0.2, 0.7]), np.array([0.9, 0.4, 2.0, -1.0]), 0.1
    step = hbar + obs.step_size * np.asarray(rates(*r, *hbar, u), dtype=float).ravel()
    by_euler = np.asarray(euler.predict_function(r, hbar, u), dtype=float).ravel()
    by_rk4 = np.asarray(obs.predict_function(r, hbar, u), dtype=float).ravel()
    assert np.allclose(by_euler, step, rtol=0, atol=1e-12)
    assert np.max(np.abs(by_rk4 - step)) > 1e-6


def test_4_13_scales_rows_not_columns(obs):
    """The derived A(r) is T A_h (thesis (4.8), T of (4.13)); A_h T, as printed, is not."""
    im = obs.immersion
    x, b, c = obs.state_symbols
    kappa = sp.Symbol("kappa", real=True)
    A_h = sp.Matrix([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, -kappa], [0, 0, kappa, 0]])
    T = sp.diag(sp.cos(b), sp.cos(b), sp.cos(c) / sp.cos(b), sp.cos(c) / sp.cos(b))
    # thesis order (y, z, -sin a, cos a) from ours (y, z, cos a, sin a)
    M = sp.Matrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, -1], [0, 0, 1, 0]])
    A_thesis_order = M * im.A * M.inv()
    assert sp.simplify(A_thesis_order - T * A_h) == sp.zeros(4, 4)
    assert sp.simplify(A_thesis_order - A_h * T) != sp.zeros(4, 4)
    # at the plane T = I and the fiber model is the LTI (4.8)
    assert sp.simplify(A_thesis_order.subs({b: 0, c: 0}) - A_h) == sp.zeros(4, 4)


def test_no_noise_all_six_errors_below_1e_6_within_2_over_kappa(obs, spec):
    result = study.run_asymptotic(spec, "figure4_3", spec.blocks["study"]["figure4_3"],
                                  runs=None, seed=0, progress=None, save=None)
    doc = result.to_json()
    kappa = float(obs.design.values[sp.Symbol("kappa", real=True)])
    assert doc["length_mm"] == pytest.approx(round(2 / kappa))
    assert np.all(np.abs(doc["initial_error"]) > 1e-3)     # it starts from real errors
    assert all(s is not None and s <= 2 / kappa for s in doc["settle_mm"]), doc["settle_mm"]
    assert doc["all_below_tolerance_at_end"]


def test_with_noise_errors_stay_bounded_over_ten_seeds(obs, spec):
    # the spec's study over 3/(2 kappa) instead of 2/kappa (test time); the CLI runs it all
    entry = {**spec.blocks["study"]["figure4_4"], "length": "3/(2*kappa)", "window": "1/(2*kappa)"}
    result = study.run_asymptotic(spec, "figure4_4", entry, runs=None, seed=0, progress=None,
                                  save=None)
    doc = result.to_json()
    assert doc["seeds"] == 10 and doc["noise_mm"] == 1 and doc["bounded"]
    ss = dict(zip(doc["coordinates"], doc["steady_state"]["max_abs"]))
    # positions within the +-1 mm noise, the angles within a few degrees (roll: tens)
    assert max(ss["x"], ss["y"], ss["z"]) < 1.0
    assert max(ss["alpha"], ss["beta"]) < np.radians(10) and ss["gamma"] < np.radians(60)
    assert all(s > 0 for s in doc["steady_state"]["std"])   # the spread is reported


def test_generated_observer_controller_matches_python_in_the_loop(obs, spec, tmp_path):
    from lie_reduce.codegen.observer import codegen_observer, load_observer
    result = codegen_observer(spec, tmp_path / "src", observer=obs)
    assert_compiles_strictly(result.out_dir, tmp_path)
    header = result.files["header"].read_text()
    assert ("void needle_observer_estimate(const double state[NEEDLE_OBSERVER_N_STATE], "
            "double pose[12]);") in header
    assert "#define NEEDLE_OBSERVER_N_MEAS 3" in header
    c = load_observer(result, tmp_path / "build")
    # the loop: the C and the reference each close their own loop on the same noise
    entry = {"start": [-3, 0, 0, 10, 2, 15], "seed_offset": [1, 2, -2], "length": 80,
             "noise": 1}
    start, offset, length, noise, _s, _w, angular = study._settings(spec, "t", entry, obs)
    system = SampledSystem.from_spec(spec)
    chart = study.ChartInverse(obs)
    from lie_reduce.bridge import numeric_function
    meas = numeric_function(list(obs.immersion.measurement), list(spec.chart.symbols()),
                            obs.design.values)

    def measure(q):
        return np.asarray(meas(*q), dtype=float)
    g0 = obs.chart_pose_np(*start)
    _t, poses_c, u_c, _, fc = study.closed_loop(c, system, chart, g0, start, offset, length,
                                                noise, 4, 0, measure)
    _t, _x, u_p, est_p, fp = study.closed_loop(obs, system, chart, g0, start, offset, length,
                                               noise, 4, 0, measure, obs.coordinates)
    poses_p = np.array([obs.chart_pose_np(*q) for q in est_p])
    assert fc == fp == 0
    assert np.max(np.abs(u_c - u_p)) < 1e-12
    assert np.max(np.abs(poses_c - poses_p)) < 1e-12 * max(1.0, np.abs(poses_p).max())
    # a NaN measurement: code 1 and nothing changed, in both
    state = c.init([-3.0, 0.0, 0.0])
    same, _u, code = c.step(state, [np.nan, 0.0, 0.0])
    assert code == 1 and np.array_equal(same, state)
    m = obs.init([-3.0, 0.0, 0.0])
    m2, _u, code = obs.step(m, [0.0, np.inf, 0.0])
    assert code == 1 and m2 is m
    # the .casadi serialisation holds the estimate too, the same function as the C's
    import casadi
    estimate = casadi.Function.load(str(result.files["casadi_estimate"]))
    state, _u, _code = c.step(c.init([-2.0, 1.0, 0.5]), [-2.1, 1.2, 1.4])
    assert np.max(np.abs(np.asarray(estimate(state)).ravel() - c.estimate(state))) < 1e-12
    # the studies' shared library: compiled once per spec file, the same step as this one
    from lie_reduce.codegen.observer import compiled_observer
    shared = compiled_observer(obs)
    assert compiled_observer(obs) is shared
    s1, u1, k1 = shared.step(c.init([-2.0, 1.0, 0.5]), [-2.1, 1.2, 1.4])
    s2, u2, k2 = c.step(c.init([-2.0, 1.0, 0.5]), [-2.1, 1.2, 1.4])
    assert k1 == k2 == 0 and np.array_equal(s1, s2) and np.array_equal(u1, u2)


@pytest.mark.parametrize("reduced", ["ekf", "luenberger"])
def test_state_layout_and_reference_memory_agree(obs, reduced):
    from lie_reduce.codegen.observer import memory_to_state, observer_functions
    from lie_reduce.observers.coupled import CoupledObserver
    obs = CoupledObserver(obs.spec, obs.design, reduced=reduced)
    f = observer_functions(obs)
    assert f.observer == f"coupled_{reduced}"
    m = obs.init([-2.5, 1.0, 3.0])
    state = np.asarray(f.init([-2.5, 1.0, 3.0]), dtype=float).ravel()
    assert np.allclose(state, memory_to_state(f, m), atol=1e-15)
    for y in ([-2.4, 0.8, 4.1], [-2.3, 0.5, 5.0]):
        m, u, _ = obs.step(m, y)
        state, u_c = (np.asarray(v, dtype=float).ravel() for v in f.step(state, y))
        assert np.allclose(state, memory_to_state(f, m), atol=1e-12)
        assert abs(float(u_c[0]) - u) < 1e-12
    pose = np.asarray(f.estimate(state), dtype=float).ravel()
    assert np.allclose(pose, obs.pose(m), atol=1e-12)
    R = pose[:9].reshape(3, 3)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)      # a rotation, even mid-transient
    assert len(f.state_layout) == f.n_state


def test_observer_block_errors_name_the_field(spec, obs):
    text = open(SPEC).read()
    bad = lie_reduce.parse_spec(text.replace("  fiber_poles:", "  fiber_pole:"))
    with pytest.raises(SpecError, match="observer.fiber_pole.*unknown field"):
        read_observer_options(bad)
    bad = lie_reduce.parse_spec(text.replace("-15*kappa]", "15*kappa]"))
    with pytest.raises(SpecError, match="negative and distinct"):
        read_observer_options(bad)
    bad = lie_reduce.parse_spec(text.replace("measurement: p ", 'measurement: ["p[0]", "p[1]*p[2]"] '))
    with pytest.raises(ImmersionError, match="measurement entry 1"):
        derive_immersion(bad, obs.design.reduction, read_observer_options(bad).measurement)
    bad = lie_reduce.parse_spec(text.replace("measurement: p ", 'measurement: ["p[0]"] '))
    with pytest.raises(ImmersionError, match="no measured entry depends on the fiber"):
        derive_immersion(bad, obs.design.reduction, read_observer_options(bad).measurement)
    nochart = lie_reduce.parse_spec(text.replace("chart: zyx_fixed", ""))
    with pytest.raises(ImmersionError, match="needs a chart"):
        derive_immersion(nochart)
