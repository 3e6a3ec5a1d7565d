/* SPDX-License-Identifier: MIT */
/* Cross-check of the rigid-body part of the 3-D path (lh_accel3d, hydrodynamics off) against
 * MuJoCo at random non-planar states: chains with yaw, pitch, roll and oblique joint axes, a free
 * head (heave, roll and pitch rates), and gravity on the bodies' weights.
 *
 * The chain is written as MJCF as in tests/test_mujoco.c, with a free joint on the head body "b0"
 * and a hinge about a_j in each body j. MuJoCo's free joint has qpos = (position of O_0, unit
 * quaternion w x y z), qvel = (world velocity of O_0, body angular velocity); so qvel = (R V,
 * Omega), and the head-frame rates are Vdot = R^T a_world - Omega x V, Omegadot = qacc[3..5].
 * The inertial of body j is at c = ms_j / m_j along x with the principal inertias about the
 * centre of mass: (I_xx, I_yy - m c^2, I_zz - m c^2). The chains have motor modules only (no
 * massless shafts). Gravity: each body's weight only (volume 0: no buoyancy), 9.81 m/s^2 along
 * -z of the world in both. */
#include "check.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <mujoco/mujoco.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned long long rng = 0x9E3779B97F4A7C15ull;
static double urand(double lo, double hi) {
  return check_urand(&rng, lo, hi);
}

static int inertial(char* buf, size_t cap, size_t* len, const lhModel* m, int j) {
  const double mass = m->body_mass[j], c = m->body_ms[j] / mass;
  const double* M = m->body_M3[j]; /* the rotational inertia about O_j: rows 3..5, cols 3..5 */
  return check_append(
      buf, cap, len,
      "<inertial pos=\"%.17g 0 0\" mass=\"%.17g\" diaginertia=\"%.17g %.17g %.17g\"/>\n", c, mass,
      M[21], M[28] - mass * c * c, M[35] - mass * c * c);
}

static int build_mjcf(const lhModel* m, double g, char* buf, size_t cap) {
  size_t len = 0;
  int e = check_append(
      buf, cap, &len,
      "<mujoco model=\"lighthill3d\">\n"
      "<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
      "<option gravity=\"0 0 %.17g\" timestep=\"0.001\">\n"
      "<flag constraint=\"disable\" contact=\"disable\" passive=\"disable\"/>\n"
      "</option>\n"
      "<default><joint damping=\"0\" armature=\"0\" stiffness=\"0\" frictionloss=\"0\" "
      "limited=\"false\"/></default>\n"
      "<worldbody>\n<body name=\"b0\" pos=\"0 0 0\">\n<freejoint name=\"head\"/>\n",
      -g);
  e |= inertial(buf, cap, &len, m, 0);
  for (int j = 1; j <= m->njnt; j++) {
    const double* a = m->jnt_a[j];
    e |= check_append(buf, cap, &len,
                      "<body name=\"b%d\" pos=\"%.17g 0 0\">\n"
                      "<joint name=\"r%d\" type=\"hinge\" axis=\"%.17g %.17g %.17g\"/>\n",
                      j, m->jnt_offset[j], j, a[0], a[1], a[2]);
    e |= inertial(buf, cap, &len, m, j);
  }
  for (int j = 0; j <= m->njnt; j++) e |= check_append(buf, cap, &len, "</body>\n");
  e |= check_append(buf, cap, &len, "</worldbody>\n</mujoco>\n");
  return e ? -1 : (int)len;
}

static mjModel* load_mjcf(const char* xml, int len) {
  mjVFS* vfs = malloc(sizeof(mjVFS));
  if (!vfs) return NULL;
  mj_defaultVFS(vfs);
  mjModel* mm = NULL;
  if (mj_makeEmptyFileVFS(vfs, "lh3d.xml", len) == 0) {
    int i = mj_findFileVFS(vfs, "lh3d.xml");
    if (i >= 0) {
      memcpy(vfs->filedata[i], xml, (size_t)len);
      char err[1000] = "";
      mm = mj_loadXML("lh3d.xml", vfs, err, sizeof(err));
      if (!mm) fprintf(stderr, "mj_loadXML: %s\n", err);
    }
  }
  mj_deleteVFS(vfs);
  free(vfs);
  return mm;
}

/* nmod motor modules of uneven segments; axes cycle through yaw, pitch, roll and an oblique one */
static void chain(lhModel** mp, int nmod, int gravity) {
  int kinds[TM_MAXMOD];
  for (int i = 0; i < nmod; i++) kinds[i] = LH_MODULE_MOTOR;
  char err[LH_ERRLEN];
  tm_layout(mp, nmod, kinds, err, sizeof(err));
  lhModel* m = *mp;
  static const double ax[4][3] = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0.3, -0.6, 0.74}};
  for (int j = 0; j <= m->njnt; j++) {
    const double l = 0.08 + 0.02 * (j % 3), mass = 0.15 + 0.05 * (j % 2);
    m->body_length[j] = l;
    m->body_mass[j] = mass;
    m->body_ms[j] = mass * l * (0.4 + 0.05 * (j % 2));
    m->body_inertia[j] = mass * l * l / 3;
    m->body_inertia_y[j] = mass * l * l / 3 * 1.05;
    m->body_inertia_x[j] = 0.2 * mass * l * l;
    m->body_height[j] = 0.04;
    m->body_width[j] = 0.05;
    m->body_perimeter[j] = 0.15;
    if (gravity) m->body_buoy[j] = 1; /* volume 0: the weight alone */
    if (j >= 1) {
      m->jnt_offset[j] = m->body_length[j - 1];
      m->jnt_kp[j] = 1;
      for (int k = 0; k < 3; k++) m->jnt_axis[j][k] = ax[(j - 1) % 4][k];
    }
  }
  m->hydro = 0;
  snprintf(m->name, sizeof(m->name), "chain3d");
  int st = lh_model_finalize(m, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "chain3d: %s", err);
}

