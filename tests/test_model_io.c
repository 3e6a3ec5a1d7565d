/* SPDX-License-Identifier: MIT */
/* Model files: every rule of the loader has a bad file in tests/bad_models/ whose
 * message must name the file, the key and the line; the writer's output loads back bitwise
 * identical; models/amphibot3.json is the built-in model; the shipped models swim head first;
 * and `lighthill model show/check` behave. Usage: test_model_io SOURCE_DIR */
#include "check.h"
#include "cli.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <dirent.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

static char src[2048];

static const char* in_src(const char* rel) {
  static char buf[8][4096];
  static int k;
  char* b = buf[k++ % 8];
  snprintf(b, sizeof(buf[0]), "%s/%s", src, rel);
  return b;
}

/* ---- comparing models ---------------------------------------------------------------------- */

/* name of the first field where a and b differ bitwise (the arrays entry by entry), or NULL when
 * the models are equal (lh_model_equal: every field, array and padding byte) */
static const char* model_diff(const lhModel* a, const lhModel* b) {
#define S(x)                                                                                       \
  if (memcmp(&a->x, &b->x, sizeof(a->x))) return #x;
#define A(x, n)                                                                                    \
  if (memcmp(a->x, b->x, sizeof(*a->x) * (size_t)(n))) return #x;
  S(nmod) S(njnt) S(nbody) S(nmotor) S(nbytes);
  const int M = a->nmod, B = a->nbody;
  A(mod_kind, M) A(body_segment, B) A(jnt_kind, B) A(jnt_motor, B) A(jnt_module, B);
  A(body_length, B) A(body_mass, B) A(body_ms, B) A(body_inertia, B) A(body_height, B);
  A(body_perimeter, B) A(jnt_offset, B) A(jnt_kp, B) A(jnt_kd, B) A(jnt_ke, B) A(jnt_de, B);
  S(rho_f) S(cm) S(cf) S(cd) S(ngauss) S(quadrature) S(hydro) S(torque_limit) S(gait) S(name);
  S(finalized) A(body_M, B) A(body_Mreact, B) A(body_Mtot, B) A(seg_ma, B) A(seg_C1, B);
  A(seg_C2, B) S(gauss_x) S(gauss_w) S(total_mass) S(total_length) S(nact) S(act) S(given);
#undef S
#undef A
  if (!lh_model_equal(a, b)) return "(another field, or padding)";
  return NULL;
}

/* the same for the compiled model alone: the spec (lhModel.given: which keys were given,
 * docs/api.md) set aside */
static const char* compiled_diff(const lhModel* a, const lhModel* b) {
  static lhModel *x, *y;
  tm_copy(&x, a);
  tm_copy(&y, b);
  memset(x->given, 0, sizeof(x->given));
  memset(y->given, 0, sizeof(y->given));
  return model_diff(x, y);
}

static int round_trip(const lhModel* m, const char* what) {
  static lhModel *back, *again;
  char err[LH_ERRLEN];
  char* s = lh_model_to_json(m);
  CHECK_TRUE(s != NULL, "%s: lh_model_to_json failed", what);
  if (!s) return 0;
  int st = tm_load_json(&back, s, strlen(s), what, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "%s: its own JSON does not load: %s\n%s", what, err, s);
  const char* d = st ? "(not loaded)" : model_diff(m, back);
  CHECK_TRUE(d == NULL, "%s: JSON round trip differs in %s", what, d);
  char* s2 = st ? NULL : lh_model_to_json(back);
  CHECK_TRUE(s2 && !strcmp(s, s2), "%s: the second JSON differs from the first", what);
  if (s2) {
    st = tm_load_json(&again, s2, strlen(s2), what, err, sizeof(err));
    CHECK_TRUE(st == LH_OK && !model_diff(m, again), "%s: second round trip", what);
  }
  free(s);
  free(s2);
  return d == NULL;
}

/* ---- bad files ----------------------------------------------------------------------------- */

