/* SPDX-License-Identifier: MIT */
/* The planar recursion (sections 4.2-4.3 with the corrections of docs/conventions.md), written
 * once over a lane type and included twice: by src/dynamics/dynamics.c for one robot (LK_T =
 * double, the data in lhData) and by src/parallel/batch.c for LH_BATCH_WIDTH robots in lockstep
 * (LK_T = the vector lhv of src/dynamics/simd.h, lane w = robot w). Each lane performs the same
 * IEEE operations in the same order, so the batch's lanes are bitwise the scalar runs
 * (tests/test_batch.c). Its formulas are on the in-plane coordinates (V_x, V_y, Omega_z) = 6-D
 * indices (0, 1, 5) (docs/conventions.md, Head acceleration (20)). With A = e_3 in these
 * coordinates, K_j A = 0, so K_j has only its (V_x, V_y) block, and Ad^T K Ad reduces to a rotation
 * of that 2x2 block and a shift by d_j (docs/conventions.md, "The planar kernel's operation
 * order").
 *
 * The includer defines, before including (the file #undefs them at its end):
 *   LK_T, LK(name)      the lane type and the instance's name of a function (the element formulas
 *                       of src/dynamics/planar_lanes.h must be instantiated with the same LK)
 *   LK_SCALAR           1 for the scalar instance: imposed motions (hybrid) and the public copies
 *                       of M*_j, beta*_j, H_j; 0 for the batch
 *   LK_CTX              the type holding the lane data (lhData, lhBatch)
 *   LK_SPLAT(x)         a double in every lane
 *   LK_LD(p), LK_ST(p, v)  load and store a lane value at the double* p
 *   LK_VIEW()           declarations of the restrict locals through which the kernel reaches x's
 *                       arrays (the LK_CTX* x), made once at the start of a call: the arrays are
 *                       disjoint, and the compiler may keep their bases and values in registers
 *   LK_BS(j, k), LK_FW(j, k)  the lane values (lvalues) of beta*_j on (V_x, V_y, Omega_z) (k = 0,
 *                       1, 2) and of the forward-pass coefficients (k = 0..3): the scratch S's
 *                       (scalar) or the lane block's (batch), through LK_VIEW's locals
 *   LK_CS(j, k), LK_ZETA(j, k), LK_TAU(j), LK_RDD(j), LK_ED(j, k)  double* of cos/sin r_j (k = 0,
 *                       1), zeta_j (k = 0, 1: V_x, V_y), Gamma_j, rddot_j and eta_dot_j (k = 0, 1,
 *                       2: V_x, V_y, Omega_z), through LK_VIEW's locals
 *   LK_PIVOT(H)         the test of a pivot H_j: singular unless 0 < H <= DBL_MAX (the scalar
 *                       instance returns LH_ERR_SINGULAR, the batch marks the lanes)
 *   LK_DET(det)         the same test of the head's determinant (!(|det| > 0) || !isfinite(det))
 *   LK_SINGULAR_BEGIN(), LK_SINGULAR_END()  before and after the backward pass (the batch's
 *                       per-lane flags)
 * The scalar recursion's scratch is LK(Scratch) (src/dynamics/planar_lanes.h), S; the batch keeps
 * the same values in its per-body lane records (lhLaneBody, src/parallel/batch.c) and passes no S.
 * The instance reaches either through LK_BS and LK_FW. */
#ifndef LK_CTX
#error "define the kernel's instance macros before including planar_kernel.h"
#endif

/* Row-major 6x6 indices of the in-plane entries. */
#define LK_P00 0
#define LK_P01 1
#define LK_P05 5
#define LK_P10 6
#define LK_P11 7
#define LK_P15 11
#define LK_P50 30
#define LK_P51 31
#define LK_P55 35

#if LK_SCALAR
/* The in-plane part of a symmetric 6x6 inertia: (00, 01, 05, 11, 15, 55). */
enum { LK_S00, LK_S01, LK_S05, LK_S11, LK_S15, LK_S55 };

/* Ad^T K Ad of a full symmetric in-plane K (an imposed joint: K_j = M*_j), added to Pp (compact
 * order), with Ad the planar (V_x, V_y, Omega_z) map of frame j-1 to frame j:
 * X = [c s s d; -s c c d; 0 0 1]. */
