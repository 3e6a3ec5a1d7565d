/* SPDX-License-Identifier: MIT */
/* lh_sweep_mpi (liblighthill_mpi) through its API, run under mpiexec on 1 and 3 ranks: every
 * result bitwise lh_sweep's (law and CPG gaits, mixed batches, a refused gait and its message),
 * each gait delivered once, on 1 or 2 threads a rank; a callback that stops the sweep; rank 0
 * cancelling; bad arguments on rank 0; an empty sweep; the library's sweep store fed by
 * lh_sweep_mpi (lh_sweep_store_done on rank 0): the file lh_sweep's store writes. Each rank
 * checks what it returns. */
#include <lighthill/mpi.h>
#include <lighthill/sweep_store.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "model_util.h"

#define NG 23 /* not a multiple of LH_BATCH_WIDTH */

typedef struct {
  lhExpResult r[NG];
  double time[NG];
  char msg[NG][LH_ERRLEN];
  int calls[NG];
  long ncalls, stop_after; /* stop_after > 0: return 1 on that call */
} Got;

static int on_done(void* user, long i, const lhExpResult* r, const lhData* d) {
  Got* g = (Got*)user;
  if (i >= 0 && i < NG) {
    g->r[i] = *r;
    g->time[i] = d->time;
    memcpy(g->msg[i], d->msg, LH_ERRLEN);
    g->calls[i]++;
  }
  g->ncalls++;
  return g->stop_after > 0 && g->ncalls == g->stop_after;
}

/* bitwise equality of two doubles (NaN included) */
static int same(double a, double b) {
  return memcmp(&a, &b, sizeof(a)) == 0;
}

static int same_result(const lhExpResult* a, const lhExpResult* b) {
  const lhResult *x = &a->res, *y = &b->res;
  int s = same(x->t_end, y->t_end) && same(x->x, y->x) && same(x->y, y->y) &&
          same(x->yaw, y->yaw) && same(x->speed, y->speed) && same(x->speed_head, y->speed_head) &&
          same(x->max_motor_torque, y->max_motor_torque) && same(x->radius, y->radius) &&
          x->periods == y->periods && x->status == y->status && x->steps == y->steps &&
          x->rhs_evals == y->rhs_evals && a->torque_limited == b->torque_limited &&
          same(a->last.speed_head, b->last.speed_head);
  for (int k = 0; k < 4; k++) s = s && same(x->thrust[k], y->thrust[k]);
  return s;
}

