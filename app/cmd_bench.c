/* SPDX-License-Identifier: MIT */
/* lighthill bench: what the simulator costs, measured in one run and given as ratios (a
 * benchmark, not a test): right-hand sides per second, the real-time factor of plain stepping, of
 * a full run with observables, of batched runs per robot, the default sweep's wall time on all
 * cores, the adaptive integrator's evaluations against RK4's, and, where MuJoCo's library is
 * installed, MuJoCo on the matched chain of bench/mujoco_amphibot_planar_rk4.xml (loaded at run
 * time with dlopen: lighthill does not link MuJoCo). */
#include <dlfcn.h>
#include <sys/stat.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "lighthill/experiments.h"

#ifdef _OPENMP
#include <omp.h>
#endif

#if defined(__has_include)
#if __has_include(<mujoco/mujoco.h>)
#include <mujoco/mujoco.h>
#define LH_HAVE_MUJOCO_H 1
#endif
#endif

#ifndef LH_BENCH_DIRS
#define LH_BENCH_DIRS "bench"
#endif

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* MuJoCo's real-time factor on the matched chain; 0 and a reason in why when it cannot run, with
 * *bad_model = 1 when the reason is the model file (bad input), 0 when MuJoCo is not there. */
static double mujoco_rtf(const char* xml, const lhModel* lm, const lhGait* g, double duration,
                         long repeat, int* bad_model, char* why, size_t whylen, char* used,
                         size_t usedlen) {
#ifdef LH_HAVE_MUJOCO_H
  static const char* libs[] = {"libmujoco.so.2.2.2", "libmujoco.so", "libmujoco.so.2"};
  void* h = NULL;
  for (size_t k = 0; k < sizeof(libs) / sizeof(libs[0]) && !h; k++) h = dlopen(libs[k], RTLD_NOW);
  if (!h) {
    snprintf(why, whylen, "MuJoCo's library is not installed (Debian: libmujoco-dev)");
    return 0;
  }
  /* function pointers from dlsym, as POSIX says to convert them */
  mjModel* (*load)(const char*, const mjVFS*, char*, int);
  mjData* (*make)(const mjModel*);
  void (*step)(const mjModel*, mjData*);
  void (*freed)(mjData*);
  void (*freem)(mjModel*);
  const char* (*ver)(void);
  *(void**)(&load) = dlsym(h, "mj_loadXML");
  *(void**)(&make) = dlsym(h, "mj_makeData");
  *(void**)(&step) = dlsym(h, "mj_step");
  *(void**)(&freed) = dlsym(h, "mj_deleteData");
  *(void**)(&freem) = dlsym(h, "mj_deleteModel");
  *(void**)(&ver) = dlsym(h, "mj_versionString");
  if (!load || !make || !step || !freed || !freem) {
    snprintf(why, whylen, "MuJoCo's library lacks mj_loadXML/mj_step");
    dlclose(h);
    return 0;
  }
  char err[1000] = "";
  mjModel* mm = NULL;
  char path[4096];
  if (xml) {
    snprintf(path, sizeof(path), "%s", xml);
    mm = load(path, NULL, err, sizeof(err)); /* (a regular file of bounded size: cmd_bench) */
  } else {                                   /* the source tree's bench/, then the installed one */
    char dirs[4096];
    snprintf(dirs, sizeof(dirs), "%s", LH_BENCH_DIRS);
    for (char* dir = strtok(dirs, ":"); dir && !mm; dir = strtok(NULL, ":")) {
      snprintf(path, sizeof(path), "%s/mujoco_amphibot_planar_rk4.xml", dir);
      FILE* f = fopen(path, "r");
      if (!f) continue;
      fclose(f);
      mm = load(path, NULL, err, sizeof(err));
    }
  }
  if (!mm) {
    *bad_model = 1;
    for (char* c = err; *c; c++) /* MuJoCo's message on one line */
      if (*c == '\n' || *c == '\r' || *c == '\t') *c = ' ';
    for (size_t k = strlen(err); k > 0 && err[k - 1] == ' ';) err[--k] = 0;
    snprintf(why, whylen,
             "no MuJoCo model (MuJoCo could not load it: %s): give --mujoco-model FILE",
             err[0] ? err : "bench/mujoco_amphibot_planar_rk4.xml not found");
    dlclose(h);
    return 0;
  }
  /* the matched chain of lm: its bodies under the world, a planar root (slide x, slide y, hinge
   * z) then one hinge per joint, one actuator per motor; anything else is no comparison */
  int planar = 1,
      chain = mm->nbody == lm->nbody + 1 && mm->njnt == lm->njnt + 3 && mm->nu == lm->nmotor;
  for (int j = 1; j <= lm->njnt; j++) planar &= lm->jnt_a[j][0] == 0 && lm->jnt_a[j][1] == 0;
  chain &= planar;
  for (int k = 0; chain && k < mm->njnt; k++)
    chain = mm->jnt_type[k] == (k < 2 ? mjJNT_SLIDE : mjJNT_HINGE);
  if (!chain) {
    *bad_model = xml != NULL;
    snprintf(why, whylen,
             "%.200s is not the matched chain of the model %.64s (%sit has %d bodies, %d joints "
             "and %d actuators; the model's chain has %d bodies, %d joints, a planar root of two "
             "slides and a hinge then %d hinges, and %d actuators)",
             path, lm->name, planar ? "" : "the model's joints are not all about z; ",
             mm->nbody - 1, mm->njnt, mm->nu, lm->nbody, lm->njnt + 3, lm->njnt, lm->nmotor);
    freem(mm);
    dlclose(h);
    return 0;
  }
  snprintf(used, usedlen, "%s, MuJoCo %s", path, ver ? ver() : "?");
  mjData* md = make(mm);
  const double dt = mm->opt.timestep;
  const long nsteps = (long)floor(duration / dt + 1e-9);
  double best = INFINITY;
  for (long rep = 0; rep < repeat; rep++) {
    /* from rest, the actuators following the gait law (21) of the same gait */
    for (int k = 0; k < mm->nq; k++) md->qpos[k] = 0;
    for (int k = 0; k < mm->nv; k++) md->qvel[k] = 0;
    md->time = 0;
    double t0 = now();
    for (long i = 0; i < nsteps; i++) {
      const double t = md->time;
      for (int a = 0; a < mm->nu; a++)
        md->ctrl[a] =
            g->amp * (cos(2 * M_PI * (g->freq * t - (a + 1) * g->waves / mm->nu)) + g->turn);
      step(mm, md);
    }
    best = fmin(best, now() - t0);
  }
  freed(md);
  freem(mm);
  dlclose(h);
  return duration / best;
#else
  (void)xml, (void)lm, (void)g, (void)duration, (void)repeat, (void)bad_model, (void)used,
      (void)usedlen;
  snprintf(why, whylen, "built without MuJoCo's header (Debian: libmujoco-dev)");
  return 0;
#endif
}

