/* SPDX-License-Identifier: MIT */
/* Internal stages of the pipeline (not part of the public API). */
#ifndef LH_INTERNAL_H
#define LH_INTERNAL_H
#include "lighthill/lighthill.h"

#include <math.h>

/* The pipeline's scratch, in the allocation of its lhData (lh_data_new, src/run/data.c): every
 * array a step, an observation or a measurement needs beyond lhData's public ones, sized to the
 * model the data was made for (B: nbody_cap entries, Q: nq_cap, M: nmotor_cap), so that nothing
 * allocates in a step and nothing is sized by a compile-time cap. Each array belongs to one
 * function (named), so that no two users of one array are ever live at once. */
typedef struct lhWork {
  /* the planar kernel (src/dynamics/dynamics.c, simd.c) */
  double *sn, *cn;           /* [B] kinematics_planar: every joint's sin, cos */
  double (*Ps)[6], (*bs)[3]; /* [B] recursion_planar: M*_j, beta*_j on the plane */
  double (*fw)[4];           /* [B] recursion_planar: forward-pass coefficients */
  int* acc_imp;              /* [B] lh_accel_hybrid: imposed flags by joint */
  double* acc_tau;           /* [B] lh_accel: its copy of tau */
  /* the 3-D path (src/dynamics/dynamics3d.c) */
  double (*R3)[9], (*Fg3)[6];      /* [B] lh_dynamics3d: joint rotations, gravity and buoyancy */
  double *s3_k[4], *s3_qs, *s3_qn; /* [Q] lh_step3d: RK4 stages, stage state, new state */
  /* currents (src/dynamics/current.c): lh_data_set_current_fn's callback (kept by lh_data_reset,
   * which clears lhData only) and lh_current3d's relative twists eta_r,j and R_j^T du/dt */
  lhCurrentFn cur_fn;
  void* cur_user;
  double (*cur_eta)[6], (*cur_a)[3]; /* [B] */
  /* the free surface (src/dynamics/surface.c): lh_surface3d's added inertias of the recursion
   * (M_RB + phi_j M_a), immersed fractions phi_j and their rates' gradients G_j */
  double (*sf_Mt)[36], *sf_phi, (*sf_G)[6]; /* [B] */
  /* ground contact (src/dynamics/ground.c): lh_ground3d's totals at its last evaluation, the
   * sum of the normal forces and of the magnitudes of the friction forces, N */
  double gnd_normal, gnd_friction;
  /* the controller (src/dynamics/control.c) */
  double* cpg_buf; /* [6 M] lh_control: the CPG derivatives when not wanted */
  int* cpg_nb;     /* [6 M] lh_control, lh_data_reset: the per-axis CPG's chains (lh_cpg_axes) */
  /* the integrators (src/run/integrate.c) */
  int* fwd_imp;                    /* [B] forward (LH_CTRL_IDEAL): imposed flags */
  double *rk_k[4], *rk_tmp;        /* [Q] lh_step_k0: RK4 stages and stage state */
  double *dp_y0, *dp_y1, *dp_k[7]; /* [Q] lhDp54's arrays (lh_dp54_bind) */
  double *dp_ys, *ih_ys, *ih_f1;   /* [Q] lh_dp54_attempt's stage state; lh_dp54_initial_h's */
  /* observation and runs (src/run/observe.c, observe3d.c, run.c) */
  double* obs_qdot;                    /* [Q] lh_observe */
  double (*obs_rot)[2];                /* [B] lh_observe_outputs */
  double (*mid_pos)[3], (*mid_rot)[9]; /* [B] lh_midline3d */
  double* run_qdot;                    /* [Q] lh_run (RK4 and DP54) */
  /* experiments (src/experiments/experiments.c, src/run/record.c): midlines of B + 1 vertices */
  double (*ml_pose)[3], (*ml_rot)[2];          /* [B] lh_midline */
  double *lx, *ly, *lz, *la;                   /* [B + 1] lh_lateral's and lh_record's midline */
  double *lmax, *llo, *lhi, *vmax, *vlo, *vhi; /* [B + 1] lh_lateral's envelope */
} lhWork;

