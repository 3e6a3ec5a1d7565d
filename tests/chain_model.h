/* SPDX-License-Identifier: MIT */
/* A planar test chain whose every body is a segment with mass and length (stiff motor and passive
 * joints, one sea module): in the AmphiBot layout a massless shaft sits at each spring joint's
 * origin, which zeroes some coupling terms of the recursion; here none is zero. Shared by the
 * physics and batch tests. */
#ifndef LH_CHAIN_MODEL_H
#define LH_CHAIN_MODEL_H
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <stdio.h>
#include <string.h>

/* Loads the chain into a new *m (the old one freed) with gauss_points Gauss points per segment;
 * LH_OK or the loader's status with err filled. */
static inline int check_chain_model(lhModel** m, int gauss_points, char* err, size_t errlen) {
  char json[1024];
  int k = snprintf(
      json, sizeof(json),
      "{\"format\": \"lighthill-model\", \"version\": 1, \"name\": \"chain\", \"gauss_points\": %d,"
      " \"modules\": {\"kind\": [\"motor\", \"passive\", \"motor\", \"motor\", \"passive\", "
      "\"sea\"]},"
      " \"segment\": {\"length\": [0.1, 0.09, 0.11, 0.08, 0.1, 0.12, 0.2],"
      " \"mass\": [0.25, 0.2, 0.22, 0.18, 0.21, 0.2, 0.24],"
      " \"first_moment\": [0.011, 0.01, 0.013, 0.007, 0.012, 0.011, 0.02],"
      " \"inertia\": [7e-4, 6e-4, 8e-4, 4e-4, 7e-4, 9e-4, 3e-3],"
      " \"height\": 0.05, \"perimeter\": 0.18}, \"shaft\": {\"inertia\": 2.2e-3},"
      " \"motor\": {\"kp\": 50, \"kd\": 0.25}, \"spring\": {\"ke\": 1.5}}",
      gauss_points);
  if (k < 0 || (size_t)k >= sizeof(json)) {
    snprintf(err, errlen, "chain model: JSON buffer too small");
    return LH_ERR_ARG;
  }
  return tm_load_json(m, json, strlen(json), "chain", err, errlen);
}
#endif
