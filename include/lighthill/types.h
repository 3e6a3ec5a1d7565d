/* SPDX-License-Identifier: MIT */
/* lighthill: the public types (structs, enums, constants and limits) of the library, apart from
 * its functions (lighthill/lighthill.h includes this header), as Box2D's types.h is apart from
 * box2d.h. Conventions (docs/conventions.md): twists eta = (V, Omega) linear first, in the body's
 * own frame; wrenches (f, c) likewise; bodies 0..n (even: segments, odd: shafts of a
 * series-elastic actuator), joint j joins body j-1 to body j about a_j = z, offset d_j along
 * s_{j-1} = x. SI units everywhere except where a field says otherwise.
 */
#ifndef LIGHTHILL_TYPES_H
#define LIGHTHILL_TYPES_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* No cap on modules, joints, bodies or state: lh_model_new and lh_data_new size a model and its
 * data to the robot (docs/api.md, Ownership). */
#define LH_MAXGAUSS 16  /* most Gauss points per segment */
#define LH_ERRLEN 512   /* size of message buffers */
#define LH_GRAVITY 9.81 /* default g, m/s^2 */
/* the bound of each component of a current, m/s (lhModel.current) */
#define LH_MAX_CURRENT 100.0
/* the bound of |surface_z|, m (lhModel.surface_z) */
#define LH_MAX_SURFACE_Z 1e4
/* the ground's defaults and bounds (lhGround; docs/conventions.md, Ground contact) */
#define LH_GROUND_MU 0.3             /* each Coulomb coefficient, default */
#define LH_GROUND_STIFFNESS 1e5      /* K, N/m per metre of body, default */
#define LH_GROUND_DAMPING 200.0      /* C, N s/m per metre of body, default */
#define LH_GROUND_VSLIP 0.01         /* v_slip, m/s, default */
#define LH_GROUND_MAX_Z 1e6          /* |z|, m */
#define LH_GROUND_MAX_SLOPE_DEG 80.0 /* slope, deg */
#define LH_GROUND_MAX_MU 10.0
#define LH_GROUND_MAX_STIFFNESS 1e9 /* N/m^2 */
#define LH_GROUND_MAX_DAMPING 1e7   /* N s/m^2 */
#define LH_GROUND_MIN_VSLIP 1e-6    /* m/s */
#define LH_GROUND_MAX_VSLIP 10.0    /* m/s */
#define LH_MODEL_MAXMOD                                                                            \
  10000000 /* lh_model_new's bound against unbounded allocation; the model                         \
              file loader refuses more than LH_FILE_MAXMOD (io.h) */

/* Status codes. */
enum {
  LH_OK = 0,
  LH_ERR_ARG = -1,      /* an argument is out of range */
  LH_ERR_MODEL = -2,    /* the model breaks a rule (message names the field) */
  LH_ERR_DIVERGED = -3, /* a step produced NaN/Inf or blew up (message: time, body or joint) */
  LH_ERR_SINGULAR = -4, /* an inertia to invert is singular */
  LH_ERR_PARSE = -5,    /* a model file could not be read as JSON */
  LH_ERR_IO = -6,       /* a file could not be read or written */
  LH_ERR_NOMEM = -7,    /* out of memory (only functions that say they allocate) */
  LH_ERR_STOPPED = -8   /* a callback asked to stop */
};

/* Joint kinds: a motor follows the PD law (22); a spring is passive, Gamma = -K_e r - D_e rdot. */
typedef enum { LH_JOINT_MOTOR = 0, LH_JOINT_SPRING = 1 } lhJointKind;

/* Module kinds: SEA = motor joint, shaft, spring joint (AmphiBot III, 2 joints); MOTOR = a stiff
 * motor joint with no spring (1 joint); PASSIVE = a spring joint with no motor (1 joint). */
typedef enum { LH_MODULE_SEA = 0, LH_MODULE_MOTOR = 1, LH_MODULE_PASSIVE = 2 } lhModuleKind;

/* Hydrodynamic sources, as bit flags. */
enum {
  LH_HYDRO_REACTIVE = 1,  /* added inertia (11) and fluid gyroscopic terms (12), Kirchhoff form */
  LH_HYDRO_CAUDAL = 2,    /* trailing-edge term beta^+_react,n (15), corrected sign
                             (docs/conventions.md, Sign of the caudal term) */
  LH_HYDRO_RESISTIVE = 4, /* Taylor drag (16), by the rule lhModel.quadrature says */
  LH_HYDRO_ALL = 7
};

