/* SPDX-License-Identifier: MIT */
/* Model: layout, the built-in AmphiBot III (Table 1, section 5.2.2), validation and the derived
 * constants (added inertia (11) corrected as in docs/conventions.md, Added inertia (11), C_1, C_2,
 * Gauss-Legendre rule). */
#include "lighthill/lighthill.h"
#include "dynamics/spatial.h"
#include "internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(char* err, size_t errlen, int code, const char* fmt, ...) {
  if (err && errlen) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return code;
}

/* The array fields of lhModel, with the count of entries each holds (B: nbody, M: nmod). The one
 * allocation of a model is the struct followed by these arrays in this order, each on a 64-byte
 * boundary (lh_model_new, model_bind). */
/* clang-format off */
#define LH_MODEL_ARRAYS(X) \
  X(mod_kind, M) X(body_segment, B) X(jnt_kind, B) X(jnt_motor, B) \
  X(jnt_module, B) X(body_length, B) X(body_mass, B) X(body_ms, B) \
  X(body_inertia, B) X(body_height, B) X(body_perimeter, B) X(jnt_offset, B) \
  X(jnt_kp, B) X(jnt_kd, B) X(jnt_ke, B) X(jnt_de, B) \
  X(jnt_axis, B) X(body_width, B) X(body_inertia_x, B) X(body_inertia_y, B) \
  X(body_buoy, B) X(body_volume, B) X(body_cob, B) X(body_M, B) \
  X(body_Mreact, B) X(body_Mtot, B) X(seg_ma, B) X(seg_C1, B) \
  X(seg_C2, B) X(jnt_a, B) X(body_M3, B) X(body_Mreact3, B) \
  X(body_Mtot3, B) X(seg_mb, B) X(seg_C2b, B) X(grav_f, B) \
  X(grav_m, B)
/* clang-format on */

static size_t pad64(size_t n) {
  return (n + 63) & ~(size_t)63;
}

/* Point m's arrays into base (the bytes after the struct), laid out as LH_MODEL_ARRAYS says for
 * m->nmod and m->nbody; returns the bytes they take. base NULL: only the size. */
static size_t model_bind(lhModel* m, char* base) {
  size_t at = 0;
  const size_t B = (size_t)m->nbody, M = (size_t)m->nmod;
#define LH_BIND(f, n)                                                                              \
  if (base) m->f = (void*)(base + at);                                                             \
  at += pad64(n * sizeof(*m->f));
  LH_MODEL_ARRAYS(LH_BIND)
#undef LH_BIND
  return at;
}

static size_t model_head(void) {
  return pad64(sizeof(lhModel));
}

/* The joints of nmod modules of these kinds: LH_OK with *njnt and *nmotor, or the fault. */
static int count_layout(int nmod, const int* kinds, int* njnt, int* nmotor, char* err,
                        size_t errlen) {
  if (nmod < 1 || nmod > LH_MODEL_MAXMOD)
    return fail(err, errlen, LH_ERR_MODEL,
                "modules: a count of %d modules is out of range (allowed: 1..%d, an int)", nmod,
                LH_MODEL_MAXMOD);
  int j = 0, motor = 0;
  for (int i = 0; i < nmod; i++) {
    int k = kinds ? kinds[i] : LH_MODULE_SEA;
    if (k != LH_MODULE_SEA && k != LH_MODULE_MOTOR && k != LH_MODULE_PASSIVE)
      return fail(err, errlen, LH_ERR_MODEL, "modules[%d].kind: unknown kind %d", i, k);
    j += k == LH_MODULE_SEA ? 2 : 1;
    motor += k != LH_MODULE_PASSIVE;
  }
  *njnt = j;
  *nmotor = motor;
  return LH_OK;
}

