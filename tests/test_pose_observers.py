"""The dead-beat SO(3) observer of thesis 4.2 and its study (Figure 4.1), issue 7.

No design is needed here: the samples come from the spec's system stepped by the group
exponential (:class:`~lie_reduce.observers.system.SampledSystem`), the truth from random
rotations, and every check compares with an independent computation.
"""
import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lie_reduce
from lie_reduce.__main__ import main
from lie_reduce.groups import SE3
from lie_reduce.observers.deadbeat import (DegenerateSamples, cumulative, displacements,
                                           estimate_initial_rotation, geodesic_angle,
                                           project_to_rotations, rotations_along,
                                           thesis_error_4_5, translations)
from lie_reduce.studies.deadbeat import random_rotations, run_deadbeat
from lie_reduce.observers.system import SampledSystem, counter_uniform
from lie_reduce.simulation import rng

SPEC = "derivations/needle_observer.yaml"


def needle(kappa="1/122"):
    text = open(SPEC).read().replace("kappa: 1/122 ", f"kappa: {kappa} ")
    return lie_reduce.parse_spec(text)


def samples(system, spins, g0):
    """True positions p(0..N) and Ubar(1..N) for one spin rate per sample."""
    Ubar = cumulative([system.increment([w]) for w in spins])
    positions = [g0[:3, 3]] + [(g0 @ U)[:3, 3] for U in Ubar]
    return np.array(positions), Ubar


@pytest.mark.parametrize("kappa", ["1/122", "1/40"])
def test_three_noise_free_samples_give_R0_to_1e_9(kappa):
    system = SampledSystem.from_spec(needle(kappa))
    for seed, g0_twist in enumerate(np.random.default_rng(1).normal(size=(5, 6))):
        g0 = SE3.exp(g0_twist)
        p, Ubar = samples(system, [0.035, -0.02], g0)     # three samples, not collinear
        R0 = estimate_initial_rotation(displacements(p), translations(Ubar))
        assert geodesic_angle(g0[:3, :3], R0) < 1e-9
        # and R(k) by (4.2)
        for Rk, U in zip(rotations_along(R0, Ubar), Ubar):
            assert geodesic_angle((g0 @ U)[:3, :3], Rk) < 1e-9


def test_planar_arc_is_rank_two_and_completed_by_cross_products():
    system = SampledSystem.from_spec(needle())
    g0 = SE3.exp(np.array([1.0, -2.0, 0.5, 0.4, -0.3, 1.1]))
    p, Ubar = samples(system, [0.0] * 6, g0)               # no spin: the arc is planar
    Q, P = translations(Ubar), displacements(p)
    s = np.linalg.svd(Q, compute_uv=False)
    assert s[2] < 1e-12 * s[0]                            # rank two
    R0 = estimate_initial_rotation(P, Q)
    assert geodesic_angle(g0[:3, :3], R0) < 1e-9
    # the plain least squares without the completion misses the normal direction
    plain = project_to_rotations(P @ np.linalg.pinv(Q))
    assert geodesic_angle(g0[:3, :3], plain) > 1e-3 or np.linalg.det(P @ np.linalg.pinv(Q)) < 1e-9


def test_collinear_samples_are_a_clear_error():
    # a straight insertion (a needle without bevel): every displacement lies on one line
    system = SampledSystem(SE3, np.array([0, 0, 1.0, 0, 0, 0]), np.array([[0, 0, 0, 0, 0, 1.0]]),
                           ("w",), 1.0)
    p, Ubar = samples(system, [0.0, 0.0, 0.0], np.eye(4))
    with pytest.raises(DegenerateSamples, match="collinear"):
        estimate_initial_rotation(displacements(p), translations(Ubar))
    # the thesis's footnote (1): a plain arc sampled at pi/kappa: the far end, then back home
    kappa = 1 / 122
    half = SampledSystem.from_spec(needle(), step=np.pi / kappa)
    p, Ubar = samples(half, [0.0, 0.0], np.eye(4))
    with pytest.raises(DegenerateSamples, match="span 1 direction"):
        estimate_initial_rotation(displacements(p), translations(Ubar))
    with pytest.raises(ValueError, match="non-finite"):
        estimate_initial_rotation(np.full((3, 2), np.nan), np.eye(3)[:, :2])


