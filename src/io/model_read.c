/* SPDX-License-Identifier: MIT */
/* Reading model files (docs/model-format.md).
 *
 * Loading goes: size and NUL checks, strict JSON (lh_json_check), cJSON parse (syntax errors get a
 * line and column from the parse end), then a walk over the key table (model_keys.c) that rejects
 * unknown and duplicate keys, wrong types and arrays of the wrong length (the rules about the file
 * itself), lh_model_new (sized to the file's modules) and the fill of what the file gives (each
 * key's bit of lhModel.given set), then lh_spec_compile: the default rules for what it leaves out,
 * lh_model_validate (the library's one set of model rules: values, ranges, bounds) and
 * lh_model_finalize. A fault names an lhModel field and a body or joint; the table turns that back
 * into the file's key and item, so that every message is "FILE:LINE: KEY: rule" (model_parse.c
 * finds the line). */
#include "lighthill/io.h"
#include "model_keys.h"
#include "model_parse.h"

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

static const char* kind_names[3] = {"sea", "motor", "passive"};

/* *nmod and *kindsp (malloc'd, the caller frees it; NULL on failure) of the file's "modules" */
static int parse_modules(Ctx* c, const cJSON* root, int* nmod, int** kindsp) {
  *kindsp = NULL;
  static const char* const keys[] = {"count", "kind", "axis", NULL};
  const cJSON* mo;
  int st = jp_get_obj(c, root, "modules", 1, &mo);
  if (st) return st;
  jp_push(c, "modules");
  if ((st = jp_check_keys(c, mo, keys))) return st;
  int* kinds = NULL;
  const cJSON* kind = jp_member(mo, "kind");
  const cJSON* count = jp_member(mo, "count");
  int n = 0;
  if (count) {
    if (!cJSON_IsNumber(count))
      return jp_fail_key(c, "count", 0, "expected a number, got %s", jp_type_name(count));
    double x = count->valuedouble;
    if (!isfinite(x)) return jp_fail_key(c, "count", 0, "not a finite number");
    if (x != floor(x)) return jp_fail_key(c, "count", 0, "%.17g is not an integer", x);
    if (x < 1) return jp_fail_key(c, "count", 0, "%.17g: too few modules (at least 1)", x);
    if (x > LH_FILE_MAXMOD)
      return jp_fail_key(c, "count", 0, "%.17g: too many modules (at most %d)", x, LH_FILE_MAXMOD);
    n = (int)x;
  }
  if (kind && cJSON_IsArray(kind)) {
    int len = 0;
    for (const cJSON* e = kind->child; e; e = e->next) len++;
    if (!count) {
      if (len < 1) return jp_fail_key(c, "kind", 0, "too few modules (empty array)");
      if (len > LH_FILE_MAXMOD)
        return jp_fail_key(c, "kind", 0, "%d entries: too many modules (at most %d)", len,
                           LH_FILE_MAXMOD);
      n = len;
    } else if (len != n) {
      return jp_fail_key(c, "kind", 0,
                         "array of %d kinds, expected %d (one per module, as count says)", len, n);
    }
    if (!(kinds = malloc(sizeof(int) * (size_t)n)))
      return jp_plain_fail(c, LH_ERR_NOMEM, 0, "modules: out of memory");
    *kindsp = kinds;
    int i = 0;
    for (const cJSON* e = kind->child; e; e = e->next, i++) {
      if (!cJSON_IsString(e))
        return jp_fail_elem(c, "kind", i, "expected \"sea\", \"motor\" or \"passive\", got %s",
                            jp_type_name(e));
      int k = -1;
      for (int q = 0; q < 3; q++)
        if (!strcmp(e->valuestring, kind_names[q])) k = q;
      if (k < 0) return jp_fail_elem(c, "kind", i, "unknown kind (allowed: sea, motor, passive)");
      kinds[i] = k;
    }
  } else {
    if (!count)
      return jp_fail_key(c, "count", 0, "required key missing (or give kind as an array)");
    int k = LH_MODULE_SEA;
    if (kind) {
      if (!cJSON_IsString(kind))
        return jp_fail_key(c, "kind", 0, "expected a kind or an array of %d kinds, got %s", n,
                           jp_type_name(kind));
      k = -1;
      for (int q = 0; q < 3; q++)
        if (!strcmp(kind->valuestring, kind_names[q])) k = q;
      if (k < 0) return jp_fail_key(c, "kind", 0, "unknown kind (allowed: sea, motor, passive)");
    }
    if (!(kinds = malloc(sizeof(int) * (size_t)n)))
      return jp_plain_fail(c, LH_ERR_NOMEM, 0, "modules: out of memory");
    *kindsp = kinds;
    for (int i = 0; i < n; i++) kinds[i] = k;
  }
  jp_pop(c);
  *nmod = n;
  return LH_OK;
}

