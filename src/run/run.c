/* SPDX-License-Identifier: MIT */
/* Runs and per-run metrics: cruising speed (docs/conventions.md, Cruising speed), period-mean
 * thrust split (Fig. 10), peak motor torque, turning radius by a least-squares circle fit
 * (section 5.3.2). */
#include "internal.h"
#include "dynamics/spatial.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

lhRunOpts lh_run_opts_default(void) {
  lhRunOpts o;
  memset(&o, 0, sizeof(o));
  o.duration = 10.0;
  o.dt = 5e-4;
  o.every = 1;
  o.integrator = LH_INT_RK4;
  o.rtol = LH_DP54_RTOL;
  o.atol = LH_DP54_ATOL;
  return o;
}

void lh_period_stat_none(lhPeriodStat* s) {
  s->k = -1;
  s->t_end = s->speed = s->speed_head = s->max_motor_torque = NAN;
  s->dir[0] = s->dir[1] = NAN;
  s->power_motor = s->power_motor_positive = s->power_drag = s->power_caudal = NAN;
  s->power_spring = s->cost_of_transport = s->energy_per_m = s->efficiency = NAN;
  s->saturated_fraction = NAN;
  s->vz = s->pitch = NAN;
  s->dir3[0] = s->dir3[1] = s->dir3[2] = NAN;
  s->speed_water = NAN;
  s->roll = NAN;
  s->ground_normal = s->ground_friction = NAN;
}

/* The head's pitch (Z-Y-X, as lh_head_pose: asin of minus the earth z component of s_0) from the
 * quaternion q = (w, x, y, z), not necessarily of unit norm. */
static double quat_pitch(const double* q) {
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  const double sp = n2 > 0 ? 2 * (q[0] * q[2] - q[1] * q[3]) / n2 : 0;
  return asin(sp > 1 ? 1 : sp < -1 ? -1 : sp);
}

/* The head's roll (Z-Y-X, as lh_head_pose: atan2(2 (w x + y z), 1 - 2 (x^2 + y^2))) from q. */
static double quat_roll(const double* q) {
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (!(n2 > 0)) return 0;
  return atan2(2 * (q[0] * q[1] + q[2] * q[3]), n2 - 2 * (q[1] * q[1] + q[2] * q[2]));
}

int lh_motor_power_defined(const lhPeriodStat* s) {
  const double P = s->power_motor_positive;
  return P > 1e-12 && P > 1e-6 * (fabs(s->power_drag) + fabs(s->power_caudal));
}

void lh_metrics_init(lhMetrics* mt, const lhModel* m, const lhData* d) {
  memset(mt, 0, sizeof(*mt));
  mt->period = 1.0 / d->gait.freq;
  mt->t_start_fit = 3 * mt->period;
  mt->p0[0] = mt->pk[0] = mt->pk_prev[0] = d->q[0];
  mt->p0[1] = mt->pk[1] = mt->pk_prev[1] = d->q[1];
  mt->tprev = d->time;
  mt->xprev[0] = d->q[0];
  mt->xprev[1] = d->q[1];
  mt->fit_stride = 1;
  mt->weight = m->total_mass * LH_STANDARD_GRAVITY;
  mt->vq = 3;
  mt->zq = -1;
  lh_period_stat_none(&mt->last);
  if (m->dim3 && lh_current_active(m, d)) lh_metrics_water_init(mt, m, d);
}

static void fit_push(lhMetrics* mt, double x, double y) {
  if (mt->fit_seen++ % mt->fit_stride) return;
  if (mt->nfit == LH_FITMAX) { /* full: keep every other sample, halve the rate */
    for (int i = 0; i < LH_FITMAX / 2; i++) {
      mt->fit_x[i] = mt->fit_x[2 * i];
      mt->fit_y[i] = mt->fit_y[2 * i];
    }
    mt->nfit = LH_FITMAX / 2;
    mt->fit_stride *= 2;
    mt->fit_seen = 1;
  }
  mt->fit_x[mt->nfit] = x;
  mt->fit_y[mt->nfit] = y;
  mt->nfit++;
}

