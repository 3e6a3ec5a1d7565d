/* SPDX-License-Identifier: MIT */
/* lh_sweep_mpi: a sweep dealt by rank 0 to the ranks of a communicator (liblighthill_mpi, on top
 * of the public API of liblighthill: lh_sweep, lh_run_batch, lh_run_experiment).
 *
 * Protocol (all bytes: the ranks run the same build, checked by the header):
 *   rank 0 -> all   MPI_Ibcast header (go/cancel, version, struct sizes, threads), then, when every
 *                   rank agrees, the model and the run options;
 *   worker -> 0     TAG_RESULT: {status, count, threads} + count results of its last batch
 *                   (count 0 the first time);
 *   0 -> worker     TAG_WORK: count gaits (its next batch), or TAG_STOP (empty): return.
 * Rank 0 answers every TAG_RESULT with one TAG_WORK or TAG_STOP, so each worker has at most one
 * batch at a time and finishes after its STOP. */
#include "lighthill/mpi.h"
#include "parallel/mpi_common.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef _OPENMP
#include <omp.h>
#endif

enum { TAG_RESULT = 1, TAG_WORK = 2, TAG_STOP = 3 };
#define MPI_MAX_THREADS 4096 /* a worker's batch is at most LH_BATCH_WIDTH x this */

typedef struct {
  int32_t status; /* LH_OK or the worker's failure */
  int32_t count;  /* results that follow */
  int32_t threads;
  int32_t pad;
} mpiReply;

typedef struct {
  lhExpResult r;
  double time;
  char msg[LH_ERRLEN];
} mpiResult;

/* lh_sweep_mpi's header: lhModel, lhRunOpts, lhGait, lhExpResult, lhData travel */
static void header_fill(mpiHeader* h, int go, int threads) {
  const int64_t size[5] = {(int64_t)sizeof(lhModel), (int64_t)sizeof(lhRunOpts),
                           (int64_t)sizeof(lhGait), (int64_t)sizeof(lhExpResult),
                           (int64_t)sizeof(lhData)};
  lh_mpi_header_set(h, go, threads, size);
}

static int local_threads(int threads) {
#ifdef _OPENMP
  if (threads <= 0) threads = omp_get_max_threads();
  return threads > MPI_MAX_THREADS ? MPI_MAX_THREADS : threads;
#else
  (void)threads;
  return 1;
#endif
}

int lh_sweep_mpi_cancel(MPI_Comm comm) {
  MPI_Comm c;
  mpiHeader h;
  header_fill(&h, HDR_CANCEL, 0);
  lh_mpi_open_comm(comm, &c, &h);
  MPI_Comm_free(&c);
  return LH_OK;
}

/* ---- a worker (rank > 0) ---------------------------------------------------------------- */

typedef struct {
  mpiResult* out;
} workerCtx;

/* lh_sweep's completion callback on a worker: keep the gait's time and message beside its result */
static int worker_done(void* user, long i, const lhExpResult* r, const lhData* d) {
  workerCtx* w = (workerCtx*)user;
  w->out[i].r = *r;
  w->out[i].time = d->time;
  memcpy(w->out[i].msg, d->msg, LH_ERRLEN);
  w->out[i].msg[LH_ERRLEN - 1] = 0;
  return 0;
}

