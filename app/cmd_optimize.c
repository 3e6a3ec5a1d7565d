/* SPDX-License-Identifier: MIT */
/* lighthill optimize: the fastest (or cheapest) gait within bounds under the servo's torque limit
 * (lh_optimize, docs/optimize.md). Parses, prints and writes; the library does the work. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "cli_param.h"
#include "lighthill/sweep_store.h"
#include "lighthill/optimize.h"
#ifdef LH_HAVE_MPI
#include "lighthill/mpi.h"
#endif

static void optimize_help(void) {
  printf(
      "usage: lighthill optimize [OPTIONS]\n\n"
      "Search the gait (and, optionally, numeric model values) that maximises the cruising\n"
      "speed or minimises the cost of transport, with the servo's peak torque as a constraint\n"
      "(the model's motor.torque_limit; AmphiBot III: 0.57 N m). Method (docs/optimize.md): a\n"
      "Latin-hypercube design drawn from --seed, run on all cores, then NLopt's COBYLA from its\n"
      "best distinct points (one local run per core). Each evaluation is a run from rest, as in\n"
      "lighthill sweep. The same options and seed give the same evaluations and the same best\n"
      "gait, bit for bit, whatever the thread count.\n\n"
      "variables (LO:HI is a range to search, a single number a fixed value):\n"
      "  --freq LO:HI      wave frequency nu, Hz\n"
      "  --amp LO:HI       wave amplitude A, degrees\n"
      "  --waves LO:HI     number of waves k\n"
      "  --turn LO:HI      turning offset alpha\n"
      "  --param KEY=LO:HI a numeric model value named by its model-file key, group.key or\n"
      "                    group.key[i] (docs/model-format.md), in its SI unit; e.g.\n"
      "                    segment.length[7]=0.1:0.3 (AmphiBot III's tail fin, m); repeatable\n"
      "                    (at most %d variables in all)\n"
      "  --pitch-amp LO:HI, --pitch-offset LO:HI, --pitch-phase LO:HI  (degrees),\n"
      "  --pitch-waves LO:HI (number of pitch waves), and --roll-amp, --roll-offset,\n"
      "  --roll-phase (degrees), --roll-waves: the pitch and roll laws of a 3-D model\n"
      "                    (docs/3d.md, Gaits; refused on a model with no motor of that axis);\n"
      "                    a single number fixes the value, as in swim\n"
      "  When none of these is a range, the search is over --freq 0.4:1.2 --amp 10:50\n"
      "  --waves 0.25:2 (those not fixed by a single number).\n\n"
      "objective and constraint:\n"
      "  --objective W     speed (default): maximise the cruising speed, m/s; cot: minimise\n"
      "                    the cost of transport of the last full period (dimensionless);\n"
      "                    on 3-D models also (docs/3d.md, Optimisation in 3-D), of the last\n"
      "                    full period: depth_rate: minimise the depth rate vz, m/s (earth z\n"
      "                    up: the fastest dive); climb_rate: maximise it (the fastest climb);\n"
      "                    level: minimise |vz| + W |mean head roll| (m/s) subject to speed >=\n"
      "                    --min-speed (the straightest level swim)\n"
      "  --min-speed V     level: the least cruising speed, m/s (required, > 0)\n"
      "  --roll-weight W   level: W, m/s per rad of mean roll (default 1, >= 0)\n"
      "  --no-constraint   drop the torque constraint (default: peak motor torque of the last\n"
      "                    full period <= the model's torque_limit, when it has one)\n\n"
      "search:\n"
      "  --evals N         evaluation budget, design included (default 200, 2..%ld)\n"
      "  --design N        initial-design points (default: 10 per variable, at most a third\n"
      "                    of the budget)\n"
      "  --starts N        local COBYLA runs from the best design points (default 4, <= 64)\n"
      "  --xtol X          a local run stops when its step moves every variable by less than\n"
      "                    X of its range (default 1e-4)\n"
      "  --seed N          seed of the design's draw (default 1)\n"
      "  --threads N       worker threads (default: all cores, or OMP_NUM_THREADS)\n\n"
      "run (shared with swim; gait options not searched keep the model's gait):\n",
      LH_OPT_MAXVAR, LH_OPT_MAXEVAL);
  cli_sim_help(stdout);
  printf("  --stop-distance M stop a run once the head is M m from its start (default 5, as the\n"
         "                    forward sweep; 0: never)\n\n"
         "output:\n"
         "  --out FILE.csv    one row per evaluation, in the order (start, k): evaluation,\n"
         "                    start (0 = the design, s = local run s), the sweep's columns\n"
         "                    (docs/reproduction.md) with the pitch and roll variables (deg;\n"
         "                    waves) and the model variables after turn, with a 3-D objective\n"
         "                    vz_mps, pitch_mean_rad, roll_mean_rad (the last period's), then\n"
         "                    objective and feasible (1: a result within the constraint);\n"
         "                    -: on stdout (the summary then goes to stderr)\n"
         "  --json            print the result as JSON on stdout: {\"best\": {the CSV's columns},\n"
         "                    \"evaluations\": N, ...}; otherwise a summary\n"
         "  --quiet           no progress on stderr\n"
         "  --help            this text\n\n"
         "Under mpirun or srun (a build with MPI) the design points and the local runs are shared\n"
         "by the ranks; the CSV and the JSON are those of one process (docs/mpi.md).\n"
         "Exit status: 0 a feasible gait was found; 1 none was (the CSV and JSON still say what\n"
         "was tried) or a write failed; 2 bad usage or input.\n");
}

/* "LO:HI" -> a range (1), a plain number -> a fixed value (0), else -1 (printed). */
static int range_or_value(const char* cmd, const char* opt, const char* v, double* lo, double* hi) {
  const char* colon = strchr(v, ':');
  if (!colon) return cli_double(cmd, opt, v, lo) ? 0 : -1;
  char a[64], b[64];
  const size_t la = (size_t)(colon - v), lb = strlen(colon + 1);
  if (la == 0 || lb == 0 || la >= sizeof(a) || lb >= sizeof(b) || strchr(colon + 1, ':')) {
    cli_error(cmd, "%s: '%s' is not LO:HI or a number", opt, v);
    return -1;
  }
  memcpy(a, v, la);
  a[la] = 0;
  memcpy(b, colon + 1, lb + 1);
  if (!cli_double(cmd, opt, a, lo) || !cli_double(cmd, opt, b, hi)) return -1;
  if (!(*lo < *hi)) {
    cli_error(cmd, "%s: the range %s needs LO < HI", opt, v);
    return -1;
  }
  return 1;
}

