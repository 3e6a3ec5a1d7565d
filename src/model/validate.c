/* SPDX-License-Identifier: MIT */
/* Model validation: the physical bounds (docs/model-format.md, "Bounds") and the rules of a model
 * and a gait, each fault naming the body, joint or module, the lhModel field and the rule broken
 * (lh_model_validate, lh_gait_validate, lh_gait_check). src/model/model.c has the layout, the
 * built-in models, lh_model_finalize and the setters. */
#include "lighthill/lighthill.h"
#include "internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* ---- the rules: lh_model_validate, the only validator of a model ---------------------------- */

/* Physical bounds, SI units (docs/model-format.md, "Bounds"; change both together). tiny: the
 * least value allowed where the value must be > 0 (a segment's length, mass, height and
 * perimeter, the density, the gait frequency; a mass that is not 0; the inertia of a body with no
 * mass), 0 where there is none; max: the largest magnitude allowed. */
typedef struct Bound {
  const char* field; /* lhModel field */
  const char* unit;  /* "" for a pure number */
  double tiny, max;
} Bound;

enum {
  B_LENGTH,
  B_MASS,
  B_MS,
  B_INERTIA,
  B_HEIGHT,
  B_PERIMETER,
  B_OFFSET,
  B_KP,
  B_KD,
  B_KE,
  B_DE,
  B_RHO,
  B_CM,
  B_CF,
  B_CD,
  B_TORQUE,
  B_SPEEDLIM,
  B_FREQ,
  B_AMP,
  B_WAVES,
  B_TURN,
  B_RAMP,
  B_CPGW,
  B_CPGA,
  B_WIDTH,
  B_IXX,
  B_IYY,
  B_VOLUME,
  B_COB,
  B_GRAVITY,
  B_AXIS,
  NBOUND
};

static const Bound bounds[NBOUND] = {
    [B_LENGTH] = {"body_length", "m", 1e-9, 100},
    [B_MASS] = {"body_mass", "kg", 1e-9, 1e6},
    [B_MS] = {"body_ms", "kg m", 0, 1e8}, /* |m c|: the mass bound times the length bound */
    [B_INERTIA] = {"body_inertia", "kg m^2", 1e-15, 1e6},
    [B_HEIGHT] = {"body_height", "m", 1e-9, 100},
    [B_PERIMETER] = {"body_perimeter", "m", 1e-9, 100},
    [B_OFFSET] = {"jnt_offset", "m", 0, 100},
    [B_KP] = {"jnt_kp", "N m/rad", 0, 1e9},
    [B_KD] = {"jnt_kd", "N m s/rad", 0, 1e9},
    [B_KE] = {"jnt_ke", "N m/rad", 0, 1e9},
    [B_DE] = {"jnt_de", "N m s/rad", 0, 1e9},
    [B_RHO] = {"rho_f", "kg/m^3", 1e-3, 1e5},
    [B_CM] = {"cm", "", 0, 1e3},
    [B_CF] = {"cf", "", 0, 1e3},
    [B_CD] = {"cd", "", 0, 1e3},
    [B_TORQUE] = {"torque_limit", "N m", 0, 1e6},
    [B_SPEEDLIM] = {"speed_limit", "rad/s", 0, 1e6},
    [B_FREQ] = {"gait.freq", "Hz", 1e-6, 1e4},
    [B_AMP] = {"gait.amp", "rad", 0, M_PI}, /* |A| < pi (strict): checked on its own below */
    [B_WAVES] = {"gait.waves", "", 0, 100},
    [B_TURN] = {"gait.turn", "", 0, 100},
    [B_RAMP] = {"gait.ramp", "s", 0, 1e6},
    [B_CPGW] = {"gait.cpg_w", "1/s", 0, 1e6},
    [B_CPGA] = {"gait.cpg_a", "1/s", 0, 1e6},
    [B_WIDTH] = {"body_width", "m", 1e-9, 100},
    [B_IXX] = {"body_inertia_x", "kg m^2", 0, 1e6},
    [B_IYY] = {"body_inertia_y", "kg m^2", 0, 1e6},
    [B_VOLUME] = {"body_volume", "m^3", 0, 1e6},
    [B_COB] = {"body_cob", "m", 0, 100},
    [B_GRAVITY] = {"gravity", "m/s^2", 0, 1e3},
    [B_AXIS] = {"jnt_axis", "", 0, 1e6},
};