/* The default forward grid of lighthill sweep (paper 5.3.1): 100 gaits. */
/* |a - b| / b, the DP54 speed's difference from RK4's; NaN when RK4's speed is 0 or undefined
 * (a gait that does not swim: no relative difference). */
static double rel_diff(double a, double b) {
  return b > 0 && isfinite(b) ? fabs(a - b) / b : NAN;
}

static void rel_text(char* b, size_t n, double e) {
  if (isfinite(e))
    snprintf(b, n, "within %.1e", e);
  else
    snprintf(b, n, "difference n/a (RK4's speed is 0 or undefined: the gait does not swim)");
}

static int forward_grid(const lhModel* m, lhGait* g) {
  int n = 0;
  for (int a = 0; a < 4; a++)
    for (int b = 0; b < 5; b++)
      for (int c = 0; c < 5; c++) {
        g[n] = m->gait;
        g[n].freq = 0.4 + 0.2 * a;
        g[n].amp = (25 + 5 * b) * M_PI / 180.0;
        g[n].waves = 0.5 + 0.25 * c;
        g[n].turn = 0;
        n++;
      }
  return n;
}

/* ---- --scaling: the cost of a step against the length of the chain ------------------------ */

/* Wall time of one RK4 step of m, s: the mean of nsteps steps from rest after a warm-up; NaN
 * when a step fails (d->msg). */