/* lhModel.planar_body[j] (lh_model_finalize): body j's values that the planar pipeline's loops
 * over the bodies read, bitwise copies of body_Mtot (its entries (0,0), (1,1), (1,5), (5,5):
 * row-major 6x6 indices 0, 7, 11, 35), jnt_offset (0 for the head), body_length, seg_C1 and seg_C2,
 * in one record of 64 bytes per body: one base pointer in the loops instead of one per array. */
typedef struct lhPlanarBody {
  double M00, M11, M15, M55; /* M_j + M_react,j */
  double d;                  /* d_j */
  double l, C1, C2;          /* l_j, C_1, C_2 */
} lhPlanarBody;

/* The bytes of the one allocation lh_model_new makes for nmod modules and nbody bodies (the
 * struct and its arrays; src/model/model.c), which lh_model_validate checks lhModel.nbytes
 * against. */
size_t lh_model_layout_bytes(int nmod, int nbody);

/* 1 when d was sized for at least m (lh_data_fits); the entry points check it. */
static inline int lh_fits(const lhModel* m, const lhData* d) {
  return d->work && m->nbody <= d->nbody_cap && m->nmotor <= d->nmotor_cap &&
         13 + 2 * m->njnt + 6 * m->nmotor <= d->nq_cap;
}

/* lh_data_reset's clearing (src/run/data.c): every value of d 0, its capacities and arrays kept. */
void lh_data_clear(lhData* d);

/* Size a batch's lane arrays to m (lh_run_batch calls it when a run starts; lh_sweep when it makes
 * its workers): LH_OK, or LH_ERR_NOMEM (B keeps its old arrays). */
struct lhBatch;
int lh_batch_reserve(struct lhBatch* B, const lhModel* m);
/* nsteps RK4 steps of dt of the robots d[0..nl), 1 <= nl <= LH_BATCH_WIDTH, in lockstep on the
 * lanes (src/parallel/batch.c): each robot's state, time, gait (all law or all CPG) and outputs
 * as lh_step leaves them, bitwise, for robots in LH_CTRL_GAIT of a model lh_batch_supported runs.
 * A robot stops at its first failure, status[i] its lhStatus and d[i]->msg lh_step's message;
 * the others go on. LH_ERR_NOMEM when the lanes cannot be sized to m (nothing stepped). */
int lh_batch_step_lanes(const lhModel* m, struct lhBatch* B, lhData* const* d, int nl, double dt,
                        long nsteps, int* status);

/* State offsets. */
#define LH_Q_R 6
static inline int lh_q_rdot(const lhModel* m) {
  return 6 + m->njnt;
}
static inline int lh_q_cpg(const lhModel* m) {
  return 6 + 2 * m->njnt;
}

/* Section 4.1: joint transforms, eta_j (2), zeta_j (5), Kirchhoff biases (7, 12). */
void lh_kinematics(const lhModel* m, lhData* d, const double* r, const double* rdot,
                   const double eta0[6]);
/* Section 3.3: caudal (15; docs/conventions.md, Sign of the caudal term) and resistive (16) forces
 * of the fluid, per source. */
void lh_hydro(const lhModel* m, lhData* d);
/* The lateral resistive integrals of (16) in closed form (docs/conventions.md, Exact resistive
 * integrals): I0 = int_0^l |a + b X| (a + b X) dX and I1 = int_0^l X |a + b X| (a + b X) dX, with
 * no division by b and no cancellation beyond that of the integrand's own sign change (b = 0 and
 * tiny b are exact to rounding). lh_hydro uses them when m->quadrature is LH_QUAD_EXACT. */
void lh_absq_moments(double a, double b, double l, double* I0, double* I1);
/* s[i], c[i] = lh_sincos(x[i]) for i < n, bitwise, several at a time (src/dynamics/simd.c); x must
 * not overlap s or c */
void lh_sincos_n(const double* x, double* s, double* c, int n);
/* The law (21)'s phase terms of motors i = 1..M: cs[i] = (cos, sin)(2 pi i k / M). */
void lh_law_phases(int M, double waves, double cs[][2]);

