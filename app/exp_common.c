/* SPDX-License-Identifier: MIT */
/* What the commands of the paper's section 5 share (exp_common.h): small helpers (also the
 * sweep's), and the options, run and callbacks of the single-gait commands midlines, lateral,
 * thrust and transient (cmd_midlines.c, cmd_lateral.c, cmd_thrust.c, cmd_transient.c). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "exp_common.h"
#include "lighthill/experiments.h"

/* ---- small helpers ---------------------------------------------------------------------- */

double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* v rounded to 15 significant digits (what a range step lands on: 0.4 + 3 * 0.2 -> 1). */
double canon15(double v) {
  char b[40];
  snprintf(b, sizeof(b), "%.15g", v);
  return strtod(b, NULL);
}

/* ---- the single-gait commands ----------------------------------------------------------- */

void exp_help_common(int allowed) {
  cli_sim_help(stdout);
  if (allowed & OPT_CYCLE)
    printf(
        "  --cycle K         the cycle [K T, (K+1) T] (default 3: 3T-4T, after the transient)\n");
  if (allowed & OPT_SNAP)
    printf("  --snapshots N     snapshots evenly spread over the cycle (default 10)\n");
  if (allowed & OPT_EVERY)
    printf("  --every N         one row every N steps (default 1: every step)\n");
  if (allowed & OPT_PERIODS)
    printf("  --periods P       run P periods from rest (default 3)\n"
           "  --per-period N    snapshots per period (default 1: t = 0, T, .., P T)\n"
           "  --speeds FILE     also write each period's speed (columns: docs/reproduction.md;\n"
           "                    -: on stdout)\n");
  if (allowed & OPT_QUIET)
    printf("  --quiet           do not print the cycle means\n");
  else
    printf("  --quiet           accepted (this command prints nothing but errors)\n");
  printf("  --out FILE.csv    the CSV, written atomically (required%s)\n"
         "                    (-: on stdout, row by row)\n"
         "  --help            this text\n\n"
         "The run lasts exactly as long as needed (--duration is not used). Columns:\n"
         "docs/reproduction.md. Each option at most once. Outputs are written to FILE.tmp.PID\n"
         "and renamed over FILE (symlinks followed); a directory, device or FIFO is refused\n"
         "(exit 2), as are two outputs naming the same file. Snapshots closer than --dt and\n"
         "CSVs of more than 1e7 rows are refused. Exit status: 0 ok, 1 the run failed\n"
         "(diverged) or a file could not be written, 2 bad usage or input.\n",
         (allowed & OPT_PERIODS) ? " unless --speeds is given" : "");
}

/* Parse the options of a single-gait command: 0 go on, 1 help was printed, -1 bad usage. */
int exp_parse(const char* cmd, int argc, char** argv, int allowed, expOpts* e, void (*help)(void)) {
  memset(e, 0, sizeof(*e));
  cli_sim_init(&e->s);
  e->cycle = 3;
  e->snapshots = 10;
  e->every = 1;
  e->periods = 3;
  e->per_period = 1;
  for (int i = 1; i < argc; i++) {
    const char* a = argv[i];
    if (!strcmp(a, "--duration")) {
      cli_error(cmd, "--duration is not used: the run lasts as long as the measurement needs");
      return -1;
    }
    int r = cli_sim_option(cmd, argc, argv, &i, &e->s);
    if (r < 0) return -1;
    if (r > 0) continue;
    if (cli_once(cmd, &e->s.seen, a)) return -1;
    const char* v;
    long* target = NULL;
    long lo = 0, hi = 0;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help();
      return 1;
    } else if (!strcmp(a, "--quiet")) {
      e->quiet = 1;
      continue;
    } else if (!strcmp(a, "--out")) {
      if (!(e->out = cli_value(cmd, argc, argv, &i))) return -1;
      continue;
    } else if ((allowed & OPT_PERIODS) && !strcmp(a, "--speeds")) {
      if (!(e->speeds = cli_value(cmd, argc, argv, &i))) return -1;
      continue;
    } else if ((allowed & OPT_CYCLE) && !strcmp(a, "--cycle")) {
      target = &e->cycle, lo = 0, hi = 100000;
    } else if ((allowed & OPT_SNAP) && !strcmp(a, "--snapshots")) {
      target = &e->snapshots, lo = 1, hi = 100000;
    } else if ((allowed & OPT_EVERY) && !strcmp(a, "--every")) {
      target = &e->every, lo = 1, hi = 1000000000L;
    } else if ((allowed & OPT_PERIODS) && !strcmp(a, "--periods")) {
      target = &e->periods, lo = 1, hi = 100000;
    } else if ((allowed & OPT_PERIODS) && !strcmp(a, "--per-period")) {
      target = &e->per_period, lo = 1, hi = 100000;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill %s --help')", a, cmd);
      return -1;
    }
    if (!(v = cli_value(cmd, argc, argv, &i)) || !cli_int(cmd, a, v, lo, hi, target)) return -1;
  }
  if (!e->out && !e->speeds) {
    cli_error(cmd, "--out FILE.csv is required (see 'lighthill %s --help')", cmd);
    return -1;
  }
  /* every output path is checked before the run: empty, directory, device, missing or
   * unwritable directory, and --out and --speeds naming the same file */
  static const char* const opts[2] = {"--out", "--speeds"};
  const char* const paths[2] = {e->out, e->speeds};
  if (cli_outs_distinct(cmd, 2, opts, paths)) return -1;
  return 0;
}

