/* SPDX-License-Identifier: MIT */
/* Batched runs: LH_BATCH_WIDTH robots of one planar model, each with its own gait, advanced in
 * lockstep in a structure-of-arrays layout (every quantity q[k][w], lane w innermost) so that the
 * compiler vectorises the lanes. Each lane performs exactly the operations of the scalar pipeline
 * (lh_forward: control, kinematics_planar, lh_hydro, recursion_planar; RK4; lh_observe's thrust
 * and peak torque; the run metrics), in the same order and without contraction
 * (-ffp-contract=off), and calls the same libm functions per lane, so every lane's result is
 * bitwise the scalar run's (tests/test_batch.c checks whole sweeps). The ISA is chosen at run
 * time (batch_kernels: AVX-512, AVX2 or the baseline), never by -march=native.
 *
 * The equations and their numbers are those of src/dynamics/control.c, src/dynamics/dynamics.c,
 * src/dynamics/hydro.c and src/run/observe.c; this file only re-lays them out over lanes. */
#include "internal.h"
#include "lighthill/experiments.h"
#include "dynamics/spatial.h"
#include "dynamics/trig.h"
#include "dynamics/simd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W LH_VW
#define LANES for (int w = 0; w < W; w++)

/* Row-major 6x6 indices of the in-plane entries. */
enum { P00 = 0, P01 = 1, P05 = 5, P10 = 6, P11 = 7, P15 = 11, P50 = 30, P51 = 31, P55 = 35 };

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
  /* outputs of the last evaluation (the in-plane entries of lhData's) */
  double (*rd)[W], (*tau)[W], (*cs)[2][W];
  double (*eta)[3][W], (*zeta)[2][W];
  double (*gX)[LH_MAXGAUSS], (*gW)[LH_MAXGAUSS]; /* l_j x_k, l_j w_k */
  double (*Fax)[W], (*Flat)[2][W], Fc[3][W];
  double (*bs)[3][W], (*fw)[4][W];
  double (*ed)[3][W], (*rdd)[W];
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

/* ---- the pipeline at (t, q) for every lane (lh_forward) -------------------------------------- */

/* Smooth start (docs/conventions.md, Fluid density and the smooth start), as control.c's. */
LH_INLINE double ramp_factor(double ramp, double t) {
  if (ramp <= 0 || t >= ramp) return 1.0;
  if (t <= 0) return 0.0;
  return 0.5 * (1 - lh_cos(M_PI * t / ramp));
}

