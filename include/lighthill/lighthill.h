/* lighthill: a swimming-robot simulator after Porez, Boyer & Ijspeert,
 * "Improved Lighthill fish swimming model for bio-inspired robots" (AmphiBot III).
 *
 * Public API. Conventions (docs/conventions.md): twists eta = (V, Omega) linear first, in the
 * body's own frame; wrenches (f, c) likewise; bodies 0..n (even: segments, odd: shafts of a
 * series-elastic actuator), joint j joins body j-1 to body j about a_j = z, offset d_j along
 * s_{j-1} = x. SI units everywhere except where a field says otherwise.
 *
 * The library never prints, exits, or allocates inside a step. Functions that can fail return a
 * status (LH_OK = 0, negative on error) and, where they take one, fill a message buffer.
 */
#ifndef LIGHTHILL_H
#define LIGHTHILL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LH_VERSION "0.1.0"

#define LH_MAXMOD 32                                    /* most modules in a model */
#define LH_MAXJNT (2 * LH_MAXMOD)                       /* most joints */
#define LH_MAXBODY (LH_MAXJNT + 1)                      /* most bodies */
#define LH_MAXGAUSS 16                                  /* most Gauss points per segment */
#define LH_MAXSTATE (6 + 2 * LH_MAXJNT + 6 * LH_MAXMOD) /* longest state vector */
#define LH_ERRLEN 512                                   /* size of message buffers */
#define LH_FITMAX 4096                                  /* head samples kept for the circle fit */

/* Status codes. */
enum {
  LH_OK = 0,
  LH_ERR_ARG = -1,      /* an argument is out of range */
  LH_ERR_MODEL = -2,    /* the model breaks a rule (message names the field) */
  LH_ERR_DIVERGED = -3, /* a step produced NaN/Inf or blew up (message: time, body or joint) */
  LH_ERR_SINGULAR = -4, /* an inertia to invert is singular */
  LH_ERR_PARSE = -5,    /* a model file could not be read as JSON */
  LH_ERR_IO = -6        /* a file could not be read or written */
};

/* Joint kinds: a motor follows the PD law (22); a spring is passive, Gamma = -K_e r - D_e rdot. */
typedef enum { LH_JOINT_MOTOR = 0, LH_JOINT_SPRING = 1 } lhJointKind;

/* Module kinds: SEA = motor joint, shaft, spring joint (AmphiBot III, 2 joints); MOTOR = a stiff
 * motor joint with no spring (1 joint); PASSIVE = a spring joint with no motor (1 joint). */
typedef enum { LH_MODULE_SEA = 0, LH_MODULE_MOTOR = 1, LH_MODULE_PASSIVE = 2 } lhModuleKind;

/* Hydrodynamic sources, as bit flags. */
enum {
  LH_HYDRO_REACTIVE = 1,  /* added inertia (11) and fluid gyroscopic terms (12), Kirchhoff form */
  LH_HYDRO_CAUDAL = 2,    /* trailing-edge term beta^+_react,n (15), corrected sign (note 9) */
  LH_HYDRO_RESISTIVE = 4, /* Taylor drag (16), Gauss-Legendre quadrature */
  LH_HYDRO_ALL = 7
};

/* A gait: the travelling-wave law (21) as corrected in note 6, or the CPG (23). */
typedef struct lhGait {
  double freq;  /* nu, Hz, > 0 */
  double amp;   /* A, rad (the CLI takes degrees) */
  double waves; /* k, number of waves along the body */
  double turn;  /* alpha, turning offset (dimensionless, fraction of A) */
  double ramp;  /* smooth start: set points scaled by (1-cos(pi t/ramp))/2 for t < ramp; s; 0 off */
  int cpg;      /* 0: gait law (21); 1: CPG network (23) generates the set points */
  double cpg_w; /* w_ij, coupling weight, 1/s (paper: 10) */
  double cpg_a; /* a_i, amplitude convergence rate, 1/s (paper: 20) */
} lhGait;

