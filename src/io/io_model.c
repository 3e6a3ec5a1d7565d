/* SPDX-License-Identifier: MIT */
/* Model files: JSON <-> lhModel (docs/model-format.md).
 *
 * Loading goes: size and NUL checks, cJSON parse (syntax errors get a line and column from the
 * parse end), then a walk over a fixed schema that rejects unknown and duplicate keys, wrong
 * types and arrays of the wrong length (the rules about the file itself), then lh_model_new
 * and the fill, then lh_model_validate: the library's one set of model rules (values, ranges,
 * bounds). Its fault names an lhModel field and a body or joint; keymap[] below turns that back
 * into the file's key and item (the inverse of the fill), so that every message is
 * "FILE:LINE: KEY: rule". cJSON keeps no positions, so the line of a key is found by walking the
 * source text along the key path (locate() below; the text is known to be valid JSON by then).
 *
 * Writing prints every number with the shortest of %.15g, %.16g, %.17g that reads back to the
 * same double (so never less exact than %.17g): loading the output gives a bitwise-identical
 * model. The amplitude is written in degrees when some decimal in degrees converts back to the
 * exact radian value, else as amplitude_rad. */
#include "lighthill/io.h"

#include <cjson/cJSON.h>

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define IO_MAXBYTES ((size_t)16 << 20) /* largest model file, bytes */
#define IO_FORMAT "lighthill-model"
#define IO_VERSION 1

/* AmphiBot III's hydrodynamic coefficients (section 5.2.2): defaults of the file format */
#define DEF_RHO 1000.0
#define DEF_CM 0.5
#define DEF_CF 0.006
#define DEF_CD 1.75
#define DEF_GAUSS 6

/* ---- where a key path is in the source text ------------------------------------------------ */

typedef struct Step {
  const char* key; /* object member, or NULL: array element */
  int index;       /* array index, or which occurrence of key (0: the first) */
} Step;

#define MAXDEPTH 6

typedef struct Ctx {
  const char* text; /* the source, NUL-free */
  size_t len;
  char file[160]; /* the file name as shown in messages */
  char* err;
  size_t errlen;
  Step path[MAXDEPTH];
  int depth;
  struct {
    const char* group; /* NULL: top level */
    const char* key;
    int given; /* GIVEN_SCALAR or GIVEN_ARRAY */
  } given[48]; /* the numeric keys the file gives, and how (for messages) */
  int ngiven;
  void** allocs; /* what the load allocated (sized to the model), freed when it ends */
  int nallocs, capallocs;
} Ctx;

/* n zeroed bytes that live until the load ends (ctx_free), or NULL when out of memory */
static void* ctx_alloc(Ctx* c, size_t n) {
  if (c->nallocs == c->capallocs) {
    int cap = c->capallocs ? 2 * c->capallocs : 16;
    void** a = realloc(c->allocs, sizeof(void*) * (size_t)cap);
    if (!a) return NULL;
    c->allocs = a;
    c->capallocs = cap;
  }
  void* p = calloc(1, n ? n : 1);
  if (p) c->allocs[c->nallocs++] = p;
  return p;
}
static void ctx_free(Ctx* c) {
  for (int i = 0; i < c->nallocs; i++) free(c->allocs[i]);
  free(c->allocs);
  c->allocs = NULL;
  c->nallocs = c->capallocs = 0;
}

enum { GIVEN_NONE = 0, GIVEN_SCALAR = 1, GIVEN_ARRAY = 2 };

static int is_ws(char ch) {
  return (unsigned char)ch <= 32;
} /* as cJSON skips whitespace */

static size_t skip_ws(const char* t, size_t n, size_t p) {
  while (p < n && is_ws(t[p])) p++;
  return p;
}

static size_t skip_string(const char* t, size_t n, size_t p) { /* t[p] == '"' */
  p++;
  while (p < n && t[p] != '"') p += t[p] == '\\' ? 2 : 1;
  return p < n ? p + 1 : n;
}

static size_t skip_value(const char* t, size_t n, size_t p) {
  if (p >= n) return n;
  if (t[p] == '"') return skip_string(t, n, p);
  if (t[p] == '{' || t[p] == '[') {
    long depth = 0;
    while (p < n) {
      char ch = t[p];
      if (ch == '"') {
        p = skip_string(t, n, p);
        continue;
      }
      if (ch == '{' || ch == '[') depth++;
      if ((ch == '}' || ch == ']') && --depth == 0) return p + 1;
      p++;
    }
    return n;
  }
  while (p < n && t[p] != ',' && t[p] != '}' && t[p] != ']' && !is_ws(t[p])) p++;
  return p;
}

static size_t start_of(const char* t, size_t n) {
  size_t p = 0;
  if (n >= 3 && !memcmp(t, "\xEF\xBB\xBF", 3)) p = 3; /* UTF-8 byte order mark (cJSON skips it) */
  return skip_ws(t, n, p);
}

/* Offset of the last step of path (a key: its opening quote; an element: its first byte), or
 * (size_t)-1 when it cannot be found. */
static size_t locate(const char* t, size_t n, const Step* path, int depth) {
  size_t p = start_of(t, n);
  for (int s = 0; s < depth; s++) {
    const Step* st = &path[s];
    if (p >= n) return (size_t)-1;
    if (st->key) {
      if (t[p] != '{') return (size_t)-1;
      p++;
      int seen = 0;
      size_t klen = strlen(st->key);
      for (;;) {
        p = skip_ws(t, n, p);
        if (p >= n || t[p] != '"') return (size_t)-1;
        size_t ks = p, ke = skip_string(t, n, p);
        int match = ke - ks == klen + 2 && !memcmp(t + ks + 1, st->key, klen);
        p = skip_ws(t, n, ke);
        if (p >= n || t[p] != ':') return (size_t)-1;
        p = skip_ws(t, n, p + 1);
        if (match && seen++ == st->index) {
          if (s == depth - 1) return ks;
          break;
        }
        p = skip_ws(t, n, skip_value(t, n, p));
        if (p >= n || t[p] != ',') return (size_t)-1;
        p++;
      }
    } else {
      if (t[p] != '[') return (size_t)-1;
      p++;
      for (int i = 0;; i++) {
        p = skip_ws(t, n, p);
        if (p >= n || t[p] == ']') return (size_t)-1;
        if (i == st->index) {
          if (s == depth - 1) return p;
          break;
        }
        p = skip_ws(t, n, skip_value(t, n, p));
        if (p >= n || t[p] != ',') return (size_t)-1;
        p++;
      }
    }
  }
  return p;
}

static long line_of(const char* t, size_t n, size_t off) {
  long line = 1;
  for (size_t i = 0; i < off && i < n; i++) line += t[i] == '\n';
  return line;
}

/* printable rendering of a user-supplied key (at most 40 bytes) */
static void show_key(char* out, size_t outlen, const char* key) {
  size_t k = 0, i = 0;
  for (; key[i] && k + 4 < outlen && i < 40; i++) {
    unsigned char ch = (unsigned char)key[i];
    out[k++] = ch >= 32 && ch < 127 ? (char)ch : '?';
  }
  if (key[i] && k + 4 < outlen) out[k++] = '.', out[k++] = '.', out[k++] = '.';
  out[k] = 0;
}

static void path_str(char* out, size_t outlen, const Step* path, int depth) {
  size_t k = 0;
  out[0] = 0;
  for (int s = 0; s < depth && k < outlen; s++) {
    int w;
    if (path[s].key) {
      char shown[64];
      show_key(shown, sizeof(shown), path[s].key);
      w = snprintf(out + k, outlen - k, "%s%s", s ? "." : "", shown);
    } else {
      w = snprintf(out + k, outlen - k, "[%d]", path[s].index);
    }
    if (w < 0) break;
    k += (size_t)w;
  }
}

/* "FILE:LINE: PATH: message" for the current path (the line of its nearest locatable prefix) */
static int vfail_at(Ctx* c, int code, const Step* path, int depth, const char* fmt, va_list ap) {
  if (!c->err || !c->errlen) return code;
  long line = 0;
  for (int d = depth; d >= 0 && !line; d--) {
    size_t off = locate(c->text, c->len, path, d);
    if (off != (size_t)-1) line = line_of(c->text, c->len, off);
  }
  char ps[256], msg[LH_ERRLEN];
  path_str(ps, sizeof(ps), path, depth);
  vsnprintf(msg, sizeof(msg), fmt, ap);
  snprintf(c->err, c->errlen, "%s:%ld: %s%s%s", c->file, line ? line : 1, ps, depth ? ": " : "",
           msg);
  return code;
}

static int fail(Ctx* c, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vfail_at(c, LH_ERR_MODEL, c->path, c->depth, fmt, ap);
  va_end(ap);
  return LH_ERR_MODEL;
}

/* the same with one more step below the current path */
static int fail_key(Ctx* c, const char* key, int occ, const char* fmt, ...) {
  Step p[MAXDEPTH + 1];
  memcpy(p, c->path, sizeof(Step) * (size_t)c->depth);
  p[c->depth].key = key;
  p[c->depth].index = occ;
  va_list ap;
  va_start(ap, fmt);
  vfail_at(c, LH_ERR_MODEL, p, c->depth + 1, fmt, ap);
  va_end(ap);
  return LH_ERR_MODEL;
}

static int fail_elem(Ctx* c, const char* key, int idx, const char* fmt, ...) {
  Step p[MAXDEPTH + 2];
  memcpy(p, c->path, sizeof(Step) * (size_t)c->depth);
  p[c->depth].key = key;
  p[c->depth].index = 0;
  p[c->depth + 1].key = NULL;
  p[c->depth + 1].index = idx;
  va_list ap;
  va_start(ap, fmt);
  vfail_at(c, LH_ERR_MODEL, p, c->depth + 2, fmt, ap);
  va_end(ap);
  return LH_ERR_MODEL;
}

static void push(Ctx* c, const char* key) {
  if (c->depth < MAXDEPTH) {
    c->path[c->depth].key = key;
    c->path[c->depth].index = 0;
  }
  c->depth++;
}
static void pop(Ctx* c) {
  c->depth--;
}

static const char* type_name(const cJSON* v) {
  if (cJSON_IsNumber(v)) return "a number";
  if (cJSON_IsString(v)) return "a string";
  if (cJSON_IsArray(v)) return "an array";
  if (cJSON_IsObject(v)) return "an object";
  if (cJSON_IsBool(v)) return "a boolean";
  if (cJSON_IsNull(v)) return "null";
  return "an invalid value";
}

/* ---- schema walking ------------------------------------------------------------------------ */

