"""The simulated hardware (issue 6): tracker noise, rotary stage rate limit and torsional lag.

Each component is checked against an independent computation (statistics of the draws,
scipy's solve_ivp on the lag and on the needle's matrix ODE with the lagging spin), and the C
loop against the Python loop with every component switched on.
"""
import functools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lie_reduce.errors import SpecError
from lie_reduce.groups import SE3
from lie_reduce.design import cached
from lie_reduce.studies import get_study, simulate
from lie_reduce.simulation import native, plant, reference, rng
from lie_reduce.simulation.hardware import Hardware, RotaryStage, Tracker, read_hardware
from lie_reduce.studies.campaign_studies import expand

KAPPA = 1 / 122


@functools.cache
def planar():
    return cached("derivations/needle_planar.yaml")


@functools.cache
def campaign_lib():
    return native.build(planar())


def test_gaussian_noise_is_the_same_in_c_and_python_and_normal():
    lib = campaign_lib()
    for seed, run in [(0, 0), (9, 4321), (-1, 2 ** 41)]:
        py = rng.gaussian_noise(seed, run, 40, 0.7)
        c = np.array([lib.gaussian(seed, run, k, 0.7) for k in range(40)])
        assert np.array_equal(py, c)
    draws = np.concatenate([rng.gaussian_noise(4, r, 200) for r in range(100)])
    assert abs(draws.mean()) < 0.02 and abs(draws.std() - 1) < 0.02
    # a normal's fourth moment is 3; a uniform's would be 1.8
    assert abs(np.mean(draws ** 4) - 3) < 0.15
    assert np.all(np.isfinite(draws))


def test_rate_limit_clips_the_spin_and_passes_smaller_rates():
    stage = RotaryStage(rate_limit=0.2)
    assert stage.advance((0.0, 0.0), 0.5, 1.0)[0] == [(1.0, 0.2)]
    assert stage.advance((0.0, 0.0), -0.5, 1.0)[0] == [(1.0, -0.2)]
    assert stage.advance((0.0, 0.0), 0.1, 1.0)[0] == [(1.0, 0.1)]
    assert math.isnan(stage.advance((0.0, 0.0), math.nan, 1.0)[0][0][1])


@pytest.mark.parametrize("tau", [0.5, 3.0])
def test_torsional_lag_matches_the_first_order_ode(tau):
    """The tip angle after a few samples of varying command, against solve_ivp."""
    stage = RotaryStage(torsion_lag=tau, substeps=5)
    commands = [0.3, 0.3, -0.1, 0.0, 0.2, -0.4]
    state, tips = (0.0, 0.0), []
    for u in commands:
        _pieces, state = stage.advance(state, u, 1.0)
        tips.append(state[1])

    def rhs(t, y):
        base, tip = y
        return [commands[min(int(t), len(commands) - 1)], (base - tip) / tau]
    t_eval = np.arange(1, len(commands) + 1, dtype=float)
    sol = solve_ivp(rhs, (0, len(commands)), [0.0, 0.0], t_eval=t_eval, max_step=0.01,
                    rtol=1e-11, atol=1e-12)
    assert np.max(np.abs(np.array(tips) - sol.y[1])) < 1e-7
    # the pieces' spins integrate to the tip's turn
    pieces, (_b, tip) = stage.advance((0.0, 0.0), 0.25, 1.0)
    assert math.isclose(sum(h * w for h, w in pieces), tip, rel_tol=1e-12)
    assert 0 < tip < 0.25


def _needle_with_lag_ode(g0, commands, tau):
    """g' = g hat([0, 0, 1, kappa, 0, (base - tip) / tau]), base' = u, tip' = (base - tip)/tau."""
    def rhs(t, y):
        g = y[:16].reshape(4, 4)
        base, tip = y[16], y[17]
        w = (base - tip) / tau
        dg = g @ SE3.hat(np.array([0, 0, 1, KAPPA, 0, w]))
        return np.concatenate([dg.ravel(), [commands[min(int(t), len(commands) - 1)], w]])
    y0 = np.concatenate([g0.ravel(), [0.0, 0.0]])
    sol = solve_ivp(rhs, (0, len(commands)), y0, method="DOP853", rtol=1e-12, atol=1e-12,
                    max_step=0.05)
    return sol.y[:16, -1].reshape(4, 4)