static int worker_run(MPI_Comm c, int rank, const mpiHeader* h, int threads, char* err,
                      size_t errlen) {
  const int nth = local_threads(threads > 0 ? threads : (int)h->threads);
  const long cap = (long)LH_BATCH_WIDTH * nth;
  lhModel* m = NULL;
  lhRunOpts o;
  lhGait* gaits = malloc((size_t)cap * sizeof(lhGait));
  char* buf = malloc(sizeof(mpiReply) + (size_t)cap * sizeof(mpiResult));
  /* the model and the options arrive whether or not this rank could allocate its buffers */
  lh_mpi_bcast_model(c, rank, NULL, &m);
  MPI_Bcast(&o, (int)sizeof(o), MPI_BYTE, 0, c);
  o.user = NULL;
  int st = gaits && buf && m ? LH_OK : LH_ERR_NOMEM;
  mpiReply rep = {st, 0, nth, 0};
  for (;;) {
    if (buf) {
      memcpy(buf, &rep, sizeof(rep));
      MPI_Send(buf, (int)(sizeof(rep) + (size_t)rep.count * sizeof(mpiResult)), MPI_BYTE, 0,
               TAG_RESULT, c);
    } else {
      MPI_Send(&rep, (int)sizeof(rep), MPI_BYTE, 0, TAG_RESULT, c);
    }
    MPI_Status ms;
    int flag = 0;
    for (MPI_Iprobe(0, MPI_ANY_TAG, c, &flag, &ms); !flag;
         MPI_Iprobe(0, MPI_ANY_TAG, c, &flag, &ms)) {
      const struct timespec ts = {0, 50000}; /* 0.05 ms: rank 0 answers at once, unless busy */
      nanosleep(&ts, NULL);
    }
    if (ms.MPI_TAG != TAG_WORK) {
      MPI_Recv(NULL, 0, MPI_BYTE, 0, ms.MPI_TAG, c, MPI_STATUS_IGNORE);
      break;
    }
    int bytes = 0;
    MPI_Get_count(&ms, MPI_BYTE, &bytes);
    const long k = bytes / (long)sizeof(lhGait);
    if (st != LH_OK || k < 1 || k > cap || (long)bytes != k * (long)sizeof(lhGait)) {
      /* (rank 0 deals at most cap gaits, and none after a failure: only a bug gets here; a
       * batch too large to receive is a truncation error, which aborts the job) */
      MPI_Recv(NULL, 0, MPI_BYTE, 0, TAG_WORK, c, MPI_STATUS_IGNORE);
      rep.status = st != LH_OK ? st : LH_ERR_ARG;
      rep.count = 0;
      continue;
    }
    MPI_Recv(gaits, bytes, MPI_BYTE, 0, TAG_WORK, c, MPI_STATUS_IGNORE);
    workerCtx w = {(mpiResult*)(buf + sizeof(mpiReply))};
    memset(w.out, 0, (size_t)k * sizeof(mpiResult));
    char serr[LH_ERRLEN];
    int s = lh_sweep(m, gaits, k, &o, nth, NULL, worker_done, &w, serr, sizeof(serr));
    rep.status = s;
    rep.count = s == LH_OK ? (int32_t)k : 0;
  }
  free(gaits);
  free(buf);
  lh_model_free(m);
  if (st == LH_ERR_NOMEM) lh_mpi_set_err(err, errlen, "sweep: out of memory (rank %d)", rank);
  return st;
}

/* ---- the coordinator (rank 0) -------------------------------------------------------------- */

typedef struct {
  const lhModel* m;
  const lhGait* gaits;
  const lhRunOpts* o;
  long n, next; /* gaits dealt so far (to workers or to rank 0's own threads) */
  lhSweepFn on_done;
  void* user;
  int stop;      /* on_done asked to stop, or a rank failed */
  int fail;      /* the first failure (LH_ERR_NOMEM, LH_ERR_ARG), 0 if none */
  int fail_rank; /* where it happened */
  lhData* stand; /* the stand-in lhData given to on_done for a worker's result */
#ifdef _OPENMP
  omp_lock_t lock; /* serialises on_done and guards next, stop, fail */
#endif
} coordState;

static void lock(coordState* S) {
#ifdef _OPENMP
  omp_set_lock(&S->lock);
#else
  (void)S;
#endif
}
static void unlock(coordState* S) {
#ifdef _OPENMP
  omp_unset_lock(&S->lock);
#else
  (void)S;
#endif
}

/* Take up to k gaits to run (under the lock): their first index, *got their count (0: none). */
static long take(coordState* S, long k, long* got) {
  lock(S);
  long i0 = S->next;
  *got = S->stop || i0 >= S->n ? 0 : (S->n - i0 < k ? S->n - i0 : k);
  S->next += *got;
  unlock(S);
  return i0;
}

/* Deliver one result to on_done (under the lock, unless stopped). */
static void deliver(coordState* S, long i, const lhExpResult* r, const lhData* d) {
  lock(S);
  if (!S->stop && S->on_done && S->on_done(S->user, i, r, d)) S->stop = 1;
  unlock(S);
}

static void fail(coordState* S, int status, int rank) {
  lock(S);
  if (!S->fail) {
    S->fail = status;
    S->fail_rank = rank;
  }
  S->stop = 1;
  unlock(S);
}

/* Rank 0's own threads: chunks of LH_BATCH_WIDTH gaits, as lh_sweep runs them. */
static void local_loop(coordState* S, lhData* d, lhBatch* B) {
  const int batched = B && lh_batch_supported(S->m, S->o);
  for (;;) {
    long nl;
    const long i0 = take(S, LH_BATCH_WIDTH, &nl);
    if (nl == 0) return;
    lhExpResult r[LH_BATCH_WIDTH];
    int same_ctrl = 1;
    for (long k = 1; k < nl; k++) same_ctrl &= S->gaits[i0 + k].cpg == S->gaits[i0].cpg;
    const int lockstep = batched && same_ctrl;
    if (lockstep) lh_run_batch(S->m, B, S->gaits + i0, (int)nl, S->o, r);
    for (long k = 0; k < nl; k++) {
      if (!lockstep) lh_run_experiment(S->m, d, &S->gaits[i0 + k], S->o, NULL, NULL, &r[k]);
      deliver(S, i0 + k, &r[k], lockstep ? lh_batch_lane(B, (int)k) : d);
    }
  }
}

