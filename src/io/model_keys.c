/* SPDX-License-Identifier: MIT */
/* The key table of the model file format (docs/model-format.md, Keys) and what reads it: the
 * default rules, the spec bits (lhModel.given: docs/api.md, Spec and compiled model), the
 * compilation of a spec into a model, and lh_model_get_value. The bounds and sign rules of the
 * values are lh_model_validate's (src/model/validate.c, bounds[]); a row names the lhModel field
 * they are stated for. */
#include "model_keys.h"

#include "internal.h"
#include "lighthill/io.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* the rows, in the order the reader reads and the writer writes them */
enum {
  K_FORMAT,
  K_VERSION,
  K_NAME,
  K_COMMENT,
  K_MOD_COUNT,
  K_MOD_KIND,
  K_MOD_AXIS,
  K_SEG_LENGTH,
  K_SEG_MASS,
  K_SEG_MS,
  K_SEG_INERTIA,
  K_SEG_HEIGHT,
  K_SEG_PERIMETER,
  K_SEG_WIDTH,
  K_SEG_IX,
  K_SEG_IY,
  K_SEG_VOLUME,
  K_SEG_COB,
  K_SH_INERTIA,
  K_SH_MASS,
  K_SH_MS,
  K_SH_LENGTH,
  K_JNT_OFFSET,
  K_JNT_AXIS,
  K_KP,
  K_KD,
  K_TORQUE,
  K_SATURATE,
  K_SPEED,
  K_KE,
  K_DE,
  K_RHO,
  K_CM,
  K_CF,
  K_CD,
  K_GRAVITY,
  K_TERMS,
  K_GAUSS,
  K_QUAD,
  K_FREQ,
  K_AMP_DEG,
  K_AMP_RAD,
  K_WAVES,
  K_TURN,
  K_RAMP,
  K_CONTROLLER,
  K_CPG_W,
  K_CPG_A,
  K_PITCH_AMP,
  K_PITCH_WAVES,
  K_PITCH_OFFSET,
  K_PITCH_PHASE,
  K_ROLL_AMP,
  K_ROLL_WAVES,
  K_ROLL_OFFSET,
  K_ROLL_PHASE,
  K_CPG_PITCH_AMP,
  K_CPG_PITCH_LAG,
  K_CPG_PITCH_OFFSET,
  K_CPG_ROLL_AMP,
  K_CPG_ROLL_LAG,
  K_CPG_ROLL_OFFSET,
  K_CURRENT,
  K_START,
  K_SURFACE_Z,
  K_GND_Z, /* the ground (docs/conventions.md, Ground contact): the first, its presence */
  K_GND_SLOPE,
  K_GND_DIR,
  K_GND_MUF,
  K_GND_MUB,
  K_GND_MUT,
  K_GND_K,
  K_GND_C,
  K_GND_VSLIP,
  K_COUNT
};