/* lh_control: set points (21) or the CPG (23), then PD (22) and the springs. */
LH_INLINE void control(const lhModel* m, lhBatch* B, const double* t, double (*q)[W],
                       double (*qdot)[W]) {
  const int n = m->njnt, M = m->nmotor, qr = LH_Q_R, qrd = lh_q_rdot(m), qc = lh_q_cpg(m);
  double s[W];
  LANES s[w] = ramp_factor(B->ramp[w], t[w]);
  LANES B->nsat[w] = 0;
  if (!B->cpg) {
    double arg[W], s0[W], c0[W];
    vst(arg, 2 * M_PI * (vld(B->freq) * vld(t)));
    vsincos(arg, s0, c0);
    const lhv S0 = vld(s0), C0 = vld(c0);
    for (int i = 1; i <= M; i++)
      vst(B->rd[i], vld(s) * vld(B->amp) *
                        ((C0 * vld(B->law_cs[i][0]) + S0 * vld(B->law_cs[i][1])) + vld(B->turn)));
    /* (the CPG's derivatives qdot[qc .. qc + 6 M) stay 0: lh_run_batch clears them once) */
    (void)qc;
  } else {
    double(*phi)[W] = q + qc;
    double(*th)[W] = phi + 2 * M;
    double(*thd)[W] = th + 2 * M;
    for (int o = 0; o < 2 * M; o++) {
      const int i = o / 2, side = o % 2;
      const int p = 2 * i + (1 - side);
      double a0[W], a1[W], a2[W], s0[W], s1[W], s2[W], cdummy[W];
      LANES {
        const double lag = M > 0 ? 2 * M_PI * B->waves[w] / M : 0;
        a0[w] = phi[p][w] - phi[o][w] - M_PI;
        a1[w] = i > 0 ? phi[o - 2][w] - phi[o][w] - lag : 0;
        a2[w] = i < M - 1 ? phi[o + 2][w] - phi[o][w] + lag : 0;
      }
      vsincos(a0, s0, cdummy);
      vsincos(a1, s1, cdummy);
      vsincos(a2, s2, cdummy);
      LANES {
        const double Dl = B->amp[w] * (1 + B->turn[w]) / 2, Dr = B->amp[w] * (1 - B->turn[w]) / 2;
        double dphi = 2 * M_PI * B->freq[w];
        dphi += th[p][w] * B->cpg_w[w] * s0[w];
        if (i > 0) dphi += th[o - 2][w] * B->cpg_w[w] * s1[w];
        if (i < M - 1) dphi += th[o + 2][w] * B->cpg_w[w] * s2[w];
        double D = side ? Dr : Dl;
        qdot[qc + o][w] = dphi;
        qdot[qc + 2 * M + o][w] = thd[o][w];
        qdot[qc + 4 * M + o][w] = B->cpg_a[w] * (B->cpg_a[w] / 4 * (D - th[o][w]) - thd[o][w]);
      }
    }
    for (int i = 1; i <= M; i++) {
      const int l = 2 * (i - 1), rr = l + 1;
      double sl[W], cl[W], sr[W], cr[W];
      vsincos(phi[l], sl, cl);
      vsincos(phi[rr], sr, cr);
      LANES {
        double xl = th[l][w] * (1 + cl[w]), xr = th[rr][w] * (1 + cr[w]);
        B->rd[i][w] = s[w] * (xl - xr);
      }
    }
  }
  for (int j = 1; j <= n; j++) {
    const double* r = q[qr + j - 1];
    const double* rdot = q[qrd + j - 1];
    if (m->jnt_kind[j] == LH_JOINT_MOTOR) {
      const double kp = m->jnt_kp[j], kd = m->jnt_kd[j];
      const double* rd = B->rd[m->jnt_motor[j]];
      vst(B->tau[j], kp * (vld(rd) - vld(r)) - kd * vld(rdot));
      if (m->saturate) LANES B->tau[j][w] = lh_servo_torque(m, B->tau[j][w], rdot[w], &B->nsat[w]);
    } else {
      const double ke = m->jnt_ke[j], de = m->jnt_de[j];
      vst(B->tau[j], -ke * vld(r) - de * vld(rdot));
    }
  }
}

/* One pass over the bodies (kinematics_planar, lh_hydro, the start of recursion_planar, fused:
 * each body's quantities stay in registers from one stage to the next):
 * eta_j (2), zeta_j (5), the Kirchhoff bias beta_j (7, 12) (kirchhoff_planar), the resistive
 * forces (16) and beta*_j = beta_j - F_res (the lateral force has no x entry, the axial one no y
 * or z: neither code subtracts those zeros); then the caudal force (15) and beta*_n -= F_caudal.
 * eta as (V_x, V_y, Omega_z). */