/* Called after each step with the observables at the new time d->time; dt is the step. */
int lh_metrics_update(lhMetrics* mt, const lhData* d, const lhObs* o, double dt) {
  const double t = d->time, T = mt->period;
  int done = 0;
  /* the sample at t stands for [t - dt, t] (rectangle rule, one sample per step) */
  for (int c = 0; c < 4; c++)
    for (int k = 0; k < 2; k++) mt->thr_sum[c][k] += o->thrust[c][k] * dt;
  mt->vsum[0] += d->q[mt->vq] * dt;
  mt->vsum[1] += d->q[mt->vq + 1] * dt;
  if (mt->zq >= 0) {
    mt->vsumz += d->q[mt->vq + 2] * dt;
    mt->pitch_sum += quat_pitch(d->q + 3) * dt;
    mt->roll_sum += quat_roll(d->q + 3) * dt;
  }
  if (o->max_motor_torque > mt->tmax_cur) mt->tmax_cur = o->max_motor_torque;
  mt->esum[0] += o->p_motor * dt;
  mt->esum[1] += o->p_motor_positive * dt;
  mt->esum[2] += o->p_drag * dt;
  mt->esum[3] += o->p_caudal * dt;
  mt->esum[4] += o->p_spring * dt;
  mt->gsum[0] += o->ground_normal * dt; /* docs/conventions.md, Ground contact */
  mt->gsum[1] += o->ground_friction * dt;
  if (o->saturated) mt->sat_sum += dt;
  mt->dur_sum += dt;
  if (mt->water) lh_metrics_water(mt, d);
  double tb = (mt->kdone + 1) * T; /* next period boundary */
  if (t >= tb - 1e-9 * T) {
    /* head position at the boundary, linear between the two samples around it */
    double w = (t - mt->tprev) > 0 ? (tb - mt->tprev) / (t - mt->tprev) : 1;
    if (w > 1) w = 1;
    mt->pk_prev[0] = mt->pk[0];
    mt->pk_prev[1] = mt->pk[1];
    mt->pk[0] = mt->xprev[0] + w * (d->q[0] - mt->xprev[0]);
    mt->pk[1] = mt->xprev[1] + w * (d->q[1] - mt->xprev[1]);
    if (mt->zq >= 0) {
      mt->zk_prev = mt->zk;
      mt->zk = mt->zprev + w * (d->q[mt->zq] - mt->zprev);
    }
    for (int c = 0; c < 4; c++)
      for (int k = 0; k < 2; k++) {
        mt->thr_last[c][k] = mt->thr_sum[c][k] / T;
        mt->thr_sum[c][k] = 0;
      }
    /* docs/conventions.md, Cruising speed: earth-frame head displacement over the period, divided
     * by T */
    lhPeriodStat* s = &mt->last;
    double dx = mt->pk[0] - mt->pk_prev[0], dy = mt->pk[1] - mt->pk_prev[1];
    double L = sqrt(dx * dx + dy * dy);
    s->k = mt->kdone;
    s->t_end = t;
    s->speed = L / T;
    s->dir[0] = L > 0 ? dx / L : NAN;
    s->dir[1] = L > 0 ? dy / L : NAN;
    double vx = mt->vsum[0] / T, vy = mt->vsum[1] / T;
    s->speed_head = sqrt(vx * vx + vy * vy);
    s->vz = s->pitch = s->roll = 0; /* a planar model stays at z = 0, level */
    s->dir3[0] = s->dir[0], s->dir3[1] = s->dir[1], s->dir3[2] = 0;
    if (mt->zq >= 0) { /* a 3-D model: the 3-D displacement and head velocity (docs/3d.md) */
      const double dz = mt->zk - mt->zk_prev, vz = mt->vsumz / T;
      const double L3 = sqrt(dx * dx + dy * dy + dz * dz);
      s->speed = L3 / T;
      s->speed_head = sqrt(vx * vx + vy * vy + vz * vz);
      s->vz = dz / T;
      s->pitch = mt->pitch_sum / T;
      s->roll = mt->roll_sum / T;
      for (int k = 0; k < 3; k++) s->dir3[k] = L3 > 0 ? (k == 0 ? dx : k == 1 ? dy : dz) / L3 : NAN;
      mt->vsumz = mt->pitch_sum = mt->roll_sum = 0;
    }
    s->speed_water = s->speed;
    if (mt->water) { /* docs/conventions.md, Currents: through the water */
      const double dz = mt->zk - mt->zk_prev, dp[3] = {dx, dy, dz};
      double s2 = 0;
      for (int k = 0; k < 3; k++) {
        mt->wk_prev[k] = mt->wk[k];
        mt->wk[k] = mt->wprev[k] + w * (mt->wnow[k] - mt->wprev[k]);
        const double e = dp[k] - (mt->wk[k] - mt->wk_prev[k]);
        s2 += e * e;
      }
      s->speed_water = sqrt(s2) / T;
    }
    s->max_motor_torque = mt->tmax_cur;
    /* docs/conventions.md, Power and energy */
    s->power_motor = mt->esum[0] / T;
    s->power_motor_positive = mt->esum[1] / T;
    s->power_drag = mt->esum[2] / T;
    s->power_caudal = mt->esum[3] / T;
    s->power_spring = mt->esum[4] / T;
    s->ground_normal = mt->gsum[0] / T;
    s->ground_friction = mt->gsum[1] / T;
    mt->gsum[0] = mt->gsum[1] = 0;
    s->saturated_fraction = mt->dur_sum > 0 ? mt->sat_sum / mt->dur_sum : 0;
    const double v = s->speed, P = s->power_motor_positive;
    const int moving = v > 0 && isfinite(v) && lh_motor_power_defined(s);
    s->cost_of_transport = moving && mt->weight > 0 ? P / (mt->weight * v) : NAN;
    s->energy_per_m = moving ? P / v : NAN;
    double F = NAN;
    if (isfinite(s->dir[0]))
      F = mt->thr_last[LH_THRUST_CAUDAL][0] * s->dir[0] +
          mt->thr_last[LH_THRUST_CAUDAL][1] * s->dir[1] +
          (mt->thr_last[LH_THRUST_LATERAL][0] * s->dir[0] +
           mt->thr_last[LH_THRUST_LATERAL][1] * s->dir[1]);
    s->efficiency = moving && P > 0 ? v * F / P : NAN;
    for (int k = 0; k < 5; k++) mt->esum[k] = 0;
    mt->sat_sum = mt->dur_sum = 0;
    mt->vsum[0] = mt->vsum[1] = 0;
    mt->tmax_cur = 0;
    mt->kdone++;
    done = 1;
  }
  if (t >= mt->t_start_fit - 1e-9 * T) fit_push(mt, d->q[0], d->q[1]);
  mt->tprev = t;
  mt->xprev[0] = d->q[0];
  mt->xprev[1] = d->q[1];
  if (mt->zq >= 0) mt->zprev = d->q[mt->zq];
  return done;
}

