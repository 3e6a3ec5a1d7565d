/* SPDX-License-Identifier: MIT */
/* lighthill sweep store: the files of a sweep (docs/reproduction.md, docs/file-formats.md) and
 * their one writer and one reader, shared by the CLI (lighthill sweep, also under MPI), the
 * Python package (lighthill.sweep(out=...)) and any C program.
 *
 * A store is a grid of gaits (the cartesian product of four value lists: freq_hz, amp_deg, waves,
 * turn; turn fastest) written to FILE.csv, one row per gait, with FILE.csv.json (the metadata:
 * everything the rows depend on) and FILE.csv.lock (flock'd while a store is open, left in place)
 * beside it:
 *
 *   lhSweepStore* S;
 *   lh_sweep_store_new(m, &spec, &S, err, n);       (the grid and its metadata; no file touched)
 *   lh_sweep_store_gait(S, cell, &g);                (check the gaits, if you want)
 *   lh_sweep_store_open(S, "FILE.csv", err, n);      (lock, then resume or create)
 *   n = lh_sweep_store_todo(S, &gaits);              (the gaits not yet in the file)
 *   lh_sweep(m, gaits, n, &spec.run, 0, NULL, lh_sweep_store_done, S, err, n);
 *   lh_sweep_store_finish(S, err, n);                (sync, rows rewritten in grid order)
 *   lh_sweep_store_close(S);                         (unlock, free)
 *
 * lh_sweep_store_done is an lhSweepFn: it appends the row of each finished gait with one write()
 * (a run killed at any moment keeps every finished row; a partial last line is dropped on
 * resume), so it serves lh_sweep and lh_sweep_mpi (rank 0) alike. Opening an existing FILE.csv
 * resumes it: its metadata must match this store's and every complete row must be a row of this
 * grid (else LH_ERR_ARG, the message naming the file and the line); its rows are kept and not
 * rerun. The library never prints: every function returns a status and fills err (a message
 * without the program's name, to print as it is). */
#ifndef LIGHTHILL_SWEEP_STORE_H
#define LIGHTHILL_SWEEP_STORE_H

#include <stddef.h>

#include "lighthill/experiments.h"

