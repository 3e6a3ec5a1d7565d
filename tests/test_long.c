/* SPDX-License-Identifier: MIT */
/* Models of any length (docs/api.md, Ownership): a chain of 200 SEA modules (401 bodies, 400
 * joints; the library once refused more than 32 modules) loads from a model file, swims, runs
 * through the batched kernel bitwise as the scalar runs, and through the 3-D path; and no step
 * allocates (malloc, calloc and realloc are counted around lh_step, lh_forward, lh_observe and
 * lh_step_adaptive). */
#include "lighthill/experiments.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"

/* ---- counting the allocations (glibc: the executable's malloc interposes the library's) ---- */
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define COUNT_ALLOCS 1
extern void* __libc_malloc(size_t);
extern void* __libc_calloc(size_t, size_t);
extern void* __libc_realloc(void*, size_t);
extern void __libc_free(void*);
static int counting;
static long nalloc;
void* malloc(size_t n) {
  if (counting) nalloc++;
  return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) {
  if (counting) nalloc++;
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) {
  if (counting) nalloc++;
  return __libc_realloc(p, n);
}
void free(void* p) {
  __libc_free(p);
}
#else
#define COUNT_ALLOCS 0
static int counting;
static long nalloc;
#endif

#define NMOD 200

/* The model file of a chain of NMOD AmphiBot-III-like SEA modules (Table 1's module values; the
 * fin as long as a segment), written to path. */
static int write_chain(const char* path) {
  FILE* f = fopen(path, "w");
  if (!f) return -1;
  fprintf(f,
          "{\"format\": \"lighthill-model\", \"version\": 1, \"name\": \"chain-%d\",\n"
          " \"modules\": {\"count\": %d, \"kind\": \"sea\"},\n"
          " \"segment\": {\"length\": 0.097, \"mass\": 0.218, \"first_moment\": 0.006,\n"
          "   \"inertia\": 3.37e-4, \"height\": 0.057, \"perimeter\": 0.194},\n"
          " \"shaft\": {\"inertia\": 2.2e-3},\n"
          " \"motor\": {\"kp\": 50, \"kd\": 0.25, \"torque_limit\": 0.57},\n"
          " \"spring\": {\"ke\": 1.5},\n"
          " \"fluid\": {\"density\": 1000, \"cm\": 0.5, \"cf\": 0.006, \"cd\": 1.75}}\n",
          NMOD, NMOD);
  return fclose(f);
}

static lhGait gait(double freq, double amp_deg, double waves, double turn) {
  lhGait g = lh_gait_default();
  g.freq = freq, g.amp = amp_deg * M_PI / 180, g.waves = waves, g.turn = turn;
  return g;
}

static void test_no_alloc(const lhModel* m, const char* what) {
  lhData* d = lh_data_new(m);
  CHECK_TRUE(d != NULL, "%s: lh_data_new", what);
  if (!d) return;
  lhObs o;
  double* qdot = malloc(sizeof(double) * (size_t)lh_state_size(m));
  lhAdaptive a = lh_adaptive_default();
  nalloc = 0;
  counting = 1;
  int st = LH_OK;
  for (int k = 0; k < 20 && st == LH_OK; k++) st = lh_step(m, d, 5e-4);
  if (st == LH_OK) st = lh_forward(m, d, d->time, d->q, qdot);
  if (st == LH_OK) st = lh_observe(m, d, &o);
  if (st == LH_OK && !lh_model_is_3d(m)) st = lh_step_adaptive(m, d, &a);
  counting = 0;
  CHECK_TRUE(st == LH_OK, "%s: steps: %s", what, d->msg);
  if (COUNT_ALLOCS)
    CHECK_TRUE(nalloc == 0,
               "%s: %ld allocations in lh_step, lh_forward, lh_observe and "
               "lh_step_adaptive (want none)",
               what, nalloc);
  free(qdot);
  lh_data_free(d);
}

