/* SPDX-License-Identifier: MIT */
/* lhData: one allocation, the struct, its public arrays and the pipeline's scratch (lhWork), sized
 * to a model (docs/api.md, Ownership), so that no step allocates. */
#include "internal.h"
#include "dynamics/simd.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* The public arrays of lhData, then lhWork's, with their counts (B: nbody_cap, M1: nmotor_cap + 1,
 * Q: nq_cap, M6: 6 nmotor_cap, B1: nbody_cap + 1), each on a 64-byte
 * boundary. lh_data_reset clears the public ones (they come first: one region). */
/* clang-format off */
#define LH_DATA_ARRAYS(X) \
  X(d->q, Q) X(d->ctrl, M1) X(d->rd, M1) X(d->tau, B) \
  X(d->cs, B) X(d->pose, B) X(d->eta, B) X(d->zeta, B) \
  X(d->beta, B) X(d->F_res_ax, B) X(d->F_res_lat, B) X(d->Mstar, B) \
  X(d->beta_star, B) X(d->H, B) X(d->eta_dot, B) X(d->rddot, B) \
  X(d->rd_dot, M1) X(d->rd_ddot, M1) X(d->law_cs, M1) X(d->pos3, B) \
  X(d->rot3, B)
/* clang-format on */
/* clang-format off */
#define LH_WORK_ARRAYS(X) \
  X(w->sn, B) X(w->cn, B) X(w->Ps, B) X(w->bs, B) \
  X(w->fw, B) X(w->acc_imp, B) X(w->acc_tau, B) \
  X(w->R3, B) X(w->Fg3, B) X(w->s3_k[0], Q) X(w->s3_k[1], Q) \
  X(w->s3_k[2], Q) X(w->s3_k[3], Q) X(w->s3_qs, Q) X(w->s3_qn, Q) \
  X(w->cur_eta, B) X(w->cur_a, B) X(w->sf_Mt, B) X(w->sf_phi, B) X(w->sf_G, B) \
  X(w->cpg_buf, M6) X(w->cpg_nb, M6) X(w->fwd_imp, B) X(w->rk_k[0], Q) X(w->rk_k[1], Q) \
  X(w->rk_k[2], Q) X(w->rk_k[3], Q) X(w->rk_tmp, Q) X(w->dp_y0, Q) \
  X(w->dp_y1, Q) X(w->dp_k[0], Q) X(w->dp_k[1], Q) X(w->dp_k[2], Q) \
  X(w->dp_k[3], Q) X(w->dp_k[4], Q) X(w->dp_k[5], Q) X(w->dp_k[6], Q) \
  X(w->dp_ys, Q) X(w->ih_ys, Q) X(w->ih_f1, Q) X(w->obs_qdot, Q) \
  X(w->obs_rot, B) X(w->mid_pos, B) X(w->mid_rot, B) X(w->run_qdot, Q) \
  X(w->ml_pose, B) X(w->ml_rot, B) X(w->lx, B1) X(w->ly, B1) \
  X(w->lz, B1) X(w->la, B1) X(w->lmax, B1) X(w->llo, B1) \
  X(w->lhi, B1) X(w->vmax, B1) X(w->vlo, B1) X(w->vhi, B1)
/* clang-format on */

static size_t pad64(size_t n) {
  return (n + 63) & ~(size_t)63;
}
static size_t head_bytes(void) {
  return pad64(sizeof(lhData)) + pad64(sizeof(lhWork));
}

/* Point d's arrays (and d->work's) into base, the bytes after the struct and lhWork, for d's
 * capacities; *pub gets the bytes of the public arrays. Returns the bytes of them all; base NULL:
 * only the sizes. */
static size_t data_bind(lhData* d, lhWork* w, char* base, size_t* pub) {
  const size_t B = (size_t)d->nbody_cap, M1 = (size_t)d->nmotor_cap + 1, Q = (size_t)d->nq_cap;
  const size_t M6 = 6 * (size_t)d->nmotor_cap, B1 = B + 1;
  size_t at = 0;
#define LH_BIND(f, n)                                                                              \
  if (base) f = (void*)(base + at);                                                                \
  at += pad64(n * sizeof(*f));
  LH_DATA_ARRAYS(LH_BIND)
  if (pub) *pub = at;
  if (w) {
    LH_WORK_ARRAYS(LH_BIND)
  }
#undef LH_BIND
  return at;
}

/* lhWork's sizes without an lhWork at hand */
static size_t data_sizes(lhData* d, size_t* pub) {
  lhWork w;
  memset(&w, 0, sizeof(w));
  return data_bind(d, &w, NULL, pub);
}

static void data_rebind(lhData* d) {
  d->work = (lhWork*)((char*)d + pad64(sizeof(lhData)));
  data_bind(d, d->work, (char*)d + head_bytes(), NULL);
}

lhData* lh_data_new(const lhModel* m) {
  if (!m || !m->finalized || m->nbody < 1 || m->nmotor < 0) return NULL;
  lhData probe;
  memset(&probe, 0, sizeof(probe));
  probe.nbody_cap = m->nbody;
  probe.nmotor_cap = m->nmotor;
  probe.nq_cap = 13 + 2 * m->njnt + 6 * m->nmotor; /* the 3-D state: the longest of m */
  const size_t bytes = head_bytes() + data_sizes(&probe, NULL);
  lhData* d = calloc(1, bytes);
  if (!d) return NULL;
  d->nbody_cap = probe.nbody_cap;
  d->nmotor_cap = probe.nmotor_cap;
  d->nq_cap = probe.nq_cap;
  d->nbytes = bytes;
  data_rebind(d);
  if (lh_data_reset(m, d, NULL)) {
    free(d);
    return NULL;
  }
  return d;
}

void lh_data_free(lhData* d) {
  free(d);
}

int lh_data_copy(const lhData* src, lhData* dst) {
  if (!src || !dst || src->nbody_cap != dst->nbody_cap || src->nmotor_cap != dst->nmotor_cap ||
      src->nq_cap != dst->nq_cap || src->nbytes != dst->nbytes || !src->work || !dst->work)
    return LH_ERR_ARG;
  if (src == dst) return LH_OK;
  memcpy(dst, src, src->nbytes);
  data_rebind(dst);
  return LH_OK;
}

int lh_data_fits(const lhModel* m, const lhData* d) {
  return m && d && lh_fits(m, d);
}

/* lh_data_reset's clearing: every value 0 (the public arrays included: entries a model never
 * writes stay 0), the capacities and the arrays kept. */
void lh_data_clear(lhData* d) {
  const int nb = d->nbody_cap, nm = d->nmotor_cap, nq = d->nq_cap;
  const size_t bytes = d->nbytes;
  memset(d, 0, sizeof(*d));
  d->nbody_cap = nb;
  d->nmotor_cap = nm;
  d->nq_cap = nq;
  d->nbytes = bytes;
  data_rebind(d);
  size_t pub = 0;
  data_sizes(d, &pub);
  memset((char*)d + head_bytes(), 0, pub);
}