#define N_ -1 /* no alias */
const lhKeyRow lh_key_table[K_COUNT] = {
    [K_FORMAT] = {NULL, "format", NULL, ON_NONE, KT_HEADER, R_ALWAYS, 0, "-", N_},
    [K_VERSION] = {NULL, "version", NULL, ON_NONE, KT_HEADER, R_ALWAYS, 0, "-", N_},
    [K_NAME] = {NULL, "name", "name", ON_NONE, KT_STRING, R_UNNAMED, 0, "-", N_},
    [K_COMMENT] = {NULL, "comment", NULL, ON_NONE, KT_STRING, R_IGNORED, 0, "-", N_},
    [K_MOD_COUNT] = {"modules", "count", NULL, ON_NONE, KT_HEADER, R_ALWAYS, 0, "-", N_},
    [K_MOD_KIND] = {"modules", "kind", "mod_kind", ON_MODULE, KT_CHOICE, R_ALWAYS, 0, "-", N_},
    [K_MOD_AXIS] = {"modules", "axis", "jnt_axis", ON_MODULE, KT_AXIS, R_YAW, 0, "-", K_JNT_AXIS},
    [K_SEG_LENGTH] = {"segment", "length", "body_length", ON_SEGMENT, KT_NUMBER, R_REQUIRED, 0, "m",
                      N_},
    [K_SEG_MASS] = {"segment", "mass", "body_mass", ON_SEGMENT, KT_NUMBER, R_REQUIRED, 0, "kg", N_},
    [K_SEG_MS] = {"segment", "first_moment", "body_ms", ON_SEGMENT, KT_NUMBER, R_HALF_ML, 0, "kg m",
                  N_},
    [K_SEG_INERTIA] = {"segment", "inertia", "body_inertia", ON_SEGMENT, KT_NUMBER, R_THIRD_ML2, 0,
                       "kg m^2", N_},
    [K_SEG_HEIGHT] = {"segment", "height", "body_height", ON_SEGMENT, KT_NUMBER, R_REQUIRED, 0, "m",
                      N_},
    [K_SEG_PERIMETER] = {"segment", "perimeter", "body_perimeter", ON_SEGMENT, KT_NUMBER,
                         R_REQUIRED, 0, "m", N_},
    [K_SEG_WIDTH] = {"segment", "width", "body_width", ON_SEGMENT, KT_NUMBER, R_ZERO, 0, "m", N_},
    [K_SEG_IX] = {"segment", "inertia_x", "body_inertia_x", ON_SEGMENT, KT_NUMBER, R_ZERO, 0,
                  "kg m^2", N_},
    [K_SEG_IY] = {"segment", "inertia_y", "body_inertia_y", ON_SEGMENT, KT_NUMBER, R_ZERO, 0,
                  "kg m^2", N_},
    [K_SEG_VOLUME] = {"segment", "volume", "body_volume", ON_SEGMENT, KT_NUMBER, R_NEUTRAL, 0,
                      "m^3", N_},
    [K_SEG_COB] = {"segment", "centre_of_buoyancy", "body_cob", ON_SEGMENT, KT_VEC3, R_COM, 0, "m",
                   N_},
    [K_SH_INERTIA] = {"shaft", "inertia", "body_inertia", ON_SHAFT, KT_NUMBER, R_REQUIRED, 0,
                      "kg m^2", N_},
    [K_SH_MASS] = {"shaft", "mass", "body_mass", ON_SHAFT, KT_NUMBER, R_ZERO, 0, "kg", N_},
    [K_SH_MS] = {"shaft", "first_moment", "body_ms", ON_SHAFT, KT_NUMBER, R_ZERO, 0, "kg m", N_},
    [K_SH_LENGTH] = {"shaft", "length", "body_length", ON_SHAFT, KT_NUMBER, R_ZERO, 0, "m", N_},
    [K_JNT_OFFSET] = {"joint", "offset", "jnt_offset", ON_JOINT, KT_NUMBER, R_PREV_LENGTH, 0, "m",
                      N_},
    [K_JNT_AXIS] = {"joint", "axis", "jnt_axis", ON_JOINT, KT_AXIS, R_YAW, 0, "-", N_},
    [K_KP] = {"motor", "kp", "jnt_kp", ON_MOTOR, KT_NUMBER, R_REQUIRED, 0, "N m/rad", N_},
    [K_KD] = {"motor", "kd", "jnt_kd", ON_MOTOR, KT_NUMBER, R_REQUIRED, 0, "N m s/rad", N_},
    [K_TORQUE] = {"motor", "torque_limit", "torque_limit", ON_NONE, KT_NUMBER, R_CONST, 0, "N m",
                  N_},
    [K_SATURATE] = {"motor", "saturate", "saturate", ON_NONE, KT_BOOL, R_CONST, 0, "-", N_},
    [K_SPEED] = {"motor", "speed_limit", "speed_limit", ON_NONE, KT_NUMBER, R_CONST, 0, "rad/s",
                 N_},
    [K_KE] = {"spring", "ke", "jnt_ke", ON_SPRING, KT_NUMBER, R_REQUIRED, 0, "N m/rad", N_},
    [K_DE] = {"spring", "de", "jnt_de", ON_SPRING, KT_NUMBER, R_ZERO, 0, "N m s/rad", N_},
    [K_RHO] = {"fluid", "density", "rho_f", ON_NONE, KT_NUMBER, R_CONST, 1000.0, "kg/m^3", N_},
    [K_CM] = {"fluid", "cm", "cm", ON_NONE, KT_NUMBER, R_CONST, 0.5, "", N_},
    [K_CF] = {"fluid", "cf", "cf", ON_NONE, KT_NUMBER, R_CONST, 0.006, "", N_},
    [K_CD] = {"fluid", "cd", "cd", ON_NONE, KT_NUMBER, R_CONST, 1.75, "", N_},
    [K_GRAVITY] = {"fluid", "gravity", "gravity", ON_NONE, KT_NUMBER, R_CONST, LH_GRAVITY, "m/s^2",
                   N_},
    [K_TERMS] = {"fluid", "terms", "hydro", ON_NONE, KT_TERMS, R_TERMS, 0, "-", N_},
    [K_GAUSS] = {NULL, "gauss_points", "ngauss", ON_NONE, KT_INT, R_CONST, 6, "-", N_},
    [K_QUAD] = {NULL, "quadrature", "quadrature", ON_NONE, KT_CHOICE, R_CONST, LH_QUAD_GAUSS, "-",
                N_},
    [K_FREQ] = {"gait", "freq", "gait.freq", ON_NONE, KT_NUMBER, R_GAIT, 0, "Hz", N_},
    [K_AMP_DEG] = {"gait", "amplitude_deg", "gait.amp", ON_NONE, KT_DEG, R_GAIT, 0, "deg", N_},
    [K_AMP_RAD] = {"gait", "amplitude_rad", "gait.amp", ON_NONE, KT_NUMBER, R_GAIT, 0, "rad",
                   K_AMP_DEG},
    [K_WAVES] = {"gait", "waves", "gait.waves", ON_NONE, KT_NUMBER, R_GAIT, 0, "", N_},
    [K_TURN] = {"gait", "turn", "gait.turn", ON_NONE, KT_NUMBER, R_GAIT, 0, "", N_},
    [K_RAMP] = {"gait", "ramp", "gait.ramp", ON_NONE, KT_NUMBER, R_GAIT, 0, "s", N_},
    [K_CONTROLLER] = {"gait", "controller", "gait.cpg", ON_NONE, KT_CHOICE, R_GAIT, 0, "-", N_},
    [K_CPG_W] = {"gait", "cpg_w", "gait.cpg_w", ON_NONE, KT_NUMBER, R_GAIT, 0, "1/s", N_},
    [K_CPG_A] = {"gait", "cpg_a", "gait.cpg_a", ON_NONE, KT_NUMBER, R_GAIT, 0, "1/s", N_},
    [K_PITCH_AMP] = {"gait", "pitch_amplitude_deg", "gait.pitch_amp", ON_NONE, KT_DEG, R_GAIT, 0,
                     "deg", N_},
    [K_PITCH_WAVES] = {"gait", "pitch_waves", "gait.pitch_waves", ON_NONE, KT_NUMBER, R_GAIT, 0, "",
                       N_},
    [K_PITCH_OFFSET] = {"gait", "pitch_offset_deg", "gait.pitch_offset", ON_NONE, KT_DEG, R_GAIT, 0,
                        "deg", N_},
    [K_PITCH_PHASE] = {"gait", "pitch_phase_deg", "gait.pitch_phase", ON_NONE, KT_DEG, R_GAIT, 0,
                       "deg", N_},
    [K_ROLL_AMP] = {"gait", "roll_amplitude_deg", "gait.roll_amp", ON_NONE, KT_DEG, R_GAIT, 0,
                    "deg", N_},
    [K_ROLL_WAVES] = {"gait", "roll_waves", "gait.roll_waves", ON_NONE, KT_NUMBER, R_GAIT, 0, "",
                      N_},
    [K_ROLL_OFFSET] = {"gait", "roll_offset_deg", "gait.roll_offset", ON_NONE, KT_DEG, R_GAIT, 0,
                       "deg", N_},
    [K_ROLL_PHASE] = {"gait", "roll_phase_deg", "gait.roll_phase", ON_NONE, KT_DEG, R_GAIT, 0,
                      "deg", N_},
    /* the per-axis CPG (docs/3d.md, CPG for every motor): any of them given sets gait.cpg_axes */
    [K_CPG_PITCH_AMP] = {"gait", "cpg_pitch_amplitude_deg", "gait.cpg_pitch_amp", ON_NONE, KT_DEG,
                         R_GAIT, 0, "deg", N_},
    [K_CPG_PITCH_LAG] = {"gait", "cpg_pitch_lag_deg", "gait.cpg_pitch_lag", ON_NONE, KT_DEG, R_GAIT,
                         0, "deg", N_},
    [K_CPG_PITCH_OFFSET] = {"gait", "cpg_pitch_offset_deg", "gait.cpg_pitch_offset", ON_NONE,
                            KT_DEG, R_GAIT, 0, "deg", N_},
    [K_CPG_ROLL_AMP] = {"gait", "cpg_roll_amplitude_deg", "gait.cpg_roll_amp", ON_NONE, KT_DEG,
                        R_GAIT, 0, "deg", N_},
    [K_CPG_ROLL_LAG] = {"gait", "cpg_roll_lag_deg", "gait.cpg_roll_lag", ON_NONE, KT_DEG, R_GAIT, 0,
                        "deg", N_},
    [K_CPG_ROLL_OFFSET] = {"gait", "cpg_roll_offset_deg", "gait.cpg_roll_offset", ON_NONE, KT_DEG,
                           R_GAIT, 0, "deg", N_},
    [K_CURRENT] = {"environment", "current", "current", ON_XYZ, KT_NUMBER, R_ZERO, 0, "m/s", N_},
    [K_START] = {"environment", "start", "start_ground", ON_NONE, KT_CHOICE, R_CONST, 0, "-", N_},
    /* default NaN: no surface (docs/conventions.md, Free surface) */
    [K_SURFACE_Z] = {"environment", "surface_z", "surface_z", ON_NONE, KT_NUMBER, R_CONST, NAN, "m",
                     N_},
    /* the ground: flat keys of "environment" (the table is group.key; a key given puts a ground
     * there, lh_spec_derive) */
    [K_GND_Z] = {"environment", "ground_z", "ground_z", ON_NONE, KT_NUMBER, R_CONST, 0, "m", N_},
    [K_GND_SLOPE] = {"environment", "ground_slope_deg", "ground_slope_deg", ON_NONE, KT_DEG,
                     R_CONST, 0, "deg", N_},
    [K_GND_DIR] = {"environment", "ground_slope_dir_deg", "ground_slope_dir_deg", ON_NONE, KT_DEG,
                   R_CONST, 0, "deg", N_},
    [K_GND_MUF] = {"environment", "ground_mu_forward", "ground_mu_forward", ON_NONE, KT_NUMBER,
                   R_CONST, LH_GROUND_MU, "", N_},
    [K_GND_MUB] = {"environment", "ground_mu_backward", "ground_mu_backward", ON_NONE, KT_NUMBER,
                   R_CONST, LH_GROUND_MU, "", N_},
    [K_GND_MUT] = {"environment", "ground_mu_transverse", "ground_mu_transverse", ON_NONE,
                   KT_NUMBER, R_CONST, LH_GROUND_MU, "", N_},
    [K_GND_K] = {"environment", "ground_stiffness", "ground_stiffness", ON_NONE, KT_NUMBER, R_CONST,
                 LH_GROUND_STIFFNESS, "N/m^2", N_},
    [K_GND_C] = {"environment", "ground_damping", "ground_damping", ON_NONE, KT_NUMBER, R_CONST,
                 LH_GROUND_DAMPING, "N s/m^2", N_},
    [K_GND_VSLIP] = {"environment", "ground_v_slip", "ground_v_slip", ON_NONE, KT_NUMBER, R_CONST,
                     LH_GROUND_VSLIP, "m/s", N_},
};
#undef N_
const int lh_key_count = K_COUNT;
/* lhModel.given holds one bit per row */
typedef char lh_given_fits[K_COUNT <= 8 * (int)sizeof(((lhModel*)0)->given) ? 1 : -1];