/* The hot functions of the pipeline are compiled twice, for AVX2 and for the x86-64 baseline,
 * and the processor picks one when the library loads (never -march=native). Only the instruction
 * selection differs (no FMA: -ffp-contract=off, AVX2 does not imply it): bitwise the same results.
 * LH_CLONES_SCALAR adds an AVX-512F clone for the scalar recursion: the same scalar operations,
 * with 32 registers instead of 16 so that its values are not spilled (AVX-512F does not imply FMA
 * either; x86-64-v4 would, and is not used: tests/test_no_fma.sh). The batched kernel picks its
 * own (src/parallel/batch.c). */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(LH_NO_CLONES)
#define LH_CLONES __attribute__((target_clones("avx2", "default")))
#define LH_CLONES_SCALAR __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define LH_CLONES
#define LH_CLONES_SCALAR
#endif
/* lh_hydro's Gauss sums of the lateral drag (16) for each segment, bitwise (src/dynamics/simd.c) */
void lh_hydro_lateral_gauss(const lhModel* m, lhData* d);
/* Sections 4.2-4.3 (the corrections of docs/conventions.md): eta0_dot and rddot from tau (d->tau).
 */
int lh_recursion(const lhModel* m, lhData* d);
/* lh_recursion for RK4's inner stages: the same accelerations (d->eta_dot[0], d->rddot), without
 * the public copies of M*_j, beta*_j, H_j and eta_dot_j (j >= 1) that nothing in the pipeline reads
 * (they keep the values of the last full evaluation) */
int lh_recursion_inner(const lhModel* m, lhData* d);
/* The same with imposed motions (docs/conventions.md, Imposed motions): joint j (1..n) with
 * imposed[j] != 0 takes its acceleration from d->rddot[j] and gets its torque in d->tau[j]; the
 * others as lh_recursion. imposed NULL: lh_recursion. */
int lh_recursion_hybrid(const lhModel* m, lhData* d, const int* imposed);
/* The messages of lh_accel, lh_accel_hybrid and lh_accel3d in d->msg (docs/api.md, Errors): a
 * NULL argument or an unfinalized model (LH_ERR_ARG, returned), a failed recursion (st returned;
 * LH_ERR_SINGULAR: the inertia that could not be inverted). */
int lh_accel_arg_fault(lhData* d, const char* fn, const lhModel* m, const double* r,
                       const double* rdot, const double* eta0, const double* tau,
                       const double* eta0_dot, const double* rddot);
int lh_accel_singular(lhData* d, int st);
/* Section 5.2: set points (21) or CPG (23) (docs/conventions.md), PD (22), springs; fills d->tau,
 * d->rd, and the CPG derivatives into cpg_dot (may be NULL). */
void lh_control(const lhModel* m, lhData* d, double t, const double* q, double* cpg_dot);

/* docs/conventions.md, Servo saturation: the torque a motor gives when the PD law (22) asks for
 * tau at the joint rate rdot. Without m->saturate (or a torque limit) tau itself; else tau cut to
 * [-L, L], L = m->torque_limit, and with a speed limit w > 0 the torque that drives the joint on in
 * the direction it moves cut to L max(0, 1 - |rdot| / w) (a DC motor's linear torque-speed line;
 * braking keeps L). *nsat counts the motors cut. The scalar and the batched control share it. */
static inline double lh_servo_torque(const lhModel* m, double tau, double rdot, int* nsat) {
  const double L = m->torque_limit;
  if (!m->saturate || !(L > 0)) return tau;
  double hi = L, lo = -L;
  if (m->speed_limit > 0) {
    double f = 1 - fabs(rdot) / m->speed_limit;
    if (f < 0) f = 0;
    if (rdot > 0)
      hi = L * f;
    else if (rdot < 0)
      lo = -L * f;
  }
  if (tau > hi) {
    ++*nsat;
    return hi;
  }
  if (tau < lo) {
    ++*nsat;
    return lo;
  }
  return tau;
}

/* Earth poses of the frames (1) at the state q: pose[j] = (x, y, angle) of O_j, and rot[j] the
 * (cos, sin) of that angle, composed body to body. cs (may be NULL) holds (cos, sin) of r_j when
 * the kinematics computed them at this q; else they are computed here. */
