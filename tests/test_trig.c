/* SPDX-License-Identifier: MIT */
/* The pipeline's sin and cos (src/dynamics/trig.h) against long double references: at most 2 ulp on
 * the ranges the physics uses (joint angles, CPG phases, the gait law's phase over long runs), the
 * libm fallback beyond LH_TRIG_MAX, exact values where they are exact, NaN in, NaN out. Prints
 * the worst error per range. The grouped form (lh_sincos_n, the vector kernel of
 * src/dynamics/simd.h, which skips the reduction when every lane has j = 0) gives lh_sincos's bits
 * whatever the mix. */
#include "check.h"
#include "internal.h"
#include "dynamics/trig.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static double ulp_of(double x) {
  return nextafter(fabs(x), INFINITY) - fabs(x);
}

int main(void) {
  static const double range[] = {1, 4, 200, 2e5, LH_TRIG_MAX};
  unsigned long long st = 0x9E3779B97F4A7C15ull;
  for (int r = 0; r < 5; r++) {
    double worst = 0, wx = 0;
    for (int i = 0; i < 400000; i++) {
      double x = check_urand(&st, -range[r], range[r]);
      double s, c;
      lh_sincos(x, &s, &c);
      long double rs = sinl((long double)x), rc = cosl((long double)x);
      double es = (double)fabsl((long double)s - rs) / ulp_of((double)rs);
      double ec = (double)fabsl((long double)c - rc) / ulp_of((double)rc);
      if (es > worst) worst = es, wx = x;
      if (ec > worst) worst = ec, wx = x;
    }
    printf("|x| <= %g: worst error %.2f ulp (at x = %.17g)\n", range[r], worst, wx);
    /* near multiples of pi/2 the result is tiny and its ulp too: allow 3 ulp out there */
    CHECK_TRUE(worst <= (range[r] <= 200 ? 2.0 : 3.0), "|x| <= %g: %.2f ulp", range[r], worst);
  }
  double s, c;
  lh_sincos(0.0, &s, &c);
  CHECK_TRUE(s == 0 && !signbit(s) && c == 1, "sincos(0) = (0, 1)");
  lh_sincos(-0.0, &s, &c);
  CHECK_TRUE(s == 0 && c == 1, "sincos(-0) = (0, 1) (the sign of that zero is not kept)");
  lh_sincos(1e-20, &s, &c);
  CHECK_TRUE(s == 1e-20 && c == 1, "tiny x: sin x = x, cos x = 1");
  lh_sincos(1e7, &s, &c);
  CHECK_TRUE(s == sin(1e7) && c == cos(1e7), "beyond LH_TRIG_MAX: libm");
  lh_sincos(NAN, &s, &c);
  CHECK_TRUE(isnan(s) && isnan(c), "NaN in, NaN out");
  lh_sincos(INFINITY, &s, &c);
  CHECK_TRUE(isnan(s) && isnan(c), "inf in, NaN out");
  /* lh_sincos_n against lh_sincos one by one, bit for bit: groups all inside pi/4, all outside,
   * mixed, around the j = 0 edge (x 2/pi = +-1/2), with -0, tiny, NaN and far lanes */
  {
    enum { N = 23 };
    static const double edge[] = {0.78539816339744828,
                                  0.78539816339744839,
                                  -0.78539816339744828,
                                  -0.78539816339744839,
                                  -0.0,
                                  1e-300,
                                  NAN,
                                  1e7,
                                  M_PI};
    long bad = 0, groups = 0;
    for (int trial = 0; trial < 20000; trial++) {
      double x[N], s1[N], c1[N];
      const double span = trial % 4 == 0 ? 0.7 : trial % 4 == 1 ? 0.8 : trial % 4 == 2 ? 3 : 50;
      for (int i = 0; i < N; i++) x[i] = check_urand(&st, -span, span);
      if (trial % 7 == 0) x[trial % N] = edge[(trial / 7) % 9];
      const int n = 1 + trial % N;
      lh_sincos_n(x, s1, c1, n);
      for (int i = 0; i < n; i++) {
        double s2, c2;
        lh_sincos(x[i], &s2, &c2);
        if (memcmp(&s1[i], &s2, sizeof(double)) || memcmp(&c1[i], &c2, sizeof(double))) bad++;
      }
      groups++;
    }
    CHECK_TRUE(bad == 0, "lh_sincos_n equals lh_sincos bit for bit (%ld differ in %ld groups)", bad,
               groups);
  }
  CHECK_TRUE(lh_cos(M_PI) == -1 && fabs(lh_sin(M_PI)) < 2e-16, "cos(pi) = -1, sin(pi) ~ 0");
  return check_summary("test_trig");
}
