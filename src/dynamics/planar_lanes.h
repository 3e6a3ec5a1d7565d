/* SPDX-License-Identifier: MIT */
/* The planar pipeline's formulas, each written once over a lane type LK_T: double for the scalar
 * pipeline (src/dynamics/lanes_scalar.h defines that instance: lk_NAME) and the GCC vector lhv of
 * src/dynamics/simd.h for the batched one and the scalar pipeline's grouped sums (lkv_NAME). With
 * GCC/Clang vector extensions + - * / act element by element and a double operand is broadcast,
 * so one source gives the same IEEE operations, in the same order, in every lane: bitwise the
 * same result per lane (-ffp-contract=off holds for vectors too).
 *
 * Included once per lane type, with defined:
 *   LK_T         the lane type
 *   LK_M         the lane type as stored in a struct (any alignment of a double)
 *   LK(name)     the instance's name of a function
 *   LK_ABS(x)    |x| (fabs, or the sign bit cleared)
 * No include guard: this file is a template. */
#ifndef LK_T
#error "define LK_T, LK(name) and LK_ABS before including planar_lanes.h"
#endif

#define LK_FN static inline __attribute__((always_inline, unused))

/* The planar recursion's scratch for one robot (src/dynamics/planar_kernel.h): every array of the
 * kernel beyond the caller's lhData, nbody entries each, in the data's scratch (lhWork), sized to
 * the model. (The batch keeps the same values per body in its lane records, lhLaneBody of
 * src/parallel/batch.c, where one base pointer reaches every quantity of a body.) */
typedef struct {
  /* beta*_j on (V_x, V_y, Omega_z): its start beta_j + beta_ext,j (docs/conventions.md, Start of
   * the backward recursion), filled by the caller; an imposed joint's final value */
  LK_M (*bs)[3];
  /* each torque joint's forward-pass coefficients (t, h0, h1, d h1) */
  LK_M (*fw)[4];
  /* M*_j (00, 01, 05, 11, 15, 55) at an imposed joint (scalar only; the batch: NULL) */
  LK_M (*Ps)[6];
} LK(Scratch);

/* eq. (2) across joint j (cos c and sin s of r_j, offset dj, rate rd): V_j = E (V_{j-1} +
 * Omega_{j-1} d e_y), grouped as a sum of three products (the chain from eta_{j-1} to eta_j is one
 * product and two sums), Omega_j = Omega_{j-1} + rdot_j; then eq. (5): zeta_j = (V_y rdot_j, -V_x
 * rdot_j) on the new twist. e = (V_x, V_y, Omega_z), updated in place. */
LK_FN void LK(twist)(LK_T c, LK_T s, double dj, LK_T rd, LK_T* e0, LK_T* e1, LK_T* e5, LK_T* z0,
                     LK_T* z1) {
  const LK_T n0 = (c * *e0 + s * *e1) + (s * dj) * *e5;
  const LK_T n1 = (c * *e1 - s * *e0) + (c * dj) * *e5;
  *e0 = n0, *e1 = n1, *e5 = *e5 + rd;
  *z0 = *e1 * rd;
  *z1 = -*e0 * rd;
}

/* Kirchhoff bias (docs/conventions.md, Kirchhoff bias (12)) on the plane: p = M eta, beta = (-W
 * p_y, W p_x, V x p) with M the body's 6x6 inertia, of which m00 = M_00, m11 = M_11, m15 = M_15
 * (M_01 = M_05 = 0: the planar kernel's bodies have their first moments on their x axes;
 * lh_model_finalize sends any other model elsewhere, so p_x = M_00 V_x). */
LK_FN void LK(kirchhoff)(double m00, double m11, double m15, LK_T e0, LK_T e1, LK_T e5, LK_T* b0,
                         LK_T* b1, LK_T* b2) {
  const LK_T px = m00 * e0;
  const LK_T py = m11 * e1 + m15 * e5;
  *b0 = -e5 * py;
  *b1 = e5 * px;
  *b2 = e0 * py - e1 * px;
}