static lhModel* model;
static lhData* data;

static void compare(int nmod, int gravity, int nstates) {
  chain(&model, nmod, gravity);
  const lhModel* m = model;
  static char xml[1 << 16];
  int len = build_mjcf(m, gravity ? m->gravity : 0, xml, sizeof(xml));
  mjModel* mm = len > 0 ? load_mjcf(xml, len) : NULL;
  CHECK_TRUE(mm != NULL, "MuJoCo could not load the 3-D MJCF");
  if (!mm) return;
  const int n = m->njnt, N = 6 + n;
  CHECK_TRUE(mm->nq == 7 + n && mm->nv == N, "MuJoCo nq %d nv %d", mm->nq, mm->nv);
  mjData* md = mj_makeData(mm);
  double worst = 0;
  for (int s = 0; s < nstates; s++) {
    double r[TM_MAXJNT], rd[TM_MAXJNT], tau[TM_MAXJNT], eta0[6], qt[4], e0d[6], rdd[TM_MAXJNT];
    for (int k = 0; k < n; k++)
      r[k] = urand(-0.8, 0.8), rd[k] = urand(-3, 3), tau[k] = urand(-0.3, 0.3);
    for (int k = 0; k < 3; k++) eta0[k] = urand(-0.5, 0.5), eta0[3 + k] = urand(-1.5, 1.5);
    double nq = 0;
    for (int k = 0; k < 4; k++) qt[k] = urand(-1, 1), nq += qt[k] * qt[k];
    for (int k = 0; k < 4; k++) qt[k] /= sqrt(nq);
    int st = lh_accel3d(m, data, r, rd, eta0, qt, tau, e0d, rdd);
    CHECK_TRUE(st == LH_OK, "lh_accel3d: %d", st);
    /* MuJoCo at the same state */
    mj_resetData(mm, md);
    double R[9];
    mju_quat2Mat(R, qt);
    for (int k = 0; k < 3; k++) md->qpos[k] = urand(-1, 1);
    for (int k = 0; k < 4; k++) md->qpos[3 + k] = qt[k];
    for (int k = 0; k < 3; k++) {
      md->qvel[k] = R[3 * k] * eta0[0] + R[3 * k + 1] * eta0[1] + R[3 * k + 2] * eta0[2];
      md->qvel[3 + k] = eta0[3 + k];
    }
    for (int k = 0; k < n; k++) {
      md->qpos[7 + k] = r[k];
      md->qvel[6 + k] = rd[k];
      md->qfrc_applied[6 + k] = tau[k];
    }
    mj_forward(mm, md);
    double xm[6 + TM_MAXJNT], xl[6 + TM_MAXJNT];
    const double* a = md->qacc;
    const double* V = eta0;
    const double* W = eta0 + 3;
    const double WxV[3] = {W[1] * V[2] - W[2] * V[1], W[2] * V[0] - W[0] * V[2],
                           W[0] * V[1] - W[1] * V[0]};
    for (int k = 0; k < 3; k++) {
      xm[k] = R[k] * a[0] + R[3 + k] * a[1] + R[6 + k] * a[2] - WxV[k];
      xm[3 + k] = a[3 + k];
    }
    for (int k = 0; k < n; k++) xm[6 + k] = a[6 + k];
    for (int k = 0; k < 6; k++) xl[k] = e0d[k];
    for (int k = 0; k < n; k++) xl[6 + k] = rdd[k];
    double nd = 0, nx = 0;
    for (int i = 0; i < N; i++) nd += (xl[i] - xm[i]) * (xl[i] - xm[i]), nx += xm[i] * xm[i];
    const double rel = sqrt(nd / nx);
    worst = fmax(worst, rel);
    CHECK_TRUE(rel <= 1e-9, "%d modules%s, state %d: relative error %.3g", nmod,
               gravity ? " with gravity" : "", s, rel);
  }
  printf("chain3d %2d modules%s: %d states, max relative error %.3g\n", nmod,
         gravity ? ", gravity" : "         ", nstates, worst);
  mj_deleteData(md);
  mj_deleteModel(mm);
}

int main(void) {
  data = tm_data_big();
  printf("MuJoCo %d\n", mj_version());
  for (int g = 0; g <= 1; g++) {
    compare(1, g, 20);
    compare(4, g, 20);
    compare(9, g, 20);
  }
  return check_summary("test_mujoco3d");
}
