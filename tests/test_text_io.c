/* SPDX-License-Identifier: MIT */
/* The public text-file API (lighthill/io.h, Text files): outputs through a temporary file renamed
 * over the target, their failures and messages, whole-file reads, the exact number text and the
 * JSON printer the CLI uses. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"

typedef struct {
  int live, dead; /* on_temp calls */
  char name[8192];
} tempLog;

static void on_temp(void* user, const char* tmp, int live) {
  tempLog* l = (tempLog*)user;
  if (live) {
    l->live++;
    snprintf(l->name, sizeof(l->name), "%s", tmp);
  } else {
    l->dead++;
  }
}

static int exists(const char* p) {
  struct stat sb;
  return lstat(p, &sb) == 0;
}

/* the file's text (malloc'd) or NULL */
static char* slurp(const char* p, size_t* n) {
  char* t = NULL;
  char err[256];
  if (lh_text_read(p, 1 << 20, &t, n, err, sizeof(err)) != LH_OK) return NULL;
  return t;
}

static void test_outputs(const char* dir) {
  char path[4096], err[8192];
  snprintf(path, sizeof(path), "%s/out.txt", dir);
  /* a new file: written to PATH.tmp.PID, renamed on commit */
  tempLog log = {0};
  lhOutput* o = NULL;
  int st = lh_output_open(path, on_temp, &log, &o, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && o, "open: %d %s", st, err);
  if (!o) return;
  char want[4200];
  snprintf(want, sizeof(want), "%s.tmp.%ld", path, (long)getpid());
  CHECK_TRUE(!strcmp(lh_output_temp(o), want), "temp name '%s', want '%s'", lh_output_temp(o),
             want);
  CHECK_TRUE(log.live == 1 && !strcmp(log.name, want), "on_temp told of '%s' (%d)", log.name,
             log.live);
  CHECK_TRUE(exists(want) && !exists(path), "the temporary file is there, the target not yet");
  fputs("first\n", lh_output_stream(o));
  st = lh_output_commit(o, err, sizeof(err));
  size_t n = 0;
  char* t = slurp(path, &n);
  CHECK_TRUE(st == LH_OK && t && n == 6 && !strcmp(t, "first\n"), "commit: %d '%s'", st,
             t ? t : "");
  CHECK_TRUE(!exists(want) && log.dead == 1, "the temporary file gone and said so (%d)", log.dead);
  free(t);

  /* abort: the target keeps its old text */
  memset(&log, 0, sizeof(log));
  st = lh_output_open(path, on_temp, &log, &o, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "open again: %s", err);
  fputs("second\n", lh_output_stream(o));
  lh_output_abort(o);
  t = slurp(path, &n);
  CHECK_TRUE(t && !strcmp(t, "first\n") && !exists(want) && log.dead == 1,
             "abort left the target and removed the temporary file");
  free(t);
  lh_output_abort(NULL); /* (nothing) */

  /* the whole output at once, NUL bytes and all */
  const char bytes[5] = {'a', 0, 'b', '\n', 0};
  st = lh_output_write(path, bytes, sizeof(bytes), NULL, NULL, err, sizeof(err));
  t = slurp(path, &n);
  CHECK_TRUE(st == LH_OK && t && n == 5 && !memcmp(t, bytes, 5), "lh_output_write: %d, %zu bytes",
             st, n);
  free(t);

  /* a directory that does not exist: LH_ERR_IO naming the temporary file */
  char bad[4096];
  snprintf(bad, sizeof(bad), "%s/nodir/x.csv", dir);
  st = lh_output_open(bad, NULL, NULL, &o, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_IO && !o && !strncmp(err, "cannot write '", 14) &&
                 strstr(err, "nodir/x.csv.tmp."),
             "no directory: %d '%s'", st, err);
  st = lh_output_open(NULL, NULL, NULL, &o, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_ARG && !o, "no path: %d", st);

  /* the target became a directory during the run: not replaced, the temporary file removed */
  char became[4096];
  snprintf(became, sizeof(became), "%s/became", dir);
  memset(&log, 0, sizeof(log));
  st = lh_output_open(became, on_temp, &log, &o, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "open became: %s", err);
  mkdir(became, 0755);
  fputs("x", lh_output_stream(o));
  st = lh_output_commit(o, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_IO && strstr(err, "became a directory during the run: not replaced") &&
                 !exists(log.name),
             "became a directory: %d '%s'", st, err);
  rmdir(became);

  /* a write that fails (the file size limit, as a full disk): LH_ERR_IO, "error writing" */
  struct rlimit old, lim;
  getrlimit(RLIMIT_FSIZE, &old);
  lim = old;
  lim.rlim_cur = 4096;
  void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
  if (setrlimit(RLIMIT_FSIZE, &lim) == 0) {
    char big[4096];
    snprintf(big, sizeof(big), "%s/big.txt", dir);
    memset(&log, 0, sizeof(log));
    st = lh_output_open(big, on_temp, &log, &o, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "open big: %s", err);
    for (int k = 0; k < 100; k++)
      fputs("0123456789012345678901234567890123456789\n", lh_output_stream(o));
    st = lh_output_commit(o, err, sizeof(err));
    setrlimit(RLIMIT_FSIZE, &old);
    CHECK_TRUE(st == LH_ERR_IO && !strncmp(err, "error writing '", 15) && strstr(err, "big.txt'") &&
                   !exists(big) && !exists(log.name),
               "too large: %d '%s'", st, err);
  }
  signal(SIGXFSZ, prev);
}

