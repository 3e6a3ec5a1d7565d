/* The rows of a lighthill sweep CSV (docs/reproduction.md), checked one by one when a sweep is
 * resumed; separate from the command so that a fuzz target can call it
 * (tests/fuzz/fuzz_sweep_rows.c). */
#ifndef LH_SWEEP_ROWS_H
#define LH_SWEEP_ROWS_H

#include <stddef.h>

#define SWEEP_NCOL 22
#define SWEEP_NCOL_V1 13 /* the columns of the files before the energy columns */

typedef struct {
  const char* field[SWEEP_NCOL]; /* into the line (not NUL-terminated) */
  size_t len[SWEEP_NCOL];
  double gait[4]; /* freq_hz, amp_deg, waves, turn */
} sweepRow;

/* Check one line (len bytes, without its '\n'; any bytes): 22 comma-separated fields; the four
 * gait fields finite numbers; speed, the four thrusts, the torque, the radius and the nine energy
 * columns empty or a number (inf allowed: %.17g of an infinite value); torque_limited empty, 0 or
 * 1; status ok, diverged, singular, error or short; no NUL or control byte; an ok row has speed,
 * thrusts, torque, torque_limited, the five powers and saturated_fraction, a failed row
 * (diverged, singular, error) has no result, a row with turn = 0 no radius. 0 ok (row filled);
 * -1 with err saying what is wrong. */
int sweep_row_parse(const char* line, size_t len, sweepRow* row, char* err, size_t errlen);

#endif