typedef struct {
  char** rows; /* (start, k) in completion order: kept and sorted at the end */
  int* start;
  long* k;
  long n, cap;
  int progress, objective, failed;
  long budget;
  double t0, last;
  const lhOptProblem* p;
  double best;
  int have_best;
  long nobjective, ndrift; /* evaluations with an objective; of a drifting robot */
} optCtx;

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The pitch and roll variables: their column names and the factor from the library's unit. */
static const char* const opt_law_opt[8] = {"--pitch-amp",   "--pitch-waves", "--pitch-offset",
                                           "--pitch-phase", "--roll-amp",    "--roll-waves",
                                           "--roll-offset", "--roll-phase"};
static const char* const opt_law_col[8] = {"pitch_amp_deg",   "pitch_waves",   "pitch_offset_deg",
                                           "pitch_phase_deg", "roll_amp_deg",  "roll_waves",
                                           "roll_offset_deg", "roll_phase_deg"};
static double opt_law_scale(int kind) { /* rad -> deg but for the waves */
  return kind == LH_OPT_PITCH_WAVES || kind == LH_OPT_ROLL_WAVES ? 1.0 : 180.0 / M_PI;
}
static int opt_obj3d(int objective) {
  return objective == LH_OBJ_DEPTH_RATE || objective == LH_OBJ_CLIMB_RATE ||
         objective == LH_OBJ_LEVEL;
}
/* The objective's name (--objective) and what the summary calls it. */
static const char* const opt_obj_names[5] = {"speed", "cot", "depth_rate", "climb_rate", "level"};
static const char* const opt_obj_words[5] = {"speed", "cost of transport", "depth rate",
                                             "climb rate", "level-swim measure"};

/* The row of e without its evaluation number: start, gait and model columns, the sweep's
 * result columns, objective, feasible. */
static void opt_row(char* b, size_t n, const lhOptProblem* p, const lhOptEval* e) {
  char gv[4][40];
  const double g[4] = {e->gait.freq, e->gait.amp * 180.0 / M_PI, e->gait.waves, e->gait.turn};
  for (int a = 0; a < 4; a++) lh_format_exact(g[a], gv[a], sizeof(gv[a]));
  size_t o = (size_t)snprintf(b, n, "%d,%s,%s,%s,%s", e->start, gv[0], gv[1], gv[2], gv[3]);
  for (int k = 0; k < p->nvar && o < n; k++)
    if (p->var[k].kind > LH_OPT_MODEL) { /* a pitch or roll law: deg, or waves */
      char v[40];
      lh_format_exact(e->x[k] * opt_law_scale(p->var[k].kind), v, sizeof(v));
      o += (size_t)snprintf(b + o, n - o, ",%s", v);
    }
  for (int k = 0; k < p->nvar && o < n; k++)
    if (p->var[k].kind == LH_OPT_MODEL) {
      char v[40];
      lh_format_exact(e->x[k], v, sizeof(v));
      o += (size_t)snprintf(b + o, n - o, ",%s", v);
    }
  char res[1024], obj[40] = "";
  lh_sweep_result_text(&e->r, 0, e->gait.turn != 0, 0, res, sizeof(res));
  if (!isnan(e->objective)) snprintf(obj, sizeof(obj), "%.17g", e->objective);
  if (o < n) o += (size_t)snprintf(b + o, n - o, ",%s", res);
  if (opt_obj3d(p->objective) && o < n) { /* the last period's 3-D means (docs/3d.md) */
    const double m3[3] = {e->r.last.vz, e->r.last.pitch, e->r.last.roll};
    for (int a = 0; a < 3 && o < n; a++) {
      char v[40] = "";
      if (isfinite(m3[a])) snprintf(v, sizeof(v), "%.17g", m3[a]);
      o += (size_t)snprintf(b + o, n - o, ",%s", v);
    }
  }
  if (o < n) snprintf(b + o, n - o, ",%s,%d", obj, e->feasible);
}