/* ---- the groups, by the key table ---------------------------------------------------------- */

/* how messages name the items of a per-item key */
static const char* items_of(int on) {
  switch (on) {
  case ON_SEGMENT:
    return "segment, head to tail";
  case ON_SHAFT:
    return "shaft, i.e. per \"sea\" module";
  case ON_JOINT:
    return "joint, head to tail";
  case ON_MOTOR:
    return "motor joint: \"sea\" and \"motor\" modules";
  case ON_SPRING:
    return "spring joint: \"sea\" and \"passive\" modules";
  case ON_XYZ:
    return "component x, y, z, m/s";
  default:
    return "module, head to tail";
  }
}

/* the keys of group (NULL: the top level, with the groups' names), NULL-terminated */
static void keys_of(const char* group, const char** out) {
  int n = 0;
  for (int r = 0; r < lh_key_count; r++) {
    const lhKeyRow* k = &lh_key_table[r];
    const char* name = NULL;
    if (group)
      name = k->group && !strcmp(k->group, group) ? k->key : NULL;
    else
      name = k->group ? k->group : k->key;
    if (!name) continue;
    int seen = 0;
    for (int i = 0; i < n; i++) seen |= !strcmp(out[i], name);
    if (!seen) out[n++] = name;
  }
  out[n] = NULL;
}

static const struct {
  const char* name;
  int flag;
} term_names[3] = {{"reactive", LH_HYDRO_REACTIVE},
                   {"caudal", LH_HYDRO_CAUDAL},
                   {"resistive", LH_HYDRO_RESISTIVE}};

static int read_terms(Ctx* c, const cJSON* g, lhModel* m) {
  const cJSON* t = jp_member(g, "terms");
  if (!t) return LH_OK;
  if (!cJSON_IsArray(t))
    return jp_fail_key(c, "terms", 0,
                       "expected an array of \"reactive\", \"caudal\", "
                       "\"resistive\", got %s",
                       jp_type_name(t));
  m->hydro = 0;
  int i = 0;
  for (const cJSON* e = t->child; e; e = e->next, i++) {
    if (!cJSON_IsString(e))
      return jp_fail_elem(c, "terms", i,
                          "expected \"reactive\", \"caudal\" or \"resistive\", got %s",
                          jp_type_name(e));
    int f = 0;
    for (int q = 0; q < 3; q++)
      if (!strcmp(e->valuestring, term_names[q].name)) f = term_names[q].flag;
    if (!f)
      return jp_fail_elem(c, "terms", i, "unknown term (allowed: reactive, caudal, resistive)");
    if (m->hydro & f) return jp_fail_elem(c, "terms", i, "term given twice");
    m->hydro |= f;
  }
  jp_note_given(c, "terms", GIVEN_ARRAY);
  lh_given_set(m->given, lh_key_find("fluid", "terms"));
  return LH_OK;
}

/* a per-item [x, y, z] (segment.centre_of_buoyancy) */
static int read_vec3(Ctx* c, const cJSON* g, lhModel* m, int row) {
  const lhKeyRow* k = &lh_key_table[row];
  const int n = lh_key_items(m, k->on);
  double(*v)[3] = malloc(sizeof(double[3]) * (size_t)(n > 0 ? n : 1));
  if (!v) return jp_plain_fail(c, LH_ERR_MODEL, 0, "out of memory");
  int given = 0;
  int st = jp_get_vec3_per(c, g, k->key, n, items_of(k->on), v, &given);
  if (st == LH_OK && given) {
    for (int i = 0, j = lh_key_next(m, k->on, -1); i < n; i++, j = lh_key_next(m, k->on, j))
      memcpy(m->body_cob[j], v[i], sizeof(v[i]));
    lh_given_set(m->given, row);
  }
  free(v);
  return st;
}