void lh_poses(const lhModel* m, const double* q, const double (*cs)[2], double pose[][3],
              double rot[][2]);

/* The observables from the outputs of the evaluation of the pipeline just made at the state q
 * (the second half of lh_observe; writes d->pose). full = 0 leaves out what the run metrics do
 * not read (kinetic energy and impulse stay 0); the rest is the same. */
void lh_observe_outputs(const lhModel* m, lhData* d, const double* q, lhObs* o, int full);
/* lh_observe that also returns qdot at (d->time, d->q) (lh_run hands it to lh_step_k0). */
int lh_observe_qdot(const lhModel* m, lhData* d, lhObs* o, double* qdot, int full);
/* One RK4 step whose first stage is k0 = qdot at (d->time, d->q), computed by the caller with
 * the same gait and controls (NULL: computed here). With k0 the caller (lh_run) evaluates the new
 * state before it reads d's outputs, so every stage is an inner one (lh_recursion_inner); without,
 * the last stage's outputs are left in d, as lh_step documents. */
int lh_step_k0(const lhModel* m, lhData* d, double dt, const double* k0);
/* Classical RK4's Butcher tableau, the one of the planar (lh_step_k0), 3-D (lh_step3d) and batched
 * (lh_run_batch) steps: c = (0, 1/2, 1/2, 1), a_{i,i-1} = c_i, b = (1, 2, 2, 1)/6; the stage and
 * update sums are lk_rk4_stage and lk_rk4_update (src/dynamics/planar_lanes.h). */
static const double lh_rk4_c[4] = {0, 0.5, 0.5, 1};
static const double lh_rk4_b[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};

/* ---- Dormand-Prince 5(4) (src/run/integrate.c, docs/integrators.md) ---- */
#define LH_DP_HMIN 1e-12        /* a step below this fails the run (LH_ERR_DIVERGED), s */
#define LH_DP_MAXREJECT 1000000 /* more rejected steps than this fail the run */

/* One DP54 step and what its dense output needs; the struct on the caller's stack, its arrays
 * (nq entries each) in the data's scratch (lh_dp54_bind). */
typedef struct lhDp54 {
  int nq;
  double t0, t1, h;            /* the step [t0, t1], h = t1 - t0 (the last attempt) */
  double* y0;                  /* state at t0 */
  double* y1;                  /* 5th-order state at t0 + h */
  double* k[7];                /* stages; k[0] = f(t0, y0) on entry, k[6] = f(t0 + h, y1) */
  double err;                  /* error norm of the last attempt (<= 1: accepted) */
  int worst;                   /* state entry with the largest scaled error */
  long evals, steps, rejected; /* right-hand-side evaluations, accepted and rejected steps */
  /* a 3-D model (set by lh_dp54_attempt): the orientation's stages on the Lie group (docs/3d.md,
   * State and integrator): ku[s] the rates of the body rotation vector at stage s, u1 the step's */
  int dim3;
  double ku[7][3], u1[3];
} lhDp54;

/* Point w's arrays into d's scratch. */
void lh_dp54_bind(lhDp54* w, lhData* d);
/* One attempt of the step from (w->t0, w->y0) to t1 with w->k[0] set: the stages, w->y1 and
 * w->err (6 evaluations; the last, k[6], at (t1, y1) exactly). LH_ERR_SINGULAR with d->msg. */
int lh_dp54_attempt(const lhModel* m, lhData* d, lhDp54* w, double t1, double rtol, double atol);
/* Attempts from *h until one is accepted; *h gets the next step proposed by the PI controller
 * and *err_prev the accepted error. A step never passes t_stop (it ends there exactly); with
 * grid > 0 a step of at least 8 grid ends on the nearest multiple of grid. LH_ERR_DIVERGED (d->msg:
 * when and why) on a step below LH_DP_HMIN, more than LH_DP_MAXREJECT rejections, or a blown-up
 * state. */
int lh_dp54_advance(const lhModel* m, lhData* d, lhDp54* w, double* h, double* err_prev,
                    double rtol, double atol, double t_stop, double grid);
/* The continuous extension of order 4 at t0 + theta h, theta in [0, 1], of the last accepted
 * step. */
