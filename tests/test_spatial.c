/* SPDX-License-Identifier: MIT */
/* Spatial algebra against hand-built matrices (paper eqs. (2)-(7), (11) as in docs/conventions.md,
 * Added inertia (11)). */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "lighthill/lighthill.h"
#include "dynamics/spatial.h"
#include "model_util.h"

static double rnd(double a) {
  return a * (2.0 * rand() / RAND_MAX - 1.0);
}

/* 3x3 helpers written out independently of spatial.c */
static void mat3_mul(double* o, const double* A, const double* B) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      o[3 * i + j] = 0;
      for (int k = 0; k < 3; k++) o[3 * i + j] += A[3 * i + k] * B[3 * k + j];
    }
}

/* Ad (3) built block by block: [R^T, R^T hat(P)^T; 0, R^T] */
static void ad_by_hand(double* Ad, double r, double d) {
  double RT[9] = {cos(r), sin(r), 0, -sin(r), cos(r), 0, 0, 0, 1};
  double PhT[9] = {0, 0, 0, 0, 0, d, 0, -d, 0}; /* hat((d,0,0))^T */
  double B[9];
  mat3_mul(B, RT, PhT);
  memset(Ad, 0, 36 * sizeof(double));
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      Ad[6 * i + j] = RT[3 * i + j];
      Ad[6 * i + 3 + j] = B[3 * i + j];
      Ad[6 * (i + 3) + 3 + j] = RT[3 * i + j];
    }
}

