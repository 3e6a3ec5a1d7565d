/* SPDX-License-Identifier: MIT */
/* libFuzzer target for lighthill accel's stdin parser (app/accel_input.c): any bytes must be
 * accepted or refused with a "stdin..." message, never crash; accepted input has finite arrays
 * and a planar eta0; a few accepted inputs go through lh_accel on the built-in model (its outputs
 * may overflow: lighthill accel then exits 1, that is not a crash). Built by scripts/fuzz.sh with
 * -fsanitize=fuzzer,address,undefined, and by the normal build with fuzz_main.c as a corpus
 * replay test. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel_input.h"
#include "lighthill/lighthill.h"
#include "../model_util.h"

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static lhModel* m;
  static lhData* d;
  if (!d) d = tm_data_big();
  static int init;
  if (!init) {
    tm_amphibot3(&m);
    init = 1;
  }
  char* buf = malloc(size ? size : 1); /* exactly size bytes, not NUL-terminated */
  if (!buf) return 0;
  if (size) memcpy(buf, data, size);
  accelInput in;
  char err[LH_ERRLEN];
  err[0] = 0;
  int pst = accel_parse(buf, size, m->njnt, m->hydro, &in, err, sizeof(err));
  if (pst == 0) {
    for (int k = 0; k < m->njnt; k++)
      if (!isfinite(in.r[k]) || !isfinite(in.rdot[k]) || !isfinite(in.tau[k])) abort();
    for (int k = 0; k < 6; k++)
      if (!isfinite(in.eta0[k])) abort();
    if (in.eta0[2] != 0 || in.eta0[3] != 0 || in.eta0[4] != 0) abort();
    if (in.hydro & ~(LH_HYDRO_REACTIVE | LH_HYDRO_CAUDAL | LH_HYDRO_RESISTIVE)) abort();
    double e0[6], rdd[TM_MAXJNT];
    (void)lh_accel(m, d, in.r, in.rdot, in.eta0, in.tau, e0, rdd);
  } else if (strncmp(err, "stdin", 5)) {
    fprintf(stderr, "fuzz_accel: message does not start with stdin: %s\n", err);
    abort();
  }
  accel_input_free(&in);
  /* the same input for a 3-D model (docs/3d.md): quat0 a unit quaternion, eta0 any */
  err[0] = 0;
  if (accel_parse3(buf, size, m->njnt, m->hydro, 1, &in, err, sizeof(err)) == 0) {
    double nq = 0;
    for (int k = 0; k < 4; k++) nq += in.quat0[k] * in.quat0[k];
    if (!(fabs(sqrt(nq) - 1) <= 1e-6)) abort();
    for (int k = 0; k < 6; k++)
      if (!isfinite(in.eta0[k])) abort();
    double e0[6], rdd[TM_MAXJNT];
    (void)lh_accel3d(m, d, in.r, in.rdot, in.eta0, in.quat0, in.tau, e0, rdd);
  } else if (strncmp(err, "stdin", 5)) {
    fprintf(stderr, "fuzz_accel: 3-D message does not start with stdin: %s\n", err);
    abort();
  }
  accel_input_free(&in);
  free(buf);
  return 0;
}