void lh_dp54_dense(const lhDp54* w, double theta, double* y);
/* Hairer's initial step (one evaluation), from w->y0 and w->k[0]. */
double lh_dp54_initial_h(const lhModel* m, lhData* d, lhDp54* w, double rtol, double atol,
                         double hmax);

#define LH_FITMAX 4096 /* head samples kept for the circle fit */

/* The divergence check's bounds by block of the state: head position (m) and yaw (rad), head
 * twist (m/s, rad/s), joint angles (rad), joint rates (rad/s), CPG. Block b spans
 * [edge[b], edge[b+1]) of the state (lh_state_blocks). */
static const double lh_state_bound[5] = {1e9, 1e3, 1e3, 1e5, 1e9};
static inline void lh_state_blocks(const lhModel* m, int nq, int edge[6]) {
  const int h = m->dim3 ? 7 : 3, r = m->dim3 ? 13 : 6; /* 3-D: position and quaternion */
  edge[0] = 0, edge[1] = h, edge[2] = r, edge[3] = r + m->njnt, edge[4] = r + 2 * m->njnt;
  edge[5] = nq;
}

/* LH_OK when the state q (nq entries) at time t is finite and within bounds, else
 * LH_ERR_DIVERGED with msg saying when, where (the entry furthest beyond its bound, joints first)
 * and what to change: a smaller dt, or, when dt is already LH_DT_WELL_INSIDE times inside
 * lh_stable_dt, what is violent (the gait g's jump at the start without a ramp, the gains; g may
 * be NULL). */
#define LH_DT_WELL_INSIDE 4
int lh_state_check(const lhModel* m, const lhGait* g, const double* q, int nq, double t, double dt,
                   char* msg, size_t len);

/* a . b over 6 entries, summed in index order (lh_observe and the batched kernel share it, so
 * that their powers are bitwise the same). */
static inline double lh_dot6(const double* a, const double* b) {
  double s = 0;
  for (int k = 0; k < 6; k++) s += a[k] * b[k];
  return s;
}

/* The joints' part of lh_observe, planar and 3-D alike: the motors' net and positive power and
 * peak torque, the springs' power and energy, and the motors the servo's limits cut (r, rdot: the
 * state's joint angles and rates). */
static inline void lh_observe_joints(const lhModel* m, const lhData* d, const double* r,
                                     const double* rdot, lhObs* o) {
  for (int j = 1; j <= m->njnt; j++) {
    double pw = d->tau[j] * rdot[j - 1];
    if (m->jnt_kind[j] == LH_JOINT_MOTOR) {
      o->p_motor += pw;
      if (pw > 0) o->p_motor_positive += pw;
      if (fabs(d->tau[j]) > o->max_motor_torque) o->max_motor_torque = fabs(d->tau[j]);
    } else {
      o->p_spring += pw;
      o->spring += 0.5 * m->jnt_ke[j] * r[j - 1] * r[j - 1];
    }
  }
  o->saturated = d->saturated;
}

