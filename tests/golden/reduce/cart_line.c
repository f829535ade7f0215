/* cart_line.c: the API of cart_line.h around CasADi's cart_line_casadi.c (generated, do not edit).
 * Static feedback u(pi(g)) from reduce, no memory. All work memory is on the stack. */
#include <math.h>

#include "cart_line.h"
#include "cart_line_casadi.h"

static int cart_line_all_finite(const double *x, int n) {
  /* x - x is 0 for a finite x and NaN for an infinite or NaN one (IEEE 754; never
   * compile with -ffinite-math-only), so one test at the end covers every entry; two
   * entries per turn halve the loop's overhead */
  double zero = 0.0;
  int i;
  for (i = 0; i + 1 < n; i += 2) zero += (x[i] - x[i]) + (x[i + 1] - x[i + 1]);
  if (i < n) zero += x[i] - x[i];
  return zero == 0.0;
}

void cart_line_init(double state[CART_LINE_N_STATE], const double meas0[CART_LINE_N_MEAS]) {
  int i;
  (void)meas0;
  for (i = 0; i < CART_LINE_N_STATE; ++i) state[i] = 0.0;
}

int cart_line_step(double state[CART_LINE_N_STATE], const double meas[CART_LINE_N_MEAS],
                 double input[CART_LINE_N_INPUT]) {
  double u[CART_LINE_N_INPUT];
  const double *arg[cart_line_none_step_SZ_ARG + 1];
  double *res[cart_line_none_step_SZ_RES + 1];
  casadi_int iw[cart_line_none_step_SZ_IW + 1];
  double w[cart_line_none_step_SZ_W + 1];
  int i;
  (void)state;
  if (!cart_line_all_finite(meas, CART_LINE_N_MEAS)) return CART_LINE_BAD_MEASUREMENT;
  arg[0] = meas;
  res[0] = u;
  if (cart_line_none_step(arg, res, iw, w, 0) != 0) return CART_LINE_BAD_RESULT;
  if (!cart_line_all_finite(u, CART_LINE_N_INPUT)) return CART_LINE_BAD_RESULT;
  for (i = 0; i < CART_LINE_N_INPUT; ++i) input[i] = u[i];
  return CART_LINE_OK;
}
