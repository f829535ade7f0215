"""Run every stage a spec has, once, and keep what each printed (its ``to_json()``).

The report shows these documents and nothing else of ours: each table cell names the JSON
field it came from, so a test can recompute the stage and compare. A stage that does not apply
to a spec (no ``output:`` for ``design``, no ``study:`` for ``simulate``) is recorded as such,
with its one-line reason; it is not an error of the report.
"""
from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from lie_reduce.codegen import has_design
from lie_reduce.design import design as derive_design
from lie_reduce.errors import LieReduceError
from lie_reduce.mechanics import reduce
from lie_reduce.report.codegen_info import codegen_info
from lie_reduce.report.thesis import thesis_rows
from lie_reduce.spec import load_spec
from lie_reduce.studies import STUDIES, simulate
from lie_reduce.studies.registry import DEFAULT_KINDS

__all__ = ["StudyRun", "Collected", "collect", "study_kind"]


@dataclass
class StudyRun:
    """One study of the spec's ``study:`` block as ``simulate`` returned it."""

    name: str
    kind: str
    doc: dict | None                   # result.to_json()
    summary: str | None
    result: object | None              # the result object (may offer ``figures()``)
    arrays: dict = field(default_factory=dict)   # the saved trajectories (--save), if any
    error: str | None = None


@dataclass
class Collected:
    """What the stages gave for one spec in this run."""

    path: str
    spec: object
    reduction: object | None = None
    reduce: dict | None = None
    design_obj: object | None = None
    design: dict | None = None
    codegen: dict | None = None
    studies: list = field(default_factory=list)
    skipped: dict = field(default_factory=dict)    # stage -> why it does not apply / failed
    seconds: dict = field(default_factory=dict)    # stage -> wall time in this run

    @property
    def name(self) -> str:
        return self.spec.name

    def docs(self) -> dict:
        """The JSON documents by stage, the roots that table cells point into."""
        return {"reduce": self.reduce, "design": self.design, "codegen": self.codegen,
                "studies": {s.name: s.doc for s in self.studies if s.doc is not None}}

    @cached_property
    def claims(self) -> list:
        """The "thesis against lie_reduce" rows of this run (compared once, after
        :func:`collect` has filled every stage; the section and the index row read them)."""
        values = {str(s): float(v) for s, v in self.spec.parameter_values().items()}
        gain = ((self.reduce or {}).get("controller") or {}).get("gain")
        return thesis_rows(self.name, self.docs(), {"gain": gain, "values": values})


def study_kind(name: str, entry) -> str:
    """The kind of study ``name`` (its ``kind:``, the registry's default, or the name)."""
    kind = entry.get("kind") if hasattr(entry, "get") else None
    if kind:
        return str(kind)
    if name in DEFAULT_KINDS:
        return DEFAULT_KINDS[name]
    if name in STUDIES:
        return STUDIES[name].kind
    return "grid"     # simulate's default kind for a study named only in the spec


def _timed(seconds: dict, stage: str, fn, *args, **kwargs):
    t0 = time.perf_counter()
    try:
        return fn(*args, **kwargs)
    finally:
        seconds[stage] = time.perf_counter() - t0


def collect(path, *, runs: int | None = None, seed: int = 0, progress=None,
            studies=None, timing_steps: int = 200_000) -> Collected:
    """Run reduce, design, codegen and each study of ``path``'s spec; see :class:`Collected`.

    Parameters
    ----------
    path : a spec file
    runs : passed to ``simulate`` (the first N runs of each study); None: the whole study
    seed : the studies' noise seed
    progress : ``callback(message)`` for a line per stage, and ``(done, total)`` runs are
        reported as ``callback("name: done/total runs")``
    studies : names to run (default: every study of the spec's ``study:`` block)
    timing_steps : steps of the generated C controller timed for ns per step (0: no timing)
    """
    say = progress or (lambda message: None)
    spec = load_spec(path)
    out = Collected(str(path), spec)
    say(f"{spec.name}: reduce")
    try:
        out.reduction = _timed(out.seconds, "reduce", reduce, spec)
        out.reduce = out.reduction.to_json()
    except LieReduceError as exc:
        out.skipped["reduce"] = str(exc)
    if has_design(spec):
        say(f"{spec.name}: design (the regions of attraction take longest)")
        try:
            out.design_obj = _timed(out.seconds, "design", derive_design, spec)
            out.design = out.design_obj.to_json()
        except LieReduceError as exc:
            out.skipped["design"] = str(exc)
    else:
        out.skipped["design"] = "the spec has no 'output:' with a 'design:' block"
    say(f"{spec.name}: codegen")
    try:
        out.codegen = _timed(out.seconds, "codegen", codegen_info, spec, out.design_obj,
                             out.reduction, timing_steps)
    except (LieReduceError, RuntimeError) as exc:
        out.skipped["codegen"] = str(exc).splitlines()[0]
    block = spec.blocks.get("study") or {}
    names = list(block) if studies is None else [n for n in studies if n in block]
    if not names:
        out.skipped["simulate"] = "the spec has no 'study:' block"
    with tempfile.TemporaryDirectory(prefix="lie_reduce_report_") as tmp:
        for name in names:
            say(f"{spec.name}: simulate --study {name}")
            out.studies.append(_run_study(path, name, block.get(name), runs, seed, say,
                                          Path(tmp), out.seconds))
    return out


def _run_study(path, name, entry, runs, seed, say, tmp: Path, seconds) -> StudyRun:
    kind = study_kind(name, entry)
    save = tmp / f"{name}.npz"

    def runs_done(done, total):
        say(f"{name}: {done}/{total} runs")
    try:
        result = _timed(seconds, f"study {name}", simulate, os.fspath(path), study=name,
                        runs=runs, seed=seed, progress=runs_done, save=str(save))
    except (LieReduceError, ValueError) as exc:
        return StudyRun(name, kind, None, None, None, error=str(exc).splitlines()[0])
    doc = result.to_json()
    for key in ("saved", "figure"):   # temporary paths, not results
        doc.pop(key, None)
    arrays = {}
    if save.is_file():
        with np.load(save, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    summary = result.summary() if hasattr(result, "summary") else None
    return StudyRun(name, kind, doc, summary, result, arrays)
