/* SPDX-License-Identifier: MIT */
/* The exact resistive integrals (docs/conventions.md, Exact resistive integrals):
 * - lh_absq_moments against an independent reference: the integral split at the root and
 *   16-point Gauss-Legendre on each side, all in long double (on each side the integrand is a
 *   polynomial of degree <= 3, so the reference is exact to long-double rounding), at many random
 *   (a, b, l) and at the edge cases (b = 0, b = 1e-300, b tiny against a, a = 0, the root at either
 *   end or at the middle);
 * - the library's Gauss-Legendre rule converging to it as ngauss grows, at an algebraic rate when
 *   the root is inside the segment (|u| u is only C^1 there), exactly when it is not;
 * - an exact model: lh_hydro uses the closed form, the drag dissipates (power <= 0), the power
 *   balance holds, and a whole swim differs from Gauss-6 by a small amount (printed). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "internal.h"
#include "model_util.h"

static unsigned long long rng = 0x243F6A8885A308D3ull;

/* ---- reference ---------------------------------------------------------------------------- */

static long double gx[16], gw[16]; /* 16-point Gauss-Legendre on [0, 1], long double */

static void gauss16(void) {
  const int N = 16;
  for (int i = 0; i < N; i++) {
    long double x = cosl(3.14159265358979323846264338327950288L * (i + 0.75L) / (N + 0.5L));
    long double dp = 0;
    for (int it = 0; it < 100; it++) {
      long double p0 = 1, p1 = x;
      for (int k = 2; k <= N; k++) {
        long double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = N * (x * p1 - p0) / (x * x - 1);
      long double dx = p1 / dp;
      x -= dx;
      if (fabsl(dx) < 1e-19L) break;
    }
    gx[i] = (1 - x) / 2;
    gw[i] = 1 / ((1 - x * x) * dp * dp); /* 2 / ((1 - x^2) P'^2), halved for [0, 1] */
  }
}

/* int_{x0}^{x1} X^p |a + b X| (a + b X) dX (p = 0, 1) by 16-point Gauss, long double */
static long double piece(long double a, long double b, long double x0, long double x1, int p) {
  long double s = 0, h = x1 - x0;
  for (int k = 0; k < 16; k++) {
    long double X = x0 + h * gx[k], u = a + b * X;
    s += gw[k] * (p ? X : 1) * fabsl(u) * u;
  }
  return s * h;
}

static void reference(double a, double b, double l, long double* I0, long double* I1) {
  long double A = a, B = b, L = l;
  long double X0 = B != 0 ? -A / B : -1;
  if (X0 > 0 && X0 < L) {
    *I0 = piece(A, B, 0, X0, 0) + piece(A, B, X0, L, 0);
    *I1 = piece(A, B, 0, X0, 1) + piece(A, B, X0, L, 1);
  } else {
    *I0 = piece(A, B, 0, L, 0);
    *I1 = piece(A, B, 0, L, 1);
  }
}

/* the scales: int_0^l |u|^2 dX and int_0^l X |u|^2 dX (a polynomial: exact in closed form) */
static void scales(double a, double b, double l, long double* S0, long double* S1) {
  long double A = a, V = (long double)a + (long double)b * l, L = l;
  *S0 = L * (A * A + A * V + V * V) / 3;
  *S1 = L * L * (A * A + 2 * A * V + 3 * V * V) / 12;
}

/* ---- 1. the closed form against the reference --------------------------------------------- */

static double max_err0, max_err1, max_rel_noroot; /* over everything checked */

static void check_one(double a, double b, double l, const char* what) {
  double I0, I1;
  long double R0, R1, S0, S1;
  lh_absq_moments(a, b, l, &I0, &I1);
  reference(a, b, l, &R0, &R1);
  scales(a, b, l, &S0, &S1);
  /* below TINY the true values underflow in double (a = 0, b = 1e-300: I0 ~ 3e-604, whose
   * double is 0): there the error is absolute, 1e-14 TINY */
  const long double TINY = 1e-290L;
  double e0 = (double)(fabsl((long double)I0 - R0) / fmaxl(S0, TINY));
  double e1 = (double)(fabsl((long double)I1 - R1) / fmaxl(S1, TINY));
  max_err0 = fmax(max_err0, e0);
  max_err1 = fmax(max_err1, e1);
  CHECK_TRUE(e0 <= 1e-14 && e1 <= 1e-14,
             "%s: a = %.17g, b = %.17g, l = %.17g: I0 = %.17g (ref %.17Lg), I1 = %.17g (ref "
             "%.17Lg): errors %.3g, %.3g of the scales",
             what, a, b, l, I0, R0, I1, R1, e0, e1);
  /* no root inside: the integrand has one sign, so the error is relative to the value itself */
  long double X0 = b != 0 ? -(long double)a / b : -1;
  if (!(X0 > 0 && X0 < l) && R0 != 0) {
    double r0 = (double)(fabsl((long double)I0 - R0) / fmaxl(fabsl(R0), TINY));
    double r1 = (double)(fabsl((long double)I1 - R1) / fmaxl(fabsl(R1), TINY));
    max_rel_noroot = fmax(max_rel_noroot, fmax(r0, r1));
    CHECK_TRUE(r0 <= 1e-14 && r1 <= 1e-14, "%s (no root inside): relative errors %.3g %.3g", what,
               r0, r1);
  }
  /* u |u| u = |u|^3 >= 0: a I0 + b I1 = int |u|^3 is never negative (the drag dissipates) */
  CHECK_TRUE(a * I0 + b * I1 >= 0, "%s: a I0 + b I1 = %g < 0", what, a * I0 + b * I1);
}

/* a magnitude spread over decades with a random sign */
static double spread(double lo_exp, double hi_exp) {
  double m = pow(10, check_urand(&rng, lo_exp, hi_exp));
  return check_urand(&rng, 0, 1) < 0.5 ? -m : m;
}

static void test_closed_form(void) {
  /* edge cases with known values */
  double I0, I1;
  const double a = 0.3, l = 0.097;
  lh_absq_moments(a, 0, l, &I0, &I1);
  CHECK_NEAR(I0, a * a * l, 0, 2e-16, "b = 0: I0 = |a| a l");
  CHECK_NEAR(I1, a * a * l * l / 2, 0, 2e-16, "b = 0: I1 = |a| a l^2/2");
  lh_absq_moments(-a, 0, l, &I0, &I1);
  CHECK_NEAR(I0, -a * a * l, 0, 2e-16, "b = 0, a < 0");
  CHECK_NEAR(I1, -a * a * l * l / 2, 0, 2e-16, "b = 0, a < 0: I1");
  lh_absq_moments(a, 1e-300, l, &I0, &I1);
  CHECK_NEAR(I0, a * a * l, 0, 2e-16, "b = 1e-300: I0 = |a| a l");
  CHECK_NEAR(I1, a * a * l * l / 2, 0, 2e-16, "b = 1e-300: I1");
  lh_absq_moments(a, -1e-300, l, &I0, &I1);
  CHECK_NEAR(I0, a * a * l, 0, 2e-16, "b = -1e-300: I0");
  lh_absq_moments(0, 0, l, &I0, &I1);
  CHECK_TRUE(I0 == 0 && I1 == 0, "a = b = 0: 0");
  lh_absq_moments(0, 2, 0.125, &I0, &I1); /* a = 0: root at X = 0, I = b^2 l^3/3, b^2 l^4/4 */
  CHECK_NEAR(I0, 4 * pow(0.125, 3) / 3, 0, 2e-16, "a = 0: I0 = |b| b l^3/3");
  CHECK_NEAR(I1, 4 * pow(0.125, 4) / 4, 0, 2e-16, "a = 0: I1 = |b| b l^4/4");
  lh_absq_moments(0, -2, 0.125, &I0, &I1);
  CHECK_NEAR(I0, -4 * pow(0.125, 3) / 3, 0, 2e-16, "a = 0, b < 0: I0");
  lh_absq_moments(-0.25, 2, 0.125, &I0, &I1); /* root at X = l: u = 2 (X - l) <= 0 */
  CHECK_NEAR(I0, -4 * pow(0.125, 3) / 3, 0, 2e-16, "root at X = l: I0 = -b^2 l^3/3");
  CHECK_NEAR(I1, -4 * pow(0.125, 4) / 12, 0, 2e-16, "root at X = l: I1 = -b^2 l^4/12");
  lh_absq_moments(-0.125, 2, 0.125, &I0, &I1); /* root at the middle: I0 = 0 exactly */
  CHECK_TRUE(I0 == 0, "root at the middle: I0 = %g, want 0", I0);
  /* root at the middle: I1 = 2 int_{l/2}^{l} (X - l/2) b^2 (X - l/2)^2 dX = b^2 l^4 / 32 */
  CHECK_NEAR(I1, 4 * pow(0.125, 4) / 32, 0, 4e-16, "root at the middle: I1 = b^2 l^4/32");

  /* the edge cases and their neighbours against the reference */
  const double bs[] = {0, 1e-300, -1e-300, 1e-200, 1e-20, -1e-20, 1e-10, -1e-10, 1e-6, 3.1};
  for (size_t i = 0; i < sizeof(bs) / sizeof(bs[0]); i++) {
    check_one(0.3, bs[i], 0.097, "b small against a");
    check_one(-0.3, bs[i], 0.097, "b small against a < 0");
    check_one(0, bs[i], 0.097, "a = 0");
    check_one(1e-12, bs[i], 0.097, "tiny a");
  }
  check_one(-0.25, 2, 0.125, "root at X = l");
  check_one(-0.25 * (1 + 1e-15), 2, 0.125, "root just beyond X = l");
  check_one(-0.25 * (1 - 1e-15), 2, 0.125, "root just inside X = l");
  check_one(1e-17, -2, 0.125, "root just inside X = 0");
  check_one(-0.125, 2, 0.125, "root at the middle");
  check_one(-0.125 * (1 + 1e-9), 2, 0.125, "root near the middle");
  check_one(1e3, -1e4, 100, "largest values in bounds");

  /* the root near the middle: I0 is accurate relative to itself (its zero is the factor
   * |c| - 2|a|). l a power of 2, so that c = b l is exact; the reference is the factored exact
   * value l (|v| - |a|)(v^2 + |v||a| + a^2) / (3 |c|) in long double, where v = a + c and
   * |v| - |a| are exact. */
  double max_mid = 0;
  for (int k = 0; k < 2000; k++) {
    const double ll = 0.125, bb = spread(-2, 2), c = bb * ll;
    const double delta = spread(-12, -2), aa = -0.5 * c * (1 + delta);
    long double A = fabsl((long double)aa), V = (long double)aa + (long double)c;
    long double R0 = (long double)ll * (fabsl(V) - A) * (V * V + fabsl(V) * A + A * A) /
                     (3 * fabsl((long double)c));
    if (c < 0) R0 = -R0; /* the sign of u beyond the root is that of c */
    lh_absq_moments(aa, bb, ll, &I0, &I1);
    double e = (double)fabsl(((long double)I0 - R0) / R0);
    max_mid = fmax(max_mid, e);
    CHECK_TRUE(e <= 1e-14, "root near the middle (delta %.3g): I0 = %.17g, want %.17Lg (%.3g)",
               delta, I0, R0, e);
  }
  printf("root near the middle (1e-12 <= |t0 - 1/2| <= 1e-2): I0 relative to itself %.3g\n",
         max_mid);

  /* random (a, b, l): a and b l over many decades, roots anywhere */
  int nroot = 0;
  const int nrand = 20000;
  for (int k = 0; k < nrand; k++) {
    double ll = pow(10, check_urand(&rng, -3, 0.5));
    double aa = spread(-8, 1);
    double c;
    int kind = k % 4;
    if (kind == 0) { /* root inside at a random place */
      double t0 = check_urand(&rng, 0, 1);
      c = t0 > 0 ? -aa / t0 : 1;
    } else if (kind == 1) { /* |b l| tiny against |a| */
      c = aa * spread(-18, -4);
    } else { /* anything */
      c = spread(-8, 1);
    }
    double b = c / ll;
    double X0 = b != 0 ? -aa / b : -1;
    nroot += X0 > 0 && X0 < ll;
    check_one(aa, b, ll, "random");
  }
  CHECK_TRUE(nroot > nrand / 4, "%d of %d random cases have their root inside", nroot, nrand);
  printf("closed form vs split 16-point Gauss (long double), %d random cases (%d with the root "
         "inside) + edges:\n  max error I0 %.3g, I1 %.3g of int |u|^2, int X |u|^2; relative "
         "error without a root inside %.3g\n",
         nrand, nroot, max_err0, max_err1, max_rel_noroot);
}

/* ---- 2. Gauss-Legendre converges to the closed form -------------------------------------- */

static void test_gauss_convergence(void) {
  static lhModel* g;
  tm_amphibot3(&g);
  const int nsample = 400;
  double err[LH_MAXGAUSS + 1], noroot[LH_MAXGAUSS + 1];
  for (int N = 1; N <= LH_MAXGAUSS; N++) {
    g->ngauss = N;
    char e[LH_ERRLEN];
    CHECK_TRUE(lh_model_finalize(g, e, sizeof(e)) == LH_OK, "finalize N = %d", N);
    unsigned long long st = 0x9E3779B97F4A7C15ull; /* the same samples for every N */
    err[N] = noroot[N] = 0;
    for (int s = 0; s < nsample; s++) {
      const double l = 0.097, a = check_urand(&st, -1, 1);
      /* root inside at t0 in (0.02, 0.98), and a case without a root */
      const double t0 = check_urand(&st, 0.02, 0.98), b = -a / (t0 * l);
      const double bn = check_urand(&st, -0.9, 0.9) * fabs(a) / l;
      for (int pass = 0; pass < 2; pass++) {
        double bb = pass ? bn : b, I0, I1, G0 = 0, G1 = 0;
        long double S0, S1;
        lh_absq_moments(a, bb, l, &I0, &I1);
        scales(a, bb, l, &S0, &S1);
        for (int k = 0; k < N; k++) {
          double X = l * g->gauss_x[k], w = l * g->gauss_w[k], u = a + bb * X;
          G0 += w * fabs(u) * u;
          G1 += w * X * fabs(u) * u;
        }
        double ev = fmax(fabs(G0 - I0) / (double)S0, fabs(G1 - I1) / (double)S1);
        if (pass)
          noroot[N] = fmax(noroot[N], ev);
        else
          err[N] = fmax(err[N], ev);
      }
    }
  }
  printf("Gauss-Legendre vs the closed form, max error of I0, I1 over %d root positions (of the "
         "scales):\n ",
         nsample);
  for (int N = 1; N <= LH_MAXGAUSS; N++) printf(" N=%d %.2e", N, err[N]);
  printf("\n  without a root inside, N >= 2:");
  double worst = 0;
  for (int N = 2; N <= LH_MAXGAUSS; N++) worst = fmax(worst, noroot[N]);
  printf(" %.2e (exact: the integrand is a polynomial of degree <= 3)\n", worst);
  CHECK_TRUE(worst <= 1e-14, "Gauss with N >= 2 is exact without a root inside: %.3g", worst);
  /* the error falls as N grows (over each doubling), at an algebraic rate */
  for (int N = 2; N <= LH_MAXGAUSS / 2; N++)
    CHECK_TRUE(err[2 * N] < err[N], "error with %d points %.3g >= with %d points %.3g", 2 * N,
               err[2 * N], N, err[N]);
  double rate = log(err[4] / err[16]) / log(4.0);
  printf("  rate between N = 4 and 16: error ~ N^-%.2f (|u| u is C^1, not C^2, at the root)\n",
         rate);
  CHECK_TRUE(rate > 2.5 && rate < 4.5, "algebraic rate %.3g, expected about 3", rate);
  CHECK_TRUE(err[16] > 1e-12, "with a root inside Gauss is not exact (error %.3g at N = 16)",
             err[16]);
}

/* ---- 3. the exact model ------------------------------------------------------------------- */

static lhModel *me, *mg;
static lhData* d;

static void test_exact_model(void) {
  tm_amphibot3(&mg);
  tm_copy(&me, mg);
  me->quadrature = LH_QUAD_EXACT;
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_finalize(me, err, sizeof(err)) == LH_OK, "exact model: %s", err);
  /* lh_hydro uses the closed form; the drag power is <= 0 */
  unsigned long long st = 0xD1B54A32D192ED03ull;
  double pmax = -INFINITY;
  for (int s = 0; s < 2000; s++) {
    tm_data_zero(d);
    for (int j = 0; j <= me->njnt; j++) {
      d->eta[j][0] = check_urand(&st, -0.6, 0.6);
      d->eta[j][1] = check_urand(&st, -0.6, 0.6);
      d->eta[j][5] = s % 3 ? check_urand(&st, -15, 15) : 0;
    }
    lh_hydro(me, d);
    for (int j = 0; j <= me->njnt; j++) {
      if (!me->body_segment[j]) continue;
      double I0, I1, l = me->body_length[j];
      lh_absq_moments(d->eta[j][1], d->eta[j][5], l, &I0, &I1);
      if (s < 50) {
        CHECK_TRUE(d->F_res_lat[j][1] == -0.5 * me->seg_C2[j] * I0, "lh_hydro f_n = closed form");
        CHECK_TRUE(d->F_res_lat[j][5] == -0.5 * me->seg_C2[j] * I1, "lh_hydro c_z = closed form");
      }
      double p = 0;
      for (int k = 0; k < 6; k++) p += (d->F_res_ax[j][k] + d->F_res_lat[j][k]) * d->eta[j][k];
      pmax = fmax(pmax, p);
      CHECK_TRUE(p <= 0, "exact drag power %g > 0 (body %d)", p, j);
    }
  }
  printf("exact model: largest drag power on a segment over 2000 random twists %.3g W (<= 0)\n",
         pmax);

  /* power balance along a swim (as test_power_balance in test_physics.c, exact quadrature) */
  lhGait g = lh_gait_default();
  lh_data_reset(me, d, &g);
  const double dt = 1e-4;
  lhObs o;
  lh_observe(me, d, &o);
  double E0 = o.kinetic + o.spring, P_prev = o.p_motor + o.p_drag + o.p_caudal, W = 0, Wabs = 0;
  double Pm[3], Ep[3], maxerr = 0, pdrag_max = -INFINITY;
  for (int k = 0; k < 20000; k += 2) {
    Pm[0] = P_prev;
    for (int s = 1; s <= 2; s++) {
      lh_step(me, d, dt);
      lh_observe(me, d, &o);
      Pm[s] = o.p_motor + o.p_drag + o.p_caudal;
      Ep[s] = o.kinetic + o.spring;
      pdrag_max = fmax(pdrag_max, o.p_drag);
    }
    W += dt / 3 * (Pm[0] + 4 * Pm[1] + Pm[2]);
    Wabs += dt / 3 * (fabs(Pm[0]) + 4 * fabs(Pm[1]) + fabs(Pm[2]));
    P_prev = Pm[2];
    maxerr = fmax(maxerr, fabs(Ep[2] - E0 - W));
  }
  CHECK_TRUE(Wabs > 0.1, "work exchanged %g J", Wabs);
  CHECK_TRUE(maxerr < 1e-7 * Wabs, "exact: power balance max error %.3g J of %.3g J", maxerr, Wabs);
  CHECK_TRUE(pdrag_max <= 0, "exact: drag power along the swim %g > 0", pdrag_max);
  printf("exact model: power balance max error %.2e J of %.3g J exchanged; drag power <= %.3g W\n",
         maxerr, Wabs, pdrag_max);

  /* a whole swim: exact against Gauss-6 (the paper's) and Gauss-16 */
  lhRunOpts ro = lh_run_opts_default(); /* 10 s, dt = 5e-4 s */
  lhResult rg, re, r16;
  static lhModel* m16;
  tm_copy(&m16, mg);
  m16->ngauss = 16;
  lh_model_finalize(m16, err, sizeof(err));
  CHECK_TRUE(lh_run(mg, d, &mg->gait, &ro, &rg) == LH_OK, "Gauss-6 swim: %s", d->msg);
  CHECK_TRUE(lh_run(me, d, &me->gait, &ro, &re) == LH_OK, "exact swim: %s", d->msg);
  CHECK_TRUE(lh_run(m16, d, &m16->gait, &ro, &r16) == LH_OK, "Gauss-16 swim: %s", d->msg);
  double dpos6 = hypot(re.x - rg.x, re.y - rg.y), dpos16 = hypot(re.x - r16.x, re.y - r16.y);
  double dv6 = fabs(re.speed - rg.speed) / re.speed, dv16 = fabs(re.speed - r16.speed) / re.speed;
  printf("10 s AmphiBot III swim (default gait, dt = 5e-4 s): speed exact %.9f, Gauss-6 %.9f, "
         "Gauss-16 %.9f m/s\n  exact - Gauss-6: speed %.3g relative, final head position %.3g m, "
         "yaw %.3g rad; exact - Gauss-16: %.3g relative, %.3g m\n",
         re.speed, rg.speed, r16.speed, dv6, dpos6, fabs(re.yaw - rg.yaw), dv16, dpos16);
  CHECK_TRUE(dv6 < 1e-3 && dpos6 < 1e-3, "exact vs Gauss-6: speed %.3g, position %.3g m", dv6,
             dpos6);
  CHECK_TRUE(dv6 > 0 || dpos6 > 0, "the exact swim is not the Gauss one");
  CHECK_TRUE(dpos16 < dpos6, "Gauss-16 (%.3g m) is closer to exact than Gauss-6 (%.3g m)", dpos16,
             dpos6);
}

int main(void) {
  d = tm_data_big();
  gauss16();
  test_closed_form();
  test_gauss_convergence();
  test_exact_model();
  return check_summary("test_quadrature");
}
