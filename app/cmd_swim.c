/* lighthill swim: one gait, a readable summary or one JSON object, an optional time series. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"

static void help(void) {
  printf("usage: lighthill swim [OPTIONS]\n\n"
         "Simulate the robot swimming from rest with one gait and report the cruising speed\n"
         "(earth-frame head displacement over the last full period / T), the final head pose, the\n"
         "period-mean thrust split and the peak motor torque.\n\noptions:\n");
  cli_sim_help(stdout);
  printf("  --stop-distance M stop once the head is M metres from its start (default: never)\n"
         "  --out FILE.csv    write the time series (columns: docs/file-formats.md)\n"
         "  --every N         one CSV row every N steps (default 10)\n"
         "  --json            print one JSON object on stdout instead of the summary\n"
         "  --quiet           no progress on stderr\n"
         "  --help            this text\n\n"
         "The head starts at the origin with s_0 along +x; head-first swimming is along -x.\n");
}

typedef struct {
  const lhModel* m;
  FILE* csv;
  long every, step;
  int progress;
  double duration;
  clock_t last;
} swimCtx;

static void csv_header(FILE* f, const lhModel* m) {
  fprintf(f, "t,x,y,yaw,v_x,v_y,omega_z");
  for (int j = 1; j <= m->njnt; j++) fprintf(f, ",r_%d", j);
  for (int j = 1; j <= m->njnt; j++) fprintf(f, ",rdot_%d", j);
  for (int i = 1; i <= m->nmotor; i++) fprintf(f, ",rd_%d", i);
  for (int j = 1; j <= m->njnt; j++) fprintf(f, ",tau_%d", j);
  fprintf(f, ",kinetic,spring,energy,impulse_x,impulse_y,impulse_z,p_motor,p_spring,p_drag,"
             "p_caudal,thrust_reactive_x,thrust_reactive_y,thrust_caudal_x,thrust_caudal_y,"
             "thrust_lateral_x,thrust_lateral_y,thrust_axial_x,thrust_axial_y,max_motor_torque\n");
}

static int on_sample(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  swimCtx* c = (swimCtx*)user;
  if (c->csv && c->step % c->every == 0) {
    FILE* f = c->csv;
    const int n = m->njnt;
    fprintf(f, "%.10g", d->time);
    for (int k = 0; k < 6; k++) fprintf(f, ",%.10g", d->q[k]);
    for (int k = 0; k < 2 * n; k++) fprintf(f, ",%.10g", d->q[6 + k]);
    for (int i = 1; i <= m->nmotor; i++) fprintf(f, ",%.10g", d->rd[i]);
    for (int j = 1; j <= n; j++) fprintf(f, ",%.10g", d->tau[j]);
    fprintf(f, ",%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g", o->kinetic,
            o->spring, o->kinetic + o->spring, o->impulse[0], o->impulse[1], o->impulse[2],
            o->p_motor, o->p_spring, o->p_drag, o->p_caudal);
    for (int s = 0; s < 4; s++) fprintf(f, ",%.10g,%.10g", o->thrust[s][0], o->thrust[s][1]);
    fprintf(f, ",%.10g\n", o->max_motor_torque);
  }
  if (c->progress && c->step % 2000 == 0) {
    clock_t now = clock();
    if (now - c->last > CLOCKS_PER_SEC / 4) {
      fprintf(stderr, "\r  t = %.2f / %.2f s", d->time, c->duration);
      c->last = now;
    }
  }
  c->step++;
  return 0;
}

int cmd_swim(int argc, char** argv) {
  const char* cmd = "swim";
  cliSim s;
  cli_sim_init(&s);
  const char* out = NULL;
  int json = 0, quiet = 0;
  double stop = 0;
  long every = 10;
  for (int i = 1; i < argc; i++) {
    int r = cli_sim_option(cmd, argc, argv, &i, &s);
    if (r < 0) return CLI_EXIT_USAGE;
    if (r > 0) continue;
    const char* a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help();
      return 0;
    } else if (!strcmp(a, "--json")) {
      json = 1;
    } else if (!strcmp(a, "--quiet")) {
      quiet = 1;
    } else if (!strcmp(a, "--out")) {
      if (!(out = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--every")) {
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v || !cli_int(cmd, a, v, 1, 1000000000L, &every)) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--stop-distance")) {
      if (!cli_value_min(cmd, argc, argv, &i, 0, "m", &stop)) return CLI_EXIT_USAGE;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill swim --help')", a);
      return CLI_EXIT_USAGE;
    }
  }
  lhModel* m = malloc(sizeof(lhModel));
  lhData* d = malloc(sizeof(lhData));
  if (!m || !d) {
    cli_error(cmd, "out of memory");
    return CLI_EXIT_FAIL;
  }
  lhGait g;
  int rc = 0;
  cliOut o;
  memset(&o, 0, sizeof(o));
  if (cli_sim_finish(cmd, &s, m, &g)) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if (out && cli_out_open(cmd, &o, out)) {
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  swimCtx ctx = {m, o.f, every, 0, !quiet && cli_progress_enabled(), s.duration, 0};
  if (o.f) csv_header(o.f, m);
  lhRunOpts ro = lh_run_opts_default();
  ro.duration = s.duration;
  ro.dt = s.dt;
  ro.stop_distance = stop;
  ro.on_sample = (o.f || ctx.progress) ? on_sample : NULL;
  ro.user = &ctx;
  ro.every = 1;
  lhResult res;
  clock_t c0 = clock();
  int st = lh_run(m, d, &g, &ro, &res);
  double wall = (double)(clock() - c0) / CLOCKS_PER_SEC;
  if (ctx.progress) fprintf(stderr, "\r%40s\r", "");
  if (st) {
    cli_error(cmd, "%s", d->msg[0] ? d->msg : lh_status_str(st));
    if (o.f) cli_out_abort(&o);
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (o.f && cli_out_commit(cmd, &o)) {
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  int limited = m->torque_limit > 0 && res.max_motor_torque > m->torque_limit;
  if (json) {
    printf("{\"model\": \"%s\", \"gait\": {\"freq_hz\": ", m->name);
    cli_json_num(stdout, g.freq);
    printf(", \"amp_deg\": ");
    cli_json_num(stdout, g.amp * 180.0 / M_PI);
    printf(", \"waves\": ");
    cli_json_num(stdout, g.waves);
    printf(", \"turn\": ");
    cli_json_num(stdout, g.turn);
    printf(", \"ramp_s\": ");
    cli_json_num(stdout, g.ramp);
    printf(", \"controller\": \"%s\"}, \"dt\": ", g.cpg ? "cpg" : "law");
    cli_json_num(stdout, s.dt);
    printf(", \"duration\": ");
    cli_json_num(stdout, s.duration);
    printf(", \"t_end\": ");
    cli_json_num(stdout, res.t_end);
    printf(", \"speed\": ");
    cli_json_num(stdout, res.speed);
    printf(", \"speed_metric\": \"earth-frame head displacement over the last full period / T\"");
    printf(", \"speed_head\": ");
    cli_json_num(stdout, res.speed_head);
    printf(", \"x\": ");
    cli_json_num(stdout, res.x);
    printf(", \"y\": ");
    cli_json_num(stdout, res.y);
    printf(", \"yaw\": ");
    cli_json_num(stdout, res.yaw);
    printf(", \"direction\": [");
    cli_json_num(stdout, res.dir[0]);
    printf(", ");
    cli_json_num(stdout, res.dir[1]);
    printf("], \"thrust\": {\"reactive\": ");
    cli_json_num(stdout, res.thrust[LH_THRUST_REACTIVE]);
    printf(", \"caudal\": ");
    cli_json_num(stdout, res.thrust[LH_THRUST_CAUDAL]);
    printf(", \"lateral\": ");
    cli_json_num(stdout, res.thrust[LH_THRUST_LATERAL]);
    printf(", \"axial\": ");
    cli_json_num(stdout, res.thrust[LH_THRUST_AXIAL]);
    printf("}, \"max_motor_torque\": ");
    cli_json_num(stdout, res.max_motor_torque);
    printf(", \"torque_limited\": %s, \"radius\": ", limited ? "true" : "false");
    cli_json_num(stdout, res.radius);
    printf(", \"periods\": %d, \"status\": \"ok\"}\n", res.periods);
  } else {
    printf("lighthill swim: %s (%d modules, %d bodies, %d joints), %s gait\n", m->name, m->nmod,
           m->nbody, m->njnt, g.cpg ? "CPG (23)" : "law (21)");
    printf("  nu = %g Hz, A = %g deg, k = %g, alpha = %g%s\n", g.freq, g.amp * 180 / M_PI, g.waves,
           g.turn, g.ramp > 0 ? ", smooth start" : "");
    printf("  simulated %g s, %.0f steps of %g s (RK4): %.3f s wall, %.0fx real time\n", res.t_end,
           res.t_end / s.dt, s.dt, wall, wall > 0 ? res.t_end / wall : INFINITY);
    printf("  cruising speed      %.4f m/s  (head displacement over the last full period / T)\n",
           res.speed);
    printf("  final head pose     x = %.4f m, y = %.4f m, yaw = %.4f rad\n", res.x, res.y, res.yaw);
    printf("  mean thrust along the swimming direction, last period (N):\n"
           "    reactive body %+.5f   caudal %+.5f   lateral drag %+.5f   axial drag %+.5f\n",
           res.thrust[0], res.thrust[1], res.thrust[2], res.thrust[3]);
    printf("  peak motor torque   %.4f N m (last period)", res.max_motor_torque);
    if (m->torque_limit > 0)
      printf("%s servo limit %g N m", limited ? " > " : " <= ", m->torque_limit);
    printf("\n");
    if (isfinite(res.radius) && g.turn != 0)
      printf("  turning radius      %.4f m (circle fit from 3T)\n", res.radius);
    if (out) printf("  time series         %s\n", out);
  }
done:
  free(m);
  free(d);
  return rc;
}
