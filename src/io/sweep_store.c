/* SPDX-License-Identifier: MIT */
/* The sweep store (lighthill/sweep_store.h; docs/reproduction.md, docs/file-formats.md): the
 * grid and its exact value texts, the metadata FILE.csv.json and its comparison on resume, the
 * lock FILE.csv.lock, the resume of FILE.csv, the rows appended as gaits finish and the final
 * file in grid order. The row format is sweep_rows.c's. */
#include "lighthill/sweep_store.h"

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

#include "io/files.h"
#include "lighthill/io.h"

struct lhSweepStore {
  double* ax[4]; /* freq_hz, amp_deg, waves, turn */
  int n[4];
  char** txt[4]; /* their exact texts */
  long ncell;
  lhGait base;
  int head, dim3;
  char* meta; /* the metadata text */
  void (*on_temp)(void*, const char*, int);
  void* temp_user;
  char *path, *meta_path, *lock_path, *name; /* name: how messages call the CSV */
  char* option;                              /* and what chose it (NULL: "--out") */
  int fd, lockfd;
  char** rows; /* grid cell -> its CSV row (malloc'd), NULL when not in the file */
  long* todo;  /* todo gait -> grid cell */
  lhGait* gaits;
  long ntodo, nresumed, ndup, nwritten, nfailed;
  size_t dropped;
  double last_sync;
  int failed, werr; /* 1 out of memory, 2 write error (errno in werr) */
};

static const char* SPEED_EARTH =
    "earth: |p((k+1)T) - p(kT)| / T over the last full period [kT, (k+1)T] of the run, p the "
    "earth-frame head (nose) position, the period boundaries interpolated linearly between steps "
    "(docs/conventions.md, Cruising speed)";
static const char* SPEED_HEAD =
    "head: |(1/T) int V_0 dt| over the last full period, V_0 the head's linear velocity in the "
    "head frame (the formula printed in paper 5.3.1), rectangle rule with one sample per step";

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int nomem(char* err, size_t errlen) {
  snprintf(err, errlen, "out of memory");
  return LH_ERR_NOMEM;
}

/* ---- the grid ------------------------------------------------------------------------------- */

void lh_sweep_store_cell(const lhSweepStore* S, long c, int idx[4]) {
  for (int a = 3; a >= 0; a--) {
    idx[a] = (int)(c % S->n[a]);
    c /= S->n[a];
  }
}

int lh_sweep_store_gait(const lhSweepStore* S, long c, lhGait* g) {
  if (!S || !g || c < 0 || c >= S->ncell) return LH_ERR_ARG;
  int ix[4];
  lh_sweep_store_cell(S, c, ix);
  *g = S->base;
  g->freq = S->ax[0][ix[0]];
  g->amp = S->ax[1][ix[1]] * M_PI / 180.0; /* as the CLI converts --amp */
  g->waves = S->ax[2][ix[2]];
  g->turn = S->ax[3][ix[3]];
  return LH_OK;
}

const char* lh_sweep_store_value_text(const lhSweepStore* S, int a, int i) {
  return S && a >= 0 && a < 4 && i >= 0 && i < S->n[a] ? S->txt[a][i] : NULL;
}

/* The cell index of a parsed CSV row from its first four fields (exact text), or -1. */
static long grid_find(const lhSweepStore* S, const lhSweepRow* row) {
  long c = 0;
  for (int a = 0; a < 4; a++) {
    const size_t len = row->len[a];
    int found = -1;
    for (int i = 0; i < S->n[a] && found < 0; i++)
      if (strlen(S->txt[a][i]) == len && !memcmp(S->txt[a][i], row->field[a], len)) found = i;
    if (found < 0) return -1;
    c = c * S->n[a] + found;
  }
  return c;
}

/* ---- the metadata -----------------------------------------------------------------------------
 */

