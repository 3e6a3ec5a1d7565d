/* SPDX-License-Identifier: MIT */
/* The stdin of lighthill accel, parsed without the rest of the command (a fuzz target calls it:
 * tests/fuzz/fuzz_accel.c). */
#ifndef LH_ACCEL_INPUT_H
#define LH_ACCEL_INPUT_H

#include <stddef.h>

#include "lighthill/lighthill.h"

#define ACCEL_MAXBYTES ((size_t)64 << 20) /* the largest input: exactly 64 MiB */

typedef struct {
  /* [njnt] each, in one allocation made by accel_parse (accel_input_free) */
  double *r, *rdot, *tau, eta0[6];
  double* rddot;  /* the imposed accelerations (where imposed) */
  int* imposed;   /* 1: joint j's rddot given ("rddot"[j] a number, "tau"[j] null) */
  int* tau_given; /* scratch: "tau"[j] a number */
  void* mem;
  double quat0[4]; /* head orientation (w, x, y, z), 3-D models; (1, 0, 0, 0) if not given */
  int hydro_given; /* the "hydro" key was there */
  int hydro;       /* LH_HYDRO_* flags: hydro_default with "hydro" applied */
} accelInput;

/* Parse text[0..len) (any bytes) for a model of njnt joints: one strict JSON object (lh_json_check:
 * no duplicate key, no trailing text, no NUL byte) with the keys r, rdot, eta0 (arrays of finite
 * numbers of the right lengths; eta0[2..4] = 0), tau and/or rddot (arrays of njnt entries, each a
 * finite number or null; for every joint exactly one of the two a number, a missing array all
 * null) and an optional hydro object of booleans. 0 ok; -1 bad input with err = "stdin: ..."
 * naming the key. */
int accel_parse(const char* text, size_t len, int njnt, int hydro_default, accelInput* in,
                char* err, size_t errlen);
/* The same for a 3-D model when dim3 = 1 (docs/3d.md): eta0 may have all six entries, and the
 * optional key quat0 (4 finite numbers, a unit quaternion within 1e-6) gives the head
 * orientation, which sets the direction of gravity; a planar model refuses quat0. */
int accel_parse3(const char* text, size_t len, int njnt, int hydro_default, int dim3,
                 accelInput* in, char* err, size_t errlen);

/* Release what accel_parse allocated in in (after a failed parse too; in zeroed is fine). */
void accel_input_free(accelInput* in);

#endif
