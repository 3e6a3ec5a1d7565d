/* SPDX-License-Identifier: MIT */
/* Shared helpers of the lighthill command-line tool (see cli.h): messages, option values, the
 * options shared by the simulating commands, JSON output. The files (outputs, inputs, stdout) are
 * cli_out.c's and cli_files.c's. */
#include "cli.h"

#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <limits.h>
#include <sys/stat.h>
#include <math.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void cli_error(const char* cmd, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "lighthill %s: ", cmd);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

int cli_double(const char* cmd, const char* opt, const char* s, double* out) {
  char* end = NULL;
  errno = 0;
  double v = s ? strtod(s, &end) : 0;
  if (!s || end == s || *end != 0) {
    cli_error(cmd, "%s: '%s' is not a finite number", opt, s ? s : "");
    return 0;
  }
  if (isfinite(v) && fabs(v) < DBL_MIN && (v != 0 || errno == ERANGE)) {
    cli_error(cmd, "%s: '%s' is subnormal (too small)", opt, s);
    return 0;
  }
  if (errno == ERANGE || !isfinite(v)) {
    cli_error(cmd, "%s: '%s' is not a finite number", opt, s);
    return 0;
  }
  *out = v;
  return 1;
}

int cli_int(const char* cmd, const char* opt, const char* s, long lo, long hi, long* out) {
  char* end = NULL;
  errno = 0;
  long v = s ? strtol(s, &end, 10) : 0;
  if (!s || end == s || *end != 0 || errno == ERANGE) {
    cli_error(cmd, "%s: '%s' is not an integer", opt, s ? s : "");
    return 0;
  }
  if (v < lo || v > hi) {
    cli_error(cmd, "%s: %ld is out of range %ld..%ld", opt, v, lo, hi);
    return 0;
  }
  *out = v;
  return 1;
}

int cli_choice(const char* cmd, int argc, char** argv, int* i, const char* what,
               const char* const* names, int n) {
  const char* opt = argv[*i];
  const char* v = cli_value(cmd, argc, argv, i);
  if (!v) return -1;
  for (int k = 0; k < n; k++)
    if (!strcmp(v, names[k])) return k;
  char list[256] = "";
  for (int k = 0; k < n; k++)
    snprintf(list + strlen(list), sizeof(list) - strlen(list), "%s%s", k ? ", " : "", names[k]);
  cli_error(cmd, "%s: '%s' is not %s (%s)", opt, v, what, list);
  return -1;
}

const char* cli_value(const char* cmd, int argc, char** argv, int* i) {
  if (*i + 1 >= argc) {
    cli_error(cmd, "%s needs a value (see 'lighthill %s --help')", argv[*i], cmd);
    return NULL;
  }
  return argv[++*i];
}

int cli_value_min(const char* cmd, int argc, char** argv, int* i, double lo, const char* unit,
                  double* out) {
  const char* opt = argv[*i];
  const char* v = cli_value(cmd, argc, argv, i);
  if (!v || !cli_double(cmd, opt, v, out)) return 0;
  if (*out < lo) {
    cli_error(cmd, "%s: %g %s must be >= %g", opt, *out, unit, lo);
    return 0;
  }
  if (*out > CLI_MAX_DISTANCE) {
    cli_error(cmd, "%s: %g %s is too large (at most %g %s)", opt, *out, unit, CLI_MAX_DISTANCE,
              unit);
    return 0;
  }
  return 1;
}

int cli_load_model(const char* cmd, const char* path, lhModel** m) {
  *m = NULL;
  if (!path) {
    if (!(*m = lh_model_amphibot3())) {
      cli_error(cmd, "out of memory");
      return -1;
    }
    return 0;
  }
  char err[LH_ERRLEN], file[CLI_PATHMAX];
  /* a name of a shipped model, or a file; no output may overwrite it */
  if (cli_model_find(cmd, path, file, sizeof(file)) || cli_input_add(cmd, "--model", file))
    return -1;
  int st = lh_model_load_file(file, m, err, sizeof(err));
  if (st) {
    cli_error(cmd, "--model: %s", err);
    return -1;
  }
  return 0;
}

/* ---- JSON output ---------------------------------------------------------------------------- */

cJSON* cli_jnum(double v) {
  char b[40];
  if (!isfinite(v)) return cJSON_CreateNull();
  lh_format_exact(v, b, sizeof(b)); /* the shortest text that reads back as v */
  return cJSON_CreateRaw(b);
}

cJSON* cli_jnum_text(const char* s) {
  char* end;
  const double v = strtod(s, &end);
  if (end == s || *end) return cJSON_CreateRaw(s);
  return cli_jnum(v); /* (null when not finite) */
}

