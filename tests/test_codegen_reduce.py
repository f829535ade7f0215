"""``lie_reduce.codegen`` on the reduce path: the Chapter 5 controllers as C99.

For the four specs without ``output:`` / ``design:`` (cart_line, cart_circle,
needle_plane_parallel, needle_sphere) ``codegen`` generates reduce's certified static feedback
u(pi(g)) with the measurement the full pose (R row-major then p). The tests compile every
generated file with the issue's flags, compare the compiled controller with
``red.controller.inputs`` evaluated numerically at random poses (1e-12), close the loop on the
exact group exponential and watch phi fall, and keep golden files of cart_line's header and
wrapper (tests/golden/reduce/, refreshed by ``LIE_REDUCE_UPDATE_GOLDEN=1``, never by hand).
"""
import functools
import os
import shutil
import subprocess
from pathlib import Path

import casadi
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lie_reduce
from c_helpers import assert_compiles_strictly
from hostile_driver import SanitizersUnavailable, run_hostile
from lie_reduce.bridge import numeric_function
from lie_reduce.check import as_spec
from lie_reduce.codegen import CodegenError, codegen, has_design
from lie_reduce.codegen.loader import load
from lie_reduce.errors import SpecError

GOLDEN = Path(__file__).resolve().parent / "golden" / "reduce"
SPECS = ("cart_line", "cart_circle", "needle_plane_parallel", "needle_sphere")
N_MEAS = {"SE2": 6, "SE3": 12}
TOLERANCE = 1e-12
ROLES = {"header", "source", "casadi_header", "casadi_source", "makefile", "casadi_step",
         "casadi_init"}

pytestmark = pytest.mark.skipif(shutil.which("cc") is None and not os.environ.get("CC"),
                                reason="needs a C compiler")


@functools.cache
def reduction(name):
    return lie_reduce.reduce(f"derivations/{name}.yaml")


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    root = tmp_path_factory.mktemp("codegen_reduce")
    return {n: codegen(None, root / n, reduction=reduction(n)) for n in SPECS}


@pytest.fixture(scope="module")
def compiled(generated, tmp_path_factory):
    return {n: load(r, tmp_path_factory.mktemp(f"build_{n}")) for n, r in generated.items()}


class Numeric:
    """u(pi(g)) from the sympy expressions, phi(g), and the effective twists, in numpy."""

    def __init__(self, red):
        spec = red.spec
        self.group = spec.group
        _g, symbols = spec.group.symbolic_element("sympy")
        meas = list(symbols.values())
        _gain, values = spec.gain_and_values()
        self.pi = numeric_function(list(red.base.projection), meas, values)
        drift, inputs = spec.effective_system()
        self.names = list(inputs)
        self.law = numeric_function([red.controller.inputs[n] for n in self.names],
                                    list(red.base.coordinates), values)
        self.phi = numeric_function([spec.task_sympy()], meas, values)
        self.drift = numeric_function(list(drift), [], values)()
        self.twists = [numeric_function(list(inputs[n]), [], values)() for n in self.names]

    def u(self, meas):
        return self.law(*self.pi(*meas))

    def task(self, g):
        return float(self.phi(*pose(g))[0])


def pose(g):
    """The measurement of g: R row-major then p."""
    n = g.shape[0] - 1
    return np.concatenate([g[:n, :n].ravel(), g[:n, n]])