/* How the lateral resistive integrals of (16) over a segment are computed (lhModel.quadrature). */
typedef enum {
  LH_QUAD_GAUSS = 0, /* Gauss-Legendre with lhModel.ngauss points (the paper's; the default) */
  LH_QUAD_EXACT = 1  /* the closed form, exact to rounding (docs/conventions.md, Exact resistive
                        integrals) */
} lhQuadrature;

/* A gait: the travelling-wave law (21) as corrected in docs/conventions.md, Gait law (21), or the
 * CPG (23). */
typedef struct lhGait {
  double freq;  /* nu, Hz, > 0 */
  double amp;   /* A, rad (the CLI takes degrees) */
  double waves; /* k, number of waves along the body */
  double turn;  /* alpha, turning offset (dimensionless, fraction of A) */
  double ramp;  /* smooth start: set points scaled by (1-cos(pi t/ramp))/2 for t < ramp; s; 0 off */
  int cpg;      /* 0: gait law (21); 1: CPG network (23) generates the set points */
  double cpg_w; /* w_ij, coupling weight, 1/s (paper: 10) */
  double cpg_a; /* a_i, amplitude convergence rate, 1/s (paper: 20) */
  /* 3-D models (docs/3d.md, Gaits): the pitch joints' travelling wave r_d,i = s(t) (A_p cos(2 pi
   * (nu t - i k_p / M_p) + phi_p) + offset_p), i = 1..M_p numbering the pitch motors head to tail;
   * the roll joints' likewise. Unused by the CPG (23) and by planar models; 0 after
   * lh_gait_default. */
  double pitch_amp;    /* A_p, rad (the CLI takes degrees) */
  double pitch_waves;  /* k_p, number of pitch waves along the body */
  double pitch_offset; /* constant pitch set point added to every pitch motor, rad; with pitch
                        * axes +y (models/eel3d.json) > 0 dives, < 0 climbs (docs/3d.md) */
  double pitch_phase;  /* phi_p, phase of the pitch wave ahead of the yaw wave, rad */
  double roll_amp;     /* rad */
  double roll_waves;   /* number of roll waves */
  double roll_offset;  /* rad */
  double roll_phase;   /* rad */
  /* The CPG (23) for every motor (docs/3d.md, CPG for every motor): cpg_axes = 1 gives each axis
   * law (yaw, pitch, roll motors, numbered among themselves) its own chain of oscillators, the
   * yaw chain with amp, turn and the lag 2 pi k / M_y, the pitch chain with the amplitude set
   * points D^l,r = (A_p +- offset_p) / 2 (its output converges to A_p cos phi + offset_p) and the
   * phase lag psi_p between neighbouring pitch motors; the roll chain likewise. cpg_axes = 0 (the
   * default): one chain over all the motors with amp, turn, waves, as in the plane; the cpg_pitch_*
   * and cpg_roll_* values are then unused and must be 0. */
  int cpg_axes;
  double cpg_pitch_amp;    /* A_p of the pitch chain, rad */
  double cpg_pitch_lag;    /* psi_p, phase lag between neighbouring pitch motors, rad */
  double cpg_pitch_offset; /* offset_p, rad (with pitch axes +y: > 0 dives) */
  double cpg_roll_amp;     /* rad */
  double cpg_roll_lag;     /* rad */
  double cpg_roll_offset;  /* rad */
} lhGait;

/* A ground under the robot (docs/conventions.md, Ground contact; model keys environment.ground_*,
 * lh_model_set_ground): the plane through (0, 0, z) rising at slope towards the horizontal
 * direction slope_dir (angle from +x towards +y), contact at each segment's Gauss points on the
 * section's lowest point, a compliant normal law f_n = max(0, K pen + C pen_rate) per metre of
 * body and anisotropic Coulomb friction regularised below v_slip. Angles in radians here (degrees
 * in the file and the CLI). */
typedef struct lhGround {
  int on;               /* 1: the ground is there; 0: none (the other fields ignored) */
  double z;             /* height of the plane at x = y = 0, m */
  double slope;         /* its slope, rad, in [0, 60 deg] */
  double slope_dir;     /* the horizontal direction it rises towards, rad, in [-360, 360] deg */
  double mu_forward;    /* Coulomb coefficient for a contact point sliding head-first (-s) */
  double mu_backward;   /* ... tail-first (+s) */
  double mu_transverse; /* ... across the body, in the ground plane */
  double stiffness;     /* K, N/m per metre of body (N/m^2), > 0 */
  double damping;       /* C, N s/m per metre of body (N s/m^2), >= 0 */
  double v_slip;        /* the regularisation speed, m/s, > 0 */
} lhGround;