/* Per-run metrics, accumulated step by step without allocation. */
typedef struct lhMetrics {
  double period;           /* T = 1/nu, s */
  double t_start_fit;      /* circle fit from this time on (3T), s */
  double p0[2];            /* head position at t = 0 */
  double pk[2];            /* head position at the last period boundary */
  double pk_prev[2];       /* at the one before */
  int kdone;               /* completed periods */
  double thr_sum[4][2];    /* current period: sums of thrust * dt */
  double thr_last[4][2];   /* last completed period: mean thrust vectors, N */
  double tmax_cur;         /* peak motor torque in the current period, N m */
  double vsum[2];          /* current period: sum of V_0 dt (head frame), m */
  double weight;           /* total_mass LH_STANDARD_GRAVITY, N (cost of transport) */
  double esum[5];          /* current period: sums of p dt, motor, motor_positive, drag, caudal,
                              spring, J */
  double sat_sum, dur_sum; /* current period: sums of dt with a motor saturated, and of all dt, s */
  lhPeriodStat last;       /* the last completed period (last.k = -1 before the first) */
  double tprev, xprev[2];  /* previous sample (for interpolation) */
  double fit_x[LH_FITMAX], fit_y[LH_FITMAX]; /* head path samples from 3T on, decimated */
  int nfit;                                  /* samples kept */
  long fit_seen;                             /* samples offered */
  int fit_stride;                            /* keep one sample in fit_stride */
  int vq;                                    /* index of V_x in the state (3; 3-D: 7) */
  int zq; /* 3-D: index of z in the state (2), the speed then in 3-D; planar: -1 */
  double zk, zk_prev, zprev; /* z at the last two period boundaries and the previous sample */
  double vsumz;              /* current period: sum of V_z dt (head frame), m */
  double pitch_sum;          /* current period: sum of the head's pitch dt (3-D), rad s */
  double roll_sum;           /* and of its roll dt, rad s */
  /* the water's displacement at the head (docs/conventions.md, Currents): water 0 (still), 1
   * (the model's constant current wu) or 2 (d's callback, at the head's mid-point, wl = l_0/2) */
  int water;
  double wu[3], wl;
  double wnow[3], wprev[3], uprev[3]; /* W at this and the previous sample; u at the previous */
  double wk[3], wk_prev[3];           /* W at the last two period boundaries */
  double gsum[2]; /* current period: sums of the ground's normal and friction totals dt, N s */
} lhMetrics;

void lh_metrics_init(lhMetrics* mt, const lhModel* m, const lhData* d);
/* A period statistic with no period: k = -1, every value NaN. */
void lh_period_stat_none(lhPeriodStat* s);
/* Returns 1 when the sample completed a period (mt->last then describes it), else 0. */
int lh_metrics_update(lhMetrics* mt, const lhData* d, const lhObs* o, double dt);
void lh_metrics_result(const lhMetrics* mt, const lhData* d, lhResult* res);
/* 1 when the period's positive motor power is not about 0: above 1e-12 W and above 1e-6 of the
 * power the fluid takes (|power_drag| + |power_caudal|); else its cost of transport, energy per
 * metre and efficiency are NaN (a robot the motors do not drive: docs/conventions.md, Power and
 * energy). */
int lh_motor_power_defined(const lhPeriodStat* s);
/* The derived fields of an lh_run_experiment result from res and last: torque_limited, warnings,
 * weight_power (experiments.h); g (may be NULL: no gait-dependent warning) is the run's gait. */
struct lhExpResult;
void lh_exp_finish(const lhModel* m, const lhGait* g, struct lhExpResult* r);

/* ---- the 3-D path (src/model/model3d.c, src/dynamics/dynamics3d.c; docs/3d.md) ----
 * State of a 3-D model: [x y z | qw qx qy qz | V (3) Omega (3) | r | rdot | CPG]: the planar
 * layout's joint and CPG blocks shifted by LH_Q3_SHIFT. */
#define LH_Q3_SHIFT 7
#define LH_Q3_TWIST 7
#define LH_Q3_R 13
/* The derived constants of the 3-D path (lh_model_finalize calls it): unit axes, the 3-D
 * inertias, mu_b, C_2b, the net weights, and m->dim3. */
void lh_model_finalize3d(lhModel* m);
/* lh_forward for a 3-D model (lh_forward dispatches to it). */
int lh_forward3d(const lhModel* m, lhData* d, double t, const double* q, double* qdot);
/* The 3-D pipeline's core: kinematics, fluid, gravity, recursion at (r, rdot, eta0) with the head
 * orientation R0 (earth from head, row-major) and d->tau set. */
int lh_dynamics3d(const lhModel* m, lhData* d, const double* r, const double* rdot,
                  const double eta0[6], const double R0[9]);
/* The set points of the gait law (21) on the yaw motors and the pitch and roll laws of a 3-D model
 * (docs/3d.md, Gaits), s the smooth-start factor; rd[1..M]. */
void lh_setpoints3d(const lhModel* m, const lhGait* g, double t, double s, double* rd);
/* docs/3d.md, Gaits: which law drives a motor on the unit joint axis a, by its largest component
 * (0: yaw, z; 1: pitch, y; 2: roll, x; ties go to yaw, then pitch). */
