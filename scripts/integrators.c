/* SPDX-License-Identifier: MIT */
/* The trade-off table of docs/integrators.md: the default gait, 10 s, RK4 at several steps and
 * DP54 at several tolerances, against RK4 at 5e-4 s. Build against a build tree:
 *   cc -O2 -ffp-contract=off -Iinclude -Ibuild/include scripts/integrators.c \
 *      build/liblighthill_static.a -lm -fopenmp -o /tmp/integrators && /tmp/integrators */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "lighthill/lighthill.h"

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* best of 3 wall times */
static double timed(const lhModel* m, lhData* d, const lhRunOpts* o, lhResult* r, int* st) {
  double best = INFINITY;
  for (int i = 0; i < 3; i++) {
    double t = now();
    *st = lh_run(m, d, NULL, o, r);
    t = now() - t;
    if (t < best) best = t;
  }
  return best;
}

int main(void) {
  lhModel* m = lh_model_amphibot3();
  lhData* d = m ? lh_data_new(m) : NULL;
  if (!d) return 1;
  lhRunOpts o = lh_run_opts_default();
  lhResult r;
  int st;
  double t = timed(m, d, &o, &r, &st);
  const double ref = r.speed;
  const long ref_evals = r.rhs_evals;
  printf("| integrator | setting | rhs_evals | of RK4(5e-4) | steps (rejected) | |speed - ref| / "
         "ref | wall s |\n|---|---|---|---|---|---|---|\n");
  printf("| RK4 | dt = 5e-4 | %ld | 1 | %ld (0) | 0 (ref: %.10f m/s) | %.3f |\n", r.rhs_evals,
         r.steps, ref, t);
  const double dts[3] = {1e-3, 2e-3, 5e-3};
  for (int i = 0; i < 3; i++) {
    o.dt = dts[i];
    t = timed(m, d, &o, &r, &st);
    printf("| RK4 | dt = %g | %ld | %.3f | %ld (0) | %.2e | %.3f |\n", dts[i], r.rhs_evals,
           (double)r.rhs_evals / ref_evals, r.steps, fabs(r.speed - ref) / ref, t);
  }
  o = lh_run_opts_default();
  o.integrator = LH_INT_DP54;
  const double tol[][2] = {{1e-1, 1e-3}, {1e-2, 1e-3}, {1e-3, 1e-4}, {1e-4, 1e-6},
                           {1e-5, 1e-7}, {1e-6, 1e-8}, {1e-7, 1e-9}, {1e-8, 1e-10}};
  for (int i = 0; i < 8; i++) {
    o.rtol = tol[i][0], o.atol = tol[i][1];
    t = timed(m, d, &o, &r, &st);
    printf("| DP54 | rtol %g, atol %g | %ld | %.3f | %ld (%ld) | %.2e | %.3f |\n", o.rtol, o.atol,
           r.rhs_evals, (double)r.rhs_evals / ref_evals, r.steps, r.rejected,
           fabs(r.speed - ref) / ref, t);
  }
  lh_model_free(m);
  lh_data_free(d);
  return 0;
}