static int same(double a, double b) {
  return !memcmp(&a, &b, sizeof(double));
}

int lh_key_find(const char* group, const char* key) {
  for (int r = 0; r < K_COUNT; r++) {
    const lhKeyRow* k = &lh_key_table[r];
    if (!strcmp(k->key, key) && (group ? k->group && !strcmp(k->group, group) : !k->group))
      return r;
  }
  return -1;
}

/* ---- items ---------------------------------------------------------------------------------- */

static int is_item(const lhModel* m, int on, int j) { /* body j (segments, shafts), joint j */
  switch (on) {
  case ON_SEGMENT:
    return m->body_segment[j] != 0;
  case ON_SHAFT:
    return m->body_segment[j] == 0;
  case ON_JOINT:
    return j >= 1;
  case ON_MOTOR:
    return j >= 1 && m->jnt_kind[j] == LH_JOINT_MOTOR;
  case ON_SPRING:
    return j >= 1 && m->jnt_kind[j] == LH_JOINT_SPRING;
  default:
    return 0;
  }
}

int lh_key_items(const lhModel* m, int on) {
  if (on == ON_NONE) return 1;
  if (on == ON_XYZ) return 3;
  if (on == ON_MODULE) return m->nmod;
  int n = 0;
  for (int j = 0; j <= m->njnt; j++) n += is_item(m, on, j);
  return n;
}