/* A current that varies in time and space (lh_data_set_current_fn; docs/conventions.md,
 * Currents): the water's velocity u (m/s) and its rate du/dt (m/s^2) at time t (s) and the earth
 * point x (m), both in the earth frame; called at each body's mid-point at every evaluation of the
 * 3-D pipeline. */
typedef void (*lhCurrentFn)(double t, const double x[3], double u[3], double dudt[3], void* user);

/* The model: built once, validated by lh_model_finalize, never changed by a step.
 * Every field is an output of compilation (docs/api.md, Spec and compiled model): read it, do not
 * write it. A model comes from a file (io.h), lh_model_amphibot3/_like, or, built in code,
 * lh_model_new, then the per-body/per-joint values, then lh_model_finalize; it changes only
 * through the setters (lh_model_set_hydro, _quadrature, _saturation, _force3d) and
 * lh_model_set_values, which validate and recompile (a refused edit leaves it bitwise as it was):
 * a field written by hand leaves the derived fields stale until lh_model_finalize.
 * lh_model_new allocates it sized to the robot (one allocation, the struct and its arrays, freed
 * by lh_model_free). The array fields point into that allocation: per-body and per-joint arrays
 * have nbody entries (joint j at [j], [0] unused), mod_kind nmod. Copy a model with
 * lh_model_copy, never by assignment (the copy would share the arrays). docs/api.md, Ownership. */
