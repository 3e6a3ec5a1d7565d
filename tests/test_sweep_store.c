/* SPDX-License-Identifier: MIT */
/* The sweep store (lighthill/sweep_store.h, src/io/sweep_store.c): a grid written, resumed after
 * a cut (a partial last row dropped, the missing gaits run again), the finished file the same
 * bytes as an uninterrupted one; a mismatched resume, a foreign row and a held lock refused with
 * a status and a message naming the file (and the line); the row parser and writer agree. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <unistd.h>
#include <fcntl.h>

#include "check.h"
#include "lighthill/sweep_store.h"

static const double FREQ[2] = {0.6, 0.8}, AMP[1] = {30}, WAVES[1] = {1}, TURN[2] = {0, 0.2};

static lhSweepSpec spec_of(const lhModel* m, double duration) {
  lhSweepSpec s;
  memset(&s, 0, sizeof(s));
  s.values[0] = FREQ, s.n[0] = 2;
  s.values[1] = AMP, s.n[1] = 1;
  s.values[2] = WAVES, s.n[2] = 1;
  s.values[3] = TURN, s.n[3] = 2;
  s.base = m->gait;
  s.run = lh_run_opts_default();
  s.run.duration = duration;
  s.run.dt = 1e-3;
  return s;
}

/* Run the store at path to its end: LH_OK or the first failure (err). */
static int run_store(const lhModel* m, const lhSweepSpec* sp, const char* path, long* ran,
                     char* err) {
  lhSweepStore* S = NULL;
  int st = lh_sweep_store_new(m, sp, &S, err, LH_ERRLEN);
  if (!st) st = lh_sweep_store_open(S, path, err, LH_ERRLEN);
  if (!st) {
    const lhGait* g;
    const long n = lh_sweep_store_todo(S, &g);
    if (ran) *ran = n;
    st = lh_sweep(m, g, n, &sp->run, 2, NULL, lh_sweep_store_done, S, err, LH_ERRLEN);
    if (!st) st = lh_sweep_store_check(S, err, LH_ERRLEN);
    if (!st) st = lh_sweep_store_finish(S, err, LH_ERRLEN);
  }
  lh_sweep_store_close(S);
  return st;
}

static char* slurp(const char* path, long* n) {
  FILE* f = fopen(path, "rb");
  if (!f) return NULL;
  char* b = malloc(1 << 20);
  *n = b ? (long)fread(b, 1, (1 << 20) - 1, f) : 0;
  if (b) b[*n] = 0;
  fclose(f);
  return b;
}

static void spit(const char* path, const char* b, long n) {
  FILE* f = fopen(path, "wb");
  if (f) fwrite(b, 1, (size_t)n, f), fclose(f);
}

int main(void) {
  char dir[] = "/tmp/lh_sweep_store_XXXXXX", a[256], b[256], lockp[300], err[LH_ERRLEN];
  if (!mkdtemp(dir)) return 1;
  snprintf(a, sizeof(a), "%s/a.csv", dir);
  snprintf(b, sizeof(b), "%s/b.csv", dir);
  lhModel* m = lh_model_amphibot3();
  if (!m) return 1;
  lhSweepSpec sp = spec_of(m, 2.0);
  long ran = -1, na, nb;

  /* a whole grid, then the same file resumed: nothing to run, the same bytes */
  CHECK_TRUE(run_store(m, &sp, a, &ran, err) == LH_OK, "%s", err);
  CHECK_TRUE(ran == 4, "ran %ld of 4", ran);
  char* full = slurp(a, &na);
  CHECK_TRUE(full && !strncmp(full, lh_sweep_header(0), strlen(lh_sweep_header(0))), "header");
  CHECK_TRUE(run_store(m, &sp, a, &ran, err) == LH_OK && ran == 0, "resume ran %ld", ran);

  /* cut after the second row, mid-line: two gaits run again, the same bytes */
  const char* p = full;
  for (int k = 0; k < 3; k++) p = strchr(p, '\n') + 1;
  char meta_a[300], meta_b[300];
  snprintf(meta_a, sizeof(meta_a), "%s.json", a);
  snprintf(meta_b, sizeof(meta_b), "%s.json", b);
  long nm;
  char* meta = slurp(meta_a, &nm);
  spit(meta_b, meta, nm);
  spit(b, full, (long)(p - full) + 7);
  CHECK_TRUE(run_store(m, &sp, b, &ran, err) == LH_OK && ran == 2, "cut: ran %ld: %s", ran, err);
  char* again = slurp(b, &nb);
  CHECK_TRUE(again && nb == na && !memcmp(again, full, (size_t)na), "resumed file differs");
  free(again);

  /* a mismatched resume: LH_ERR_ARG naming the metadata and the key */
  lhSweepSpec sp3 = spec_of(m, 3.0);
  int st = run_store(m, &sp3, a, NULL, err);
  CHECK_TRUE(st == LH_ERR_ARG && strstr(err, meta_a) && strstr(err, "\"duration_s\" is 2 there"),
             "mismatch: %d %s", st, err);
  /* a row that is not of this grid: LH_ERR_ARG naming the file and the line */
  spit(b, full, na);
  FILE* f = fopen(b, "ab");
  fputs("0.7,30,1,0,,,,,,,,,,,,,,,,,,diverged\n", f);
  fclose(f);
  st = run_store(m, &sp, b, NULL, err);
  CHECK_TRUE(st == LH_ERR_ARG && strstr(err, "line 6 is not a row of this sweep") && strstr(err, b),
             "foreign row: %d %s", st, err);
  /* the lock held elsewhere: LH_ERR_IO, the file untouched */
  snprintf(lockp, sizeof(lockp), "%s.lock", a);
  int fd = open(lockp, O_RDWR);
  CHECK_TRUE(fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0, "cannot take the lock");
  st = run_store(m, &sp, a, NULL, err);
  CHECK_TRUE(st == LH_ERR_IO && strstr(err, "is locked"), "locked: %d %s", st, err);
  if (fd >= 0) close(fd);

  /* the writer's rows parse back: every row of the file */
  int rows = 0;
  for (const char* q = strchr(full, '\n') + 1; *q; q = strchr(q, '\n') + 1, rows++) {
    lhSweepRow row;
    const size_t len = (size_t)(strchr(q, '\n') - q);
    CHECK_TRUE(lh_sweep_row_parse(q, len, 0, &row, err, sizeof(err)) == LH_OK, "row: %s", err);
  }
  CHECK_TRUE(rows == 4, "%d rows", rows);
  lhSweepRow row;
  CHECK_TRUE(lh_sweep_row_parse("1,2,3", 5, 0, &row, err, sizeof(err)) == LH_ERR_PARSE &&
                 strstr(err, "3 fields, not 22"),
             "short row: %s", err);

  free(full);
  free(meta);
  lh_model_free(m);
  char cmd[400];
  snprintf(cmd, sizeof(cmd), "rm -rf '%s'", dir);
  if (system(cmd)) fprintf(stderr, "could not remove %s\n", dir);
  return check_summary("test_sweep_store");
}
