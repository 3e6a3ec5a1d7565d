/* SPDX-License-Identifier: MIT */
/* The scalar instance of the planar pipeline's formulas (src/dynamics/planar_lanes.h): lk_NAME on
 * doubles. src/dynamics/simd.h has the vector instance (lkv_NAME). */
#ifndef LH_LANES_SCALAR_H
#define LH_LANES_SCALAR_H
#include "lighthill/lighthill.h"

#include <math.h>

#define LK_T double
#define LK_M double
#define LK(name) lk_##name
#define LK_ABS(x) fabs(x)
#include "dynamics/planar_lanes.h"
#undef LK_T
#undef LK_M
#undef LK
#undef LK_ABS

#endif
