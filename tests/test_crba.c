/* SPDX-License-Identifier: MIT */
/* Cross-check of the recursive forward dynamics lh_accel (paper section 4) against a
 * non-recursive formulation of the same equations of motion (a "composite" mass matrix built from
 * body Jacobians, as in the composite-rigid-body algorithm).
 *
 * Generalised velocities u = (V_x, V_y, Omega_z, rdot_1..rdot_n): the head's in-plane twist in
 * the head frame, then the joint rates. For each body j the 6 x (3+n) body Jacobian J_j maps u to
 * the twist eta_j of body j in its own frame (linear first):
 *   eta_j = Ad_{j<-0} eta_0 + sum_{k<=j} Ad_{j<-k} A_k rdot_k,
 * where Ad_{j<-k} is built directly from the pose of frame j in frame k (composed from the joint
 * transforms R = Rz(r), P = (d, 0, 0)), not by the recursion of the library. Then
 *   eta_dot_j = J_j udot + a_j,   a_j = sum_{k<=j} Ad_{j<-k} zeta_k   (paper eqs. (4), (5)),
 * and the principle of virtual power applied to the Newton-Euler equations (6), (16)-(19) gives
 *   Mq udot = Q,  Mq = sum_j J_j^T Mtot_j J_j,
 *   Q = [0, 0, 0, tau] - sum_j J_j^T (Mtot_j a_j + beta_j - F_fluid_j),
 * with beta_j the Kirchhoff bias of Mtot_j (docs/conventions.md, Kirchhoff bias (12)) and F_fluid_j
 * the resistive (eq. (16)) and caudal (eq. (15)) forces, with the signs of docs/conventions.md, of
 * the fluid on the body. Everything here uses its own small dense helpers (no lhu_ function): only
 * the model's raw parameters, its Gauss rule and lh_accel come from the library. The inertias are
 * also rebuilt from the raw parameters (docs/conventions.md, Added inertia (11) for the added
 * inertia) and compared with the model's derived fields.
 *
 * The resistive lateral force is integrated as the model says (lhModel.quadrature): with the
 * model's own Gauss-Legendre rule for LH_QUAD_GAUSS (the integrand |V_Y| V_Y is not polynomial
 * where V_Y changes sign, so a different rule would test the quadrature, not the recursion), and
 * for LH_QUAD_EXACT exactly, by this file's own method (split at the root, 2-point Gauss on each
 * polynomial piece), independent of the library's closed form. The other one is computed too,
 * and its effect on the accelerations is printed for information. */
#include "check.h"
#include "chain_model.h"
#include "lighthill/lighthill.h"
#include "ref_general.h"
#include "model_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define NQ_MAX (3 + TM_MAXJNT)

/* ---- small dense helpers (row-major) ---------------------------------------------------- */

static void cross3(double out[3], const double a[3], const double b[3]) {
  double t0 = a[1] * b[2] - a[2] * b[1];
  double t1 = a[2] * b[0] - a[0] * b[2];
  double t2 = a[0] * b[1] - a[1] * b[0];
  out[0] = t0;
  out[1] = t1;
  out[2] = t2;
}

static void hat3(double out[9], const double v[3]) {
  out[0] = 0, out[1] = -v[2], out[2] = v[1];
  out[3] = v[2], out[4] = 0, out[5] = -v[0];
  out[6] = -v[1], out[7] = v[0], out[8] = 0;
}

/* C (r x c) = A (r x k) B (k x c); C must not alias A or B. */
static void matmul(double* C, const double* A, const double* B, int r, int k, int c) {
  for (int i = 0; i < r; i++)
    for (int j = 0; j < c; j++) {
      double s = 0;
      for (int l = 0; l < k; l++) s += A[k * i + l] * B[c * l + j];
      C[c * i + j] = s;
    }
}

/* C (r x c) = A^T B with A (k x r), B (k x c). */
static void matmul_tn(double* C, const double* A, const double* B, int k, int r, int c) {
  for (int i = 0; i < r; i++)
    for (int j = 0; j < c; j++) {
      double s = 0;
      for (int l = 0; l < k; l++) s += A[r * l + i] * B[c * l + j];
      C[c * i + j] = s;
    }
}

