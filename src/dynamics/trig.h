/* SPDX-License-Identifier: MIT */
/* sin and cos of the pipeline, one implementation for the scalar and the batched paths: branch-
 * free (so that the compiler vectorises it across lanes), deterministic (no libm variant chosen
 * by the processor), within about one ulp of the exact value.
 *
 * x = j pi/2 + r with j = nearest integer of x 2/pi and r by Cody-Waite reduction against a
 * three-part pi/2 (33 + 33 + 53 bits: the first two products are exact for |j| < 2^20), then the
 * fdlibm kernels on
 * |r| <= pi/4 (minimax polynomials of degree 13 and 14) and the quadrant's swap and signs.
 * Beyond |x| = LH_TRIG_MAX (2^19 pi/2) the reduction would lose bits: the callers fall back to
 * libm there (lh_sincos does it itself; the batched code after its vector loop). */
#ifndef LH_TRIG_H
#define LH_TRIG_H
#include <math.h>
#include <stdint.h>
#include <string.h>

#define LH_TRIG_MAX 823549.6 /* 2^19 pi/2 */

/* The kernel: valid for |x| <= LH_TRIG_MAX (no branch, vectorisable). */
static inline void lh_sincos_kernel(double x, double* s, double* c) {
  const double two_over_pi = 6.36619772367581382433e-01;
  const double pio2_1 = 1.57079632673412561417e+00; /* the first 33 bits of pi/2 */
  const double pio2_2 = 6.07710050630396597660e-11; /* the next 33 bits */
  const double pio2_3 = 2.02226624879595063154e-21; /* the rest, pi/2 - pio2_1 - pio2_2 */
  const double round = 6755399441055744.0;          /* 1.5 2^52: adding it rounds to an integer */
  const double t = x * two_over_pi + round;         /* round + j, whose last bits are j (mod 4) */
  const double jf = t - round;
  uint64_t bits;
  memcpy(&bits, &t, sizeof(bits));
  const uint64_t q = bits & 3;
  const double r = ((x - jf * pio2_1) - jf * pio2_2) - jf * pio2_3; /* j pio2_1, j pio2_2 exact */
  const double z = r * r;
  /* fdlibm __kernel_sin(r, 0, 0) */
  const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
               S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
               S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double v = z * r;
  const double ps = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  /* (for |r| < 2^-27 this rounds to r itself, as fdlibm's early return gives, except that
   * sin(-0) is +0 here) */
  const double sr = r + v * (S1 + z * ps);
  /* fdlibm __kernel_cos(r, 0) */
  const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
               C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
               C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double pc = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double cr = w + (((1.0 - w) - hz) + z * pc);
  /* quadrant q = j mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s) */
  const double a = (q & 1) ? cr : sr, b = (q & 1) ? sr : cr;
  *s = (q & 2) ? -a : a;
  *c = ((q + 1) & 2) ? -b : b;
}

/* sin x and cos x for any finite x (libm beyond LH_TRIG_MAX; NaN for non-finite x). */
static inline void lh_sincos(double x, double* s, double* c) {
  if (!(fabs(x) <= LH_TRIG_MAX)) {
    *s = sin(x);
    *c = cos(x);
    return;
  }
  lh_sincos_kernel(x, s, c);
}

static inline double lh_cos(double x) {
  double s, c;
  lh_sincos(x, &s, &c);
  return c;
}

static inline double lh_sin(double x) {
  double s, c;
  lh_sincos(x, &s, &c);
  return s;
}

#endif
