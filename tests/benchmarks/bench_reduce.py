#!/usr/bin/env python3
"""Wall time of ``lie-reduce reduce SPEC --json`` on the bundled specs and the test corpus.

    python tests/benchmarks/bench_reduce.py [--repeat 3] [--timeout 30] [SPEC ...]

By default every spec of ``derivations/`` (the bundled ones) and of ``tests/specs/`` (the
corpus) is timed. Each run is a fresh subprocess (interpreter start, imports, derivation,
JSON), timed from the outside. A baseline, ``python -c "import lie_reduce"`` in a fresh process,
is measured in the same run and reported as ``_import_baseline``, so the derivation's own share
is visible. A spec whose run fails (non-zero exit, no JSON document) or takes longer than
``--timeout`` seconds is reported as such in the table and as ``null`` in the JSON; the
benchmark goes on with the next spec. The table is for people; the LAST line is one JSON object
``{"<spec name>": median seconds or null, ...}``.

Targets on a 2-core machine: at most 1 s per bundled spec, 2 s per corpus spec (the worst of
the runs is compared).

Not collected by pytest (``python_files`` is ``test_*.py``); run it by hand or in CI.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUNDLED_DIR = ROOT / "derivations"
CORPUS_DIR = ROOT / "tests" / "specs"
TARGET_BUNDLED_S = 1.0
TARGET_CORPUS_S = 2.0
TIMEOUT_S = 30.0


def _lie_reduce() -> list:
    """The console script next to this interpreter, else on PATH, else ``python -m``."""
    here = Path(sys.executable).parent / "lie-reduce"
    if here.exists():
        return [str(here)]
    found = shutil.which("lie-reduce")
    return [found] if found else [sys.executable, "-m", "lie_reduce"]


class RunFailed(Exception):
    """One timed run did not produce its result; the message says how, in one line."""


def _time(cmd: list, timeout: float | None = None) -> float:
    """Wall seconds of one run of ``cmd``; RunFailed when it fails or runs past ``timeout``."""
    start = time.perf_counter()
    try:
        out = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        # subprocess.run kills the child on timeout and waits for it: nothing is left running
        raise RunFailed(f"timeout: over {timeout:g} s") from None
    elapsed = time.perf_counter() - start
    if out.returncode != 0:
        lines = out.stderr.strip().splitlines()
        raise RunFailed(f"exit {out.returncode}: {lines[-1] if lines else '(no stderr)'}")
    if cmd[-1] == "--json":
        try:
            json.loads(out.stdout)      # the run must produce the document, not just exit 0
        except ValueError:
            raise RunFailed("exit 0 but stdout is not one JSON document") from None
    return elapsed


def _kind(spec: Path) -> str:
    try:
        spec.resolve().relative_to(CORPUS_DIR)
        return "corpus"
    except ValueError:
        return "bundled"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("specs", nargs="*",
                        help="spec files (default: derivations/*.yaml and tests/specs/*.yaml)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per spec (default 3)")
    parser.add_argument("--timeout", type=float, default=TIMEOUT_S,
                        help=f"seconds after which a run counts as failed (default "
                             f"{TIMEOUT_S:g})")
    args = parser.parse_args(argv)
    specs = ([Path(s) for s in args.specs] or
             sorted(BUNDLED_DIR.glob("*.yaml")) + sorted(CORPUS_DIR.glob("*.yaml")))
    tool = _lie_reduce()

    # warm the file cache and the bytecode once, so every timed run is the same kind of cold
    _time([sys.executable, "-c", "import lie_reduce"])
    baseline = [_time([sys.executable, "-c", "import lie_reduce"]) for _ in range(args.repeat)]
    rows = [("_import_baseline", "", baseline, None)]
    for spec in specs:
        times, problem = [], None
        for _ in range(args.repeat):
            try:
                times.append(_time([*tool, "reduce", str(spec), "--json"], args.timeout))
            except RunFailed as exc:
                problem = str(exc)
                break                   # a failing or hanging spec is not retried
        rows.append((spec.stem, _kind(spec), times, problem))

    width = max(len(name) for name, *_ in rows)
    print(f"lie-reduce reduce SPEC --json, cold subprocess, {args.repeat} runs each, timeout "
          f"{args.timeout:g} s (python {sys.version.split()[0]}, {os.cpu_count()} cpus)")
    print(f"{'spec':<{width}}  {'kind':<7}  {'median s':>9}  {'max s':>7}  {'- import':>9}  "
          f"target")
    base = statistics.median(baseline)
    result, over = {}, 0
    for name, kind, times, problem in rows:
        if problem is not None:
            verdict = f"FAILED ({problem})" if not problem.startswith("timeout") else \
                f"TIMEOUT ({problem[len('timeout: '):]})"
            print(f"{name:<{width}}  {kind:<7}  {'-':>9}  {'-':>7}  {'-':>9}  {verdict}")
            result[name] = None
            over += 1
            continue
        med, worst = statistics.median(times), max(times)
        result[name] = round(med, 4)
        if name.startswith("_"):
            print(f"{name:<{width}}  {kind:<7}  {med:9.3f}  {worst:7.3f}  {'':>9}")
            continue
        target = TARGET_CORPUS_S if kind == "corpus" else TARGET_BUNDLED_S
        ok = worst <= target
        over += not ok
        verdict = f"ok (<= {target:g} s)" if ok else f"OVER {target:g} s"
        print(f"{name:<{width}}  {kind:<7}  {med:9.3f}  {worst:7.3f}  {med - base:9.3f}  "
              f"{verdict}")
    timed = len(rows) - 1
    print(f"{timed - over}/{timed} specs within target")
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
