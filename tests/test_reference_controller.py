"""The discrete reference controller of the planar needle design, in the loop with the exact
SE(3) plant of needle_loop.py."""
import functools

import numpy as np
import pytest

import lie_reduce
from lie_reduce.design.reference import ReferenceController
from needle_loop import insert


@functools.cache
def planar():
    return lie_reduce.design("derivations/needle_planar.yaml", regions=False)  # not used here


@pytest.mark.parametrize("seed", range(4))
def test_ekf_design_converges_from_figure_3_4_start(seed):
    x_end, inputs = insert(ReferenceController(planar(), "ekf"), -3.0, np.radians(2),
                           np.radians(15), seed)
    assert abs(x_end) <= 1.0
    assert np.max(np.abs(inputs)) <= planar().options.input_limit


def test_ekf_design_on_a_sample_of_the_thesis_grid():
    """30 random starts of the 3.4.1 grid: the campaign (simulate) judges all 10,000."""
    controller = ReferenceController(planar(), "ekf")
    rng = np.random.default_rng(11)
    finals = [insert(controller, rng.uniform(-3, 3), np.radians(rng.uniform(-10, 10)),
                     np.radians(rng.uniform(-30, 30)), seed)[0] for seed in range(30)]
    finals = np.abs(finals)
    assert np.mean(finals <= 1.0) >= 0.9 and np.all(finals <= 3.0)


def test_luenberger_design_runs_and_stays_finite():
    x_end, inputs = insert(ReferenceController(planar(), "luenberger"), -3.0, np.radians(2),
                           np.radians(15), 0)
    assert np.isfinite(x_end) and np.all(np.isfinite(inputs))


@pytest.mark.parametrize("observer", ["ekf", "luenberger"])
def test_non_finite_measurement_leaves_memory_untouched(observer):
    controller = ReferenceController(planar(), observer)
    memory = controller.init(0.5)
    memory, u, _ = controller.step(memory, 0.4)
    for bad in (np.nan, np.inf, -np.inf):
        after, u2, code = controller.step(memory, bad)
        assert code == 1 and u2 == u and after is memory


def test_saturation_keeps_the_inverse_map_defined():
    controller = ReferenceController(planar(), "luenberger")
    rng = np.random.default_rng(5)
    for _ in range(500):
        s = rng.normal(size=3) * [5, 2, 0.05]
        q = controller.q_of_s(*controller.saturate(s))
        assert np.all(np.isfinite(q))
        assert abs(q[1]) <= np.arcsin(0.95) + 1e-12 and abs(q[2]) <= np.arcsin(0.95) + 1e-12
