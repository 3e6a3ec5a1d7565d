/* SPDX-License-Identifier: MIT */
/* lighthill fit: calibrate model values to measured runs (lh_fit, docs/fit.md). Parses the CSV,
 * prints and writes; the library does the work. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "cli_param.h"
#include "lighthill/fit.h"
#ifdef LH_HAVE_MPI
#include "lighthill/mpi.h"
#endif

static void fit_help(void) {
  printf(
      "usage: lighthill fit --data FILE.csv --param KEY=LO:HI [--param ...] [OPTIONS]\n\n"
      "Fit numeric model values to measured runs: weighted nonlinear least squares by MINPACK's\n"
      "Levenberg-Marquardt (cminpack), each residual a run from rest as in lighthill sweep,\n"
      "the Jacobian by finite differences run on all cores (docs/fit.md). Reports the fitted\n"
      "values with standard errors and correlations, chi-square, each row's residual, and a\n"
      "warning when the data cannot tell values apart.\n\n"
      "input:\n"
      "  --data FILE.csv   one row per measured run; a header line names the columns:\n"
      "                    freq_hz (Hz), amp_deg (degrees), waves, turn (the gait, required),\n"
      "                    duration_s (s, optional: the run's length, default --duration),\n"
      "                    a 3-D model's pitch and roll laws (optional; docs/3d.md, Gaits):\n"
      "                      pitch_amp_deg, pitch_offset_deg, pitch_phase_deg, roll_amp_deg,\n"
      "                      roll_offset_deg, roll_phase_deg (degrees), pitch_waves,\n"
      "                      roll_waves (waves), as --pitch-amp ... --roll-phase; refused for\n"
      "                      a model without pitch (roll) motors\n"
      "                    one or more measured columns named as sweep's outputs:\n"
      "                      speed_mps (m/s), max_motor_torque_nm (N m), radius_m (m, a\n"
      "                      turning gait), power_motor_w (W), cost_of_transport (-)\n"
      "                    and optional sigma_<name> columns: each measurement's standard\n"
      "                    deviation in its unit (all measured columns or none; none: equal\n"
      "                    weights, the errors scaled by the residual variance). Empty lines\n"
      "                    and lines starting with # are skipped.\n"
      "  --param KEY=LO:HI a numeric model value to fit, named by its model-file key\n"
      "                    (group.key or group.key[i], docs/model-format.md) in its SI unit,\n"
      "                    searched within [LO, HI] from the model's value, or from START\n"
      "                    with KEY=LO:HI@START; e.g. fluid.cd=0.5:4 (dimensionless);\n"
      "                    repeatable (at most %d)\n\n",
      LH_FIT_MAXPAR);
  printf(
      "run (every row's run; the gait's other values are the model's):\n"
      "  --model FILE      robot model file (default: the built-in AmphiBot III)\n"
      "  --duration S      simulated time of a row without duration_s, s (default 10)\n"
      "  --dt S            RK4 time step, s (default 0.0005)\n"
      "  --stop-distance M stop a run once the head is M m from its start (default 0: never)\n"
      "  and swim's --integrator, --rtol, --atol, --ramp, --cpg, --law, --servo, --saturate,\n"
      "  --quadrature, --no-reactive, --no-caudal, --no-resistive (lighthill swim --help)\n\n"
      "search:\n"
      "  --max-sims N      simulation budget (default 100 (values + 1) rows; at most %ld)\n"
      "  --ftol X          stop when chi-square decreases by less than X relatively (1e-10)\n"
      "  --xtol X          stop when the step is below X relatively (default 1e-10)\n"
      "  --fd-step X       relative finite-difference step (default 1e-6)\n"
      "  --rcond X         identifiability threshold on the smallest over the largest\n"
      "                    singular value of the column-scaled Jacobian (default 1e-4)\n"
      "  --threads N       worker threads (default: all cores, or OMP_NUM_THREADS)\n\n"
      "output:\n"
      "  --out FILE.csv    each row's measured and fitted values and weighted residual\n"
      "                    (fitted - measured) / sigma; -: on stdout (the summary to stderr)\n"
      "  --json            the result as JSON on stdout (keys: docs/file-formats.md)\n"
      "  --plot FILE.png   measured against fitted per row, one column of panels per measured\n"
      "                    quantity (error bars: the sigmas), the residuals below; 480 pixels\n"
      "                    wide per quantity, 600 high (python3 -m lighthill.fitplot with\n"
      "                    matplotlib: the interpreter as lighthill animate's)\n"
      "  --quiet           no progress on stderr\n"
      "  --help            this text\n\n"
      "Under mpirun or srun (a build with MPI) every evaluation's runs are shared by the ranks;\n"
      "the result is that of one process, bit for bit (docs/mpi.md).\n"
      "Exit status: 0 converged and identifiable; 1 the fit did not converge, the values are\n"
      "not identifiable from these data (the result is still printed), a run failed, or this\n"
      "lighthill was built without cminpack; 2 bad usage or input (the CSV's line and column).\n",
      LH_FIT_MAXSIMS);
}

/* ---- the CSV ------------------------------------------------------------------------------ */

