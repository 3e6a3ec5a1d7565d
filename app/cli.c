/* Shared helpers of the lighthill command-line tool (see cli.h). */
#include "cli.h"

#include <errno.h>
#include <stddef.h>
#include <math.h>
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
  if (!s || end == s || *end != 0 || errno == ERANGE || !isfinite(v)) {
    cli_error(cmd, "%s: '%s' is not a finite number", opt, s ? s : "");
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
  return 1;
}

int cli_load_model(const char* cmd, const char* path, lhModel* m) {
  if (!path) {
    lh_model_amphibot3(m);
    return 0;
  }
  char err[LH_ERRLEN];
  int st = lh_model_load_file(m, path, err, sizeof(err));
  if (st) {
    cli_error(cmd, "--model: %s", err);
    return -1;
  }
  return 0;
}

int cli_out_open(const char* cmd, cliOut* o, const char* path) {
  memset(o, 0, sizeof(*o));
  if (strlen(path) >= sizeof(o->path)) {
    cli_error(cmd, "output path too long");
    return -1;
  }
  strcpy(o->path, path);
  snprintf(o->tmp, sizeof(o->tmp), "%s.tmp.%ld", path, (long)getpid());
  o->f = fopen(o->tmp, "w");
  if (!o->f) {
    cli_error(cmd, "cannot write '%s': %s", o->tmp, strerror(errno));
    return -1;
  }
  return 0;
}

int cli_out_commit(const char* cmd, cliOut* o) {
  int bad = ferror(o->f);
  if (fclose(o->f) != 0) bad = 1;
  o->f = NULL;
  if (bad) {
    cli_error(cmd, "error writing '%s'", o->path);
    remove(o->tmp);
    return -1;
  }
  if (rename(o->tmp, o->path) != 0) {
    cli_error(cmd, "cannot rename '%s' to '%s': %s", o->tmp, o->path, strerror(errno));
    remove(o->tmp);
    return -1;
  }
  return 0;
}

void cli_out_abort(cliOut* o) {
  if (o->f) fclose(o->f);
  o->f = NULL;
  if (o->tmp[0]) remove(o->tmp);
}

void cli_json_num(FILE* f, double v) {
  if (isfinite(v))
    fprintf(f, "%.17g", v);
  else
    fputs("null", f);
}

int cli_progress_enabled(void) {
  return isatty(2);
}

void cli_sim_init(cliSim* s) {
  memset(s, 0, sizeof(*s));
  s->freq = s->amp_deg = s->waves = s->turn = s->ramp = NAN;
  s->cpg = -1;
  s->duration = 10.0;
  s->dt = 5e-4;
}

int cli_sim_option(const char* cmd, int argc, char** argv, int* i, cliSim* s) {
  const char* a = argv[*i];
  static const struct {
    const char* opt;
    size_t off;
  } num[] = {{"--freq", offsetof(cliSim, freq)},   {"--amp", offsetof(cliSim, amp_deg)},
             {"--waves", offsetof(cliSim, waves)}, {"--turn", offsetof(cliSim, turn)},
             {"--ramp", offsetof(cliSim, ramp)},   {"--duration", offsetof(cliSim, duration)},
             {"--dt", offsetof(cliSim, dt)}};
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
  if (!strcmp(a, "--cpg")) return s->cpg = 1, 1;
  if (!strcmp(a, "--law")) return s->cpg = 0, 1;
  if (!strcmp(a, "--no-reactive")) return s->hydro_off |= LH_HYDRO_REACTIVE, 1;
  if (!strcmp(a, "--no-caudal")) return s->hydro_off |= LH_HYDRO_CAUDAL, 1;
  if (!strcmp(a, "--no-resistive")) return s->hydro_off |= LH_HYDRO_RESISTIVE, 1;
  return 0;
}

int cli_sim_finish(const char* cmd, cliSim* s, lhModel* m, lhGait* g) {
  if (cli_load_model(cmd, s->model_path, m)) return -1;
  char err[LH_ERRLEN];
  if (s->hydro_off && lh_model_set_hydro(m, m->hydro & ~s->hydro_off, err, sizeof(err))) {
    cli_error(cmd, "%s", err);
    return -1;
  }
  *g = m->gait;
  if (!isnan(s->freq)) g->freq = s->freq;
  if (!isnan(s->amp_deg)) g->amp = s->amp_deg * M_PI / 180.0;
  if (!isnan(s->waves)) g->waves = s->waves;
  if (!isnan(s->turn)) g->turn = s->turn;
  if (!isnan(s->ramp)) g->ramp = s->ramp;
  if (s->cpg >= 0) g->cpg = s->cpg;
  if (!(g->freq > 0)) {
    cli_error(cmd, "--freq: %g Hz must be > 0", g->freq);
    return -1;
  }
  if (!(g->ramp >= 0)) {
    cli_error(cmd, "--ramp: %g s must be >= 0", g->ramp);
    return -1;
  }
  lhModelFault f;
  if (lh_gait_validate(g, &f)) { /* name the option that set the field */
    static const char* opt[][2] = {{"gait.freq", "--freq"},
                                   {"gait.amp", "--amp"},
                                   {"gait.waves", "--waves"},
                                   {"gait.turn", "--turn"},
                                   {"gait.ramp", "--ramp"}};
    for (size_t k = 0; k < sizeof(opt) / sizeof(opt[0]); k++)
      if (!strcmp(f.field, opt[k][0])) {
        cli_error(cmd, "%s: %s", opt[k][1], f.rule);
        return -1;
      }
    cli_error(cmd, "%s", f.msg);
    return -1;
  }
  if (!(s->duration > 0)) {
    cli_error(cmd, "--duration: %g s must be > 0", s->duration);
    return -1;
  }
  if (!(s->dt > 0)) {
    cli_error(cmd, "--dt: %g s must be > 0", s->dt);
    return -1;
  }
  if (s->dt > s->duration) {
    cli_error(cmd, "--dt: %g s is longer than the run (--duration %g s)", s->dt, s->duration);
    return -1;
  }
  if (s->duration / s->dt > 1e9) {
    cli_error(cmd, "--duration/--dt: %g steps is too many (at most 1e9)", s->duration / s->dt);
    return -1;
  }
  if (lh_run_check(m, g, s->dt, err, sizeof(err))) { /* the period and the stiffest joint */
    cli_error(cmd, "--freq/--dt: %s", err);
    return -1;
  }
  return 0;
}

void cli_sim_help(FILE* f) {
  fprintf(f, "  --model FILE      robot model file (JSON, docs/model-format.md); default: the\n"
             "                    built-in AmphiBot III (Table 1)\n"
             "  --freq HZ         wave frequency nu, Hz (default: the model's gait, 1 Hz)\n"
             "  --amp DEG         wave amplitude A, degrees (default 25)\n"
             "  --waves K         number of waves along the body k (default 0.5)\n"
             "  --turn ALPHA      turning offset alpha, fraction of A (default 0)\n"
             "  --cpg             set points from the CPG network (23) instead of the law (21)\n"
             "  --law             set points from the travelling-wave law (21) (default)\n"
             "  --ramp S          smooth start of the set points over S seconds (default 0: off)\n"
             "  --duration S      simulated time, s (default 10)\n"
             "  --dt S            RK4 time step, s (default 0.0005)\n"
             "  --no-reactive     switch off the reactive body forces (added inertia, (11)-(12))\n"
             "  --no-caudal       switch off the caudal trailing-edge term (15)\n"
             "  --no-resistive    switch off the resistive drag (16)\n");
}