LH_INLINE void kinematics_hydro(const lhModel* m, lhBatch* B, double (*q)[W], const int obs,
                                const int ng) {
  const int n = m->njnt, qr = LH_Q_R, qrd = lh_q_rdot(m);
  const int resistive = (m->hydro & LH_HYDRO_RESISTIVE) != 0;
  const lhv zero = {0};
  lhv e0 = vld(q[3]), e1 = vld(q[4]), e2 = vld(q[5]);
  for (int j = 0; j <= n; j++) {
    if (j > 0) {
      const double dj = m->jnt_offset[j];
      double sn[W], cn[W];
      vsincos(q[qr + j - 1], sn, cn);
      const lhv c = vld(cn), s = vld(sn), rd = vld(q[qrd + j - 1]);
      vst(B->cs[j][0], c);
      vst(B->cs[j][1], s);
      lhv n0 = (c * e0 + s * e1) + (s * dj) * e2;
      lhv n1 = (c * e1 - s * e0) + (c * dj) * e2;
      lhv n2 = e2 + rd;
      e0 = n0, e1 = n1, e2 = n2;
      vst(B->zeta[j][0], e1 * rd);
      vst(B->zeta[j][1], -e0 * rd);
    }
    if (obs) { /* (what only observe() reads is stored only for it) */
      vst(B->eta[j][0], e0);
      vst(B->eta[j][1], e1);
      vst(B->eta[j][2], e2);
    }
    /* Kirchhoff bias */
    const double* M = m->body_Mtot[j];
    const lhv px = M[P00] * e0; /* (M_01 = M_05 = 0: kirchhoff_planar) */
    const lhv py = M[P11] * e1 + M[P15] * e2;
    const lhv b0 = -e2 * py, b1 = e2 * px, b2 = e0 * py - e1 * px;
    /* lh_hydro's resistive forces (0 off the segments) */
    lhv fax = zero, fn = zero, cz = zero;
    if (resistive && m->body_segment[j]) {
      const double l = m->body_length[j], C1 = m->seg_C1[j], C2 = m->seg_C2[j];
      fax = -0.5 * C1 * vabs(e0) * e0 * l;
      if (m->quadrature == LH_QUAD_EXACT) {
        LANES {
          double I0, I1;
          lh_absq_moments(e1[w], e2[w], l, &I0, &I1);
          fn[w] = -0.5 * C2 * I0;
          cz[w] = -0.5 * C2 * I1;
        }
      } else {
        const double *gX = B->gX[j], *gW = B->gW[j]; /* l x_k, l w_k */
        for (int k = 0; k < ng; k++) {
          const double X = gX[k], wk = gW[k];
          lhv VY = e1 + e2 * X;
          lhv f = -0.5 * C2 * vabs(VY) * VY * wk;
          fn += f;
          cz += X * f;
        }
      }
    }
    if (obs) {
      vst(B->Fax[j], fax);
      vst(B->Flat[j][0], fn);
      vst(B->Flat[j][1], cz);
    }
    vst(B->bs[j][0], b0 - fax);
    vst(B->bs[j][1], b1 - fn);
    vst(B->bs[j][2], b2 - cz);
  }
  /* (e0, e1, e2 are the tail's eta_n here) */
  lhv c0 = zero, c1 = zero, c2 = zero;
  if ((m->hydro & LH_HYDRO_CAUDAL) && m->body_segment[n]) {
    const double l = m->body_length[n], mu = m->seg_ma[n];
    const lhv VX = e0, wv = e1 + e2 * l;
    c0 = -0.5 * mu * wv * wv;
    c1 = mu * VX * wv;
    c2 = l * mu * VX * wv;
  }
  vst(B->Fc[0], c0);
  vst(B->Fc[1], c1);
  vst(B->Fc[2], c2);
  vst(B->bs[n][0], vld(B->bs[n][0]) - c0);
  vst(B->bs[n][1], vld(B->bs[n][1]) - c1);
  vst(B->bs[n][2], vld(B->bs[n][2]) - c2);
}