/* eq. (16), the axial friction of a segment of length l: -1/2 C_1 |V_x| V_x l (V_X = V_x along the
 * segment; the fluid acts with -F_res, docs/conventions.md, Sign of the resistive force). */
LK_FN LK_T LK(drag_axial)(double C1, double l, LK_T vx) {
  return -0.5 * C1 * LK_ABS(vx) * vx * l;
}

/* eq. (16), the lateral drag of a segment by Gauss-Legendre on [0, l] (the ng nodes x, weights wt
 * of [0, 1]; or l = 1 with nodes and weights already scaled by the length, as the batch keeps
 * them: a product by 1 is exact, and the compiler drops it): with the normal velocity
 * V(X) = a + b X at X_k = l x_k and weights l w_k,
 * f_k = -1/2 C |V| V l w_k; F = sum f_k and Mz = sum X_k f_k (minus that sum with neg, the
 * binormal moment of the 3-D path), both in k order from +0. */
LK_FN void LK(drag_lateral)(LK_T a, LK_T b, LK_T l, LK_T C, const double* x, const double* wt,
                            const int ng, const int neg, LK_T* F, LK_T* Mz) {
  const LK_T h = -0.5 * C;
  LK_T fn = (LK_T){0}, cz = (LK_T){0};
  for (int k = 0; k < ng; k++) {
    const LK_T X = l * x[k], wk = l * wt[k];
    const LK_T V = a + b * X;
    const LK_T f = h * LK_ABS(V) * V * wk;
    fn += f;
    if (neg)
      cz -= X * f;
    else
      cz += X * f;
  }
  *F = fn;
  *Mz = cz;
}

/* eq. (15) with the corrected sign (docs/conventions.md, Sign of the caudal term), the planar
 * caudal force on the tail segment (length l, added mass mu): at the trailing edge V_X = V_x and
 * w = V_y + Omega_z l; F = (-1/2 mu w^2, mu V_X w, l mu V_X w). */
LK_FN void LK(caudal)(double l, double mu, LK_T e0, LK_T e1, LK_T e5, LK_T* F0, LK_T* F1,
                      LK_T* F2) {
  const LK_T VX = e0, w = e1 + e5 * l;
  *F0 = -0.5 * mu * w * w;
  *F1 = mu * VX * w;
  *F2 = l * mu * VX * w;
}

/* The gait law (21) at one motor: s A ((cos theta cos phi_i + sin theta sin phi_i) + alpha) with
 * the start factor s, theta = 2 pi nu t (cos c0, sin s0) and the phase's (cos, sin) (lh_law_phases)
 */
LK_FN LK_T LK(law)(LK_T s, LK_T amp, LK_T c0, LK_T s0, LK_T cphi, LK_T sphi, LK_T turn) {
  return s * amp * ((c0 * cphi + s0 * sphi) + turn);
}

/* The CPG's output (docs/conventions.md, CPG (23)): s (x^l - x^r), x = theta (1 + cos phi). */
LK_FN LK_T LK(cpg_out)(LK_T s, LK_T thl, LK_T cl, LK_T thr, LK_T cr) {
  const LK_T xl = thl * (1.0 + cl), xr = thr * (1.0 + cr);
  return s * (xl - xr);
}

/* eq. (23), oscillator by oscillator (CPG layout per motor i, 0-based: oscillators 2i, left, and
 * 2i+1, right; the state [phi (2M) | theta (2M) | theta_dot (2M)] with M motors). Oscillator o is
 * coupled to its pair p (psi = pi), towards the head to o - 2 (psi = +2 pi k / M, i > 0) and
 * towards the tail to o + 2 (psi = -2 pi k / M, i < M - 1); the callers index the state and take
 * the sines. The argument of a coupling's sine: phi_j - phi_o - psi_oj (the tail's with psi =
 * -lag: x - (-lag) is x + lag exactly). */
