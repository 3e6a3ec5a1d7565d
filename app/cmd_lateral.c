/* SPDX-License-Identifier: MIT */
/* lighthill lateral: the maximal lateral displacement of each midline vertex over
 * one cycle (paper Fig. 9; docs/reproduction.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "exp_common.h"
#include "lighthill/experiments.h"

static void lateral_help(void) {
  printf(
      "usage: lighthill lateral --out FILE.csv [OPTIONS]\n\n"
      "Swim from rest with one gait and, over the cycle [K T, (K+1) T] (Fig. 9: K = 3), measure\n"
      "for each midline vertex (segment frame origins O_j, then the tail tip) the maximal\n"
      "lateral displacement from the mean swimming line: the line along u, the unit head\n"
      "displacement over the cycle, through the mean head position over the cycle. Every\n"
      "step of the cycle is a sample. Written in m and as 100 |y| / L_r against the vertex's\n"
      "position along the body 100 x / L_r (L_r: the straight robot's length).\n"
      "On a 3-D model (docs/3d.md) u is the 3-D head displacement, the line goes through the\n"
      "mean 3-D head position, and the columns vert_* give the vertical displacement too: along\n"
      "the unit normal of u in the vertical plane through it (up), in m and %% of L_r; dir_z is\n"
      "u's vertical component. A planar model's file has no vert_* or dir_z column.\n\n"
      "options:\n");
  exp_help_common(OPT_CYCLE);
}

int cmd_lateral(int argc, char** argv) {
  const char* cmd = "lateral";
  expOpts e;
  int pr = exp_parse(cmd, argc, argv, OPT_CYCLE, &e, lateral_help);
  if (pr) return pr > 0 ? 0 : CLI_EXIT_USAGE;
  lhModel* m = NULL;
  lhData* d = NULL;
  double* lat_mem = NULL; /* lhLateral's five arrays */
  int rc = 0;
  lhGait g;
  expCtx c;
  memset(&c, 0, sizeof(c));
  if ((rc = exp_cycle_setup(cmd, &e, &m, &g, &c, &d))) goto done;
  lhLateral lat;
  memset(&lat, 0, sizeof(lat));
  lat.cap = lh_midline_size(m);
  if (!(lat_mem = malloc(5 * sizeof(double) * (size_t)lat.cap))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  lat.arc = lat_mem, lat.lat_max = lat_mem + lat.cap, lat.lat_half_range = lat_mem + 2 * lat.cap;
  lat.vert_max = lat_mem + 3 * lat.cap, lat.vert_half_range = lat_mem + 4 * lat.cap;
  int st = lh_lateral(m, d, &g, e.s.dt, e.cycle, &lat);
  if (st) {
    cli_error(cmd, "%s", d->msg[0] ? d->msg : lh_status_str(st));
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  cliOut o;
  if ((rc = cli_out_open(cmd, &o, e.out))) goto done;
  const double L = m->total_length;
  if (lh_model_is_3d(m)) { /* the vertical displacements and u in 3-D (docs/3d.md) */
    fprintf(o.f, "freq_hz,amp_deg,waves,turn,controller,cycle,point,arc_m,arc_pct,lat_max_m,"
                 "lat_max_pct,lat_half_range_m,vert_max_m,vert_max_pct,vert_half_range_m,dir_x,"
                 "dir_y,dir_z\n");
    for (int p = 0; p < lat.np; p++)
      fprintf(o.f, "%s,%ld,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
              c.gcols, lat.cycle, p, lat.arc[p], 100 * lat.arc[p] / L, lat.lat_max[p],
              100 * lat.lat_max[p] / L, lat.lat_half_range[p], lat.vert_max[p],
              100 * lat.vert_max[p] / L, lat.vert_half_range[p], lat.dir3[0], lat.dir3[1],
              lat.dir3[2]);
  } else {
    fprintf(o.f, "freq_hz,amp_deg,waves,turn,controller,cycle,point,arc_m,arc_pct,lat_max_m,"
                 "lat_max_pct,lat_half_range_m,dir_x,dir_y\n");
    for (int p = 0; p < lat.np; p++)
      fprintf(o.f, "%s,%ld,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", c.gcols, lat.cycle, p,
              lat.arc[p], 100 * lat.arc[p] / L, lat.lat_max[p], 100 * lat.lat_max[p] / L,
              lat.lat_half_range[p], lat.dir[0], lat.dir[1]);
  }
  if (cli_out_commit(cmd, &o)) rc = CLI_EXIT_FAIL;
done:
  exp_ctx_free(&c);
  lh_model_free(m);
  lh_data_free(d);
  free(lat_mem);
  return rc;
}
