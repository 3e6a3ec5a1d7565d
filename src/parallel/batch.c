/* SPDX-License-Identifier: MIT */
/* Batched runs: LH_BATCH_WIDTH robots of one planar model, each with its own gait, advanced in
 * lockstep in a structure-of-arrays layout (every quantity q[k][w], lane w innermost) so that the
 * compiler vectorises the lanes. This file is the lockstep driver: the planar kernel itself has
 * one source with the scalar pipeline, the recursion of src/dynamics/planar_kernel.h (included
 * below on the lanes: lkv_recursion) and the formulas of src/dynamics/planar_lanes.h (lkv_*) and
 * src/dynamics/control.h, so every lane performs exactly the operations of the scalar pipeline
 * (lh_forward: control, kinematics, lh_hydro, the recursion; RK4; lh_observe's thrust and peak
 * torque; the run metrics), in the same order and without contraction (-ffp-contract=off), and
 * calls the same libm functions per lane: every lane's result is bitwise the scalar run's
 * (tests/test_batch.c checks whole sweeps). The ISA is chosen at run time (batch_kernels: AVX-512,
 * AVX2 or the baseline), never by -march=native. */
#include "internal.h"
#include "lighthill/experiments.h"
#include "dynamics/spatial.h"
#include "dynamics/trig.h"
#include "dynamics/simd.h"
#include "dynamics/control.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W LH_VW
#define LANES for (int w = 0; w < W; w++)

/* One body's lane values (lane w innermost): every per-body quantity of the lockstep pipeline in
 * one record, so that its loops over the bodies reach them all through one base pointer. */
typedef struct lhLaneBody {
  double cs[2][W];                         /* cos r_j, sin r_j */
  double zeta[2][W];                       /* zeta_j (V_x, V_y) */
  double bs[3][W];                         /* the kernel's beta*_j (src/dynamics/planar_kernel.h) */
  double fw[4][W];                         /* the kernel's forward-pass coefficients */
  double tau[W], rdd[W];                   /* Gamma_j, rddot_j */
  double ed[3][W];                         /* eta_dot_j (V_x, V_y, Omega_z) */
  double eta[3][W];                        /* eta_j (observe() reads it) */
  double Fax[W], Flat[2][W];               /* resistive forces: axial x; lateral y and moment z */
  double gX[LH_MAXGAUSS], gW[LH_MAXGAUSS]; /* l_j x_k, l_j w_k */
} lhLaneBody;

typedef struct lhBatch {
  int nq, nqs, cpg; /* state size, the part a step changes, the CPG's set points */
  /* per-lane gait */
  double freq[W], amp[W], waves[W], turn[W], ramp[W], cpg_w[W], cpg_a[W];
  /* The lane arrays below (all but the fixed-size ones) point into one block sized to a model
   * (lh_batch_reserve: when a run starts, never in a step): per body nbody_cap entries, per motor
   * nmotor_cap + 1, per state entry nq_cap. */
  int nbody_cap, nmotor_cap, nq_cap;
  void* block;
  double (*law_cs)[2][W]; /* lh_law_phases of each lane's gait */
  /* state and RK4 stages */
  double (*q)[W], (*qs)[W], (*k[4])[W];
  /* outputs of the last evaluation (the in-plane entries of lhData's) and the planar kernel's
   * scratch (src/dynamics/planar_kernel.h; no Ps: the batch imposes no motion): the motors' set
   * points, the bodies' records, the caudal force */
  double (*rd)[W];
  lhLaneBody* body;
  double Fc[3][W];
  int singular[W]; /* the evaluation met a singular inertia in this lane */
  int nsat[W];     /* motors the servo's limits cut (lh_control's d->saturated) */
  /* observables the metrics read */
  double thrust[4][2][W], tmax[W];
  double p_motor[W], p_motor_pos[W], p_spring[W], p_drag[W], p_caudal[W];
  int saturated[W];
  /* per lane: the run's bookkeeping, as lh_run keeps it */
  lhData* lane[W]; /* only time, q[0..5], gait and msg are used (and their scratch) */
  lhMetrics mt[W];
  lhPeriodStat last[W];
  int status[W], live[W];
  long steps[W];
} lhBatch;

/* The planar recursion (src/dynamics/planar_kernel.h) on the lanes: lkv_recursion. */
#define LK_T lhv
#define LK(name) lkv_##name
#define LK_SCALAR 0
#define LK_CTX lhBatch
#define LK_SPLAT(v) vsplat(v)
#define LK_LD(p) vld(p)
#define LK_ST(p, v) vst(p, v)
#define LK_VIEW() lhLaneBody* restrict v_b = x->body
#define LK_BS(j, k) (*(lhvm*)v_b[j].bs[k])
#define LK_FW(j, k) (*(lhvm*)v_b[j].fw[k])
#define LK_CS(j, k) (v_b[j].cs[k])
#define LK_ZETA(j, k) (v_b[j].zeta[k])
#define LK_TAU(j) (v_b[j].tau)
#define LK_RDD(j) (v_b[j].rdd)
#define LK_ED(j, k) (v_b[j].ed[k])
#define LK_SINGULAR_BEGIN() lhvl bad = {0}
#define LK_PIVOT(H) (bad |= vbad_pivot(H))
#define LK_DET(det)                                                                                \
  do { /* lhu_solve3's refusal: !(|det| > 0) || !isfinite(det) */                                  \
    const lhv ad = vabs(det);                                                                      \
    const lhvl ok = (ad > 0) & (ad <= DBL_MAX);                                                    \
    LANES if (!ok[w]) x->singular[w] = 1;                                                          \
  } while (0)
