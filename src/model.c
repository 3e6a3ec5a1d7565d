/* Model: layout, the built-in AmphiBot III (Table 1, section 5.2.2), validation and the derived
 * constants (added inertia (11) corrected as in note 1, C_1, C_2, Gauss-Legendre rule). */
#include "lighthill/lighthill.h"
#include "spatial.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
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

int lh_model_layout(lhModel* m, int nmod, const int* kinds, char* err, size_t errlen) {
  if (nmod < 1 || nmod > LH_MAXMOD)
    return fail(err, errlen, LH_ERR_MODEL, "modules: %d is out of range 1..%d", nmod, LH_MAXMOD);
  memset(m, 0, sizeof(*m));
  m->nmod = nmod;
  int j = 0, motor = 0;
  m->body_segment[0] = 1;
  for (int i = 0; i < nmod; i++) {
    int k = kinds ? kinds[i] : LH_MODULE_SEA;
    if (k != LH_MODULE_SEA && k != LH_MODULE_MOTOR && k != LH_MODULE_PASSIVE)
      return fail(err, errlen, LH_ERR_MODEL, "modules[%d].kind: unknown kind %d", i, k);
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
  m->nbody = j + 1;
  m->nmotor = motor;
  m->rho_f = 1000.0;
  m->ngauss = 6;
  m->hydro = LH_HYDRO_ALL;
  m->gait = lh_gait_default();
  return LH_OK;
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

int lh_model_amphibot_like(lhModel* m, int nmod, char* err, size_t errlen) {
  int st = lh_model_layout(m, nmod, NULL, err, errlen);
  if (st) return st;
  fill_amphibot(m);
  snprintf(m->name, sizeof(m->name), nmod == 7 ? "amphibot3" : "amphibot-like-%d", nmod);
  return lh_model_finalize(m, err, errlen);
}

void lh_model_amphibot3(lhModel* m) {
  (void)lh_model_amphibot_like(m, 7, NULL, 0);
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

#define CHECK(cond, ...)                                                                           \
  do {                                                                                             \
    if (!(cond)) return fail(err, errlen, LH_ERR_MODEL, __VA_ARGS__);                              \
  } while (0)

int lh_model_finalize(lhModel* m, char* err, size_t errlen) {
  m->finalized = 0;
  CHECK(m->nmod >= 1 && m->nmod <= LH_MAXMOD, "modules: %d is out of range 1..%d", m->nmod,
        LH_MAXMOD);
  CHECK(m->njnt >= 1 && m->njnt <= LH_MAXJNT && m->nbody == m->njnt + 1,
        "layout: inconsistent (call lh_model_layout first)");
  CHECK(m->body_segment[0] && m->body_segment[m->njnt], "layout: head and tail must be segments");
  for (int j = 0; j <= m->njnt; j++) {
    const char* what = m->body_segment[j] ? (j == m->njnt ? "tail" : "segment") : "shaft";
    double v[6] = {m->body_length[j],  m->body_mass[j],   m->body_ms[j],
                   m->body_inertia[j], m->body_height[j], m->body_perimeter[j]};
    const char* nm[6] = {"length", "mass", "first_moment", "inertia", "height", "perimeter"};
    for (int k = 0; k < 6; k++)
      CHECK(isfinite(v[k]), "body %d (%s) %s: not a finite number", j, what, nm[k]);
    CHECK(m->body_mass[j] >= 0, "body %d (%s) mass: %g kg must be >= 0", j, what, m->body_mass[j]);
    CHECK(m->body_inertia[j] >= 0, "body %d (%s) inertia: %g kg m^2 must be >= 0", j, what,
          m->body_inertia[j]);
    CHECK(m->body_length[j] >= 0, "body %d (%s) length: %g m must be >= 0", j, what,
          m->body_length[j]);
    if (m->body_segment[j]) {
      CHECK(m->body_length[j] > 0, "body %d (%s) length: %g m must be > 0", j, what,
            m->body_length[j]);
      CHECK(m->body_mass[j] > 0, "body %d (%s) mass: %g kg must be > 0", j, what, m->body_mass[j]);
      CHECK(m->body_height[j] > 0, "body %d (%s) height: %g m must be > 0", j, what,
            m->body_height[j]);
      CHECK(m->body_perimeter[j] > 0, "body %d (%s) perimeter: %g m must be > 0", j, what,
            m->body_perimeter[j]);
    }
    CHECK(m->body_mass[j] > 0 || m->body_inertia[j] > 0,
          "body %d (%s): no inertia at all (mass and inertia are both 0)", j, what);
    /* the angular inertia about the centre of mass, I_O - ms^2/m, cannot be negative */
    if (m->body_mass[j] > 0)
      CHECK(m->body_inertia[j] - m->body_ms[j] * m->body_ms[j] / m->body_mass[j] >= -1e-15,
            "body %d (%s) inertia: %g kg m^2 is below ms^2/m = %g (negative inertia about the "
            "centre of mass)",
            j, what, m->body_inertia[j], m->body_ms[j] * m->body_ms[j] / m->body_mass[j]);
    else
      CHECK(m->body_ms[j] == 0, "body %d (%s) first_moment: must be 0 when the mass is 0", j, what);
  }
  for (int j = 1; j <= m->njnt; j++) {
    double v[5] = {m->jnt_offset[j], m->jnt_kp[j], m->jnt_kd[j], m->jnt_ke[j], m->jnt_de[j]};
    const char* nm[5] = {"offset", "kp", "kd", "ke", "de"};
    for (int k = 0; k < 5; k++) {
      CHECK(isfinite(v[k]), "joint %d %s: not a finite number", j, nm[k]);
      CHECK(v[k] >= 0, "joint %d %s: %g must be >= 0", j, nm[k], v[k]);
    }
  }
  CHECK(isfinite(m->rho_f) && m->rho_f > 0, "fluid density: %g kg/m^3 must be > 0", m->rho_f);
  CHECK(isfinite(m->cm) && m->cm >= 0, "Cm: %g must be >= 0", m->cm);
  CHECK(isfinite(m->cf) && m->cf >= 0, "Cf: %g must be >= 0", m->cf);
  CHECK(isfinite(m->cd) && m->cd >= 0, "Cd: %g must be >= 0", m->cd);
  CHECK(m->ngauss >= 1 && m->ngauss <= LH_MAXGAUSS, "gauss_points: %d is out of range 1..%d",
        m->ngauss, LH_MAXGAUSS);
  CHECK(isfinite(m->torque_limit) && m->torque_limit >= 0, "torque_limit: %g N m must be >= 0",
        m->torque_limit);
  CHECK((m->hydro & ~LH_HYDRO_ALL) == 0, "hydro: unknown flags %d", m->hydro);
  {
    int st = lh_gait_check(&m->gait, err, errlen);
    if (st) return st;
  }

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
        /* eq. (11) with note 1: [l Mb, l^2/2 Mb hat(s)^T; l^2/2 hat(s) Mb, l^3/3 hat(s)^T Mb
         * hat(s)]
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
  /* note 5: the in-plane coordinates (V_x, V_y, Omega_z) span an invariant subspace when no
   * inertia couples them to the out-of-plane ones (always so for the planar bodies above); the
   * recursion then runs its 6x6 algebra on those three rows and columns, which is exact. */
  {
    static const int inplane[6] = {1, 1, 0, 0, 0, 1};
    int planar = 1;
    for (int j = 0; j <= m->njnt; j++)
      for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++)
          if (inplane[a] != inplane[b] && m->body_Mtot[j][6 * a + b] != 0) planar = 0;
    m->nact = 0;
    for (int a = 0; a < 6; a++)
      if (!planar || inplane[a]) m->act[m->nact++] = a;
  }
  m->finalized = 1;
  return LH_OK;
}

int lh_model_set_hydro(lhModel* m, int flags, char* err, size_t errlen) {
  m->hydro = flags;
  return lh_model_finalize(m, err, errlen);
}

int lh_state_size(const lhModel* m) {
  return 6 + 2 * m->njnt + 6 * m->nmotor;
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

int lh_gait_check(const lhGait* g, char* err, size_t errlen) {
  CHECK(isfinite(g->freq) && g->freq > 0, "gait freq: %g Hz must be > 0", g->freq);
  CHECK(isfinite(g->amp), "gait amp: not a finite number");
  CHECK(isfinite(g->waves), "gait waves: not a finite number");
  CHECK(isfinite(g->turn), "gait turn: not a finite number");
  CHECK(isfinite(g->ramp) && g->ramp >= 0, "gait ramp: %g s must be >= 0", g->ramp);
  CHECK(g->cpg == 0 || g->cpg == 1, "gait cpg: must be 0 or 1");
  CHECK(isfinite(g->cpg_w) && g->cpg_w >= 0, "gait cpg_w: %g 1/s must be >= 0", g->cpg_w);
  CHECK(isfinite(g->cpg_a) && g->cpg_a > 0, "gait cpg_a: %g 1/s must be > 0", g->cpg_a);
  return LH_OK;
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
  default:
    return "unknown error";
  }
}
