/* SPDX-License-Identifier: MIT */
/* lh_model_set_values: numeric values of a model's file set by key, on a copy of the model's spec
 * that is compiled again (docs/api.md, Spec and compiled model). A key set joins the spec (its bit
 * of lhModel.given); a key the spec leaves to its default rule is derived again from the new
 * values (the joints behind a segment whose length is set move with it unless their offsets were
 * given): the same model, bit for bit, as loading the model file edited by hand. */
#include "lighthill/io.h"
#include "model_keys.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void msgf(char* err, size_t errlen, const char* fmt, ...) {
  if (!err || !errlen) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, errlen, fmt, ap);
  va_end(ap);
}

static int same(double a, double b) {
  return !memcmp(&a, &b, sizeof(double));
}

/* A fault of lh_model_validate on the edited model, named by the file's key of its field and
 * item: "segment.mass[3]: ..." (the key without an index when its items all agree, as the writer
 * writes them once for all). */
static void name_fault(const lhModel* m, const lhModelFault* f, char* err, size_t errlen) {
  int on = ON_NONE, item = -1, jitem = -1;
  if (f->body >= 0 && f->body < m->nbody) {
    item = lh_key_item_of_body(m, f->body, &on);
  } else if (f->joint >= 1 && f->joint <= m->njnt) {
    item = lh_key_item_of_joint(m, f->joint, &on);
    jitem = f->joint - 1;
  }
  for (int r = 0; r < lh_key_count; r++) {
    const lhKeyRow* k = &lh_key_table[r];
    if (!k->field || k->alias >= 0 || strcmp(k->field, f->field)) continue;
    int idx = item;
    if (k->on == ON_JOINT && jitem >= 0)
      idx = jitem;
    else if (k->on != on && k->on != ON_XYZ)
      continue;
    char key[96];
    snprintf(key, sizeof(key), "%s%s%s", k->group ? k->group : "", k->group ? "." : "", k->key);
    int all = 1;
    if (k->on != ON_NONE && k->on != ON_XYZ && (k->type == KT_NUMBER || k->type == KT_DEG)) {
      lhModel* mm = (lhModel*)m; /* read only */
      const double v0 = *lh_key_slot(mm, r, lh_key_next(m, k->on, -1));
      for (int j = lh_key_next(m, k->on, -1); j >= 0; j = lh_key_next(m, k->on, j))
        all &= same(*lh_key_slot(mm, r, j), v0);
    }
    if (k->on != ON_NONE && !all)
      msgf(err, errlen, "%s[%d]: %s", key, idx, f->rule);
    else
      msgf(err, errlen, "%s: %s", key, f->rule);
    return;
  }
  msgf(err, errlen, "%s", f->msg);
}

int lh_model_set_values(const lhModel* in, int n, const char* const* keys, const double* values,
                        lhModel* out, char* err, size_t errlen) {
  if (err && errlen) err[0] = 0;
  if (!in || !out || n < 0 || (n > 0 && (!keys || !values))) {
    msgf(err, errlen, "lh_model_set_values: bad arguments");
    return LH_ERR_ARG;
  }
  for (int k = 0; k < n; k++)
    if (!keys[k] || !isfinite(values[k])) {
      msgf(err, errlen, "model key '%s': the value must be a finite number",
           keys[k] ? keys[k] : "(null)");
      return LH_ERR_ARG;
    }
  lhModel* t = lh_model_copy(in); /* the copy edited; in (and out) untouched on failure */
  if (!t) {
    msgf(err, errlen, "out of memory");
    return LH_ERR_NOMEM;
  }
  /* the spec: what was given, and what differs from its rule (a model built or edited in code) */
  lh_spec_effective(in, t->given);
  for (int k = 0; k < n; k++) {
    const char* key = keys[k];
    if (!strncmp(key, "gait.", 5) || !strncmp(key, "modules.", 8)) {
      msgf(err, errlen, "model key '%s': the gait and the module layout are not model values%s",
           key, !strncmp(key, "gait.", 5) ? " (use the gait's own variables)" : "");
      lh_model_free(t);
      return LH_ERR_ARG;
    }
    int row;
    long index;
    int st = lh_key_parse(t, key, &row, &index, err, errlen);
    if (st) {
      lh_model_free(t);
      return st;
    }
    const lhKeyRow* r = &lh_key_table[row];
    /* a volume left to its rule where no segment has buoyancy is 0 in the model: as a value of
     * the file, each segment's neutral volume (the others keep it) */
    if (!lh_given_get(t->given, row) && r->rule == R_NEUTRAL)
      for (int j = lh_key_next(t, r->on, -1); j >= 0; j = lh_key_next(t, r->on, j))
        *lh_key_slot(t, row, j) = lh_key_default(t, row, j);
    const double x = r->type == KT_DEG ? values[k] * (M_PI / 180.0) : values[k];
    if (r->on == ON_NONE)
      *lh_key_slot(t, row, 0) = x;
    else
      for (int i = 0, j = lh_key_next(t, r->on, -1); j >= 0; i++, j = lh_key_next(t, r->on, j))
        if (index < 0 || i == index) *lh_key_slot(t, row, j) = x;
    lh_given_set(t->given, row);
  }
  lhModelFault f;
  if (lh_spec_compile(t, &f)) {
    name_fault(t, &f, err, errlen);
    lh_model_free(t);
    return LH_ERR_MODEL;
  }
  if (lh_model_assign(out, t) != LH_OK) { /* out: another layout (untouched) */
    lh_model_free(t);
    msgf(err, errlen, "lh_model_set_values: out has another layout than in (lh_model_copy(in))");
    return LH_ERR_ARG;
  }
  lh_model_free(t);
  return LH_OK;
}