typedef struct lhModel {
  /* layout (lh_model_new) */
  int nmod;          /* m, number of modules, >= 1 */
  int* mod_kind;     /* lhModuleKind of each module (head to tail) */
  int njnt;          /* n, number of joints */
  int nbody;         /* n + 1 bodies */
  int nmotor;        /* number of motor joints */
  int* body_segment; /* 1: segment in the fluid; 0: shaft (no fluid) */
  int* jnt_kind;     /* lhJointKind of joint j (1..n; [0] unused) */
  int* jnt_motor;    /* motor number i (1..nmotor) of joint j, or 0 */
  int* jnt_module;   /* module (0..nmod-1) joint j belongs to */

  /* bodies (nbody) */
  double* body_length;    /* l_j, m (0 for shafts) */
  double* body_mass;      /* m_j, kg */
  double* body_ms;        /* ms_j = m_j c_j, first moment about O_j along s_j, kg m */
  double* body_inertia;   /* I_j, angular inertia about a_j through O_j, kg m^2 */
  double* body_height;    /* h, immersed cross-section height (segments), m */
  double* body_perimeter; /* P, cross-section perimeter (segments), m */

  /* joints (1..n; [0] unused) */
  double* jnt_offset; /* d_j, distance O_{j-1} O_j along s_{j-1}, m */
  double* jnt_kp;     /* K_p (motors), N m/rad */
  double* jnt_kd;     /* K_d (motors), N m s/rad */
  double* jnt_ke;     /* K_e (springs), N m/rad */
  double* jnt_de;     /* D_e (springs), viscous damping, N m s/rad (AmphiBot III: 0) */

  /* fluid */
  double rho_f;        /* fluid density, kg/m^3 */
  double cm;           /* C_m, added-mass shape coefficient */
  double cf;           /* C_f, axial friction coefficient */
  double cd;           /* C_d, lateral drag coefficient */
  int ngauss;          /* Gauss-Legendre points per segment for (16), 1..LH_MAXGAUSS */
  int quadrature;      /* lhQuadrature of the lateral resistive force (16); 0 = LH_QUAD_GAUSS */
  int hydro;           /* LH_HYDRO_* flags in force */
  double torque_limit; /* servo's peak torque, N m (AmphiBot III: 0.57); 0 = none */
  int saturate;        /* 1: the servo's limits cut the PD torque (docs/conventions.md, Servo
                          saturation); 0 (default): torque_limit is only reported against */
  double speed_limit;  /* servo's no-load speed, rad/s (with saturate: the torque that drives a
                          joint faster falls linearly to 0 at this speed); 0 = none */
  lhGait gait;         /* default gait of this robot */
  char name[64];       /* model name */

  /* 3-D (docs/3d.md; all 0 after lh_model_new except the axes and gravity: the planar model) */
  double (*jnt_axis)[3];  /* a_j, joint axis in frame j (any non-zero vector, normalised by
                                      lh_model_finalize; (0, 0, 0) = z, yaw); 1..n */
  double* body_width;     /* 2 a_n, cross-section width along n (segments), m; 0: the
                                         height (a circle); body_height is 2 a_b, along b */
  double* body_inertia_x; /* segments: I_xx about s through O_j, kg m^2; 0: the elliptic
                                        cylinder's m (a_n^2 + a_b^2)/4 */
  double* body_inertia_y; /* segments: I_yy about n through O_j, kg m^2; 0: body_inertia
                                        (which for segments is I_zz about b) */
  int* body_buoy;         /* 0: neutrally buoyant (volume m_j / rho_f, centre of buoyancy
                             at the centre of mass); 1: body_volume and body_cob as given */
  double* body_volume;    /* V_j, displaced volume, m^3 (body_buoy = 1) */
  double (*body_cob)[3];  /* centre of buoyancy in frame j, m (body_buoy = 1) */
  double gravity;         /* g, m/s^2 along -z of the earth (lh_model_new: 9.81) */
  int force3d;            /* 1: run the model through the 3-D path even if planar */
  double current[3];      /* u, the water's velocity, earth frame, m/s (docs/conventions.md,
                             Currents; file key environment.current); any component non-zero
                             runs the 3-D path; (0, 0, 0) (lh_model_new): still water */
  int start_ground;       /* 1: a run in a current starts at rest over ground; 0 (default): at
                             rest relative to the water (file key environment.start) */
  double surface_z;       /* the water's free surface, the plane z = surface_z of the earth
                             frame, m (docs/conventions.md, Free surface; file key
                             environment.surface_z); NaN (lh_model_new): none, all water; a
                             surface runs the 3-D path */
  lhGround ground;        /* the ground plane and its contact law (docs/conventions.md, Ground
                             contact; file keys environment.ground_*); ground.on = 0
                             (lh_model_new): none. A ground runs the 3-D path */
  /* the spec (docs/api.md, Spec and compiled model): bit k is set when key k of the model file
   * format (the key table, src/io/model_keys.c) was given, by a file, lh_model_set_values or the
   * built-in model, rather than derived by its default rule. Internal; cleared by lh_model_new,
   * completed by lh_model_finalize; a plain value, copied with the model. */
  unsigned char given[16];

  /* derived by lh_model_finalize */
  int finalized;               /* 1 once finalized */
  double (*body_M)[36];        /* rigid spatial inertia about O_j, row-major 6x6 */
  double (*body_Mreact)[36];   /* added inertia M_react,j (11); 0 if off */
  double (*body_Mtot)[36];     /* M_j + M_react,j */
  double* seg_ma;              /* mu = C_m rho_f pi h^2/4, added mass per length, kg/m */
  double* seg_C1;              /* C_1 = C_f rho_f P, kg/m^2 */
  double* seg_C2;              /* C_2 = C_d rho_f h, kg/m^2 */
  double gauss_x[LH_MAXGAUSS]; /* Gauss-Legendre nodes on [0, 1] */
  double gauss_w[LH_MAXGAUSS]; /* weights on [0, 1] (sum 1) */
  double total_mass;           /* kg */
  double total_length;         /* nose to tail tip, straight, m */
  int nact;                    /* number of active twist coordinates: 3 (planar) or 6 */
  int act[6];                  /* their indices: planar (V_x, V_y, Omega_z) = {0, 1, 5} */
  /* derived for the 3-D path (docs/3d.md) */
  int dim3;                   /* 1: the 3-D path runs this model (a joint axis not z, a
                                 buoyancy given, or force3d); 0: the planar kernel */
  double (*jnt_a)[3];         /* unit joint axes a_j */
  double (*body_M3)[36];      /* rigid spatial inertia with the 3-D rotational inertia */
  double (*body_Mreact3)[36]; /* M_react,j (11) with M_bar = mu_n n n^T + mu_b b b^T and
                                          the added inertia about s */
  double (*body_Mtot3)[36];   /* body_M3 + body_Mreact3 */
  double* seg_mb;             /* mu_b = C_m rho_f pi a_n^2, kg/m */
  double* seg_C2b;            /* C_d rho_f 2 a_n, kg/m^2 */
  double* grav_f;             /* (m_j - rho_f V_j) g: the net weight, N (0: neutral) */
  double (*grav_m)[3];        /* g (m_j c_j - rho_f V_j b_j): the first moment of the net
                                                 weight about O_j, N m (frame j) */
  /* derived (internal): the planar pipeline's constants of body j and joint j packed in one record,
   * so that its loops reach them through one pointer (src/internal.h, lhPlanarBody) */
  struct lhPlanarBody* planar_body;
  int* planar_seg; /* derived (internal): the bodies j with body_segment[j], in increasing j */
  int planar_nseg; /* their number */
  /* derived (internal): the law of motor joint j (0 yaw, 1 pitch, 2 roll: the largest component
   * of its axis, docs/3d.md, Gaits; -1 for a spring), its number among the motors of that law
   * (1..law3_count[law]) and the motors of each law */
  int *jnt_law3, *jnt_law3_k;
  int law3_count[3];
  size_t nbytes; /* size of the one allocation that holds the model and its arrays (lh_model_new;
                    read-only) */
} lhModel;