LK_FN LK_T LK(cpg_arg)(LK_T phi_j, LK_T phi_o, LK_T psi) {
  return phi_j - phi_o - psi;
}

/* phi_dot_o = 2 pi nu + sum_j theta_j w sin(phi_j - phi_o - psi_oj): its start with the pair's
 * term (theta_p, sine s0), then lk_cpg_couple adds the head's and the tail's neighbours where
 * present, in that order. */
LK_FN LK_T LK(cpg_phase_rate)(LK_T freq, LK_T cw, LK_T thp, LK_T s0) {
  LK_T dphi = 2 * M_PI * freq;
  dphi += thp * cw * s0;
  return dphi;
}
LK_FN LK_T LK(cpg_couple)(LK_T dphi, LK_T cw, LK_T thj, LK_T sj) {
  return dphi + thj * cw * sj;
}

/* The amplitude's set point: D^l = A (1 + alpha)/2 (side 0), D^r = A (1 - alpha)/2 (side 1), so
 * that r_d = x^l - x^r converges to A (cos phi + alpha), the sign of (21) (docs/conventions.md,
 * CPG (23)). */
LK_FN LK_T LK(cpg_target)(LK_T amp, LK_T turn, int side) {
  return side ? amp * (1.0 - turn) / 2.0 : amp * (1.0 + turn) / 2.0;
}

/* theta_ddot = a (a/4 (D - theta) - theta_dot). */
LK_FN LK_T LK(cpg_amp_accel)(LK_T a, LK_T D, LK_T th, LK_T thd) {
  return a * (a / 4.0 * (D - th) - thd);
}

/* eq. (22), the PD law on a motor (before the servo's limits): K_p (r_d - r) - K_d rdot. */
LK_FN LK_T LK(pd)(double kp, double kd, LK_T rd, LK_T r, LK_T rdot) {
  return kp * (rd - r) - kd * rdot;
}

/* The passive joints' law: Gamma = -K_e r - D_e rdot. */
LK_FN LK_T LK(spring)(double ke, double de, LK_T r, LK_T rdot) {
  return -ke * r - de * rdot;
}

/* The observables of a planar model (lh_observe; the batch's observe) per segment, on the in-plane
 * entries (V_x, V_y, Omega_z) of its 6-D vectors. The off-plane terms of the 6-D products are
 * products with exact zeros (the off-plane entries of eta, eta_dot and the fluid forces are +0,
 * and M_react couples nothing to them): those that come after the first two terms of a sum, which
 * can no longer be -0, change no bit and are left out; the "0.0 +", "- 0.0" and "+ z" keep the
 * signs of zero and the order of the 6-D sums, so that these are bitwise the full products. */

/* The reactive body force on a segment, -(M_react eta_dot + beta_react) (10, 12), its (x, y), with
 * Mr = M_react,j (row-major 6x6), eta e and eta_dot d. */
LK_FN void LK(reactive)(const double* Mr, LK_T e0, LK_T e1, LK_T e5, LK_T d0, LK_T d1, LK_T d5,
                        LK_T* fx, LK_T* fy) {
  const LK_T Fr0 = ((0.0 + Mr[0] * d0) + Mr[1] * d1) + Mr[5] * d5;
  const LK_T Fr1 = ((0.0 + Mr[6] * d0) + Mr[7] * d1) + Mr[11] * d5;
  const LK_T ps0 = ((0.0 + Mr[0] * e0) + Mr[1] * e1) + Mr[5] * e5;
  const LK_T ps1 = ((0.0 + Mr[6] * e0) + Mr[7] * e1) + Mr[11] * e5;
  const LK_T b0 = 0.0 - e5 * ps1; /* Omega_y p_z - Omega_z p_y, p_z = Omega_y = +0 */
  const LK_T b1 = e5 * ps0 - 0.0; /* Omega_z p_x - Omega_x p_z */
  *fx = -(Fr0 + b0);
  *fy = -(Fr1 + b1);
}

