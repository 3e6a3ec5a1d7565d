/* SPDX-License-Identifier: MIT */
/* The lanes of the batched kernel and of the scalar pipeline's grouped sines as GCC vectors of
 * LH_VW doubles (lane w = element w). Element-wise IEEE operations are those of the scalar
 * code, in the same order (-ffp-contract=off holds for vector operations too), so every lane's
 * result is bitwise the scalar one; the vector types only make the SIMD form explicit where the
 * auto-vectoriser gives up (pointer aliasing between arrays). Internal: included by
 * src/parallel/batch.c and src/dynamics/simd.c, whose functions carry the target_clones that pick
 * the ISA at run time. */
#ifndef LH_SIMD_H
#define LH_SIMD_H
#include "lighthill/experiments.h"
#include "dynamics/trig.h"

#include <float.h>
#include <string.h>

#define LH_VW LH_BATCH_WIDTH
#define W LH_VW
#ifndef LH_INLINE
#define LH_INLINE static inline __attribute__((always_inline))
#endif

#pragma GCC diagnostic ignored "-Wpsabi"
typedef double lhv __attribute__((vector_size(8 * W)));
typedef long long lhvl __attribute__((vector_size(8 * W)));
/* A lane vector as stored in a struct (the kernel's scratch, src/dynamics/planar_lanes.h): 8-byte
 * aligned, so that any allocation holds it and the baseline and AVX clones agree on the layout
 * (GCC aligns a 32-byte vector to 16 bytes for the baseline ISA, to 32 under AVX) */
typedef double lhvm __attribute__((vector_size(8 * W), aligned(8)));
/* Unaligned loads and stores as double-vector accesses (GCC: a vector aliases its element type,
 * and nothing else), not memcpy (which may alias anything, so that every store would make the
 * compiler reload the lane arrays' pointers from the lhBatch): the same loads and stores. */
typedef double lhvu __attribute__((vector_size(8 * W), aligned(8)));
LH_INLINE lhv vld(const double* p) {
  return *(const lhvu*)p;
}
LH_INLINE lhv vsplat(double x) { /* every lane x, bit for bit (a -0 stays -0) */
  lhv v;
  for (int w = 0; w < W; w++) v[w] = x;
  return v;
}
LH_INLINE void vst(double* p, lhv v) {
  *(lhvu*)p = v;
}
LH_INLINE lhv vabs(lhv x) { /* fabs: the sign bit cleared */
  return (lhv)((lhvl)x & 0x7fffffffffffffffLL);
}
/* The vector instance of the planar pipeline's formulas (src/dynamics/planar_lanes.h):
 * lkv_NAME on lhv lanes. */
#define LK_T lhv
#define LK_M lhvm
#define LK(name) lkv_##name
#define LK_ABS(x) vabs(x)
#include "dynamics/planar_lanes.h"
#undef LK_T
#undef LK_M
#undef LK
#undef LK_ABS

/* 1 in the lanes where !(H > 0) || !isfinite(H) (H > 0 and finite: 0 < H <= DBL_MAX) */
LH_INLINE lhvl vbad_pivot(lhv H) {
  return ~((H > 0) & (H <= DBL_MAX));
}

/* lh_sincos_kernel's polynomials (src/dynamics/trig.h) on the reduced argument r, |r| <= pi/4. */
LH_INLINE void vsincos_poly(lhv r, lhv* sr, lhv* cr) {
  const lhv z = r * r;
  const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
               S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
               S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const lhv v = z * r;
  const lhv ps = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  *sr = r + v * (S1 + z * ps);
  const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
               C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
               C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const lhv pc = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  const lhv hz = 0.5 * z, w = 1.0 - hz;
  *cr = w + (((1.0 - w) - hz) + z * pc);
}

/* lh_sincos_kernel (src/dynamics/trig.h) on the lanes' vector, operation for operation. Where every
 * lane has j = 0 (|x| < pi/4 or so: the joint angles of most gaits) the reduction and the quadrant
 * are skipped: with j = 0 they give r = x and (sin, cos) = (sr, cr) bit for bit (x - 0 * pio2_k is
 * x, a -0 included, and q = 0), so both branches return the same bits. */
LH_INLINE void vsincos_kernel(lhv x, lhv* s, lhv* c) {
  const double two_over_pi = 6.36619772367581382433e-01;
  const double pio2_1 = 1.57079632673412561417e+00, pio2_2 = 6.07710050630396597660e-11;
  const double pio2_3 = 2.02226624879595063154e-21, round = 6755399441055744.0;
  const lhv t = x * two_over_pi + round;
  const lhv jf = t - round;
  const lhvl nz = jf != 0; /* (a NaN lane counts as j != 0) */
  long long any = 0;
  for (int w = 0; w < W; w++) any |= nz[w];
  if (!any) {
    vsincos_poly(x, s, c);
    return;
  }
  const lhvl q = (lhvl)t & 3;
  const lhv r = ((x - jf * pio2_1) - jf * pio2_2) - jf * pio2_3;
  lhv sr, cr;
  vsincos_poly(r, &sr, &cr);
  /* the quadrant's swap and signs as bit selects (-a flips the sign bit, as the scalar -a) */
  const lhvl odd = (q & 1) != 0, neg_s = (q & 2) != 0, neg_c = ((q + 1) & 2) != 0;
  const lhvl a = ((lhvl)cr & odd) | ((lhvl)sr & ~odd), b = ((lhvl)sr & odd) | ((lhvl)cr & ~odd);
  const lhvl sign = (lhvl)(lhv){0} ^ (lhvl)(-(lhv){0}); /* the sign bit in every lane */
  *s = (lhv)(a ^ (sign & neg_s));
  *c = (lhv)(b ^ (sign & neg_c));
}

/* lh_sincos in every lane: the kernel vectorised, then libm for the rare lanes beyond its range
 * (exactly what lh_sincos does lane by lane). The test for a far lane is one branch for all lanes:
 * per lane, GCC may if-convert libm's sincos into an unconditional call. */
static __attribute__((noinline, cold, unused)) void vsincos_far(const double* x, double* s,
                                                                double* c) {
  for (int w = 0; w < LH_VW; w++)
    if (!(fabs(x[w]) <= LH_TRIG_MAX)) lh_sincos(x[w], &s[w], &c[w]);
}
LH_INLINE void vsincos(const double* x, double* s, double* c) {
  lhv vs, vc;
  const lhv vx = vld(x);
  vsincos_kernel(vx, &vs, &vc);
  vst(s, vs);
  vst(c, vc);
  const lhvl in = vabs(vx) <= LH_TRIG_MAX;
  long long all = -1;
  for (int w = 0; w < LH_VW; w++) all &= in[w];
  if (!all) vsincos_far(x, s, c);
}

#undef W
#endif
