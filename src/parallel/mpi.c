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
#include "lighthill/io.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef _OPENMP
#include <omp.h>
#endif

enum { TAG_RESULT = 1, TAG_WORK = 2, TAG_STOP = 3 };
enum { HDR_CANCEL = 0, HDR_GO = 1, HDR_BAD = 2 };
#define MPI_MAX_THREADS 4096 /* a worker's batch is at most LH_BATCH_WIDTH x this */

typedef struct {
  int64_t go;       /* HDR_* */
  int64_t size[5];  /* sizeof lhModel, lhRunOpts, lhGait, lhExpResult, lhData */
  int64_t threads;  /* rank 0's threads argument */
  char version[32]; /* LH_VERSION */
} mpiHeader;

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

static void set_err(char* err, size_t errlen, const char* fmt, int a) {
  if (err && errlen) snprintf(err, errlen, fmt, a);
}

/* The header of a call: go, the build (version and the sizes of the structs that travel as
 * bytes: size[5]) and rank 0's thread count. */
static void header_set(mpiHeader* h, int go, int threads, const int64_t size[5]) {
  memset(h, 0, sizeof(*h));
  h->go = go;
  memcpy(h->size, size, sizeof(h->size));
  h->threads = threads;
  snprintf(h->version, sizeof(h->version), "%s", LH_VERSION);
}