/* what a value must be besides finite and within its bound */
enum { V_ANY, V_NONNEG, V_POS, V_ZERO_OR_TINY };

/* the item a rule is about, as the message names it */
typedef struct Item {
  int body, joint, module;
  char name[48]; /* "[3] (segment)" or "" */
} Item;

static const Item no_item = {-1, -1, -1, ""};

static Item body_item(const lhModel* m, int j) {
  Item it = {j, -1, j >= 1 ? m->jnt_module[j] : -1, ""};
  const char* what = !m->body_segment[j] ? "shaft"
                     : j == 0            ? "head"
                     : j == m->njnt      ? "tail"
                                         : "segment";
  snprintf(it.name, sizeof(it.name), "[%d] (%s)", j, what);
  return it;
}

static Item joint_item(const lhModel* m, int j) {
  Item it = {-1, j, m->jnt_module[j], ""};
  snprintf(it.name, sizeof(it.name), "[%d] (%s joint)", j,
           m->jnt_kind[j] == LH_JOINT_MOTOR ? "motor" : "spring");
  return it;
}

/* Fill f (when not NULL): msg is "FIELD[ITEM] (WHAT): RULE". Returns LH_ERR_MODEL. */
static int fault(lhModelFault* f, const Item* it, const char* field, const char* fmt, ...) {
  if (!f) return LH_ERR_MODEL;
  f->body = it->body;
  f->joint = it->joint;
  f->module = it->module;
  snprintf(f->field, sizeof(f->field), "%s", field);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(f->rule, sizeof(f->rule), fmt, ap);
  va_end(ap);
  /* the rule is cut to leave room for the item and the field */
  snprintf(f->msg, sizeof(f->msg), "%.31s%.47s: %.400s", field, it->name, f->rule);
  return LH_ERR_MODEL;
}

/* " kg" (or "" for a pure number) */
static const char* sp_unit(const Bound* b, char* buf, size_t n) {
  snprintf(buf, n, "%s%s", b->unit[0] ? " " : "", b->unit);
  return buf;
}

/* The rules of one value: finite, its sign (what), its bound. */
static int value_rule(lhModelFault* f, const Item* it, int bi, double v, int what) {
  const Bound* b = &bounds[bi];
  char u[24];
  sp_unit(b, u, sizeof(u));
  if (!isfinite(v)) return fault(f, it, b->field, "not a finite number");
  if (what == V_POS && !(v > 0)) return fault(f, it, b->field, "%g%s must be > 0", v, u);
  if ((what == V_NONNEG || what == V_ZERO_OR_TINY) && !(v >= 0))
    return fault(f, it, b->field, "%g%s must be >= 0", v, u);
  if ((what == V_POS || (what == V_ZERO_OR_TINY && v != 0)) && v < b->tiny)
    return fault(f, it, b->field, "%g%s is below the bound of %g%s%s", v, u, b->tiny, u,
                 what == V_ZERO_OR_TINY ? " (0, or at least that)" : "");
  if (fabs(v) > b->max)
    return fault(f, it, b->field, "%g%s exceeds the bound of %s%g%s", v, u,
                 what == V_ANY ? "+-" : "", b->max, u);
  return LH_OK;
}