/* the gait's columns: the planar law's, the run's length, and a 3-D model's pitch and roll laws
 * (docs/3d.md, Gaits), named as swim --json's gait and the Python Gait's fields */
enum {
  COL_FREQ = 0,
  COL_AMP,
  COL_WAVES,
  COL_TURN,
  COL_DURATION,
  COL_LAW0,
  NGAITCOL = COL_LAW0 + 8
};
static const char* const GAITCOL[NGAITCOL] = {
    "freq_hz",         "amp_deg",       "waves",       "turn",
    "duration_s",      "pitch_amp_deg", "pitch_waves", "pitch_offset_deg",
    "pitch_phase_deg", "roll_amp_deg",  "roll_waves",  "roll_offset_deg",
    "roll_phase_deg"};
#define LAWCOLS                                                                                    \
  "pitch_amp_deg, pitch_waves, pitch_offset_deg, pitch_phase_deg, roll_amp_deg, roll_waves, "      \
  "roll_offset_deg, roll_phase_deg"

/* The gait field of law column k (COL_LAW0..): pitch_amp, ..., roll_phase. */
static double* law_field(lhGait* g, int k) {
  double* f[8] = {&g->pitch_amp, &g->pitch_waves, &g->pitch_offset, &g->pitch_phase,
                  &g->roll_amp,  &g->roll_waves,  &g->roll_offset,  &g->roll_phase};
  return f[k - COL_LAW0];
}

typedef struct {
  int ncol;
  int kind[64];  /* 0 gait column, 1 measured, 2 sigma */
  int which[64]; /* COL_* or the quantity */
  lhFitRow* rows;
  long* line; /* each row's line in the file */
  long nrow;
  int measured[LH_FIT_NQ]; /* the quantity has a column */
  int has_sigma[LH_FIT_NQ];
  int has_gait[NGAITCOL]; /* the gait column is given */
} fitData;

/* The next field of line s (up to ',' or the end), blanks trimmed: its text in f[0..*n). */
static const char* next_field(const char* s, const char** f, size_t* n) {
  while (*s == ' ' || *s == '\t') s++;
  const char* e = s;
  while (*e && *e != ',') e++;
  const char* t = e;
  while (t > s && (t[-1] == ' ' || t[-1] == '\t' || t[-1] == '\r')) t--;
  *f = s;
  *n = (size_t)(t - s);
  return *e == ',' ? e + 1 : NULL;
}

static int parse_number(const char* f, size_t n, double* v) {
  char b[64];
  if (n == 0 || n >= sizeof(b)) return 0;
  memcpy(b, f, n);
  b[n] = 0;
  char* end;
  *v = strtod(b, &end);
  return *end == 0 && isfinite(*v);
}