static const struct {
  const char* file; /* in tests/bad_models/ */
  int status;
  const char* key; /* must appear in the message */
  int line;        /* ":line:" must appear in the message (0: no line) */
} bad[] = {
    /* syntax */
    {"syntax_error", LH_ERR_PARSE, "column 20", 8},
    {"unclosed", LH_ERR_PARSE, "end of the file", 17},
    {"trailing_text", LH_ERR_PARSE, "after the end", 18},
    {"empty", LH_ERR_PARSE, "empty", 0},
    {"nul_byte", LH_ERR_PARSE, "NUL", 4},
    /* strict JSON (lh_json_check): what cJSON alone would accept */
    {"number_leading_zero", LH_ERR_PARSE, "modules.count: invalid number (no leading zeros", 5},
    {"number_trailing_dot", LH_ERR_PARSE, "motor.kp: invalid number (a digit must follow", 15},
    {"string_raw_tab", LH_ERR_PARSE, "name: control character U+0009", 4},
    {"string_raw_newline", LH_ERR_PARSE, "name: control character U+000A", 4},
    {"name_escaped_nul", LH_ERR_PARSE, "name: an escaped NUL (\\u0000) inside a string", 4},
    {"key_escaped_nul", LH_ERR_PARSE,
     "motor.torque_limit\\u0000x: an escaped NUL (\\u0000) in a key", 15},
    /* structure: header, required and unknown keys */
    {"top_level_array", LH_ERR_MODEL, "top level", 1},
    {"missing_format", LH_ERR_MODEL, "format: required key missing", 1},
    {"misspelt_format", LH_ERR_MODEL, "formt: unknown key (did you mean 'format'?)", 2},
    {"wrong_format", LH_ERR_MODEL, "format: must be", 2},
    {"bad_version", LH_ERR_MODEL, "version: version 2 is not supported", 3},
    {"missing_modules", LH_ERR_MODEL, "modules: required key missing", 1},
    {"missing_segment", LH_ERR_MODEL, "segment: required key missing", 1},
    {"missing_mass", LH_ERR_MODEL, "segment.mass: required key missing", 6},
    {"missing_shaft_inertia", LH_ERR_MODEL, "shaft.inertia: required key missing", 14},
    {"missing_kd", LH_ERR_MODEL, "motor.kd: required key missing", 15},
    {"missing_spring", LH_ERR_MODEL, "spring: required key missing", 1},
    {"unknown_key", LH_ERR_MODEL, "segment.perimter: unknown key (did you mean 'perimeter'?)", 12},
    {"unknown_top_key", LH_ERR_MODEL, "colour: unknown key", 17},
    {"duplicate_key", LH_ERR_PARSE, "motor.kp: key given twice", 15},
    /* types and non-finite numbers */
    {"wrong_type_string", LH_ERR_MODEL, "segment.height: expected a number", 11},
    {"wrong_type_element", LH_ERR_MODEL, "segment.inertia[2]: expected a number, got null", 10},
    {"wrong_type_group", LH_ERR_MODEL, "shaft: expected an object", 14},
    {"nonfinite", LH_ERR_MODEL, "segment.mass[2]: not a finite number", 8},
    {"nonfinite_scalar", LH_ERR_MODEL, "segment.height: not a finite number", 11},
    /* physical values */
    {"negative_mass", LH_ERR_MODEL, "segment.mass[2]: -0.218 kg must be > 0", 8},
    {"zero_mass", LH_ERR_MODEL, "segment.mass[0]: 0 kg must be > 0", 8},
    {"zero_length", LH_ERR_MODEL, "segment.length[3]: 0 m must be > 0", 7},
    {"negative_length", LH_ERR_MODEL, "segment.length[0]", 7},
    {"zero_height", LH_ERR_MODEL, "segment.height: 0 m must be > 0", 11},
    {"negative_perimeter", LH_ERR_MODEL, "segment.perimeter", 12},
    {"negative_inertia", LH_ERR_MODEL, "segment.inertia[0]", 10},
    {"inertia_below_ms2", LH_ERR_MODEL, "segment.inertia[3]: 0.0003 kg m^2 is below", 10},
    {"shaft_no_inertia", LH_ERR_MODEL, "shaft.inertia[1]: the shaft has no inertia at all", 14},
    {"shaft_first_moment_no_mass", LH_ERR_MODEL, "shaft.first_moment", 14},
    {"negative_shaft_mass", LH_ERR_MODEL, "shaft.mass", 14},
    {"negative_kp", LH_ERR_MODEL, "motor.kp[1]", 15},
    {"negative_ke", LH_ERR_MODEL, "spring.ke", 16},
    {"negative_offset", LH_ERR_MODEL, "joint.offset[3]", 17},
    {"negative_torque_limit", LH_ERR_MODEL, "motor.torque_limit", 15},
    {"negative_density", LH_ERR_MODEL, "fluid.density", 17},
    /* the neutral volume mass / density of a centre of buoyancy without a volume: the density is
     * blamed, not the volume it would make infinite */
    {"zero_density_buoyant", LH_ERR_MODEL, "fluid.density: 0 kg/m^3 must be > 0", 17},
    {"tiny_density_buoyant", LH_ERR_MODEL,
     "fluid.density: 9.99989e-321 kg/m^3 is below the bound of 0.001 kg/m^3", 17},
    {"unknown_term", LH_ERR_MODEL, "fluid.terms[1]", 17},
    {"gauss_out_of_range", LH_ERR_MODEL, "gauss_points: 17 is out of range", 17},
    {"quadrature_unknown", LH_ERR_MODEL, "quadrature: unknown quadrature (allowed: gauss, exact)",
     18},
    {"quadrature_case", LH_ERR_MODEL, "quadrature: unknown quadrature (allowed: gauss, exact)", 18},
    {"quadrature_not_string", LH_ERR_MODEL,
     "quadrature: expected \"gauss\" or \"exact\", got a number", 18},
    {"gait_zero_freq", LH_ERR_MODEL, "gait.freq", 17},
    {"gait_both_amplitudes", LH_ERR_MODEL, "gait.amplitude_rad", 17},
    {"gait_bad_controller", LH_ERR_MODEL, "gait.controller", 17},
    {"gait_pitch_no_pitch_motor", LH_ERR_MODEL,
     "gait.pitch_offset_deg: the model has no pitch motor (no motor joint's axis is mostly along y",
     17},
    {"gait_roll_no_roll_motor", LH_ERR_MODEL, "gait.roll_waves: the model has no roll motor", 17},
    {"name_too_long", LH_ERR_MODEL, "name: 64 bytes is too long", 4},
    {"name_control_char", LH_ERR_MODEL, "name: control characters are not allowed", 4},
    {"name_bad_utf8", LH_ERR_PARSE, "name: invalid UTF-8 byte",
     4}, /* strict JSON refuses it first */
    /* bounds (lh_model_validate) */
    {"huge_mass", LH_ERR_MODEL, "segment.mass[2]: 1e+308 kg exceeds the bound of 1e+06 kg", 8},
    {"tiny_mass", LH_ERR_MODEL, "segment.mass[2]: 1e-12 kg is below the bound of 1e-09 kg", 8},
    {"huge_density", LH_ERR_MODEL, "fluid.density: 1e+06 kg/m^3 exceeds the bound", 17},
    {"huge_kp", LH_ERR_MODEL, "motor.kp[1]: 1e+10 N m/rad exceeds the bound of 1e+09 N m/rad", 15},
    {"gait_huge_freq", LH_ERR_MODEL, "gait.freq: 20000 Hz exceeds the bound of 10000 Hz", 17},
    {"gait_amp_half_turn", LH_ERR_MODEL,
     "gait.amplitude_deg: 3.14159 rad (180 deg) must be below pi", 17},
    {"gait_turn_past_half_turn", LH_ERR_MODEL, "gait.turn: the set points reach |A| (1 + |alpha|)",
     17},
    /* modules */
    {"too_many_modules", LH_ERR_MODEL, "modules.count: 100001: too many modules (at most 100000)",
     5},
    {"too_few_modules", LH_ERR_MODEL, "modules.count: 0: too few modules", 5},
    {"count_not_integer", LH_ERR_MODEL, "modules.count: 3.5 is not an integer", 5},
    {"kind_unknown", LH_ERR_MODEL, "modules.kind[1]: unknown kind", 5},
    {"kind_wrong_length", LH_ERR_MODEL, "modules.kind: array of 2 kinds, expected 3", 5},
    /* arrays of the wrong length */
    {"array_too_short", LH_ERR_MODEL, "segment.inertia: array of 3 numbers, expected 4", 10},
    {"array_too_long", LH_ERR_MODEL, "segment.length: array of 5 numbers, expected 4", 7},
    {"offset_wrong_length", LH_ERR_MODEL, "joint.offset: array of 3 numbers, expected 6", 17},
    {"mixed_shaft_array", LH_ERR_MODEL, "shaft.inertia: array of 3 numbers, expected 1", 14},
    {"shaft_without_sea", LH_ERR_MODEL, "shaft: this model has no shafts", 14},
    /* the servo's saturation keys */
    {"saturate_not_bool", LH_ERR_MODEL, "motor.saturate: expected true or false, got a string", 15},
    {"saturate_no_limit", LH_ERR_MODEL, "motor.saturate: saturation needs a torque_limit > 0", 15},
    {"speed_limit_negative", LH_ERR_MODEL, "motor.speed_limit: -1 rad/s must be >= 0", 15},
    {"speed_limit_huge", LH_ERR_MODEL, "motor.speed_limit: 1e+308 rad/s exceeds the bound", 15},
};
#define NBAD ((int)(sizeof(bad) / sizeof(bad[0])))