static int gait_rules(const lhGait* g, lhModelFault* f) {
  const Item* no = &no_item;
  int st;
  if ((st = value_rule(f, no, B_FREQ, g->freq, V_POS))) return st;
  if (!isfinite(g->amp)) return fault(f, no, "gait.amp", "not a finite number");
  if (!(fabs(g->amp) < M_PI))
    return fault(f, no, "gait.amp",
                 "%g rad (%g deg) must be below pi rad (180 deg) in magnitude (a set point "
                 "beyond a half turn is meaningless)",
                 g->amp, g->amp * 180 / M_PI);
  if ((st = value_rule(f, no, B_WAVES, g->waves, V_ANY))) return st;
  if ((st = value_rule(f, no, B_TURN, g->turn, V_ANY))) return st;
  {
    double peak = fabs(g->amp) * (1 + fabs(g->turn)); /* the largest set point, |A| (1 + |alpha|) */
    if (!(peak < M_PI))
      return fault(f, no, "gait.turn",
                   "the set points reach |A| (1 + |alpha|) = %g rad (%g deg) with A = %g rad (%g "
                   "deg) and alpha = %g: must be below pi rad (180 deg)",
                   peak, peak * 180 / M_PI, g->amp, g->amp * 180 / M_PI, g->turn);
  }
  if ((st = value_rule(f, no, B_RAMP, g->ramp, V_NONNEG))) return st;
  {
    /* the 3-D laws (docs/3d.md, Gaits): each wave and its offset below a half turn together */
    const char* nm[8] = {"gait.pitch_amp",   "gait.pitch_offset", "gait.pitch_waves",
                         "gait.pitch_phase", "gait.roll_amp",     "gait.roll_offset",
                         "gait.roll_waves",  "gait.roll_phase"};
    const double v[8] = {g->pitch_amp, g->pitch_offset, g->pitch_waves, g->pitch_phase,
                         g->roll_amp,  g->roll_offset,  g->roll_waves,  g->roll_phase};
    for (int k = 0; k < 8; k++) {
      if (!isfinite(v[k])) return fault(f, no, nm[k], "not a finite number");
      const double lim = (k % 4) < 2 ? M_PI : k % 4 == 2 ? 100 : 2 * M_PI;
      if (!(fabs(v[k]) <= lim))
        return fault(f, no, nm[k], "%g%s exceeds the bound of +-%g%s", v[k],
                     k % 4 == 2 ? "" : " rad", lim, k % 4 == 2 ? "" : " rad");
    }
    for (int k = 0; k < 8; k += 4)
      if (!(fabs(v[k]) + fabs(v[k + 1]) < M_PI))
        return fault(f, no, nm[k + 1],
                     "the set points reach |A| + |offset| = %g rad (%g deg): must be below pi "
                     "rad (180 deg)",
                     fabs(v[k]) + fabs(v[k + 1]), (fabs(v[k]) + fabs(v[k + 1])) * 180 / M_PI);
  }
  if (g->cpg != 0 && g->cpg != 1) return fault(f, no, "gait.cpg", "%d must be 0 or 1", g->cpg);
  {
    /* the per-axis CPG (docs/3d.md, CPG for every motor): amplitude and offset below a half turn
     * together, the lag within a turn; all 0 unless cpg_axes */
    const char* nm[6] = {"gait.cpg_pitch_amp", "gait.cpg_pitch_offset", "gait.cpg_pitch_lag",
                         "gait.cpg_roll_amp",  "gait.cpg_roll_offset",  "gait.cpg_roll_lag"};
    const double v[6] = {g->cpg_pitch_amp, g->cpg_pitch_offset, g->cpg_pitch_lag,
                         g->cpg_roll_amp,  g->cpg_roll_offset,  g->cpg_roll_lag};
    if (g->cpg_axes != 0 && g->cpg_axes != 1)
      return fault(f, no, "gait.cpg_axes", "%d must be 0 or 1", g->cpg_axes);
    for (int k = 0; k < 6; k++) {
      if (!isfinite(v[k])) return fault(f, no, nm[k], "not a finite number");
      if (!(fabs(v[k]) <= 2 * M_PI))
        return fault(f, no, nm[k], "%g rad exceeds the bound of +-%g rad", v[k], 2 * M_PI);
      if (v[k] != 0 && !g->cpg_axes)
        return fault(f, no, nm[k], "%g rad without the per-axis CPG (gait.cpg_axes = 0)", v[k]);
    }
    for (int k = 0; k < 6; k += 3)
      if (!(fabs(v[k]) + fabs(v[k + 1]) < M_PI))
        return fault(f, no, nm[k + 1],
                     "the set points reach |A| + |offset| = %g rad (%g deg): must be below pi "
                     "rad (180 deg)",
                     fabs(v[k]) + fabs(v[k + 1]), (fabs(v[k]) + fabs(v[k + 1])) * 180 / M_PI);
  }
  if ((st = value_rule(f, no, B_CPGW, g->cpg_w, V_NONNEG))) return st;
  if ((st = value_rule(f, no, B_CPGA, g->cpg_a, V_POS))) return st;
  return LH_OK;
}