int lh_model_new(int nmod, const int* kinds, lhModel** out, char* err, size_t errlen) {
  if (!out) return fail(err, errlen, LH_ERR_ARG, "lh_model_new: out is NULL");
  *out = NULL;
  int njnt = 0, nmotor = 0;
  int st = count_layout(nmod, kinds, &njnt, &nmotor, err, errlen);
  if (st) return st;
  lhModel probe;
  memset(&probe, 0, sizeof(probe));
  probe.nmod = nmod;
  probe.nbody = njnt + 1;
  const size_t bytes = model_head() + model_bind(&probe, NULL);
  lhModel* m = calloc(1, bytes);
  if (!m)
    return fail(err, errlen, LH_ERR_NOMEM, "modules: out of memory for a model of %d modules",
                nmod);
  m->nmod = nmod;
  m->nbody = njnt + 1;
  m->nbytes = bytes;
  model_bind(m, (char*)m + model_head());
  int j = 0, motor = 0;
  m->body_segment[0] = 1;
  for (int i = 0; i < nmod; i++) {
    int k = kinds ? kinds[i] : LH_MODULE_SEA;
    m->mod_kind[i] = k;
    if (k == LH_MODULE_SEA) {
      j++; /* motor joint, then the shaft */
      m->jnt_kind[j] = LH_JOINT_MOTOR;
      m->jnt_motor[j] = ++motor;
      m->jnt_module[j] = i;
      m->body_segment[j] = 0;
      j++; /* spring joint, then the next segment */
      m->jnt_kind[j] = LH_JOINT_SPRING;
      m->jnt_module[j] = i;
      m->body_segment[j] = 1;
    } else {
      j++;
      m->jnt_kind[j] = k == LH_MODULE_MOTOR ? LH_JOINT_MOTOR : LH_JOINT_SPRING;
      m->jnt_motor[j] = k == LH_MODULE_MOTOR ? ++motor : 0;
      m->jnt_module[j] = i;
      m->body_segment[j] = 1;
    }
  }
  m->njnt = j;
  m->nmotor = motor;
  for (int k = 1; k <= j; k++) m->jnt_axis[k][2] = 1; /* yaw: the planar model */
  m->gravity = LH_GRAVITY;
  m->rho_f = 1000.0;
  m->ngauss = 6;
  m->hydro = LH_HYDRO_ALL;
  m->gait = lh_gait_default();
  *out = m;
  return LH_OK;
}

void lh_model_free(lhModel* m) {
  free(m);
}

lhModel* lh_model_copy(const lhModel* m) {
  if (!m || m->nbytes < model_head()) return NULL;
  lhModel* c = malloc(m->nbytes);
  if (!c) return NULL;
  memcpy(c, m, m->nbytes);
  model_bind(c, (char*)c + model_head());
  return c;
}

/* Same layout: the same counts and module kinds (then the same nbytes and array offsets). */
static int same_layout(const lhModel* a, const lhModel* b) {
  if (a->nmod != b->nmod || a->nbody != b->nbody || a->nbytes != b->nbytes) return 0;
  return !memcmp(a->mod_kind, b->mod_kind, sizeof(int) * (size_t)a->nmod);
}

int lh_model_assign(lhModel* dst, const lhModel* src) {
  if (!dst || !src || !same_layout(dst, src)) return LH_ERR_ARG;
  if (dst == src) return LH_OK;
  memcpy(dst, src, src->nbytes);
  model_bind(dst, (char*)dst + model_head());
  return LH_OK;
}

int lh_model_equal(const lhModel* a, const lhModel* b) {
  if (!a || !b) return a == b;
  if (!same_layout(a, b)) return 0;
  lhModel ta, tb; /* the structs with the same pointers, then bitwise */
  memcpy(&ta, a, sizeof(ta));
  memcpy(&tb, b, sizeof(tb));
  model_bind(&ta, (char*)a + model_head());
  model_bind(&tb, (char*)a + model_head());
  return !memcmp(&ta, &tb, sizeof(lhModel)) &&
         !memcmp((const char*)a + model_head(), (const char*)b + model_head(),
                 a->nbytes - model_head());
}

