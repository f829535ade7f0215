"""Shared test fixtures: paths of the bundled and malformed specs."""
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DERIVATIONS = ROOT / "derivations"
BUNDLED_SPECS = sorted(DERIVATIONS.glob("*.yaml"))
MALFORMED_SPECS = sorted((ROOT / "tests" / "malformed").glob("*.yaml"))


@pytest.fixture(autouse=True)
def _run_from_root(monkeypatch):
    """Docstring examples and CLI calls use paths relative to the repository root."""
    monkeypatch.chdir(ROOT)
