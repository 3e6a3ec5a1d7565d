/* SPDX-License-Identifier: MIT */
/* lighthill MPI: a sweep shared by the ranks of an MPI communicator (liblighthill_mpi, built
 * only where MPI is found; the core library liblighthill has no MPI dependency).
 *
 * Rank 0 is the coordinator: it deals the gaits in batches (LH_BATCH_WIDTH gaits per worker
 * thread, the lanes of lh_run_batch), runs some itself on its own threads, and is the only rank
 * that sees the results (on_done, in completion order, one call at a time). The other ranks only
 * compute: each runs its batch with lh_sweep on its threads (OpenMP) and sends the results back.
 * Every result is bitwise what lh_sweep gives for that gait, whatever the number of ranks or
 * threads. The model, the options and the gaits are rank 0's (sent to the others as bytes: every
 * rank must run the same lighthill build on the same architecture; checked at the start).
 *
 * MPI must be initialised by the caller (MPI_THREAD_FUNNELED is enough: only the calling thread
 * makes MPI calls). Messages go over a duplicate of comm whose error handler is
 * MPI_ERRORS_ARE_FATAL: a rank that dies or fails to communicate takes the whole job down. */
#ifndef LIGHTHILL_MPI_H
#define LIGHTHILL_MPI_H

#include <mpi.h>

#include "lighthill/experiments.h"
#include "lighthill/fit.h"
#include "lighthill/optimize.h"

#ifdef __cplusplus
extern "C" {
#endif
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility push(default)
#endif

/* Collective over comm, before any other call on it: does every rank run the same command with
 * the same options? Each rank passes its own argc, argv (argv[0], the program's path, is not
 * compared; argv[1..argc) are, byte for byte, through a 64-bit FNV-1a hash and the first
 * argument's text). LH_OK on every rank when all agree; else LH_ERR_ARG on every rank with the
 * same err, naming rank 0's command and the first rank that differs (a job whose ranks were
 * started with different commands, mpirun -np 1 A : -np 1 B, would otherwise wait forever in the
 * first collective of one of them). */
int lh_mpi_same_args(MPI_Comm comm, int argc, char* const* argv, char* err, size_t errlen);

/* Collective over comm (every rank calls it, rank 0 with the sweep). On rank 0: run gaits[0..n)
 * of m with the options o (no callbacks) as lh_sweep does, on_done (may be NULL) getting each
 * result with d a stand-in lhData holding the gait's final time, its gait and msg (nothing else);
 * a non-zero return from on_done stops the sweep (no further batch is dealt; results still in
 * flight are dropped). On the other ranks m, gaits, n, o, on_done and user are ignored (may be
 * NULL). threads: this rank's worker threads; <= 0: rank 0's value when it is > 0, else all
 * cores (OMP_NUM_THREADS); rank 0 runs one more, mostly idle, thread that deals the batches. On
 * one rank this is lh_sweep. Returns LH_OK; LH_ERR_ARG (bad arguments on rank 0, or the ranks run
 * different builds; err says which); LH_ERR_NOMEM (on any rank: err names it); LH_ERR_STOPPED
 * when on_done stopped it (rank 0), or on the other ranks when rank 0 called
 * lh_sweep_mpi_cancel. */
int lh_sweep_mpi(MPI_Comm comm, const lhModel* m, const lhGait* gaits, long n, const lhRunOpts* o,
                 int threads, lhSweepFn on_done, void* user, char* err, size_t errlen);

/* Rank 0's call instead of lh_sweep_mpi when it has no sweep to run (bad input, --help): the
 * other ranks' lh_sweep_mpi returns LH_ERR_STOPPED. Collective; returns LH_OK. */
int lh_sweep_mpi_cancel(MPI_Comm comm);

/* Collective over comm: lh_optimize with its work shared by the ranks (docs/optimize.md). Rank 0
 * gives the model and the problem (the other ranks' m and p are ignored, may be NULL); every rank
 * runs its share of the design points (i = rank, rank + size, ...) on its threads (p->threads of
 * rank 0 when > 0, else each rank's cores), then its share of the local runs. The evaluations,
 * and rank 0's out, are lh_optimize's bit for bit whatever the number of ranks. on_eval (rank
 * 0 only; d is NULL for another rank's evaluation) gets rank 0's own evaluations as they finish
 * and the others' after each phase; its non-zero return stops rank 0's share only. Returns as
 * lh_optimize on rank 0; on the other ranks LH_OK, LH_ERR_STOPPED after rank 0 called
 * lh_sweep_mpi_cancel, LH_ERR_ARG when rank 0 refused the problem or the builds differ,
 * LH_ERR_NOMEM. */
int lh_optimize_mpi(MPI_Comm comm, const lhModel* m, const lhOptProblem* p, lhOptFn on_eval,
                    void* user, lhOptResult* out, char* err, size_t errlen);

/* Collective over comm: lh_fit with its runs shared by the ranks (docs/fit.md, docs/mpi.md).
 * Rank 0 gives the model and the problem (the other ranks' m, p, on_eval, user and fitted are
 * ignored, may be NULL): the model travels as its file's text (lh_model_to_json), the problem and
 * its rows as bytes. Every rank runs the same Levenberg-Marquardt search (lh_fit_shared) and its
 * share of each evaluation's runs on its threads (p->threads of rank 0 when > 0, else each
 * rank's cores); the results go to every rank after each evaluation (MPI_Iallgatherv). out (may
 * be NULL) and rank 0's fitted are lh_fit's bit for bit whatever the number of ranks and
 * threads; on_eval (rank 0) gets the progress after each evaluation and its non-zero return
 * stops every rank. Returns as lh_fit on rank 0; on the other ranks the same status (LH_OK,
 * LH_ERR_STOPPED also after rank 0 called lh_sweep_mpi_cancel, LH_ERR_ARG when rank 0 refused
 * the problem or the builds differ, LH_ERR_NOMEM, a run's failure). */
int lh_fit_mpi(MPI_Comm comm, const lhModel* m, const lhFitProblem* p, lhFitFn on_eval, void* user,
               lhFitResult* out, double* fitted, char* err, size_t errlen);

#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility pop
#endif
#ifdef __cplusplus
}
#endif
#endif /* LIGHTHILL_MPI_H */
