/* SPDX-License-Identifier: MIT */
/* lh_model_validate, the one set of model rules: each rule broken once in the built-in AmphiBot
 * III (one field of one item) gives LH_ERR_MODEL with the right field, body, joint and module and
 * a message naming the field; lh_model_finalize and lh_gait_check say the same; the same broken
 * model written by lh_model_to_json and loaded back is refused naming the file's key for it (the
 * loader's inverse map); the bounds' edges pass; every shipped model, the built-in ones, the
 * default gait and the sweep presets' gaits pass. Usage: test_validate SOURCE_DIR */
#include "check.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <dirent.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

static char src[2048];
static lhModel* base;

#define D(f) offsetof(lhModel, f), 0
#define I(f) offsetof(lhModel, f), 1

/* AmphiBot III: bodies 0 (head), 1 (shaft, module 0), 2 (segment, module 0), ..., 14 (tail,
 * module 6); joint 2i+1 is module i's motor, 2i+2 its spring. Segment j is segment item j/2, shaft
 * j shaft item (j-1)/2, motor joint j motor item (j-1)/2, spring joint j spring item j/2-1. */
static const struct Case {
  size_t off;
  int is_int; /* the field is an int */
  int idx;    /* array index (0 for a scalar) */
  double v;   /* the broken value */
  const char* field;
  int body, joint, module;
  const char* in_msg; /* in the message */
  const char* key;    /* in the loader's message for the written model (NULL: not written) */
} cases[] = {
    /* layout */
    {I(nmod), 0, 0, "nmod", -1, -1, -1, "nmod: 0 is out of range 1..10000000", NULL},
    {I(mod_kind), 2, 7, "mod_kind", -1, -1, 2, "mod_kind[2]: unknown kind 7", NULL},
    {I(njnt), 0, 5, "njnt", -1, -1, -1, "layout: inconsistent", NULL},
    {I(nmotor), 0, 6, "nmotor", -1, -1, -1, "layout: inconsistent", NULL},
    {I(body_segment), 14, 0, "body_segment", -1, -1, -1, "head and tail must be segments", NULL},
    {I(body_segment), 3, 1, "body_segment", -1, 3, 1, "inconsistent with the modules", NULL},
    {I(jnt_kind), 3, LH_JOINT_SPRING, "jnt_kind", -1, 3, 1, "inconsistent with the modules", NULL},
    {I(jnt_motor), 3, 9, "jnt_motor", -1, 3, 1, "inconsistent with the modules", NULL},
    {I(jnt_module), 4, 0, "jnt_module", -1, 4, 1, "inconsistent with the modules", NULL},
    /* bodies: segments */
    {D(body_length), 4, 0, "body_length", 4, -1, 1, "body_length[4] (segment): 0 m must be > 0",
     "segment.length[2]: 0 m must be > 0"},
    {D(body_length), 4, NAN, "body_length", 4, -1, 1, "not a finite number", "segment.length[2]"},
    {D(body_length), 14, 101, "body_length", 14, -1, 6, "101 m exceeds the bound of 100 m",
     "segment.length[7]: 101 m exceeds"},
    {D(body_length), 0, 1e-10, "body_length", 0, -1, -1,
     "(head): 1e-10 m is below the bound of 1e-09 m", "segment.length[0]: 1e-10 m is below"},
    {D(body_mass), 0, 1e308, "body_mass", 0, -1, -1,
     "body_mass[0] (head): 1e+308 kg exceeds the bound of 1e+06 kg",
     "segment.mass[0]: 1e+308 kg exceeds the bound of 1e+06 kg"},
    {D(body_mass), 2, -0.2, "body_mass", 2, -1, 0, "-0.2 kg must be > 0",
     "segment.mass[1]: -0.2 kg"},
    {D(body_mass), 2, 1e-10, "body_mass", 2, -1, 0, "1e-10 kg is below the bound of 1e-09 kg",
     "segment.mass[1]: 1e-10 kg"},
    {D(body_ms), 2, 2e8, "body_ms", 2, -1, 0, "2e+08 kg m exceeds the bound of +-1e+08 kg m",
     "segment.first_moment[1]: 2e+08 kg m"},
    {D(body_ms), 2, INFINITY, "body_ms", 2, -1, 0, "body_ms[2] (segment): not a finite number",
     "segment.first_moment[1]"},
    {D(body_inertia), 2, -1, "body_inertia", 2, -1, 0, "-1 kg m^2 must be >= 0",
     "segment.inertia[1]: -1"},
    {D(body_inertia), 2, 2e6, "body_inertia", 2, -1, 0,
     "2e+06 kg m^2 exceeds the bound of 1e+06 kg m^2", "segment.inertia[1]: 2e+06"},
    {D(body_inertia), 2, 0, "body_inertia", 2, -1, 0, "0 kg m^2 is below ms^2/m",
     "segment.inertia[1]: 0 kg m^2 is below ms^2/m"},
    {D(body_height), 2, 0, "body_height", 2, -1, 0, "body_height[2] (segment): 0 m must be > 0",
     "segment.height[1]: 0 m"},
    {D(body_height), 2, 1e3, "body_height", 2, -1, 0, "1000 m exceeds the bound of 100 m",
     "segment.height[1]: 1000 m"},
    {D(body_perimeter), 14, -1, "body_perimeter", 14, -1, 6,
     "body_perimeter[14] (tail): -1 m must be > 0", "segment.perimeter[7]: -1 m"},
    {D(body_perimeter), 14, NAN, "body_perimeter", 14, -1, 6, "not a finite number",
     "segment.perimeter[7]"},
    /* bodies: shafts */
    {D(body_length), 3, -1, "body_length", 3, -1, 1, "body_length[3] (shaft): -1 m must be >= 0",
     "shaft.length[1]: -1 m"},
    {D(body_mass), 1, -1, "body_mass", 1, -1, 0, "-1 kg must be >= 0", "shaft.mass[0]: -1 kg"},
    {D(body_mass), 1, 1e-12, "body_mass", 1, -1, 0,
     "1e-12 kg is below the bound of 1e-09 kg (0, or", "shaft.mass[0]: 1e-12 kg"},
    {D(body_inertia), 1, 0, "body_inertia", 1, -1, 0, "the shaft has no inertia at all",
     "shaft.inertia[0]: the shaft has no inertia at all"},
    {D(body_inertia), 5, 1e-16, "body_inertia", 5, -1, 2,
     "1e-16 kg m^2 is below the bound of 1e-15 kg m^2", "shaft.inertia[2]: 1e-16"},
    {D(body_ms), 13, 0.1, "body_ms", 13, -1, 6, "body_ms[13] (shaft): must be 0 when the mass is 0",
     "shaft.first_moment[6]: must be 0"},
    /* joints */
    {D(jnt_offset), 5, -1, "jnt_offset", -1, 5, 2, "jnt_offset[5] (motor joint): -1 m must be >= 0",
     "joint.offset[4]: -1 m"},
    {D(jnt_offset), 6, 1e3, "jnt_offset", -1, 6, 2, "1000 m exceeds the bound of 100 m",
     "joint.offset[5]: 1000 m"},
    {D(jnt_kp), 1, -1, "jnt_kp", -1, 1, 0, "jnt_kp[1] (motor joint): -1 N m/rad must be >= 0",
     "motor.kp[0]: -1 N m/rad"},
    {D(jnt_kp), 13, 1e10, "jnt_kp", -1, 13, 6, "1e+10 N m/rad exceeds the bound of 1e+09 N m/rad",
     "motor.kp[6]: 1e+10"},
    {D(jnt_kd), 3, NAN, "jnt_kd", -1, 3, 1, "jnt_kd[3] (motor joint): not a finite number",
     "motor.kd[1]"},
    {D(jnt_kd), 3, 2e9, "jnt_kd", -1, 3, 1, "2e+09 N m s/rad exceeds the bound",
     "motor.kd[1]: 2e+09"},
    {D(jnt_ke), 2, -1.5, "jnt_ke", -1, 2, 0, "jnt_ke[2] (spring joint): -1.5 N m/rad must be >= 0",
     "spring.ke[0]: -1.5"},
    {D(jnt_ke), 4, 2e9, "jnt_ke", -1, 4, 1, "2e+09 N m/rad exceeds the bound of 1e+09 N m/rad",
     "spring.ke[1]: 2e+09"},
    {D(jnt_de), 14, -0.1, "jnt_de", -1, 14, 6,
     "jnt_de[14] (spring joint): -0.1 N m s/rad must be >= 0", "spring.de[6]: -0.1"},
    {D(jnt_de), 14, 1e10, "jnt_de", -1, 14, 6, "exceeds the bound of 1e+09 N m s/rad",
     "spring.de[6]"},
    /* fluid, numerics, servo */
    {D(rho_f), 0, 0, "rho_f", -1, -1, -1, "rho_f: 0 kg/m^3 must be > 0", "fluid.density: 0 kg/m^3"},
    {D(rho_f), 0, 1e-4, "rho_f", -1, -1, -1, "0.0001 kg/m^3 is below the bound of 0.001 kg/m^3",
     "fluid.density: 0.0001"},
    {D(rho_f), 0, 2e5, "rho_f", -1, -1, -1, "200000 kg/m^3 exceeds the bound of 100000 kg/m^3",
     "fluid.density: 200000"},
    {D(rho_f), 0, NAN, "rho_f", -1, -1, -1, "rho_f: not a finite number", "fluid.density"},
    {D(cm), 0, -1, "cm", -1, -1, -1, "cm: -1 must be >= 0", "fluid.cm: -1 must be >= 0"},
    {D(cm), 0, 2e3, "cm", -1, -1, -1, "cm: 2000 exceeds the bound of 1000", "fluid.cm: 2000"},
    {D(cf), 0, -1, "cf", -1, -1, -1, "cf: -1 must be >= 0", "fluid.cf: -1"},
    {D(cf), 0, 2e3, "cf", -1, -1, -1, "cf: 2000 exceeds the bound of 1000", "fluid.cf: 2000"},
    {D(cd), 0, -1, "cd", -1, -1, -1, "cd: -1 must be >= 0", "fluid.cd: -1"},
    {D(cd), 0, 2e3, "cd", -1, -1, -1, "cd: 2000 exceeds the bound of 1000", "fluid.cd: 2000"},
    {I(ngauss), 0, 0, "ngauss", -1, -1, -1, "ngauss: 0 is out of range 1..16",
     "gauss_points: 0 is out"},
    {I(ngauss), 0, 17, "ngauss", -1, -1, -1, "ngauss: 17 is out of range 1..16",
     "gauss_points: 17 is out"},
    {I(quadrature), 0, 2, "quadrature", -1, -1, -1,
     "quadrature: unknown quadrature 2 (allowed: LH_QUAD_GAUSS = 0, LH_QUAD_EXACT = 1)", NULL},
    {I(quadrature), 0, -1, "quadrature", -1, -1, -1, "quadrature: unknown quadrature -1", NULL},
    {D(torque_limit), 0, -1, "torque_limit", -1, -1, -1, "torque_limit: -1 N m must be >= 0",
     "motor.torque_limit: -1 N m"},
    {D(torque_limit), 0, 1e7, "torque_limit", -1, -1, -1,
     "1e+07 N m exceeds the bound of 1e+06 N m", "motor.torque_limit: 1e+07"},
    {I(hydro), 0, 8, "hydro", -1, -1, -1, "hydro: unknown flags 8", NULL},
    /* gait */
    {D(gait.freq), 0, 0, "gait.freq", -1, -1, -1, "gait.freq: 0 Hz must be > 0", "gait.freq: 0 Hz"},
    {D(gait.freq), 0, 1e-7, "gait.freq", -1, -1, -1, "1e-07 Hz is below the bound of 1e-06 Hz",
     "gait.freq: 1e-07"},
    {D(gait.freq), 0, 2e4, "gait.freq", -1, -1, -1, "20000 Hz exceeds the bound of 10000 Hz",
     "gait.freq: 20000"},
    {D(gait.freq), 0, NAN, "gait.freq", -1, -1, -1, "gait.freq: not a finite number", "gait.freq"},
    {D(gait.amp), 0, M_PI, "gait.amp", -1, -1, -1,
     "gait.amp: 3.14159 rad (180 deg) must be below pi rad (180 deg)",
     "gait.amplitude_deg: 3.14159 rad (180 deg)"},
    {D(gait.amp), 0, -3.2, "gait.amp", -1, -1, -1, "-3.2 rad (-183.346 deg) must be below pi",
     "gait.amplitude_deg: -3.2 rad"},
    {D(gait.amp), 0, INFINITY, "gait.amp", -1, -1, -1, "gait.amp: not a finite number",
     "gait.amplitude_"},
    {D(gait.waves), 0, 101, "gait.waves", -1, -1, -1, "gait.waves: 101 exceeds the bound of +-100",
     "gait.waves: 101"},
    {D(gait.waves), 0, -101, "gait.waves", -1, -1, -1, "-101 exceeds the bound of +-100",
     "gait.waves: -101"},
    {D(gait.turn), 0, 101, "gait.turn", -1, -1, -1, "gait.turn: 101 exceeds the bound of +-100",
     "gait.turn: 101"},
    {D(gait.turn), 0, 6.3, "gait.turn", -1, -1, -1,
     "|A| (1 + |alpha|) = 3.18523 rad (182.5 deg) with A = 0.436332 rad (25 deg)",
     "gait.turn: the set"},
    {D(gait.ramp), 0, -1, "gait.ramp", -1, -1, -1, "gait.ramp: -1 s must be >= 0",
     "gait.ramp: -1 s"},
    {D(gait.ramp), 0, 2e6, "gait.ramp", -1, -1, -1, "2e+06 s exceeds the bound of 1e+06 s",
     "gait.ramp: 2e+06"},
    {I(gait.cpg), 0, 2, "gait.cpg", -1, -1, -1, "gait.cpg: 2 must be 0 or 1", NULL},
    {D(gait.cpg_w), 0, -1, "gait.cpg_w", -1, -1, -1, "gait.cpg_w: -1 1/s must be >= 0",
     "gait.cpg_w: -1"},
    {D(gait.cpg_w), 0, 2e6, "gait.cpg_w", -1, -1, -1, "2e+06 1/s exceeds the bound of 1e+06 1/s",
     "gait.cpg_w: 2e+06"},
    {D(gait.cpg_a), 0, 0, "gait.cpg_a", -1, -1, -1, "gait.cpg_a: 0 1/s must be > 0",
     "gait.cpg_a: 0"},
    {D(gait.cpg_a), 0, 2e6, "gait.cpg_a", -1, -1, -1, "2e+06 1/s exceeds the bound",
     "gait.cpg_a: 2e+06"},
};

