/* SPDX-License-Identifier: MIT */
/* Closed forms of the fluid terms (docs/conventions.md), AmphiBot III values. */
#include <string.h>

#include "check.h"
#include "internal.h"
#include "dynamics/spatial.h"
#include "model_util.h"

static lhModel* m;
static lhData* d;

int main(void) {
  d = tm_data_big();
  tm_amphibot3(&m);
  const int n = m->njnt;
  /* derived constants */
  CHECK_NEAR(m->seg_ma[0], 1.2758793, 1e-7, 0, "mu = C_m rho pi h^2/4 (kg/m)");
  CHECK_NEAR(m->seg_C1[0], 1.164, 1e-12, 0, "C_1 (kg/m^2)");
  CHECK_NEAR(m->seg_C2[0], 99.75, 1e-10, 0, "C_2 (kg/m^2)");
  CHECK_NEAR(m->total_mass, 1.774, 1e-12, 0, "total mass (kg)");
  CHECK_NEAR(m->total_length, 0.879, 1e-12, 0, "total length (m)");
  CHECK_TRUE(m->nbody == 15 && n == 14 && m->nmotor == 7, "15 bodies, 14 joints, 7 motors");
  /* Table 1 conventions: I about O_j, so I - ms^2/m ~ m l^2/12 for a uniform segment */
  CHECK_NEAR(m->body_inertia[0] - 6e-3 * 6e-3 / 0.218, 0.218 * 0.097 * 0.097 / 12, 1e-5, 0,
             "I_O - m c^2 ~ m l^2/12");

  /* caudal wrench on the tail (docs/conventions.md, Sign of the caudal term): (V_X, V_Y, Omega_Z) =
   * (-0.3, 0.1, 0.5); tolerances are half a unit in the last digit the notes print */
  tm_data_zero(d);
  d->eta[n][0] = -0.3, d->eta[n][1] = 0.1, d->eta[n][5] = 0.5;
  lh_hydro(m, d);
  CHECK_NEAR(d->F_caudal[0], -2.5517586e-2, 1e-9, 0, "caudal f_s");
  CHECK_NEAR(d->F_caudal[1], -7.6552759e-2, 1e-9, 0, "caudal f_n");
  CHECK_NEAR(d->F_caudal[5], -1.5310552e-2, 1e-9, 0, "caudal moment");
  /* its power is 1/2 mu V_X w^2 <= 0 when swimming forward (V_X < 0) */
  {
    double w = 0.1 + 0.5 * 0.2, p = 0;
    for (int k = 0; k < 6; k++) p += d->F_caudal[k] * d->eta[n][k];
    CHECK_NEAR(p, 0.5 * m->seg_ma[n] * -0.3 * w * w, 1e-15, 1e-12, "caudal power");
    CHECK_TRUE(p < 0, "the body loses the energy shed into the wake");
  }
  /* pure heave: forward static thrust 1/2 mu w^2 along -s_n (Lighthill's EBT at U = 0) */
  tm_data_zero(d);
  d->eta[n][1] = 0.1;
  lh_hydro(m, d);
  CHECK_NEAR(d->F_caudal[0], -6.3793966e-3, 1e-9, 0, "heave f_s");
  CHECK_NEAR(d->F_caudal[1], 0, 1e-15, 0, "heave f_n");

  /* resistive wrench on a segment (l = 0.097 m), 6-point Gauss: (-0.4, 0.1, 0.5) */
  tm_data_zero(d);
  d->eta[0][0] = -0.4, d->eta[0][1] = 0.1, d->eta[0][5] = 0.5;
  lh_hydro(m, d);
  CHECK_NEAR(d->F_res_ax[0][0] + d->F_res_lat[0][0], 9.03264e-3, 1e-8, 0, "resistive f_s");
  CHECK_NEAR(d->F_res_ax[0][1] + d->F_res_lat[0][1], -7.563574e-2, 1e-8, 0, "resistive f_n");
  CHECK_NEAR(d->F_res_ax[0][5] + d->F_res_lat[0][5], -4.139651e-3, 1e-9, 0, "resistive moment");
  /* the drag opposes the motion: its power is negative */
  {
    double p = 0;
    for (int k = 0; k < 6; k++) p += (d->F_res_ax[0][k] + d->F_res_lat[0][k]) * d->eta[0][k];
    CHECK_TRUE(p < 0, "drag power %g < 0", p);
  }
  /* shafts feel no fluid */
  CHECK_TRUE(d->F_res_lat[1][1] == 0 && d->F_res_ax[1][0] == 0, "no drag on shafts");

  /* Gauss-Legendre rule: exact for polynomials of degree 2N-1 on [0,1] */
  for (int N = 1; N <= LH_MAXGAUSS; N++) {
    lhModel* g = lh_model_copy(m);
    g->ngauss = N;
    char err[LH_ERRLEN];
    CHECK_TRUE(lh_model_finalize(g, err, sizeof(err)) == LH_OK, "finalize N=%d", N);
    for (int p = 0; p <= 2 * N - 1; p++) {
      double s = 0;
      for (int k = 0; k < N; k++) s += g->gauss_w[k] * pow(g->gauss_x[k], p);
      CHECK_NEAR(s, 1.0 / (p + 1), 1e-14, 0, "Gauss-Legendre exactness");
    }
    lh_model_free(g);
  }

  /* Munk couple: straight robot translating at (V_X, V_Y) = (-0.5, 0.05), no rotation, no drag,
   * no caudal term: net reactive force 0, couple +2.8037e-2 N m about a */
  {
    lhModel* mr = lh_model_copy(m);
    lh_model_set_hydro(mr, LH_HYDRO_REACTIVE, NULL, 0);
    double r[TM_MAXJNT] = {0}, rd[TM_MAXJNT] = {0}, tau[TM_MAXJNT] = {0};
    double e0[6] = {-0.5, 0.05, 0, 0, 0, 0};
    lh_kinematics(mr, d, r, rd, e0);
    double f[6] = {0};
    for (int j = 0; j <= n; j++) {
      if (!m->body_segment[j]) continue;
      double b[6], t[6];
      lhu_kirchhoff(b, mr->body_Mreact[j], d->eta[j]);
      /* the frames are aligned (straight body): bring the wrench to O_0 */
      memcpy(t, b, sizeof(t));
      double X = 0;
      for (int k = 1; k <= j; k++) X += mr->jnt_offset[k];
      t[5] += X * b[1];
      for (int k = 0; k < 6; k++) f[k] -= t[k];
    }
    CHECK_NEAR(f[0], 0, 1e-15, 0, "Munk: no net force x");
    CHECK_NEAR(f[1], 0, 1e-15, 0, "Munk: no net force y");
    CHECK_NEAR(f[5], 2.8037e-2, 1e-6, 0, "Munk couple (N m)");
    (void)tau;
    lh_model_free(mr);
  }
  return check_summary("test_hydro");
}