/* How the motors are driven (lhData.ctrl_mode). */
typedef enum {
  LH_CTRL_GAIT = 0,     /* set points from the gait: law (21) or CPG (23), then PD (22) */
  LH_CTRL_SETPOINT = 1, /* set points r_d,i = ctrl[i] (rad, motor i = 1..M), then PD (22) */
  LH_CTRL_TORQUE = 2,   /* motor torques Gamma = ctrl[i] (N m); springs stay passive */
  LH_CTRL_IDEAL = 3     /* ideal servo: the motors follow the gait's set points exactly (r_d,
                           rdot_d, rddot_d imposed, docs/conventions.md, Ideal servo); d->tau gets
                           the torques they take; springs stay passive */
} lhCtrlMode;

/* How lh_run drives the motors (lhRunOpts.servo). */
enum {
  LH_SERVO_PD = 0,   /* the PD law (22) on the gait's set points (the paper's; the default) */
  LH_SERVO_IDEAL = 1 /* the motors on the set points exactly (LH_CTRL_IDEAL) */
};

/* Everything a simulation writes: the state and the outputs of the last evaluation of the
 * pipeline, and the scratch the pipeline needs (so that a step never allocates). lh_data_new
 * allocates it sized to a model (one allocation, freed by lh_data_free); it serves any model of
 * at most that many bodies, motors and state entries. One per thread; a snapshot is lh_data_copy
 * (never an assignment: the array fields point into the data's own allocation).
 * Indices: bodies j = 0..n (0 the head); joint j = 1..n is the joint that carries body j (as in
 * the paper and Featherstone's algorithm, so the recursion reads like eqs. (1)-(20)); motors
 * i = 1..M head to tail (the index of (21)). Per-joint arrays are indexed by j and per-motor
 * arrays by i, entry 0 unused. In the state q and in the arrays of lh_accel, joint j is entry
 * j - 1 (lh_state_layout). */
