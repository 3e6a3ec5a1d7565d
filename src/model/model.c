/* SPDX-License-Identifier: MIT */
/* Model: layout, the built-in AmphiBot III (Table 1, section 5.2.2) and the derived constants
 * (added inertia (11) corrected as in docs/conventions.md, Added inertia (11), C_1, C_2,
 * Gauss-Legendre rule); the validation is src/model/validate.c's. */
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
  X(grav_m, B) X(planar_body, B) X(planar_seg, B) X(jnt_law3, B) X(jnt_law3_k, B)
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

size_t lh_model_layout_bytes(int nmod, int nbody) {
  lhModel probe;
  memset(&probe, 0, sizeof(probe));
  probe.nmod = nmod;
  probe.nbody = nbody;
  return model_head() + model_bind(&probe, NULL);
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
  m->surface_z = NAN; /* no free surface: all water */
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
  for (int j = 0; j <= m->njnt; j++) { /* copies: the planar pipeline reads these bits */
    lhPlanarBody* pb = &m->planar_body[j];
    memset(pb, 0, sizeof(*pb));
    pb->M00 = m->body_Mtot[j][0];
    pb->M11 = m->body_Mtot[j][7];
    pb->M15 = m->body_Mtot[j][11];
    pb->M55 = m->body_Mtot[j][35];
    pb->l = m->body_length[j];
    pb->C1 = m->seg_C1[j];
    pb->C2 = m->seg_C2[j];
    if (j >= 1) pb->d = m->jnt_offset[j];
  }
  m->planar_nseg = 0;
  for (int j = 0; j <= m->njnt; j++)
    if (m->body_segment[j]) m->planar_seg[m->planar_nseg++] = j;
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