/* an axis per joint (joint.axis) or per module (modules.axis, for all of its joints) */
static int read_axes(Ctx* c, const cJSON* g, lhModel* m, int row, int* given) {
  const int per_module = lh_key_table[row].on == ON_MODULE;
  const int n = per_module ? m->nmod : m->njnt;
  double(*v)[3] = malloc(sizeof(double[3]) * (size_t)(n > 0 ? n : 1));
  if (!v) return jp_plain_fail(c, LH_ERR_MODEL, 0, "out of memory");
  int st = jp_get_axes(c, g, n, items_of(lh_key_table[row].on), v, given);
  if (st == LH_OK && *given) {
    for (int j = 1; j <= m->njnt; j++)
      memcpy(m->jnt_axis[j], v[per_module ? m->jnt_module[j] : j - 1], sizeof(v[0]));
    lh_given_set(m->given, row);
  }
  free(v);
  return st;
}

/* one number of the row (its bit set when given) */
static int read_one(Ctx* c, const cJSON* g, lhModel* m, int row) {
  const lhKeyRow* k = &lh_key_table[row];
  double x;
  int given;
  int st = jp_get_num(c, g, k->key, 0, 0, &x, &given);
  if (st || !given) return st;
  if (row == lh_key_find("gait", "amplitude_deg"))
    x = x * M_PI / 180.0;
  else if (k->type == KT_DEG)
    x *= M_PI / 180.0;
  *lh_key_slot(m, row, 0) = x;
  lh_given_set(m->given, row);
  return LH_OK;
}

/* Every key of the group, in the table's order: the numbers by the table, the others by type. */
static int read_rows(Ctx* c, const cJSON* g, lhModel* m, const char* group) {
  for (int r = 0; r < lh_key_count; r++) {
    const lhKeyRow* k = &lh_key_table[r];
    if (!k->group || strcmp(k->group, group)) continue;
    int st = LH_OK, given = 0;
    switch (k->type) {
    case KT_NUMBER:
    case KT_DEG:
      if (k->on != ON_NONE) {
        st = jp_get_per(c, g, m, r, k->rule == R_REQUIRED, items_of(k->on));
        break;
      }
      st = read_one(c, g, m, r);
      if (!st && k->alias >= 0 && jp_member(g, k->key) && jp_member(g, lh_key_table[k->alias].key))
        return jp_fail_key(c, k->key, 0, "give %s or %s, not both", lh_key_table[k->alias].key,
                           k->key);
      break;
    case KT_VEC3:
      st = read_vec3(c, g, m, r);
      break;
    case KT_AXIS:
      st = read_axes(c, g, m, r, &given);
      break;
    case KT_TERMS:
      st = read_terms(c, g, m);
      break;
    case KT_BOOL: { /* motor.saturate */
      const cJSON* v = jp_member(g, k->key);
      if (!v) break;
      if (!cJSON_IsBool(v))
        return jp_fail_key(c, k->key, 0, "expected true or false, got %s", jp_type_name(v));
      m->saturate = cJSON_IsTrue(v) ? 1 : 0;
      jp_note_given(c, k->key, GIVEN_SCALAR);
      lh_given_set(m->given, r);
      break;
    }
    case KT_CHOICE: { /* gait.controller, environment.start */
      const cJSON* v = jp_member(g, k->key);
      if (!v) break;
      if (!strcmp(k->key, "start")) { /* docs/conventions.md, Currents */
        if (!cJSON_IsString(v))
          return jp_fail_key(c, k->key, 0, "expected \"water\" or \"ground\", got %s",
                             jp_type_name(v));
        if (!strcmp(v->valuestring, "water"))
          m->start_ground = 0;
        else if (!strcmp(v->valuestring, "ground"))
          m->start_ground = 1;
        else
          return jp_fail_key(c, k->key, 0, "unknown start (allowed: water, ground)");
        lh_given_set(m->given, r);
        break;
      }
      if (!cJSON_IsString(v))
        return jp_fail_key(c, k->key, 0, "expected \"law\" or \"cpg\", got %s", jp_type_name(v));
      if (!strcmp(v->valuestring, "law"))
        m->gait.cpg = 0;
      else if (!strcmp(v->valuestring, "cpg"))
        m->gait.cpg = 1;
      else
        return jp_fail_key(c, k->key, 0, "unknown controller (allowed: law, cpg)");
      lh_given_set(m->given, r);
      break;
    }
    default:
      break;
    }
    if (st) return st;
  }
  return LH_OK;
}