static int opt_on_eval(void* user, const lhOptEval* e, const lhData* d) {
  (void)d;
  optCtx* c = (optCtx*)user;
  if (c->n == c->cap) {
    const long cap = c->cap ? 2 * c->cap : 256;
    char** r = realloc(c->rows, sizeof(char*) * (size_t)cap);
    if (r) c->rows = r;
    int* s = realloc(c->start, sizeof(int) * (size_t)cap);
    if (s) c->start = s;
    long* k = realloc(c->k, sizeof(long) * (size_t)cap);
    if (k) c->k = k;
    if (!r || !s || !k) return c->failed = 1;
    c->cap = cap;
  }
  char line[4096];
  opt_row(line, sizeof(line), c->p, e);
  if (!(c->rows[c->n] = strdup(line))) return c->failed = 1;
  c->start[c->n] = e->start;
  c->k[c->n] = e->k;
  c->n++;
  c->nobjective += isfinite(e->objective);
  c->ndrift += (e->r.warnings & LH_WARN_DRIFT) != 0;
  if (e->feasible) {
    const int speed = c->objective == LH_OBJ_SPEED || c->objective == LH_OBJ_CLIMB_RATE;
    if (!c->have_best || (speed ? e->objective > c->best : e->objective < c->best))
      c->best = e->objective;
    c->have_best = 1;
  }
  const double t = now_s();
  if (c->progress && (t - c->last > 0.2 || c->n == c->budget)) {
    if (c->have_best)
      fprintf(stderr, "\r  %ld/%ld evaluations, %.1f s, best %s %.6g%s   ", c->n, c->budget,
              t - c->t0, opt_obj_words[c->objective], c->best,
              c->objective == LH_OBJ_COT ? "" : " m/s");
    else
      fprintf(stderr, "\r  %ld/%ld evaluations, %.1f s, nothing feasible yet   ", c->n, c->budget,
              t - c->t0);
    c->last = t;
  }
  return 0;
}

/* Sort the rows by (start, k): insertion of indices (the budget is small). */
static long* opt_order(const optCtx* c) {
  long* ord = malloc(sizeof(long) * (size_t)(c->n > 0 ? c->n : 1));
  if (!ord) return NULL;
  for (long i = 0; i < c->n; i++) {
    long j = i;
    while (j > 0 && (c->start[ord[j - 1]] > c->start[i] ||
                     (c->start[ord[j - 1]] == c->start[i] && c->k[ord[j - 1]] > c->k[i]))) {
      ord[j] = ord[j - 1];
      j--;
    }
    ord[j] = i;
  }
  return ord;
}

/* The header: evaluation,start,freq_hz,amp_deg,waves,turn,<keys>,<sweep results>,objective,
 * feasible */
static void opt_header(char* b, size_t n, const lhOptProblem* p) {
  size_t o = (size_t)snprintf(b, n, "evaluation,start,freq_hz,amp_deg,waves,turn");
  for (int k = 0; k < p->nvar && o < n; k++)
    if (p->var[k].kind > LH_OPT_MODEL)
      o += (size_t)snprintf(b + o, n - o, ",%s", opt_law_col[p->var[k].kind - LH_OPT_PITCH_AMP]);
  for (int k = 0; k < p->nvar && o < n; k++)
    if (p->var[k].kind == LH_OPT_MODEL) o += (size_t)snprintf(b + o, n - o, ",%s", p->var[k].key);
  if (o < n) o += (size_t)snprintf(b + o, n - o, ",%s", lh_sweep_result_header());
  if (opt_obj3d(p->objective) && o < n)
    o += (size_t)snprintf(b + o, n - o, ",vz_mps,pitch_mean_rad,roll_mean_rad");
  if (o < n) snprintf(b + o, n - o, ",objective,feasible");
}

/* A library message without its "optimize: " (the CLI's "lighthill optimize: " names it). */
static const char* opt_msg(const char* err) {
  return strncmp(err, "optimize: ", 10) ? err : err + 10;
}

/* {"name": value, ...} of one row under its header: numbers raw, empty fields null, the status
 * a string. */