#define LK_SINGULAR_END() LANES if (bad[w]) x->singular[w] = 1
#include "dynamics/planar_kernel.h"

/* ---- the pipeline at (t, q) for every lane (lh_forward) -------------------------------------- */

/* lh_control: set points (21) or the CPG (23), then PD (22) and the springs. */
LH_INLINE void control(const lhModel* m, lhBatch* B, const double* t, double (*q)[W],
                       double (*qdot)[W]) {
  const int n = m->njnt, M = m->nmotor, qr = LH_Q_R, qrd = lh_q_rdot(m), qc = lh_q_cpg(m);
  double s[W];
  LANES s[w] = lh_ramp_factor(B->ramp[w], t[w]); /* (src/dynamics/control.h) */
  LANES B->nsat[w] = 0;
  if (!B->cpg) {
    double arg[W], s0[W], c0[W];
    vst(arg, 2 * M_PI * (vld(B->freq) * vld(t)));
    vsincos(arg, s0, c0);
    const lhv S0 = vld(s0), C0 = vld(c0);
    /* (the lanes' gait in registers and the arrays through restrict locals: the stores to rd
     * cannot then touch them) */
    const lhv S = vld(s), amp = vld(B->amp), turn = vld(B->turn);
    const double(*restrict lcs)[2][W] = (const double(*)[2][W])B->law_cs;
    double(*restrict rd)[W] = B->rd;
    for (int i = 1; i <= M; i++)
      vst(rd[i], lkv_law(S, amp, C0, S0, vld(lcs[i][0]), vld(lcs[i][1]), turn));
    /* (the CPG's derivatives qdot[qc .. qc + 6 M) stay 0: lh_run_batch clears them once) */
    (void)qc;
  } else {
    double(*phi)[W] = q + qc;
    double(*th)[W] = phi + 2 * M;
    double(*thd)[W] = th + 2 * M;
    const lhv zero = {0};
    lhv lag; /* (per lane) */
    LANES lag[w] = lh_cpg_lag(M, B->waves[w]);
    const lhv mlag = -lag, cw = vld(B->cpg_w), ca = vld(B->cpg_a);
    const lhv Dl = lkv_cpg_target(vld(B->amp), vld(B->turn), 0);
    const lhv Dr = lkv_cpg_target(vld(B->amp), vld(B->turn), 1);
    for (int o = 0; o < 2 * M; o++) { /* eq. (23) (src/dynamics/planar_lanes.h) */
      const int i = o / 2, side = o % 2, p = 2 * i + (1 - side);
      double a0[W], a1[W], a2[W], s0[W], s1[W], s2[W], cdummy[W];
      const lhv po = vld(phi[o]);
      vst(a0, lkv_cpg_arg(vld(phi[p]), po, vsplat(M_PI)));
      vst(a1, i > 0 ? lkv_cpg_arg(vld(phi[o - 2]), po, lag) : zero);
      vst(a2, i < M - 1 ? lkv_cpg_arg(vld(phi[o + 2]), po, mlag) : zero);
      vsincos(a0, s0, cdummy);
      vsincos(a1, s1, cdummy);
      vsincos(a2, s2, cdummy);
      lhv dphi = lkv_cpg_phase_rate(vld(B->freq), cw, vld(th[p]), vld(s0));
      if (i > 0) dphi = lkv_cpg_couple(dphi, cw, vld(th[o - 2]), vld(s1));
      if (i < M - 1) dphi = lkv_cpg_couple(dphi, cw, vld(th[o + 2]), vld(s2));
      vst(qdot[qc + o], dphi);
      vst(qdot[qc + 2 * M + o], vld(thd[o]));
      vst(qdot[qc + 4 * M + o], lkv_cpg_amp_accel(ca, side ? Dr : Dl, vld(th[o]), vld(thd[o])));
    }
    for (int i = 1; i <= M; i++) {
      const int l = 2 * (i - 1), rr = l + 1;
      double sl[W], cl[W], sr[W], cr[W];
      vsincos(phi[l], sl, cl);
      vsincos(phi[rr], sr, cr);
      vst(B->rd[i], lkv_cpg_out(vld(s), vld(th[l]), vld(cl), vld(th[rr]), vld(cr)));
    }
  }
  /* (the arrays through restrict locals: disjoint) */
  const int* restrict kind = m->jnt_kind, * restrict motor = m->jnt_motor;
  const double* restrict kps = m->jnt_kp, * restrict kds = m->jnt_kd;
  const double* restrict kes = m->jnt_ke, * restrict des = m->jnt_de;
  const double(*restrict rds)[W] = (const double(*)[W])B->rd;
  lhLaneBody* restrict bd = B->body;
  const int sat = m->saturate;
  for (int j = 1; j <= n; j++) {
    const double* r = q[qr + j - 1];
    const double* rdot = q[qrd + j - 1];
    if (kind[j] == LH_JOINT_MOTOR) {
      const double kp = kps[j], kd = kds[j];
      const double* rd = rds[motor[j]];
      vst(bd[j].tau, lkv_pd(kp, kd, vld(rd), vld(r), vld(rdot)));
      if (sat) LANES bd[j].tau[w] = lh_servo_torque(m, bd[j].tau[w], rdot[w], &B->nsat[w]);
    } else {
      const double ke = kes[j], de = des[j];
      vst(bd[j].tau, lkv_spring(ke, de, vld(r), vld(rdot)));
    }
  }
}