/* A group object of the file: required when it has a required key with items (segment; shaft,
 * motor, spring when the model has such joints or bodies); a shaft or spring group for none is
 * refused. */
static int parse_group(Ctx* c, const cJSON* root, lhModel* m, const char* group) {
  int required = 0, on = ON_NONE;
  for (int r = 0; r < lh_key_count; r++) {
    const lhKeyRow* k = &lh_key_table[r];
    if (!k->group || strcmp(k->group, group)) continue;
    if (k->rule == R_REQUIRED && lh_key_items(m, k->on) > 0) required = 1;
    if (on == ON_NONE) on = k->on;
  }
  const cJSON* g;
  int st = jp_get_obj(c, root, group, required, &g);
  if (st || !g) return st;
  jp_push(c, group);
  if (on == ON_SHAFT && lh_key_items(m, on) == 0)
    return jp_fail(c, "this model has no shafts (no \"sea\" modules)");
  if (on == ON_SPRING && lh_key_items(m, on) == 0)
    return jp_fail(c, "this model has no springs (no \"sea\" or \"passive\" modules)");
  const char* keys[64];
  keys_of(group, keys);
  if ((st = jp_check_keys(c, g, keys))) return st;
  if ((st = read_rows(c, g, m, group))) return st;
  jp_pop(c);
  return LH_OK;
}

/* the joints: joint.offset and joint.axis, or modules.axis (one axis per module for all of its
 * joints) */
static int parse_joints(Ctx* c, const cJSON* root, lhModel* m) {
  int st = parse_group(c, root, m, "joint");
  if (st) return st;
  const cJSON* mo = jp_member(root, "modules");
  if (mo && jp_member(mo, "axis")) {
    jp_push(c, "modules");
    const cJSON* g = jp_member(root, "joint");
    if (g && jp_member(g, "axis"))
      return jp_fail_key(c, "axis", 0, "give joint.axis or modules.axis, not both");
    int given = 0;
    if ((st = read_axes(c, mo, m, lh_key_find("modules", "axis"), &given))) return st;
    jp_pop(c);
  }
  return LH_OK;
}

/* ---- a fault of lh_model_validate, named as the file's key --------------------------------- */

/* "FILE:LINE: KEY: rule" for the fault f of the model m that the file filled: the row of the
 * table with f's field for the item's kind (body j is item lh_key_item_of_body of segment or
 * shaft; joint j is joint.offset[j-1] and its item of motor or spring). */
static int fault_fail(Ctx* c, const lhModel* m, const lhModelFault* f) {
  int body = f->body >= 0 && f->body < m->nbody ? f->body : -1;
  int jnt = f->joint >= 1 && f->joint <= m->njnt ? f->joint : -1;
  int on = ON_NONE, item = -1, jitem = -1;
  if (body >= 0) {
    item = lh_key_item_of_body(m, body, &on);
  } else if (jnt >= 0) {
    item = lh_key_item_of_joint(m, jnt, &on);
    jitem = jnt - 1;
  }
  c->depth = 0;
  if (!strcmp(f->field, "jnt_axis") && jnt >= 0 && jp_how_given(c, "modules", "axis")) {
    jp_push(c, "modules"); /* the axis came from the module's entry */
    return jp_how_given(c, "modules", "axis") == GIVEN_ARRAY
               ? jp_fail_elem(c, "axis", m->jnt_module[jnt], "%s", f->rule)
               : jp_fail_key(c, "axis", 0, "%s", f->rule);
  }
  for (int r = 0; r < lh_key_count; r++) {
    const lhKeyRow* row = &lh_key_table[r];
    if (!row->field || row->alias >= 0 || strcmp(row->field, f->field)) continue;
    int k = row->on, idx = item;
    if (k == ON_JOINT && jnt >= 0)
      idx = jitem;
    else if (k != on && k != ON_XYZ)
      continue;
    const char *group = row->group, *key = row->key;
    if (!strcmp(f->field, "gait.amp") && jp_how_given(c, group, "amplitude_rad"))
      key = "amplitude_rad";
    int how = jp_how_given(c, group, key);
    const char* dflt = how == GIVEN_NONE ? " (key not given: the default)" : "";
    if (group) jp_push(c, group);
    if (k != ON_NONE && k != ON_XYZ && how != GIVEN_SCALAR)
      return jp_fail_elem(c, key, idx, "%s%s", f->rule, dflt);
    return jp_fail_key(c, key, 0, "%s%s", f->rule, dflt);
  }
  /* a rule about what the file cannot give (the layout, a derived constant): the whole message */
  if (c->err && c->errlen) snprintf(c->err, c->errlen, "%s: %s", c->file, f->msg);
  return LH_ERR_MODEL;
}

