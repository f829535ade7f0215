"""KBVS controllers: every sign against a finite difference of the rendered measurement, the
Lyapunov functions decreasing on small runs, and the ``kbvs`` study through the CLI."""
from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.linalg import expm

from lie_reduce.__main__ import main
from lie_reduce.kbvs.camera import render
from lie_reduce.kbvs.experiment import Servo, _hat, read_experiment
from lie_reduce.kbvs.measure import MeasurementModel
from lie_reduce.kbvs.motion import DOFS
from lie_reduce.spec import load_spec

STEP = {"vx": 1e-3, "vy": 1e-3, "vz": 1e-3, "wz": 5e-3}   # 1 px of image motion, 0.3 deg


def finite_difference_check(spec_path):
    """For every (kernel, DOF) a kernel set of the spec uses: the model's d xi/dq against a
    central difference of the measurement of noise-free rendered frames."""
    spec = load_spec(spec_path)
    ex = read_experiment(spec.blocks["kbvs"], spec.parameters)
    scene = ex.scene()
    asked = {}
    for terms in ex.kernel_sets.values():
        for t in terms:
            for k in t.kernels:
                asked[k] = tuple(sorted(set(asked.get(k, ())) | set(t.dofs)))
    model = MeasurementModel(ex.camera, [ex.kernels[k] for k in asked], asked,
                             depth=scene.depth, fourier=ex.fourier)
    _xi, J = model.measure_reference(render(scene, np.eye(4), ex.camera))
    rows = []
    for j, d in enumerate(model.dofs):
        twist = np.zeros(6)
        twist[DOFS.index(d)] = STEP[d]
        plus = model.measure_reference(render(scene, expm(_hat(twist)), ex.camera))[0]
        minus = model.measure_reference(render(scene, expm(_hat(-twist)), ex.camera))[0]
        fd = (plus - minus) / (2 * STEP[d])
        for k, name in enumerate(model.names):
            if d in asked[name]:
                rows.append((name, d, J[k, j], fd[k]))
    return rows, {k for t in ex.kernel_sets["default"] for k in t.kernels}


@pytest.mark.parametrize("spec", ["derivations/kbvs_xy.yaml", "derivations/kbvs_se2z.yaml"])
def test_every_controller_sign_agrees_with_a_finite_difference(spec):
    # kbvs_se2z holds every kernel of the depth, roll and 3D sets on the segmented scene;
    # kbvs_xy the x-y kernels on the natural one
    rows, defaults = finite_difference_check(spec)
    assert len(rows) >= 8
    for name, dof, model, fd in rows:
        assert np.sign(model) == np.sign(fd), (name, dof, model, fd)
        if name in defaults:
            # the FFT fields are the continuous-transform law sampled on bins: not exact
            assert abs(model - fd) <= 0.15 * abs(fd), (name, dof, model, fd)
    # (the thesis's cross-shaped roll kernel agrees in sign only: its two-bin strips along
    # the FFT axes make the measurement rough at this step; see the report of issue 10)


SMALL = {"camera": {"height": 96, "width": 128, "focal_px": 150},
         "scene": {"image": "camera", "mask": "horse", "object_width_cm": 30, "floor": 60},
         "noise": 0.0, "fourier": {"size": 128, "threshold": 30},
         "kernels": {
             "g": {"domain": "image", "k": "exp(-((w1 - 10)**2 + (w2 - 8)**2) / (2 * 25**2))"},
             "kx": {"domain": "image", "k": "exp(-(w1 + 15)**2 / (2 * 20**2))"},
             "kz": {"domain": "fourier", "k": "exp(-(v1**2 + v2**2) / 8)"},
             "c2": {"domain": "fourier",
                    "k": "(v1**2 - v2**2) / 16 * exp(-(v1**2 + v2**2) / 32)"},
             "s2": {"domain": "fourier", "k": "2 * v1 * v2 / 16 * exp(-(v1**2 + v2**2) / 32)"}},
         "steps": 40}


