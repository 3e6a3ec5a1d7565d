/* SPDX-License-Identifier: MIT */
/* The row format of a sweep CSV (lighthill/sweep_store.h; docs/reproduction.md): its headers, the
 * text of a row's result columns, and the parser of the rows read back on resume (fuzzed:
 * tests/fuzz/fuzz_sweep_rows.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lighthill/sweep_store.h"

/* ---- the headers and the result columns ------------------------------------------------------ */

#define RESULT_COLS                                                                                \
  "speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,thrust_axial_n,"                   \
  "max_motor_torque_nm,torque_limited,radius_m,power_motor_w,power_motor_positive_w,"              \
  "power_drag_w,power_caudal_w,power_spring_w,cost_of_transport,energy_per_m_j,efficiency,"        \
  "saturated_fraction,status"
static const char SWEEP_RESULT_HEADER[] = RESULT_COLS;
static const char SWEEP_HEADER[] = "freq_hz,amp_deg,waves,turn," RESULT_COLS "\n";
/* a 3-D model's (docs/3d.md): the depth rate and the mean pitch before status */
static const char SWEEP_HEADER_3D[] =
    "freq_hz,amp_deg,waves,turn,speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,"
    "thrust_axial_n,max_motor_torque_nm,torque_limited,radius_m,power_motor_w,"
    "power_motor_positive_w,power_drag_w,power_caudal_w,power_spring_w,cost_of_transport,"
    "energy_per_m_j,efficiency,saturated_fraction,vz_mps,pitch_mean_rad,status\n";
/* the header of the files written before the energy columns (refused on resume, by name) */
static const char SWEEP_HEADER_V1[] =
    "freq_hz,amp_deg,waves,turn,speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,"
    "thrust_axial_n,max_motor_torque_nm,torque_limited,radius_m,status\n";

const char* lh_sweep_header(int dim3) {
  return dim3 < 0 ? SWEEP_HEADER_V1 : dim3 ? SWEEP_HEADER_3D : SWEEP_HEADER;
}

const char* lh_sweep_result_header(void) {
  return SWEEP_RESULT_HEADER;
}

/* %.17g, or an empty field for NaN (inf prints as inf). */
static void fmt17(char* b, size_t n, double v) {
  if (isnan(v))
    b[0] = 0;
  else
    snprintf(b, n, "%.17g", v);
}

void lh_sweep_result_text(const lhExpResult* r, int head, int turning, int dim3, char* b,
                          size_t n) {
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

/* ---- the parser ------------------------------------------------------------------------------ */

static const char* const COLS[LH_SWEEP_NCOL] = {"freq_hz",
                                                "amp_deg",
                                                "waves",
                                                "turn",
                                                "speed_mps",
                                                "thrust_reactive_n",
                                                "thrust_caudal_n",
                                                "thrust_lateral_n",
                                                "thrust_axial_n",
                                                "max_motor_torque_nm",
                                                "torque_limited",
                                                "radius_m",
                                                "power_motor_w",
                                                "power_motor_positive_w",
                                                "power_drag_w",
                                                "power_caudal_w",
                                                "power_spring_w",
                                                "cost_of_transport",
                                                "energy_per_m_j",
                                                "efficiency",
                                                "saturated_fraction",
                                                "vz_mps",
                                                "pitch_mean_rad",
                                                "status"};
enum { C_LIMITED = 10, C_RADIUS = 11, C_POWER = 12, C_SATURATED = 20, C_VZ = 21, C_PITCH = 22 };

/* A finite number in the grammar of %.17g: -?digits[.digits][e[+-]digits] (one that overflows,
 * 1e999, is refused), or the word inf when allowed (a straight path's radius_m). Its value in
 * *v. */
static int number(const char* s, size_t n, int allow_inf, double* v) {
  char b[64];
  if (n == 0 || n >= sizeof(b)) return 0;
  size_t i = 0;
  if (allow_inf && n == 3 && !memcmp(s, "inf", 3)) {
    *v = INFINITY;
    return 1;
  }
  if (s[i] == '-') i++;
  size_t d0 = i;
  while (i < n && s[i] >= '0' && s[i] <= '9') i++;
  if (i == d0) return 0;
  if (i < n && s[i] == '.') {
    size_t f0 = ++i;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++;
    if (i == f0) return 0;
  }
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    i++;
    if (i < n && (s[i] == '+' || s[i] == '-')) i++;
    size_t e0 = i;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++;
    if (i == e0) return 0;
  }
  if (i != n) return 0;
  memcpy(b, s, n);
  b[n] = 0;
  *v = strtod(b, NULL);
  return isfinite(*v);
}

