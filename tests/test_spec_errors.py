"""Every malformed spec in tests/malformed gives exit code 2 and one line naming the field.

Each file states what it expects in its first lines: ``# expect: REGEX`` and, where the
problem sits in one field, ``# field: FIELD``.
"""
import re
import subprocess
import sys

import pytest

from lie_reduce.__main__ import main
from conftest import MALFORMED_SPECS, ROOT


def _expectation(path):
    expect, field = None, None
    for line in path.read_text().splitlines()[:3]:
        if line.startswith("# expect: "):
            expect = line[len("# expect: "):]
        elif line.startswith("# field: "):
            field = line[len("# field: "):]
    return expect, field


def test_corpus_is_large_enough():
    assert len(MALFORMED_SPECS) >= 30


@pytest.mark.parametrize("path", MALFORMED_SPECS, ids=lambda p: p.stem)
def test_malformed_spec_is_one_line_exit_2(path, capsys):
    expect, field = _expectation(path)
    assert expect, f"{path.name} has no '# expect:' line"
    code = main(["check", str(path)])
    out, err = capsys.readouterr()
    assert code == 2
    assert out == ""                               # nothing written half way
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    message = lines[0]
    assert message.startswith(f"error: {path}"), message
    assert "Traceback" not in message and "internal error" not in message
    assert re.search(expect, message), f"{message!r} does not match {expect!r}"
    if field:
        assert f": {field}: " in message, f"{message!r} does not name field {field!r}"


@pytest.mark.parametrize("name", ["import_call", "broken_yaml_bracket", "twist_too_short"])
def test_console_script_prints_no_traceback(name):
    path = ROOT / "tests" / "malformed" / f"{name}.yaml"
    run = subprocess.run([sys.executable, "-m", "lie_reduce", "check", str(path)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2
    assert run.stdout == ""
    assert run.stderr.count("\n") == 1 and run.stderr.startswith("error: ")
    assert "Traceback" not in run.stderr


def test_spec_text_is_never_executed(tmp_path):
    target = tmp_path / "pwned"
    text = (f"name: x\ngroup: SE2\nsystem: {{inputs: {{w: [0, 0, 1]}}}}\n"
            f"task: __import__('os').system('touch {target}')\n")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    assert main(["check", str(bad)]) == 2
    assert not target.exists()


def test_missing_file_is_an_error(capsys):
    assert main(["check", "derivations/no_such_spec.yaml"]) == 2
    assert "no such file" in capsys.readouterr().err


def test_first_bad_spec_stops_before_any_output(capsys):
    good = str(ROOT / "derivations" / "cart_line.yaml")
    bad = str(MALFORMED_SPECS[0])
    assert main(["check", good, bad]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.startswith("error: ")