def test_geodesic_angle_and_the_sign_slip_in_4_5():
    R = Rotation.random(20, random_state=3)
    for Ra, Rb in zip(R[:10], R[10:]):
        expected = (Ra * Rb.inv()).magnitude()
        assert geodesic_angle(Ra.as_matrix(), Rb.as_matrix()) == pytest.approx(expected, abs=1e-12)
    # tiny angles stay exact (arccos of the trace would give ~1e-8 at best)
    small = Rotation.from_rotvec([3e-11, -1e-11, 2e-11]).as_matrix()
    assert geodesic_angle(small, np.eye(3)) == pytest.approx(np.sqrt(14) * 1e-11, rel=1e-4)
    # (4.5) as printed is pi at zero error and 0 at a half turn: the sign of its numerator is off
    assert thesis_error_4_5(np.eye(3), np.eye(3)) == pytest.approx(np.pi)
    half_turn = Rotation.from_rotvec([0, 0, np.pi]).as_matrix()
    assert thesis_error_4_5(half_turn, np.eye(3)) == pytest.approx(0.0, abs=1e-6)
    assert geodesic_angle(half_turn, np.eye(3)) == pytest.approx(np.pi)


def test_projection_keeps_det_plus_one():
    M = np.diag([1.0, 1.0, -1.0]) @ Rotation.random(random_state=4).as_matrix()
    R = project_to_rotations(M)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)


def test_vectorised_noise_is_the_campaigns_and_rotations_are_uniform():
    block = counter_uniform(7, [0, 3, 11], 5, 2.5)
    for row, run in zip(block, (0, 3, 11)):
        assert np.array_equal(row, rng.uniform_noise(7, run, 5, 2.5))
    R = random_rotations(0, 4000)
    assert np.allclose(np.einsum("nij,nkj->nik", R, R), np.eye(3), atol=1e-12)
    # the mean of a uniform rotation is zero, and its angle has mean pi/2 + 2/pi
    assert np.abs(R.mean(axis=0)).max() < 0.05
    angles = Rotation.from_matrix(R).magnitude()
    assert angles.mean() == pytest.approx(np.pi / 2 + 2 / np.pi, abs=0.03)


def test_figure_4_1_curves_fall_with_insertion_and_rise_with_noise():
    entry = {"noise_mm": [0.01, 10], "noise_levels": 5,
             "insertion": ["1/(4*kappa)", "1/kappa", "2/kappa"], "runs": 20}
    result = run_deadbeat(needle(), "deadbeat", entry, runs=None, seed=2, progress=None,
                          save=None)
    doc = result.to_json()
    assert set(doc) >= {"noise_mm", "insertion_mm", "error_deg"}
    E = np.array(doc["error_deg"])
    assert E.shape == (3, 5) and doc["insertion_mm"] == [30.0, 122.0, 244.0]
    assert np.all(np.diff(E, axis=1) > 0)           # more noise, larger error
    assert np.all(np.diff(E, axis=0) < 0)           # longer insertion, smaller error
    assert E[-1, 0] < 0.1                           # 2/kappa at +-0.01 mm: a good estimate


def test_deadbeat_study_from_the_cli(capsys, tmp_path):
    assert main(["simulate", SPEC, "--study", "deadbeat", "--runs", "3", "--json",
                 "--save", str(tmp_path / "db.npz")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["noise_mm"]) == 13 and doc["noise_mm"][8] == pytest.approx(1.0)
    assert len(doc["error_deg"]) == len(doc["insertion_mm"]) == 5
    assert (tmp_path / "db.npz").exists() and (tmp_path / "db.png").stat().st_size > 1000


def test_bad_deadbeat_entries_name_the_field():
    with pytest.raises(lie_reduce.errors.SpecError, match="study.deadbeat.*unknown field"):
        run_deadbeat(needle(), "deadbeat", {"noise": 1}, runs=1, seed=0, progress=None,
                     save=None)
    with pytest.raises(lie_reduce.errors.SpecError, match="0 < low < high"):
        run_deadbeat(needle(), "deadbeat", {"noise_mm": [1, 0.1]}, runs=1, seed=0,
                     progress=None, save=None)


def test_constrained_least_squares_is_exact_and_beats_projection_on_short_insertions():
    system = SampledSystem.from_spec(needle())
    g0 = SE3.exp(np.array([0.5, 1.0, -2.0, -0.7, 0.2, 0.9]))
    for spins in ([0.035] * 3, [0.0] * 4):                    # rank three and rank two
        p, Ubar = samples(system, spins, g0)
        R0 = estimate_initial_rotation(displacements(p), translations(Ubar), method="constrained")
        assert geodesic_angle(g0[:3, :3], R0) < 1e-9
    entry = {"noise_mm": [0.1, 1], "noise_levels": 2, "insertion": ["1/(4*kappa)"], "runs": 40}
    err = {m: np.array(run_deadbeat(needle(), "deadbeat", {**entry, "method": m}, runs=None,
                                    seed=1, progress=None, save=None).error_deg)
           for m in ("projected", "constrained")}
    assert np.all(err["constrained"] < err["projected"] / 2)
    with pytest.raises(ValueError, match="unknown method"):
        estimate_initial_rotation(np.eye(3), np.eye(3), method="svd")
