#!/usr/bin/env python3
"""Are the outputs of two revisions byte-identical (timings aside)? Issue 18's behaviour check.

    python tests/outputs/compare_outputs.py [--base main] [--head REV] [--jobs 2] [--runs 2]
        [--specs NAME ...] [--report-specs NAME ...] [--keep]

For the base revision (default ``main``) the script makes a temporary detached worktree
(``git worktree add --detach`` under a temporary folder, removed at the end with
``git worktree remove --force``); the head is another such worktree when ``--head REV`` is
given, else a snapshot of this working tree (its ``lie_reduce/`` and ``derivations/``, tracked
and untracked-but-not-ignored files, copied once at the start, so that edits made while the
check runs cannot mix two states into one side). Each side runs its own code as
``python -m lie_reduce`` with ``PYTHONPATH=<tree>`` and the tree as working folder; before any
command, each side prints the ``lie_reduce.__file__`` it imports and the script stops if that
file is not inside the tree (the venv's editable install must not shadow it).

What is compared, for every bundled spec ``derivations/*.yaml`` (of either side; a spec that
only one side has is a difference):

- ``reduce SPEC --json`` and ``design SPEC --json``: exit code, and stdout on success or the
  one-line error (the last ``error:`` line of stderr) on failure;
- ``codegen SPEC -o DIR --json``: the same, and every file written in DIR byte for byte (a file
  that only one side writes is a difference);
- ``report SPEC -o DIR --runs N`` for the ``--report-specs`` (default: cart_circle,
  diffdrive_circle, needle_planar): the report's numbers, i.e. every element with a
  ``data-src`` (the JSON field it shows) with its ``data-value`` and text, in page order; and
  the whole page and ``index.html`` with the masks below (figures included, as PNG data).

Normalised or masked before comparing, the same way on both sides:

- the tree's absolute path becomes ``<TREE>`` and the side's output folder ``<OUT>`` (codegen's
  ``--json`` names the files it wrote by absolute path; errors may name paths);
- wall times: the JSON fields in ``WALL_KEYS`` (``wall_s``, ``setup_s``, ``ns_per_step``) at any
  depth; in a report, every element marked ``data-kind="timing"`` (the report's own mark for
  numbers that measure this machine: wall times, ns per step, threads, backend), the
  "Stage wall times in this run" sentence, and the wall time in each study's one-line summary
  (the paragraph under the study's heading: ``..., 6.3 s``, ``..., 0.001 s; saved ...``,
  ``..., 0.010 s [groups]`` or ``... (0.12 s)``); and the temporary folder
  (``lie_reduce_report_*``) in which the report saves a study's trajectories, named in that
  summary.

Both sides run with ``PYTHONHASHSEED=0``, one BLAS/OpenMP thread, ``MPLBACKEND=Agg`` and their
own ``LIE_REDUCE_CACHE`` (the compiled-campaign cache is keyed by a hash of the C, but a side
must not even be able to reuse the other's build). At most two commands run at once
(``--jobs``, capped at 2: the machine has two cores).

The table is for people (command, spec, same/different and why); the LAST line is one JSON
object with the counts; the exit code is 1 on any difference, 2 when the check itself cannot
run (no such revision, shadowed import). Not collected by pytest (``python_files`` is
``test_*.py``).
"""
from __future__ import annotations

import argparse
import html
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: JSON fields that are wall times (or per-step CPU times) of this machine, masked at any depth
WALL_KEYS = frozenset({"wall_s", "setup_s", "ns_per_step"})
DEFAULT_REPORT_SPECS = ("cart_circle", "diffdrive_circle", "needle_planar")
MASK = "<masked>"
#: a command that runs longer than this is stopped and compared as "timeout"
TIMEOUT_S = 1800


class CheckError(Exception):
    """The check cannot run (bad revision, shadowed import): exit 2."""


# --- the two trees ---------------------------------------------------------------------------