/* Fill one SEA-module robot with AmphiBot III's per-module values (Table 1). */
static void fill_amphibot(lhModel* m) {
  int n = m->njnt;
  for (int j = 0; j <= n; j++) {
    if (m->body_segment[j]) {
      int tail = j == n;
      m->body_length[j] = tail ? 0.2 : 0.097;
      m->body_mass[j] = tail ? 0.248 : 0.218;
      m->body_ms[j] = tail ? 9.7e-3 : 6.0e-3;
      m->body_inertia[j] = tail ? 8.35e-4 : 3.37e-4;
      m->body_height[j] = 0.057;
      m->body_perimeter[j] = 0.194;
    } else {
      m->body_inertia[j] = 2.2e-3; /* rotor inertia, shafts have no length, mass or first moment */
    }
    if (j >= 1) {
      m->jnt_offset[j] = m->body_length[j - 1]; /* joint at the end of the previous body */
      if (m->jnt_kind[j] == LH_JOINT_MOTOR) {
        m->jnt_kp[j] = 50.0;
        m->jnt_kd[j] = 0.25;
      } else {
        m->jnt_ke[j] = 1.5;
      }
    }
  }
  m->rho_f = 1000.0;
  m->cm = 0.5;
  m->cf = 0.006;
  m->cd = 1.75;
  m->ngauss = 6;
  m->hydro = LH_HYDRO_ALL;
  m->torque_limit = 0.57;
  m->gait = lh_gait_default();
}

int lh_model_amphibot_like(int nmod, lhModel** out, char* err, size_t errlen) {
  if (!out) return fail(err, errlen, LH_ERR_ARG, "lh_model_amphibot_like: out is NULL");
  lhModel* m = NULL;
  int st = lh_model_new(nmod, NULL, &m, err, errlen);
  if (st) return st;
  fill_amphibot(m);
  snprintf(m->name, sizeof(m->name), nmod == 7 ? "amphibot3" : "amphibot-like-%d", nmod);
  /* its spec: the keys models/amphibot3.json gives (Table 1 and section 5.2.2), the rest (the
   * joint offsets, the shafts' zero mass, first moment and length) left to the default rules */
  static const char* const given[][2] = {{NULL, "name"},
                                         {"segment", "first_moment"},
                                         {"segment", "inertia"},
                                         {"spring", "de"},
                                         {"fluid", "density"},
                                         {"fluid", "cm"},
                                         {"fluid", "cf"},
                                         {"fluid", "cd"},
                                         {"fluid", "terms"},
                                         {NULL, "gauss_points"},
                                         {"motor", "torque_limit"},
                                         {"gait", "freq"},
                                         {"gait", "amplitude_deg"},
                                         {"gait", "waves"},
                                         {"gait", "turn"},
                                         {"gait", "ramp"},
                                         {"gait", "controller"},
                                         {"gait", "cpg_w"},
                                         {"gait", "cpg_a"}};
  for (size_t k = 0; k < sizeof(given) / sizeof(given[0]); k++)
    lh_spec_give(m, given[k][0], given[k][1]);
  st = lh_model_finalize(m, err, errlen);
  if (st) {
    lh_model_free(m);
    return st;
  }
  *out = m;
  return LH_OK;
}

lhModel* lh_model_amphibot3(void) {
  lhModel* m = NULL;
  (void)lh_model_amphibot_like(7, &m, NULL, 0);
  return m;
}

/* P_N(z) and its derivative, by the three-term recurrence. */
static double legendre(int N, double z, double* dp) {
  double p0 = 1, p1 = z;
  for (int k = 2; k <= N; k++) {
    double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  *dp = N * (z * p1 - p0) / (z * z - 1);
  return p1;
}

/* Gauss-Legendre nodes and weights on [0, 1] (Newton on P_N, deterministic). */
static void gauss_legendre(int N, double* x, double* w) {
  for (int i = 0; i < N; i++) {
    double z = cos(M_PI * (i + 0.75) / (N + 0.5)), dp;
    for (int it = 0; it < 100; it++) {
      double dz = legendre(N, z, &dp) / dp;
      z -= dz;
      if (fabs(dz) < 1e-16) break;
    }
    legendre(N, z, &dp);
    /* node on [-1,1] is z (descending); map to [0,1] ascending */
    x[N - 1 - i] = 0.5 * (1 + z);
    w[N - 1 - i] = 1.0 / ((1 - z * z) * dp * dp); /* = 2/((1-z^2)P'^2) / 2 */
  }
}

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
    lhModel probe;
    memset(&probe, 0, sizeof(probe));
    probe.nmod = m->nmod;
    probe.nbody = m->nbody;
    if (m->nbody < 2 || m->nbytes != model_head() + model_bind(&probe, NULL))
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
  if (st) return fail(err, errlen, st, "%s", f.msg);
  return LH_OK;
}

