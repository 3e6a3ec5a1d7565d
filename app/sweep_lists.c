/* SPDX-License-Identifier: MIT */
/* What lighthill sweep adds to the library's sweep store (sweep_lists.h): the value lists of its
 * options and the --json summary. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "exp_common.h"
#include "lighthill/experiments.h"
#include "sweep_lists.h"

/* ---- value lists: "0.4,0.6" or start:stop:step ----------------------------------------- */

static int list_push(const char* cmd, const char* opt, numList* L, double x) {
  for (int i = 0; i < L->n; i++)
    if (L->v[i] == x) {
      cli_error(cmd, "%s: the value %g appears twice", opt, x);
      return -1;
    }
  if (L->n >= LIST_MAX) {
    cli_error(cmd, "%s: more than %d values", opt, LIST_MAX);
    return -1;
  }
  double* nv = realloc(L->v, (size_t)(L->n + 1) * sizeof(double));
  if (!nv) {
    cli_error(cmd, "out of memory");
    return -1;
  }
  L->v = nv;
  L->v[L->n++] = x;
  return 0;
}

/* Parse s into L (cleared first). Prints the error and returns -1 on bad input. */
int list_parse(const char* cmd, const char* opt, const char* s, numList* L) {
  L->n = 0;
  char buf[4096];
  if (strlen(s) >= sizeof(buf)) {
    cli_error(cmd, "%s: the list is too long", opt);
    return -1;
  }
  strcpy(buf, s);
  if (strchr(buf, ':')) {
    char* p1 = strchr(buf, ':');
    char* p2 = strchr(p1 + 1, ':');
    if (!p2 || strchr(p2 + 1, ':') || strchr(buf, ',')) {
      cli_error(cmd, "%s: '%s' is neither a list (a,b,c) nor a range start:stop:step", opt, s);
      return -1;
    }
    *p1 = *p2 = 0;
    double a, b, h;
    if (!cli_double(cmd, opt, buf, &a) || !cli_double(cmd, opt, p1 + 1, &b) ||
        !cli_double(cmd, opt, p2 + 1, &h))
      return -1;
    if (!(h > 0) || b < a) {
      cli_error(cmd, "%s: range '%s' needs step > 0 and start <= stop", opt, s);
      return -1;
    }
    double cnt = floor((b - a) / h + 1e-9) + 1; /* inclusive: 0.4:1.0:0.2 has 4 values */
    if (cnt > LIST_MAX) {
      cli_error(cmd, "%s: range '%s' has more than %d values", opt, s, LIST_MAX);
      return -1;
    }
    for (long i = 0; i < (long)cnt; i++) {
      double x = i == 0 ? a : canon15(a + (double)i * h);
      /* the stop itself, exactly as typed (never in place of the start: a step longer than
       * the span gives the start alone) */
      if (i > 0 && fabs(x - b) <= 1e-9 * h) x = b;
      if (i > 0 && x == L->v[L->n - 1]) {
        cli_error(cmd, "%s: range '%s': the step %g is lost in the values' 15 significant digits",
                  opt, s, h);
        return -1;
      }
      if (list_push(cmd, opt, L, x)) return -1;
    }
    return 0;
  }
  char* save = NULL;
  if (buf[0] == ',' || buf[0] == 0 || buf[strlen(buf) - 1] == ',' || strstr(buf, ",,")) {
    cli_error(cmd, "%s: '%s' has an empty item", opt, s);
    return -1;
  }
  for (char* tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    double x;
    if (!cli_double(cmd, opt, tok, &x) || list_push(cmd, opt, L, x)) return -1;
  }
  return 0;
}

/* ---- the --json summary --------------------------------------------------------------------- */

static cJSON* jint(long v) {
  char b[32];
  snprintf(b, sizeof(b), "%ld", v);
  return cJSON_CreateRaw(b);
}

/* A CSV row of the sweep as a JSON object keyed by the header's columns: numbers exact
 * (cli_jnum_text), empty fields null, torque_limited a boolean (also as exceeds_torque_limit),
 * status a string. */
static cJSON* sweep_row_json(const char* header, const char* row) {
  cJSON* o = cJSON_CreateObject();
  const char *h = header, *r = row;
  while (o && *h && *h != '\n') {
    const size_t hl = strcspn(h, ",\n"), rl = strcspn(r, ",\n");
    char name[64], val[64];
    snprintf(name, sizeof(name), "%.*s", (int)(hl < 63 ? hl : 63), h);
    snprintf(val, sizeof(val), "%.*s", (int)(rl < 63 ? rl : 63), r);
    cJSON* v = !val[0]                           ? cJSON_CreateNull()
               : !strcmp(name, "status")         ? cJSON_CreateString(val)
               : !strcmp(name, "torque_limited") ? cJSON_CreateBool(val[0] == '1')
                                                 : cli_jnum_text(val);
    cJSON_AddItemToObject(o, name, v);
    if (!strcmp(name,
                "torque_limited")) /* its name in swim and optimize --json (file-formats.md) */
      cJSON_AddItemToObject(o, "exceeds_torque_limit", cJSON_Duplicate(v, 1));
    if (h[hl] != ',' || r[rl] != ',') break;
    h += hl + 1;
    r += rl + 1;
  }
  return o;
}

/* sweep --json: what the sweep ran and wrote, and its fastest gait (of the rows with status ok,
 * the largest speed_mps; the first in grid order on a tie); 0 ok. */
int sweep_summary_json(const char* out, const char* meta, const lhSweepStore* S, double wall,
                       int threads, int ranks) {
  lhSweepStoreInfo in;
  lh_sweep_store_info(S, &in);
  const char* header = lh_sweep_store_header(S);
  const long ncell = in.cells;
  long best = -1;
  double vbest = -INFINITY;
  int ispeed = 0; /* the column speed_mps */
  for (const char* h = header; strncmp(h, "speed_mps,", 10); h = strchr(h, ',') + 1) ispeed++;
  long nok = 0;
  for (long c = 0; c < ncell; c++) {
    const char* row = lh_sweep_store_row(S, c);
    if (!row) continue;
    const char* e = strrchr(row, ',');
    if (!e || strncmp(e + 1, "ok\n", 3)) continue;
    nok++;
    const char* f = row;
    for (int k = 0; k < ispeed; k++) f = strchr(f, ',') + 1;
    const double v = strtod(f, NULL);
    if (v > vbest) vbest = v, best = c;
  }
  cJSON* root = cJSON_CreateObject();
  cJSON_AddItemToObject(root, "out", cJSON_CreateString(out));
  cJSON_AddItemToObject(root, "metadata", cJSON_CreateString(meta));
  cJSON_AddItemToObject(root, "gaits", jint(ncell));
  cJSON_AddItemToObject(root, "run", jint(in.todo));
  cJSON_AddItemToObject(root, "resumed", jint(in.resumed));
  cJSON_AddItemToObject(root, "duplicates_dropped", jint(in.duplicates));
  cJSON_AddItemToObject(root, "ok", jint(nok));
  cJSON_AddItemToObject(root, "failed", jint(in.failed));
  cJSON_AddItemToObject(root, "wall_s", cli_jnumf("%.3f", wall));
  cJSON_AddItemToObject(root, "threads", jint(threads));
  cJSON_AddItemToObject(root, "ranks", jint(ranks));
  cJSON_AddItemToObject(root, "fastest",
                        best >= 0 ? sweep_row_json(header, lh_sweep_store_row(S, best))
                                  : cJSON_CreateNull());
  const int bad = lh_json_print(stdout, root, 1);
  cJSON_Delete(root);
  return bad;
}
