"""What makes the generated step cheaper keeps its values: the graph rewrites, fmin / fmax, the
finiteness test of the wrapper.

* :func:`lie_reduce.codegen.rewrite.cheapen` against the function it rewrites, on random
  points, and the operations it removes (tan, divisions);
* the inlined ``casadi_fmin`` / ``casadi_fmax`` of the generated C against libm's ``fmin`` /
  ``fmax`` bit for bit on ordinary and special values (NaN, infinities, signed zeros);
* the wrapper's ``all_finite`` through the compiled controller: a non-finite entry anywhere in
  the result leaves the memory untouched (code 2).
"""
import os
import shutil
import subprocess

import casadi
import numpy as np
import pytest

from c_helpers import cc
from lie_reduce.codegen import CFLAGS, codegen
from lie_reduce.codegen.loader import load
from lie_reduce.codegen.rewrite import cheapen, operation_counts
from lie_reduce.codegen.writer import _inline_min_max

needs_cc = pytest.mark.skipif(shutil.which("cc") is None and not os.environ.get("CC"),
                              reason="needs a C compiler")


def _model_like():
    """A midpoint step of a needle-like model and its Jacobian: tan, cos^2, shared divisors."""
    q = casadi.SX.sym("q", 3)
    u = casadi.SX.sym("u")
    k = 0.0123

    def rhs(z):
        return casadi.vertcat(casadi.sin(z[1]), k * casadi.sin(z[2]),
                              -k * casadi.cos(z[2]) * casadi.tan(z[1]) + u)

    z = q + 0.8 * rhs(q + 0.4 * rhs(q))
    A = casadi.jacobian(z, q)
    S = A[0, 0] + 1 / 3.0
    out = casadi.vertcat(z, casadi.reshape(A, 9, 1) / S, z[2] / S, z[1] / 0.37,
                         casadi.fmin(z[0], 1.5) / casadi.cos(q[1]))
    return casadi.Function("model", [q, u], [casadi.cse(out)], ["q", "u"], ["out"])


def test_cheapen_keeps_the_values_to_rounding():
    f = _model_like()
    g = cheapen(f)
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(200):
        q, u = rng.uniform(-1.2, 1.2, 3), rng.uniform(-0.5, 0.5)
        a, b = np.asarray(f(q, u)).ravel(), np.asarray(g(q, u)).ravel()
        worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(a)))))
    assert worst < 1e-14
    assert g.name() == f.name() and g.name_in() == f.name_in() and g.name_out() == f.name_out()


def test_cheapen_removes_tangents_and_shared_divisions():
    f, g = _model_like(), cheapen(_model_like())
    before, after = operation_counts(f), operation_counts(g)
    assert before["tan"] > 0 and after["tan"] == 0
    # the tangents' sines and cosines are the ones the model computes anyway
    assert after["sin"] + after["cos"] <= before["sin"] + before["cos"] + 1
    # one reciprocal per shared divisor: S, cos(q1) and cos of the midpoint angle
    assert after["div"] <= 4 < before["div"]


def test_cheapen_propagates_non_finite_values_as_the_divisions_did():
    x, d = casadi.SX.sym("x"), casadi.SX.sym("d")
    f = casadi.Function("f", [x, d], [casadi.vertcat(x / d, (x + 1) / d, x / casadi.SX.unary(casadi.OP_SQ, d))])
    g = cheapen(f)
    assert operation_counts(g)["div"] == 1
    for xv, dv in [(1.0, 0.0), (-1.0, 0.0), (0.0, 0.0), (1.0, np.inf), (np.nan, 2.0),
                   (np.inf, 2.0), (3.0, -0.0)]:
        a, b = np.asarray(f(xv, dv)).ravel(), np.asarray(g(xv, dv)).ravel()
        assert np.array_equal(np.isnan(a), np.isnan(b)), (xv, dv, a, b)
        assert np.array_equal(a[~np.isnan(a)], b[~np.isnan(b)]), (xv, dv, a, b)


def test_cheapen_leaves_functions_it_cannot_rewrite():
    x = casadi.MX.sym("x")
    f = casadi.Function("f", [x], [casadi.tan(x)])
    assert cheapen(f) is f


MIN_MAX_DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include <string.h>

