/* SPDX-License-Identifier: MIT */
/* The free surface on the 3-D path (docs/conventions.md, Free surface): the water fills z <
 * surface_z of the earth frame (z up). Each segment's section at each Gauss point X_i = l x_i of
 * the drag's quadrature is an ellipse (semi-axes a_n along n, a_b along b) of which a fraction
 * f_i lies below the surface (closed form, lh_surface_fraction). Then
 *   - buoyancy: rho g V_j w_i f_i up at the immersed centroid of slice i, for each i: the exact
 *     gradient of the quadrature's buoyancy potential rho g V_j sum_i w_i <depth>_i, so that the
 *     submerged volume acts at its centroid (the displaced volume: the segment's elliptic cylinder
 *     of volume V_j, translated so that its centroid is the centre of buoyancy b_j); the weight
 *     m_j g stays at the centre of mass;
 *   - drag (16): each Gauss point's force times f_i (axial: times phi_j = sum_i w_i f_i);
 *   - caudal (15): times f at the trailing edge;
 *   - reactive (11): the added inertia M_a,j times phi_j, in the recursion and in the Kirchhoff
 *     bias, with the Lagrangian terms of an added mass that depends on the pose,
 *     F = 1/2 (eta^T M_a eta) G_j - (G_j . eta) M_a eta, phi_j' = G_j . eta_j,
 *     which make the kinetic energy's rate the power of the other forces (no energy created);
 *   - no waves, no surface suction, no air drag. */
#include "internal.h"
#include "dynamics/spatial.h"
#include "io/model_keys.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int lh_model_has_surface(const lhModel* m) {
  return !isnan(m->surface_z);
}

int lh_surface_rules(const lhModel* m, lhModelFault* f) {
  const double z = m->surface_z;
  if (isnan(z) || (isfinite(z) && fabs(z) <= LH_MAX_SURFACE_Z)) return LH_OK;
  if (f) {
    memset(f, 0, sizeof(*f));
    f->body = f->joint = f->module = -1;
    snprintf(f->field, sizeof(f->field), "surface_z");
    snprintf(f->rule, sizeof(f->rule), "%g m is not a finite height within +-%g m", z,
             LH_MAX_SURFACE_Z);
    snprintf(f->msg, sizeof(f->msg), "surface_z: %.480s", f->rule);
  }
  return LH_ERR_MODEL;
}

int lh_model_set_surface(lhModel* m, int has, double z, char* err, size_t errlen) {
  if (err && errlen) err[0] = 0;
  if (!m || (has != 0 && has != 1)) {
    if (err && errlen)
      snprintf(err, errlen, "lh_model_set_surface: %s", m ? "has must be 0 or 1" : "m is NULL");
    return LH_ERR_ARG;
  }
  const double z0 = m->surface_z;
  m->surface_z = has ? z : NAN;
  if (has && isnan(z)) m->surface_z = INFINITY; /* refused below, as any non-finite height */
  lhModelFault f;
  if (lh_model_validate(m, &f)) {
    m->surface_z = z0;
    if (err && errlen) snprintf(err, errlen, "%s", f.msg);
    return LH_ERR_MODEL;
  }
  if (!has) { /* no longer given: not written */
    const int b = lh_key_bit(lh_key_find("environment", "surface_z"));
    m->given[b / 8] = (unsigned char)(m->given[b / 8] & ~(1u << (b % 8)));
  }
  return lh_model_finalize(m, err, errlen); /* validated: cannot fail */
}

int lh_model_get_surface(const lhModel* m, double* z) {
  const int has = m && lh_model_has_surface(m);
  if (z) *z = has ? m->surface_z : NAN;
  return has;
}

/* The unit disk's part t < x (t along a unit direction, x in [-1, 1]) has the area
 * A(x) = acos(-x) + x sqrt(1 - x^2) and the first moment int t dA = -2/3 (1 - x^2)^(3/2). An
 * ellipse y n + z b (y/a_n)^2 + (z/a_b)^2 <= 1 rises y n_z + z b_z above its centre, which is
 * h_v t in the unit disk (u, v) = (y/a_n, z/a_b), t = d.(u, v), d = (a_n n_z, a_b b_z)/h_v: its
 * part below the surface, dep below the centre, is the disk's t < x = dep/h_v, an affine image
 * (areas and centroids map). */