static double step_time(const lhModel* m, lhData* d, double dt, long nsteps) {
  if (lh_data_reset(m, d, &m->gait)) return NAN;
  for (int k = 0; k < 20; k++)
    if (lh_step(m, d, dt)) return NAN;
  const double t0 = now();
  for (long k = 0; k < nsteps; k++)
    if (lh_step(m, d, dt)) return NAN;
  return (now() - t0) / (double)nsteps;
}

/* lighthill bench --scaling: microseconds per RK4 step, and per module per step, of
 * AmphiBot-like chains of 1 to 200 modules on the planar kernel and on the 3-D path (the same
 * chains with force3d), as a table or one JSON object (docs/performance.md, Scaling). The
 * repetitions go round all the chains in turn (a burst of load on a shared machine then hits
 * one repetition of each, not every repetition of one), the best of each kept. */
static int bench_scaling(const char* cmd, double dt, long repeat, int json) {
  static const int sizes[] = {1, 2, 5, 10, 20, 50, 100, 200};
  enum { NS = (int)(sizeof(sizes) / sizeof(sizes[0])) };
  double us[2][NS];
  int bodies[NS];
  lhModel* mods[2][NS] = {{NULL}};
  lhData* data[2][NS] = {{NULL}};
  int rc = 0;
  for (int k = 0; k < NS && !rc; k++) {
    char err[LH_ERRLEN];
    if (lh_model_amphibot_like(sizes[k], &mods[0][k], err, sizeof(err))) {
      cli_error(cmd, "--scaling: %s", err);
      rc = CLI_EXIT_FAIL;
      break;
    }
    bodies[k] = mods[0][k]->nbody;
    if ((mods[1][k] = lh_model_copy(mods[0][k]))) {
      mods[1][k]->force3d = 1; /* the same chain through the 3-D path (docs/3d.md) */
      if (lh_model_finalize(mods[1][k], err, sizeof(err))) {
        cli_error(cmd, "--scaling: %s", err);
        rc = CLI_EXIT_FAIL;
        break;
      }
    }
    for (int p = 0; p < 2; p++)
      if (!mods[p][k] || !(data[p][k] = lh_data_new(mods[p][k]))) {
        cli_error(cmd, "out of memory");
        rc = CLI_EXIT_FAIL;
      }
    us[0][k] = us[1][k] = INFINITY;
  }
  for (long rep = 0; rep < repeat && !rc; rep++)
    for (int k = 0; k < NS && !rc; k++)
      for (int p = 0; p < 2 && !rc; p++) {
        /* about 0.05 s a measurement: the steps in inverse proportion to the cost */
        const long nsteps = (p ? 8000 : 40000) / sizes[k] + 100;
        const double t = step_time(mods[p][k], data[p][k], dt, nsteps);
        if (!isfinite(t)) {
          cli_error(cmd, "--scaling: the %d-module chain failed (%s path): %s", sizes[k],
                    p ? "3-D" : "planar", data[p][k]->msg);
          rc = CLI_EXIT_FAIL;
        }
        us[p][k] = fmin(us[p][k], 1e6 * t);
      }
  for (int k = 0; k < NS; k++)
    for (int p = 0; p < 2; p++) {
      lh_data_free(data[p][k]);
      lh_model_free(mods[p][k]);
    }
  if (rc) return rc;
  const int i20 = 4, i200 = NS - 1; /* the per-module cost from 20 to 200 modules */
  double ratio[2];
  for (int p = 0; p < 2; p++) ratio[p] = (us[p][i200] / 200) / (us[p][i20] / 20);
  if (json) {
    cJSON* o = cJSON_CreateObject();
    cJSON* a = cJSON_CreateArray();
    for (int k = 0; k < NS; k++) {
      cJSON* e = cJSON_CreateObject();
      cJSON_AddItemToObject(e, "modules", cJSON_CreateNumber(sizes[k]));
      cJSON_AddItemToObject(e, "bodies", cJSON_CreateNumber(bodies[k]));
      cJSON_AddItemToObject(e, "planar_us_per_step", cli_jnum(us[0][k]));
      cJSON_AddItemToObject(e, "planar_us_per_module_step", cli_jnum(us[0][k] / sizes[k]));
      cJSON_AddItemToObject(e, "3d_us_per_step", cli_jnum(us[1][k]));
      cJSON_AddItemToObject(e, "3d_us_per_module_step", cli_jnum(us[1][k] / sizes[k]));
      cJSON_AddItemToArray(a, e);
    }
    cJSON_AddItemToObject(o, "scaling", a);
    cJSON* r = cJSON_CreateObject();
    cJSON_AddItemToObject(r, "planar", cli_jnum(ratio[0]));
    cJSON_AddItemToObject(r, "3d", cli_jnum(ratio[1]));
    cJSON_AddItemToObject(o, "per_module_200_over_20", r);
    cJSON_AddItemToObject(o, "dt", cli_jnum(dt));
    cJSON_AddItemToObject(o, "repeat", cJSON_CreateNumber((double)repeat));
    cJSON_AddItemToObject(o, "version", cJSON_CreateString(lh_version()));
    lh_json_print(stdout, o, 0);
    cJSON_Delete(o);
    return 0;
  }
  printf("lighthill bench --scaling: one RK4 step (dt = %g s, default gait) of AmphiBot-like "
         "chains, best of %ld\n\n",
         dt, repeat);
  printf("modules  bodies   planar us/step  us/module/step      3-D us/step  us/module/step\n");
  for (int k = 0; k < NS; k++)
    printf("%7d  %6d  %15.3f  %14.4f  %15.3f  %14.4f\n", sizes[k], bodies[k], us[0][k],
           us[0][k] / sizes[k], us[1][k], us[1][k] / sizes[k]);
  printf("\nper module per step, 200 modules against 20: planar %.3fx, 3-D %.3fx "
         "(O(n): within 1 +- 0.25)\n",
         ratio[0], ratio[1]);
  return 0;
}

