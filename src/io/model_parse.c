/* SPDX-License-Identifier: MIT */
/* The model file reader's helpers: where a key path is in the source text (cJSON keeps no
 * positions, so the line of a key is found by walking the text along the key path, which is
 * known to be valid JSON by then), messages "FILE:LINE: KEY: rule", unknown keys with a
 * suggestion, and typed values: per item (one number for all or an array of one per item),
 * 3-vectors and axes. */
#include "model_parse.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int jp_is_ws(char ch) {
  return (unsigned char)ch <= 32;
} /* as cJSON skips whitespace */

size_t jp_skip_ws(const char* t, size_t n, size_t p) {
  while (p < n && jp_is_ws(t[p])) p++;
  return p;
}

size_t jp_skip_string(const char* t, size_t n, size_t p) { /* t[p] == '"' */
  p++;
  while (p < n && t[p] != '"') p += t[p] == '\\' ? 2 : 1;
  return p < n ? p + 1 : n;
}

size_t jp_skip_value(const char* t, size_t n, size_t p) {
  if (p >= n) return n;
  if (t[p] == '"') return jp_skip_string(t, n, p);
  if (t[p] == '{' || t[p] == '[') {
    long depth = 0;
    while (p < n) {
      char ch = t[p];
      if (ch == '"') {
        p = jp_skip_string(t, n, p);
        continue;
      }
      if (ch == '{' || ch == '[') depth++;
      if ((ch == '}' || ch == ']') && --depth == 0) return p + 1;
      p++;
    }
    return n;
  }
  while (p < n && t[p] != ',' && t[p] != '}' && t[p] != ']' && !jp_is_ws(t[p])) p++;
  return p;
}

size_t jp_start_of(const char* t, size_t n) {
  size_t p = 0;
  if (n >= 3 && !memcmp(t, "\xEF\xBB\xBF", 3)) p = 3; /* UTF-8 byte order mark (cJSON skips it) */
  return jp_skip_ws(t, n, p);
}

/* Offset of the last step of path (a key: its opening quote; an element: its first byte), or
 * (size_t)-1 when it cannot be found. */
size_t jp_locate(const char* t, size_t n, const Step* path, int depth) {
  size_t p = jp_start_of(t, n);
  for (int s = 0; s < depth; s++) {
    const Step* st = &path[s];
    if (p >= n) return (size_t)-1;
    if (st->key) {
      if (t[p] != '{') return (size_t)-1;
      p++;
      int seen = 0;
      size_t klen = strlen(st->key);
      for (;;) {
        p = jp_skip_ws(t, n, p);
        if (p >= n || t[p] != '"') return (size_t)-1;
        size_t ks = p, ke = jp_skip_string(t, n, p);
        int match = ke - ks == klen + 2 && !memcmp(t + ks + 1, st->key, klen);
        p = jp_skip_ws(t, n, ke);
        if (p >= n || t[p] != ':') return (size_t)-1;
        p = jp_skip_ws(t, n, p + 1);
        if (match && seen++ == st->index) {
          if (s == depth - 1) return ks;
          break;
        }
        p = jp_skip_ws(t, n, jp_skip_value(t, n, p));
        if (p >= n || t[p] != ',') return (size_t)-1;
        p++;
      }
    } else {
      if (t[p] != '[') return (size_t)-1;
      p++;
      for (int i = 0;; i++) {
        p = jp_skip_ws(t, n, p);
        if (p >= n || t[p] == ']') return (size_t)-1;
        if (i == st->index) {
          if (s == depth - 1) return p;
          break;
        }
        p = jp_skip_ws(t, n, jp_skip_value(t, n, p));
        if (p >= n || t[p] != ',') return (size_t)-1;
        p++;
      }
    }
  }
  return p;
}

long jp_line_of(const char* t, size_t n, size_t off) {
  long line = 1;
  for (size_t i = 0; i < off && i < n; i++) line += t[i] == '\n';
  return line;
}