/* Midline vertices of m: the segment frame origins and the tail tip (lh_midline). */
int midline_points(const lhModel* m) {
  int n = 1;
  for (int j = 0; j < m->nbody; j++) n += m->body_segment[j] != 0;
  return n;
}

/* The gait columns of every row: freq_hz,amp_deg,waves,turn,controller */
static void gait_cols(char* b, size_t n, const lhGait* g) {
  snprintf(b, n, "%.15g,%.15g,%.15g,%.15g,%s", g->freq, canon15(g->amp * 180 / M_PI), g->waves,
           g->turn, g->cpg ? "cpg" : "law");
}

static const char* MIDLINE_HEADER =
    "freq_hz,amp_deg,waves,turn,controller,snapshot,t,point,arc_m,x,y\n";

/* The midline CSV header; a 3-D model adds the column z (docs/3d.md). */
void midline_header(FILE* f, const lhModel* m) {
  if (lh_model_is_3d(m))
    fputs("freq_hz,amp_deg,waves,turn,controller,snapshot,t,point,arc_m,x,y,z\n", f);
  else
    fputs(MIDLINE_HEADER, f);
}

static void exp_on_period(void* user, const lhPeriodStat* s) {
  expCtx* c = (expCtx*)user;
  c->done = s->k + 1;
  if (s->k == c->K) {
    c->stat = *s;
    c->have_stat = 1;
  }
  if (c->per && c->nper < c->capper) c->per[c->nper++] = *s;
}

static int exp_on_sample(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  (void)o;
  expCtx* c = (expCtx*)user;
  const long call = c->call++;
  while (c->isnap < c->nsnap && c->snap_step[c->isnap] == call) { /* a midline snapshot */
    const int np_max = lh_midline_size(m);
    double *x = c->mid, *y = x + np_max, *z = y + np_max, *arc = z + np_max;
    const int dim3 = lh_model_is_3d(m);
    int np = dim3 ? lh_midline3d(m, d, x, y, z, arc) : lh_midline(m, d, x, y, arc);
    for (int p = 0; p < np; p++) {
      fprintf(c->f, "%s,%ld,%.17g,%d,%.17g,%.17g,%.17g", c->gcols, c->isnap, d->time, p, arc[p],
              x[p], y[p]);
      if (dim3) fprintf(c->f, ",%.17g", z[p]); /* a 3-D model: the column z (docs/3d.md) */
      fputc('\n', c->f);
    }
    c->isnap++;
  }
  return c->stop_after >= 0 && c->done >= c->stop_after && c->isnap >= c->nsnap;
}