int main(void) {
  srand(1);
  /* hat(a) b = a x b */
  for (int t = 0; t < 10; t++) {
    double a[3] = {rnd(1), rnd(1), rnd(1)}, b[3] = {rnd(1), rnd(1), rnd(1)}, h[9], c1[3], c2[3];
    lhu_hat(h, a);
    for (int i = 0; i < 3; i++) c1[i] = h[3 * i] * b[0] + h[3 * i + 1] * b[1] + h[3 * i + 2] * b[2];
    lhu_cross(c2, a, b);
    for (int i = 0; i < 3; i++) CHECK_NEAR(c1[i], c2[i], 1e-15, 0, "hat(a) b = a x b");
    CHECK_NEAR(c2[0], a[1] * b[2] - a[2] * b[1], 1e-15, 0, "cross x");
  }
  /* Ad, Ad eta, Ad^T F, Ad^T K Ad */
  for (int t = 0; t < 20; t++) {
    double r = rnd(3), d = rnd(0.2) + 0.1, A1[36], A2[36];
    ad_by_hand(A1, r, d);
    lhu_ad_joint(A2, cos(r), sin(r), d);
    for (int k = 0; k < 36; k++) CHECK_NEAR(A2[k], A1[k], 1e-15, 0, "Ad matrix");
    double eta[6], F[6], o1[6], o2[6];
    for (int k = 0; k < 6; k++) eta[k] = rnd(1), F[k] = rnd(1);
    lhu_mat6_vec(o1, A1, eta);
    lhu_ad_apply(o2, cos(r), sin(r), d, eta);
    for (int k = 0; k < 6; k++) CHECK_NEAR(o2[k], o1[k], 1e-15, 0, "Ad eta");
    /* the velocity of O_j: V_{j-1} + Omega_{j-1} x P, in frame j */
    double P[3] = {d, 0, 0}, w[3], v[3];
    lhu_cross(w, eta + 3, P);
    for (int k = 0; k < 3; k++) v[k] = eta[k] + w[k];
    CHECK_NEAR(o2[0], cos(r) * v[0] + sin(r) * v[1], 1e-15, 0, "Ad eta = R^T(V + W x P)");
    lhu_mat6_tvec(o1, A1, F);
    lhu_adT_apply(o2, cos(r), sin(r), d, F);
    for (int k = 0; k < 6; k++) CHECK_NEAR(o2[k], o1[k], 1e-15, 0, "Ad^T F");
    /* power is frame invariant: (Ad^T F) . eta = F . (Ad eta) */
    double p1 = 0, p2 = 0, Ae[6];
    lhu_mat6_vec(Ae, A1, eta);
    for (int k = 0; k < 6; k++) p1 += o2[k] * eta[k], p2 += F[k] * Ae[k];
    CHECK_NEAR(p1, p2, 1e-14, 0, "duality of Ad and Ad^T");
    double K[36], T1[36], T2[36], KA[36];
    for (int i = 0; i < 6; i++)
      for (int j = 0; j <= i; j++) K[6 * i + j] = K[6 * j + i] = rnd(1);
    lhu_mat6_mul(KA, K, A1);
    lhu_mat6_tmul(T1, A1, KA);
    lhu_adT_K_ad(T2, K, cos(r), sin(r), d);
    for (int k = 0; k < 36; k++) CHECK_NEAR(T2[k], T1[k], 1e-14, 0, "Ad^T K Ad");
    static const int all[6] = {0, 1, 2, 3, 4, 5};
    lhu_adT_K_ad_act(T2, K, cos(r), sin(r), d, all, 6);
    for (int k = 0; k < 36; k++) CHECK_NEAR(T2[k], T1[k], 1e-14, 0, "Ad^T K Ad (act)");
  }
  /* rigid inertia and the Kirchhoff bias reduce to eq. (7) */
  for (int t = 0; t < 10; t++) {
    double mass = 0.1 + rnd(0.05) + 0.05, ms[3] = {rnd(0.01), rnd(0.01), rnd(0.01)}, I[9];
    double L[9] = {rnd(1), 0, 0, rnd(1), rnd(1), 0, rnd(1), rnd(1), rnd(1)};
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        I[3 * i + j] = 0;
        for (int k = 0; k < 3; k++) I[3 * i + j] += L[3 * i + k] * L[3 * j + k];
      }
    double M[36], eta[6], b[6];
    lhu_inertia(M, mass, ms, I);
    for (int k = 0; k < 6; k++) eta[k] = rnd(1);
    lhu_kirchhoff(b, M, eta);
    /* (7): beta = (-W x (MS W) + W x (m V), W x (I W) + MS (W x V)), MS = hat(ms) */
    double *V = eta, *W = eta + 3, msW[3], t1[3], t2[3], mV[3], IW[3], WxV[3], t3[3], t4[3];
    lhu_cross(msW, ms, W);
    lhu_cross(t1, W, msW);
    for (int k = 0; k < 3; k++) mV[k] = mass * V[k];
    lhu_cross(t2, W, mV);
    for (int k = 0; k < 3; k++) IW[k] = I[3 * k] * W[0] + I[3 * k + 1] * W[1] + I[3 * k + 2] * W[2];
    lhu_cross(t3, W, IW);
    lhu_cross(WxV, W, V);
    lhu_cross(t4, ms, WxV);
    for (int k = 0; k < 3; k++) {
      CHECK_NEAR(b[k], -t1[k] + t2[k], 1e-14, 0, "(7) force");
      CHECK_NEAR(b[3 + k], t3[k] + t4[k], 1e-14, 0, "(7) couple");
    }
    /* M symmetric positive: eta^T M eta > 0 */
    double e = 0, Me[6];
    lhu_mat6_vec(Me, M, eta);
    for (int k = 0; k < 6; k++) e += eta[k] * Me[k];
    CHECK_TRUE(e > 0, "kinetic energy %g > 0", e);
    /* eta . beta = 0: the gyroscopic terms do no work */
    double p = 0;
    for (int k = 0; k < 6; k++) p += eta[k] * b[k];
    CHECK_NEAR(p, 0, 1e-14, 0, "eta . beta = 0");
  }
  /* (11) (docs/conventions.md, Added inertia (11)): M_react = int_0^l Ad_X^T diag(Mbar, 0) Ad_X dX,
   * symmetric */
  {
    static lhModel* m;
    tm_amphibot3(&m);
    for (int j = 0; j <= m->njnt; j += 2) {
      const double l = m->body_length[j], mu = m->seg_ma[j];
      double ref[36] = {0};
      /* exact integral by 3-point Gauss (the integrand is quadratic in X) */
      const double gx[3] = {0.5 - sqrt(0.15), 0.5, 0.5 + sqrt(0.15)},
                   gw[3] = {5. / 18, 8. / 18, 5. / 18};
      for (int g = 0; g < 3; g++) {
        double X = l * gx[g], AdX[36] = {0}, Mb[36] = {0}, T[36], R[36];
        for (int k = 0; k < 6; k++) AdX[7 * k] = 1;
        /* Ad_X = [1, -X hat(s); 0, 1] (25), s = x: V(X) = V + Omega x X s */
        AdX[6 * 1 + 5] = X;
        AdX[6 * 2 + 4] = -X;
        Mb[7] = mu;
        lhu_mat6_mul(T, Mb, AdX);
        lhu_mat6_tmul(R, AdX, T);
        for (int k = 0; k < 36; k++) ref[k] += l * gw[g] * R[k];
      }
      for (int k = 0; k < 36; k++) CHECK_NEAR(m->body_Mreact[j][k], ref[k], 1e-15, 1e-12, "(11)");
      for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++)
          CHECK_NEAR(m->body_Mreact[j][6 * a + b], m->body_Mreact[j][6 * b + a], 0, 0,
                     "M_react symmetric (added inertia (11))");
      CHECK_NEAR(m->body_Mreact[j][7], l * mu, 1e-15, 1e-14, "M_f = l mu");
      CHECK_NEAR(m->body_Mreact[j][6 * 1 + 5], l * l / 2 * mu, 1e-15, 1e-14, "l^2/2 Mbar hat(s)^T");
      CHECK_NEAR(m->body_Mreact[j][35], l * l * l / 3 * mu, 1e-15, 1e-14, "l^3/3 s^T Mbar s");
    }
  }
  /* solve3 */
  {
    double A[9] = {4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2}, x0[3] = {0.3, -1, 2}, b[3], x[3];
    for (int i = 0; i < 3; i++)
      b[i] = A[3 * i] * x0[0] + A[3 * i + 1] * x0[1] + A[3 * i + 2] * x0[2];
    CHECK_TRUE(lhu_solve3(x, A, b) == 0, "solve3 ok");
    for (int i = 0; i < 3; i++) CHECK_NEAR(x[i], x0[i], 1e-14, 0, "solve3");
    double Z[9] = {0};
    CHECK_TRUE(lhu_solve3(x, Z, b) != 0, "singular detected");
  }
  return check_summary("test_spatial");
}