static cJSON* json_list(const lhSweepStore* S, int a) {
  cJSON* l = cJSON_CreateArray();
  for (int i = 0; l && i < S->n[a]; i++) cJSON_AddItemToArray(l, cJSON_CreateRaw(S->txt[a][i]));
  return l;
}

static cJSON* jint(long v) {
  char b[32];
  snprintf(b, sizeof(b), "%ld", v);
  return cJSON_CreateRaw(b);
}

/* The metadata of a sweep: everything its rows depend on, nothing else (no timing, no thread
 * count), so that a resumed run can be checked against it. malloc'd text or NULL. */
static char* sweep_metadata(const lhModel* m, const lhSweepStore* S, const lhRunOpts* o) {
  const lhGait* base = &S->base;
  const int head = S->head;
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
                        cJSON_CreateString(o->integrator == LH_INT_DP54 ? "DP54" : "RK4"));
  if (o->integrator == LH_INT_DP54) {
    cJSON_AddItemToObject(r, "rtol", lh_json_exact(o->rtol));
    cJSON_AddItemToObject(r, "atol", lh_json_exact(o->atol));
  }
  cJSON_AddItemToObject(r, "dt_s", lh_json_exact(o->dt));
  cJSON_AddItemToObject(r, "duration_s", lh_json_exact(o->duration));
  cJSON_AddItemToObject(r, "stop_distance_m", lh_json_exact(o->stop_distance));
  cJSON_AddItemToObject(r, "gauss_points", jint(m->ngauss));
  cJSON_AddItemToObject(r, "quadrature",
                        cJSON_CreateString(m->quadrature == LH_QUAD_EXACT ? "exact" : "gauss"));
  cJSON_AddItemToObject(hy, "reactive", cJSON_CreateBool(m->hydro & LH_HYDRO_REACTIVE));
  cJSON_AddItemToObject(hy, "caudal", cJSON_CreateBool(m->hydro & LH_HYDRO_CAUDAL));
  cJSON_AddItemToObject(hy, "resistive", cJSON_CreateBool(m->hydro & LH_HYDRO_RESISTIVE));
  cJSON_AddItemToObject(r, "hydro", hy);
  cJSON_AddItemToObject(r, "controller", cJSON_CreateString(base->cpg ? "cpg" : "law"));
  if (base->cpg) {
    cJSON_AddItemToObject(r, "cpg_w", lh_json_exact(base->cpg_w));
    cJSON_AddItemToObject(r, "cpg_a", lh_json_exact(base->cpg_a));
  }
  cJSON_AddItemToObject(r, "ramp_s", lh_json_exact(base->ramp));
  if (lh_model_is_3d(m)) { /* the pitch and roll laws of the rows (docs/3d.md, Gaits), exact */
    cJSON_AddItemToObject(r, "pitch_amp_rad", lh_json_exact(base->pitch_amp));
    cJSON_AddItemToObject(r, "pitch_waves", lh_json_exact(base->pitch_waves));
    cJSON_AddItemToObject(r, "pitch_offset_rad", lh_json_exact(base->pitch_offset));
    cJSON_AddItemToObject(r, "pitch_phase_rad", lh_json_exact(base->pitch_phase));
    cJSON_AddItemToObject(r, "roll_amp_rad", lh_json_exact(base->roll_amp));
    cJSON_AddItemToObject(r, "roll_waves", lh_json_exact(base->roll_waves));
    cJSON_AddItemToObject(r, "roll_offset_rad", lh_json_exact(base->roll_offset));
    cJSON_AddItemToObject(r, "roll_phase_rad", lh_json_exact(base->roll_phase));
  }
  cJSON_AddItemToObject(r, "torque_limit_nm", lh_json_exact(m->torque_limit));
  if (o->servo == LH_SERVO_IDEAL) /* (absent for the PD servo: older files read the same) */
    cJSON_AddItemToObject(r, "servo", cJSON_CreateString("ideal"));
  static const char* const axis[4] = {"freq_hz", "amp_deg", "waves", "turn"};
  for (int a = 0; a < 4; a++) cJSON_AddItemToObject(grid, axis[a], json_list(S, a));
  cJSON_AddItemToObject(r, "grid", grid);
  cJSON_AddItemToObject(r, "cells", jint(S->ncell));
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
  char* text = lh_json_text(r, 1, NULL);
  cJSON_Delete(r);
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

