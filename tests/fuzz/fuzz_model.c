/* SPDX-License-Identifier: MIT */
/* libFuzzer target for model files: load arbitrary bytes; a load that fails must say why (a
 * message naming the file) and return LH_ERR_PARSE or LH_ERR_MODEL; a load that succeeds must
 * round-trip bitwise through lh_model_to_json and through lh_model_set_values, and a few steps of
 * the simulation must not crash (they may diverge: that is a status, not a crash). Built by
 * scripts/fuzz.sh with -fsanitize=fuzzer,address,undefined, and by the normal build with
 * fuzz_main.c as a corpus replay test. */
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "../model_util.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

static void die(const char* what, const char* detail) {
  fprintf(stderr, "fuzz_model: %s\n%s\n", what, detail ? detail : "");
  abort();
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static lhModel *m, *back;
  char err[LH_ERRLEN];
  memset(err, 0x55, sizeof(err)); /* not NUL-terminated unless the loader writes a message */
  err[sizeof(err) - 1] = 0;
  int st = tm_load_json(&m, (const char*)data, size, "fuzz.json", err, sizeof(err));
  if (st != LH_OK) {
    if (st != LH_ERR_PARSE && st != LH_ERR_MODEL) die("unexpected status", lh_status_str(st));
    if (strncmp(err, "fuzz.json", 9)) die("message does not name the file", err);
    if (m) die("a failed load left a model", err);
    return 0;
  }
  if (!m->finalized) die("loaded model is not finalized", NULL);
  char* s = lh_model_to_json(m);
  if (!s) die("lh_model_to_json failed", NULL);
  st = tm_load_json(&back, s, strlen(s), "round-trip.json", err, sizeof(err));
  if (st != LH_OK) die("the writer's output does not load", err);
  if (!lh_model_equal(m, back)) die("round trip is not bitwise identical", s);
  /* an edit that sets nothing, or a value to itself, compiles the spec again to the same model
   * (the default rules of lh_model_set_values are the loader's; docs/api.md) */
  const char* key = "segment.length[0]";
  double v;
  if (lh_model_get_value(m, key, &v, err, sizeof(err)) != LH_OK) die("get_value", err);
  if (lh_model_set_values(m, 0, NULL, NULL, back, err, sizeof(err)) != LH_OK ||
      !lh_model_equal(m, back))
    die("an empty lh_model_set_values changed the model", s);
  if (lh_model_set_values(m, 1, &key, &v, back, err, sizeof(err)) != LH_OK ||
      !lh_model_equal(m, back))
    die("lh_model_set_values of a value to itself changed the model", s);
  free(s);
  /* a few steps: divergence or a singular inertia are statuses, not crashes */
  lhData* d = lh_data_new(m); /* (sized to the model: any length) */
  if (!d) die("lh_data_new failed", NULL);
  if (lh_data_reset(m, d, &m->gait) == LH_OK) {
    for (int i = 0; i < 4; i++)
      if (lh_step(m, d, 5e-4) != LH_OK) break;
    lhObs o;
    (void)lh_observe(m, d, &o);
  }
  lh_data_free(d);
  return 0;
}