typedef struct lhData {
  double time;   /* t, s */
  int nq;        /* length of the state */
  double* q;     /* state: [x y yaw | Vx Vy Wz | r_1..r_n | rdot_1..rdot_n | CPG] */
  lhGait gait;   /* the gait in force (LH_CTRL_GAIT) */
  int ctrl_mode; /* lhCtrlMode, LH_CTRL_GAIT after lh_data_reset */
  double* ctrl;  /* motor i = 1..M: set point (rad) or torque (N m), by ctrl_mode;
                                  held constant over a step */

  /* outputs of the last evaluation of the pipeline (lh_forward). After lh_step they belong to
   * its last RK4 stage, not to the new state: call lh_forward or lh_observe to refresh them. */
  double* rd;             /* r_d,i set point of motor i (1..nmotor), rad */
  double* tau;            /* Gamma_j, torque on joint j (1..n), N m */
  double (*cs)[2];        /* cos r_j, sin r_j */
  double (*pose)[3];      /* earth pose of frame j: x, y (m), angle (rad) (lh_observe) */
  double (*eta)[6];       /* eta_j, twist of body j in its frame (2) */
  double (*zeta)[6];      /* zeta_j (5) */
  double (*beta)[6];      /* Kirchhoff bias of M_j + M_react,j (7, 12) */
  double F_caudal[6];     /* force of the fluid on the tail, tail frame (15) */
  double (*F_res_ax)[6];  /* axial (C_1) resistive force of the fluid on body j (16) */
  double (*F_res_lat)[6]; /* lateral (C_2) resistive force of the fluid on body j (16) */
  double (*Mstar)[36];    /* M*_j (4.2); planar models: only the (0,1,5) block */
  double (*beta_star)[6]; /* beta*_j */
  double* H;              /* H_j = A^T M*_j A */
  double (*eta_dot)[6];   /* d eta_j / dt (4) */
  double* rddot;          /* rddot_j */
  int saturated;          /* motors whose torque the servo's limits cut (lh_control) */
  double* rd_dot;         /* rdot_d,i: set point rates (LH_CTRL_IDEAL), rad/s */
  double* rd_ddot;        /* rddot_d,i: set point accelerations (LH_CTRL_IDEAL), rad/s^2 */
  /* lh_control's cache of the law (21)'s phase terms (cos, sin)(2 pi i k / M), i = 1..M, for the
   * k = law_waves and M = law_m it was made for (law_m = 0: none yet) */
  double (*law_cs)[2];
  double law_waves;
  int law_m;
  char msg[LH_ERRLEN]; /* last error (divergence: time and body or joint) */
  /* 3-D models (lh_forward and lh_observe fill them; planar models: lh_observe only) */
  double (*pos3)[3]; /* earth position of O_j, m */
  double (*rot3)[9]; /* earth orientation of frame j, row-major rotation matrix */
  /* sizes lh_data_new gave the arrays (read-only): per-body arrays nbody_cap entries, per-motor
   * arrays nmotor_cap + 1, q nq_cap */
  int nbody_cap, nmotor_cap, nq_cap;
  size_t nbytes;       /* size of the one allocation */
  struct lhWork* work; /* the pipeline's scratch (internal) */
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
  double p_motor_positive; /* sum over motors of max(Gamma_j rdot_j, 0): the power the motors
                              give, none taken back (docs/conventions.md, Power and energy), W */
  int saturated;           /* motors whose torque the servo's limits cut at this state (0 without
                              lhModel.saturate) */
  double thrust_z[4];      /* the vertical (earth z, up) components of the four thrust forces, N; 0
                              for a planar model (docs/3d.md) */
  /* the environment (docs/conventions.md, Free surface and Ground contact): */
  double immersed_fraction; /* the immersed part of the robot's displaced volume, sum_j V_j
                               phi_j / sum_j V_j (phi_j of the buoyancy's slices); 1 without a
                               surface, NaN with one and no volume; dimensionless */
  double ground_normal;     /* sum of the ground's normal forces on the contact points, N; 0
                               without a ground */
  double ground_friction;   /* sum of the magnitudes of its friction forces, N; 0 without one */
} lhObs;

enum { LH_THRUST_REACTIVE = 0, LH_THRUST_CAUDAL = 1, LH_THRUST_LATERAL = 2, LH_THRUST_AXIAL = 3 };

/* Where a model breaks a rule: the item (each -1 when the rule is not about one) and the lhModel
 * field, so that a caller (the file loader) can name its own key for it. */
typedef struct lhModelFault {
  int body;             /* body index 0..n, or -1 */
  int joint;            /* joint index 1..n, or -1 */
  int module;           /* module index 0..nmod-1 of the joint, or of the joint that carries the
                           body (body j >= 1: jnt_module[j]); -1 for the head (body 0) and rules
                           about no item */
  char field[32];       /* lhModel field name ("body_mass", "jnt_kp", "rho_f", "gait.freq", ...) */
  char msg[LH_ERRLEN];  /* the whole message: the item, the field and the rule broken */
  char rule[LH_ERRLEN]; /* the rule broken alone, the end of msg ("-0.2 kg must be > 0"), for a
                           caller that names the item its own way (the file loader) */
} lhModelFault;

/* The laws a motor follows (lh_model_motor_law). */
enum { LH_LAW_YAW = 0, LH_LAW_PITCH = 1, LH_LAW_ROLL = 2 };

/* Where each block of the state q starts (offsets into lhData.q) and how long it is. */
typedef struct lhStateLayout {
  int pose;  /* x, y (m), yaw (rad): earth pose of the head frame; 3 entries */
  int twist; /* V_x, V_y (m/s), Omega_z (rad/s): head twist in the head frame; 3 entries */
  int r;     /* joint angles r_1..r_n, rad; njnt entries (joint j at r + j - 1) */
  int rdot;  /* joint rates, rad/s; njnt entries */
  int cpg;   /* CPG [phi (2M) | theta (2M) | theta_dot (2M)]; 6 nmotor entries */
  int ncpg;  /* 6 nmotor */
  int nq;    /* total length, lh_state_size */
} lhStateLayout;

