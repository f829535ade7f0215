"""The bevel-flip planner in the nominal plane (issue 8): model, scenarios, both methods, CLI."""
from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import lie_reduce
from lie_reduce.__main__ import main
from lie_reduce.errors import SpecError
from lie_reduce.planning import PlanError, next_bevel, plan, read_scenario, trace
from lie_reduce.planning.roadmap import roadmap
from lie_reduce.simulation import plant

HERE = Path(__file__).parent / "planning"
WALL = HERE / "wall.yaml"
FIG45 = HERE / "fig45.yaml"
HEADER = WALL.read_text().split("planner:")[0]


def spec_text(**planner) -> str:
    """The wall spec's system with another planner block."""
    return HEADER + yaml.safe_dump({"planner": planner}, default_flow_style=None)


def scenario(**planner):
    block = {"start": [0, 0, 0], "workspace": [[-40, 40], [-5, 100]],
             "target": {"center": [0, 70], "radius": 3}, "nodes": 2000, "seed": 3}
    block.update(planner)
    return read_scenario(lie_reduce.load_spec(spec_text(**block)))


def assert_executes(sc, p):
    """The plan, re-traced here from its segments, reaches the target without collision."""
    path, end = trace(p.state, p.segments, sc.kappa, spacing=0.25)
    assert not sc.collides(path).any()
    assert sc.reached(end[:2])
    np.testing.assert_allclose(path[-1], p.path[-1], atol=1e-9)


# -- the model -----------------------------------------------------------------------------
@pytest.mark.parametrize("bevel, roll", [(1, 0.0), (-1, math.pi)])
def test_arcs_are_the_se3_needle_in_its_plane(bevel, roll):
    kappa, alpha0 = 1 / 61, 0.3
    g = np.eye(4)
    rx = np.array([[1, 0, 0], [0, math.cos(alpha0), -math.sin(alpha0)],
                   [0, math.sin(alpha0), math.cos(alpha0)]])
    g[:3, :3] = rx @ plant.start_pose(0.0, 0.0, roll)[:3, :3]   # Rx(alpha0) Ry(0) Rz(roll)
    g[:3, 3] = [0.0, 2.0, -1.0]
    segments = [(bevel, 40.0)]
    path, end = trace((2.0, -1.0, alpha0), segments, kappa, spacing=1.0)
    for k in range(1, 41):
        g = plant.step(g, 0.0, kappa)
        np.testing.assert_allclose(g[1:3, 3], path[k], atol=1e-9)
        assert abs(g[0, 3]) < 1e-12                          # stays in the plane x = 0
    heading = math.atan2(-g[1, 2], g[2, 2])                 # body z = (0, -sin a, cos a)
    heading += 2 * math.pi * round((end[2] - heading) / (2 * math.pi))
    assert math.isclose(g[0, 0], math.cos(roll), abs_tol=1e-12)   # still Rx(alpha) Rz(roll)
    assert math.isclose(heading, end[2], abs_tol=1e-9)
    assert math.isclose(end[2] - alpha0, bevel * kappa * 40.0, rel_tol=1e-12)


# -- reachable targets -----------------------------------------------------------------------
@pytest.mark.parametrize("method", ["shortest", "roadmap"])
def test_straight_ahead_target_is_reached(method):
    sc = scenario(method=method)
    p = plan(sc)
    assert p.method == method and p.reached_nominal
    assert_executes(sc, p)
    # a straight line is the shortest path; arcs that zigzag around it are barely longer
    assert 67 - 1e-6 <= p.length <= 75
    if method == "roadmap":
        assert 0.5 < p.probability <= 1.0


@pytest.mark.parametrize("method", ["shortest", "roadmap"])
def test_wall_is_gone_around(method):
    sc = read_scenario(WALL)
    wall = sc.obstacles[0]
    p = plan(sc, method=method)
    assert_executes(sc, p)
    assert p.flips >= 1
    # the straight line meets the wall: the path must pass beside it, at the wall's depth
    at_wall = p.path[(p.path[:, 1] >= wall[:, 1].min()) & (p.path[:, 1] <= wall[:, 1].max())]
    assert len(at_wall) and np.all(np.abs(at_wall[:, 0]) > wall[:, 0].max())