/* Thread 0 of rank 0: answer the workers until every one has had its TAG_STOP. */
static void coord_loop(coordState* S, MPI_Comm c, int nworkers) {
  long* start = calloc((size_t)nworkers + 1, sizeof(long)); /* each worker's batch: first gait */
  long* count = calloc((size_t)nworkers + 1, sizeof(long)); /* and count (0: none) */
  char* buf = NULL;
  size_t bufcap = 0;
  int stopped = 0;
  if (!start || !count) fail(S, LH_ERR_NOMEM, 0);
  while (stopped < nworkers) {
    int flag = 0;
    MPI_Status ms;
    MPI_Iprobe(MPI_ANY_SOURCE, TAG_RESULT, c, &flag, &ms);
    if (!flag) {
      const struct timespec ts = {0, 200000}; /* 0.2 ms: rank 0's dealer takes no core */
      nanosleep(&ts, NULL);
      continue;
    }
    const int w = ms.MPI_SOURCE;
    int bytes = 0;
    MPI_Get_count(&ms, MPI_BYTE, &bytes);
    if ((size_t)bytes > bufcap) {
      char* nb = realloc(buf, (size_t)bytes);
      if (nb) {
        buf = nb;
        bufcap = (size_t)bytes;
      }
    }
    if ((size_t)bytes > bufcap || bytes < (int)sizeof(mpiReply)) {
      /* too short, or no memory for it: stop the sweep (a reply there was no memory for is a
       * truncation error on this receive, which aborts the job; the file stays resumable) */
      char tiny[sizeof(mpiReply)];
      MPI_Recv(bytes <= (int)sizeof(tiny) ? tiny : NULL, bytes <= (int)sizeof(tiny) ? bytes : 0,
               MPI_BYTE, w, TAG_RESULT, c, MPI_STATUS_IGNORE);
      fail(S, bytes < (int)sizeof(mpiReply) ? LH_ERR_ARG : LH_ERR_NOMEM,
           bytes < (int)sizeof(mpiReply) ? w : 0);
      MPI_Send(NULL, 0, MPI_BYTE, w, TAG_STOP, c);
      stopped++;
      continue;
    }
    MPI_Recv(buf, bytes, MPI_BYTE, w, TAG_RESULT, c, MPI_STATUS_IGNORE);
    mpiReply rep;
    memcpy(&rep, buf, sizeof(rep));
    const long want = start && count ? count[w] : 0;
    if (rep.status != LH_OK) {
      fail(S, rep.status == LH_ERR_NOMEM ? LH_ERR_NOMEM : LH_ERR_ARG, w);
    } else if (rep.count != want ||
               (size_t)bytes != sizeof(rep) + (size_t)rep.count * sizeof(mpiResult)) {
      fail(S, LH_ERR_ARG, w);
    } else {
      const mpiResult* res = (const mpiResult*)(const void*)(buf + sizeof(rep));
      for (long k = 0; k < want; k++) {
        const long i = start[w] + k;
        S->stand->time = res[k].time;
        S->stand->gait = S->gaits[i];
        memcpy(S->stand->msg, res[k].msg, LH_ERRLEN);
        S->stand->msg[LH_ERRLEN - 1] = 0;
        deliver(S, i, &res[k].r, S->stand);
      }
    }
    long got = 0;
    int wt = rep.threads < 1 ? 1 : rep.threads > MPI_MAX_THREADS ? MPI_MAX_THREADS : rep.threads;
    const long i0 =
        start && count && rep.status == LH_OK ? take(S, (long)LH_BATCH_WIDTH * wt, &got) : 0;
    if (got > 0) {
      start[w] = i0;
      count[w] = got;
      MPI_Send(S->gaits + i0, (int)(got * (long)sizeof(lhGait)), MPI_BYTE, w, TAG_WORK, c);
    } else {
      if (start && count) count[w] = 0;
      MPI_Send(NULL, 0, MPI_BYTE, w, TAG_STOP, c);
      stopped++;
    }
  }
  free(buf);
  free(start);
  free(count);
}

