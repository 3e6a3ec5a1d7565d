/* SPDX-License-Identifier: MIT */
/* The files of lighthill sweep (sweep_store.h): the value lists of its grid, the grid's cells and
 * gaits, the CSV's headers and rows, the metadata FILE.csv.json and its comparison on resume, the
 * --json summary. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "exp_common.h"
#include "lighthill/experiments.h"
#include "sweep_store.h"

/* ---- value lists: "0.4,0.6" or start:stop:step ----------------------------------------- */

static int list_push(const char* cmd, const char* opt, numList* L, double x) {
  for (int i = 0; i < L->n; i++)
    if (L->v[i] == x) {
      cli_error(cmd, "%s: the value %g appears twice", opt, x);
      return -1;
    }
  if (L->n >= LIST_MAX) {
    cli_error(cmd, "%s: more than %d values", opt, LIST_MAX);
    return -1;
  }
  double* nv = realloc(L->v, (size_t)(L->n + 1) * sizeof(double));
  if (!nv) {
    cli_error(cmd, "out of memory");
    return -1;
  }
  L->v = nv;
  L->v[L->n++] = x;
  return 0;
}

/* Parse s into L (cleared first). Prints the error and returns -1 on bad input. */
int list_parse(const char* cmd, const char* opt, const char* s, numList* L) {
  L->n = 0;
  char buf[4096];
  if (strlen(s) >= sizeof(buf)) {
    cli_error(cmd, "%s: the list is too long", opt);
    return -1;
  }
  strcpy(buf, s);
  if (strchr(buf, ':')) {
    char* p1 = strchr(buf, ':');
    char* p2 = strchr(p1 + 1, ':');
    if (!p2 || strchr(p2 + 1, ':') || strchr(buf, ',')) {
      cli_error(cmd, "%s: '%s' is neither a list (a,b,c) nor a range start:stop:step", opt, s);
      return -1;
    }
    *p1 = *p2 = 0;
    double a, b, h;
    if (!cli_double(cmd, opt, buf, &a) || !cli_double(cmd, opt, p1 + 1, &b) ||
        !cli_double(cmd, opt, p2 + 1, &h))
      return -1;
    if (!(h > 0) || b < a) {
      cli_error(cmd, "%s: range '%s' needs step > 0 and start <= stop", opt, s);
      return -1;
    }
    double cnt = floor((b - a) / h + 1e-9) + 1; /* inclusive: 0.4:1.0:0.2 has 4 values */
    if (cnt > LIST_MAX) {
      cli_error(cmd, "%s: range '%s' has more than %d values", opt, s, LIST_MAX);
      return -1;
    }
    for (long i = 0; i < (long)cnt; i++) {
      double x = i == 0 ? a : canon15(a + (double)i * h);
      /* the stop itself, exactly as typed (never in place of the start: a step longer than
       * the span gives the start alone) */
      if (i > 0 && fabs(x - b) <= 1e-9 * h) x = b;
      if (i > 0 && x == L->v[L->n - 1]) {
        cli_error(cmd, "%s: range '%s': the step %g is lost in the values' 15 significant digits",
                  opt, s, h);
        return -1;
      }
      if (list_push(cmd, opt, L, x)) return -1;
    }
    return 0;
  }
  char* save = NULL;
  if (buf[0] == ',' || buf[0] == 0 || buf[strlen(buf) - 1] == ',' || strstr(buf, ",,")) {
    cli_error(cmd, "%s: '%s' has an empty item", opt, s);
    return -1;
  }
  for (char* tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    double x;
    if (!cli_double(cmd, opt, tok, &x) || list_push(cmd, opt, L, x)) return -1;
  }
  return 0;
}

/* ---- grid, rows, metadata -------------------------------------------------------------- */

const char SWEEP_RESULT_HEADER[] = SWEEP_RESULT_COLS;
const char SWEEP_HEADER[] = "freq_hz,amp_deg,waves,turn," SWEEP_RESULT_COLS "\n";
/* a 3-D model's (docs/3d.md): the depth rate and the mean pitch before status */
const char SWEEP_HEADER_3D[] =
    "freq_hz,amp_deg,waves,turn,speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,"
    "thrust_axial_n,max_motor_torque_nm,torque_limited,radius_m,power_motor_w,"
    "power_motor_positive_w,power_drag_w,power_caudal_w,power_spring_w,cost_of_transport,"
    "energy_per_m_j,efficiency,saturated_fraction,vz_mps,pitch_mean_rad,status\n";
