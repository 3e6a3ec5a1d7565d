/* SPDX-License-Identifier: MIT */
/* What the adaptive-step tests share (test_adaptive.c, test_3d_adaptive.c): the fixed-step DP5
 * solution, and the largest difference of two states. Needs internal.h (lhDp54). */
#ifndef LH_TEST_DP54_UTIL_H
#define LH_TEST_DP54_UTIL_H

#include <math.h>
#include <string.h>

/* Fixed steps h of the DP5 solution (no control), from reset with gait g, to time T. */
static inline void tm_dp5_fixed(const lhModel* mm, lhData* dd, const lhGait* g, double T,
                                double h) {
  static lhDp54 w;
  lh_dp54_bind(&w, dd);
  lh_data_reset(mm, dd, g);
  const long N = (long)floor(T / h + 0.5);
  w.nq = dd->nq;
  w.t0 = 0;
  memcpy(w.y0, dd->q, sizeof(double) * (size_t)w.nq);
  lh_forward(mm, dd, 0, w.y0, w.k[0]);
  for (long k = 0; k < N; k++) {
    lh_dp54_attempt(mm, dd, &w, (double)(k + 1) * h, 1e-6, 1e-8);
    w.t0 = w.t1;
    memcpy(w.y0, w.y1, sizeof(double) * (size_t)w.nq);
    memcpy(w.k[0], w.k[6], sizeof(double) * (size_t)w.nq);
  }
  memcpy(dd->q, w.y0, sizeof(double) * (size_t)w.nq);
  dd->time = w.t0;
}

static inline double tm_maxdiff(const double* a, const double* b, int n) {
  double e = 0;
  for (int k = 0; k < n; k++) e = fmax(e, fabs(a[k] - b[k]));
  return e;
}

#endif