static size_t edit_distance(const char* a, const char* b) {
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
static int check_keys(Ctx* c, const cJSON* obj, const char* const* allowed) {
  for (const cJSON* it = obj->child; it; it = it->next) {
    const char* k = it->string ? it->string : "";
    int known = 0;
    for (const char* const* a = allowed; *a; a++) known |= !strcmp(*a, k);
    if (!known) {
      const char* best = NULL;
      size_t bd = (size_t)-1;
      for (const char* const* a = allowed; *a; a++) {
        size_t d = edit_distance(k, *a);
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
        return fail_key(c, k, 0, "unknown key (did you mean '%s'?)", best);
      return fail_key(c, k, 0, "unknown key (allowed here: %s)", list);
    }
    int occ = 0;
    for (const cJSON* b = obj->child; b != it; b = b->next)
      if (b->string && !strcmp(b->string, k)) occ++;
    if (occ) return fail_key(c, k, occ, "key given twice");
  }
  return LH_OK;
}

static const cJSON* member(const cJSON* obj, const char* key) {
  for (const cJSON* it = obj ? obj->child : NULL; it; it = it->next)
    if (it->string && !strcmp(it->string, key)) return it;
  return NULL;
}

/* remember that the current group gives key, and how */
static void note_given(Ctx* c, const char* key, int given) {
  const int n = (int)(sizeof(c->given) / sizeof(c->given[0]));
  if (c->ngiven >= n) return;
  c->given[c->ngiven].group = c->depth > 0 && c->depth <= MAXDEPTH ? c->path[0].key : NULL;
  c->given[c->ngiven].key = key;
  c->given[c->ngiven].given = given;
  c->ngiven++;
}

static int how_given(const Ctx* c, const char* group, const char* key) {
  for (int i = 0; i < c->ngiven; i++)
    if (!strcmp(c->given[i].key, key) &&
        (group ? c->given[i].group && !strcmp(c->given[i].group, group) : !c->given[i].group))
      return c->given[i].given;
  return GIVEN_NONE;
}

/* One value per item of a group of n items: a number for all, or an array of exactly n. */
typedef struct PerItem {
  double* v; /* [n] (ctx_alloc) */
  int given;
} PerItem;

static int plain_fail(Ctx* c, int code, long line, const char* fmt, ...);

static int get_per(Ctx* c, const cJSON* obj, const char* key, int n, const char* items,
                   int required, PerItem* out) {
  const cJSON* v = member(obj, key);
  out->given = GIVEN_NONE;
  if (!(out->v = ctx_alloc(c, sizeof(double) * (size_t)n)))
    return plain_fail(c, LH_ERR_NOMEM, 0, "%s: out of memory", key);
  if (!v) {
    if (required && n > 0) return fail_key(c, key, 0, "required key missing");
    return LH_OK;
  }
  if (n == 0) return fail_key(c, key, 0, "this model has no %s", items);
  if (cJSON_IsNumber(v)) {
    for (int i = 0; i < n; i++) out->v[i] = v->valuedouble;
    out->given = GIVEN_SCALAR;
    note_given(c, key, out->given);
    return LH_OK;
  }
  if (!cJSON_IsArray(v))
    return fail_key(c, key, 0, "expected a number or an array of %d numbers (one per %s), got %s",
                    n, items, type_name(v));
  int len = 0;
  for (const cJSON* e = v->child; e; e = e->next) len++;
  if (len != n)
    return fail_key(c, key, 0, "array of %d numbers, expected %d (one per %s)", len, n, items);
  int i = 0;
  for (const cJSON* e = v->child; e; e = e->next, i++) {
    if (!cJSON_IsNumber(e)) return fail_elem(c, key, i, "expected a number, got %s", type_name(e));
    out->v[i] = e->valuedouble;
  }
  out->given = GIVEN_ARRAY;
  note_given(c, key, out->given);
  return LH_OK;
}

static int get_num(Ctx* c, const cJSON* obj, const char* key, int required, double def, double* out,
                   int* given) {
  const cJSON* v = member(obj, key);
  if (given) *given = v != NULL;
  if (!v) {
    if (required) return fail_key(c, key, 0, "required key missing");
    *out = def;
    return LH_OK;
  }
  if (!cJSON_IsNumber(v)) return fail_key(c, key, 0, "expected a number, got %s", type_name(v));
  *out = v->valuedouble;
  note_given(c, key, GIVEN_SCALAR);
  return LH_OK;
}

/* an integer of the file (its range is lh_model_validate's, or the header's) */
static int get_int(Ctx* c, const cJSON* obj, const char* key, int required, int def, int* out) {
  double x;
  int st = get_num(c, obj, key, required, def, &x, NULL);
  if (st) return st;
  if (!isfinite(x)) return fail_key(c, key, 0, "not a finite number");
  if (x != floor(x)) return fail_key(c, key, 0, "%.17g is not an integer", x);
  if (fabs(x) > 1e9) return fail_key(c, key, 0, "%.17g is too large for an integer here", x);
  *out = (int)x;
  return LH_OK;
}

/* an object member (NULL when absent) */
static int get_obj(Ctx* c, const cJSON* root, const char* key, int required, const cJSON** out) {
  const cJSON* v = member(root, key);
  *out = NULL;
  if (!v) return required ? fail_key(c, key, 0, "required key missing") : LH_OK;
  if (!cJSON_IsObject(v)) return fail_key(c, key, 0, "expected an object, got %s", type_name(v));
  *out = v;
  return LH_OK;
}

/* ---- the model ----------------------------------------------------------------------------- */

/* Which body / joint each item of a group is. */
typedef struct Layout {
  int nseg, nshaft, nmotor, nspring, njnt;
  int *seg, *shaft, *motor, *spring; /* [nbody] each, in one allocation (free_layout) */
  int* item_of_body;                 /* index within segment or shaft */
  int* item_of_jnt;                  /* index within motor or spring */
  int* jidx;                         /* [nbody] scratch of lh_model_to_json */
  double* vol;                       /* [nbody] scratch of lh_model_to_json */
} Layout;

static void free_layout(Layout* L) {
  free(L->seg);
  free(L->vol);
  L->seg = NULL;
  L->vol = NULL;
}

/* LH_OK, or LH_ERR_NOMEM (L then holds nothing to free) */
static int make_layout(const lhModel* m, Layout* L) {
  memset(L, 0, sizeof(*L));
  const size_t nb = (size_t)(m->nbody > 0 ? m->nbody : 1);
  int* p = calloc(7 * nb, sizeof(int));
  double* v = calloc(nb, sizeof(double));
  if (!p || !v) {
    free(p);
    free(v);
    return LH_ERR_NOMEM;
  }
  L->seg = p, L->shaft = p + nb, L->motor = p + 2 * nb, L->spring = p + 3 * nb;
  L->item_of_body = p + 4 * nb, L->item_of_jnt = p + 5 * nb, L->jidx = p + 6 * nb;
  L->vol = v;
  for (int j = 0; j < m->nbody; j++) {
    if (m->body_segment[j]) {
      L->item_of_body[j] = L->nseg;
      L->seg[L->nseg++] = j;
    } else {
      L->item_of_body[j] = L->nshaft;
      L->shaft[L->nshaft++] = j;
    }
  }
  for (int j = 1; j <= m->njnt && j < m->nbody; j++) {
    if (m->jnt_kind[j] == LH_JOINT_MOTOR) {
      L->item_of_jnt[j] = L->nmotor;
      L->motor[L->nmotor++] = j;
    } else {
      L->item_of_jnt[j] = L->nspring;
      L->spring[L->nspring++] = j;
    }
  }
  L->njnt = m->njnt;
  return LH_OK;
}

static const char* kind_names[3] = {"sea", "motor", "passive"};

/* *nmod and *kinds (ctx_alloc'd, NULL: all SEA) of the file's "modules" */
static int parse_modules(Ctx* c, const cJSON* root, int* nmod, int** kindsp) {
  int* kinds = NULL;
  *kindsp = NULL;
  static const char* const keys[] = {"count", "kind", "axis", NULL};
  const cJSON* mo;
  int st = get_obj(c, root, "modules", 1, &mo);
  if (st) return st;
  push(c, "modules");
  if ((st = check_keys(c, mo, keys))) return st;
  const cJSON* kind = member(mo, "kind");
  const cJSON* count = member(mo, "count");
  int n = 0;
  if (count) {
    if (!cJSON_IsNumber(count))
      return fail_key(c, "count", 0, "expected a number, got %s", type_name(count));
    double x = count->valuedouble;
    if (!isfinite(x)) return fail_key(c, "count", 0, "not a finite number");
    if (x != floor(x)) return fail_key(c, "count", 0, "%.17g is not an integer", x);
    if (x < 1) return fail_key(c, "count", 0, "%.17g: too few modules (at least 1)", x);
    if (x > LH_FILE_MAXMOD)
      return fail_key(c, "count", 0, "%.17g: too many modules (at most %d)", x, LH_FILE_MAXMOD);
    n = (int)x;
  }
  if (kind && cJSON_IsArray(kind)) {
    int len = 0;
    for (const cJSON* e = kind->child; e; e = e->next) len++;
    if (!count) {
      if (len < 1) return fail_key(c, "kind", 0, "too few modules (empty array)");
      if (len > LH_FILE_MAXMOD)
        return fail_key(c, "kind", 0, "%d entries: too many modules (at most %d)", len,
                        LH_FILE_MAXMOD);
      n = len;
    } else if (len != n) {
      return fail_key(c, "kind", 0,
                      "array of %d kinds, expected %d (one per module, as count says)", len, n);
    }
    if (!(kinds = ctx_alloc(c, sizeof(int) * (size_t)n)))
      return plain_fail(c, LH_ERR_NOMEM, 0, "modules: out of memory");
    int i = 0;
    for (const cJSON* e = kind->child; e; e = e->next, i++) {
      if (!cJSON_IsString(e))
        return fail_elem(c, "kind", i, "expected \"sea\", \"motor\" or \"passive\", got %s",
                         type_name(e));
      int k = -1;
      for (int q = 0; q < 3; q++)
        if (!strcmp(e->valuestring, kind_names[q])) k = q;
      if (k < 0) return fail_elem(c, "kind", i, "unknown kind (allowed: sea, motor, passive)");
      kinds[i] = k;
    }
  } else {
    if (!count) return fail_key(c, "count", 0, "required key missing (or give kind as an array)");
    int k = LH_MODULE_SEA;
    if (kind) {
      if (!cJSON_IsString(kind))
        return fail_key(c, "kind", 0, "expected a kind or an array of %d kinds, got %s", n,
                        type_name(kind));
      k = -1;
      for (int q = 0; q < 3; q++)
        if (!strcmp(kind->valuestring, kind_names[q])) k = q;
      if (k < 0) return fail_key(c, "kind", 0, "unknown kind (allowed: sea, motor, passive)");
    }
    if (!(kinds = ctx_alloc(c, sizeof(int) * (size_t)n)))
      return plain_fail(c, LH_ERR_NOMEM, 0, "modules: out of memory");
    for (int i = 0; i < n; i++) kinds[i] = k;
  }
  pop(c);
  *nmod = n;
  *kindsp = kinds;
  return LH_OK;
}

/* A 3-vector: an array of 3 numbers. */
static int get_vec3(Ctx* c, const cJSON* v, const char* key, int idx, double out[3]) {
  int len = 0;
  for (const cJSON* e = v->child; e; e = e->next) len++;
  if (!cJSON_IsArray(v) || len != 3) {
    if (idx < 0)
      return fail_key(c, key, 0, "expected an array of 3 numbers [x, y, z], got %s",
                      cJSON_IsArray(v) ? "an array of another length" : type_name(v));
    return fail_elem(c, key, idx, "expected an array of 3 numbers [x, y, z], got %s",
                     cJSON_IsArray(v) ? "an array of another length" : type_name(v));
  }
  int i = 0;
  for (const cJSON* e = v->child; e; e = e->next, i++) {
    if (!cJSON_IsNumber(e))
      return idx < 0
                 ? fail_elem(c, key, i, "expected a number, got %s", type_name(e))
                 : fail_elem(c, key, idx, "element %d: expected a number, got %s", i, type_name(e));
    out[i] = e->valuedouble;
  }
  return LH_OK;
}

/* Is v an array of exactly 3 numbers (one vector for all items)? */
static int is_vec3(const cJSON* v) {
  int len = 0, num = 1;
  if (!cJSON_IsArray(v)) return 0;
  for (const cJSON* e = v->child; e; e = e->next) len++, num &= cJSON_IsNumber(e) != 0;
  return len == 3 && num;
}

/* One 3-vector per item of n: [x, y, z] for all, or an array of n of them. *given: 0 or 1. */
static int get_vec3_per(Ctx* c, const cJSON* obj, const char* key, int n, const char* items,
                        double (*out)[3], int* given) {
  const cJSON* v = member(obj, key);
  *given = 0;
  if (!v) return LH_OK;
  if (n == 0) return fail_key(c, key, 0, "this model has no %s", items);
  *given = 1;
  note_given(c, key, GIVEN_ARRAY);
  if (is_vec3(v) && n != 3) {
    for (int i = 0; i < n; i++)
      if (get_vec3(c, v, key, -1, out[i])) return LH_ERR_MODEL;
    return LH_OK;
  }
  if (!cJSON_IsArray(v))
    return fail_key(c, key, 0, "expected [x, y, z] or an array of %d of them (one per %s), got %s",
                    n, items, type_name(v));
  int len = 0;
  for (const cJSON* e = v->child; e; e = e->next) len++;
  if (len != n && !(len == 3 && is_vec3(v)))
    return fail_key(c, key, 0, "array of %d entries, expected %d (one [x, y, z] per %s)", len, n,
                    items);
  if (len == 3 && is_vec3(v)) { /* n == 3: three numbers are one vector for all */
    for (int i = 0; i < n; i++)
      if (get_vec3(c, v, key, -1, out[i])) return LH_ERR_MODEL;
    return LH_OK;
  }
  int i = 0;
  for (const cJSON* e = v->child; e; e = e->next, i++)
    if (get_vec3(c, e, key, i, out[i])) return LH_ERR_MODEL;
  return LH_OK;
}

/* A joint axis: "yaw" (z), "pitch" (y), "roll" (x) or [x, y, z]. */
static int axis_of(Ctx* c, const cJSON* e, const char* key, int idx, double out[3]) {
  if (cJSON_IsString(e)) {
    static const char* names[3] = {"roll", "pitch", "yaw"};
    for (int k = 0; k < 3; k++)
      if (!strcmp(e->valuestring, names[k])) {
        out[0] = out[1] = out[2] = 0;
        out[k] = 1;
        return LH_OK;
      }
    return idx < 0 ? fail_key(c, key, 0, "unknown axis (allowed: yaw, pitch, roll, [x, y, z])")
                   : fail_elem(c, key, idx, "unknown axis (allowed: yaw, pitch, roll, [x, y, z])");
  }
  if (cJSON_IsArray(e)) return get_vec3(c, e, key, idx, out);
  return idx < 0
             ? fail_key(c, key, 0, "expected \"yaw\", \"pitch\", \"roll\" or [x, y, z], got %s",
                        type_name(e))
             : fail_elem(c, key, idx, "expected \"yaw\", \"pitch\", \"roll\" or [x, y, z], got %s",
                         type_name(e));
}

/* "axis" of n items: one axis for all, or an array of n axes. */
static int get_axes(Ctx* c, const cJSON* obj, int n, const char* items, double (*out)[3],
                    int* given) {
  const cJSON* v = member(obj, "axis");
  *given = 0;
  if (!v) return LH_OK;
  *given = 1;
  note_given(c, "axis", cJSON_IsString(v) || is_vec3(v) ? GIVEN_SCALAR : GIVEN_ARRAY);
  if (cJSON_IsString(v) || is_vec3(v)) {
    if (!(n == 3 && is_vec3(v))) {
      for (int i = 0; i < n; i++)
        if (axis_of(c, v, "axis", -1, out[i])) return LH_ERR_MODEL;
      return LH_OK;
    }
  }
  if (!cJSON_IsArray(v))
    return fail_key(c, "axis", 0, "expected an axis or an array of %d axes (one per %s), got %s", n,
                    items, type_name(v));
  int len = 0;
  for (const cJSON* e = v->child; e; e = e->next) len++;
  if (n == 3 && is_vec3(v)) { /* three numbers: one vector for all */
    for (int i = 0; i < n; i++)
      if (axis_of(c, v, "axis", -1, out[i])) return LH_ERR_MODEL;
    return LH_OK;
  }
  if (len != n)
    return fail_key(c, "axis", 0, "array of %d axes, expected %d (one per %s)", len, n, items);
  int i = 0;
  for (const cJSON* e = v->child; e; e = e->next, i++)
    if (axis_of(c, e, "axis", i, out[i])) return LH_ERR_MODEL;
  return LH_OK;
}

/* the keys of the file's "segment" group */
static const char* const segment_keys[] = {"length",
                                           "mass",
                                           "first_moment",
                                           "inertia",
                                           "height",
                                           "perimeter",
                                           "width",
                                           "inertia_x",
                                           "inertia_y",
                                           "volume",
                                           "centre_of_buoyancy",
                                           NULL};

static int parse_segments(Ctx* c, const cJSON* root, lhModel* m, const Layout* L) {
  const cJSON* g;
  int st = get_obj(c, root, "segment", 1, &g);
  if (st) return st;
  push(c, "segment");
  if ((st = check_keys(c, g, segment_keys))) return st;
  PerItem len, mass, ms, in, h, P;
  const char* it = "segment, head to tail";
  if ((st = get_per(c, g, "length", L->nseg, it, 1, &len))) return st;
  if ((st = get_per(c, g, "mass", L->nseg, it, 1, &mass))) return st;
  if ((st = get_per(c, g, "first_moment", L->nseg, it, 0, &ms))) return st;
  if ((st = get_per(c, g, "inertia", L->nseg, it, 0, &in))) return st;
  if ((st = get_per(c, g, "height", L->nseg, it, 1, &h))) return st;
  if ((st = get_per(c, g, "perimeter", L->nseg, it, 1, &P))) return st;
  for (int i = 0; i < L->nseg; i++) {
    int j = L->seg[i];
    m->body_length[j] = len.v[i];
    m->body_mass[j] = mass.v[i];
    m->body_ms[j] = ms.given ? ms.v[i] : mass.v[i] * len.v[i] / 2; /* uniform segment */
    m->body_inertia[j] = in.given ? in.v[i] : mass.v[i] * len.v[i] * len.v[i] / 3;
    m->body_height[j] = h.v[i];
    m->body_perimeter[j] = P.v[i];
  }
  /* 3-D (docs/3d.md): an elliptic section, the rotational inertias, the buoyancy */
  PerItem w, ix, iy, vol;
  if ((st = get_per(c, g, "width", L->nseg, it, 0, &w))) return st;
  if ((st = get_per(c, g, "inertia_x", L->nseg, it, 0, &ix))) return st;
  if ((st = get_per(c, g, "inertia_y", L->nseg, it, 0, &iy))) return st;
  if ((st = get_per(c, g, "volume", L->nseg, it, 0, &vol))) return st;
  double(*cob)[3] = ctx_alloc(c, sizeof(double[3]) * (size_t)L->nseg);
  if (!cob) return plain_fail(c, LH_ERR_NOMEM, 0, "segment: out of memory");
  int gcob;
  if ((st = get_vec3_per(c, g, "centre_of_buoyancy", L->nseg, it, cob, &gcob))) return st;
  for (int i = 0; i < L->nseg; i++) {
    int j = L->seg[i];
    m->body_width[j] = w.given ? w.v[i] : 0;
    m->body_inertia_x[j] = ix.given ? ix.v[i] : 0;
    m->body_inertia_y[j] = iy.given ? iy.v[i] : 0;
    if (vol.given ||
        gcob) { /* the other one defaults to the neutral volume or the centre of mass */
      m->body_buoy[j] = 1;
      m->body_volume[j] = vol.given ? vol.v[i] : NAN; /* m / rho_f once the fluid is read */
      for (int k = 0; k < 3; k++)
        m->body_cob[j][k] = gcob                            ? cob[i][k]
                            : k == 0 && m->body_mass[j] > 0 ? m->body_ms[j] / m->body_mass[j]
                                                            : 0;
    }
  }
  pop(c);
  return LH_OK;
}

/* the keys of the file's "shaft" group */
static const char* const shaft_keys[] = {"inertia", "mass", "first_moment", "length", NULL};

static int parse_shafts(Ctx* c, const cJSON* root, lhModel* m, const Layout* L) {
  const cJSON* g;
  int st = get_obj(c, root, "shaft", L->nshaft > 0, &g);
  if (st) return st;
  if (!g) return LH_OK;
  push(c, "shaft");
  if (L->nshaft == 0) return fail(c, "this model has no shafts (no \"sea\" modules)");
  if ((st = check_keys(c, g, shaft_keys))) return st;
  PerItem in, mass, ms, len;
  const char* it = "shaft, i.e. per \"sea\" module";
  if ((st = get_per(c, g, "inertia", L->nshaft, it, 1, &in))) return st;
  if ((st = get_per(c, g, "mass", L->nshaft, it, 0, &mass))) return st;
  if ((st = get_per(c, g, "first_moment", L->nshaft, it, 0, &ms))) return st;
  if ((st = get_per(c, g, "length", L->nshaft, it, 0, &len))) return st;
  for (int i = 0; i < L->nshaft; i++) {
    int j = L->shaft[i];
    m->body_inertia[j] = in.v[i];
    m->body_mass[j] = mass.given ? mass.v[i] : 0;
    m->body_ms[j] = ms.given ? ms.v[i] : 0;
    m->body_length[j] = len.given ? len.v[i] : 0;
  }
  pop(c);
  return LH_OK;
}

/* the keys of the file's "joint" group */
static const char* const joint_keys[] = {"offset", "axis", NULL};

static int parse_joints(Ctx* c, const cJSON* root, lhModel* m, const Layout* L) {
  const cJSON* g;
  int st = get_obj(c, root, "joint", 0, &g);
  if (st) return st;
  PerItem off;
  off.given = GIVEN_NONE;
  /* the axes of the joints or of the modules, whichever the file gives */
  double(*ax)[3] =
      ctx_alloc(c, sizeof(double[3]) * (size_t)(m->nbody > m->nmod ? m->nbody : m->nmod));
  if (!ax) return plain_fail(c, LH_ERR_NOMEM, 0, "joint: out of memory");
  int gax = 0, gmax = 0;
  if (g) {
    push(c, "joint");
    if ((st = check_keys(c, g, joint_keys))) return st;
    if ((st = get_per(c, g, "offset", L->njnt, "joint, head to tail", 0, &off))) return st;
    if ((st = get_axes(c, g, L->njnt, "joint, head to tail", ax, &gax))) return st;
    if (gax)
      for (int j = 1; j <= L->njnt; j++) memcpy(m->jnt_axis[j], ax[j - 1], sizeof(ax[0]));
    pop(c);
  }
  { /* "modules": {"axis": ...}: one axis per module for all of its joints */
    const cJSON* mo = member(root, "modules");
    if (mo && member(mo, "axis")) {
      push(c, "modules");
      if (gax) return fail_key(c, "axis", 0, "give joint.axis or modules.axis, not both");
      if ((st = get_axes(c, mo, m->nmod, "module, head to tail", ax, &gmax))) return st;
      for (int j = 1; j <= L->njnt; j++)
        memcpy(m->jnt_axis[j], ax[m->jnt_module[j]], sizeof(ax[0]));
      pop(c);
    }
  }
  for (int j = 1; j <= L->njnt; j++)
    m->jnt_offset[j] = off.given ? off.v[j - 1] : m->body_length[j - 1];
  return LH_OK;
}

/* the keys of the file's "motor" group */
static const char* const motor_keys[] = {"kp",       "kd",          "torque_limit",
                                         "saturate", "speed_limit", NULL};

static int parse_motors(Ctx* c, const cJSON* root, lhModel* m, const Layout* L) {
  const cJSON* g;
  int st = get_obj(c, root, "motor", L->nmotor > 0, &g);
  if (st) return st;
  m->torque_limit = 0;
  m->saturate = 0;
  m->speed_limit = 0;
  if (!g) return LH_OK;
  push(c, "motor");
  if ((st = check_keys(c, g, motor_keys))) return st;
  PerItem kp, kd;
  const char* it = "motor joint: \"sea\" and \"motor\" modules";
  if ((st = get_per(c, g, "kp", L->nmotor, it, 1, &kp))) return st;
  if ((st = get_per(c, g, "kd", L->nmotor, it, 1, &kd))) return st;
  if ((st = get_num(c, g, "torque_limit", 0, 0.0, &m->torque_limit, NULL))) return st;
  const cJSON* sat = member(g, "saturate");
  if (sat) {
    if (!cJSON_IsBool(sat))
      return fail_key(c, "saturate", 0, "expected true or false, got %s", type_name(sat));
    m->saturate = cJSON_IsTrue(sat) ? 1 : 0;
    note_given(c, "saturate", GIVEN_SCALAR);
  }
  if ((st = get_num(c, g, "speed_limit", 0, 0.0, &m->speed_limit, NULL))) return st;
  for (int i = 0; i < L->nmotor; i++) {
    m->jnt_kp[L->motor[i]] = kp.v[i];
    m->jnt_kd[L->motor[i]] = kd.v[i];
  }
  pop(c);
  return LH_OK;
}

/* the keys of the file's "spring" group */
static const char* const spring_keys[] = {"ke", "de", NULL};

static int parse_springs(Ctx* c, const cJSON* root, lhModel* m, const Layout* L) {
  const cJSON* g;
  int st = get_obj(c, root, "spring", L->nspring > 0, &g);
  if (st) return st;
  if (!g) return LH_OK;
  push(c, "spring");
  if (L->nspring == 0)
    return fail(c, "this model has no springs (no \"sea\" or \"passive\" modules)");
  if ((st = check_keys(c, g, spring_keys))) return st;
  PerItem ke, de;
  const char* it = "spring joint: \"sea\" and \"passive\" modules";
  if ((st = get_per(c, g, "ke", L->nspring, it, 1, &ke))) return st;
  if ((st = get_per(c, g, "de", L->nspring, it, 0, &de))) return st;
  for (int i = 0; i < L->nspring; i++) {
    m->jnt_ke[L->spring[i]] = ke.v[i];
    m->jnt_de[L->spring[i]] = de.given ? de.v[i] : 0;
  }
  pop(c);
  return LH_OK;
}

static const struct {
  const char* name;
  int flag;
} term_names[3] = {{"reactive", LH_HYDRO_REACTIVE},
                   {"caudal", LH_HYDRO_CAUDAL},
                   {"resistive", LH_HYDRO_RESISTIVE}};

/* the keys of the file's "fluid" group */
static const char* const fluid_keys[] = {"density", "cm", "cf", "cd", "terms", "gravity", NULL};

static int parse_fluid(Ctx* c, const cJSON* root, lhModel* m) {
  const cJSON* g;
  int st = get_obj(c, root, "fluid", 0, &g);
  if (st) return st;
  m->rho_f = DEF_RHO;
  m->cm = DEF_CM;
  m->cf = DEF_CF;
  m->cd = DEF_CD;
  m->hydro = LH_HYDRO_ALL;
  if (!g) return LH_OK;
  push(c, "fluid");
  if ((st = check_keys(c, g, fluid_keys))) return st;
  if ((st = get_num(c, g, "density", 0, DEF_RHO, &m->rho_f, NULL))) return st;
  if ((st = get_num(c, g, "cm", 0, DEF_CM, &m->cm, NULL))) return st;
  if ((st = get_num(c, g, "cf", 0, DEF_CF, &m->cf, NULL))) return st;
  if ((st = get_num(c, g, "cd", 0, DEF_CD, &m->cd, NULL))) return st;
  if ((st = get_num(c, g, "gravity", 0, LH_GRAVITY, &m->gravity, NULL))) return st;
  const cJSON* t = member(g, "terms");
  if (t) {
    if (!cJSON_IsArray(t))
      return fail_key(c, "terms", 0,
                      "expected an array of \"reactive\", \"caudal\", "
                      "\"resistive\", got %s",
                      type_name(t));
    m->hydro = 0;
    int i = 0;
    for (const cJSON* e = t->child; e; e = e->next, i++) {
      if (!cJSON_IsString(e))
        return fail_elem(c, "terms", i,
                         "expected \"reactive\", \"caudal\" or \"resistive\", got %s",
                         type_name(e));
      int f = 0;
      for (int q = 0; q < 3; q++)
        if (!strcmp(e->valuestring, term_names[q].name)) f = term_names[q].flag;
      if (!f)
        return fail_elem(c, "terms", i, "unknown term (allowed: reactive, caudal, resistive)");
      if (m->hydro & f) return fail_elem(c, "terms", i, "term given twice");
      m->hydro |= f;
    }
  }
  pop(c);
  return LH_OK;
}

static int parse_gait(Ctx* c, const cJSON* root, lhModel* m) {
  static const char* const keys[] = {"freq",
                                     "amplitude_deg",
                                     "amplitude_rad",
                                     "waves",
                                     "turn",
                                     "ramp",
                                     "controller",
                                     "cpg_w",
                                     "cpg_a",
                                     "pitch_amplitude_deg",
                                     "pitch_waves",
                                     "pitch_offset_deg",
                                     "pitch_phase_deg",
                                     "roll_amplitude_deg",
                                     "roll_waves",
                                     "roll_offset_deg",
                                     "roll_phase_deg",
                                     NULL};
  const cJSON* g;
  int st = get_obj(c, root, "gait", 0, &g);
  if (st) return st;
  lhGait d = lh_gait_default(), *o = &m->gait;
  *o = d;
  if (!g) return LH_OK;
  push(c, "gait");
  if ((st = check_keys(c, g, keys))) return st;
  if ((st = get_num(c, g, "freq", 0, d.freq, &o->freq, NULL))) return st;
  double deg;
  int gdeg, grad;
  if ((st = get_num(c, g, "amplitude_deg", 0, 0, &deg, &gdeg))) return st;
  if ((st = get_num(c, g, "amplitude_rad", 0, d.amp, &o->amp, &grad))) return st;
  if (gdeg && grad)
    return fail_key(c, "amplitude_rad", 0, "give amplitude_deg or amplitude_rad, not both");
  if (gdeg) o->amp = deg * M_PI / 180.0;
  if ((st = get_num(c, g, "waves", 0, d.waves, &o->waves, NULL))) return st;
  if ((st = get_num(c, g, "turn", 0, d.turn, &o->turn, NULL))) return st;
  if ((st = get_num(c, g, "ramp", 0, d.ramp, &o->ramp, NULL))) return st;
  const cJSON* ctl = member(g, "controller");
  if (ctl) {
    if (!cJSON_IsString(ctl))
      return fail_key(c, "controller", 0, "expected \"law\" or \"cpg\", got %s", type_name(ctl));
    if (!strcmp(ctl->valuestring, "law"))
      o->cpg = 0;
    else if (!strcmp(ctl->valuestring, "cpg"))
      o->cpg = 1;
    else
      return fail_key(c, "controller", 0, "unknown controller (allowed: law, cpg)");
  }
  if ((st = get_num(c, g, "cpg_w", 0, d.cpg_w, &o->cpg_w, NULL))) return st;
  if ((st = get_num(c, g, "cpg_a", 0, d.cpg_a, &o->cpg_a, NULL))) return st;
  { /* the 3-D laws (docs/3d.md, Gaits), angles in degrees */
    static const char* k3[8] = {"pitch_amplitude_deg", "pitch_waves",        "pitch_offset_deg",
                                "pitch_phase_deg",     "roll_amplitude_deg", "roll_waves",
                                "roll_offset_deg",     "roll_phase_deg"};
    double* f3[8] = {&o->pitch_amp, &o->pitch_waves, &o->pitch_offset, &o->pitch_phase,
                     &o->roll_amp,  &o->roll_waves,  &o->roll_offset,  &o->roll_phase};
    for (int k = 0; k < 8; k++) {
      if ((st = get_num(c, g, k3[k], 0, 0.0, f3[k], NULL))) return st;
      if (k % 4 != 1) *f3[k] *= M_PI / 180.0;
    }
  }
  pop(c);
  return LH_OK;
}

/* ---- a fault of lh_model_validate, named as the file's key --------------------------------- */

/* Which items a per-item key has one value for. */
enum { ON_NONE, ON_SEGMENT, ON_SHAFT, ON_JOINT, ON_MOTOR, ON_SPRING };

/* The file's key of each lhModel field that parse_* fill (the inverse of the fill: keep the two
 * in step). The item of a per-item key: body j is item_of_body[j] of segment or shaft; joint j is
 * joint.offset[j-1] and item_of_jnt[j] of motor or spring. */
static const struct {
  const char* field; /* lhModelFault.field */
  int on;
  const char* group; /* NULL: top level */
  const char* key;
} keymap[] = {
    {"body_length", ON_SEGMENT, "segment", "length"},
    {"body_mass", ON_SEGMENT, "segment", "mass"},
    {"body_ms", ON_SEGMENT, "segment", "first_moment"},
    {"body_inertia", ON_SEGMENT, "segment", "inertia"},
    {"body_height", ON_SEGMENT, "segment", "height"},
    {"body_perimeter", ON_SEGMENT, "segment", "perimeter"},
    {"body_length", ON_SHAFT, "shaft", "length"},
    {"body_mass", ON_SHAFT, "shaft", "mass"},
    {"body_ms", ON_SHAFT, "shaft", "first_moment"},
    {"body_inertia", ON_SHAFT, "shaft", "inertia"},
    {"jnt_offset", ON_JOINT, "joint", "offset"},
    {"jnt_kp", ON_MOTOR, "motor", "kp"},
    {"jnt_kd", ON_MOTOR, "motor", "kd"},
    {"jnt_ke", ON_SPRING, "spring", "ke"},
    {"jnt_de", ON_SPRING, "spring", "de"},
    {"torque_limit", ON_NONE, "motor", "torque_limit"},
    {"saturate", ON_NONE, "motor", "saturate"},
    {"speed_limit", ON_NONE, "motor", "speed_limit"},
    {"rho_f", ON_NONE, "fluid", "density"},
    {"cm", ON_NONE, "fluid", "cm"},
    {"cf", ON_NONE, "fluid", "cf"},
    {"cd", ON_NONE, "fluid", "cd"},
    {"hydro", ON_NONE, "fluid", "terms"},
    {"ngauss", ON_NONE, NULL, "gauss_points"},
    {"quadrature", ON_NONE, NULL, "quadrature"},
    {"gait.freq", ON_NONE, "gait", "freq"},
    {"gait.amp", ON_NONE, "gait", "amplitude_deg"}, /* amplitude_rad when that is given */
    {"gait.waves", ON_NONE, "gait", "waves"},
    {"gait.turn", ON_NONE, "gait", "turn"},
    {"gait.ramp", ON_NONE, "gait", "ramp"},
    {"gait.cpg", ON_NONE, "gait", "controller"},
    {"gait.cpg_w", ON_NONE, "gait", "cpg_w"},
    {"gait.cpg_a", ON_NONE, "gait", "cpg_a"},
    {"body_width", ON_SEGMENT, "segment", "width"},
    {"body_inertia_x", ON_SEGMENT, "segment", "inertia_x"},
    {"body_inertia_y", ON_SEGMENT, "segment", "inertia_y"},
    {"body_volume", ON_SEGMENT, "segment", "volume"},
    {"body_cob", ON_SEGMENT, "segment", "centre_of_buoyancy"},
    {"jnt_axis", ON_JOINT, "joint", "axis"},
    {"gravity", ON_NONE, "fluid", "gravity"},
    {"gait.pitch_amp", ON_NONE, "gait", "pitch_amplitude_deg"},
    {"gait.pitch_waves", ON_NONE, "gait", "pitch_waves"},
    {"gait.pitch_offset", ON_NONE, "gait", "pitch_offset_deg"},
    {"gait.pitch_phase", ON_NONE, "gait", "pitch_phase_deg"},
    {"gait.roll_amp", ON_NONE, "gait", "roll_amplitude_deg"},
    {"gait.roll_waves", ON_NONE, "gait", "roll_waves"},
    {"gait.roll_offset", ON_NONE, "gait", "roll_offset_deg"},
    {"gait.roll_phase", ON_NONE, "gait", "roll_phase_deg"},
    {"name", ON_NONE, NULL, "name"},
};

/* "FILE:LINE: KEY: rule" for the fault f of the model m that the file filled. */
static int fault_fail(Ctx* c, const lhModel* m, const Layout* L, const lhModelFault* f) {
  int body = f->body >= 0 && f->body < m->nbody ? f->body : -1;
  int jnt = f->joint >= 1 && f->joint <= m->njnt ? f->joint : -1;
  int on = ON_NONE, item = -1, jitem = -1;
  if (body >= 0) {
    on = m->body_segment[body] ? ON_SEGMENT : ON_SHAFT;
    item = L->item_of_body[body];
  } else if (jnt >= 0) {
    on = m->jnt_kind[jnt] == LH_JOINT_MOTOR ? ON_MOTOR : ON_SPRING;
    item = L->item_of_jnt[jnt];
    jitem = jnt - 1;
  }
  c->depth = 0;
  if (!strcmp(f->field, "jnt_axis") && jnt >= 0 && how_given(c, "modules", "axis")) {
    push(c, "modules"); /* the axis came from the module's entry */
    return how_given(c, "modules", "axis") == GIVEN_ARRAY
               ? fail_elem(c, "axis", m->jnt_module[jnt], "%s", f->rule)
               : fail_key(c, "axis", 0, "%s", f->rule);
  }
  for (size_t r = 0; r < sizeof(keymap) / sizeof(keymap[0]); r++) {
    if (strcmp(keymap[r].field, f->field)) continue;
    int k = keymap[r].on, idx = item;
    if (k == ON_JOINT && jnt >= 0)
      idx = jitem;
    else if (k != on)
      continue;
    const char *group = keymap[r].group, *key = keymap[r].key;
    if (!strcmp(f->field, "gait.amp") && how_given(c, group, "amplitude_rad"))
      key = "amplitude_rad";
    int how = how_given(c, group, key);
    const char* dflt = how == GIVEN_NONE ? " (key not given: the default)" : "";
    if (group) push(c, group);
    if (k != ON_NONE && how != GIVEN_SCALAR) return fail_elem(c, key, idx, "%s%s", f->rule, dflt);
    return fail_key(c, key, 0, "%s%s", f->rule, dflt);
  }
  /* a rule about what the file cannot give (the layout, a derived constant): the whole message */
  if (c->err && c->errlen) snprintf(c->err, c->errlen, "%s: %s", c->file, f->msg);
  return LH_ERR_MODEL;
}

/* control characters (C0, DEL, C1) and invalid UTF-8 (overlong forms, surrogates, > U+10FFFF)
 * are refused; returns the offset of the first bad byte or n, and says which rule */
static size_t bad_text(const unsigned char* s, size_t n, int* is_control) {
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

static int plain_fail(Ctx* c, int code, long line, const char* fmt, ...);

/* "quadrature": "gauss" (default) | "exact": how the lateral resistive integrals are computed. */
static int parse_quadrature(Ctx* c, const cJSON* root, lhModel* m) {
  const cJSON* q = member(root, "quadrature");
  m->quadrature = LH_QUAD_GAUSS;
  if (!q) return LH_OK;
  if (!cJSON_IsString(q))
    return fail_key(c, "quadrature", 0, "expected \"gauss\" or \"exact\", got %s", type_name(q));
  if (!strcmp(q->valuestring, "gauss"))
    m->quadrature = LH_QUAD_GAUSS;
  else if (!strcmp(q->valuestring, "exact"))
    m->quadrature = LH_QUAD_EXACT;
  else
    return fail_key(c, "quadrature", 0, "unknown quadrature (allowed: gauss, exact)");
  return LH_OK;
}

/* gait.pitch_* (gait.roll_*) only for a model with pitch (roll) motors, as the CLI's --pitch-*
 * (--roll-*): a motor follows the law of the largest component of its unit joint axis (z: yaw,
 * y: pitch, x: roll; ties to yaw, then pitch; docs/3d.md, Gaits), so on a model without one the
 * values would be ignored. After lh_model_finalize (the unit axes). */
static int gait_laws_rule(Ctx* c, const cJSON* root, const lhModel* m) {
  static const char* k3[8] = {"pitch_amplitude_deg", "pitch_waves",        "pitch_offset_deg",
                              "pitch_phase_deg",     "roll_amplitude_deg", "roll_waves",
                              "roll_offset_deg",     "roll_phase_deg"};
  const cJSON* g = member(root, "gait");
  if (!g) return LH_OK;
  int nlaw[2] = {0, 0}; /* pitch motors, roll motors */
  for (int j = 1; j <= m->njnt; j++) {
    const double x = fabs(m->jnt_a[j][0]), y = fabs(m->jnt_a[j][1]), z = fabs(m->jnt_a[j][2]);
    nlaw[0] += m->jnt_motor[j] && y > z && y >= x;
    nlaw[1] += m->jnt_motor[j] && x > z && x > y;
  }
  for (int k = 0; k < 8; k++)
    if (!nlaw[k / 4] && member(g, k3[k])) {
      c->depth = 0;
      push(c, "gait");
      return fail_key(c, k3[k], 0,
                      "the model has no %s motor (no motor joint's axis is mostly along %s; "
                      "docs/3d.md, Gaits): remove the key",
                      k < 4 ? "pitch" : "roll", k < 4 ? "y" : "x");
    }
  return LH_OK;
}

static int parse_model(Ctx* c, const cJSON* root, lhModel* m, const Layout* Lp);

/* The model of the file: *out gets it as soon as it is allocated (the caller frees it if this
 * fails). */
static int parse_root(Ctx* c, const cJSON* root, lhModel** out) {
  static const char* const keys[] = {"format",  "version",      "name",       "comment", "modules",
                                     "segment", "shaft",        "joint",      "motor",   "spring",
                                     "fluid",   "gauss_points", "quadrature", "gait",    NULL};
  int st;
  c->depth = 0;
  if (!cJSON_IsObject(root))
    return fail(c, "the top level must be an object {...}, got %s", type_name(root));
  /* a wrong format or version first (a newer file may have keys this build does not know), then
   * unknown keys (a misspelt "format" gets a suggestion), then the header's presence */
  const cJSON* f = member(root, "format");
  if (f && (!cJSON_IsString(f) || strcmp(f->valuestring, IO_FORMAT)))
    return fail_key(c, "format", 0, "must be \"" IO_FORMAT "\"");
  int version = IO_VERSION;
  if ((st = get_int(c, root, "version", 0, IO_VERSION, &version))) return st;
  if (version != IO_VERSION)
    return fail_key(c, "version", 0, "version %d is not supported (this build reads %d)", version,
                    IO_VERSION);
  if ((st = check_keys(c, root, keys))) return st;
  if (!f)
    return fail_key(c, "format", 0,
                    "required key missing (a model file starts with \"format\": \"" IO_FORMAT
                    "\", \"version\": %d)",
                    IO_VERSION);
  if (!member(root, "version")) return fail_key(c, "version", 0, "required key missing");

  int nmod = 0, *kinds = NULL;
  if ((st = parse_modules(c, root, &nmod, &kinds))) return st;
  char lerr[LH_ERRLEN];
  if ((st = lh_model_new(nmod, kinds, out, lerr, sizeof(lerr))))
    return st == LH_ERR_NOMEM ? plain_fail(c, st, 0, "%s", lerr)
                              : fail_key(c, "modules", 0, "%s", lerr);
  lhModel* m = *out; /* (the caller frees it on failure) */
  Layout L;
  if (make_layout(m, &L)) return plain_fail(c, LH_ERR_NOMEM, 0, "out of memory");
  st = parse_model(c, root, m, &L);
  free_layout(&L);
  return st;
}

/* parse_root's part after the layout: the values of m, validated and finalized. */
static int parse_model(Ctx* c, const cJSON* root, lhModel* m, const Layout* Lp) {
  const Layout L = *Lp;
  int st;

  const cJSON* nm = member(root, "name");
  snprintf(m->name, sizeof(m->name), "unnamed");
  if (nm) {
    if (!cJSON_IsString(nm))
      return fail_key(c, "name", 0, "expected a string, got %s", type_name(nm));
    size_t n = strlen(nm->valuestring);
    if (n >= sizeof(m->name))
      return fail_key(c, "name", 0, "%zu bytes is too long (at most %zu)", n, sizeof(m->name) - 1);
    int ctl = 0;
    size_t bad = bad_text((const unsigned char*)nm->valuestring, n, &ctl);
    if (bad < n && ctl)
      return fail_key(c, "name", 0, "control characters are not allowed (byte %zu)", bad);
    if (bad < n) return fail_key(c, "name", 0, "not valid UTF-8 (byte %zu)", bad);
    memset(m->name, 0, sizeof(m->name));
    memcpy(m->name, nm->valuestring, n);
  }
  const cJSON* cm = member(root, "comment");
  if (cm && !cJSON_IsString(cm))
    return fail_key(c, "comment", 0, "expected a string, got %s", type_name(cm));

  if ((st = parse_segments(c, root, m, &L))) return st;
  if ((st = parse_shafts(c, root, m, &L))) return st;
  if ((st = parse_joints(c, root, m, &L))) return st;
  if ((st = parse_motors(c, root, m, &L))) return st;
  if ((st = parse_springs(c, root, m, &L))) return st;
  if ((st = parse_fluid(c, root, m))) return st;
  if ((st = get_int(c, root, "gauss_points", 0, DEF_GAUSS, &m->ngauss))) return st;
  if ((st = parse_quadrature(c, root, m))) return st;
  if ((st = parse_gait(c, root, m))) return st;

  /* the values: the library's rules, named by the file's keys. A centre of buoyancy without a
   * volume takes the neutral volume mass / density, computed once the rules passed with 0 there
   * (so that a density of 0 is blamed, not the infinite volume it would give) */
  lhModelFault fault;
  int *neutral = ctx_alloc(c, sizeof(int) * (size_t)m->nbody), any_neutral = 0;
  if (!neutral) return plain_fail(c, LH_ERR_NOMEM, 0, "out of memory");
  for (int j = 0; j <= m->njnt; j++)
    if (m->body_buoy[j] && isnan(m->body_volume[j]))
      m->body_volume[j] = 0, neutral[j] = any_neutral = 1;
  if (lh_model_validate(m, &fault)) return fault_fail(c, m, &L, &fault);
  for (int j = 0; j <= m->njnt; j++)
    if (neutral[j]) m->body_volume[j] = m->body_mass[j] / m->rho_f;
  if (any_neutral && lh_model_validate(m, &fault)) return fault_fail(c, m, &L, &fault);
  char ferr[LH_ERRLEN];
  if (lh_model_finalize(m, ferr, sizeof(ferr))) /* validated: cannot fail */
    return plain_fail(c, LH_ERR_MODEL, 0, "%s", ferr);
  if ((st = gait_laws_rule(c, root, m))) {
    m->finalized = 0;
    return st;
  }
  return LH_OK;
}

static void set_file(Ctx* c, const char* filename) {
  const char* f = filename ? filename : "<model>";
  size_t n = strlen(f), cap = sizeof(c->file) - 1;
  if (n <= cap) {
    memcpy(c->file, f, n + 1);
  } else {
    memcpy(c->file, "...", 3);
    memcpy(c->file + 3, f + n - (cap - 3), cap - 3 + 1);
  }
}

static int plain_fail(Ctx* c, int code, long line, const char* fmt, ...) {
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

int lh_model_load_json(const char* text, size_t len, const char* filename, lhModel** out, char* err,
                       size_t errlen) {
  if (out) *out = NULL;
  { /* strict JSON first (lh_json_check): cJSON alone accepts 022, 5., raw control bytes */
    char jerr[LH_ERRLEN];
    if (text && len <= IO_MAXBYTES && lh_json_check(text, len, jerr, sizeof(jerr)) != LH_OK) {
      if (err && errlen) snprintf(err, errlen, "%s:%s", filename ? filename : "<model>", jerr);
      return LH_ERR_PARSE;
    }
  }
  Ctx c;
  memset(&c, 0, sizeof(c));
  c.err = err;
  c.errlen = errlen;
  if (err && errlen) err[0] = 0;
  set_file(&c, filename);
  if (!out || (!text && len)) return plain_fail(&c, LH_ERR_ARG, 0, "no model or no text");
  if (len > IO_MAXBYTES)
    return plain_fail(&c, LH_ERR_PARSE, 0,
                      "%zu bytes is larger than the limit of %zu bytes (16 MiB)", len, IO_MAXBYTES);
  c.text = text;
  c.len = len;
  const char* nul = len ? memchr(text, 0, len) : NULL;
  if (nul)
    return plain_fail(&c, LH_ERR_PARSE, line_of(text, len, (size_t)(nul - text)),
                      "a NUL byte (this is not a text file)");
  if (start_of(text, len) >= len) return plain_fail(&c, LH_ERR_PARSE, 0, "the file is empty");
  /* a private NUL-terminated copy: cJSON never reads past it */
  char* buf = malloc(len + 1);
  if (!buf) return plain_fail(&c, LH_ERR_PARSE, 0, "out of memory");
  memcpy(buf, text, len);
  buf[len] = 0;
  const char* end = NULL;
  cJSON* root = cJSON_ParseWithLengthOpts(buf, len, &end, 0);
  size_t off = end && end >= buf && end <= buf + len ? (size_t)(end - buf) : len;
  if (!root) {
    free(buf);
    long line = line_of(text, len, off), col = 1;
    for (size_t i = off; i > 0 && text[i - 1] != '\n'; i--) col++;
    if (skip_ws(text, len, off + 1) >= len)
      return plain_fail(&c, LH_ERR_PARSE, line,
                        "column %ld: JSON syntax error at the end of the file (an object, array "
                        "or string is not closed?)",
                        col);
    char near[24];
    size_t k = 0;
    for (size_t i = off; i < len && k < 16 && text[i] != '\n'; i++)
      near[k++] = (unsigned char)text[i] >= 32 && (unsigned char)text[i] < 127 ? text[i] : '?';
    near[k] = 0;
    return plain_fail(&c, LH_ERR_PARSE, line, "column %ld: JSON syntax error near '%s'", col, near);
  }
  free(buf);
  size_t rest = skip_ws(text, len, off);
  if (rest < len) {
    cJSON_Delete(root);
    return plain_fail(&c, LH_ERR_PARSE, line_of(text, len, rest),
                      "text after the end of the top-level value");
  }
  lhModel* m = NULL;
  int st = parse_root(&c, root, &m);
  cJSON_Delete(root);
  ctx_free(&c);
  if (st) { /* a failed load leaves no model */
    lh_model_free(m);
    return st;
  }
  *out = m;
  return LH_OK;
}

static const char* file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

/* Only a regular file (symbolic links followed) of at most IO_MAXBYTES is read: a directory, FIFO,
 * device or socket is refused before any read (the open never blocks: O_NONBLOCK, then fstat), a
 * larger file before reading it (and a file that grows past the limit while read, after
 * IO_MAXBYTES + 1 bytes). */
int lh_model_load_file(const char* path, lhModel** out, char* err, size_t errlen) {
  if (out) *out = NULL;
  Ctx c;
  memset(&c, 0, sizeof(c));
  c.err = err;
  c.errlen = errlen;
  set_file(&c, path);
  if (!out || !path) return plain_fail(&c, LH_ERR_ARG, 0, "no model or no path");
  struct stat sb;
  if (stat(path, &sb) != 0) return plain_fail(&c, LH_ERR_IO, 0, "cannot open: %s", strerror(errno));
  if (!S_ISREG(sb.st_mode))
    return plain_fail(&c, LH_ERR_IO, 0, "is %s, not a regular file", file_kind(sb.st_mode));
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return plain_fail(&c, LH_ERR_IO, 0, "cannot open: %s", strerror(errno));
  int st = LH_OK;
  char* buf = NULL;
  size_t n = 0;
  if (fstat(fd, &sb) != 0) { /* the file that was opened, not the one stat saw */
    st = plain_fail(&c, LH_ERR_IO, 0, "cannot open: %s", strerror(errno));
  } else if (!S_ISREG(sb.st_mode)) {
    st = plain_fail(&c, LH_ERR_IO, 0, "is %s, not a regular file", file_kind(sb.st_mode));
  } else if (sb.st_size < 0 || (unsigned long long)sb.st_size > IO_MAXBYTES) {
    st =
        plain_fail(&c, LH_ERR_PARSE, 0, "%lld bytes is larger than the limit of %zu bytes (16 MiB)",
                   (long long)sb.st_size, IO_MAXBYTES);
  } else {
    size_t cap = (size_t)sb.st_size + 1; /* one more: a file that grew is seen to */
    buf = malloc(cap);
    if (!buf) st = plain_fail(&c, LH_ERR_IO, 0, "out of memory");
    while (st == LH_OK) {
      if (n == cap) {
        if (cap > IO_MAXBYTES) {
          st = plain_fail(&c, LH_ERR_PARSE, 0, "the file is larger than the limit of 16 MiB");
          break;
        }
        size_t nc = cap * 2 > IO_MAXBYTES + 1 ? IO_MAXBYTES + 1 : cap * 2;
        char* nb = realloc(buf, nc);
        if (!nb) {
          st = plain_fail(&c, LH_ERR_IO, 0, "out of memory");
          break;
        }
        buf = nb;
        cap = nc;
      }
      ssize_t got = read(fd, buf + n, cap - n);
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) st = plain_fail(&c, LH_ERR_IO, 0, "cannot read: %s", strerror(errno));
      if (got <= 0) break;
      n += (size_t)got;
    }
  }
  close(fd);
  if (st == LH_OK) st = lh_model_load_json(buf, n, path, out, err, errlen);
  free(buf);
  return st;
}

/* ---- writing ------------------------------------------------------------------------------- */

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

/* the shortest of %.15g..%.17g that reads back as x ("null" when not finite) */
static void fmt_num(char* out, size_t outlen, double x) {
  if (!isfinite(x)) {
    snprintf(out, outlen, "null");
    return;
  }
  for (int p = 15; p <= 17; p++) {
    snprintf(out, outlen, "%.*g", p, x);
    if (same(strtod(out, NULL), x)) return;
  }
}

static void put_num(Buf* b, double x) {
  char s[40];
  fmt_num(s, sizeof(s), x);
  put(b, "%s", s);
}

/* a number when all n values are the same double, else an array */
static void put_per(Buf* b, const char* key, const double* v, const int* idx, int n, int last) {
  int all = 1;
  for (int i = 1; i < n; i++) all &= same(v[idx[i]], v[idx[0]]);
  put(b, "    \"%s\": ", key);
  if (all) {
    put_num(b, v[idx[0]]);
  } else {
    put(b, "[");
    for (int i = 0; i < n; i++) {
      if (i) put(b, ", ");
      put_num(b, v[idx[i]]);
    }
    put(b, "]");
  }
  put(b, last ? "\n" : ",\n");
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
      fmt_num(out, outlen, d);
      return 1;
    }
  }
  double up = d0, dn = d0;
  for (int k = 0; k < 16; k++) {
    up = nextafter(up, INFINITY);
    dn = nextafter(dn, -INFINITY);
    if (same(up * M_PI / 180.0, amp)) return fmt_num(out, outlen, up), 1;
    if (same(dn * M_PI / 180.0, amp)) return fmt_num(out, outlen, dn), 1;
  }
  return 0;
}

char* lh_model_to_json(const lhModel* m) {
  if (!m || m->nmod < 1 || m->njnt < 1 || m->nbody != m->njnt + 1) return NULL;
  Layout L;
  if (make_layout(m, &L)) return NULL;
  Buf b = {malloc(4096), 0, 4096, 0};
  if (!b.p) {
    free_layout(&L);
    return NULL;
  }
  put(&b, "{\n  \"format\": \"" IO_FORMAT "\",\n  \"version\": %d,\n  \"name\": ", IO_VERSION);
  put_string(&b, m->name, sizeof(m->name));
  put(&b, ",\n  \"modules\": {\"count\": %d, \"kind\": ", m->nmod);
  int mixed = 0;
  for (int i = 1; i < m->nmod; i++) mixed |= m->mod_kind[i] != m->mod_kind[0];
  for (int i = 0; i < (mixed ? m->nmod : 1); i++) {
    int k = m->mod_kind[i];
    put(&b, "%s\"%s\"", i ? ", " : mixed ? "[" : "", k >= 0 && k < 3 ? kind_names[k] : "?");
  }
  put(&b, "%s},\n", mixed ? "]" : "");

  put(&b, "  \"segment\": {\n");
  put_per(&b, "length", m->body_length, L.seg, L.nseg, 0);
  put_per(&b, "mass", m->body_mass, L.seg, L.nseg, 0);
  put_per(&b, "first_moment", m->body_ms, L.seg, L.nseg, 0);
  put_per(&b, "inertia", m->body_inertia, L.seg, L.nseg, 0);
  put_per(&b, "height", m->body_height, L.seg, L.nseg, 0);
  {
    /* the 3-D keys only where they differ from the planar defaults (docs/3d.md) */
    int w = 0, ix = 0, iy = 0, buoy = 0;
    for (int i = 0; i < L.nseg; i++) {
      const int j = L.seg[i];
      w |= m->body_width[j] != 0, ix |= m->body_inertia_x[j] != 0;
      iy |= m->body_inertia_y[j] != 0, buoy |= m->body_buoy[j] != 0;
    }
    put_per(&b, "perimeter", m->body_perimeter, L.seg, L.nseg, !(w || ix || iy || buoy));
    if (w) put_per(&b, "width", m->body_width, L.seg, L.nseg, !(ix || iy || buoy));
    if (ix) put_per(&b, "inertia_x", m->body_inertia_x, L.seg, L.nseg, !(iy || buoy));
    if (iy) put_per(&b, "inertia_y", m->body_inertia_y, L.seg, L.nseg, !buoy);
    if (buoy) { /* volume and centre of every segment (a neutral one as m / rho_f at the centre
                   of mass) */
      double* vol = L.vol;
      for (int i = 0; i < L.nseg; i++) {
        const int j = L.seg[i];
        vol[j] = m->body_buoy[j] ? m->body_volume[j] : m->body_mass[j] / m->rho_f;
      }
      put_per(&b, "volume", vol, L.seg, L.nseg, 0);
      put(&b, "    \"centre_of_buoyancy\": [");
      for (int i = 0; i < L.nseg; i++) {
        const int j = L.seg[i];
        put(&b, "%s[", i ? ", " : "");
        for (int k = 0; k < 3; k++) {
          double v = m->body_buoy[j]                 ? m->body_cob[j][k]
                     : k == 0 && m->body_mass[j] > 0 ? m->body_ms[j] / m->body_mass[j]
                                                     : 0;
          if (k) put(&b, ", ");
          put_num(&b, v);
        }
        put(&b, "]");
      }
      put(&b, "]\n");
    }
  }
  put(&b, "  },\n");
  if (L.nshaft) {
    put(&b, "  \"shaft\": {\n");
    put_per(&b, "inertia", m->body_inertia, L.shaft, L.nshaft, 0);
    put_per(&b, "mass", m->body_mass, L.shaft, L.nshaft, 0);
    put_per(&b, "first_moment", m->body_ms, L.shaft, L.nshaft, 0);
    put_per(&b, "length", m->body_length, L.shaft, L.nshaft, 1);
    put(&b, "  },\n");
  }
  {
    int* jidx = L.jidx;
    for (int j = 1; j <= m->njnt; j++) jidx[j - 1] = j;
    int ax = 0;
    for (int j = 1; j <= m->njnt; j++)
      ax |= m->jnt_axis[j][0] != 0 || m->jnt_axis[j][1] != 0 ||
            (m->jnt_axis[j][2] != 1 && m->jnt_axis[j][2] != 0);
    put(&b, "  \"joint\": {\n");
    put_per(&b, "offset", m->jnt_offset, jidx, m->njnt, !ax);
    if (ax) {
      put(&b, "    \"axis\": [");
      for (int j = 1; j <= m->njnt; j++) {
        put(&b, "%s[", j > 1 ? ", " : "");
        for (int k = 0; k < 3; k++) {
          if (k) put(&b, ", ");
          put_num(&b, m->jnt_axis[j][k]);
        }
        put(&b, "]");
      }
      put(&b, "]\n");
    }
    put(&b, "  },\n");
  }
  put(&b, "  \"motor\": {\n");
  if (L.nmotor) {
    put_per(&b, "kp", m->jnt_kp, L.motor, L.nmotor, 0);
    put_per(&b, "kd", m->jnt_kd, L.motor, L.nmotor, 0);
  }
  put(&b, "    \"torque_limit\": ");
  put_num(&b, m->torque_limit);
  /* the servo's saturation only when on (files without it read back the same) */
  if (m->saturate) put(&b, ",\n    \"saturate\": true");
  if (m->speed_limit != 0) {
    put(&b, ",\n    \"speed_limit\": ");
    put_num(&b, m->speed_limit);
  }
  put(&b, "\n  },\n");
  if (L.nspring) {
    put(&b, "  \"spring\": {\n");
    put_per(&b, "ke", m->jnt_ke, L.spring, L.nspring, 0);
    put_per(&b, "de", m->jnt_de, L.spring, L.nspring, 1);
    put(&b, "  },\n");
  }
  put(&b, "  \"fluid\": {\"density\": ");
  put_num(&b, m->rho_f);
  put(&b, ", \"cm\": ");
  put_num(&b, m->cm);
  put(&b, ", \"cf\": ");
  put_num(&b, m->cf);
  put(&b, ", \"cd\": ");
  put_num(&b, m->cd);
  if (m->gravity != LH_GRAVITY) {
    put(&b, ", \"gravity\": ");
    put_num(&b, m->gravity);
  }
  put(&b, ",\n            \"terms\": [");
  for (int q = 0, first = 1; q < 3; q++)
    if (m->hydro & term_names[q].flag) {
      put(&b, "%s\"%s\"", first ? "" : ", ", term_names[q].name);
      first = 0;
    }
  put(&b, "]},\n  \"gauss_points\": %d, \"quadrature\": \"%s\",\n", m->ngauss,
      m->quadrature == LH_QUAD_EXACT ? "exact" : "gauss");
  const lhGait* g = &m->gait;
  char amp[40];
  put(&b, "  \"gait\": {\"freq\": ");
  put_num(&b, g->freq);
  if (amp_in_degrees(g->amp, amp, sizeof(amp))) {
    put(&b, ", \"amplitude_deg\": %s", amp);
  } else {
    put(&b, ", \"amplitude_rad\": ");
    put_num(&b, g->amp);
  }
  put(&b, ", \"waves\": ");
  put_num(&b, g->waves);
  put(&b, ", \"turn\": ");
  put_num(&b, g->turn);
  put(&b, ", \"ramp\": ");
  put_num(&b, g->ramp);
  put(&b, ",\n           \"controller\": \"%s\", \"cpg_w\": ", g->cpg ? "cpg" : "law");
  put_num(&b, g->cpg_w);
  put(&b, ", \"cpg_a\": ");
  put_num(&b, g->cpg_a);
  {
    static const char* k3[8] = {"pitch_amplitude_deg", "pitch_waves",        "pitch_offset_deg",
                                "pitch_phase_deg",     "roll_amplitude_deg", "roll_waves",
                                "roll_offset_deg",     "roll_phase_deg"};
    const double v3[8] = {g->pitch_amp, g->pitch_waves, g->pitch_offset, g->pitch_phase,
                          g->roll_amp,  g->roll_waves,  g->roll_offset,  g->roll_phase};
    for (int k = 0; k < 8; k++) {
      if (v3[k] == 0) continue;
      char s[40];
      put(&b, ",\n           \"%s\": ", k3[k]);
      if (k % 4 == 1)
        put_num(&b, v3[k]);
      else if (amp_in_degrees(v3[k], s, sizeof(s)))
        put(&b, "%s", s);
      else
        put_num(&b, v3[k] * 180.0 / M_PI);
    }
  }
  put(&b, "}\n}\n");
  free_layout(&L);
  if (b.oom) {
    free(b.p);
    return NULL;
  }
  return b.p;
}

/* ---- setting values by key (lh_model_set_values) ------------------------------------------ */

static void msgf(char* err, size_t errlen, const char* fmt, ...) {
  if (!err || !errlen) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, errlen, fmt, ap);
  va_end(ap);
}

