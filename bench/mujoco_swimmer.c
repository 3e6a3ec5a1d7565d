/* SPDX-License-Identifier: MIT */
/* MuJoCo's side of bench/swimmer_vs_mujoco.py: load an MJCF swimmer, drive each actuator with a
 * travelling sine wave (ctrl_i = sin(2 pi f t - i phase), held over a control period of
 * frame_skip steps, as an environment would), step it for a simulated duration and print one
 * JSON line: steps, simulated seconds, CPU and wall seconds, the control period's env steps and
 * the head's displacement (the swimmer must swim). Built by CMake only where MuJoCo's C
 * library and header are found (Debian libmujoco-dev).
 *
 *   bench_mujoco_swimmer MODEL.xml [--dt S] [--duration S] [--frame-skip K] [--repeat N]
 */
#define _POSIX_C_SOURCE 200809L
#include <mujoco/mujoco.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(clockid_t c) {
  struct timespec ts;
  clock_gettime(c, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int number(const char* s, double lo, double hi, double* out) {
  char* end = NULL;
  double v = strtod(s, &end);
  if (end == s || *end || !isfinite(v) || v < lo || v > hi) return 0;
  *out = v;
  return 1;
}

static void quiet(const char* msg) {
  (void)msg;
}

int main(int argc, char** argv) {
  double dt = 0, duration = 100, skip = 4, repeat = 3;
  const char* path = NULL;
  for (int i = 1; i < argc; i++) {
    double* dst = NULL;
    double lo = 0, hi = 0;
    if (!strcmp(argv[i], "--dt"))
      dst = &dt, lo = 1e-6, hi = 1;
    else if (!strcmp(argv[i], "--duration"))
      dst = &duration, lo = 1e-3, hi = 1e6;
    else if (!strcmp(argv[i], "--frame-skip"))
      dst = &skip, lo = 1, hi = 1e6;
    else if (!strcmp(argv[i], "--repeat"))
      dst = &repeat, lo = 1, hi = 1000;
    else if (!path && argv[i][0] != '-') {
      path = argv[i];
      continue;
    } else {
      fprintf(stderr, "bench_mujoco_swimmer: unknown argument '%s'\n", argv[i]);
      return 2;
    }
    if (i + 1 >= argc || !number(argv[i + 1], lo, hi, dst)) {
      fprintf(stderr, "bench_mujoco_swimmer: %s needs a number within [%g, %g]\n", argv[i], lo, hi);
      return 2;
    }
    i++;
  }
  if (!path) {
    fprintf(stderr, "usage: bench_mujoco_swimmer MODEL.xml [--dt S] [--duration S] "
                    "[--frame-skip K] [--repeat N]\n");
    return 2;
  }
  char err[1000] = "";
  mju_user_warning = quiet; /* divergence is read from d->warning (below) */
  mjModel* m = mj_loadXML(path, NULL, err, sizeof err);
  if (!m) {
    fprintf(stderr, "bench_mujoco_swimmer: %s: %s\n", path, err);
    return 2;
  }
  if (dt > 0) m->opt.timestep = dt;
  mjData* d = mj_makeData(m);
  long nsteps = lround(duration / m->opt.timestep), k = (long)skip;
  double best_cpu = INFINITY, best_wall = INFINITY, dx = 0, dy = 0;
  const double f = 1.0, phase = 2.0 * 3.141592653589793 / 3.0;
  for (int r = 0; r < (int)repeat; r++) {
    mj_resetData(m, d);
    double c0 = now(CLOCK_PROCESS_CPUTIME_ID), w0 = now(CLOCK_MONOTONIC);
    for (long s = 0; s < nsteps; s++) {
      if (s % k == 0) /* a new action each control period */
        for (int a = 0; a < m->nu; a++)
          d->ctrl[a] = sin(2.0 * 3.141592653589793 * f * d->time - a * phase);
      mj_step(m, d);
    }
    double c = now(CLOCK_PROCESS_CPUTIME_ID) - c0, w = now(CLOCK_MONOTONIC) - w0;
    if (c < best_cpu) best_cpu = c;
    if (w < best_wall) best_wall = w;
    dx = d->qpos[0], dy = d->qpos[1];
    if (d->warning[mjWARN_BADQACC].number || d->warning[mjWARN_BADQVEL].number ||
        d->warning[mjWARN_BADQPOS].number) {
      fprintf(stderr, "bench_mujoco_swimmer: %s diverged (MuJoCo reset the state) by t = %g s\n",
              path, d->time);
      return 1;
    }
    for (int i = 0; i < m->nq; i++)
      if (!isfinite(d->qpos[i])) {
        fprintf(stderr, "bench_mujoco_swimmer: %s diverged (qpos[%d] at t = %g s)\n", path, i,
                d->time);
        return 1;
      }
  }
  printf("{\"mujoco\": \"%s\", \"dt\": %.17g, \"steps\": %ld, \"frame_skip\": %ld, "
         "\"sim_s\": %.17g, \"cpu_s\": %.17g, \"wall_s\": %.17g, \"nq\": %d, \"nu\": %d, "
         "\"head_dx_m\": %.6g, \"head_dy_m\": %.6g}\n",
         mj_versionString(), m->opt.timestep, nsteps, k, nsteps * m->opt.timestep, best_cpu,
         best_wall, m->nq, m->nu, dx, dy);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