/* recursion_planar: backward (4.2), head (20), forward (4.3). */
LH_INLINE void recursion(const lhModel* m, lhBatch* B, const int obs) {
  const int n = m->njnt;
  /* M*_j and beta*_j carried in registers from joint to joint, into the head's solve */
  const double* Mn = m->body_Mtot[n];
  lhv p00 = vsplat(Mn[P00]), p01 = vsplat(Mn[P01]), p05 = vsplat(Mn[P05]);
  lhv p11 = vsplat(Mn[P11]), p15 = vsplat(Mn[P15]), p55 = vsplat(Mn[P55]);
  /* (beta*_j starts as kinematics_hydro left it) */
  lhv b0 = vld(B->bs[n][0]), b1 = vld(B->bs[n][1]), b2 = vld(B->bs[n][2]);
  lhvl bad = {0};
  for (int j = n; j >= 1; j--) {
    const double dj = m->jnt_offset[j];
    const double* M = m->body_Mtot[j - 1];
    const lhv H = p55;
    bad |= vbad_pivot(H);
    /* recursion_planar's regrouped algebra, operation for operation */
    const lhv wH = 1.0 / H;
    const lhv c = vld(B->cs[j][0]), s = vld(B->cs[j][1]);
    const lhv z0 = vld(B->zeta[j][0]), z1 = vld(B->zeta[j][1]);
    const lhv g0 = c * p05 - s * p15, g1 = s * p05 + c * p15;
    const lhv dg1 = dj * g1;
    const lhv cc = c * c, ss = s * s, sc = s * c, sc2 = sc + sc, cms = cc - ss;
    const lhv R00 = (cc * p00 - sc2 * p01) + ss * p11;
    const lhv R11 = (ss * p00 + sc2 * p01) + cc * p11;
    const lhv R01 = sc * (p00 - p11) + cms * p01;
    const lhv tau = vld(B->tau[j]);
    const lhv t = ((tau - (p05 * z0 + p15 * z1)) - b2) * wH;
    const lhv v0 = (p00 * z0 + p01 * z1) + b0;
    const lhv v1 = (p01 * z0 + p11 * z1) + b1;
    const lhv Fx = c * v0 - s * v1, Fy = s * v0 + c * v1;
    b0 = vld(B->bs[j - 1][0]) + (Fx + g0 * t);
    b1 = vld(B->bs[j - 1][1]) + (Fy + g1 * t);
    b2 = (vld(B->bs[j - 1][2]) + tau) + (dj * Fy + dg1 * t);
    p00 = (M[P00] + R00) - (g0 * g0) * wH;
    p01 = R01 - (g0 * g1) * wH;
    p11 = (M[P11] + R11) - (g1 * g1) * wH;
    p05 = dj * R01 - (dg1 * g0) * wH;
    p15 = (M[P15] + dj * R11) - (dg1 * g1) * wH;
    p55 = (M[P55] + (dj * dj) * R11) - (dg1 * dg1) * wH;
    const lhv h1 = g1 * wH;
    vst(B->fw[j][0], t);
    vst(B->fw[j][1], g0 * wH);
    vst(B->fw[j][2], h1);
    vst(B->fw[j][3], dj * h1);
  }
  LANES if (bad[w]) B->singular[w] = 1;
  /* eq. (20) on (V_x, V_y, Omega_z) with M*_0 and beta*_0 as the loop left them: lhu_solve3's
   * Cramer solve (lhu_cramer3, src/dynamics/spatial.h) on the lanes' vectors, operation for
   * operation, with A = [p00 p01 p05; p01 p11 p15; p05 p15 p55] and b = -beta*_0 */
  lhv e0, e1, e2;
  {
    const lhv A0 = p00, A1 = p01, A2 = p05, A3 = p01, A4 = p11, A5 = p15, A6 = p05, A7 = p15;
    const lhv A8 = p55, r0 = -b0, r1 = -b1, r2 = -b2;
    const lhv c00 = A4 * A8 - A5 * A7, c01 = A5 * A6 - A3 * A8, c02 = A3 * A7 - A4 * A6;
    const lhv det = A0 * c00 + A1 * c01 + A2 * c02;
    const lhv c10 = A2 * A7 - A1 * A8, c11 = A0 * A8 - A2 * A6, c12 = A1 * A6 - A0 * A7;
    const lhv c20 = A1 * A5 - A2 * A4, c21 = A2 * A3 - A0 * A5, c22 = A0 * A4 - A1 * A3;
    e0 = (c00 * r0 + c10 * r1 + c20 * r2) / det;
    e1 = (c01 * r0 + c11 * r1 + c21 * r2) / det;
    e2 = (c02 * r0 + c12 * r1 + c22 * r2) / det;
    /* lhu_solve3's refusal: !(|det| > 0) || !isfinite(det) */
    const lhv ad = vabs(det);
    const lhvl ok = (ad > 0) & (ad <= DBL_MAX);
    LANES if (!ok[w]) B->singular[w] = 1;
    vst(B->ed[0][0], e0);
    vst(B->ed[0][1], e1);
    vst(B->ed[0][2], e2);
  }
  for (int j = 1; j <= n; j++) {
    const double dj = m->jnt_offset[j];
    const lhv c = vld(B->cs[j][0]), s = vld(B->cs[j][1]);
    lhv a0 = (c * e0 + s * e1) + ((s * dj) * e2 + vld(B->zeta[j][0]));
    lhv a1 = (c * e1 - s * e0) + ((c * dj) * e2 + vld(B->zeta[j][1]));
    const lhv e2n = (vld(B->fw[j][0]) - (vld(B->fw[j][1]) * e0 + vld(B->fw[j][2]) * e1)) -
                    vld(B->fw[j][3]) * e2;
    vst(B->rdd[j], e2n - e2);
    e0 = a0, e1 = a1, e2 = e2n;
    if (obs) { /* (eta_dot_j: only observe() reads it) */
      vst(B->ed[j][0], e0);
      vst(B->ed[j][1], e1);
      vst(B->ed[j][2], e2);
    }
  }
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
  recursion(m, B, obs);
  double sy[W], cy[W];
  vsincos(q[2], sy, cy);
  LANES {
    double c = cy[w], s = sy[w];
    qdot[0][w] = c * q[3][w] - s * q[4][w];
    qdot[1][w] = s * q[3][w] + c * q[4][w];
    qdot[2][w] = q[5][w];
    qdot[3][w] = B->ed[0][0][w];
    qdot[4][w] = B->ed[0][1][w];
    qdot[5][w] = B->ed[0][2][w];
  }
  for (int j = 1; j <= n; j++) LANES {
      qdot[qr + j - 1][w] = q[qrd + j - 1][w];
      qdot[qrd + j - 1][w] = B->rdd[j][w];
    }
}

