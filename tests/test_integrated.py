"""The integrated loop of thesis 4.5 (issue 8): small runs of the ``integrated`` and ``open_loop``
studies of derivations/needle_obstacles.yaml (the full 100-run studies go through the CLI)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import lie_reduce
from lie_reduce.__main__ import main
from lie_reduce.errors import SpecError
from lie_reduce.planning import read_scenario
from lie_reduce.studies.integrated import run_integrated, run_open_loop

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "derivations" / "needle_obstacles.yaml"


@pytest.fixture(scope="module")
def spec():
    return lie_reduce.load_spec(SPEC)


@pytest.fixture(scope="module")
def integrated(spec):
    return run_integrated(spec, "integrated", spec.blocks["study"]["integrated"], runs=3,
                          seed=5)


def test_integrated_json_and_independent_judgement(spec, integrated):
    doc = integrated.to_json()
    for key in ("study", "runs", "reached", "collided", "reached_fraction", "wall_s",
                "mean_final_distance_mm", "flips_per_run", "method"):
        assert key in doc
    assert doc["study"] == "integrated" and doc["runs"] == 3
    # the counts re-derived from the true paths, independently of the runner's bookkeeping
    sc = read_scenario(spec)
    centre = np.r_[0.0, sc.target_center]
    for path, reached, collided in zip(integrated.paths, integrated.reached,
                                       integrated.collided):
        assert collided == bool(np.any(sc.collides(path[:, 1:3])))
        assert reached == (np.linalg.norm(path[-1] - centre) <= sc.target_radius)
        # consecutive samples 1 mm of insertion apart: the path is the plant's, every mm
        assert np.allclose(np.linalg.norm(np.diff(path, axis=0), axis=1), 1.0, atol=0.02)
    assert doc["collided"] == 0                          # a small integrated run: no collision
    assert doc["reached"] == int(integrated.reached.sum()) >= 2
    assert doc["flips_per_run"] >= 1                     # the scenario needs the bevel flips
    assert doc["controller_codes"] == 0
    assert "integrated: 3 runs" in integrated.summary()


def test_figures_for_the_report_draw_the_runs(integrated):
    from lie_reduce.report.figures import render
    figures = integrated.figures()
    assert len(figures) == 2
    (cap_plan, fig_plan), (cap_drift, fig_drift) = figures
    assert "Figure 4.5" in cap_plan and "3 runs" in cap_drift
    # the plan's axes hold the executed paths as dots: one dot per sample of each shown run
    dots = [ln for ln in fig_plan.axes[0].lines if ln.get_linestyle() == "None"
            and ln.get_marker() == "."]
    assert sum(len(ln.get_xdata()) for ln in dots) == sum(len(p) for p in integrated.paths)
    # the drift plot: one line per run, |x| of the true path
    runs = [ln for ln in fig_drift.axes[0].lines if len(ln.get_xdata()) > 2]
    assert len(runs) == 3
    assert np.allclose(runs[0].get_ydata(), np.abs(integrated.paths[0][:, 0]))
    for caption, fig in figures:
        assert render(fig, caption).png[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_seed_reproduces_a_run_bit_for_bit(spec, integrated):
    again = run_integrated(spec, "integrated", spec.blocks["study"]["integrated"], runs=1,
                           seed=5)
    assert np.array_equal(again.paths[0], integrated.paths[0])
    other = run_integrated(spec, "integrated", spec.blocks["study"]["integrated"], runs=1,
                           seed=6)
    assert not np.array_equal(other.paths[0], integrated.paths[0])


def test_open_loop_cli_json_and_save(tmp_path, capsys):
    import matplotlib.image
    out = tmp_path / "ol.npz"
    assert main(["simulate", str(SPEC), "--study", "open_loop", "--runs", "4", "--json",
                 "--save", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["study"] == "open_loop" and doc["runs"] == 4
    assert 0 <= doc["reached"] <= 4 and doc["reached_fraction"] == doc["reached"] / 4
    data = np.load(out)
    assert data["paths"].shape[0] == 4 and data["paths"].shape[2] == 3
    assert data["plan"].shape[1] == 2
    image = matplotlib.image.imread(out.with_suffix(".png"))
    assert image.shape[0] > 300
    assert len(np.unique(image.reshape(-1, image.shape[-1]), axis=0)) > 20
    assert doc["saved"] == [str(out), str(out.with_suffix(".png"))]


def test_open_loop_has_no_planar_control(spec):
    # u = 0: the start's roll error is never corrected, the tip leaves the plane
    res = run_open_loop(spec, "open_loop", spec.blocks["study"]["open_loop"], runs=3, seed=2)
    closed = run_integrated(spec, "integrated", spec.blocks["study"]["integrated"], runs=1,
                            seed=2)
    assert res.max_abs_x.max() > 3 * closed.max_abs_x.max()


@pytest.mark.parametrize("entry, match", [
    ({"runs": 0}, r"study\.integrated\.runs.*whole number"),
    ({"start_error": {"yaw": 1}}, r"start_error.*unknown field.*yaw"),
    ({"kappa_spread": 2}, r"kappa_spread in \[0, 1\)"),
    ({"compensation": "half"}, r"compensation.*full, flips"),
    ({"color": 1}, r"unknown field.*color"),
])
def test_bad_study_entries(spec, entry, match):
    with pytest.raises(SpecError, match=match):
        run_integrated(spec, "integrated", entry, runs=1)
