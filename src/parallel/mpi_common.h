/* SPDX-License-Identifier: MIT */
/* What the MPI calls of liblighthill_mpi share (internal; src/parallel/mpi.c): the header every
 * call starts with (rank 0's go, the build's version and struct sizes), the waits that do not
 * spin, rank 0's model to every rank. lh_sweep_mpi: mpi_sweep.c; lh_optimize_mpi and lh_fit_mpi:
 * mpi_search.c. */
#ifndef LH_PARALLEL_MPI_COMMON_H
#define LH_PARALLEL_MPI_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "lighthill/mpi.h"

enum { HDR_CANCEL = 0, HDR_GO = 1, HDR_BAD = 2 };

typedef struct {
  int64_t go;       /* HDR_* */
  int64_t size[5];  /* sizeof lhModel, lhRunOpts, lhGait, lhExpResult, lhData */
  int64_t threads;  /* rank 0's threads argument */
  char version[32]; /* LH_VERSION */
} mpiHeader;

/* snprintf(err, errlen, fmt, a) when err has room */
void lh_mpi_set_err(char* err, size_t errlen, const char* fmt, int a);
/* The header of a call: go, the build (version and the sizes of the structs that travel as
 * bytes: size[5]) and rank 0's thread count. */
void lh_mpi_header_set(mpiHeader* h, int go, int threads, const int64_t size[5]);
/* Wait for a request without spinning. */
void lh_mpi_lazy_wait(MPI_Request* rq);
/* Rank 0's model m to every rank; *out the rank's copy, NULL when out of memory. */
void lh_mpi_bcast_model(MPI_Comm c, int rank, const lhModel* m, lhModel** out);
/* The start of every call, on every rank: our own duplicate of comm and rank 0's header. */
void lh_mpi_open_comm(MPI_Comm comm, MPI_Comm* c, mpiHeader* h);

#endif