int lh_model_finalize(lhModel* m, char* err, size_t errlen) {
  lhModelFault f;
  m->finalized = 0;
  if (lh_model_validate(m, &f)) return fail(err, errlen, LH_ERR_MODEL, "%s", f.msg);

  gauss_legendre(m->ngauss, m->gauss_x, m->gauss_w);
  m->total_mass = 0;
  m->total_length = 0;
  for (int j = 0; j <= m->njnt; j++) {
    const double ms[3] = {m->body_ms[j], 0, 0};
    const double I[9] = {0, 0, 0, 0, 0, 0, 0, 0, m->body_inertia[j]}; /* I_j a_j a_j^T */
    lhu_inertia(m->body_M[j], m->body_mass[j], ms, I);
    memset(m->body_Mreact[j], 0, sizeof(m->body_Mreact[j]));
    m->total_mass += m->body_mass[j];
    if (j >= 1) m->total_length += m->jnt_offset[j];
    m->seg_ma[j] = m->seg_C1[j] = m->seg_C2[j] = 0;
    if (m->body_segment[j]) {
      double h = m->body_height[j], l = m->body_length[j];
      /* section 5.2.2: M_bar_f = C_m rho_f pi h^2/4 n n^T, I_bar_f = 0; C_1 = C_f rho_f P,
       * C_2 = C_d rho_f h */
      m->seg_ma[j] = m->cm * m->rho_f * M_PI * h * h / 4;
      m->seg_C1[j] = m->cf * m->rho_f * m->body_perimeter[j];
      m->seg_C2[j] = m->cd * m->rho_f * h;
      if (m->hydro & LH_HYDRO_REACTIVE) {
        /* eq. (11) (docs/conventions.md, Added inertia (11)): [l Mb, l^2/2 Mb hat(s)^T; l^2/2
         * hat(s) Mb, l^3/3 hat(s)^T Mb hat(s)]
         */
        double Mb[9] = {0, 0, 0, 0, m->seg_ma[j], 0, 0, 0, 0};
        double sh[9];
        const double s[3] = {1, 0, 0};
        lhu_hat(sh, s);
        for (int a = 0; a < 3; a++)
          for (int b = 0; b < 3; b++) {
            double MbshT = 0, shMb = 0, shTMbsh = 0;
            for (int k = 0; k < 3; k++) {
              MbshT += Mb[3 * a + k] * sh[3 * b + k]; /* Mb hat(s)^T */
              shMb += sh[3 * a + k] * Mb[3 * k + b];
              for (int q = 0; q < 3; q++) shTMbsh += sh[3 * k + a] * Mb[3 * k + q] * sh[3 * q + b];
            }
            m->body_Mreact[j][6 * a + b] = l * Mb[3 * a + b];
            m->body_Mreact[j][6 * a + 3 + b] = l * l / 2 * MbshT;
            m->body_Mreact[j][6 * (3 + a) + b] = l * l / 2 * shMb;
            m->body_Mreact[j][6 * (3 + a) + 3 + b] = l * l * l / 3 * shTMbsh;
          }
      }
    }
    for (int k = 0; k < 36; k++) m->body_Mtot[j][k] = m->body_M[j][k] + m->body_Mreact[j][k];
  }
  m->total_length += m->body_length[m->njnt];
  lh_model_finalize3d(m);
  /* docs/conventions.md, Head acceleration (20): the in-plane coordinates (V_x, V_y, Omega_z) span
   * an invariant subspace when no inertia couples them to the out-of-plane ones (always so for the
   * planar bodies above); the recursion then runs its 6x6 algebra on those three rows and columns,
   * which is exact. The planar kernel also uses M_01 = M_05 = 0 (each body's first moment on its
   * x axis, again always so above), so every planar model gets nact = 3 (the general 6x6 path that
   * any other would need is the tests' reference, tests/ref_general.h, not the library's). */
  {
    static const int inplane[6] = {1, 1, 0, 0, 0, 1};
    int planar = 1;
    for (int j = 0; j <= m->njnt; j++) {
      for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++)
          if (inplane[a] != inplane[b] && m->body_Mtot[j][6 * a + b] != 0) planar = 0;
      const double* M = m->body_Mtot[j];
      if (M[1] != 0 || M[5] != 0 || M[6] != 0 || M[30] != 0) planar = 0;
    }
    m->nact = 0;
    for (int a = 0; a < 6; a++)
      if (!planar || inplane[a]) m->act[m->nact++] = a;
  }
  lh_spec_settle(m);
  m->finalized = 1;
  return LH_OK;
}