def test_needle_with_torsional_lag_converges_to_the_ode_as_substeps_grow():
    g0 = plant.start_pose(-2.0, np.radians(4), np.radians(20))
    commands = [0.4, 0.4, 0.4, -0.3, -0.3, 0.1, 0.0, 0.5]
    expected = _needle_with_lag_ode(g0, commands, 2.0)
    errors = []
    for n in (2, 8, 32):
        stage, state, g = RotaryStage(torsion_lag=2.0, substeps=n), (0.0, 0.0), g0
        for u in commands:
            pieces, state = stage.advance(state, u, 1.0)
            for h, w in pieces:
                g = plant.step(g, w, KAPPA, h)
        errors.append(np.max(np.abs(g - expected)))
    assert errors[0] > errors[1] > errors[2]
    assert errors[1] < 1e-4 and errors[2] < 1e-5
    # without the lag the tip would be elsewhere: the check can tell the two apart
    g = g0
    for u in commands:
        g = plant.step(g, u, KAPPA)
    assert np.max(np.abs(g - expected)) > 100 * errors[1]


def test_c_and_python_loops_agree_with_every_hardware_component_on():
    hw = Hardware(Tracker(noise=0.8, distribution="gaussian"),
                  RotaryStage(rate_limit=0.15, torsion_lag=2.5, substeps=4))
    design, lib = planar(), campaign_lib()
    from lie_reduce.design.reference import ReferenceController
    table = expand(get_study("grid"), KAPPA)
    rows = table.take(np.array([3, 410, 8888]))
    x_c, flags_c, xt_c, ut_c = lib.run(rows, 11, 120, hw, 2, trajectories=True)
    x_py, flags_py, xt_py, ut_py = reference.run(ReferenceController(design), rows, 11, 120, hw)
    assert np.max(np.abs(xt_c - xt_py)) < 1e-9 and np.max(np.abs(ut_c - ut_py)) < 1e-9
    assert np.array_equal(flags_c, flags_py)
    # the hardware really acted: the same runs without it differ
    x_plain = lib.run(rows, 11, 120, Hardware(), 2)[0]
    assert np.max(np.abs(x_plain - x_c)) > 1e-3


def test_read_hardware_layers_the_study_over_the_spec():
    hw = read_hardware({"tracker": {"distribution": "gaussian"},
                        "rotary_stage": {"torsion_lag": 2}},
                       {"rotary_stage": {"rate_limit": ".inf", "torsion_lag": 4}}, noise=0.5)
    assert hw.tracker == Tracker(0.5, "gaussian")
    assert hw.rotary_stage == RotaryStage(math.inf, 4.0, 8)
    assert hw.to_json()["rotary_stage"]["rate_limit"] is None


@pytest.mark.parametrize("block, match", [
    ({"camera": {}}, r"unknown component 'camera'"),
    ({"tracker": {"distribution": "laplace"}}, r"tracker.distribution: 'laplace'"),
    ({"tracker": {"sigma": 1}}, r"unknown field 'sigma'"),
    ({"rotary_stage": {"rate_limit": 0}}, r"rate_limit: must be positive"),
    ({"rotary_stage": {"torsion_lag": "slow"}}, r"torsion_lag: expected a number"),
    ({"rotary_stage": {"substeps": 2.5}}, r"substeps: expected a whole number"),
])
def test_bad_hardware_is_a_clear_error(block, match):
    with pytest.raises(ValueError, match=match):
        read_hardware(block)


def test_simulate_reports_a_bad_hardware_block_as_a_spec_error(tmp_path):
    text = open("derivations/needle_planar.yaml").read()
    path = tmp_path / "bad.yaml"
    text = text.replace("  rotary_stage: {}", "  rotary_stage: {torsion_lag: -1}")
    assert "torsion_lag: -1" in text
    path.write_text(text)
    with pytest.raises(SpecError, match=r"bad.yaml: hardware.rotary_stage.torsion_lag"):
        simulate(str(path), "grid", runs=2)


def test_a_study_with_a_sluggish_stage_runs_and_reports_its_hardware():
    r = simulate(planar(), "sluggish", runs=20, seed=1).to_json()
    assert r["hardware"]["rotary_stage"]["torsion_lag"] > 0
    assert r["runs"] == 20 and r["nonfinite"] == 0