int lh_key_item_index(const lhModel* m, int on, int i) {
  if (on == ON_MODULE || on == ON_NONE || on == ON_XYZ) return i;
  for (int j = 0, k = 0; j <= m->njnt; j++)
    if (is_item(m, on, j) && k++ == i) return j;
  return -1;
}

int lh_key_next(const lhModel* m, int on, int j) {
  if (on == ON_XYZ) return j + 1 < 3 ? j + 1 : -1;
  for (j++; j <= m->njnt; j++)
    if (is_item(m, on, j)) return j;
  return -1;
}

int lh_key_item_of_body(const lhModel* m, int j, int* on) {
  *on = m->body_segment[j] ? ON_SEGMENT : ON_SHAFT;
  int k = 0;
  for (int b = 0; b < j; b++) k += is_item(m, *on, b);
  return k;
}

int lh_key_item_of_joint(const lhModel* m, int j, int* on) {
  *on = m->jnt_kind[j] == LH_JOINT_MOTOR ? ON_MOTOR : ON_SPRING;
  int k = 0;
  for (int b = 1; b < j; b++) k += is_item(m, *on, b);
  return k;
}

/* ---- values ------------------------------------------------------------------------------- */

static double* gait_slot(lhGait* g, int row) {
  switch (row) {
  case K_FREQ:
    return &g->freq;
  case K_AMP_DEG:
  case K_AMP_RAD:
    return &g->amp;
  case K_WAVES:
    return &g->waves;
  case K_TURN:
    return &g->turn;
  case K_RAMP:
    return &g->ramp;
  case K_CPG_W:
    return &g->cpg_w;
  case K_CPG_A:
    return &g->cpg_a;
  case K_PITCH_AMP:
    return &g->pitch_amp;
  case K_PITCH_WAVES:
    return &g->pitch_waves;
  case K_PITCH_OFFSET:
    return &g->pitch_offset;
  case K_PITCH_PHASE:
    return &g->pitch_phase;
  case K_ROLL_AMP:
    return &g->roll_amp;
  case K_ROLL_WAVES:
    return &g->roll_waves;
  case K_ROLL_OFFSET:
    return &g->roll_offset;
  case K_ROLL_PHASE:
    return &g->roll_phase;
  case K_CPG_PITCH_AMP:
    return &g->cpg_pitch_amp;
  case K_CPG_PITCH_LAG:
    return &g->cpg_pitch_lag;
  case K_CPG_PITCH_OFFSET:
    return &g->cpg_pitch_offset;
  case K_CPG_ROLL_AMP:
    return &g->cpg_roll_amp;
  case K_CPG_ROLL_LAG:
    return &g->cpg_roll_lag;
  case K_CPG_ROLL_OFFSET:
    return &g->cpg_roll_offset;
  default:
    return NULL;
  }
}

