/* SPDX-License-Identifier: MIT */
/* The files of lighthill sweep (docs/reproduction.md, docs/file-formats.md): the value lists of
 * its grid, the grid's cells and gaits, the CSV's headers and rows, the metadata FILE.csv.json,
 * the --json summary. Internal to the CLI (cmd_sweep.c runs the sweep, takes the lock and
 * resumes; sweep_rows.c parses the rows read back). */
#ifndef LH_SWEEP_STORE_H
#define LH_SWEEP_STORE_H

#include <stddef.h>

#include "cli.h"
#include "sweep_rows.h"

#define LIST_MAX 10000 /* values of one axis (the duplicate check is quadratic) */

typedef struct {
  double* v;
  int n;
} numList;

/* Parse s (a,b,c or start:stop:step) into L (cleared first). Prints the error and returns -1 on
 * bad input. */
int list_parse(const char* cmd, const char* opt, const char* s, numList* L);

/* the result columns of a row, after the four gait columns (also lighthill optimize's) */
#define SWEEP_RESULT_COLS                                                                          \
  "speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,thrust_axial_n,"                   \
  "max_motor_torque_nm,torque_limited,radius_m,power_motor_w,power_motor_positive_w,"              \
  "power_drag_w,power_caudal_w,power_spring_w,cost_of_transport,energy_per_m_j,efficiency,"        \
  "saturated_fraction,status"
/* the CSV headers: a planar model's, a 3-D model's (docs/3d.md: the depth rate and the mean pitch
 * before status), and that of the files written before the energy columns (refused on resume) */
extern const char SWEEP_HEADER[];
extern const char SWEEP_HEADER_3D[];
extern const char SWEEP_HEADER_V1[];
#define SWEEP_MAXMETA ((size_t)64 << 20) /* bytes of FILE.csv.json read on resume */
#define SWEEP_MAXCSV ((size_t)64 << 20)  /* bytes of FILE.csv read on resume (or 640 a gait) */

typedef struct {
  numList ax[4]; /* freq_hz, amp_deg, waves, turn */
  char** txt[4]; /* their exact texts */
  long ncell;
} sweepGrid;

/* the axis indices of cell c (turn fastest) */
void grid_cell(const sweepGrid* G, long c, int idx[4]);
/* the exact texts of every axis value: 0, or -1 out of memory */
int grid_texts(sweepGrid* G);
void grid_free(sweepGrid* G);
/* the gait of cell c: base with the cell's freq, amp (degrees to radians), waves and turn */
lhGait grid_gait(const sweepGrid* G, const lhGait* base, long c);
/* The cell index of a parsed CSV row from its first four fields (exact text), or -1. */
long grid_find(const sweepGrid* G, const sweepRow* row);
/* The metadata of a sweep: everything its rows depend on, nothing else (no timing, no thread
 * count), so that a resumed run can be checked against it. malloc'd text or NULL. */
char* sweep_metadata(const lhModel* m, const lhGait* base, const cliSim* s, double stop, int head,
                     const sweepGrid* G);
/* Compare two metadata texts: NULL if they match, else a malloc'd description of the first
 * difference. */
char* metadata_diff(const char* old_text, const char* new_text);
/* One CSV row (with its newline) into b. */
void sweep_row(char* b, size_t n, const sweepGrid* G, long c, const lhExpResult* r, int head,
               int dim3);
/* sweep --json: what the sweep ran and wrote, and its fastest gait; 0 ok. */
int sweep_summary_json(const char* out, const char* meta, const char* header, char* const* rows,
                       long ncell, long ntodo, long nresumed, long ndup, long ndiv, double wall,
                       int threads, int ranks);

#endif
