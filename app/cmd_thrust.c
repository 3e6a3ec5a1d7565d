/* SPDX-License-Identifier: MIT */
/* lighthill thrust: the four thrust components over one cycle (paper Fig. 10;
 * docs/reproduction.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "exp_common.h"
#include "lighthill/experiments.h"

static void thrust_help(void) {
  printf("usage: lighthill thrust --out FILE.csv [OPTIONS]\n\n"
         "Swim from rest with one gait and write the four thrust components over the cycle\n"
         "[K T, (K+1) T] (Fig. 10: K = 3), one row per step with K T < t <= (K+1) T: the\n"
         "earth-frame force vectors of the fluid on the body (reactive body forces, caudal term,\n"
         "lateral drag, axial friction) projected on u, the unit head displacement over that\n"
         "cycle (the cycle's mean swimming direction). The cycle means (sum of a column x dt /\n"
         "T, as lighthill swim computes them) are printed on stdout.\n"
         "On a 3-D model (docs/3d.md) u is the 3-D head displacement, and the columns *_z_n\n"
         "give the vertical components (earth z, up) of the same forces, N; their cycle means\n"
         "are printed too. A planar model's file has no *_z_n column.\n\n"
         "options:\n");
  exp_help_common(OPT_CYCLE | OPT_EVERY | OPT_QUIET);
}

int cmd_thrust(int argc, char** argv) {
  const char* cmd = "thrust";
  expOpts e;
  int pr = exp_parse(cmd, argc, argv, OPT_CYCLE | OPT_EVERY | OPT_QUIET, &e, thrust_help);
  if (pr) return pr > 0 ? 0 : CLI_EXIT_USAGE;
  lhModel* m = NULL;
  lhData* d = NULL;
  double *tt = NULL, *thr = NULL, *thz = NULL;
  int rc = 0;
  lhGait g;
  expCtx c;
  memset(&c, 0, sizeof(c));
  if ((rc = exp_cycle_setup(cmd, &e, &m, &g, &c, &d))) goto done;
  const long cap = lh_cycle_samples(&g, e.s.dt);
  tt = malloc((size_t)cap * sizeof(double));
  thr = malloc((size_t)cap * 4 * sizeof(double));
  if (!tt || !thr) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  const int dim3 = lh_model_is_3d(m);
  if (dim3 && !(thz = malloc((size_t)cap * 4 * sizeof(double)))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  long ns;
  double u[3] = {0, 0, 0};
  int st = dim3 ? lh_thrust_cycle3d(m, d, &g, e.s.dt, e.cycle, cap, tt, thr, thz, &ns, u)
                : lh_thrust_cycle(m, d, &g, e.s.dt, e.cycle, cap, tt, thr, &ns, u);
  if (st) {
    cli_error(cmd, "%s", d->msg[0] ? d->msg : lh_status_str(st));
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  {
    double sum[4] = {0, 0, 0, 0}, sumz[4] = {0, 0, 0, 0};
    cliOut o;
    if ((rc = cli_out_open(cmd, &o, e.out))) goto done;
    fprintf(o.f,
            "freq_hz,amp_deg,waves,turn,controller,cycle,t,phase,reactive_n,caudal_n,"
            "lateral_n,axial_n,total_n%s\n",
            dim3 ? ",reactive_z_n,caudal_z_n,lateral_z_n,axial_z_n,total_z_n" : "");
    for (long k = 0; k < ns; k++) {
      const double* v = thr + 4 * k;
      double tot = 0, totz = 0;
      for (int q = 0; q < 4; q++) {
        sum[q] += v[q] * e.s.dt;
        tot += v[q];
        if (dim3) {
          sumz[q] += thz[4 * k + q] * e.s.dt;
          totz += thz[4 * k + q];
        }
      }
      if ((k + 1) % e.every == 0 || k + 1 == ns) {
        fprintf(o.f, "%s,%ld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", c.gcols, c.K, tt[k],
                tt[k] / c.T - (double)c.K, v[0], v[1], v[2], v[3], tot);
        if (dim3) { /* the vertical components (docs/3d.md) */
          const double* vz = thz + 4 * k;
          fprintf(o.f, ",%.17g,%.17g,%.17g,%.17g,%.17g", vz[0], vz[1], vz[2], vz[3], totz);
        }
        fputc('\n', o.f);
      }
    }
    if (cli_out_commit(cmd, &o)) {
      rc = CLI_EXIT_FAIL;
      goto done;
    }
    /* --out -: the CSV is stdout's, the means go to stderr */
    if (cli_is_stdout(e.out) && (rc = cli_stdout_to_stderr(cmd))) goto done;
    if (!e.quiet && !dim3)
      printf("lighthill thrust: cycle %ld (%.4f-%.4f s), mean thrust along u = (%.4f, %.4f), N:\n"
             "  reactive body %+.6f   caudal %+.6f   lateral drag %+.6f   axial drag %+.6f   "
             "sum %+.6f\n",
             c.K, (double)c.K * c.T, (double)(c.K + 1) * c.T, u[0], u[1], sum[0] / c.T,
             sum[1] / c.T, sum[2] / c.T, sum[3] / c.T, (sum[0] + sum[1] + sum[2] + sum[3]) / c.T);
    if (!e.quiet && dim3)
      printf("lighthill thrust: cycle %ld (%.4f-%.4f s), mean thrust along u = (%.4f, %.4f, "
             "%.4f), N:\n"
             "  reactive body %+.6f   caudal %+.6f   lateral drag %+.6f   axial drag %+.6f   "
             "sum %+.6f\n"
             "vertical (earth z, up), N:\n"
             "  reactive body %+.6f   caudal %+.6f   lateral drag %+.6f   axial drag %+.6f   "
             "sum %+.6f\n",
             c.K, (double)c.K * c.T, (double)(c.K + 1) * c.T, u[0], u[1], u[2], sum[0] / c.T,
             sum[1] / c.T, sum[2] / c.T, sum[3] / c.T, (sum[0] + sum[1] + sum[2] + sum[3]) / c.T,
             sumz[0] / c.T, sumz[1] / c.T, sumz[2] / c.T, sumz[3] / c.T,
             (sumz[0] + sumz[1] + sumz[2] + sumz[3]) / c.T);
  }
done:
  free(tt);
  free(thr);
  free(thz);
  exp_ctx_free(&c);
  lh_model_free(m);
  lh_data_free(d);
  return rc;
}