/* ---- new, the accessors, close ------------------------------------------------------------- */

int lh_sweep_store_new(const lhModel* m, const lhSweepSpec* spec, lhSweepStore** out, char* err,
                       size_t errlen) {
  if (out) *out = NULL;
  if (!m || !spec || !out || !m->finalized) {
    snprintf(err, errlen, "sweep store: need a finalized model, a spec and an output pointer");
    return LH_ERR_ARG;
  }
  double cells = 1;
  for (int a = 0; a < 4; a++) {
    if (spec->n[a] < 1 || !spec->values[a]) {
      snprintf(err, errlen, "sweep store: axis %d has no values", a);
      return LH_ERR_ARG;
    }
    cells *= (double)spec->n[a];
  }
  int st = lh_sweep_size_check(cells, err, errlen);
  if (st) return st;
  lhSweepStore* S = calloc(1, sizeof(*S));
  if (!S) return nomem(err, errlen);
  S->fd = S->lockfd = -1;
  S->ncell = (long)cells;
  S->base = spec->base;
  S->head = spec->head_speed != 0;
  S->dim3 = lh_model_is_3d(m);
  S->on_temp = spec->on_temp;
  S->temp_user = spec->temp_user;
  if (spec->name && !(S->name = strdup(spec->name))) goto oom;
  if (spec->option && !(S->option = strdup(spec->option))) goto oom;
  for (int a = 0; a < 4; a++) {
    S->n[a] = spec->n[a];
    S->ax[a] = malloc((size_t)S->n[a] * sizeof(double));
    S->txt[a] = calloc((size_t)S->n[a], sizeof(char*));
    if (!S->ax[a] || !S->txt[a]) goto oom;
    for (int i = 0; i < S->n[a]; i++) {
      char b[40];
      S->ax[a][i] = spec->values[a][i];
      lh_format_exact(S->ax[a][i], b, sizeof(b));
      if (!(S->txt[a][i] = strdup(b))) goto oom;
    }
  }
  S->rows = calloc((size_t)S->ncell, sizeof(char*));
  S->todo = malloc((size_t)S->ncell * sizeof(long));
  if (!S->rows || !S->todo || !(S->meta = sweep_metadata(m, S, &spec->run))) goto oom;
  *out = S;
  return LH_OK;
oom:
  lh_sweep_store_close(S);
  return nomem(err, errlen);
}

const char* lh_sweep_store_metadata(const lhSweepStore* S) {
  return S ? S->meta : NULL;
}

const char* lh_sweep_store_header(const lhSweepStore* S) {
  return lh_sweep_header(S && S->dim3);
}

long lh_sweep_store_todo(const lhSweepStore* S, const lhGait** gaits) {
  if (gaits) *gaits = S ? S->gaits : NULL;
  return S ? S->ntodo : 0;
}

long lh_sweep_store_todo_cell(const lhSweepStore* S, long i) {
  return S && i >= 0 && i < S->ntodo ? S->todo[i] : -1;
}

const char* lh_sweep_store_row(const lhSweepStore* S, long c) {
  return S && c >= 0 && c < S->ncell ? S->rows[c] : NULL;
}

void lh_sweep_store_info(const lhSweepStore* S, lhSweepStoreInfo* info) {
  memset(info, 0, sizeof(*info));
  if (!S) return;
  info->cells = S->ncell;
  info->todo = S->ntodo;
  info->resumed = S->nresumed;
  info->duplicates = S->ndup;
  info->written = S->nwritten;
  info->failed = S->nfailed;
  info->dropped_bytes = S->dropped;
  info->dim3 = S->dim3;
}

