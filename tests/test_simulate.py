"""The needle-steering simulator (issue 6): plant, noise, C versus Python, seeds, small studies."""
import functools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lie_reduce.groups import SE3
from lie_reduce.design import cached
from lie_reduce.studies import get_study, simulate
from lie_reduce.simulation import native, plant, reference, rng
from lie_reduce.simulation.hardware import Hardware
from lie_reduce.studies.campaign_studies import expand

KAPPA = 1 / 122


@functools.cache
def planar():
    return cached("derivations/needle_planar.yaml")


@functools.cache
def campaign_lib():
    return native.build(planar())


def _ode_step(g0, u, kappa):
    X = SE3.hat(np.array([0, 0, 1, kappa, 0, u]))
    sol = solve_ivp(lambda t, y: (y.reshape(4, 4) @ X).ravel(), (0, 1), g0.ravel(),
                    method="DOP853", rtol=1e-13, atol=1e-13)
    return sol.y[:, -1].reshape(4, 4)


@pytest.mark.parametrize("u", [0.0, 0.37, -0.5, 2.0])
def test_plant_step_matches_the_matrix_ode(u):
    rng_ = np.random.default_rng(1)
    g0 = plant.start_pose(rng_.uniform(-3, 3), rng_.uniform(-0.2, 0.2), rng_.uniform(-1, 1))
    g0[1:3, 3] = rng_.uniform(-50, 50, 2)
    expected = _ode_step(g0, u, KAPPA)
    assert np.max(np.abs(plant.step(g0, u, KAPPA) - expected)) < 1e-9
    c = plant.pose_matrix(campaign_lib().plant_step(plant.pose_vector(g0), u, KAPPA))
    assert np.max(np.abs(c - expected)) < 1e-9


def test_plant_over_an_insertion_matches_the_matrix_ode():
    """120 mm at constant spin: the exact steps do not drift from the ODE."""
    g = g_ode = plant.start_pose(-3, np.radians(2), np.radians(15))
    for _ in range(120):
        g = plant.step(g, 0.05, KAPPA)
    X = SE3.hat(np.array([0, 0, 1, KAPPA, 0, 0.05]))
    sol = solve_ivp(lambda t, y: (y.reshape(4, 4) @ X).ravel(), (0, 120), g_ode.ravel(),
                    method="DOP853", rtol=1e-13, atol=1e-13)
    assert np.max(np.abs(g - sol.y[:, -1].reshape(4, 4))) < 1e-9


def test_noise_is_the_same_in_c_and_python_and_uniform():
    lib = campaign_lib()
    for seed, run in [(0, 0), (7, 12345), (-1, 2 ** 40)]:
        py = rng.uniform_noise(seed, run, 50, 1.0)
        c = np.array([lib.noise(seed, run, k, 1.0) for k in range(50)])
        assert np.array_equal(py, c)
    draws = np.concatenate([rng.uniform_noise(3, r, 121) for r in range(50)])
    assert draws.min() >= -1 and draws.max() < 1 and abs(draws.mean()) < 0.05
    assert abs(draws.var() - 1 / 3) < 0.02


def test_c_campaign_and_python_reference_give_the_same_runs():
    design, lib = planar(), campaign_lib()
    from lie_reduce.design.reference import ReferenceController
    controller = ReferenceController(design)
    table = expand(get_study("grid"), KAPPA)
    rows = table.take(np.array([0, 37, 555, 999, 4400, 9999]))
    x_c, flags_c, xt_c, ut_c = lib.run(rows, 5, 120, Hardware(), 2, trajectories=True)
    x_py, flags_py, xt_py, ut_py = reference.run(controller, rows, 5, 120, Hardware())
    assert np.max(np.abs(x_c - x_py)) < 1e-9
    assert np.max(np.abs(xt_c - xt_py)) < 1e-9 and np.max(np.abs(ut_c - ut_py)) < 1e-9
    assert np.array_equal(flags_c, flags_py)


def test_simulate_backends_agree():
    c = simulate(planar(), "grid", runs=8, seed=2, backend="c")
    py = simulate(planar(), "grid", runs=8, seed=2, backend="python")
    assert np.max(np.abs(c.x_end - py.x_end)) < 1e-9
    assert c.to_json()["converged"] == py.to_json()["converged"]


