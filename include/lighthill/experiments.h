/* SPDX-License-Identifier: MIT */
/* lighthill experiments: the measurements of the paper's section 5 on top of lh_run.
 *
 * - lh_midline: the robot's midline (the polyline of Figs. 8, 12, 13) at the current state;
 * - lh_run_experiment: lh_run with a callback per completed period (lhPeriodStat, lighthill.h:
 *   the earth-frame speed and the head-frame mean of the paper's printed formula);
 * - lh_sweep: a grid (any list) of gaits on every core, one result per gait (5.3.1, 5.3.2);
 * - lh_lateral: the lateral envelope of the body over one cycle (Fig. 9);
 * - lh_thrust_cycle: the four thrust components at every step of one cycle (Fig. 10; in 3-D
 *   lh_thrust_cycle3d);
 * - lh_record: the midline and thrust at a frame rate, and every period (animations, viewer).
 *
 * Like the rest of the library: no printing, no exit; only lh_sweep allocates (one lhData per
 * worker, before the first run). */
#ifndef LIGHTHILL_EXPERIMENTS_H
#define LIGHTHILL_EXPERIMENTS_H

#include "lighthill/lighthill.h"

#ifdef __cplusplus
extern "C" {
#endif
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility push(default)
#endif

/* Most midline vertices of model m: one per body and the tail tip (nbody + 1). */
int lh_midline_size(const lhModel* m);

/* The midline at the state d->q (valid after lh_data_reset, lh_step or lh_observe), head to
 * tail: the earth positions (x, y) of the frame origins O_j of the segments (bodies j with
 * m->body_segment[j], in order; O_0 is the nose), then the tail tip O_n + l_n s_n. arc (may be
 * NULL) gets each vertex's distance from the nose along the straight body, m (the tail tip's is
 * m->total_length for a chain of segments). Arrays hold lh_midline_size(m) entries. Returns the
 * number of vertices. */
int lh_midline(const lhModel* m, const lhData* d, double* x, double* y, double* arc);
/* The same with the heights z (m, earth frame, z up) of the vertices: a 3-D model's midline
 * (docs/3d.md); lh_midline gives its horizontal projection. z = 0 for a planar model. */
int lh_midline3d(const lhModel* m, const lhData* d, double* x, double* y, double* z, double* arc);

/* Called once per completed period. */
typedef void (*lhPeriodFn)(void* user, const lhPeriodStat* s);

/* What makes a run's speed not a cruising speed (lhExpResult.warnings, bits; lh_warning_name,
 * docs/file-formats.md, Warnings). The run itself succeeded: the numbers are what it gave. */
enum {
  LH_WARN_DRIFT = 1,     /* 3-D: the net weight (gravity minus buoyancy) did more work than the
                            motors over the last full period, weight_power > power_motor_positive
                            (and > 0): the robot sinks or rises, the speed is mostly a drift */
  LH_WARN_NO_MOTION = 2, /* the head ended the last full period where it started it (speed 0):
                            no direction, so no thrust along it, cost of transport or efficiency */
  LH_WARN_SPINNING = 4,  /* turning on a circle of radius below a tenth of the body length
                            (res.radius < 0.1 total_length): the speed is a chord of it */
  LH_WARN_STARTUP = 8,   /* the last full period [kT, (k+1)T] starts before 2 T + gait.ramp:
                            its speed is the start from rest's, not yet the cruising speed */
  LH_WARN_NO_POWER = 16  /* the motors' positive power over the last full period is about 0
                            (lhPeriodStat: cost of transport, energy per m, efficiency NaN) */
};
/* "drift", "no_motion", "spinning", "startup", "no_power" for one bit; NULL for another value. */
const char* lh_warning_name(int bit);

/* What lh_run_experiment reports. */
typedef struct lhExpResult {
  lhResult res;        /* what lh_run reports */
  lhPeriodStat last;   /* the last completed period (last.k = -1 and NaNs if none) */
  int torque_limited;  /* 1 if m->torque_limit > 0 and res.max_motor_torque > m->torque_limit:
                          the peak torque exceeds the servo limit (CLI/JSON exceeds_torque_limit;
                          with m->saturate the PD torque is cut, see last.saturated_fraction) */
  int warnings;        /* LH_WARN_* bits of the run (0 for a failed or short run) */
  double weight_power; /* -W vz over the last full period, W: the power of the net weight W =
                          sum of (m_j - rho_f V_j) g (N, down; lhModel.grav_f) at the depth rate
                          last.vz; > 0 when it drives the motion; 0 in the plane or neutral */
} lhExpResult;

/* lh_run(m, d, g, o, &r->res) with the per-period statistics: on_period (may be NULL) gets each
 * completed period. o->on_sample, if set, is still called as lh_run calls it. The trajectory and
 * r->res are exactly lh_run's. Returns what lh_run returns. */
int lh_run_experiment(const lhModel* m, lhData* d, const lhGait* g, const lhRunOpts* o,
                      lhPeriodFn on_period, void* user, lhExpResult* r);

/* The status word of a sweep cell: "ok"; "short" (the run ended before one full period, so it
 * has no speed); "diverged", "singular", "invalid" (lh_run_check refused the gait) or "error". */
const char* lh_sweep_status(const lhExpResult* r);

/* Called as each gait of a sweep finishes, never two at once (calls are serialised), in
 * completion order: i is the gait's index, r its result, d the worker's data (d->msg explains a
 * failure). A non-zero return stops the sweep: no further gait starts. */
typedef int (*lhSweepFn)(void* user, long i, const lhExpResult* r, const lhData* d);

/* Run gaits[0..n) from rest with the options o (o->on_sample and o->on_period must be NULL) on
 * `threads` worker threads (OpenMP; <= 0: all cores; 1 without OpenMP), one lhData per worker.
 * results (n entries, may be NULL) and on_done (may be NULL) get each gait's lh_run_experiment
 * result; a gait that fails does not stop the others (its result says why). Every result is
 * bitwise the same whatever the thread count. Returns LH_OK, LH_ERR_ARG (bad arguments, err
 * says which), LH_ERR_NOMEM, or LH_ERR_STOPPED when on_done stopped it. */
int lh_sweep(const lhModel* m, const lhGait* gaits, long n, const lhRunOpts* o, int threads,
             lhExpResult* results, lhSweepFn on_done, void* user, char* err, size_t errlen);
/* The size of a sweep every front end accepts (lh_sweep refuses more): 0 <= n <= LH_MAX_SWEEP
 * gaits; n is a double, as the product of a grid's axes may not fit a long. LH_ERR_ARG with a
 * message ("1e+08 gaits: too many (at most 10000000)"). */
#define LH_MAX_SWEEP 10000000L
int lh_sweep_size_check(double n, char* err, size_t errlen);

/* ---- batched runs: several gaits of one model in lockstep, vectorised across robots ---------- */

#define LH_BATCH_WIDTH 4        /* robots advanced together (the lanes of one AVX2 register) */
typedef struct lhBatch lhBatch; /* work space of lh_run_batch, opaque */

/* A batch's work space (NULL when out of memory) and its release. Its lane arrays are sized to
 * the model by lh_run_batch when a run starts (grown for a larger model than the last, kept
 * otherwise; never in a step). */
lhBatch* lh_batch_new(void);
void lh_batch_free(lhBatch* B);
/* 1 when lh_run_batch can run this model with these options: a planar model (every shipped one),
 * RK4, no per-run callbacks. */
int lh_batch_supported(const lhModel* m, const lhRunOpts* o);
/* Run gaits[0..n), 1 <= n <= LH_BATCH_WIDTH (all law, or all CPG), in lockstep: res[i] is bitwise
 * what lh_run_experiment(m, d, &gaits[i], o, NULL, NULL, &res[i]) gives (the same operations in
 * the same order per robot; the processor's vector width is chosen at run time). Each gait
 * stops as lh_run would (end, stop distance, divergence); lh_batch_lane(B, i) is then its lhData
 * with time, pose and msg (the rest of lhData is not kept). Returns LH_OK, or LH_ERR_ARG when
 * lh_batch_supported says no or an argument is bad, LH_ERR_NOMEM when the lanes cannot be sized
 * to m. */
int lh_run_batch(const lhModel* m, lhBatch* B, const lhGait* gaits, int n, const lhRunOpts* o,
                 lhExpResult* res);
const lhData* lh_batch_lane(const lhBatch* B, int i);

/* ---- robots stepped from a controller: n robots of one model in lockstep (docs/api.md) ------- */

/* n robots of one model, each with its own state, clock, gait, control mode and inputs, stepped
 * together by lh_batchsim_step: on the lanes of lh_run_batch (LH_BATCH_WIDTH robots a time, law
 * and CPG robots apart) where the model and the robot's mode allow it (lh_batch_supported, mode
 * LH_CTRL_GAIT), else by lh_step one robot after the other; on threads (OpenMP). Every robot's
 * state is bitwise what lh_step gives it alone, whatever the threads, the lanes and the other
 * robots. The caller reads and writes the arrays of lhBatchSimArrays between calls. */
typedef struct lhBatchSim lhBatchSim; /* opaque */

/* The batch's arrays, row i robot i (row-major, contiguous), owned by the batch: valid until
 * lh_batchsim_free. Inputs are read when a step or an observation starts. */
typedef struct lhBatchSimArrays {
  int n, nq, nmotor, njnt; /* robots, state entries (lh_state_size), motors, joints */
  double* q;               /* [n][nq] the states (lhData.q's layout) */
  double* time;            /* [n] the clocks, s */
  double* ctrl;            /* [n][nmotor] set points of motors 1..M, rad (LH_CTRL_SETPOINT) */
  double* tau;             /* [n][nmotor] torques of motors 1..M, N m (LH_CTRL_TORQUE) */
  int* mode;               /* [n] lhCtrlMode of each robot */
  lhGait* gait;            /* [n] each robot's gait (LH_CTRL_GAIT, LH_CTRL_IDEAL) */
  const int* status;       /* [n] LH_OK, or the lhStatus that froze the robot (read-only) */
} lhBatchSimArrays;

/* n >= 1 robots of a copy of m (finalized), all at rest with gait g (NULL: the model's), mode
 * LH_CTRL_GAIT, inputs 0; threads workers (0: OpenMP's default; 1 without OpenMP). *out gets it
 * (NULL on failure: LH_ERR_ARG, LH_ERR_MODEL for a gait the model refuses, LH_ERR_NOMEM; err
 * says which). */
int lh_batchsim_new(const lhModel* m, int n, const lhGait* g, int threads, lhBatchSim** out,
                    char* err, size_t errlen);
void lh_batchsim_free(lhBatchSim* B); /* NULL is fine */
lhBatchSimArrays lh_batchsim_arrays(lhBatchSim* B);
/* The model the batch runs (its copy). */
const lhModel* lh_batchsim_model(const lhBatchSim* B);
/* Workers (0: OpenMP's default) and whether the lanes are used (1, the default) or every robot
 * goes through lh_step (0: the same bits, slower; for tests). Allocates the workers' lanes (not in
 * a step). LH_ERR_ARG, LH_ERR_NOMEM (B unchanged). */
int lh_batchsim_configure(lhBatchSim* B, int threads, int lanes, char* err, size_t errlen);
/* nsteps >= 0 RK4 steps of dt seconds of every robot whose status is LH_OK and active[i] != 0
 * (active NULL: all), in lockstep; the others are left as they are. First
 * every such robot's mode (lh_ctrl_check) and, when its gait or dt changed since its last check,
 * its gait with dt (lh_run_check) are checked: a refusal returns LH_ERR_ARG, err naming the robot
 * and why, and steps none. A robot that fails a step (LH_ERR_DIVERGED: non-finite or blown-up
 * state; LH_ERR_SINGULAR) keeps its last good state and time, is frozen (status[i], its message
 * lh_batchsim_message), and the others go on. Returns LH_OK (whatever the robots did), LH_ERR_ARG
 * (dt not finite > 0, nsteps outside 0..LH_MAX_STEPS, a refusal) or LH_ERR_NOMEM. No
 * allocation. */
int lh_batchsim_step(lhBatchSim* B, double dt, long nsteps, const unsigned char* active, char* err,
                     size_t errlen);
/* Robots i with mask[i] != 0 (mask NULL: all) back to rest (lh_data_reset) with gait g (NULL:
 * each keeps its own), time 0, ctrl and tau rows 0, status LH_OK and no message; modes kept.
 * LH_ERR_ARG (err names the gait's field; nothing reset) for a gait the model refuses. */
int lh_batchsim_reset(lhBatchSim* B, const unsigned char* mask, const lhGait* g, char* err,
                      size_t errlen);
/* lh_observe of every robot at its state (out: n entries); a robot whose observation fails gets
 * NaN in every field (saturated -1). */
int lh_batchsim_observe(lhBatchSim* B, lhObs* out);
/* Robot i's lhData with the arrays' values for it (state, time, gait, mode, inputs) and the
 * outputs of its last evaluation; for reading (lh_midline, lh_head_pose, ...): the arrays stay
 * the batch's inputs. NULL for i out of range. */
lhData* lh_batchsim_robot(lhBatchSim* B, int i);
/* The message that froze robot i ("" while its status is LH_OK; NULL for i out of range). */
const char* lh_batchsim_message(const lhBatchSim* B, int i);

/* The lateral envelope over the cycle [K T, (K+1) T] (Fig. 9). */
typedef struct lhLateral {
  long cycle;          /* K */
  int np;              /* midline vertices (lh_midline) */
  long samples;        /* steps sampled in the cycle */
  double dir[2];       /* u: unit head displacement over the cycle */
  double head_mean[2]; /* mean head position over the cycle, m */
  /* the caller's arrays of cap >= lh_midline_size(m) entries each (lh_lateral allocates nothing):
   */
  int cap;
  double* arc;            /* each vertex's distance from the nose, straight, m */
  double* lat_max;        /* max |y| over the cycle, m */
  double* lat_half_range; /* (max y - min y) / 2 over the cycle, m */
  /* in 3-D (docs/3d.md, Outputs); a planar model: dir3 = (dir, 0), the rest 0 */
  double dir3[3];          /* u3: unit 3-D head displacement over the cycle */
  double head_mean_z;      /* mean head height over the cycle, m */
  double* vert_max;        /* [cap] max |v| over the cycle, m */
  double* vert_half_range; /* [cap] (max v - min v) / 2 over the cycle, m */
} lhLateral;

/* Swim from rest with gait g and step dt and measure, for each midline vertex, the lateral
 * displacement y = (p - h) . n from the mean swimming line (through h, the mean head position
 * over the cycle, along u, n = u rotated by +90 deg) at every step of cycle K. Runs the cycle
 * twice (once for u and h) and keeps nothing per step. d is the work space. out's arrays and cap
 * are the caller's (set them first). Returns LH_OK, an lh_run status (d->msg), or LH_ERR_ARG when
 * out's arrays are missing or too short, the cycle was not completed or the head did not move. */
int lh_lateral(const lhModel* m, lhData* d, const lhGait* g, double dt, long cycle, lhLateral* out);
/* On a 3-D model lh_lateral also measures the vertical displacement v = (p - h3) . w of each
 * vertex p (lh_midline3d) from the 3-D mean swimming line: through h3 = (head_mean, head_mean_z),
 * the mean 3-D head position, along u3 (dir3); w = u3 x n, n = (-dir[1], dir[0], 0) the
 * horizontal normal of the lateral displacement y = (p - h3) . n (which is the same y as in the
 * plane); w is the unit vector across the swimming line in the vertical plane through it, up
 * ((0, 0, 1) when u3 is horizontal). */

/* The number of samples lh_thrust_cycle gives for one cycle: an upper bound to size its arrays. */
long lh_cycle_samples(const lhGait* g, double dt);
/* What lh_lateral and lh_thrust_cycle(3d) measure (they call it; front ends call it before they
 * size arrays with lh_cycle_samples): lh_run_check(m, g, dt), a cycle K = cycle in
 * 0..LH_MAX_CYCLE, a run to the end of cycle K ((K + 1) T + 2 dt) of at most LH_MAX_STEPS steps,
 * and a cycle of at most LH_MAX_CYCLE_STEPS steps (T / dt; lh_thrust_cycle keeps every one).
 * LH_ERR_ARG with a message that starts with the field ("cycle:", "dt:" or lh_run_check's). */
#define LH_MAX_CYCLE 100000L
#define LH_MAX_CYCLE_STEPS 1e7
int lh_cycle_check(const lhModel* m, const lhGait* g, double dt, long cycle, char* err,
                   size_t errlen);

/* Swim from rest and record, at every step with K T < t <= (K+1) T (the steps of cycle K), the
 * time t[k] and the four thrust components (lhObs.thrust: reactive body, caudal, lateral drag,
 * axial drag) projected on u, the unit head displacement over the cycle: thrust[4 k + c], N.
 * cap is the arrays' capacity (lh_cycle_samples); *ns gets the number of samples and dir u.
 * Runs the cycle twice (once for u). Returns as lh_lateral. */
int lh_thrust_cycle(const lhModel* m, lhData* d, const lhGait* g, double dt, long cycle, long cap,
                    double* t, double* thrust, long* ns, double dir[2]);
/* The same in 3-D (docs/3d.md): the four thrust forces projected on u3, the unit 3-D head
 * displacement over the cycle (lhPeriodStat.dir3), in thrust[4 k + c], and their vertical (earth
 * z, up) components lhObs.thrust_z in thrust_z[4 k + c] (may be NULL), N; dir3 (may be NULL) gets
 * u3. lh_thrust_cycle projects a 3-D model's forces on the horizontal u. A planar model gives
 * lh_thrust_cycle's thrust bitwise, thrust_z 0 and u3 = (u, 0). */
int lh_thrust_cycle3d(const lhModel* m, lhData* d, const lhGait* g, double dt, long cycle, long cap,
                      double* t, double* thrust, double* thrust_z, long* ns, double dir3[3]);

/* ---- recordings: what an animation or the viewer draws ------------------------------------ */

/* A recording's arrays (the caller's: lh_record allocates nothing) and what lh_record put there.
 * Frame k is the first sample at or after k interval - dt/2 (RK4: the nearest step; DP54: the
 * dense output at a multiple of dt), k = 0 the state at rest. */
typedef struct lhRecording {
  double interval;       /* seconds between frames, finite, >= the run's dt */
  long cap;              /* frames the arrays hold (lh_record_frames); later frames are dropped */
  double* t;             /* [cap] time of frame k, s */
  double* x;             /* [cap stride] midline vertex p of frame k at k stride + p
                            (lh_midline, head to tail; NaN past np), earth frame, m */
  double* y;             /* [cap stride] the same for y, m */
  double* thrust;        /* [8 cap] or NULL: lhObs.thrust of frame k at 8 k + 2 c + (0: x, 1: y),
                            c = LH_THRUST_REACTIVE..LH_THRUST_AXIAL, earth frame, N */
  long pcap;             /* periods the array holds (0: none kept) */
  lhPeriodStat* periods; /* [pcap] or NULL: every completed period in order */
  int np;                /* out: midline vertices of each frame */
  long n;                /* out: frames recorded */
  long nperiods;         /* out: periods completed (those past pcap are counted, not kept) */
  double* z;             /* [cap stride] or NULL: the heights of the vertices
                            (lh_midline3d; 0 for a planar model), earth frame, z up, m */
  int stride;            /* entries per frame in x, y and z, >= lh_midline_size(m) */
} lhRecording;

/* Frames of a run of `duration` seconds at one frame every `interval` seconds, the one at t = 0
 * included: floor(duration / interval) + 1; 0 for a bad argument or more than 1e9. */
long lh_record_frames(double duration, double interval);

/* lh_run_experiment(m, d, g, o, NULL, NULL, r) that records rec's frames and periods on the way
 * (the trajectory and r are the same, but for r->res.rhs_evals, which counts the observation at
 * every step; o->on_sample and o->on_period, if set, are still called,
 * on_sample at every step). LH_ERR_ARG (d->msg says why) for an interval below o->dt or missing
 * arrays; else what lh_run returns. */
int lh_record(const lhModel* m, lhData* d, const lhGait* g, const lhRunOpts* o, lhRecording* rec,
              lhExpResult* r);

#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility pop
#endif
#ifdef __cplusplus
}
#endif
#endif /* LIGHTHILL_EXPERIMENTS_H */