/* The array fields of lhModel (pointers into its allocation): set() writes through them. */
static int is_array_field(size_t off) {
#define OFF(f) offsetof(lhModel, f),
  static const size_t arrays[] = {
      OFF(mod_kind) OFF(body_segment) OFF(jnt_kind) OFF(jnt_motor) OFF(jnt_module) OFF(body_length)
          OFF(body_mass) OFF(body_ms) OFF(body_inertia) OFF(body_height) OFF(body_perimeter)
              OFF(jnt_offset) OFF(jnt_kp) OFF(jnt_kd) OFF(jnt_ke) OFF(jnt_de) OFF(jnt_axis)
                  OFF(body_width) OFF(body_inertia_x) OFF(body_inertia_y) OFF(body_buoy)
                      OFF(body_volume) OFF(body_cob)};
#undef OFF
  for (size_t k = 0; k < sizeof(arrays) / sizeof(arrays[0]); k++)
    if (arrays[k] == off) return 1;
  return 0;
}

static void set(lhModel* m, const struct Case* c) {
  char* p = (char*)m + c->off;
  if (is_array_field(c->off)) memcpy(&p, p, sizeof(p)); /* the array the field points to */
  if (c->is_int)
    ((int*)(void*)p)[c->idx] = (int)c->v;
  else
    ((double*)(void*)p)[c->idx] = c->v;
}