static inline int lh_axis_law(const double a[3]) {
  const double x = fabs(a[0]), y = fabs(a[1]), z = fabs(a[2]);
  return z >= x && z >= y ? 0 : y >= x ? 1 : 2;
}
/* The per-axis CPG (lhGait.cpg_axes; docs/3d.md, CPG for every motor): for motor i (0-based),
 * nb[3 i] its axis law, nb[3 i + 1] and nb[3 i + 2] the motors of that law next to it towards the
 * head and the tail (-1: none); lag[L] the phase lag psi_L between neighbours, D[L][side] the
 * amplitude set points of law L (side 0: left). */
void lh_cpg_axes(const lhModel* m, const lhGait* g, int* nb, double lag[3], double D[3][2]);
/* The same laws for the ideal servo, with their first two time derivatives: s[0..2] the C^2
 * smooth start and its derivatives (docs/conventions.md, Ideal servo); rd, rd_dot, rd_ddot[1..M].
 */
void lh_setpoints3d_c2(const lhModel* m, const lhGait* g, double t, const double s[3], double* rd,
                       double* rd_dot, double* rd_ddot);
/* lh_dynamics3d with the joints flagged in imp[1..n] (imp[0] unused) imposed: their d->rddot[j]
 * given, their torque returned in d->tau[j] (docs/conventions.md, Imposed motions). */
int lh_dynamics3d_hybrid(const lhModel* m, lhData* d, const double* r, const double* rdot,
                         const double eta0[6], const double R0[9], const int* imp);
/* lh_step_k0 for a 3-D model: RK4 of Munthe-Kaas on the head orientation (the quaternion moved
 * by exponentials of body rotation vectors), classical RK4 on everything else. */
int lh_step3d(const lhModel* m, lhData* d, double dt, const double* k0);
/* out = q (x) exp(u): the unit quaternion q moved by the body rotation vector u (lh_step3d's). */
void lh_quat_mul_exp(double out[4], const double q[4], const double u[3]);
/* The observables of a 3-D model at the state q just evaluated (lh_observe_outputs for 3-D). */
void lh_observe3d_outputs(const lhModel* m, lhData* d, const double* q, lhObs* o, int full);
/* Earth positions and orientations (row-major, earth from body) of the frames of a 3-D model at
 * its state q (1). */
void lh_poses3d(const lhModel* m, const double* q, double pos[][3], double rot[][9]);
/* H_j = a_j^T M*_j a_j of the straight body at rest, planar or 3-D (lh_stable_dt). */
void lh_rest_inertias(const lhModel* m, double* H);

/* ---- currents (src/dynamics/current.c; docs/conventions.md, Currents) ---- */
/* 1 when m has a non-zero constant current */
int lh_model_has_current(const lhModel* m);
/* 1 when the 3-D pipeline of m on d feels a current (the model's or d's callback) */
int lh_current_active(const lhModel* m, const lhData* d);
/* After kinematics3d: the water's velocity c_j = R_j^T u and rate R_j^T du/dt at each body (the
 * callback at time t and the bodies' mid-points from the head position p0; p0 NULL: the model's
 * constant current), the relative twists eta_r,j (d->work->cur_eta) and the Kirchhoff biases of
 * the relative motion (d->beta). */
void lh_current3d(const lhModel* m, lhData* d, double t, const double p0[3]);
/* The Froude-Krylov force rho V_j R_j^T du/dt at the centre of buoyancy, added to Fg. */
void lh_current_fk3d(const lhModel* m, const lhData* d, double (*Fg)[6]);
/* The water's velocity c = R_0^T u in the head frame at the state q (3-D layout) and time t (the
 * callback at the head's mid-point), and, cdot not NULL, its rate R_0^T du/dt - Omega_0 x c */
void lh_current_head(const lhModel* m, const lhData* d, double t, const double* q, double c[3],
                     double cdot[3]);
/* d's callback at the point h along the head's s from the head of the state q (3-D layout) */
void lh_current_water(const lhData* d, double t, const double* q, double h, double u[3],
                      double a[3]);