/* Parse text (the file path for messages). 0 ok; CLI_EXIT_USAGE with the message printed. */
static int parse_csv(const char* cmd, const char* path, char* text, const lhModel* m,
                     const lhGait* base, fitData* D) {
  memset(D, 0, sizeof(*D));
  long lineno = 0;
  int have_header = 0;
  long cap = 0;
  char* s = text;
  while (s && *s) {
    char* nl = strchr(s, '\n');
    if (nl) *nl = 0;
    lineno++;
    char* line = s;
    s = nl ? nl + 1 : NULL;
    const char* p = line;
    while (*p == ' ' || *p == '\t' || *p == '\r') p++;
    if (!*p || *p == '#') continue;
    if (!have_header) {
      have_header = 1;
      int seen[NGAITCOL] = {0};
      const char* q = line;
      while (q || D->ncol == 0) {
        const char* f;
        size_t n;
        q = next_field(q ? q : "", &f, &n);
        const int c = D->ncol;
        if (c == 64) {
          cli_error(cmd, "%s: line %ld: more than 64 columns", path, lineno);
          return CLI_EXIT_USAGE;
        }
        char name[128];
        snprintf(name, sizeof(name), "%.*s", (int)(n < 127 ? n : 127), f);
        int found = 0;
        for (int k = 0; k < NGAITCOL; k++)
          if (!strcmp(name, GAITCOL[k])) {
            D->kind[c] = 0;
            D->which[c] = k;
            seen[k]++;
            found = 1;
          }
        int qi = lh_fit_quantity_find(name);
        if (qi >= 0) {
          D->kind[c] = 1;
          D->which[c] = qi;
          found = 1;
          if (D->measured[qi]++) found = 2;
        } else if (!strncmp(name, "sigma_", 6) && (qi = lh_fit_quantity_find(name + 6)) >= 0) {
          D->kind[c] = 2;
          D->which[c] = qi;
          found = 1;
          if (D->has_sigma[qi]++) found = 2;
        }
        if (!found) {
          cli_error(cmd,
                    "%s: line %ld: column %d '%s': unknown column (gait: freq_hz, amp_deg, waves, "
                    "turn, duration_s; a 3-D model's: " LAWCOLS "; measured: speed_mps, "
                    "max_motor_torque_nm, radius_m, power_motor_w, cost_of_transport; "
                    "sigma_<measured>)",
                    path, lineno, c + 1, name);
          return CLI_EXIT_USAGE;
        }
        if (found == 2 || (D->kind[c] == 0 && seen[D->which[c]] > 1)) {
          cli_error(cmd, "%s: line %ld: column %d '%s' is given twice", path, lineno, c + 1, name);
          return CLI_EXIT_USAGE;
        }
        if (D->kind[c] == 0 && D->which[c] >= COL_LAW0) {
          /* a pitch or roll law: only for a model with such motors (lh_gait_model_check) */
          lhGait probe = *base;
          for (int k = COL_LAW0; k < NGAITCOL; k++) *law_field(&probe, k) = 0;
          *law_field(&probe, D->which[c]) = 1;
          char why[LH_ERRLEN];
          if (lh_gait_model_check(m, &probe, why, sizeof(why))) {
            const int pitch = D->which[c] < COL_LAW0 + 4;
            cli_error(cmd,
                      "%s: line %ld: column %d '%s': a %s law, but the model %s has no %s motor "
                      "(no joint axis along %s; docs/3d.md): the column is for a 3-D model such "
                      "as models/eel3d.json",
                      path, lineno, c + 1, name, pitch ? "pitch" : "roll", m->name,
                      pitch ? "pitch" : "roll", pitch ? "y" : "x");
            return CLI_EXIT_USAGE;
          }
        }
        if (D->kind[c] == 0) D->has_gait[D->which[c]] = 1;
        D->ncol++;
        if (!q) break;
      }
      for (int k = 0; k < COL_DURATION; k++)
        if (!seen[k]) {
          cli_error(cmd,
                    "%s: line %ld: the column %s is missing (the gait needs freq_hz, "
                    "amp_deg, waves, turn)",
                    path, lineno, GAITCOL[k]);
          return CLI_EXIT_USAGE;
        }
      int any = 0;
      for (int k = 0; k < LH_FIT_NQ; k++) {
        any |= D->measured[k];
        if (D->has_sigma[k] && !D->measured[k]) {
          cli_error(cmd, "%s: line %ld: sigma_%s without a %s column", path, lineno,
                    lh_fit_quantity_name(k), lh_fit_quantity_name(k));
          return CLI_EXIT_USAGE;
        }
      }
      if (!any) {
        cli_error(cmd,
                  "%s: line %ld: no measured column (speed_mps, max_motor_torque_nm, radius_m, "
                  "power_motor_w or cost_of_transport)",
                  path, lineno);
        return CLI_EXIT_USAGE;
      }
      continue;
    }
    /* a data row */
    if (D->nrow == LH_FIT_MAXROWS) {
      cli_error(cmd, "%s: line %ld: more than %ld rows", path, lineno, LH_FIT_MAXROWS);
      return CLI_EXIT_USAGE;
    }
    if (D->nrow == cap) {
      cap = cap ? 2 * cap : 64;
      lhFitRow* r = realloc(D->rows, sizeof(lhFitRow) * (size_t)cap);
      if (r) D->rows = r;
      long* l = realloc(D->line, sizeof(long) * (size_t)cap);
      if (l) D->line = l;
      if (!r || !l) {
        cli_error(cmd, "out of memory");
        return CLI_EXIT_FAIL;
      }
    }
    lhFitRow* r = &D->rows[D->nrow];
    memset(r, 0, sizeof(*r));
    r->gait = *base;
    for (int q = 0; q < LH_FIT_NQ; q++) r->value[q] = r->sigma[q] = NAN;
    const char* q = line;
    int c = 0;
    for (; q && c < D->ncol; c++) {
      const char* f;
      size_t n;
      q = next_field(q, &f, &n);
      const char* name = D->kind[c] == 0 ? GAITCOL[D->which[c]] : lh_fit_quantity_name(D->which[c]);
      double v;
      if (!parse_number(f, n, &v)) {
        cli_error(cmd, "%s: line %ld: column %d (%s%s): '%.*s' is not a finite number", path,
                  lineno, c + 1, D->kind[c] == 2 ? "sigma_" : "", name, (int)(n < 60 ? n : 60), f);
        return CLI_EXIT_USAGE;
      }
      if (D->kind[c] == 0) {
        switch (D->which[c]) {
        case COL_FREQ:
          r->gait.freq = v;
          break;
        case COL_AMP:
          r->gait.amp = v * M_PI / 180.0;
          break;
        case COL_WAVES:
          r->gait.waves = v;
          break;
        case COL_TURN:
          r->gait.turn = v;
          break;
        case COL_DURATION:
          if (!(v > 0)) {
            cli_error(cmd, "%s: line %ld: column %d (duration_s): %g s must be > 0", path, lineno,
                      c + 1, v);
            return CLI_EXIT_USAGE;
          }
          r->duration = v;
          break;
        default: /* a pitch or roll law: degrees but for the number of waves, as --pitch-amp */
          *law_field(&r->gait, D->which[c]) =
              (D->which[c] - COL_LAW0) % 4 == 1 ? v : v * M_PI / 180.0;
        }
      } else if (D->kind[c] == 1) {
        r->value[D->which[c]] = v;
      } else {
        if (!(v > 0)) {
          cli_error(cmd, "%s: line %ld: column %d (sigma_%s): %g must be > 0", path, lineno, c + 1,
                    name, v);
          return CLI_EXIT_USAGE;
        }
        r->sigma[D->which[c]] = v;
      }
    }
    if (c < D->ncol || q) {
      cli_error(cmd, "%s: line %ld: %s fields (the header has %d)", path, lineno,
                c < D->ncol ? "too few" : "too many", D->ncol);
      return CLI_EXIT_USAGE;
    }
    D->line[D->nrow++] = lineno;
  }
  if (!have_header) {
    cli_error(cmd, "%s: empty: no header line", path);
    return CLI_EXIT_USAGE;
  }
  if (D->nrow == 0) {
    cli_error(cmd, "%s: no measured rows after the header", path);
    return CLI_EXIT_USAGE;
  }
  return 0;
}