cJSON* cli_jnumf(const char* fmt, double v) {
  char b[64];
  if (!isfinite(v)) return cJSON_CreateNull();
  snprintf(b, sizeof(b), fmt, v);
  return cJSON_CreateRaw(b);
}

int cli_progress_enabled(void) {
  return isatty(2);
}

void cli_sim_init(cliSim* s) {
  memset(s, 0, sizeof(*s));
  s->freq = s->amp_deg = s->waves = s->turn = s->ramp = NAN;
  s->cpg = -1;
  s->quadrature = -1;
  s->integrator = LH_INT_RK4;
  s->rtol = s->atol = NAN;
  s->pitch_amp_deg = s->pitch_waves = s->pitch_offset_deg = s->pitch_phase_deg = NAN;
  s->roll_amp_deg = s->roll_waves = s->roll_offset_deg = s->roll_phase_deg = NAN;
  for (int k = 0; k < 6; k++) s->cpg_axis_deg[k] = NAN;
  s->duration = 10.0;
  s->dt = 5e-4;
}

int cli_seen(const cliSeen* seen, const char* opt) {
  for (int k = 0; k < seen->n; k++)
    if (!strcmp(seen->opt[k], opt)) return 1;
  return 0;
}

int cli_once(const char* cmd, cliSeen* seen, const char* opt) {
  if (!opt || opt[0] != '-') return 0;
  for (int k = 0; k < seen->n; k++)
    if (!strcmp(seen->opt[k], opt)) {
      cli_error(cmd, "%s is given twice (give each option once)", opt);
      return -1;
    }
  if (seen->n < (int)(sizeof(seen->opt) / sizeof(seen->opt[0]))) seen->opt[seen->n++] = opt;
  return 0;
}

int cli_lib_check(const char* cmd, int st, const char* err) {
  if (!st) return 0;
  static const char* const opt[][2] = {{"duration/dt:", "--duration/--dt:"},
                                       {"duration:", "--duration:"},
                                       {"dt:", "--dt:"},
                                       {"stop_distance:", "--stop-distance:"},
                                       {"cycle:", "--cycle:"}};
  for (size_t k = 0; k < sizeof(opt) / sizeof(opt[0]); k++)
    if (!strncmp(err, opt[k][0], strlen(opt[k][0]))) { /* "field: ..." as "--option: ..." */
      cli_error(cmd, "%s%s", opt[k][1], err + strlen(opt[k][0]));
      return -1;
    }
  cli_error(cmd, "%s", err);
  return -1;
}

int cli_gait_check(const char* cmd, const lhGait* g) {
  lhModelFault f;
  if (!lh_gait_validate(g, &f)) return 0;
  static const char* opt[][2] = {{"gait.freq", "--freq"},
                                 {"gait.amp", "--amp"},
                                 {"gait.waves", "--waves"},
                                 {"gait.turn", "--turn"},
                                 {"gait.ramp", "--ramp"},
                                 {"gait.pitch_amp", "--pitch-amp"},
                                 {"gait.pitch_waves", "--pitch-waves"},
                                 {"gait.pitch_offset", "--pitch-offset"},
                                 {"gait.pitch_phase", "--pitch-phase"},
                                 {"gait.roll_amp", "--roll-amp"},
                                 {"gait.roll_waves", "--roll-waves"},
                                 {"gait.roll_offset", "--roll-offset"},
                                 {"gait.roll_phase", "--roll-phase"},
                                 {"gait.cpg_pitch_amp", "--cpg-pitch-amp"},
                                 {"gait.cpg_pitch_lag", "--cpg-pitch-lag"},
                                 {"gait.cpg_pitch_offset", "--cpg-pitch-offset"},
                                 {"gait.cpg_roll_amp", "--cpg-roll-amp"},
                                 {"gait.cpg_roll_lag", "--cpg-roll-lag"},
                                 {"gait.cpg_roll_offset", "--cpg-roll-offset"}};
  for (size_t k = 0; k < sizeof(opt) / sizeof(opt[0]); k++)
    if (!strcmp(f.field, opt[k][0])) { /* name the option that set the field */
      cli_error(cmd, "%s: %s", opt[k][1], f.rule);
      return -1;
    }
  cli_error(cmd, "%s", f.msg);
  return -1;
}