/* the header of the files written before the energy columns (refused on resume, by name) */
const char SWEEP_HEADER_V1[] =
    "freq_hz,amp_deg,waves,turn,speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,"
    "thrust_axial_n,max_motor_torque_nm,torque_limited,radius_m,status\n";

static const char* SPEED_EARTH =
    "earth: |p((k+1)T) - p(kT)| / T over the last full period [kT, (k+1)T] of the run, p the "
    "earth-frame head (nose) position, the period boundaries interpolated linearly between steps "
    "(docs/conventions.md, Cruising speed)";
static const char* SPEED_HEAD =
    "head: |(1/T) int V_0 dt| over the last full period, V_0 the head's linear velocity in the "
    "head frame (the formula printed in paper 5.3.1), rectangle rule with one sample per step";

void grid_cell(const sweepGrid* G, long c, int idx[4]) {
  for (int a = 3; a >= 0; a--) {
    idx[a] = (int)(c % G->ax[a].n);
    c /= G->ax[a].n;
  }
}

int grid_texts(sweepGrid* G) {
  for (int a = 0; a < 4; a++) {
    G->txt[a] = calloc((size_t)G->ax[a].n, sizeof(char*));
    if (!G->txt[a]) return -1;
    for (int i = 0; i < G->ax[a].n; i++) {
      char b[40];
      cli_fmt_exact(b, sizeof(b), G->ax[a].v[i]);
      if (!(G->txt[a][i] = strdup(b))) return -1;
    }
  }
  return 0;
}

void grid_free(sweepGrid* G) {
  for (int a = 0; a < 4; a++) {
    if (G->txt[a])
      for (int i = 0; i < G->ax[a].n; i++) free(G->txt[a][i]);
    free(G->txt[a]);
    free(G->ax[a].v);
  }
}

lhGait grid_gait(const sweepGrid* G, const lhGait* base, long c) {
  int ix[4];
  grid_cell(G, c, ix);
  lhGait g = *base;
  g.freq = G->ax[0].v[ix[0]];
  g.amp = G->ax[1].v[ix[1]] * M_PI / 180.0; /* as cli_sim_finish converts --amp */
  g.waves = G->ax[2].v[ix[2]];
  g.turn = G->ax[3].v[ix[3]];
  return g;
}

/* The cell index of a parsed CSV row from its first four fields (exact text), or -1. */
long grid_find(const sweepGrid* G, const sweepRow* row) {
  long c = 0;
  for (int a = 0; a < 4; a++) {
    const size_t len = row->len[a];
    int found = -1;
    for (int i = 0; i < G->ax[a].n && found < 0; i++)
      if (strlen(G->txt[a][i]) == len && !memcmp(G->txt[a][i], row->field[a], len)) found = i;
    if (found < 0) return -1;
    c = c * G->ax[a].n + found;
  }
  return c;
}

/* A JSON number in its shortest exact text (null when not finite). */
static cJSON* json_exact(double v) {
  char b[40];
  if (!isfinite(v)) return cJSON_CreateNull();
  cli_fmt_exact(b, sizeof(b), v);
  return cJSON_CreateRaw(b);
}

static cJSON* json_list(const sweepGrid* G, int a) {
  cJSON* l = cJSON_CreateArray();
  for (int i = 0; l && i < G->ax[a].n; i++) cJSON_AddItemToArray(l, cJSON_CreateRaw(G->txt[a][i]));
  return l;
}

static cJSON* jint(long v) {
  char b[32];
  snprintf(b, sizeof(b), "%ld", v);
  return cJSON_CreateRaw(b);
}

/* The metadata of a sweep: everything its rows depend on, nothing else (no timing, no thread
 * count), so that a resumed run can be checked against it. malloc'd text or NULL. */
