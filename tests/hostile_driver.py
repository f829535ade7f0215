"""A C driver that feeds any generated controller a million hostile measurements under the
address and undefined-behaviour sanitizers (issue 5), written once for every controller.

Each measurement vector mixes ordinary values with huge, tiny, infinite and NaN entries. The
driver checks the API's promise: code 0 leaves a finite state and finite inputs (within
``LIMIT`` if given); any other code writes neither state nor input, and a non-finite
measurement always gets a non-zero code.
"""
import os
import subprocess
from string import Template

from c_helpers import cc
from lie_reduce.codegen import CFLAGS

DRIVER = Template(r"""
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "${name}.h"

static unsigned long long rng_state = 88172645463325252ULL;
static double uniform(void) {            /* xorshift64, [0, 1) */
  rng_state ^= rng_state << 13; rng_state ^= rng_state >> 7; rng_state ^= rng_state << 17;
  return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}
static double entry(double sane) {
  double r = uniform(), v = 2.0 * uniform() - 1.0;
  if (r < sane) return 5.0 * v;
  r = (r - sane) / (1.0 - sane);
  if (r < 0.15) return 1e300 * v;
  if (r < 0.25) return v < 0 ? -DBL_MAX : DBL_MAX;
  if (r < 0.40) return NAN;
  if (r < 0.55) return INFINITY;
  if (r < 0.70) return -INFINITY;
  if (r < 0.85) return 1e-310 * v;
  return 1e8 * v;
}
static int all_finite(const double *x, int n) {
  int i;
  for (i = 0; i < n; ++i) if (!isfinite(x[i])) return 0;
  return 1;
}
int main(void) {
  double state[${NAME}_N_STATE], saved[${NAME}_N_STATE];
  double u[${NAME}_N_INPUT], y[${NAME}_N_MEAS];
  /* per entry, so that about half the vectors are wholly ordinary */
  double sane = pow(0.5, 1.0 / ${NAME}_N_MEAS);
  long i, accepted = 0, refused = 0;
  int j, code;
  for (j = 0; j < ${NAME}_N_MEAS; ++j) y[j] = NAN;
  ${name}_init(state, y);
  for (i = 0; i < STEPS; ++i) {
    for (j = 0; j < ${NAME}_N_MEAS; ++j) y[j] = entry(sane);
    if (i % 997 == 0) ${name}_init(state, y);
    memcpy(saved, state, sizeof state);
    for (j = 0; j < ${NAME}_N_INPUT; ++j) u[j] = 12345.0;
    code = ${name}_step(state, y, u);
    if (code == 0) {
      ++accepted;
      if (!all_finite(state, ${NAME}_N_STATE)) { printf("non-finite state at %ld\n", i); return 3; }
      for (j = 0; j < ${NAME}_N_INPUT; ++j)
        if (!(fabs(u[j]) <= LIMIT)) { printf("input %g beyond %g at %ld\n", u[j], LIMIT, i); return 4; }
      if (!all_finite(y, ${NAME}_N_MEAS)) { printf("accepted a non-finite measurement at %ld\n", i); return 5; }
    } else {
      ++refused;
      if (memcmp(saved, state, sizeof state) != 0) { printf("code %d but state written at %ld\n", code, i); return 6; }
      for (j = 0; j < ${NAME}_N_INPUT; ++j)
        if (u[j] != 12345.0) { printf("code %d but input written at %ld\n", code, i); return 6; }
    }
  }
  printf("%ld %ld\n", accepted, refused);
  return 0;
}
""")


class SanitizersUnavailable(RuntimeError):
    """The compiler cannot build with -fsanitize=address,undefined here."""


def run_hostile(result, tmp_path, steps: int = 1_000_000, limit: float | None = None):
    """Build the driver for a :class:`~lie_reduce.codegen.CodegenResult` and run it;
    returns (accepted, refused). AssertionError on any sanitizer report or broken promise."""
    name = result.name
    (tmp_path / "driver.c").write_text(DRIVER.substitute(name=name, NAME=name.upper()))
    exe = tmp_path / "driver"
    limit_flag = f"-DLIMIT={limit!r}" if limit is not None else "-DLIMIT=HUGE_VAL"
    try:
        cc(*CFLAGS[:-1], "-O1", "-g", "-fsanitize=address,undefined",
           "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", f"-DSTEPS={steps}L",
           limit_flag, f"-I{result.out_dir}", str(tmp_path / "driver.c"),
           *map(str, result.c_sources), "-lm", "-o", str(exe))
    except AssertionError as exc:
        if "sanitize" in str(exc) or "asan" in str(exc).lower():
            raise SanitizersUnavailable(str(exc)) from None
        raise
    env = {**os.environ, "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}
    proc = subprocess.run([str(exe)], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stderr == "", proc.stderr
    accepted, refused = map(int, proc.stdout.split())
    assert accepted + refused == steps
    return accepted, refused