/* One pass over the bodies (kinematics_planar, lh_hydro, the start of the recursion, fused:
 * each body's quantities stay in registers from one stage to the next), on the formulas of
 * src/dynamics/planar_lanes.h: eta_j (2), zeta_j (5), the Kirchhoff bias beta_j (7, 12), the
 * resistive forces (16) and beta*_j = beta_j - F_res (the lateral force has no x entry, the axial
 * one no y or z: neither code subtracts those zeros); then the caudal force (15) and beta*_n -=
 * F_caudal. eta as (V_x, V_y, Omega_z). */
LH_INLINE void kinematics_hydro(const lhModel* m, lhBatch* B, double (*q)[W], const int obs,
                                const int ng) {
  const int n = m->njnt, qr = LH_Q_R, qrd = lh_q_rdot(m);
  const int resistive = (m->hydro & LH_HYDRO_RESISTIVE) != 0;
  const lhv zero = {0};
  /* the lane arrays and the model's records through restrict locals (disjoint) */
  lhLaneBody* restrict bd = B->body;
  const lhPlanarBody* restrict pbs = m->planar_body;
  const int* restrict segs = m->body_segment;
  lhv e0 = vld(q[3]), e1 = vld(q[4]), e2 = vld(q[5]);
  for (int j = 0; j <= n; j++) {
    const lhPlanarBody* pb = &pbs[j];
    lhLaneBody* L = &bd[j];
    if (j > 0) {
      double sn[W], cn[W];
      vsincos(q[qr + j - 1], sn, cn);
      const lhv c = vld(cn), s = vld(sn);
      vst(L->cs[0], c);
      vst(L->cs[1], s);
      lhv z0, z1;
      lkv_twist(c, s, pb->d, vld(q[qrd + j - 1]), &e0, &e1, &e2, &z0, &z1);
      vst(L->zeta[0], z0);
      vst(L->zeta[1], z1);
    }
    if (obs) { /* (what only observe() reads is stored only for it) */
      vst(L->eta[0], e0);
      vst(L->eta[1], e1);
      vst(L->eta[2], e2);
    }
    lhv b0, b1, b2;
    lkv_kirchhoff(pb->M00, pb->M11, pb->M15, e0, e1, e2, &b0, &b1, &b2);
    /* lh_hydro's resistive forces (0 off the segments) */
    lhv fax = zero, fn = zero, cz = zero;
    if (resistive && segs[j]) {
      const double l = pb->l, C2 = pb->C2;
      fax = lkv_drag_axial(pb->C1, l, e0);
      if (m->quadrature == LH_QUAD_EXACT) {
        LANES {
          double I0, I1;
          lh_absq_moments(e1[w], e2[w], l, &I0, &I1);
          fn[w] = -0.5 * C2 * I0;
          cz[w] = -0.5 * C2 * I1;
        }
      } else {
        /* (the nodes l x_k and weights l w_k kept per body: l = 1) */
        lkv_drag_lateral(e1, e2, vsplat(1.0), vsplat(C2), L->gX, L->gW, ng, 0, &fn, &cz);
      }
    }
    if (obs) {
      vst(L->Fax, fax);
      vst(L->Flat[0], fn);
      vst(L->Flat[1], cz);
    }
    vst(L->bs[0], b0 - fax);
    vst(L->bs[1], b1 - fn);
    vst(L->bs[2], b2 - cz);
  }
  /* (e0, e1, e2 are the tail's eta_n here) */
  lhv c0 = zero, c1 = zero, c2 = zero;
  if ((m->hydro & LH_HYDRO_CAUDAL) && m->body_segment[n])
    lkv_caudal(m->body_length[n], m->seg_ma[n], e0, e1, e2, &c0, &c1, &c2);
  vst(B->Fc[0], c0);
  vst(B->Fc[1], c1);
  vst(B->Fc[2], c2);
  vst(bd[n].bs[0], vld(bd[n].bs[0]) - c0);
  vst(bd[n].bs[1], vld(bd[n].bs[1]) - c1);
  vst(bd[n].bs[2], vld(bd[n].bs[2]) - c2);
}

