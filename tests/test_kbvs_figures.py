"""The KBVS results' figures (as the thesis's Figures 6.2-6.11): that each draws the data of the
trials it names, and that the report uses them instead of its generic plots."""
from __future__ import annotations

import json

import numpy as np
import pytest

from lie_reduce.kbvs.experiment import Servo
from lie_reduce.studies.kbvs_figures import extreme_trials
from lie_reduce.plotting import pyplot
from lie_reduce.studies.kbvs import run
from lie_reduce.studies.kbvs_grids import run_sweep
from lie_reduce.spec import load_spec
from test_kbvs_servo import SMALL   # the small scene of the servo tests

THESIS = {"initial_position_cm": [1.0, 0.1], "final_position_cm": [0.05, 0.02]}


@pytest.fixture(scope="module")
def small_spec(tmp_path_factory):
    kernels = dict(SMALL["kernels"])
    kernels["g2"] = {"domain": "image",
                     "k": "exp(-((w1 + 10)**2 + (w2 + 8)**2) / (2 * width**2))"}
    path = tmp_path_factory.mktemp("kbvs_fig") / "kbvs_fig.yaml"
    block = {**SMALL, "kernels": kernels, "noise": 1.0, "dofs": ["vx", "vy"],
             "initial": {"position_cm": [1.0, 0.3]}, "stop": {"position_cm": 0.02},
             "success": {"position_cm": 0.2}, "thesis": THESIS,
             "kernel_sets": {"default": [{"kernels": ["g", "g2"], "dofs": ["vx", "vy"],
                                          "rate": 0.3}]}}
    path.write_text("name: kbvs_fig\ngroup: SE3\nparameters: {width: 25}\n"
                    "system: {inputs: {vx: [1, 0, 0, 0, 0, 0], vy: [0, 1, 0, 0, 0, 0]}}\n"
                    "task: 0.5 * dot(p, p)\nkbvs:\n"
                    + "".join(f"  {line}\n" for line in json.dumps(block).splitlines()))
    return load_spec(path)


@pytest.fixture(scope="module")
def result(small_spec):
    return run(small_spec, "trials", {"kind": "kbvs", "trials": 3}, seed=1)


def _close_all(figures):
    for _caption, fig in figures:
        pyplot().close(fig)


def test_extreme_trials_are_the_farthest_and_the_nearest_start(result):
    starts = [t.position_cm[0] for t in result.trajectories]
    far, near = extreme_trials(result.trajectories)
    assert starts[far] == max(starts) and starts[near] == min(starts) and far != near


def test_the_convergence_figure_draws_the_two_extreme_trials(result):
    figures = result.figures()
    caption, fig = figures[0]
    far, near = extreme_trials(result.trajectories)
    assert f"trial {far} " in caption and f"trial {near} " in caption and "6.3" in caption
    left, right = fig.axes[:2]
    drawn = [line.get_ydata() for line in left.get_lines()]
    assert len(drawn) == 2
    for data, i in zip(drawn, (far, near)):
        np.testing.assert_array_equal(data, result.trajectories[i].lyapunov[:, 0])
    # right: x and y (columns 0, 1 of the DOF error) of each trial, the far one solid
    lines = [ln for ln in right.get_lines() if len(ln.get_ydata()) > 2]
    assert len(lines) == 4 and lines[0].get_linestyle() == "-" and \
        lines[2].get_linestyle() == "--"
    np.testing.assert_array_equal(lines[1].get_ydata(), result.trajectories[far].dof_error[:, 1])
    np.testing.assert_array_equal(lines[2].get_ydata(), result.trajectories[near].dof_error[:, 0])
    _close_all(figures)