def test_a_seed_reproduces_runs_bit_for_bit():
    a = simulate(planar(), "grid", runs=300, seed=11)
    b = simulate(planar(), "grid", runs=300, seed=11, threads=1)
    c = simulate(planar(), "grid", runs=300, seed=11, progress=lambda done, total: None)
    assert np.array_equal(a.x_end, b.x_end) and np.array_equal(a.x_end, c.x_end)
    assert not np.array_equal(a.x_end, simulate(planar(), "grid", runs=300, seed=12).x_end)
    # a run's noise depends on (seed, run index) only: the first 10 runs of 300 are the 10 runs
    assert np.array_equal(simulate(planar(), "grid", runs=10, seed=11).x_end, a.x_end[:10])
    p1 = simulate(planar(), "grid", runs=2, seed=11, backend="python")
    p2 = simulate(planar(), "grid", runs=2, seed=11, backend="python")
    assert np.array_equal(p1.x_end, p2.x_end)


def test_small_grid_study_converges():
    result = simulate(planar(), "grid", runs=1000)      # every start of the grid once
    out = result.to_json()
    for key in ("study", "runs", "converged", "diverged", "nonfinite", "converged_fraction",
                "wall_s"):
        assert key in out
    assert out["runs"] == 1000 and out["nonfinite"] == 0
    assert out["converged_fraction"] >= 0.9 and out["diverged"] <= 2
    first = simulate(planar(), "grid", runs=200).to_json()
    assert first["converged_fraction"] >= 0.9 and first["diverged"] == 0


def test_figure_3_4_open_loop_leaves_the_plane_closed_loop_converges():
    out = simulate(planar(), "figure3_4").to_json()
    assert out["runs"] == 2
    assert abs(out["groups"]["open_loop"]["x_end"]) > 3.0
    assert abs(out["groups"]["closed_loop"]["x_end"]) <= 1.0


def test_kappa_study_reports_both_sides():
    out = simulate(planar(), "kappa", runs=100).to_json()
    sides = out["groups"]
    assert out["runs"] == 200 and len(sides) == 2
    ratios = sorted(s["controller_kappa"] / s["plant_kappa"] for s in sides.values())
    assert ratios == pytest.approx([0.8, 1.2])
    assert out["nonfinite"] == 0


def test_progress_and_save(tmp_path):
    calls = []
    path = tmp_path / "runs.npz"
    result = simulate(planar(), "grid", runs=1200, progress=lambda d, t: calls.append((d, t)),
                      save=path)
    assert calls[0] == (0, 1200) and calls[-1] == (1200, 1200) and len(calls) > 2
    data = np.load(path)
    assert data["x"].shape == (1200, 121) and data["u"].shape == (1200, 120)
    assert np.array_equal(data["x"][:, -1], result.x_end)
    assert np.max(np.abs(data["u"])) <= planar().options.input_limit


def test_study_errors():
    with pytest.raises(ValueError, match="unknown study"):
        get_study("nope")
    with pytest.raises(ValueError, match="unknown field"):
        get_study("grid", {"grid": {"level": 3}})
    assert get_study("grid", {"grid": {"levels": 3}}).levels == 3


@pytest.mark.parametrize("study, runs", [("figure3_4", None), ("kappa", 12)])
def test_save_writes_the_trajectories_and_a_figure(tmp_path, study, runs):
    import matplotlib.image
    r = simulate(planar(), study, runs=runs, seed=3, save=tmp_path / "s.npz")
    data = np.load(tmp_path / "s.npz")
    assert data["x"].shape == (r.runs, 121) and np.array_equal(data["x_end"], r.x_end)
    image = matplotlib.image.imread(r.figure)
    assert image.shape[0] > 200 and image.shape[1] > 400
    # not a blank canvas: the curves put many distinct colours on it
    assert len(np.unique(image.reshape(-1, image.shape[-1]), axis=0)) > 50
    assert r.to_json()["figure"] == r.figure and "saved" in r.summary()
