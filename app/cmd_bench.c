/* lighthill bench: evaluations per second and real-time factor at the paper's settings.
 * A benchmark, not a test: it prints what it measures. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int cmd_bench(int argc, char** argv) {
  const char* cmd = "bench";
  cliSim s;
  cli_sim_init(&s);
  int json = 0;
  long repeat = 3;
  for (int i = 1; i < argc; i++) {
    int r = cli_sim_option(cmd, argc, argv, &i, &s);
    if (r < 0) return CLI_EXIT_USAGE;
    if (r > 0) continue;
    if (cli_once(cmd, &s.seen, argv[i])) return CLI_EXIT_USAGE;
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      printf("usage: lighthill bench [OPTIONS]\n\nTimes the pipeline at the paper's settings "
             "(RK4, dt = 5e-4 s, 6 Gauss points, default gait):\nevaluations of the right-hand "
             "side per second, and the real-time factor (simulated s / wall s)\nof plain "
             "stepping and of a full run with observables and metrics. Best of --repeat.\n\n"
             "options:\n");
      cli_sim_help(stdout);
      printf("  --repeat N        repetitions, best time kept (default 3)\n"
             "  --json            one JSON object on stdout\n");
      return 0;
    } else if (!strcmp(argv[i], "--json")) {
      json = 1;
    } else if (!strcmp(argv[i], "--repeat")) {
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v || !cli_int(cmd, "--repeat", v, 1, 1000, &repeat)) return CLI_EXIT_USAGE;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill bench --help')", argv[i]);
      return CLI_EXIT_USAGE;
    }
  }
  lhModel* m = malloc(sizeof(lhModel));
  lhData* d = malloc(sizeof(lhData));
  if (!m || !d) return CLI_EXIT_FAIL;
  lhGait g;
  if (cli_sim_finish(cmd, &s, m, &g)) {
    free(m);
    free(d);
    return CLI_EXIT_USAGE;
  }
  const long nsteps = (long)floor(s.duration / s.dt + 1e-9);
  double best_step = INFINITY, best_run = INFINITY, best_eval = INFINITY;
  long nevals = 20000;
  int rc = 0;
  for (long rep = 0; rep < repeat && rc == 0; rep++) {
    /* right-hand side evaluations at a state along a run */
    lh_data_reset(m, d, &g);
    for (int k = 0; k < 200; k++) lh_step(m, d, s.dt);
    double qdot[LH_MAXSTATE], q[LH_MAXSTATE];
    memcpy(q, d->q, sizeof(q));
    double t0 = now();
    for (long k = 0; k < nevals; k++) lh_forward(m, d, d->time, q, qdot);
    best_eval = fmin(best_eval, now() - t0);
    /* plain stepping */
    lh_data_reset(m, d, &g);
    t0 = now();
    for (long k = 0; k < nsteps; k++)
      if (lh_step(m, d, s.dt)) {
        cli_error(cmd, "%s", d->msg);
        rc = CLI_EXIT_FAIL;
        break;
      }
    best_step = fmin(best_step, now() - t0);
    /* a full run (observables + metrics every step) */
    lhRunOpts ro = lh_run_opts_default();
    ro.duration = s.duration;
    ro.dt = s.dt;
    lhResult res;
    t0 = now();
    if (lh_run(m, d, &g, &ro, &res)) rc = CLI_EXIT_FAIL;
    best_run = fmin(best_run, now() - t0);
  }
  double evals_per_s = nevals / best_eval;
  double rtf_step = s.duration / best_step, rtf_run = s.duration / best_run;
  if (json) {
    cJSON* o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "model", cJSON_CreateString(m->name));
    cJSON_AddItemToObject(o, "dt", cli_jnumf("%g", s.dt));
    cJSON_AddItemToObject(o, "duration", cli_jnumf("%g", s.duration));
    cJSON_AddItemToObject(o, "evals_per_s", cli_jnumf("%.6g", evals_per_s));
    cJSON_AddItemToObject(o, "us_per_eval", cli_jnumf("%.6g", 1e6 / evals_per_s));
    cJSON_AddItemToObject(o, "realtime_factor_step", cli_jnumf("%.6g", rtf_step));
    cJSON_AddItemToObject(o, "realtime_factor_run", cli_jnumf("%.6g", rtf_run));
    cli_json_print(stdout, o, 0);
    cJSON_Delete(o);
  } else {
    char quad[40];
    if (m->quadrature == LH_QUAD_EXACT)
      snprintf(quad, sizeof(quad), "exact drag integrals");
    else
      snprintf(quad, sizeof(quad), "%d Gauss points", m->ngauss);
    printf("lighthill bench: %s, %d bodies, RK4 dt = %g s, %s, %g s simulated\n"
           "  right-hand side        %.4g evaluations/s (%.3f us each)\n"
           "  stepping only          %.1fx real time (%.3f s wall)\n"
           "  full run (observables) %.1fx real time (%.3f s wall)\n",
           m->name, m->nbody, s.dt, quad, s.duration, evals_per_s, 1e6 / evals_per_s, rtf_step,
           best_step, rtf_run, best_run);
  }
  free(m);
  free(d);
  return rc;
}