/* The number of items of a per-item group of the file, or 0 for a group without items. */
static int group_items(const Layout* L, const lhModel* m, const char* group, size_t len) {
  static const char* const names[] = {"segment", "shaft", "joint", "motor", "spring"};
  const int counts[] = {L->nseg, L->nshaft, m->njnt, L->nmotor, L->nspring};
  for (int k = 0; k < 5; k++)
    if (strlen(names[k]) == len && !memcmp(names[k], group, len)) return counts[k];
  return 0;
}

/* The groups of numeric values of the file and their keys (parse_*). */
static const struct {
  const char* name;
  const char* const* keys;
} value_groups[] = {{"segment", segment_keys}, {"shaft", shaft_keys},   {"joint", joint_keys},
                    {"motor", motor_keys},     {"spring", spring_keys}, {"fluid", fluid_keys}};

/* A key of the file that the model's JSON leaves out, because its value is the default
 * (lh_model_to_json writes the 3-D keys, fluid.gravity and motor.speed_limit only when they
 * differ): added to g (the group) with the model's values, so that it can be set; *node is it.
 * LH_ERR_ARG, saying why, for a key the file does not have or one that is not numbers. */
static int absent_key(cJSON* g, const Layout* L, const lhModel* m, const char* key,
                      const char* group, const char* name, cJSON** node, char* err, size_t errlen) {
  const char* const* keys = NULL;
  for (size_t k = 0; k < sizeof(value_groups) / sizeof(value_groups[0]); k++)
    if (!strcmp(value_groups[k].name, group)) keys = value_groups[k].keys;
  int known = 0;
  for (const char* const* k = keys; k && *k; k++) known |= !strcmp(*k, name);
  if (!known) {
    msgf(err, errlen,
         "model key '%s': the model file has no key %s.%s (docs/model-format.md lists them)", key,
         group, name);
    return LH_ERR_ARG;
  }
  if (!cJSON_IsObject(g)) { /* "shaft", "spring": written when the model has such items */
    msgf(err, errlen, "model key '%s': this model has no %s", key,
         !strcmp(group, "shaft")    ? "shafts (no \"sea\" modules)"
         : !strcmp(group, "spring") ? "springs (no \"sea\" or \"passive\" modules)"
                                    : "such group");
    return LH_ERR_ARG;
  }
  cJSON* v = NULL;
  if (!strcmp(group, "fluid") && !strcmp(name, "gravity"))
    v = cJSON_CreateNumber(m->gravity);
  else if (!strcmp(group, "motor") && !strcmp(name, "speed_limit"))
    v = cJSON_CreateNumber(m->speed_limit);
  else if (!strcmp(group, "segment") && (!strcmp(name, "width") || !strcmp(name, "inertia_x") ||
                                         !strcmp(name, "inertia_y") || !strcmp(name, "volume"))) {
    /* one per segment: their values (0: the default: the height, the elliptic section's
     * inertias); the volume is absent only where no segment has buoyancy: each the neutral
     * mass / density (with its centre at the centre of mass, the loader's default) */
    v = cJSON_CreateArray();
    for (int i = 0; v && i < L->nseg; i++) {
      const int j = L->seg[i];
      const double x = !strcmp(name, "width")       ? m->body_width[j]
                       : !strcmp(name, "inertia_x") ? m->body_inertia_x[j]
                       : !strcmp(name, "inertia_y") ? m->body_inertia_y[j]
                                                    : m->body_mass[j] / m->rho_f;
      cJSON* e = cJSON_CreateNumber(x);
      if (!e || !cJSON_AddItemToArray(v, e)) {
        cJSON_Delete(e);
        cJSON_Delete(v);
        v = NULL;
      }
    }
  } else {
    /* joint.axis, segment.centre_of_buoyancy (vectors), motor.saturate (true/false) */
    msgf(err, errlen,
         "model key '%s': %s.%s is not a number or a list of numbers (set it in the model file)",
         key, group, name);
    return LH_ERR_ARG;
  }
  if (!v || !cJSON_AddItemToObject(g, name, v)) {
    cJSON_Delete(v);
    msgf(err, errlen, "out of memory");
    return LH_ERR_NOMEM;
  }
  *node = v;
  return LH_OK;
}

