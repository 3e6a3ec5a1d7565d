/* SPDX-License-Identifier: MIT */
/* lighthill transient: the start from rest with the CPG, one snapshot a period
 * (paper Fig. 13; docs/reproduction.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "exp_common.h"
#include "lighthill/experiments.h"

static void transient_help(void) {
  printf(
      "usage: lighthill transient --out FILE.csv [OPTIONS]\n\n"
      "Start from rest with the CPG (23) generating the set points (Fig. 13) and write a\n"
      "midline snapshot at t = i T / N, i = 0 .. P N (default: t = 0, T, 2T, 3T), each taken at\n"
      "the nearest step, in the columns of lighthill midlines. --law uses the gait law (21)\n"
      "instead, for comparison. --speeds FILE writes each period's speed (earth and head\n"
      "frame) to show how long the transient lasts (a 3-D model: and the depth rate vz_mps,\n"
      "m/s, earth z up).\n\n"
      "options:\n");
  exp_help_common(OPT_PERIODS);
}

int cmd_transient(int argc, char** argv) {
  const char* cmd = "transient";
  expOpts e;
  int pr = exp_parse(cmd, argc, argv, OPT_PERIODS, &e, transient_help);
  if (pr) return pr > 0 ? 0 : CLI_EXIT_USAGE;
  lhModel* m = NULL;
  const long nsnap = e.periods * e.per_period + 1; /* <= 1e10 + 1: fits a 64-bit long */
  long* steps = NULL;
  int rc = 0;
  cliOut o, so;
  memset(&o, 0, sizeof(o));
  memset(&so, 0, sizeof(so));
  lhGait g;
  expCtx c;
  memset(&c, 0, sizeof(c));
  double dur;
  if ((rc = exp_setup(cmd, &e, &m, &g, &c, 1, -1, &dur))) goto done;
  if ((rc = snap_check(cmd, "--per-period", e.per_period, c.T, e.s.dt))) goto done;
  if (e.out && (double)nsnap * midline_points(m) > EXP_MAXROWS) {
    cli_error(cmd,
              "--periods %ld x --per-period %ld: %.0f snapshots of %d points is more than %.0f "
              "rows of CSV",
              e.periods, e.per_period, (double)nsnap, midline_points(m), EXP_MAXROWS);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if (!(steps = malloc((size_t)nsnap * sizeof(long)))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (e.out) {
    for (long i = 0; i < nsnap; i++)
      steps[i] = lround((double)i * c.T / (double)e.per_period / e.s.dt);
    c.snap_step = steps;
    c.nsnap = nsnap;
    if ((rc = cli_out_open(cmd, &o, e.out))) goto done;
    c.f = o.f;
    midline_header(o.f, m);
  }
  c.capper = e.periods + 1;
  c.per = malloc((size_t)c.capper * sizeof(lhPeriodStat));
  if (!c.per) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  lhExpResult r;
  if ((rc = exp_run(cmd, m, &g, &e.s, dur, &c, &r))) goto done;
  if (e.speeds) {
    if ((rc = cli_out_open(cmd, &so, e.speeds))) goto done;
    const int dim3 = lh_model_is_3d(m); /* the depth rate too (docs/3d.md) */
    fprintf(so.f,
            "freq_hz,amp_deg,waves,turn,controller,period,t_end,speed_mps,speed_head_mps,"
            "max_motor_torque_nm%s\n",
            dim3 ? ",vz_mps" : "");
    for (long k = 0; k < c.nper; k++) {
      fprintf(so.f, "%s,%d,%.17g,%.17g,%.17g,%.17g", c.gcols, c.per[k].k, c.per[k].t_end,
              c.per[k].speed, c.per[k].speed_head, c.per[k].max_motor_torque);
      if (dim3) fprintf(so.f, ",%.17g", c.per[k].vz);
      fputc('\n', so.f);
    }
  }
  if (o.f && cli_out_commit(cmd, &o)) {
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (so.f && cli_out_commit(cmd, &so)) rc = CLI_EXIT_FAIL;
done:
  if (o.f) cli_out_abort(&o);
  if (so.f) cli_out_abort(&so);
  free(c.per);
  exp_ctx_free(&c);
  lh_model_free(m);
  free(steps);
  return rc;
}