void lh_sweep_store_close(lhSweepStore* S) {
  if (!S) return;
  if (S->fd >= 0) close(S->fd);
  if (S->lockfd >= 0) close(S->lockfd); /* releases the lock; the file stays */
  if (S->rows)
    for (long c = 0; c < S->ncell; c++) free(S->rows[c]);
  for (int a = 0; a < 4; a++) {
    if (S->txt[a])
      for (int i = 0; i < S->n[a]; i++) free(S->txt[a][i]);
    free(S->txt[a]);
    free(S->ax[a]);
  }
  free(S->rows);
  free(S->todo);
  free(S->gaits);
  free(S->meta);
  free(S->path);
  free(S->meta_path);
  free(S->lock_path);
  free(S->name);
  free(S->option);
  free(S);
}

/* ---- open: the lock, then resume or create ----------------------------------------------------
 */

static char* path_with(const char* path, const char* suffix) {
  const size_t n = strlen(path) + strlen(suffix) + 1;
  char* p = malloc(n);
  if (p) snprintf(p, n, "%s%s", path, suffix);
  return p;
}

/* Write text to path through a temporary file. */
static int write_whole(const lhSweepStore* S, const char* path, const char* text, char* err,
                       size_t errlen) {
  return lh_output_write(path, text, strlen(text), S->on_temp, S->temp_user, err, errlen);
}

