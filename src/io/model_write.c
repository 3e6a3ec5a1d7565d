/* SPDX-License-Identifier: MIT */
/* Writing model files (docs/model-format.md, Writing): the keys of the key table (model_keys.c),
 * in its order, that the model's spec gives or whose values differ from their default rule
 * (lh_spec_effective); a derived value (a joint offset at the end of the previous body, a uniform
 * segment's first moment, ...) is left to its rule, so that reading the file back derives it
 * again. Every number is printed with the shortest of %.15g, %.16g, %.17g that reads back to the
 * same double (so never less exact than %.17g): loading the output gives a bitwise-identical
 * model. The amplitude is written in degrees when some decimal in degrees converts back to the
 * exact radian value, else as amplitude_rad. */
#include "lighthill/io.h"
#include "model_keys.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define IO_FORMAT "lighthill-model"
#define IO_VERSION 1

typedef struct Buf {
  char* p;
  size_t n, cap;
  int oom;
} Buf;

static void put(Buf* b, const char* fmt, ...) {
  if (b->oom) return;
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(b->p + b->n, b->cap - b->n, fmt, ap);
    va_end(ap);
    if (w < 0) {
      b->oom = 1;
      return;
    }
    if ((size_t)w < b->cap - b->n) {
      b->n += (size_t)w;
      return;
    }
    size_t nc = b->cap * 2 + (size_t)w;
    char* np = realloc(b->p, nc);
    if (!np) {
      b->oom = 1;
      return;
    }
    b->p = np;
    b->cap = nc;
  }
}

static int same(double a, double b) {
  return !memcmp(&a, &b, sizeof(double));
}

static void put_num(Buf* b, double x) {
  char s[40];
  lh_fmt_num(s, sizeof(s), x);
  put(b, "%s", s);
}

static void put_string(Buf* b, const char* s, size_t maxlen) {
  put(b, "\"");
  for (size_t i = 0; i < maxlen && s[i]; i++) {
    unsigned char ch = (unsigned char)s[i];
    if (ch == '"' || ch == '\\')
      put(b, "\\%c", ch);
    else if (ch < 32)
      put(b, "\\u%04x", ch);
    else
      put(b, "%c", ch);
  }
  put(b, "\"");
}

/* amplitude in degrees when some decimal in degrees converts back to amp exactly */
static int amp_in_degrees(double amp, char* out, size_t outlen) {
  double d0 = amp * 180.0 / M_PI;
  if (!isfinite(d0)) return 0;
  for (int p = 15; p <= 17; p++) { /* round decimals first: 25 rather than 25.000000000000004 */
    char s[40];
    snprintf(s, sizeof(s), "%.*g", p, d0);
    double d = strtod(s, NULL);
    if (same(d * M_PI / 180.0, amp)) {
      lh_fmt_num(out, outlen, d);
      return 1;
    }
  }
  double up = d0, dn = d0;
  for (int k = 0; k < 16; k++) {
    up = nextafter(up, INFINITY);
    dn = nextafter(dn, -INFINITY);
    if (same(up * M_PI / 180.0, amp)) return lh_fmt_num(out, outlen, up), 1;
    if (same(dn * M_PI / 180.0, amp)) return lh_fmt_num(out, outlen, dn), 1;
  }
  return 0;
}

/* the row's per-item values: one number when all items agree bitwise, else an array */
static void put_items(Buf* b, lhModel* m, int row) {
  const lhKeyRow* k = &lh_key_table[row];
  int all = 1;
  const double v0 = *lh_key_slot(m, row, lh_key_next(m, k->on, -1));
  for (int j = lh_key_next(m, k->on, -1); j >= 0; j = lh_key_next(m, k->on, j))
    all &= same(*lh_key_slot(m, row, j), v0);
  if (all && k->on != ON_XYZ) {
    put_num(b, v0);
    return;
  }
  put(b, "[");
  for (int j = lh_key_next(m, k->on, -1), i = 0; j >= 0; j = lh_key_next(m, k->on, j), i++) {
    if (i) put(b, ", ");
    put_num(b, *lh_key_slot(m, row, j));
  }
  put(b, "]");
}

static const char* const term_names[3] = {"reactive", "caudal", "resistive"};
static const char* const kind_names[3] = {"sea", "motor", "passive"};