/* A body-frame force (fx, fy) of frame angle (cos c, sin s) in the earth frame (X, Y), or added to
 * the earth-frame sum (X, Y) (Fig. 10's thrust split). */
LK_FN void LK(thrust)(LK_T c, LK_T s, LK_T fx, LK_T fy, LK_T* X, LK_T* Y) {
  *X = c * fx - s * fy;
  *Y = s * fx + c * fy;
}
LK_FN void LK(thrust_add)(LK_T c, LK_T s, LK_T fx, LK_T fy, LK_T* X, LK_T* Y) {
  *X += c * fx - s * fy;
  *Y += s * fx + c * fy;
}

/* The power F . eta of a fluid force on a body, lh_dot6's sum in its order: F0, F1, F5 and eta's
 * e0, e1, e5 the in-plane entries (docs/conventions.md, Power and energy). */
LK_FN LK_T LK(power)(LK_T F0, LK_T F1, LK_T F5, LK_T e0, LK_T e1, LK_T e5) {
  const double z = 0.0 * 0; /* an off-plane term, +0 * +0 */
  LK_T dot = 0.0 + F0 * e0;
  dot = dot + F1 * e1;
  dot = dot + z;
  dot = dot + z;
  dot = dot + z;
  return dot + F5 * e5;
}

/* The resistive forces' power on a segment: lh_observe's F_res_ax + F_res_lat (the axial force
 * fax on x, the lateral one fly on y and its moment flz; the other entries +0) dotted with eta. */
LK_FN LK_T LK(drag_power)(LK_T fax, LK_T fly, LK_T flz, LK_T e0, LK_T e1, LK_T e5) {
  return LK(power)(fax + 0.0, 0.0 + fly, 0.0 + flz, e0, e1, e5);
}

/* RK4's stage state q + c dt k_{s-1} and its update q + dt (b_1 k_1 + b_2 k_2 + b_3 k_3 + b_4 k_4)
 * (the tableau lh_rk4_c, lh_rk4_b of src/internal.h), entry by entry. */
LK_FN LK_T LK(rk4_stage)(LK_T q, double c, double dt, LK_T k) {
  return q + c * dt * k;
}
LK_FN LK_T LK(rk4_update)(LK_T q, double dt, const double b[4], LK_T k0, LK_T k1, LK_T k2,
                          LK_T k3) {
  return q + dt * (b[0] * k0 + b[1] * k1 + b[2] * k2 + b[3] * k3);
}

/* Cramer's rule on the symmetric 3x3 system of eq. (20) (the head's in-plane block A =
 * [p00 p01 p05; p01 p11 p15; p05 p15 p55], right side r): x and the determinant, whose test the
 * caller makes (!(|det| > 0) || !isfinite(det): singular). lhu_cramer3 of src/dynamics/spatial.h
 * is the scalar instance on a general 3x3 A. */
LK_FN LK_T LK(cramer3)(const LK_T A[9], const LK_T r[3], LK_T x[3]) {
  const LK_T c00 = A[4] * A[8] - A[5] * A[7], c01 = A[5] * A[6] - A[3] * A[8];
  const LK_T c02 = A[3] * A[7] - A[4] * A[6];
  const LK_T det = A[0] * c00 + A[1] * c01 + A[2] * c02;
  const LK_T c10 = A[2] * A[7] - A[1] * A[8], c11 = A[0] * A[8] - A[2] * A[6];
  const LK_T c12 = A[1] * A[6] - A[0] * A[7];
  const LK_T c20 = A[1] * A[5] - A[2] * A[4], c21 = A[2] * A[3] - A[0] * A[5];
  const LK_T c22 = A[0] * A[4] - A[1] * A[3];
  x[0] = (c00 * r[0] + c10 * r[1] + c20 * r[2]) / det;
  x[1] = (c01 * r[0] + c11 * r[1] + c21 * r[2]) / det;
  x[2] = (c02 * r[0] + c12 * r[1] + c22 * r[2]) / det;
  return det;
}

#undef LK_FN