/* Resume the existing CSV: every complete row checked (before anything is changed), kept. */
static int resume(lhSweepStore* S, const char* opt, char* err, size_t errlen) {
  const char* out = S->name;
  char why[300];
  char *old_meta = NULL, *csv = NULL;
  size_t mlen, clen;
  int st = LH_OK;
  int r = lh_file_read(S->meta_path, LH_SWEEP_MAXMETA, &old_meta, &mlen, why, sizeof(why));
  if (r) {
    snprintf(err, errlen,
             "'%s' exists but its metadata '%s' %s%s: cannot tell how its rows were made; "
             "remove it or choose another %s",
             out, S->meta_path, r > 0 ? "does not exist" : "cannot be read: ", r > 0 ? "" : why,
             opt);
    return r == -1 ? LH_ERR_IO : LH_ERR_ARG;
  }
  char jerr[LH_ERRLEN];
  if (lh_json_check(old_meta, mlen, jerr, sizeof(jerr)) != LH_OK) {
    snprintf(err, errlen, "cannot resume '%s': its metadata is not valid JSON: %s:%s", out,
             S->meta_path, jerr);
    free(old_meta);
    return LH_ERR_ARG;
  }
  char* diff = metadata_diff(old_meta, S->meta);
  free(old_meta);
  if (diff) {
    snprintf(err, errlen,
             "cannot resume '%s': its metadata '%s' does not match this run: %s; "
             "remove both files or choose another %s",
             out, S->meta_path, diff, opt);
    free(diff);
    return LH_ERR_ARG;
  }
  /* no valid file of this grid is larger: ~540 bytes a row at most */
  size_t csv_limit = LH_SWEEP_MAXCSV;
  if ((double)S->ncell * 640.0 > (double)csv_limit) csv_limit = (size_t)S->ncell * 640;
  r = lh_file_read(S->path, csv_limit, &csv, &clen, why, sizeof(why));
  if (r) {
    snprintf(err, errlen, "cannot read '%s': %s", out, why);
    return r == -2 ? LH_ERR_ARG : LH_ERR_IO;
  }
  const char* header = lh_sweep_header(S->dim3);
  const char *planar = lh_sweep_header(0), *v1 = lh_sweep_header(-1);
  size_t hl = strlen(header), hl1 = strlen(v1);
  if (clen >= hl1 && !memcmp(csv, v1, hl1)) {
    snprintf(err, errlen,
             "cannot resume '%s': it was written by an older lighthill, without the energy "
             "columns (power_motor_w ... saturated_fraction); remove it and its metadata or "
             "choose another %s",
             out, opt);
    st = LH_ERR_ARG;
    goto done;
  }
  if (S->dim3 && clen >= strlen(planar) && !memcmp(csv, planar, strlen(planar))) {
    snprintf(err, errlen,
             "cannot resume '%s': it has the columns of a planar model's sweep, without "
             "vz_mps and pitch_mean_rad, but the model is 3-D (docs/3d.md); remove it and its "
             "metadata or choose another %s",
             out, opt);
    st = LH_ERR_ARG;
    goto done;
  }
  if (clen < hl || memcmp(csv, header, hl)) {
    snprintf(err, errlen,
             "'%s' is not a lighthill sweep CSV (its first line is not the header); "
             "remove it or choose another %s",
             out, opt);
    st = LH_ERR_ARG;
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
    lhSweepRow row;
    char rwhy[200];
    long c = -1;
    if (lh_sweep_row_parse(line, len, S->dim3, &row, rwhy, sizeof(rwhy)) == LH_OK) {
      c = grid_find(S, &row);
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
      snprintf(err, errlen,
               "'%s' line %ld is not a row of this sweep (%s): '%s'; remove the file or "
               "choose another %s",
               out, lineno + 1, rwhy, shown, opt);
      st = LH_ERR_ARG;
      goto done;
    }
    if (S->rows[c]) {
      S->ndup++;
    } else {
      if (!(S->rows[c] = malloc(len + 2))) {
        st = nomem(err, errlen);
        goto done;
      }
      memcpy(S->rows[c], line, len + 1);
      S->rows[c][len + 1] = 0;
      S->nresumed++;
    }
    p += len + 1;
  }
  S->fd = open(S->path, O_RDWR | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
  if (S->fd < 0) {
    snprintf(err, errlen, "cannot open '%s': %s", out, strerror(errno));
    st = LH_ERR_IO;
    goto done;
  }
  if (keep < clen) {
    if (ftruncate(S->fd, (off_t)keep) != 0) {
      snprintf(err, errlen, "cannot truncate the partial last row of '%s': %s", out,
               strerror(errno));
      st = LH_ERR_IO;
      goto done;
    }
    S->dropped = clen - keep;
  }
done:
  free(csv);
  return st;
}

int lh_sweep_store_open(lhSweepStore* S, const char* path, char* err, size_t errlen) {
  if (!S || !path || !path[0] || S->path) {
    snprintf(err, errlen, "sweep store: need a store not yet opened and a path");
    return LH_ERR_ARG;
  }
  const char* opt = S->option ? S->option : "--out";
  if (!(S->path = strdup(path)) || !(S->meta_path = path_with(path, ".json")) ||
      !(S->lock_path = path_with(path, ".lock")) || (!S->name && !(S->name = strdup(path))))
    return nomem(err, errlen);
  const char* out = S->name;
  /* the lock: FILE.csv.lock, never replaced, held until close, taken before the metadata or the
   * CSV is read or written; left in place at the end */
  S->lockfd = open(S->lock_path, O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
  struct stat sb;
  if (S->lockfd < 0 || fstat(S->lockfd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
    snprintf(err, errlen, "cannot create the lock file '%s': %s", S->lock_path,
             S->lockfd < 0 ? strerror(errno) : "not a regular file");
    return LH_ERR_IO;
  }
  if (flock(S->lockfd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK)
      snprintf(err, errlen,
               "'%s' is locked (its lock file '%s' is held): another lighthill sweep is "
               "writing it; wait for it to finish or choose another %s",
               out, S->lock_path, opt);
    else
      snprintf(err, errlen, "cannot lock '%s': %s", S->lock_path, strerror(errno));
    close(S->lockfd);
    S->lockfd = -1;
    return LH_ERR_IO;
  }
  int st;
  if (stat(S->path, &sb) == 0) {
    st = resume(S, opt, err, errlen);
  } else {
    if ((st = write_whole(S, S->meta_path, S->meta, err, errlen)) ||
        (st = write_whole(S, S->path, lh_sweep_store_header(S), err, errlen)))
      return st;
    S->fd = open(S->path, O_RDWR | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
    if (S->fd < 0) {
      snprintf(err, errlen, "cannot open '%s': %s", out, strerror(errno));
      return LH_ERR_IO;
    }
  }
  if (st) return st;
  /* the gaits not yet in the file */
  S->gaits = malloc((size_t)(S->ncell > 0 ? S->ncell : 1) * sizeof(lhGait));
  if (!S->gaits) return nomem(err, errlen);
  for (long c = 0; c < S->ncell; c++)
    if (!S->rows[c]) {
      S->todo[S->ntodo] = c;
      lh_sweep_store_gait(S, c, &S->gaits[S->ntodo++]);
    }
  S->last_sync = now_s();
  return LH_OK;
}

/* ---- the rows, as the gaits finish, and the final file ------------------------------------------
 */

int lh_sweep_store_done(void* store, long i, const lhExpResult* r, const lhData* d) {
  (void)d;
  lhSweepStore* S = (lhSweepStore*)store;
  if (!S || S->fd < 0 || i < 0 || i >= S->ntodo || !r || S->failed) return 1;
  const long cell = S->todo[i];
  int ix[4];
  lh_sweep_store_cell(S, cell, ix);
  char res[1024], line[2048];
  lh_sweep_result_text(r, S->head, S->ax[3][ix[3]] != 0, S->dim3, res, sizeof(res));
  snprintf(line, sizeof(line), "%s,%s,%s,%s,%s\n", S->txt[0][ix[0]], S->txt[1][ix[1]],
           S->txt[2][ix[2]], S->txt[3][ix[3]], res);
  char* copy = strdup(line);
  if (!copy) {
    S->failed = 1;
    return 1;
  }
  if (lh_write_all(S->fd, line, strlen(line))) {
    S->werr = errno;
    S->failed = 2;
    free(copy);
    return 1;
  }
  free(S->rows[cell]);
  S->rows[cell] = copy;
  S->nwritten++;
  if (r->res.status) S->nfailed++;
  const double tn = now_s();
  if (tn - S->last_sync > 1.0) {
    fdatasync(S->fd);
    S->last_sync = tn;
  }
  return 0;
}

int lh_sweep_store_check(const lhSweepStore* S, char* err, size_t errlen) {
  if (!S || !S->failed) return LH_OK;
  if (S->failed == 1) return nomem(err, errlen);
  snprintf(err, errlen,
           "cannot write to '%s': %s (the rows written so far are kept; rerun to resume)", S->name,
           strerror(S->werr));
  return LH_ERR_IO;
}

int lh_sweep_store_finish(lhSweepStore* S, char* err, size_t errlen) {
  if (!S || S->fd < 0) {
    snprintf(err, errlen, "sweep store: not open");
    return LH_ERR_ARG;
  }
  if (fdatasync(S->fd) != 0 && errno != EINVAL) {
    snprintf(err, errlen, "cannot sync '%s': %s", S->name, strerror(errno));
    return LH_ERR_IO;
  }
  /* canonicalise: the rows in grid order, atomically over the appended file */
  lhAtomicOut o;
  int st = lh_atomic_open(&o, S->path, S->on_temp, S->temp_user, err, errlen);
  if (st) return st;
  fputs(lh_sweep_store_header(S), o.f);
  for (long c = 0; c < S->ncell; c++)
    if (S->rows[c]) fputs(S->rows[c], o.f);
  return lh_atomic_commit(&o, err, errlen);
}