/* the valid model the bad files are variants of (3 SEA modules) */
static const char* base_model = "{\n"
                                "  \"format\": \"lighthill-model\",\n"
                                "  \"version\": 1,\n"
                                "  \"name\": \"bad\",\n"
                                "  \"modules\": {\"count\": 3, \"kind\": \"sea\"},\n"
                                "  \"segment\": {\n"
                                "    \"length\": [0.097, 0.097, 0.097, 0.2],\n"
                                "    \"mass\": [0.218, 0.218, 0.218, 0.248],\n"
                                "    \"first_moment\": [0.006, 0.006, 0.006, 0.0097],\n"
                                "    \"inertia\": [0.000337, 0.000337, 0.000337, 0.000835],\n"
                                "    \"height\": 0.057,\n"
                                "    \"perimeter\": 0.194\n"
                                "  },\n"
                                "  \"shaft\": {\"inertia\": 0.0022},\n"
                                "  \"motor\": {\"kp\": 50, \"kd\": 0.25},\n"
                                "  \"spring\": {\"ke\": 1.5}\n"
                                "}\n";

static void test_bad_files(void) {
  static lhModel* m;
  char err[LH_ERRLEN];
  int st = tm_load_json(&m, base_model, strlen(base_model), "base", err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "the base of the bad files must load: %s", err);
  {
    static lhModel* ref;
    tm_amphibot_like(&ref, 3, NULL, 0);
    memset(ref->name, 0, sizeof(ref->name)); /* bytes after the NUL are compared too */
    snprintf(ref->name, sizeof(ref->name), "bad");
    ref->torque_limit = 0; /* the base gives no torque_limit */
    CHECK_TRUE(st == LH_OK && !compiled_diff(m, ref), "base == amphibot_like(3): %s",
               compiled_diff(m, ref));
  }
  for (int i = 0; i < NBAD; i++) {
    char rel[256], line[32];
    snprintf(rel, sizeof(rel), "tests/bad_models/%s.json", bad[i].file);
    const char* path = in_src(rel);
    err[0] = 0;
    st = tm_load_file(&m, path, err, sizeof(err));
    CHECK_TRUE(st == bad[i].status, "%s: status %d (%s), want %d: %s", bad[i].file, st,
               lh_status_str(st), bad[i].status, err);
    CHECK_TRUE(strstr(err, path) == err, "%s: message does not start with the file: %s",
               bad[i].file, err);
    CHECK_TRUE(strstr(err, bad[i].key) != NULL, "%s: message lacks '%s': %s", bad[i].file,
               bad[i].key, err);
    if (bad[i].line) {
      snprintf(line, sizeof(line), ".json:%d: ", bad[i].line);
      CHECK_TRUE(strstr(err, line) != NULL, "%s: message lacks line '%s': %s", bad[i].file, line,
                 err);
    }
    CHECK_TRUE(!m, "%s: a failed load must leave no model", bad[i].file);
  }
  /* every file in the directory has a row above */
  DIR* d = opendir(in_src("tests/bad_models"));
  CHECK_TRUE(d != NULL, "cannot open tests/bad_models");
  int nfiles = 0;
  for (struct dirent* e; d && (e = readdir(d));) {
    size_t n = strlen(e->d_name);
    if (n < 6 || strcmp(e->d_name + n - 5, ".json")) continue;
    nfiles++;
    int found = 0;
    for (int i = 0; i < NBAD; i++)
      found |= strlen(bad[i].file) == n - 5 && !strncmp(bad[i].file, e->d_name, n - 5);
    CHECK_TRUE(found, "tests/bad_models/%s has no row in the table", e->d_name);
  }
  if (d) closedir(d);
  CHECK_TRUE(nfiles == NBAD, "%d files in tests/bad_models, %d rows", nfiles, NBAD);
}

/* Every numeric key, broken past its bound in the base model, is named in the message (with its
 * item and line): the loader's map from lh_model_validate's fields back to keys is complete. */