double lh_surface_fraction(double dep, double an, double ab, double nz, double bz, double* hv,
                           double* ubar, double* tc) {
  const double h = sqrt((an * nz) * (an * nz) + (ab * bz) * (ab * bz));
  if (hv) *hv = h;
  double f, u, c = 0;
  if (!(h > 0)) { /* a level section (the segment upright): all in or all out */
    f = dep > 0 ? 1 : dep < 0 ? 0 : 0.5;
    u = dep > 0 ? dep : 0;
  } else {
    const double x = fmax(-1.0, fmin(1.0, dep / h));
    const double r = sqrt(1 - x * x), r3 = r * r * r;
    f = (acos(-x) + x * r) / M_PI;
    /* the mean depth dep - h_v t over the immersed part, times f: dep f + h_v 2/3 r^3 / pi;
     * the centroid t_c = -2/3 r^3 / (pi f) */
    u = dep * f + h * (2.0 / 3) * r3 / M_PI;
    if (f > 0) c = -(2.0 / 3) * r3 / (M_PI * f);
    if (x >= 1) u = dep, c = 0;
    if (x <= -1) f = 0, u = 0, c = 0;
  }
  if (ubar) *ubar = u;
  if (tc) *tc = c;
  return f;
}

/* the displaced volume V_j and centre of buoyancy b_j (docs/3d.md: the neutral volume m_j / rho
 * at the centre of mass without a buoyancy given) */
static double buoy_of(const lhModel* m, int j, double b[3]) {
  const int by = m->body_buoy[j];
  const double mass = m->body_mass[j];
  b[0] = by ? m->body_cob[j][0] : mass > 0 ? m->body_ms[j] / mass : 0;
  b[1] = by ? m->body_cob[j][1] : 0;
  b[2] = by ? m->body_cob[j][2] : 0;
  return by ? m->body_volume[j] : mass / m->rho_f;
}

/* The earth heights z_j of the frames' origins O_j (1), from the head's p0z. */
static double origin_z(const lhModel* m, const lhData* d, int j, double zprev) {
  return j == 0 ? zprev : zprev + m->jnt_offset[j] * d->rot3[j - 1][6];
}

/* The buoyancy of body j (frame j, at O_j) into F, and its potential / (rho g) as return; *vin
 * (may be NULL) its immersed volume, sum_i V_j w_i f_i, m^3. */
static double buoyancy(const lhModel* m, const lhData* d, int j, double zj, double F[6],
                       double* vin) {
  const double* R = d->rot3[j];
  const double up[3] = {R[6], R[7], R[8]}; /* R^T (0, 0, 1): the earth's z in frame j */
  double b[3];
  const double V = buoy_of(m, j, b), rg = m->rho_f * m->gravity;
  memset(F, 0, 6 * sizeof(double));
  if (!m->body_segment[j]) { /* a shaft: all in or all out at b_j */
    const double dep = m->surface_z - (zj + up[0] * b[0] + up[1] * b[1] + up[2] * b[2]);
    const double f = dep > 0 ? 1 : dep < 0 ? 0 : 0.5;
    if (vin) *vin = V * f;
    for (int k = 0; k < 3; k++) F[k] = rg * V * f * up[k];
    lhu_cross(F + 3, b, F);
    return V * (dep > 0 ? dep : 0);
  }
  const double l = m->body_length[j];
  const double an = 0.5 * (m->body_width[j] > 0 ? m->body_width[j] : m->body_height[j]);
  const double ab = 0.5 * m->body_height[j];
  double xbar = 0;
  for (int i = 0; i < m->ngauss; i++) xbar += m->gauss_w[i] * m->gauss_x[i] * l;
  double U = 0, vi = 0;
  for (int i = 0; i < m->ngauss; i++) {
    /* slice i's centre: the Gauss point shifted by b_j - (xbar, 0, 0) */
    const double c[3] = {m->gauss_x[i] * l + (b[0] - xbar), b[1], b[2]};
    const double dep = m->surface_z - (zj + up[0] * c[0] + up[1] * c[1] + up[2] * c[2]);
    double hv, ub, tc;
    const double f = lh_surface_fraction(dep, an, ab, up[1], up[2], &hv, &ub, &tc);
    U += V * m->gauss_w[i] * ub;
    vi += V * m->gauss_w[i] * f;
    if (!(f > 0)) continue;
    /* the immersed centroid of the slice: t_c (a_n^2 n_z, a_b^2 b_z) / h_v across it */
    const double p[3] = {c[0], c[1] + (hv > 0 ? tc * an * an * up[1] / hv : 0),
                         c[2] + (hv > 0 ? tc * ab * ab * up[2] / hv : 0)};
    const double Bi = rg * V * m->gauss_w[i] * f, fi[3] = {Bi * up[0], Bi * up[1], Bi * up[2]};
    double mi[3];
    lhu_cross(mi, p, fi);
    for (int k = 0; k < 3; k++) F[k] += fi[k], F[3 + k] += mi[k];
  }
  if (vin) *vin = vi;
  return U;
}