/* A library message "row N: ..." as "FILE: line L: ..." */
static void fit_msg(const char* cmd, const char* path, const fitData* D, const char* err) {
  long row;
  int off = 0;
  if (sscanf(err, "row %ld: %n", &row, &off) == 1 && off > 0 && row >= 1 && row <= D->nrow)
    cli_error(cmd, "%s: line %ld: %s", path, D->line[row - 1], err + off);
  else
    cli_error(cmd, "%s", strncmp(err, "fit: ", 5) ? err : err + 5);
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
  int progress;
  double t0, last;
  long budget;
} fitProgress;

static int fit_progress(void* user, long sims, double chi2) {
  fitProgress* c = (fitProgress*)user;
  const double t = now_s();
  if (c->progress && t - c->last > 0.2) {
    fprintf(stderr, "\r  %ld simulations (budget %ld), %.1f s, chi-square %.6g   ", sims, c->budget,
            t - c->t0, chi2);
    c->last = t;
  }
  return 0;
}

/* The MPI job (docs/mpi.md): one rank, or rank 0 of size ranks. */
typedef struct {
  int size;
  int served; /* rank 0 called lh_fit_mpi (else the other ranks are released at the end) */
} fitMpi;

static int fit_main(int argc, char** argv, fitMpi* mp) {
  const char* cmd = "fit";
  cliSim s;
  cli_sim_init(&s);
  lhFitProblem p = lh_fit_problem_default();
  const char *data = NULL, *out = NULL, *plot = NULL;
  int json = 0, quiet = 0;
  long max_sims = 0, threads = 0;
  double ftol = 0, xtol = 0, fd = 0, rcond = 0, stop = 0;
  for (int i = 1; i < argc; i++) {
    const char* a = argv[i];
    if (!strcmp(a, "--param")) { /* repeatable */
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v) return CLI_EXIT_USAGE;
      lhFitParam* pv = &p.par[p.npar < LH_FIT_MAXPAR ? p.npar : 0];
      const char* range;
      if (cli_param_key(cmd, v, "fluid.cd=0.5:4", p.npar, LH_FIT_MAXPAR, "values", pv->key,
                        sizeof(pv->key), &range))
        return CLI_EXIT_USAGE;
      pv->x0 = NAN;
      char rng[160], lo[64], hi[64], opt[LH_FIT_KEYLEN + 16];
      snprintf(opt, sizeof(opt), "--param %s", pv->key);
      snprintf(rng, sizeof(rng), "%s", range);
      char* at = strchr(rng, '@'); /* LO:HI@START */
      if (at) *at = 0;
      const char* colon = strchr(rng, ':');
      if (strlen(range) >= sizeof(rng) || !colon || colon == rng || !colon[1] ||
          strchr(colon + 1, ':') || (size_t)(colon - rng) >= sizeof(lo) ||
          strlen(colon + 1) >= sizeof(hi) || (at && !at[1])) {
        cli_error(cmd, "%s: '%s' is not a range LO:HI or LO:HI@START", opt, range);
        return CLI_EXIT_USAGE;
      }
      snprintf(lo, sizeof(lo), "%.*s", (int)(colon - rng), rng);
      snprintf(hi, sizeof(hi), "%s", colon + 1);
      if (!cli_double(cmd, opt, lo, &pv->lo) || !cli_double(cmd, opt, hi, &pv->hi) ||
          (at && !cli_double(cmd, opt, at + 1, &pv->x0)))
        return CLI_EXIT_USAGE;
      if (!(pv->lo < pv->hi)) {
        cli_error(cmd, "%s: the range %s needs LO < HI", opt, range);
        return CLI_EXIT_USAGE;
      }
      if (at && !(pv->x0 >= pv->lo && pv->x0 <= pv->hi)) {
        cli_error(cmd, "%s: the start %g is outside [%g, %g]", opt, pv->x0, pv->lo, pv->hi);
        return CLI_EXIT_USAGE;
      }
      if (cli_param_twice(cmd, pv->key, p.par[0].key, sizeof(p.par[0]), p.npar))
        return CLI_EXIT_USAGE;
      p.npar++;
      continue;
    }
    if (!strcmp(a, "--freq") || !strcmp(a, "--amp") || !strcmp(a, "--waves") ||
        !strcmp(a, "--turn")) {
      cli_error(cmd, "%s: the gaits are the --data file's rows (freq_hz, amp_deg, waves, turn)", a);
      return CLI_EXIT_USAGE;
    }
    int r = cli_sim_option(cmd, argc, argv, &i, &s);
    if (r < 0) return CLI_EXIT_USAGE;
    if (r > 0) continue;
    if (cli_once(cmd, &s.seen, a)) return CLI_EXIT_USAGE;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      fit_help();
      return 0;
    } else if (!strcmp(a, "--json")) {
      json = 1;
    } else if (!strcmp(a, "--quiet")) {
      quiet = 1;
    } else if (!strcmp(a, "--data")) {
      if (!(data = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--out")) {
      if (!(out = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--plot")) {
      if (!(plot = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--max-sims") || !strcmp(a, "--threads")) {
      const char* v = cli_value(cmd, argc, argv, &i);
      const int sims = !strcmp(a, "--max-sims");
      if (!v || !cli_int(cmd, a, v, 1, sims ? LH_FIT_MAXSIMS : 4096, sims ? &max_sims : &threads))
        return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--ftol") || !strcmp(a, "--xtol") || !strcmp(a, "--fd-step") ||
               !strcmp(a, "--rcond")) {
      double* dst = !strcmp(a, "--ftol")    ? &ftol
                    : !strcmp(a, "--xtol")  ? &xtol
                    : !strcmp(a, "--rcond") ? &rcond
                                            : &fd;
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v || !cli_double(cmd, a, v, dst)) return CLI_EXIT_USAGE;
      const double hi = dst == &fd ? 0.1 : 1;
      if (!(*dst > 0 && *dst < hi)) {
        cli_error(cmd, "%s: %g must be in (0, %g)", a, *dst, hi);
        return CLI_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--stop-distance")) {
      if (!cli_value_min(cmd, argc, argv, &i, 0, "m", &stop)) return CLI_EXIT_USAGE;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill fit --help')", a);
      return CLI_EXIT_USAGE;
    }
  }
  if (!data) {
    cli_error(cmd, "--data FILE.csv is required (see 'lighthill fit --help')");
    return CLI_EXIT_USAGE;
  }
  if (p.npar == 0) {
    cli_error(cmd, "nothing to fit: give --param KEY=LO:HI (e.g. fluid.cd=0.5:4)");
    return CLI_EXIT_USAGE;
  }
  char out_res[CLI_PATHMAX];
  if (out) {
    int orc = cli_out_resolve(cmd, "--out", out, out_res, sizeof(out_res));
    if (orc) return orc;
    if (cli_is_stdout(out) && json) {
      cli_error(cmd, "--out %s and --json: both would go to standard output; give --out a file",
                out);
      return CLI_EXIT_USAGE;
    }
  }
  char plot_res[CLI_PATHMAX];
  if (plot) {
    int orc = cli_out_resolve(cmd, "--plot", plot, plot_res, sizeof(plot_res));
    if (orc) return orc;
    if (cli_is_stdout(plot)) {
      cli_error(cmd, "--plot %s: a PNG goes to a file, not standard output", plot);
      return CLI_EXIT_USAGE;
    }
  }
  if (cli_input_add(cmd, "--data", data)) return CLI_EXIT_USAGE;
  lhModel* m = NULL;
  double* fitted = NULL;
  char* text = NULL;
  cJSON* root = NULL;
  fitData D;
  memset(&D, 0, sizeof(D));
  int rc = 0;
  lhGait base;
  if (cli_sim_finish(cmd, &s, &m, &base)) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  size_t len;
  char why[256];
  const int fr = lh_text_read(data, (size_t)64 << 20, &text, &len, why, sizeof(why));
  if (fr) {
    cli_error(cmd, "--data %s: %s", data, why);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if (memchr(text, 0, len)) {
    cli_error(cmd, "%s: a NUL byte: not a text CSV", data);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if ((rc = parse_csv(cmd, data, text, m, &base, &D))) goto done;
  p.nrow = D.nrow;
  p.rows = D.rows;
  p.run = cli_run_opts(&s);
  p.run.stop_distance = stop;
  p.max_sims = max_sims;
  p.ftol = ftol;
  p.xtol = xtol;
  p.fd_step = fd;
  p.rcond = rcond;
  p.threads = (int)threads;
  char err[LH_ERRLEN];
  if (!lh_fit_available()) {
    cli_error(cmd, "this lighthill was built without cminpack: install libcminpack-dev and "
                   "rebuild (docs/fit.md)");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (lh_fit_check(m, &p, err, sizeof(err))) {
    fit_msg(cmd, data, &D, err);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if (!(fitted = malloc(sizeof(double) * (size_t)D.nrow * LH_FIT_NQ))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  fitProgress pg = {!quiet && cli_progress_enabled(), now_s(), now_s(),
                    max_sims ? max_sims : 100L * (p.npar + 1) * D.nrow};
  lhFitResult res;
  int st;
#ifdef LH_HAVE_MPI
  if (mp->size > 1) {
    mp->served = 1;
    st = lh_fit_mpi(MPI_COMM_WORLD, m, &p, fit_progress, &pg, &res, fitted, err, sizeof(err));
  } else
#endif
    st = lh_fit(m, &p, fit_progress, &pg, &res, fitted, err, sizeof(err));
  if (pg.progress) fprintf(stderr, "\r%78s\r", "");
  const double wall = now_s() - pg.t0;
  if (st) {
    fit_msg(cmd, data, &D, err);
    rc = st == LH_ERR_ARG ? CLI_EXIT_USAGE : CLI_EXIT_FAIL;
    goto done;
  }
  const int n = p.npar;
  if (out) {
    cliOut fo;
    if ((rc = cli_out_open(cmd, &fo, out_res))) goto done;
    fprintf(fo.f, "line,freq_hz,amp_deg,waves,turn,duration_s");
    for (int k = COL_LAW0; k < NGAITCOL; k++)
      if (D.has_gait[k]) fprintf(fo.f, ",%s", GAITCOL[k]);
    for (int q = 0; q < LH_FIT_NQ; q++)
      if (D.measured[q]) {
        const char* qn = lh_fit_quantity_name(q);
        fprintf(fo.f, ",%s,sigma_%s,fitted_%s,residual_%s", qn, qn, qn, qn);
      }
    fprintf(fo.f, "\n");
    for (long i = 0; i < D.nrow; i++) {
      const lhFitRow* r = &D.rows[i];
      fprintf(fo.f, "%ld,%.17g,%.17g,%.17g,%.17g,%.17g", D.line[i], r->gait.freq,
              r->gait.amp * 180.0 / M_PI, r->gait.waves, r->gait.turn,
              r->duration > 0 ? r->duration : p.run.duration);
      for (int k = COL_LAW0; k < NGAITCOL; k++)
        if (D.has_gait[k]) {
          const double v = *law_field((lhGait*)&r->gait, k);
          if ((k - COL_LAW0) % 4 == 1)
            fprintf(fo.f, ",%.17g", v);
          else /* degrees as given (15, not 14.999999999999998), as swim --json's */
            fprintf(fo.f, ",%.15g", v * 180.0 / M_PI);
        }
      for (int q = 0; q < LH_FIT_NQ; q++)
        if (D.measured[q]) {
          const double sg = res.weighted ? r->sigma[q] : 1.0;
          const double f = fitted[i * LH_FIT_NQ + q];
          fprintf(fo.f, ",%.17g,%.17g,%.17g,%.17g", r->value[q], sg, f, (f - r->value[q]) / sg);
        }
      fprintf(fo.f, "\n");
    }
    if (cli_out_commit(cmd, &fo)) {
      rc = CLI_EXIT_FAIL;
      goto done;
    }
    if (cli_is_stdout(out) && (rc = cli_stdout_to_stderr(cmd))) goto done;
  }
  const double dof = (double)res.nres - n;
  if (json || plot) {
    root = cJSON_CreateObject();
    cJSON* vals = cJSON_CreateArray();
    for (int k = 0; k < n; k++) {
      cJSON* o = cJSON_CreateObject();
      cJSON_AddItemToObject(o, "key", cJSON_CreateString(p.par[k].key));
      cJSON_AddItemToObject(o, "value", cli_jnum(res.x[k]));
      cJSON_AddItemToObject(o, "se", cli_jnum(res.se[k]));
      cJSON_AddItemToObject(o, "start", cli_jnum(res.x0[k]));
      cJSON_AddItemToObject(o, "lo", cli_jnum(p.par[k].lo));
      cJSON_AddItemToObject(o, "hi", cli_jnum(p.par[k].hi));
      cJSON_AddItemToObject(o, "at_bound", cJSON_CreateBool(res.at_bound[k]));
      cJSON_AddItemToArray(vals, o);
    }
    cJSON_AddItemToObject(root, "values", vals);
    cJSON* corr = cJSON_CreateArray();
    cJSON* cov = cJSON_CreateArray();
    for (int i = 0; i < n; i++) {
      cJSON* cr = cJSON_CreateArray();
      cJSON* cv = cJSON_CreateArray();
      for (int j = 0; j < n; j++) {
        cJSON_AddItemToArray(cr, cli_jnum(res.corr[i * n + j]));
        cJSON_AddItemToArray(cv, cli_jnum(res.cov[i * n + j]));
      }
      cJSON_AddItemToArray(corr, cr);
      cJSON_AddItemToArray(cov, cv);
    }
    cJSON_AddItemToObject(root, "correlation", corr);
    cJSON_AddItemToObject(root, "covariance", cov);
    cJSON_AddItemToObject(root, "chi2", cli_jnum(res.chi2));
    cJSON_AddItemToObject(root, "chi2_start", cli_jnum(res.chi2_start));
    cJSON_AddItemToObject(root, "chi2_reduced", cli_jnum(res.chi2_red));
    cJSON_AddItemToObject(root, "dof", cli_jnumf("%.0f", dof));
    cJSON_AddItemToObject(root, "weighted", cJSON_CreateBool(res.weighted));
    cJSON_AddItemToObject(root, "rows", cli_jnumf("%.0f", (double)D.nrow));
    cJSON_AddItemToObject(root, "measurements", cli_jnumf("%.0f", (double)res.nres));
    cJSON_AddItemToObject(root, "simulations", cli_jnumf("%.0f", (double)res.sims));
    cJSON_AddItemToObject(root, "evaluations", cli_jnumf("%.0f", (double)res.evaluations));
    cJSON_AddItemToObject(root, "jacobians", cli_jnumf("%.0f", (double)res.jacobians));
    cJSON_AddItemToObject(root, "converged", cJSON_CreateBool(res.converged));
    cJSON_AddItemToObject(root, "info", cJSON_CreateString(res.info_text));
    cJSON* sv = cJSON_CreateArray();
    for (int k = 0; k < n; k++) cJSON_AddItemToArray(sv, cli_jnum(res.sv[k]));
    cJSON_AddItemToObject(root, "singular_values", sv);
    cJSON_AddItemToObject(root, "identifiable", cJSON_CreateBool(res.identifiable));
    cJSON_AddItemToObject(root, "identifiability",
                          res.identifiable ? cJSON_CreateNull()
                                           : cJSON_CreateString(res.identifiability));
    cJSON* nv = cJSON_CreateArray();
    for (int k = 0; k < n; k++) cJSON_AddItemToArray(nv, cli_jnum(res.null_vec[k]));
    cJSON_AddItemToObject(root, "weakest_combination", nv);
    cJSON* rows = cJSON_CreateArray();
    for (long i = 0; i < D.nrow; i++) {
      cJSON* o = cJSON_CreateObject();
      cJSON_AddItemToObject(o, "line", cli_jnumf("%.0f", (double)D.line[i]));
      for (int q = 0; q < LH_FIT_NQ; q++)
        if (D.measured[q]) {
          const lhFitRow* r = &D.rows[i];
          const double sg = res.weighted ? r->sigma[q] : 1.0, f = fitted[i * LH_FIT_NQ + q];
          cJSON* e = cJSON_CreateObject();
          cJSON_AddItemToObject(e, "measured", cli_jnum(r->value[q]));
          cJSON_AddItemToObject(e, "sigma", cli_jnum(sg));
          cJSON_AddItemToObject(e, "fitted", cli_jnum(f));
          cJSON_AddItemToObject(e, "residual", cli_jnum((f - r->value[q]) / sg));
          cJSON_AddItemToObject(o, lh_fit_quantity_name(q), e);
        }
      cJSON_AddItemToArray(rows, o);
    }
    cJSON_AddItemToObject(root, "residuals", rows);
    cJSON_AddItemToObject(root, "wall_s", cli_jnumf("%.3f", wall));
    if (json && lh_json_print(stdout, root, 1)) rc = CLI_EXIT_FAIL;
  }
  if (!json) {
    printf("lighthill fit: %d value%s to %ld measurements of %ld rows; %ld simulations "
           "(%d evaluations, %d Jacobians) in %.2f s",
           n, n > 1 ? "s" : "", res.nres, D.nrow, res.sims, res.evaluations, res.jacobians, wall);
    if (mp->size > 1) printf(" on %d MPI ranks", mp->size);
    printf("\n");
    printf("  %s\n", res.info_text);
    for (int k = 0; k < n; k++)
      printf("  %-24s = %-14.9g +- %-10.3g (start %.6g, bounds %g:%g)%s\n", p.par[k].key, res.x[k],
             res.se[k], res.x0[k], p.par[k].lo, p.par[k].hi, res.at_bound[k] ? " AT A BOUND" : "");
    printf("  chi-square %.6g (start %.6g), reduced %.6g with %.0f degrees of freedom; %s\n",
           res.chi2, res.chi2_start, res.chi2_red, dof,
           res.weighted ? "weights 1/sigma^2 from the sigma columns"
                        : "equal weights (no sigma columns): standard errors scaled by the "
                          "residual variance");
    if (n > 1) {
      printf("  correlation:\n");
      for (int i = 0; i < n; i++) {
        printf("    %-24s", p.par[i].key);
        for (int j = 0; j < n; j++) printf(" %7.3f", res.corr[i * n + j]);
        printf("\n");
      }
    }
    printf("  singular values of the column-scaled Jacobian:");
    for (int k = 0; k < n; k++) printf(" %.3g", res.sv[k]);
    printf("\n");
  }
  if (plot && !rc) {
    char* txt = cJSON_PrintUnformatted(root);
    const char* opts[] = {"--out", plot_res, NULL};
    if (!txt) {
      cli_error(cmd, "out of memory");
      rc = CLI_EXIT_FAIL;
    } else if (cli_python_run("fit --plot", "fitplot", opts, txt, strlen(txt))) {
      rc = CLI_EXIT_FAIL;
    }
    free(txt);
  }
  if (!res.identifiable) cli_error(cmd, "warning: %s", res.identifiability);
  if (!res.converged) cli_error(cmd, "warning: %s", res.info_text);
  if (!rc && (!res.identifiable || !res.converged)) rc = CLI_EXIT_FAIL;
done:
  cJSON_Delete(root);
  free(D.rows);
  free(D.line);
  free(fitted);
  free(text);
  lh_model_free(m);
  return rc;
}

int cmd_fit(int argc, char** argv) {
  fitMpi mp = {1, 0};
  const long launched = cli_mpi_launched();
#ifdef LH_HAVE_MPI
  if (launched) {
    int rank = 0;
    const int own = cli_mpi_join(&argc, &argv, &mp.size, &rank);
    int rc;
    if (mp.size > 1 && rank > 0) { /* a worker: the problem comes from rank 0, which prints */
      char err[LH_ERRLEN];
      int st = lh_fit_mpi(MPI_COMM_WORLD, NULL, NULL, NULL, NULL, NULL, NULL, err, sizeof(err));
      if (st == LH_ERR_NOMEM) fprintf(stderr, "lighthill fit: %s\n", err);
      /* (LH_ERR_STOPPED, LH_ERR_ARG: rank 0 had nothing to run, or says why; a failed run:
       * rank 0 says which) */
      rc = st == LH_ERR_NOMEM ? CLI_EXIT_FAIL : 0;
    } else {
      rc = fit_main(argc, argv, &mp);
      if (mp.size > 1 && !mp.served) lh_sweep_mpi_cancel(MPI_COMM_WORLD);
    }
    if (own) MPI_Finalize();
    return rc;
  }
#else
  if (launched > 1) { /* every rank would run the whole fit and write its outputs */
    cli_error("fit",
              "started as one of %ld MPI ranks, but this lighthill was built without MPI (every "
              "rank would run the whole fit): run it without mpirun, or rebuild it with MPI "
              "(docs/mpi.md)",
              launched);
    return CLI_EXIT_USAGE;
  }
#endif
  return fit_main(argc, argv, &mp);
}