static int is(const lhSweepRow* r, int k, const char* word) {
  return r->len[k] == strlen(word) && !memcmp(r->field[k], word, r->len[k]);
}

/* The name of field k of a row of ncol fields. */
static const char* col_name(int k, int ncol) {
  return k == ncol - 1 ? "status" : COLS[k];
}

int lh_sweep_row_parse(const char* line, size_t len, int dim3, lhSweepRow* row, char* err,
                       size_t errlen) {
  memset(row, 0, sizeof(*row));
  const int ncol = dim3 ? LH_SWEEP_NCOL : LH_SWEEP_NCOL_PLANAR, C_STATUS = ncol - 1;
  for (size_t i = 0; i < len; i++) {
    unsigned char c = (unsigned char)line[i];
    if (c < 0x20 || c == 0x7f) {
      snprintf(err, errlen, "byte %zu is a %s (0x%02X)", i + 1, c ? "control byte" : "NUL byte", c);
      return LH_ERR_PARSE;
    }
  }
  int nf = 0;
  size_t start = 0;
  for (size_t i = 0; i <= len; i++)
    if (i == len || line[i] == ',') {
      if (nf == ncol) {
        snprintf(err, errlen, "more than %d fields", ncol);
        return LH_ERR_PARSE;
      }
      row->field[nf] = line + start;
      row->len[nf] = i - start;
      nf++;
      start = i + 1;
    }
  if (nf != ncol) {
    snprintf(err, errlen, "%d fields, not %d", nf, ncol);
    return LH_ERR_PARSE;
  }
  row->nf = nf;
  for (int k = 0; k < 4; k++)
    if (!number(row->field[k], row->len[k], 0, &row->gait[k])) {
      snprintf(err, errlen, "%s is not a finite number", COLS[k]);
      return LH_ERR_PARSE;
    }
  double v;
  for (int k = 4; k < C_STATUS; k++) {
    if (k == C_LIMITED || row->len[k] == 0) continue;
    if (!number(row->field[k], row->len[k], k == C_RADIUS, &v)) {
      snprintf(err, errlen, "%s is neither empty nor a finite number%s", col_name(k, ncol),
               k == C_RADIUS ? " (or inf: a straight path)" : "");
      return LH_ERR_PARSE;
    }
  }
  if (!(row->len[C_LIMITED] == 0 || is(row, C_LIMITED, "0") || is(row, C_LIMITED, "1"))) {
    snprintf(err, errlen, "torque_limited is not 0, 1 or empty");
    return LH_ERR_PARSE;
  }
  /* (drift: a full result, as ok, of a robot that sinks or rises, docs/file-formats.md) */
  const int ok = is(row, C_STATUS, "ok") || is(row, C_STATUS, "drift");
  const int shrt = is(row, C_STATUS, "short");
  const int failed =
      is(row, C_STATUS, "diverged") || is(row, C_STATUS, "singular") || is(row, C_STATUS, "error");
  if (!ok && !shrt && !failed) {
    snprintf(err, errlen, "status is not ok, drift, short, diverged, singular or error");
    return LH_ERR_PARSE;
  }
  for (int k = 4; k < C_STATUS; k++) {
    const int needed = k <= C_LIMITED || (k >= C_POWER && k < C_POWER + 5) || k == C_SATURATED ||
                       k == C_VZ || k == C_PITCH;
    /* (a head that did not move has no direction: no thrust along it) */
    const int still = k >= 5 && k <= 8 && row->len[4] == 1 && row->field[4][0] == '0';
    if (ok && needed && !still && row->len[k] == 0) {
      snprintf(err, errlen, "a row with status ok has no %s", col_name(k, ncol));
      return LH_ERR_PARSE;
    }
    if (failed && row->len[k] != 0) {
      snprintf(err, errlen, "a failed row (status %.*s) has a %s", (int)row->len[C_STATUS],
               row->field[C_STATUS], col_name(k, ncol));
      return LH_ERR_PARSE;
    }
  }
  if (row->gait[3] == 0 && row->len[C_RADIUS] != 0) {
    snprintf(err, errlen, "a row with turn = 0 has a radius");
    return LH_ERR_PARSE;
  }
  return LH_OK;
}