int exp_run(const char* cmd, const lhModel* m, const lhGait* g, const cliSim* s, double duration,
            expCtx* c, lhExpResult* r) {
  lhData* d = lh_data_new(m);
  if (!d) {
    cli_error(cmd, "out of memory");
    return CLI_EXIT_FAIL;
  }
  lhRunOpts ro = cli_run_opts(s);
  ro.duration = duration;
  ro.on_sample = exp_on_sample;
  ro.user = c;
  ro.every = 1;
  int st = lh_run_experiment(m, d, g, &ro, exp_on_period, c, r);
  int rc = 0;
  if (st) {
    cli_error(cmd, "%s", d->msg[0] ? d->msg : lh_status_str(st));
    rc = CLI_EXIT_FAIL;
  }
  lh_data_free(d);
  return rc;
}

static void ctx_init(expCtx* c, const lhModel* m, const lhGait* g, const cliSim* s, long K) {
  memset(c, 0, sizeof(*c));
  c->m = m;
  c->T = 1.0 / g->freq;
  c->dt = s->dt;
  c->K = K;
  c->stop_after = K + 1;
  gait_cols(c->gcols, sizeof(c->gcols), g);
}

/* Load the model and gait (the CPG forced on when force_cpg and no --law), set up the context
 * for cycle K (K < 0: the first e->periods periods) and the run length *dur, which reaches the
 * end of the last cycle with a step to spare. 0 ok; else the exit status (the error is printed).
 */
int exp_setup(const char* cmd, expOpts* e, lhModel** mp, lhGait* g, expCtx* c, int force_cpg,
              long K, double* dur) {
  if (force_cpg && e->s.cpg < 0) e->s.cpg = 1;
  if (cli_sim_finish(cmd, &e->s, mp, g)) return CLI_EXIT_USAGE;
  const lhModel* m = *mp;
  ctx_init(c, m, g, &e->s, K);
  if (!(c->mid = malloc(sizeof(double) * 4 * (size_t)lh_midline_size(m)))) {
    cli_error(cmd, "out of memory");
    return CLI_EXIT_FAIL;
  }
  if (K < 0) c->stop_after = e->periods;
  *dur = (double)(K < 0 ? e->periods : K + 1) * c->T + 2 * e->s.dt;
  if (*dur / e->s.dt > 1e9) {
    cli_error(cmd, "the run would take %g steps (at most 1e9): use a larger --dt or --freq",
              *dur / e->s.dt);
    return CLI_EXIT_USAGE;
  }
  return 0;
}

void exp_ctx_free(expCtx* c) {
  free(c->mid);
  c->mid = NULL;
}

/* N snapshots a period T must fall on distinct steps of dt: 0, or the exit status (printed). */
int snap_check(const char* cmd, const char* opt, long N, double T, double dt) {
  if (T / (double)N >= dt) return 0;
  cli_error(cmd,
            "%s: %ld snapshots over a period of %g s are closer than --dt %g s (two would fall "
            "on the same step): at most %ld",
            opt, N, T, dt, (long)floor(T / dt));
  return CLI_EXIT_USAGE;
}

/* What the one-cycle measurements (lateral, thrust) can run: RK4 (they sample every step) and the
 * PD servo. 0 ok, -1 with the message printed. */
static int cycle_check(const char* cmd, const cliSim* s) {
  if (s->integrator != LH_INT_RK4) {
    cli_error(cmd, "--integrator: the cycle measurements sample every step: RK4 only");
    return -1;
  }
  if (s->servo != LH_SERVO_PD) {
    cli_error(cmd, "--servo ideal: the cycle measurements run the PD servo only (swim, sweep, "
                   "midlines and transient take --servo ideal)");
    return -1;
  }
  return 0;
}

int exp_cycle_setup(const char* cmd, expOpts* e, lhModel** mp, lhGait* g, expCtx* c, lhData** d) {
  *d = NULL;
  if (cycle_check(cmd, &e->s)) return CLI_EXIT_USAGE;
  double dur;
  int rc = exp_setup(cmd, e, mp, g, c, 0, e->cycle, &dur);
  if (rc) return rc;
  if (!(*d = lh_data_new(*mp))) {
    cli_error(cmd, "out of memory");
    return CLI_EXIT_FAIL;
  }
  char cerr[LH_ERRLEN];
  if (cli_lib_check(cmd, lh_cycle_check(*mp, g, e->s.dt, e->cycle, cerr, sizeof(cerr)), cerr))
    return CLI_EXIT_USAGE;
  return 0;
}