double* lh_key_slot(lhModel* m, int row, int j) {
  switch (row) {
  case K_SEG_LENGTH:
  case K_SH_LENGTH:
    return &m->body_length[j];
  case K_SEG_MASS:
  case K_SH_MASS:
    return &m->body_mass[j];
  case K_SEG_MS:
  case K_SH_MS:
    return &m->body_ms[j];
  case K_SEG_INERTIA:
  case K_SH_INERTIA:
    return &m->body_inertia[j];
  case K_SEG_HEIGHT:
    return &m->body_height[j];
  case K_SEG_PERIMETER:
    return &m->body_perimeter[j];
  case K_SEG_WIDTH:
    return &m->body_width[j];
  case K_SEG_IX:
    return &m->body_inertia_x[j];
  case K_SEG_IY:
    return &m->body_inertia_y[j];
  case K_SEG_VOLUME:
    return &m->body_volume[j];
  case K_JNT_OFFSET:
    return &m->jnt_offset[j];
  case K_KP:
    return &m->jnt_kp[j];
  case K_KD:
    return &m->jnt_kd[j];
  case K_KE:
    return &m->jnt_ke[j];
  case K_DE:
    return &m->jnt_de[j];
  case K_TORQUE:
    return &m->torque_limit;
  case K_SPEED:
    return &m->speed_limit;
  case K_RHO:
    return &m->rho_f;
  case K_CM:
    return &m->cm;
  case K_CF:
    return &m->cf;
  case K_CD:
    return &m->cd;
  case K_GRAVITY:
    return &m->gravity;
  case K_CURRENT:
    return &m->current[j];
  case K_SURFACE_Z:
    return &m->surface_z;
  case K_GND_Z:
    return &m->ground.z;
  case K_GND_SLOPE:
    return &m->ground.slope;
  case K_GND_DIR:
    return &m->ground.slope_dir;
  case K_GND_MUF:
    return &m->ground.mu_forward;
  case K_GND_MUB:
    return &m->ground.mu_backward;
  case K_GND_MUT:
    return &m->ground.mu_transverse;
  case K_GND_K:
    return &m->ground.stiffness;
  case K_GND_C:
    return &m->ground.damping;
  case K_GND_VSLIP:
    return &m->ground.v_slip;
  default:
    return gait_slot(&m->gait, row);
  }
}