def random_pose(group, rng, scale):
    if group == "SE2":
        a = rng.uniform(-np.pi, np.pi)
        g = np.eye(3)
        g[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
        g[:2, 2] = rng.uniform(-scale, scale, 2)
    else:
        g = np.eye(4)
        g[:3, :3] = Rotation.random(random_state=rng.integers(2**31)).as_matrix()
        g[:3, 3] = rng.uniform(-scale, scale, 3)
    return g


# -- what is written ------------------------------------------------------------------------
@pytest.mark.parametrize("name", SPECS)
def test_api_and_file_set(generated, name):
    result = generated[name]
    red = reduction(name)
    up = name.upper()
    n_meas = N_MEAS[red.spec.group.name]
    assert (result.n_meas, result.n_state, result.n_input) == (
        n_meas, 1, len(red.spec.effective_system()[1]))
    assert set(result.files) == ROLES and result.observer == "none"
    header = result.files["header"].read_text()
    for line in (f"#define {up}_N_MEAS {n_meas} ", f"#define {up}_N_STATE 1 ",
                 f"#define {up}_N_INPUT 1 ", f"void {name}_init(double state[{up}_N_STATE],",
                 f"int {name}_step(double state[{up}_N_STATE], const double meas[{up}_N_MEAS],",
                 "R row-major then p", f"meas[{n_meas - 1}] = p{3 if n_meas == 12 else 2}",
                 "meas[0] = R11", "input[0] = ", "state[0] unused"):
        assert line in header, line
    if red.spec.insertion_input:
        assert "per mm of insertion" in header


@pytest.mark.parametrize("name", SPECS)
def test_every_generated_file_compiles_with_the_strict_flags(generated, name, tmp_path):
    assert_compiles_strictly(generated[name].out_dir, tmp_path)


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_makefile_builds_static_and_shared_library(generated, tmp_path):
    build = tmp_path / "build"
    shutil.copytree(generated["needle_sphere"].out_dir, build)
    proc = subprocess.run(["make", "-C", str(build)], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    assert (build / "libneedle_sphere.a").is_file() and (build / "libneedle_sphere.so").is_file()


# -- the numbers ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", SPECS)
def test_compiled_controller_is_the_reduce_controller(compiled, name):
    red = reduction(name)
    numeric = Numeric(red)
    c = compiled[name]
    rng = np.random.default_rng(5)
    scale = 250.0 if red.spec.insertion_input else 3.0
    state = c.init(np.zeros(c.n_meas))
    assert np.array_equal(state, [0.0])
    worst = 0.0
    for _ in range(200):
        g = pose(random_pose(red.spec.group.name, rng, scale))
        after, u, code = c.step(state, g)
        assert code == 0 and np.array_equal(after, state)
        expected = numeric.u(g)
        worst = max(worst, float(np.max(np.abs(np.atleast_1d(u) - expected)
                                        / np.maximum(1.0, np.abs(expected)))))
    assert worst <= TOLERANCE


@pytest.mark.parametrize("name", SPECS)
def test_casadi_serialisation_is_the_same_function(compiled, generated, name):
    step = casadi.Function.load(str(generated[name].files["casadi_step"]))
    init = casadi.Function.load(str(generated[name].files["casadi_init"]))
    rng = np.random.default_rng(1)
    g = pose(random_pose(reduction(name).spec.group.name, rng, 2.0))
    assert float(step(g)) == compiled[name].step([0.0], g)[1]
    assert float(init(g)) == 0.0


LOOPS = {  # step, steps, start: (heading or rotation vector, position)
    "cart_line": (0.01, 2000, (2.0, [0.0, 1.5])),
    "cart_circle": (0.01, 2000, (0.5, [0.4, -0.7])),
    "needle_plane_parallel": (0.5, 400, ([0.4, -0.3, 0.5], [1.0, 2.0, 3.0])),
    # u is a few rad/mm away from the sphere: a short hold (0.05 mm) keeps the loop exact
    "needle_sphere": (0.05, 2000, ([0.2, 0.1, -0.3], [-140.0, 110.0, 10.0])),
}


@pytest.mark.parametrize("name", SPECS)
def test_closed_loop_with_the_c_controller_reduces_phi(compiled, name):
    red = reduction(name)
    numeric = Numeric(red)
    group = red.spec.group
    dt, steps, (rot, p) = LOOPS[name]
    n = group.space_dim
    g = np.eye(n + 1)
    g[:n, :n] = (Rotation.from_rotvec(rot).as_matrix() if n == 3 else
                 [[np.cos(rot), -np.sin(rot)], [np.sin(rot), np.cos(rot)]])
    g[:n, n] = p
    c = compiled[name]
    state = c.init(pose(g))
    phis = [numeric.task(g)]
    for _ in range(steps):
        state, u, code = c.step(state, pose(g))
        assert code == 0
        xi = numeric.drift + sum(ui * t for ui, t in zip(np.atleast_1d(u), numeric.twists))
        g = g @ group.exp(dt * xi)
        phis.append(numeric.task(g))
    phis = np.array(phis)
    # LaSalle: phi falls to the largest invariant set, not necessarily to zero
    assert phis[-1] < 0.5 * phis[0], (phis[0], phis[-1])
    assert np.all(np.diff(phis) <= 1e-6 * phis[0] + 1e-12)  # non-increasing up to the hold


@pytest.mark.parametrize("name", SPECS)
def test_non_finite_measurement_returns_1_and_writes_nothing(compiled, name):
    c = compiled[name]
    state = c.init(np.zeros(c.n_meas))
    for bad in (np.nan, np.inf, -np.inf):
        for i in (0, c.n_meas - 1):
            g = pose(np.eye(4 if c.n_meas == 12 else 3))
            g[i] = bad
            after, u, code = c.step(state, g)
            assert code == 1 and np.array_equal(after, state) and np.isnan(u)


# -- dispatch ---------------------------------------------------------------------------------
def test_a_design_spec_keeps_the_design_path():
    assert has_design(as_spec("derivations/needle_planar.yaml"))
    assert not any(has_design(as_spec(f"derivations/{n}.yaml")) for n in SPECS)


NO_CONTROLLER = """\
name: no_controller
group: SE2
system:
  drift: [1, 0, 0]
  inputs:
    w: [0, 0, 1]
task: p[0]**2 + p[1]**2 + (1 - R[0, 0])
"""


def test_neither_design_nor_certified_controller_is_a_spec_error(tmp_path):
    with pytest.raises(CodegenError, match="design:") as info:
        codegen(NO_CONTROLLER, tmp_path / "out")
    assert isinstance(info.value, SpecError)
    assert "lie-reduce reduce" in str(info.value) and "output:" in str(info.value)
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_observer_option_is_refused_on_the_reduce_path(tmp_path):
    with pytest.raises(CodegenError, match="observer"):
        codegen(None, tmp_path, reduction=reduction("cart_line"), observer="ekf")


def test_codegen_from_a_path_takes_the_reduce_path(tmp_path):
    result = codegen("derivations/cart_line.yaml", tmp_path, serialise=False)
    assert result.n_meas == 6 and "casadi_step" not in result.files


# -- golden files -----------------------------------------------------------------------------
@pytest.mark.parametrize("role", ["header", "source"])
def test_golden(generated, role):
    path = generated["cart_line"].files[role]
    golden = GOLDEN / path.name
    if os.environ.get("LIE_REDUCE_UPDATE_GOLDEN") == "1":
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(path.read_text())
    assert golden.is_file(), f"no {golden}: run with LIE_REDUCE_UPDATE_GOLDEN=1"
    assert path.read_text() == golden.read_text(), \
        f"{path.name} differs from {golden}; if intended, refresh with LIE_REDUCE_UPDATE_GOLDEN=1"


def test_non_finite_result_returns_2_and_writes_nothing(compiled):
    """Finite but huge: r1 = R11 p1 + R21 p2 overflows for cart_circle."""
    c = compiled["cart_circle"]
    state = c.init(np.zeros(c.n_meas))
    after, u, code = c.step(state, [1.0, 0.0, 1.0, 0.0, 1e308, 1e308])
    assert code == 2 and np.array_equal(after, state) and np.isnan(u)


@pytest.mark.parametrize("name", SPECS)
def test_a_million_hostile_steps_under_address_and_undefined_sanitizers(generated, name,
                                                                        tmp_path):
    """The same driver as the needle's: every Chapter 5 controller keeps the API's promise."""
    try:
        accepted, refused = run_hostile(generated[name], tmp_path)
    except SanitizersUnavailable as exc:
        pytest.skip(f"the compiler cannot build with the sanitizers: {exc}")
    assert accepted > 200_000 and refused > 200_000


def test_the_mechanical_torque_controller_survives_a_million_hostile_steps(tmp_path):
    result = codegen(None, tmp_path / "gen", reduction=lie_reduce.reduce(
        "derivations/diffdrive_circle.yaml"))
    try:
        accepted, refused = run_hostile(result, tmp_path)
    except SanitizersUnavailable as exc:
        pytest.skip(f"the compiler cannot build with the sanitizers: {exc}")
    assert accepted > 200_000 and refused > 200_000