/* The layout must be what lh_model_new makes of mod_kind (the recursion and the controller
 * index by it), in the allocation lh_model_new made for it. */
static int layout_rules(const lhModel* m, lhModelFault* f) {
  const Item* no = &no_item;
  if (m->nmod < 1 || m->nmod > LH_MODEL_MAXMOD)
    return fault(f, no, "nmod", "%d is out of range 1..%d (modules)", m->nmod, LH_MODEL_MAXMOD);
  {
    if (m->nbody < 2 || m->nbytes != lh_model_layout_bytes(m->nmod, m->nbody))
      return fault(f, no, m->nbody < 2 ? "nbody" : "nbytes",
                   "layout: not the allocation lh_model_new made for %d modules and %d bodies",
                   m->nmod, m->nbody);
  }
  int j = 0, motor = 0;
  for (int i = 0; i < m->nmod; i++) {
    Item it = {-1, -1, i, ""};
    snprintf(it.name, sizeof(it.name), "[%d]", i);
    int k = m->mod_kind[i];
    if (k != LH_MODULE_SEA && k != LH_MODULE_MOTOR && k != LH_MODULE_PASSIVE)
      return fault(f, &it, "mod_kind", "unknown kind %d", k);
    j += k == LH_MODULE_SEA ? 2 : 1;
    motor += k != LH_MODULE_PASSIVE;
  }
  if (m->njnt != j || m->nbody != j + 1 || m->nmotor != motor)
    return fault(f, no,
                 m->njnt != j        ? "njnt"
                 : m->nbody != j + 1 ? "nbody"
                                     : "nmotor",
                 "layout: inconsistent (lh_model_new sets it)");
  if (!m->body_segment[0] || !m->body_segment[m->njnt])
    return fault(f, no, "body_segment", "layout: head and tail must be segments");
  j = 0;
  motor = 0;
  for (int i = 0; i < m->nmod; i++) {
    int sea = m->mod_kind[i] == LH_MODULE_SEA;
    for (int q = 0; q < 1 + sea; q++) {
      j++;
      int kind = sea                                 ? (q ? LH_JOINT_SPRING : LH_JOINT_MOTOR)
                 : m->mod_kind[i] == LH_MODULE_MOTOR ? LH_JOINT_MOTOR
                                                     : LH_JOINT_SPRING;
      int mot = kind == LH_JOINT_MOTOR ? ++motor : 0;
      int seg = !(sea && q == 0);
      const char* bad = m->jnt_kind[j] != kind      ? "jnt_kind"
                        : m->jnt_motor[j] != mot    ? "jnt_motor"
                        : m->jnt_module[j] != i     ? "jnt_module"
                        : m->body_segment[j] != seg ? "body_segment"
                                                    : NULL;
      if (bad) {
        Item it = {-1, j, i, ""};
        snprintf(it.name, sizeof(it.name), "[%d]", j);
        return fault(f, &it, bad,
                     "layout: inconsistent with the modules (lh_model_new sets it; "
                     "first)");
      }
    }
  }
  return LH_OK;
}