/* printable rendering of a user-supplied key (at most 40 bytes) */
void jp_show_key(char* out, size_t outlen, const char* key) {
  size_t k = 0, i = 0;
  for (; key[i] && k + 4 < outlen && i < 40; i++) {
    unsigned char ch = (unsigned char)key[i];
    out[k++] = ch >= 32 && ch < 127 ? (char)ch : '?';
  }
  if (key[i] && k + 4 < outlen) out[k++] = '.', out[k++] = '.', out[k++] = '.';
  out[k] = 0;
}

void jp_path_str(char* out, size_t outlen, const Step* path, int depth) {
  size_t k = 0;
  out[0] = 0;
  for (int s = 0; s < depth && k < outlen; s++) {
    int w;
    if (path[s].key) {
      char shown[64];
      jp_show_key(shown, sizeof(shown), path[s].key);
      w = snprintf(out + k, outlen - k, "%s%s", s ? "." : "", shown);
    } else {
      w = snprintf(out + k, outlen - k, "[%d]", path[s].index);
    }
    if (w < 0) break;
    k += (size_t)w;
  }
}

/* "FILE:LINE: PATH: message" for the current path (the line of its nearest locatable prefix) */
int jp_vfail_at(Ctx* c, int code, const Step* path, int depth, const char* fmt, va_list ap) {
  if (!c->err || !c->errlen) return code;
  long line = 0;
  for (int d = depth; d >= 0 && !line; d--) {
    size_t off = jp_locate(c->text, c->len, path, d);
    if (off != (size_t)-1) line = jp_line_of(c->text, c->len, off);
  }
  char ps[256], msg[LH_ERRLEN];
  jp_path_str(ps, sizeof(ps), path, depth);
  vsnprintf(msg, sizeof(msg), fmt, ap);
  snprintf(c->err, c->errlen, "%s:%ld: %s%s%s", c->file, line ? line : 1, ps, depth ? ": " : "",
           msg);
  return code;
}

int jp_fail(Ctx* c, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  jp_vfail_at(c, LH_ERR_MODEL, c->path, c->depth, fmt, ap);
  va_end(ap);
  return LH_ERR_MODEL;
}

/* the same with one more step below the current path */
int jp_fail_key(Ctx* c, const char* key, int occ, const char* fmt, ...) {
  Step p[MAXDEPTH + 1];
  memcpy(p, c->path, sizeof(Step) * (size_t)c->depth);
  p[c->depth].key = key;
  p[c->depth].index = occ;
  va_list ap;
  va_start(ap, fmt);
  jp_vfail_at(c, LH_ERR_MODEL, p, c->depth + 1, fmt, ap);
  va_end(ap);
  return LH_ERR_MODEL;
}

int jp_fail_elem(Ctx* c, const char* key, int idx, const char* fmt, ...) {
  Step p[MAXDEPTH + 2];
  memcpy(p, c->path, sizeof(Step) * (size_t)c->depth);
  p[c->depth].key = key;
  p[c->depth].index = 0;
  p[c->depth + 1].key = NULL;
  p[c->depth + 1].index = idx;
  va_list ap;
  va_start(ap, fmt);
  jp_vfail_at(c, LH_ERR_MODEL, p, c->depth + 2, fmt, ap);
  va_end(ap);
  return LH_ERR_MODEL;
}

void jp_push(Ctx* c, const char* key) {
  if (c->depth < MAXDEPTH) {
    c->path[c->depth].key = key;
    c->path[c->depth].index = 0;
  }
  c->depth++;
}
void jp_pop(Ctx* c) {
  c->depth--;
}

const char* jp_type_name(const cJSON* v) {
  if (cJSON_IsNumber(v)) return "a number";
  if (cJSON_IsString(v)) return "a string";
  if (cJSON_IsArray(v)) return "an array";
  if (cJSON_IsObject(v)) return "an object";
  if (cJSON_IsBool(v)) return "a boolean";
  if (cJSON_IsNull(v)) return "null";
  return "an invalid value";
}

/* ---- schema walking ------------------------------------------------------------------------ */

