/* SPDX-License-Identifier: MIT */
/* Shared helpers of the lighthill command-line tool (see cli.h): standard output as an output
 * ("-"), the inputs no output may overwrite, the shipped models found by name. */
#include "cli.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef LH_MODEL_DIR_REL /* (set by CMakeLists.txt) */
#define LH_MODEL_DIR_REL "../share/lighthill/models"
#endif
#ifndef LH_SOURCE_MODEL_DIR
#define LH_SOURCE_MODEL_DIR "models"
#endif

/* ---- standard output ------------------------------------------------------------------------ */

int cli_is_stdout(const char* path) {
  return path && (!strcmp(path, "-") || !strcmp(path, "/dev/stdout") ||
                  !strcmp(path, "/dev/fd/1") || !strcmp(path, "/proc/self/fd/1"));
}

int cli_no_stdout(const char* cmd, const char* opt, const char* path, const char* why) {
  if (!cli_is_stdout(path)) return 0;
  cli_error(cmd, "%s: '%s' (standard output) is not possible here: %s; give a file name", opt, path,
            why);
  return CLI_EXIT_USAGE;
}

int cli_stdout_to_stderr(const char* cmd) {
  if (fflush(stdout) != 0 || ferror(stdout)) {
    cli_error(cmd, "error writing the results to stdout");
    return CLI_EXIT_FAIL;
  }
  fflush(stderr);
  if (dup2(STDERR_FILENO, STDOUT_FILENO) < 0) {
    cli_error(cmd, "cannot send the summary to stderr: %s", strerror(errno));
    return CLI_EXIT_FAIL;
  }
  return 0;
}

/* ---- inputs and outputs: never one file ----------------------------------------------------- */

#define CLI_MAXFILES 16
typedef struct {
  const char* opt;
  char path[CLI_PATHMAX];
} cliFile;
static cliFile inputs[CLI_MAXFILES], outputs[CLI_MAXFILES];
static int ninputs, noutputs;

int cli_same_stdout(const char* a, const char* b) {
  if (cli_is_stdout(a) && cli_is_stdout(b)) return 1;
  const char* f = cli_is_stdout(a) ? b : a;
  struct stat so, sf; /* stdout redirected to that very file */
  return fstat(STDOUT_FILENO, &so) == 0 && S_ISREG(so.st_mode) && stat(f, &sf) == 0 &&
         so.st_dev == sf.st_dev && so.st_ino == sf.st_ino;
}

/* (identity for existing files, the text for new names; cli_same_file) */
#define same cli_same_file

static int clash(const char* cmd, const char* out_opt, const char* in_opt, const char* path) {
  cli_error(cmd,
            "%s and %s name the same file (%s%s%s): the output would overwrite the input; give "
            "another %s",
            out_opt, in_opt, cli_is_stdout(path) ? "standard output, redirected to it" : "'",
            cli_is_stdout(path) ? "" : path, cli_is_stdout(path) ? "" : "'", out_opt);
  return CLI_EXIT_USAGE;
}

int cli_input_add(const char* cmd, const char* opt, const char* path) {
  if (!path || cli_is_stdout(path)) return 0;
  for (int k = 0; k < noutputs; k++)
    if (same(outputs[k].path, path)) return clash(cmd, outputs[k].opt, opt, path);
  if (ninputs < CLI_MAXFILES) {
    inputs[ninputs].opt = opt;
    snprintf(inputs[ninputs].path, sizeof(inputs[ninputs].path), "%s", path);
    ninputs++;
  }
  return 0;
}

int cli_output_add(const char* cmd, const char* opt, const char* resolved) {
  const char* o = opt ? opt : "the output";
  for (int k = 0; k < ninputs; k++)
    if (same(resolved, inputs[k].path)) return clash(cmd, o, inputs[k].opt, resolved);
  for (int k = 0; k < noutputs; k++)
    if (!strcmp(outputs[k].path, resolved)) return 0;
  if (noutputs < CLI_MAXFILES && opt) {
    outputs[noutputs].opt = opt;
    snprintf(outputs[noutputs].path, sizeof(outputs[noutputs].path), "%s", resolved);
    noutputs++;
  }
  return 0;
}

