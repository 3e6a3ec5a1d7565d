/* SPDX-License-Identifier: MIT */
/* The spec and the compiled model (docs/api.md, Spec and compiled model): lh_model_set_values
 * derives again what the spec leaves to the default rules (a segment's length moves the joints
 * behind it unless their offsets were given), bit for bit as the model file edited by hand; the
 * writer writes only what was given or differs from its rule; lh_model_get_value and the other
 * accessors; the key table against docs/model-format.md. Usage: test_model_spec SOURCE_DIR */
#include "check.h"
#include "io/model_keys.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char src[2048];

static char* slurp(const char* rel) {
  char path[4096];
  snprintf(path, sizeof(path), "%s/%s", src, rel);
  FILE* f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char* s = malloc((size_t)n + 1);
  if (s && fread(s, 1, (size_t)n, f) != (size_t)n) n = 0;
  if (s) s[n] = 0;
  fclose(f);
  return s;
}

/* text with the first occurrence of from (after the first occurrence of after) replaced by to */
static char* edit(const char* text, const char* after, const char* from, const char* to) {
  const char* a = strstr(text, after);
  const char* p = a ? strstr(a, from) : NULL;
  if (!p) return NULL;
  size_t n = strlen(text), nf = strlen(from), nt = strlen(to);
  char* s = malloc(n - nf + nt + 1);
  memcpy(s, text, (size_t)(p - text));
  memcpy(s + (p - text), to, nt);
  memcpy(s + (p - text) + nt, p + nf, n - (size_t)(p - text) - nf + 1);
  return s;
}

static double speed_of(const lhModel* m) {
  lhData* d = lh_data_new(m);
  lhRunOpts o = lh_run_opts_default();
  o.duration = 4;
  lhResult r;
  int st = d ? lh_run(m, d, &m->gait, &o, &r) : LH_ERR_NOMEM;
  lh_data_free(d);
  return st ? NAN : r.speed;
}

/* set_values of one length on a shipped model = the file with that length, bit for bit */
static void test_length_moves_joints(const char* rel, const char* from, const char* to, double v,
                                     double length) {
  static lhModel *m, *a, *b;
  char err[LH_ERRLEN];
  char path[4096];
  snprintf(path, sizeof(path), "%s/%s", src, rel);
  CHECK_TRUE(tm_load_file(&m, path, err, sizeof(err)) == LH_OK, "%s: %s", rel, err);
  if (!m) return;
  tm_copy(&a, m);
  const char* key = "segment.length[1]";
  int st = lh_model_set_values(m, 1, &key, &v, a, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "%s: set_values: %s", rel, err);
  char* text = slurp(rel);
  char* hand = text ? edit(text, "\"length\"", from, to) : NULL;
  CHECK_TRUE(hand != NULL, "%s: edit", rel);
  if (!hand || st) return;
  st = tm_load_json(&b, hand, strlen(hand), "edited", err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "%s edited by hand: %s", rel, err);
  if (st) return;
  CHECK_TRUE(fabs(a->total_length - length) < 1e-12, "%s: length %.17g m after set_values, not %g",
             rel, a->total_length, length);
  /* segment item 1 is body 2; its motor joint 3 sits at its end, the spring joint 4 behind the
   * shaft */
  CHECK_TRUE(a->jnt_offset[3] == v && a->jnt_offset[4] == 0 && a->jnt_offset[5] == 0.097,
             "%s: the joints behind segment 1 moved (%g)", rel, a->jnt_offset[3]);
  CHECK_TRUE(lh_model_equal(a, b), "%s: set_values and the hand-edited file differ", rel);
  const double sa = speed_of(a), sb = speed_of(b), s0 = speed_of(m);
  CHECK_TRUE(!memcmp(&sa, &sb, sizeof(sa)) && sa != s0,
             "%s: speed %.17g vs %.17g by hand (%g before)", rel, sa, sb, s0);
  printf("  %-22s segment.length[1] = %g: %.3f m, speed %.3f m/s (before: %.3f m, %.3f m/s)\n", rel,
         v, a->total_length, sa, m->total_length, s0);
  free(text);
  free(hand);
}