static void transpose3(double out[9], const double A[9]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) out[3 * i + j] = A[3 * j + i];
}

/* Ad for the pose (R, P) of frame b in frame a (x_a = R x_b + P): maps a twist in frame a to the
 * same twist in frame b: Ad = [R^T, R^T hat(P)^T; 0, R^T] (paper eq. (3)). */
static void adjoint(double Ad[36], const double R[9], const double P[3]) {
  double RT[9], Ph[9], PhT[9], RTPhT[9];
  transpose3(RT, R);
  hat3(Ph, P);
  transpose3(PhT, Ph);
  matmul(RTPhT, RT, PhT, 3, 3, 3);
  memset(Ad, 0, 36 * sizeof(double));
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < 3; k++) {
      Ad[6 * i + k] = RT[3 * i + k];
      Ad[6 * i + 3 + k] = RTPhT[3 * i + k];
      Ad[6 * (3 + i) + 3 + k] = RT[3 * i + k];
    }
}

/* Kirchhoff bias (docs/conventions.md, Kirchhoff bias (12)): (p, sigma) = M eta; beta = (Omega x p,
 * Omega x sigma + V x p). */
static void kirchhoff(double beta[6], const double M[36], const double eta[6]) {
  double ps[6], t[3];
  matmul(ps, M, eta, 6, 6, 1);
  cross3(beta, eta + 3, ps);
  cross3(beta + 3, eta + 3, ps + 3);
  cross3(t, eta, ps);
  for (int i = 0; i < 3; i++) beta[3 + i] += t[i];
}

/* Solve A x = b for symmetric positive definite A (n x n) by Cholesky; A is overwritten. */
static int cholesky_solve(double* A, double* x, const double* b, int n) {
  for (int j = 0; j < n; j++) {
    double s = A[n * j + j];
    for (int k = 0; k < j; k++) s -= A[n * j + k] * A[n * j + k];
    if (!(s > 0)) return -1;
    double Ljj = sqrt(s);
    A[n * j + j] = Ljj;
    for (int i = j + 1; i < n; i++) {
      double t = A[n * i + j];
      for (int k = 0; k < j; k++) t -= A[n * i + k] * A[n * j + k];
      A[n * i + j] = t / Ljj;
    }
  }
  for (int i = 0; i < n; i++) { /* L y = b */
    double t = b[i];
    for (int k = 0; k < i; k++) t -= A[n * i + k] * x[k];
    x[i] = t / A[n * i + i];
  }
  for (int i = n - 1; i >= 0; i--) { /* L^T x = y */
    double t = x[i];
    for (int k = i + 1; k < n; k++) t -= A[n * k + i] * x[k];
    x[i] = t / A[n * i + i];
  }
  return 0;
}

static double norm(const double* x, int n) {
  double s = 0;
  for (int i = 0; i < n; i++) s += x[i] * x[i];
  return sqrt(s);
}

/* ---- the model's inertias and coefficients, rebuilt from the raw parameters -------------- */

typedef struct {
  double Mtot[TM_MAXBODY][36]; /* rigid + added inertia, as the flags say */
  double mu[TM_MAXBODY];       /* added mass per length */
  double C1[TM_MAXBODY], C2[TM_MAXBODY];
} Inertias;

static void build_inertias(const lhModel* m, Inertias* in) {
  memset(in, 0, sizeof(*in));
  for (int j = 0; j <= m->njnt; j++) {
    double* M = in->Mtot[j];
    /* rigid: [m 1, -hat(ms); hat(ms), I a a^T], ms = (ms_j, 0, 0) */
    const double ms[3] = {m->body_ms[j], 0, 0};
    double h[9];
    hat3(h, ms);
    for (int i = 0; i < 3; i++) {
      M[6 * i + i] = m->body_mass[j];
      for (int k = 0; k < 3; k++) {
        M[6 * i + 3 + k] = -h[3 * i + k];
        M[6 * (3 + i) + k] = h[3 * i + k];
      }
    }
    M[35] = m->body_inertia[j];
    if (!m->body_segment[j]) continue;
    double hh = m->body_height[j], l = m->body_length[j];
    in->mu[j] = m->cm * m->rho_f * M_PI * hh * hh / 4;
    in->C1[j] = m->cf * m->rho_f * m->body_perimeter[j];
    in->C2[j] = m->cd * m->rho_f * hh;
    if (m->hydro & LH_HYDRO_REACTIVE) {
      /* docs/conventions.md, Added inertia (11): kinetic energy 1/2 int_0^l mu (V_y + Omega_z X)^2
       * dX */
      double mu = in->mu[j];
      M[6 * 1 + 1] += mu * l;
      M[6 * 1 + 5] += mu * l * l / 2;
      M[6 * 5 + 1] += mu * l * l / 2;
      M[6 * 5 + 5] += mu * l * l * l / 3;
    }
  }
}

