"""``lie_reduce.codegen``: the generated C99 controller of the planar needle design.

Compiles every generated file with the issue's flags, runs a sanitizer-instrumented C driver
over a million hostile measurements, compares the hand-written part of the output with
golden files, and closes the loop on the exact SE(3) needle plant with the compiled
controller and with the Python reference, which must give the same inputs to 1e-12.

Golden files (tests/golden/<observer>/) are refreshed by running the tests with
``LIE_REDUCE_UPDATE_GOLDEN=1``, never by hand.
"""
import functools
import os
import shutil
import subprocess
import sys
from pathlib import Path

import casadi
import numpy as np
import pytest

import lie_reduce
from hostile_driver import SanitizersUnavailable, run_hostile
from c_helpers import assert_compiles_strictly, cc
from lie_reduce.codegen import CFLAGS, CasadiController, CodegenConfig, codegen
from lie_reduce.codegen.functions import bound_expressions, controller_functions
from lie_reduce.codegen.loader import load
from lie_reduce.design.reference import ReferenceController, _bounds
from needle_loop import insert

GOLDEN = Path(__file__).resolve().parent / "golden"
OBSERVERS = ("ekf", "luenberger")
SIL_TOLERANCE = 1e-12

pytestmark = pytest.mark.skipif(shutil.which("cc") is None and not os.environ.get("CC"),
                                reason="needs a C compiler")


@functools.cache
def planar():
    return lie_reduce.design("derivations/needle_planar.yaml", regions=False)  # not used here


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    root = tmp_path_factory.mktemp("codegen")
    return {obs: codegen(None, root / obs, design=planar(), observer=obs) for obs in OBSERVERS}


@pytest.fixture(scope="module")
def compiled(generated, tmp_path_factory):
    return {obs: load(r, tmp_path_factory.mktemp(f"build_{obs}")) for obs, r in generated.items()}


# -- what is written, and that it compiles -------------------------------------------------
def test_default_observer_is_the_designs(tmp_path):
    result = codegen(None, tmp_path, design=planar(), serialise=False)
    assert result.observer == planar().options.observer == "ekf"
    assert "casadi_step" not in result.files


def test_api_as_the_issue_states(generated):
    header = generated["ekf"].files["header"].read_text()
    for line in ("#define NEEDLE_PLANAR_N_MEAS 1 ", "#define NEEDLE_PLANAR_N_STATE 10 ",
                 "#define NEEDLE_PLANAR_N_INPUT 1 ", "void needle_planar_init(double state["
                 "NEEDLE_PLANAR_N_STATE],", "int needle_planar_step(double state["
                 "NEEDLE_PLANAR_N_STATE], const double meas[NEEDLE_PLANAR_N_MEAS],",
                 "in mm", "rad per mm"):
        assert line in header
    assert generated["luenberger"].n_state == 4
    assert generated["ekf"].state_layout[-1] == "u_held"