static void test_every_key(void) {
  static lhModel* m;
  const struct {
    const char* old; /* in base_model */
    const char* repl;
    const char* want; /* in the message */
  } cases[] = {
      {"\"length\": [0.097, 0.097,", "\"length\": [0.097, 1e300,",
       ":7: segment.length[1]: 1e+300 m"},
      {"\"mass\": [0.218, 0.218,", "\"mass\": [0.218, 1e300,", ":8: segment.mass[1]: 1e+300 kg"},
      {"\"first_moment\": [0.006, 0.006,", "\"first_moment\": [0.006, 1e300,",
       ":9: segment.first_moment[1]: 1e+300 kg m"},
      {"\"inertia\": [0.000337, 0.000337,", "\"inertia\": [0.000337, 1e300,",
       ":10: segment.inertia[1]: 1e+300 kg m^2"},
      {"\"height\": 0.057", "\"height\": 1e300", ":11: segment.height: 1e+300 m"},
      {"\"perimeter\": 0.194", "\"perimeter\": 1e300", ":12: segment.perimeter: 1e+300 m"},
      {"{\"inertia\": 0.0022}", "{\"inertia\": 1e300}", ":14: shaft.inertia: 1e+300 kg m^2"},
      {"{\"inertia\": 0.0022}", "{\"inertia\": 0.0022, \"mass\": [1, 1e300, 1]}",
       ":14: shaft.mass[1]: 1e+300 kg"},
      {"{\"inertia\": 0.0022}", "{\"inertia\": 0.0022, \"mass\": 1, \"first_moment\": 1e300}",
       ":14: shaft.first_moment: 1e+300 kg m"},
      {"{\"inertia\": 0.0022}", "{\"inertia\": 0.0022, \"length\": 1e300}",
       ":14: shaft.length: 1e+300 m"},
      {"\"kp\": 50", "\"kp\": 1e300", ":15: motor.kp: 1e+300 N m/rad"},
      {"\"kd\": 0.25", "\"kd\": [0.25, 0.25, 1e300]", ":15: motor.kd[2]: 1e+300 N m s/rad"},
      {"\"kd\": 0.25", "\"kd\": 0.25, \"torque_limit\": 1e300",
       ":15: motor.torque_limit: 1e+300 N m"},
      {"\"ke\": 1.5", "\"ke\": 1e300", ":16: spring.ke: 1e+300 N m/rad"},
      {"\"ke\": 1.5", "\"ke\": 1.5, \"de\": [0, 1e300, 0]", ":16: spring.de[1]: 1e+300 N m s/rad"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"joint\": {\"offset\": [0, 0, 0, 0, 1e300, 0]}",
       ":16: joint.offset[4]: 1e+300 m"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"fluid\": {\"density\": 1e300}",
       ":16: fluid.density: 1e+300 kg/m^3"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"fluid\": {\"cm\": 1e300}", ":16: fluid.cm: 1e+300 exceeds"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"fluid\": {\"cf\": 1e300}", ":16: fluid.cf: 1e+300 exceeds"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"fluid\": {\"cd\": 1e300}", ":16: fluid.cd: 1e+300 exceeds"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gauss_points\": 0", ":16: gauss_points: 0 is out of range"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"quadrature\": \"trapez\"",
       ":16: quadrature: unknown quadrature (allowed: gauss, exact)"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"quadrature\": \"Exact\"", ":16: quadrature: unknown"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"quadrature\": null",
       ":16: quadrature: expected \"gauss\" or \"exact\", got null"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gait\": {\"freq\": 1e300}", ":16: gait.freq: 1e+300 Hz"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gait\": {\"amplitude_rad\": 4}",
       ":16: gait.amplitude_rad: 4 rad (229.183 deg)"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gait\": {\"amplitude_deg\": -200}",
       ":16: gait.amplitude_deg: -3.49066 rad (-200 deg)"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gait\": {\"waves\": 1e300}", ":16: gait.waves: 1e+300"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gait\": {\"turn\": 1e300}", ":16: gait.turn: 1e+300"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gait\": {\"turn\": 7}", ":16: gait.turn: the set points"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gait\": {\"ramp\": 1e300}", ":16: gait.ramp: 1e+300 s"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gait\": {\"cpg_w\": 1e300}", ":16: gait.cpg_w: 1e+300 1/s"},
      {"\"ke\": 1.5}", "\"ke\": 1.5}, \"gait\": {\"cpg_a\": 0}",
       ":16: gait.cpg_a: 0 1/s must be > 0"},
      /* a default out of bounds: m l^2 / 3 of a 1e5 kg, 10 m head is 3.3e6 kg m^2 */
      {"\"length\": [0.097, 0.097, 0.097, 0.2],\n    \"mass\": [0.218, 0.218, 0.218, 0.248],\n"
       "    \"first_moment\": [0.006, 0.006, 0.006, 0.0097],\n    \"inertia\": [0.000337, "
       "0.000337, "
       "0.000337, 0.000835],\n",
       "\"length\": [10, 0.097, 0.097, 0.2],\n    \"mass\": [1e5, 0.218, 0.218, 0.248],\n",
       ":6: segment.inertia[0]: 3.33333e+06 kg m^2 exceeds the bound of 1e+06 kg m^2 (key not "
       "given: "
       "the default)"},
  };
  for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
    const char* at = strstr(base_model, cases[i].old);
    CHECK_TRUE(at != NULL, "case %zu: '%s' is not in the base model", i, cases[i].old);
    if (!at) continue;
    char text[4096], err[LH_ERRLEN];
    size_t pre = (size_t)(at - base_model);
    snprintf(text, sizeof(text), "%.*s%s%s", (int)pre, base_model, cases[i].repl,
             at + strlen(cases[i].old));
    int st = tm_load_json(&m, text, strlen(text), "k.json", err, sizeof(err));
    CHECK_TRUE(st == LH_ERR_MODEL && strstr(err, cases[i].want), "case %zu: %d, want '%s': %s", i,
               st, cases[i].want, err);
  }
}

/* ---- other errors -------------------------------------------------------------------------- */

static void test_other_errors(void) {
  static lhModel* m;
  char err[LH_ERRLEN];
  /* cannot open */
  int st = tm_load_file(&m, "/nonexistent/dir/robot.json", err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_IO && strstr(err, "/nonexistent/dir/robot.json"), "missing file: %s",
             err);
  st = tm_load_file(&m, in_src("tests"), err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_IO && strstr(err, "is a directory, not a regular file"),
             "a directory: %d %s", st, err);
  /* too large: text and file */
  size_t big = ((size_t)16 << 20) + 1;
  char* s = malloc(big);
  CHECK_TRUE(s != NULL, "malloc");
  if (s) {
    memset(s, ' ', big);
    st = tm_load_json(&m, s, big, "big.json", err, sizeof(err));
    CHECK_TRUE(st == LH_ERR_PARSE && strstr(err, "big.json") && strstr(err, "16 MiB"),
               "16 MiB + 1 of text: %d %s", st, err);
    free(s);
  }
  char tmp[] = "/tmp/lh_model_big_XXXXXX";
  int fd = mkstemp(tmp);
  CHECK_TRUE(fd >= 0, "mkstemp");
  if (fd >= 0) {
    CHECK_TRUE(ftruncate(fd, (off_t)big) == 0, "ftruncate");
    close(fd);
    st = tm_load_file(&m, tmp, err, sizeof(err));
    CHECK_TRUE(st == LH_ERR_PARSE && strstr(err, tmp) && strstr(err, "16 MiB"),
               "16 MiB + 1 file: %d %s", st, err);
    remove(tmp);
  }
  /* no message buffer, a tiny one, a NULL text, a very long file name */
  st = tm_load_json(&m, "{", 1, "x.json", NULL, 0);
  CHECK_TRUE(st == LH_ERR_PARSE, "no buffer: %d", st);
  char tiny[8];
  st = tm_load_json(&m, "[]", 2, "x.json", tiny, sizeof(tiny));
  CHECK_TRUE(st == LH_ERR_MODEL && strlen(tiny) == sizeof(tiny) - 1, "tiny buffer: '%s'", tiny);
  st = tm_load_json(&m, NULL, 0, NULL, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_PARSE && strstr(err, "<model>"), "NULL text: %d %s", st, err);
  char longname[3000];
  memset(longname, 'd', sizeof(longname) - 1);
  longname[sizeof(longname) - 1] = 0;
  st = tm_load_json(&m, "{}", 2, longname, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_MODEL && strstr(err, "...ddd") && strstr(err, "format"), "long name: %s",
             err);
  /* a BOM is allowed; JSON null, true and deep nesting are errors, not crashes */
  const char* cases[][2] = {
      {"\xEF\xBB\xBF{\"format\": \"lighthill-model\", \"version\": 1}", "modules: required"},
      {"null", "top level"},
      {"{\"format\": \"lighthill-model\", \"version\": 1.5}", "version: 1.5 is not an integer"},
      {"{\"format\": 7}", "format: must be"},
      {"{\"format\": \"lighthill-model\", \"version\": 1, \"modules\": {\"kind\": []}}",
       "modules.kind: too few modules"},
      {"{\"format\": \"lighthill-model\", \"version\": 1, \"modules\": {\"count\": 1e999}}",
       "modules.count: not a finite number"},
      {"{\"format\": \"lighthill-model\", \"version\": 1, \"modules\": 3}",
       "modules: expected an object, got a number"},
      {"{\"a\": \"\\u00e9\\n\"}", "unknown key"},
  };
  for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
    st = tm_load_json(&m, cases[i][0], strlen(cases[i][0]), "c.json", err, sizeof(err));
    CHECK_TRUE(st != LH_OK && strstr(err, cases[i][1]), "case %zu: %d %s", i, st, err);
  }
  size_t deep = 5000;
  s = malloc(2 * deep);
  if (s) {
    for (size_t i = 0; i < deep; i++) s[i] = '[', s[2 * deep - 1 - i] = ']';
    st = tm_load_json(&m, s, 2 * deep, "deep.json", err, sizeof(err));
    CHECK_TRUE(st == LH_ERR_PARSE, "deep nesting: %d %s", st, err);
    free(s);
  }
}