/* The model: built once, validated by lh_model_finalize, never changed by a step.
 * Fill the layout with lh_model_layout, then the per-body/per-joint values, then finalize. */
typedef struct lhModel {
  /* layout (lh_model_layout) */
  int nmod;                     /* m, number of modules, 1..LH_MAXMOD */
  int mod_kind[LH_MAXMOD];      /* lhModuleKind of each module (head to tail) */
  int njnt;                     /* n, number of joints */
  int nbody;                    /* n + 1 bodies */
  int nmotor;                   /* number of motor joints */
  int body_segment[LH_MAXBODY]; /* 1: segment in the fluid; 0: shaft (no fluid) */
  int jnt_kind[LH_MAXBODY];     /* lhJointKind of joint j (1..n; [0] unused) */
  int jnt_motor[LH_MAXBODY];    /* motor number i (1..nmotor) of joint j, or 0 */
  int jnt_module[LH_MAXBODY];   /* module (0..nmod-1) joint j belongs to */

  /* bodies (nbody) */
  double body_length[LH_MAXBODY];    /* l_j, m (0 for shafts) */
  double body_mass[LH_MAXBODY];      /* m_j, kg */
  double body_ms[LH_MAXBODY];        /* ms_j = m_j c_j, first moment about O_j along s_j, kg m */
  double body_inertia[LH_MAXBODY];   /* I_j, angular inertia about a_j through O_j, kg m^2 */
  double body_height[LH_MAXBODY];    /* h, immersed cross-section height (segments), m */
  double body_perimeter[LH_MAXBODY]; /* P, cross-section perimeter (segments), m */

  /* joints (1..n; [0] unused) */
  double jnt_offset[LH_MAXBODY]; /* d_j, distance O_{j-1} O_j along s_{j-1}, m */
  double jnt_kp[LH_MAXBODY];     /* K_p (motors), N m/rad */
  double jnt_kd[LH_MAXBODY];     /* K_d (motors), N m s/rad */
  double jnt_ke[LH_MAXBODY];     /* K_e (springs), N m/rad */
  double jnt_de[LH_MAXBODY];     /* D_e (springs), viscous damping, N m s/rad (AmphiBot III: 0) */

  /* fluid */
  double rho_f;        /* fluid density, kg/m^3 */
  double cm;           /* C_m, added-mass shape coefficient */
  double cf;           /* C_f, axial friction coefficient */
  double cd;           /* C_d, lateral drag coefficient */
  int ngauss;          /* Gauss-Legendre points per segment for (16), 1..LH_MAXGAUSS */
  int hydro;           /* LH_HYDRO_* flags in force */
  double torque_limit; /* servo's peak torque, N m (AmphiBot III: 0.57); 0 = none */
  lhGait gait;         /* default gait of this robot */
  char name[64];       /* model name */

  /* derived by lh_model_finalize */
  int finalized;                      /* 1 once finalized */
  double body_M[LH_MAXBODY][36];      /* rigid spatial inertia about O_j, row-major 6x6 */
  double body_Mreact[LH_MAXBODY][36]; /* added inertia M_react,j (11, note 1); 0 if off */
  double body_Mtot[LH_MAXBODY][36];   /* M_j + M_react,j */
  double seg_ma[LH_MAXBODY];          /* mu = C_m rho_f pi h^2/4, added mass per length, kg/m */
  double seg_C1[LH_MAXBODY];          /* C_1 = C_f rho_f P, kg/m^2 */
  double seg_C2[LH_MAXBODY];          /* C_2 = C_d rho_f h, kg/m^2 */
  double gauss_x[LH_MAXGAUSS];        /* Gauss-Legendre nodes on [0, 1] */
  double gauss_w[LH_MAXGAUSS];        /* weights on [0, 1] (sum 1) */
  double total_mass;                  /* kg */
  double total_length;                /* nose to tail tip, straight, m */
  int nact;                           /* number of active twist coordinates: 3 (planar) or 6 */
  int act[6];                         /* their indices: planar (V_x, V_y, Omega_z) = {0, 1, 5} */
} lhModel;