static double our_fmin(double x, double y) {
  return fmin(x, y);
}
static double our_fmax(double x, double y) {
  return fmax(x, y);
}
static double (*volatile libm_fmin)(double, double) = fmin;
static double (*volatile libm_fmax)(double, double) = fmax;

int main(void) {
  const double v[] = {0.0, -0.0, 1.0, -1.0, 2.5, -1e308, 1e-310, INFINITY, -INFINITY, NAN, -NAN};
  const int n = (int)(sizeof v / sizeof v[0]);
  int i, j, bad = 0;
  for (i = 0; i < n; ++i) {
    for (j = 0; j < n; ++j) {
      double a[2], b[2];
      a[0] = our_fmin(v[i], v[j]);
      a[1] = our_fmax(v[i], v[j]);
      b[0] = libm_fmin(v[i], v[j]);
      b[1] = libm_fmax(v[i], v[j]);
      if (!(isnan(a[0]) && isnan(b[0])) && memcmp(&a[0], &b[0], sizeof a[0]) != 0) ++bad;
      if (!(isnan(a[1]) && isnan(b[1])) && memcmp(&a[1], &b[1], sizeof a[1]) != 0) ++bad;
    }
  }
  printf("%d %d\n", n * n * 2, bad);
  return bad != 0;
}
"""


@needs_cc
def test_inlined_fmin_fmax_are_libm_bit_for_bit(tmp_path):
    source = _inline_min_max(MIN_MAX_DRIVER)
    assert "return fmin(x, y);" not in source and "return fmax(x, y);" not in source
    (tmp_path / "minmax.c").write_text(source)
    cc(*CFLAGS, str(tmp_path / "minmax.c"), "-lm", "-o", str(tmp_path / "minmax"))
    out = subprocess.run([str(tmp_path / "minmax")], capture_output=True, text=True)
    compared, differing = map(int, out.stdout.split())
    assert out.returncode == 0 and compared == 242 and differing == 0


@needs_cc
def test_a_non_finite_entry_anywhere_in_the_result_is_refused(tmp_path):
    """The wrapper's one-test finiteness check: each state entry made inf or NaN in turn."""
    from test_codegen import planar      # the design, computed once per session
    result = codegen(None, tmp_path / "gen", design=planar(), observer="ekf", serialise=False)
    c = load(result, tmp_path / "build")
    good = c.init(0.5)
    good, _, code = c.step(good, 0.4)
    assert code == 0
    for i in range(c.n_state):
        for bad in (np.inf, -np.inf, np.nan):
            state = good.copy()
            state[i] = bad
            after, u, code = c.step(state, 0.3)
            assert code == 2 and np.array_equal(after, state, equal_nan=True), (i, bad)


@pytest.mark.parametrize("m", [1, 2])
def test_symmetric_joseph_update_is_the_references(m):
    """The generated step's covariance algebra (upper triangles only) against the numpy
    Joseph form of the design, for one measurement (a division) and for two (a solve)."""
    from lie_reduce.codegen.functions import _congruence, _joseph_symmetric
    from lie_reduce.design.observers import _joseph
    rng = np.random.default_rng(5)
    n = 4
    L = rng.normal(size=(n, n))
    P, A = L @ L.T + np.eye(n), rng.normal(size=(n, n))
    H, R = rng.normal(size=(m, n)), np.diag(rng.uniform(0.1, 1.0, m))
    q, innovation = rng.normal(size=(n, 1)), rng.normal(size=(m, 1))
    Pp = A @ P @ A.T
    q_ref, P_ref = _joseph(q, Pp, innovation, H, R, np.linalg.solve, np.eye(n))
    Ps = casadi.SX.sym("P", n, n)
    sym = casadi.Function("f", [Ps], [_congruence(casadi.DM(A), Ps)])
    assert np.allclose(np.asarray(sym(P)), Pp, rtol=1e-13, atol=1e-13)
    q_new, P_new = (np.asarray(casadi.evalf(v)) for v in _joseph_symmetric(
        casadi.DM(q), casadi.DM(Pp), casadi.DM(innovation), casadi.DM(H), casadi.DM(R)))
    assert np.allclose(q_new, q_ref, rtol=1e-12, atol=1e-12)
    assert np.allclose(P_new, (P_ref + P_ref.T) / 2, rtol=1e-12, atol=1e-12)
    assert np.array_equal(P_new, P_new.T)