static int body_rules(const lhModel* m, int j, lhModelFault* f) {
  const Item it = body_item(m, j);
  const int seg = m->body_segment[j];
  const char* what = seg ? (j == 0 ? "head" : j == m->njnt ? "tail" : "segment") : "shaft";
  int st;
  if ((st = value_rule(f, &it, B_LENGTH, m->body_length[j], seg ? V_POS : V_NONNEG))) return st;
  if ((st = value_rule(f, &it, B_MASS, m->body_mass[j], seg ? V_POS : V_ZERO_OR_TINY))) return st;
  if ((st = value_rule(f, &it, B_MS, m->body_ms[j], V_ANY))) return st;
  if ((st = value_rule(f, &it, B_INERTIA, m->body_inertia[j], V_NONNEG))) return st;
  if ((st = value_rule(f, &it, B_HEIGHT, m->body_height[j], seg ? V_POS : V_NONNEG))) return st;
  if ((st = value_rule(f, &it, B_PERIMETER, m->body_perimeter[j], seg ? V_POS : V_NONNEG)))
    return st;
  if ((st = value_rule(f, &it, B_WIDTH, m->body_width[j], V_ZERO_OR_TINY))) return st;
  if ((st = value_rule(f, &it, B_IXX, m->body_inertia_x[j], V_NONNEG))) return st;
  if ((st = value_rule(f, &it, B_IYY, m->body_inertia_y[j], V_NONNEG))) return st;
  if (m->body_buoy[j] != 0 && m->body_buoy[j] != 1)
    return fault(f, &it, "body_buoy", "%d must be 0 (neutral) or 1 (volume and centre given)",
                 m->body_buoy[j]);
  if ((st = value_rule(f, &it, B_VOLUME, m->body_volume[j], V_NONNEG))) return st;
  for (int k = 0; k < 3; k++)
    if ((st = value_rule(f, &it, B_COB, m->body_cob[j][k], V_ANY))) return st;
  const double mass = m->body_mass[j], ms = m->body_ms[j], I = m->body_inertia[j];
  if (mass > 0 && m->body_inertia_y[j] != 0 && !(m->body_inertia_y[j] - ms * ms / mass >= -1e-15))
    return fault(f, &it, "body_inertia_y",
                 "%g kg m^2 is below ms^2/m = %g kg m^2 (negative inertia about the centre of "
                 "mass)",
                 m->body_inertia_y[j], ms * ms / mass);
  if (mass == 0) {
    if (I == 0)
      return fault(f, &it, "body_inertia",
                   "the %s has no inertia at all (mass and inertia are both 0)", what);
    if (I < bounds[B_INERTIA].tiny)
      return fault(f, &it, "body_inertia",
                   "%g kg m^2 is below the bound of %g kg m^2 (the %s has no mass: its inertia "
                   "is all it has)",
                   I, bounds[B_INERTIA].tiny, what);
    if (ms != 0) return fault(f, &it, "body_ms", "must be 0 when the mass is 0");
  } else {
    /* the angular inertia about the centre of mass, I_O - ms^2/m, cannot be negative */
    double lim = ms * ms / mass;
    if (!(I - lim >= -1e-15))
      return fault(f, &it, "body_inertia",
                   "%g kg m^2 is below ms^2/m = %g kg m^2, first moment squared over mass "
                   "(negative inertia about the centre of mass)",
                   I, lim);
  }
  return LH_OK;
}

/* The derived constants lh_model_finalize computes from values within the bounds are finite;
 * check it all the same (a bound changed carelessly must not let an infinity through). */
static int derived_rules(const lhModel* m, lhModelFault* f) {
  double total_mass = 0, total_length = m->body_length[m->njnt];
  for (int j = 0; j <= m->njnt; j++) {
    total_mass += m->body_mass[j];
    if (j >= 1) total_length += m->jnt_offset[j];
    if (!m->body_segment[j]) continue;
    const double h = m->body_height[j], l = m->body_length[j];
    const double ma = m->cm * m->rho_f * M_PI * h * h / 4;
    const double v[5] = {ma, m->cf * m->rho_f * m->body_perimeter[j], m->cd * m->rho_f * h,
                         l * l * l / 3 * ma, m->body_ms[j] * m->body_ms[j] / m->body_mass[j]};
    const char* nm[5] = {"seg_ma", "seg_C1", "seg_C2", "body_Mreact", "body_M"};
    for (int k = 0; k < 5; k++)
      if (!isfinite(v[k])) {
        Item it = body_item(m, j);
        return fault(f, &it, nm[k], "the derived %s is not a finite number", nm[k]);
      }
  }
  if (!isfinite(total_mass) || !isfinite(total_length))
    return fault(f, &no_item, isfinite(total_mass) ? "total_length" : "total_mass",
                 "the derived total is not a finite number");
  return LH_OK;
}