void lh_metrics_result(const lhMetrics* mt, const lhData* d, lhResult* res) {
  memset(res, 0, sizeof(*res));
  res->t_end = d->time;
  res->x = d->q[0];
  res->y = d->q[1];
  res->yaw = d->q[2];
  res->periods = mt->kdone;
  res->speed = res->speed_head = NAN;
  res->radius = NAN;
  res->center[0] = res->center[1] = NAN;
  res->dir[0] = res->dir[1] = NAN;
  for (int c = 0; c < 4; c++) res->thrust[c] = NAN;
  res->max_motor_torque = NAN;
  if (mt->kdone >= 1) {
    const lhPeriodStat* s = &mt->last;
    res->speed = s->speed;
    res->speed_head = s->speed_head;
    res->dir[0] = s->dir[0];
    res->dir[1] = s->dir[1];
    if (isfinite(s->dir[0]))
      for (int c = 0; c < 4; c++)
        res->thrust[c] = mt->thr_last[c][0] * s->dir[0] + mt->thr_last[c][1] * s->dir[1];
    res->max_motor_torque = s->max_motor_torque;
  }
  if (mt->nfit >= 3) {
    double xc, yc, R;
    if (lh_circle_fit(mt->fit_x, mt->fit_y, mt->nfit, &xc, &yc, &R) == LH_OK) {
      res->radius = R;
      res->center[0] = xc;
      res->center[1] = yc;
    } else {
      res->radius = INFINITY;
    }
  }
}

/* The longest stable RK4 step of the joints: 1 / |lambda| of the fastest joint mode
 * H_j s^2 + c s + k = 0, with H_j the articulated inertias of the straight body at rest
 * (section 4.2; lh_rest_inertias). */
