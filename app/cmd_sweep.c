/* SPDX-License-Identifier: MIT */
/* The experiments of the paper's section 5 (docs/reproduction.md):
 *   sweep      a grid of gaits on all cores into a resumable CSV (5.3.1 forward, 5.3.2 turning)
 *   midlines   midline snapshots over one cycle (Figs. 8, 12)
 *   lateral    maximal lateral displacement of each midline vertex over one cycle (Fig. 9)
 *   thrust     the four thrust components over one cycle (Fig. 10)
 *   transient  the start from rest with the CPG, one snapshot a period (Fig. 13)
 * Every CSV is described in docs/reproduction.md. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#define OMP(x) _Pragma(#x)
#else
#define OMP(x)
#endif

#include "cli.h"
#include "lighthill/experiments.h"
#include "sweep_rows.h"
#ifdef LH_HAVE_MPI
#include "lighthill/mpi.h"
#endif

/* ---- small helpers ---------------------------------------------------------------------- */

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* %.17g, or an empty field for NaN (inf prints as inf). */
static void fmt17(char* b, size_t n, double v) {
  if (isnan(v))
    b[0] = 0;
  else
    snprintf(b, n, "%.17g", v);
}

/* v rounded to 15 significant digits (what a range step lands on: 0.4 + 3 * 0.2 -> 1). */
static double canon15(double v) {
  char b[40];
  snprintf(b, sizeof(b), "%.15g", v);
  return strtod(b, NULL);
}

static int write_all(int fd, const char* p, size_t n) {
  while (n > 0) {
    ssize_t w = write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return -1;
    }
    p += w;
    n -= (size_t)w;
  }
  return 0;
}

/* ---- value lists: "0.4,0.6" or start:stop:step ----------------------------------------- */

#define LIST_MAX 10000 /* values of one axis (the duplicate check is quadratic) */

