/* SPDX-License-Identifier: MIT */
/* lighthill midlines: midline snapshots over one cycle (paper Figs. 8, 12;
 * docs/reproduction.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "exp_common.h"
#include "lighthill/experiments.h"

static void midlines_help(void) {
  printf("usage: lighthill midlines --out FILE.csv [OPTIONS]\n\n"
         "Swim from rest with one gait and write N midline snapshots evenly spread over the\n"
         "cycle [K T, (K+1) T) (Figs. 8 and 12: N = 10, K = 3): at t = K T + i T / N, each taken\n"
         "at the nearest step (column t is the step's time). A midline is the earth positions\n"
         "of the segment frame origins O_j (O_0 the nose), then the tail tip O_n + l_n s_n.\n\n"
         "options:\n");
  exp_help_common(OPT_CYCLE | OPT_SNAP);
}

int cmd_midlines(int argc, char** argv) {
  const char* cmd = "midlines";
  expOpts e;
  int pr = exp_parse(cmd, argc, argv, OPT_CYCLE | OPT_SNAP, &e, midlines_help);
  if (pr) return pr > 0 ? 0 : CLI_EXIT_USAGE;
  lhModel* m = NULL;
  long* steps = malloc((size_t)e.snapshots * sizeof(long));
  int rc = 0;
  cliOut o;
  memset(&o, 0, sizeof(o));
  lhGait g;
  expCtx c;
  memset(&c, 0, sizeof(c));
  if (!steps) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  double dur;
  if ((rc = exp_setup(cmd, &e, &m, &g, &c, 0, e.cycle, &dur))) goto done;
  if ((rc = snap_check(cmd, "--snapshots", e.snapshots, c.T, e.s.dt))) goto done;
  for (long i = 0; i < e.snapshots; i++)
    steps[i] = lround(((double)c.K * c.T + (double)i * c.T / (double)e.snapshots) / e.s.dt);
  c.snap_step = steps;
  c.nsnap = e.snapshots;
  if ((rc = cli_out_open(cmd, &o, e.out))) goto done;
  c.f = o.f;
  midline_header(o.f, m);
  lhExpResult r;
  if ((rc = exp_run(cmd, m, &g, &e.s, dur, &c, &r))) {
    cli_out_abort(&o);
    goto done;
  }
  if (cli_out_commit(cmd, &o)) rc = CLI_EXIT_FAIL;
done:
  exp_ctx_free(&c);
  lh_model_free(m);
  free(steps);
  return rc;
}