static int coord_run(MPI_Comm c, int size, const lhModel* m, const lhGait* gaits, long n,
                     const lhRunOpts* o, int threads, lhSweepFn on_done, void* user, char* err,
                     size_t errlen) {
  {
    lhModel* mine = NULL; /* (rank 0's own copy is not needed: it runs m) */
    lh_mpi_bcast_model(c, 0, m, &mine);
    lh_model_free(mine);
  }
  MPI_Bcast((void*)o, (int)sizeof(lhRunOpts), MPI_BYTE, 0, c);
  coordState S;
  memset(&S, 0, sizeof(S));
  S.m = m;
  S.gaits = gaits;
  S.o = o;
  S.n = n;
  S.on_done = on_done;
  S.user = user;
  int nth = 0; /* rank 0's computing threads (besides the dealer) */
#ifdef _OPENMP
  nth = local_threads(threads);
#endif
  (void)threads;
  lhData** work = calloc((size_t)nth + 1, sizeof(lhData*));
  lhBatch** bw = calloc((size_t)nth + 1, sizeof(lhBatch*));
  S.stand = lh_data_new(m);
  const int batched = lh_batch_supported(m, o);
  int nomem = !work || !bw || !S.stand;
  for (int t = 0; !nomem && t < nth; t++) {
    if (!(work[t] = lh_data_new(m))) nomem = 1;
    if (batched && !(bw[t] = lh_batch_new())) nomem = 1;
  }
  if (nomem) { /* the workers still need their TAG_STOP: answer them with nothing to do */
    S.stop = 1;
    S.fail = LH_ERR_NOMEM;
    nth = 0;
  }
#ifdef _OPENMP
  omp_init_lock(&S.lock);
#pragma omp parallel num_threads(nth + 1)
  {
    const int tid = omp_get_thread_num();
    if (tid == 0)
      coord_loop(&S, c, size - 1);
    else if (tid <= nth)
      local_loop(&S, work[tid - 1], bw[tid - 1]);
  }
  omp_destroy_lock(&S.lock);
#else
  coord_loop(&S, c, size - 1);
#endif
  if (bw)
    for (int t = 0; t < nth; t++) lh_batch_free(bw[t]);
  if (work)
    for (int t = 0; t < nth; t++) lh_data_free(work[t]);
  free(bw);
  free(work);
  lh_data_free(S.stand);
  if (S.fail == LH_ERR_NOMEM) {
    lh_mpi_set_err(err, errlen, "sweep: out of memory (rank %d)", S.fail_rank);
    return LH_ERR_NOMEM;
  }
  if (S.fail) {
    lh_mpi_set_err(err, errlen, "sweep: rank %d failed to run its batch", S.fail_rank);
    return LH_ERR_ARG;
  }
  if (S.stop) {
    if (err && errlen) snprintf(err, errlen, "sweep: stopped by the callback");
    return LH_ERR_STOPPED;
  }
  return LH_OK;
}

int lh_sweep_mpi(MPI_Comm comm, const lhModel* m, const lhGait* gaits, long n, const lhRunOpts* o,
                 int threads, lhSweepFn on_done, void* user, char* err, size_t errlen) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int args_ok =
      m && m->finalized && o && n >= 0 && (n == 0 || gaits) && !o->on_sample && !o->on_period;
  if (size == 1) return lh_sweep(m, gaits, n, o, threads, NULL, on_done, user, err, errlen);
  /* the header: rank 0 says go (or cancel); every rank checks that it is the same build */
  MPI_Comm c;
  mpiHeader h, mine;
  header_fill(&h, args_ok ? HDR_GO : HDR_BAD, threads);
  header_fill(&mine, HDR_GO, threads);
  lh_mpi_open_comm(comm, &c, &h);
  int st = LH_OK;
  if (h.go == HDR_CANCEL) {
    lh_mpi_set_err(err, errlen, "sweep: cancelled by rank %d", 0);
    st = LH_ERR_STOPPED;
  } else if (h.go == HDR_BAD) {
    lh_mpi_set_err(err, errlen,
                   "sweep: need a finalized model, options without callbacks, and n >= 0 gaits "
                   "(rank %d)",
                   0);
    st = LH_ERR_ARG;
  } else {
    int differs = memcmp(h.size, mine.size, sizeof(h.size)) || strcmp(h.version, mine.version);
    int first = differs ? rank : size; /* the lowest rank that differs */
    MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, c);
    if (first < size) {
      lh_mpi_set_err(err, errlen,
                     "sweep: rank %d runs another lighthill build than rank 0 (version or struct "
                     "sizes differ); every rank must run the same build",
                     first);
      st = LH_ERR_ARG;
    } else if (rank == 0) {
      st = coord_run(c, size, m, gaits, n, o, threads, on_done, user, err, errlen);
    } else {
      st = worker_run(c, rank, &h, threads, err, errlen);
    }
  }
  MPI_Comm_free(&c);
  return st;
}