double lh_stable_dt(const lhModel* m, int* joint) {
  /* H_j on the stack for up to 128 bodies, else on the heap (lh_stable_dt is no step); NaN when
   * out of memory */
  double Hs[128], best = INFINITY;
  double* H = m->nbody <= 128 ? Hs : malloc(sizeof(double) * (size_t)m->nbody);
  if (!H) {
    if (joint) *joint = 0;
    return NAN;
  }
  int jb = 0;
  lh_rest_inertias(m, H);
  for (int j = 1; j <= m->njnt; j++) {
    const int motor = m->jnt_kind[j] == LH_JOINT_MOTOR;
    const double k = motor ? m->jnt_kp[j] : m->jnt_ke[j], c = motor ? m->jnt_kd[j] : m->jnt_de[j];
    if (!(H[j] > 0) || (k <= 0 && c <= 0)) continue;
    /* |lambda| of the fastest root of H s^2 + c s + k = 0 */
    double disc = c * c - 4 * H[j] * k;
    double lam = disc >= 0 ? (c + sqrt(disc)) / (2 * H[j]) : sqrt(k / H[j]);
    double h = 1 / lam;
    if (h < best) best = h, jb = j;
  }
  if (joint) *joint = jb;
  if (H != Hs) free(H);
  return best;
}

int lh_gait_model_check(const lhModel* m, const lhGait* g, char* err, size_t errlen) {
  if (!m || !g) return LH_ERR_ARG;
  /* a motor's law is that of the largest component of its joint axis, ties to yaw, then pitch
   * (docs/3d.md, Gaits) */
  int nlaw[2] = {0, 0}; /* pitch motors, roll motors */
  for (int j = 1; j <= m->njnt; j++) {
    const double x = fabs(m->jnt_a[j][0]), y = fabs(m->jnt_a[j][1]), z = fabs(m->jnt_a[j][2]);
    nlaw[0] += m->jnt_motor[j] && y > z && y >= x;
    nlaw[1] += m->jnt_motor[j] && x > z && x > y;
  }
  const double v[8] = {g->pitch_amp, g->pitch_waves, g->pitch_offset, g->pitch_phase,
                       g->roll_amp,  g->roll_waves,  g->roll_offset,  g->roll_phase};
  static const char* const name[8] = {"pitch_amp", "pitch_waves", "pitch_offset", "pitch_phase",
                                      "roll_amp",  "roll_waves",  "roll_offset",  "roll_phase"};
  if (g->cpg_axes) { /* the per-axis CPG: a pitch (roll) chain needs pitch (roll) motors */
    const double c[6] = {g->cpg_pitch_amp, g->cpg_pitch_lag, g->cpg_pitch_offset,
                         g->cpg_roll_amp,  g->cpg_roll_lag,  g->cpg_roll_offset};
    static const char* const cn[6] = {"cpg_pitch_amp", "cpg_pitch_lag", "cpg_pitch_offset",
                                      "cpg_roll_amp",  "cpg_roll_lag",  "cpg_roll_offset"};
    for (int k = 0; k < 6; k++)
      if (c[k] != 0 && !nlaw[k / 3]) {
        if (err && errlen)
          snprintf(err, errlen,
                   "gait %s: %g deg, but the model %s has no %s motor (no joint axis along %s; "
                   "docs/3d.md): the CPG chain would be empty",
                   cn[k], c[k] * 180 / M_PI, m->name, k < 3 ? "pitch" : "roll", k < 3 ? "y" : "x");
        return LH_ERR_ARG;
      }
  }
  if (g->cpg_axes && !nlaw[0] && !nlaw[1]) {
    if (err && errlen)
      snprintf(err, errlen,
               "gait cpg_axes: the model %s has no pitch or roll motor: its CPG is one chain "
               "(cpg_axes = 0; docs/3d.md, CPG for every motor)",
               m->name);
    return LH_ERR_ARG;
  }
  for (int k = 0; k < 8; k++)
    if (v[k] != 0 && !nlaw[k / 4]) {
      if (err && errlen)
        snprintf(err, errlen,
                 "gait %s: %g%s, but the model %s has no %s motor (no joint axis along %s; "
                 "docs/3d.md): the law would be ignored",
                 name[k], k % 4 == 1 ? v[k] : v[k] * 180 / M_PI, k % 4 == 1 ? "" : " deg", m->name,
                 k < 4 ? "pitch" : "roll", k < 4 ? "y" : "x");
      return LH_ERR_ARG;
    }
  return LH_OK;
}