/* The counts and totals of a model, for bindings that do not read lhModel itself. */
typedef struct lhModelInfo {
  int nmod, njnt, nbody, nmotor, nq; /* modules, joints, bodies, motors, state length */
  double total_mass;                 /* kg */
  double total_length;               /* nose to tail tip, straight, m */
  double torque_limit;               /* servo peak torque, N m (0 = none) */
  int hydro;                         /* LH_HYDRO_* flags in force */
  int ngauss;                        /* Gauss points per segment */
  int quadrature;                    /* lhQuadrature of the lateral resistive force */
} lhModelInfo;

/* Byte offsets of lhData's fields, for bindings that view them as arrays without copying: time,
 * nq, gait, ctrl_mode and msg are the values themselves; q, ctrl, rd, tau, pose, eta, H and
 * rddot are the pointer fields (the arrays they point to are sized as lhData says). */
typedef struct lhDataOffsets {
  size_t time, nq, q, gait, ctrl_mode, ctrl, rd, tau, pose, eta, H, rddot, msg;
} lhDataOffsets;

/* Integrators of lh_run (lhRunOpts.integrator); docs/integrators.md. */
enum {
  LH_INT_RK4 = 0, /* classical RK4, fixed step dt */
  LH_INT_DP54 = 1 /* Dormand-Prince 5(4), adaptive (PI controller), dense output every dt */
};
#define LH_DP54_RTOL 1e-4 /* default relative tolerance of LH_INT_DP54 */
#define LH_DP54_ATOL 1e-6 /* default absolute tolerance (SI units of each state entry) */

/* The state of the adaptive stepper between calls of lh_step_adaptive: a small plain struct of
 * the caller's (no stage arrays: the first stage is evaluated afresh at every call, so changes
 * of the gait or the controls between calls are honoured). */
typedef struct lhAdaptive {
  double rtol, atol; /* tolerances: error_i <= atol + rtol max(|y_i|, |y_new_i|) in RMS */
  double h;          /* the step to try next, s; <= 0: chosen at the next call (Hairer's initial
                        step heuristic, one evaluation); updated by every call */
  double h_max;      /* the longest step, s; <= 0: none. Set it to t_end - d->time to land on
                        t_end exactly */
  double h_last;     /* the step just taken, s */
  double err_prev;   /* PI-controller memory: error norm of the last accepted step (0: none) */
  long steps;        /* accepted steps, accumulated */
  long rejected;     /* rejected attempts, accumulated (more than 1e6: LH_ERR_DIVERGED) */
  long rhs_evals;    /* evaluations of the pipeline (lh_forward), accumulated */
} lhAdaptive;

