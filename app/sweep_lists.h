/* SPDX-License-Identifier: MIT */
/* What lighthill sweep adds to the library's sweep store (lighthill/sweep_store.h, which writes
 * and reads the files: the grid, the rows, the metadata, the lock and the resume): the value
 * lists of its options and the --json summary. Internal to the CLI. */
#ifndef LH_SWEEP_LISTS_H
#define LH_SWEEP_LISTS_H

#include <stddef.h>

#include "cli.h"
#include "lighthill/sweep_store.h"

#define LIST_MAX 10000 /* values of one axis (the duplicate check is quadratic) */

typedef struct {
  double* v;
  int n;
} numList;

/* Parse s (a,b,c or start:stop:step) into L (cleared first). Prints the error and returns -1 on
 * bad input. */
int list_parse(const char* cmd, const char* opt, const char* s, numList* L);

/* sweep --json: what the sweep ran and wrote (the store S, after lh_sweep_store_finish), and its
 * fastest gait; 0 ok. */
int sweep_summary_json(const char* out, const char* meta, const lhSweepStore* S, double wall,
                       int threads, int ranks);

#endif
