"""The differential drive in closed loop: the full constrained dynamics, independently integrated.

100 random initial poses, wheel angles and wheel speeds of the full Lagrangian dynamics with the
no-slip constraints (Euler-Lagrange with multipliers in x, y, theta, sigma; scipy's DOP853) reach
the circle with V = phi_B + |nu - phi_kin|^2 / 2 non-increasing along every run; the generated C
torque controller, compiled with the strict flags, gives its Python reference's torques to
1e-12 on every sample of a sampled loop it drives.
"""
import functools
import json
import os
import shutil

import numpy as np
import pytest

import lie_reduce
from c_helpers import assert_compiles_strictly
from lie_reduce.__main__ import main
from lie_reduce.codegen import codegen
from lie_reduce.codegen.loader import load
from lie_reduce.mechanics.plant import ConstrainedPlant
from lie_reduce.mechanics.reference import TorqueLaw
from lie_reduce.studies.mechanics_random import MONOTONE_TOL, run

SPEC = "derivations/diffdrive_circle.yaml"
TOLERANCE = 1e-12


@functools.cache
def reduction():
    return lie_reduce.reduce(SPEC)


def test_100_random_starts_reach_the_circle_with_V_decreasing():
    spec = lie_reduce.load_spec(SPEC)
    entry = {"kind": "mechanics_random", "horizon": 25, "position_range": 3,
             "speed_range": 10, "tolerance": 1e-3, "samples_per_second": 5}
    calls = []
    result = run(spec, "random", entry, runs=100, seed=7, reduction=reduction(),
                 progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (100, 100) and len(calls) > 2      # progress while it integrates
    doc = result.to_json()
    assert doc["runs"] == 100
    assert doc["converged"] == 100 and doc["converged_fraction"] == 1.0
    assert doc["V_monotone"] == 100
    rises = result.V_increase / np.maximum(1.0, result.V[:, 0])
    assert rises.max() <= MONOTONE_TOL
    assert np.all(result.V[:, -1] < 1e-3 * result.V[:, 0])     # V fell, not just stayed small
    assert doc["max_V_initial"] > 1.0                           # the starts are far away
    assert doc["max_constraint_violation"] < 1e-4               # the robot never slipped
    assert doc["max_task_final"] < 1e-3


def test_simulate_cli_reports_the_study(capsys, tmp_path):
    save = tmp_path / "runs.npz"
    short = tmp_path / "diffdrive_circle.yaml"        # a short horizon keeps the test quick
    text = open(SPEC).read()
    assert "horizon: 40" in text
    short.write_text(text.replace("horizon: 40", "horizon: 3"))
    assert main(["simulate", str(short), "--study", "random", "--runs", "2", "--seed", "3",
                 "--json", "--save", str(save)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"runs", "converged", "converged_fraction", "max_V_increase"} <= set(doc)
    assert doc["runs"] == 2 and doc["options"]["horizon"] == 3
    assert save.exists() and save.with_suffix(".png").exists()
    V = np.load(save)["V"]                   # the report is what the trajectories say
    assert V.shape[0] == 2
    assert doc["converged"] == int(np.sum(V[:, -1] < doc["options"]["tolerance"]))
    assert doc["max_V_increase"] == pytest.approx(np.max(np.diff(V, axis=1)))


def test_bad_study_entry_is_named():
    spec = lie_reduce.load_spec(SPEC)
    with pytest.raises(lie_reduce.SpecError, match="study.random.horizon: expected a positive"):
        run(spec, "random", {"kind": "mechanics_random", "horizon": -1}, runs=1)


@pytest.mark.skipif(shutil.which("cc") is None and not os.environ.get("CC"),
                    reason="needs a C compiler")
def test_generated_torque_controller_matches_its_reference_in_the_loop(tmp_path):
    red = reduction()
    result = codegen(None, tmp_path / "gen", reduction=red)
    assert_compiles_strictly(tmp_path / "gen", tmp_path)
    assert (result.n_meas, result.n_state, result.n_input) == (10, 1, 2)
    controller = load(result, tmp_path / "build")
    law = TorqueLaw(red)
    plant = ConstrainedPlant(red.spec)
    rng = np.random.default_rng(5)
    runs = 3
    q = np.column_stack([rng.uniform(-2, 2, (runs, 2)), rng.uniform(-np.pi, np.pi, runs),
                         rng.uniform(-np.pi, np.pi, (runs, 2))])
    qdot = plant.admissible_velocity(q, rng.uniform(-5, 5, (runs, 2)))
    states = [controller.init(m) for m in plant.measurement(q, qdot)]
    V0 = law.lyapunov(plant.measurement(q, qdot))
    worst = 0.0
    for _ in range(250):                          # 5 s sampled at 50 Hz
        meas = plant.measurement(q, qdot)
        tau_ref = law(meas)
        tau_c = np.zeros_like(tau_ref)
        for i in range(runs):
            states[i], tau_c[i], code = controller.step(states[i], meas[i])
            assert code == 0
        worst = max(worst, np.max(np.abs(tau_c - tau_ref) / np.maximum(1.0, np.abs(tau_ref))))
        q, qdot = plant.hold_step(q, qdot, tau_c, 0.02, substeps=2)
    assert worst <= TOLERANCE
    V = law.lyapunov(plant.measurement(q, qdot))
    assert np.all(V < 0.5 * V0)                   # and the sampled loop closes on the task
    _state, tau, code = controller.step(states[0], np.full(10, np.nan))
    assert code != 0 and np.all(np.isnan(tau))    # a non-finite measurement writes nothing