static void test_rules(void) {
  static lhModel *m, *back;
  int ncase = (int)(sizeof(cases) / sizeof(cases[0]));
  for (int i = 0; i < ncase; i++) {
    const struct Case* c = &cases[i];
    tm_copy(&m, base);
    set(m, c);
    lhModelFault f;
    memset(&f, 0x55, sizeof(f));
    int st = lh_model_validate(m, &f);
    CHECK_TRUE(st == LH_ERR_MODEL, "case %d (%s): status %d", i, c->in_msg, st);
    CHECK_TRUE(!strcmp(f.field, c->field), "case %d: field '%s', want '%s' (%s)", i, f.field,
               c->field, f.msg);
    CHECK_TRUE(f.body == c->body && f.joint == c->joint && f.module == c->module,
               "case %d: body %d joint %d module %d, want %d %d %d (%s)", i, f.body, f.joint,
               f.module, c->body, c->joint, c->module, f.msg);
    CHECK_TRUE(strstr(f.msg, c->field) == f.msg && strstr(f.msg, c->in_msg),
               "case %d: message '%s' must start with '%s' and contain '%s'", i, f.msg, c->field,
               c->in_msg);
    size_t lm = strlen(f.msg), lr = strlen(f.rule);
    CHECK_TRUE(lr > 0 && lr < lm && !strcmp(f.msg + lm - lr, f.rule),
               "case %d: the rule '%s' must end the message '%s'", i, f.rule, f.msg);
    CHECK_TRUE(lh_model_validate(m, NULL) == LH_ERR_MODEL, "case %d: NULL fault", i);
    /* finalize says the same and leaves the model unfinalized */
    char err[LH_ERRLEN];
    st = lh_model_finalize(m, err, sizeof(err));
    CHECK_TRUE(st == LH_ERR_MODEL && !strcmp(err, f.msg) && !m->finalized,
               "case %d: lh_model_finalize: %d '%s', want '%s'", i, st, err, f.msg);
    if (!strncmp(c->field, "gait.", 5)) {
      st = lh_gait_check(&m->gait, err, sizeof(err));
      CHECK_TRUE(st == LH_ERR_MODEL && !strcmp(err, f.msg), "case %d: lh_gait_check: %d '%s'", i,
                 st, err);
    }
    /* the loader names the file's key for it */
    if (c->key) {
      char* s = lh_model_to_json(m);
      CHECK_TRUE(s != NULL, "case %d: lh_model_to_json", i);
      if (!s) continue;
      st = tm_load_json(&back, s, strlen(s), "w.json", err, sizeof(err));
      CHECK_TRUE(st == LH_ERR_MODEL && strstr(err, "w.json:") == err && strstr(err, c->key),
                 "case %d: the loader: %d '%s', want '%s'", i, st, err, c->key);
      free(s);
    }
  }
  /* a joint axis shorter than 1e-9 (and not 0) is refused, however short: the squares of
   * (1e-300, 0, 0) underflow to 0, the "0: z" axis */
  {
    static const double short_axes[][3] = {
        {1e-300, 0, 0}, {0, -1e-300, 0}, {5e-324, 0, 0}, {1e-160, 1e-160, 1e-160}, {1e-10, 0, 0}};
    for (size_t i = 0; i < sizeof(short_axes) / sizeof(short_axes[0]); i++) {
      tm_copy(&m, base);
      memcpy(m->jnt_axis[5], short_axes[i], sizeof(short_axes[i]));
      lhModelFault f;
      int st = lh_model_validate(m, &f);
      CHECK_TRUE(st == LH_ERR_MODEL && !strcmp(f.field, "jnt_axis") && f.joint == 5 &&
                     strstr(f.msg, "too short to give a direction"),
                 "axis %zu (%g, %g, %g): %d '%s'", i, short_axes[i][0], short_axes[i][1],
                 short_axes[i][2], st, f.msg);
      char* s = lh_model_to_json(m);
      char err[LH_ERRLEN] = "";
      st = s ? tm_load_json(&back, s, strlen(s), "w.json", err, sizeof(err)) : -99;
      CHECK_TRUE(st == LH_ERR_MODEL && strstr(err, "joint.axis[4]: ") && strstr(err, "too short"),
                 "axis %zu, loaded: %d '%s'", i, st, err);
      free(s);
    }
    static const double good_axes[][3] = {{1e-9, 0, 0}, {0, 0, 0}, {1e6, -1e6, 1e6}, {0, 3, 4}};
    for (size_t i = 0; i < sizeof(good_axes) / sizeof(good_axes[0]); i++) {
      tm_copy(&m, base);
      memcpy(m->jnt_axis[5], good_axes[i], sizeof(good_axes[i]));
      lhModelFault f;
      CHECK_TRUE(lh_model_validate(m, &f) == LH_OK, "axis (%g, %g, %g): %s", good_axes[i][0],
                 good_axes[i][1], good_axes[i][2], f.msg);
    }
  }
  /* a NULL model */
  lhModelFault f;
  CHECK_TRUE(lh_model_validate(NULL, &f) == LH_ERR_MODEL && strstr(f.msg, "NULL"), "NULL model");
  /* a name not terminated within its bytes */
  tm_copy(&m, base);
  memset(m->name, 'x', sizeof(m->name));
  CHECK_TRUE(lh_model_validate(m, &f) == LH_ERR_MODEL && !strcmp(f.field, "name"), "name: %s",
             f.msg);
}