@pytest.mark.parametrize("equation, term, start", [
    ("6.4", {"kernels": ["kx"], "dofs": ["vx"]}, (0.012, 0, 0, 0)),
    ("6.7", {"kernels": ["g"], "dofs": ["vx", "vy"]}, (0.008, -0.006, 0, 0)),
    ("6.10", {"kernels": ["kz"], "dofs": ["vz"]}, (0, 0, 0.03, 0)),
    ("6.14", {"kernels": ["c2", "s2"], "dofs": ["wz"]}, (0, 0, 0, 0.1)),
])
def test_each_controller_decreases_its_lyapunov_function(equation, term, start):
    block = {**SMALL, "dofs": term["dofs"], "stop": {"position_cm": 1e-4, "roll_deg": 1e-4},
             "kernel_sets": {"default": [{**term, "rate": 0.3}]}}
    servo = Servo(read_experiment(block))
    g0 = np.eye(4)
    g0[:3, 3] = start[:3]
    c, s = np.cos(start[3]), np.sin(start[3])
    g0[:2, :2] = [[c, -s], [s, c]]
    t = servo.run(g0, np.random.default_rng(0))
    V = t.lyapunov[:, 0]
    assert V[0] > 0
    assert np.all(np.diff(V) <= 1e-9 * V[0]), equation         # noise-free: never up
    assert V[-1] < 1e-3 * V[0], equation
    if len(term["kernels"]) >= len(term["dofs"]):
        assert t.position_cm[-1] < 0.1 * max(t.position_cm[0], 1e-9) + 1e-3
        assert t.roll_deg[-1] < 0.1 * max(t.roll_deg[0], 1e-9) + 1e-3
    # (6.7) with one kernel on two DOFs drives the one measurement to its goal value, i.e. the
    # camera onto a curve through the goal, not to the goal: V is not positive definite


def test_the_study_runs_through_simulate_and_saves_a_figure(tmp_path):
    spec = tmp_path / "kbvs_small.yaml"
    spec.write_text(
        "name: kbvs_small\ngroup: SE3\n"
        "system: {inputs: {vx: [1, 0, 0, 0, 0, 0], vy: [0, 1, 0, 0, 0, 0]}}\n"
        "task: 0.5 * dot(p, p)\n"
        "study: {coarse: {kind: kbvs, kernels: default, trials: 2}}\n"
        "kbvs:\n" + "".join(f"  {line}\n" for line in json.dumps({
            **SMALL, "noise": 2.0, "dofs": ["vx", "vy"], "initial": {"position_cm": [1.0, 0.1]},
            "stop": {"position_cm": 0.05}, "success": {"position_cm": 0.2},
            "kernel_sets": {"default": [{"kernels": ["g"], "dofs": ["vx", "vy"],
                                         "rate": 0.3}]}}).splitlines()))
    out = tmp_path / "runs.npz"
    assert main(["simulate", str(spec), "--study", "coarse", "--save", str(out)]) == 0
    assert out.exists() and out.with_suffix(".png").stat().st_size > 1000
    assert main(["simulate", str(spec), "--study", "trials", "--runs", "1", "--json"]) == 0
    with pytest.raises(SystemExit):
        raise SystemExit(main(["simulate", str(spec), "--study", "nothing"]))