double lh_key_default(const lhModel* m, int row, int j) {
  const lhKeyRow* k = &lh_key_table[row];
  switch (k->rule) {
  case R_CONST:
    return k->def;
  case R_ZERO:
    return 0;
  case R_HALF_ML:
    return m->body_mass[j] * m->body_length[j] / 2; /* a uniform segment */
  case R_THIRD_ML2:
    return m->body_mass[j] * m->body_length[j] * m->body_length[j] / 3;
  case R_PREV_LENGTH:
    return m->body_length[j - 1]; /* the joint at the end of the previous body */
  case R_NEUTRAL:
    return m->body_mass[j] / m->rho_f;
  case R_GAIT: {
    lhGait g = lh_gait_default();
    const double* v = gait_slot(&g, row);
    return v ? *v : NAN;
  }
  default:
    return NAN;
  }
}

static int any_buoy(const lhModel* m) {
  for (int j = 0; j <= m->njnt; j++)
    if (m->body_segment[j] && m->body_buoy[j]) return 1;
  return 0;
}

static double com_default(const lhModel* m, int j, int k) {
  return k == 0 && m->body_mass[j] > 0 ? m->body_ms[j] / m->body_mass[j] : 0;
}

int lh_key_differs(const lhModel* m, int row) {
  const int r = lh_key_bit(row);
  const lhKeyRow* k = &lh_key_table[r];
  lhModel* mm = (lhModel*)m; /* lh_key_slot's pointers are only read here */
  switch (r) {
  case K_NAME:
    return strcmp(m->name, "unnamed") != 0;
  case K_SATURATE:
    return m->saturate != 0;
  case K_GAUSS:
    return m->ngauss != 6;
  case K_QUAD:
    return m->quadrature != LH_QUAD_GAUSS;
  case K_TERMS:
    return m->hydro != LH_HYDRO_ALL;
  case K_CONTROLLER:
    return m->gait.cpg != 0;
  case K_START:
    return m->start_ground != 0;
  case K_CPG_PITCH_AMP: /* the per-axis CPG: the keys of the laws the model has motors for */
  case K_CPG_PITCH_LAG: /* written, so that the file keeps it */
  case K_CPG_PITCH_OFFSET:
  case K_CPG_ROLL_AMP:
  case K_CPG_ROLL_LAG:
  case K_CPG_ROLL_OFFSET: {
    if (!m->gait.cpg_axes) return 0;
    const int law = r >= K_CPG_ROLL_AMP ? 2 : 1;
    for (int j = 1; j <= m->njnt; j++)
      if (m->jnt_motor[j] && lh_axis_law(m->jnt_a[j]) == law) return 1;
    return 0;
  }
  case K_GND_Z: /* the ground's presence: written whenever there is one */
    return m->ground.on != 0;
  case K_GND_SLOPE:
  case K_GND_DIR:
  case K_GND_MUF:
  case K_GND_MUB:
  case K_GND_MUT:
  case K_GND_K:
  case K_GND_C:
  case K_GND_VSLIP:
    if (!m->ground.on) return 0; /* no ground: its values are not the model's */
    break;
  case K_JNT_AXIS:
    for (int j = 1; j <= m->njnt; j++)
      if (!same(m->jnt_axis[j][0], 0) || !same(m->jnt_axis[j][1], 0) || !same(m->jnt_axis[j][2], 1))
        return 1;
    return 0;
  case K_SEG_COB:
    for (int j = 0; j <= m->njnt; j++)
      if (m->body_segment[j] && m->body_buoy[j])
        for (int c = 0; c < 3; c++)
          if (!same(m->body_cob[j][c], com_default(m, j, c))) return 1;
    return 0;
  case K_SEG_VOLUME:
    for (int j = 0; j <= m->njnt; j++)
      if (m->body_segment[j] && m->body_buoy[j] &&
          !same(m->body_volume[j], m->body_mass[j] / m->rho_f))
        return 1;
    return 0;
  default:
    break;
  }
  if (k->type != KT_NUMBER && k->type != KT_DEG) return 0;
  if (k->rule == R_REQUIRED || k->rule == R_ALWAYS) return 1;
  if (k->on == ON_NONE) return !same(*lh_key_slot(mm, r, 0), lh_key_default(m, r, 0));
  for (int j = lh_key_next(m, k->on, -1); j >= 0; j = lh_key_next(m, k->on, j))
    if (!same(*lh_key_slot(mm, r, j), lh_key_default(m, r, j))) return 1;
  return 0;
}

/* ---- the spec ------------------------------------------------------------------------------ */