/* ---- fluid forces on one body (force of the fluid on the body, body frame, at O_j) ------- */

/* int_0^l |a + b X| (a + b X) dX and int_0^l X |a + b X| (a + b X) dX, exactly, independently of
 * the library's closed form (lh_absq_moments): split at the root X0 = -a/b when it lies inside
 * (0, l); on each piece the integrand is +-(a + b X)^2 (times X), a polynomial of degree <= 3,
 * which the 2-point Gauss-Legendre rule integrates exactly. */
static void absq_integrals(double a, double b, double l, double* I0, double* I1) {
  const double g = 0.5 / sqrt(3.0), nodes[2] = {0.5 - g, 0.5 + g};
  double cut[3] = {0, l, l};
  int npiece = 1;
  if (b != 0) {
    double X0 = -a / b;
    if (X0 > 0 && X0 < l) cut[1] = X0, npiece = 2;
  }
  *I0 = *I1 = 0;
  for (int p = 0; p < npiece; p++) {
    double x0 = cut[p], h = cut[p + 1] - cut[p];
    for (int k = 0; k < 2; k++) {
      double X = x0 + h * nodes[k], u = a + b * X, f = 0.5 * h * fabs(u) * u;
      *I0 += f;
      *I1 += X * f;
    }
  }
}

static void fluid_force(const lhModel* m, const Inertias* in, int j, const double eta[6], int exact,
                        double F[6]) {
  memset(F, 0, 6 * sizeof(double));
  if (!m->body_segment[j]) return;
  const double l = m->body_length[j];
  const double Vx = eta[0], Vy = eta[1], Wz = eta[5];
  if (m->hydro & LH_HYDRO_RESISTIVE) {
    /* eq. (16) (docs/conventions.md, Sign of the resistive force): V(X) = V + Omega x X s, V_X =
     * V_x, V_Y(X) = V_y + Omega_z X; the fluid acts with -1/2 C |v| v; the lateral force density
     * has moment X f about a */
    F[0] += -0.5 * in->C1[j] * fabs(Vx) * Vx * l;
    double I0 = 0, I1 = 0;
    if (exact) {
      absq_integrals(Vy, Wz, l, &I0, &I1);
    } else {
      for (int k = 0; k < m->ngauss; k++) {
        double X = m->gauss_x[k] * l, w = m->gauss_w[k] * l;
        double VY = Vy + Wz * X;
        I0 += w * fabs(VY) * VY;
        I1 += w * X * fabs(VY) * VY;
      }
    }
    F[1] += -0.5 * in->C2[j] * I0;
    F[5] += -0.5 * in->C2[j] * I1;
  }
  if ((m->hydro & LH_HYDRO_CAUDAL) && j == m->njnt) {
    /* docs/conventions.md, Sign of the caudal term: w = V(l).n, F = (-1/2 mu w^2 s + mu V_X w n,
     * moment l mu V_X w a) */
    double mu = in->mu[j], w = Vy + Wz * l;
    F[0] += -0.5 * mu * w * w;
    F[1] += mu * Vx * w;
    F[5] += l * mu * Vx * w;
  }
}

/* ---- the non-recursive forward dynamics --------------------------------------------------- */

static double Jb[TM_MAXBODY][6 * NQ_MAX]; /* body Jacobians */