static void LK(add_adT_K_ad_full)(double* Pp, const double* P, double c, double s, double dj) {
  const double K[3][3] = {{P[LK_S00], P[LK_S01], P[LK_S05]},
                          {P[LK_S01], P[LK_S11], P[LK_S15]},
                          {P[LK_S05], P[LK_S15], P[LK_S55]}};
  const double X[3][3] = {{c, s, s * dj}, {-s, c, c * dj}, {0, 0, 1}};
  double KX[3][3], R[3][3];
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++)
      KX[a][b] = K[a][0] * X[0][b] + K[a][1] * X[1][b] + K[a][2] * X[2][b];
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++)
      R[a][b] = X[0][a] * KX[0][b] + X[1][a] * KX[1][b] + X[2][a] * KX[2][b];
  Pp[LK_S00] += R[0][0];
  Pp[LK_S01] += 0.5 * (R[0][1] + R[1][0]); /* symmetric to rounding: kept bitwise symmetric */
  Pp[LK_S05] += 0.5 * (R[0][2] + R[2][0]);
  Pp[LK_S11] += R[1][1];
  Pp[LK_S15] += 0.5 * (R[1][2] + R[2][1]);
  Pp[LK_S55] += R[2][2];
}

/* The public copies of M*_j and beta*_j (their in-plane entries), written when they are final. */
static inline __attribute__((always_inline)) void
LK(public_copies)(lhData* d, int j, const double* P, const double* b) {
  double* Mo = d->Mstar[j];
  Mo[LK_P00] = P[LK_S00], Mo[LK_P01] = Mo[LK_P10] = P[LK_S01], Mo[LK_P05] = Mo[LK_P50] = P[LK_S05];
  Mo[LK_P11] = P[LK_S11], Mo[LK_P15] = Mo[LK_P51] = P[LK_S15], Mo[LK_P55] = P[LK_S55];
  d->beta_star[j][0] = b[0];
  d->beta_star[j][1] = b[1];
  d->beta_star[j][5] = b[2];
}
#endif

/* Backward (4.2), head (20) and forward (4.3) passes, with S->bs holding the start of beta*_j.
 * hybrid (a constant at each call, 0 in the batch: the compiler drops the imposed-motion branches)
 * with imp the joints whose motion is imposed; pub (a constant too) writes what only an
 * observation reads: the public M*_j, beta*_j, H_j (scalar instance) and eta_dot_j for j >= 1
 * (RK4's inner stages skip them: lh_step_k0). eta_dot_0 and rddot_j are always written. */