/* Everything a simulation writes. One per thread; a snapshot is a copy. */
typedef struct lhData {
  double time;           /* t, s */
  int nq;                /* length of the state */
  double q[LH_MAXSTATE]; /* state: [x y yaw | Vx Vy Wz | r_1..r_n | rdot_1..rdot_n | CPG] */
  lhGait gait;           /* the gait in force */

  /* outputs of the last evaluation of the pipeline (lh_forward) */
  double rd[LH_MAXMOD + 1];        /* r_d,i set point of motor i (1..nmotor), rad */
  double tau[LH_MAXBODY];          /* Gamma_j, torque on joint j (1..n), N m */
  double cs[LH_MAXBODY][2];        /* cos r_j, sin r_j */
  double pose[LH_MAXBODY][3];      /* earth pose of frame j: x, y (m), angle (rad) */
  double eta[LH_MAXBODY][6];       /* eta_j, twist of body j in its frame (2) */
  double zeta[LH_MAXBODY][6];      /* zeta_j (5) */
  double beta[LH_MAXBODY][6];      /* Kirchhoff bias of M_j + M_react,j (7, 12, note 2) */
  double F_caudal[6];              /* force of the fluid on the tail, tail frame (note 9) */
  double F_res_ax[LH_MAXBODY][6];  /* axial (C_1) resistive force of the fluid on body j */
  double F_res_lat[LH_MAXBODY][6]; /* lateral (C_2) resistive force of the fluid on body j */
  double Mstar[LH_MAXBODY][36];    /* M*_j (4.2); planar models: only the (0,1,5) block */
  double beta_star[LH_MAXBODY][6]; /* beta*_j */
  double H[LH_MAXBODY];            /* H_j = A^T M*_j A */
  double eta_dot[LH_MAXBODY][6];   /* d eta_j / dt (4) */
  double rddot[LH_MAXBODY];        /* rddot_j */

  /* integrator scratch */
  double k[4][LH_MAXSTATE];
  double qtmp[LH_MAXSTATE];
  int k0_valid;             /* k[0] holds qdot at (k0_t, k0_q) (set by lh_observe) */
  double k0_t;              /* time of that evaluation, s */
  double k0_q[LH_MAXSTATE]; /* state of that evaluation */
  char msg[LH_ERRLEN];      /* last error (divergence: time and body or joint) */
} lhData;

/* Instantaneous observables (lh_observe). Earth frame unless said. */
typedef struct lhObs {
  double kinetic;      /* T, kinetic energy of bodies + added fluid, J */
  double spring;       /* U, elastic energy of the springs, J */
  double impulse[3];   /* total impulse sum Ad^T (M + M_react) eta: P_x, P_y (N s), L_z (N m s) */
  double p_motor;      /* sum over motors Gamma_j rdot_j, W */
  double p_spring;     /* sum over springs Gamma_j rdot_j (= -dU/dt), W */
  double p_drag;       /* power of the resistive forces on the body, W (<= 0) */
  double p_caudal;     /* power of the caudal force on the body, W */
  double thrust[4][2]; /* reactive body, caudal, lateral resistive, axial resistive force, N */
  double max_motor_torque; /* max over motors of |Gamma_j|, N m */
} lhObs;

enum { LH_THRUST_REACTIVE = 0, LH_THRUST_CAUDAL = 1, LH_THRUST_LATERAL = 2, LH_THRUST_AXIAL = 3 };

/* ---- model ---------------------------------------------------------------------------- */

/* Set the layout of m modules of the given kinds (NULL: all SEA) and clear all values. */
int lh_model_layout(lhModel* m, int nmod, const int* kinds, char* err, size_t errlen);
/* Fill m with AmphiBot III exactly as Table 1 and section 5.2.2, finalized. */
void lh_model_amphibot3(lhModel* m);
/* Fill m with an AmphiBot-III-like robot of nmod SEA modules (same module values), finalized. */
int lh_model_amphibot_like(lhModel* m, int nmod, char* err, size_t errlen);
/* Where a model breaks a rule: the item (each -1 when the rule is not about one) and the lhModel
 * field, so that a caller (the file loader) can name its own key for it. */