/* ---- what is not a regular file ------------------------------------------------------------ */

/* A directory, a FIFO (must not block: an alarm ends the test if it does), a device, a socket,
 * symbolic links to each and a dangling one are refused with LH_ERR_IO and a message; a symbolic
 * link to a good model loads. */
static void test_special_files(void) {
  static lhModel* m;
  char err[LH_ERRLEN], dir[] = "/tmp/lh_special_XXXXXX", good[4096];
  CHECK_TRUE(mkdtemp(dir) != NULL, "mkdtemp");
  char fifo[64], sock[64], l_fifo[64], l_dir[64], l_dev[64], l_sock[64], l_good[64], l_none[64];
  snprintf(fifo, sizeof(fifo), "%s/fifo.json", dir);
  snprintf(sock, sizeof(sock), "%s/sock.json", dir);
  snprintf(l_fifo, sizeof(l_fifo), "%s/l_fifo.json", dir);
  snprintf(l_dir, sizeof(l_dir), "%s/l_dir.json", dir);
  snprintf(l_dev, sizeof(l_dev), "%s/l_dev.json", dir);
  snprintf(l_sock, sizeof(l_sock), "%s/l_sock.json", dir);
  snprintf(l_good, sizeof(l_good), "%s/l_good.json", dir);
  snprintf(l_none, sizeof(l_none), "%s/l_none.json", dir);
  CHECK_TRUE(mkfifo(fifo, 0600) == 0, "mkfifo");
  int sfd = socket(AF_UNIX, SOCK_STREAM, 0);
  struct sockaddr_un sa;
  memset(&sa, 0, sizeof(sa));
  sa.sun_family = AF_UNIX;
  snprintf(sa.sun_path, sizeof(sa.sun_path), "%s", sock);
  int have_sock = sfd >= 0 && bind(sfd, (struct sockaddr*)&sa, sizeof(sa)) == 0;
  CHECK_TRUE(symlink(fifo, l_fifo) == 0 && symlink(dir, l_dir) == 0 &&
                 symlink("/dev/zero", l_dev) == 0 && symlink(sock, l_sock) == 0 &&
                 realpath(in_src("models/amphibot3.json"), good) && symlink(good, l_good) == 0 &&
                 symlink("/nonexistent/robot.json", l_none) == 0,
             "symlink");
  const struct {
    const char* path;
    const char* what; /* in the message */
  } cases[] = {
      {dir, "is a directory, not a regular file"},
      {l_dir, "is a directory, not a regular file"},
      {fifo, "is a FIFO (named pipe), not a regular file"},
      {l_fifo, "is a FIFO (named pipe), not a regular file"},
      {"/dev/zero", "is a character device, not a regular file"},
      {l_dev, "is a character device, not a regular file"},
      {have_sock ? sock : dir, have_sock ? "is a socket, not a regular file" : "directory"},
      {have_sock ? l_sock : dir, have_sock ? "is a socket, not a regular file" : "directory"},
      {l_none, "cannot open"},
  };
  alarm(20); /* a blocking open or read would hang here */
  for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
    err[0] = 0;
    int st = tm_load_file(&m, cases[i].path, err, sizeof(err));
    CHECK_TRUE(st == LH_ERR_IO && strstr(err, cases[i].path) == err && strstr(err, cases[i].what),
               "%s: status %d, want LH_ERR_IO and '%s': %s", cases[i].path, st, cases[i].what, err);
    CHECK_TRUE(!m, "%s: no model", cases[i].path);
  }
  alarm(0);
  int st = tm_load_file(&m, l_good, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "a symbolic link to models/amphibot3.json: %s", err);
  if (sfd >= 0) close(sfd);
  const char* all[] = {fifo, sock, l_fifo, l_dir, l_dev, l_sock, l_good, l_none};
  for (size_t i = 0; i < sizeof(all) / sizeof(all[0]); i++) remove(all[i]);
  rmdir(dir);
}

/* ---- defaults and kinds -------------------------------------------------------------------- */