/* the values at the bounds themselves pass */
static void test_edges(void) {
  static lhModel* m;
  lhModelFault f;
  const struct Case edges[] = {
      {D(body_mass), 2, 1e6, NULL, 0, 0, 0, NULL, NULL},
      {D(body_mass), 1, 1e-9, NULL, 0, 0, 0, NULL, NULL}, /* a shaft */
      {D(body_length), 2, 100, NULL, 0, 0, 0, NULL, NULL},
      {D(body_inertia), 1, 1e-15, NULL, 0, 0, 0, NULL, NULL},
      {D(body_inertia), 2, 1e6, NULL, 0, 0, 0, NULL, NULL},
      {D(body_ms), 2, -6e-3, NULL, 0, 0, 0, NULL, NULL}, /* centre of mass behind the joint */
      {D(jnt_kp), 1, 1e9, NULL, 0, 0, 0, NULL, NULL},
      {D(jnt_offset), 2, 100, NULL, 0, 0, 0, NULL, NULL},
      {D(rho_f), 0, 1e-3, NULL, 0, 0, 0, NULL, NULL},
      {D(rho_f), 0, 1e5, NULL, 0, 0, 0, NULL, NULL},
      {D(cd), 0, 1e3, NULL, 0, 0, 0, NULL, NULL},
      {D(torque_limit), 0, 1e6, NULL, 0, 0, 0, NULL, NULL},
      {D(gait.freq), 0, 1e4, NULL, 0, 0, 0, NULL, NULL},
      {D(gait.freq), 0, 1e-6, NULL, 0, 0, 0, NULL, NULL},
      {D(gait.amp), 0, -3.14159, NULL, 0, 0, 0, NULL, NULL},
      {D(gait.waves), 0, -100, NULL, 0, 0, 0, NULL, NULL},
      {D(gait.cpg_a), 0, 1e6, NULL, 0, 0, 0, NULL, NULL},
  };
  for (size_t i = 0; i < sizeof(edges) / sizeof(edges[0]); i++) {
    tm_copy(&m, base);
    set(m, &edges[i]);
    int st = lh_model_validate(m, &f);
    CHECK_TRUE(st == LH_OK, "edge %zu: %s", i, f.msg);
  }
  /* the derived constants of a model at its bounds are finite */
  tm_copy(&m, base);
  for (int j = 0; j < m->nbody; j++) {
    m->body_length[j] = m->body_segment[j] ? 100 : 0;
    m->body_mass[j] = 1e6;
    m->body_ms[j] = 1e4;
    m->body_inertia[j] = 1e6;
    if (m->body_segment[j]) m->body_height[j] = m->body_perimeter[j] = 100;
  }
  m->rho_f = 1e5;
  m->cm = m->cf = m->cd = 1e3;
  char err[LH_ERRLEN];
  int st = lh_model_finalize(m, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "a model at its bounds: %s", err);
  int finite = 1;
  for (int j = 0; j < m->nbody; j++)
    for (int k = 0; k < 36; k++) finite &= isfinite(m->body_Mtot[j][k]) != 0;
  CHECK_TRUE(finite && isfinite(m->total_mass) && isfinite(m->total_length),
             "derived inertias at the bounds are finite");
}