/* v as nmin..nmax comma-separated numbers into x (what: the form, for the message); 0 or -1 */
static int cli_list(const char* cmd, const char* opt, const char* v, int nmin, int nmax,
                    const char* what, double* x) {
  char buf[3][64];
  int nc = 0;
  for (const char* p = v;; nc++) {
    const char* e = strchr(p, ',');
    const size_t len = e ? (size_t)(e - p) : strlen(p);
    if (nc >= nmax || len >= sizeof(buf[0])) {
      cli_error(cmd, "%s: '%s' is not %s", opt, v, what);
      return -1;
    }
    memcpy(buf[nc], p, len);
    buf[nc][len] = 0;
    if (!e) break;
    p = e + 1;
  }
  if (++nc < nmin) {
    cli_error(cmd, "%s: '%s' is not %s", opt, v, what);
    return -1;
  }
  for (int k = 0; k < nc; k++)
    if (!cli_double(cmd, opt, buf[k], &x[k])) return -1;
  return 0;
}

int cli_sim_option(const char* cmd, int argc, char** argv, int* i, cliSim* s) {
  const char* a = argv[*i];
  static const char* const shared[] = {"--freq",
                                       "--amp",
                                       "--waves",
                                       "--turn",
                                       "--ramp",
                                       "--duration",
                                       "--dt",
                                       "--model",
                                       "--no-reactive",
                                       "--no-caudal",
                                       "--no-resistive",
                                       "--quadrature",
                                       "--saturate",
                                       "--pitch-amp",
                                       "--pitch-waves",
                                       "--pitch-offset",
                                       "--pitch-phase",
                                       "--roll-amp",
                                       "--roll-waves",
                                       "--roll-offset",
                                       "--roll-phase",
                                       "--3d",
                                       "--integrator",
                                       "--rtol",
                                       "--atol",
                                       "--servo",
                                       "--current",
                                       "--start-ground",
                                       "--surface",
                                       "--ground",
                                       "--ground-slope",
                                       "--mu",
                                       "--cpg-pitch-amp",
                                       "--cpg-pitch-lag",
                                       "--cpg-pitch-offset",
                                       "--cpg-roll-amp",
                                       "--cpg-roll-lag",
                                       "--cpg-roll-offset"};
  if (!strcmp(a, "--cpg") || !strcmp(a, "--law")) {
    if (cli_once(cmd, &s->seen, "--cpg/--law")) return -1;
  } else {
    for (size_t k = 0; k < sizeof(shared) / sizeof(shared[0]); k++)
      if (!strcmp(a, shared[k]) && cli_once(cmd, &s->seen, a)) return -1;
  }
  static const struct {
    const char* opt;
    size_t off;
  } num[] = {{"--freq", offsetof(cliSim, freq)},
             {"--amp", offsetof(cliSim, amp_deg)},
             {"--waves", offsetof(cliSim, waves)},
             {"--turn", offsetof(cliSim, turn)},
             {"--ramp", offsetof(cliSim, ramp)},
             {"--duration", offsetof(cliSim, duration)},
             {"--dt", offsetof(cliSim, dt)},
             {"--rtol", offsetof(cliSim, rtol)},
             {"--atol", offsetof(cliSim, atol)},
             {"--pitch-amp", offsetof(cliSim, pitch_amp_deg)},
             {"--pitch-waves", offsetof(cliSim, pitch_waves)},
             {"--pitch-offset", offsetof(cliSim, pitch_offset_deg)},
             {"--pitch-phase", offsetof(cliSim, pitch_phase_deg)},
             {"--roll-amp", offsetof(cliSim, roll_amp_deg)},
             {"--roll-waves", offsetof(cliSim, roll_waves)},
             {"--roll-offset", offsetof(cliSim, roll_offset_deg)},
             {"--roll-phase", offsetof(cliSim, roll_phase_deg)},
             {"--cpg-pitch-amp", offsetof(cliSim, cpg_axis_deg[0])},
             {"--cpg-pitch-lag", offsetof(cliSim, cpg_axis_deg[1])},
             {"--cpg-pitch-offset", offsetof(cliSim, cpg_axis_deg[2])},
             {"--cpg-roll-amp", offsetof(cliSim, cpg_axis_deg[3])},
             {"--cpg-roll-lag", offsetof(cliSim, cpg_axis_deg[4])},
             {"--cpg-roll-offset", offsetof(cliSim, cpg_axis_deg[5])}};
  for (size_t k = 0; k < sizeof(num) / sizeof(num[0]); k++)
    if (!strcmp(a, num[k].opt)) {
      const char* v = cli_value(cmd, argc, argv, i);
      if (!v) return -1;
      double x;
      if (!cli_double(cmd, a, v, &x)) return -1;
      *(double*)((char*)s + num[k].off) = x;
      return 1;
    }
  if (!strcmp(a, "--model")) {
    s->model_path = cli_value(cmd, argc, argv, i);
    return s->model_path ? 1 : -1;
  }
  if (!strcmp(a, "--integrator")) { /* names in the order of LH_INT_RK4, LH_INT_DP54 */
    static const char* const names[] = {"rk4", "dp54"};
    return (s->integrator = cli_choice(cmd, argc, argv, i, "an integrator", names, 2)) < 0 ? -1 : 1;
  }
  if (!strcmp(a, "--quadrature")) { /* LH_QUAD_GAUSS, LH_QUAD_EXACT */
    static const char* const names[] = {"gauss", "exact"};
    return (s->quadrature = cli_choice(cmd, argc, argv, i, "a quadrature", names, 2)) < 0 ? -1 : 1;
  }
  if (!strcmp(a, "--servo")) { /* LH_SERVO_PD, LH_SERVO_IDEAL */
    static const char* const names[] = {"pd", "ideal"};
    return (s->servo = cli_choice(cmd, argc, argv, i, "a servo", names, 2)) < 0 ? -1 : 1;
  }
  if (!strcmp(a, "--3d")) return s->force3d = 1, 1;
  if (!strcmp(a, "--start-ground")) return s->start_ground = 1, 1;
  if (!strcmp(a, "--current")) { /* UX,UY[,UZ], m/s (docs/conventions.md, Currents) */
    const char* v = cli_value(cmd, argc, argv, i);
    if (!v) return -1;
    char buf[3][64];
    int nc = 0;
    for (const char* p = v;; nc++) {
      const char* e = strchr(p, ',');
      const size_t len = e ? (size_t)(e - p) : strlen(p);
      if (nc >= 3 || len >= sizeof(buf[0])) {
        cli_error(cmd, "--current: '%s' is not UX,UY or UX,UY,UZ (m/s)", v);
        return -1;
      }
      memcpy(buf[nc], p, len);
      buf[nc][len] = 0;
      if (!e) break;
      p = e + 1;
    }
    if (++nc < 2) {
      cli_error(cmd, "--current: '%s' is not UX,UY or UX,UY,UZ (m/s)", v);
      return -1;
    }
    s->current[2] = 0;
    for (int k = 0; k < nc; k++)
      if (!cli_double(cmd, "--current", buf[k], &s->current[k])) return -1;
    return s->has_current = 1, 1;
  }
  if (!strcmp(a, "--surface")) { /* Z, m (docs/conventions.md, Free surface) */
    const char* v = cli_value(cmd, argc, argv, i);
    if (!v || !cli_double(cmd, "--surface", v, &s->surface_z)) return -1;
    return s->has_surface = 1, 1;
  }
  if (!strcmp(a, "--ground")) { /* Z, m (docs/conventions.md, Ground contact) */
    const char* v = cli_value(cmd, argc, argv, i);
    if (!v || !cli_double(cmd, a, v, &s->ground_z)) return -1;
    return s->has_ground = 1, 1;
  }
  if (!strcmp(a, "--ground-slope")) { /* DEG[,DIR_DEG] */
    const char* v = cli_value(cmd, argc, argv, i);
    s->slope_deg[1] = 0;
    if (!v || cli_list(cmd, a, v, 1, 2, "DEG or DEG,DIR_DEG (degrees)", s->slope_deg)) return -1;
    return s->has_slope = 1, 1;
  }
  if (!strcmp(a, "--mu")) { /* F,B,T */
    const char* v = cli_value(cmd, argc, argv, i);
    if (!v || cli_list(cmd, a, v, 3, 3, "F,B,T (three friction coefficients)", s->mu)) return -1;
    return s->has_mu = 1, 1;
  }
  if (!strcmp(a, "--cpg")) return s->cpg = 1, 1;
  if (!strcmp(a, "--law")) return s->cpg = 0, 1;
  if (!strcmp(a, "--no-reactive")) return s->hydro_off |= LH_HYDRO_REACTIVE, 1;
  if (!strcmp(a, "--no-caudal")) return s->hydro_off |= LH_HYDRO_CAUDAL, 1;
  if (!strcmp(a, "--no-resistive")) return s->hydro_off |= LH_HYDRO_RESISTIVE, 1;
  if (!strcmp(a, "--saturate")) return s->saturate = 1, 1;
  return 0;
}