/* lh_forward for every lane: qdot at (t, q). */
LH_INLINE void forward(const lhModel* m, lhBatch* B, const double* t, double (*q)[W],
                       double (*qdot)[W], const int obs) {
  const int n = m->njnt, qr = LH_Q_R, qrd = lh_q_rdot(m);
  control(m, B, t, q, qdot);
  if (m->ngauss == 6) /* the paper's number of Gauss points (the default): an unrolled loop */
    kinematics_hydro(m, B, q, obs, 6);
  else
    kinematics_hydro(m, B, q, obs, m->ngauss);
  lkv_recursion(m, B, NULL, NULL, 0, obs); /* backward (4.2), head (20), forward (4.3) */
  double sy[W], cy[W];
  vsincos(q[2], sy, cy);
  LANES {
    double c = cy[w], s = sy[w];
    qdot[0][w] = c * q[3][w] - s * q[4][w];
    qdot[1][w] = s * q[3][w] + c * q[4][w];
    qdot[2][w] = q[5][w];
    qdot[3][w] = B->body[0].ed[0][w];
    qdot[4][w] = B->body[0].ed[1][w];
    qdot[5][w] = B->body[0].ed[2][w];
  }
  {
    double(*restrict qd)[W] = qdot; /* (disjoint from q and the lanes' arrays) */
    const double(*restrict qq)[W] = (const double(*)[W])q;
    const lhLaneBody* restrict bd = B->body;
    for (int j = 1; j <= n; j++) {
      vst(qd[qr + j - 1], vld(qq[qrd + j - 1]));
      vst(qd[qrd + j - 1], vld(bd[j].rdd));
    }
  }
}

/* lh_observe's thrust split and peak motor torque at the state of the last forward(). */
LH_INLINE void observe(const lhModel* m, lhBatch* B, double (*q)[W]) {
  const int n = m->njnt;
  const lhv zero = {0};
  lhv tr0 = zero, tr1 = zero, tl0 = zero, tl1 = zero, ta0 = zero, ta1 = zero, pd = zero;
  double rc_[W], rs_[W]; /* (cos, sin) of the frame angle, composed as lh_poses does */
  vsincos(q[2], rs_, rc_);
  lhv rc = vld(rc_), rs = vld(rs_);
  for (int j = 0; j <= n; j++) {
    if (j > 0) {
      const lhv ca = rc, sa = rs, cr = vld(B->body[j].cs[0]), sr = vld(B->body[j].cs[1]);
      rc = ca * cr - sa * sr;
      rs = sa * cr + ca * sr;
    }
    if (!m->body_segment[j]) continue;
    const lhLaneBody* L = &B->body[j];
    const lhv e0 = vld(L->eta[0]), e1 = vld(L->eta[1]), e5 = vld(L->eta[2]);
    lhv fx, fy; /* (the formulas of src/dynamics/planar_lanes.h, lh_observe's) */
    lkv_reactive(m->body_Mreact[j], e0, e1, e5, vld(L->ed[0]), vld(L->ed[1]), vld(L->ed[2]), &fx,
                 &fy);
    lkv_thrust_add(rc, rs, fx, fy, &tr0, &tr1);
    const lhv fl1 = vld(L->Flat[0]), fa0 = vld(L->Fax);
    lkv_thrust_add(rc, rs, zero, fl1, &tl0, &tl1); /* (the lateral force's x and the axial one's */
    lkv_thrust_add(rc, rs, fa0, zero, &ta0, &ta1); /* y: lh_observe's +0 entries) */
    pd += lkv_drag_power(fa0, fl1, vld(L->Flat[1]), e0, e1, e5);
  }
  vst(B->thrust[LH_THRUST_REACTIVE][0], tr0);
  vst(B->thrust[LH_THRUST_REACTIVE][1], tr1);
  vst(B->thrust[LH_THRUST_LATERAL][0], tl0);
  vst(B->thrust[LH_THRUST_LATERAL][1], tl1);
  vst(B->thrust[LH_THRUST_AXIAL][0], ta0);
  vst(B->thrust[LH_THRUST_AXIAL][1], ta1);
  {
    lhv X, Y;
    lkv_thrust(rc, rs, vld(B->Fc[0]), vld(B->Fc[1]), &X, &Y);
    vst(B->thrust[LH_THRUST_CAUDAL][0], X);
    vst(B->thrust[LH_THRUST_CAUDAL][1], Y);
  }
  vst(B->p_drag, pd);
  vst(B->p_caudal, lkv_power(vld(B->Fc[0]), vld(B->Fc[1]), vld(B->Fc[2]), vld(B->body[n].eta[0]),
                             vld(B->body[n].eta[1]), vld(B->body[n].eta[2])));
  LANES B->saturated[w] = B->nsat[w];
  const int qrd = lh_q_rdot(m);
  lhv tmax = zero, pm = zero, pp = zero, psp = zero;
  for (int j = 1; j <= n; j++) {
    const lhv tau = vld(B->body[j].tau), pw = tau * vld(q[qrd + j - 1]);
    if (m->jnt_kind[j] == LH_JOINT_MOTOR) {
      const lhv a = vabs(tau);
      const lhvl more = a > tmax, pos = pw > 0;
      tmax = (lhv)(((lhvl)a & more) | ((lhvl)tmax & ~more));
      pm += pw;
      pp = (lhv)(((lhvl)(pp + pw) & pos) | ((lhvl)pp & ~pos));
    } else {
      psp += pw;
    }
  }
  vst(B->tmax, tmax);
  vst(B->p_motor, pm);
  vst(B->p_motor_pos, pp);
  vst(B->p_spring, psp);
}

/* One RK4 step of every lane from (t, q) with k[0] already known (lh_step_k0; the tableau of
 * src/internal.h). */