static void test_defaults(void) {
  static lhModel* m;
  char err[LH_ERRLEN];
  const char* t = "{\"format\": \"lighthill-model\", \"version\": 1,\n"
                  " \"modules\": {\"kind\": [\"motor\", \"sea\", \"passive\", \"motor\"]},\n"
                  " \"segment\": {\"length\": 0.1, \"mass\": 0.2, \"height\": 0.05, "
                  "\"perimeter\": 0.18},\n"
                  " \"shaft\": {\"inertia\": 0.002},\n"
                  " \"motor\": {\"kp\": [10, 20, 30], \"kd\": 0.1},\n"
                  " \"spring\": {\"ke\": [1, 2]}}";
  int st = tm_load_json(&m, t, strlen(t), "defaults.json", err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "defaults model: %s", err);
  if (st) return;
  CHECK_TRUE(m->nmod == 4 && m->njnt == 5 && m->nbody == 6 && m->nmotor == 3, "layout %d %d %d %d",
             m->nmod, m->njnt, m->nbody, m->nmotor);
  CHECK_TRUE(!strcmp(m->name, "unnamed"), "default name '%s'", m->name);
  /* bodies: seg, seg, shaft, seg, seg, seg; joints: motor, motor, spring, spring, motor */
  static const int seg[6] = {1, 1, 0, 1, 1, 1}, kind[6] = {0, 0, 0, 1, 1, 0};
  for (int j = 0; j < 6; j++) {
    CHECK_TRUE(m->body_segment[j] == seg[j], "body %d segment", j);
    if (j) CHECK_TRUE(m->jnt_kind[j] == kind[j], "joint %d kind", j);
    if (seg[j]) {
      CHECK_TRUE(m->body_ms[j] == 0.2 * 0.1 / 2, "default first moment m l/2");
      CHECK_TRUE(m->body_inertia[j] == 0.2 * 0.1 * 0.1 / 3, "default inertia m l^2/3");
    } else {
      CHECK_TRUE(m->body_mass[j] == 0 && m->body_ms[j] == 0 && m->body_length[j] == 0 &&
                     m->body_inertia[j] == 0.002,
                 "shaft defaults");
    }
    if (j) CHECK_TRUE(m->jnt_offset[j] == m->body_length[j - 1], "default offset of joint %d", j);
  }
  CHECK_TRUE(m->jnt_kp[1] == 10 && m->jnt_kp[2] == 20 && m->jnt_kp[5] == 30, "kp per motor");
  CHECK_TRUE(m->jnt_ke[3] == 1 && m->jnt_ke[4] == 2 && m->jnt_de[3] == 0, "ke per spring, de = 0");
  lhGait g = lh_gait_default();
  CHECK_TRUE(!memcmp(&m->gait, &g, sizeof(g)), "default gait");
  CHECK_TRUE(m->rho_f == 1000 && m->cm == 0.5 && m->cf == 0.006 && m->cd == 1.75 &&
                 m->ngauss == 6 && m->hydro == LH_HYDRO_ALL && m->torque_limit == 0,
             "fluid and numerics defaults");
  round_trip(m, "defaults model");
  /* amplitude in degrees converts as the built-in does; terms select the hydro flags */
  const char* t2 = "{\"format\": \"lighthill-model\", \"version\": 1, \"modules\": {\"count\": 1},"
                   " \"segment\": {\"length\": 0.1, \"mass\": 0.2, \"height\": 0.05, "
                   "\"perimeter\": 0.18}, \"shaft\": {\"inertia\": 0.002}, \"motor\": {\"kp\": 1,"
                   " \"kd\": 0}, \"spring\": {\"ke\": 1}, \"fluid\": {\"terms\": [\"caudal\"]},"
                   " \"gait\": {\"amplitude_deg\": 30, \"controller\": \"cpg\", \"ramp\": 2}}";
  st = tm_load_json(&m, t2, strlen(t2), "t2.json", err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "t2: %s", err);
  CHECK_TRUE(m->gait.amp == 30.0 * M_PI / 180.0 && m->gait.cpg == 1 && m->gait.ramp == 2 &&
                 m->hydro == LH_HYDRO_CAUDAL,
             "gait and terms");
  round_trip(m, "t2");
}

/* ---- round trips --------------------------------------------------------------------------- */

static uint64_t rng = 88172645463325252ull;
static double urand(void) {
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (double)(rng >> 11) / 9007199254740992.0;
}
/* positive values spread over many decades, with raw random mantissas */
static double wild(double scale) {
  return scale * exp(6 * (urand() - 0.5)) * (1 + urand());
}

static void test_round_trips(void) {
  static lhModel *m, *f;
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  round_trip(m, "built-in AmphiBot III");
  int st = tm_load_file(&f, in_src("models/amphibot3.json"), err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "models/amphibot3.json: %s", err);
  const char* d = st ? "(not loaded)" : model_diff(m, f);
  CHECK_TRUE(d == NULL, "models/amphibot3.json differs from the built-in in %s", d);
  for (int n = 1; n <= TM_MAXMOD; n++) {
    char what[64];
    snprintf(what, sizeof(what), "amphibot_like(%d)", n);
    st = tm_amphibot_like(&m, n, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "%s: %s", what, err);
    round_trip(m, what);
  }
  /* random models: kinds, values with arbitrary mantissas, gaits, hydro flags */
  int tried = 0, done = 0;
  for (int r = 0; r < 300; r++) {
    int nmod = 1 + (int)(urand() * TM_MAXMOD), kinds[TM_MAXMOD];
    for (int i = 0; i < nmod; i++) kinds[i] = (int)(urand() * 3);
    if (tm_layout(&m, nmod, kinds, err, sizeof(err))) continue;
    for (int j = 0; j < m->nbody; j++) {
      if (m->body_segment[j]) {
        m->body_length[j] = wild(0.1);
        m->body_mass[j] = wild(0.2);
        m->body_ms[j] = m->body_mass[j] * m->body_length[j] * urand();
        m->body_inertia[j] = m->body_ms[j] * m->body_ms[j] / m->body_mass[j] * (1 + urand());
        m->body_height[j] = wild(0.05);
        m->body_perimeter[j] = wild(0.2);
      } else {
        m->body_inertia[j] = wild(1e-3);
        if (urand() < 0.5) m->body_mass[j] = wild(0.01), m->body_inertia[j] += 1;
        m->body_length[j] = urand() < 0.5 ? 0 : wild(0.01);
      }
      if (j) {
        m->jnt_offset[j] = urand() < 0.5 ? m->body_length[j - 1] : wild(0.1);
        if (m->jnt_kind[j] == LH_JOINT_MOTOR)
          m->jnt_kp[j] = wild(50), m->jnt_kd[j] = wild(0.2);
        else
          m->jnt_ke[j] = wild(1.5), m->jnt_de[j] = urand() < 0.5 ? 0 : wild(0.01);
      }
    }
    m->rho_f = wild(1000);
    m->cm = wild(0.5);
    m->cf = wild(0.006);
    m->cd = wild(1.75);
    m->ngauss = 1 + (int)(urand() * LH_MAXGAUSS);
    m->quadrature = urand() < 0.5 ? LH_QUAD_GAUSS : LH_QUAD_EXACT;
    m->hydro = (int)(urand() * 8);
    m->torque_limit = urand() < 0.3 ? 0 : wild(0.5);
    m->gait.freq = wild(1);
    m->gait.amp = (urand() - 0.5) * 2; /* arbitrary radians: degrees rarely convert back exactly */
    m->gait.waves = urand() * 2;
    m->gait.turn = urand() - 0.5;
    m->gait.ramp = urand() < 0.5 ? 0 : wild(1);
    m->gait.cpg = urand() < 0.5;
    m->gait.cpg_w = wild(10);
    m->gait.cpg_a = wild(20);
    snprintf(m->name, sizeof(m->name), "random \"%d\" \\ ok", r);
    tried++;
    if (lh_model_finalize(m, err, sizeof(err))) continue;
    char what[64];
    snprintf(what, sizeof(what), "random model %d", r);
    done += round_trip(m, what);
  }
  CHECK_TRUE(done > 250, "random round trips: %d of %d", done, tried);
}