@pytest.mark.parametrize("observer", OBSERVERS)
def test_every_generated_file_compiles_with_the_strict_flags(generated, observer, tmp_path):
    assert_compiles_strictly(generated[observer].out_dir, tmp_path)


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_makefile_builds_static_and_shared_library(generated, tmp_path):
    build = tmp_path / "build"
    shutil.copytree(generated["ekf"].out_dir, build)
    proc = subprocess.run(["make", "-C", str(build)], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    assert (build / "libneedle_planar.a").is_file() and (build / "libneedle_planar.so").is_file()
    assert "-std=c99 -Wall -Wextra -Werror -pedantic -O2" in proc.stdout
    # the static library links into a program with nothing but libm
    (tmp_path / "main.c").write_text(
        '#include "needle_planar.h"\nint main(void) { double s[NEEDLE_PLANAR_N_STATE], '
        'y = 1.0, u = 0.0; needle_planar_init(s, &y); return needle_planar_step(s, &y, &u); }\n')
    cc(*CFLAGS, f"-I{build}", str(tmp_path / "main.c"), str(build / "libneedle_planar.a"),
        "-lm", "-o", str(tmp_path / "main"))
    assert subprocess.run([str(tmp_path / "main")]).returncode == 0
    nm = subprocess.run(["nm", str(build / "libneedle_planar.a")], capture_output=True,
                        text=True)
    if nm.returncode == 0:  # no writable statics (.data / .bss symbols), no malloc
        kinds = {line.split()[-2] for line in nm.stdout.splitlines() if len(line.split()) >= 2}
        assert not kinds & set("bBdD"), nm.stdout
        assert "malloc" not in nm.stdout and "calloc" not in nm.stdout


@pytest.mark.parametrize("observer", OBSERVERS)
def test_casadi_serialisation_is_the_same_function(generated, observer):
    result = generated[observer]
    step = casadi.Function.load(str(result.files["casadi_step"]))
    init = casadi.Function.load(str(result.files["casadi_init"]))
    state = np.asarray(init(0.7)).ravel()
    ours = CasadiController(controller_functions(planar(), observer))
    assert np.array_equal(state, ours.init(0.7))
    nxt, u = step(state, 0.5)
    assert np.array_equal(np.asarray(nxt).ravel(), ours.step(state, 0.5)[0])


def test_config_rejects_unknown_observer():
    with pytest.raises(ValueError, match="unknown observer"):
        CodegenConfig(observer="particle")


# -- golden files ---------------------------------------------------------------------------
@pytest.mark.parametrize("observer", OBSERVERS)
@pytest.mark.parametrize("role", ["header", "source"])
def test_golden(generated, observer, role):
    path = generated[observer].files[role]
    golden = GOLDEN / observer / path.name
    if os.environ.get("LIE_REDUCE_UPDATE_GOLDEN") == "1":
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(path.read_text())
    assert golden.is_file(), f"no {golden}: run with LIE_REDUCE_UPDATE_GOLDEN=1"
    assert path.read_text() == golden.read_text(), \
        f"{path.name} differs from {golden}; if intended, refresh with LIE_REDUCE_UPDATE_GOLDEN=1"


# -- hostile measurements under the sanitizers ---------------------------------------------
@pytest.mark.parametrize("observer", OBSERVERS)
def test_a_million_hostile_steps_under_address_and_undefined_sanitizers(generated, observer,
                                                                        tmp_path):
    try:
        accepted, refused = run_hostile(generated[observer], tmp_path,
                                        limit=planar().options.input_limit)
    except SanitizersUnavailable as exc:
        pytest.skip(f"the compiler cannot build with the sanitizers: {exc}")
    print(f"\n{observer}: {accepted} accepted, {refused} refused", file=sys.stderr)
    assert accepted > 50_000 and refused > 200_000


# -- in the loop ----------------------------------------------------------------------------
STARTS = [(-3.0, 2.0, 15.0, 0), (3.0, -10.0, 30.0, 1), (-1.5, 8.0, -25.0, 2), (0.5, 0.0, 0.0, 3),
          (2.5, 10.0, -30.0, 4)]
SIL_RESULTS = {}


@pytest.mark.parametrize("observer", OBSERVERS)
def test_software_in_the_loop_matches_the_python_reference(compiled, observer):
    reference = ReferenceController(planar(), observer)
    worst = 0.0
    for x0, pitch, roll, seed in STARTS:
        x_ref, u_ref = insert(reference, x0, np.radians(pitch), np.radians(roll), seed)
        x_c, u_c = insert(compiled[observer], x0, np.radians(pitch), np.radians(roll), seed)
        worst = max(worst, float(np.max(np.abs(u_c - u_ref))))
        assert abs(x_c - x_ref) <= 1e-9
    SIL_RESULTS[observer] = worst
    print(f"\nSIL {observer}: max |u_C - u_reference| = {worst:.3g} over "
          f"{len(STARTS)} insertions of 120 mm", file=sys.stderr)
    assert worst <= SIL_TOLERANCE


@pytest.mark.parametrize("observer", OBSERVERS)
def test_compiled_c_equals_the_casadi_function(compiled, generated, observer):
    python = CasadiController(controller_functions(planar(), observer))
    _, u_py = insert(python, -3.0, np.radians(2), np.radians(15), 0)
    _, u_c = insert(compiled[observer], -3.0, np.radians(2), np.radians(15), 0)
    assert np.max(np.abs(u_c - u_py)) <= 1e-15


def test_ekf_loop_converges_with_the_compiled_controller(compiled):
    x_end, inputs = insert(compiled["ekf"], -3.0, np.radians(2), np.radians(15), 0)
    assert abs(x_end) <= 1.0 and np.max(np.abs(inputs)) <= 0.5


def test_two_controllers_side_by_side_do_not_interfere(compiled):
    """Two EKF memories and a Luenberger one, stepped interleaved in one process."""
    alone = {}
    for key, (obs, seed) in {"a": ("ekf", 0), "b": ("ekf", 1), "c": ("luenberger", 2)}.items():
        alone[key] = insert(compiled[obs], -3.0 + seed, np.radians(2), np.radians(15), seed)[1]
    rng = np.random.default_rng(9)
    ys = {k: rng.uniform(-3, 3, 120) for k in "abc"}
    ctl = {"a": compiled["ekf"], "b": compiled["ekf"], "c": compiled["luenberger"]}

    def run(order):
        mem = {k: ctl[k].init(ys[k][0]) for k in "abc"}
        out = {k: [] for k in "abc"}
        for i in range(120):
            for k in order:
                mem[k], u, code = ctl[k].step(mem[k], ys[k][i])
                out[k].append(u)
        return {k: np.array(v) for k, v in out.items()}

    one_by_one = {k: run(k)[k] for k in "abc"}
    together = run("abc")
    for k in "abc":
        assert np.array_equal(one_by_one[k], together[k])
    assert alone["a"].shape == (120,)


@pytest.mark.parametrize("observer", OBSERVERS)
def test_non_finite_measurement_leaves_state_untouched(compiled, observer):
    c = compiled[observer]
    state = c.init(0.5)
    state, u, code = c.step(state, 0.4)
    for bad in (np.nan, np.inf, -np.inf):
        after, u2, code = c.step(state, bad)
        assert code == 1 and np.array_equal(after, state) and np.isnan(u2)
    assert np.array_equal(c.init(np.nan), c.init(0.0))


def test_saturation_bounds_are_the_references():
    design = planar()
    fl = design.linearization
    ours = bound_expressions(fl, design.options.s_limit)
    theirs = _bounds(fl, design.options.s_limit, design.values)
    rng = np.random.default_rng(3)
    for j, (a, b) in enumerate(zip(ours, theirs)):
        assert (a is None) == (b is None)
        if a is None:
            continue
        f = lie_reduce.bridge.numeric_function(list(a), fl.s_symbols[:j], design.values)
        for _ in range(20):
            s = rng.uniform(-0.9, 0.9, j)
            assert np.allclose(f(*s), b(*s), rtol=0, atol=1e-15)