void lh_spec_effective(const lhModel* m, unsigned char out[16]) {
  unsigned char g[16];
  memcpy(g, m->given, sizeof(g));
  for (int r = 0; r < K_COUNT; r++) {
    const lhKeyRow* k = &lh_key_table[r];
    if (k->alias >= 0 || k->rule == R_IGNORED) continue;
    if (k->rule == R_REQUIRED || k->rule == R_ALWAYS || lh_key_differs(m, r)) lh_given_set(g, r);
  }
  /* segments with buoyancy whose volume and centre are both the defaults: the file says so by a
   * volume (the writer writes the neutral ones) */
  if (any_buoy(m) && !lh_given_get(g, K_SEG_VOLUME) && !lh_given_get(g, K_SEG_COB))
    lh_given_set(g, K_SEG_VOLUME);
  memcpy(out, g, sizeof(g));
}

void lh_spec_settle(lhModel* m) {
  lh_spec_effective(m, m->given);
}

void lh_spec_give(lhModel* m, const char* group, const char* key) {
  const int r = lh_key_find(group, key);
  if (r >= 0) lh_given_set(m->given, r);
}

void lh_spec_derive(lhModel* m, const unsigned char* given, int* neutral) {
  *neutral = 0;
  m->gait.cpg_axes = 0; /* the per-axis CPG: on when any of its keys is given */
  for (int r = K_CPG_PITCH_AMP; r <= K_CPG_ROLL_OFFSET; r++)
    if (lh_given_get(given, r)) m->gait.cpg_axes = 1;
  for (int r = 0; r < K_COUNT; r++) {
    const lhKeyRow* k = &lh_key_table[r];
    if (k->alias >= 0 || lh_given_get(given, r)) continue;
    switch (r) {
    case K_NAME:
      memset(m->name, 0, sizeof(m->name));
      snprintf(m->name, sizeof(m->name), "unnamed");
      continue;
    case K_SATURATE:
      m->saturate = 0;
      continue;
    case K_GAUSS:
      m->ngauss = 6;
      continue;
    case K_QUAD:
      m->quadrature = LH_QUAD_GAUSS;
      continue;
    case K_TERMS:
      m->hydro = LH_HYDRO_ALL;
      continue;
    case K_CONTROLLER:
      m->gait.cpg = 0;
      continue;
    case K_START:
      m->start_ground = 0;
      continue;
    case K_JNT_AXIS:
      for (int j = 1; j <= m->njnt; j++)
        m->jnt_axis[j][0] = m->jnt_axis[j][1] = 0, m->jnt_axis[j][2] = 1;
      continue;
    case K_SEG_VOLUME:
    case K_SEG_COB:
      continue; /* below */
    default:
      break;
    }
    if ((k->type != KT_NUMBER && k->type != KT_DEG) || k->rule == R_REQUIRED) continue;
    if (k->on == ON_NONE) {
      *lh_key_slot(m, r, 0) = lh_key_default(m, r, 0);
      continue;
    }
    for (int j = lh_key_next(m, k->on, -1); j >= 0; j = lh_key_next(m, k->on, j))
      *lh_key_slot(m, r, j) = lh_key_default(m, r, j);
  }
  /* buoyancy (docs/3d.md): a volume or a centre given gives both to every segment, the other one
   * the neutral volume (computed once the rules passed, so that a density of 0 is blamed, not the
   * volume it would give) or the centre of mass */
  const int gv = lh_given_get(given, K_SEG_VOLUME), gc = lh_given_get(given, K_SEG_COB);
  for (int j = 0; j <= m->njnt; j++) {
    if (!m->body_segment[j]) continue;
    m->body_buoy[j] = gv || gc;
    if (!gv) m->body_volume[j] = 0;
    if (!gc)
      for (int c = 0; c < 3; c++) m->body_cob[j][c] = gv ? com_default(m, j, c) : 0;
  }
  *neutral = gc && !gv;
  /* a ground where any of its keys is given (docs/conventions.md, Ground contact) */
  m->ground.on = 0;
  for (int r = K_GND_Z; r <= K_GND_VSLIP; r++)
    if (lh_given_get(given, r)) m->ground.on = 1;
  if (!m->ground.on) memset(&m->ground, 0, sizeof(m->ground)); /* none: lh_model_new's zeros */
}