/* everything shipped passes */
static void test_shipped(void) {
  static lhModel* m;
  lhModelFault f;
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_validate(base, &f) == LH_OK, "built-in AmphiBot III: %s", f.msg);
  for (int n = 1; n <= TM_MAXMOD; n++) {
    int st = tm_amphibot_like(&m, n, err, sizeof(err));
    CHECK_TRUE(st == LH_OK && lh_model_validate(m, &f) == LH_OK, "amphibot_like(%d): %s", n, err);
  }
  /* a count out of range: the message gives the count and the range it must be in */
  {
    static const int counts[] = {0, -1, LH_MODEL_MAXMOD + 1, 1661992960, INT_MIN, INT_MAX};
    for (size_t i = 0; i < sizeof(counts) / sizeof(counts[0]); i++) {
      char want[64];
      snprintf(want, sizeof(want), "%d modules is out of range (allowed: 1..%d", counts[i],
               LH_MODEL_MAXMOD);
      int st = tm_amphibot_like(&m, counts[i], err, sizeof(err));
      CHECK_TRUE(st == LH_ERR_MODEL && strstr(err, want), "amphibot_like(%d): %d '%s'", counts[i],
                 st, err);
      st = tm_layout(&m, counts[i], NULL, err, sizeof(err));
      CHECK_TRUE(st == LH_ERR_MODEL && strstr(err, want), "layout(%d): %d '%s'", counts[i], st,
                 err);
    }
  }
  char dir[4096];
  snprintf(dir, sizeof(dir), "%s/models", src);
  DIR* d = opendir(dir);
  CHECK_TRUE(d != NULL, "cannot open %s", dir);
  int nmodels = 0;
  for (struct dirent* e; d && (e = readdir(d));) {
    size_t n = strlen(e->d_name);
    if (n < 6 || strcmp(e->d_name + n - 5, ".json")) continue;
    char path[8192];
    snprintf(path, sizeof(path), "%s/%s", dir, e->d_name);
    int st = tm_load_file(&m, path, err, sizeof(err));
    CHECK_TRUE(st == LH_OK && m->finalized, "%s: %s", path, err);
    CHECK_TRUE(lh_model_validate(m, &f) == LH_OK, "%s: %s", path, f.msg);
    nmodels++;
  }
  if (d) closedir(d);
  CHECK_TRUE(nmodels >= 3, "%d models in models/", nmodels);
  lhGait g = lh_gait_default();
  CHECK_TRUE(lh_gait_check(&g, err, sizeof(err)) == LH_OK, "default gait: %s", err);
  /* the sweep presets (app/cmd_sweep.c): forward freq 0.4:1.0, amp 25:45 deg, waves
   * 0.5:1.5, turn 0; turning freq 0.6, amp 25, 35 deg, waves 0.5, 1.0, turn 0.1:0.4 */
  const double freq[] = {0.4, 0.6, 0.8, 1.0}, amp[] = {25, 30, 35, 40, 45},
               waves[] = {0.5, 0.75, 1.0, 1.25, 1.5}, turn[] = {0, 0.1, 0.2, 0.3, 0.4};
  int bad = 0;
  for (int a = 0; a < 4; a++)
    for (int b = 0; b < 5; b++)
      for (int c = 0; c < 5; c++)
        for (int t = 0; t < 5; t++) {
          g.freq = freq[a];
          g.amp = amp[b] * M_PI / 180;
          g.waves = waves[c];
          g.turn = turn[t];
          for (g.cpg = 0; g.cpg <= 1; g.cpg++) bad += lh_gait_check(&g, err, sizeof(err)) != LH_OK;
        }
  CHECK_TRUE(bad == 0, "%d of the sweep presets' gaits refused: %s", bad, err);
}