/* qdd = (eta0_dot_x, eta0_dot_y, eta0_dot_z(Omega), rddot_1..n). Returns 0 or -1 (singular). */
static int crba_accel(const lhModel* m, const Inertias* in, const double* r, const double* rdot,
                      const double* eta0, const double* tau, int exact, double* qdd) {
  const int n = m->njnt, N = 3 + n;
  /* poses of all frames in the head frame: x_0 = R0[j] x_j + P0[j] */
  static double R0[TM_MAXBODY][9], P0[TM_MAXBODY][3];
  memset(R0[0], 0, sizeof(R0[0]));
  R0[0][0] = R0[0][4] = R0[0][8] = 1;
  memset(P0[0], 0, sizeof(P0[0]));
  for (int j = 1; j <= n; j++) {
    double c = cos(r[j - 1]), s = sin(r[j - 1]);
    const double Rj[9] = {c, -s, 0, s, c, 0, 0, 0, 1}; /* R_{j-1 <- j} = Rz(r_j) */
    const double Pj[3] = {m->jnt_offset[j], 0, 0};
    matmul(R0[j], R0[j - 1], Rj, 3, 3, 3);
    double t[3];
    matmul(t, R0[j - 1], Pj, 3, 3, 1);
    for (int i = 0; i < 3; i++) P0[j][i] = P0[j - 1][i] + t[i];
  }
  /* Ad_{j<-k} from the pose of frame j in frame k: R = R0k^T R0j, P = R0k^T (P0j - P0k) */
  static double Ad[TM_MAXBODY][TM_MAXBODY][36];
  for (int j = 0; j <= n; j++)
    for (int k = 0; k <= j; k++) {
      double RkT[9], R[9], P[3], dp[3];
      transpose3(RkT, R0[k]);
      matmul(R, RkT, R0[j], 3, 3, 3);
      for (int i = 0; i < 3; i++) dp[i] = P0[j][i] - P0[k][i];
      matmul(P, RkT, dp, 3, 3, 1);
      adjoint(Ad[j][k], R, P);
    }
  /* body Jacobians: columns 0..2 = Ad_{j<-0} S_0 (S_0 selects V_x, V_y, Omega_z), column 2+k
   * (joint k <= j) = Ad_{j<-k} A_k, A_k = (0,0,0, 0,0,1) */
  static const int head_idx[3] = {0, 1, 5};
  double u[NQ_MAX];
  u[0] = eta0[0];
  u[1] = eta0[1];
  u[2] = eta0[5];
  for (int k = 0; k < n; k++) u[3 + k] = rdot[k];
  static double eta[TM_MAXBODY][6], zeta[TM_MAXBODY][6], acc[TM_MAXBODY][6];
  for (int j = 0; j <= n; j++) {
    double* J = Jb[j];
    memset(J, 0, sizeof(Jb[j]));
    for (int row = 0; row < 6; row++) {
      for (int c = 0; c < 3; c++) J[N * row + c] = Ad[j][0][6 * row + head_idx[c]];
      for (int k = 1; k <= j; k++) J[N * row + 2 + k] = Ad[j][k][6 * row + 5];
    }
    matmul(eta[j], J, u, 6, N, 1);
  }
  /* zeta_k (5): with t = Ad_{k<-k-1} eta_{k-1}, zeta = (t.V x rdot_k a, t.Omega x rdot_k a) */
  memset(zeta[0], 0, sizeof(zeta[0]));
  for (int k = 1; k <= n; k++) {
    double t[6];
    matmul(t, Ad[k][k - 1], eta[k - 1], 6, 6, 1);
    const double ra[3] = {0, 0, rdot[k - 1]};
    cross3(zeta[k], t, ra);
    cross3(zeta[k] + 3, t + 3, ra);
  }
  /* velocity-product accelerations a_j = sum_{k<=j} Ad_{j<-k} zeta_k */
  for (int j = 0; j <= n; j++) {
    memset(acc[j], 0, sizeof(acc[j]));
    for (int k = 1; k <= j; k++) {
      double t[6];
      matmul(t, Ad[j][k], zeta[k], 6, 6, 1);
      for (int i = 0; i < 6; i++) acc[j][i] += t[i];
    }
  }
  /* Mq and Q */
  static double Mq[NQ_MAX * NQ_MAX], MJ[6 * NQ_MAX], JtMJ[NQ_MAX * NQ_MAX];
  double Q[NQ_MAX], JtW[NQ_MAX];
  memset(Mq, 0, sizeof(Mq));
  for (int i = 0; i < N; i++) Q[i] = i < 3 ? 0 : tau[i - 3];
  for (int j = 0; j <= n; j++) {
    const double* M = in->Mtot[j];
    matmul(MJ, M, Jb[j], 6, 6, N);
    matmul_tn(JtMJ, Jb[j], MJ, 6, N, N);
    for (int i = 0; i < N * N; i++) Mq[i] += JtMJ[i];
    double W[6], Ma[6], beta[6], F[6];
    matmul(Ma, M, acc[j], 6, 6, 1);
    kirchhoff(beta, M, eta[j]);
    fluid_force(m, in, j, eta[j], exact, F);
    for (int i = 0; i < 6; i++) W[i] = Ma[i] + beta[i] - F[i];
    matmul_tn(JtW, Jb[j], W, 6, N, 1);
    for (int i = 0; i < N; i++) Q[i] -= JtW[i];
  }
  return cholesky_solve(Mq, qdd, Q, N);
}

