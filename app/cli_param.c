/* SPDX-License-Identifier: MIT */
/* --param KEY=LO:HI[@START] of lighthill fit and lighthill optimize (app/cli_param.h). */
#include "cli_param.h"

#include <string.h>

#include "cli.h"

int cli_param_key(const char* cmd, const char* v, const char* example, int n, int max,
                  const char* noun, char* key, size_t keylen, const char** range) {
  const char* eq = strchr(v, '=');
  if (!eq || eq == v || (size_t)(eq - v) >= keylen) {
    cli_error(cmd, "--param: '%s' is not KEY=LO:HI (a model-file key, e.g. %s)", v, example);
    return CLI_EXIT_USAGE;
  }
  if (n >= max) {
    cli_error(cmd, "--param: at most %d %s", max, noun);
    return CLI_EXIT_USAGE;
  }
  memset(key, 0, keylen);
  memcpy(key, v, (size_t)(eq - v));
  *range = eq + 1;
  return 0;
}

int cli_param_twice(const char* cmd, const char* key, const char* keys, size_t stride, int n) {
  for (int k = 0; k < n; k++)
    if (!strcmp(keys + (size_t)k * stride, key)) {
      cli_error(cmd, "--param: %s is given twice", key);
      return CLI_EXIT_USAGE;
    }
  return 0;
}