/* ---- shipped models swim head first -------------------------------------------------------- */

static void test_swim(void) {
  static lhModel* m;
  static lhData* d;
  if (!d) d = tm_data_big();
  const char* models[] = {"models/amphibot3.json", "models/eel12.json", "models/tapered.json"};
  for (size_t i = 0; i < sizeof(models) / sizeof(models[0]); i++) {
    char err[LH_ERRLEN];
    int st = tm_load_file(&m, in_src(models[i]), err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "%s: %s", models[i], err);
    if (st) continue;
    round_trip(m, models[i]);
    lhRunOpts o = lh_run_opts_default(); /* 10 s, dt = 5e-4 s */
    lhResult res;
    st = lh_run(m, d, &m->gait, &o, &res);
    CHECK_TRUE(st == LH_OK, "%s: run failed: %s", models[i], d->msg);
    CHECK_TRUE(res.x < -0.1, "%s: head x = %g m after 10 s, want < -0.1 (head first)", models[i],
               res.x);
    CHECK_TRUE(res.speed > 0, "%s: speed %g m/s", models[i], res.speed);
    CHECK_TRUE(res.dir[0] < 0, "%s: mean swimming direction (%g, %g) must point along -x",
               models[i], res.dir[0], res.dir[1]);
    printf("  %-22s x = %7.3f m, speed %.3f m/s, peak motor torque %.3f N m\n", models[i], res.x,
           res.speed, res.max_motor_torque);
  }
}

/* ---- the CLI command ----------------------------------------------------------------------- */

/* run cmd_model with stdout and stderr redirected into files; returns the exit status */
static int run_cmd(char** argv, int argc, char* out, size_t outlen, char* errtxt, size_t errlen) {
  char po[] = "/tmp/lh_cmd_out_XXXXXX", pe[] = "/tmp/lh_cmd_err_XXXXXX";
  int fo = mkstemp(po), fe = mkstemp(pe);
  fflush(stdout);
  fflush(stderr);
  int so = dup(1), se = dup(2);
  dup2(fo, 1);
  dup2(fe, 2);
  int rc = cmd_model(argc, argv);
  fflush(stdout);
  fflush(stderr);
  dup2(so, 1);
  dup2(se, 2);
  close(so);
  close(se);
  const int fds[2] = {fo, fe};
  char* bufs[2] = {out, errtxt};
  size_t lens[2] = {outlen, errlen};
  for (int k = 0; k < 2; k++) {
    lseek(fds[k], 0, SEEK_SET);
    ssize_t n = read(fds[k], bufs[k], lens[k] - 1);
    bufs[k][n > 0 ? n : 0] = 0;
    close(fds[k]);
  }
  remove(po);
  remove(pe);
  return rc;
}

static void test_cli(void) {
  static char out[1 << 16], errtxt[4096];
  static lhModel *m, *ref;
  char a0[] = "model", show[] = "show", check[] = "check", help[] = "--help", opt[] = "--model";
  char p_amph[4096], p_bad[4096], p_tap[4096];
  snprintf(p_amph, sizeof(p_amph), "%s", in_src("models/amphibot3.json"));
  snprintf(p_bad, sizeof(p_bad), "%s", in_src("tests/bad_models/negative_mass.json"));
  snprintf(p_tap, sizeof(p_tap), "%s", in_src("models/tapered.json"));
  char err[LH_ERRLEN];

  char* v1[] = {a0, show};
  int rc = run_cmd(v1, 2, out, sizeof(out), errtxt, sizeof(errtxt));
  CHECK_TRUE(rc == 0, "model show: %d %s", rc, errtxt);
  tm_amphibot3(&ref);
  int st = tm_load_json(&m, out, strlen(out), "show output", err, sizeof(err));
  CHECK_TRUE(st == LH_OK && !model_diff(m, ref), "model show output loads as the built-in: %s",
             st ? err : model_diff(m, ref));

  char* v2[] = {a0, show, opt, p_tap};
  rc = run_cmd(v2, 4, out, sizeof(out), errtxt, sizeof(errtxt));
  tm_load_file(&ref, p_tap, err, sizeof(err));
  st = tm_load_json(&m, out, strlen(out), "show output", err, sizeof(err));
  CHECK_TRUE(rc == 0 && st == LH_OK && !model_diff(m, ref), "model show --model tapered");

  char* v3[] = {a0, check, p_amph};
  rc = run_cmd(v3, 3, out, sizeof(out), errtxt, sizeof(errtxt));
  CHECK_TRUE(rc == 0, "model check amphibot3: %d %s", rc, errtxt);
  CHECK_TRUE(strstr(out, "1.774 kg") && strstr(out, "0.879 m") && strstr(out, "1.2758793 kg/m") &&
                 strstr(out, "1.164 kg/m^2") && strstr(out, "99.75 kg/m^2") &&
                 strstr(out, "15 (8 segments, 7 shafts)") && strstr(out, "14 (7 motor, 7 spring)"),
             "model check output:\n%s", out);

  char* v4[] = {a0, check, p_bad};
  rc = run_cmd(v4, 3, out, sizeof(out), errtxt, sizeof(errtxt));
  CHECK_TRUE(rc == CLI_EXIT_USAGE && strstr(errtxt, "lighthill model: ") &&
                 strstr(errtxt, "negative_mass.json:8: segment.mass[2]"),
             "model check of a bad file: %d %s", rc, errtxt);

  char* v5[] = {a0, show, opt, p_bad};
  rc = run_cmd(v5, 4, out, sizeof(out), errtxt, sizeof(errtxt));
  CHECK_TRUE(rc == CLI_EXIT_USAGE && strstr(errtxt, "segment.mass[2]"), "show of a bad file");

  char nofile[] = "/nonexistent.json";
  char* v6[] = {a0, check, nofile};
  rc = run_cmd(v6, 3, out, sizeof(out), errtxt, sizeof(errtxt));
  CHECK_TRUE(rc == CLI_EXIT_USAGE && strstr(errtxt, "/nonexistent.json"), "check missing file");

  char* v7[] = {a0, help};
  char* v8[] = {a0, show, help};
  char* v9[] = {a0, check, help};
  CHECK_TRUE(run_cmd(v7, 2, out, sizeof(out), errtxt, sizeof(errtxt)) == 0 &&
                 strstr(out, "usage: lighthill model show"),
             "model --help");
  CHECK_TRUE(run_cmd(v8, 3, out, sizeof(out), errtxt, sizeof(errtxt)) == 0 &&
                 strstr(out, "usage: lighthill model show"),
             "model show --help");
  CHECK_TRUE(run_cmd(v9, 3, out, sizeof(out), errtxt, sizeof(errtxt)) == 0 &&
                 strstr(out, "usage: lighthill model check"),
             "model check --help");

  char bogus[] = "frobnicate";
  char* v10[] = {a0};
  char* v11[] = {a0, bogus};
  char* v12[] = {a0, check};
  char* v13[] = {a0, show, opt};
  char* v14[] = {a0, check, p_amph, p_tap};
  CHECK_TRUE(run_cmd(v10, 1, out, sizeof(out), errtxt, sizeof(errtxt)) == CLI_EXIT_USAGE,
             "model (no subcommand)");
  CHECK_TRUE(run_cmd(v11, 2, out, sizeof(out), errtxt, sizeof(errtxt)) == CLI_EXIT_USAGE,
             "model frobnicate");
  CHECK_TRUE(run_cmd(v12, 2, out, sizeof(out), errtxt, sizeof(errtxt)) == CLI_EXIT_USAGE,
             "model check (no file)");
  CHECK_TRUE(run_cmd(v13, 3, out, sizeof(out), errtxt, sizeof(errtxt)) == CLI_EXIT_USAGE,
             "model show --model (no value)");
  CHECK_TRUE(run_cmd(v14, 4, out, sizeof(out), errtxt, sizeof(errtxt)) == CLI_EXIT_USAGE,
             "model check (two files)");
}

