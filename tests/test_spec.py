"""Reading the bundled specs and the meaning of each field."""
import json

import pytest
import sympy as sp

import lie_reduce
from lie_reduce.__main__ import main
from lie_reduce.spec import load_spec, parse_spec
from conftest import BUNDLED_SPECS

EXPECTED_GROUPS = {"cart_line": "SE2", "cart_circle": "SE2", "needle_plane_parallel": "SE3",
                   "needle_sphere": "SE3", "needle_planar": "SE3"}


def test_the_thesis_systems_are_bundled():
    assert {p.stem for p in BUNDLED_SPECS} >= set(EXPECTED_GROUPS)


@pytest.mark.parametrize("path", BUNDLED_SPECS, ids=lambda p: p.stem)
def test_bundled_spec_loads(path):
    spec = load_spec(path)
    assert spec.name == path.stem
    if spec.name in EXPECTED_GROUPS:
        assert spec.group.name == EXPECTED_GROUPS[spec.name]
    phi = spec.task_sympy()
    assert phi.free_symbols, "a task must depend on something"


def test_check_cli_on_every_bundled_spec(capsys):
    assert main(["check", *map(str, BUNDLED_SPECS)]) == 0
    out = capsys.readouterr().out
    for path in BUNDLED_SPECS:
        assert path.stem in out


def test_check_json(capsys):
    assert main(["check", "derivations/needle_planar.yaml", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["group"] == "SE3" and doc["dimension"] == 6
    assert doc["parameters"]["kappa"]["unit"].startswith("1/mm")
    assert doc["parameters"]["kappa"]["value"] == pytest.approx(1 / 122)
    assert doc["chart"].startswith("zyx_fixed")
    assert doc["output"] == ["p1"]


def test_insertion_time_moves_v_into_the_drift():
    spec = load_spec("derivations/needle_planar.yaml")
    drift, inputs = spec.effective_system()
    kappa = sp.Symbol("kappa", real=True)
    assert list(drift) == [0, 0, 1, kappa, 0, 0]
    assert list(inputs) == ["w"] and list(inputs["w"]) == [0, 0, 0, 0, 0, 1]


def test_task_of_cart_line_is_the_thesis_one():
    spec = load_spec("derivations/cart_line.yaml")
    R11, p2 = sp.symbols("R11 p2", real=True)
    assert sp.expand(spec.task_sympy() - (1 - R11 + p2 ** 2 / 2)) == 0


def test_parameter_constant_expression_and_unit():
    spec = load_spec("derivations/needle_sphere.yaml")
    assert spec.parameters["kappa"].value == pytest.approx(1 / 122)
    assert spec.parameters["rho"].unit == "mm, sphere radius"


def test_projection_vector_expression_is_flattened():
    spec = parse_spec("name: c\ngroup: SE2\nsystem: {inputs: {w: [0, 0, 1]}}\n"
                      "task: norm(p)\nprojection: R.T @ p\n")
    assert len(spec.projection) == 2
    assert all(e.shape == () for e in spec.projection)


def test_so_groups_have_no_position():
    with pytest.raises(lie_reduce.SpecError, match="unknown name 'p'"):
        parse_spec("name: att\ngroup: SO3\nsystem: {inputs: {w: [1, 0, 0]}}\ntask: p[0]\n")
    spec = parse_spec("name: att\ngroup: SO3\nsystem: {inputs: {w: [1, 0, 0]}}\n"
                      "task: 1 - e3.T @ R @ e3\n")
    assert spec.group.tangent_dim == 3


def test_spec_is_immutable():
    spec = load_spec("derivations/cart_circle.yaml")
    with pytest.raises(AttributeError):
        spec.name = "other"
    with pytest.raises(TypeError):
        spec.parameters["rho"] = 2


def test_error_names_file_line_and_field(tmp_path):
    bad = tmp_path / "cart.yaml"
    bad.write_text("name: cart\ngroup: SE2\nparameters: {k: 1}\n"
                   "system: {inputs: {w: [0, 0, 1]}}\ntask: q\n")
    with pytest.raises(lie_reduce.SpecError) as info:
        load_spec(bad)
    err = info.value
    assert (err.file, err.field, err.line) == (str(bad), "task", 5)
    assert str(err) == (f"{bad}:5: task: unknown name 'q' (known: R, p, e1, e2, k) in 'q'")


def test_version_and_help(capsys):
    assert main(["--version"]) == 0
    assert lie_reduce.__version__ in capsys.readouterr().out
    assert main(["--help"]) == 0
    assert "check" in capsys.readouterr().out
