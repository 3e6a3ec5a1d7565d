/* SPDX-License-Identifier: MIT */
/* lighthill swim: one gait, a readable summary or one JSON object, an optional time series. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "lighthill/experiments.h"

static void help(void) {
  printf("usage: lighthill swim [OPTIONS]\n\n"
         "Simulate the robot swimming from rest with one gait and report the cruising speed\n"
         "(earth-frame head displacement over the last full period / T), the final head pose, the\n"
         "period-mean thrust split and the peak motor torque.\n\noptions:\n");
  cli_sim_help(stdout);
  printf("  --stop-distance M stop once the head is M metres from its start (default: never)\n"
         "  --out FILE.csv    write the time series (columns: docs/file-formats.md); -:\n"
         "                    on stdout, row by row (the summary then goes to stderr)\n"
         "  --every N         one CSV row every N steps (default 10; at most 1e7 rows:\n"
         "                    duration / dt / N + 1 <= 1e7, AmphiBot III's rows ~1 kB each;\n"
         "                    above about 1 GB a warning gives the size)\n"
         "  --json            print one JSON object on stdout instead of the summary\n"
         "  --quiet           no progress on stderr\n"
         "  --help            this text\n\n"
         "The head starts at the origin with s_0 along +x; head-first swimming is along -x.\n"
         "A run without one full period says \"no full period\" (JSON: speed, thrust and torque\n"
         "null, \"periods\": 0, \"status\": \"short\") and exits 0. A speed that is no cruising\n"
         "speed is flagged with a warning line (JSON: \"warnings\"; docs/file-formats.md):\n"
         "drift (3-D: the net weight does more work than the motors, it sinks or rises; JSON\n"
         "status \"drift\"), spinning (a turning radius under a tenth of the body: the speed is a\n"
         "chord), startup (the last full period is still the start from rest), no_motion and\n"
         "no_power (figures that are then undefined print n/a, JSON null).\n"
         "--out must be a regular file or a new name (symlinks are followed; a device, FIFO or\n"
         "directory is refused, exit 2): it is written to FILE.tmp.PID and renamed over FILE\n"
         "at the end.\n"
         "Exit status: 0 ok, 1 the run failed (diverged) or an output could not be written\n"
         "(also stdout), 2 bad usage or input.\n");
}

#define SWIM_MAXROWS 1e7   /* rows of the --out time series (AmphiBot III: about 1 kB each) */
#define SWIM_WARNBYTES 1e9 /* a time series above this size is written with a warning */

typedef struct {
  const lhModel* m;
  FILE* csv;
  long every, step;
  int progress;
  double duration;
  clock_t last;
} swimCtx;

/* a surface or a ground: the environment's outputs (docs/file-formats.md) */
static int has_env(const lhModel* m) {
  double zs;
  return lh_model_get_surface(m, &zs) || m->ground.on;
}

static void csv_header(FILE* f, const lhModel* m) {
  if (lh_model_is_3d(m)) /* docs/file-formats.md: the 3-D head pose and twist */
    fprintf(f, "t,x,y,z,yaw,pitch,roll,q_w,q_x,q_y,q_z,v_x,v_y,v_z,omega_x,omega_y,omega_z");
  else
    fprintf(f, "t,x,y,yaw,v_x,v_y,omega_z");
  for (int j = 1; j <= m->njnt; j++) fprintf(f, ",r_%d", j);
  for (int j = 1; j <= m->njnt; j++) fprintf(f, ",rdot_%d", j);
  for (int i = 1; i <= m->nmotor; i++) fprintf(f, ",rd_%d", i);
  for (int j = 1; j <= m->njnt; j++) fprintf(f, ",tau_%d", j);
  fprintf(f, ",kinetic,spring,energy,impulse_x,impulse_y,impulse_z,p_motor,p_spring,p_drag,"
             "p_caudal,thrust_reactive_x,thrust_reactive_y,thrust_caudal_x,thrust_caudal_y,"
             "thrust_lateral_x,thrust_lateral_y,thrust_axial_x,thrust_axial_y,max_motor_torque");
  if (has_env(m)) fprintf(f, ",immersed_fraction,ground_normal_n,ground_friction_n");
  fprintf(f, "\n");
}