/* ---- "quadrature": "gauss" | "exact" ------------------------------------------------------- */

static void test_quadrature_key(void) {
  static lhModel *g, *e, *e12;
  char err[LH_ERRLEN], text[4096];
  const char* at = strrchr(base_model, '}');
  size_t pre = (size_t)(at - base_model) - 1; /* before the last "\n}" */
  int st = tm_load_json(&g, base_model, strlen(base_model), "base", err, sizeof(err));
  CHECK_TRUE(st == LH_OK && g->quadrature == LH_QUAD_GAUSS, "no quadrature key: gauss (%s)", err);
  snprintf(text, sizeof(text), "%.*s,\n  \"quadrature\": \"gauss\"\n}\n", (int)pre, base_model);
  st = tm_load_json(&e, text, strlen(text), "q.json", err, sizeof(err));
  CHECK_TRUE(st == LH_OK && !compiled_diff(g, e), "\"gauss\" is the default: %s", err);
  snprintf(text, sizeof(text), "%.*s,\n  \"quadrature\": \"exact\"\n}\n", (int)pre, base_model);
  st = tm_load_json(&e, text, strlen(text), "q.json", err, sizeof(err));
  CHECK_TRUE(st == LH_OK && e->quadrature == LH_QUAD_EXACT, "\"exact\" loads: %s", err);
  e->quadrature = LH_QUAD_GAUSS;
  CHECK_TRUE(!compiled_diff(g, e), "\"exact\" changes nothing but the quadrature");
  /* gauss_points is still allowed (and kept) with "exact" */
  snprintf(text, sizeof(text), "%.*s,\n  \"gauss_points\": 12, \"quadrature\": \"exact\"\n}\n",
           (int)pre, base_model);
  st = tm_load_json(&e12, text, strlen(text), "q.json", err, sizeof(err));
  CHECK_TRUE(st == LH_OK && e12->quadrature == LH_QUAD_EXACT && e12->ngauss == 12,
             "gauss_points with exact: %s", err);
  if (st == LH_OK) round_trip(e12, "exact with 12 Gauss points");
  char* js = lh_model_to_json(e12);
  CHECK_TRUE(js && strstr(js, "\"gauss_points\": 12, \"quadrature\": \"exact\""),
             "written as \"quadrature\": \"exact\"");
  free(js);
  tm_amphibot3(&g);
  js = lh_model_to_json(g);
  /* the default, not given by the built-in (nor by models/amphibot3.json): not written */
  CHECK_TRUE(js && !strstr(js, "\"quadrature\""), "the built-in leaves the quadrature out");
  free(js);
  /* keys are case-sensitive, values too */
  snprintf(text, sizeof(text), "%.*s,\n  \"Quadrature\": \"exact\"\n}\n", (int)pre, base_model);
  st = tm_load_json(&e, text, strlen(text), "q.json", err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_MODEL && strstr(err, "q.json:17: Quadrature: unknown key"),
             "\"Quadrature\" is refused: %s", err);
}

/* The loader's bound against unbounded allocation (LH_FILE_MAXMOD): a "kind" array of one entry
 * more is refused, naming the key, before anything is allocated for it. */
static void test_kind_array_too_long(void) {
  const int n = LH_FILE_MAXMOD + 1;
  char* t = malloc((size_t)n * 8 + 256);
  CHECK_TRUE(t != NULL, "out of memory");
  if (!t) return;
  size_t k = (size_t)sprintf(t, "{\"format\": \"lighthill-model\", \"version\": 1,\n"
                                "\"modules\": {\"kind\": [");
  for (int i = 0; i < n; i++) k += (size_t)sprintf(t + k, "%s\"sea\"", i ? ", " : "");
  k += (size_t)sprintf(t + k, "]}}\n");
  static lhModel* m;
  char err[LH_ERRLEN];
  int st = tm_load_json(&m, t, k, "long.json", err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_MODEL && !m &&
                 strstr(err, "long.json:2: modules.kind: 100001 entries: too many modules (at "
                             "most 100000)"),
             "kind array too long: %d '%s'", st, err);
  free(t);
}

int main(int argc, char** argv) {
  test_kind_array_too_long();
  snprintf(src, sizeof(src), "%s", argc > 1 ? argv[1] : ".");
  test_bad_files();
  test_every_key();
  test_other_errors();
  test_special_files();
  test_defaults();
  test_round_trips();
  test_quadrature_key();
  test_swim();
  test_cli();
  return check_summary("test_model_io");
}
