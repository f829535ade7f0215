#!/usr/bin/env python3
"""ns per ``step`` of the planar needle controller: generated C, CasADi from Python, numpy.

    python tests/benchmarks/bench_codegen.py [--steps 2000000] [--observer ekf|luenberger]

Measured in one run, on the measurements of a closed-loop 120 mm insertion (replayed, the
controller re-seeded every 120 steps):

* ``c``: the generated ``needle_planar_step`` called in a C loop (a timing driver compiled
  with the issue's flags, ``-O2``);
* ``casadi_python``: the same CasADi ``Function`` (the one the C is generated from) called
  from Python with a numpy state;
* ``numpy``: :class:`~lie_reduce.design.reference.ReferenceController`, the numpy reference.

Times are the thread's CPU time (``CLOCK_THREAD_CPUTIME_ID``, ``time.thread_time``), best of
several passes: on a loaded machine wall time mostly measures the scheduler; on an idle one
the two agree. With valgrind on PATH the table also has ``instr``: instructions per C ``step`` counted by
callgrind (libm calls included), which the machine's load does not change.

The table is for people (both observers); the LAST line is one JSON object
``{"c_ns_per_step", "casadi_python_ns_per_step", "numpy_ns_per_step"}`` for the design's
observer (``--observer`` to choose). Targets (issue 5): C at most 250 ns per step for the
campaign's design, and at least 100 times faster than the CasADi Function from Python.

Not collected by pytest; run it by hand or in CI.
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import lie_reduce  # noqa: E402
from lie_reduce.codegen import CFLAGS, codegen, controller_functions  # noqa: E402
from lie_reduce.codegen.loader import compiler, load  # noqa: E402
from lie_reduce.design.reference import ReferenceController  # noqa: E402
from lie_reduce.groups import SE3  # noqa: E402

TARGET_C_NS, TARGET_RATIO = 250.0, 100.0
KAPPA = 1 / 122

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "needle_planar.h"
#include "measurements.h"

int main(void) {
  double state[NEEDLE_PLANAR_N_STATE], u[NEEDLE_PLANAR_N_INPUT], sink = 0.0, best = 1e300;
  struct timespec t0, t1;
  long i, rep;
  int k;
  for (rep = 0; rep < 5; ++rep) {
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
    for (i = 0; i < STEPS; i += N_Y) {
      needle_planar_init(state, &Y[0]);
      for (k = 0; k < N_Y; ++k) {
        needle_planar_step(state, &Y[k], u);
        sink += u[0];
      }
    }
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
    {
      double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / (double)STEPS;
      if (ns < best) best = ns;
    }
  }
  printf("%.3f %g\n", best, sink);
  return 0;
}
"""


def measurements(design, observer, length=120, seed=0):
    """The measurements of one closed-loop insertion from the Figure 3.4 start."""
    from scipy.spatial.transform import Rotation
    ref = ReferenceController(design, observer)
    rng = np.random.default_rng(seed)
    g = np.eye(4)
    g[:3, :3] = Rotation.from_euler("XYZ", [0, np.radians(2), np.radians(15)]).as_matrix()
    g[0, 3] = -3.0
    ys = [g[0, 3] + rng.uniform(-1, 1)]
    memory = ref.init(ys[0])
    for _ in range(length - 1):
        memory, u, _ = ref.step(memory, ys[-1])
        g = g @ SE3.exp(np.array([0, 0, 1, KAPPA, 0, u]))
        ys.append(g[0, 3] + rng.uniform(-1, 1))
    return np.array(ys)


