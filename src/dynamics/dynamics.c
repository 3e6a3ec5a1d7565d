/* SPDX-License-Identifier: MIT */
/* Floating-base recursive Newton-Euler forward dynamics (paper section 4) of a planar model for
 * one robot, with the corrections of docs/conventions.md: the start of the backward recursion,
 * H_j^{-1} in the forward recursion and the head acceleration (20) on the in-plane coordinates.
 * The recursion is src/dynamics/planar_kernel.h's on doubles (the batch's lanes share it), the
 * kinematics planar_lanes.h's formulas; lh_accel and lh_accel_hybrid. */
#include "internal.h"
#include "dynamics/trig.h"
#include "dynamics/spatial.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- the planar kernel ----------------------------------------------------------------
 * The recursion is src/dynamics/planar_kernel.h's, its formulas src/dynamics/planar_lanes.h's,
 * instantiated here on doubles over lhData (and by src/parallel/batch.c on the batch's lanes).
 * tests/test_physics.c (test_planar_vs_general) checks this kernel against an independent general
 * 6x6 formulation at random states. */
#define LK_T double
#define LK(name) lk_##name
#define LK_SCALAR 1
#define LK_CTX lhData
#define LK_SPLAT(v) (v)
#define LK_LD(p) (*(p))
#define LK_ST(p, v) (*(p) = (v))
#define LK_VIEW()                                                                                  \
  const double(*restrict v_cs)[2] = (const double(*)[2])x->cs;                                     \
  const double(*restrict v_zeta)[6] = (const double(*)[6])x->zeta;                                 \
  double* restrict v_tau = x->tau, * restrict v_rdd = x->rddot;                                    \
  double(*restrict v_ed)[6] = x->eta_dot;                                                          \
  double(*restrict v_bs)[3] = S->bs, (*restrict v_fw)[4] = S->fw
#define LK_BS(j, k) (v_bs[j][k])
#define LK_FW(j, k) (v_fw[j][k])
#define LK_CS(j, k) (&v_cs[j][k])
#define LK_ZETA(j, k) (&v_zeta[j][k])
#define LK_TAU(j) (&v_tau[j])
#define LK_RDD(j) (&v_rdd[j])
#define LK_ED(j, k) (&v_ed[j][(k) == 2 ? 5 : (k)])
#define LK_SINGULAR_BEGIN() (void)0
#define LK_PIVOT(H)                                                                                \
  if (!((H) > 0) || !isfinite(H)) return LH_ERR_SINGULAR
#define LK_DET(det)                                                                                \
  if (!(fabs(det) > 0) || !isfinite(det)) return LH_ERR_SINGULAR
#define LK_SINGULAR_END() (void)0
#include "dynamics/planar_kernel.h"

LH_CLONES static void kinematics_planar(const lhModel* m, lhData* d, const double* r,
                                        const double* rdot, const double eta0[6]) {
  const int n = m->njnt;
  /* (the arrays in restrict locals: they are disjoint, as when they were lhData's own members;
   * the model's constants in one row per body, lhModel.planar_body) */
  double(*restrict cs)[2] = d->cs, (*restrict eta)[6] = d->eta;
  double(*restrict zeta)[6] = d->zeta, (*restrict beta)[6] = d->beta;
  const lhPlanarBody* restrict pb = m->planar_body;
  memcpy(eta[0], eta0, 6 * sizeof(double));
  memset(zeta[0], 0, 6 * sizeof(double));
  cs[0][0] = 1;
  cs[0][1] = 0;
  /* (the off-plane zeros of eta_j, zeta_j and beta_j are lh_data_reset's: the planar kernel writes
   * only their in-plane entries) */
  lk_kirchhoff(pb[0].M00, pb[0].M11, pb[0].M15, eta0[0], eta0[1], eta0[5], &beta[0][0], &beta[0][1],
               &beta[0][5]);
  double* restrict sn = d->work->sn, * restrict cn = d->work->cn; /* every joint's sin and cos */
  lh_sincos_n(r, sn, cn, n);
  double e0 = eta0[0], e1 = eta0[1], e5 = eta0[5]; /* eta_{j-1}, carried in registers */
  for (int j = 1; j <= n; j++) {
    const double c = cn[j - 1], s = sn[j - 1];
    const lhPlanarBody* p = &pb[j];
    cs[j][0] = c;
    cs[j][1] = s;
    lk_twist(c, s, p->d, rdot[j - 1], &e0, &e1, &e5, &zeta[j][0], &zeta[j][1]);
    eta[j][0] = e0, eta[j][1] = e1, eta[j][5] = e5;
    lk_kirchhoff(p->M00, p->M11, p->M15, e0, e1, e5, &beta[j][0], &beta[j][1], &beta[j][5]);
  }
}

/* The start of the backward recursion (docs/conventions.md): beta*_j = beta_j + beta_ext,j,
 * beta_ext = -(F_caudal + F_res), into the kernel's scratch. (The axial force has only an x entry,
 * the lateral one only y and z: lh_hydro leaves the others at lh_data_reset's +0, and b - (+0) is
 * b, so they are not subtracted; the batch does the same.) */
static inline __attribute__((always_inline)) void
recursion_start_planar(const lhModel* m, const lhData* d, lk_Scratch* S) {
  const int n = m->njnt;
  double(*restrict bs)[3] = S->bs;
  const double(*restrict beta)[6] = (const double(*)[6])d->beta;
  const double(*restrict Fax)[6] = (const double(*)[6])d->F_res_ax;
  const double(*restrict Flat)[6] = (const double(*)[6])d->F_res_lat;
  for (int j = n; j >= 0; j--) {
    const double *b = beta[j], *fa = Fax[j], *fl = Flat[j];
    bs[j][0] = b[0] - fa[0];
    bs[j][1] = b[1] - fl[1];
    bs[j][2] = b[5] - fl[5];
  }
  bs[n][0] -= d->F_caudal[0];
  bs[n][1] -= d->F_caudal[1];
  bs[n][2] -= d->F_caudal[5];
}

/* hybrid = 0 (a constant at each call: the compiler drops the imposed-motion branches, so the
 * torque-only kernel is the one it was) or 1 with imp the joints whose motion is imposed.
 * pub = 0 (a constant too) skips the public copies that nothing in the pipeline reads (M*_j,
 * beta*_j, H_j, eta_dot_j for j >= 1): RK4's inner stages, whose outputs the next stage
 * overwrites (lh_step_k0). */
static inline __attribute__((always_inline)) int recursion_planar_impl(const lhModel* m, lhData* d,
                                                                       const int* imp,
                                                                       const int hybrid,
                                                                       const int pub) {
  lk_Scratch S = {d->work->bs, d->work->fw, d->work->Ps}; /* the kernel's scratch, d's */
  recursion_start_planar(m, d, &S);
  return lk_recursion(m, d, &S, imp, hybrid, pub);
}

LH_CLONES_SCALAR static int recursion_planar(const lhModel* m, lhData* d) {
  return recursion_planar_impl(m, d, NULL, 0, 1);
}

LH_CLONES_SCALAR static int recursion_planar_inner(const lhModel* m, lhData* d) {
  return recursion_planar_impl(m, d, NULL, 0, 0);
}

static int recursion_planar_hybrid(const lhModel* m, lhData* d, const int* imp) {
  return recursion_planar_impl(m, d, imp, 1, 1);
}

/* (every planar model is the planar kernel's: lh_model_finalize gives it nact = 3, see
 * lh_accel_hybrid) */
void lh_kinematics(const lhModel* m, lhData* d, const double* r, const double* rdot,
                   const double eta0[6]) {
  kinematics_planar(m, d, r, rdot, eta0);
}

int lh_recursion(const lhModel* m, lhData* d) {
  return recursion_planar(m, d);
}

int lh_recursion_inner(const lhModel* m, lhData* d) {
  return recursion_planar_inner(m, d);
}

int lh_recursion_hybrid(const lhModel* m, lhData* d, const int* imposed) {
  return imposed ? recursion_planar_hybrid(m, d, imposed) : recursion_planar(m, d);
}

int lh_accel_arg_fault(lhData* d, const char* fn, const lhModel* m, const double* r,
                       const double* rdot, const double* eta0, const double* tau,
                       const double* eta0_dot, const double* rddot) {
  const char* what = !m          ? "the model is NULL"
                     : !r        ? "r is NULL"
                     : !rdot     ? "rdot is NULL"
                     : !eta0     ? "eta0 is NULL"
                     : !tau      ? "tau is NULL"
                     : !eta0_dot ? "eta0_dot is NULL"
                     : !rddot    ? "rddot is NULL"
                     : !m->finalized
                         ? "the model is not finalized (lh_model_finalize)"
                         : "the data was made for a smaller model (lh_data_new(m) sizes it)";
  snprintf(d->msg, sizeof(d->msg), "%s: %s", fn, what);
  return LH_ERR_ARG;
}

int lh_accel_singular(lhData* d, int st) {
  if (st == LH_ERR_SINGULAR)
    snprintf(d->msg, sizeof(d->msg),
             "singular inertia: an articulated inertia to invert (a joint's H_j or the head's "
             "M*_0, docs/conventions.md) is singular or not finite at this state");
  else if (!d->msg[0])
    snprintf(d->msg, sizeof(d->msg), "%s", lh_status_str(st));
  return st;
}

int lh_accel(const lhModel* m, lhData* d, const double* r, const double* rdot, const double* eta0,
             const double* tau, double eta0_dot[6], double* rddot) {
  if (!tau || !rddot) {
    if (d) snprintf(d->msg, sizeof(d->msg), "lh_accel: %s is NULL", !tau ? "tau" : "rddot");
    return LH_ERR_ARG;
  }
  if (!d) return LH_ERR_ARG; /* (no message buffer: docs/api.md, Errors) */
  if (!m || !m->finalized || !lh_fits(m, d))
    return lh_accel_hybrid(m, d, r, rdot, eta0, NULL, (double*)tau, rddot, eta0_dot); /* refused */
  double* t = d->work->acc_tau;
  memcpy(t, tau, (size_t)m->njnt * sizeof(double));
  return lh_accel_hybrid(m, d, r, rdot, eta0, NULL, t, rddot, eta0_dot);
}

int lh_accel_output_check(const lhModel* m, const double eta0_dot[6], const double* rddot,
                          const double* tau, char* err, size_t errlen) {
  if (!m || !eta0_dot || !rddot || m->njnt < 0) return LH_ERR_ARG;
  const int n = m->njnt;
  for (int k = 0; k < 6 + 2 * n; k++) {
    if (k >= 6 + n && !tau) break;
    const double v = k < 6 ? eta0_dot[k] : k < 6 + n ? rddot[k - 6] : tau[k - 6 - n];
    if (isfinite(v)) continue;
    if (err && errlen) {
      if (k < 6)
        snprintf(err, errlen,
                 "the output eta0_dot[%d] is not finite (the state or torques overflow)", k);
      else if (k < 6 + n)
        snprintf(err, errlen, "the output rddot[%d] is not finite (the state or torques overflow)",
                 k - 6);
      else
        snprintf(err, errlen,
                 "the output tau[%d] is not finite (the state or accelerations overflow)",
                 k - 6 - n);
    }
    return LH_ERR_DIVERGED;
  }
  return LH_OK;
}

int lh_accel_hybrid(const lhModel* m, lhData* d, const double* r, const double* rdot,
                    const double* eta0, const int* imposed, double* tau, double* rddot,
                    double eta0_dot[6]) {
  if (!d) return LH_ERR_ARG; /* (no message buffer: docs/api.md, Errors) */
  d->msg[0] = 0;
  if (!m || !r || !rdot || !eta0 || !tau || !eta0_dot || !rddot || !m->finalized || !lh_fits(m, d))
    return lh_accel_arg_fault(d, "lh_accel_hybrid", m, r, rdot, eta0, tau, eta0_dot, rddot);
  if (m->dim3) /* the 3-D recursion, the head level (docs/3d.md) */
    return imposed ? lh_accel3d_hybrid(m, d, r, rdot, eta0, NULL, imposed, tau, rddot, eta0_dot)
                   : lh_accel3d(m, d, r, rdot, eta0, NULL, tau, eta0_dot, rddot);
  if (m->nact != 3) { /* (lh_model_finalize's: only an edit of the derived fields gives another) */
    snprintf(d->msg, sizeof(d->msg),
             "lh_accel_hybrid: the model's derived fields are stale (nact = %d, not the planar "
             "kernel's 3): lh_model_finalize it again",
             m->nact);
    return LH_ERR_ARG;
  }
  int* imp = d->work->acc_imp;
  imp[0] = 0;
  for (int j = 1; j <= m->njnt; j++) {
    imp[j] = imposed && imposed[j - 1] ? 1 : 0;
    if (imp[j])
      d->rddot[j] = rddot[j - 1];
    else
      d->tau[j] = tau[j - 1];
  }
  /* d may be any work space: clear what the planar kernel and lh_hydro leave untouched (the
   * off-plane entries) */
  const size_t nb = (size_t)m->nbody;
  memset(d->eta, 0, sizeof(d->eta[0]) * nb);
  memset(d->zeta, 0, sizeof(d->zeta[0]) * nb);
  memset(d->beta, 0, sizeof(d->beta[0]) * nb);
  memset(d->eta_dot, 0, sizeof(d->eta_dot[0]) * nb);
  memset(d->F_res_ax, 0, sizeof(d->F_res_ax[0]) * nb);
  memset(d->F_res_lat, 0, sizeof(d->F_res_lat[0]) * nb);
  memset(d->F_caudal, 0, sizeof(d->F_caudal));
  lh_kinematics(m, d, r, rdot, eta0);
  lh_hydro(m, d);
  int st = lh_recursion_hybrid(m, d, imp);
  if (st) return lh_accel_singular(d, st);
  memcpy(eta0_dot, d->eta_dot[0], 6 * sizeof(double));
  for (int j = 1; j <= m->njnt; j++) {
    rddot[j - 1] = d->rddot[j];
    tau[j - 1] = d->tau[j];
  }
  return LH_OK;
}