def _git(*args, cwd=ROOT) -> str:
    out = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True)
    if out.returncode != 0:
        raise CheckError(f"git {' '.join(args)}: {out.stderr.strip() or out.returncode}")
    return out.stdout


def add_worktree(rev: str, where: Path) -> str:
    """A detached worktree of ``rev`` at ``where``; returns the commit it checked out."""
    commit = _git("rev-parse", "--verify", f"{rev}^{{commit}}").strip()
    _git("worktree", "add", "--detach", "--quiet", str(where), commit)
    return commit


def snapshot_working_tree(where: Path) -> int:
    """Copy this working tree's ``lie_reduce/`` and ``derivations/`` (tracked and untracked,
    not ignored) to ``where``; returns the number of files copied."""
    names = _git("ls-files", "-z", "--cached", "--others", "--exclude-standard", "--",
                 "lie_reduce", "derivations").split("\0")
    copied = 0
    for name in filter(None, names):
        src = ROOT / name
        if not src.is_file():          # deleted in the working tree but still in the index
            continue
        dst = where / name
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dst)
        copied += 1
    return copied


@dataclass
class Side:
    name: str                  # "base" or "head"
    tree: Path                 # the code and specs that run
    out: Path                  # this side's output folders
    label: str                 # what the tree is (a commit, or "working tree")

    def env(self) -> dict:
        env = dict(os.environ)
        env.pop("PYTHONSTARTUP", None)
        env.update(PYTHONPATH=str(self.tree), PYTHONHASHSEED="0", MPLBACKEND="Agg",
                   OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1",
                   LIE_REDUCE_CACHE=str(self.out / "cache"), PYTHONDONTWRITEBYTECODE="1")
        return env

    def normalise(self, text: str) -> str:
        # the output folder lies outside the tree, so the order of the two does not matter
        return text.replace(str(self.out), "<OUT>").replace(str(self.tree), "<TREE>")

    def imported_file(self) -> str:
        """``lie_reduce.__file__`` as this side's commands import it; CheckError if it is not
        this side's tree (an installed copy on sys.path before PYTHONPATH would shadow it)."""
        probe = "import lie_reduce; print(lie_reduce.__file__)"
        out = subprocess.run([sys.executable, "-c", probe], cwd=self.tree, env=self.env(),
                             capture_output=True, text=True)
        where = out.stdout.strip()
        if out.returncode != 0 or not Path(where).resolve().is_relative_to(self.tree.resolve()):
            found = where or out.stderr.strip()
            raise CheckError(f"{self.name}: lie_reduce imports from {found!r}, not from "
                             f"{self.tree}")
        return where


# --- running one command ---------------------------------------------------------------------

@dataclass
class Run:
    code: int | str            # exit code, or "timeout"
    stdout: str
    error: str                 # the one-line error of a failed command ("" on success)
    seconds: float
    files: dict = field(default_factory=dict)   # relative path -> bytes, of the output folder


def one_line_error(stderr: str) -> str:
    lines = [ln for ln in stderr.strip().splitlines() if ln.strip()]
    errors = [ln for ln in lines if ln.startswith("error:")]
    return (errors or lines or [""])[-1]


def run(side: Side, args: list, out_dir: Path | None = None) -> Run:
    if out_dir is not None:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, "-m", "lie_reduce", *args], cwd=side.tree,
                              env=side.env(), capture_output=True, text=True, timeout=TIMEOUT_S,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        # subprocess.run kills the child on timeout and waits for it
        return Run("timeout", "", f"timeout after {TIMEOUT_S} s", time.perf_counter() - started)
    seconds = time.perf_counter() - started
    error = "" if proc.returncode == 0 else side.normalise(one_line_error(proc.stderr))
    files = {}
    if out_dir is not None and out_dir.is_dir():
        for path in sorted(p for p in out_dir.rglob("*") if p.is_file()):
            files[path.relative_to(out_dir).as_posix()] = path.read_bytes()
    return Run(proc.returncode, side.normalise(proc.stdout), error, seconds, files)