/* ---- driver ------------------------------------------------------------------------------- */

static unsigned long long rng_state = 0x9E3779B97F4A7C15ull;

static lhData* data; /* large: keep it off the stack */

/* Checks the model's derived inertias and coefficients against the rebuilt ones. */
static void check_inertias(const lhModel* m, const Inertias* in, const char* name) {
  double maxd = 0, scale = 0;
  for (int j = 0; j <= m->njnt; j++)
    for (int k = 0; k < 36; k++) {
      maxd = fmax(maxd, fabs(m->body_Mtot[j][k] - in->Mtot[j][k]));
      scale = fmax(scale, fabs(in->Mtot[j][k]));
    }
  CHECK_TRUE(maxd <= 1e-14 * scale, "%s: body_Mtot differs from the rebuilt inertia by %g", name,
             maxd);
  for (int j = 0; j <= m->njnt; j++) {
    if (!m->body_segment[j]) continue;
    CHECK_NEAR(m->seg_ma[j], in->mu[j], 0, 1e-14, "seg_ma");
    CHECK_NEAR(m->seg_C1[j], in->C1[j], 0, 1e-14, "seg_C1");
    CHECK_NEAR(m->seg_C2[j], in->C2[j], 0, 1e-14, "seg_C2");
  }
}

static double max_rel_all, max_rel_head_all, max_exact_dev;

/* general: run the tests' general 6x6 formulation (tests/ref_general.h: all six twist coordinates
 * active) instead of the library's planar kernel; both must give the same accelerations. */
