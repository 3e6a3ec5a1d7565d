/* SPDX-License-Identifier: MIT */
/* Cross-check of the rigid-body part of lh_accel (hydrodynamics off) against MuJoCo 2.2.
 *
 * The same chain is written as MJCF: body "b0" (the head) has a planar floating base in the world
 * frame (slide x, slide y, hinge z at the nose O_0), then each body j is nested in body j-1 at
 * pos = (d_j, 0, 0) with a hinge about z at its origin O_j. The inertial of body j is at the
 * centre of mass c = ms_j / m_j along x, with mass m_j and izz = I_j - m_j c^2 (I_j is about
 * O_j, MuJoCo wants it about the centre of mass). Gravity 0, no geoms, no contacts, no
 * constraints, no damping or armature.
 *
 * MuJoCo needs positive mass and a physical (triangle-inequality) inertia for moving bodies:
 *  - shafts have zero mass: they get 1e-9 kg. The accelerations then differ by a few 1e-8
 *    relative (measured: up to 7e-8, scaling linearly with this mass: 1e-13 kg gives ~1e-11),
 *    far below the 1e-6 tolerance;
 *  - lighthill models only the a a^T angular inertia; ixx and iyy are set to izz + 1e-9 so that
 *    ixx + iyy >= izz. The out-of-plane inertias do not affect the planar motion: every angular
 *    velocity and acceleration is along z, a principal axis of every body, so I Omega stays along
 *    z and Omega x (I Omega) = 0; they never enter the in-plane equations.
 *
 * The state maps as qpos = (x, y, yaw, r), qvel = (R(yaw) (V_x, V_y), Omega_z, rdot), and the
 * head's world acceleration converts to the head-frame twist derivative as
 * Vdot = R^T a_world - Omega x V. */
#include "check.h"
#include "lighthill/lighthill.h"
#include "ref_general.h"
#include "model_util.h"

#include <mujoco/mujoco.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NQ_MAX (3 + TM_MAXJNT)

static unsigned long long rng_state = 0xD1B54A32D192ED03ull;
static double urand(double lo, double hi) {
  return check_urand(&rng_state, lo, hi);
}

static int append_inertial(char* buf, size_t cap, size_t* len, const lhModel* m, int j) {
  double mass = m->body_mass[j], c = 0, izz = m->body_inertia[j];
  if (mass > 0) {
    c = m->body_ms[j] / mass;
    izz -= mass * c * c; /* parallel-axis theorem: about the centre of mass */
  } else {
    mass = 1e-9; /* shafts: MuJoCo needs a positive mass (see the header comment) */
  }
  if (izz < 1e-9) izz = 1e-9;
  double ixy = izz + 1e-9; /* out of plane: irrelevant to planar motion, triangle inequality */
  return check_append(
      buf, cap, len,
      "<inertial pos=\"%.17g 0 0\" mass=\"%.17g\" diaginertia=\"%.17g %.17g %.17g\"/>\n", c, mass,
      ixy, ixy, izz);
}

/* The MJCF of the chain of m (rigid part only). */
static int build_mjcf(const lhModel* m, char* buf, size_t cap) {
  size_t len = 0;
  int e = 0;
  e |= check_append(
      buf, cap, &len,
      "<mujoco model=\"lighthill\">\n"
      "<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
      "<option gravity=\"0 0 0\" timestep=\"0.001\">\n"
      "<flag constraint=\"disable\" contact=\"disable\" passive=\"disable\"/>\n"
      "</option>\n"
      "<default><joint damping=\"0\" armature=\"0\" stiffness=\"0\" frictionloss=\"0\" "
      "limited=\"false\"/></default>\n"
      "<worldbody>\n"
      "<body name=\"b0\" pos=\"0 0 0\">\n"
      "<joint name=\"x\" type=\"slide\" axis=\"1 0 0\"/>\n"
      "<joint name=\"y\" type=\"slide\" axis=\"0 1 0\"/>\n"
      "<joint name=\"yaw\" type=\"hinge\" axis=\"0 0 1\"/>\n");
  e |= append_inertial(buf, cap, &len, m, 0);
  for (int j = 1; j <= m->njnt; j++) {
    e |= check_append(buf, cap, &len,
                      "<body name=\"b%d\" pos=\"%.17g 0 0\">\n"
                      "<joint name=\"r%d\" type=\"hinge\" axis=\"0 0 1\"/>\n",
                      j, m->jnt_offset[j], j);
    e |= append_inertial(buf, cap, &len, m, j);
  }
  for (int j = 0; j <= m->njnt; j++) e |= check_append(buf, cap, &len, "</body>\n");
  e |= check_append(buf, cap, &len, "</worldbody>\n</mujoco>\n");
  return e ? -1 : (int)len;
}

static mjModel* load_mjcf(const char* xml, int len) {
  mjVFS* vfs = malloc(sizeof(mjVFS)); /* large: keep it off the stack */
  if (!vfs) return NULL;
  mj_defaultVFS(vfs);
  mjModel* mm = NULL;
  if (mj_makeEmptyFileVFS(vfs, "lighthill.xml", len) == 0) {
    int i = mj_findFileVFS(vfs, "lighthill.xml");
    if (i >= 0) {
      memcpy(vfs->filedata[i], xml, (size_t)len);
      char err[1000] = "";
      mm = mj_loadXML("lighthill.xml", vfs, err, sizeof(err));
      if (!mm)
        fprintf(stderr, "mj_loadXML: %s\n", err);
      else if (err[0])
        fprintf(stderr, "mj_loadXML warning: %s\n", err);
    }
  }
  mj_deleteVFS(vfs);
  free(vfs);
  return mm;
}

static lhData* data; /* large: keep it off the stack */
static double max_rel_all;