/* lh_status_str names every status that include/lighthill/types.h declares (the header
 * parsed here, so that a new LH_ERR_* without a name fails this test): each a distinct string,
 * none the fallback of an unknown code (docs/api.md, Errors). */
static void test_status_str(void) {
  char path[4096];
  snprintf(path, sizeof(path), "%s/include/lighthill/types.h", src);
  FILE* fp = fopen(path, "r");
  CHECK_TRUE(fp != NULL, "cannot open %s", path);
  if (!fp) return;
  static char text[1 << 20];
  size_t len = fread(text, 1, sizeof(text) - 1, fp);
  fclose(fp);
  text[len] = 0;
  const char* unknown = lh_status_str(12345);
  int codes[64], ncode = 0;
  const char* names[64];
  /* every "LH_OK = 0" or "LH_ERR_xxx = -k" of the header */
  for (const char* p = text; (p = strstr(p, "LH_")) != NULL; p++) {
    if (strncmp(p, "LH_OK ", 6) && strncmp(p, "LH_ERR_", 7)) continue;
    const char* q = p + 3;
    while (*q == '_' || (*q >= 'A' && *q <= 'Z') || (*q >= '0' && *q <= '9')) q++;
    const char* e = q;
    while (*e == ' ') e++;
    if (*e != '=') continue;
    e++;
    char* end;
    long v = strtol(e, &end, 10);
    if (end == e || ncode >= 64) continue;
    codes[ncode] = (int)v;
    names[ncode++] = p;
  }
  CHECK_TRUE(ncode >= 9, "found %d statuses in %s (LH_OK and 8 LH_ERR_*, or more)", ncode, path);
  for (int i = 0; i < ncode; i++) {
    const char* si = lh_status_str(codes[i]);
    CHECK_TRUE(si && *si && strcmp(si, unknown) != 0, "%.20s (%d): no name of its own (\"%s\")",
               names[i], codes[i], si ? si : "(null)");
    for (int k = 0; k < i; k++)
      CHECK_TRUE(codes[k] == codes[i] || strcmp(si, lh_status_str(codes[k])) != 0,
                 "%.20s and %.20s share the name \"%s\"", names[i], names[k], si);
  }
}