size_t jp_edit_distance(const char* a, const char* b) {
  size_t la = strlen(a), lb = strlen(b);
  if (la > 63) la = 63;
  if (lb > 63) lb = 63;
  size_t row[64];
  for (size_t j = 0; j <= lb; j++) row[j] = j;
  for (size_t i = 1; i <= la; i++) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= lb; j++) {
      size_t up = row[j];
      size_t ca = (unsigned char)a[i - 1], cb = (unsigned char)b[j - 1];
      if (ca >= 'A' && ca <= 'Z') ca += 32;
      if (cb >= 'A' && cb <= 'Z') cb += 32;
      size_t best = diag + (ca != cb);
      if (up + 1 < best) best = up + 1;
      if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
      row[j] = best;
      diag = up;
    }
  }
  return row[lb];
}

/* Reject members not in allowed (NULL-terminated), with a suggestion, and members given twice. */
int jp_check_keys(Ctx* c, const cJSON* obj, const char* const* allowed) {
  for (const cJSON* it = obj->child; it; it = it->next) {
    const char* k = it->string ? it->string : "";
    int known = 0;
    for (const char* const* a = allowed; *a; a++) known |= !strcmp(*a, k);
    if (!known) {
      const char* best = NULL;
      size_t bd = (size_t)-1;
      for (const char* const* a = allowed; *a; a++) {
        size_t d = jp_edit_distance(k, *a);
        if (d < bd) bd = d, best = *a;
      }
      size_t kl = strlen(k);
      char list[300];
      size_t w = 0;
      list[0] = 0;
      for (const char* const* a = allowed; *a && w < sizeof(list); a++) {
        int r = snprintf(list + w, sizeof(list) - w, "%s%s", a == allowed ? "" : ", ", *a);
        if (r < 0) break;
        w += (size_t)r;
      }
      if (best && bd <= (kl > 6 ? kl / 3 : 2))
        return jp_fail_key(c, k, 0, "unknown key (did you mean '%s'?)", best);
      return jp_fail_key(c, k, 0, "unknown key (allowed here: %s)", list);
    }
    int occ = 0;
    for (const cJSON* b = obj->child; b != it; b = b->next)
      if (b->string && !strcmp(b->string, k)) occ++;
    if (occ) return jp_fail_key(c, k, occ, "key given twice");
  }
  return LH_OK;
}

const cJSON* jp_member(const cJSON* obj, const char* key) {
  for (const cJSON* it = obj ? obj->child : NULL; it; it = it->next)
    if (it->string && !strcmp(it->string, key)) return it;
  return NULL;
}

/* remember that the current group gives key, and how */
void jp_note_given(Ctx* c, const char* key, int given) {
  const int n = (int)(sizeof(c->given) / sizeof(c->given[0]));
  if (c->ngiven >= n) return;
  c->given[c->ngiven].group = c->depth > 0 && c->depth <= MAXDEPTH ? c->path[0].key : NULL;
  c->given[c->ngiven].key = key;
  c->given[c->ngiven].given = given;
  c->ngiven++;
}

int jp_how_given(const Ctx* c, const char* group, const char* key) {
  for (int i = 0; i < c->ngiven; i++)
    if (!strcmp(c->given[i].key, key) &&
        (group ? c->given[i].group && !strcmp(c->given[i].group, group) : !c->given[i].group))
      return c->given[i].given;
  return GIVEN_NONE;
}

/* One value per item of the row's group: a number for all, or an array of exactly one per item,
 * into the model's values; the row's bit set when given. */
