/* SPDX-License-Identifier: MIT */
/* The controller's formulas that the scalar pipeline (src/dynamics/control.c) and the batch
 * (src/parallel/batch.c, lane by lane) share: the smooth start and the CPG's derivatives (23).
 * The gait law (21) and the CPG's output are src/dynamics/planar_lanes.h's (lk_law, lk_cpg_out). */
#ifndef LH_CONTROL_H
#define LH_CONTROL_H
#include "dynamics/trig.h"

#include <math.h>

/* Smooth start (docs/conventions.md, Fluid density and the smooth start): (1 - cos(pi t / T_r)) / 2
 * for t < T_r, else 1 (ramp T_r <= 0: none), with the pipeline's cosine (src/dynamics/trig.h). */
static inline __attribute__((always_inline)) double lh_ramp_factor(double ramp, double t) {
  if (ramp <= 0 || t >= ramp) return 1.0;
  if (t <= 0) return 0.0;
  return 0.5 * (1 - lh_cos(M_PI * t / ramp));
}

/* CPG layout per motor i (0-based): oscillators 2i (left) and 2i+1 (right); state [phi (2M) |
 * theta (2M) | theta_dot (2M)] with M motors, entry k at k st (st: the stride, 1 for one robot,
 * the lane count for the batch's lanes). */

/* The phase lag of (23) between neighbouring motors, 2 pi k / M. */
static inline double lh_cpg_lag(int M, double waves) {
  return M > 0 ? 2 * M_PI * waves / M : 0;
}

/* The arguments of the sines of oscillator o's couplings in (23): a[0] its pair's (psi = pi),
 * a[1] towards the head (psi = +2 pi k / M, i > 0), a[2] towards the tail (psi = -2 pi k / M,
 * i < M - 1); 0 where there is no such neighbour. */
static inline __attribute__((always_inline)) void lh_cpg_args(const double* phi, int st, int o,
                                                              int M, double lag, double a[3]) {
  const int i = o / 2, side = o % 2, p = 2 * i + (1 - side);
  a[0] = phi[p * st] - phi[o * st] - M_PI;
  a[1] = i > 0 ? phi[(o - 2) * st] - phi[o * st] - lag : 0;
  a[2] = i < M - 1 ? phi[(o + 2) * st] - phi[o * st] + lag : 0;
}

/* eq. (23) at oscillator o, given sn[k] = sin a[k] (lh_cpg_args): phi_dot = 2 pi nu + sum_j
 * theta_j w sin(phi_j - phi_o - psi_oj), theta_ddot = a (a/4 (D - theta) - theta_dot), with
 * D^l = A (1 + alpha)/2, D^r = A (1 - alpha)/2 so that r_d = x^l - x^r converges to
 * A (cos phi + alpha), the sign of (21) (docs/conventions.md, CPG (23)); into dot[o], dot[2M + o]
 * and dot[4M + o] (stride st). */
static inline __attribute__((always_inline)) void
lh_cpg_rates(const double* th, const double* thd, int st, int o, int M, double freq, double cpg_w,
             double cpg_a, double amp, double turn, const double sn[3], double* dot) {
  const int i = o / 2, side = o % 2, p = 2 * i + (1 - side);
  const double Dl = amp * (1 + turn) / 2, Dr = amp * (1 - turn) / 2;
  double dphi = 2 * M_PI * freq;
  dphi += th[p * st] * cpg_w * sn[0];
  if (i > 0) dphi += th[(o - 2) * st] * cpg_w * sn[1];
  if (i < M - 1) dphi += th[(o + 2) * st] * cpg_w * sn[2];
  const double D = side ? Dr : Dl;
  dot[o * st] = dphi;
  dot[(2 * M + o) * st] = thd[o * st];
  dot[(4 * M + o) * st] = cpg_a * (cpg_a / 4 * (D - th[o * st]) - thd[o * st]);
}

#endif