int lh_run_limits_check(const lhRunOpts* o, char* err, size_t errlen) {
  char buf[LH_ERRLEN];
  int st = LH_ERR_ARG;
  if (!o)
    snprintf(buf, sizeof(buf), "run options: NULL");
  else if (!(o->duration > 0) || !isfinite(o->duration))
    snprintf(buf, sizeof(buf), "duration: %g s must be a finite number > 0", o->duration);
  else if (o->duration > LH_MAX_DURATION)
    snprintf(buf, sizeof(buf), "duration: %g s is too long (at most %g s)", o->duration,
             LH_MAX_DURATION);
  else if (!(o->dt > 0) || !isfinite(o->dt))
    snprintf(buf, sizeof(buf), "dt: %g s must be a finite number > 0", o->dt);
  else if (o->dt > o->duration)
    snprintf(buf, sizeof(buf), "dt: %g s is longer than the run (duration %g s)", o->dt,
             o->duration);
  else if (o->duration / o->dt > LH_MAX_STEPS)
    snprintf(buf, sizeof(buf), "duration/dt: %g steps is too many (at most %.0f)",
             o->duration / o->dt, LH_MAX_STEPS);
  else if (!(o->stop_distance >= 0) || !(o->stop_distance <= LH_MAX_DISTANCE))
    snprintf(buf, sizeof(buf), "stop_distance: %g m must be in [0, %g] m (0: never stop)",
             o->stop_distance, LH_MAX_DISTANCE);
  else
    st = LH_OK;
  if (st && err && errlen) snprintf(err, errlen, "%s", buf);
  return st;
}

int lh_ctrl_check(const lhModel* m, int mode, char* err, size_t errlen) {
  if (!m) return LH_ERR_ARG;
  if (mode != LH_CTRL_GAIT && mode != LH_CTRL_SETPOINT && mode != LH_CTRL_TORQUE &&
      mode != LH_CTRL_IDEAL) {
    if (err && errlen)
      snprintf(err, errlen,
               "control mode: %d is none of gait (0), setpoint (1), torque (2), ideal (3)", mode);
    return LH_ERR_ARG;
  }
  return LH_OK;
}

int lh_run_check(const lhModel* m, const lhGait* g, double dt, char* err, size_t errlen) {
  char buf[LH_ERRLEN];
  int st = lh_gait_check(g, buf, sizeof(buf));
  if (!st) st = lh_gait_model_check(m, g, buf, sizeof(buf));
  if (!st && !(dt > 0 && isfinite(dt))) {
    snprintf(buf, sizeof(buf), "dt: %g s must be a finite number > 0", dt);
    st = LH_ERR_ARG;
  }
  if (!st && 1.0 / g->freq < LH_MIN_STEPS_PER_PERIOD * dt) {
    snprintf(buf, sizeof(buf),
             "gait freq: the period 1/%g Hz = %g s is not resolved by steps of dt = %g s (at "
             "least %d steps a period): use dt <= %g s or a lower freq",
             g->freq, 1.0 / g->freq, dt, LH_MIN_STEPS_PER_PERIOD,
             1.0 / g->freq / LH_MIN_STEPS_PER_PERIOD);
    st = LH_ERR_ARG;
  }
  if (!st) {
    int j;
    double hs = lh_stable_dt(m, &j);
    if (dt > hs) {
      const int motor = m->jnt_kind[j] == LH_JOINT_MOTOR;
      snprintf(buf, sizeof(buf),
               "dt: %g s does not resolve the fastest mode of joint %d (%s, %s = %g, %s = %g, "
               "|lambda| = %.4g 1/s at rest; RK4 needs dt |lambda| <= 1): use dt <= %.3g s",
               dt, j, motor ? "motor" : "spring", motor ? "K_p" : "K_e",
               motor ? m->jnt_kp[j] : m->jnt_ke[j], motor ? "K_d" : "D_e",
               motor ? m->jnt_kd[j] : m->jnt_de[j], 1 / hs, hs);
      st = LH_ERR_ARG;
    }
  }
  if (!st) st = lh_ground_dt_check(m, dt, buf, sizeof(buf));
  if (st && err && errlen) snprintf(err, errlen, "%s", buf);
  return st ? LH_ERR_ARG : LH_OK;
}

