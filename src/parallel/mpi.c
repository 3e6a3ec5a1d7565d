/* SPDX-License-Identifier: MIT */
/* liblighthill_mpi's shared parts (parallel/mpi_common.h): lh_mpi_same_args, the header every call
 * starts with, the waits that do not spin, rank 0's model to every rank. The calls: lh_sweep_mpi
 * (mpi_sweep.c), lh_optimize_mpi and lh_fit_mpi (mpi_search.c). */
#include "parallel/mpi_common.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- the same command on every rank (lh_mpi_same_args) ---- */

typedef struct {
  uint64_t hash;    /* FNV-1a of argc and argv[1..argc) with their NULs */
  char command[24]; /* argv[1], cut, NUL-terminated ("" when none) */
} mpiArgs;

int lh_mpi_same_args(MPI_Comm comm, int argc, char* const* argv, char* err, size_t errlen) {
  mpiArgs mine;
  memset(&mine, 0, sizeof(mine));
  uint64_t h = 14695981039346656037ULL;
  const int n = argc > 0 && argv ? argc : 0;
  for (int k = 0; k < 4; k++) { /* the argument count first */
    h ^= (uint64_t)(((unsigned)n >> (8 * k)) & 0xff);
    h *= 1099511628211ULL;
  }
  for (int i = 1; i < n; i++) {
    const char* a = argv[i] ? argv[i] : "";
    for (size_t k = 0;; k++) {
      h ^= (uint64_t)(unsigned char)a[k];
      h *= 1099511628211ULL;
      if (!a[k]) break;
    }
  }
  mine.hash = h;
  if (n > 1 && argv[1]) snprintf(mine.command, sizeof(mine.command), "%s", argv[1]);
  int size = 1, rank = 0;
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);
  /* rank 0's arguments to all; the first rank that differs, and how many do; that rank's */
  mpiArgs zero = mine, other;
  MPI_Bcast(&zero, (int)sizeof(zero), MPI_BYTE, 0, comm);
  int diff = mine.hash != zero.hash, cand = diff ? rank : size, first = size, ndiff = 0;
  MPI_Allreduce(&cand, &first, 1, MPI_INT, MPI_MIN, comm);
  MPI_Allreduce(&diff, &ndiff, 1, MPI_INT, MPI_SUM, comm);
  if (first == size) return LH_OK;
  other = mine;
  MPI_Bcast(&other, (int)sizeof(other), MPI_BYTE, first, comm);
  zero.command[sizeof(zero.command) - 1] = other.command[sizeof(other.command) - 1] = 0;
  if (err && errlen) {
    const int same_cmd = !strcmp(other.command, zero.command);
    snprintf(err, errlen,
             "the %d MPI ranks were not started with the same command and options: rank 0 runs "
             "'%s', rank %d %s%s%s (%d rank%s from rank 0); start every rank with the "
             "same lighthill command and options, in the same order",
             size, zero.command, first,
             same_cmd ? "runs it with other options (or the same in another order)" : "runs '",
             same_cmd ? "" : other.command, same_cmd ? "" : "'", ndiff,
             ndiff > 1 ? "s differ" : " differs");
  }
  return LH_ERR_ARG;
}

void lh_mpi_set_err(char* err, size_t errlen, const char* fmt, int a) {
  if (err && errlen) snprintf(err, errlen, fmt, a);
}

/* The header of a call: go, the build (version and the sizes of the structs that travel as
 * bytes: size[5]) and rank 0's thread count. */
void lh_mpi_header_set(mpiHeader* h, int go, int threads, const int64_t size[5]) {
  memset(h, 0, sizeof(*h));
  h->go = go;
  memcpy(h->size, size, sizeof(h->size));
  h->threads = threads;
  snprintf(h->version, sizeof(h->version), "%s", LH_VERSION);
}

/* Wait for a request without spinning: a worker may wait here while rank 0 reads and checks a
 * large file to resume, and must leave it the core meanwhile (MPI's blocking calls poll). */
void lh_mpi_lazy_wait(MPI_Request* rq) {
  int done = 0;
  MPI_Test(rq, &done, MPI_STATUS_IGNORE);
  while (!done) {
    const struct timespec ts = {0, 200000}; /* 0.2 ms */
    nanosleep(&ts, NULL);
    MPI_Test(rq, &done, MPI_STATUS_IGNORE);
  }
}

/* Rank 0's model m to every rank: its size, then the bytes of its one allocation in chunks (a rank
 * that cannot allocate still takes part, into a scratch chunk), rebuilt by lh_model_copy (which
 * reads only those bytes). *out: the rank's copy (rank 0's too), NULL when out of memory. Every
 * rank runs the same build (the header's check), so the byte image is the same layout. */
void lh_mpi_bcast_model(MPI_Comm c, int rank, const lhModel* m, lhModel** out) {
  int64_t nb = rank == 0 ? (int64_t)m->nbytes : 0;
  MPI_Request rq;
  MPI_Ibcast(&nb, 1, MPI_INT64_T, 0, c, &rq);
  lh_mpi_lazy_wait(&rq);
  char* img = rank == 0 ? (char*)m : nb >= (int64_t)sizeof(lhModel) ? malloc((size_t)nb) : NULL;
  enum { CHUNK = 1 << 16 };
  static _Thread_local char sink[CHUNK]; /* (a rank without the memory receives into it) */
  for (int64_t off = 0; off < nb; off += CHUNK) {
    const int len = (int)(nb - off < CHUNK ? nb - off : CHUNK);
    MPI_Ibcast(img ? img + off : sink, len, MPI_BYTE, 0, c, &rq);
    lh_mpi_lazy_wait(&rq);
  }
  *out = img ? lh_model_copy((const lhModel*)img) : NULL;
  if (rank != 0) free(img);
}

/* The start of every call, on every rank: our own duplicate of comm (fatal errors) and rank 0's
 * header, both without spinning (nonblocking collectives, so that they match on every rank). */
void lh_mpi_open_comm(MPI_Comm comm, MPI_Comm* c, mpiHeader* h) {
  MPI_Request rq;
  MPI_Comm_idup(comm, c, &rq);
  lh_mpi_lazy_wait(&rq);
  MPI_Comm_set_errhandler(*c, MPI_ERRORS_ARE_FATAL);
  MPI_Ibcast(h, (int)sizeof(*h), MPI_BYTE, 0, *c, &rq);
  lh_mpi_lazy_wait(&rq);
}
