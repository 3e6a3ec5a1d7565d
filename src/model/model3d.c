/* SPDX-License-Identifier: MIT */
/* The derived constants of the 3-D path (docs/3d.md): unit joint axes, the rigid inertias with the
 * full rotational inertia, the added inertia (11) of elliptic sections, the resistive
 * coefficients across b, the net weights of gravity and buoyancy, and the choice of path. */
#include "internal.h"
#include "dynamics/spatial.h"

#include <math.h>
#include <string.h>

void lh_model_finalize3d(lhModel* m) {
  const int n = m->njnt;
  int dim3 = m->force3d;
  for (int j = 1; j <= n; j++) {
    const double* a = m->jnt_axis[j];
    const double na = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (na == 0) {
      m->jnt_a[j][0] = m->jnt_a[j][1] = 0, m->jnt_a[j][2] = 1; /* (0, 0, 0): z */
    } else {
      for (int k = 0; k < 3; k++) m->jnt_a[j][k] = a[k] / na;
    }
    if (m->jnt_a[j][0] != 0 || m->jnt_a[j][1] != 0 || m->jnt_a[j][2] != 1) dim3 = 1;
  }
  m->jnt_a[0][0] = m->jnt_a[0][1] = 0, m->jnt_a[0][2] = 1;
  /* each motor's law and its number among that law's motors, head to tail (lh_setpoints3d) */
  m->law3_count[0] = m->law3_count[1] = m->law3_count[2] = 0;
  m->jnt_law3[0] = -1, m->jnt_law3_k[0] = 0;
  for (int j = 1; j <= n; j++) {
    const int L = m->jnt_motor[j] ? lh_axis_law(m->jnt_a[j]) : -1;
    m->jnt_law3[j] = L;
    m->jnt_law3_k[j] = L >= 0 ? ++m->law3_count[L] : 0;
  }
  for (int j = 0; j <= n; j++) {
    const double mass = m->body_mass[j], l = m->body_length[j];
    const double ms[3] = {m->body_ms[j], 0, 0};
    double I[9] = {0};
    if (m->body_segment[j]) {
      /* the segment's axes s, n, b are x, y, z of its frame: I_zz = body_inertia (about b, the yaw
       * axis of the planar model), I_yy about n, I_xx about s */
      const double an = 0.5 * (m->body_width[j] > 0 ? m->body_width[j] : m->body_height[j]);
      const double ab = 0.5 * m->body_height[j];
      I[0] = m->body_inertia_x[j] > 0 ? m->body_inertia_x[j] : mass * (an * an + ab * ab) / 4;
      I[4] = m->body_inertia_y[j] > 0 ? m->body_inertia_y[j] : m->body_inertia[j];
      I[8] = m->body_inertia[j];
    } else {
      /* a shaft (a rotor): its inertia about the axis of the joint that carries it */
      const double* a = m->jnt_a[j];
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) I[3 * r + c] = m->body_inertia[j] * a[r] * a[c];
    }
    lhu_inertia(m->body_M3[j], mass, ms, I);
    memset(m->body_Mreact3[j], 0, sizeof(m->body_Mreact3[j]));
    m->seg_mb[j] = m->seg_C2b[j] = 0;
    if (m->body_segment[j]) {
      const double w = m->body_width[j] > 0 ? m->body_width[j] : m->body_height[j];
      const double an = 0.5 * w, ab = 0.5 * m->body_height[j];
      /* docs/3d.md, Elliptic sections: mu_n = C_m rho pi a_b^2 (= seg_ma), mu_b = C_m rho pi a_n^2,
       * added inertia about s per length J = rho pi (a_n^2 - a_b^2)^2 / 8 */
      m->seg_mb[j] = m->cm * m->rho_f * M_PI * an * an;
      m->seg_C2b[j] = m->cd * m->rho_f * w;
      if (m->hydro & LH_HYDRO_REACTIVE) {
        const double mun = m->seg_ma[j], mub = m->seg_mb[j];
        const double dd = an * an - ab * ab, J = m->rho_f * M_PI * dd * dd / 8;
        /* eq. (11) with M_bar = diag(0, mu_n, mu_b) and I_bar = diag(J, 0, 0) in (s, n, b):
         * [l Mb, l^2/2 Mb hat(s)^T; l^2/2 hat(s) Mb, l^3/3 hat(s)^T Mb hat(s) + l I_bar];
         * hat(s) maps (0, y, z) to (0, -z, y) */
        double* R = m->body_Mreact3[j];
        R[6 * 1 + 1] = l * mun;
        R[6 * 2 + 2] = l * mub;
        /* Mb hat(s)^T: row n: mu_n (hat(s)^T)_{1,.} = mu_n (0, 0, 1); row b: mu_b (0, -1, 0) */
        R[6 * 1 + 5] = R[6 * 5 + 1] = l * l / 2 * mun;
        R[6 * 2 + 4] = R[6 * 4 + 2] = -l * l / 2 * mub;
        R[6 * 3 + 3] = l * J;
        R[6 * 4 + 4] = l * l * l / 3 * mub;
        R[6 * 5 + 5] = l * l * l / 3 * mun;
      }
    }
    for (int k = 0; k < 36; k++) m->body_Mtot3[j][k] = m->body_M3[j][k] + m->body_Mreact3[j][k];
    /* gravity and buoyancy (docs/3d.md, Gravity and buoyancy): weight m g at the centre of mass
     * c = (ms/m, 0, 0), buoyancy rho V g at the centre of buoyancy b */
    m->grav_f[j] = 0;
    m->grav_m[j][0] = m->grav_m[j][1] = m->grav_m[j][2] = 0;
    if (m->body_buoy[j]) {
      const double V = m->body_volume[j], g = m->gravity;
      m->grav_f[j] = (mass - m->rho_f * V) * g;
      for (int k = 0; k < 3; k++)
        m->grav_m[j][k] = g * ((k == 0 ? m->body_ms[j] : 0) - m->rho_f * V * m->body_cob[j][k]);
      dim3 = 1;
    }
  }
  if (lh_model_has_current(m)) dim3 = 1; /* docs/conventions.md, Currents */
  if (lh_model_has_surface(m)) dim3 = 1; /* docs/conventions.md, Free surface */
  if (m->ground.on) dim3 = 1;            /* docs/conventions.md, Ground contact */
  m->dim3 = dim3;
}
