/* SPDX-License-Identifier: MIT */
/* Hydrodynamic wrenches that are not folded into the inertias (paper section 3.3).
 * The reactive body forces -M_react eta_dot - beta_react live in the recursion through
 * body_Mtot and the Kirchhoff bias (docs/conventions.md, Kirchhoff bias (12)). Everything here is
 * the force OF the fluid ON the body, in the body frame, at O_j. */
#include "internal.h"
#include "dynamics/lanes_scalar.h"

#include <math.h>
#include <string.h>

/* With c = b l and v = a + c, u = a + b X runs linearly from a to v; in t = X / l,
 * I0 = l int_0^1 |u| u dt, I1 = l^2 int_0^1 t |u| u dt.
 * - No sign change inside (a v >= 0, sign s): |u| u = s u^2, and the Bernstein form of u^2 on
 *   [0, 1] gives I0 = s l (a^2 + a v + v^2)/3, I1 = s l^2 (a^2 + 2 a v + 3 v^2)/12: a sum of
 *   terms of one sign, no division (b = 0: I0 = |a| a l, I1 = |a| a l^2/2).
 * - A root t0 = |a|/|c| inside (a, v of opposite signs, |c| = |a| + |v|): on each side u is
 *   linear from 0, so with alpha = |a|/|c|, beta = |v|/|c| (alpha + beta = 1) and s = sign(c),
 *   I0 = s l c^2 (beta - alpha)(alpha^2 + alpha beta + beta^2)/3, beta - alpha = (|c| - 2|a|)/|c|,
 *   I1 = s l^2 c^2 (beta^3 (4 alpha + 3 beta) - alpha^4)/12;
 *   |c| > |a| here, so the division is by the largest scale, never by a small b. I0 is then
 *   accurate relative to itself (its zero, the root at the middle, is the factor |c| - 2|a|);
 *   I1 is accurate relative to int_0^l X |u|^2 dX, the cancellation of the integrand's two
 *   signs being the problem's own. */
void lh_absq_moments(double a, double b, double l, double* I0, double* I1) {
  const double c = b * l, v = a + c;
  const double A = fabs(a), B = fabs(v);
  if ((a < 0 && v > 0) || (a > 0 && v < 0)) {
    const double S = fabs(c), s = c > 0 ? 1.0 : -1.0;
    const double al = A / S, be = B / S, S2 = S * S;
    *I0 = s * l * S2 * ((S - 2 * A) / S) * (al * al + al * be + be * be) / 3;
    *I1 = s * l * l * S2 * (be * be * be * (4 * al + 3 * be) - al * al * al * al) / 12;
  } else {
    const double s = (a > 0 || v > 0) ? 1.0 : (a < 0 || v < 0) ? -1.0 : 0.0;
    *I0 = s * l * (A * A + A * B + B * B) / 3;
    *I1 = s * l * l * (A * A + 2 * A * B + 3 * B * B) / 12;
  }
}

LH_CLONES void lh_hydro(const lhModel* m, lhData* d) {
  const int n = m->njnt;
  /* (the arrays in restrict locals: they are disjoint, as when they were lhData's own members) */
  double(*restrict Fax)[6] = d->F_res_ax, (*restrict Flat)[6] = d->F_res_lat;
  const double(*restrict etas)[6] = (const double(*)[6])d->eta;
  const int* restrict seg = m->body_segment;
  /* the fluid forces have only in-plane entries (axial: x; lateral: y and the moment z; caudal:
   * x, y, z): those are written at every evaluation, the others are 0 since lh_data_reset (and
   * lh_accel) cleared them */
  for (int j = 0; j <= n; j++)
    if (!(seg[j] && (m->hydro & LH_HYDRO_RESISTIVE))) /* (else written below) */
      Fax[j][0] = Flat[j][1] = Flat[j][5] = 0;
  d->F_caudal[0] = d->F_caudal[1] = d->F_caudal[5] = 0;

  if (m->hydro & LH_HYDRO_RESISTIVE) {
    /* eq. (16): F_res = 1/2 int_0^l Ad_X^T (C_1 |V_X| V_X s + C_2 |V_Y| V_Y n, 0) dX, and the
     * fluid acts with -F_res (docs/conventions.md, Sign of the resistive force). V(X) = V + Omega x
     * X s, so V_X = V_x along the segment and V_Y(X) = V_y + Omega_z X; the moment of the lateral
     * force about O_j is X s x f = X f_n a. C_3 = C_4 = 0 (section 5.2.2). */
    const int* restrict segs = m->planar_seg; /* (the segments, in increasing j) */
    const lhPlanarBody* restrict pb = m->planar_body;
    for (int i = 0; i < m->planar_nseg; i++) {
      const int j = segs[i];
      const double* eta = etas[j];
      const double l = pb[j].l, C1 = pb[j].C1, C2 = pb[j].C2;
      Fax[j][0] = lk_drag_axial(C1, l, eta[0]);
      if (m->quadrature == LH_QUAD_EXACT) {
        double I0, I1;
        lh_absq_moments(eta[1], eta[5], l, &I0, &I1);
        Flat[j][1] = -0.5 * C2 * I0;
        Flat[j][5] = -0.5 * C2 * I1;
      }
    }
    /* Gauss-Legendre: at X_k = l x_k with weights l w_k, f_k = -1/2 C_2 |V_Y| V_Y l w_k,
     * F_res_lat = (0, sum f_k, 0, 0, 0, sum X_k f_k), the sums in k order, several segments at
     * once (lh_hydro_lateral_gauss) */
    if (m->quadrature != LH_QUAD_EXACT) lh_hydro_lateral_gauss(m, d);
  }

  if ((m->hydro & LH_HYDRO_CAUDAL) && m->body_segment[n]) {
    /* eq. (15) with the corrected sign (docs/conventions.md, Sign of the caudal term): F_caudal =
     * +beta^+_react,n. At the trailing edge X = l_n, V_X = V.s and w = V(l_n).n; with M_bar = mu n
     * n^T: f = mu V_X w n - 1/2 mu w^2 s, moment l_n s x f = l_n mu V_X w a. */
    const double* eta = d->eta[n];
    lk_caudal(m->body_length[n], m->seg_ma[n], eta[0], eta[1], eta[5], &d->F_caudal[0],
              &d->F_caudal[1], &d->F_caudal[5]); /* (w = (V + Omega x l s) . n) */
  }
}
