/* SPDX-License-Identifier: MIT */
/* lh_optimize_mpi and lh_fit_mpi: the searches over the ranks of a communicator (liblighthill_mpi,
 * on top of the public API of liblighthill; the header and the waits of mpi_common.h). */
#include "lighthill/io.h"
#include "lighthill/mpi.h"
#include "parallel/mpi_common.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- lh_optimize_mpi: the design points and the local runs shared by the ranks ---------------
 *
 * Protocol (every collective nonblocking, waited for without spinning, as lh_sweep_mpi's): rank 0
 * -> all the header (go/cancel/bad, version, struct sizes; lh_mpi_open_comm, so that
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
  lh_mpi_header_set(h, go, threads, size);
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
  lh_mpi_lazy_wait(&rq);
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
      st = LH_ERR_ARG, lh_mpi_set_err(err, errlen, "optimize: built without NLopt (rank %d)", 0);
    else
      st = lh_opt_check(m, p, err, errlen);
  }
  mpiHeader h, mine;
  opt_header_fill(&h, st == LH_OK ? HDR_GO : HDR_BAD, p && rank == 0 ? p->threads : 0);
  opt_header_fill(&mine, HDR_GO, 0);
  lh_mpi_open_comm(comm, &c, &h); /* (as lh_sweep_mpi_cancel: the header matches it) */
  MPI_Request rq;
  if (h.go != HDR_GO) {
    if (rank > 0) {
      lh_mpi_set_err(err, errlen,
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
    lh_mpi_set_err(err, errlen,
                   "optimize: rank %d runs another lighthill build than rank 0 (version or struct "
                   "sizes differ); every rank must run the same build",
                   first);
    MPI_Comm_free(&c);
    return LH_ERR_ARG;
  }
  /* the model and the problem, rank 0's */
  lhModel* mm = NULL;
  lh_mpi_bcast_model(c, rank, m, &mm);
  lhOptProblem* pp = malloc(sizeof(lhOptProblem));
  long n0 = 0;
  int ns = 0;
  if (rank == 0 && pp) *pp = *p;
  int ok = mm && pp;
  opt_allreduce_min(&ok, c);
  if (!ok) {
    lh_model_free(mm);
    free(pp);
    lh_mpi_set_err(err, errlen, "optimize: out of memory (rank %d)", rank);
    MPI_Comm_free(&c);
    return LH_ERR_NOMEM;
  }
  MPI_Ibcast(pp, (int)sizeof(lhOptProblem), MPI_BYTE, 0, c, &rq);
  lh_mpi_lazy_wait(&rq);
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
      lh_mpi_lazy_wait(&rq);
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
    lh_mpi_lazy_wait(&rq);
    long total = 0;
    if (rank == 0)
      for (int r = 0; r < size; r++) {
        displs[r] = (int)total;
        total += counts[r];
      }
    lhOptEval* got = rank == 0 ? malloc((size_t)total + 1) : NULL;
    MPI_Igatherv(ctx.keep, nb, MPI_BYTE, got, counts, displs, MPI_BYTE, 0, c, &rq);
    lh_mpi_lazy_wait(&rq);
    if (rank == 0 && got)
      for (long k = 0; k < total / (long)sizeof(lhOptEval); k++) opt_mpi_seen(&ctx, &got[k], NULL);
    if (rank == 0 && !got && total) st = LH_ERR_NOMEM;
    free(got);
    MPI_Ireduce(rank == 0 ? MPI_IN_PLACE : status, status, 64, MPI_INT, MPI_SUM, 0, c, &rq);
    lh_mpi_lazy_wait(&rq);
  }
  if (rank == 0) {
    memcpy(out->nlopt_status, status, sizeof(status));
    out->starts = np;
    out->found = ctx.have_best && out->best.feasible;
  }
  if (st == LH_OK && agree != LH_OK) {
    st = agree;
    lh_mpi_set_err(err, errlen, "optimize: another rank failed (status %d)", agree);
  }
  if (st == LH_ERR_NOMEM) lh_mpi_set_err(err, errlen, "optimize: out of memory (rank %d)", rank);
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
 * (go/cancel/bad, version, struct sizes; lh_mpi_open_comm, so that lh_sweep_mpi_cancel releases
 * these ranks too), then the model as its file's text (lh_model_to_json: the fit reaches the model
 * only through that text, lh_model_set_values), the problem and its rows; every rank checks them
 * (lh_fit_check) and all agree; then every rank runs lh_fit_shared, whose gather is an
 * MPI_Iallreduce of the statuses and an MPI_Iallgatherv of the runs' results, and whose on_eval
 * is rank 0's answer, broadcast. */

/* lh_fit_mpi's header: lhFitProblem, lhFitRow, lhExpResult, lhFitResult, lhRunOpts travel */
static void fit_header_fill(mpiHeader* h, int go, int threads) {
  const int64_t size[5] = {(int64_t)sizeof(lhFitProblem), (int64_t)sizeof(lhFitRow),
                           (int64_t)sizeof(lhExpResult), (int64_t)sizeof(lhFitResult),
                           (int64_t)sizeof(lhRunOpts)};
  lh_mpi_header_set(h, go, threads, size);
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
  lh_mpi_lazy_wait(&rq);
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
  lh_mpi_lazy_wait(&rq);
  MPI_Type_free(&t);
  return LH_OK;
}

static int fit_mpi_on_eval(void* user, long sims, double chi2) {
  fitMpiCtx* x = (fitMpiCtx*)user;
  int stop = 0;
  if (x->rank == 0 && x->on_eval) stop = x->on_eval(x->user, sims, chi2) != 0;
  MPI_Request rq;
  MPI_Ibcast(&stop, 1, MPI_INT, 0, x->c, &rq);
  lh_mpi_lazy_wait(&rq);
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
      st = LH_ERR_ARG, lh_mpi_set_err(err, errlen, "fit: built without cminpack (rank %d)", 0);
    else
      st = lh_fit_check(m, p, err, errlen);
  }
  MPI_Comm c;
  mpiHeader h, mine;
  fit_header_fill(&h, st == LH_OK ? HDR_GO : HDR_BAD, p && rank == 0 ? p->threads : 0);
  fit_header_fill(&mine, HDR_GO, 0);
  lh_mpi_open_comm(comm, &c, &h); /* (as lh_sweep_mpi_cancel: the header matches it) */
  if (h.go != HDR_GO) {
    if (rank > 0) {
      lh_mpi_set_err(err, errlen,
                     h.go == HDR_CANCEL ? "fit: cancelled by rank %d" : "fit: refused by rank %d",
                     0);
      st = h.go == HDR_CANCEL ? LH_ERR_STOPPED : LH_ERR_ARG;
    }
    MPI_Comm_free(&c);
    return st;
  }
  const int differs = memcmp(h.size, mine.size, sizeof(h.size)) || strcmp(h.version, mine.version);
  const int first = fit_agree(differs ? rank : size, c);
  if (first < size) {
    lh_mpi_set_err(err, errlen,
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
  lh_mpi_lazy_wait(&rq);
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
    lh_mpi_lazy_wait(&rq);
    text[len] = 0;
    if (rank == 0) *pp = *p;
    MPI_Ibcast(pp, (int)sizeof(lhFitProblem), MPI_BYTE, 0, c, &rq);
    lh_mpi_lazy_wait(&rq);
    /* (nrow <= LH_FIT_MAXROWS: lh_fit_check on rank 0) */
    rows = malloc(sizeof(lhFitRow) * (size_t)(pp->nrow > 0 ? pp->nrow : 1));
    if (rows && rank == 0) memcpy(rows, p->rows, sizeof(lhFitRow) * (size_t)pp->nrow);
    st = fit_agree(rows ? LH_OK : LH_ERR_NOMEM, c);
  }
  if (st == LH_OK) {
    MPI_Ibcast(rows, (int)(sizeof(lhFitRow) * (size_t)pp->nrow), MPI_BYTE, 0, c, &rq);
    lh_mpi_lazy_wait(&rq);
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