int cli_sim_finish(const char* cmd, cliSim* s, lhModel** mp, lhGait* g) {
  if (cli_load_model(cmd, s->model_path, mp)) return -1;
  lhModel* m = *mp;
  char err[LH_ERRLEN];
  if (s->hydro_off && lh_model_set_hydro(m, m->hydro & ~s->hydro_off, err, sizeof(err))) {
    cli_error(cmd, "%s", err);
    return -1;
  }
  /* the library's setters: they validate and recompile (docs/api.md, Spec and compiled model) */
  if (s->quadrature >= 0 && s->quadrature != m->quadrature &&
      lh_model_set_quadrature(m, s->quadrature, err, sizeof(err))) {
    cli_error(cmd, "--quadrature: %s", err);
    return -1;
  }
  if (s->saturate && !m->saturate && lh_model_set_saturation(m, 1, NAN, err, sizeof(err))) {
    cli_error(cmd, "--saturate: %s", err);
    return -1;
  }
  if (s->servo == LH_SERVO_IDEAL && m->saturate) {
    cli_error(cmd, "--servo ideal: the ideal servo follows its set points with no limit; drop "
                   "--saturate (or the model's motor.saturate) or use --servo pd");
    return -1;
  }
  if (s->force3d && !m->force3d && lh_model_set_force3d(m, 1, err, sizeof(err))) {
    cli_error(cmd, "--3d: %s", err);
    return -1;
  }
  if (s->has_current && lh_model_set_current(m, s->current, err, sizeof(err))) {
    cli_error(cmd, "--current: %s", strncmp(err, "current: ", 9) ? err : err + 9);
    return -1;
  }
  if (s->has_surface && lh_model_set_surface(m, 1, s->surface_z, err, sizeof(err))) {
    cli_error(cmd, "--surface: %s", strncmp(err, "surface_z: ", 11) ? err : err + 11);
    return -1;
  }
  if (s->start_ground) {
    double u[3];
    lh_model_get_current(m, u);
    if (u[0] == 0 && u[1] == 0 && u[2] == 0) {
      cli_error(cmd,
                "--start-ground: the model %s has no current (give --current UX,UY[,UZ] or "
                "the model file's environment.current)",
                m->name);
      return -1;
    }
    if (lh_model_set_start_ground(m, 1, err, sizeof(err))) {
      cli_error(cmd, "--start-ground: %s", err);
      return -1;
    }
  }
  if (s->has_ground || s->has_slope || s->has_mu) { /* docs/conventions.md, Ground contact */
    lhGround gr;
    lh_model_get_ground(m, &gr);
    if (!gr.on && !s->has_ground) {
      cli_error(cmd,
                "%s: the model %s has no ground (give --ground Z or the model file's "
                "environment.ground_z)",
                s->has_slope ? "--ground-slope" : "--mu", m->name);
      return -1;
    }
    gr.on = 1;
    if (s->has_ground) gr.z = s->ground_z;
    if (s->has_slope)
      gr.slope = s->slope_deg[0] * M_PI / 180, gr.slope_dir = s->slope_deg[1] * M_PI / 180;
    if (s->has_mu) gr.mu_forward = s->mu[0], gr.mu_backward = s->mu[1], gr.mu_transverse = s->mu[2];
    if (lh_model_set_ground(m, &gr, err, sizeof(err))) {
      const char* opt = strstr(err, "ground_slope") ? "--ground-slope"
                        : strstr(err, "ground_mu")  ? "--mu"
                                                    : "--ground";
      cli_error(cmd, "%s: %s", opt, err);
      return -1;
    }
  }
  *g = m->gait;
  {
    /* the pitch and roll waves: only for a model with pitch (roll) motors (a motor's law is that
     * of the largest component of its joint axis, ties to yaw, then pitch; docs/3d.md, Gaits) */
    const double* pv[8] = {&s->pitch_amp_deg,   &s->pitch_waves,   &s->pitch_offset_deg,
                           &s->pitch_phase_deg, &s->roll_amp_deg,  &s->roll_waves,
                           &s->roll_offset_deg, &s->roll_phase_deg};
    const char* pn[8] = {"--pitch-amp", "--pitch-waves", "--pitch-offset", "--pitch-phase",
                         "--roll-amp",  "--roll-waves",  "--roll-offset",  "--roll-phase"};
    double* gv[8] = {&g->pitch_amp, &g->pitch_waves, &g->pitch_offset, &g->pitch_phase,
                     &g->roll_amp,  &g->roll_waves,  &g->roll_offset,  &g->roll_phase};
    int nlaw[2] = {0, 0}; /* pitch motors, roll motors */
    for (int j = 1; j <= m->njnt; j++) {
      const double x = fabs(m->jnt_a[j][0]), y = fabs(m->jnt_a[j][1]), z = fabs(m->jnt_a[j][2]);
      nlaw[0] += m->jnt_motor[j] && y > z && y >= x;
      nlaw[1] += m->jnt_motor[j] && x > z && x > y;
    }
    for (int k = 0; k < 8; k++) {
      if (isnan(*pv[k])) continue;
      if (!nlaw[k / 4]) {
        cli_error(cmd, "%s: the model %s has no %s motor (no joint axis along %s; docs/3d.md)",
                  pn[k], m->name, k < 4 ? "pitch" : "roll", k < 4 ? "y" : "x");
        return -1;
      }
      *gv[k] = k % 4 == 1 ? *pv[k] : *pv[k] * M_PI / 180.0;
    }
  }
  if (!isnan(s->freq)) g->freq = s->freq;
  if (!isnan(s->amp_deg)) g->amp = s->amp_deg * M_PI / 180.0;
  if (!isnan(s->waves)) g->waves = s->waves;
  if (!isnan(s->turn)) g->turn = s->turn;
  if (!isnan(s->ramp)) g->ramp = s->ramp;
  if (s->cpg >= 0) g->cpg = s->cpg;
  {
    /* the per-axis CPG (docs/3d.md, CPG for every motor): any option turns it on (the other
     * values the model's, 0 by default); it drives the motors only under the CPG */
    static const char* const cn[6] = {"--cpg-pitch-amp", "--cpg-pitch-lag", "--cpg-pitch-offset",
                                      "--cpg-roll-amp",  "--cpg-roll-lag",  "--cpg-roll-offset"};
    double* cv[6] = {&g->cpg_pitch_amp, &g->cpg_pitch_lag, &g->cpg_pitch_offset,
                     &g->cpg_roll_amp,  &g->cpg_roll_lag,  &g->cpg_roll_offset};
    int nlaw[2] = {0, 0}; /* pitch motors, roll motors */
    for (int j = 1; j <= m->njnt; j++) {
      const double x = fabs(m->jnt_a[j][0]), y = fabs(m->jnt_a[j][1]), z = fabs(m->jnt_a[j][2]);
      nlaw[0] += m->jnt_motor[j] && y > z && y >= x;
      nlaw[1] += m->jnt_motor[j] && x > z && x > y;
    }
    for (int k = 0; k < 6; k++) {
      if (isnan(s->cpg_axis_deg[k])) continue;
      if (!nlaw[k / 3]) {
        cli_error(cmd, "%s: the model %s has no %s motor (no joint axis along %s; docs/3d.md)",
                  cn[k], m->name, k < 3 ? "pitch" : "roll", k < 3 ? "y" : "x");
        return -1;
      }
      if (!g->cpg) {
        cli_error(cmd, "%s: drives the motors through the CPG only: add --cpg (docs/3d.md)", cn[k]);
        return -1;
      }
      *cv[k] = s->cpg_axis_deg[k] * M_PI / 180.0;
      g->cpg_axes = 1;
    }
  }
  if (!(g->freq > 0)) {
    cli_error(cmd, "--freq: %g Hz must be > 0", g->freq);
    return -1;
  }
  if (!(g->ramp >= 0)) {
    cli_error(cmd, "--ramp: %g s must be >= 0", g->ramp);
    return -1;
  }
  if (cli_gait_check(cmd, g)) return -1;
  if (lh_gait_model_check(m, g, err, sizeof(err))) { /* a model file's pitch or roll law */
    cli_error(cmd, "%s", err);
    return -1;
  }
  {
    lhRunOpts lim = cli_run_opts(s); /* the library's limits, named by their options */
    if (cli_lib_check(cmd, lh_run_limits_check(&lim, err, sizeof(err)), err)) return -1;
  }
  if (s->integrator == LH_INT_RK4 && (!isnan(s->rtol) || !isnan(s->atol))) {
    cli_error(cmd, "--rtol/--atol: only with --integrator dp54 (RK4 has a fixed step, --dt)");
    return -1;
  }
  lhRunOpts ro = cli_run_opts(s);
  if (s->integrator == LH_INT_DP54) { /* each tolerance checked beside the other's default */
    if (lh_tol_check(ro.rtol, LH_DP54_ATOL, err, sizeof(err))) {
      cli_error(cmd, "--rtol: %s", err);
      return -1;
    }
    if (lh_tol_check(LH_DP54_RTOL, ro.atol, err, sizeof(err))) {
      cli_error(cmd, "--atol: %s", err);
      return -1;
    }
  }
  if (lh_run_check_opts(m, g, &ro, err, sizeof(err))) {
    /* the period (gait freq and dt) or the stiffest joint (dt): named by the options given, or
     * as the defaults used, said to be defaults */
    const int period = !strncmp(err, "gait freq: ", 11), stiff = !strncmp(err, "dt: ", 4);
    if (s->grid && period) return 0; /* the base gait's period: not run (the caller checks) */
    char fn[96], dn[96];
    if (!isnan(s->freq))
      snprintf(fn, sizeof(fn), "--freq");
    else
      snprintf(fn, sizeof(fn), "the model's gait frequency %g Hz (no --freq given)", g->freq);
    if (cli_seen(&s->seen, "--dt"))
      snprintf(dn, sizeof(dn), "--dt");
    else
      snprintf(dn, sizeof(dn), "the default --dt %g s", s->dt);
    if (period)
      cli_error(cmd, "%s with %s: %s", fn, dn, err + 11);
    else if (stiff)
      cli_error(cmd, "%s: %s", dn, err + 4);
    else
      cli_error(cmd, "%s", err);
    return -1;
  }
  return 0;
}