/* Segment j's immersed fraction at its Gauss points (unshifted: the drag's sections), f[i], and
 * the mean phi_j and its gradient G_j (phi_j' = G_j . eta_j; eta_j in frame j). */
static double immersion(const lhModel* m, const lhData* d, int j, double zj, double* f,
                        double G[6]) {
  const double* R = d->rot3[j];
  const double up[3] = {R[6], R[7], R[8]};
  const double l = m->body_length[j];
  const double an = 0.5 * (m->body_width[j] > 0 ? m->body_width[j] : m->body_height[j]);
  const double ab = 0.5 * m->body_height[j];
  double phi = 0;
  memset(G, 0, 6 * sizeof(double));
  /* the rates: dep' = -up . (V + Omega x c) and up' = up x Omega, so
   * d dep / d(V, Omega) = -(up, c x up) and d h_v / d Omega =
   * (a_n^2 n_z (up_z, 0, -up_x) + a_b^2 b_z (-up_y, up_x, 0)) / h_v */
  for (int i = 0; i < m->ngauss; i++) {
    const double X = m->gauss_x[i] * l;
    const double dep = m->surface_z - (zj + up[0] * X);
    double hv;
    f[i] = lh_surface_fraction(dep, an, ab, up[1], up[2], &hv, NULL, NULL);
    phi += m->gauss_w[i] * f[i];
    if (!(hv > 0)) continue;
    const double x = dep / hv;
    if (!(x > -1 && x < 1)) continue;
    const double fp = 2 * sqrt(1 - x * x) / M_PI; /* df/dx */
    const double c[3] = {X, 0, 0};
    double cu[3];
    lhu_cross(cu, c, up);
    const double nz = up[1], bz = up[2];
    const double dh[3] = {(an * an * nz * up[2] - ab * ab * bz * up[1]) / hv,
                          ab * ab * bz * up[0] / hv, -an * an * nz * up[0] / hv};
    const double s = m->gauss_w[i] * fp / hv; /* d x = (d dep - x d h_v) / h_v */
    for (int k = 0; k < 3; k++) {
      G[k] += s * -up[k];
      G[3 + k] += s * (-cu[k] - x * dh[k]);
    }
  }
  return phi;
}

