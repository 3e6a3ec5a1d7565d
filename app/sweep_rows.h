/* SPDX-License-Identifier: MIT */
/* The rows of a lighthill sweep CSV (docs/reproduction.md), checked one by one when a sweep is
 * resumed; separate from the command so that a fuzz target can call it
 * (tests/fuzz/fuzz_sweep_rows.c). */
#ifndef LH_SWEEP_ROWS_H
#define LH_SWEEP_ROWS_H

#include <stddef.h>

#define SWEEP_NCOL_PLANAR 22 /* the columns of a planar model's sweep */
#define SWEEP_NCOL 24        /* a 3-D model's: vz_mps and pitch_mean_rad before status */
#define SWEEP_NCOL_V1 13     /* the columns of the files before the energy columns */

typedef struct {
  const char* field[SWEEP_NCOL]; /* into the line (not NUL-terminated); field[0..nf) */
  size_t len[SWEEP_NCOL];
  int nf;         /* fields: SWEEP_NCOL_PLANAR, or SWEEP_NCOL for a 3-D model's row */
  double gait[4]; /* freq_hz, amp_deg, waves, turn */
} sweepRow;

/* Check one line (len bytes, without its '\n'; any bytes) of a planar (dim3 = 0) or 3-D model's
 * sweep: 22 comma-separated fields, 24 for dim3 (vz_mps and pitch_mean_rad before status); the
 * four gait fields finite numbers; speed, the four thrusts, the torque, the radius, the nine
 * energy columns and the two 3-D columns empty or a finite number (radius_m also inf: a
 * straight path; no other infinity, written or overflowing like 1e999); torque_limited empty, 0 or
 * 1; status (the last field) ok, drift, diverged, singular, error or short; no NUL or control
 * byte; an ok (or drift) row has speed, thrusts (but for a speed of 0: no direction), torque,
 * torque_limited, the five powers, saturated_fraction and the 3-D columns, a failed row
 * (diverged, singular, error) has no result, a row with turn = 0 no radius. 0 ok (row filled); -1
 * with err saying what is wrong. */
int sweep_row_parse(const char* line, size_t len, int dim3, sweepRow* row, char* err,
                    size_t errlen);

#endif