LH_INLINE void step(const lhModel* m, lhBatch* B, const double* t, double dt) {
  const int nq = B->nqs;
  double(*restrict q)[W] = B->q, (*restrict qs)[W] = B->qs;
  for (int s = 1; s < 4; s++) {
    double ts[W];
    LANES ts[w] = t[w] + lh_rk4_c[s] * dt;
    const double(*restrict kp)[W] = (const double(*)[W])B->k[s - 1];
    for (int i = 0; i < nq; i++) vst(qs[i], lkv_rk4_stage(vld(q[i]), lh_rk4_c[s], dt, vld(kp[i])));
    forward(m, B, ts, qs, B->k[s], 0);
    LANES if (B->singular[w] && B->live[w] && B->status[w] == LH_OK) {
      snprintf(B->lane[w]->msg, sizeof(B->lane[w]->msg),
               "singular articulated inertia at t = %.6g s (RK4 stage %d of the step of %g s)",
               t[w], s + 1, dt);
      B->status[w] = LH_ERR_SINGULAR;
    }
  }
  const double(*restrict k0)[W] = (const double(*)[W])B->k[0];
  const double(*restrict k1)[W] = (const double(*)[W])B->k[1];
  const double(*restrict k2)[W] = (const double(*)[W])B->k[2];
  const double(*restrict k3)[W] = (const double(*)[W])B->k[3];
  for (int i = 0; i < nq; i++)
    vst(qs[i],
        lkv_rk4_update(vld(q[i]), dt, lh_rk4_b, vld(k0[i]), vld(k1[i]), vld(k2[i]), vld(k3[i])));
}

/* forward() at the lanes' current states, into k[0], and the observables. */
LH_INLINE void evaluate(const lhModel* m, lhBatch* B, const double* t) {
  forward(m, B, t, B->q, B->k[0], 1);
  observe(m, B, B->q);
}

/* The fast half of lh_state_check for every lane: 1 where every entry of the new state is finite
 * and within the bound of its block (lh_state_bound, as lh_state_check). */
LH_INLINE void bounds_check(const lhModel* m, const lhBatch* B, int inside[W]) {
  int edge[6];
  lh_state_blocks(m, B->nqs, edge);
  lhvl in = (lhvl){0} == 0;
  for (int b = 0; b < 5; b++)
    for (int k = edge[b]; k < edge[b + 1]; k++) in &= vabs(vld(B->qs[k])) <= lh_state_bound[b];
  LANES inside[w] = in[w] != 0;
}

/* The kernels compiled once per instruction set and picked at run time (batch_kernels), never
 * by -march=native: AVX-512 F + VL (the same 256-bit lanes with 32 vector registers instead of 16,
 * so that the recursion's values stay in registers), AVX2, and the x86-64 baseline. All three run
 * the same IEEE operations, so they give the same bits. (Not GCC's x86-64-v4 clone: it brings FMA,
 * and GCC's vectoriser then fuses some products and sums into fused multiply-adds even under
 * -ffp-contract=off; tests/test_no_fma.sh checks the library for them.) */
typedef struct {
  void (*step)(const lhModel*, lhBatch*, const double*, double);
  void (*evaluate)(const lhModel*, lhBatch*, const double*);
  void (*bounds_check)(const lhModel*, const lhBatch*, int*);
} lhBatchKernels;

#define LH_BATCH_KERNELS(isa, attr)                                                                \
  attr static void step_##isa(const lhModel* m, lhBatch* B, const double* t, double dt) {          \
    step(m, B, t, dt);                                                                             \
  }                                                                                                \
  attr static void evaluate_##isa(const lhModel* m, lhBatch* B, const double* t) {                 \
    evaluate(m, B, t);                                                                             \
  }                                                                                                \
  attr static void bounds_check_##isa(const lhModel* m, const lhBatch* B, int* inside) {           \
    bounds_check(m, B, inside);                                                                    \
  }                                                                                                \
  static const lhBatchKernels kernels_##isa = {step_##isa, evaluate_##isa, bounds_check_##isa};

LH_BATCH_KERNELS(base, )
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(LH_NO_CLONES)
LH_BATCH_KERNELS(avx2, __attribute__((target("avx2"))))
LH_BATCH_KERNELS(avx512, __attribute__((target("avx512f,avx512vl,prefer-vector-width=256"))))
#endif

static const lhBatchKernels* batch_kernels(void) {
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(LH_NO_CLONES)
  __builtin_cpu_init(); /* (idempotent; the processor's features, with the OS's support for them) */
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl"))
    return &kernels_avx512;
  if (__builtin_cpu_supports("avx2")) return &kernels_avx2;
#endif
  return &kernels_base;
}

/* ---- runs ------------------------------------------------------------------------------------ */

/* Take lane w out of the run with status st (its result is kept as it stands). */
static void retire(lhBatch* B, int w, int st) {
  if (!B->live[w]) return;
  B->live[w] = 0;
  if (st) B->status[w] = st;
}