/* Set the number at key (a.b, a.b[i]) in the tree; an array without [i] gets v everywhere, and
 * a per-item value written once for all items is spread into an array first when [i] is given. */
static int set_key(cJSON* root, const Layout* L, const lhModel* m, const char* key, double v,
                   char* err, size_t errlen) {
  const char* dot = strchr(key, '.');
  const char* br = strchr(key, '[');
  if (!dot || dot == key || (br && br < dot)) {
    msgf(err, errlen, "model key '%s': not of the form group.key or group.key[i]", key);
    return LH_ERR_ARG;
  }
  char group[64], name[64];
  const size_t glen = (size_t)(dot - key);
  const char* name_end = br ? br : key + strlen(key);
  const size_t nlen = (size_t)(name_end - dot - 1);
  if (glen >= sizeof(group) || nlen == 0 || nlen >= sizeof(name) || memchr(dot + 1, '.', nlen)) {
    msgf(err, errlen, "model key '%s': not of the form group.key or group.key[i]", key);
    return LH_ERR_ARG;
  }
  memcpy(group, key, glen);
  group[glen] = 0;
  memcpy(name, dot + 1, nlen);
  name[nlen] = 0;
  long index = -1;
  if (br) {
    char* end = NULL;
    errno = 0;
    index = strtol(br + 1, &end, 10);
    if (end == br + 1 || errno || *end != ']' || end[1] || index < 0 || br[1] == '+' ||
        br[1] == '-') {
      msgf(err, errlen, "model key '%s': the item must be [i] with 0 <= i, at the end", key);
      return LH_ERR_ARG;
    }
  }
  cJSON* g = cJSON_GetObjectItemCaseSensitive(root, group);
  cJSON* node = cJSON_IsObject(g) ? cJSON_GetObjectItemCaseSensitive(g, name) : NULL;
  if (!node && strcmp(group, "gait") && strcmp(group, "modules")) {
    int st = absent_key(g, L, m, key, group, name, &node, err, errlen);
    if (st) return st;
  }
  if (!strcmp(group, "gait") || !strcmp(group, "modules")) {
    msgf(err, errlen, "model key '%s': the gait and the module layout are not model values%s", key,
         !strcmp(group, "gait") ? " (use the gait's own variables)" : "");
    return LH_ERR_ARG;
  }
  const int items = group_items(L, m, group, glen);
  if (cJSON_IsNumber(node) && index >= 0) {
    if (index >= items) {
      msgf(err, errlen, "model key '%s': item %ld out of range (%s has %d items)", key, index,
           group, items);
      return LH_ERR_ARG;
    }
    const double all = node->valuedouble;
    cJSON* arr = cJSON_CreateArray();
    for (int k = 0; arr && k < items; k++) {
      cJSON* x = cJSON_CreateNumber(all);
      if (!x || !cJSON_AddItemToArray(arr, x)) {
        cJSON_Delete(x);
        cJSON_Delete(arr);
        arr = NULL;
      }
    }
    if (!arr || !cJSON_ReplaceItemInObjectCaseSensitive(g, name, arr)) {
      cJSON_Delete(arr);
      msgf(err, errlen, "out of memory");
      return LH_ERR_NOMEM;
    }
    node = arr;
  }
  if (cJSON_IsNumber(node)) {
    cJSON_SetNumberValue(node, v);
    return LH_OK;
  }
  if (!cJSON_IsArray(node)) {
    msgf(err, errlen, "model key '%s': %s.%s is not a number or a list of numbers", key, group,
         name);
    return LH_ERR_ARG;
  }
  const int n = cJSON_GetArraySize(node);
  if (index >= n) {
    msgf(err, errlen, "model key '%s': item %ld out of range (%s.%s has %d items)", key, index,
         group, name, n);
    return LH_ERR_ARG;
  }
  for (int k = 0; k < n; k++) {
    cJSON* x = cJSON_GetArrayItem(node, k);
    if (!cJSON_IsNumber(x)) {
      msgf(err, errlen, "model key '%s': %s.%s is not a list of numbers", key, group, name);
      return LH_ERR_ARG;
    }
    if (index < 0 || k == index) cJSON_SetNumberValue(x, v);
  }
  return LH_OK;
}