/* lh_observe's thrust split and peak motor torque at the state of the last forward(). */
LH_INLINE void observe(const lhModel* m, lhBatch* B, double (*q)[W]) {
  const int n = m->njnt;
  const lhv zero = {0};
  lhv tr0 = zero, tr1 = zero, tl0 = zero, tl1 = zero, ta0 = zero, ta1 = zero;
  double rc_[W], rs_[W]; /* (cos, sin) of the frame angle, composed as lh_poses does */
  vsincos(q[2], rs_, rc_);
  lhv rc = vld(rc_), rs = vld(rs_);
  for (int j = 0; j <= n; j++) {
    if (j > 0) {
      const lhv ca = rc, sa = rs, cr = vld(B->cs[j][0]), sr = vld(B->cs[j][1]);
      rc = ca * cr - sa * sr;
      rs = sa * cr + ca * sr;
    }
    if (!m->body_segment[j]) continue;
    const double* Mr = m->body_Mreact[j];
    /* -(M_react eta_dot + beta_react), as lh_reactive_planar (its "0.0 +" and "- 0.0" too) */
    const lhv e0 = vld(B->eta[j][0]), e1 = vld(B->eta[j][1]), e5 = vld(B->eta[j][2]);
    const lhv d0 = vld(B->ed[j][0]), d1 = vld(B->ed[j][1]), d5 = vld(B->ed[j][2]);
    const lhv Fr0 = ((0.0 + Mr[0] * d0) + Mr[1] * d1) + Mr[5] * d5;
    const lhv Fr1 = ((0.0 + Mr[6] * d0) + Mr[7] * d1) + Mr[11] * d5;
    const lhv ps0 = ((0.0 + Mr[0] * e0) + Mr[1] * e1) + Mr[5] * e5;
    const lhv ps1 = ((0.0 + Mr[6] * e0) + Mr[7] * e1) + Mr[11] * e5;
    const lhv b0 = 0.0 - e5 * ps1, b1 = e5 * ps0 - 0.0;
    const lhv fx = -(Fr0 + b0), fy = -(Fr1 + b1);
    const lhv c = rc, s = rs;
    tr0 += c * fx - s * fy;
    tr1 += s * fx + c * fy;
    const double fl0 = 0, fa1 = 0;
    const lhv fl1 = vld(B->Flat[j][0]), fa0 = vld(B->Fax[j]);
    tl0 += c * fl0 - s * fl1;
    tl1 += s * fl0 + c * fl1;
    ta0 += c * fa0 - s * fa1;
    ta1 += s * fa0 + c * fa1;
  }
  vst(B->thrust[LH_THRUST_REACTIVE][0], tr0);
  vst(B->thrust[LH_THRUST_REACTIVE][1], tr1);
  vst(B->thrust[LH_THRUST_LATERAL][0], tl0);
  vst(B->thrust[LH_THRUST_LATERAL][1], tl1);
  vst(B->thrust[LH_THRUST_AXIAL][0], ta0);
  vst(B->thrust[LH_THRUST_AXIAL][1], ta1);
  {
    const lhv Fc0 = vld(B->Fc[0]), Fc1 = vld(B->Fc[1]);
    vst(B->thrust[LH_THRUST_CAUDAL][0], rc * Fc0 - rs * Fc1);
    vst(B->thrust[LH_THRUST_CAUDAL][1], rs * Fc0 + rc * Fc1);
  }
  /* the powers, as lh_observe sums them (lh_dot6 on the 6-D vectors whose off-plane entries are
   * the scalar path's zeros: each of those three terms is +0 * +0) */
  lhv pd = zero;
  for (int j = 0; j <= n; j++) {
    if (!m->body_segment[j]) continue;
    const lhv F0 = vld(B->Fax[j]) + 0.0, F1 = 0.0 + vld(B->Flat[j][0]),
              F5 = 0.0 + vld(B->Flat[j][1]);
    const double z2 = (0.0 + 0.0) * 0;
    lhv dot = 0.0 + F0 * vld(B->eta[j][0]);
    dot = dot + F1 * vld(B->eta[j][1]);
    dot = dot + z2;
    dot = dot + z2;
    dot = dot + z2;
    dot = dot + F5 * vld(B->eta[j][2]);
    pd += dot;
  }
  vst(B->p_drag, pd);
  {
    const double z2 = 0.0 * 0;
    lhv dot = 0.0 + vld(B->Fc[0]) * vld(B->eta[n][0]);
    dot = dot + vld(B->Fc[1]) * vld(B->eta[n][1]);
    dot = dot + z2;
    dot = dot + z2;
    dot = dot + z2;
    dot = dot + vld(B->Fc[2]) * vld(B->eta[n][2]);
    vst(B->p_caudal, dot);
  }
  LANES B->saturated[w] = B->nsat[w];
  const int qrd = lh_q_rdot(m);
  lhv tmax = zero, pm = zero, pp = zero, psp = zero;
  for (int j = 1; j <= n; j++) {
    const lhv tau = vld(B->tau[j]), pw = tau * vld(q[qrd + j - 1]);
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

static const double rk4_c[4] = {0, 0.5, 0.5, 1};
static const double rk4_b[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};

/* One RK4 step of every lane from (t, q) with k[0] already known (lh_step_k0). */
LH_INLINE void step(const lhModel* m, lhBatch* B, const double* t, double dt) {
  const int nq = B->nqs;
  for (int s = 1; s < 4; s++) {
    double ts[W];
    LANES ts[w] = t[w] + rk4_c[s] * dt;
    for (int i = 0; i < nq; i++) vst(B->qs[i], vld(B->q[i]) + rk4_c[s] * dt * vld(B->k[s - 1][i]));
    forward(m, B, ts, B->qs, B->k[s], 0);
    LANES if (B->singular[w] && B->live[w] && B->status[w] == LH_OK) {
      snprintf(B->lane[w]->msg, sizeof(B->lane[w]->msg),
               "singular articulated inertia at t = %.6g s (RK4 stage %d of the step of %g s)",
               t[w], s + 1, dt);
      B->status[w] = LH_ERR_SINGULAR;
    }
  }
  for (int i = 0; i < nq; i++)
    vst(B->qs[i], vld(B->q[i]) + dt * (rk4_b[0] * vld(B->k[0][i]) + rk4_b[1] * vld(B->k[1][i]) +
                                       rk4_b[2] * vld(B->k[2][i]) + rk4_b[3] * vld(B->k[3][i])));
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
  X(tau, Bn) X(cs, Bn) X(eta, Bn) X(zeta, Bn) \
  X(gX, Bn) X(gW, Bn) X(Fax, Bn) X(Flat, Bn) \
  X(bs, Bn) X(fw, Bn) X(ed, Bn) X(rdd, Bn)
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
  for (int j = 0; j <= m->njnt; j++)
    for (int k = 0; k < m->ngauss; k++) {
      B->gX[j][k] = m->body_length[j] * m->gauss_x[k];
      B->gW[j][k] = m->body_length[j] * m->gauss_w[k];
    }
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
    /* the new states: live lanes advance, the others keep a valid state to carry along */
    for (int k = 0; k < nqs; k++) LANES if (B->live[w]) B->q[k][w] = B->qs[k][w];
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
