#!/usr/bin/env python3
"""Wall time of ``lie-reduce reduce SPEC --json`` on each bundled spec, cold process included.

    python tests/benchmarks/bench_reduce.py [--repeat 3] [SPEC ...]

Each run is a fresh subprocess (interpreter start, imports, derivation, JSON), timed from the
outside. A baseline, ``python -c "import lie_reduce"`` in a fresh process, is measured in the
same run and reported as ``_import_baseline``, so the derivation's own share is visible. The
table is for people; the LAST line is one JSON object ``{"<spec name>": median seconds, ...}``.
Target: at most 2 s per spec on a 2-core machine.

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
TARGET_S = 2.0


def _lie_reduce() -> list:
    """The console script next to this interpreter, else on PATH, else ``python -m``."""
    here = Path(sys.executable).parent / "lie-reduce"
    if here.exists():
        return [str(here)]
    found = shutil.which("lie-reduce")
    return [found] if found else [sys.executable, "-m", "lie_reduce"]


def _time(cmd: list) -> float:
    start = time.perf_counter()
    out = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    elapsed = time.perf_counter() - start
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {out.returncode}: {out.stderr.strip()}")
    if cmd[-1] == "--json":
        json.loads(out.stdout)          # the run must produce the document, not just exit 0
    return elapsed


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("specs", nargs="*", help="spec files (default: derivations/*.yaml)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per spec (default 3)")
    args = parser.parse_args(argv)
    specs = [Path(s) for s in args.specs] or sorted((ROOT / "derivations").glob("*.yaml"))
    tool = _lie_reduce()

    # warm the file cache and the bytecode once, so every timed run is the same kind of cold
    _time([sys.executable, "-c", "import lie_reduce"])
    rows = []
    baseline = [_time([sys.executable, "-c", "import lie_reduce"]) for _ in range(args.repeat)]
    rows.append(("_import_baseline", baseline))
    for spec in specs:
        times = [_time([*tool, "reduce", str(spec), "--json"]) for _ in range(args.repeat)]
        rows.append((spec.stem, times))

    width = max(len(name) for name, _ in rows)
    print(f"lie-reduce reduce SPEC --json, cold subprocess, {args.repeat} runs each "
          f"(python {sys.version.split()[0]}, {os.cpu_count()} cpus)")
    print(f"{'spec':<{width}}  {'median s':>9}  {'max s':>7}  {'- import':>9}  target")
    base = statistics.median(baseline)
    for name, times in rows:
        med, worst = statistics.median(times), max(times)
        extra = "" if name.startswith("_") else f"{med - base:9.3f}"
        verdict = "" if name.startswith("_") else ("ok" if worst <= TARGET_S else
                                                   f"OVER {TARGET_S:g} s")
        print(f"{name:<{width}}  {med:9.3f}  {worst:7.3f}  {extra:>9}  {verdict}")
    print(json.dumps({name: round(statistics.median(times), 4) for name, times in rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
