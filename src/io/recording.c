/* SPDX-License-Identifier: MIT */
/* The recording JSON (docs/file-formats.md, Recordings): the one writer of what lighthill view
 * embeds and writes (--recording), lighthill animate hands to the renderer, and
 * lighthill.animate.to_json / save write (lighthill/io.h, lh_recording_json). */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/files.h"
#include "lighthill/io.h"

/* A number of the frames: exact, or printf'd with fmt (the CLI's digits). */
static cJSON* num(int exact, const char* fmt, double v) {
  return exact ? lh_json_exact(v) : lh_json_fmt(fmt, v);
}

static cJSON* one_run(const lhRecordingInfo* in, int exact) {
  const lhRecording* rec = in->rec;
  const int full = isfinite(in->speed);
  cJSON* root = cJSON_CreateObject();
  cJSON_AddItemToObject(root, "format", cJSON_CreateString("lighthill recording"));
  cJSON_AddItemToObject(root, "version", lh_json_fmt("%.0f", 1));
  cJSON_AddItemToObject(root, "model", cJSON_CreateString(in->model ? in->model : ""));
  cJSON_AddItemToObject(root, "body_length", lh_json_exact(in->body_length));
  cJSON* gj = cJSON_CreateObject();
  cJSON_AddItemToObject(gj, "freq_hz", lh_json_exact(in->freq_hz));
  cJSON_AddItemToObject(gj, "amp_deg", lh_json_exact(in->amp_deg));
  cJSON_AddItemToObject(gj, "waves", lh_json_exact(in->waves));
  cJSON_AddItemToObject(gj, "turn", lh_json_exact(in->turn));
  cJSON_AddItemToObject(gj, "ramp_s", lh_json_exact(in->ramp_s));
  cJSON_AddItemToObject(gj, "controller", cJSON_CreateString(in->cpg ? "cpg" : "law"));
  cJSON_AddItemToObject(root, "gait", gj);
  cJSON_AddItemToObject(root, "dt", lh_json_exact(in->dt));
  cJSON_AddItemToObject(root, "duration", lh_json_exact(in->duration));
  cJSON_AddItemToObject(root, "t_end", lh_json_exact(in->t_end));
  cJSON_AddItemToObject(root, "interval", lh_json_exact(rec->interval));
  cJSON_AddItemToObject(root, "fps", lh_json_exact(in->fps));
  cJSON_AddItemToObject(root, "speed", lh_json_exact(full ? in->speed : NAN));
  cJSON_AddItemToObject(root, "status", cJSON_CreateString(full ? "ok" : "short"));
  cJSON_AddItemToObject(root, "frames", lh_json_fmt("%.0f", (double)rec->n));
  cJSON_AddItemToObject(root, "vertices", lh_json_fmt("%.0f", (double)rec->np));
  cJSON* t = cJSON_CreateArray();
  cJSON* x = cJSON_CreateArray();
  cJSON* y = cJSON_CreateArray();
  cJSON* z = rec->z ? cJSON_CreateArray() : NULL;
  cJSON* th = cJSON_CreateArray();
  for (long k = 0; k < rec->n; k++) {
    cJSON_AddItemToArray(t, num(exact, "%.6g", rec->t[k]));
    cJSON* xk = cJSON_CreateArray();
    cJSON* yk = cJSON_CreateArray();
    cJSON* zk = z ? cJSON_CreateArray() : NULL;
    for (int p = 0; p < rec->np; p++) {
      cJSON_AddItemToArray(xk, num(exact, "%.6g", rec->x[k * rec->stride + p]));
      cJSON_AddItemToArray(yk, num(exact, "%.6g", rec->y[k * rec->stride + p]));
      if (zk) cJSON_AddItemToArray(zk, num(exact, "%.6g", rec->z[k * rec->stride + p]));
    }
    cJSON_AddItemToArray(x, xk);
    cJSON_AddItemToArray(y, yk);
    if (z) cJSON_AddItemToArray(z, zk);
    cJSON* tk = cJSON_CreateArray();
    for (int c = 0; c < 8; c++)
      cJSON_AddItemToArray(tk, num(exact, "%.5g", rec->thrust ? rec->thrust[8 * k + c] : NAN));
    cJSON_AddItemToArray(th, tk);
  }
  cJSON_AddItemToObject(root, "t", t);
  cJSON_AddItemToObject(root, "x", x);
  cJSON_AddItemToObject(root, "y", y);
  if (z) cJSON_AddItemToObject(root, "z", z); /* a 3-D model only */
  cJSON_AddItemToObject(root, "thrust", th);
  cJSON* per = cJSON_CreateArray();
  const long kept = rec->nperiods < rec->pcap ? rec->nperiods : rec->pcap;
  for (long k = 0; rec->periods && k < kept; k++) {
    cJSON* pk = cJSON_CreateObject();
    cJSON_AddItemToObject(pk, "k", lh_json_fmt("%.0f", (double)rec->periods[k].k));
    cJSON_AddItemToObject(pk, "t_end", num(exact, "%.6g", rec->periods[k].t_end));
    cJSON_AddItemToObject(pk, "speed", num(exact, "%.6g", rec->periods[k].speed));
    cJSON_AddItemToArray(per, pk);
  }
  cJSON_AddItemToObject(root, "periods", per);
  return root;
}

/* The JSON text of root, malloc'd, with every '<' written \u003c so that it can sit inside a
 * <script> element whatever the model's name says. NULL when out of memory. */
static char* script_safe_text(const cJSON* root, size_t* len) {
  size_t n = 0;
  char* buf = lh_json_text(root, 1, &n);
  if (!buf) return NULL;
  size_t lt = 0;
  for (size_t i = 0; i < n; i++) lt += buf[i] == '<';
  char* out = malloc(n + 5 * lt + 1);
  if (!out) {
    free(buf);
    return NULL;
  }
  size_t j = 0;
  for (size_t i = 0; i < n; i++) {
    if (buf[i] == '<') {
      memcpy(out + j, "\\u003c", 6);
      j += 6;
    } else {
      out[j++] = buf[i];
    }
  }
  out[j] = 0;
  free(buf);
  if (len) *len = j;
  return out;
}

char* lh_recording_json(const lhRecordingInfo* runs, int n, int exact, size_t* len) {
  if (!runs || n < 1) return NULL;
  for (int k = 0; k < n; k++)
    if (!runs[k].rec || runs[k].rec->np < 0 ||
        (runs[k].rec->n > 0 && (!runs[k].rec->t || !runs[k].rec->x || !runs[k].rec->y ||
                                runs[k].rec->stride < runs[k].rec->np)))
      return NULL;
  cJSON* root;
  if (n == 1) {
    root = one_run(&runs[0], exact);
  } else { /* several gaits: {"format", "version", "runs": [recording, ...]} */
    root = cJSON_CreateObject();
    cJSON_AddItemToObject(root, "format", cJSON_CreateString("lighthill recording"));
    cJSON_AddItemToObject(root, "version", lh_json_fmt("%.0f", 1));
    cJSON* arr = cJSON_CreateArray();
    for (int k = 0; k < n; k++) cJSON_AddItemToArray(arr, one_run(&runs[k], exact));
    cJSON_AddItemToObject(root, "runs", arr);
  }
  char* text = root ? script_safe_text(root, len) : NULL;
  cJSON_Delete(root);
  return text;
}
