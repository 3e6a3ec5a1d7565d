/* SPDX-License-Identifier: MIT */
/* Sweep 12 gaits of AmphiBot III over the ranks of MPI_COMM_WORLD (lh_sweep_mpi) and print, on
 * rank 0, the fastest. Build against an installed lighthill built with MPI:
 *   cc sweep_mpi.c $(pkg-config --cflags --libs lighthill-mpi) -o sweep_mpi
 * or with CMake: find_package(lighthill COMPONENTS mpi) and lighthill::lighthill_mpi; run with
 *   mpirun -np 3 ./sweep_mpi */
#include <lighthill/mpi.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct {
  long best;
  double speed;
  long done;
} Best;

/* rank 0: each finished gait, in completion order */
static int on_done(void* user, long i, const lhExpResult* r, const lhData* d) {
  Best* b = (Best*)user;
  (void)d;
  b->done++;
  if (r->res.status == LH_OK && r->res.speed > b->speed) {
    b->speed = r->res.speed;
    b->best = i;
  }
  return 0;
}

int main(int argc, char** argv) {
  int provided, rank, size;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  lhModel* m = lh_model_amphibot3(); /* every rank's own; lh_sweep_mpi runs rank 0's */
  lhGait g[12];
  if (!m) MPI_Abort(MPI_COMM_WORLD, 1);
  for (int i = 0; i < 12; i++) { /* nu = 0.5, 1, 1.5 Hz x k = 0.5, 0.75, 1, 1.25 */
    g[i] = lh_gait_default();
    g[i].freq = 0.5 * (1 + i / 4);
    g[i].waves = 0.5 + 0.25 * (i % 4);
  }
  lhRunOpts o = lh_run_opts_default();
  o.duration = 4;
  Best b = {-1, 0, 0};
  char err[LH_ERRLEN];
  int st = lh_sweep_mpi(MPI_COMM_WORLD, m, g, 12, &o, 1, on_done, &b, err, sizeof(err));
  if (st != LH_OK) fprintf(stderr, "sweep_mpi (rank %d): %s\n", rank, err);
  if (st == LH_OK && rank == 0)
    printf("%ld gaits on %d ranks: the fastest, nu = %g Hz, k = %g, swims at %.4f m/s\n", b.done,
           size, g[b.best].freq, g[b.best].waves, b.speed);
  lh_model_free(m);
  MPI_Finalize();
  return st == LH_OK ? 0 : 1;
}