/* ---- the shipped models --------------------------------------------------------------------- */

/* The directories searched for a model given by name: the installed one beside this executable
 * (<bindir>/LH_MODEL_DIR_REL, so that a moved prefix still works), then the source tree's
 * models/ (a lighthill run from its build directory). n of them written into dirs. */
static int model_dirs(char dirs[2][CLI_PATHMAX]) {
  int n = 0;
  char exe[CLI_PATHMAX];
  ssize_t k = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  struct stat sb;
  if (k > 0) {
    exe[k] = 0;
    char* sl = strrchr(exe, '/');
    if (sl) {
      *sl = 0;
      char d[CLI_PATHMAX + 64], r[PATH_MAX + 1];
      if (snprintf(d, sizeof(d), "%s/%s", exe, LH_MODEL_DIR_REL) < (int)sizeof(d) &&
          realpath(d, r) && strlen(r) < CLI_PATHMAX && stat(r, &sb) == 0 && S_ISDIR(sb.st_mode))
        snprintf(dirs[n++], CLI_PATHMAX, "%s", r);
    }
  }
  char r[PATH_MAX + 1];
  if (realpath(LH_SOURCE_MODEL_DIR, r) && strlen(r) < CLI_PATHMAX && stat(r, &sb) == 0 &&
      S_ISDIR(sb.st_mode) && (n == 0 || strcmp(dirs[0], r)))
    snprintf(dirs[n++], CLI_PATHMAX, "%s", r);
  return n;
}

static int cmp_str(const void* a, const void* b) {
  return strcmp(*(char* const*)a, *(char* const*)b);
}

/* The model names (files NAME.json) of dir, sorted, malloc'd; *n of them. NULL when none. */
static char** dir_models(const char* dir, int* n) {
  *n = 0;
  DIR* d = opendir(dir);
  if (!d) return NULL;
  char** names = NULL;
  int cap = 0;
  for (struct dirent* e; (e = readdir(d));) {
    const size_t l = strlen(e->d_name);
    if (l <= 5 || strcmp(e->d_name + l - 5, ".json") || e->d_name[0] == '.') continue;
    if (*n == cap) {
      cap = cap ? 2 * cap : 16;
      char** nn = realloc(names, (size_t)cap * sizeof(char*));
      if (!nn) break;
      names = nn;
    }
    if (!(names[*n] = strndup(e->d_name, l - 5))) break;
    (*n)++;
  }
  closedir(d);
  if (names) qsort(names, (size_t)*n, sizeof(char*), cmp_str);
  return names;
}

static void names_free(char** names, int n) {
  for (int k = 0; k < n; k++) free(names[k]);
  free(names);
}