/* The observables of lane w in an lhObs (only what lh_metrics_update reads). */
static void lane_obs(const lhBatch* B, int w, lhObs* o) {
  memset(o, 0, sizeof(*o));
  for (int c = 0; c < 4; c++) {
    o->thrust[c][0] = B->thrust[c][0][w];
    o->thrust[c][1] = B->thrust[c][1][w];
  }
  o->max_motor_torque = B->tmax[w];
  o->p_motor = B->p_motor[w];
  o->p_motor_positive = B->p_motor_pos[w];
  o->p_spring = B->p_spring[w];
  o->p_drag = B->p_drag[w];
  o->p_caudal = B->p_caudal[w];
  o->saturated = B->saturated[w];
  o->immersed_fraction = 1; /* the planar lanes: no surface, no ground */
}

static void lane_sync(lhBatch* B, int w, double t) {
  lhData* d = B->lane[w];
  d->time = t;
  for (int i = 0; i < B->nq; i++) d->q[i] = B->q[i][w];
}

int lh_batch_supported(const lhModel* m, const lhRunOpts* o) {
  return m && m->finalized && m->nact == 3 && !m->dim3 && o && o->integrator == LH_INT_RK4 &&
         !o->on_sample && !o->on_period && o->servo == LH_SERVO_PD;
}

lhBatch* lh_batch_new(void) {
  return (lhBatch*)calloc(1, sizeof(lhBatch));
}

static void batch_release(lhBatch* B) {
  free(B->block);
  B->block = NULL;
  LANES {
    lh_data_free(B->lane[w]);
    B->lane[w] = NULL;
  }
  B->nbody_cap = B->nmotor_cap = B->nq_cap = 0;
}

void lh_batch_free(lhBatch* B) {
  if (!B) return;
  batch_release(B);
  free(B);
}

static size_t pad64(size_t n) {
  return (n + 63) & ~(size_t)63;
}

/* The lane arrays of lhBatch and their counts (Bn: bodies, M1: motors + 1, Q: state entries). */
/* clang-format off */
#define LH_LANE_ARRAYS(X) \
  X(law_cs, M1) X(q, Q) X(qs, Q) X(k[0], Q) \
  X(k[1], Q) X(k[2], Q) X(k[3], Q) X(rd, M1) \
  X(body, Bn)
/* clang-format on */

int lh_batch_reserve(lhBatch* B, const lhModel* m) {
  if (!B || !m || !m->finalized) return LH_ERR_ARG;
  const int nq = 13 + 2 * m->njnt + 6 * m->nmotor; /* as lh_data_new's */
  if (B->block && m->nbody <= B->nbody_cap && m->nmotor <= B->nmotor_cap && nq <= B->nq_cap)
    return LH_OK;
  const size_t Bn = (size_t)m->nbody, M1 = (size_t)m->nmotor + 1, Q = (size_t)nq;
  lhBatch b; /* the pointers, laid out on a probe first for the size */
  memset(&b, 0, sizeof(b));
  char* base = NULL;
  size_t at = 0;
#define LH_LANE(f, n)                                                                              \
  if (base) b.f = (void*)(base + at);                                                              \
  at += pad64((n) * sizeof(*b.f));
  LH_LANE_ARRAYS(LH_LANE)
  base = calloc(1, at);
  lhData* lane[W];
  int ok = base != NULL;
  LANES ok &= (lane[w] = lh_data_new(m)) != NULL;
  if (!ok) {
    free(base);
    LANES lh_data_free(lane[w]);
    return LH_ERR_NOMEM;
  }
  at = 0;
  LH_LANE_ARRAYS(LH_LANE)
#undef LH_LANE
  batch_release(B);
  B->block = base;
#define LH_MOVE(f, n) B->f = b.f;
  LH_LANE_ARRAYS(LH_MOVE)
#undef LH_MOVE
  LANES B->lane[w] = lane[w];
  B->nbody_cap = m->nbody;
  B->nmotor_cap = m->nmotor;
  B->nq_cap = nq;
  return LH_OK;
}

/* The Gauss nodes and weights of each body scaled by its length, l_j x_k and l_j w_k (the lanes'
 * lateral drag, planar_lanes.h's lkv_drag_lateral with l = 1). */
static void lanes_gauss(const lhModel* m, lhBatch* B) {
  for (int j = 0; j <= m->njnt; j++)
    for (int k = 0; k < m->ngauss; k++) {
      B->body[j].gX[k] = m->body_length[j] * m->gauss_x[k];
      B->body[j].gW[k] = m->body_length[j] * m->gauss_w[k];
    }
}

/* The new states after a step: the live lanes take the step's, the others keep a valid state to
 * carry along. (The lanes' flags and arrays in locals: the copy is then vectorised.) */
static void lanes_advance(lhBatch* B, int nqs) {
  int live[W];
  LANES live[w] = B->live[w];
  double(*restrict qd)[W] = B->q;
  const double(*restrict qn)[W] = (const double(*)[W])B->qs;
  for (int k = 0; k < nqs; k++) LANES if (live[w]) qd[k][w] = qn[k][w];
}