lhRunOpts cli_run_opts(const cliSim* s) {
  lhRunOpts ro = lh_run_opts_default();
  ro.duration = s->duration;
  ro.dt = s->dt;
  ro.integrator = s->integrator;
  if (!isnan(s->rtol)) ro.rtol = s->rtol;
  if (!isnan(s->atol)) ro.atol = s->atol;
  ro.servo = s->servo;
  return ro;
}

void cli_sim_help(FILE* f) {
  fprintf(f,
          "  (each option at most once; the gait's bounds are the model's, docs/model-format.md:\n"
          "  --freq <= 1e4 Hz, |--amp| (1 + |--turn|) < 180 deg, |--waves|, |--turn| <= 100;\n"
          "  --ramp and --duration <= %g s; --dt must give at least %d steps a period and\n"
          "  resolve the stiffest joint, dt |lambda| <= 1: lighthill says what dt would do)\n",
          CLI_MAX_DURATION, LH_MIN_STEPS_PER_PERIOD);
  fprintf(
      f,
      "  --model FILE      robot model file (JSON, docs/model-format.md); default: the\n"
      "                    built-in AmphiBot III (Table 1)\n"
      "  --freq HZ         wave frequency nu, Hz (default: the model's gait, 1 Hz)\n"
      "  --amp DEG         wave amplitude A, degrees (default 25)\n"
      "  --waves K         number of waves along the body k (default 0.5)\n"
      "  --turn ALPHA      turning offset alpha, fraction of A (default 0)\n"
      "  --cpg             set points from the CPG network (23) instead of the law (21)\n"
      "  --law             set points from the travelling-wave law (21) (default)\n"
      "  --ramp S          smooth start of the set points over S seconds (default 0: off)\n"
      "  --duration S      simulated time, s (default 10)\n"
      "  --dt S            RK4 time step, s (default 0.0005); with dp54 the sample interval\n"
      "  --integrator I    rk4 (default): the classical RK4 at the fixed step --dt; dp54:\n"
      "                    adaptive Dormand-Prince 5(4), sampled every --dt (planar models\n"
      "                    only; docs/integrators.md)\n"
      "  --rtol R          dp54's relative tolerance, dimensionless (default 1e-4; 1e-12..0.1)\n"
      "  --atol A          dp54's absolute tolerance, in each state entry's SI unit (rad,\n"
      "                    rad/s, m, m/s; default 1e-6; > 0 and <= 1); both only with dp54\n"
      "  --no-reactive     switch off the reactive body forces (added inertia, (11)-(12))\n"
      "  --no-caudal       switch off the caudal trailing-edge term (15)\n"
      "  --no-resistive    switch off the resistive drag (16)\n"
      "  --quadrature Q    lateral drag integrals of (16): gauss (Gauss-Legendre with the\n"
      "                    model's gauss_points, the paper's; default) or exact (closed form)\n"
      "  --servo S         pd (default): the PD law (22) on the set points; ideal: the\n"
      "                    motors follow the set points exactly and report the torque they\n"
      "                    take, N m (the start ramp is then a C^2 quintic; docs/conventions.md,\n"
      "                    Ideal servo)\n"
      "  --saturate        cut the PD torque to the model's torque_limit (N m; AmphiBot III\n"
      "                    0.57) and, if it has one, its speed_limit (rad/s) torque-speed line\n"
      "                    (docs/conventions.md, Servo saturation); model key motor.saturate\n");
  fputs(/* (two strings: C99's limit on a literal's length) */
        "  3-D models (joints about y or x, docs/3d.md); the pitch wave of the pitch motors,\n"
        "  r_d = A_p cos(2 pi (nu t - i k_p / M_p) + phi_p) + offset_p (default: the model's):\n"
        "  --pitch-amp DEG   pitch wave amplitude A_p, degrees (|A_p| + |offset| < 180)\n"
        "  --pitch-waves K   number of pitch waves along the pitch motors k_p\n"
        "  --pitch-offset DEG  constant pitch set point, degrees (bends the body: with pitch axes\n"
        "                    +y, as models/eel3d.json, > 0 dives and < 0 climbs)\n"
        "  --pitch-phase DEG   phase phi_p of the pitch wave, degrees (|phi_p| <= 360)\n"
        "  --roll-amp DEG, --roll-waves K, --roll-offset DEG, --roll-phase DEG\n"
        "                    the same for the roll motors (joints about x): the roll wave\n"
        "                    r_d = A_r cos(2 pi (nu t - i k_r / M_r) + phi_r) + offset_r\n"
        "  --cpg-pitch-amp DEG, --cpg-pitch-lag DEG, --cpg-pitch-offset DEG (with --cpg)\n"
        "                    the CPG (23) for the pitch motors, a chain of its own: amplitude\n"
        "                    A_p, phase lag between neighbouring pitch motors, offset (degrees;\n"
        "                    output A_p cos phi + offset_p; |A_p| + |offset| < 180, |lag| <= 360)\n"
        "  --cpg-roll-amp DEG, --cpg-roll-lag DEG, --cpg-roll-offset DEG  the same for the roll\n"
        "                    motors; any of these gives each axis its own chain (the yaw motors'\n"
        "                    with --amp, --turn and the lag 2 pi k / M_y; docs/3d.md)\n"
        "  --3d              run a planar model through the 3-D path (same results to ~1e-10)\n"
        "  --current UX,UY[,UZ]  a uniform current, m/s, earth frame (z up; UZ default 0; each\n"
        "                    |u_i| <= 100): every fluid force of the body relative to the water\n"
        "                    (3-D path; docs/conventions.md, Currents); model key\n"
        "                    environment.current. The run starts drifting with the water\n"
        "  --start-ground    with a current: start at rest over ground (environment.start)\n"
        "  --surface Z       a free surface, the plane z = Z of the earth frame, m (z up; |Z| <=\n"
        "                    1e4): water below, air above; buoyancy, drag and added mass of the\n"
        "                    immersed part (3-D path; docs/conventions.md, Free surface); model\n"
        "                    key environment.surface_z\n"
        "  --ground Z        a ground plane at height Z, m (z up; 3-D path; docs/conventions.md,\n"
        "                    Ground contact): compliant contact at each segment's Gauss points,\n"
        "                    anisotropic Coulomb friction; model key environment.ground_z\n"
        "  --ground-slope DEG[,DIR_DEG]  the ground rises at DEG degrees (0..80) towards the\n"
        "                    horizontal direction DIR_DEG degrees from +x (default 0)\n"
        "  --mu F,B,T        friction coefficients (dimensionless, 0..10): sliding head-first,\n"
        "                    tail-first and across the body (default 0.3 each)\n",
        f);
}