/* A refused lh_model_set_* leaves the model bitwise as it was (memcmp of the lhModel), with a
 * message naming the field; an accepted one finalizes. */
static lhModel *set_before, *set_m;
static void check_refused(const char* what, int st, const char* err, const char* in_msg) {
  CHECK_TRUE(st != LH_OK, "%s: accepted", what);
  CHECK_TRUE(lh_model_equal(set_before, set_m), "%s: the model changed", what);
  CHECK_TRUE(strstr(err, in_msg) != NULL, "%s: message \"%s\" lacks \"%s\"", what, err, in_msg);
}

static void test_setters(void) {
  char err[LH_ERRLEN];
  static const struct {
    int which; /* 0 hydro, 1 quadrature, 2 saturation */
    int v;
    double w;        /* saturation: speed_limit */
    int break_model; /* 1: the model is invalid before the call (body_mass[2] = -1) */
    int no_torque;   /* 1: torque_limit = 0 first (re-finalized) */
    const char* in_msg;
  } sc[] = {
      {0, 8, 0, 0, 0, "hydro"},
      {0, -1, 0, 0, 0, "hydro"},
      {0, LH_HYDRO_ALL, 0, 1, 0, "body_mass"},
      {1, 7, 0, 0, 0, "quadrature"},
      {1, -1, 0, 0, 0, "quadrature"},
      {1, LH_QUAD_EXACT, 0, 1, 0, "body_mass"},
      {2, 2, NAN, 0, 0, "saturate"},
      {2, 1, NAN, 0, 1, "saturate"},
      {2, 0, -1, 0, 0, "speed_limit"},
      {2, 1, NAN, 1, 0, "body_mass"},
  };
  for (size_t c = 0; c < sizeof(sc) / sizeof(sc[0]); c++) {
    tm_copy(&set_m, base);
    if (sc[c].no_torque) {
      set_m->torque_limit = 0;
      CHECK_TRUE(lh_model_finalize(set_m, err, sizeof(err)) == LH_OK, "no torque limit: %s", err);
    }
    if (sc[c].break_model) set_m->body_mass[2] = -1;
    tm_copy(&set_before, set_m);
    err[0] = 0;
    int st = sc[c].which == 0 ? lh_model_set_hydro(set_m, sc[c].v, err, sizeof(err))
             : sc[c].which == 1
                 ? lh_model_set_quadrature(set_m, sc[c].v, err, sizeof(err))
                 : lh_model_set_saturation(set_m, sc[c].v, sc[c].w, err, sizeof(err));
    char what[64];
    snprintf(what, sizeof(what), "setter case %zu", c);
    check_refused(what, st, err, sc[c].in_msg);
  }
  /* accepted: the field set and the model finalized as lh_model_finalize would */
  tm_copy(&set_m, base);
  CHECK_TRUE(lh_model_set_hydro(set_m, LH_HYDRO_REACTIVE, err, sizeof(err)) == LH_OK &&
                 set_m->hydro == LH_HYDRO_REACTIVE && set_m->finalized,
             "set_hydro accepted: %s", err);
  tm_copy(&set_before, base);
  set_before->hydro = LH_HYDRO_REACTIVE;
  CHECK_TRUE(lh_model_finalize(set_before, err, sizeof(err)) == LH_OK &&
                 lh_model_equal(set_before, set_m),
             "set_hydro = set the field and finalize");
  tm_copy(&set_m, base);
  CHECK_TRUE(lh_model_set_quadrature(set_m, LH_QUAD_EXACT, err, sizeof(err)) == LH_OK &&
                 set_m->quadrature == LH_QUAD_EXACT && set_m->finalized,
             "set_quadrature accepted: %s", err);
  CHECK_TRUE(lh_model_set_hydro(NULL, 0, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "NULL"),
             "set_hydro(NULL): %s", err);
  CHECK_TRUE(lh_model_set_quadrature(NULL, 0, err, sizeof(err)) == LH_ERR_ARG &&
                 strstr(err, "NULL"),
             "set_quadrature(NULL): %s", err);
  CHECK_TRUE(lh_model_set_saturation(NULL, 0, 0, err, sizeof(err)) == LH_ERR_ARG &&
                 strstr(err, "NULL"),
             "set_saturation(NULL): %s", err);
}