def test_the_study_json(tmp_path, capsys):
    spec = tmp_path / "kbvs_tiny.yaml"
    spec.write_text(
        "name: kbvs_tiny\ngroup: SE3\nsystem: {inputs: {vx: [1, 0, 0, 0, 0, 0]}}\n"
        "task: 0.5 * dot(p, p)\nkbvs:\n" + "".join(f"  {line}\n" for line in json.dumps({
            **SMALL, "dofs": ["vx"], "initial": {"position_cm": [0.8, 0.1]},
            "stop": {"position_cm": 0.02}, "success": {"position_cm": 0.1},
            "kernel_sets": {"default": [{"kernels": ["kx"], "dofs": ["vx"], "rate": 0.4}],
                            "slow": [{"kernels": ["kx"], "dofs": ["vx"], "rate": 0.01}]}}
        ).splitlines()) + "study: {slow: {kind: kbvs, kernels: slow}}\n")
    assert main(["simulate", str(spec), "--study", "trials", "--runs", "2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"experiment", "trials", "converged", "initial_error", "final_error",
            "rows"} <= set(doc)
    assert doc["trials"] == 2 and doc["converged"] == 2
    assert doc["final_error"]["position_cm"]["mean"] < 0.1 < \
        doc["initial_error"]["position_cm"]["mean"]
    # too slow a rate cannot stop within 40 frames: not converged, and said so
    assert main(["simulate", str(spec), "--study", "slow", "--runs", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["converged"] == 0
    assert main(["simulate", str(spec), "--study", "trials", "--runs", "1"]) == 0
    assert "1/1 converged" in capsys.readouterr().out


def test_bad_kbvs_input_is_a_one_line_error(tmp_path, capsys):
    spec = tmp_path / "kbvs_bad.yaml"
    spec.write_text("name: kbvs_bad\ngroup: SE3\nsystem: {inputs: {vx: [1, 0, 0, 0, 0, 0]}}\n"
                    "task: 0.5 * dot(p, p)\nstudy: {t: {kind: kbvs, kernels: nope}}\n"
                    "kbvs:\n  dofs: [vx]\n  kernels: {g: {domain: image, k: w1}}\n"
                    "  kernel_sets: {default: [{kernels: [g], dofs: [vx]}]}\n")
    assert main(["simulate", str(spec), "--study", "t"]) == 2
    err = capsys.readouterr().err
    assert "no kernel set 'nope'" in err and err.count("\n") == 1


def test_the_domain_and_width_studies(tmp_path, capsys):
    kernels = dict(SMALL["kernels"])
    kernels["kx"] = {"domain": "image", "k": "exp(-(w1 + 15)**2 / (2 * width**2))"}
    spec = tmp_path / "kbvs_sweep.yaml"
    spec.write_text(
        "name: kbvs_sweep\ngroup: SE3\nparameters: {width: 20}\n"
        "system: {inputs: {vx: [1, 0, 0, 0, 0, 0]}}\ntask: 0.5 * dot(p, p)\n"
        "study:\n  domain: {kind: kbvs_domain, trials: 1, offsets: {vx: [0.5, 30]}}\n"
        "  width: {kind: kbvs_sweep, parameter: width, values: [12, 24], trials: 1}\n"
        "  bad: {kind: kbvs_sweep, parameter: height, values: [1]}\n"
        "kbvs:\n" + "".join(f"  {line}\n" for line in json.dumps({
            **SMALL, "kernels": kernels, "dofs": ["vx"], "initial": {"position_cm": [0.8, 0.1]},
            "stop": {"position_cm": 0.02}, "success": {"position_cm": 0.1},
            "kernel_sets": {"default": [{"kernels": ["kx"], "dofs": ["vx"], "rate": 0.4}]}}
        ).splitlines()))
    assert main(["simulate", str(spec), "--study", "domain", "--json",
                 "--save", str(tmp_path / "d.npz")]) == 0
    cells = json.loads(capsys.readouterr().out)["cells"]
    # 0.5 cm is inside the domain; 30 cm (300 px on a 128 px image) cannot be
    assert [c["converged"] for c in cells] == [1, 0]
    assert (tmp_path / "d.png").exists()
    assert main(["simulate", str(spec), "--study", "width", "--json"]) == 0
    cells = json.loads(capsys.readouterr().out)["cells"]
    assert [c["value"] for c in cells] == [12.0, 24.0]
    assert main(["simulate", str(spec), "--study", "bad"]) == 2
    assert "parameter 'height' is not in the spec's parameters" in capsys.readouterr().err


def test_servo_command_keeps_the_contract_and_matches_the_study(capsys):
    """``lie-reduce servo`` is the study kind ``kbvs`` with the chosen kernels: same trials."""
    assert main(["servo", "derivations/kbvs_depth.yaml", "--trials", "1", "--seed", "4",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("experiment", "trials", "converged", "initial_error", "final_error", "rows"):
        assert key in doc
    assert set(doc["final_error"]["position_cm"]) == {"mean", "std"} and doc["trials"] == 1
    assert main(["simulate", "derivations/kbvs_depth.yaml", "--study", "trials", "--runs", "1",
                 "--seed", "4", "--json"]) == 0
    study = json.loads(capsys.readouterr().out)
    assert study["rows"] == doc["rows"] and study["final_error"] == doc["final_error"]
    assert main(["servo", "derivations/kbvs_depth.yaml", "--kernels", "nope"]) == 2
    assert "no kernel set 'nope'" in capsys.readouterr().err