int main(void) {
  char path[] = "/tmp/lh_long_XXXXXX";
  int fd = mkstemp(path);
  CHECK_TRUE(fd >= 0 && close(fd) == 0 && write_chain(path) == 0, "writing %s", path);
  lhModel* m = NULL;
  char err[LH_ERRLEN] = "";
  int st = lh_model_load_file(path, &m, err, sizeof(err));
  unlink(path);
  CHECK_TRUE(st == LH_OK && m, "a %d-module chain loads: %s", NMOD, err);
  if (!m) return check_summary("test_long");
  CHECK_TRUE(m->nmod == NMOD && m->njnt == 2 * NMOD && m->nbody == 2 * NMOD + 1 &&
                 m->nmotor == NMOD && lh_state_size(m) == 6 + 4 * NMOD + 6 * NMOD,
             "layout: %d modules, %d joints, %d bodies", m->nmod, m->njnt, m->nbody);
  CHECK_NEAR(m->total_length, (NMOD + 1) * 0.097, 1e-9, 0, "straight length (shafts: none)");
  { /* its own model file loads back bitwise */
    char* js = lh_model_to_json(m);
    lhModel* back = NULL;
    CHECK_TRUE(js && lh_model_load_json(js, strlen(js), "back", &back, err, sizeof(err)) == LH_OK &&
                   lh_model_equal(m, back),
               "round trip: %s", err);
    lh_model_free(back);
    lh_free(js);
  }

  /* a short swim: two periods, a sensible speed (11 waves: AmphiBot III's wavelength, 2 L / 1) */
  lhData* d = lh_data_new(m);
  CHECK_TRUE(d != NULL, "lh_data_new");
  lhRunOpts o = lh_run_opts_default();
  o.duration = 2.5;
  lhGait g = gait(1, 25, 11, 0);
  lhResult res;
  st = lh_run(m, d, &g, &o, &res);
  CHECK_TRUE(st == LH_OK, "swim: %s", d->msg);
  CHECK_TRUE(res.periods >= 2 && isfinite(res.speed) && res.speed > 0.05 && res.speed < 1,
             "swims at %g m/s (%d periods, x = %g m)", res.speed, res.periods, res.x);

  /* the batched kernel: every lane bitwise its scalar run */
  CHECK_TRUE(lh_batch_supported(m, &o), "the chain is batched");
  lhGait gs[LH_BATCH_WIDTH] = {gait(1, 25, 0.5, 0), gait(1.5, 20, 0.75, 0.1), gait(0.8, 30, 1, 0),
                               gait(1.2, 15, 0.6, -0.2)};
  lhBatch* B = lh_batch_new();
  lhExpResult rb[LH_BATCH_WIDTH], rs;
  o.duration = 1.5;
  st = B ? lh_run_batch(m, B, gs, LH_BATCH_WIDTH, &o, rb) : LH_ERR_NOMEM;
  CHECK_TRUE(st == LH_OK, "lh_run_batch: %d", st);
  for (int w = 0; st == LH_OK && w < LH_BATCH_WIDTH; w++) {
    lh_run_experiment(m, d, &gs[w], &o, NULL, NULL, &rs);
    CHECK_TRUE(!memcmp(&rb[w].res, &rs.res, sizeof(rs.res)) &&
                   !memcmp(&rb[w].last, &rs.last, sizeof(rs.last)),
               "lane %d bitwise the scalar run (speed %.17g vs %.17g)", w, rb[w].res.speed,
               rs.res.speed);
  }
  lh_batch_free(B);

  /* the 3-D path: the planar chain forced through it swims the planar swim */
  lhModel* m3 = lh_model_copy(m);
  CHECK_TRUE(m3 != NULL, "lh_model_copy");
  m3->force3d = 1;
  CHECK_TRUE(lh_model_finalize(m3, err, sizeof(err)) == LH_OK && lh_model_is_3d(m3),
             "forced 3-D: %s", err);
  lhData* d3 = lh_data_new(m3);
  lhResult r2, r3;
  o.duration = 1.2;
  st = lh_run(m, d, &g, &o, &r2);
  int st3 = d3 ? lh_run(m3, d3, &g, &o, &r3) : LH_ERR_NOMEM;
  CHECK_TRUE(st == LH_OK && st3 == LH_OK, "planar and 3-D runs: %s", d3 ? d3->msg : "no data");
  if (st == LH_OK && st3 == LH_OK)
    CHECK_TRUE(fabs(r3.x - r2.x) < 1e-9 && fabs(r3.y - r2.y) < 1e-9 &&
                   fabs(r3.speed - r2.speed) < 1e-9,
               "3-D path = planar: x %.12g vs %.12g, speed %.12g vs %.12g", r3.x, r2.x, r3.speed,
               r2.speed);

  /* data made for a smaller model is refused, not overrun */
  {
    lhModel* small = lh_model_amphibot3();
    lhData* ds = small ? lh_data_new(small) : NULL;
    CHECK_TRUE(ds && lh_data_reset(m, ds, NULL) == LH_ERR_ARG && strstr(ds->msg, "smaller model") &&
                   lh_step(m, ds, 5e-4) == LH_ERR_ARG && !lh_data_fits(m, ds) &&
                   lh_data_fits(small, d) && lh_data_copy(d, ds) == LH_ERR_ARG,
               "a small model's data refused for the chain: %s", ds ? ds->msg : "");
    lh_data_free(ds);
    lh_model_free(small);
  }

  /* no step allocates: planar, 3-D, the chain and AmphiBot III */
  test_no_alloc(m, "200-module chain");
  test_no_alloc(m3, "200-module chain, 3-D path");
  lhModel* a3 = lh_model_amphibot3();
  test_no_alloc(a3, "AmphiBot III");
  lh_model_free(a3);
  printf("allocation counting %s\n", COUNT_ALLOCS ? "on" : "off (sanitizer build)");

  lh_data_free(d3);
  lh_data_free(d);
  lh_model_free(m3);
  lh_model_free(m);
  return check_summary("test_long");
}