int lh_run_check_opts(const lhModel* m, const lhGait* g, const lhRunOpts* o, char* err,
                      size_t errlen) {
  if (!m || !g || !o) return LH_ERR_ARG;
  if (o->servo != LH_SERVO_PD && o->servo != LH_SERVO_IDEAL) {
    if (err && errlen)
      snprintf(err, errlen, "servo: %d is neither LH_SERVO_PD (0) nor LH_SERVO_IDEAL (1)",
               o->servo);
    return LH_ERR_ARG;
  }
  if (o->integrator == LH_INT_RK4) return lh_run_check(m, g, o->dt, err, errlen);
  char buf[LH_ERRLEN];
  int st = LH_OK;
  if (o->integrator != LH_INT_DP54) {
    snprintf(buf, sizeof(buf), "integrator: %d is neither LH_INT_RK4 (0) nor LH_INT_DP54 (1)",
             o->integrator);
    st = LH_ERR_ARG;
  }
  if (!st) st = lh_gait_check(g, buf, sizeof(buf));
  if (!st) st = lh_gait_model_check(m, g, buf, sizeof(buf));
  if (!st) st = lh_tol_check(o->rtol, o->atol, buf, sizeof(buf));
  if (!st && !(o->dt > 0 && isfinite(o->dt))) {
    snprintf(buf, sizeof(buf), "dt: %g s must be a finite number > 0", o->dt);
    st = LH_ERR_ARG;
  }
  if (!st && 1.0 / g->freq < LH_MIN_STEPS_PER_PERIOD * o->dt) {
    snprintf(buf, sizeof(buf),
             "gait freq: the period 1/%g Hz = %g s is not resolved by samples every dt = %g s "
             "(at least %d a period): use dt <= %g s or a lower freq",
             g->freq, 1.0 / g->freq, o->dt, LH_MIN_STEPS_PER_PERIOD,
             1.0 / g->freq / LH_MIN_STEPS_PER_PERIOD);
    st = LH_ERR_ARG;
  }
  if (st && err && errlen) snprintf(err, errlen, "%s", buf);
  return st ? LH_ERR_ARG : LH_OK;
}

/* lh_run with LH_INT_DP54: the state reaches each sample time t_k = k dt by dense output of the
 * adaptive step that covers it; at each sample everything is as in the RK4 loop of lh_run (the
 * observation, the metrics with the sample interval dt, the callbacks, the stop distance). Steps
 * of at least dt end on a sample time, where the step's last stage (FSAL) is that sample's
 * evaluation: its observables are taken from it, and the pipeline is evaluated again there only
 * when a callback will see d (so that d's outputs belong to the sample, as with RK4) or the run
 * ends. The integrator's own state (y0, stages) lives in a stack struct; d->q holds the sample. */
static int run_dp54(const lhModel* m, lhData* d, const lhRunOpts* o, lhMetrics* mt, long* evals,
                    long* steps, long* rejected) {
  lhDp54 w; /* its arrays in d's scratch */
  lh_dp54_bind(&w, d);
  lhObs ob, ob_end;
  double* qdot = d->work->run_qdot;
  const int full = o->on_sample != NULL; /* energies and impulse only for a callback */
  const long nsteps = (long)floor(o->duration / o->dt + 1e-9);
  const double t_end = (double)nsteps * o->dt;
  const int every = o->every > 0 ? o->every : 1;
  w.nq = d->nq;
  w.t0 = w.t1 = 0;
  w.evals = w.steps = w.rejected = 0;
  w.err = 0;
  w.worst = 0;
  memcpy(w.y0, d->q, (size_t)w.nq * sizeof(double));
  /* the observation at t = 0 is the first stage of the first step */
  int st = lh_observe_qdot(m, d, &ob, w.k[0], full);
  w.evals++;
  int stop = st == LH_OK && o->on_sample && o->on_sample(o->user, m, d, &ob);
  double h = 0, err_prev = 0;
  if (st == LH_OK && !stop && nsteps > 0) h = lh_dp54_initial_h(m, d, &w, o->rtol, o->atol, t_end);
  long k = 1; /* next sample */
  while (st == LH_OK && !stop && k <= nsteps) {
    st = lh_dp54_advance(m, d, &w, &h, &err_prev, o->rtol, o->atol, t_end, o->dt);
    if (st) break;
    /* d's outputs are those of the last stage, at (t1, y1) */
    lh_observe_outputs(m, d, w.y1, &ob_end, full);
    for (; k <= nsteps; k++) {
      const double tk = (double)k * o->dt;
      if (tk > w.t1) break;
      const int cb = o->on_sample && (k % every == 0 || k == nsteps);
      if (tk == w.t1) {
        memcpy(d->q, w.y1, (size_t)w.nq * sizeof(double));
        d->time = tk;
        if (cb || k == nsteps) {
          st = lh_observe_qdot(m, d, &ob, qdot, full);
          w.evals++;
        } else {
          ob = ob_end;
        }
      } else {
        lh_dp54_dense(&w, (tk - w.t0) / w.h, d->q);
        d->time = tk;
        st = lh_observe_qdot(m, d, &ob, qdot, full);
        w.evals++;
      }
      if (st) break;
      if (lh_metrics_update(mt, d, &ob, o->dt) && o->on_period) o->on_period(o->user, &mt->last);
      if (cb && o->on_sample(o->user, m, d, &ob)) {
        stop = 1;
        break;
      }
      if (o->stop_distance > 0 &&
          hypot(d->q[0] - mt->p0[0], d->q[1] - mt->p0[1]) >= o->stop_distance) {
        stop = 1;
        break;
      }
    }
    /* FSAL: the last stage is the first of the next step */
    w.t0 = w.t1;
    memcpy(w.y0, w.y1, (size_t)w.nq * sizeof(double));
    memcpy(w.k[0], w.k[6], (size_t)w.nq * sizeof(double));
  }
  *evals = w.evals;
  *steps = w.steps;
  *rejected = w.rejected;
  return st;
}