int lh_run_batch(const lhModel* m, lhBatch* B, const lhGait* gaits, int nl, const lhRunOpts* o,
                 lhExpResult* res) {
  if (!lh_batch_supported(m, o) || !B || !gaits || nl < 1 || nl > W || !res) return LH_ERR_ARG;
  for (int i = 1; i < nl; i++)
    if (gaits[i].cpg != gaits[0].cpg) return LH_ERR_ARG;
  if (lh_batch_reserve(B, m))
    return LH_ERR_NOMEM; /* the lanes sized to m (a no-op once they are) */
  const int nq = lh_state_size(m);
  B->nq = nq;
  B->cpg = gaits[0].cpg;
  B->nqs = B->cpg ? nq : lh_q_cpg(m); /* what a step changes (lh_step_k0) */
  const int nqs = B->nqs;
  lanes_gauss(m, B);
  /* the lanes past nl run a copy of the first gait and are never read */
  LANES {
    const lhGait* g = &gaits[w < nl ? w : 0];
    lhData* d = B->lane[w];
    B->freq[w] = g->freq, B->amp[w] = g->amp, B->waves[w] = g->waves, B->turn[w] = g->turn;
    B->ramp[w] = g->ramp, B->cpg_w[w] = g->cpg_w, B->cpg_a[w] = g->cpg_a;
    {
      double(*cs)[2] = d->law_cs; /* (the lane's; lh_data_reset clears it below) */
      lh_law_phases(m->nmotor, g->waves, cs);
      for (int i = 1; i <= m->nmotor; i++)
        B->law_cs[i][0][w] = cs[i][0], B->law_cs[i][1][w] = cs[i][1];
    }
    B->status[w] = LH_OK;
    B->live[w] = w < nl;
    B->steps[w] = 0;
    B->singular[w] = 0;
    if (w < nl) memset(&res[w], 0, sizeof(res[w]));
    lh_period_stat_none(&B->last[w]);
    /* lh_run's checks and reset, per lane (the reset fills the CPG's start) */
    int st = LH_OK;
    if (!(o->dt > 0) || !(o->duration > 0) || o->dt > o->duration || !isfinite(o->duration)) {
      snprintf(d->msg, sizeof(d->msg), "run: need 0 < dt <= duration (dt = %g s, duration = %g s)",
               o->dt, o->duration);
      st = LH_ERR_ARG;
    }
    if (!st) st = lh_run_check(m, g, o->dt, d->msg, sizeof(d->msg));
    if (!st) st = lh_data_reset(m, d, g);
    if (st) {
      B->status[w] = st;
      B->live[w] = 0;
      if (w < nl) lh_run(m, d, g, o, &res[w].res); /* lh_run's own refusal: the same result */
      lh_data_reset(m, d, NULL);                   /* a valid state to carry along */
    }
    for (int i = 0; i < nq; i++) B->q[i][w] = d->q[i];
    d->time = 0;
    lh_metrics_init(&B->mt[w], m, d);
  }
  if (!B->cpg) /* the law's CPG derivatives are 0 (control() leaves them alone) */
    for (int s = 0; s < 4; s++)
      for (int k = 0; k < 6 * m->nmotor; k++) LANES B->k[s][lh_q_cpg(m) + k][w] = 0;
  const lhBatchKernels* K = batch_kernels();
  const long nsteps = (long)floor(o->duration / o->dt + 1e-9);
  double t[W];
  LANES t[w] = 0;
  K->evaluate(m, B, t);
  LANES if (B->singular[w] && B->live[w]) retire(B, w, LH_ERR_SINGULAR); /* msg as lh_run's */
  int nlive = 0;
  LANES nlive += B->live[w];
  for (long i = 0; nlive > 0 && i < nsteps; i++) {
    LANES B->singular[w] = 0;
    K->step(m, B, t, o->dt);
    int inside[W];
    K->bounds_check(m, B, inside);
    nlive = 0;
    LANES {
      if (!B->live[w]) continue;
      if (B->status[w]) { /* singular in a stage */
        retire(B, w, B->status[w]);
        continue;
      }
      if (!inside[w]) { /* lh_state_check names what blew up (and confirms it) */
        double* qn = B->lane[w]->work->rk_tmp; /* the lane's scratch */
        for (int k = 0; k < nqs; k++) qn[k] = B->qs[k][w];
        if (lh_state_check(m, &B->lane[w]->gait, qn, nqs, t[w] + o->dt, o->dt, B->lane[w]->msg,
                           sizeof(B->lane[w]->msg))) {
          retire(B, w, LH_ERR_DIVERGED);
          continue;
        }
      }
      B->steps[w]++;
      nlive++;
    }
    lanes_advance(B, nqs);
    LANES t[w] = (double)(i + 1) * o->dt; /* no drift of the clock */
    LANES B->singular[w] = 0;
    K->evaluate(m, B, t);
    nlive = 0;
    LANES {
      if (!B->live[w]) continue;
      lhData* d = B->lane[w];
      d->time = t[w];
      if (B->singular[w]) { /* the observation failed: lh_run stops there, msg untouched */
        retire(B, w, LH_ERR_SINGULAR);
        continue;
      }
      for (int k = 0; k < 6; k++) d->q[k] = B->q[k][w];
      lhObs ob;
      lane_obs(B, w, &ob);
      if (lh_metrics_update(&B->mt[w], d, &ob, o->dt)) B->last[w] = B->mt[w].last;
      if (o->stop_distance > 0 &&
          hypot(d->q[0] - B->mt[w].p0[0], d->q[1] - B->mt[w].p0[1]) >= o->stop_distance) {
        retire(B, w, LH_OK);
        continue;
      }
      nlive++;
    }
  }
  /* the results, as lh_run_experiment gives them */
  for (int w = 0; w < nl; w++) {
    if (B->status[w] != LH_ERR_ARG) { /* (refused before the start: lh_run filled it above) */
      lhData* d = B->lane[w];
      lane_sync(B, w, d->time);
      lh_metrics_result(&B->mt[w], d, &res[w].res);
      res[w].res.status = B->status[w];
      res[w].res.rhs_evals = 1 + 4 * B->steps[w];
      res[w].res.steps = B->steps[w];
      res[w].res.rejected = 0;
    }
    res[w].last = B->last[w];
    lh_exp_finish(m, &gaits[w], &res[w]);
  }
  return LH_OK;
}