/* lh_sweep_mpi's header: lhModel, lhRunOpts, lhGait, lhExpResult, lhData travel */
static void header_fill(mpiHeader* h, int go, int threads) {
  const int64_t size[5] = {(int64_t)sizeof(lhModel), (int64_t)sizeof(lhRunOpts),
                           (int64_t)sizeof(lhGait), (int64_t)sizeof(lhExpResult),
                           (int64_t)sizeof(lhData)};
  header_set(h, go, threads, size);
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

/* Wait for a request without spinning: a worker may wait here while rank 0 reads and checks a
 * large file to resume, and must leave it the core meanwhile (MPI's blocking calls poll). */
static void lazy_wait(MPI_Request* rq) {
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
static void bcast_model(MPI_Comm c, int rank, const lhModel* m, lhModel** out) {
  int64_t nb = rank == 0 ? (int64_t)m->nbytes : 0;
  MPI_Request rq;
  MPI_Ibcast(&nb, 1, MPI_INT64_T, 0, c, &rq);
  lazy_wait(&rq);
  char* img = rank == 0 ? (char*)m : nb >= (int64_t)sizeof(lhModel) ? malloc((size_t)nb) : NULL;
  enum { CHUNK = 1 << 16 };
  static _Thread_local char sink[CHUNK]; /* (a rank without the memory receives into it) */
  for (int64_t off = 0; off < nb; off += CHUNK) {
    const int len = (int)(nb - off < CHUNK ? nb - off : CHUNK);
    MPI_Ibcast(img ? img + off : sink, len, MPI_BYTE, 0, c, &rq);
    lazy_wait(&rq);
  }
  *out = img ? lh_model_copy((const lhModel*)img) : NULL;
  if (rank != 0) free(img);
}

/* The start of every call, on every rank: our own duplicate of comm (fatal errors) and rank 0's
 * header, both without spinning (nonblocking collectives, so that they match on every rank). */
static void open_comm(MPI_Comm comm, MPI_Comm* c, mpiHeader* h) {
  MPI_Request rq;
  MPI_Comm_idup(comm, c, &rq);
  lazy_wait(&rq);
  MPI_Comm_set_errhandler(*c, MPI_ERRORS_ARE_FATAL);
  MPI_Ibcast(h, (int)sizeof(*h), MPI_BYTE, 0, *c, &rq);
  lazy_wait(&rq);
}

int lh_sweep_mpi_cancel(MPI_Comm comm) {
  MPI_Comm c;
  mpiHeader h;
  header_fill(&h, HDR_CANCEL, 0);
  open_comm(comm, &c, &h);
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
  bcast_model(c, rank, NULL, &m);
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
  if (st == LH_ERR_NOMEM) set_err(err, errlen, "sweep: out of memory (rank %d)", rank);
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
    bcast_model(c, 0, m, &mine);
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
    set_err(err, errlen, "sweep: out of memory (rank %d)", S.fail_rank);
    return LH_ERR_NOMEM;
  }
  if (S.fail) {
    set_err(err, errlen, "sweep: rank %d failed to run its batch", S.fail_rank);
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
  open_comm(comm, &c, &h);
  int st = LH_OK;
  if (h.go == HDR_CANCEL) {
    set_err(err, errlen, "sweep: cancelled by rank %d", 0);
    st = LH_ERR_STOPPED;
  } else if (h.go == HDR_BAD) {
    set_err(err, errlen,
            "sweep: need a finalized model, options without callbacks, and n >= 0 gaits "
            "(rank %d)",
            0);
    st = LH_ERR_ARG;
  } else {
    int differs = memcmp(h.size, mine.size, sizeof(h.size)) || strcmp(h.version, mine.version);
    int first = differs ? rank : size; /* the lowest rank that differs */
    MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, c);
    if (first < size) {
      set_err(err, errlen,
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

/* ---- lh_optimize_mpi: the design points and the local runs shared by the ranks ---------------
 *
 * Protocol (every collective nonblocking, waited for without spinning, as lh_sweep_mpi's): rank 0
 * -> all the header (go/cancel/bad, version, struct sizes; open_comm, so that
 * lh_sweep_mpi_cancel releases these ranks too), then the model and the problem. Every rank runs
 * the design points i = rank, rank + size, ...; an MPI_Allgatherv gives every rank the whole
 * design, from which every rank picks the same starts (lh_opt_pick_starts); every rank runs the
 * local runs s = rank, rank + size, ...; an MPI_Gatherv brings their evaluations to rank 0. The
 * evaluations are lh_optimize's, bit for bit.
 */

/* lh_optimize_mpi's header: lhModel, lhOptProblem, lhOptEval, lhExpResult, lhData travel */
static void opt_header_fill(mpiHeader* h, int go, int threads) {
  const int64_t size[5] = {(int64_t)sizeof(lhModel), (int64_t)sizeof(lhOptProblem),
                           (int64_t)sizeof(lhOptEval), (int64_t)sizeof(lhExpResult),
                           (int64_t)sizeof(lhData)};
  header_set(h, go, threads, size);
}

typedef struct {
  int root; /* rank 0: forward to the caller and keep the best */
  const lhOptProblem* p;
  lhOptFn on_eval;
  void* user;
  lhOptResult* out;
  int have_best;
  lhOptEval* keep; /* other ranks: the local runs' evaluations, for rank 0 */
  long nkeep, cap;
  int nomem;
} optMpiCtx;

static int opt_mpi_seen(optMpiCtx* c, const lhOptEval* e, const lhData* d) {
  c->out->evaluations++;
  if (e->start == 0) c->out->design++;
  if (!c->have_best || lh_opt_better(c->p, e, &c->out->best)) {
    c->out->best = *e;
    c->have_best = 1;
  }
  return c->on_eval ? c->on_eval(c->user, e, d) : 0;
}

static int opt_mpi_eval(void* user, const lhOptEval* e, const lhData* d) {
  optMpiCtx* c = (optMpiCtx*)user;
  if (c->root) return opt_mpi_seen(c, e, d);
  if (e->start == 0) return 0; /* design points travel in the design array */
  if (c->nkeep == c->cap) {
    const long cap = c->cap ? 2 * c->cap : 64;
    lhOptEval* k = realloc(c->keep, (size_t)cap * sizeof(lhOptEval));
    if (!k) {
      c->nomem = 1;
      return 1;
    }
    c->keep = k;
    c->cap = cap;
  }
  c->keep[c->nkeep++] = *e;
  return 0;
}

/* The design entries of rank r: i = r, r + size, ... < n0. */
static int share_count(long n0, int r, int size) {
  return r < n0 ? (int)((n0 - r + size - 1) / size) : 0;
}

/* An MPI_MIN of one int over the ranks, waiting without spinning (the others may still compute
 * on the same cores). */
static void opt_allreduce_min(int* v, MPI_Comm c) {
  MPI_Request rq;
  MPI_Iallreduce(MPI_IN_PLACE, v, 1, MPI_INT, MPI_MIN, c, &rq);
  lazy_wait(&rq);
}

int lh_optimize_mpi(MPI_Comm comm, const lhModel* m, const lhOptProblem* p, lhOptFn on_eval,
                    void* user, lhOptResult* out, char* err, size_t errlen) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  if (size == 1) return lh_optimize(m, p, on_eval, user, out, err, errlen);
  lhOptResult dummy;
  if (!out) out = &dummy;
  memset(out, 0, sizeof(*out));
  MPI_Comm c;
  int st = LH_OK;
  if (rank == 0) {
    if (!lh_optimize_available())
      st = LH_ERR_ARG, set_err(err, errlen, "optimize: built without NLopt (rank %d)", 0);
    else
      st = lh_opt_check(m, p, err, errlen);
  }
  mpiHeader h, mine;
  opt_header_fill(&h, st == LH_OK ? HDR_GO : HDR_BAD, p && rank == 0 ? p->threads : 0);
  opt_header_fill(&mine, HDR_GO, 0);
  open_comm(comm, &c, &h); /* (as lh_sweep_mpi_cancel: the header matches it) */
  MPI_Request rq;
  if (h.go != HDR_GO) {
    if (rank > 0) {
      set_err(err, errlen,
              h.go == HDR_CANCEL ? "optimize: cancelled by rank %d"
                                 : "optimize: refused by rank %d",
              0);
      st = h.go == HDR_CANCEL ? LH_ERR_STOPPED : LH_ERR_ARG;
    }
    MPI_Comm_free(&c);
    return st;
  }
  int differs = memcmp(h.size, mine.size, sizeof(h.size)) || strcmp(h.version, mine.version);
  int first = differs ? rank : size;
  opt_allreduce_min(&first, c);
  if (first < size) {
    set_err(err, errlen,
            "optimize: rank %d runs another lighthill build than rank 0 (version or struct "
            "sizes differ); every rank must run the same build",
            first);
    MPI_Comm_free(&c);
    return LH_ERR_ARG;
  }
  /* the model and the problem, rank 0's */
  lhModel* mm = NULL;
  bcast_model(c, rank, m, &mm);
  lhOptProblem* pp = malloc(sizeof(lhOptProblem));
  long n0 = 0;
  int ns = 0;
  if (rank == 0 && pp) *pp = *p;
  int ok = mm && pp;
  opt_allreduce_min(&ok, c);
  if (!ok) {
    lh_model_free(mm);
    free(pp);
    set_err(err, errlen, "optimize: out of memory (rank %d)", rank);
    MPI_Comm_free(&c);
    return LH_ERR_NOMEM;
  }
  MPI_Ibcast(pp, (int)sizeof(lhOptProblem), MPI_BYTE, 0, c, &rq);
  lazy_wait(&rq);
  pp->run.user = NULL;
  if (rank > 0 && pp->threads <= 0) pp->threads = 0; /* every core of this rank */
  lh_opt_plan(pp, &n0, &ns);
  optMpiCtx ctx = {rank == 0, pp, on_eval, user, out, 0, NULL, 0, 0, 0};
  lhOptEval* design = calloc((size_t)n0, sizeof(lhOptEval));
  lhOptEval* packed = malloc((size_t)(n0 / size + 1) * sizeof(lhOptEval));
  int* counts = malloc(sizeof(int) * (size_t)size);
  int* displs = malloc(sizeof(int) * (size_t)size);
  double* u0 = malloc(sizeof(double) * LH_OPT_MAXVAR * 64);
  st = design && packed && counts && displs && u0 ? LH_OK : LH_ERR_NOMEM;
  int agree = st;
  opt_allreduce_min(&agree, c);
  if (agree == LH_OK) {
    /* the design, shared point by point */
    st = lh_opt_run_design(mm, pp, rank, size, design, opt_mpi_eval, &ctx, err, errlen);
    agree = st;
    opt_allreduce_min(&agree, c);
  }
  if (agree == LH_OK) {
    const int mine_n = share_count(n0, rank, size);
    for (int j = 0; j < mine_n; j++) packed[j] = design[rank + (long)j * size];
    long off = 0;
    for (int r = 0; r < size; r++) {
      counts[r] = share_count(n0, r, size) * (int)sizeof(lhOptEval);
      displs[r] = (int)off;
      off += counts[r];
    }
    lhOptEval* all = malloc((size_t)n0 * sizeof(lhOptEval) + 1);
    int have = all != NULL;
    opt_allreduce_min(&have, c);
    if (!have) {
      agree = st = LH_ERR_NOMEM;
    } else {
      MPI_Iallgatherv(packed, counts[rank], MPI_BYTE, all, counts, displs, MPI_BYTE, c, &rq);
      lazy_wait(&rq);
      for (int r = 0; r < size; r++)
        for (int j = 0; j < share_count(n0, r, size); j++)
          design[r + (long)j * size] = all[displs[r] / (int)sizeof(lhOptEval) + j];
      if (rank == 0) /* the other ranks' design points, to the caller */
        for (long i = 0; i < n0; i++)
          if (i % size) opt_mpi_seen(&ctx, &design[i], NULL);
    }
    free(all);
  }
  int np = 0;
  if (agree == LH_OK && ns > 0) {
    st = lh_opt_pick_starts(pp, design, u0, &np);
    agree = st;
    opt_allreduce_min(&agree, c);
  }
  int status[64];
  memset(status, 0, sizeof(status));
  if (agree == LH_OK && np > 0) {
    st = lh_opt_run_local(mm, pp, u0, np, rank, size, opt_mpi_eval, &ctx, status, err, errlen);
    if (ctx.nomem) st = LH_ERR_NOMEM;
    agree = st;
    opt_allreduce_min(&agree, c);
    /* the other ranks' local evaluations, to rank 0 (sent even after a failure elsewhere) */
    int nb = (int)(ctx.nkeep * (long)sizeof(lhOptEval));
    MPI_Igather(&nb, 1, MPI_INT, counts, 1, MPI_INT, 0, c, &rq);
    lazy_wait(&rq);
    long total = 0;
    if (rank == 0)
      for (int r = 0; r < size; r++) {
        displs[r] = (int)total;
        total += counts[r];
      }
    lhOptEval* got = rank == 0 ? malloc((size_t)total + 1) : NULL;
    MPI_Igatherv(ctx.keep, nb, MPI_BYTE, got, counts, displs, MPI_BYTE, 0, c, &rq);
    lazy_wait(&rq);
    if (rank == 0 && got)
      for (long k = 0; k < total / (long)sizeof(lhOptEval); k++) opt_mpi_seen(&ctx, &got[k], NULL);
    if (rank == 0 && !got && total) st = LH_ERR_NOMEM;
    free(got);
    MPI_Ireduce(rank == 0 ? MPI_IN_PLACE : status, status, 64, MPI_INT, MPI_SUM, 0, c, &rq);
    lazy_wait(&rq);
  }
  if (rank == 0) {
    memcpy(out->nlopt_status, status, sizeof(status));
    out->starts = np;
    out->found = ctx.have_best && out->best.feasible;
  }
  if (st == LH_OK && agree != LH_OK) {
    st = agree;
    set_err(err, errlen, "optimize: another rank failed (status %d)", agree);
  }
  if (st == LH_ERR_NOMEM) set_err(err, errlen, "optimize: out of memory (rank %d)", rank);
  free(ctx.keep);
  free(design);
  free(packed);
  free(counts);
  free(displs);
  free(u0);
  lh_model_free(mm);
  free(pp);
  MPI_Comm_free(&c);
  return st;
}

/* ---- lh_fit_mpi: every rank runs the same search, each its share of every evaluation's runs --
 *
 * Protocol (every collective nonblocking, waited for without spinning): rank 0 -> all the header
 * (go/cancel/bad, version, struct sizes; open_comm, so that lh_sweep_mpi_cancel releases these
 * ranks too), then the model as its file's text (lh_model_to_json: the fit reaches the model only
 * through that text, lh_model_set_values), the problem and its rows; every rank checks them
 * (lh_fit_check) and all agree; then every rank runs lh_fit_shared, whose gather is an
 * MPI_Iallreduce of the statuses and an MPI_Iallgatherv of the runs' results, and whose on_eval
 * is rank 0's answer, broadcast. */

/* lh_fit_mpi's header: lhFitProblem, lhFitRow, lhExpResult, lhFitResult, lhRunOpts travel */
static void fit_header_fill(mpiHeader* h, int go, int threads) {
  const int64_t size[5] = {(int64_t)sizeof(lhFitProblem), (int64_t)sizeof(lhFitRow),
                           (int64_t)sizeof(lhExpResult), (int64_t)sizeof(lhFitResult),
                           (int64_t)sizeof(lhRunOpts)};
  header_set(h, go, threads, size);
}

typedef struct {
  MPI_Comm c;
  int rank, size;
  int *cnt, *dsp; /* [size] */
  lhFitFn on_eval;
  void* user;
} fitMpiCtx;

static int fit_mpi_gather(void* user, int status, const void* mine, void* all, const long* counts,
                          size_t elem) {
  fitMpiCtx* x = (fitMpiCtx*)user;
  int st = status;
  MPI_Request rq;
  MPI_Iallreduce(MPI_IN_PLACE, &st, 1, MPI_INT, MPI_MIN, x->c, &rq);
  lazy_wait(&rq);
  if (st != LH_OK || !counts) return st;
  /* (counts are at most (LH_FIT_MAXPAR + 1) LH_FIT_MAXROWS tasks, elem a few kB: ints) */
  long off = 0;
  for (int r = 0; r < x->size; r++) {
    x->cnt[r] = (int)counts[r];
    x->dsp[r] = (int)off;
    off += counts[r];
  }
  MPI_Datatype t;
  MPI_Type_contiguous((int)elem, MPI_BYTE, &t);
  MPI_Type_commit(&t);
  MPI_Iallgatherv(mine, x->cnt[x->rank], t, all, x->cnt, x->dsp, t, x->c, &rq);
  lazy_wait(&rq);
  MPI_Type_free(&t);
  return LH_OK;
}

static int fit_mpi_on_eval(void* user, long sims, double chi2) {
  fitMpiCtx* x = (fitMpiCtx*)user;
  int stop = 0;
  if (x->rank == 0 && x->on_eval) stop = x->on_eval(x->user, sims, chi2) != 0;
  MPI_Request rq;
  MPI_Ibcast(&stop, 1, MPI_INT, 0, x->c, &rq);
  lazy_wait(&rq);
  return stop;
}

/* v's MPI_MIN over the ranks, waiting without spinning */
static int fit_agree(int v, MPI_Comm c) {
  opt_allreduce_min(&v, c);
  return v;
}

int lh_fit_mpi(MPI_Comm comm, const lhModel* m, const lhFitProblem* p, lhFitFn on_eval, void* user,
               lhFitResult* out, double* fitted, char* err, size_t errlen) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  if (size == 1) return lh_fit(m, p, on_eval, user, out, fitted, err, errlen);
  lhFitResult dummy;
  if (!out) out = &dummy;
  memset(out, 0, sizeof(*out));
  if (err && errlen) err[0] = 0;
  int st = LH_OK;
  if (rank == 0) {
    if (!lh_fit_available())
      st = LH_ERR_ARG, set_err(err, errlen, "fit: built without cminpack (rank %d)", 0);
    else
      st = lh_fit_check(m, p, err, errlen);
  }
  MPI_Comm c;
  mpiHeader h, mine;
  fit_header_fill(&h, st == LH_OK ? HDR_GO : HDR_BAD, p && rank == 0 ? p->threads : 0);
  fit_header_fill(&mine, HDR_GO, 0);
  open_comm(comm, &c, &h); /* (as lh_sweep_mpi_cancel: the header matches it) */
  if (h.go != HDR_GO) {
    if (rank > 0) {
      set_err(err, errlen,
              h.go == HDR_CANCEL ? "fit: cancelled by rank %d" : "fit: refused by rank %d", 0);
      st = h.go == HDR_CANCEL ? LH_ERR_STOPPED : LH_ERR_ARG;
    }
    MPI_Comm_free(&c);
    return st;
  }
  const int differs = memcmp(h.size, mine.size, sizeof(h.size)) || strcmp(h.version, mine.version);
  const int first = fit_agree(differs ? rank : size, c);
  if (first < size) {
    set_err(err, errlen,
            "fit: rank %d runs another lighthill build than rank 0 (version or struct sizes "
            "differ); every rank must run the same build",
            first);
    MPI_Comm_free(&c);
    return LH_ERR_ARG;
  }
  /* the model, as its file's text */
  MPI_Request rq;
  char* text = rank == 0 ? lh_model_to_json(m) : NULL;
  int64_t len = rank == 0 ? (text ? (int64_t)strlen(text) : -1) : 0;
  MPI_Ibcast(&len, 1, MPI_INT64_T, 0, c, &rq);
  lazy_wait(&rq);
  lhModel* mm = NULL;
  lhFitProblem* pp = malloc(sizeof(lhFitProblem));
  lhFitRow* rows = NULL;
  int* cnt = malloc(sizeof(int) * (size_t)size);
  int* dsp = malloc(sizeof(int) * (size_t)size);
  if (len >= 0 && len < 0x7fffffff && rank > 0) {
    text = malloc((size_t)len + 1);
  }
  st = len >= 0 && len < 0x7fffffff && text && pp && cnt && dsp ? LH_OK : LH_ERR_NOMEM;
  if ((st = fit_agree(st, c)) == LH_OK) {
    MPI_Ibcast(text, (int)len, MPI_BYTE, 0, c, &rq);
    lazy_wait(&rq);
    text[len] = 0;
    if (rank == 0) *pp = *p;
    MPI_Ibcast(pp, (int)sizeof(lhFitProblem), MPI_BYTE, 0, c, &rq);
    lazy_wait(&rq);
    /* (nrow <= LH_FIT_MAXROWS: lh_fit_check on rank 0) */
    rows = malloc(sizeof(lhFitRow) * (size_t)(pp->nrow > 0 ? pp->nrow : 1));
    if (rows && rank == 0) memcpy(rows, p->rows, sizeof(lhFitRow) * (size_t)pp->nrow);
    st = fit_agree(rows ? LH_OK : LH_ERR_NOMEM, c);
  }
  if (st == LH_OK) {
    MPI_Ibcast(rows, (int)(sizeof(lhFitRow) * (size_t)pp->nrow), MPI_BYTE, 0, c, &rq);
    lazy_wait(&rq);
    pp->rows = rows;
    pp->run.user = NULL;
    pp->run.on_sample = NULL;
    pp->run.on_period = NULL;
    /* the other ranks: rank 0's model loaded from its text, which must give that text back */
    if (rank > 0) {
      char why[LH_ERRLEN];
      st = lh_model_load_json(text, (size_t)len, "<rank 0's model>", &mm, why, sizeof(why));
      char* back = st == LH_OK ? lh_model_to_json(mm) : NULL;
      if (st == LH_OK && !back) st = LH_ERR_NOMEM;
      if (st == LH_OK && strcmp(back, text)) st = LH_ERR_MODEL;
      if (st == LH_OK) st = lh_fit_check(mm, pp, why, sizeof(why));
      if (st && st != LH_ERR_NOMEM && err && errlen)
        snprintf(err, errlen, "fit: rank %d: rank 0's model or problem: %s", rank,
                 st == LH_ERR_MODEL && back ? "does not load back to the same file" : why);
      free(back);
    }
    const int agreed = fit_agree(st, c);
    if (agreed != LH_OK && st == LH_OK && rank == 0)
      snprintf(err, errlen, "fit: another rank could not take rank 0's model and problem (%s)",
               lh_status_str(agreed));
    st = agreed;
  }
  if (st == LH_OK) {
    fitMpiCtx x = {c, rank, size, cnt, dsp, rank == 0 ? on_eval : NULL, user};
    const lhFitShare sh = {rank, size, fit_mpi_gather, &x};
    st = lh_fit_shared(rank == 0 ? m : mm, pp, &sh, fit_mpi_on_eval, &x, out, fitted, err, errlen);
  } else if (st == LH_ERR_NOMEM && err && errlen && !err[0]) {
    snprintf(err, errlen, "fit: out of memory (rank %d or another)", rank);
  }
  free(text);
  lh_model_free(mm);
  free(pp);
  free(rows);
  free(cnt);
  free(dsp);
  MPI_Comm_free(&c);
  return st;
}
