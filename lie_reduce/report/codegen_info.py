"""The generated-code section's facts: files and sizes, the API, and ns per step measured here.

``codegen`` writes into a temporary folder; the report keeps the header's declarations, each
file's size, and the CPU time (``CLOCK_PROCESS_CPUTIME_ID``, so that other processes on the
machine count less) of one ``<name>_step`` call, measured by a small C loop compiled with the
generated code (best of five repeats; the measurement is a fixed, slowly varying vector, so
the figure is the cost of the arithmetic, not of a closed loop).
"""
from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path

from lie_reduce.codegen import codegen
from lie_reduce.codegen.config import CFLAGS
from lie_reduce.codegen.loader import compiler

__all__ = ["codegen_info", "api_declarations"]

_DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "{name}.h"

int main(void) {{
  double state[{NAME}_N_STATE], meas[{NAME}_N_MEAS], input[{NAME}_N_INPUT];
  double best = 1e300, sink = 0.0;
  long i, ok = 0;
  int j, rep;
  struct timespec t0, t1;
  for (j = 0; j < {NAME}_N_MEAS; ++j) meas[j] = 0.01 * (j + 1);
  {name}_init(state, meas);
  for (rep = 0; rep < 5; ++rep) {{
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
    for (i = 0; i < {steps}L; ++i) {{
      meas[0] = 0.01 + 1e-3 * (double)(i % 97);
      if ({name}_step(state, meas, input) == {NAME}_OK) {{ ++ok; sink += input[0]; }}
      if (i % 120 == 119) {name}_init(state, meas);
    }}
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
    {{
      double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / {steps}.0;
      if (ns < best) best = ns;
    }}
  }}
  printf("%.3f %ld %g\n", best, ok, sink);
  return 0;
}}
"""


def api_declarations(header: str) -> list:
    """The function declarations of a generated header, each joined onto one line."""
    decls = re.findall(r"^(?:void|int|double)\s+\w+\([^;]*\);", header, flags=re.M)
    return [" ".join(d.split()) for d in decls]


def codegen_info(spec, design=None, reduction=None, timing_steps: int = 200_000) -> dict:
    """``codegen`` of ``spec`` (with its computed design or reduction) and what it wrote.

    Returns the ``CodegenResult.to_json()`` fields (paths replaced by file names) and
    ``sizes`` (file -> bytes), ``lines`` (file -> lines), ``api`` (declarations) and
    ``ns_per_step`` (None when ``timing_steps`` is 0).
    """
    with tempfile.TemporaryDirectory(prefix="lie_reduce_report_cg_") as tmp:
        out_dir = Path(tmp) / "c"
        kwargs = {"design": design} if design is not None else (
            {"reduction": reduction} if reduction is not None else {})
        result = codegen(spec, out_dir, **kwargs)
        doc = result.to_json()
        files = {role: Path(p) for role, p in result.files.items()}
        doc["files"] = {role: p.name for role, p in files.items()}
        doc.pop("out_dir", None)
        doc["sizes"] = {p.name: p.stat().st_size for p in files.values()}
        doc["lines"] = {p.name: len(p.read_text(encoding="utf-8", errors="replace")
                                    .splitlines()) for p in files.values()
                        if not p.name.endswith(".casadi")}
        doc["api"] = api_declarations(files["header"].read_text(encoding="utf-8"))
        doc["ns_per_step"] = None
        doc["ok_fraction"] = None
        if timing_steps:
            driver = Path(tmp) / "time_step.c"
            driver.write_text(_DRIVER.format(name=result.name, NAME=result.name.upper(),
                                             steps=int(timing_steps)), encoding="utf-8")
            exe = Path(tmp) / "time_step"
            cmd = [compiler(), *CFLAGS, f"-I{out_dir}", str(driver),
                   *map(str, result.c_sources), "-o", str(exe), "-lm"]
            proc = subprocess.run(cmd, capture_output=True, text=True)
            if proc.returncode != 0:
                raise RuntimeError(f"timing driver did not compile: {proc.stderr.strip()}")
            ran = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
            ns, ok, _sink = ran.stdout.split()
            doc["ns_per_step"] = float(ns)
            doc["ok_fraction"] = int(ok) / (5 * int(timing_steps))
            doc["cflags"] = " ".join(CFLAGS)
    return doc