/* "quadrature": "gauss" (default) | "exact": how the lateral resistive integrals are computed. */
static int parse_quadrature(Ctx* c, const cJSON* root, lhModel* m) {
  const cJSON* q = jp_member(root, "quadrature");
  if (!q) return LH_OK;
  if (!cJSON_IsString(q))
    return jp_fail_key(c, "quadrature", 0, "expected \"gauss\" or \"exact\", got %s",
                       jp_type_name(q));
  if (!strcmp(q->valuestring, "gauss"))
    m->quadrature = LH_QUAD_GAUSS;
  else if (!strcmp(q->valuestring, "exact"))
    m->quadrature = LH_QUAD_EXACT;
  else
    return jp_fail_key(c, "quadrature", 0, "unknown quadrature (allowed: gauss, exact)");
  lh_given_set(m->given, lh_key_find(NULL, "quadrature"));
  return LH_OK;
}

/* gait.pitch_* (gait.roll_*) only for a model with pitch (roll) motors, as the CLI's --pitch-*
 * (--roll-*): a motor follows the law of the largest component of its unit joint axis (z: yaw,
 * y: pitch, x: roll; ties to yaw, then pitch; docs/3d.md, Gaits), so on a model without one the
 * values would be ignored. After lh_model_finalize (the unit axes). */
static int gait_laws_rule(Ctx* c, const cJSON* root, const lhModel* m) {
  static const char* k3[14] = {"pitch_amplitude_deg",
                               "pitch_waves",
                               "pitch_offset_deg",
                               "pitch_phase_deg",
                               "cpg_pitch_amplitude_deg",
                               "cpg_pitch_lag_deg",
                               "cpg_pitch_offset_deg",
                               "roll_amplitude_deg",
                               "roll_waves",
                               "roll_offset_deg",
                               "roll_phase_deg",
                               "cpg_roll_amplitude_deg",
                               "cpg_roll_lag_deg",
                               "cpg_roll_offset_deg"};
  const cJSON* g = jp_member(root, "gait");
  if (!g) return LH_OK;
  int nlaw[2] = {0, 0}; /* pitch motors, roll motors */
  for (int j = 1; j <= m->njnt; j++) {
    const double x = fabs(m->jnt_a[j][0]), y = fabs(m->jnt_a[j][1]), z = fabs(m->jnt_a[j][2]);
    nlaw[0] += m->jnt_motor[j] && y > z && y >= x;
    nlaw[1] += m->jnt_motor[j] && x > z && x > y;
  }
  for (int k = 0; k < 14; k++)
    if (!nlaw[k / 7] && jp_member(g, k3[k])) {
      c->depth = 0;
      jp_push(c, "gait");
      return jp_fail_key(c, k3[k], 0,
                         "the model has no %s motor (no motor joint's axis is mostly along %s; "
                         "docs/3d.md, Gaits): remove the key",
                         k < 7 ? "pitch" : "roll", k < 7 ? "y" : "x");
    }
  return LH_OK;
}
/* The model of the file: *out gets it as soon as it is allocated (the caller frees it if this
 * fails). */