/* general: run the tests' general 6x6 formulation (tests/ref_general.h: all six twist coordinates
 * active) instead of the library's planar kernel. */
static void compare_model(lhModel* m, const char* name, int nstates, int general) {
  char err[LH_ERRLEN];
  int st = lh_model_set_hydro(m, 0, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "%s: lh_model_set_hydro(0): %s", name, err);
  if (st) return;
  static char xml[1 << 16];
  int len = build_mjcf(m, xml, sizeof(xml));
  CHECK_TRUE(len > 0, "%s: MJCF buffer too small", name);
  if (len <= 0) return;
  mjModel* mm = load_mjcf(xml, len);
  CHECK_TRUE(mm != NULL, "%s: MuJoCo could not load the MJCF", name);
  if (!mm) return;
  const int n = m->njnt, N = 3 + n;
  CHECK_TRUE(mm->nq == N && mm->nv == N, "%s: MuJoCo nq %d nv %d, want %d", name, mm->nq, mm->nv,
             N);
  if (mm->nq != N || mm->nv != N) {
    mj_deleteModel(mm);
    return;
  }
  mjData* md = mj_makeData(mm);
  double max_rel = 0;
  for (int s = 0; s < nstates; s++) {
    double r[TM_MAXJNT], rdot[TM_MAXJNT], tau[TM_MAXJNT], eta0[6];
    check_random_state(&rng_state, n, r, rdot, tau, eta0);
    double px = urand(-2, 2), py = urand(-2, 2), yaw = urand(-M_PI, M_PI);
    double e0d[6], rdd[TM_MAXJNT];
    st = (general ? ref_accel : lh_accel)(m, data, r, rdot, eta0, tau, e0d, rdd);
    CHECK_TRUE(st == LH_OK, "%s: lh_accel returned %d", name, st);
    if (st) continue;

    mj_resetData(mm, md);
    double c = cos(yaw), sn = sin(yaw);
    md->qpos[0] = px;
    md->qpos[1] = py;
    md->qpos[2] = yaw;
    md->qvel[0] = c * eta0[0] - sn * eta0[1]; /* world velocity of O_0 = R(yaw) V */
    md->qvel[1] = sn * eta0[0] + c * eta0[1];
    md->qvel[2] = eta0[5];
    md->qfrc_applied[0] = md->qfrc_applied[1] = md->qfrc_applied[2] = 0;
    for (int k = 0; k < n; k++) {
      md->qpos[3 + k] = r[k];
      md->qvel[3 + k] = rdot[k];
      md->qfrc_applied[3 + k] = tau[k];
    }
    mj_forward(mm, md);
    /* head frame: Vdot = R^T a_world - Omega x V, Omega x V = (-W V_y, W V_x) */
    double ax = md->qacc[0], ay = md->qacc[1], W = eta0[5];
    double x_mj[NQ_MAX], x_lh[NQ_MAX], diff[NQ_MAX];
    x_mj[0] = c * ax + sn * ay + W * eta0[1];
    x_mj[1] = -sn * ax + c * ay - W * eta0[0];
    x_mj[2] = md->qacc[2];
    for (int k = 0; k < n; k++) x_mj[3 + k] = md->qacc[3 + k];
    x_lh[0] = e0d[0];
    x_lh[1] = e0d[1];
    x_lh[2] = e0d[5];
    for (int k = 0; k < n; k++) x_lh[3 + k] = rdd[k];
    double nd = 0, nx = 0, ndh = 0, nxh = 0;
    for (int i = 0; i < N; i++) {
      diff[i] = x_lh[i] - x_mj[i];
      nd += diff[i] * diff[i];
      nx += x_mj[i] * x_mj[i];
      if (i < 3) {
        ndh += diff[i] * diff[i];
        nxh += x_mj[i] * x_mj[i];
      }
    }
    double rel = sqrt(nd / nx), rel_head = sqrt(ndh / fmax(nxh, 1e-300));
    max_rel = fmax(max_rel, fmax(rel, rel_head));
    CHECK_TRUE(rel <= 1e-6, "%s state %d: |qdd_lh - qdd_mujoco| / |qdd_mujoco| = %.3g", name, s,
               rel);
    CHECK_TRUE(rel_head <= 1e-6,
               "%s state %d: head block relative error %.3g (lh %.9g %.9g %.9g, mujoco %.9g %.9g "
               "%.9g)",
               name, s, rel_head, x_lh[0], x_lh[1], x_lh[2], x_mj[0], x_mj[1], x_mj[2]);
    if (rel > 1e-6)
      for (int i = 0; i < N; i++)
        fprintf(stderr, "  q%-2d lh %+.12e mujoco %+.12e\n", i, x_lh[i], x_mj[i]);
  }
  printf("%-16s %s rigid: %d states, max relative error %.3g\n", name,
         general ? "6x6   " : "planar", nstates, max_rel);
  max_rel_all = fmax(max_rel_all, max_rel);
  mj_deleteData(md);
  mj_deleteModel(mm);
}

int main(void) {
  data = tm_data_big();
  static lhModel* m;
  char err[LH_ERRLEN];
  const int nstates = 25;
  printf("MuJoCo %d (header %d)\n", mj_version(), mjVERSION_HEADER);
  for (int general = 0; general <= 1; general++) {
    tm_amphibot3(&m);
    compare_model(m, "amphibot3", nstates, general);
    int st = tm_amphibot_like(&m, 3, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "amphibot_like(3): %s", err);
    if (!st) compare_model(m, "amphibot_like-3", nstates, general);
    st = tm_amphibot_like(&m, 1, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "amphibot_like(1): %s", err);
    if (!st) compare_model(m, "amphibot_like-1", nstates, general);
  }
  printf("overall max relative error %.3g\n", max_rel_all);
  return check_summary("test_mujoco");
}