const lhData* lh_batch_lane(const lhBatch* B, int w) {
  return B && w >= 0 && w < W ? B->lane[w] : NULL;
}

/* ---- a caller's robots in lockstep (lh_batchsim_step, src/parallel/batch_step.c) ----------- */

int lh_batch_step_lanes(const lhModel* m, lhBatch* B, lhData* const* d, int nl, double dt,
                        long nsteps, int* status) {
  if (nl < 1 || nl > W || lh_batch_reserve(B, m)) return LH_ERR_NOMEM;
  const int nq = lh_state_size(m), n = m->njnt, M = m->nmotor;
  B->nq = nq;
  B->cpg = d[0]->gait.cpg;
  B->nqs = B->cpg ? nq : lh_q_cpg(m); /* what a step changes (lh_step_k0) */
  const int nqs = B->nqs;
  lanes_gauss(m, B);
  double t[W];
  LANES { /* the lanes past nl run a copy of the first robot and are never read */
    const lhData* s = d[w < nl ? w : 0];
    const lhGait* g = &s->gait;
    B->freq[w] = g->freq, B->amp[w] = g->amp, B->waves[w] = g->waves, B->turn[w] = g->turn;
    B->ramp[w] = g->ramp, B->cpg_w[w] = g->cpg_w, B->cpg_a[w] = g->cpg_a;
    double(*cs)[2] = B->lane[w]->law_cs; /* (the lane's own scratch) */
    lh_law_phases(M, g->waves, cs);
    for (int i = 1; i <= M; i++) B->law_cs[i][0][w] = cs[i][0], B->law_cs[i][1][w] = cs[i][1];
    for (int i = 0; i < nq; i++) B->q[i][w] = s->q[i];
    t[w] = s->time;
    B->status[w] = LH_OK;
    B->live[w] = w < nl;
    B->singular[w] = 0;
  }
  if (!B->cpg) /* the law's CPG derivatives are 0 (control() leaves them alone) */
    for (int s = 0; s < 4; s++)
      for (int k = 0; k < 6 * M; k++) LANES B->k[s][lh_q_cpg(m) + k][w] = 0;
  const lhBatchKernels* K = batch_kernels();
  int nlive = nl;
  for (long i = 0; nlive > 0 && i < nsteps; i++) {
    LANES B->singular[w] = 0;
    K->evaluate(m, B, t); /* lh_step's first stage, at (t, q) */
    LANES if (B->singular[w] && B->live[w]) {
      snprintf(d[w]->msg, sizeof(d[w]->msg),
               "singular articulated inertia at t = %.6g s (RK4 stage %d of the step of %g s)",
               t[w], 1, dt);
      retire(B, w, LH_ERR_SINGULAR);
    }
    K->step(m, B, t, dt);
    int inside[W];
    K->bounds_check(m, B, inside);
    nlive = 0;
    LANES {
      if (!B->live[w]) continue;
      if (B->status[w]) { /* singular in a stage (step() wrote the lane's message) */
        memcpy(d[w]->msg, B->lane[w]->msg, sizeof(d[w]->msg));
        retire(B, w, B->status[w]);
        continue;
      }
      if (!inside[w]) { /* lh_state_check names what blew up (and confirms it) */
        double* qn = B->lane[w]->work->rk_tmp; /* the lane's scratch */
        for (int k = 0; k < nqs; k++) qn[k] = B->qs[k][w];
        if (lh_state_check(m, &d[w]->gait, qn, nqs, t[w] + dt, dt, d[w]->msg, sizeof(d[w]->msg))) {
          retire(B, w, LH_ERR_DIVERGED);
          continue;
        }
      }
      nlive++;
    }
    lanes_advance(B, nqs);
    LANES if (B->live[w]) t[w] = t[w] + dt; /* (lh_step_k0's clock) */
  }
  /* the state, and the last stage's outputs as lh_step leaves them */
  for (int w = 0; w < nl; w++) {
    lhData* s = d[w];
    s->time = t[w];
    for (int i = 0; i < nq; i++) s->q[i] = B->q[i][w];
    for (int j = 1; j <= n; j++) s->tau[j] = B->body[j].tau[w];
    for (int i = 1; i <= M; i++) s->rd[i] = B->rd[i][w];
    s->saturated = B->nsat[w];
    status[w] = B->status[w];
  }
  return LH_OK;
}