def test_shortest_is_fast_and_replans_from_any_state():
    sc = read_scenario(WALL)
    t0 = time.process_time()
    first = plan(sc, method="shortest")
    assert time.process_time() - t0 < 10        # a bound against hanging, not a speed target
    # re-planning from a state of the plan, with the bevel it has there, reaches the target too
    cut = [(b, length) for b, length in first.segments][:1]
    _, state = trace(first.state, cut, sc.kappa)
    again = plan(sc, state=state, bevel=cut[0][0], travelled=cut[0][1], method="shortest")
    assert_executes(sc, again)
    assert again.length <= first.length - cut[0][1] + sc.flip_cost + 1e-6


@pytest.mark.parametrize("method", ["shortest", "roadmap"])
def test_figure_4_5_like_scenario(method):
    # three obstacles, one of them not convex, between the entry and a 3 mm target
    sc = dataclasses.replace(read_scenario(FIG45), nodes=5000)
    p = plan(sc, method=method)
    assert_executes(sc, p)
    assert p.flips >= 2
    bevel, probability = next_bevel(sc, sc.start, sc.bevel, 0.0, method=method)
    assert bevel == p.bevel_now and probability == p.probability


# -- unreachable targets ---------------------------------------------------------------------
@pytest.mark.parametrize("method", ["shortest", "roadmap"])
def test_enclosed_target_is_refused(method):
    pieces = [[[-10, 60], [10, 60], [10, 62], [-10, 62]], [[-10, 78], [10, 78], [10, 80],
              [-10, 80]], [[-10, 60], [-8, 60], [-8, 80], [-10, 80]],
              [[8, 60], [10, 60], [10, 80], [8, 80]]]
    sc = scenario(method=method, obstacles=pieces)
    with pytest.raises(PlanError, match="enclosed by obstacles"):
        plan(sc)


@pytest.mark.parametrize("method", ["shortest", "roadmap"])
def test_target_inside_the_turning_circle_is_refused(method):
    # 12 mm to the side, level with the entry: the arcs of radius 61 mm cannot turn that hard
    sc = scenario(method=method, target={"center": [-12, 4], "radius": 2}, max_length=60)
    t0 = time.process_time()
    with pytest.raises(PlanError, match=r"no path from \(0\.0, 0\.0, 0 deg\) to the target"):
        plan(sc)
    assert time.process_time() - t0 < 20


def test_target_beyond_the_insertion_left_is_refused():
    sc = scenario(max_length=50)
    with pytest.raises(PlanError, match="beyond the 50.0 mm of insertion left"):
        plan(sc, method="shortest")


# -- bad input ------------------------------------------------------------------------------
@pytest.mark.parametrize("change, message", [
    ({"target": None}, r"planner\.target: missing"),
    ({"target": {"center": [0, 50], "radius": -2}},
     r"planner\.target\.radius: must be a positive number \(mm\)"),
    ({"obstacles": [[[0, 10], [5, 10]]]}, r"planner\.obstacles\.0: a polygon needs at least 3"),
    ({"obstacles": [[[-5, -5], [5, -5], [5, 5], [-5, 5]]]},
     r"planner\.start: the start \(0, 0\) is inside an obstacle"),
    ({"method": "rrt"}, r"planner\.method: 'rrt' is not one of roadmap, shortest"),
    ({"bevel": 0}, r"planner\.bevel: must be 1 or -1"),
    ({"workspace": [[10, -10], [0, 100]]}, r"planner\.workspace\.0: the range's min"),
    ({"replan_every": "2*kappa - 1"}, r"planner\.replan_every: must be a positive number"),
    ({"colour": "red"}, r"planner\.colour: unknown field 'colour'"),
])
def test_bad_blocks_name_the_field(change, message):
    block = {"start": [0, 0, 0], "workspace": [[-40, 40], [-5, 100]],
             "target": {"center": [0, 70], "radius": 3}}
    block.update(change)
    block = {k: v for k, v in block.items() if v is not None}
    with pytest.raises(SpecError, match=message):
        read_scenario(lie_reduce.load_spec(spec_text(**block)))


