/* SPDX-License-Identifier: MIT */
/* Spatial (6-D) algebra, twists and wrenches linear first: eta = (V, Omega), F = (f, c).
 * 6x6 matrices are row-major double[36]. Pure functions, output first (lhu_ prefix). */
#ifndef LH_SPATIAL_H
#define LH_SPATIAL_H
#include "dynamics/lanes_scalar.h"

/* a x b */
static inline void lhu_cross(double out[3], const double a[3], const double b[3]) {
  double t0 = a[1] * b[2] - a[2] * b[1];
  double t1 = a[2] * b[0] - a[0] * b[2];
  double t2 = a[0] * b[1] - a[1] * b[0];
  out[0] = t0;
  out[1] = t1;
  out[2] = t2;
}

/* hat(v): the 3x3 skew matrix with hat(v) b = v x b (row-major). */
void lhu_hat(double out[9], const double v[3]);
/* out = A B (6x6); out may not alias A or B. */
void lhu_mat6_mul(double out[36], const double A[36], const double B[36]);
/* out = A^T B (6x6). */
void lhu_mat6_tmul(double out[36], const double A[36], const double B[36]);
/* out = A x (6x6 times 6); out may not alias x. */
void lhu_mat6_vec(double out[6], const double A[36], const double x[6]);
/* out = A^T x. */
void lhu_mat6_tvec(double out[6], const double A[36], const double x[6]);

/* Rigid spatial inertia about O: [m 1, -hat(ms); hat(ms), I] with ms = m c (first moment). */
void lhu_inertia(double out[36], double mass, const double ms[3], const double I[9]);

/* Ad_{j g_{j-1}} (3) for a joint rotating by r about z, offset d along x of frame j-1:
 * R = Rz(r), P = (d,0,0), Ad = [R^T, R^T hat(P)^T; 0, R^T]. c = cos r, s = sin r. */
void lhu_ad_joint(double out[36], double c, double s, double d);
/* Twist from frame j-1 to frame j: out = Ad eta (V' = R^T (V + Omega x P), W' = R^T W). */
void lhu_ad_apply(double out[6], double c, double s, double d, const double eta[6]);
/* Wrench from frame j to frame j-1: out = Ad^T F (f' = R f, c' = R c + P x R f). */
void lhu_adT_apply(double out[6], double c, double s, double d, const double F[6]);
/* out = Ad^T K Ad, K symmetric 6x6 (the articulated-inertia transfer of section 4.2). */
void lhu_adT_K_ad(double out[36], const double K[36], double c, double s, double d);

/* Kirchhoff bias (docs/conventions.md, Kirchhoff bias (12)): with (p, sigma) = M eta, out = (Omega
 * x p, Omega x sigma + V x p). */
void lhu_kirchhoff(double out[6], const double M[36], const double eta[6]);

/* The same products restricted to the active coordinates act[0..nact-1] (entries outside are
 * left untouched in out for matrices, set to 0 for vectors). With act = {0..5} they are the full
 * 6x6 algebra; with the planar set {0,1,5} they are exact when that subspace is invariant.
 * Inline, so that a constant act is unrolled. */
static inline void lhu_kirchhoff_act(double out[6], const double M[36], const double eta[6],
                                     const int* act, int nact) {
  double ps[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < nact; i++) {
    int a = act[i];
    double v = 0;
    for (int k = 0; k < nact; k++) v += M[6 * a + act[k]] * eta[act[k]];
    ps[a] = v;
  }
  double t[3];
  lhu_cross(out, eta + 3, ps);         /* Omega x p */
  lhu_cross(out + 3, eta + 3, ps + 3); /* Omega x sigma */
  lhu_cross(t, eta, ps);               /* V x p */
  out[3] += t[0];
  out[4] += t[1];
  out[5] += t[2];
}

static inline void lhu_adT_K_ad_act(double out[36], const double K[36], double c, double s,
                                    double d, const int* act, int nact) {
  double Ad[36], KA[36];
  lhu_ad_joint(Ad, c, s, d);
  for (int i = 0; i < nact; i++)
    for (int j = 0; j < nact; j++) {
      double v = 0;
      for (int k = 0; k < nact; k++) v += K[6 * act[i] + act[k]] * Ad[6 * act[k] + act[j]];
      KA[6 * act[i] + act[j]] = v;
    }
  for (int i = 0; i < nact; i++)
    for (int j = 0; j < nact; j++) {
      double v = 0;
      for (int k = 0; k < nact; k++) v += Ad[6 * act[k] + act[i]] * KA[6 * act[k] + act[j]];
      out[6 * act[i] + act[j]] = v;
    }
}

/* Solve the symmetric positive 3x3 system A x = b (A row-major, not changed). Returns 0 or -1. */
int lhu_solve3(double x[3], const double A[9], const double b[3]);
/* The Cramer solve behind lhu_solve3, without its check: x = A^-1 b; returns det A (the caller
 * refuses a zero or non-finite one): the scalar instance of the planar kernel's Cramer solve
 * (src/dynamics/planar_lanes.h, lk_cramer3), so that the head's solve (20) has one source. */
static inline double lhu_cramer3(double x[3], const double A[9], const double b[3]) {
  return lk_cramer3(A, b, x);
}

#endif