int lh_model_validate(const lhModel* m, lhModelFault* f) {
  const Item* no = &no_item;
  int st;
  if (f) {
    memset(f, 0, sizeof(*f));
    f->body = f->joint = f->module = -1;
  }
  if (!m) return fault(f, no, "model", "no model (NULL)");
  if ((st = layout_rules(m, f))) return st;
  for (int j = 0; j <= m->njnt; j++)
    if ((st = body_rules(m, j, f))) return st;
  for (int j = 1; j <= m->njnt; j++) {
    const Item it = joint_item(m, j);
    if ((st = value_rule(f, &it, B_OFFSET, m->jnt_offset[j], V_NONNEG))) return st;
    if ((st = value_rule(f, &it, B_KP, m->jnt_kp[j], V_NONNEG))) return st;
    if ((st = value_rule(f, &it, B_KD, m->jnt_kd[j], V_NONNEG))) return st;
    if ((st = value_rule(f, &it, B_KE, m->jnt_ke[j], V_NONNEG))) return st;
    if ((st = value_rule(f, &it, B_DE, m->jnt_de[j], V_NONNEG))) return st;
    const double* a = m->jnt_axis[j];
    for (int k = 0; k < 3; k++)
      if ((st = value_rule(f, &it, B_AXIS, a[k], V_ANY))) return st;
    /* |a| scaled by its largest component: the squares of (1e-300, 0, 0) underflow to 0, which
     * would read as "0: z" */
    const double s = fmax(fabs(a[0]), fmax(fabs(a[1]), fabs(a[2])));
    const double na =
        s > 0
            ? s * sqrt((a[0] / s) * (a[0] / s) + (a[1] / s) * (a[1] / s) + (a[2] / s) * (a[2] / s))
            : 0;
    if (na != 0 && !(na >= 1e-9))
      return fault(f, &it, "jnt_axis",
                   "(%g, %g, %g) is too short to give a direction (|a| = %g, must be >= 1e-9, "
                   "or 0 for z)",
                   a[0], a[1], a[2], na);
  }
  if ((st = value_rule(f, no, B_GRAVITY, m->gravity, V_NONNEG))) return st;
  if (m->force3d != 0 && m->force3d != 1)
    return fault(f, no, "force3d", "%d must be 0 or 1", m->force3d);
  if ((st = lh_current_rules(m, f))) return st;
  if ((st = lh_surface_rules(m, f))) return st;
  if ((st = lh_ground_rules(m, f))) return st;
  if ((st = value_rule(f, no, B_RHO, m->rho_f, V_POS))) return st;
  if ((st = value_rule(f, no, B_CM, m->cm, V_NONNEG))) return st;
  if ((st = value_rule(f, no, B_CF, m->cf, V_NONNEG))) return st;
  if ((st = value_rule(f, no, B_CD, m->cd, V_NONNEG))) return st;
  if (m->ngauss < 1 || m->ngauss > LH_MAXGAUSS)
    return fault(f, no, "ngauss", "%d is out of range 1..%d", m->ngauss, LH_MAXGAUSS);
  if (m->quadrature != LH_QUAD_GAUSS && m->quadrature != LH_QUAD_EXACT)
    return fault(f, no, "quadrature",
                 "unknown quadrature %d (allowed: LH_QUAD_GAUSS = 0, LH_QUAD_EXACT = 1)",
                 m->quadrature);
  if ((st = value_rule(f, no, B_TORQUE, m->torque_limit, V_NONNEG))) return st;
  if ((st = value_rule(f, no, B_SPEEDLIM, m->speed_limit, V_NONNEG))) return st;
  if (m->saturate != 0 && m->saturate != 1)
    return fault(f, no, "saturate", "%d is neither 0 nor 1", m->saturate);
  if (m->saturate && !(m->torque_limit > 0))
    return fault(f, no, "saturate",
                 "saturation needs a torque_limit > 0 (it is %g N m): set the servo's limit",
                 m->torque_limit);
  if ((m->hydro & ~LH_HYDRO_ALL) != 0)
    return fault(f, no, "hydro", "unknown flags %d (allowed: LH_HYDRO_* = 1, 2, 4)", m->hydro);
  if ((st = gait_rules(&m->gait, f))) return st;
  if (!memchr(m->name, 0, sizeof(m->name)))
    return fault(f, no, "name", "not terminated within its %zu bytes", sizeof(m->name));
  return derived_rules(m, f);
}

int lh_gait_validate(const lhGait* g, lhModelFault* f) {
  lhModelFault tmp;
  return gait_rules(g, f ? f : &tmp);
}

int lh_gait_check(const lhGait* g, char* err, size_t errlen) {
  lhModelFault f;
  int st = gait_rules(g, &f);
  if (st && err && errlen) snprintf(err, errlen, "%s", f.msg);
  return st;
}