/* Every number of the tree as the shortest text that reads back as its double (fmt_num, as the
 * writer): cJSON prints 15 digits whenever they read back within an ulp, so a value set (the
 * optimiser's) or kept would load 1 ulp away. Nonzero when out of memory. The tree is a model
 * file's: a few levels deep. */
static int exact_numbers(cJSON* node) {
  for (cJSON* it = node ? node->child : NULL; it;) {
    cJSON* next = it->next;
    if (cJSON_IsNumber(it)) {
      char s[40];
      fmt_num(s, sizeof(s), it->valuedouble);
      cJSON* raw = cJSON_CreateRaw(s);
      if (!raw) return 1;
      raw->string = it->string; /* the member's key moves to the new item */
      it->string = NULL;
      cJSON_ReplaceItemViaPointer(node, it, raw); /* (cannot fail: it is a child of node) */
    } else if (exact_numbers(it)) {
      return 1;
    }
    it = next;
  }
  return 0;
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
  char* text = lh_model_to_json(in);
  if (!text) {
    msgf(err, errlen, "out of memory");
    return LH_ERR_NOMEM;
  }
  cJSON* root = cJSON_Parse(text);
  free(text);
  if (!root) {
    msgf(err, errlen, "out of memory");
    return LH_ERR_NOMEM;
  }
  Layout L;
  if (make_layout(in, &L)) {
    cJSON_Delete(root);
    msgf(err, errlen, "out of memory");
    return LH_ERR_NOMEM;
  }
  int st = LH_OK;
  for (int k = 0; k < n && st == LH_OK; k++)
    st = set_key(root, &L, in, keys[k], values[k], err, errlen);
  free_layout(&L);
  if (st == LH_OK && exact_numbers(root)) st = LH_ERR_NOMEM;
  char* edited = st == LH_OK ? cJSON_PrintUnformatted(root) : NULL;
  cJSON_Delete(root);
  if (st != LH_OK) return st;
  if (!edited) {
    msgf(err, errlen, "out of memory");
    return LH_ERR_NOMEM;
  }
  char lerr[LH_ERRLEN];
  lhModel* m = NULL;
  st = lh_model_load_json(edited, strlen(edited), "<model>", &m, lerr, sizeof(lerr));
  cJSON_free(edited);
  if (st == LH_ERR_NOMEM) {
    msgf(err, errlen, "out of memory");
    return st;
  }
  if (st == LH_OK && lh_model_assign(out, m) != LH_OK) { /* out: another layout */
    lh_model_free(m);
    msgf(err, errlen, "lh_model_set_values: out has another layout than in (lh_model_copy(in))");
    return LH_ERR_ARG;
  }
  lh_model_free(m);
  if (st != LH_OK) {
    /* the loader names the key and the rule; drop its "<model>:LINE: " prefix */
    const char* p = lerr;
    if (!strncmp(p, "<model>:", 8)) p += 8;
    while (*p >= '0' && *p <= '9') p++;
    if (*p == ':') p++;
    while (*p == ' ') p++;
    msgf(err, errlen, "%s", p);
    return LH_ERR_MODEL;
  }
  return LH_OK;
}