def test_numbers_may_be_expressions_of_the_parameters():
    sc = scenario(target={"center": [0, "2/kappa"], "radius": "kappa*61*3"})
    assert sc.target_center == (0.0, 122.0) and math.isclose(sc.target_radius, 3.0)


def test_a_state_in_an_obstacle_is_refused():
    sc = scenario(obstacles=[[[-5, 30], [5, 30], [5, 40], [-5, 40]]], method="shortest")
    with pytest.raises(PlanError, match="inside an obstacle"):
        plan(sc, state=(0.0, 35.0, 0.0))


def test_collides_and_reached_are_exact():
    sc = scenario(obstacles=[[[0, 10], [10, 10], [5, 20]]])         # a triangle
    pts = np.array([[5, 15], [1, 19], [5, 10], [-40, 50], [-41, 50], [0, 101]])
    assert sc.collides(pts).tolist() == [True, False, True, False, True, True]
    assert sc.reached((2.9, 70.0)) and not sc.reached((2.2, 72.2))


# -- the roadmap ---------------------------------------------------------------------------
def test_roadmap_probability_falls_with_uncertainty_and_policy_is_plan():
    probabilities = []
    for kappa_std, heading_std in ((0.02, 0.5), (0.3, 8.0)):
        sc = scenario(target={"center": [10, 70], "radius": 3},
                      uncertainty={"kappa_std": kappa_std, "heading_std_deg": heading_std})
        p = plan(sc)
        assert 0.0 <= p.probability <= 1.0
        bevel, q = roadmap(sc).action(sc.start, sc.bevel, 0.0)
        assert bevel == p.bevel_now and q == pytest.approx(p.probability)
        probabilities.append(p.probability)
    assert probabilities[1] < probabilities[0] - 0.1


def test_roadmap_nearest_node_wraps_the_heading():
    rm = roadmap(scenario())
    rng = np.random.default_rng(0)
    states = np.column_stack([rng.uniform(-40, 40, 200), rng.uniform(-5, 100, 200),
                              rng.choice([-1, 1], 200) * rng.uniform(3.0, 3.3, 200)])
    w = 1 / rm.sc.kappa
    gap = np.angle(np.exp(1j * (states[:, None, 2] - rm.nodes[None, :, 2])))   # wrapped
    brute = np.hypot(np.hypot(states[:, None, 0] - rm.nodes[None, :, 0],
                              states[:, None, 1] - rm.nodes[None, :, 1]), w * gap)
    found = rm.nearest(states)
    np.testing.assert_allclose(brute[np.arange(200), found], brute.min(axis=1), rtol=1e-12)


# -- the CLI -------------------------------------------------------------------------------
def test_cli_plan_json(capsys, tmp_path):
    figure = tmp_path / "wall.png"
    assert main(["plan", str(WALL), "--method", "shortest", "--json", "--save",
                 str(figure)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"spec", "method", "segments", "length", "flips", "probability",
                        "reached_nominal", "wall_s"}
    assert doc["method"] == "shortest" and doc["reached_nominal"] and doc["probability"] is None
    assert math.isclose(sum(length for _, length in doc["segments"]), doc["length"])
    assert figure.stat().st_size > 1000


def test_cli_plan_bad_spec_exits_2(capsys, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(spec_text(start=[0, 0, 0], workspace=[[-40, 40], [-5, 100]],
                             target={"center": [0, 70], "radius": 0}))
    assert main(["plan", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "planner.target.radius: must be a positive number" in err


def test_cli_plan_unreachable_exits_2_with_one_line(capsys, tmp_path):
    enclosed = tmp_path / "enclosed.yaml"
    ring = [[[-10, 60], [10, 60], [10, 62], [-10, 62]], [[-10, 78], [10, 78], [10, 80],
            [-10, 80]], [[-10, 60], [-8, 60], [-8, 80], [-10, 80]],
            [[8, 60], [10, 60], [10, 80], [8, 80]]]
    enclosed.write_text(spec_text(start=[0, 0, 0], workspace=[[-40, 40], [-5, 100]],
                                  target={"center": [0, 70], "radius": 3}, obstacles=ring,
                                  method="shortest"))
    assert main(["plan", str(enclosed)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the target is enclosed by obstacles" in err
