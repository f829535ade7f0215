"""Design options added for the campaign (issues 4-6): the nested saturation of demands
(``demand_limits``), the EKF's integrator, parameters the EKF estimates (``ekf_estimate``),
and a study's variant design. Each is checked against an independent computation."""
import functools

import numpy as np
import pytest
import sympy as sp
import yaml
from scipy.integrate import solve_ivp

import lie_reduce
from lie_reduce.codegen.functions import CasadiController, controller_functions
from lie_reduce.design.observers import ExtendedKalmanFilter
from lie_reduce.design.reference import ReferenceController
from lie_reduce.errors import SpecError

SPEC = "derivations/needle_planar.yaml"


def _variant(**design):
    doc = yaml.safe_load(open(SPEC).read())
    doc["design"] = {**doc["design"], **design}
    return yaml.safe_dump(doc, sort_keys=False)


@functools.cache
def planar():
    return lie_reduce.design(SPEC, regions=False)


@functools.cache
def estimating():
    return lie_reduce.design(_variant(ekf_estimate=["kappa"]), regions=False)


def test_nested_saturation_is_minus_k_s_inside_every_limit():
    ref = ReferenceController(planar())
    rng = np.random.default_rng(3)
    inside = 0
    for _ in range(400):
        s = rng.normal(size=3) * [0.05, 0.002, 1e-5]
        demands = _demands(ref, s)
        if all(lo < d < hi for d, (lo, hi) in demands):
            inside += 1
            assert ref.nu(s) == pytest.approx(float(-ref.Kd @ s), rel=1e-12, abs=1e-15)
    assert inside > 100


def _demands(ref, s):
    """Each demand d_{j+1} = -(k_1 s_1 + ... + k_j s_j) / k_{j+1} (unsaturated) and its range."""
    K = ref.Kd
    return [(-(K[:j] @ s[:j]) / K[j], ref.demand_range(j, s)) for j in range(1, len(K))]


def test_nested_saturation_limits_the_demanded_pitch():
    ref = ReferenceController(planar())
    limit = np.sin(np.radians(5))
    assert ref.demand_range(1, np.zeros(3)) == pytest.approx((-limit, limit))
    # far from the plane and at rest: the linear law would demand a steep pitch
    s = np.array([-3.0, 0.0, 0.0])
    assert -(ref.Kd[0] * s[0]) / ref.Kd[1] > 1.5 * limit
    # with the pitch at the limit the demand on s3 is zero: nu = -k3 (s3 - 0) - ... = 0
    s = np.array([-3.0, limit, 0.0])
    assert ref.nu(s) == pytest.approx(0.0, abs=1e-15)
    # the generated step saturates the same way
    f = controller_functions(planar())
    c = CasadiController(f)
    for x0 in (-3.0, -0.2, 2.5):
        m, st = ref.init(x0), c.init(x0)
        for y in (x0, x0 + 0.1, x0 - 0.3):
            m, u, _ = ref.step(m, y)
            st, u2, _ = c.step(st, y)
            assert abs(u - u2) < 1e-12


def test_demand_limits_must_match_the_state():
    with pytest.raises(SpecError, match=r"design.demand_limits: has 2 entries"):
        lie_reduce.design(_variant(demand_limits=[None, 0.1]), regions=False)
    with pytest.raises(SpecError, match=r"demand_limits.*positive"):
        lie_reduce.design(_variant(demand_limits=[None, -0.1, None]), regions=False)


@pytest.mark.parametrize("integrator, order", [("euler", 1), ("midpoint", 2), ("rk4", 4)])
def test_ekf_integrators_have_their_order(integrator, order):
    """One-step error against solve_ivp shrinks as substeps**-order on the needle's model."""
    x, b, c, k = sp.symbols("x beta gamma kappa", real=True)
    f = (sp.sin(b), k * sp.sin(c), -k * sp.cos(c) * sp.tan(b))
    q0, u, kappa = np.array([0.3, 0.4, 0.9]), 0.3, 0.05

    def rhs(t, q):
        return [np.sin(q[1]), kappa * np.sin(q[2]), u - kappa * np.cos(q[2]) * np.tan(q[1])]
    exact = solve_ivp(rhs, (0, 1), q0, rtol=1e-13, atol=1e-13).y[:, -1]
    errors = []
    for n in (2, 4, 8):
        ekf = ExtendedKalmanFilter((x, b, c), f, (0, 0, 1), x, {k: kappa}, 1.0,
                                   measurement_variance=1.0, process_covariance=np.zeros((3, 3)),
                                   initial_covariance=np.eye(3), substeps=n,
                                   integrator=integrator)
        errors.append(np.max(np.abs(np.asarray(ekf.step_function(q0, u)).ravel() - exact)))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > order - 0.3), rates


def test_unknown_integrator_is_a_spec_error():
    with pytest.raises(SpecError, match=r"design.ekf_integrator: unknown integrator 'rk3'"):
        lie_reduce.design(_variant(ekf_integrator="rk3"), regions=False)


def test_estimated_parameter_is_a_state_of_the_ekf_and_the_generated_step():
    d = estimating()
    ref = ReferenceController(d)
    assert [str(t) for t in ref.estimated] == ["kappa"]
    memory = ref.init(0.5)
    assert memory.estimate.shape == (4,) and memory.estimate[3] == pytest.approx(1 / 122)
    # no uncertain: block: 10 % of the nominal value as the initial spread
    assert np.sqrt(ref.ekf.initial_covariance[3, 3]) == pytest.approx(0.1 / 122)
    f = controller_functions(d)
    assert f.state_layout[3] == "q_hat[kappa]" and f.n_state == 4 + 10 + 1
    c = CasadiController(f)
    st = c.init(0.5)
    rng = np.random.default_rng(2)
    for _ in range(60):
        y = rng.uniform(-2, 2)
        memory, u, _ = ref.step(memory, y)
        st, u2, _ = c.step(st, y)
        assert abs(u - u2) < 1e-12
    assert np.max(np.abs(st - f.memory_to_state(memory))) < 1e-12


def test_estimated_parameter_takes_its_spread_from_the_uncertain_interval():
    doc = yaml.safe_load(open("derivations/needle_robust.yaml").read())
    doc["design"]["ekf_estimate"] = ["kappa"]
    ref = ReferenceController(lie_reduce.design(yaml.safe_dump(doc), regions=False))
    assert np.sqrt(ref.ekf.initial_covariance[3, 3]) == pytest.approx(0.4 / 122 / np.sqrt(12))


def test_ekf_estimate_names_a_parameter():
    with pytest.raises(SpecError, match=r"design.ekf_estimate: 'curvature' is not a parameter"):
        lie_reduce.design(_variant(ekf_estimate=["curvature"]), regions=False)
    with pytest.raises(SpecError, match=r"design.ekf_initial_std: has 2 entries"):
        lie_reduce.design(_variant(ekf_initial_std=[3, 0.1]), regions=False)


def test_a_study_runs_its_variant_design():
    from lie_reduce.studies import simulate
    r = simulate(SPEC, "grid_thesis_observer", runs=4, backend="python").to_json()
    assert r["observer"] == "luenberger" and r["runs"] == 4
    assert simulate(SPEC, "grid", runs=4, backend="python").to_json()["observer"] == "ekf"