static void compare_model(lhModel* m, const char* name, int flags, int nstates, int general) {
  char err[LH_ERRLEN];
  int st = lh_model_set_hydro(m, flags, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "%s: lh_model_set_hydro(%d): %s", name, flags, err);
  if (st) return;
  CHECK_TRUE(m->nact == 3, "%s: a planar model should have 3 active coordinates, has %d", name,
             m->nact);
  static Inertias in;
  build_inertias(m, &in);
  check_inertias(m, &in, name);
  const int n = m->njnt, N = 3 + n;
  double max_rel = 0, max_rel_head = 0, max_exact = 0;
  for (int s = 0; s < nstates; s++) {
    double r[TM_MAXJNT], rdot[TM_MAXJNT], tau[TM_MAXJNT], eta0[6];
    check_random_state(&rng_state, n, r, rdot, tau, eta0);
    double e0d[6], rdd[TM_MAXJNT], x_lh[NQ_MAX], x[NQ_MAX], xe[NQ_MAX], diff[NQ_MAX];
    st = (general ? ref_accel : lh_accel)(m, data, r, rdot, eta0, tau, e0d, rdd);
    CHECK_TRUE(st == LH_OK, "%s: lh_accel returned %d", name, st);
    /* the reference integrates the resistive force as the model says */
    const int exact = m->quadrature == LH_QUAD_EXACT;
    int st2 = crba_accel(m, &in, r, rdot, eta0, tau, exact, x);
    CHECK_TRUE(st2 == 0, "%s: the composite mass matrix is not positive definite", name);
    if (st || st2) continue;
    CHECK_TRUE(e0d[2] == 0 && e0d[3] == 0 && e0d[4] == 0,
               "%s: out-of-plane head accelerations %g %g %g", name, e0d[2], e0d[3], e0d[4]);
    x_lh[0] = e0d[0];
    x_lh[1] = e0d[1];
    x_lh[2] = e0d[5];
    for (int k = 0; k < n; k++) x_lh[3 + k] = rdd[k];
    for (int i = 0; i < N; i++) diff[i] = x_lh[i] - x[i];
    double rel = norm(diff, N) / norm(x, N);
    double rel_head = norm(diff, 3) / fmax(norm(x, 3), 1e-300);
    max_rel = fmax(max_rel, rel);
    max_rel_head = fmax(max_rel_head, rel_head);
    CHECK_TRUE(rel <= 1e-9, "%s hydro=%d state %d: |qdd_lh - qdd_crba| / |qdd_crba| = %.3g", name,
               flags, s, rel);
    CHECK_TRUE(rel_head <= 1e-9,
               "%s hydro=%d state %d: head block relative error %.3g (lh %.9g %.9g %.9g, crba "
               "%.9g %.9g %.9g)",
               name, flags, s, rel_head, x_lh[0], x_lh[1], x_lh[2], x[0], x[1], x[2]);
    if (rel > 1e-9 && n <= 16) {
      for (int i = 0; i < N; i++)
        fprintf(stderr, "  q%-2d lh %+.12e crba %+.12e\n", i, x_lh[i], x[i]);
    }
    if (flags & LH_HYDRO_RESISTIVE) { /* information: the other quadrature */
      if (crba_accel(m, &in, r, rdot, eta0, tau, !exact, xe) == 0) {
        for (int i = 0; i < N; i++) diff[i] = xe[i] - x[i];
        max_exact = fmax(max_exact, norm(diff, N) / norm(x, N));
      }
    }
  }
  printf("%-16s %s %s hydro=%d: %d states, max relative error %.3g (head block %.3g)", name,
         general ? "6x6   " : "planar", m->quadrature == LH_QUAD_EXACT ? "exact" : "gauss", flags,
         nstates, max_rel, max_rel_head);
  if (flags & LH_HYDRO_RESISTIVE)
    printf("; exact resistive integral vs %d-point Gauss: %.3g", m->ngauss, max_exact);
  printf("\n");
  max_rel_all = fmax(max_rel_all, max_rel);
  max_rel_head_all = fmax(max_rel_head_all, max_rel_head);
  max_exact_dev = fmax(max_exact_dev, max_exact);
}

/* The fluid formulas of this file against closed forms (AmphiBot III values). */
static void check_fluid_closed_forms(void) {
  static lhModel* m;
  static Inertias in;
  tm_amphibot3(&m);
  build_inertias(m, &in);
  double F[6];
  const int n = m->njnt;
  { /* caudal only: tail (l = 0.2), (V_X, V_Y, Omega_Z) = (-0.3, 0.1, 0.5) */
    char err[LH_ERRLEN];
    lh_model_set_hydro(m, LH_HYDRO_CAUDAL, err, sizeof(err));
    const double eta[6] = {-0.3, 0.1, 0, 0, 0, 0.5};
    fluid_force(m, &in, n, eta, 0, F);
    CHECK_NEAR(F[0], -2.5517586e-2, 0, 1e-7, "caudal f_s");
    CHECK_NEAR(F[1], -7.6552759e-2, 0, 1e-7, "caudal f_n");
    CHECK_NEAR(F[5], -1.5310552e-2, 0, 1e-7, "caudal moment");
    const double heave[6] = {0, 0.1, 0, 0, 0, 0};
    fluid_force(m, &in, n, heave, 0, F);
    CHECK_NEAR(F[0], -6.3793966e-3, 0, 1e-7, "heave f_s");
    CHECK_NEAR(F[1], 0, 1e-15, 0, "heave f_n");
  }
  { /* resistive only: segment (l = 0.097), (-0.4, 0.1, 0.5), 6-point Gauss */
    char err[LH_ERRLEN];
    lh_model_set_hydro(m, LH_HYDRO_RESISTIVE, err, sizeof(err));
    const double eta[6] = {-0.4, 0.1, 0, 0, 0, 0.5};
    fluid_force(m, &in, 2, eta, 0, F);
    CHECK_NEAR(F[0], 9.03264e-3, 0, 1e-5, "resistive f_s");
    CHECK_NEAR(F[1], -7.563574e-2, 0, 1e-6, "resistive f_n");
    CHECK_NEAR(F[5], -4.139651e-3, 0, 1e-6, "resistive moment");
    /* V_Y does not change sign here, so the exact integral agrees closely with Gauss */
    double Fe[6];
    fluid_force(m, &in, 2, eta, 1, Fe);
    CHECK_NEAR(Fe[1], F[1], 0, 1e-12, "resistive f_n exact vs Gauss");
    CHECK_NEAR(Fe[5], F[5], 0, 1e-12, "resistive moment exact vs Gauss");
  }
}