/* The setters below validate the edited model before they finalize it (lh_model_finalize fails
 * only where lh_model_validate does): a refused edit is undone before anything else is touched, so
 * that m is bitwise as it was (docs/api.md, Errors). */
static int set_refused(lhModel* m, char* err, size_t errlen) {
  lhModelFault f;
  if (lh_model_validate(m, &f)) return fail(err, errlen, LH_ERR_MODEL, "%s", f.msg);
  return LH_OK;
}

int lh_model_set_quadrature(lhModel* m, int quadrature, char* err, size_t errlen) {
  if (!m) return fail(err, errlen, LH_ERR_ARG, "lh_model_set_quadrature: the model is NULL");
  const int q0 = m->quadrature;
  m->quadrature = quadrature;
  int st = set_refused(m, err, errlen);
  if (st) {
    m->quadrature = q0;
    return st;
  }
  return lh_model_finalize(m, err, errlen);
}

int lh_model_set_hydro(lhModel* m, int flags, char* err, size_t errlen) {
  if (!m) return fail(err, errlen, LH_ERR_ARG, "lh_model_set_hydro: the model is NULL");
  const int h0 = m->hydro;
  m->hydro = flags;
  int st = set_refused(m, err, errlen);
  if (st) {
    m->hydro = h0;
    return st;
  }
  return lh_model_finalize(m, err, errlen);
}

int lh_model_set_force3d(lhModel* m, int force3d, char* err, size_t errlen) {
  if (!m) return fail(err, errlen, LH_ERR_ARG, "lh_model_set_force3d: the model is NULL");
  if (force3d != 0 && force3d != 1)
    return fail(err, errlen, LH_ERR_ARG, "force3d: %d must be 0 or 1", force3d);
  const int f0 = m->force3d;
  m->force3d = force3d;
  int st = set_refused(m, err, errlen);
  if (st) {
    m->force3d = f0;
    return st;
  }
  return lh_model_finalize(m, err, errlen);
}

int lh_state_size(const lhModel* m) {
  return (m->dim3 ? 13 : 6) + 2 * m->njnt + 6 * m->nmotor;
}

lhGait lh_gait_default(void) {
  lhGait g;
  memset(&g, 0, sizeof(g));
  g.freq = 1.0;
  g.amp = 25.0 * M_PI / 180.0;
  g.waves = 0.5;
  g.turn = 0.0;
  g.ramp = 0.0;
  g.cpg = 0;
  g.cpg_w = 10.0;
  g.cpg_a = 20.0;
  return g;
}

const char* lh_status_str(int status) {
  switch (status) {
  case LH_OK:
    return "ok";
  case LH_ERR_ARG:
    return "bad argument";
  case LH_ERR_MODEL:
    return "invalid model";
  case LH_ERR_DIVERGED:
    return "diverged";
  case LH_ERR_SINGULAR:
    return "singular inertia";
  case LH_ERR_PARSE:
    return "parse error";
  case LH_ERR_IO:
    return "i/o error";
  case LH_ERR_NOMEM:
    return "out of memory";
  case LH_ERR_STOPPED:
    return "stopped by a callback";
  default:
    return "unknown error";
  }
}

int lh_model_set_saturation(lhModel* m, int saturate, double speed_limit, char* err,
                            size_t errlen) {
  if (!m) return fail(err, errlen, LH_ERR_ARG, "lh_model_set_saturation: the model is NULL");
  const int s0 = m->saturate;
  const double w0 = m->speed_limit;
  m->saturate = saturate;
  if (!isnan(speed_limit)) m->speed_limit = speed_limit;
  int st = set_refused(m, err, errlen);
  if (st) { /* refused: the model as it was */
    m->saturate = s0;
    m->speed_limit = w0;
    return st;
  }
  return lh_model_finalize(m, err, errlen);
}