char* sweep_metadata(const lhModel* m, const lhGait* base, const cliSim* s, double stop, int head,
                     const sweepGrid* G) {
  char* model_json = lh_model_to_json(m);
  if (!model_json) return NULL;
  cJSON* r = cJSON_CreateObject();
  cJSON* hy = cJSON_CreateObject();
  cJSON* grid = cJSON_CreateObject();
  if (!r || !hy || !grid) {
    cJSON_Delete(r);
    cJSON_Delete(hy);
    cJSON_Delete(grid);
    free(model_json);
    return NULL;
  }
  cJSON_AddItemToObject(r, "format", cJSON_CreateString("lighthill-sweep"));
  cJSON_AddItemToObject(r, "format_version", jint(1));
  cJSON_AddItemToObject(r, "lighthill_version", cJSON_CreateString(LH_VERSION));
  cJSON_AddItemToObject(r, "model", cJSON_CreateString(m->name));
  cJSON_AddItemToObject(r, "integrator",
                        cJSON_CreateString(s->integrator == LH_INT_DP54 ? "DP54" : "RK4"));
  if (s->integrator == LH_INT_DP54) {
    const lhRunOpts ro = cli_run_opts(s);
    cJSON_AddItemToObject(r, "rtol", json_exact(ro.rtol));
    cJSON_AddItemToObject(r, "atol", json_exact(ro.atol));
  }
  cJSON_AddItemToObject(r, "dt_s", json_exact(s->dt));
  cJSON_AddItemToObject(r, "duration_s", json_exact(s->duration));
  cJSON_AddItemToObject(r, "stop_distance_m", json_exact(stop));
  cJSON_AddItemToObject(r, "gauss_points", jint(m->ngauss));
  cJSON_AddItemToObject(r, "quadrature",
                        cJSON_CreateString(m->quadrature == LH_QUAD_EXACT ? "exact" : "gauss"));
  cJSON_AddItemToObject(hy, "reactive", cJSON_CreateBool(m->hydro & LH_HYDRO_REACTIVE));
  cJSON_AddItemToObject(hy, "caudal", cJSON_CreateBool(m->hydro & LH_HYDRO_CAUDAL));
  cJSON_AddItemToObject(hy, "resistive", cJSON_CreateBool(m->hydro & LH_HYDRO_RESISTIVE));
  cJSON_AddItemToObject(r, "hydro", hy);
  cJSON_AddItemToObject(r, "controller", cJSON_CreateString(base->cpg ? "cpg" : "law"));
  if (base->cpg) {
    cJSON_AddItemToObject(r, "cpg_w", json_exact(base->cpg_w));
    cJSON_AddItemToObject(r, "cpg_a", json_exact(base->cpg_a));
  }
  cJSON_AddItemToObject(r, "ramp_s", json_exact(base->ramp));
  if (lh_model_is_3d(m)) { /* the pitch and roll laws of the rows (docs/3d.md, Gaits), exact */
    cJSON_AddItemToObject(r, "pitch_amp_rad", json_exact(base->pitch_amp));
    cJSON_AddItemToObject(r, "pitch_waves", json_exact(base->pitch_waves));
    cJSON_AddItemToObject(r, "pitch_offset_rad", json_exact(base->pitch_offset));
    cJSON_AddItemToObject(r, "pitch_phase_rad", json_exact(base->pitch_phase));
    cJSON_AddItemToObject(r, "roll_amp_rad", json_exact(base->roll_amp));
    cJSON_AddItemToObject(r, "roll_waves", json_exact(base->roll_waves));
    cJSON_AddItemToObject(r, "roll_offset_rad", json_exact(base->roll_offset));
    cJSON_AddItemToObject(r, "roll_phase_rad", json_exact(base->roll_phase));
  }
  cJSON_AddItemToObject(r, "torque_limit_nm", json_exact(m->torque_limit));
  if (s->servo == LH_SERVO_IDEAL) /* (absent for the PD servo: older files read the same) */
    cJSON_AddItemToObject(r, "servo", cJSON_CreateString("ideal"));
  static const char* const axis[4] = {"freq_hz", "amp_deg", "waves", "turn"};
  for (int a = 0; a < 4; a++) cJSON_AddItemToObject(grid, axis[a], json_list(G, a));
  cJSON_AddItemToObject(r, "grid", grid);
  cJSON_AddItemToObject(r, "cells", jint(G->ncell));
  cJSON_AddItemToObject(r, "row_order",
                        cJSON_CreateString("freq_hz, then amp_deg, waves, turn (turn fastest), as "
                                           "listed in grid"));
  cJSON_AddItemToObject(r, "speed_metric", cJSON_CreateString(head ? "head" : "earth"));
  cJSON_AddItemToObject(r, "speed_definition", cJSON_CreateString(head ? SPEED_HEAD : SPEED_EARTH));
  cJSON_AddItemToObject(
      r, "thrust_definition",
      cJSON_CreateString("period means, over the same last full period, of the earth-frame force "
                         "vectors lhObs.thrust projected on that period's mean swimming direction "
                         "(the unit head displacement over it); N"));
  cJSON_AddItemToObject(r, "torque_limited_definition",
                        cJSON_CreateString("1 if the peak |Gamma| of the motors over the last full "
                                           "period exceeds torque_limit_nm"));
  cJSON_AddItemToObject(r, "radius_definition",
                        cJSON_CreateString("least-squares circle (lh_circle_fit) through the head "
                                           "path from t = 3T to the end, for turn != 0; empty for "
                                           "turn = 0"));
  if (lh_model_is_3d(m)) { /* the columns of a 3-D model (absent for a planar one) */
    cJSON* c3 = cJSON_CreateArray();
    cJSON_AddItemToArray(c3, cJSON_CreateString("vz_mps"));
    cJSON_AddItemToArray(c3, cJSON_CreateString("pitch_mean_rad"));
    cJSON_AddItemToObject(r, "columns_3d", c3);
    cJSON_AddItemToObject(
        r, "vz_definition",
        cJSON_CreateString("depth rate (z((k+1)T) - z(kT)) / T over the same last full period, z "
                           "the earth-frame height of the head (nose), up, the period boundaries "
                           "interpolated linearly between steps; m/s"));
    cJSON_AddItemToObject(
        r, "pitch_definition",
        cJSON_CreateString("mean over the same last full period of the head's pitch (Z-Y-X "
                           "angles: yaw about z, then pitch about y, then roll about x; as "
                           "swim --json's pitch), one sample per step; rad"));
  }
  /* the model file as lh_model_to_json writes it (its strings escaped there) */
  cJSON_AddItemToObject(r, "model_definition", cJSON_CreateRaw(model_json));
  free(model_json);
  char* text = NULL;
  size_t len = 0;
  FILE* f = open_memstream(&text, &len);
  int bad = !f || cli_json_print(f, r, 1);
  cJSON_Delete(r);
  if (f && fclose(f) != 0) bad = 1;
  if (bad) {
    free(text);
    return NULL;
  }
  return text;
}