static inline __attribute__((always_inline)) int LK(recursion)(const lhModel* m, LK_CTX* x,
                                                               LK(Scratch) * S, const int* imp,
                                                               const int hybrid, const int pub) {
  const int n = m->njnt;
  (void)imp, (void)hybrid, (void)S;
  LK_VIEW();
  /* the model's constants (lhModel.planar_body) through a restrict local too */
  const lhPlanarBody* restrict pb = m->planar_body;
  LK_SINGULAR_BEGIN();
  /* M*_j and beta*_j carried in registers from one joint to the next (M* is symmetric bitwise:
   * every update adds the same product to both of a pair), from M*_n = M_n + M_react,n */
  const double* Mn = m->body_Mtot[n];
  LK_T p00 = LK_SPLAT(Mn[LK_P00]), p01 = LK_SPLAT(Mn[LK_P01]), p05 = LK_SPLAT(Mn[LK_P05]);
  LK_T p11 = LK_SPLAT(Mn[LK_P11]), p15 = LK_SPLAT(Mn[LK_P15]), p55 = LK_SPLAT(Mn[LK_P55]);
  LK_T b0 = LK_BS(n, 0), b1 = LK_BS(n, 1), b2 = LK_BS(n, 2);
  for (int j = n; j >= 1; j--) {
    const LK_T H = p55; /* H_j = A^T M*_j A */
#if LK_SCALAR
    {
      const double P[6] = {p00, p01, p05, p11, p15, p55}, bj[3] = {b0, b1, b2};
      if (hybrid) { /* (the forward pass reads them at an imposed joint) */
        for (int k = 0; k < 6; k++) S->Ps[j][k] = P[k];
        for (int k = 0; k < 3; k++) LK_BS(j, k) = bj[k];
      }
      if (pub) LK(public_copies)(x, j, P, bj); /* M*_j and beta*_j are final here */
    }
#endif
    const lhPlanarBody* M = &pb[j - 1]; /* M_{j-1} */
    const double dj = pb[j].d;
    const LK_T c = LK_LD(LK_CS(j, 0)), s = LK_LD(LK_CS(j, 1));
#if LK_SCALAR
    if (hybrid && imp[j]) {
      const double* Mf = m->body_Mtot[j - 1]; /* (the full in-plane block) */
      const double z0 = LK_LD(LK_ZETA(j, 0)), z1 = LK_LD(LK_ZETA(j, 1));
      /* imposed motion (docs/conventions.md, Imposed motions): K_j = M*_j, alpha_j = M*_j (zeta_j
       * + rddot_j A) + beta*_j */
      x->H[j] = H;
      const double P[6] = {p00, p01, p05, p11, p15, p55};
      const double rdd = *LK_RDD(j);
      double ax = p00 * z0 + p01 * z1 + p05 * rdd + b0;
      double ay = p01 * z0 + p11 * z1 + p15 * rdd + b1;
      double aw = p05 * z0 + p15 * z1 + p55 * rdd + b2;
      double Pp[6] = {Mf[LK_P00], Mf[LK_P01], Mf[LK_P05], Mf[LK_P11], Mf[LK_P15], Mf[LK_P55]};
      LK(add_adT_K_ad_full)(Pp, P, c, s, dj);
      p00 = Pp[LK_S00], p01 = Pp[LK_S01], p05 = Pp[LK_S05];
      p11 = Pp[LK_S11], p15 = Pp[LK_S15], p55 = Pp[LK_S55];
      double fx = c * ax - s * ay, fy = s * ax + c * ay;
      b0 = LK_BS(j - 1, 0) + fx;
      b1 = LK_BS(j - 1, 1) + fy;
      b2 = LK_BS(j - 1, 2) + (aw + dj * fy);
      continue;
    }
#endif
    LK_PIVOT(H);
#if LK_SCALAR
    if (pub) x->H[j] = H;
#endif
    /* The same algebra as K = M* - M* A H^-1 A^T M*, alpha = K zeta + M* A H^-1 (Gamma - A^T
     * beta*) + beta* and Ad^T K Ad, Ad^T alpha, regrouped so that one division 1/H is the only
     * long operation on the chain from M*_j to M*_{j-1} (docs/conventions.md, "The planar kernel's
     * operation order"). With p = (M*_05, M*_15), E = [c s; -s c], g = E^T p and
     * t = (Gamma - beta*_5 - p.zeta) / H:
     *   E^T K E = E^T M*_vv E - g g^T / H,  Ad^T alpha = (E^T (M*_vv zeta + beta*_v) + g t,
     *   Gamma + d (...)_y), since A^T alpha = H t + p.zeta + beta*_5 = Gamma exactly. */
    const LK_T w = 1.0 / H;
    const LK_T g0 = c * p05 - s * p15, g1 = s * p05 + c * p15;
    const LK_T dg1 = dj * g1; /* d g_1 */
    /* E^T M*_vv E from the squares of c and s (no 1/H: it runs beside the division) */
    const LK_T cc = c * c, ss = s * s, sc = s * c, sc2 = sc + sc, cms = cc - ss;
    const LK_T R00 = (cc * p00 - sc2 * p01) + ss * p11;
    const LK_T R11 = (ss * p00 + sc2 * p01) + cc * p11;
    const LK_T R01 = sc * (p00 - p11) + cms * p01;
    /* beta*_{j-1} += Ad^T alpha */
    const LK_T z0 = LK_LD(LK_ZETA(j, 0)), z1 = LK_LD(LK_ZETA(j, 1));
    const LK_T tau = LK_LD(LK_TAU(j));
    const LK_T t = ((tau - (p05 * z0 + p15 * z1)) - b2) * w;
    const LK_T v0 = (p00 * z0 + p01 * z1) + b0;
    const LK_T v1 = (p01 * z0 + p11 * z1) + b1;
    const LK_T Fx = c * v0 - s * v1, Fy = s * v0 + c * v1;
    b0 = LK_BS(j - 1, 0) + (Fx + g0 * t);
    b1 = LK_BS(j - 1, 1) + (Fy + g1 * t);
    b2 = (LK_BS(j - 1, 2) + tau) + (dj * Fy + dg1 * t);
    /* (M_01 = M_05 = 0, see kirchhoff in planar_lanes.h) */
    p00 = (M->M00 + R00) - (g0 * g0) * w;
    p01 = R01 - (g0 * g1) * w;
    p11 = (M->M11 + R11) - (g1 * g1) * w;
    p05 = dj * R01 - (dg1 * g0) * w;
    p15 = (M->M15 + dj * R11) - (dg1 * g1) * w;
    p55 = (M->M55 + (dj * dj) * R11) - (dg1 * dg1) * w;
    /* the forward pass's Omega_dot_j = t - (h0 eta_dot_{j-1,x} + h1 eta_dot_{j-1,y}) - d h1
     * eta_dot_{j-1,Omega} and rddot_j = Omega_dot_j - eta_dot_{j-1,Omega} (4.3 with a_j = Ad
     * eta_dot_{j-1} + zeta_j substituted) */
    const LK_T h1 = g1 * w;
    LK_FW(j, 0) = t;
    LK_FW(j, 1) = g0 * w;
    LK_FW(j, 2) = h1;
    LK_FW(j, 3) = dj * h1;
  }
  LK_SINGULAR_END();
#if LK_SCALAR
  if (pub) {
    const double P0[6] = {p00, p01, p05, p11, p15, p55}, b0j[3] = {b0, b1, b2};
    LK(public_copies)(x, 0, P0, b0j);
  }
#endif
  /* eq. (20) on (V_x, V_y, Omega_z): eta0_dot = -(M*_0)^{-1} beta*_0 by Cramer's rule, M*_0 and
   * beta*_0 from the registers the loop left them in */
  LK_T e0, e1, e5;
  {
    const LK_T A[9] = {p00, p01, p05, p01, p11, p15, p05, p15, p55};
    const LK_T r[3] = {-b0, -b1, -b2};
    LK_T sol[3];
    const LK_T det = LK(cramer3)(A, r, sol);
    LK_DET(det);
    e0 = sol[0], e1 = sol[1], e5 = sol[2];
    LK_ST(LK_ED(0, 0), e0); /* (a scalar run's off-plane zeros are lh_data_reset's) */
    LK_ST(LK_ED(0, 1), e1);
    LK_ST(LK_ED(0, 2), e5);
  }
  /* section 4.3 (docs/conventions.md, H_j^{-1} in the forward recursion), eta_dot_{j-1} kept in
   * registers (e0, e1, e5) */
  for (int j = 1; j <= n; j++) {
    const double dj = pb[j].d;
    const LK_T c = LK_LD(LK_CS(j, 0)), s = LK_LD(LK_CS(j, 1));
    /* a_j = Ad eta_dot_{j-1} + zeta_j, grouped as the twist's (2) */
    const LK_T a0 = (c * e0 + s * e1) + ((s * dj) * e5 + LK_LD(LK_ZETA(j, 0)));
    const LK_T a1 = (c * e1 - s * e0) + ((c * dj) * e5 + LK_LD(LK_ZETA(j, 1)));
    LK_T e5n;
#if LK_SCALAR
    if (hybrid && imp[j]) { /* the torque of the imposed motion: A^T (M*_j eta_dot_j + beta*_j) */
      const double* P = S->Ps[j];
      const double rdd = *LK_RDD(j);
      *LK_TAU(j) = P[LK_S05] * a0 + P[LK_S15] * a1 + P[LK_S55] * (e5 + rdd) + LK_BS(j, 2);
      e5n = e5 + rdd;
    } else
#endif
    { /* Omega_dot_j first (it alone carries the chain to the next joint), then rddot_j */
      e5n = (LK_FW(j, 0) - (LK_FW(j, 1) * e0 + LK_FW(j, 2) * e1)) - LK_FW(j, 3) * e5;
      LK_ST(LK_RDD(j), e5n - e5);
    }
    e0 = a0, e1 = a1, e5 = e5n;
    if (pub) { /* (a scalar run's off-plane zeros are lh_data_reset's) */
      LK_ST(LK_ED(j, 0), e0);
      LK_ST(LK_ED(j, 1), e1);
      LK_ST(LK_ED(j, 2), e5);
    }
  }
  return LH_OK;
}

#undef LK_P00
#undef LK_P01
#undef LK_P05
#undef LK_P10
#undef LK_P11
#undef LK_P15
#undef LK_P50
#undef LK_P51
#undef LK_P55
#undef LK_T
#undef LK
#undef LK_SCALAR
#undef LK_CTX
#undef LK_SPLAT
#undef LK_LD
#undef LK_ST
#undef LK_VIEW
#undef LK_BS
#undef LK_FW
#undef LK_CS
#undef LK_ZETA
#undef LK_TAU
#undef LK_RDD
#undef LK_ED
#undef LK_SINGULAR_BEGIN
#undef LK_PIVOT
#undef LK_DET
#undef LK_SINGULAR_END