static int parse_root(Ctx* c, const cJSON* root, lhModel** out) {
  const char* keys[64];
  keys_of(NULL, keys);
  int st;
  c->depth = 0;
  if (!cJSON_IsObject(root))
    return jp_fail(c, "the top level must be an object {...}, got %s", jp_type_name(root));
  /* a wrong format or version first (a newer file may have keys this build does not know), then
   * unknown keys (a misspelt "format" gets a suggestion), then the header's presence */
  const cJSON* f = jp_member(root, "format");
  if (f && (!cJSON_IsString(f) || strcmp(f->valuestring, IO_FORMAT)))
    return jp_fail_key(c, "format", 0, "must be \"" IO_FORMAT "\"");
  int version = IO_VERSION;
  if ((st = jp_get_int(c, root, "version", 0, IO_VERSION, &version))) return st;
  if (version != IO_VERSION)
    return jp_fail_key(c, "version", 0, "version %d is not supported (this build reads %d)",
                       version, IO_VERSION);
  if ((st = jp_check_keys(c, root, keys))) return st;
  if (!f)
    return jp_fail_key(c, "format", 0,
                       "required key missing (a model file starts with \"format\": \"" IO_FORMAT
                       "\", \"version\": %d)",
                       IO_VERSION);
  if (!jp_member(root, "version")) return jp_fail_key(c, "version", 0, "required key missing");

  int nmod = 0, *kinds = NULL;
  st = parse_modules(c, root, &nmod, &kinds);
  if (st) {
    free(kinds);
    return st;
  }
  char lerr[LH_ERRLEN];
  st = lh_model_new(nmod, kinds, out, lerr, sizeof(lerr)); /* a clear spec */
  free(kinds);
  if (st)
    return st == LH_ERR_NOMEM ? jp_plain_fail(c, st, 0, "%s", lerr)
                              : jp_fail_key(c, "modules", 0, "%s", lerr);
  lhModel* m = *out; /* (the caller frees it on failure) */

  const cJSON* nm = jp_member(root, "name");
  if (nm) {
    if (!cJSON_IsString(nm))
      return jp_fail_key(c, "name", 0, "expected a string, got %s", jp_type_name(nm));
    size_t n = strlen(nm->valuestring);
    if (n >= sizeof(m->name))
      return jp_fail_key(c, "name", 0, "%zu bytes is too long (at most %zu)", n,
                         sizeof(m->name) - 1);
    int ctl = 0;
    size_t bad = jp_bad_text((const unsigned char*)nm->valuestring, n, &ctl);
    if (bad < n && ctl)
      return jp_fail_key(c, "name", 0, "control characters are not allowed (byte %zu)", bad);
    if (bad < n) return jp_fail_key(c, "name", 0, "not valid UTF-8 (byte %zu)", bad);
    memset(m->name, 0, sizeof(m->name));
    memcpy(m->name, nm->valuestring, n);
    lh_given_set(m->given, lh_key_find(NULL, "name"));
  }
  const cJSON* cm = jp_member(root, "comment");
  if (cm && !cJSON_IsString(cm))
    return jp_fail_key(c, "comment", 0, "expected a string, got %s", jp_type_name(cm));

  if ((st = parse_group(c, root, m, "segment"))) return st;
  if ((st = parse_group(c, root, m, "shaft"))) return st;
  if ((st = parse_joints(c, root, m))) return st;
  if ((st = parse_group(c, root, m, "motor"))) return st;
  if ((st = parse_group(c, root, m, "spring"))) return st;
  if ((st = parse_group(c, root, m, "fluid"))) return st;
  if ((st = jp_get_int(c, root, "gauss_points", 0, 6, &m->ngauss))) return st;
  if (jp_member(root, "gauss_points")) lh_given_set(m->given, lh_key_find(NULL, "gauss_points"));
  if ((st = parse_quadrature(c, root, m))) return st;
  if ((st = parse_group(c, root, m, "gait"))) return st;
  if ((st = parse_group(c, root, m, "environment"))) return st;

  /* what the file leaves out by the default rules, then the values: the library's rules, named
   * by the file's keys (lh_spec_compile: derive, validate, finalize) */
  lhModelFault fault;
  if (lh_spec_compile(m, &fault)) return fault_fail(c, m, &fault);
  if ((st = gait_laws_rule(c, root, m))) {
    m->finalized = 0;
    return st;
  }
  return LH_OK;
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
  jp_set_file(&c, filename);
  if (!out || (!text && len)) return jp_plain_fail(&c, LH_ERR_ARG, 0, "no model or no text");
  if (len > IO_MAXBYTES)
    return jp_plain_fail(&c, LH_ERR_PARSE, 0,
                         "%zu bytes is larger than the limit of %zu bytes (16 MiB)", len,
                         IO_MAXBYTES);
  c.text = text;
  c.len = len;
  const char* nul = len ? memchr(text, 0, len) : NULL;
  if (nul)
    return jp_plain_fail(&c, LH_ERR_PARSE, jp_line_of(text, len, (size_t)(nul - text)),
                         "a NUL byte (this is not a text file)");
  if (jp_start_of(text, len) >= len) return jp_plain_fail(&c, LH_ERR_PARSE, 0, "the file is empty");
  /* a private NUL-terminated copy: cJSON never reads past it */
  char* buf = malloc(len + 1);
  if (!buf) return jp_plain_fail(&c, LH_ERR_PARSE, 0, "out of memory");
  memcpy(buf, text, len);
  buf[len] = 0;
  const char* end = NULL;
  cJSON* root = cJSON_ParseWithLengthOpts(buf, len, &end, 0);
  size_t off = end && end >= buf && end <= buf + len ? (size_t)(end - buf) : len;
  if (!root) {
    free(buf);
    long line = jp_line_of(text, len, off), col = 1;
    for (size_t i = off; i > 0 && text[i - 1] != '\n'; i--) col++;
    if (jp_skip_ws(text, len, off + 1) >= len)
      return jp_plain_fail(&c, LH_ERR_PARSE, line,
                           "column %ld: JSON syntax error at the end of the file (an object, array "
                           "or string is not closed?)",
                           col);
    char near[24];
    size_t k = 0;
    for (size_t i = off; i < len && k < 16 && text[i] != '\n'; i++)
      near[k++] = (unsigned char)text[i] >= 32 && (unsigned char)text[i] < 127 ? text[i] : '?';
    near[k] = 0;
    return jp_plain_fail(&c, LH_ERR_PARSE, line, "column %ld: JSON syntax error near '%s'", col,
                         near);
  }
  free(buf);
  size_t rest = jp_skip_ws(text, len, off);
  if (rest < len) {
    cJSON_Delete(root);
    return jp_plain_fail(&c, LH_ERR_PARSE, jp_line_of(text, len, rest),
                         "text after the end of the top-level value");
  }
  lhModel* m = NULL;
  int st = parse_root(&c, root, &m);
  cJSON_Delete(root);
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
  jp_set_file(&c, path);
  if (!out || !path) return jp_plain_fail(&c, LH_ERR_ARG, 0, "no model or no path");
  struct stat sb;
  if (stat(path, &sb) != 0)
    return jp_plain_fail(&c, LH_ERR_IO, 0, "cannot open: %s", strerror(errno));
  if (!S_ISREG(sb.st_mode))
    return jp_plain_fail(&c, LH_ERR_IO, 0, "is %s, not a regular file", file_kind(sb.st_mode));
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return jp_plain_fail(&c, LH_ERR_IO, 0, "cannot open: %s", strerror(errno));
  int st = LH_OK;
  char* buf = NULL;
  size_t n = 0;
  if (fstat(fd, &sb) != 0) { /* the file that was opened, not the one stat saw */
    st = jp_plain_fail(&c, LH_ERR_IO, 0, "cannot open: %s", strerror(errno));
  } else if (!S_ISREG(sb.st_mode)) {
    st = jp_plain_fail(&c, LH_ERR_IO, 0, "is %s, not a regular file", file_kind(sb.st_mode));
  } else if (sb.st_size < 0 || (unsigned long long)sb.st_size > IO_MAXBYTES) {
    st = jp_plain_fail(&c, LH_ERR_PARSE, 0,
                       "%lld bytes is larger than the limit of %zu bytes (16 MiB)",
                       (long long)sb.st_size, IO_MAXBYTES);
  } else {
    size_t cap = (size_t)sb.st_size + 1; /* one more: a file that grew is seen to */
    buf = malloc(cap);
    if (!buf) st = jp_plain_fail(&c, LH_ERR_IO, 0, "out of memory");
    while (st == LH_OK) {
      if (n == cap) {
        if (cap > IO_MAXBYTES) {
          st = jp_plain_fail(&c, LH_ERR_PARSE, 0, "the file is larger than the limit of 16 MiB");
          break;
        }
        size_t nc = cap * 2 > IO_MAXBYTES + 1 ? IO_MAXBYTES + 1 : cap * 2;
        char* nb = realloc(buf, nc);
        if (!nb) {
          st = jp_plain_fail(&c, LH_ERR_IO, 0, "out of memory");
          break;
        }
        buf = nb;
        cap = nc;
      }
      ssize_t got = read(fd, buf + n, cap - n);
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) st = jp_plain_fail(&c, LH_ERR_IO, 0, "cannot read: %s", strerror(errno));
      if (got <= 0) break;
      n += (size_t)got;
    }
  }
  close(fd);
  if (st == LH_OK) st = lh_model_load_json(buf, n, path, out, err, errlen);
  free(buf);
  return st;
}