/* Compare two metadata texts: NULL if they match, else a malloc'd description of the first
 * difference. */
char* metadata_diff(const char* old_text, const char* new_text) {
  cJSON* a = cJSON_Parse(old_text);
  cJSON* b = cJSON_Parse(new_text);
  char msg[1024];
  msg[0] = 0;
  if (!a || !cJSON_IsObject(a)) {
    snprintf(msg, sizeof(msg), "it is not a JSON object");
  } else if (b) {
    cJSON* it;
    cJSON_ArrayForEach(it, b) {
      cJSON* o = cJSON_GetObjectItemCaseSensitive(a, it->string);
      if (o && cJSON_Compare(o, it, 1)) continue;
      char* so = o ? cJSON_PrintUnformatted(o) : NULL;
      char* sn = cJSON_PrintUnformatted(it);
      snprintf(msg, sizeof(msg), "\"%s\" is %.200s there, %.200s for this run", it->string,
               so ? so : "absent", sn ? sn : "?");
      free(so);
      free(sn);
      break;
    }
    if (!msg[0]) cJSON_ArrayForEach(it, a) if (!cJSON_GetObjectItemCaseSensitive(b, it->string)) {
        snprintf(msg, sizeof(msg), "it has \"%s\", which this run does not", it->string);
        break;
      }
  }
  cJSON_Delete(a);
  cJSON_Delete(b);
  return msg[0] ? strdup(msg) : NULL;
}

void sweep_result_text(char* b, size_t n, const lhExpResult* r, int head, int turning, int dim3) {
  const lhResult* res = &r->res;
  const int st = res->status;
  double speed = head ? r->last.speed_head : res->speed;
  const char* status = lh_sweep_status(r);
  char v[19][40];
  for (int k = 0; k < 19; k++) v[k][0] = 0;
  if (!st) {
    fmt17(v[0], 40, speed);
    for (int k = 0; k < 4; k++) fmt17(v[1 + k], 40, res->thrust[k]);
    fmt17(v[5], 40, res->max_motor_torque);
    if (!isnan(res->max_motor_torque)) snprintf(v[6], 40, "%d", r->torque_limited);
    if (turning) fmt17(v[7], 40, res->radius);
    const lhPeriodStat* p = &r->last; /* the last full period, as the speed and thrusts */
    const double e[9] = {p->power_motor,  p->power_motor_positive, p->power_drag,
                         p->power_caudal, p->power_spring,         p->cost_of_transport,
                         p->energy_per_m, p->efficiency,           p->saturated_fraction};
    for (int k = 0; k < 9; k++) fmt17(v[8 + k], 40, e[k]);
    fmt17(v[17], 40, p->vz);
    fmt17(v[18], 40, p->pitch);
  }
  if (dim3) /* a 3-D model: the depth rate and the mean pitch before status (docs/3d.md) */
    snprintf(b, n, "%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s", v[0], v[1], v[2],
             v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12], v[13], v[14], v[15],
             v[16], v[17], v[18], status);
  else
    snprintf(b, n, "%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s", v[0], v[1], v[2], v[3],
             v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12], v[13], v[14], v[15], v[16],
             status);
}

