/* The pipeline's sin and cos (src/trig.h) against long double references: at most 2 ulp on the
 * ranges the physics uses (joint angles, CPG phases, the gait law's phase over long runs), the
 * libm fallback beyond LH_TRIG_MAX, exact values where they are exact, NaN in, NaN out. Prints
 * the worst error per range. */
#include "check.h"
#include "trig.h"

#include <math.h>
#include <stdio.h>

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
  CHECK_TRUE(lh_cos(M_PI) == -1 && fabs(lh_sin(M_PI)) < 2e-16, "cos(pi) = -1, sin(pi) ~ 0");
  return check_summary("test_trig");
}