int main(int argc, char** argv) {
  int provided, rank, size;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  lhModel* m = NULL;
  Got* ref = calloc(1, sizeof(Got));
  Got* got = calloc(1, sizeof(Got));
  tm_amphibot3(&m);
  if (!m || !ref || !got) MPI_Abort(MPI_COMM_WORLD, 1);
  lhGait g[NG];
  for (int i = 0; i < NG; i++) {
    g[i] = lh_gait_default();
    g[i].freq = 0.6 + 0.1 * (i % 5);
    g[i].amp = (20 + 3 * (i % 7)) * 3.14159265358979 / 180;
    g[i].waves = 0.5 + 0.25 * (i % 3);
    g[i].turn = i % 4 == 3 ? 0.2 : 0;
    g[i].cpg = i == 5 || i == 6 || i == 13; /* a whole-CPG chunk would need 4: mixed chunks */
  }
  g[14].freq = 150; /* 13 steps a period: refused (status invalid, a message) */
  lhRunOpts o = lh_run_opts_default();
  o.duration = 1.2;
  char err[LH_ERRLEN];

  /* the reference: lh_sweep in this process (rank 0 only) */
  if (rank == 0) {
    int st = lh_sweep(m, g, NG, &o, 1, NULL, on_done, ref, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "lh_sweep: %d %s", st, err);
    CHECK_TRUE(ref->r[14].res.status == LH_ERR_ARG && ref->msg[14][0], "gait 14 refused: %d",
               ref->r[14].res.status);
  }
  /* lh_sweep_mpi on 1 and on 2 threads a rank: the same results, each delivered once */
  for (int th = 1; th <= 2; th++) {
    memset(got, 0, sizeof(*got));
    int st = lh_sweep_mpi(MPI_COMM_WORLD, m, g, NG, &o, th, on_done, got, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "rank %d, %d threads: lh_sweep_mpi %d %s", rank, th, st, err);
    if (rank == 0) {
      CHECK_TRUE(got->ncalls == NG, "%d threads: %ld deliveries, want %d", th, got->ncalls, NG);
      for (int i = 0; i < NG; i++) {
        CHECK_TRUE(got->calls[i] == 1, "%d threads: gait %d delivered %d times", th, i,
                   got->calls[i]);
        CHECK_TRUE(same_result(&got->r[i], &ref->r[i]), "%d threads: gait %d differs", th, i);
        CHECK_TRUE(!strcmp(got->msg[i], ref->msg[i]), "%d threads: gait %d message '%s' != '%s'",
                   th, i, got->msg[i], ref->msg[i]);
        CHECK_TRUE(same(got->time[i], ref->time[i]), "%d threads: gait %d time %.17g != %.17g", th,
                   i, got->time[i], ref->time[i]);
      }
    }
  }
  /* a callback that stops the sweep on its 3rd call: no call after it */
  memset(got, 0, sizeof(*got));
  got->stop_after = 3;
  int st = lh_sweep_mpi(MPI_COMM_WORLD, m, g, NG, &o, 1, on_done, got, err, sizeof(err));
  if (rank == 0) {
    CHECK_TRUE(st == LH_ERR_STOPPED, "stopped: %d %s", st, err);
    CHECK_TRUE(got->ncalls == 3, "stopped: %ld calls, want 3", got->ncalls);
  } else {
    CHECK_TRUE(st == LH_OK, "rank %d after a stop: %d %s", rank, st, err);
  }
  /* rank 0 cancels: the others return LH_ERR_STOPPED */
  if (rank == 0) {
    CHECK_TRUE(lh_sweep_mpi_cancel(MPI_COMM_WORLD) == LH_OK, "cancel");
  } else {
    st = lh_sweep_mpi(MPI_COMM_WORLD, NULL, NULL, 0, NULL, 0, NULL, NULL, err, sizeof(err));
    CHECK_TRUE(st == LH_ERR_STOPPED, "rank %d after a cancel: %d %s", rank, st, err);
  }
  /* bad arguments on rank 0 (no model): every rank returns LH_ERR_ARG */
  st = lh_sweep_mpi(MPI_COMM_WORLD, NULL, g, NG, &o, 1, on_done, got, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_ARG, "rank %d, no model: %d", rank, st);
  /* an empty sweep */
  memset(got, 0, sizeof(*got));
  st = lh_sweep_mpi(MPI_COMM_WORLD, m, g, 0, &o, 1, on_done, got, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && got->ncalls == 0, "rank %d, no gaits: %d, %ld calls", rank, st,
             got->ncalls);

  /* the sweep store on rank 0, its rows from every rank: the same file as lh_sweep's store */
  {
    static const double fr[2] = {0.6, 0.8}, am[1] = {30}, wv[1] = {1}, tu[2] = {0, 0.2};
    lhSweepSpec sp;
    memset(&sp, 0, sizeof(sp));
    sp.values[0] = fr, sp.values[1] = am, sp.values[2] = wv, sp.values[3] = tu;
    sp.n[0] = 2, sp.n[1] = 1, sp.n[2] = 1, sp.n[3] = 2;
    sp.base = m->gait;
    sp.run = o;
    char path[2][64];
    char* text[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++) { /* k = 0: lh_sweep_mpi, 1: lh_sweep (rank 0 alone) */
      snprintf(path[k], sizeof(path[k]), "/tmp/lh_mpi_store_%ld_%d.csv", (long)getpid(), k);
      lhSweepStore* S = NULL;
      int sst = LH_OK;
      if (rank == 0) {
        sst = lh_sweep_store_new(m, &sp, &S, err, sizeof(err));
        if (!sst) sst = lh_sweep_store_open(S, path[k], err, sizeof(err));
        CHECK_TRUE(sst == LH_OK, "store %d: %s", k, err);
      }
      const lhGait* sg = NULL;
      const long n = S ? lh_sweep_store_todo(S, &sg) : 0;
      if (k == 0 && rank == 0 && sst)
        lh_sweep_mpi_cancel(MPI_COMM_WORLD);
      else if (k == 0)
        sst =
            lh_sweep_mpi(MPI_COMM_WORLD, m, sg, n, &o, 1, lh_sweep_store_done, S, err, sizeof(err));
      else if (rank == 0 && !sst)
        sst = lh_sweep(m, sg, n, &o, 1, NULL, lh_sweep_store_done, S, err, sizeof(err));
      if (rank == 0) {
        if (!sst) sst = lh_sweep_store_finish(S, err, sizeof(err));
        CHECK_TRUE(sst == LH_OK, "store %d: %s", k, err);
        FILE* f = fopen(path[k], "rb");
        text[k] = calloc(1, 1 << 16);
        if (f && text[k]) CHECK_TRUE(fread(text[k], 1, (1 << 16) - 1, f) > 0, "read %d", k);
        if (f) fclose(f);
        lh_sweep_store_close(S);
        char side[80];
        remove(path[k]);
        snprintf(side, sizeof(side), "%s.json", path[k]);
        remove(side);
        snprintf(side, sizeof(side), "%s.lock", path[k]);
        remove(side);
      }
    }
    if (rank == 0)
      CHECK_TRUE(text[0] && text[1] && text[0][0] && !strcmp(text[0], text[1]),
                 "the store's file under lh_sweep_mpi differs from lh_sweep's");
    free(text[0]);
    free(text[1]);
  }

  lh_model_free(m);
  free(ref);
  free(got);
  char name[32];
  snprintf(name, sizeof(name), "test_mpi_api (rank %d of %d)", rank, size);
  int rc = check_summary(name);
  MPI_Finalize();
  return rc;
}