static int on_sample(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  swimCtx* c = (swimCtx*)user;
  if (c->csv && c->step % c->every == 0) {
    FILE* f = c->csv;
    const int n = m->njnt;
    fprintf(f, "%.10g", d->time);
    const lhStateLayout L = lh_state_layout(m);
    if (lh_model_is_3d(m)) {
      double pos[3], qt[4], ypr[3];
      lh_head_pose(m, d, pos, qt, ypr);
      fprintf(f, ",%.10g,%.10g,%.10g,%.10g,%.10g,%.10g", pos[0], pos[1], pos[2], ypr[0], ypr[1],
              ypr[2]);
      for (int k = 0; k < 4; k++) fprintf(f, ",%.10g", qt[k]);
      for (int k = 0; k < 6; k++) fprintf(f, ",%.10g", d->q[L.twist + k]);
    } else {
      for (int k = 0; k < 6; k++) fprintf(f, ",%.10g", d->q[k]);
    }
    for (int k = 0; k < 2 * n; k++) fprintf(f, ",%.10g", d->q[L.r + k]);
    for (int i = 1; i <= m->nmotor; i++) fprintf(f, ",%.10g", d->rd[i]);
    for (int j = 1; j <= n; j++) fprintf(f, ",%.10g", d->tau[j]);
    fprintf(f, ",%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g", o->kinetic,
            o->spring, o->kinetic + o->spring, o->impulse[0], o->impulse[1], o->impulse[2],
            o->p_motor, o->p_spring, o->p_drag, o->p_caudal);
    for (int s = 0; s < 4; s++) fprintf(f, ",%.10g,%.10g", o->thrust[s][0], o->thrust[s][1]);
    fprintf(f, ",%.10g", o->max_motor_torque);
    if (has_env(m))
      fprintf(f, ",%.10g,%.10g,%.10g", o->immersed_fraction, o->ground_normal, o->ground_friction);
    fprintf(f, "\n");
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

/* "n/a (why)" for an energy figure that is NaN: the reason from the warnings. */
static const char* na_reason(const lhExpResult* r) {
  if (r->warnings & LH_WARN_NO_MOTION) return "n/a (the head did not move)";
  if (r->warnings & LH_WARN_NO_POWER) return "n/a (no motor power)";
  return "n/a";
}

static void print_value(const char* fmt, double v, const lhExpResult* r) {
  if (isfinite(v))
    printf(fmt, v);
  else
    printf("%s", na_reason(r));
}

/* Key old and key name (docs/file-formats.md, The names of one quantity across outputs): the
 * unit-suffixed name of the sweep's columns beside the name swim --json had first, the same
 * value under both (the old one kept through 2.x, since scripts read it). */
static void add_named(cJSON* o, const char* old, const char* name, cJSON* v) {
  cJSON_AddItemToObject(o, old, v);
  cJSON_AddItemToObject(o, name, cJSON_Duplicate(v, 1));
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
    if (cli_once(cmd, &s.seen, a)) return CLI_EXIT_USAGE;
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
  lhModel* m = NULL;
  lhData* d = NULL;
  lhGait g;
  int rc = 0;
  cliOut o;
  memset(&o, 0, sizeof(o));
  if (cli_sim_finish(cmd, &s, &m, &g)) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if (!(d = lh_data_new(m))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (out) { /* the time series' size, before the run */
    const double steps = floor(s.duration / s.dt + 1e-9), rows = floor(steps / (double)every) + 1;
    const int n = m->njnt,
              ncol = (lh_model_is_3d(m) ? 17 : 7) + 3 * n + m->nmotor + 19 + (has_env(m) ? 3 : 0);
    if (rows > SWIM_MAXROWS) {
      const double bytes = rows * ncol * 13.5; /* %.10g values and commas */
      cli_error(cmd,
                "--out: %.3g rows (--duration %g s / --dt %g s, one row every %ld steps) of %d "
                "columns, about %.3g GB: at most %.0e rows; give --every %.0f or more (or a "
                "shorter --duration)",
                rows, s.duration, s.dt, every, ncol, bytes / 1e9, SWIM_MAXROWS,
                ceil(steps / (SWIM_MAXROWS - 1)));
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    if (rows * ncol * 13.5 > SWIM_WARNBYTES) /* allowed, but say what it costs */
      fprintf(stderr,
              "lighthill swim: warning: --out will be about %.3g GB (%.3g rows of %d columns; "
              "--every %ld): a larger --every writes fewer rows\n",
              rows * ncol * 13.5 / 1e9, rows, ncol, every);
  }
  char out_res[CLI_PATHMAX];
  if (out && (rc = cli_out_resolve(cmd, "--out", out, out_res, sizeof(out_res)))) goto done;
  const int csv_stdout = out && cli_is_stdout(out); /* --out -: the CSV on stdout */
  if (csv_stdout && json) {
    cli_error(cmd, "--out %s and --json: both would go to standard output; give --out a file", out);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  if (out && (rc = cli_out_open(cmd, &o, out))) goto done;
  swimCtx ctx = {m, o.f, every, 0, !quiet && cli_progress_enabled(), s.duration, 0};
  if (o.f) csv_header(o.f, m);
  lhRunOpts ro = cli_run_opts(&s);
  ro.stop_distance = stop;
  ro.on_sample = (o.f || ctx.progress) ? on_sample : NULL;
  ro.user = &ctx;
  ro.every = 1;
  lhExpResult er; /* lh_run's result and the last full period's energy figures */
  clock_t c0 = clock();
  int st = lh_run_experiment(m, d, &g, &ro, NULL, NULL, &er);
  const lhResult res = er.res;
  const lhPeriodStat* ps = &er.last;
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
  if (csv_stdout && (rc = cli_stdout_to_stderr(cmd))) goto done; /* the summary: stderr */
  const int limited = er.torque_limited;                    /* the peak exceeds the servo limit */
  const int full = res.periods >= 1 && isfinite(res.speed); /* a full period was swum */
  if (json) {
    cJSON* root = cJSON_CreateObject();
    cJSON* gj = cJSON_CreateObject();
    cJSON* dir = cJSON_CreateArray();
    cJSON* th = cJSON_CreateObject();
    cJSON_AddItemToObject(root, "model", cJSON_CreateString(m->name));
    cJSON_AddItemToObject(gj, "freq_hz", cli_jnum(g.freq));
    cJSON_AddItemToObject(gj, "amp_deg", cli_jnumf("%.15g", g.amp * 180.0 / M_PI));
    cJSON_AddItemToObject(gj, "waves", cli_jnum(g.waves));
    cJSON_AddItemToObject(gj, "turn", cli_jnum(g.turn));
    cJSON_AddItemToObject(gj, "ramp_s", cli_jnum(g.ramp));
    cJSON_AddItemToObject(gj, "controller", cJSON_CreateString(g.cpg ? "cpg" : "law"));
    cJSON_AddItemToObject(root, "gait", gj);
    cJSON_AddItemToObject(root, "servo",
                          cJSON_CreateString(s.servo == LH_SERVO_IDEAL ? "ideal" : "pd"));
    cJSON_AddItemToObject(root, "saturate", cJSON_CreateBool(m->saturate));
    add_named(root, "dt", "dt_s", cli_jnum(s.dt));
    add_named(root, "duration", "duration_s", cli_jnum(s.duration));
    add_named(root, "t_end", "t_end_s", cli_jnum(res.t_end));
    add_named(root, "speed", "speed_mps", cli_jnum(full ? res.speed : NAN));
    cJSON_AddItemToObject(
        root, "speed_metric",
        cJSON_CreateString("earth-frame head displacement over the last full period / T"));
    add_named(root, "speed_head", "speed_head_mps", cli_jnum(full ? res.speed_head : NAN));
    double u[3];
    lh_model_get_current(m, u);
    if (u[0] != 0 || u[1] != 0 || u[2] != 0) /* docs/file-formats.md, speed_water_mps */
      cJSON_AddItemToObject(root, "speed_water_mps", cli_jnum(full ? ps->speed_water : NAN));
    if (has_env(m)) { /* docs/file-formats.md: the final immersion, the last period's contact */
      lhObs fo;
      const int ok = lh_observe(m, d, &fo) == LH_OK;
      cJSON_AddItemToObject(root, "immersed_fraction", cli_jnum(ok ? fo.immersed_fraction : NAN));
      cJSON_AddItemToObject(root, "ground_normal_n", cli_jnum(full ? ps->ground_normal : NAN));
      cJSON_AddItemToObject(root, "ground_friction_n", cli_jnum(full ? ps->ground_friction : NAN));
    }
    cJSON_AddItemToObject(root, "x", cli_jnum(res.x));
    cJSON_AddItemToObject(root, "y", cli_jnum(res.y));
    cJSON_AddItemToObject(root, "yaw", cli_jnum(res.yaw));
    if (lh_model_is_3d(m)) { /* docs/3d.md: depth, attitude (Z-Y-X) and quaternion */
      double pos[3], qt[4], ypr[3];
      lh_head_pose(m, d, pos, qt, ypr);
      cJSON* qj = cJSON_CreateArray();
      for (int k = 0; k < 4; k++) cJSON_AddItemToArray(qj, cli_jnum(qt[k]));
      cJSON_AddItemToObject(root, "z", cli_jnum(pos[2]));
      cJSON_AddItemToObject(root, "pitch", cli_jnum(ypr[1]));
      cJSON_AddItemToObject(root, "roll", cli_jnum(ypr[2]));
      cJSON_AddItemToObject(root, "quat", qj);
      cJSON_AddItemToObject(gj, "pitch_amp_deg", cli_jnumf("%.15g", g.pitch_amp * 180.0 / M_PI));
      cJSON_AddItemToObject(gj, "pitch_waves", cli_jnum(g.pitch_waves));
      cJSON_AddItemToObject(gj, "pitch_offset_deg",
                            cli_jnumf("%.15g", g.pitch_offset * 180.0 / M_PI));
      cJSON_AddItemToObject(gj, "pitch_phase_deg",
                            cli_jnumf("%.15g", g.pitch_phase * 180.0 / M_PI));
      int nroll = 0; /* the roll law, for a model with roll motors (docs/3d.md, Gaits) */
      for (int j = 1; j <= m->njnt; j++) {
        const double x = fabs(m->jnt_a[j][0]), y = fabs(m->jnt_a[j][1]), z = fabs(m->jnt_a[j][2]);
        nroll += m->jnt_motor[j] && x > z && x > y;
      }
      if (nroll) {
        cJSON_AddItemToObject(gj, "roll_amp_deg", cli_jnumf("%.15g", g.roll_amp * 180.0 / M_PI));
        cJSON_AddItemToObject(gj, "roll_waves", cli_jnum(g.roll_waves));
        cJSON_AddItemToObject(gj, "roll_offset_deg",
                              cli_jnumf("%.15g", g.roll_offset * 180.0 / M_PI));
        cJSON_AddItemToObject(gj, "roll_phase_deg",
                              cli_jnumf("%.15g", g.roll_phase * 180.0 / M_PI));
      }
      if (g.cpg_axes) { /* the per-axis CPG (docs/3d.md, CPG for every motor) */
        const char* cn[6] = {"cpg_pitch_amp_deg", "cpg_pitch_lag_deg", "cpg_pitch_offset_deg",
                             "cpg_roll_amp_deg",  "cpg_roll_lag_deg",  "cpg_roll_offset_deg"};
        const double cv[6] = {g.cpg_pitch_amp, g.cpg_pitch_lag, g.cpg_pitch_offset,
                              g.cpg_roll_amp,  g.cpg_roll_lag,  g.cpg_roll_offset};
        for (int k = 0; k < 6; k++)
          if (k < 3 || nroll)
            cJSON_AddItemToObject(gj, cn[k], cli_jnumf("%.15g", cv[k] * 180.0 / M_PI));
      }
    }
    cJSON_AddItemToArray(dir, cli_jnum(full ? res.dir[0] : NAN));
    cJSON_AddItemToArray(dir, cli_jnum(full ? res.dir[1] : NAN));
    cJSON_AddItemToObject(root, "direction", dir);
    cJSON_AddItemToObject(th, "reactive", cli_jnum(full ? res.thrust[LH_THRUST_REACTIVE] : NAN));
    cJSON_AddItemToObject(th, "caudal", cli_jnum(full ? res.thrust[LH_THRUST_CAUDAL] : NAN));
    cJSON_AddItemToObject(th, "lateral", cli_jnum(full ? res.thrust[LH_THRUST_LATERAL] : NAN));
    cJSON_AddItemToObject(th, "axial", cli_jnum(full ? res.thrust[LH_THRUST_AXIAL] : NAN));
    cJSON_AddItemToObject(root, "thrust", th);
    for (cJSON* c = th->child; c; c = c->next) { /* thrust_reactive_n ...: the sweep's columns */
      char k[32];
      snprintf(k, sizeof(k), "thrust_%s_n", c->string);
      cJSON_AddItemToObject(root, k, cJSON_Duplicate(c, 1));
    }
    add_named(root, "max_motor_torque", "max_motor_torque_nm",
              cli_jnum(full ? res.max_motor_torque : NAN));
    cJSON_AddItemToObject(root, "exceeds_torque_limit",
                          full ? cJSON_CreateBool(limited) : cJSON_CreateNull());
    cJSON_AddItemToObject(root, "torque_limited", /* the older name of exceeds_torque_limit */
                          full ? cJSON_CreateBool(limited) : cJSON_CreateNull());
    add_named(root, "torque_limit", "torque_limit_nm",
              m->torque_limit > 0 ? cli_jnum(m->torque_limit) : cJSON_CreateNull());
    cJSON* pw = cJSON_CreateObject();
    cJSON_AddItemToObject(pw, "motor", cli_jnum(full ? ps->power_motor : NAN));
    cJSON_AddItemToObject(pw, "motor_positive", cli_jnum(full ? ps->power_motor_positive : NAN));
    cJSON_AddItemToObject(pw, "drag", cli_jnum(full ? ps->power_drag : NAN));
    cJSON_AddItemToObject(pw, "caudal", cli_jnum(full ? ps->power_caudal : NAN));
    cJSON_AddItemToObject(pw, "spring", cli_jnum(full ? ps->power_spring : NAN));
    cJSON_AddItemToObject(root, "power", pw);
    for (cJSON* c = pw->child; c; c = c->next) { /* power_motor_w ...: the sweep's columns */
      char k[32];
      snprintf(k, sizeof(k), "power_%s_w", c->string);
      cJSON_AddItemToObject(root, k, cJSON_Duplicate(c, 1));
    }
    cJSON_AddItemToObject(root, "cost_of_transport", cli_jnum(full ? ps->cost_of_transport : NAN));
    cJSON_AddItemToObject(root, "energy_per_m_j", cli_jnum(full ? ps->energy_per_m : NAN));
    cJSON_AddItemToObject(root, "efficiency", cli_jnum(full ? ps->efficiency : NAN));
    cJSON_AddItemToObject(root, "saturated_fraction",
                          cli_jnum(full ? ps->saturated_fraction : NAN));
    add_named(root, "radius", "radius_m", cli_jnum(res.radius));
    cJSON_AddItemToObject(root, "periods", cli_jnumf("%.0f", (double)res.periods));
    cJSON_AddItemToObject(root, "integrator",
                          cJSON_CreateString(s.integrator == LH_INT_DP54 ? "dp54" : "rk4"));
    cJSON_AddItemToObject(root, "rhs_evals", cli_jnumf("%.0f", (double)res.rhs_evals));
    cJSON_AddItemToObject(root, "steps", cli_jnumf("%.0f", (double)res.steps));
    cJSON_AddItemToObject(root, "rejected", cli_jnumf("%.0f", (double)res.rejected));
    cJSON* wl = cJSON_CreateArray();
    for (int w = 1; w <= LH_WARN_NO_POWER; w <<= 1)
      if (er.warnings & w) cJSON_AddItemToArray(wl, cJSON_CreateString(lh_warning_name(w)));
    cJSON_AddItemToObject(root, "warnings", wl);
    cJSON_AddItemToObject(root, "status", cJSON_CreateString(lh_sweep_status(&er)));
    if (lh_json_print(stdout, root, 0)) rc = CLI_EXIT_FAIL;
    cJSON_Delete(root);
  } else {
    printf("lighthill swim: %s (%d modules, %d bodies, %d joints), %s gait\n", m->name, m->nmod,
           m->nbody, m->njnt, g.cpg ? "CPG (23)" : "law (21)");
    printf("  nu = %g Hz, A = %g deg, k = %g, alpha = %g%s%s%s\n", g.freq, g.amp * 180 / M_PI,
           g.waves, g.turn, g.ramp > 0 ? ", smooth start" : "",
           s.servo == LH_SERVO_IDEAL ? ", ideal servo (the torques it takes)" : "",
           m->saturate ? ", servo saturation" : "");
    if (s.integrator == LH_INT_DP54)
      printf("  simulated %g s, %ld adaptive steps (DP54, rtol %g, atol %g; %ld rejected), samples "
             "every %g s,\n  %ld evaluations: %.3f s wall, %.0fx real time\n",
             res.t_end, res.steps, ro.rtol, ro.atol, res.rejected, s.dt, res.rhs_evals, wall,
             wall > 0 ? res.t_end / wall : INFINITY);
    else
      printf("  simulated %g s, %.0f steps of %g s (RK4): %.3f s wall, %.0fx real time\n",
             res.t_end, res.t_end / s.dt, s.dt, wall, wall > 0 ? res.t_end / wall : INFINITY);
    if (full && (er.warnings & (LH_WARN_DRIFT | LH_WARN_SPINNING | LH_WARN_STARTUP))) {
      printf("  speed               %.4f m/s  (head displacement over the last full period / T;\n"
             "                      not a cruising speed: see the warning below)\n",
             res.speed);
    } else if (full) {
      printf("  cruising speed      %.4f m/s  (head displacement over the last full period / T)\n",
             res.speed);
    } else {
      printf("  no full period      the run (%g s) is shorter than one period T = %g s plus\n"
             "                      its start: no speed, thrust or peak torque\n",
             res.t_end, 1.0 / g.freq);
    }
    double u[3];
    lh_model_get_current(m, u);
    if (u[0] != 0 || u[1] != 0 || u[2] != 0) {
      printf("  current             (%g, %g, %g) m/s, earth frame; the run started %s\n", u[0],
             u[1], u[2], m->start_ground ? "at rest over ground" : "drifting with the water");
      if (full)
        printf(
            "  speed through water %.4f m/s  (the same displacement less the water's, u T, / T)\n",
            ps->speed_water);
    }
    double zs;
    if (lh_model_get_surface(m, &zs))
      printf("  free surface        z = %g m, earth frame (water below, air above)\n", zs);
    printf("  final head pose     x = %.4f m, y = %.4f m, yaw = %.4f rad\n", res.x, res.y, res.yaw);
    if (lh_model_is_3d(m)) {
      double pos[3], ypr[3];
      lh_head_pose(m, d, pos, NULL, ypr);
      printf("  3-D                 z = %.4f m, pitch = %.4f rad, roll = %.4f rad\n", pos[2],
             ypr[1], ypr[2]);
    }
    if (full) {
      if (isfinite(res.thrust[0]))
        printf("  mean thrust along the swimming direction, last period (N):\n"
               "    reactive body %+.5f   caudal %+.5f   lateral drag %+.5f   axial drag %+.5f\n",
               res.thrust[0], res.thrust[1], res.thrust[2], res.thrust[3]);
      else
        printf("  mean thrust         n/a (no swimming direction: the head did not move)\n");
      printf("  peak motor torque   %.4f N m (last period)", res.max_motor_torque);
      if (m->torque_limit > 0)
        printf("%s servo limit %g N m%s", limited ? " > " : " <= ", m->torque_limit,
               m->saturate ? ", cut to it by the saturation (below)" : "");
      printf("\n");
      printf("  mean power, last period (W):\n"
             "    motors %+.4f (positive part %.4f)   drag %+.4f   caudal %+.4f   springs %+.4f\n",
             ps->power_motor, ps->power_motor_positive, ps->power_drag, ps->power_caudal,
             ps->power_spring);
      printf("  cost of transport   ");
      print_value("%.4f", ps->cost_of_transport, &er);
      if (isfinite(ps->energy_per_m)) printf(" (%.4f J/m)", ps->energy_per_m);
      printf("; Froude efficiency ");
      print_value("%.4f", ps->efficiency, &er);
      printf("\n");
      if (m->saturate)
        printf("  saturated           %.1f%% of the last period\n", 100 * ps->saturated_fraction);
    }
    for (int w = 1; w <= LH_WARN_NO_POWER; w <<= 1)
      if (er.warnings & w) {
        char b[512];
        cli_warning_text(b, sizeof(b), m, &g, &er, w);
        printf("  warning             %s: %s\n", lh_warning_name(w), b);
      }
    if (isfinite(res.radius) && g.turn != 0)
      printf("  turning radius      %.4f m (circle fit from 3T)\n", res.radius);
    if (out) printf("  time series         %s\n", csv_stdout ? "standard output" : out);
  }
done:
  lh_model_free(m);
  lh_data_free(d);
  return rc;
}