def mask_json(doc):
    """``doc`` with every WALL_KEYS value replaced by MASK, at any depth."""
    if isinstance(doc, dict):
        return {k: (MASK if k in WALL_KEYS else mask_json(v)) for k, v in doc.items()}
    if isinstance(doc, list):
        return [mask_json(v) for v in doc]
    return doc


def masked_stdout(text: str) -> str:
    """JSON stdout with its wall times masked (re-serialised the same way on both sides);
    other text as it is."""
    try:
        doc = json.loads(text)
    except ValueError:
        return text
    return json.dumps(mask_json(doc), indent=2, sort_keys=False)


# --- reports ---------------------------------------------------------------------------------

class _Numbers(HTMLParser):
    """Every element with ``data-src``: (data-src, data-value, text), or masked when the
    report marks it ``data-kind="timing"``."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.cells, self._open = [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag in ("img", "br", "hr", "meta", "link", "input", "col", "wbr"):
            return                         # void elements have no end tag
        if "data-src" in a:
            self._open.append([a, []])
        else:
            self._open.append(None)

    def handle_endtag(self, tag):
        if not self._open:
            return
        top = self._open.pop()
        if top is None:
            return
        a, text = top
        if a.get("data-kind") == "timing":
            self.cells.append((a["data-src"], MASK, MASK))
        else:
            self.cells.append((a["data-src"], a.get("data-value"), "".join(text).strip()))

    def handle_data(self, data):
        for entry in self._open:
            if entry is not None:
                entry[1].append(data)


def report_numbers(page: str) -> list:
    parser = _Numbers()
    parser.feed(page)
    parser.close()
    return parser.cells


_TIMING_ELEMENT = re.compile(r'(<(\w+)[^>]*data-kind="timing"[^>]*>)(.*?)(</\2>)', re.S)
_TIMING_VALUE = re.compile(r'data-value="[^"]*"')
_STAGE_TIMES = re.compile(r"Stage wall times in this run: [^<]*")
# a study's one-line summary, the paragraph under its heading
_SUMMARY = re.compile(r'(<h3 id="study-[^"]*">.*?</h3><p>)([^<]*)(</p>)')
# its wall time: "..., 6.3 s", "..., 0.001 s; saved ...", "..., 0.010 s [per group ...]" or
# "... (0.12 s)"
_SUMMARY_TIME = re.compile(r"(\(|, )\d+(?:\.\d+)? s(?=[;)]| \[|$)")
# the report saves a study's trajectories under a fresh temporary folder (collect.py)
_REPORT_TMP = re.compile(r"lie_reduce_report_[A-Za-z0-9_]+")


def masked_page(page: str) -> str:
    def element(m):
        return _TIMING_VALUE.sub(f'data-value="{MASK}"', m.group(1)) + MASK + m.group(4)

    def summary(m):
        return m.group(1) + _SUMMARY_TIME.sub(rf"\1{MASK} s", m.group(2)) + m.group(3)
    page = _TIMING_ELEMENT.sub(element, page)
    page = _SUMMARY.sub(summary, page)
    page = _REPORT_TMP.sub("lie_reduce_report_<TMP>", page)
    return _STAGE_TIMES.sub(f"Stage wall times in this run: {MASK}", page)


# --- the comparison --------------------------------------------------------------------------

@dataclass
class Row:
    command: str
    spec: str
    same: bool
    detail: str = ""


def _first_difference(a: str, b: str) -> str:
    """Where two texts first differ, as a short 'line N col M: ... | ...'."""
    la, lb = a.splitlines(), b.splitlines()
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            # a report's line can be thousands of characters: show where in it they part
            at = next((k for k, (p, q) in enumerate(zip(x, y)) if p != q), min(len(x), len(y)))
            lo = max(0, at - 25)
            return f"line {i + 1} col {at + 1}: {x[lo:at + 35]!r} | {y[lo:at + 35]!r}"
    return f"{len(la)} lines | {len(lb)} lines"


def compare_runs(command: str, spec: str, base: Run, head: Run) -> Row:
    """Exit code, then the one-line error (failure) or the masked stdout (success)."""
    if base.code != head.code:
        return Row(command, spec, False, f"exit {base.code} | {head.code}: "
                                         f"{base.error or '-'} | {head.error or '-'}")
    if base.code != 0:
        if base.error != head.error:
            return Row(command, spec, False, f"error {base.error!r} | {head.error!r}")
        return Row(command, spec, True, f"both exit {base.code}: {base.error[:70]}")
    a, b = masked_stdout(base.stdout), masked_stdout(head.stdout)
    if a != b:
        return Row(command, spec, False, "stdout " + _first_difference(a, b))
    return Row(command, spec, True)


def compare_files(command: str, spec: str, base: Run, head: Run, sides, text_of=None) -> list:
    """One row per file that either side wrote; ``text_of(name, text)`` masks a text file."""
    rows = []
    for name in sorted(set(base.files) | set(head.files)):
        label = f"{spec}/{name}"
        if name not in base.files or name not in head.files:
            rows.append(Row(command, label, False,
                            "only in " + ("head" if name not in base.files else "base")))
            continue
        a, b = base.files[name], head.files[name]
        try:
            ta, tb = sides[0].normalise(a.decode()), sides[1].normalise(b.decode())
            if text_of is not None:
                ta, tb = text_of(name, ta), text_of(name, tb)
            same, detail = ta == tb, "" if ta == tb else _first_difference(ta, tb)
        except UnicodeDecodeError:       # a binary file: bytes as they are
            same, detail = a == b, "" if a == b else f"{len(a)} | {len(b)} bytes"
        rows.append(Row(command, label, same, detail))
    return rows


def compare_report(spec: str, base: Run, head: Run, sides) -> list:
    rows = [compare_runs("report", spec, base, head)]
    page = f"{spec}.html"
    if page in base.files and page in head.files:
        na = report_numbers(sides[0].normalise(base.files[page].decode()))
        nb = report_numbers(sides[1].normalise(head.files[page].decode()))
        diff = [(x, y) for x, y in zip(na, nb) if x != y]
        if len(na) != len(nb) or diff:
            first = diff[0] if diff else (f"{len(na)} numbers", f"{len(nb)} numbers")
            rows.append(Row("report numbers", spec, False, f"{first[0]} | {first[1]}"[:160]))
        else:
            rows.append(Row("report numbers", spec, True, f"{len(na)} numbers"))
    rows += compare_files("report page", spec, base, head, sides,
                          text_of=lambda name, text: masked_page(text))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default="main", help="base revision (default: main)")
    parser.add_argument("--head", default=None,
                        help="head revision (default: a snapshot of this working tree)")
    parser.add_argument("--jobs", type=int, default=2, help="commands at once (at most 2)")
    parser.add_argument("--runs", type=int, default=2, help="report --runs (default 2)")
    parser.add_argument("--specs", nargs="*", metavar="NAME",
                        help="only these bundled specs (default: every derivations/*.yaml)")
    parser.add_argument("--report-specs", nargs="*", metavar="NAME",
                        default=list(DEFAULT_REPORT_SPECS),
                        help=f"specs to report on (default: {' '.join(DEFAULT_REPORT_SPECS)})")
    parser.add_argument("--keep", action="store_true",
                        help="keep the temporary folder (the worktrees are removed anyway)")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix="lie_reduce_compare_"))
    worktrees = []
    try:
        return _compare(args, tmp, worktrees, started)
    except CheckError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    finally:
        for tree in worktrees:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                           capture_output=True)
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)


def _compare(args, tmp: Path, worktrees: list, started: float) -> int:
    base_tree = tmp / "base" / "tree"
    commit = add_worktree(args.base, base_tree)
    worktrees.append(base_tree)
    base = Side("base", base_tree, tmp / "base" / "out", f"{args.base} ({commit[:12]})")
    head_tree = tmp / "head" / "tree"
    if args.head is not None:
        head_commit = add_worktree(args.head, head_tree)
        worktrees.append(head_tree)
        head = Side("head", head_tree, tmp / "head" / "out", f"{args.head} ({head_commit[:12]})")
    else:
        n = snapshot_working_tree(head_tree)
        head = Side("head", head_tree, tmp / "head" / "out", f"working tree of {ROOT} ({n} files)")
    sides = (base, head)
    for side in sides:
        side.out.mkdir(parents=True, exist_ok=True)
        print(f"{side.name}: {side.label}; runs {side.imported_file()}")

    names = sorted({p.stem for side in sides for p in (side.tree / "derivations").glob("*.yaml")})
    if args.specs:
        unknown = set(args.specs) - set(names)
        if unknown:
            raise CheckError(f"no bundled spec {', '.join(sorted(unknown))}")
        names = [n for n in names if n in args.specs]
    report_names = [n for n in args.report_specs if n in names]

    # every command of both sides, longest first (reports, then codegen), so that two workers
    # finish close together
    jobs = []
    for name in report_names:
        jobs.append(("report", name, lambda s, n=name: run(
            s, ["report", f"derivations/{n}.yaml", "-o", str(s.out / "report" / n),
                "--runs", str(args.runs)], s.out / "report" / n)))
    for name in names:
        jobs.append(("codegen", name, lambda s, n=name: run(
            s, ["codegen", f"derivations/{n}.yaml", "-o", str(s.out / "codegen" / n), "--json"],
            s.out / "codegen" / n)))
    for name in names:
        for command in ("design", "reduce"):
            jobs.append((command, name, lambda s, n=name, c=command: run(
                s, [c, f"derivations/{n}.yaml", "--json"])))
    missing = {(side.name, n) for side in sides for n in names
               if not (side.tree / "derivations" / f"{n}.yaml").is_file()}

    results = {}
    with ThreadPoolExecutor(max_workers=max(1, min(args.jobs, 2))) as pool:
        futures = {(command, name, side.name): pool.submit(fn, side)
                   for command, name, fn in jobs for side in sides
                   if (side.name, name) not in missing}
        for key, future in futures.items():
            results[key] = future.result()

    rows = []
    for command, name, _fn in sorted(jobs, key=lambda j: (j[1], j[0])):
        if any((s.name, name) in missing for s in sides):
            only = "base" if ("head", name) in missing else "head"
            rows.append(Row(command, name, False, f"spec only in {only}"))
            continue
        a, b = results[(command, name, "base")], results[(command, name, "head")]
        if command == "report":
            rows += compare_report(name, a, b, sides)
        elif command == "codegen":
            rows.append(compare_runs(command, name, a, b))
            rows += compare_files("codegen file", name, a, b, sides)
        else:
            rows.append(compare_runs(command, name, a, b))

    width_c = max(len(r.command) for r in rows)
    width_s = max(len(r.spec) for r in rows)
    print(f"{'command':<{width_c}}  {'spec':<{width_s}}  result")
    for r in rows:
        verdict = "same" if r.same else "DIFFERENT"
        detail = f"  ({r.detail})" if r.detail else ""
        print(f"{r.command:<{width_c}}  {r.spec:<{width_s}}  {verdict}{detail}")
    different = sum(not r.same for r in rows)
    command_s = sum(r.seconds for r in results.values())
    summary = {"base": base.label, "head": head.label, "compared": len(rows),
               "same": len(rows) - different, "different": different,
               "failed_alike": sum(r.same and r.detail.startswith("both exit") for r in rows),
               "specs": len(names), "report_specs": len(report_names),
               "commands_run": len(results), "command_seconds": round(command_s, 1),
               "wall_s": round(time.perf_counter() - started, 1)}
    print(json.dumps(summary))
    return 1 if different else 0


if __name__ == "__main__":
    sys.exit(main())
