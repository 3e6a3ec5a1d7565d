/* SPDX-License-Identifier: MIT */
/* lighthill accel's input parser (see accel_input.h). */
#include "accel_input.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lighthill/io.h"

static int bad(char* err, size_t n, const char* fmt, ...) {
  if (err && n) {
    char msg[LH_ERRLEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof(msg), fmt, ap);
    va_end(ap);
    snprintf(err, n, "stdin: %s", msg);
  }
  return -1;
}

/* Fill out[len] from a JSON array of numbers; the message names the key. */
static int get_array(const cJSON* obj, const char* key, int len, double* out, char* err, size_t n) {
  const cJSON* a = cJSON_GetObjectItemCaseSensitive(obj, key);
  if (!a) return bad(err, n, "missing key \"%s\" (an array of %d numbers)", key, len);
  if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != len)
    return bad(err, n, "\"%s\" must be an array of %d numbers", key, len);
  int i = 0;
  const cJSON* e;
  cJSON_ArrayForEach(e, a) {
    if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble))
      return bad(err, n, "\"%s\"[%d] is not a finite number", key, i);
    out[i++] = e->valuedouble;
  }
  return 0;
}

/* An array of len entries, each a finite number (given[i] = 1) or null (given[i] = 0); absent:
 * all null. */
static int get_array_or_null(const cJSON* obj, const char* key, int len, double* out, int* given,
                             char* err, size_t n) {
  for (int i = 0; i < len; i++) given[i] = 0, out[i] = 0;
  const cJSON* a = cJSON_GetObjectItemCaseSensitive(obj, key);
  if (!a) return 0;
  if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != len)
    return bad(err, n, "\"%s\" must be an array of %d entries (numbers, or null)", key, len);
  int i = 0;
  const cJSON* e;
  cJSON_ArrayForEach(e, a) {
    if (cJSON_IsNull(e)) {
      i++;
      continue;
    }
    if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble))
      return bad(err, n, "\"%s\"[%d] is neither a finite number nor null", key, i);
    given[i] = 1;
    out[i++] = e->valuedouble;
  }
  return 0;
}

void accel_input_free(accelInput* in) {
  free(in->mem);
  in->mem = NULL;
}

int accel_parse(const char* text, size_t len, int njnt, int hydro_default, accelInput* in,
                char* err, size_t errlen) {
  return accel_parse3(text, len, njnt, hydro_default, 0, in, err, errlen);
}