static void test_read(const char* dir) {
  char path[4096], err[512];
  char* t = (char*)1;
  size_t n = 7;
  snprintf(path, sizeof(path), "%s/missing", dir);
  int st = lh_text_read(path, 100, &t, &n, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_IO && !t && n == 0 && !strcmp(err, strerror(ENOENT)), "missing: %d '%s'",
             st, err);
  st = lh_text_read(dir, 100, &t, &n, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_ARG && !t && !strcmp(err, "it is a directory"), "directory: %d '%s'", st,
             err);
  snprintf(path, sizeof(path), "%s/small", dir);
  lh_output_write(path, "hello", 5, NULL, NULL, err, sizeof(err));
  st = lh_text_read(path, 4, &t, &n, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_ARG && !t && strstr(err, "larger than the limit of 4 bytes"),
             "limit: '%s'", err);
  st = lh_text_read(path, 5, &t, &n, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && t && n == 5 && t[5] == 0 && !strcmp(t, "hello"), "read: %d", st);
  lh_free(t);
  CHECK_TRUE(!strcmp(lh_file_kind(S_IFDIR), "a directory") &&
                 !strcmp(lh_file_kind(S_IFIFO), "a FIFO"),
             "lh_file_kind");
}

static void test_numbers(void) {
  char b[64];
  lh_format_exact(0.0005, b, sizeof(b));
  CHECK_TRUE(!strcmp(b, "0.0005"), "0.0005 -> %s", b);
  lh_format_exact(0.1 + 0.2, b, sizeof(b));
  CHECK_TRUE(!strcmp(b, "0.30000000000000004"), "0.1 + 0.2 -> %s", b);
  lh_format_exact(1.75, b, sizeof(b));
  CHECK_TRUE(!strcmp(b, "1.75"), "1.75 -> %s", b);
  lh_format_exact(-2e-300, b, sizeof(b));
  CHECK_TRUE(!strcmp(b, "-2e-300"), "-2e-300 -> %s", b);
  /* every value reads back exactly, in at most 17 digits */
  unsigned long long x = 88172645463325252ULL;
  int ok = 1;
  for (int k = 0; k < 20000; k++) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    double v;
    memcpy(&v, &x, sizeof(v));
    if (!isfinite(v)) continue;
    lh_format_exact(v, b, sizeof(b));
    if (strtod(b, NULL) != v) ok = 0;
  }
  CHECK_TRUE(ok, "round trip of 20000 doubles");
}

static char* printed(const cJSON* root, int lines) {
  char* text = NULL;
  size_t n = 0;
  FILE* f = open_memstream(&text, &n);
  if (!f) return NULL;
  const int r = lh_json_print(f, root, lines);
  fclose(f);
  if (r) {
    free(text);
    return NULL;
  }
  return text;
}

static void test_json(void) {
  cJSON* root = cJSON_CreateObject();
  cJSON_AddItemToObject(root, "a", cJSON_CreateNumber(0.0005));
  cJSON* arr = cJSON_CreateArray();
  cJSON_AddItemToArray(arr, cJSON_CreateNumber(1));
  cJSON_AddItemToArray(arr, cJSON_CreateNumber(NAN));
  cJSON_AddItemToArray(arr, cJSON_CreateTrue());
  cJSON_AddItemToObject(root, "b", arr);
  cJSON_AddItemToObject(root, "s", cJSON_CreateString("x\"y<"));
  cJSON_AddItemToObject(root, "r", cJSON_CreateRaw("1.50"));
  char* t = printed(root, 0);
  const char* want = "{\"a\": 0.0005, \"b\": [1, null, true], \"s\": \"x\\\"y<\", \"r\": 1.50}\n";
  CHECK_TRUE(t && !strcmp(t, want), "compact: %s", t ? t : "(null)");
  free(t);
  t = printed(root, 1);
  want =
      "{\n  \"a\": 0.0005,\n  \"b\": [1, null, true],\n  \"s\": \"x\\\"y<\",\n  \"r\": 1.50\n}\n";
  CHECK_TRUE(t && !strcmp(t, want), "lines: %s", t ? t : "(null)");
  free(t);
  cJSON_Delete(root);
  CHECK_TRUE(lh_json_print(stdout, NULL, 0) == -1, "NULL root");
}

int main(void) {
  char dir[] = "/tmp/lh_text_io_XXXXXX";
  if (!mkdtemp(dir)) {
    perror("mkdtemp");
    return 1;
  }
  test_outputs(dir);
  test_read(dir);
  test_numbers();
  test_json();
  char cmd[256];
  snprintf(cmd, sizeof(cmd), "rm -rf '%s'", dir);
  if (system(cmd) != 0) printf("could not remove %s\n", dir);
  return check_summary("text_io");
}