def c_ns(result, ys, steps, build: Path) -> float:
    steps = max(len(ys), steps // len(ys) * len(ys))
    (build / "measurements.h").write_text(
        f"#define N_Y {len(ys)}\n#define STEPS {steps}L\nstatic const double Y[N_Y] = {{"
        + ", ".join(repr(float(y)) for y in ys) + "};\n")
    (build / "bench.c").write_text(DRIVER)
    exe = build / "bench"
    cmd = [compiler(), *CFLAGS, f"-I{result.out_dir}", f"-I{build}", str(build / "bench.c"),
           *map(str, result.c_sources), "-lm", "-o", str(exe)]
    subprocess.run(cmd, check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    return float(out.split()[0])


def c_instructions(result, ys, build: Path, passes=50):
    """Instructions per step by callgrind over ``passes`` insertions; None without valgrind."""
    if shutil.which("valgrind") is None:
        return None
    steps = passes * len(ys)
    build = build / "callgrind"
    build.mkdir(exist_ok=True)
    (build / "measurements.h").write_text(
        f"#define N_Y {len(ys)}\n#define STEPS {steps}L\nstatic const double Y[N_Y] = {{"
        + ", ".join(repr(float(y)) for y in ys) + "};\n")
    (build / "bench.c").write_text(DRIVER.replace("rep < 5", "rep < 1"))
    exe = build / "bench"
    subprocess.run([compiler(), *CFLAGS, f"-I{result.out_dir}", f"-I{build}",
                    str(build / "bench.c"), *map(str, result.c_sources), "-lm", "-o", str(exe)],
                   check=True)
    out = build / "callgrind.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                    "--toggle-collect=needle_planar_step", str(exe)], check=True,
                   capture_output=True)
    total = re.search(r"^(?:summary|totals):\s+(\d+)", out.read_text(), re.M)
    return int(total.group(1)) / steps if total else None


def python_ns(step, init, ys, seconds=1.0) -> float:
    """Best of 3 passes of at least ``seconds`` / 3 each, ns per step."""
    best = float("inf")
    for _ in range(3):
        n, start = 0, time.perf_counter()
        while time.perf_counter() - start < seconds / 3:
            memory = init(ys[0])
            t0 = time.thread_time()
            for y in ys:
                memory = step(memory, y)
            best = min(best, (time.thread_time() - t0) / len(ys) * 1e9)
            n += len(ys)
    return best


def bench(design, observer, steps, build):
    functions = controller_functions(design, observer)
    result = codegen(None, build / f"gen_{observer}", design=design, observer=observer)
    ys = measurements(design, observer)
    c = c_ns(result, ys, steps, build)
    instructions = c_instructions(result, ys, build / f"gen_{observer}")
    f, finit = functions.step, functions.init
    ys = [float(y) for y in ys]
    # its most favourable use: the state stays a casadi.DM between calls, no conversion
    cas = python_ns(lambda st, y: f(st, y)[0], finit, ys)
    ref = ReferenceController(design, observer)
    num = python_ns(lambda m, y: ref.step(m, y)[0], ref.init, ys)
    # the compiled library through ctypes, for the record (the simulator's path)
    lib = load(result, build / f"lib_{observer}")
    ctypes_ns = python_ns(lambda st, y: lib.step(st, y)[0], lib.init, ys)
    return {"c": c, "casadi_python": cas, "numpy": num, "ctypes": ctypes_ns,
            "instructions": instructions}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2_000_000)
    parser.add_argument("--observer", choices=["ekf", "luenberger"])
    args = parser.parse_args(argv)
    design = lie_reduce.design(ROOT / "derivations" / "needle_planar.yaml")
    main_observer = args.observer or design.options.observer
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for observer in ("ekf", "luenberger"):
            rows[observer] = bench(design, observer, args.steps, Path(tmp))
    print(f"{'observer':<11} {'C loop':>10} {'instr':>6} {'ctypes':>10} {'CasADi/Py':>11} "
          f"{'numpy':>11} {'CasADi/C':>9}")
    for observer, r in rows.items():
        mark = " *" if observer == main_observer else ""
        instr = "-" if r["instructions"] is None else f"{r['instructions']:.0f}"
        print(f"{observer:<11} {r['c']:>8.1f}ns {instr:>6} {r['ctypes']:>8.0f}ns "
              f"{r['casadi_python']:>9.0f}ns {r['numpy']:>9.0f}ns "
              f"{r['casadi_python'] / r['c']:>8.0f}x{mark}")
    r = rows[main_observer]
    print(f"* the design's observer; targets: C <= {TARGET_C_NS:g} ns "
          f"({'met' if r['c'] <= TARGET_C_NS else 'NOT met'}), CasADi/Python >= "
          f"{TARGET_RATIO:g}x C ({'met' if r['casadi_python'] >= TARGET_RATIO * r['c'] else 'NOT met'})")
    print(json.dumps({"c_ns_per_step": round(r["c"], 1),
                      "casadi_python_ns_per_step": round(r["casadi_python"], 1),
                      "numpy_ns_per_step": round(r["numpy"], 1)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
