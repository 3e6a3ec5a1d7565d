/* SPDX-License-Identifier: MIT */
/* The tests' handles on library-allocated models and data (docs/api.md, Ownership): each helper
 * replaces what *m or *d held (freed) by a new one. Data made by tm_data_big() serves any model of
 * up to 32 SEA modules (65 bodies), so that one lhData can follow a test through its models. */
#ifndef LH_MODEL_UTIL_H
#define LH_MODEL_UTIL_H
#include "lighthill/experiments.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Sizes of the tests' fixed buffers: models of at most 32 SEA modules (what tm_data_big serves). */
#define TM_MAXMOD 32
#define TM_MAXJNT (2 * TM_MAXMOD)
#define TM_MAXBODY (TM_MAXJNT + 1)
#define TM_MAXSTATE (13 + 2 * TM_MAXJNT + 6 * TM_MAXMOD)

static inline void tm_amphibot3(lhModel** m) {
  lh_model_free(*m);
  *m = lh_model_amphibot3();
  if (!*m) {
    fprintf(stderr, "out of memory\n");
    exit(1);
  }
}
static inline int tm_amphibot_like(lhModel** m, int nmod, char* err, size_t errlen) {
  lh_model_free(*m);
  *m = NULL;
  return lh_model_amphibot_like(nmod, m, err, errlen);
}
static inline int tm_layout(lhModel** m, int nmod, const int* kinds, char* err, size_t errlen) {
  lh_model_free(*m);
  *m = NULL;
  return lh_model_new(nmod, kinds, m, err, errlen);
}
/* The test chain of the 3-D path's tests, not finalized: nmod stiff motor modules of equal
 * elliptic segments (0.1 m, 0.2 kg, first moment 0.01 kg m, section 6 x 4 cm, perimeter 0.16 m),
 * joints 0.1 m apart with kp 5 N m/rad and kd 0.05 N m s/rad; pitch = 1: every second joint a
 * pitch joint (y), the others yaw (z); fluid C_m 1, C_f 0.01, C_d 1.5 and the terms hydro. */
static inline void tm_elliptic_chain(lhModel** m, int nmod, int pitch, int hydro) {
  int kinds[TM_MAXMOD];
  for (int i = 0; i < nmod; i++) kinds[i] = LH_MODULE_MOTOR;
  char err[LH_ERRLEN];
  if (nmod > TM_MAXMOD || tm_layout(m, nmod, kinds, err, sizeof(err))) {
    fprintf(stderr, "tm_elliptic_chain(%d modules): %s\n", nmod,
            nmod > TM_MAXMOD ? "too many for the test" : err);
    exit(1);
  }
  lhModel* mm = *m;
  for (int j = 0; j <= mm->njnt; j++) {
    mm->body_length[j] = 0.1;
    mm->body_mass[j] = 0.2;
    mm->body_ms[j] = 0.2 * 0.05;
    mm->body_inertia[j] = 0.2 * 0.01 / 3;
    mm->body_height[j] = 0.04;
    mm->body_width[j] = 0.06;
    mm->body_perimeter[j] = 0.16;
    if (j >= 1) {
      mm->jnt_offset[j] = 0.1;
      mm->jnt_kp[j] = 5;
      mm->jnt_kd[j] = 0.05;
      if (pitch && j % 2 == 0) mm->jnt_axis[j][1] = 1, mm->jnt_axis[j][2] = 0;
    }
  }
  mm->cm = 1;
  mm->cf = 0.01;
  mm->cd = 1.5;
  mm->hydro = hydro;
}
static inline int tm_load_json(lhModel** m, const char* text, size_t len, const char* filename,
                               char* err, size_t errlen) {
  lh_model_free(*m);
  *m = NULL;
  return lh_model_load_json(text, len, filename, m, err, errlen);
}
static inline int tm_load_file(lhModel** m, const char* path, char* err, size_t errlen) {
  lh_model_free(*m);
  *m = NULL;
  return lh_model_load_file(path, m, err, errlen);
}
static inline void tm_copy(lhModel** dst, const lhModel* src) {
  lh_model_free(*dst);
  *dst = lh_model_copy(src);
  if (!*dst) {
    fprintf(stderr, "out of memory\n");
    exit(1);
  }
}
/* Data for any model of at most 32 SEA modules. */
static inline lhData* tm_data_big(void) {
  lhModel* big = NULL;
  lh_model_amphibot_like(32, &big, NULL, 0);
  lhData* d = big ? lh_data_new(big) : NULL;
  lh_model_free(big);
  if (!d) {
    fprintf(stderr, "out of memory\n");
    exit(1);
  }
  return d;
}
/* d as a work space of zeros: every value and array entry 0, d's allocation kept (its public
 * arrays start at d->q, lh_data_new's layout; the scratch after them is zeroed too). */
static inline void tm_data_zero(lhData* d) {
  memset(d->q, 0, (size_t)((char*)d + d->nbytes - (char*)d->q));
  d->time = 0;
  d->nq = 0;
  memset(&d->gait, 0, sizeof(d->gait));
  d->ctrl_mode = 0;
  memset(d->F_caudal, 0, sizeof(d->F_caudal));
  d->saturated = 0;
  d->law_waves = 0;
  d->law_m = 0;
  memset(d->msg, 0, sizeof(d->msg));
}
/* An lhLateral with its arrays in b (models of at most 32 SEA modules). */
typedef struct {
  double a[5][TM_MAXBODY + 1];
} tmLatBuf;
static inline void tm_lateral_init(lhLateral* l, tmLatBuf* b) {
  memset(l, 0, sizeof(*l));
  l->cap = TM_MAXBODY + 1;
  l->arc = b->a[0], l->lat_max = b->a[1], l->lat_half_range = b->a[2];
  l->vert_max = b->a[3], l->vert_half_range = b->a[4];
}
/* *dst = a snapshot of src (allocated like src). */
static inline void tm_dcopy(lhData** dst, const lhData* src) {
  if (!*dst || lh_data_copy(src, *dst)) {
    lh_data_free(*dst);
    *dst = tm_data_big();
    if (lh_data_copy(src, *dst)) {
      fprintf(stderr, "tm_dcopy: data of another size\n");
      exit(1);
    }
  }
}
#endif
