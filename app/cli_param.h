/* SPDX-License-Identifier: MIT */
/* --param KEY=LO:HI[@START]: a numeric model value named by its model-file key, as lighthill fit
 * and lighthill optimize take it (docs/fit.md, docs/optimize.md). The key and the count here;
 * each command parses its range (fit: LO:HI or LO:HI@START; optimize: LO:HI, a plain number
 * refused). Errors are printed as the CLI's ("lighthill CMD: ..."). */
#ifndef LH_CLI_PARAM_H
#define LH_CLI_PARAM_H

#include <stddef.h>

/* The key of --param's value v, the n-th (from 0) of at most max: written to key (keylen bytes,
 * NUL-padded; the key must leave room for its NUL), *range pointed at the text after '='. 0, or
 * CLI_EXIT_USAGE with the message printed:
 *   "--param: 'V' is not KEY=LO:HI (a model-file key, e.g. EXAMPLE)" (no '=', an empty or too
 *   long key), "--param: at most MAX NOUN" (n == max). */
int cli_param_key(const char* cmd, const char* v, const char* example, int n, int max,
                  const char* noun, char* key, size_t keylen, const char** range);

/* 0 when key is not among the n keys given before (keys: the first, stride bytes apart; NULL
 * when n is 0); else CLI_EXIT_USAGE with "--param: KEY is given twice" printed. */
int cli_param_twice(const char* cmd, const char* key, const char* keys, size_t stride, int n);

#endif