/* The sentence that explains warning bit w of r (lhExpResult.warnings, docs/file-formats.md,
 * Warnings). */
void cli_warning_text(char* b, size_t n, const lhModel* m, const lhGait* g, const lhExpResult* r,
                      int w) {
  const lhPeriodStat* p = &r->last;
  switch (w) {
  case LH_WARN_DRIFT:
    snprintf(b, n,
             "the net weight (gravity minus buoyancy) did more work (%.4g W) than the motors "
             "(%.4g W) over the last period: the robot %s at %.4g m/s, and the speed is mostly "
             "that drift, not a swimming speed",
             r->weight_power, p->power_motor_positive, p->vz < 0 ? "sinks" : "rises", fabs(p->vz));
    break;
  case LH_WARN_NO_MOTION:
    snprintf(b, n,
             "the head did not move over the last period: no swimming direction, so no thrust "
             "along it, cost of transport or efficiency");
    break;
  case LH_WARN_SPINNING:
    snprintf(b, n,
             "the head turns on a circle of radius %.4g m, under a tenth of the body (%.4g m): the "
             "speed is a chord of that circle, not a cruising speed",
             r->res.radius, m->total_length);
    break;
  case LH_WARN_STARTUP:
    snprintf(b, n,
             "the last full period (%d of the run) is still the start from rest: the speed is "
             "not yet the cruising speed; run at least %.4g s",
             r->res.periods, (3 + (g->ramp > 0 ? g->ramp * g->freq : 0)) / g->freq);
    break;
  case LH_WARN_NO_POWER:
    snprintf(b, n,
             "the motors put in no positive power over the last period: cost of transport, "
             "energy per metre and efficiency are undefined");
    break;
  default:
    snprintf(b, n, "warning %d", w);
  }
}