int lh_run(const lhModel* m, lhData* d, const lhGait* g, const lhRunOpts* o, lhResult* res) {
  if (!m || !d || !o || !res || !m->finalized) return LH_ERR_ARG;
  lhMetrics mt;
  const lhGait* gg = g ? g : &m->gait;
  int st = LH_OK;
  if (!(o->dt > 0) || !(o->duration > 0) || o->dt > o->duration || !isfinite(o->duration)) {
    snprintf(d->msg, sizeof(d->msg), "run: need 0 < dt <= duration (dt = %g s, duration = %g s)",
             o->dt, o->duration);
    st = LH_ERR_ARG;
  }
  if (!st) st = lh_run_check_opts(m, gg, o, d->msg, sizeof(d->msg));
  if (!st && d->work && d->work->cur_fn && !m->dim3) {
    snprintf(d->msg, sizeof(d->msg),
             "current callback: the model runs on the planar kernel, which has no currents "
             "(lh_model_set_force3d: the 3-D path)");
    st = LH_ERR_ARG;
  }
  if (!st) st = lh_data_reset(m, d, gg);
  if (!st && o->servo == LH_SERVO_IDEAL) {
    /* docs/conventions.md, Ideal servo: the motors start on their set points (at rest when the
     * gait has a ramp) */
    d->ctrl_mode = LH_CTRL_IDEAL;
    double* qs = d->q + (m->dim3 ? LH_Q3_SHIFT : 0); /* the joint and CPG blocks */
    lh_control(m, d, 0, qs, NULL);
    for (int j = 1; j <= m->njnt; j++)
      if (m->jnt_kind[j] == LH_JOINT_MOTOR) {
        qs[LH_Q_R + j - 1] = d->rd[m->jnt_motor[j]];
        qs[lh_q_rdot(m) + j - 1] = d->rd_dot[m->jnt_motor[j]];
      }
  }
  if (st) { /* refused before the start: no period, no pose, and the status */
    memset(res, 0, sizeof(*res));
    res->x = res->y = res->yaw = res->speed = res->speed_head = NAN;
    res->dir[0] = res->dir[1] = res->center[0] = res->center[1] = NAN;
    for (int c = 0; c < 4; c++) res->thrust[c] = NAN;
    res->max_motor_torque = res->radius = NAN;
    res->status = st;
    return st;
  }
  lh_metrics_init(&mt, m, d);
  if (m->dim3) { /* the 3-D layout; the speeds in 3-D */
    mt.vq = LH_Q3_TWIST;
    mt.zq = 2;
    mt.zk = mt.zk_prev = mt.zprev = d->q[2];
  }
  if (o->integrator == LH_INT_DP54) {
    long evals, steps, rejected;
    st = run_dp54(m, d, o, &mt, &evals, &steps, &rejected);
    lh_metrics_result(&mt, d, res);
    if (m->dim3) { /* the head's yaw (Z-Y-X) from its quaternion */
      double R[9];
      lh_quat_to_rot(d->q + 3, R);
      res->yaw = atan2(R[3], R[0]);
    }
    res->status = st;
    res->rhs_evals = evals;
    res->steps = steps;
    res->rejected = rejected;
    return st;
  }
  long steps = 0;
  lhObs ob;
  const int full = o->on_sample != NULL; /* energies and impulse only for a callback */
  double* qdot = d->work->run_qdot; /* the observation's qdot is the next step's first RK4 stage */
  const long nsteps = (long)floor(o->duration / o->dt + 1e-9);
  const int every = o->every > 0 ? o->every : 1;
  st = lh_observe_qdot(m, d, &ob, qdot, full);
  int stop = st == LH_OK && o->on_sample && o->on_sample(o->user, m, d, &ob);
  for (long i = 0; st == LH_OK && !stop && i < nsteps; i++) {
    st = lh_step_k0(m, d, o->dt, qdot);
    if (st) break;
    steps++;
    d->time = (double)(i + 1) * o->dt; /* no drift of the clock */
    st = lh_observe_qdot(m, d, &ob, qdot, full);
    if (st) break;
    if (lh_metrics_update(&mt, d, &ob, o->dt) && o->on_period) o->on_period(o->user, &mt.last);
    if (o->on_sample && ((i + 1) % every == 0 || i + 1 == nsteps) &&
        o->on_sample(o->user, m, d, &ob))
      break;
    if (o->stop_distance > 0 && hypot(d->q[0] - mt.p0[0], d->q[1] - mt.p0[1]) >= o->stop_distance)
      break;
  }
  lh_metrics_result(&mt, d, res);
  if (m->dim3) { /* the head's yaw (Z-Y-X) from its quaternion */
    double R[9];
    lh_quat_to_rot(d->q + 3, R);
    res->yaw = atan2(R[3], R[0]);
  }
  res->status = st;
  /* the observation at t = 0, then per step 3 new RK4 stages (the first is the observation's)
   * and the observation at the new state */
  res->rhs_evals = 1 + 4 * steps;
  res->steps = steps;
  res->rejected = 0;
  return st;
}