static cJSON* row_object(const char* header, const char* row) {
  cJSON* o = cJSON_CreateObject();
  const char *h = header, *r = row;
  while (o && *h) {
    const char* he = strchr(h, ',');
    const char* re = strchr(r, ',');
    const size_t hl = he ? (size_t)(he - h) : strlen(h), rl = re ? (size_t)(re - r) : strlen(r);
    char name[128], val[128];
    snprintf(name, sizeof(name), "%.*s", (int)(hl < 127 ? hl : 127), h);
    snprintf(val, sizeof(val), "%.*s", (int)(rl < 127 ? rl : 127), r);
    cJSON* v = !val[0]                   ? cJSON_CreateNull()
               : !strcmp(name, "status") ? cJSON_CreateString(val)
               : !strcmp(name, "feasible") || !strcmp(name, "torque_limited")
                   ? cJSON_CreateBool(val[0] == '1')
                   : cli_jnum_text(val); /* shortest exact */
    cJSON_AddItemToObject(o, name, v);
    if (!he || !re) break;
    h = he + 1;
    r = re + 1;
  }
  return o;
}

/* The MPI job (docs/mpi.md): one rank, or rank 0 of size ranks. */
typedef struct {
  int size;
  int served; /* rank 0 called lh_optimize_mpi (else the other ranks are released at the end) */
} optMpi;