int main(void) {
  data = tm_data_big();
  static lhModel* m;
  char err[LH_ERRLEN];
  const int flags[5] = {LH_HYDRO_ALL, 0, LH_HYDRO_REACTIVE, LH_HYDRO_CAUDAL, LH_HYDRO_RESISTIVE};
  const int nstates = 25;

  check_fluid_closed_forms();

  for (int general = 0; general <= 1; general++) {
    for (int f = 0; f < 5; f++) {
      tm_amphibot3(&m);
      compare_model(m, "amphibot3", flags[f], nstates, general);
    }
    for (int f = 0; f < 5; f++) {
      int st = tm_amphibot_like(&m, 3, err, sizeof(err));
      CHECK_TRUE(st == LH_OK, "amphibot_like(3): %s", err);
      if (st) break;
      compare_model(m, "amphibot_like-3", flags[f], nstates, general);
    }
  }
  { /* a single module and a longer robot, all hydro on */
    int st = tm_amphibot_like(&m, 1, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "amphibot_like(1): %s", err);
    if (!st) compare_model(m, "amphibot_like-1", LH_HYDRO_ALL, nstates, 0);
    st = tm_amphibot_like(&m, 12, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "amphibot_like(12): %s", err);
    if (!st) compare_model(m, "amphibot_like-12", LH_HYDRO_ALL, nstates, 0);
  }
  /* the exact closed form (LH_QUAD_EXACT): the recursion against the reference with the exact
   * integrals of this file, every hydrodynamic source and the resistive force alone */
  for (int general = 0; general <= 1; general++) {
    const int fl[2] = {LH_HYDRO_ALL, LH_HYDRO_RESISTIVE};
    for (int f = 0; f < 2; f++) {
      tm_amphibot3(&m);
      m->quadrature = LH_QUAD_EXACT;
      compare_model(m, "amphibot3", fl[f], nstates, general);
      int st = tm_amphibot_like(&m, 3, err, sizeof(err));
      CHECK_TRUE(st == LH_OK, "amphibot_like(3): %s", err);
      if (st) break;
      m->quadrature = LH_QUAD_EXACT;
      compare_model(m, "amphibot_like-3", fl[f], nstates, general);
    }
  }
  {
    int st = tm_amphibot_like(&m, 12, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "amphibot_like(12): %s", err);
    m->quadrature = LH_QUAD_EXACT;
    if (!st) compare_model(m, "amphibot_like-12", LH_HYDRO_ALL, nstates, 0);
  }
  { /* the chain of massive segments (tests/chain_model.h): no zero-length shaft zeroes a coupling
     * term of the recursion, as the AmphiBot layout does at its spring joints */
    int st = check_chain_model(&m, 6, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "chain model: %s", err);
    for (int general = 0; general <= 1 && !st; general++) {
      check_chain_model(&m, 6, err, sizeof(err));
      compare_model(m, "chain", LH_HYDRO_ALL, nstates, general);
    }
  }
  printf("overall max relative error %.3g (head block %.3g); exact-vs-Gauss resistive effect "
         "%.3g\n",
         max_rel_all, max_rel_head_all, max_exact_dev);
  return check_summary("test_crba");
}
