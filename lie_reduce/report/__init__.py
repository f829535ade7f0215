"""The ``report`` stage: self-contained HTML reports of the derivation, design, generated code
and studies of each spec, with the thesis's figures and a "thesis against lie_reduce" table.

``report(specs, out_dir)`` runs every stage a spec has (:mod:`~lie_reduce.report.collect`),
builds the sections that apply (:data:`~lie_reduce.report.sections.SECTIONS`) and writes
``<name>.html`` per spec and ``index.html``: CSS inline, figures as PNG data URIs, mathematics
as MathML, no URL, so a report opens anywhere without a network. Every spec is read before any
stage runs (a malformed one stops the run with nothing written); each page is then written
whole as soon as its spec is done, and the index last, so a long rebuild that is interrupted
keeps the pages it finished.

Layer: above studies (it runs every stage and study of a spec), below the command line. It
may import studies and every layer below; it never imports ``__main__`` or the ``lie_reduce``
facade.

Example
-------
>>> import tempfile, lie_reduce
>>> out = lie_reduce.report(["derivations/cart_circle.yaml"], tempfile.mkdtemp())
>>> sorted(p.name for p in out.files)
['cart_circle.html', 'index.html']
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from lie_reduce._version import __version__
from lie_reduce.errors import OutputError
from lie_reduce.spec import load_spec

__all__ = ["report", "ReportResult", "build_spec_report"]


@dataclass
class ReportResult:
    """What :func:`report` wrote: ``files`` (paths) and ``collected`` (per spec name)."""

    out_dir: Path
    files: list = field(default_factory=list)
    collected: dict = field(default_factory=dict)
    html: dict = field(default_factory=dict)


def build_spec_report(collected, *, runs=None, seed=0) -> tuple:
    """(html, section titles) for one :class:`~lie_reduce.report.collect.Collected`."""
    # heavy (jinja2, matplotlib): loaded when a report is made, so ``import lie_reduce`` is not
    from lie_reduce.report.page import spec_page
    from lie_reduce.report.sections import SECTIONS
    sections = [s for s in (fn(collected) for fn in SECTIONS) if s is not None]
    titles = [t for t, _ in sections]
    page = spec_page(collected.name, getattr(collected.spec, "description", "") or "",
                     sections, version=__version__, runs_text=_runs_text(runs), seed=seed,
                     index_row=_index_row(collected, titles, runs, seed))
    return page, titles


def _index_row(c, titles, runs, seed) -> dict:
    """The page's row of the index: what it shows and how it was made."""
    return {"file": f"{c.name}.html", "name": c.name,
            "description": getattr(c.spec, "description", "") or "",
            "group": c.spec.group.name,
            "agree": f"{sum(r.agrees for r in c.claims)} / {len(c.claims)}",
            "sections": ", ".join(titles),
            "made": f"lie_reduce {__version__}, {_runs_text(runs)}, seed {seed}"}


def _runs_text(runs) -> str:
    return "every run of each study" if runs is None else f"the first {runs} runs of each study"


def _write(path: Path, text: str) -> None:
    """Whole or nothing: a temporary name, then renamed."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")   # one per writer: no race
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"{path}: cannot write: {exc.strerror}") from None


def report(specs, out_dir, *, runs: int | None = None, seed: int = 0, progress=None,
           studies=None, timing_steps: int = 200_000) -> ReportResult:
    """Write ``out_dir/<name>.html`` for each spec file and ``out_dir/index.html``, which lists
    every report in ``out_dir`` (these and any written before).

    Parameters
    ----------
    specs : spec file paths (one path is accepted too)
    out_dir : folder to write (created if missing)
    runs : the first N runs of each study (None: whole studies, as the thesis's)
    seed : noise seed of the studies
    progress : optional ``callback(message)``, one line per stage and study progress
    studies : names of the studies to run (default: every study in each spec's ``study:``)
    timing_steps : steps timed for the generated controller's ns per step (0: no timing)
    """
    # heavy (every stage, the studies, jinja2): loaded when a report is made
    from lie_reduce.report.collect import collect
    from lie_reduce.report.page import index_page, index_rows
    if isinstance(specs, (str, os.PathLike)):
        specs = [specs]
    for path in specs:        # a malformed spec fails here, before hours of studies
        load_spec(path)
    out = Path(out_dir)
    result = ReportResult(out)
    for path in specs:
        c = collect(path, runs=runs, seed=seed, progress=progress, studies=studies,
                    timing_steps=timing_steps)
        page, _titles = build_spec_report(c, runs=runs, seed=seed)
        out.mkdir(parents=True, exist_ok=True)
        _write(out / f"{c.name}.html", page)
        result.files.append(out / f"{c.name}.html")
        result.collected[c.name] = c
        result.html[c.name] = page
    out.mkdir(parents=True, exist_ok=True)
    # every report in the folder, also those of earlier runs: rebuilding one spec's page
    # keeps the others listed
    _write(out / "index.html", index_page(index_rows(out), version=__version__))
    result.files.append(out / "index.html")
    return result