int accel_parse3(const char* text, size_t len, int njnt, int hydro_default, int dim3,
                 accelInput* in, char* err, size_t errlen) {
  memset(in, 0, sizeof(*in));
  in->quat0[0] = 1;
  in->hydro = hydro_default;
  if (err && errlen) err[0] = 0;
  if (njnt < 1) return bad(err, errlen, "bad joint count %d", njnt);
  {
    const size_t n = (size_t)njnt;
    char* p = calloc(1, 4 * n * sizeof(double) + 2 * n * sizeof(int));
    if (!p) return bad(err, errlen, "out of memory (%d joints)", njnt);
    in->mem = p;
    in->r = (double*)p, in->rdot = in->r + n, in->tau = in->rdot + n, in->rddot = in->tau + n;
    in->imposed = (int*)(in->rddot + n), in->tau_given = in->imposed + n;
  }
  if (len > ACCEL_MAXBYTES)
    return bad(err, errlen, "%zu bytes is larger than the limit of %zu bytes (64 MiB)", len,
               ACCEL_MAXBYTES);
  char jerr[LH_ERRLEN];
  if (lh_json_check(text, len, jerr, sizeof(jerr)) != LH_OK) {
    if (err && errlen) snprintf(err, errlen, "stdin:%s", jerr); /* "stdin:LINE: column C: ..." */
    return -1;
  }
  cJSON* root = cJSON_ParseWithLength(text, len);
  int rc = -1;
  if (!root || !cJSON_IsObject(root)) {
    bad(err, errlen, "not a JSON object");
    goto done;
  }
  const cJSON* it;
  cJSON_ArrayForEach(it, root) {
    const char* k = it->string;
    if (strcmp(k, "r") && strcmp(k, "rdot") && strcmp(k, "eta0") && strcmp(k, "tau") &&
        strcmp(k, "rddot") && strcmp(k, "hydro") && strcmp(k, "quat0")) {
      bad(err, errlen, "unknown key \"%.100s\" (allowed: r, rdot, eta0, tau, rddot, hydro, quat0)",
          k);
      goto done;
    }
  }
  if (get_array(root, "r", njnt, in->r, err, errlen) ||
      get_array(root, "rdot", njnt, in->rdot, err, errlen) ||
      get_array(root, "eta0", 6, in->eta0, err, errlen))
    goto done;
  const int has_tau = cJSON_GetObjectItemCaseSensitive(root, "tau") != NULL;
  const int has_rddot = cJSON_GetObjectItemCaseSensitive(root, "rddot") != NULL;
  if (!has_tau && !has_rddot) {
    bad(err, errlen,
        "missing key \"tau\" (an array of %d numbers; or \"rddot\", with null where the "
        "torque is given)",
        njnt);
    goto done;
  }
  if (!has_rddot) { /* forward dynamics: every torque a number */
    if (get_array(root, "tau", njnt, in->tau, err, errlen)) goto done;
  } else {
    int* tg = in->tau_given;
    if (get_array_or_null(root, "tau", njnt, in->tau, tg, err, errlen) ||
        get_array_or_null(root, "rddot", njnt, in->rddot, in->imposed, err, errlen))
      goto done;
    for (int j = 0; j < njnt; j++)
      if (tg[j] == in->imposed[j]) {
        bad(err, errlen,
            "joint %d (\"tau\"[%d], \"rddot\"[%d]): give exactly one of its torque and its "
            "acceleration (the other null)",
            j + 1, j, j);
        goto done;
      }
  }
  if (!dim3 && (in->eta0[2] != 0 || in->eta0[3] != 0 || in->eta0[4] != 0)) {
    bad(err, errlen, "\"eta0\"[2..4] (V_z, W_x, W_y) must be 0: the model swims in a plane");
    goto done;
  }
  if (cJSON_GetObjectItemCaseSensitive(root, "quat0")) {
    if (!dim3) {
      bad(err, errlen, "\"quat0\" is for 3-D models (docs/3d.md): this one swims in a plane");
      goto done;
    }
    if (get_array(root, "quat0", 4, in->quat0, err, errlen)) goto done;
    double nq = 0;
    for (int k = 0; k < 4; k++) nq += in->quat0[k] * in->quat0[k];
    if (!(fabs(sqrt(nq) - 1) <= 1e-6)) {
      bad(err, errlen, "\"quat0\" must be a unit quaternion [w, x, y, z] (its norm is %g)",
          sqrt(nq));
      goto done;
    }
  }
  const cJSON* hy = cJSON_GetObjectItemCaseSensitive(root, "hydro");
  if (hy) {
    in->hydro_given = 1;
    if (!cJSON_IsObject(hy)) {
      bad(err, errlen, "\"hydro\" must be an object of booleans");
      goto done;
    }
    static const struct {
      const char* key;
      int flag;
    } fl[3] = {{"reactive", LH_HYDRO_REACTIVE},
               {"caudal", LH_HYDRO_CAUDAL},
               {"resistive", LH_HYDRO_RESISTIVE}};
    cJSON_ArrayForEach(it, hy) {
      int found = 0;
      for (int k = 0; k < 3; k++)
        if (!strcmp(it->string, fl[k].key)) {
          found = 1;
          if (!cJSON_IsBool(it)) {
            bad(err, errlen, "\"hydro\".\"%s\" must be true or false", fl[k].key);
            goto done;
          }
          in->hydro = cJSON_IsTrue(it) ? (in->hydro | fl[k].flag) : (in->hydro & ~fl[k].flag);
        }
      if (!found) {
        bad(err, errlen, "unknown key \"hydro\".\"%.100s\" (allowed: reactive, caudal, resistive)",
            it->string);
        goto done;
      }
    }
  }
  rc = 0;
done:
  cJSON_Delete(root);
  return rc;
}