int jp_get_per(Ctx* c, const cJSON* obj, lhModel* m, int row, int required, const char* items) {
  const lhKeyRow* k = &lh_key_table[row];
  const char* key = k->key;
  const int n = lh_key_items(m, k->on);
  const cJSON* v = jp_member(obj, key);
  if (!v) {
    if (required && n > 0) return jp_fail_key(c, key, 0, "required key missing");
    return LH_OK;
  }
  if (n == 0) return jp_fail_key(c, key, 0, "this model has no %s", items);
  if (k->on == ON_XYZ && !cJSON_IsArray(v)) /* environment.current: [u_x, u_y, u_z] */
    return jp_fail_key(c, key, 0, "expected an array of 3 numbers (one per %s), got %s", items,
                       jp_type_name(v));
  if (cJSON_IsNumber(v)) {
    for (int j = lh_key_next(m, k->on, -1); j >= 0; j = lh_key_next(m, k->on, j))
      *lh_key_slot(m, row, j) = v->valuedouble;
    jp_note_given(c, key, GIVEN_SCALAR);
    lh_given_set(m->given, row);
    return LH_OK;
  }
  if (!cJSON_IsArray(v))
    return jp_fail_key(c, key, 0,
                       "expected a number or an array of %d numbers (one per %s), got %s", n, items,
                       jp_type_name(v));
  int len = 0;
  for (const cJSON* e = v->child; e; e = e->next) len++;
  if (len != n)
    return jp_fail_key(c, key, 0, "array of %d numbers, expected %d (one per %s)", len, n, items);
  int i = 0, j = lh_key_next(m, k->on, -1);
  for (const cJSON* e = v->child; e; e = e->next, i++, j = lh_key_next(m, k->on, j)) {
    if (!cJSON_IsNumber(e))
      return jp_fail_elem(c, key, i, "expected a number, got %s", jp_type_name(e));
    *lh_key_slot(m, row, j) = e->valuedouble;
  }
  jp_note_given(c, key, GIVEN_ARRAY);
  lh_given_set(m->given, row);
  return LH_OK;
}

int jp_get_num(Ctx* c, const cJSON* obj, const char* key, int required, double def, double* out,
               int* given) {
  const cJSON* v = jp_member(obj, key);
  if (given) *given = v != NULL;
  if (!v) {
    if (required) return jp_fail_key(c, key, 0, "required key missing");
    *out = def;
    return LH_OK;
  }
  if (!cJSON_IsNumber(v))
    return jp_fail_key(c, key, 0, "expected a number, got %s", jp_type_name(v));
  *out = v->valuedouble;
  jp_note_given(c, key, GIVEN_SCALAR);
  return LH_OK;
}

/* an integer of the file (its range is lh_model_validate's, or the header's) */
int jp_get_int(Ctx* c, const cJSON* obj, const char* key, int required, int def, int* out) {
  double x;
  int st = jp_get_num(c, obj, key, required, def, &x, NULL);
  if (st) return st;
  if (!isfinite(x)) return jp_fail_key(c, key, 0, "not a finite number");
  if (x != floor(x)) return jp_fail_key(c, key, 0, "%.17g is not an integer", x);
  if (fabs(x) > 1e9) return jp_fail_key(c, key, 0, "%.17g is too large for an integer here", x);
  *out = (int)x;
  return LH_OK;
}

/* an object member (NULL when absent) */
int jp_get_obj(Ctx* c, const cJSON* root, const char* key, int required, const cJSON** out) {
  const cJSON* v = jp_member(root, key);
  *out = NULL;
  if (!v) return required ? jp_fail_key(c, key, 0, "required key missing") : LH_OK;
  if (!cJSON_IsObject(v))
    return jp_fail_key(c, key, 0, "expected an object, got %s", jp_type_name(v));
  *out = v;
  return LH_OK;
}

/* A 3-vector: an array of 3 numbers. */
int jp_get_vec3(Ctx* c, const cJSON* v, const char* key, int idx, double out[3]) {
  int len = 0;
  for (const cJSON* e = v->child; e; e = e->next) len++;
  if (!cJSON_IsArray(v) || len != 3) {
    if (idx < 0)
      return jp_fail_key(c, key, 0, "expected an array of 3 numbers [x, y, z], got %s",
                         cJSON_IsArray(v) ? "an array of another length" : jp_type_name(v));
    return jp_fail_elem(c, key, idx, "expected an array of 3 numbers [x, y, z], got %s",
                        cJSON_IsArray(v) ? "an array of another length" : jp_type_name(v));
  }
  int i = 0;
  for (const cJSON* e = v->child; e; e = e->next, i++) {
    if (!cJSON_IsNumber(e))
      return idx < 0 ? jp_fail_elem(c, key, i, "expected a number, got %s", jp_type_name(e))
                     : jp_fail_elem(c, key, idx, "element %d: expected a number, got %s", i,
                                    jp_type_name(e));
    out[i] = e->valuedouble;
  }
  return LH_OK;
}

