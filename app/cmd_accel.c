/* lighthill accel: forward dynamics at one state, JSON in, JSON out. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static void help(void) {
  printf(
      "usage: lighthill accel [--model FILE] < state.json\n\n"
      "Reads one JSON object on stdin:\n"
      "  {\"r\": [n], \"rdot\": [n], \"eta0\": [6], \"tau\": [n],\n"
      "   \"hydro\": {\"reactive\": true, \"caudal\": true, \"resistive\": true}}\n"
      "r: joint angles (rad); rdot: joint rates (rad/s); eta0: head twist (V_x, V_y, V_z, W_x,\n"
      "W_y, W_z) in the head frame (m/s, rad/s; planar: V_z = W_x = W_y = 0); tau: total torque\n"
      "on each joint (N m), applied as given (no PD, no springs); hydro optional, all on.\n"
      "Prints {\"eta0_dot\": [6], \"rddot\": [n]} (m/s^2, rad/s^2; head frame).\n");
}

static int read_all(FILE* f, char** buf, size_t* len) {
  size_t cap = 4096, n = 0;
  char* b = malloc(cap);
  if (!b) return -1;
  for (;;) {
    if (n + 1 >= cap) {
      if (cap > (64u << 20)) {
        free(b);
        return -2;
      }
      char* nb = realloc(b, cap * 2);
      if (!nb) {
        free(b);
        return -1;
      }
      b = nb;
      cap *= 2;
    }
    size_t k = fread(b + n, 1, cap - 1 - n, f);
    n += k;
    if (k == 0) break;
  }
  b[n] = 0;
  *buf = b;
  *len = n;
  return 0;
}

/* Fill out[len] from a JSON array of numbers; message names the key. */
static int get_array(const char* cmd, const cJSON* obj, const char* key, int len, double* out) {
  const cJSON* a = cJSON_GetObjectItemCaseSensitive(obj, key);
  if (!a) {
    cli_error(cmd, "stdin: missing key \"%s\" (an array of %d numbers)", key, len);
    return -1;
  }
  if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != len) {
    cli_error(cmd, "stdin: \"%s\" must be an array of %d numbers", key, len);
    return -1;
  }
  int i = 0;
  const cJSON* e;
  cJSON_ArrayForEach(e, a) {
    if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) {
      cli_error(cmd, "stdin: \"%s\"[%d] is not a finite number", key, i);
      return -1;
    }
    out[i++] = e->valuedouble;
  }
  return 0;
}

int cmd_accel(int argc, char** argv) {
  const char* cmd = "accel";
  const char* model_path = NULL;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
      help();
      return 0;
    } else if (!strcmp(argv[i], "--model")) {
      if (!(model_path = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill accel --help')", argv[i]);
      return CLI_EXIT_USAGE;
    }
  }
  lhModel* m = malloc(sizeof(lhModel));
  lhData* d = malloc(sizeof(lhData));
  char* text = NULL;
  cJSON* root = NULL;
  int rc = CLI_EXIT_USAGE;
  if (!m || !d) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (cli_load_model(cmd, model_path, m)) goto done;
  size_t len = 0;
  if (read_all(stdin, &text, &len)) {
    cli_error(cmd, "stdin: cannot read the input (or larger than 64 MiB)");
    goto done;
  }
  root = cJSON_ParseWithLength(text, len);
  if (!root || !cJSON_IsObject(root)) {
    cli_error(cmd, "stdin: not a JSON object");
    goto done;
  }
  const int n = m->njnt;
  double r[LH_MAXJNT], rdot[LH_MAXJNT], tau[LH_MAXJNT], eta0[6], eta0_dot[6], rddot[LH_MAXJNT];
  const cJSON* it;
  cJSON_ArrayForEach(it, root) {
    const char* k = it->string;
    if (strcmp(k, "r") && strcmp(k, "rdot") && strcmp(k, "eta0") && strcmp(k, "tau") &&
        strcmp(k, "hydro")) {
      cli_error(cmd, "stdin: unknown key \"%s\" (allowed: r, rdot, eta0, tau, hydro)", k);
      goto done;
    }
  }
  if (get_array(cmd, root, "r", n, r) || get_array(cmd, root, "rdot", n, rdot) ||
      get_array(cmd, root, "eta0", 6, eta0) || get_array(cmd, root, "tau", n, tau))
    goto done;
  if (eta0[2] != 0 || eta0[3] != 0 || eta0[4] != 0) {
    cli_error(cmd, "stdin: \"eta0\"[2..4] (V_z, W_x, W_y) must be 0: the model swims in a plane "
                   "(model-notes 5)");
    goto done;
  }
  const cJSON* hy = cJSON_GetObjectItemCaseSensitive(root, "hydro");
  if (hy) {
    if (!cJSON_IsObject(hy)) {
      cli_error(cmd, "stdin: \"hydro\" must be an object of booleans");
      goto done;
    }
    static const struct {
      const char* key;
      int flag;
    } fl[3] = {{"reactive", LH_HYDRO_REACTIVE},
               {"caudal", LH_HYDRO_CAUDAL},
               {"resistive", LH_HYDRO_RESISTIVE}};
    int flags = m->hydro;
    cJSON_ArrayForEach(it, hy) {
      int found = 0;
      for (int k = 0; k < 3; k++)
        if (!strcmp(it->string, fl[k].key)) {
          found = 1;
          if (!cJSON_IsBool(it)) {
            cli_error(cmd, "stdin: \"hydro\".\"%s\" must be true or false", fl[k].key);
            goto done;
          }
          flags = cJSON_IsTrue(it) ? (flags | fl[k].flag) : (flags & ~fl[k].flag);
        }
      if (!found) {
        cli_error(cmd, "stdin: unknown key \"hydro\".\"%s\" (allowed: reactive, caudal, resistive)",
                  it->string);
        goto done;
      }
    }
    char err[LH_ERRLEN];
    if (lh_model_set_hydro(m, flags, err, sizeof(err))) {
      cli_error(cmd, "%s", err);
      goto done;
    }
  }
  int st = lh_accel(m, d, r, rdot, eta0, tau, eta0_dot, rddot);
  if (st) {
    cli_error(cmd, "%s", lh_status_str(st));
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  printf("{\"eta0_dot\": [");
  for (int k = 0; k < 6; k++) {
    if (k) printf(", ");
    cli_json_num(stdout, eta0_dot[k]);
  }
  printf("], \"rddot\": [");
  for (int k = 0; k < n; k++) {
    if (k) printf(", ");
    cli_json_num(stdout, rddot[k]);
  }
  printf("]}\n");
  rc = 0;
done:
  cJSON_Delete(root);
  free(text);
  free(m);
  free(d);
  return rc;
}
