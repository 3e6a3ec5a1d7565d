/* SPDX-License-Identifier: MIT */
/* The controller's scalar formulas that the scalar pipeline (src/dynamics/control.c) and the batch
 * (src/parallel/batch.c, lane by lane) share: the smooth start and the CPG's phase lag. The gait
 * law (21) and the CPG (23), its output and derivatives, are src/dynamics/planar_lanes.h's. */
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

/* The phase lag of the CPG (23) between neighbouring motors, 2 pi k / M; the rest of (23) is
 * src/dynamics/planar_lanes.h's (lk_cpg_arg, lk_cpg_phase_rate, lk_cpg_target, lk_cpg_amp_accel),
 * over the lanes of the batch too. */
static inline double lh_cpg_lag(int M, double waves) {
  return M > 0 ? 2 * M_PI * waves / M : 0;
}

#endif