def test_the_final_error_figure_shows_ours_beside_the_thesis(result):
    figures = result.figures()
    caption, fig = figures[1]
    ax = fig.axes[0]
    by_label = {ln.get_label(): ln for ln in ax.get_lines()}
    finals = np.array([t.position_cm[-1] for t in result.trajectories])
    ok = np.array(result.converged_flags())
    assert f"{ok.sum()} of 3 converged" in caption
    np.testing.assert_allclose(by_label["ours, final"].get_ydata(), finals[ok])
    if not ok.all():      # the trials that did not converge are drawn apart, not hidden
        np.testing.assert_allclose(
            by_label["ours, final (not converged)"].get_ydata(), finals[~ok])
    np.testing.assert_allclose(by_label["ours, initial"].get_ydata(),
                               [t.position_cm[0] for t in result.trajectories])
    assert by_label["thesis, final mean"].get_ydata()[0] == THESIS["final_position_cm"][0]
    _close_all(figures)


def test_the_images_are_those_the_trial_saw(result, small_spec):
    """The goal image is the servo's, the initial frame gives the trial's first Lyapunov value,
    and after convergence the difference image is far smaller than at the start."""
    from lie_reduce.kbvs.experiment import read_experiment
    servo = Servo(read_experiment(small_spec.blocks["kbvs"], small_spec.parameters),
                  seed=1)
    images, i = result.images, result.image_trial
    assert i == extreme_trials(result.trajectories)[0]
    np.testing.assert_allclose(images["goal"], servo.goal_image, atol=1e-4)
    V0 = servo.controller(*servo.model.measure(images["initial"].astype(float)))[1]
    np.testing.assert_allclose(V0, result.trajectories[i].lyapunov[0], rtol=1e-4)
    before = np.abs(images["goal"] - images["initial"]).mean()
    after = np.abs(images["goal"] - images["final"]).mean()
    assert after < 0.5 * before
    caption, fig = result.figures()[2]
    panel = fig.axes[2].get_images()[0].get_array()
    np.testing.assert_allclose(panel, images["goal"] - images["final"])
    assert "6.2" in caption
    pyplot().close(fig)


def test_the_sweep_figure_draws_the_cells(small_spec):
    grid = run_sweep(small_spec, "width", {"kind": "kbvs_sweep", "parameter": "width",
                                           "values": [18, 30], "trials": 1}, seed=0)
    [(caption, fig)] = grid.figures()
    rate = fig.axes[0].get_lines()[0]
    np.testing.assert_array_equal(rate.get_xdata(), [18, 30])
    np.testing.assert_array_equal(rate.get_ydata(), [c["success_rate"] for c in grid.cells])
    assert "parameter width" in caption
    pyplot().close(fig)


def test_the_report_draws_the_results_own_figures(result):
    from lie_reduce.report.collect import StudyRun
    from lie_reduce.report.study_figures import study_figures
    # with saved frame-by-DOF arrays, which the generic figures would mislabel as runs
    shown = study_figures(StudyRun(name="trials", kind="kbvs", doc=None, summary=None,
                                   result=result, arrays={"x": np.zeros((3, 4))}))
    assert [f.caption for f in shown] == [c for c, _ in result.figures()]
    assert all(f.png[:8] == b"\x89PNG\r\n\x1a\n" for f in shown)


def test_every_kbvs_thesis_claim_names_a_field_of_the_study_json(result):
    """The KBVS rows of the thesis table point into a ``kbvs`` study's JSON (a typo would show
    "not in this run" for ever), and at studies the bundled spec has."""
    import yaml
    from lie_reduce.report.thesis import MISSING, _all_claims, resolve
    doc = result.to_json()
    names = [n for n in _all_claims() if n.startswith("kbvs_")]
    assert len(names) == 5
    for name in names:
        spec = yaml.safe_load(open(f"derivations/{name}.yaml", encoding="utf-8"))
        for claim in _all_claims()[name]:
            _studies, study, rest = claim["ours"].split(".", 2)
            assert study in spec["study"], (name, claim["what"])
            assert resolve(doc, rest) is not MISSING, (name, claim["ours"])
