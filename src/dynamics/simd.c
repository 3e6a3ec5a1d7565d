/* SPDX-License-Identifier: MIT */
/* The scalar pipeline's independent work done LH_VW at a time (src/dynamics/simd.h), bitwise what
 * the one-by-one code gives: sin and cos of several arguments (lh_sincos_kernel of
 * src/dynamics/trig.h) and the Gauss sums of the lateral drag (16) over several segments. The ISA
 * is chosen at run time (target_clones: AVX2 where the processor has it, else the baseline). */
#include "internal.h"
#include "dynamics/trig.h"
#include "dynamics/simd.h"

#include <math.h>

LH_CLONES void lh_sincos_n(const double* x, double* s, double* c, int n) {
  int i = 0;
  for (; i + LH_VW <= n; i += LH_VW) vsincos(x + i, s + i, c + i);
  if (i < n && n >= LH_VW) { /* the last LH_VW again (the overlap gets the same values) */
    vsincos(x + n - LH_VW, s + n - LH_VW, c + n - LH_VW);
  } else if (i < n) { /* fewer than LH_VW arguments, padded with zeros */
    double xt[LH_VW] = {0}, st[LH_VW], ct[LH_VW];
    for (int w = 0; w < n - i; w++) xt[w] = x[i + w];
    vsincos(xt, st, ct);
    for (int w = 0; w < n - i; w++) s[i + w] = st[w], c[i + w] = ct[w];
  }
}

/* The Gauss-Legendre sums of lh_hydro's lateral drag (16), four segments at a time: for each
 * segment j with a fluid, F_res_lat[j][1] = sum_k f_k and F_res_lat[j][5] = sum_k X_k f_k,
 * f_k = -1/2 C_2 |V_Y| V_Y w_k, V_Y = V_y + Omega_z X_k, each sum in k order as lh_hydro's loop. */
/* ng = the number of points: a constant where the caller passes one (the loop is then unrolled
 * with the nodes in registers). */
static inline __attribute__((always_inline)) void lateral_gauss(const lhModel* m, lhData* d,
                                                                const int ng) {
  /* the segments (lhModel.planar_seg) and the arrays through restrict locals */
  const int* restrict seg = m->planar_seg;
  const int ns = m->planar_nseg;
  const lhPlanarBody* restrict pb = m->planar_body;
  const double(*restrict eta)[6] = (const double(*)[6])d->eta;
  double(*restrict Flat)[6] = d->F_res_lat;
  for (int i = 0; i < ns; i += LH_VW) {
    double e1[LH_VW] = {0}, e5[LH_VW] = {0}, l[LH_VW] = {0}, c2[LH_VW] = {0};
    const int nl = ns - i < LH_VW ? ns - i : LH_VW;
    for (int w = 0; w < nl; w++) {
      const int j = seg[i + w];
      e1[w] = eta[j][1], e5[w] = eta[j][5], l[w] = pb[j].l, c2[w] = pb[j].C2;
    }
    lhv fn, cz; /* (planar_lanes.h's Gauss sums, the lanes being segments here) */
    lkv_drag_lateral(vld(e1), vld(e5), vld(l), vld(c2), m->gauss_x, m->gauss_w, ng, 0, &fn, &cz);
    for (int w = 0; w < nl; w++) {
      const int j = seg[i + w];
      Flat[j][1] = fn[w];
      Flat[j][5] = cz[w];
    }
  }
}

LH_CLONES void lh_hydro_lateral_gauss(const lhModel* m, lhData* d) {
  if (m->ngauss == 6) /* the paper's (the default) */
    lateral_gauss(m, d, 6);
  else
    lateral_gauss(m, d, m->ngauss);
}