int lh_circle_fit(const double* x, const double* y, int n, double* xc, double* yc, double* R) {
  if (n < 3) return LH_ERR_ARG;
  /* Kasa fit on centred coordinates: minimise sum (u^2 + v^2 + D u + E v + F)^2 */
  double mx = 0, my = 0;
  for (int i = 0; i < n; i++) mx += x[i], my += y[i];
  mx /= n;
  my /= n;
  double Suu = 0, Svv = 0, Suv = 0, Suz = 0, Svz = 0, Sz = 0;
  for (int i = 0; i < n; i++) {
    double u = x[i] - mx, v = y[i] - my, z = u * u + v * v;
    Suu += u * u, Svv += v * v, Suv += u * v, Suz += u * z, Svz += v * z, Sz += z;
  }
  /* with centred data the normal equations reduce to a 2x2 system for the centre (a, b) */
  double det = Suu * Svv - Suv * Suv;
  double scale = (Suu + Svv) * (Suu + Svv);
  if (!(fabs(det) > 1e-14 * scale)) {
    *xc = *yc = NAN;
    *R = INFINITY;
    return LH_ERR_SINGULAR;
  }
  double a = 0.5 * (Suz * Svv - Svz * Suv) / det;
  double b = 0.5 * (Svz * Suu - Suz * Suv) / det;
  double r = sqrt(a * a + b * b + Sz / n);
  /* Gauss-Newton on the geometric distances d_i = |p_i - c| - r */
  for (int it = 0; it < 50; it++) {
    double JtJ[9] = {0}, Jtd[3] = {0};
    for (int i = 0; i < n; i++) {
      double u = x[i] - mx - a, v = y[i] - my - b, di = sqrt(u * u + v * v);
      if (di == 0) continue;
      double J[3] = {-u / di, -v / di, -1}, res = di - r;
      for (int p = 0; p < 3; p++) {
        Jtd[p] += J[p] * res;
        for (int q = 0; q < 3; q++) JtJ[3 * p + q] += J[p] * J[q];
      }
    }
    double s[3], mJtd[3] = {-Jtd[0], -Jtd[1], -Jtd[2]};
    if (lhu_solve3(s, JtJ, mJtd)) break;
    a += s[0];
    b += s[1];
    r += s[2];
    if (fabs(s[0]) + fabs(s[1]) + fabs(s[2]) < 1e-13 * (fabs(r) + 1)) break;
  }
  *xc = a + mx;
  *yc = b + my;
  *R = fabs(r);
  return LH_OK;
}