static int optimize_main(int argc, char** argv, optMpi* mp) {
  const char* cmd = "optimize";
  cliSim s;
  cli_sim_init(&s);
  lhOptProblem p = lh_opt_problem_default();
  p.nvar = 0;
  static const char* gopt[4] = {"--freq", "--amp", "--waves", "--turn"};
  double glo[4], ghi[4];
  int granged[4] = {0, 0, 0, 0}, gfixed[4] = {0, 0, 0, 0};
  double llo[8], lhi[8]; /* the pitch and roll law ranges, in the CLI's units */
  int lranged[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  double min_speed = NAN, roll_weight = NAN;
  const char* out = NULL;
  int json = 0, quiet = 0, no_constraint = 0, objective = LH_OBJ_SPEED;
  long evals = 200, design = 0, starts = 0, seed = 1, threads = 0;
  double xtol = 0, stop = 5.0;
  lhOptVar pvars[LH_OPT_MAXVAR];
  int npv = 0;
  for (int i = 1; i < argc; i++) {
    const char* a = argv[i];
    int gi = -1;
    for (int k = 0; k < 4; k++)
      if (!strcmp(a, gopt[k])) gi = k;
    if (gi >= 0) {
      if (cli_once(cmd, &s.seen, a)) return CLI_EXIT_USAGE;
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v) return CLI_EXIT_USAGE;
      int r = range_or_value(cmd, a, v, &glo[gi], &ghi[gi]);
      if (r < 0) return CLI_EXIT_USAGE;
      if (r) {
        granged[gi] = 1;
      } else {
        gfixed[gi] = 1;
        double* f[4] = {&s.freq, &s.amp_deg, &s.waves, &s.turn};
        *f[gi] = glo[gi];
      }
      continue;
    }
    int li = -1; /* a pitch or roll law with a range (a single number: swim's option) */
    for (int k = 0; k < 8; k++)
      if (!strcmp(a, opt_law_opt[k]) && i + 1 < argc && strchr(argv[i + 1], ':')) li = k;
    if (li >= 0) {
      if (cli_once(cmd, &s.seen, a)) return CLI_EXIT_USAGE;
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v || range_or_value(cmd, a, v, &llo[li], &lhi[li]) != 1) return CLI_EXIT_USAGE;
      lranged[li] = 1;
      continue;
    }
    if (!strcmp(a, "--param")) { /* repeatable */
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v) return CLI_EXIT_USAGE;
      lhOptVar* pv = &pvars[npv < LH_OPT_MAXVAR ? npv : 0];
      lhOptVar nv;
      memset(&nv, 0, sizeof(nv));
      const char* range;
      if (cli_param_key(cmd, v, "segment.length[7]=0.1:0.3", npv, LH_OPT_MAXVAR, "variables",
                        nv.key, sizeof(nv.key), &range))
        return CLI_EXIT_USAGE;
      *pv = nv;
      pv->kind = LH_OPT_MODEL;
      char opt[LH_OPT_KEYLEN + 16];
      snprintf(opt, sizeof(opt), "--param %s", pv->key);
      int r = range_or_value(cmd, opt, range, &pv->lo, &pv->hi);
      if (r < 0) return CLI_EXIT_USAGE;
      if (r == 0) {
        cli_error(cmd,
                  "%s: '%s' is not a range LO:HI (a fixed model value belongs in the "
                  "model file)",
                  opt, range);
        return CLI_EXIT_USAGE;
      }
      if (cli_param_twice(cmd, pv->key, pvars[0].key, sizeof(pvars[0]), npv)) return CLI_EXIT_USAGE;
      npv++;
      continue;
    }
    int r = cli_sim_option(cmd, argc, argv, &i, &s);
    if (r < 0) return CLI_EXIT_USAGE;
    if (r > 0) continue;
    if (cli_once(cmd, &s.seen, a)) return CLI_EXIT_USAGE;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      optimize_help();
      return 0;
    } else if (!strcmp(a, "--json")) {
      json = 1;
    } else if (!strcmp(a, "--quiet")) {
      quiet = 1;
    } else if (!strcmp(a, "--no-constraint")) {
      no_constraint = 1;
    } else if (!strcmp(a, "--objective")) {
      /* lhObjective's order */
      if ((objective = cli_choice(cmd, argc, argv, &i, "an objective", opt_obj_names, 5)) < 0)
        return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--min-speed")) {
      if (!cli_value_min(cmd, argc, argv, &i, 0, "m/s", &min_speed)) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--roll-weight")) {
      if (!cli_value_min(cmd, argc, argv, &i, 0, "m/s per rad", &roll_weight))
        return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--out")) {
      if (!(out = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--evals") || !strcmp(a, "--design") || !strcmp(a, "--starts") ||
               !strcmp(a, "--seed") || !strcmp(a, "--threads")) {
      const char* v = cli_value(cmd, argc, argv, &i);
      long* dst = !strcmp(a, "--evals")    ? &evals
                  : !strcmp(a, "--design") ? &design
                  : !strcmp(a, "--starts") ? &starts
                  : !strcmp(a, "--seed")   ? &seed
                                           : &threads;
      const long lo = !strcmp(a, "--evals") ? 2 : !strcmp(a, "--threads") ? 1 : 0;
      const long hi = !strcmp(a, "--evals")     ? LH_OPT_MAXEVAL
                      : !strcmp(a, "--design")  ? LH_OPT_MAXEVAL
                      : !strcmp(a, "--starts")  ? 64
                      : !strcmp(a, "--threads") ? 4096
                                                : 2147483647L;
      if (!v || !cli_int(cmd, a, v, lo, hi, dst)) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--xtol")) {
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v || !cli_double(cmd, a, v, &xtol)) return CLI_EXIT_USAGE;
      if (!(xtol > 0 && xtol < 1)) {
        cli_error(cmd, "--xtol: %g must be in (0, 1) (a fraction of each variable's range)", xtol);
        return CLI_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--stop-distance")) {
      if (!cli_value_min(cmd, argc, argv, &i, 0, "m", &stop)) return CLI_EXIT_USAGE;
      if (stop > CLI_MAX_DISTANCE) {
        cli_error(cmd, "--stop-distance: %g m is too far (at most %g m)", stop, CLI_MAX_DISTANCE);
        return CLI_EXIT_USAGE;
      }
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill optimize --help')", a);
      return CLI_EXIT_USAGE;
    }
  }
  if (design > evals) {
    cli_error(cmd, "--design: %ld points exceed the budget (--evals %ld)", design, evals);
    return CLI_EXIT_USAGE;
  }
  /* the variables: the ranges given, or the default search over those not fixed */
  const double dlo[4] = {0.4, 10, 0.25, 0}, dhi[4] = {1.2, 50, 2, 0};
  int any_range = granged[0] || granged[1] || granged[2] || granged[3];
  for (int k = 0; k < 8; k++) any_range |= lranged[k];
  for (int k = 0; k < 4; k++) {
    const int use = any_range ? granged[k] : (k < 3 && !gfixed[k]);
    if (!use) continue;
    lhOptVar* v = &p.var[p.nvar++];
    memset(v, 0, sizeof(*v));
    v->kind = LH_OPT_FREQ + k;
    v->lo = any_range ? glo[k] : dlo[k];
    v->hi = any_range ? ghi[k] : dhi[k];
    if (k == 1) { /* degrees -> rad, as cli_sim_finish converts --amp */
      v->lo *= M_PI / 180.0;
      v->hi *= M_PI / 180.0;
    }
  }
  for (int k = 0; k < 8; k++) {
    if (!lranged[k] || p.nvar >= LH_OPT_MAXVAR) continue;
    lhOptVar* v = &p.var[p.nvar++];
    memset(v, 0, sizeof(*v));
    v->kind = LH_OPT_PITCH_AMP + k;
    const double f = opt_law_scale(v->kind) == 1.0 ? 1.0 : M_PI / 180.0; /* degrees -> rad, */
    v->lo = llo[k] * f;                                                  /* as --amp */
    v->hi = lhi[k] * f;
  }
  if (p.nvar + npv > LH_OPT_MAXVAR) {
    cli_error(cmd, "at most %d variables (%d given)", LH_OPT_MAXVAR, p.nvar + npv);
    return CLI_EXIT_USAGE;
  }
  for (int k = 0; k < npv; k++) p.var[p.nvar++] = pvars[k];
  if (p.nvar == 0) {
    cli_error(cmd, "nothing to search: give a range LO:HI to --freq, --amp, --waves, --turn or "
                   "--param");
    return CLI_EXIT_USAGE;
  }
  char out_res[CLI_PATHMAX];
  if (out) {
    int orc = cli_out_resolve(cmd, "--out", out, out_res, sizeof(out_res));
    if (orc) return orc;
  }
  if (out && cli_is_stdout(out) && json) { /* (--out - alone: the summary goes to stderr) */
    cli_error(cmd, "--out %s and --json: both would go to standard output; give --out a file", out);
    return CLI_EXIT_USAGE;
  }
  lhModel* m = NULL;
  int rc = 0;
  optCtx c;
  memset(&c, 0, sizeof(c));
  long* ord = NULL;
  cJSON* root = NULL;
  if (cli_sim_finish(cmd, &s, &m, &p.base)) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if (opt_obj3d(objective) && !lh_model_is_3d(m)) {
    cli_error(cmd,
              "--objective %s: the model %s is planar (no pitch, roll or oblique joint, no "
              "buoyancy), so its depth rate and roll are 0 at every gait; the 3-D objectives are "
              "for 3-D models (docs/3d.md, Optimisation in 3-D)",
              opt_obj_names[objective], m->name);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if (objective == LH_OBJ_LEVEL && !(min_speed > 0)) {
    cli_error(cmd,
              "--objective level needs --min-speed V (m/s, > 0): a robot that does not swim "
              "is level%s",
              isnan(min_speed) ? "" : " (got 0)");
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if (objective != LH_OBJ_LEVEL && (!isnan(min_speed) || !isnan(roll_weight))) {
    cli_error(cmd, "%s is for --objective level (the objective is %s)",
              !isnan(min_speed) ? "--min-speed" : "--roll-weight", opt_obj_names[objective]);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  p.objective = objective;
  if (objective == LH_OBJ_LEVEL) {
    p.min_speed = min_speed;
    if (!isnan(roll_weight)) p.roll_weight = roll_weight;
  }
  p.run = cli_run_opts(&s);
  p.run.stop_distance = stop;
  p.torque_constraint = !no_constraint && m->torque_limit > 0;
  p.max_evals = evals;
  p.design = design;
  p.starts = (int)starts;
  p.xtol = xtol;
  p.seed = (unsigned long long)seed;
  p.threads = (int)threads;
  char err[LH_ERRLEN];
  if (!lh_optimize_available()) {
    cli_error(cmd, "this lighthill was built without NLopt: install libnlopt-dev and rebuild");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (lh_opt_check(m, &p, err, sizeof(err))) {
    cli_error(cmd, "%s", opt_msg(err));
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  c.p = &p;
  c.objective = objective;
  c.budget = evals;
  c.progress = !quiet && cli_progress_enabled();
  c.t0 = c.last = now_s();
  lhOptResult res;
  int st;
#ifdef LH_HAVE_MPI
  if (mp->size > 1) {
    mp->served = 1;
    st = lh_optimize_mpi(MPI_COMM_WORLD, m, &p, opt_on_eval, &c, &res, err, sizeof(err));
  } else
#endif
    st = lh_optimize(m, &p, opt_on_eval, &c, &res, err, sizeof(err));
  if (c.progress) fprintf(stderr, "\r%70s\r", "");
  const double wall = now_s() - c.t0;
  if (c.failed || st == LH_ERR_NOMEM) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (st) {
    cli_error(cmd, "%s", opt_msg(err));
    rc = st == LH_ERR_ARG ? CLI_EXIT_USAGE : CLI_EXIT_FAIL;
    goto done;
  }
  if (!(ord = opt_order(&c))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  char header[2048];
  opt_header(header, sizeof(header), &p);
  long best_i = -1; /* the best evaluation's number in the CSV order */
  for (long i = 0; i < c.n; i++)
    if (c.start[ord[i]] == res.best.start && c.k[ord[i]] == res.best.k) best_i = i;
  if (out) {
    cliOut fo;
    if ((rc = cli_out_open(cmd, &fo, out_res))) goto done;
    fprintf(fo.f, "%s\n", header);
    for (long i = 0; i < c.n; i++) fprintf(fo.f, "%ld,%s\n", i, c.rows[ord[i]]);
    if (cli_out_commit(cmd, &fo)) {
      rc = CLI_EXIT_FAIL;
      goto done;
    }
    if (cli_is_stdout(out) && (rc = cli_stdout_to_stderr(cmd))) goto done; /* the summary */
  }
  const char* objname = opt_obj_names[objective];
  if (json) {
    root = cJSON_CreateObject();
    if (best_i >= 0) {
      char row[4200];
      snprintf(row, sizeof(row), "%ld,%s", best_i, c.rows[ord[best_i]]);
      cJSON* bo = row_object(header, row);
      /* torque_limited's meaning by name (docs/file-formats.md), and the run's warnings */
      cJSON_AddItemToObject(bo, "exceeds_torque_limit",
                            isfinite(res.best.r.res.max_motor_torque)
                                ? cJSON_CreateBool(res.best.r.torque_limited)
                                : cJSON_CreateNull());
      cJSON* wl = cJSON_CreateArray();
      for (int w = 1; w <= LH_WARN_NO_POWER; w <<= 1)
        if (res.best.r.warnings & w)
          cJSON_AddItemToArray(wl, cJSON_CreateString(lh_warning_name(w)));
      cJSON_AddItemToObject(bo, "warnings", wl);
      cJSON_AddItemToObject(root, "best", bo);
    } else {
      cJSON_AddItemToObject(root, "best", cJSON_CreateNull());
    }
    cJSON_AddItemToObject(root, "found", cJSON_CreateBool(res.found));
    cJSON_AddItemToObject(root, "evaluations", cli_jnumf("%.0f", (double)res.evaluations));
    cJSON_AddItemToObject(root, "design", cli_jnumf("%.0f", (double)res.design));
    cJSON_AddItemToObject(root, "local_runs", cli_jnumf("%.0f", (double)res.starts));
    cJSON_AddItemToObject(root, "objective", cJSON_CreateString(objname));
    cJSON_AddItemToObject(root, "constraint",
                          p.torque_constraint ? cJSON_CreateString("max_motor_torque_nm <= "
                                                                   "torque_limit_nm")
                                              : cJSON_CreateNull());
    if (objective == LH_OBJ_LEVEL) { /* (only then: the other objectives' JSON as before) */
      cJSON_AddItemToObject(root, "min_speed_mps", cli_jnum(p.min_speed));
      cJSON_AddItemToObject(root, "roll_weight_mps_per_rad", cli_jnum(p.roll_weight));
    }
    cJSON_AddItemToObject(root, "torque_limit_nm", cli_jnum(m->torque_limit));
    cJSON_AddItemToObject(root, "method",
                          cJSON_CreateString("Latin-hypercube design, then NLopt COBYLA local "
                                             "runs from its best distinct points"));
    cJSON_AddItemToObject(root, "seed", cli_jnumf("%.0f", (double)seed));
    cJSON* vars = cJSON_CreateArray();
    static const char* const vn[] = {"freq_hz", "amp_deg", "waves", "turn"};
    for (int k = 0; k < p.nvar; k++) {
      const lhOptVar* v = &p.var[k];
      const double f = v->kind == LH_OPT_AMP    ? 180.0 / M_PI
                       : v->kind > LH_OPT_MODEL ? opt_law_scale(v->kind)
                                                : 1.0;
      cJSON* o = cJSON_CreateObject();
      cJSON_AddItemToObject(o, "name",
                            cJSON_CreateString(v->kind == LH_OPT_MODEL ? v->key
                                               : v->kind > LH_OPT_MODEL
                                                   ? opt_law_col[v->kind - LH_OPT_PITCH_AMP]
                                                   : vn[v->kind]));
      cJSON_AddItemToObject(o, "lo", cli_jnum(v->lo * f));
      cJSON_AddItemToObject(o, "hi", cli_jnum(v->hi * f));
      cJSON_AddItemToArray(vars, o);
    }
    cJSON_AddItemToObject(root, "variables", vars);
    cJSON_AddItemToObject(root, "wall_s", cli_jnumf("%.3f", wall));
    if (lh_json_print(stdout, root, 1)) rc = CLI_EXIT_FAIL;
  } else {
    const lhOptEval* b = &res.best;
    printf("lighthill optimize: %ld evaluations (%ld design, %d local runs) in %.2f s",
           res.evaluations, res.design, res.starts, wall);
    if (mp->size > 1) printf(" on %d MPI ranks", mp->size);
    printf("\n");
    if (best_i >= 0) {
      printf("  %s: nu = %.6g Hz, A = %.6g deg, k = %.6g, alpha = %.6g",
             res.found ? "best" : "least infeasible", b->gait.freq, b->gait.amp * 180 / M_PI,
             b->gait.waves, b->gait.turn);
      for (int k = 0; k < p.nvar; k++)
        if (p.var[k].kind > LH_OPT_MODEL)
          printf(", %s = %.6g", opt_law_col[p.var[k].kind - LH_OPT_PITCH_AMP],
                 b->x[k] * opt_law_scale(p.var[k].kind));
      for (int k = 0; k < p.nvar; k++)
        if (p.var[k].kind == LH_OPT_MODEL) printf(", %s = %.6g", p.var[k].key, b->x[k]);
      printf("\n  speed %.6g m/s, peak motor torque %.4g N m", b->r.res.speed,
             b->r.res.max_motor_torque);
      if (m->torque_limit > 0) printf(" (limit %g N m)", m->torque_limit);
      if (opt_obj3d(objective))
        printf(", depth rate %.6g m/s, mean pitch %.6g deg, mean roll %.6g deg", b->r.last.vz,
               b->r.last.pitch * 180 / M_PI, b->r.last.roll * 180 / M_PI);
      if (objective == LH_OBJ_LEVEL && isfinite(b->objective))
        printf(", |vz| + %g |roll| = %.6g m/s", p.roll_weight, b->objective);
      if (objective == LH_OBJ_COT && isfinite(b->objective))
        printf(", cost of transport %.6g", b->objective);
      else if (objective == LH_OBJ_COT)
        printf(", cost of transport n/a (%s)", b->r.warnings & LH_WARN_NO_MOTION
                                                   ? "the head did not move"
                                               : b->r.warnings & LH_WARN_NO_POWER ? "no motor power"
                                               : b->r.warnings & LH_WARN_DRIFT    ? "drift"
                                                                               : "no full period");
      if (b->r.warnings & LH_WARN_DRIFT) printf(" (drift: sinks or rises, no swimming speed)");
      printf("  [evaluation %ld%s%s]\n", best_i, out ? " in " : "",
             !out                 ? ""
             : cli_is_stdout(out) ? "standard output"
                                  : out);
      for (int w = 1; w <= LH_WARN_NO_POWER; w <<= 1)
        if (b->r.warnings & w && w != LH_WARN_DRIFT) { /* drift: said above */
          char t[512];
          cli_warning_text(t, sizeof(t), m, &b->gait, &b->r, w);
          printf("  warning: %s: %s\n", lh_warning_name(w), t);
        }
    }
  }
  if (!res.found) {
    char rows_hint[CLI_PATHMAX + 64]; /* where each evaluation's status is */
    if (!out)
      snprintf(rows_hint, sizeof(rows_hint),
               " (--out FILE.csv writes every evaluation with its status)");
    else
      snprintf(rows_hint, sizeof(rows_hint), " (see the rows' status in %s)",
               cli_is_stdout(out) ? "standard output" : out);
    const char* what = objective == LH_OBJ_SPEED ? "a speed"
                       : objective == LH_OBJ_COT ? "a cost of transport"
                                                 : "a depth rate";
    if (c.nobjective == 0 && c.ndrift > 0)
      cli_error(cmd,
                "no evaluated gait gave %s: %ld of the %ld runs drift (the net weight does more "
                "work than the motors: the robot sinks or rises; status drift)%s%s",
                what, c.ndrift, c.n,
                c.ndrift < c.n ? ", the others did not swim a full period or failed" : "",
                c.ndrift < c.n ? rows_hint : "");
    else if (c.nobjective == 0)
      cli_error(cmd, "no evaluated gait gave %s within the bounds (%s)%s", what,
                objective == LH_OBJ_COT ? "undefined where the head does not move or the motors "
                                          "put in no power"
                                        : "no run completed a full period",
                rows_hint);
    else
      cli_error(cmd, "no evaluated gait %s within the bounds%s",
                objective == LH_OBJ_LEVEL
                    ? (p.torque_constraint ? "reached --min-speed and kept the torque limit"
                                           : "reached --min-speed")
                : p.torque_constraint ? "kept the torque limit"
                                      : "gave a result",
                rows_hint);
    if (!rc) rc = CLI_EXIT_FAIL;
  }
done:
  cJSON_Delete(root);
  for (long i = 0; i < c.n; i++) free(c.rows[i]);
  free(c.rows);
  free(c.start);
  free(c.k);
  free(ord);
  lh_model_free(m);
  return rc;
}

int cmd_optimize(int argc, char** argv) {
  optMpi mp = {1, 0};
  const long launched = cli_mpi_launched();
#ifdef LH_HAVE_MPI
  if (launched) {
    int rank = 0;
    const int own = cli_mpi_join(&argc, &argv, &mp.size, &rank);
    int rc;
    if (mp.size > 1 && rank > 0) { /* a worker: the problem comes from rank 0 */
      char err[LH_ERRLEN];
      int st = lh_optimize_mpi(MPI_COMM_WORLD, NULL, NULL, NULL, NULL, NULL, err, sizeof(err));
      if (st == LH_ERR_NOMEM) fprintf(stderr, "lighthill optimize: %s\n", err);
      /* (LH_ERR_STOPPED, LH_ERR_ARG: rank 0 had nothing to run, or says why) */
      rc = st == LH_OK || st == LH_ERR_STOPPED || st == LH_ERR_ARG ? 0 : CLI_EXIT_FAIL;
    } else {
      rc = optimize_main(argc, argv, &mp);
      if (mp.size > 1 && !mp.served) lh_sweep_mpi_cancel(MPI_COMM_WORLD);
    }
    if (own) MPI_Finalize();
    return rc;
  }
#else
  if (launched > 1) {
    cli_error("optimize",
              "started as one of %ld MPI ranks, but this lighthill was built without MPI (every "
              "rank would run the whole search): run it without mpirun, or rebuild it with MPI "
              "(docs/mpi.md)",
              launched);
    return CLI_EXIT_USAGE;
  }
#endif
  return optimize_main(argc, argv, &mp);
}
