"""The bevel flip in the observer-controller (issue 8): verification, memory transform, C = Python,
the closed loop after a flip, and the torsion compensator against the lag ODE."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import lie_reduce
from lie_reduce.errors import SpecError
from lie_reduce.groups import SE3
from lie_reduce.observers.flip import flip_memory, measurement_function, read_flip
from lie_reduce.observers.system import counter_uniform
from lie_reduce.simulation.flip_loop import ReferenceFlipController, insert
from lie_reduce.simulation.hardware import RotaryStage
from lie_reduce.simulation.plant import pose_matrix, start_pose
from lie_reduce.simulation.torsion import TorsionCompensator

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "derivations" / "needle_obstacles.yaml"


@pytest.fixture(scope="module")
def observer():
    from lie_reduce.observers.coupled import coupled_observer
    return coupled_observer(str(SPEC))


@pytest.fixture(scope="module")
def flip(observer):
    return read_flip(observer.spec, observer)


@pytest.fixture(scope="module")
def compiled(observer, tmp_path_factory):
    from lie_reduce.codegen.observer import codegen_observer, load_observer
    out = tmp_path_factory.mktemp("flip_c")
    return load_observer(codegen_observer(observer.spec, out / "src", observer=observer),
                         out / "build")


def _chart_pose(observer, q):
    return pose_matrix(np.asarray(observer.chart_pose_np(*q), dtype=float).ravel())


def test_coordinate_map_is_the_flip_on_fresh_random_points(observer, flip):
    # independent of the fit: the chart element at D q + c equals F g(q) G on new points
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = np.concatenate([rng.uniform(-30, 30, 3), rng.uniform(-3, 3, 1),
                            rng.uniform(-1.4, 1.4, 1), rng.uniform(-3, 3, 1)])
        lhs = flip.world @ _chart_pose(observer, q) @ flip.body
        assert np.max(np.abs(lhs - _chart_pose(observer, flip.coordinates(q)))) < 1e-12
        back = flip.untranslated(q, 1)
        assert np.max(np.abs(np.linalg.inv(flip.world) @ _chart_pose(observer, q)
                             - _chart_pose(observer, back))) < 1e-12
    # the measurement of F g is M times that of g (p -> diag(-1, -1, 1) p for this F)
    h = measurement_function(observer.spec, observer)
    g = SE3.sample(rng)
    assert np.allclose(h(flip.world @ g), flip.measurement_map @ h(g), atol=1e-12)
    assert np.allclose(flip.measurement_map, np.diag([-1.0, -1.0, 1.0]), atol=1e-12)


def _run_memory(observer, steps=6):
    m = observer.init([-3.0, 1.0, 2.0])
    for k in range(steps):
        m, _u, code = observer.step(m, [-3 + 0.4 * k, 1.0 - 0.2 * k, 2.0 + k])
        assert code == 0
    return m


def test_flipped_estimate_is_the_transformed_pose_python_and_c(observer, flip, compiled):
    from lie_reduce.codegen.observer import memory_to_state, observer_functions
    m = _run_memory(observer)
    flipped = flip_memory(observer, flip, m)
    expected = flip.world @ pose_matrix(observer.pose(m)) @ flip.body
    assert np.max(np.abs(pose_matrix(observer.pose(flipped)) - expected)) < 1e-12
    # covariance: J P J^T with J = diag(-1, -1, 1) on (x, beta, gamma): still symmetric PD
    P = flipped.planar.covariance
    assert np.allclose(P, P.T) and np.all(np.linalg.eigvalsh(P) > 0)
    assert np.allclose(P, np.diag([-1, -1, 1.0]) @ m.planar.covariance @ np.diag([-1, -1, 1.0]))
    # the generated C: the same state after the flip, and the same pose
    fn = observer_functions(observer)
    state = compiled.flip(memory_to_state(fn, m))
    assert np.max(np.abs(state - memory_to_state(fn, flipped))) < 1e-12
    assert np.max(np.abs(pose_matrix(compiled.estimate(state)) - expected)) < 1e-12
    # two flips give back the memory (F and G are half turns)
    twice = flip_memory(observer, flip, flipped)
    assert np.max(np.abs(memory_to_state(fn, twice) - memory_to_state(fn, m))) < 1e-12


def _loop(controller, observer, flip, lag, length, flips_at, seed=0, noise=0.5):
    stage = RotaryStage(torsion_lag=lag)
    meas = measurement_function(observer.spec, observer)
    eta = counter_uniform(seed, [3], 3 * (length + 1), noise)[0].reshape(length + 1, 3)
    g0 = start_pose(2.0, math.radians(5), math.radians(20))
    return insert(controller, flip, stage, TorsionCompensator(stage), g0, 1 / 61, length, eta,
                  meas, flips_at=flips_at)


def test_c_and_python_agree_over_a_run_with_flips(observer, flip, compiled):
    ref = ReferenceFlipController(observer, flip)
    for lag in (0.0, 3.0):
        a = _loop(compiled, observer, flip, lag, 120, [30, 70])
        b = _loop(ref, observer, flip, lag, 120, [30, 70])
        assert a.flips == b.flips == [30, 70] and a.codes == b.codes == 0
        assert np.max(np.abs(a.inputs - b.inputs)) < 1e-12
        assert np.max(np.abs(a.estimates - b.estimates)) < 1e-12
        assert np.max(np.abs(a.poses - b.poses)) < 1e-12


def test_closed_loop_after_a_flip_holds_the_plane_with_the_bevel_down(observer, flip, compiled):
    run = _loop(compiled, observer, flip, 0.0, 150, [30], noise=0.5)
    x = run.positions[:, 0]
    R = run.poses[:, :9].reshape(-1, 3, 3)
    gamma = np.arctan2(-R[:, 0, 1], R[:, 0, 0])            # R = Rx Ry Rz: R01 = -cb sg
    tail = slice(90, None)
    assert np.sqrt(np.mean(x[tail] ** 2)) < 0.6             # noise level (+-0.5 mm)
    # the true roll wraps around pi: bevel down (mean of the angle on the circle)
    mean_gamma = np.angle(np.mean(np.exp(1j * gamma[tail])))
    assert abs(abs(mean_gamma) - math.pi) < 0.35
    assert np.all(run.modes[31:] == 1) and np.all(run.modes[:31] == 0)
    # without the flip the same loop keeps the bevel up
    straight = _loop(compiled, observer, flip, 0.0, 150, [], noise=0.5)
    R0 = straight.poses[:, :9].reshape(-1, 3, 3)
    g0 = np.angle(np.mean(np.exp(1j * np.arctan2(-R0[tail, 0, 1], R0[tail, 0, 0]))))
    assert abs(g0) < 0.35


def _write(tmp_path, flip_block: str) -> Path:
    text = SPEC.read_text()
    text = text[:text.index("flip:")] + flip_block
    path = tmp_path / "needle_flip.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("block, match", [
    ("flip: {world: [0, 0, 0, 0, 0, pi]}\n", r"flip\.body.*missing body"),
    ("flip: {world: [0, 0, 0, pi], body: [0, 0, 0, 0, 0, pi]}\n", r"flip\.world.*6 numbers"),
    ("flip: {world: [0, 0, 0, 0, 0, pi], body: [0, 0, 0, 0, 0, pi], axis: 1}\n",
     r"unknown field.*axis"),
    # a half turn about x does not keep the y-z plane's task: rejected on random samples
    ("flip: {world: [0, 0, 0, 0, pi/2, 0], body: [0, 0, 0, 0, 0, pi]}\n",
     r"flip.*task is not invariant"),
    # a shift along y keeps the task, but p -> p + (0, 5, 0) is not linear in p
    ("flip: {world: [0, 5, 0, 0, 0, 0], body: [0, 0, 0, 0, 0, 0]}\n",
     r"flip\.world.*not a fixed linear map"),
])
def test_bad_flip_blocks_give_one_line_errors(observer, tmp_path, block, match):
    spec = lie_reduce.load_spec(_write(tmp_path, block))
    with pytest.raises(SpecError, match=match) as info:
        read_flip(spec, observer)
    assert "\n" not in str(info.value)


# -- the torsion compensator -----------------------------------------------------------------
def _lag_ode(turns, samples, tau, step=1.0):
    """The tip's extra angle under piecewise-constant base angles, by solve_ivp of
    d tip / dl = (base - tip) / tau (independent of the stage's closed form)."""
    base, tip, out = 0.0, 0.0, [0.0]
    for k in range(samples):
        base += turns[k]
        sol = solve_ivp(lambda _l, t: [(base - t[0]) / tau], (0.0, step), [tip],
                        rtol=1e-12, atol=1e-13, method="DOP853")
        tip = float(sol.y[0, -1])
        out.append(tip)
    return np.array(out), base + turns[samples]


@pytest.mark.parametrize("max_turn, samples", [(math.inf, 1), (6.0, 2), (4.0, 3)])
def test_compensator_turns_the_tip_by_pi_in_the_stated_samples(max_turn, samples):
    stage = RotaryStage(torsion_lag=3.0)
    plan = TorsionCompensator(stage, max_turn=max_turn).plan(math.pi)
    assert plan.samples == samples
    assert max(abs(t) for t in plan.turns) <= max_turn + 1e-9
    tips = plan.tip_angles(stage)                        # the stage model itself
    assert abs(tips[samples] - math.pi) < 1e-9
    ode, final_base = _lag_ode(plan.turns, samples, 3.0)
    assert np.max(np.abs(ode - tips)) < 1e-9 and abs(ode[-1] - math.pi) < 1e-9
    assert abs(final_base - math.pi) < 1e-12             # base on the tip: it holds
    # and holds: further insertion with no command leaves the tip at pi
    state = (final_base, tips[-1])
    for _ in range(5):
        _p, state = stage.advance(state, 0.0, 1.0)
    assert abs(state[1] - math.pi) < 1e-9


def test_without_compensation_the_tip_is_late():
    stage = RotaryStage(torsion_lag=3.0)
    state = stage.turn_in_place((0.0, 0.0), math.pi)      # the plain 180 degree base turn
    assert state[1] == 0.0                                # no insertion: the tip has not moved
    tips = []
    for _ in range(10):
        _p, state = stage.advance(state, 0.0, 1.0)
        tips.append(state[1])
    assert abs(tips[0] - math.pi) > 1.0 and abs(tips[-1] - math.pi) > 0.1
    assert np.all(np.abs(np.array(tips) - math.pi) > 1e-9)


def test_compensation_superposes_on_the_controllers_spin():
    # the lag is linear: tip(with flip) - tip(without) is the compensator's pi at sample 1
    stage = RotaryStage(torsion_lag=3.0, rate_limit=0.4, substeps=4)
    plan = TorsionCompensator(stage).plan(math.pi)
    rates = [0.3, -0.2, 0.1, 0.25]
    with_flip, without = (0.0, 0.0), (0.0, 0.0)
    for k, u in enumerate(rates):
        if k < len(plan.turns):
            with_flip = stage.turn_in_place(with_flip, plan.turns[k])
        _p, with_flip = stage.advance(with_flip, u, 1.0)
        _p, without = stage.advance(without, u, 1.0)
        if k >= plan.samples - 1:
            assert abs(with_flip[1] - without[1] - math.pi) < 1e-9