/* "key": value of the row (the key written, which for the amplitude may be amplitude_rad) */
static void put_row(Buf* b, lhModel* m, int row) {
  const lhKeyRow* k = &lh_key_table[row];
  char s[40];
  if (k->type == KT_DEG && !strcmp(k->key, "amplitude_deg")) {
    if (amp_in_degrees(m->gait.amp, s, sizeof(s))) {
      put(b, "\"amplitude_deg\": %s", s);
    } else {
      put(b, "\"amplitude_rad\": ");
      put_num(b, m->gait.amp);
    }
    return;
  }
  put(b, "\"%s\": ", k->key);
  switch (k->type) {
  case KT_NUMBER:
    if (k->on == ON_NONE)
      put_num(b, *lh_key_slot(m, row, 0));
    else
      put_items(b, m, row);
    return;
  case KT_DEG: { /* the 3-D gait's angles */
    const double v = *lh_key_slot(m, row, 0);
    if (amp_in_degrees(v, s, sizeof(s)))
      put(b, "%s", s);
    else
      put_num(b, v * 180.0 / M_PI);
    return;
  }
  case KT_INT:
    put(b, "%d", m->ngauss);
    return;
  case KT_BOOL:
    put(b, "%s", m->saturate ? "true" : "false");
    return;
  case KT_STRING:
    put_string(b, m->name, sizeof(m->name));
    return;
  case KT_CHOICE:
    if (!strcmp(k->key, "quadrature"))
      put(b, "\"%s\"", m->quadrature == LH_QUAD_EXACT ? "exact" : "gauss");
    else if (!strcmp(k->key, "start"))
      put(b, "\"%s\"", m->start_ground ? "ground" : "water");
    else
      put(b, "\"%s\"", m->gait.cpg ? "cpg" : "law");
    return;
  case KT_TERMS:
    put(b, "[");
    for (int q = 0, first = 1; q < 3; q++)
      if (m->hydro & (1 << q)) { /* LH_HYDRO_REACTIVE, _CAUDAL, _RESISTIVE */
        put(b, "%s\"%s\"", first ? "" : ", ", term_names[q]);
        first = 0;
      }
    put(b, "]");
    return;
  case KT_VEC3: /* segment.centre_of_buoyancy: each segment's (the centre of mass without one) */
  case KT_AXIS: /* joint.axis: each joint's */
    put(b, "[");
    for (int j = lh_key_next(m, k->on, -1), i = 0; j >= 0; j = lh_key_next(m, k->on, j), i++) {
      put(b, "%s[", i ? ", " : "");
      for (int c = 0; c < 3; c++) {
        double v = m->jnt_axis[j][c];
        if (k->type == KT_VEC3)
          v = m->body_buoy[j]                 ? m->body_cob[j][c]
              : c == 0 && m->body_mass[j] > 0 ? m->body_ms[j] / m->body_mass[j]
                                              : 0;
        if (c) put(b, ", ");
        put_num(b, v);
      }
      put(b, "]");
    }
    put(b, "]");
    return;
  default:
    return;
  }
}

/* Is the row written? Its bit in the effective spec, an item to write it for, and not a key
 * written by another row (modules.axis as joint.axis, amplitude_rad by amplitude_deg) or not at
 * all (comment) or by the header. */
static int written(const lhModel* m, const unsigned char* eff, int row) {
  const lhKeyRow* k = &lh_key_table[row];
  if (k->alias >= 0 || k->rule == R_IGNORED || k->type == KT_HEADER || k->on == ON_MODULE) return 0;
  if (k->on != ON_NONE && lh_key_items(m, k->on) == 0) return 0;
  return lh_given_get(eff, row);
}

char* lh_model_to_json(const lhModel* m0) {
  if (!m0 || m0->nmod < 1 || m0->njnt < 1 || m0->nbody != m0->njnt + 1) return NULL;
  lhModel* m = (lhModel*)m0; /* lh_key_slot's pointers are only read here */
  unsigned char eff[16];
  lh_spec_effective(m, eff);
  Buf b = {malloc(4096), 0, 4096, 0};
  if (!b.p) return NULL;
  put(&b, "{\n  \"format\": \"" IO_FORMAT "\",\n  \"version\": %d", IO_VERSION);
  const char* open = NULL; /* the group being written */
  int numerics = 0;        /* the last key written was gauss_points or quadrature */
  for (int r = 0; r < lh_key_count; r++) {
    const lhKeyRow* k = &lh_key_table[r];
    if (k->group && !strcmp(k->group, "modules")) {
      if (strcmp(k->key, "count")) continue;
      put(&b, ",\n  \"modules\": {\"count\": %d, \"kind\": ", m->nmod);
      int mixed = 0;
      for (int i = 1; i < m->nmod; i++) mixed |= m->mod_kind[i] != m->mod_kind[0];
      for (int i = 0; i < (mixed ? m->nmod : 1); i++) {
        int kd = m->mod_kind[i];
        put(&b, "%s\"%s\"", i ? ", " : mixed ? "[" : "", kd >= 0 && kd < 3 ? kind_names[kd] : "?");
      }
      put(&b, "%s}", mixed ? "]" : "");
      numerics = 0;
      continue;
    }
    if (!written(m, eff, r)) continue;
    if (open && (!k->group || strcmp(open, k->group))) {
      put(&b, "\n  }");
      open = NULL;
    }
    if (k->group && !open) {
      put(&b, ",\n  \"%s\": {\n    ", k->group);
      open = k->group;
    } else {
      put(&b, open ? ",\n    " : numerics ? ", " : ",\n  ");
    }
    put_row(&b, m, r);
    numerics = !k->group && (k->type == KT_INT || k->type == KT_CHOICE); /* on one line */
  }
  put(&b, open ? "\n  }\n}\n" : "\n}\n");
  if (b.oom) {
    free(b.p);
    return NULL;
  }
  return b.p;
}