void lh_surface3d(const lhModel* m, lhData* d, const double p0[3], const double (*eta)[6],
                  double (*Fg)[6]) {
  lhWork* w = d->work;
  const int n = m->njnt;
  const double g = m->gravity;
  double zj = p0 ? p0[2] : 0;
  for (int j = 0; j <= n; j++) {
    zj = origin_z(m, d, j, zj);
    const double* R = d->rot3[j];
    const double e[3] = {-R[6], -R[7], -R[8]}; /* R^T (0, 0, -1) */
    /* the weight m_j g at the centre of mass, and the buoyancy of the immersed part */
    double B[6];
    buoyancy(m, d, j, zj, B, NULL);
    const double ms[3] = {m->body_ms[j], 0, 0};
    for (int k = 0; k < 3; k++) Fg[j][k] = m->body_mass[j] * g * e[k] + B[k];
    lhu_cross(Fg[j] + 3, ms, e);
    for (int k = 3; k < 6; k++) Fg[j][k] = g * Fg[j][k] + B[k];
    memcpy(w->sf_Mt[j], m->body_Mtot3[j], sizeof(w->sf_Mt[j]));
    w->sf_phi[j] = 1;
    memset(w->sf_G[j], 0, sizeof(w->sf_G[j]));
    if (!m->body_segment[j]) continue;
    double f[LH_MAXGAUSS], G[6];
    const double phi = immersion(m, d, j, zj, f, G), l = m->body_length[j];
    w->sf_phi[j] = phi;
    memcpy(w->sf_G[j], G, sizeof(G));
    /* the drag (16) per Gauss point times f_i (the Gauss sums whatever m->quadrature) */
    if (m->hydro & LH_HYDRO_RESISTIVE) {
      const double* v = eta[j];
      const double C2 = m->seg_C2[j], C2b = m->seg_C2b[j];
      double fn = 0, cz = 0, fb = 0, cy = 0;
      for (int i = 0; i < m->ngauss; i++) {
        const double X = m->gauss_x[i] * l, wk = m->gauss_w[i] * l * f[i];
        const double Vn = v[1] + v[5] * X, Vb = v[2] - v[4] * X;
        const double a = -0.5 * C2 * fabs(Vn) * Vn * wk, b = -0.5 * C2b * fabs(Vb) * Vb * wk;
        fn += a, cz += X * a, fb += b, cy -= X * b;
      }
      d->F_res_ax[j][0] = -0.5 * m->seg_C1[j] * fabs(v[0]) * v[0] * l * phi;
      d->F_res_lat[j][1] = fn, d->F_res_lat[j][2] = fb;
      d->F_res_lat[j][4] = cy, d->F_res_lat[j][5] = cz;
    }
    if (j == n) { /* the caudal term (15) times f at the trailing edge X = l_n */
      const double an = 0.5 * (m->body_width[j] > 0 ? m->body_width[j] : m->body_height[j]);
      const double fte = lh_surface_fraction(m->surface_z - (zj + R[6] * l), an,
                                             0.5 * m->body_height[j], R[7], R[8], NULL, NULL, NULL);
      for (int k = 0; k < 6; k++) d->F_caudal[k] *= fte;
    }
    if (!(m->hydro & LH_HYDRO_REACTIVE)) continue;
    /* the added inertia phi_j M_a,j: in the recursion, in the bias (linear in M: the rigid bias
     * plus phi_j times the added one, relative to the water in a current), and the Lagrangian
     * terms of a pose-dependent added mass */
    const double* Ma = m->body_Mreact3[j];
    for (int k = 0; k < 36; k++) w->sf_Mt[j][k] = m->body_M3[j][k] + phi * Ma[k];
    double br[6], Mv[6];
    lhu_kirchhoff(br, m->body_M3[j], d->eta[j]);
    for (int k = 0; k < 6; k++) d->beta[j][k] = br[k] + phi * (d->beta[j][k] - br[k]);
    lhu_mat6_vec(Mv, Ma, eta[j]);
    double T2 = 0, Ge = 0;
    for (int k = 0; k < 6; k++) T2 += eta[j][k] * Mv[k], Ge += G[k] * d->eta[j][k];
    for (int k = 0; k < 6; k++) Fg[j][k] += 0.5 * T2 * G[k] - Ge * Mv[k];
  }
}

double lh_surface_energy(const lhModel* m, const lhData* d) {
  const double rg = m->rho_f * m->gravity;
  double E = 0, zj = d->pos3[0][2];
  for (int j = 0; j <= m->njnt; j++) {
    zj = origin_z(m, d, j, zj);
    double M[36], Mv[6], B[6];
    const double phi = m->body_segment[j] ? d->work->sf_phi[j] : 0;
    for (int k = 0; k < 36; k++)
      M[k] = m->body_M3[j][k] + (m->hydro & LH_HYDRO_REACTIVE ? phi * m->body_Mreact3[j][k] : 0);
    lhu_mat6_vec(Mv, M, d->eta[j]);
    double T = 0;
    for (int k = 0; k < 6; k++) T += d->eta[j][k] * Mv[k];
    /* weight: m g z_c = g (m_j z_j + ms_j s_z); buoyancy: rho g V <depth> */
    E += 0.5 * T + m->gravity * (m->body_mass[j] * zj + m->body_ms[j] * d->rot3[j][6]) +
         rg * buoyancy(m, d, j, zj, B, NULL);
  }
  return E;
}

double lh_surface_immersed(const lhModel* m, const lhData* d, double z0) {
  double vin = 0, vol = 0, zj = z0;
  for (int j = 0; j <= m->njnt; j++) {
    zj = origin_z(m, d, j, zj);
    double B[6], b[3], vj = 0;
    vol += buoy_of(m, j, b);
    buoyancy(m, d, j, zj, B, &vj);
    vin += vj;
  }
  /* (within [0, 1]: the quadrature's weights sum to 1 only to rounding) */
  return vol > 0 ? fmin(1, fmax(0, vin / vol)) : NAN;
}