/* Statistics of one completed period [k T, (k+1) T], T = 1/nu. */
typedef struct lhPeriodStat {
  int k;         /* period index, 0 = the first period after the start */
  double t_end;  /* time of the step that completed it, s */
  double speed;  /* docs/conventions.md, Cruising speed: |p((k+1)T) - p(kT)| / T, p the earth-frame
                    head position,  the boundaries interpolated linearly between steps; m/s */
  double dir[2]; /* that displacement as a unit vector (NaN if zero) */
  double speed_head;       /* the paper's printed formula: |(1/T) int V_0 dt|, V_0 the head's
                              linear velocity in the head frame (one sample per step, the sample
                              at t standing for [t - dt, t]); m/s */
  double max_motor_torque; /* peak |Gamma| of the motors over the period, N m */
  /* period means (docs/conventions.md, Power and energy; rectangle rule, one sample per step, as
   * the thrust), W: */
  double power_motor;          /* sum over motors of Gamma_j rdot_j (net; negative: braking) */
  double power_motor_positive; /* sum over motors of max(Gamma_j rdot_j, 0), joint by joint */
  double power_drag;           /* power of the resistive forces (16) on the body, <= 0 */
  double power_caudal;         /* power of the caudal force (15) on the body */
  double power_spring;         /* sum over spring joints of Gamma_j rdot_j (= -dU/dt) */
  double cost_of_transport; /* power_motor_positive / (total_mass g speed), g = LH_STANDARD_GRAVITY;
                               dimensionless; NaN when speed is 0 or NaN, or when the positive
                               motor power is about 0 (at most 1e-12 W or 1e-6 of the power the
                               fluid takes, |power_drag| + |power_caudal|: no motor drives it) */
  double energy_per_m;      /* power_motor_positive / speed: motor work per metre, J/m; NaN
                               as cost_of_transport */
  double efficiency;        /* Froude-type: speed (thrust_caudal + thrust_lateral) /
                               power_motor_positive, the thrusts the period means along dir;
                               NaN as cost_of_transport, or when a factor is undefined */
  double saturated_fraction; /* fraction of the period's samples with a motor saturated */
  /* in 3-D (docs/3d.md, Outputs); a planar model: vz = 0, pitch = 0, dir3 = (dir, 0) */
  double vz;      /* depth rate (z((k+1)T) - z(kT)) / T, z the earth-frame head height (up), the
                     boundaries as for speed; m/s */
  double pitch;   /* period mean of the head's pitch (Z-Y-X, as lh_head_pose), one sample per step
                     as the powers; rad */
  double dir3[3]; /* the 3-D head displacement over the period as a unit vector (NaN if zero) */
  double speed_water; /* docs/conventions.md, Currents: the speed through the water, |p((k+1)T) -
                         p(kT) - W| / T, W the water's displacement at the head over the period
                         (u T for the model's constant current; a callback's u at the head's
                         mid-point integrated by the trapezoid rule between the steps, the
                         boundaries interpolated as p); = speed in still water; m/s */
  double roll; /* period mean of the head's roll (Z-Y-X, as lh_head_pose), one sample per step as
                  pitch; rad; 0 on a planar model */
  double ground_normal;   /* period mean of lhObs.ground_normal, one sample per step as the
                             powers; N; 0 without a ground */
  double ground_friction; /* period mean of lhObs.ground_friction, as ground_normal; N */
} lhPeriodStat;

#define LH_STANDARD_GRAVITY                                                                        \
  9.80665 /* standard gravity, m/s^2: the cost of transport, comparable                            \
            between robots whatever a model's fluid.gravity */

/* What a run reports (all metrics say in docs/conventions.md how they are measured). */
typedef struct lhResult {
  double t_end;      /* time reached, s */
  double x, y, yaw;  /* final head pose, m, rad */
  double speed;      /* cruising speed (docs/conventions.md, Cruising speed), m/s; NaN: no period */
  double speed_head; /* the paper's head-frame formula over the same period, m/s */
  double dir[2];     /* unit mean swimming direction over the last full period */
  double thrust[4];  /* period-mean thrust components along dir, N */
  double max_motor_torque; /* peak |Gamma| of the motors in the last full period, N m */
  double radius;           /* least-squares circle radius of the head path from 3T on, m */
  double center[2];        /* its centre, m */
  int periods;             /* full periods completed */
  int status;              /* LH_OK or the error of the step that stopped it */
  long rhs_evals; /* evaluations of the pipeline (lh_forward) in the run: integrator stages and
                     the observation at every sample (t = 0 included); docs/integrators.md */
  long steps;     /* integrator steps taken (DP54: accepted steps) */
  long rejected;  /* DP54: rejected attempts; RK4: 0 */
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
  int integrator;    /* LH_INT_RK4 (dt is the step) or LH_INT_DP54 (dt is the output interval: the
                        state is sampled, observed and measured at t = k dt by dense output) */
  double rtol, atol; /* LH_INT_DP54 tolerances (LH_DP54_RTOL, LH_DP54_ATOL) */
  int servo;         /* LH_SERVO_PD (default) or LH_SERVO_IDEAL: the run sets d->ctrl_mode to
                        LH_CTRL_IDEAL and starts the motors on their set points */
} lhRunOpts;

/* The size limits every front end (the CLI, the Python package) applies to a run; lh_run itself
 * does not refuse a longer one: duration in (0, LH_MAX_DURATION] s, dt in (0, duration],
 * duration / dt <= LH_MAX_STEPS steps (DP54: output intervals), stop_distance in
 * [0, LH_MAX_DISTANCE] m. LH_ERR_ARG with a message that starts with the field: "duration:",
 * "dt:", "duration/dt:" or "stop_distance:". */
#define LH_MAX_DURATION 1e6
#define LH_MAX_STEPS 1e9
#define LH_MAX_DISTANCE 1e6
#define LH_MIN_STEPS_PER_PERIOD 20

#ifdef __cplusplus
}
#endif
#endif /* LIGHTHILL_TYPES_H */
