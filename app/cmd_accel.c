/* SPDX-License-Identifier: MIT */
/* lighthill accel: forward dynamics at one state, JSON in, JSON out. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "accel_input.h"
#include "cli.h"

static void help(void) {
  printf(
      "usage: lighthill accel [--model FILE] < state.json\n\n"
      "Reads one JSON object on stdin:\n"
      "  {\"r\": [n], \"rdot\": [n], \"eta0\": [6], \"tau\": [n], \"rddot\": [n],\n"
      "   \"hydro\": {\"reactive\": true, \"caudal\": true, \"resistive\": true}}\n"
      "r: joint angles (rad); rdot: joint rates (rad/s); eta0: head twist (V_x, V_y, V_z, W_x,\n"
      "W_y, W_z) in the head frame (m/s, rad/s; planar: V_z = W_x = W_y = 0); tau: total torque\n"
      "on each joint (N m), applied as given (no PD, no springs); rddot (optional): imposed joint\n"
      "accelerations (rad/s^2). Per joint give exactly one of tau and rddot, the other null\n"
      "(hybrid dynamics: the torque of an imposed motion is solved for); without rddot every tau\n"
      "is a number, without tau every rddot; hydro optional, all on.\n"
      "3-D models (docs/3d.md): all six entries of eta0, and an optional \"quat0\": [w, x, y,\n"
      "z], the head's unit quaternion in the earth frame (z up; default [1, 0, 0, 0]), which\n"
      "sets the direction of gravity and buoyancy; rddot (imposed motions) is planar only.\n"
      "Prints {\"eta0_dot\": [6], \"rddot\": [n], \"tau\": [n]} (m/s^2, rad/s^2, N m; head\n"
      "frame): every joint's acceleration and torque, given or solved for.\n\n"
      "The input must be strict JSON (RFC 8259: no duplicate key, nothing after the object,\n"
      "no NUL byte) of at most 64 MiB (67108864 bytes). Exit status: 0 ok, 1 an output is not\n"
      "finite (overflow) or stdout cannot be written, 2 bad usage or bad input.\n");
}

/* Read stdin up to limit + 1 bytes: 0 ok, -2 larger than limit, -1 a read error. */
static int read_all(FILE* f, size_t limit, char** buf, size_t* len) {
  size_t cap = 4096, n = 0;
  char* b = malloc(cap);
  if (!b) return -1;
  for (;;) {
    if (n == cap) {
      if (cap > limit) break; /* read limit + 1 bytes at most */
      size_t nc = cap * 2 > limit + 1 ? limit + 1 : cap * 2;
      char* nb = realloc(b, nc + 1);
      if (!nb) {
        free(b);
        return -1;
      }
      b = nb;
      cap = nc;
    }
    size_t k = fread(b + n, 1, cap - n, f);
    n += k;
    if (k == 0) break;
  }
  if (ferror(f)) {
    free(b);
    return -1;
  }
  if (n > limit) {
    free(b);
    return -2;
  }
  *buf = b;
  *len = n;
  return 0;
}

int cmd_accel(int argc, char** argv) {
  const char* cmd = "accel";
  const char* model_path = NULL;
  cliSeen seen = {{0}, 0};
  for (int i = 1; i < argc; i++) {
    if (cli_once(cmd, &seen, argv[i])) return CLI_EXIT_USAGE;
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
  lhModel* m = NULL;
  lhData* d = NULL;
  char* text = NULL;
  double* outs = NULL; /* rddot and tau, n each */
  accelInput in;
  memset(&in, 0, sizeof(in));
  int rc = CLI_EXIT_USAGE;
  if (cli_load_model(cmd, model_path, &m)) goto done;
  if (!(d = lh_data_new(m))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  size_t len = 0;
  struct stat sb; /* a directory is bad input (exit 2), not a failed read */
  if (fstat(fileno(stdin), &sb) == 0 && S_ISDIR(sb.st_mode)) {
    cli_error(cmd, "stdin is a directory: give the state as JSON (lighthill accel < state.json)");
    goto done;
  }
  int rr = read_all(stdin, ACCEL_MAXBYTES, &text, &len);
  if (rr) {
    if (rr == -2)
      cli_error(cmd, "stdin: the input is larger than the limit of %zu bytes (64 MiB)",
                ACCEL_MAXBYTES);
    else
      cli_error(cmd, "stdin: cannot read the input: %s", strerror(errno));
    rc = rr == -2 ? CLI_EXIT_USAGE : CLI_EXIT_FAIL;
    goto done;
  }
  const int n = m->njnt;
  char err[LH_ERRLEN];
  const int dim3 = lh_model_is_3d(m);
  if (accel_parse3(text, len, n, m->hydro, dim3, &in, err, sizeof(err))) {
    cli_error(cmd, "%s", err);
    goto done;
  }
  if (in.hydro_given && lh_model_set_hydro(m, in.hydro, err, sizeof(err))) {
    cli_error(cmd, "%s", err);
    goto done;
  }
  if (!(outs = malloc(2 * sizeof(double) * (size_t)n))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  double eta0_dot[6], *rddot = outs, *tau = outs + n;
  for (int k = 0; k < n; k++) tau[k] = in.tau[k], rddot[k] = in.rddot[k];
  int any_imposed = 0;
  for (int k = 0; k < n; k++) any_imposed |= in.imposed[k];
  if (dim3 && any_imposed) {
    cli_error(cmd, "stdin: \"rddot\": imposed joint motions are for planar models only (a 3-D "
                   "model takes every \"tau\"; docs/3d.md)");
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  int st = dim3 ? lh_accel3d(m, d, in.r, in.rdot, in.eta0, in.quat0, in.tau, eta0_dot, rddot)
                : lh_accel_hybrid(m, d, in.r, in.rdot, in.eta0, in.imposed, tau, rddot, eta0_dot);
  if (st) { /* d->msg: the one message of lh_accel_hybrid and lh_accel3d (docs/api.md, Errors) */
    cli_error(cmd, "%s", d->msg[0] ? d->msg : lh_status_str(st));
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (lh_accel_output_check(m, eta0_dot, rddot, tau, err, sizeof(err))) {
    cli_error(cmd, "%s", err);
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  cJSON* out = cJSON_CreateObject();
  cJSON* a1 = cJSON_CreateArray();
  cJSON* a2 = cJSON_CreateArray();
  for (int k = 0; k < 6; k++) cJSON_AddItemToArray(a1, cli_jnum(eta0_dot[k]));
  for (int k = 0; k < n; k++) cJSON_AddItemToArray(a2, cli_jnum(rddot[k]));
  cJSON_AddItemToObject(out, "eta0_dot", a1);
  cJSON_AddItemToObject(out, "rddot", a2);
  cJSON* a3 = cJSON_CreateArray();
  for (int k = 0; k < n; k++) cJSON_AddItemToArray(a3, cli_jnum(tau[k]));
  cJSON_AddItemToObject(out, "tau", a3);
  lh_json_print(stdout, out, 0);
  cJSON_Delete(out);
  rc = 0;
done:
  free(text);
  free(outs);
  accel_input_free(&in);
  lh_model_free(m);
  lh_data_free(d);
  return rc;
}