typedef struct {
  double* v;
  int n;
} numList;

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
static int list_parse(const char* cmd, const char* opt, const char* s, numList* L) {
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

/* ---- sweep ------------------------------------------------------------------------------ */

/* the result columns of a row, after the four gait columns (also lighthill optimize's) */
#define SWEEP_RESULT_COLS                                                                          \
  "speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,thrust_axial_n,"                   \
  "max_motor_torque_nm,torque_limited,radius_m,power_motor_w,power_motor_positive_w,"              \
  "power_drag_w,power_caudal_w,power_spring_w,cost_of_transport,energy_per_m_j,efficiency,"        \
  "saturated_fraction,status"
const char SWEEP_RESULT_HEADER[] = SWEEP_RESULT_COLS;
static const char* SWEEP_HEADER = "freq_hz,amp_deg,waves,turn," SWEEP_RESULT_COLS "\n";
/* a 3-D model's (docs/3d.md): the depth rate and the mean pitch before status */
static const char* SWEEP_HEADER_3D =
    "freq_hz,amp_deg,waves,turn,speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,"
    "thrust_axial_n,max_motor_torque_nm,torque_limited,radius_m,power_motor_w,"
    "power_motor_positive_w,power_drag_w,power_caudal_w,power_spring_w,cost_of_transport,"
    "energy_per_m_j,efficiency,saturated_fraction,vz_mps,pitch_mean_rad,status\n";
/* the header of the files written before the energy columns (refused on resume, by name) */
static const char* SWEEP_HEADER_V1 =
    "freq_hz,amp_deg,waves,turn,speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,"
    "thrust_axial_n,max_motor_torque_nm,torque_limited,radius_m,status\n";
#define SWEEP_MAXMETA ((size_t)64 << 20) /* bytes of FILE.csv.json read on resume */
#define SWEEP_MAXCSV ((size_t)64 << 20)  /* bytes of FILE.csv read on resume (or 640 a gait) */

static const char* SPEED_EARTH =
    "earth: |p((k+1)T) - p(kT)| / T over the last full period [kT, (k+1)T] of the run, p the "
    "earth-frame head (nose) position, the period boundaries interpolated linearly between steps "
    "(docs/conventions.md, Cruising speed)";
static const char* SPEED_HEAD =
    "head: |(1/T) int V_0 dt| over the last full period, V_0 the head's linear velocity in the "
    "head frame (the formula printed in paper 5.3.1), rectangle rule with one sample per step";

typedef struct {
  numList ax[4]; /* freq_hz, amp_deg, waves, turn */
  char** txt[4]; /* their exact texts */
  long ncell;
} sweepGrid;

static void grid_cell(const sweepGrid* G, long c, int idx[4]) {
  for (int a = 3; a >= 0; a--) {
    idx[a] = (int)(c % G->ax[a].n);
    c /= G->ax[a].n;
  }
}

static int grid_texts(sweepGrid* G) {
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

static void grid_free(sweepGrid* G) {
  for (int a = 0; a < 4; a++) {
    if (G->txt[a])
      for (int i = 0; i < G->ax[a].n; i++) free(G->txt[a][i]);
    free(G->txt[a]);
    free(G->ax[a].v);
  }
}

static lhGait grid_gait(const sweepGrid* G, const lhGait* base, long c) {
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
static long grid_find(const sweepGrid* G, const sweepRow* row) {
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
static char* sweep_metadata(const lhModel* m, const lhGait* base, const cliSim* s, double stop,
                            int head, const sweepGrid* G) {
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
static char* metadata_diff(const char* old_text, const char* new_text) {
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
static void sweep_row(char* b, size_t n, const sweepGrid* G, long c, const lhExpResult* r, int head,
                      int dim3) {
  int ix[4];
  grid_cell(G, c, ix);
  char res[1024];
  sweep_result_text(res, sizeof(res), r, head, G->ax[3].v[ix[3]] != 0, dim3);
  snprintf(b, n, "%s,%s,%s,%s,%s\n", G->txt[0][ix[0]], G->txt[1][ix[1]], G->txt[2][ix[2]],
           G->txt[3][ix[3]], res);
}

/* A CSV row of the sweep as a JSON object keyed by the header's columns: numbers exact
 * (cli_jnum_text), empty fields null, torque_limited a boolean, status a string. */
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
    if (h[hl] != ',' || r[rl] != ',') break;
    h += hl + 1;
    r += rl + 1;
  }
  return o;
}

/* sweep --json: what the sweep ran and wrote, and its fastest gait (of the rows with status ok,
 * the largest speed_mps; the first in grid order on a tie); 0 ok. */
static int sweep_summary_json(const char* out, const char* meta, const char* header,
                              char* const* rows, long ncell, long ntodo, long nresumed, long ndup,
                              long ndiv, double wall, int threads, int ranks) {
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

static void sweep_help(void) {
  printf("usage: lighthill sweep --out FILE.csv [OPTIONS]\n\n"
         "Run a grid of gaits (the cartesian product of the --freq, --amp, --waves and --turn\n"
         "values), each from rest, on all cores, and write one CSV row per gait (columns:\n"
         "docs/reproduction.md) plus FILE.csv.json, the metadata of the sweep. Rerunning with\n"
         "the same --out resumes: rows already in the file are kept and not rerun; the metadata\n"
         "must match. The finished file lists the rows in grid order (freq, amp, waves, turn,\n"
         "the last fastest), identical whatever the thread count. The rows of a 3-D model\n"
         "(docs/3d.md) also have vz_mps, the depth rate over the last full period (m/s, earth\n"
         "z up; < 0: diving), and pitch_mean_rad, the period mean of the head's pitch (rad),\n"
         "before status.\n\n"
         "grid (each a comma list 0.4,0.6 or an inclusive range start:stop:step: start,\n"
         "start + step, ... up to stop; a step longer than stop - start gives start alone):\n"
         "  --preset NAME     forward (default): paper 5.3.1, --freq 0.4:1.0:0.2 --amp 25:45:5\n"
         "                    --waves 0.5:1.5:0.25 --turn 0, --stop-distance 5;\n"
         "                    turning: paper 5.3.2 / Table 2, --freq 0.6 --amp 25,35\n"
         "                    --waves 0.5,1.0 --turn 0.1:0.4:0.1, --stop-distance 0;\n"
         "                    the options below override the preset's values\n"
         "  --freq LIST       wave frequencies nu, Hz\n"
         "  --amp LIST        wave amplitudes A, degrees\n"
         "  --waves LIST      numbers of waves k\n"
         "  --turn LIST       turning offsets alpha\n\n"
         "run (shared with swim; --freq/--amp/--waves/--turn take lists here):\n");
  cli_sim_help(stdout);
  printf("  --stop-distance M stop a run once the head is M m from its start (0: never)\n"
         "  --speed-metric W  earth (default): head displacement over the last full period / T\n"
         "                    (docs/conventions.md, Cruising speed); head: |period mean of V_0|\n"
         "                    in the head frame, the paper's printed formula (5.3.1)\n\n"
         "output:\n"
         "  --out FILE.csv    the CSV (required); FILE.csv.json gets the metadata\n"
         "  --threads N       worker threads (default: all cores, or OMP_NUM_THREADS); under\n"
         "                    MPI, of each rank\n"
         "  --quiet           no progress on stderr and no summary on stdout\n"
         "  --json            the summary as one JSON object on stdout (keys:\n"
         "                    docs/file-formats.md): the files, gaits run and resumed, wall\n"
         "                    time and the fastest gait (its row); --out - is refused: a sweep\n"
         "                    resumes from its file\n"
         "  --help            this text\n\n"
         "Rows are appended as the gaits finish (one write each), so a run killed at any moment\n"
         "keeps every finished row; a partial last line is dropped on resume. A gait that\n"
         "diverges gets status 'diverged' (a warning on stderr) and the sweep goes on; a 3-D\n"
         "robot whose net weight (gravity minus buoyancy) does more work than its motors, so\n"
         "that it sinks or rises, gets status 'drift' (docs/file-formats.md, Warnings).\n"
         "The output is locked while a sweep runs: FILE.csv.lock (left in place) is flock'd\n"
         "before anything is read or written; a second sweep on it exits 1 (\"is locked\").\n"
         "--out must be a regular file or a new name (symlinks are followed; a directory,\n"
         "device or FIFO is refused, exit 2). On resume FILE.csv.json (at most 64 MiB, strict\n"
         "JSON) and FILE.csv (at most 64 MiB, or 640 bytes a gait) must be regular files and\n"
         "every row a row of this sweep, else exit 2 naming the file and line. At most 1e7\n"
         "gaits, 10000 values an axis, each option once.\n"
         "Started by mpirun, mpiexec or srun (a lighthill built with MPI), the ranks share the\n"
         "grid: rank 0 deals batches of gaits, runs some and alone reads, locks and writes the\n"
         "files; the finished file is the same bytes as on one process (docs/mpi.md).\n"
         "Exit status: 0 ok, 1 I/O error or a locked output, 2 bad usage, bad input or a\n"
         "mismatched resume.\n");
}

/* What the sweep's completion callback needs: the grid, the rows kept, the CSV's descriptor. */
typedef struct {
  const char* cmd;
  const sweepGrid* G;
  const long* todo; /* gait index -> grid cell */
  char** rows;      /* grid cell -> its CSV row (malloc'd) */
  int fd, head, progress;
  double t0, last_sync, last_prog;
  int dim3; /* a 3-D model: the columns vz_mps, pitch_mean_rad */
  long ndone, ndiv;
  int failed, werr; /* 1 out of memory, 2 write error (errno in werr) */
} sweepCtx;

/* A gait finished (lh_sweep serialises these calls): append its row with one write(). */
static int sweep_done(void* user, long i, const lhExpResult* r, const lhData* d) {
  sweepCtx* c = (sweepCtx*)user;
  const long cell = c->todo[i];
  char line[2048];
  sweep_row(line, sizeof(line), c->G, cell, r, c->head, c->dim3);
  char* copy = strdup(line);
  if (!copy) {
    c->failed = 1;
    return 1;
  }
  if (write_all(c->fd, line, strlen(line))) {
    c->werr = errno;
    c->failed = 2;
    free(copy);
    return 1;
  }
  c->rows[cell] = copy;
  c->ndone++;
  double tn = now_s();
  if (tn - c->last_sync > 1.0) {
    fdatasync(c->fd);
    c->last_sync = tn;
  }
  const int st = r->res.status;
  if (st) {
    int ix[4];
    grid_cell(c->G, cell, ix);
    c->ndiv++;
    if (c->progress) fprintf(stderr, "\r%40s\r", "");
    fprintf(stderr, "lighthill %s: gait nu = %s Hz, A = %s deg, k = %s, alpha = %s: %s\n", c->cmd,
            c->G->txt[0][ix[0]], c->G->txt[1][ix[1]], c->G->txt[2][ix[2]], c->G->txt[3][ix[3]],
            d->msg[0] ? d->msg : lh_status_str(st));
  }
  if (c->progress && (tn - c->last_prog > 0.2 || c->ndone == c->G->ncell)) {
    fprintf(stderr, "\r  %ld/%ld gaits, %.1f s", c->ndone, c->G->ncell, tn - c->t0);
    c->last_prog = tn;
  }
  return 0;
}

/* The MPI job this sweep runs in (docs/mpi.md): one rank, or rank 0 of size ranks. */
typedef struct {
  int size, rank;
  int served; /* rank 0 called lh_sweep_mpi (else the other ranks are released at the end) */
} sweepMpi;

static int sweep_main(int argc, char** argv, sweepMpi* mp) {
  const char* cmd = "sweep";
  cliSim s;
  cli_sim_init(&s);
  s.grid = 1; /* each gait of the grid is checked below (lh_run_check_opts) */
  static const char* lopt[4] = {"--freq", "--amp", "--waves", "--turn"};
  const char* lists[4] = {NULL, NULL, NULL, NULL};
  const char* out = NULL;
  const char* preset = "forward";
  double stop = NAN;
  long threads = 0;
  int quiet = 0, head = 0, json = 0;
  for (int i = 1; i < argc; i++) {
    const char* a = argv[i];
    int li = -1;
    for (int k = 0; k < 4; k++)
      if (!strcmp(a, lopt[k])) li = k;
    if (li >= 0 && cli_once(cmd, &s.seen, a)) return CLI_EXIT_USAGE;
    if (li >= 0) {
      if (!(lists[li] = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
      continue;
    }
    int r = cli_sim_option(cmd, argc, argv, &i, &s);
    if (r < 0) return CLI_EXIT_USAGE;
    if (r > 0) continue;
    if (cli_once(cmd, &s.seen, a)) return CLI_EXIT_USAGE;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      sweep_help();
      return 0;
    } else if (!strcmp(a, "--quiet")) {
      quiet = 1;
    } else if (!strcmp(a, "--json")) {
      json = 1;
    } else if (!strcmp(a, "--out")) {
      if (!(out = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--preset")) {
      static const char* const names[] = {"forward", "turning"};
      int k = cli_choice(cmd, argc, argv, &i, "a preset", names, 2);
      if (k < 0) return CLI_EXIT_USAGE;
      preset = names[k];
    } else if (!strcmp(a, "--speed-metric")) {
      static const char* const names[] = {"earth", "head"};
      if ((head = cli_choice(cmd, argc, argv, &i, "a metric", names, 2)) < 0) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--threads")) {
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v || !cli_int(cmd, a, v, 1, 4096, &threads)) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--stop-distance")) {
      if (!cli_value_min(cmd, argc, argv, &i, 0, "m", &stop)) return CLI_EXIT_USAGE;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill sweep --help')", a);
      return CLI_EXIT_USAGE;
    }
  }
  if (!out) {
    cli_error(cmd, "--out FILE.csv is required (see 'lighthill sweep --help')");
    return CLI_EXIT_USAGE;
  }
  if (cli_no_stdout(cmd, "--out", out,
                    "a sweep appends its rows to the file as they finish, resumes from it, and "
                    "writes FILE.csv.json and FILE.csv.lock beside it"))
    return CLI_EXIT_USAGE;
  /* the CSV and its siblings, beside the resolved target (symlinks followed) */
  char out_res[CLI_PATHMAX], meta_path[CLI_PATHMAX], lock_path[CLI_PATHMAX];
  int orc = cli_out_resolve(cmd, "--out", out, out_res, sizeof(out_res));
  if (orc) return orc;
  if (strlen(out_res) + 6 >= sizeof(meta_path)) {
    cli_error(cmd, "--out: '%s' is too long", out);
    return CLI_EXIT_USAGE;
  }
  snprintf(meta_path, sizeof(meta_path), "%s.json", out_res);
  snprintf(lock_path, sizeof(lock_path), "%s.lock", out_res);
  {
    char tmp[CLI_PATHMAX];
    if ((orc = cli_out_resolve(cmd, "--out (its metadata FILE.csv.json)", meta_path, tmp,
                               sizeof(tmp))))
      return orc;
    struct stat lb;
    if (lstat(lock_path, &lb) == 0 && !S_ISREG(lb.st_mode)) {
      cli_error(cmd, "--out: the lock file '%s' is %s, not a regular file", lock_path,
                S_ISLNK(lb.st_mode) ? "a symbolic link" : "something else");
      return CLI_EXIT_USAGE;
    }
  }
  static const char* forward[4] = {"0.4:1.0:0.2", "25:45:5", "0.5:1.5:0.25", "0"};
  static const char* turning[4] = {"0.6", "25,35", "0.5,1.0", "0.1:0.4:0.1"};
  const int is_turning = !strcmp(preset, "turning");
  if (isnan(stop)) stop = is_turning ? 0 : 5;

  int rc = 0, fd = -1, lockfd = -1;
  sweepGrid G;
  memset(&G, 0, sizeof(G));
  char** rows = NULL;
  long* todo = NULL;
  char *meta = NULL, *old_meta = NULL, *csv = NULL;
  lhModel* m = malloc(sizeof(lhModel));
  if (!m) {
    cli_error(cmd, "out of memory");
    return CLI_EXIT_FAIL;
  }
  for (int k = 0; k < 4; k++) {
    const char* txt = lists[k] ? lists[k] : (is_turning ? turning : forward)[k];
    if (list_parse(cmd, lopt[k], txt, &G.ax[k])) {
      rc = CLI_EXIT_USAGE;
      goto done;
    }
  }
  double cells = 1; /* in double: 4 axes of up to LIST_MAX values overflow a 32-bit long */
  for (int k = 0; k < 4; k++) cells *= (double)G.ax[k].n;
  char size_err[LH_ERRLEN];
  if (lh_sweep_size_check(cells, size_err, sizeof(size_err))) {
    cli_error(cmd, "the grid (%d x %d x %d x %d) has %s", G.ax[0].n, G.ax[1].n, G.ax[2].n,
              G.ax[3].n, size_err);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  G.ncell = (long)cells;
  lhGait base;
  if (cli_sim_finish(cmd, &s, m, &base)) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  const int dim3 = lh_model_is_3d(m); /* the columns vz_mps and pitch_mean_rad (docs/3d.md) */
  for (long c = 0; c < G.ncell; c++) {
    lhGait g = grid_gait(&G, &base, c);
    char err[LH_ERRLEN];
    if (!(g.freq > 0)) {
      cli_error(cmd, "--freq: %g Hz must be > 0", g.freq);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    if (cli_gait_check(cmd, &g)) {
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    const lhRunOpts rc_opts = cli_run_opts(&s);
    if (lh_run_check_opts(m, &g, &rc_opts, err, sizeof(err))) {
      cli_error(cmd, "gait nu = %g Hz, A = %g deg, k = %g, alpha = %g: %s", g.freq,
                g.amp * 180 / M_PI, g.waves, g.turn, err);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
  }
  rows = calloc((size_t)G.ncell, sizeof(char*));
  todo = malloc((size_t)G.ncell * sizeof(long));
  if (!rows || !todo || grid_texts(&G) || !(meta = sweep_metadata(m, &base, &s, stop, head, &G))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }

  /* ---- the lock: FILE.csv.lock, never replaced, held for the whole run, taken before the
   * metadata or the CSV is read or written; left in place at the end ---- */
  lockfd = open(lock_path, O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
  struct stat sb;
  if (lockfd < 0 || fstat(lockfd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
    cli_error(cmd, "cannot create the lock file '%s': %s", lock_path,
              lockfd < 0 ? strerror(errno) : "not a regular file");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (flock(lockfd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK)
      cli_error(cmd,
                "'%s' is locked (its lock file '%s' is held): another lighthill sweep is "
                "writing it; wait for it to finish or choose another --out",
                out, lock_path);
    else
      cli_error(cmd, "cannot lock '%s': %s", lock_path, strerror(errno));
    rc = CLI_EXIT_FAIL;
    goto done;
  }

  /* ---- open: resume an existing CSV or start a new one ---- */
  long nresumed = 0, ndup = 0;
  if (stat(out_res, &sb) == 0) {
    size_t mlen;
    char why[300];
    int r = cli_read_file(meta_path, SWEEP_MAXMETA, &old_meta, &mlen, why, sizeof(why));
    if (r) {
      cli_error(cmd,
                "'%s' exists but its metadata '%s' %s%s: cannot tell how its rows were made; "
                "remove it or choose another --out",
                out, meta_path, r > 0 ? "does not exist" : "cannot be read: ", r > 0 ? "" : why);
      rc = r == -1 ? CLI_EXIT_FAIL : CLI_EXIT_USAGE;
      goto done;
    }
    char jerr[LH_ERRLEN];
    if (lh_json_check(old_meta, mlen, jerr, sizeof(jerr)) != LH_OK) {
      cli_error(cmd, "cannot resume '%s': its metadata is not valid JSON: %s:%s", out, meta_path,
                jerr);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    char* diff = metadata_diff(old_meta, meta);
    if (diff) {
      cli_error(cmd,
                "cannot resume '%s': its metadata '%s' does not match this run: %s; "
                "remove both files or choose another --out",
                out, meta_path, diff);
      free(diff);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    size_t clen;
    /* no valid file of this grid is larger: ~540 bytes a row at most */
    size_t csv_limit = SWEEP_MAXCSV;
    if ((double)G.ncell * 640.0 > (double)csv_limit) csv_limit = (size_t)G.ncell * 640;
    r = cli_read_file(out_res, csv_limit, &csv, &clen, why, sizeof(why));
    if (r) {
      cli_error(cmd, "cannot read '%s': %s", out, why);
      rc = r == -2 ? CLI_EXIT_USAGE : CLI_EXIT_FAIL;
      goto done;
    }
    const char* header = dim3 ? SWEEP_HEADER_3D : SWEEP_HEADER;
    size_t hl = strlen(header), hl1 = strlen(SWEEP_HEADER_V1);
    if (clen >= hl1 && !memcmp(csv, SWEEP_HEADER_V1, hl1)) {
      cli_error(cmd,
                "cannot resume '%s': it was written by an older lighthill, without the energy "
                "columns (power_motor_w ... saturated_fraction); remove it and its metadata or "
                "choose another --out",
                out);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    if (dim3 && clen >= strlen(SWEEP_HEADER) && !memcmp(csv, SWEEP_HEADER, strlen(SWEEP_HEADER))) {
      cli_error(cmd,
                "cannot resume '%s': it has the columns of a planar model's sweep, without "
                "vz_mps and pitch_mean_rad, but the model is 3-D (docs/3d.md); remove it and its "
                "metadata or choose another --out",
                out);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    if (clen < hl || memcmp(csv, header, hl)) {
      cli_error(cmd,
                "'%s' is not a lighthill sweep CSV (its first line is not the header); "
                "remove it or choose another --out",
                out);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    /* an interrupted run may have left a partial last row: dropped below */
    size_t keep = clen;
    while (keep > hl && csv[keep - 1] != '\n') keep--;
    /* every complete row must be a row of this sweep (checked before anything is changed) */
    long lineno = 1;
    for (size_t p = hl; p < keep; lineno++) {
      const char* line = csv + p;
      const char* e = memchr(line, '\n', keep - p); /* every line before keep ends with one */
      const size_t len = (size_t)(e - line);
      sweepRow row;
      char rwhy[200];
      long c = -1;
      if (sweep_row_parse(line, len, dim3, &row, rwhy, sizeof(rwhy)) == 0) {
        c = grid_find(&G, &row);
        if (c < 0) snprintf(rwhy, sizeof(rwhy), "its gait is not in this sweep's grid");
      }
      if (c < 0) {
        char shown[124];
        size_t k = 0;
        for (; k < len && k < 120; k++) {
          unsigned char ch = (unsigned char)line[k];
          shown[k] = ch >= 32 && ch < 127 ? (char)ch : '?';
        }
        shown[k] = 0;
        cli_error(cmd,
                  "'%s' line %ld is not a row of this sweep (%s): '%s'; remove the file or "
                  "choose another --out",
                  out, lineno + 1, rwhy, shown);
        rc = CLI_EXIT_USAGE;
        goto done;
      }
      if (rows[c]) {
        ndup++;
      } else {
        if (!(rows[c] = malloc(len + 2))) {
          cli_error(cmd, "out of memory");
          rc = CLI_EXIT_FAIL;
          goto done;
        }
        memcpy(rows[c], line, len + 1);
        rows[c][len + 1] = 0;
        nresumed++;
      }
      p += len + 1;
    }
    fd = open(out_res, O_RDWR | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) {
      cli_error(cmd, "cannot open '%s': %s", out, strerror(errno));
      rc = CLI_EXIT_FAIL;
      goto done;
    }
    if (keep < clen) {
      if (ftruncate(fd, (off_t)keep) != 0) {
        cli_error(cmd, "cannot truncate the partial last row of '%s': %s", out, strerror(errno));
        rc = CLI_EXIT_FAIL;
        goto done;
      }
      fprintf(stderr, "lighthill %s: dropped a partial last row of '%s' (%zu bytes)\n", cmd, out,
              clen - keep);
    }
    if (ndup)
      fprintf(stderr, "lighthill %s: '%s' has %ld duplicate rows; the first of each is kept\n", cmd,
              out, ndup);
  } else {
    cliOut mo, co;
    if ((rc = cli_out_open(cmd, &mo, meta_path))) goto done;
    fputs(meta, mo.f);
    if (cli_out_commit(cmd, &mo)) {
      rc = CLI_EXIT_FAIL;
      goto done;
    }
    if ((rc = cli_out_open(cmd, &co, out_res))) goto done;
    fputs(dim3 ? SWEEP_HEADER_3D : SWEEP_HEADER, co.f);
    if (cli_out_commit(cmd, &co)) {
      rc = CLI_EXIT_FAIL;
      goto done;
    }
    fd = open(out_res, O_RDWR | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) {
      cli_error(cmd, "cannot open '%s': %s", out, strerror(errno));
      rc = CLI_EXIT_FAIL;
      goto done;
    }
  }

  /* ---- run the gaits not yet in the file ---- */
  long ntodo = 0;
  for (long c = 0; c < G.ncell; c++)
    if (!rows[c]) todo[ntodo++] = c;
  const int progress = !quiet && cli_progress_enabled();
  lhGait* gaits = malloc((size_t)(ntodo > 0 ? ntodo : 1) * sizeof(lhGait));
  if (!gaits) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  for (long t = 0; t < ntodo; t++) gaits[t] = grid_gait(&G, &base, todo[t]);
  lhRunOpts ro = cli_run_opts(&s);
  ro.stop_distance = stop;
  sweepCtx sc = {cmd, &G, todo, rows, fd, head, progress, now_s(), 0, 0, dim3, nresumed, 0, 0, 0};
  sc.last_sync = sc.t0;
  int nth = (int)threads;
#ifdef _OPENMP
  if (nth <= 0) nth = omp_get_max_threads();
#else
  nth = 1;
#endif
  if (ntodo < nth) nth = ntodo > 0 ? (int)ntodo : 1;
  char serr[LH_ERRLEN];
  int sst;
#ifdef LH_HAVE_MPI
  if (mp->size > 1) { /* rank 0 deals, the others run (each rank's --threads or OMP_NUM_THREADS) */
    mp->served = 1;
    sst = lh_sweep_mpi(MPI_COMM_WORLD, m, gaits, ntodo, &ro, (int)threads, sweep_done, &sc, serr,
                       sizeof(serr));
  } else
#endif
    sst = lh_sweep(m, gaits, ntodo, &ro, nth, NULL, sweep_done, &sc, serr, sizeof(serr));
  free(gaits);
  const double t0 = sc.t0;
  const long ndiv = sc.ndiv;
  const int failed = sc.failed ? sc.failed : sst == LH_ERR_NOMEM ? 1 : 0, werr = sc.werr;
  if (progress) fprintf(stderr, "\r%40s\r", "");
  const double wall = now_s() - t0;
  if (failed) {
    if (failed == 2)
      cli_error(cmd,
                "cannot write to '%s': %s (the rows written so far are kept; rerun to "
                "resume)",
                out, strerror(werr));
    else
      cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (sst != LH_OK && sst != LH_ERR_STOPPED) { /* (MPI: a rank failed) */
    cli_error(cmd, "%s (the rows written so far are kept; rerun to resume)", serr);
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (fdatasync(fd) != 0 && errno != EINVAL) {
    cli_error(cmd, "cannot sync '%s': %s", out, strerror(errno));
    rc = CLI_EXIT_FAIL;
    goto done;
  }

  /* ---- canonicalise: the rows in grid order, atomically over the appended file ---- */
  cliOut fo;
  if ((rc = cli_out_open(cmd, &fo, out_res))) goto done;
  fputs(dim3 ? SWEEP_HEADER_3D : SWEEP_HEADER, fo.f);
  for (long c = 0; c < G.ncell; c++)
    if (rows[c]) fputs(rows[c], fo.f);
  if (cli_out_commit(cmd, &fo)) {
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (json) { /* the summary as one JSON object (docs/file-formats.md, sweep --json) */
    if (sweep_summary_json(out_res, meta_path, dim3 ? SWEEP_HEADER_3D : SWEEP_HEADER, rows, G.ncell,
                           ntodo, nresumed, ndup, ndiv, wall, nth, mp->size))
      rc = CLI_EXIT_FAIL;
  } else if (!quiet) {
    char where[64] = "";
    if (mp->size > 1) snprintf(where, sizeof(where), "%d MPI ranks, rank 0 on ", mp->size);
    printf("lighthill sweep: %ld gait%s (%ld run, %ld already in the file) in %.2f s on %s%d "
           "thread%s -> %s",
           G.ncell, G.ncell > 1 ? "s" : "", ntodo, nresumed, wall, where, nth, nth > 1 ? "s" : "",
           out);
    if (ndiv) printf(" (%ld did not finish: see status)", ndiv);
    long ndrift = 0; /* rows whose speed is a sinking or rising (status drift) */
    for (long c = 0; c < G.ncell; c++) {
      const size_t len = rows[c] ? strlen(rows[c]) : 0;
      ndrift += len > 7 && !strcmp(rows[c] + len - 7, ",drift\n");
    }
    if (ndrift)
      printf(" (%ld drift: the robot sinks or rises, the speed is no swimming speed)", ndrift);
    printf("\n");
  }
done:
  if (fd >= 0) close(fd);
  if (lockfd >= 0) close(lockfd); /* releases the lock; the file stays */
  if (rows)
    for (long c = 0; c < G.ncell; c++) free(rows[c]);
  free(rows);
  free(todo);
  free(meta);
  free(old_meta);
  free(csv);
  grid_free(&G);
  free(m);
  return rc;
}

long cli_mpi_launched(void) {
  static const char* const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"};
  for (int k = 0; k < 3; k++) {
    const char* v = getenv(vars[k]);
    char* e;
    long n = v ? strtol(v, &e, 10) : 0;
    if (v && e != v && *e == 0 && n > 0) return n;
  }
  return getenv("PMIX_RANK") || getenv("PMI_RANK") ? 1 : 0;
}

int cmd_sweep(int argc, char** argv) {
  sweepMpi mp = {1, 0, 0};
  const long launched = cli_mpi_launched();
#ifdef LH_HAVE_MPI
  if (launched) {
    int provided;
    int inited; /* (by main, when started as one of several ranks) */
    MPI_Initialized(&inited);
    if (!inited) MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_size(MPI_COMM_WORLD, &mp.size);
    MPI_Comm_rank(MPI_COMM_WORLD, &mp.rank);
    int rc;
    if (mp.size > 1 && mp.rank > 0) { /* a worker: everything comes from rank 0 */
      char err[LH_ERRLEN];
      int st = lh_sweep_mpi(MPI_COMM_WORLD, NULL, NULL, 0, NULL, 0, NULL, NULL, err, sizeof(err));
      if (st == LH_ERR_NOMEM) fprintf(stderr, "lighthill sweep: %s\n", err);
      /* (LH_ERR_STOPPED: rank 0 had nothing to run; other failures: rank 0 reports them) */
      rc = st == LH_OK || st == LH_ERR_STOPPED ? 0 : CLI_EXIT_FAIL;
    } else {
      rc = sweep_main(argc, argv, &mp);
      if (mp.size > 1 && !mp.served) lh_sweep_mpi_cancel(MPI_COMM_WORLD);
    }
    if (!inited) MPI_Finalize();
    return rc;
  }
#else
  if (launched > 1) {
    cli_error("sweep",
              "started as one of %ld MPI ranks, but this lighthill was built without MPI (every "
              "rank would run the whole sweep): run it without mpirun, or rebuild it with MPI "
              "(docs/mpi.md)",
              launched);
    return CLI_EXIT_USAGE;
  }
#endif
  return sweep_main(argc, argv, &mp);
}

/* ---- the single-gait commands ----------------------------------------------------------- */

enum { OPT_CYCLE = 1, OPT_SNAP = 2, OPT_EVERY = 4, OPT_PERIODS = 8, OPT_QUIET = 16 };
#define EXP_MAXROWS 10000000.0 /* rows of a snapshot CSV (midlines, transient) */

typedef struct {
  cliSim s;
  const char* out;
  const char* speeds; /* transient --speeds FILE */
  long cycle, snapshots, every, periods, per_period;
  int quiet;
} expOpts;

static void exp_help_common(int allowed) {
  cli_sim_help(stdout);
  if (allowed & OPT_CYCLE)
    printf(
        "  --cycle K         the cycle [K T, (K+1) T] (default 3: 3T-4T, after the transient)\n");
  if (allowed & OPT_SNAP)
    printf("  --snapshots N     snapshots evenly spread over the cycle (default 10)\n");
  if (allowed & OPT_EVERY)
    printf("  --every N         one row every N steps (default 1: every step)\n");
  if (allowed & OPT_PERIODS)
    printf("  --periods P       run P periods from rest (default 3)\n"
           "  --per-period N    snapshots per period (default 1: t = 0, T, .., P T)\n"
           "  --speeds FILE     also write each period's speed (columns: docs/reproduction.md;\n"
           "                    -: on stdout)\n");
  if (allowed & OPT_QUIET)
    printf("  --quiet           do not print the cycle means\n");
  else
    printf("  --quiet           accepted (this command prints nothing but errors)\n");
  printf("  --out FILE.csv    the CSV, written atomically (required%s)\n"
         "                    (-: on stdout, row by row)\n"
         "  --help            this text\n\n"
         "The run lasts exactly as long as needed (--duration is not used). Columns:\n"
         "docs/reproduction.md. Each option at most once. Outputs are written to FILE.tmp.PID\n"
         "and renamed over FILE (symlinks followed); a directory, device or FIFO is refused\n"
         "(exit 2), as are two outputs naming the same file. Snapshots closer than --dt and\n"
         "CSVs of more than 1e7 rows are refused. Exit status: 0 ok, 1 the run failed\n"
         "(diverged) or a file could not be written, 2 bad usage or input.\n",
         (allowed & OPT_PERIODS) ? " unless --speeds is given" : "");
}

/* Parse the options of a single-gait command: 0 go on, 1 help was printed, -1 bad usage. */
static int exp_parse(const char* cmd, int argc, char** argv, int allowed, expOpts* e,
                     void (*help)(void)) {
  memset(e, 0, sizeof(*e));
  cli_sim_init(&e->s);
  e->cycle = 3;
  e->snapshots = 10;
  e->every = 1;
  e->periods = 3;
  e->per_period = 1;
  for (int i = 1; i < argc; i++) {
    const char* a = argv[i];
    if (!strcmp(a, "--duration")) {
      cli_error(cmd, "--duration is not used: the run lasts as long as the measurement needs");
      return -1;
    }
    int r = cli_sim_option(cmd, argc, argv, &i, &e->s);
    if (r < 0) return -1;
    if (r > 0) continue;
    if (cli_once(cmd, &e->s.seen, a)) return -1;
    const char* v;
    long* target = NULL;
    long lo = 0, hi = 0;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      help();
      return 1;
    } else if (!strcmp(a, "--quiet")) {
      e->quiet = 1;
      continue;
    } else if (!strcmp(a, "--out")) {
      if (!(e->out = cli_value(cmd, argc, argv, &i))) return -1;
      continue;
    } else if ((allowed & OPT_PERIODS) && !strcmp(a, "--speeds")) {
      if (!(e->speeds = cli_value(cmd, argc, argv, &i))) return -1;
      continue;
    } else if ((allowed & OPT_CYCLE) && !strcmp(a, "--cycle")) {
      target = &e->cycle, lo = 0, hi = 100000;
    } else if ((allowed & OPT_SNAP) && !strcmp(a, "--snapshots")) {
      target = &e->snapshots, lo = 1, hi = 100000;
    } else if ((allowed & OPT_EVERY) && !strcmp(a, "--every")) {
      target = &e->every, lo = 1, hi = 1000000000L;
    } else if ((allowed & OPT_PERIODS) && !strcmp(a, "--periods")) {
      target = &e->periods, lo = 1, hi = 100000;
    } else if ((allowed & OPT_PERIODS) && !strcmp(a, "--per-period")) {
      target = &e->per_period, lo = 1, hi = 100000;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill %s --help')", a, cmd);
      return -1;
    }
    if (!(v = cli_value(cmd, argc, argv, &i)) || !cli_int(cmd, a, v, lo, hi, target)) return -1;
  }
  if (!e->out && !e->speeds) {
    cli_error(cmd, "--out FILE.csv is required (see 'lighthill %s --help')", cmd);
    return -1;
  }
  /* every output path is checked before the run: empty, directory, device, missing or
   * unwritable directory, and --out and --speeds naming the same file */
  static const char* const opts[2] = {"--out", "--speeds"};
  const char* const paths[2] = {e->out, e->speeds};
  if (cli_outs_distinct(cmd, 2, opts, paths)) return -1;
  return 0;
}

/* Midline vertices of m: the segment frame origins and the tail tip (lh_midline). */
static int midline_points(const lhModel* m) {
  int n = 1;
  for (int j = 0; j < m->nbody; j++) n += m->body_segment[j] != 0;
  return n;
}

/* The gait columns of every row: freq_hz,amp_deg,waves,turn,controller */
static void gait_cols(char* b, size_t n, const lhGait* g) {
  snprintf(b, n, "%.15g,%.15g,%.15g,%.15g,%s", g->freq, canon15(g->amp * 180 / M_PI), g->waves,
           g->turn, g->cpg ? "cpg" : "law");
}

static const char* MIDLINE_HEADER =
    "freq_hz,amp_deg,waves,turn,controller,snapshot,t,point,arc_m,x,y\n";

/* The midline CSV header; a 3-D model adds the column z (docs/3d.md). */
static void midline_header(FILE* f, const lhModel* m) {
  if (lh_model_is_3d(m))
    fputs("freq_hz,amp_deg,waves,turn,controller,snapshot,t,point,arc_m,x,y,z\n", f);
  else
    fputs(MIDLINE_HEADER, f);
}

/* State shared by the callbacks of midlines, lateral, thrust and transient. */
typedef struct {
  const lhModel* m;
  double T, dt;
  long K;            /* the cycle measured (midlines, lateral, thrust) */
  long call;         /* sample index = step number (0: t = 0) */
  long done;         /* completed periods */
  lhPeriodStat stat; /* the statistics of cycle K */
  int have_stat;
  long stop_after; /* stop once this many periods are done (-1: at the end of the run) */
  /* snapshots (midlines, transient) */
  long* snap_step; /* step numbers of the snapshots */
  long nsnap, isnap;
  FILE* f;
  char gcols[200];
  /* per-period statistics (transient --speeds) */
  lhPeriodStat* per;
  long nper, capper;
} expCtx;

static void exp_on_period(void* user, const lhPeriodStat* s) {
  expCtx* c = (expCtx*)user;
  c->done = s->k + 1;
  if (s->k == c->K) {
    c->stat = *s;
    c->have_stat = 1;
  }
  if (c->per && c->nper < c->capper) c->per[c->nper++] = *s;
}

static int exp_on_sample(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  (void)o;
  expCtx* c = (expCtx*)user;
  const long call = c->call++;
  while (c->isnap < c->nsnap && c->snap_step[c->isnap] == call) { /* a midline snapshot */
    double x[LH_MIDLINE_MAX], y[LH_MIDLINE_MAX], z[LH_MIDLINE_MAX], arc[LH_MIDLINE_MAX];
    const int dim3 = lh_model_is_3d(m);
    int np = dim3 ? lh_midline3d(m, d, x, y, z, arc) : lh_midline(m, d, x, y, arc);
    for (int p = 0; p < np; p++) {
      fprintf(c->f, "%s,%ld,%.17g,%d,%.17g,%.17g,%.17g", c->gcols, c->isnap, d->time, p, arc[p],
              x[p], y[p]);
      if (dim3) fprintf(c->f, ",%.17g", z[p]); /* a 3-D model: the column z (docs/3d.md) */
      fputc('\n', c->f);
    }
    c->isnap++;
  }
  return c->stop_after >= 0 && c->done >= c->stop_after && c->isnap >= c->nsnap;
}

static int exp_run(const char* cmd, const lhModel* m, const lhGait* g, const cliSim* s,
                   double duration, expCtx* c, lhExpResult* r) {
  lhData* d = malloc(sizeof(lhData));
  if (!d) {
    cli_error(cmd, "out of memory");
    return CLI_EXIT_FAIL;
  }
  lhRunOpts ro = cli_run_opts(s);
  ro.duration = duration;
  ro.on_sample = exp_on_sample;
  ro.user = c;
  ro.every = 1;
  int st = lh_run_experiment(m, d, g, &ro, exp_on_period, c, r);
  int rc = 0;
  if (st) {
    cli_error(cmd, "%s", d->msg[0] ? d->msg : lh_status_str(st));
    rc = CLI_EXIT_FAIL;
  }
  free(d);
  return rc;
}

static void ctx_init(expCtx* c, const lhModel* m, const lhGait* g, const cliSim* s, long K) {
  memset(c, 0, sizeof(*c));
  c->m = m;
  c->T = 1.0 / g->freq;
  c->dt = s->dt;
  c->K = K;
  c->stop_after = K + 1;
  gait_cols(c->gcols, sizeof(c->gcols), g);
}

/* Load the model and gait (the CPG forced on when force_cpg and no --law), set up the context
 * for cycle K (K < 0: the first e->periods periods) and the run length *dur, which reaches the
 * end of the last cycle with a step to spare. 0 ok; else the exit status (the error is printed).
 */
static int exp_setup(const char* cmd, expOpts* e, lhModel* m, lhGait* g, expCtx* c, int force_cpg,
                     long K, double* dur) {
  if (force_cpg && e->s.cpg < 0) e->s.cpg = 1;
  if (cli_sim_finish(cmd, &e->s, m, g)) return CLI_EXIT_USAGE;
  ctx_init(c, m, g, &e->s, K);
  if (K < 0) c->stop_after = e->periods;
  *dur = (double)(K < 0 ? e->periods : K + 1) * c->T + 2 * e->s.dt;
  if (*dur / e->s.dt > 1e9) {
    cli_error(cmd, "the run would take %g steps (at most 1e9): use a larger --dt or --freq",
              *dur / e->s.dt);
    return CLI_EXIT_USAGE;
  }
  return 0;
}

/* N snapshots a period T must fall on distinct steps of dt: 0, or the exit status (printed). */
static int snap_check(const char* cmd, const char* opt, long N, double T, double dt) {
  if (T / (double)N >= dt) return 0;
  cli_error(cmd,
            "%s: %ld snapshots over a period of %g s are closer than --dt %g s (two would fall "
            "on the same step): at most %ld",
            opt, N, T, dt, (long)floor(T / dt));
  return CLI_EXIT_USAGE;
}

/* midlines ------------------------------------------------------------------------------- */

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
  lhModel* m = malloc(sizeof(lhModel));
  long* steps = malloc((size_t)e.snapshots * sizeof(long));
  int rc = 0;
  cliOut o;
  memset(&o, 0, sizeof(o));
  lhGait g;
  expCtx c;
  if (!m || !steps) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  double dur;
  if ((rc = exp_setup(cmd, &e, m, &g, &c, 0, e.cycle, &dur))) goto done;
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
  free(m);
  free(steps);
  return rc;
}

/* lateral -------------------------------------------------------------------------------- */

/* What the one-cycle measurements (lateral, thrust) can run: RK4 (they sample every step) and the
 * PD servo. 0 ok, -1 with the message printed. */
static int cycle_check(const char* cmd, const cliSim* s) {
  if (s->integrator != LH_INT_RK4) {
    cli_error(cmd, "--integrator: the cycle measurements sample every step: RK4 only");
    return -1;
  }
  if (s->servo != LH_SERVO_PD) {
    cli_error(cmd, "--servo ideal: the cycle measurements run the PD servo only (swim, sweep, "
                   "midlines and transient take --servo ideal)");
    return -1;
  }
  return 0;
}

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
  if (cycle_check(cmd, &e.s)) return CLI_EXIT_USAGE;
  lhModel* m = malloc(sizeof(lhModel));
  lhData* d = malloc(sizeof(lhData));
  int rc = 0;
  lhGait g;
  expCtx c;
  memset(&c, 0, sizeof(c));
  if (!m || !d) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  double dur;
  if ((rc = exp_setup(cmd, &e, m, &g, &c, 0, e.cycle, &dur))) goto done;
  char cerr[LH_ERRLEN];
  if (cli_lib_check(cmd, lh_cycle_check(m, &g, e.s.dt, e.cycle, cerr, sizeof(cerr)), cerr)) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  lhLateral lat;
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
  free(m);
  free(d);
  return rc;
}

/* thrust --------------------------------------------------------------------------------- */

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
  if (cycle_check(cmd, &e.s)) return CLI_EXIT_USAGE;
  lhModel* m = malloc(sizeof(lhModel));
  lhData* d = malloc(sizeof(lhData));
  double *tt = NULL, *thr = NULL, *thz = NULL;
  int rc = 0;
  lhGait g;
  expCtx c;
  memset(&c, 0, sizeof(c));
  if (!m || !d) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  double dur;
  if ((rc = exp_setup(cmd, &e, m, &g, &c, 0, e.cycle, &dur))) goto done;
  char cerr[LH_ERRLEN];
  if (cli_lib_check(cmd, lh_cycle_check(m, &g, e.s.dt, e.cycle, cerr, sizeof(cerr)), cerr)) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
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
  free(m);
  free(d);
  return rc;
}

/* transient ------------------------------------------------------------------------------ */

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
  lhModel* m = malloc(sizeof(lhModel));
  const long nsnap = e.periods * e.per_period + 1; /* <= 1e10 + 1: fits a 64-bit long */
  long* steps = NULL;
  int rc = 0;
  cliOut o, so;
  memset(&o, 0, sizeof(o));
  memset(&so, 0, sizeof(so));
  lhGait g;
  expCtx c;
  memset(&c, 0, sizeof(c));
  if (!m) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  double dur;
  if ((rc = exp_setup(cmd, &e, m, &g, &c, 1, -1, &dur))) goto done;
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
  free(m);
  free(steps);
  return rc;
}