typedef struct lhModelFault {
  int body;            /* body index 0..n, or -1 */
  int joint;           /* joint index 1..n, or -1 */
  int module;          /* module index 0..nmod-1 of the joint, or of the joint that carries the
                          body (body j >= 1: jnt_module[j]); -1 for the head (body 0) and rules
                          about no item */
  char field[32];      /* lhModel field name ("body_mass", "jnt_kp", "rho_f", "gait.freq", ...) */
  char msg[LH_ERRLEN]; /* the whole message: the item, the field and the rule broken */
  char rule[LH_ERRLEN]; /* the rule broken alone, the end of msg ("-0.2 kg must be > 0"), for a
                           caller that names the item its own way (the file loader) */
} lhModelFault;

/* Check every rule of a model (the only validator: lh_model_finalize and the file loader use it).
 * Returns LH_OK, or LH_ERR_MODEL with f (may be NULL) saying where and why. */
int lh_model_validate(const lhModel* m, lhModelFault* f);
/* Validate m (as lh_model_validate; err gets its message) and compute the derived fields. */
int lh_model_finalize(lhModel* m, char* err, size_t errlen);
/* Switch hydrodynamic sources (LH_HYDRO_* flags) and re-finalize. */
int lh_model_set_hydro(lhModel* m, int flags, char* err, size_t errlen);
/* Length of the state q: 6 + 2n + 6 M (r at q[6], rdot at q[6+n], CPG at q[6+2n]). */
int lh_state_size(const lhModel* m);

/* ---- simulation ----------------------------------------------------------------------- */

/* The default gait of the paper's protocol: nu = 1 Hz, A = 25 deg, k = 0.5, alpha = 0. */
lhGait lh_gait_default(void);
/* Check a gait (message names the field). */
int lh_gait_check(const lhGait* g, char* err, size_t errlen);
/* Reset d to rest: head at the origin with s_0 along +x, r = rdot = 0, CPG at its start (note 7).
 */
int lh_data_reset(const lhModel* m, lhData* d, const lhGait* g);

/* Forward dynamics with given joint torques: eta0_dot (6, head frame) and rddot (n) from r, rdot
 * (n), the head twist eta0 (6) and tau (n, total torque on each joint). The head yaw does not
 * matter (no gravity). Uses d as scratch. Returns LH_OK or LH_ERR_SINGULAR. */
int lh_accel(const lhModel* m, lhData* d, const double* r, const double* rdot, const double* eta0,
             const double* tau, double eta0_dot[6], double* rddot);

/* The whole pipeline at (t, q): controller, kinematics, hydrodynamics, recursion; qdot = dq/dt. */
int lh_forward(const lhModel* m, lhData* d, double t, const double* q, double* qdot);
/* One RK4 step of dt seconds. LH_ERR_DIVERGED (d->msg says when and where) on NaN/Inf/blow-up. */
int lh_step(const lhModel* m, lhData* d, double dt);
/* Observables at the current state (runs the pipeline once). */
int lh_observe(const lhModel* m, lhData* d, lhObs* o);

/* ---- runs and metrics ----------------------------------------------------------------- */

/* Statistics of one completed period [k T, (k+1) T], T = 1/nu. */
typedef struct lhPeriodStat {
  int k;                   /* period index, 0 = the first period after the start */
  double t_end;            /* time of the step that completed it, s */
  double speed;            /* note 10: |p((k+1)T) - p(kT)| / T, p the earth-frame head position,
                              the boundaries interpolated linearly between steps; m/s */
  double dir[2];           /* that displacement as a unit vector (NaN if zero) */
  double speed_head;       /* the paper's printed formula: |(1/T) int V_0 dt|, V_0 the head's
                              linear velocity in the head frame (one sample per step, the sample
                              at t standing for [t - dt, t]); m/s */
  double max_motor_torque; /* peak |Gamma| of the motors over the period, N m */
} lhPeriodStat;