/* One CSV row (with its newline) into b. */
void sweep_row(char* b, size_t n, const sweepGrid* G, long c, const lhExpResult* r, int head,
               int dim3) {
  int ix[4];
  grid_cell(G, c, ix);
  char res[1024];
  sweep_result_text(res, sizeof(res), r, head, G->ax[3].v[ix[3]] != 0, dim3);
  snprintf(b, n, "%s,%s,%s,%s,%s\n", G->txt[0][ix[0]], G->txt[1][ix[1]], G->txt[2][ix[2]],
           G->txt[3][ix[3]], res);
}

/* A CSV row of the sweep as a JSON object keyed by the header's columns: numbers exact
 * (cli_jnum_text), empty fields null, torque_limited a boolean (also as exceeds_torque_limit),
 * status a string. */
static cJSON* sweep_row_json(const char* header, const char* row) {
  cJSON* o = cJSON_CreateObject();
  const char *h = header, *r = row;
  while (o && *h && *h != '\n') {
    const size_t hl = strcspn(h, ",\n"), rl = strcspn(r, ",\n");
    char name[64], val[64];
    snprintf(name, sizeof(name), "%.*s", (int)(hl < 63 ? hl : 63), h);
    snprintf(val, sizeof(val), "%.*s", (int)(rl < 63 ? rl : 63), r);
    cJSON* v = !val[0]                           ? cJSON_CreateNull()
               : !strcmp(name, "status")         ? cJSON_CreateString(val)
               : !strcmp(name, "torque_limited") ? cJSON_CreateBool(val[0] == '1')
                                                 : cli_jnum_text(val);
    cJSON_AddItemToObject(o, name, v);
    if (!strcmp(name,
                "torque_limited")) /* its name in swim and optimize --json (file-formats.md) */
      cJSON_AddItemToObject(o, "exceeds_torque_limit", cJSON_Duplicate(v, 1));
    if (h[hl] != ',' || r[rl] != ',') break;
    h += hl + 1;
    r += rl + 1;
  }
  return o;
}

/* sweep --json: what the sweep ran and wrote, and its fastest gait (of the rows with status ok,
 * the largest speed_mps; the first in grid order on a tie); 0 ok. */
int sweep_summary_json(const char* out, const char* meta, const char* header, char* const* rows,
                       long ncell, long ntodo, long nresumed, long ndup, long ndiv, double wall,
                       int threads, int ranks) {
  long best = -1;
  double vbest = -INFINITY;
  int ispeed = 0; /* the column speed_mps */
  for (const char* h = header; strncmp(h, "speed_mps,", 10); h = strchr(h, ',') + 1) ispeed++;
  long nok = 0;
  for (long c = 0; c < ncell; c++) {
    if (!rows[c]) continue;
    const char* e = strrchr(rows[c], ',');
    if (!e || strncmp(e + 1, "ok\n", 3)) continue;
    nok++;
    const char* f = rows[c];
    for (int k = 0; k < ispeed; k++) f = strchr(f, ',') + 1;
    const double v = strtod(f, NULL);
    if (v > vbest) vbest = v, best = c;
  }
  cJSON* root = cJSON_CreateObject();
  cJSON_AddItemToObject(root, "out", cJSON_CreateString(out));
  cJSON_AddItemToObject(root, "metadata", cJSON_CreateString(meta));
  cJSON_AddItemToObject(root, "gaits", jint(ncell));
  cJSON_AddItemToObject(root, "run", jint(ntodo));
  cJSON_AddItemToObject(root, "resumed", jint(nresumed));
  cJSON_AddItemToObject(root, "duplicates_dropped", jint(ndup));
  cJSON_AddItemToObject(root, "ok", jint(nok));
  cJSON_AddItemToObject(root, "failed", jint(ndiv));
  cJSON_AddItemToObject(root, "wall_s", cli_jnumf("%.3f", wall));
  cJSON_AddItemToObject(root, "threads", jint(threads));
  cJSON_AddItemToObject(root, "ranks", jint(ranks));
  cJSON_AddItemToObject(root, "fastest",
                        best >= 0 ? sweep_row_json(header, rows[best]) : cJSON_CreateNull());
  const int bad = cli_json_print(stdout, root, 1);
  cJSON_Delete(root);
  return bad;
}
