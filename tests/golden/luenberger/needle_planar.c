/* needle_planar.c: the API of needle_planar.h around CasADi's needle_planar_casadi.c (generated, do not edit).
 * Observer: luenberger. All work memory is on the stack. */
#include <math.h>

#include "needle_planar.h"
#include "needle_planar_casadi.h"

static int needle_planar_all_finite(const double *x, int n) {
  /* x - x is 0 for a finite x and NaN for an infinite or NaN one (IEEE 754; never
   * compile with -ffinite-math-only), so one test at the end covers every entry; two
   * entries per turn halve the loop's overhead */
  double zero = 0.0;
  int i;
  for (i = 0; i + 1 < n; i += 2) zero += (x[i] - x[i]) + (x[i + 1] - x[i + 1]);
  if (i < n) zero += x[i] - x[i];
  return zero == 0.0;
}

void needle_planar_init(double state[NEEDLE_PLANAR_N_STATE], const double meas0[NEEDLE_PLANAR_N_MEAS]) {
  double y0[NEEDLE_PLANAR_N_MEAS];
  const double *arg[needle_planar_luenberger_init_SZ_ARG + 1];
  double *res[needle_planar_luenberger_init_SZ_RES + 1];
  casadi_int iw[needle_planar_luenberger_init_SZ_IW + 1];
  double w[needle_planar_luenberger_init_SZ_W + 1];
  int i;
  for (i = 0; i < NEEDLE_PLANAR_N_MEAS; ++i) y0[i] = isfinite(meas0[i]) ? meas0[i] : 0.0;
  arg[0] = y0;
  res[0] = state;
  (void)needle_planar_luenberger_init(arg, res, iw, w, 0);
}

int needle_planar_step(double state[NEEDLE_PLANAR_N_STATE], const double meas[NEEDLE_PLANAR_N_MEAS],
                 double input[NEEDLE_PLANAR_N_INPUT]) {
  double next[NEEDLE_PLANAR_N_STATE], u[NEEDLE_PLANAR_N_INPUT];
  const double *arg[needle_planar_luenberger_step_SZ_ARG + 1];
  double *res[needle_planar_luenberger_step_SZ_RES + 1];
  casadi_int iw[needle_planar_luenberger_step_SZ_IW + 1];
  double w[needle_planar_luenberger_step_SZ_W + 1];
  int i;
  if (!needle_planar_all_finite(meas, NEEDLE_PLANAR_N_MEAS)) return NEEDLE_PLANAR_BAD_MEASUREMENT;
  arg[0] = state;
  arg[1] = meas;
  res[0] = next;
  res[1] = u;
  if (needle_planar_luenberger_step(arg, res, iw, w, 0) != 0) return NEEDLE_PLANAR_BAD_RESULT;
  if (!needle_planar_all_finite(next, NEEDLE_PLANAR_N_STATE) || !needle_planar_all_finite(u, NEEDLE_PLANAR_N_INPUT)) {
    return NEEDLE_PLANAR_BAD_RESULT;
  }
  for (i = 0; i < NEEDLE_PLANAR_N_STATE; ++i) state[i] = next[i];
  for (i = 0; i < NEEDLE_PLANAR_N_INPUT; ++i) input[i] = u[i];
  return NEEDLE_PLANAR_OK;
}