/* Per-run metrics, accumulated step by step without allocation. */
typedef struct lhMetrics {
  double period;          /* T = 1/nu, s */
  double t_start_fit;     /* circle fit from this time on (3T), s */
  double p0[2];           /* head position at t = 0 */
  double pk[2];           /* head position at the last period boundary */
  double pk_prev[2];      /* at the one before */
  int kdone;              /* completed periods */
  double thr_sum[4][2];   /* current period: sums of thrust * dt */
  double thr_last[4][2];  /* last completed period: mean thrust vectors, N */
  double tmax_cur;        /* peak motor torque in the current period, N m */
  double vsum[2];         /* current period: sum of V_0 dt (head frame), m */
  lhPeriodStat last;      /* the last completed period (last.k = -1 before the first) */
  double tprev, xprev[2]; /* previous sample (for interpolation) */
  double fit_x[LH_FITMAX], fit_y[LH_FITMAX]; /* head path samples from 3T on, decimated */
  int nfit;                                  /* samples kept */
  long fit_seen;                             /* samples offered */
  int fit_stride;                            /* keep one sample in fit_stride */
} lhMetrics;

/* What a run reports (all metrics say in docs/conventions.md how they are measured). */
typedef struct lhResult {
  double t_end;            /* time reached, s */
  double x, y, yaw;        /* final head pose, m, rad */
  double speed;            /* cruising speed (note 10), m/s; NaN if no full period */
  double speed_head;       /* the paper's head-frame formula over the same period, m/s */
  double dir[2];           /* unit mean swimming direction over the last full period */
  double thrust[4];        /* period-mean thrust components along dir, N */
  double max_motor_torque; /* peak |Gamma| of the motors in the last full period, N m */
  double radius;           /* least-squares circle radius of the head path from 3T on, m */
  double center[2];        /* its centre, m */
  int periods;             /* full periods completed */
  int status;              /* LH_OK or the error of the step that stopped it */
} lhResult;

/* Run options. */
typedef struct lhRunOpts {
  double duration;      /* s, > 0 */
  double dt;            /* s, 0 < dt <= duration */
  double stop_distance; /* stop once the head is this far from its start, m; 0: never */
  /* called after every `every`-th step (and at t = 0) with the observables; may be NULL.
   * A non-zero return stops the run. */
  int (*on_sample)(void* user, const lhModel* m, const lhData* d, const lhObs* o);
  /* called at the end of every completed period; may be NULL */
  void (*on_period)(void* user, const lhPeriodStat* s);
  void* user; /* passed to both callbacks */
  int every;
} lhRunOpts;

lhRunOpts lh_run_opts_default(void); /* 10 s, dt = 5e-4 s, no stop distance, no callback */
void lh_metrics_init(lhMetrics* mt, const lhData* d);
/* Returns 1 when the sample completed a period (mt->last then describes it), else 0. */
int lh_metrics_update(lhMetrics* mt, const lhData* d, const lhObs* o, double dt);
void lh_metrics_result(const lhMetrics* mt, const lhData* d, lhResult* res);
/* Reset d with gait g, integrate, observe and measure. d->msg explains a failure. */
int lh_run(const lhModel* m, lhData* d, const lhGait* g, const lhRunOpts* o, lhResult* res);

/* Least-squares circle (algebraic Kasa fit refined by Gauss-Newton on the geometric distance)
 * through n >= 3 points; R = +Inf for collinear points. */
int lh_circle_fit(const double* x, const double* y, int n, double* xc, double* yc, double* R);

/* ---- small helpers for tools ---------------------------------------------------------- */
const char* lh_status_str(int status);

#ifdef __cplusplus
}
#endif
#endif /* LIGHTHILL_H */