int lh_spec_compile(lhModel* m, lhModelFault* f) {
  int neutral;
  lh_spec_derive(m, m->given, &neutral);
  if (lh_model_validate(m, f)) return LH_ERR_MODEL;
  if (neutral) {
    for (int j = 0; j <= m->njnt; j++)
      if (m->body_segment[j]) m->body_volume[j] = m->body_mass[j] / m->rho_f;
    if (lh_model_validate(m, f)) return LH_ERR_MODEL;
  }
  char err[LH_ERRLEN];
  if (lh_model_finalize(m, err, sizeof(err))) { /* validated: cannot fail */
    memset(f, 0, sizeof(*f));
    f->body = f->joint = f->module = -1;
    snprintf(f->msg, sizeof(f->msg), "%s", err);
    snprintf(f->rule, sizeof(f->rule), "%s", err);
    return LH_ERR_MODEL;
  }
  return LH_OK;
}

/* ---- keys by name -------------------------------------------------------------------------- */

static void msgf(char* err, size_t errlen, const char* fmt, ...) {
  if (!err || !errlen) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, errlen, fmt, ap);
  va_end(ap);
}

int lh_key_parse(const lhModel* m, const char* key, int* row, long* index, char* err,
                 size_t errlen) {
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
  *index = -1;
  if (br) {
    char* end = NULL;
    errno = 0;
    *index = strtol(br + 1, &end, 10);
    if (end == br + 1 || errno || *end != ']' || end[1] || *index < 0 || br[1] == '+' ||
        br[1] == '-') {
      msgf(err, errlen, "model key '%s': the item must be [i] with 0 <= i, at the end", key);
      return LH_ERR_ARG;
    }
  }
  const int r = lh_key_find(group, name);
  if (r < 0) {
    msgf(err, errlen,
         "model key '%s': the model file has no key %s.%s (docs/model-format.md lists them)", key,
         group, name);
    return LH_ERR_ARG;
  }
  const lhKeyRow* k = &lh_key_table[r];
  if (k->type != KT_NUMBER && k->type != KT_DEG) {
    msgf(err, errlen,
         "model key '%s': %s.%s is not a number or a list of numbers (set it in the model file)",
         key, group, name);
    return LH_ERR_ARG;
  }
  const int items = lh_key_items(m, k->on);
  if (k->on != ON_NONE && items == 0) {
    msgf(err, errlen, "model key '%s': this model has no %s", key,
         k->on == ON_SHAFT    ? "shafts (no \"sea\" modules)"
         : k->on == ON_SPRING ? "springs (no \"sea\" or \"passive\" modules)"
                              : "motor joints (no \"sea\" or \"motor\" modules)");
    return LH_ERR_ARG;
  }
  if (k->on == ON_NONE && *index >= 0) {
    msgf(err, errlen, "model key '%s': %s.%s is one value (give it without [i])", key, group, name);
    return LH_ERR_ARG;
  }
  if (*index >= items) {
    msgf(err, errlen, "model key '%s': item %ld out of range (%s has %d items)", key, *index, group,
         items);
    return LH_ERR_ARG;
  }
  *row = r;
  return LH_OK;
}

int lh_model_get_value(const lhModel* m, const char* key, double* value, char* err, size_t errlen) {
  if (err && errlen) err[0] = 0;
  if (!m || !key || !value) {
    msgf(err, errlen, "lh_model_get_value: bad arguments");
    return LH_ERR_ARG;
  }
  int row;
  long index;
  int st = lh_key_parse(m, key, &row, &index, err, errlen);
  if (st) return st;
  const lhKeyRow* k = &lh_key_table[row];
  lhModel* mm = (lhModel*)m; /* read only */
  const double scale = k->type == KT_DEG ? 180.0 / M_PI : 1.0;
  if (k->on == ON_NONE) {
    *value = *lh_key_slot(mm, row, 0) * scale;
    return LH_OK;
  }
  if (index >= 0) {
    *value = *lh_key_slot(mm, row, lh_key_item_index(m, k->on, (int)index)) * scale;
    return LH_OK;
  }
  const int n = lh_key_items(m, k->on);
  const double v0 = *lh_key_slot(mm, row, lh_key_next(m, k->on, -1));
  for (int j = lh_key_next(m, k->on, -1); j >= 0; j = lh_key_next(m, k->on, j))
    if (!same(*lh_key_slot(mm, row, j), v0)) {
      msgf(err, errlen, "model key '%s': the %d items differ (give %s[i], i < %d)", key, n, key, n);
      return LH_ERR_ARG;
    }
  *value = v0 * scale;
  return LH_OK;
}

void lh_fmt_num(char* out, size_t outlen, double x) {
  if (!isfinite(x)) {
    snprintf(out, outlen, "null");
    return;
  }
  for (int p = 15; p <= 17; p++) {
    snprintf(out, outlen, "%.*g", p, x);
    if (same(strtod(out, NULL), x)) return;
  }
}