int cmd_bench(int argc, char** argv) {
  const char* cmd = "bench";
  cliSim s;
  cli_sim_init(&s);
  int json = 0, do_sweep = 1, do_mujoco = 1, scaling = 0;
  long repeat = 3, threads = 0;
  const char* mjxml = NULL;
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
             "  --no-sweep        skip the 100-gait sweep on all cores (a few seconds)\n"
             "  --no-mujoco       skip MuJoCo\n"
             "  --mujoco-model F  MuJoCo's matched model (default: bench/"
             "mujoco_amphibot_planar_rk4.xml);\n"
             "                    it must be the model's chain (bodies, a planar root, one hinge\n"
             "                    a joint, one actuator a motor), else exit 2\n"
             "  --threads N       threads of the sweep (default: all cores)\n"
             "  --scaling         instead: microseconds per step, and per module per step, of\n"
             "                    AmphiBot-like chains of 1 to 200 modules on the planar and\n"
             "                    the 3-D path (docs/performance.md, Scaling); takes --dt,\n"
             "                    --repeat and --json\n"
             "  --json            one JSON object on stdout\n");
      return 0;
    } else if (!strcmp(argv[i], "--json")) {
      json = 1;
    } else if (!strcmp(argv[i], "--scaling")) {
      scaling = 1;
    } else if (!strcmp(argv[i], "--no-sweep")) {
      do_sweep = 0;
    } else if (!strcmp(argv[i], "--no-mujoco")) {
      do_mujoco = 0;
    } else if (!strcmp(argv[i], "--mujoco-model")) {
      if (!(mjxml = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
      struct stat sb; /* MuJoCo reads what it is given to the end: a regular file, 16 MiB at most */
      if (stat(mjxml, &sb) != 0 || !S_ISREG(sb.st_mode) || sb.st_size > (16 << 20)) {
        cli_error(cmd, "--mujoco-model: '%s' is not a regular file of at most 16 MiB", mjxml);
        return CLI_EXIT_USAGE;
      }
    } else if (!strcmp(argv[i], "--threads")) {
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v || !cli_int(cmd, "--threads", v, 1, 4096, &threads)) return CLI_EXIT_USAGE;
    } else if (!strcmp(argv[i], "--repeat")) {
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v || !cli_int(cmd, "--repeat", v, 1, 1000, &repeat)) return CLI_EXIT_USAGE;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill bench --help')", argv[i]);
      return CLI_EXIT_USAGE;
    }
  }
  if (s.servo != LH_SERVO_PD) {
    cli_error(cmd, "--servo ideal: the benchmark times the PD pipeline (the paper's) only");
    return CLI_EXIT_USAGE;
  }
  if (scaling) {
    if (s.model_path) {
      cli_error(cmd, "--scaling: times its own AmphiBot-like chains; drop --model");
      return CLI_EXIT_USAGE;
    }
    return bench_scaling(cmd, s.dt, repeat, json);
  }
  lhModel* m = NULL;
  lhGait g;
  if (cli_sim_finish(cmd, &s, &m, &g)) {
    lh_model_free(m);
    return CLI_EXIT_USAGE;
  }
  lhData* d = lh_data_new(m);
  double* qbuf = malloc(2 * sizeof(double) * (size_t)lh_state_size(m));
  if (!d || !qbuf) {
    cli_error(cmd, "out of memory");
    lh_model_free(m);
    lh_data_free(d);
    free(qbuf);
    return CLI_EXIT_FAIL;
  }
  const long nsteps = (long)floor(s.duration / s.dt + 1e-9);
  double best_step = INFINITY, best_run = INFINITY, best_eval = INFINITY;
  long nevals = 20000;
  int rc = 0;
  for (long rep = 0; rep < repeat && rc == 0; rep++) {
    /* right-hand side evaluations at a state along a run */
    lh_data_reset(m, d, &g);
    for (int k = 0; k < 200; k++) lh_step(m, d, s.dt);
    double *qdot = qbuf, *q = qbuf + lh_state_size(m);
    memcpy(q, d->q, sizeof(double) * (size_t)lh_state_size(m));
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

  /* batched: LH_BATCH_WIDTH robots of nearby gaits in lockstep (observables and metrics too) */
  double rtf_batch = NAN;
  lhRunOpts ro = cli_run_opts(&s);
  ro.integrator = LH_INT_RK4;
  lhBatch* B = lh_batch_new();
  if (rc == 0 && B && lh_batch_supported(m, &ro)) {
    lhGait gb[LH_BATCH_WIDTH];
    lhExpResult rb[LH_BATCH_WIDTH];
    for (int k = 0; k < LH_BATCH_WIDTH; k++) gb[k] = g, gb[k].freq = g.freq * (1 + 0.01 * k);
    double best = INFINITY;
    for (long rep = 0; rep < repeat; rep++) {
      double t0 = now();
      lh_run_batch(m, B, gb, LH_BATCH_WIDTH, &ro, rb);
      best = fmin(best, now() - t0);
    }
    rtf_batch = LH_BATCH_WIDTH * s.duration / best;
  }
  lh_batch_free(B);

  /* the default sweep (100 gaits, 10 s, stop at 5 m) on all cores, once */
  double sweep_wall = NAN;
  int nth = 1;
  if (rc == 0 && do_sweep) {
    lhGait grid[100];
    const int ng = forward_grid(m, grid);
    lhRunOpts so = ro;
    so.duration = 10;
    so.stop_distance = 5;
    lhExpResult* res = malloc(sizeof(lhExpResult) * (size_t)ng);
#ifdef _OPENMP
    nth = threads > 0 ? (int)threads : omp_get_max_threads();
#endif
    char err[LH_ERRLEN];
    double t0 = now();
    if (res && lh_sweep(m, grid, ng, &so, nth, res, NULL, NULL, err, sizeof(err)) == LH_OK)
      sweep_wall = now() - t0;
    free(res);
  }

  /* adaptive steps: DP54 against RK4 at dt, at its default tolerances and at the loose ones of the
   * trade-off (rtol 1e-2, atol 1e-3: docs/integrators.md) */
  const double loose_rtol = 1e-2, loose_atol = 1e-3;
  double dp_ratio = NAN, dp_err = NAN, dpl_ratio = NAN, dpl_err = NAN;
  long evals_rk4 = 0, evals_dp = 0, evals_dpl = 0;
  if (rc == 0) {
    lhResult r4, r5, r6;
    lhRunOpts o4 = ro, o5 = ro, o6 = ro;
    o5.integrator = o6.integrator = LH_INT_DP54;
    o6.rtol = loose_rtol;
    o6.atol = loose_atol;
    if (lh_run(m, d, &g, &o4, &r4) == LH_OK) {
      evals_rk4 = r4.rhs_evals;
      if (lh_run(m, d, &g, &o5, &r5) == LH_OK) {
        evals_dp = r5.rhs_evals;
        dp_ratio = (double)r5.rhs_evals / (double)r4.rhs_evals;
        dp_err = rel_diff(r5.speed, r4.speed);
      }
      if (lh_run(m, d, &g, &o6, &r6) == LH_OK) {
        evals_dpl = r6.rhs_evals;
        dpl_ratio = (double)r6.rhs_evals / (double)r4.rhs_evals;
        dpl_err = rel_diff(r6.speed, r4.speed);
      }
    }
  }

  /* MuJoCo on the matched chain, same duration */
  char mjwhy[600] = "skipped (--no-mujoco)", mjused[4200] = "";
  int bad_model = 0;
  double rtf_mj = do_mujoco ? mujoco_rtf(mjxml, m, &g, s.duration, repeat, &bad_model, mjwhy,
                                         sizeof(mjwhy), mjused, sizeof(mjused))
                            : 0;
  if (rtf_mj > 0) mjwhy[0] = 0;
  if (mjxml && bad_model) { /* the file given could not be used: bad input */
    cli_error(cmd, "--mujoco-model: %s", mjwhy);
    lh_model_free(m);
    lh_data_free(d);
    free(qbuf);
    return CLI_EXIT_USAGE;
  }

  if (json) {
    cJSON* o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "model", cJSON_CreateString(m->name));
    cJSON_AddItemToObject(o, "dt", cli_jnum(s.dt));
    cJSON_AddItemToObject(o, "duration", cli_jnum(s.duration));
    cJSON_AddItemToObject(o, "evals_per_s", cli_jnumf("%.6g", evals_per_s));
    cJSON_AddItemToObject(o, "us_per_eval", cli_jnumf("%.6g", 1e6 / evals_per_s));
    cJSON_AddItemToObject(o, "realtime_factor_step", cli_jnumf("%.6g", rtf_step));
    cJSON_AddItemToObject(o, "realtime_factor_run", cli_jnumf("%.6g", rtf_run));
    cJSON_AddItemToObject(o, "realtime_factor_batch_per_robot", cli_jnumf("%.6g", rtf_batch));
    cJSON_AddItemToObject(o, "batch_width", cli_jnumf("%.0f", LH_BATCH_WIDTH));
    cJSON_AddItemToObject(o, "batch_over_run", cli_jnumf("%.4g", rtf_batch / rtf_run));
    cJSON_AddItemToObject(o, "sweep_wall_s", cli_jnumf("%.4g", sweep_wall));
    cJSON_AddItemToObject(o, "sweep_threads", cli_jnumf("%.0f", nth));
    cJSON_AddItemToObject(o, "rk4_rhs_evals", cli_jnumf("%.0f", (double)evals_rk4));
    cJSON_AddItemToObject(o, "dp54_rhs_evals", cli_jnumf("%.0f", (double)evals_dp));
    cJSON_AddItemToObject(o, "dp54_over_rk4_evals", cli_jnumf("%.4g", dp_ratio));
    cJSON_AddItemToObject(o, "dp54_speed_rel_diff", cli_jnumf("%.3g", dp_err));
    cJSON_AddItemToObject(o, "dp54_rtol", cli_jnum(ro.rtol));
    cJSON_AddItemToObject(o, "dp54_atol", cli_jnum(ro.atol));
    cJSON_AddItemToObject(o, "dp54_loose_rhs_evals", cli_jnumf("%.0f", (double)evals_dpl));
    cJSON_AddItemToObject(o, "dp54_loose_over_rk4_evals", cli_jnumf("%.4g", dpl_ratio));
    cJSON_AddItemToObject(o, "dp54_loose_speed_rel_diff", cli_jnumf("%.3g", dpl_err));
    cJSON_AddItemToObject(o, "dp54_loose_rtol", cli_jnum(loose_rtol));
    cJSON_AddItemToObject(o, "dp54_loose_atol", cli_jnum(loose_atol));
    cJSON_AddItemToObject(o, "mujoco_realtime_factor",
                          cli_jnumf("%.6g", rtf_mj > 0 ? rtf_mj : NAN));
    cJSON_AddItemToObject(o, "step_over_mujoco",
                          cli_jnumf("%.4g", rtf_mj > 0 ? rtf_step / rtf_mj : NAN));
    cJSON_AddItemToObject(o, "mujoco", cJSON_CreateString(rtf_mj > 0 ? mjused : mjwhy));
    if (lh_json_print(stdout, o, 0)) rc = CLI_EXIT_FAIL;
    cJSON_Delete(o);
  } else {
    char quad[40];
    if (m->quadrature == LH_QUAD_EXACT)
      snprintf(quad, sizeof(quad), "exact drag integrals");
    else
      snprintf(quad, sizeof(quad), "%d Gauss points", m->ngauss);
    printf("lighthill bench: %s, %d bodies, RK4 dt = %g s, %s, %g s simulated, best of %ld\n"
           "  right-hand side        %.4g evaluations/s (%.3f us each)\n"
           "  stepping only          %.1fx real time (%.3f s wall)\n"
           "  full run (observables) %.1fx real time (%.3f s wall)\n",
           m->name, m->nbody, s.dt, quad, s.duration, repeat, evals_per_s, 1e6 / evals_per_s,
           rtf_step, best_step, rtf_run, best_run);
    if (isfinite(rtf_batch))
      printf("  batched, %d robots      %.1fx real time per robot (%.2fx the full run)\n",
             LH_BATCH_WIDTH, rtf_batch, rtf_batch / rtf_run);
    if (isfinite(sweep_wall))
      printf("  default sweep          100 gaits in %.2f s wall on %d thread%s\n", sweep_wall, nth,
             nth > 1 ? "s" : "");
    char e5[96], e6[96]; /* the relative speed difference, or why there is none */
    rel_text(e5, sizeof(e5), dp_err);
    rel_text(e6, sizeof(e6), dpl_err);
    if (isfinite(dp_ratio))
      printf(
          "  adaptive (DP54)        %ld evaluations against RK4's %ld (%.3f), speed %s (rtol %g, "
          "atol %g)\n",
          evals_dp, evals_rk4, dp_ratio, e5, ro.rtol, ro.atol);
    if (isfinite(dpl_ratio))
      printf("                         %ld evaluations (%.3f), speed %s (rtol %g, atol %g)\n",
             evals_dpl, dpl_ratio, e6, loose_rtol, loose_atol);
    if (rtf_mj > 0)
      printf("  MuJoCo, matched chain  %.1fx real time: lighthill steps %.1fx faster (%s)\n",
             rtf_mj, rtf_step / rtf_mj, mjused);
    else
      printf("  MuJoCo                 not measured: %s\n", mjwhy);
  }
  lh_model_free(m);
  lh_data_free(d);
  free(qbuf);
  return rc;
}