/* offsets given explicitly stay where they were */
static void test_given_offsets_stay(void) {
  static lhModel *m, *a;
  char err[LH_ERRLEN];
  char* text = slurp("models/eel12.json");
  char* t = text ? edit(text, "\"shaft\"", "\"shaft\": {\"inertia\": 2.2e-3},",
                        "\"shaft\": {\"inertia\": 2.2e-3}, \"joint\": {\"offset\": [0.097, 0, "
                        "0.097, 0, 0.097, 0, 0.097, 0, 0.097, 0, 0.097, 0, 0.097, 0, 0.097, 0, "
                        "0.097, 0, 0.097, 0, 0.097, 0, 0.097, 0]},")
                 : NULL;
  CHECK_TRUE(t && tm_load_json(&m, t, strlen(t), "offsets", err, sizeof(err)) == LH_OK,
             "offsets given: %s", err);
  if (!m) return;
  tm_copy(&a, m);
  const char* key = "segment.length[1]";
  const double v = 0.2;
  CHECK_TRUE(lh_model_set_values(m, 1, &key, &v, a, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(a->jnt_offset[3] == 0.097 && a->total_length == m->total_length,
             "given offsets kept: %g, length %g", a->jnt_offset[3], a->total_length);
  char* js = lh_model_to_json(a);
  CHECK_TRUE(js && strstr(js, "\"offset\""), "given offsets written back");
  free(js);
  free(text);
  free(t);
}

/* model show of a minimal file: the same model, and no derived values added */
static void test_minimal_show(void) {
  static const char* minimal =
      "{\"format\": \"lighthill-model\", \"version\": 1, \"modules\": {\"count\": 3},\n"
      " \"segment\": {\"length\": 0.1, \"mass\": 0.2, \"height\": 0.05, \"perimeter\": 0.2},\n"
      " \"shaft\": {\"inertia\": 0.002}, \"motor\": {\"kp\": 50, \"kd\": 0.25},\n"
      " \"spring\": {\"ke\": 1.5}}\n";
  static lhModel *m, *back;
  char err[LH_ERRLEN];
  CHECK_TRUE(tm_load_json(&m, minimal, strlen(minimal), "min", err, sizeof(err)) == LH_OK,
             "minimal: %s", err);
  if (!m) return;
  char* js = lh_model_to_json(m);
  CHECK_TRUE(js && tm_load_json(&back, js, strlen(js), "shown", err, sizeof(err)) == LH_OK,
             "shown: %s", err);
  CHECK_TRUE(js && lh_model_equal(m, back), "show round-trips bitwise");
  static const char* derived[] = {"offset", "first_moment", "\"inertia\": [", "fluid",
                                  "gait",   "gauss_points", "name",           "\"de\""};
  for (size_t k = 0; js && k < sizeof(derived) / sizeof(derived[0]); k++)
    CHECK_TRUE(!strstr(js, derived[k]), "show adds nothing derived or default: %s in\n%s",
               derived[k], js);
  free(js);
  /* the built-in AmphiBot III's spec is models/amphibot3.json's: the same file */
  lhModel* a = NULL;
  tm_amphibot3(&a);
  char path[4096];
  snprintf(path, sizeof(path), "%s/models/amphibot3.json", src);
  CHECK_TRUE(tm_load_file(&m, path, err, sizeof(err)) == LH_OK, "%s", err);
  char *ja = lh_model_to_json(a), *jf = m ? lh_model_to_json(m) : NULL;
  CHECK_TRUE(ja && jf && !strcmp(ja, jf) && !strstr(ja, "offset"),
             "the built-in is written as models/amphibot3.json:\n%s\n%s", ja, jf);
  free(ja);
  free(jf);
  lh_model_free(a);
}

static void test_accessors(void) {
  static lhModel* m;
  char err[LH_ERRLEN];
  char path[4096];
  snprintf(path, sizeof(path), "%s/models/eel3d.json", src);
  CHECK_TRUE(tm_load_file(&m, path, err, sizeof(err)) == LH_OK, "%s", err);
  if (!m) return;
  CHECK_TRUE(!strcmp(lh_model_name(m), "eel3d"), "name %s", lh_model_name(m));
  lhGait g = lh_model_gait(m);
  CHECK_TRUE(!memcmp(&g, &m->gait, sizeof(g)), "gait");
  double v = 0;
  CHECK_TRUE(lh_model_get_value(m, "segment.length[12]", &v, err, sizeof(err)) == LH_OK && v == 0.2,
             "segment.length[12] = %g (%s)", v, err);
  CHECK_TRUE(lh_model_get_value(m, "segment.length", &v, err, sizeof(err)) == LH_ERR_ARG &&
                 strstr(err, "differ"),
             "items differ: %s", err);
  CHECK_TRUE(lh_model_get_value(m, "segment.height", &v, err, sizeof(err)) == LH_OK && v == 0.057,
             "one value for all: %g", v);
  CHECK_TRUE(lh_model_get_value(m, "fluid.cd", &v, err, sizeof(err)) == LH_OK && v == 1.75, "cd");
  CHECK_TRUE(lh_model_get_value(m, "gait.freq", &v, err, sizeof(err)) == LH_OK && v == 1, "freq");
  CHECK_TRUE(lh_model_get_value(m, "joint.offset[1]", &v, err, sizeof(err)) == LH_OK && v == 0.097,
             "a derived offset: %g", v);
  CHECK_TRUE(lh_model_get_value(m, "segment.volume[0]", &v, err, sizeof(err)) == LH_OK &&
                 v == m->body_volume[0],
             "volume");
  static const char* bad[] = {"joint.axis[0]", "fluid.cd[0]", "segment.length[13]",
                              "shaft.mass",    "nope.x",      "fluid"};
  for (size_t k = 0; k < sizeof(bad) / sizeof(bad[0]); k++)
    CHECK_TRUE(lh_model_get_value(m, bad[k], &v, err, sizeof(err)) == LH_ERR_ARG &&
                   strstr(err, bad[k]),
               "%s refused: %s", bad[k], err);
  double axis[3];
  CHECK_TRUE(lh_model_joint_axis(m, 2, axis) == LH_OK && axis[1] == 1 && axis[2] == 0,
             "joint 2's axis is pitch: %g %g %g", axis[0], axis[1], axis[2]);
  CHECK_TRUE(lh_model_joint_axis(m, 0, axis) == LH_ERR_ARG, "joint 0 refused");
  CHECK_TRUE(lh_model_motor_law(m, 1) == LH_LAW_YAW && lh_model_motor_law(m, 2) == LH_LAW_PITCH &&
                 lh_model_motor_law(m, 0) == LH_ERR_ARG,
             "motor laws");
}

/* a setter refuses bad input and leaves the model as it was; a good one recompiles */
static void test_setters(void) {
  lhModel *m = NULL, *c = NULL;
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  tm_copy(&c, m);
  { /* a refused lh_model_set_values: the input and the output untouched */
    lhModel *o = NULL, *o0 = NULL;
    tm_amphibot3(&o);
    o->torque_limit = 0.5; /* (another model than m, of its layout) */
    tm_copy(&o0, o);
    const char* keys[] = {"segment.length[1]", "segment.mass[2]"};
    const double vals[] = {0.3, -1};
    CHECK_TRUE(lh_model_set_values(m, 2, keys, vals, o, err, sizeof(err)) == LH_ERR_MODEL &&
                   strstr(err, "segment.mass[2]") && lh_model_equal(o, o0) && lh_model_equal(m, c),
               "refused set_values: in and out untouched (%s)", err);
    /* faults named by the file's key: one value, an item of the joints, an item of a group
     * written once for all */
    static const struct {
      const char* key;
      double v;
      const char* named;
    } faults[] = {{"fluid.density", -1, "fluid.density: "},
                  {"joint.offset[3]", -1, "joint.offset[3]: "},
                  {"motor.kp", -1, "motor.kp: "},
                  {"spring.ke[2]", -1, "spring.ke[2]: "}};
    for (size_t k = 0; k < sizeof(faults) / sizeof(faults[0]); k++) {
      int st = lh_model_set_values(m, 1, &faults[k].key, &faults[k].v, o, err, sizeof(err));
      CHECK_TRUE(st == LH_ERR_MODEL && !strncmp(err, faults[k].named, strlen(faults[k].named)),
                 "%s = %g: %d %s", faults[k].key, faults[k].v, st, err);
    }
    lh_model_free(o);
    lh_model_free(o0);
  }
  { /* an out of another layout (lh_model_copy(in) has in's): LH_ERR_ARG, out untouched */
    lhModel *o = NULL, *o0 = NULL;
    tm_amphibot_like(&o, 3, NULL, 0);
    tm_copy(&o0, o);
    const char* key = "fluid.cd";
    const double v = 2.0;
    CHECK_TRUE(lh_model_set_values(m, 1, &key, &v, o, err, sizeof(err)) == LH_ERR_ARG &&
                   strstr(err, "layout") && lh_model_equal(o, o0) && lh_model_equal(m, c),
               "set_values into another layout refused, out untouched: %s", err);
    lh_model_free(o);
    lh_model_free(o0);
  }
  CHECK_TRUE(lh_model_set_force3d(m, 2, err, sizeof(err)) == LH_ERR_ARG && lh_model_equal(m, c),
             "force3d 2 refused, model unchanged: %s", err);
  CHECK_TRUE(lh_model_set_force3d(m, 1, err, sizeof(err)) == LH_OK && m->force3d && m->dim3 &&
                 m->finalized,
             "force3d: %s", err);
  CHECK_TRUE(lh_model_set_force3d(m, 0, err, sizeof(err)) == LH_OK && !m->dim3, "planar again");
  CHECK_TRUE(lh_model_equal(m, c), "off again: the model it was");
  lh_model_free(m);
  lh_model_free(c);
}

/* every key of the table is in docs/model-format.md's key tables, and every key there is one of
 * the table's */
static void test_docs(void) {
  char* doc = slurp("docs/model-format.md");
  CHECK_TRUE(doc != NULL, "docs/model-format.md");
  if (!doc) return;
  const char* keys_at = strstr(doc, "\n## Keys");
  const char* end = keys_at ? strstr(keys_at + 1, "\n## ") : NULL;
  CHECK_TRUE(keys_at && end, "the Keys section");
  if (!keys_at || !end) return;
  int seen[128] = {0}; /* (lhModel.given's 128 bits bound the table) */
  char group[32] = "";
  int n_doc = 0;
  for (const char* p = keys_at; p && p < end; p = strchr(p + 1, '\n')) {
    const char* line = p + 1;
    if (!strncmp(line, "### `", 5)) { /* ### `segment` ...: the group of the keys below */
      const char* q = strchr(line + 5, '`');
      snprintf(group, sizeof(group), "%.*s", q ? (int)(q - line - 5) : 0, line + 5);
      continue;
    }
    if (!strncmp(line, "### ", 4)) group[0] = 0;
    if (strncmp(line, "| `", 3)) continue;
    const char* cell_end = strchr(line + 1, '|');
    for (const char* q = line + 1; q && q < cell_end;) { /* each `name` of the first cell */
      const char* a = strchr(q, '`');
      if (!a || a >= cell_end) break;
      const char* b = strchr(a + 1, '`');
      if (!b) break;
      char name[64], g[64] = "", k[64];
      snprintf(name, sizeof(name), "%.*s", (int)(b - a - 1), a + 1);
      const char* dot = strchr(name, '.');
      if (dot) {
        snprintf(g, sizeof(g), "%.*s", (int)(dot - name), name);
        snprintf(k, sizeof(k), "%s", dot + 1);
      } else {
        snprintf(g, sizeof(g), "%s", group);
        snprintf(k, sizeof(k), "%s", name);
      }
      if (!strcmp(g, "numerics")) g[0] = 0;
      int r = lh_key_find(g[0] ? g : NULL, k);
      if (r < 0) r = lh_key_find(NULL, k); /* gauss_points, quadrature in the fluid table */
      CHECK_TRUE(r >= 0, "docs/model-format.md documents %s%s%s, which the key table lacks", g,
                 g[0] ? "." : "", k);
      if (r >= 0) seen[r] = 1;
      n_doc++;
      q = b + 1;
    }
  }
  for (int r = 0; r < lh_key_count; r++)
    CHECK_TRUE(seen[r], "the key %s%s%s is not in docs/model-format.md's Keys tables",
               lh_key_table[r].group ? lh_key_table[r].group : "", lh_key_table[r].group ? "." : "",
               lh_key_table[r].key);
  printf("  docs/model-format.md: %d keys documented, %d in the table\n", n_doc, lh_key_count);
  free(doc);
}

int main(int argc, char** argv) {
  snprintf(src, sizeof(src), "%s", argc > 1 ? argv[1] : ".");
  /* eel12: 12 x 0.097 + 0.2 = 1.364 m; a second segment of 0.2 m: 1.467 m */
  test_length_moves_joints("models/eel12.json", "0.097, 0.097", "0.097, 0.2", 0.2, 1.467);
  /* AmphiBot III: 7 x 0.097 + 0.2 = 0.879 m -> 0.982 m */
  test_length_moves_joints("models/amphibot3.json", "0.097, 0.097", "0.097, 0.2", 0.2, 0.982);
  test_given_offsets_stay();
  test_minimal_show();
  test_accessors();
  test_setters();
  test_docs();
  return check_summary("test_model_spec");
}