#ifdef __cplusplus
extern "C" {
#endif
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility push(default)
#endif

/* ---- the row format ------------------------------------------------------------------------ */

#define LH_SWEEP_NCOL_PLANAR 22 /* the columns of a planar model's sweep */
#define LH_SWEEP_NCOL 24        /* a 3-D model's: vz_mps and pitch_mean_rad before status */
#define LH_SWEEP_NCOL_V1 13     /* the columns of the files before the energy columns */
#define LH_SWEEP_MAXMETA ((size_t)64 << 20) /* bytes of FILE.csv.json read on resume */
#define LH_SWEEP_MAXCSV ((size_t)64 << 20)  /* bytes of FILE.csv read on resume (or 640 a gait) */

/* The CSV header (with its newline) of a planar (dim3 = 0) or a 3-D model's sweep; of the files
 * written before the energy columns (version 1, refused on resume): lh_sweep_header(-1). */
const char* lh_sweep_header(int dim3);
/* The result columns of a row, after the four gait columns, without a newline: "speed_mps,...,
 * status" (a planar model's; lighthill optimize's CSV has them too). */
const char* lh_sweep_result_header(void);
/* The result columns of a row for r, without a newline (%.17g, empty where there is no value:
 * docs/reproduction.md): head, the head-frame speed metric (lhPeriodStat.speed_head) instead of
 * the earth-frame one; turning, a turning gait (the radius column is filled); dim3, a 3-D model's
 * row (vz_mps and pitch_mean_rad before status). 1024 bytes are enough. */
void lh_sweep_result_text(const lhExpResult* r, int head, int turning, int dim3, char* b, size_t n);

/* A row read back: its fields point into the line (not NUL-terminated). */
typedef struct lhSweepRow {
  const char* field[LH_SWEEP_NCOL]; /* field[0..nf) */
  size_t len[LH_SWEEP_NCOL];
  int nf;         /* fields: LH_SWEEP_NCOL_PLANAR, or LH_SWEEP_NCOL for a 3-D model's row */
  double gait[4]; /* freq_hz, amp_deg, waves, turn */
} lhSweepRow;

/* Check one line (len bytes, without its '\n'; any bytes) of a planar (dim3 = 0) or 3-D model's
 * sweep: 22 comma-separated fields, 24 for dim3 (vz_mps and pitch_mean_rad before status); the
 * four gait fields finite numbers; speed, the four thrusts, the torque, the radius, the nine
 * energy columns and the two 3-D columns empty or a finite number (radius_m also inf: a
 * straight path; no other infinity, written or overflowing like 1e999); torque_limited empty, 0 or
 * 1; status (the last field) ok, drift, diverged, singular, error or short; no NUL or control
 * byte; an ok (or drift) row has speed, thrusts (but for a speed of 0: no direction), torque,
 * torque_limited, the five powers, saturated_fraction and the 3-D columns, a failed row
 * (diverged, singular, error) has no result, a row with turn = 0 no radius. LH_OK (row filled), or
 * LH_ERR_PARSE with err saying what is wrong. */
int lh_sweep_row_parse(const char* line, size_t len, int dim3, lhSweepRow* row, char* err,
                       size_t errlen);

/* ---- the store ----------------------------------------------------------------------------- */

typedef struct lhSweepStore lhSweepStore; /* opaque */

typedef struct lhSweepSpec {
  const double* values[4]; /* the grid: freq_hz (Hz), amp_deg (degrees), waves, turn */
  int n[4];                /* values of each axis, >= 1; lh_sweep_size_check on their product */
  lhGait base;             /* every other field of the gaits (ramp, controller, 3-D laws) */
  lhRunOpts run;           /* the runs (no callbacks): duration, dt, integrator, tolerances,
                              stop_distance, servo */
  int head_speed;          /* 1: speed_mps is the head-frame metric (paper 5.3.1's formula) */
  const char* name;        /* how messages name the CSV (the path the user gave); NULL: its path */
  const char* option;      /* how messages name what chose the file; NULL: "--out" */
  /* called (may be NULL) when a temporary file is created (live = 1) and when it is renamed or
   * removed (live = 0), so that a program that removes temporaries on a fatal signal can */
  void (*on_temp)(void* user, const char* tmp, int live);
  void* temp_user;
} lhSweepSpec;

/* What a store holds (lh_sweep_store_info). */
typedef struct lhSweepStoreInfo {
  long cells;           /* gaits of the grid */
  long todo;            /* gaits not in the file when it was opened */
  long resumed;         /* rows kept from the file */
  long duplicates;      /* rows of the file whose gait was already read (the first is kept) */
  long written;         /* rows appended since it was opened */
  long failed;          /* of those, the rows of a failed run (status diverged, singular, error) */
  size_t dropped_bytes; /* the partial last row dropped on resume (0: none) */
  int dim3;             /* the rows of a 3-D model (the columns vz_mps, pitch_mean_rad) */
} lhSweepStoreInfo;

/* A store of m's sweep (m is only read here): the grid, its value texts and the metadata. No file
 * is touched. LH_OK; LH_ERR_ARG (bad spec, err says which); LH_ERR_NOMEM. */
int lh_sweep_store_new(const lhModel* m, const lhSweepSpec* spec, lhSweepStore** out, char* err,
                       size_t errlen);
/* The gait of grid cell c (0 <= c < cells; turn fastest): spec.base with the cell's frequency,
 * amplitude (degrees to radians), waves and turn. LH_ERR_ARG for a bad c. */
int lh_sweep_store_gait(const lhSweepStore* S, long c, lhGait* g);
/* The exact text of value i of axis a (0 freq_hz .. 3 turn) as the CSV writes it; NULL if none. */
const char* lh_sweep_store_value_text(const lhSweepStore* S, int a, int i);
/* The axis indices of cell c (turn fastest). */
void lh_sweep_store_cell(const lhSweepStore* S, long c, int idx[4]);
/* The metadata text (FILE.csv.json) and the CSV header of this store. */
const char* lh_sweep_store_metadata(const lhSweepStore* S);
const char* lh_sweep_store_header(const lhSweepStore* S);

/* Open the CSV at path (and path.json, path.lock beside it: give a resolved path, symlinks
 * followed): take the lock (held until lh_sweep_store_close), then resume the file if it exists
 * (checked entirely before anything is changed; a partial last row is cut off) or create it
 * (the metadata, then the header, each written to a temporary file renamed over the target).
 * LH_OK; LH_ERR_IO (the lock is held by another store, or a file cannot be read or written);
 * LH_ERR_ARG (the file is not a resumable sweep of this grid: err names the file and the line);
 * LH_ERR_NOMEM. */
int lh_sweep_store_open(lhSweepStore* S, const char* path, char* err, size_t errlen);
/* The gaits to run (the cells not in the file, in grid order): *gaits (may be NULL) points to
 * them (the store's); returns their number. */
long lh_sweep_store_todo(const lhSweepStore* S, const lhGait** gaits);
/* The grid cell of todo gait i. */
long lh_sweep_store_todo_cell(const lhSweepStore* S, long i);
/* An lhSweepFn (user: the store) for lh_sweep and lh_sweep_mpi over lh_sweep_store_todo's gaits:
 * appends the row of todo gait i with one write() (synced at most once a second). A non-zero
 * return (the row could not be written, or no memory) stops the sweep; lh_sweep_store_check says
 * why. */
int lh_sweep_store_done(void* store, long i, const lhExpResult* r, const lhData* d);
/* LH_OK, or what stopped lh_sweep_store_done: LH_ERR_IO ("cannot write to 'FILE': ... (the rows
 * written so far are kept; rerun to resume)") or LH_ERR_NOMEM. */
int lh_sweep_store_check(const lhSweepStore* S, char* err, size_t errlen);
/* The row of cell c (with its newline) as in the file, or NULL when the file has none yet. */
const char* lh_sweep_store_row(const lhSweepStore* S, long c);
void lh_sweep_store_info(const lhSweepStore* S, lhSweepStoreInfo* info);
/* Sync the appended rows, then rewrite the CSV with its rows in grid order (a temporary file
 * renamed over it): the finished file is the same bytes whatever the thread or rank count and
 * however often it was resumed. LH_OK or LH_ERR_IO. */
int lh_sweep_store_finish(lhSweepStore* S, char* err, size_t errlen);
/* Release the lock (the lock file stays) and free the store; NULL is a no-op. */
void lh_sweep_store_close(lhSweepStore* S);

#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility pop
#endif
#ifdef __cplusplus
}
#endif
#endif /* LIGHTHILL_SWEEP_STORE_H */
