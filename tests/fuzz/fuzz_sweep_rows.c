/* SPDX-License-Identifier: MIT */
/* libFuzzer target for the rows of a sweep CSV being resumed (lh_sweep_row_parse,
 * src/io/sweep_rows.c): any bytes, cut into lines as lighthill sweep does, must be accepted or
 * refused with a message, never crash or read outside the line; an accepted row must have its 22 (a
 * 3-D model's: 24) fields inside the line, the gait fields finite. Built by scripts/fuzz.sh with
 * -fsanitize=fuzzer,address,undefined, and by the normal build with fuzz_main.c as a corpus replay
 * test. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lighthill/sweep_store.h"

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  /* a private copy of exactly size bytes: ASan sees any read past a line */
  char* buf = malloc(size ? size : 1);
  if (!buf) return 0;
  if (size) memcpy(buf, data, size);
  size_t p = 0;
  while (p < size) {
    const char* nl = memchr(buf + p, '\n', size - p);
    size_t len = nl ? (size_t)(nl - (buf + p)) : size - p;
    for (int dim3 = 0; dim3 < 2; dim3++) { /* a planar and a 3-D model's rows */
      lhSweepRow row;
      char err[200];
      err[0] = 0;
      if (lh_sweep_row_parse(buf + p, len, dim3, &row, err, sizeof(err)) == LH_OK) {
        if (row.nf != (dim3 ? LH_SWEEP_NCOL : LH_SWEEP_NCOL_PLANAR)) abort();
        for (int k = 0; k < row.nf; k++)
          if (row.field[k] < buf + p || row.field[k] + row.len[k] > buf + p + len) abort();
        for (int k = 0; k < 4; k++)
          if (!isfinite(row.gait[k])) abort();
      } else if (!err[0]) {
        abort(); /* a refusal says why */
      }
    }
    p += len + 1;
  }
  free(buf);
  return 0;
}