int cli_model_find(const char* cmd, const char* name, char* path, size_t n) {
  struct stat sb;
  if (!name[0] || stat(name, &sb) == 0 || errno != ENOENT) {
    snprintf(path, n, "%s", name); /* a path as given (the loader says what is wrong with it) */
    return 0;
  }
  if (!strchr(name, '/')) { /* a name: NAME or NAME.json in the model directories */
    char dirs[2][CLI_PATHMAX];
    const int nd = model_dirs(dirs);
    const size_t l = strlen(name);
    const int has_json = l > 5 && !strcmp(name + l - 5, ".json");
    for (int k = 0; k < nd; k++) {
      char p[2 * CLI_PATHMAX];
      const int w = snprintf(p, sizeof(p), "%s/%s%s", dirs[k], name, has_json ? "" : ".json");
      if (w > 0 && (size_t)w < n && stat(p, &sb) == 0 && S_ISREG(sb.st_mode)) {
        snprintf(path, n, "%s", p);
        return 0;
      }
    }
  }
  /* not found: say which names there are */
  char list[1024] = "";
  char dirs[2][CLI_PATHMAX];
  const int nd = model_dirs(dirs);
  for (int k = 0; k < nd; k++) {
    int nn;
    char** names = dir_models(dirs[k], &nn);
    for (int j = 0; j < nn; j++) {
      char item[160];
      snprintf(item, sizeof(item), ",%s,", names[j]);
      char padded[sizeof(list) + 2];
      snprintf(padded, sizeof(padded), ",%s,", list);
      if (strstr(padded, item)) continue; /* (in both directories) */
      snprintf(list + strlen(list), sizeof(list) - strlen(list), "%s%s", list[0] ? "," : "",
               names[j]);
    }
    names_free(names, nn);
  }
  char shown[2 * sizeof(list)] = ""; /* "a, b, c" */
  for (const char* c = list; *c; c++)
    snprintf(shown + strlen(shown), sizeof(shown) - strlen(shown), *c == ',' ? ", " : "%c", *c);
  if (list[0])
    cli_error(cmd,
              "--model: '%s' does not exist, and no shipped model is called so (the shipped "
              "models: %s; give one by name, with or without .json, or a file; 'lighthill "
              "model list' says where they are)",
              name, shown);
  else
    cli_error(cmd,
              "--model: '%s' does not exist, and no shipped models were found (looked in the "
              "installed share/lighthill/models beside this lighthill and in %s)",
              name, LH_SOURCE_MODEL_DIR);
  return -1;
}

/* The first sentence of the model file's "comment" (at most n - 1 bytes), or "". */
static void model_comment(const char* file, char* b, size_t n) {
  b[0] = 0;
  char *text = NULL, why[200];
  size_t len;
  if (lh_text_read(file, 1 << 24, &text, &len, why, sizeof(why))) return;
  cJSON* j = cJSON_Parse(text);
  free(text);
  const cJSON* c = j ? cJSON_GetObjectItemCaseSensitive(j, "comment") : NULL;
  if (cJSON_IsString(c) && c->valuestring) {
    const char* s = c->valuestring;
    const char* dot = strstr(s, ". ");
    size_t l = dot ? (size_t)(dot - s) + 1 : strlen(s);
    if (l >= n) { /* cut at a word */
      l = n - 5;
      while (l > n / 2 && s[l] != ' ') l--;
      snprintf(b, n, "%.*s ...", (int)l, s);
    } else {
      snprintf(b, n, "%.*s", (int)l, s);
    }
  }
  cJSON_Delete(j);
}

int cli_model_list(const char* cmd) {
  char dirs[2][CLI_PATHMAX];
  const int nd = model_dirs(dirs);
  printf("%-14s %s\n", "(built in)",
         "AmphiBot III (Table 1), the model of every command without --model");
  if (nd == 0) {
    cli_error(cmd, "no shipped models found (looked in the installed share/lighthill/models "
                   "beside this lighthill and in " LH_SOURCE_MODEL_DIR ")");
    return CLI_EXIT_FAIL;
  }
  char seen[2048] = ",";
  for (int k = 0; k < nd; k++) {
    int nn;
    char** names = dir_models(dirs[k], &nn);
    int shown = 0;
    for (int j = 0; j < nn; j++) {
      char item[160];
      snprintf(item, sizeof(item), ",%s,", names[j]);
      if (strstr(seen, item)) continue; /* found first in an earlier directory */
      snprintf(seen + strlen(seen), sizeof(seen) - strlen(seen), "%s,", names[j]);
      if (!shown++) printf("in %s:\n", dirs[k]);
      char file[2 * CLI_PATHMAX], desc[84];
      const int w = snprintf(file, sizeof(file), "%s/%s.json", dirs[k], names[j]);
      if (w > 0 && (size_t)w < sizeof(file)) model_comment(file, desc, sizeof(desc));
      printf("  %-12s %s\n", names[j], desc);
    }
    names_free(names, nn);
  }
  printf("(--model NAME or NAME.json loads one; 'lighthill model show --model NAME' prints it)\n");
  return 0;
}