/* lh_accel, lh_accel_hybrid and lh_accel3d say why in d->msg: a singular inertia (a state that is
 * not finite), an unfinalized model, a NULL argument, an imposed motion on a 3-D model. */
static lhData* acc_d;
static void test_accel_msg(void) {
  static lhModel* m;
  tm_copy(&m, base);
  const int n = m->njnt;
  double r[TM_MAXJNT] = {0}, rd[TM_MAXJNT] = {0}, tau[TM_MAXJNT] = {0}, rdd[TM_MAXJNT];
  double e0[6] = {0.1, 0, 0, 0, 0, 0}, e0d[6];
  int imp[TM_MAXJNT] = {0};
  for (int k = 0; k < n; k++) r[k] = NAN;
  int st = lh_accel(m, acc_d, r, rd, e0, tau, e0d, rdd);
  CHECK_TRUE(st == LH_ERR_SINGULAR && strstr(acc_d->msg, "singular inertia"),
             "lh_accel at r = NaN: %d \"%s\"", st, acc_d->msg);
  acc_d->msg[0] = 0;
  st = lh_accel_hybrid(m, acc_d, r, rd, e0, imp, tau, rdd, e0d);
  CHECK_TRUE(st == LH_ERR_SINGULAR && strstr(acc_d->msg, "singular inertia"),
             "lh_accel_hybrid at r = NaN: %d \"%s\"", st, acc_d->msg);
  acc_d->msg[0] = 0;
  st = lh_accel3d(m, acc_d, r, rd, e0, NULL, tau, e0d, rdd);
  CHECK_TRUE(st == LH_ERR_SINGULAR && strstr(acc_d->msg, "singular inertia"),
             "lh_accel3d at r = NaN: %d \"%s\"", st, acc_d->msg);
  for (int k = 0; k < n; k++) r[k] = 0;
  CHECK_TRUE(lh_accel(m, acc_d, r, rd, e0, tau, e0d, rdd) == LH_OK && !acc_d->msg[0],
             "lh_accel at rest: ok, no message (\"%s\")", acc_d->msg);
  st = lh_accel(m, acc_d, r, rd, e0, NULL, e0d, rdd);
  CHECK_TRUE(st == LH_ERR_ARG && strstr(acc_d->msg, "tau is NULL"), "tau NULL: \"%s\"", acc_d->msg);
  st = lh_accel_hybrid(m, acc_d, NULL, rd, e0, imp, tau, rdd, e0d);
  CHECK_TRUE(st == LH_ERR_ARG && strstr(acc_d->msg, "r is NULL"), "r NULL: \"%s\"", acc_d->msg);
  st = lh_accel3d(m, acc_d, r, rd, NULL, NULL, tau, e0d, rdd);
  CHECK_TRUE(st == LH_ERR_ARG && strstr(acc_d->msg, "eta0 is NULL"), "eta0 NULL: \"%s\"",
             acc_d->msg);
  m->finalized = 0;
  st = lh_accel(m, acc_d, r, rd, e0, tau, e0d, rdd);
  CHECK_TRUE(st == LH_ERR_ARG && strstr(acc_d->msg, "not finalized"), "unfinalized: \"%s\"",
             acc_d->msg);
  /* a 3-D model takes imposed motions (docs/3d.md); its NULL arguments are named as in the plane */
  char err[LH_ERRLEN], path[4096];
  snprintf(path, sizeof(path), "%s/models/eel3d.json", src);
  CHECK_TRUE(tm_load_file(&m, path, err, sizeof(err)) == LH_OK, "%s: %s", path, err);
  imp[1] = 1;
  st = lh_accel_hybrid(m, acc_d, r, rd, e0, imp, tau, rdd, e0d);
  CHECK_TRUE(st == LH_OK, "3-D imposed: \"%s\"", acc_d->msg);
  st = lh_accel3d_hybrid(m, acc_d, r, rd, e0, NULL, imp, NULL, rdd, e0d);
  CHECK_TRUE(st == LH_ERR_ARG && strstr(acc_d->msg, "lh_accel3d_hybrid: tau is NULL"),
             "3-D hybrid, tau NULL: \"%s\"", acc_d->msg);
}

int main(int argc, char** argv) {
  acc_d = tm_data_big();
  snprintf(src, sizeof(src), "%s", argc > 1 ? argv[1] : ".");
  tm_amphibot3(&base);
  test_rules();
  test_edges();
  test_shipped();
  test_status_str();
  test_setters();
  test_accel_msg();
  return check_summary("test_validate");
}