/* Is v an array of exactly 3 numbers (one vector for all items)? */
int jp_is_vec3(const cJSON* v) {
  int len = 0, num = 1;
  if (!cJSON_IsArray(v)) return 0;
  for (const cJSON* e = v->child; e; e = e->next) len++, num &= cJSON_IsNumber(e) != 0;
  return len == 3 && num;
}

/* One 3-vector per item of n: [x, y, z] for all, or an array of n of them. *given: 0 or 1. */
int jp_get_vec3_per(Ctx* c, const cJSON* obj, const char* key, int n, const char* items,
                    double (*out)[3], int* given) {
  const cJSON* v = jp_member(obj, key);
  *given = 0;
  if (!v) return LH_OK;
  if (n == 0) return jp_fail_key(c, key, 0, "this model has no %s", items);
  *given = 1;
  jp_note_given(c, key, GIVEN_ARRAY);
  if (jp_is_vec3(v) && n != 3) {
    for (int i = 0; i < n; i++)
      if (jp_get_vec3(c, v, key, -1, out[i])) return LH_ERR_MODEL;
    return LH_OK;
  }
  if (!cJSON_IsArray(v))
    return jp_fail_key(c, key, 0,
                       "expected [x, y, z] or an array of %d of them (one per %s), got %s", n,
                       items, jp_type_name(v));
  int len = 0;
  for (const cJSON* e = v->child; e; e = e->next) len++;
  if (len != n && !(len == 3 && jp_is_vec3(v)))
    return jp_fail_key(c, key, 0, "array of %d entries, expected %d (one [x, y, z] per %s)", len, n,
                       items);
  if (len == 3 && jp_is_vec3(v)) { /* n == 3: three numbers are one vector for all */
    for (int i = 0; i < n; i++)
      if (jp_get_vec3(c, v, key, -1, out[i])) return LH_ERR_MODEL;
    return LH_OK;
  }
  int i = 0;
  for (const cJSON* e = v->child; e; e = e->next, i++)
    if (jp_get_vec3(c, e, key, i, out[i])) return LH_ERR_MODEL;
  return LH_OK;
}

/* A joint axis: "yaw" (z), "pitch" (y), "roll" (x) or [x, y, z]. */
int jp_axis_of(Ctx* c, const cJSON* e, const char* key, int idx, double out[3]) {
  if (cJSON_IsString(e)) {
    static const char* names[3] = {"roll", "pitch", "yaw"};
    for (int k = 0; k < 3; k++)
      if (!strcmp(e->valuestring, names[k])) {
        out[0] = out[1] = out[2] = 0;
        out[k] = 1;
        return LH_OK;
      }
    return idx < 0
               ? jp_fail_key(c, key, 0, "unknown axis (allowed: yaw, pitch, roll, [x, y, z])")
               : jp_fail_elem(c, key, idx, "unknown axis (allowed: yaw, pitch, roll, [x, y, z])");
  }
  if (cJSON_IsArray(e)) return jp_get_vec3(c, e, key, idx, out);
  return idx < 0
             ? jp_fail_key(c, key, 0, "expected \"yaw\", \"pitch\", \"roll\" or [x, y, z], got %s",
                           jp_type_name(e))
             : jp_fail_elem(c, key, idx,
                            "expected \"yaw\", \"pitch\", \"roll\" or [x, y, z], got %s",
                            jp_type_name(e));
}