/* lh_metrics_init's and lh_metrics_update's water displacement (lhMetrics.water) */
void lh_metrics_water_init(lhMetrics* mt, const lhModel* m, const lhData* d);
void lh_metrics_water(lhMetrics* mt, const lhData* d);
/* lh_data_reset: the head's twist at rest relative to the water (unless m->start_ground) */
void lh_current_start(const lhModel* m, lhData* d);
/* lh_model_validate's rules of the current (f filled, field "current") */
int lh_current_rules(const lhModel* m, lhModelFault* f);
/* ---- the free surface (src/dynamics/surface.c; docs/conventions.md, Free surface) ---- */
/* 1 when m has a free surface (lhModel.surface_z not NaN) */
int lh_model_has_surface(const lhModel* m);
/* lh_model_validate's rule of the surface (f filled, field "surface_z") */
int lh_surface_rules(const lhModel* m, lhModelFault* f);
/* The immersed fraction of an elliptic section (semi-axes an along n, ab along b) whose centre is
 * dep below the surface, nz and bz the earth-z components of n and b; *ubar (may be NULL) the
 * mean depth of the section's immersed part times the fraction (the potential per area / rho g)
 * and *tc (may be NULL) the immersed centroid's coordinate along the section's upward unit
 * direction in units of the extent h_v, hv the extent sqrt((an nz)^2 + (ab bz)^2). */
double lh_surface_fraction(double dep, double an, double ab, double nz, double bz, double* hv,
                           double* ubar, double* tc);
/* After hydro3d and in place of gravity3d: the weight, the buoyancy of the immersed volume at its
 * centroid, the drag, caudal and reactive terms scaled by the immersion, and the added inertias
 * of the recursion (d->work->sf_Mt) and biases (d->beta) of the immersed added mass. eta: the
 * twists relative to the water (the drag's). */
void lh_surface3d(const lhModel* m, lhData* d, const double p0[3], const double (*eta)[6],
                  double (*Fg)[6]);
/* The mechanical energy of a 3-D model with a surface at the state q that lh_forward3d has just
 * evaluated (d->eta, d->pos3, d->rot3, d->work->sf_phi): kinetic (rigid and immersed added mass,
 * still water) plus the potentials of gravity and buoyancy, J. */
double lh_surface_energy(const lhModel* m, const lhData* d);
/* The immersed fraction of the robot's displaced volume, sum_j V_j phi_j / sum_j V_j, phi_j the
 * buoyancy's (its slices, shifted to the centre of buoyancy; a shaft all in or out) at the poses
 * lh_forward3d has just evaluated (d->rot3), the head's height z0; NaN when sum_j V_j = 0. */
double lh_surface_immersed(const lhModel* m, const lhData* d, double z0);
/* ---- ground contact (src/dynamics/ground.c; docs/conventions.md, Ground contact) ---- */
/* The contact wrenches of the ground on every segment (frame j, about O_j), added to Fg, the head
 * at p0 (NULL: the origin); the totals in d->work->gnd_normal, gnd_friction. */
void lh_ground3d(const lhModel* m, lhData* d, const double p0[3], double (*Fg)[6]);
/* The longest RK4 step that resolves the contact (dt |lambda| <= 1 for the normal mode of a metre
 * of body and the regularised friction's relaxation); *body the segment that sets it. +Inf
 * without a ground. */
double lh_ground_dt(const lhModel* m, int* body);
/* LH_OK, or LH_ERR_ARG with buf saying why dt is too long and what would do */
int lh_ground_dt_check(const lhModel* m, double dt, char* buf, size_t len);
/* lh_model_validate's rules of the ground (f filled, field "ground_*") */
int lh_ground_rules(const lhModel* m, lhModelFault* f);
/* Rotation matrix (row-major, earth from body) of the unit quaternion (w, x, y, z). */
void lh_quat_to_rot(const double qt[4], double R[9]);

/* The model's spec (docs/api.md, Spec and compiled model; src/io/model_keys.c): lh_model_finalize
 * completes lhModel.given with the header, the required keys and every key whose value differs
 * from its default rule; lh_spec_give marks group.key (group NULL: the top level) as given. */
void lh_spec_settle(lhModel* m);
void lh_spec_give(lhModel* m, const char* group, const char* key);

#endif