/* "axis" of n items: one axis for all, or an array of n axes. */
int jp_get_axes(Ctx* c, const cJSON* obj, int n, const char* items, double (*out)[3], int* given) {
  const cJSON* v = jp_member(obj, "axis");
  *given = 0;
  if (!v) return LH_OK;
  *given = 1;
  jp_note_given(c, "axis", cJSON_IsString(v) || jp_is_vec3(v) ? GIVEN_SCALAR : GIVEN_ARRAY);
  if (cJSON_IsString(v) || jp_is_vec3(v)) {
    if (!(n == 3 && jp_is_vec3(v))) {
      for (int i = 0; i < n; i++)
        if (jp_axis_of(c, v, "axis", -1, out[i])) return LH_ERR_MODEL;
      return LH_OK;
    }
  }
  if (!cJSON_IsArray(v))
    return jp_fail_key(c, "axis", 0, "expected an axis or an array of %d axes (one per %s), got %s",
                       n, items, jp_type_name(v));
  int len = 0;
  for (const cJSON* e = v->child; e; e = e->next) len++;
  if (n == 3 && jp_is_vec3(v)) { /* three numbers: one vector for all */
    for (int i = 0; i < n; i++)
      if (jp_axis_of(c, v, "axis", -1, out[i])) return LH_ERR_MODEL;
    return LH_OK;
  }
  if (len != n)
    return jp_fail_key(c, "axis", 0, "array of %d axes, expected %d (one per %s)", len, n, items);
  int i = 0;
  for (const cJSON* e = v->child; e; e = e->next, i++)
    if (jp_axis_of(c, e, "axis", i, out[i])) return LH_ERR_MODEL;
  return LH_OK;
}

/* control characters (C0, DEL, C1) and invalid UTF-8 (overlong forms, surrogates, > U+10FFFF)
 * are refused; returns the offset of the first bad byte or n, and says which rule */
size_t jp_bad_text(const unsigned char* s, size_t n, int* is_control) {
  for (size_t i = 0; i < n;) {
    unsigned char b = s[i];
    *is_control = 1;
    if (b < 32 || b == 127) return i;
    if (b < 128) {
      i++;
      continue;
    }
    *is_control = 0;
    size_t len = b >= 0xC2 && b <= 0xDF   ? 2
                 : b >= 0xE0 && b <= 0xEF ? 3
                 : b >= 0xF0 && b <= 0xF4 ? 4
                                          : 0;
    if (!len || i + len > n) return i;
    unsigned char lo = 0x80, hi = 0xBF; /* the allowed range of the second byte */
    if (b == 0xE0) lo = 0xA0;
    if (b == 0xED) hi = 0x9F;
    if (b == 0xF0) lo = 0x90;
    if (b == 0xF4) hi = 0x8F;
    if (s[i + 1] < lo || s[i + 1] > hi) return i;
    for (size_t k = 2; k < len; k++)
      if (s[i + k] < 0x80 || s[i + k] > 0xBF) return i;
    if (b == 0xC2 && s[i + 1] <= 0x9F) { /* U+0080..U+009F: C1 control characters */
      *is_control = 1;
      return i;
    }
    i += len;
  }
  return n;
}

void jp_set_file(Ctx* c, const char* filename) {
  const char* f = filename ? filename : "<model>";
  size_t n = strlen(f), cap = sizeof(c->file) - 1;
  if (n <= cap) {
    memcpy(c->file, f, n + 1);
  } else {
    memcpy(c->file, "...", 3);
    memcpy(c->file + 3, f + n - (cap - 3), cap - 3 + 1);
  }
}

int jp_plain_fail(Ctx* c, int code, long line, const char* fmt, ...) {
  if (c->err && c->errlen) {
    char msg[LH_ERRLEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof(msg), fmt, ap);
    va_end(ap);
    if (line > 0)
      snprintf(c->err, c->errlen, "%s:%ld: %s", c->file, line, msg);
    else
      snprintf(c->err, c->errlen, "%s: %s", c->file, msg);
  }
  return code;
}