/* SPDX-License-Identifier: MIT */
/* lh_json_check (src/io/json_check.c): strict RFC 8259 JSON, the rules cJSON alone does not keep.
 */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "lighthill/io.h"

static int chk(const char* s, char* err) {
  return lh_json_check(s, strlen(s), err, LH_ERRLEN);
}

int main(void) {
  char err[LH_ERRLEN];
  static const char* good[] = {
      "0",
      "-0",
      "1.5e-3",
      "-12.25E+10",
      "true",
      " false ",
      "null",
      "\"\"",
      "[]",
      "{}",
      " [1, 2, {\"a\": [true, null]}]\n",
      "{\"a\": 1, \"b\": {\"a\": 2}}",
      "\"\\u00e9\\n\\\"\\/\"",
      "\"\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80\"",
      "\"\\ud83d\\ude00\"",
      "\xEF\xBB\xBF{}",
      "{\"a\": 1, \"A\": 2}",
      "{\"\": 1}", /* empty keys: once each is fine (a fuzzer found UB on two) */
      "{\"\\u0061\": 1, \"b\": 2}",
      "1e999",
  };
  for (size_t i = 0; i < sizeof(good) / sizeof(good[0]); i++)
    CHECK_TRUE(chk(good[i], err) == LH_OK, "good %zu '%s': %s", i, good[i], err);
  static const struct {
    const char* text;
    const char* msg; /* in the message */
  } bad[] = {
      {"", "empty"},
      {"   \n ", "empty"},
      {"022", "1: column 1: invalid number (no leading zeros"},
      {"5.", "a digit must follow the '.'"},
      {".5", "syntax error"},
      {"+1", "syntax error"},
      {"-", "a digit must follow '-'"},
      {"1e", "exponent"},
      {"1.5.5", "syntax error"},
      {"inf", "syntax error"},
      {"NaN", "syntax error"},
      {"0x10", "syntax error"},
      {"[1,]", "syntax error"},
      {"[1 2]", "1: column 4: [0]: expected ',' or ']'"},
      {"{\"a\": 1,}", "expected a key"},
      {"{a: 1}", "expected a key"},
      {"{'a': 1}", "expected a key"},
      {"{\"a\" 1}", "expected ':'"},
      {"{\"a\": 1} x", "text after the end"},
      {"{} {}", "text after the end"},
      {"{\"\": 1, \"\": 2}", "twice"},
      {"[1]]", "text after the end"},
      {"[", "end of the file"},
      {"{\"a\": [1, 2", "end of the file"},
      {"\"abc", "end of the file"},
      {"\"a\tb\"", "control character U+0009"},
      {"{\"k\": \"a\nb\"}", "1: column 9: k: control character U+000A"},
      {"\"\\x\"", "invalid escape"},
      {"\"\\u12\"", "\\u escape"},
      {"\"\\ud800\"", "unpaired"},
      {"\"\\udc00\\ud800\"", "unpaired"},
      {"\"\xc3\"", "invalid UTF-8"},
      {"\"\xc0\xaf\"", "invalid UTF-8"},         /* overlong */
      {"\"\xed\xa0\x80\"", "invalid UTF-8"},     /* a surrogate in UTF-8 */
      {"\"\xf4\x90\x80\x80\"", "invalid UTF-8"}, /* above U+10FFFF */
      {"\xff", "syntax error"},
      {"{\"a\": 1, \"b\": 2, \"a\": 3}", "1: column 18: a: key given twice"},
      {"{\"x\": {\"a\": 1,\n \"\\u0061\": 2}}", "2: column 2: x.a: key given twice"},
      {"[{\"a\": 1}, {\"b\": [0, {\"c\": 1, \"c\": 2}]}]", "[1].b[1].c: key given twice"},
      /* an escaped NUL: cJSON would end the string there ("reactive\u0000x" read as
       * "reactive"); a key is named as the text escapes it */
      {"{\"h\": {\"reactive\\u0000x\": false}}",
       "1: column 17: h.reactive\\u0000x: an escaped NUL"},
      {"{\"name\": \"a\\u0000b\"}", "1: column 12: name: an escaped NUL (\\u0000) inside a string"},
      {"[\"\\u0000\"]", "[0]: an escaped NUL"},
      {"{\"\\u0000\": 1}", "1: column 3: \\u0000: an escaped NUL"},
      {"truex", "syntax error"},
      {"nul", "syntax error"},
  };
  for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
    int st = chk(bad[i].text, err);
    CHECK_TRUE(st == LH_ERR_PARSE && strstr(err, bad[i].msg), "bad %zu '%s': %d '%s', want '%s'", i,
               bad[i].text, st, err, bad[i].msg);
  }
  /* a NUL byte (length given), no message buffer */
  CHECK_TRUE(lh_json_check("{}\0", 3, err, sizeof(err)) == LH_ERR_PARSE && strstr(err, "NUL"),
             "NUL: %s", err);
  CHECK_TRUE(lh_json_check("{\"a\": \"\0\"}", 9, err, sizeof(err)) == LH_ERR_PARSE,
             "NUL in string");
  CHECK_TRUE(lh_json_check("[1,", 3, NULL, 0) == LH_ERR_PARSE, "no buffer");
  CHECK_TRUE(lh_json_check(NULL, 0, err, sizeof(err)) == LH_ERR_PARSE, "NULL text");
  /* a length shorter than the string: only text[0..len) counts */
  CHECK_TRUE(lh_json_check("[1] garbage", 3, err, sizeof(err)) == LH_OK, "prefix: %s", err);
  /* nesting: 64 levels ok, 65 refused, 100000 refused quickly (no recursion) */
  for (int depth = 64; depth <= 65; depth++) {
    char s[200];
    for (int i = 0; i < depth; i++) s[i] = '[', s[2 * depth - 1 - i] = ']';
    int st = lh_json_check(s, 2 * (size_t)depth, err, sizeof(err));
    CHECK_TRUE(depth == 64 ? st == LH_OK : st == LH_ERR_PARSE && strstr(err, "deeper than 64"),
               "depth %d: %d %s", depth, st, err);
  }
  size_t deep = 100000;
  char* s = malloc(2 * deep);
  if (s) {
    for (size_t i = 0; i < deep; i++) s[i] = '[', s[2 * deep - 1 - i] = ']';
    CHECK_TRUE(lh_json_check(s, 2 * deep, err, sizeof(err)) == LH_ERR_PARSE &&
                   strstr(err, "deeper than 64"),
               "100000 [: %s", err);
    memset(s, '{', deep);
    CHECK_TRUE(lh_json_check(s, deep, err, sizeof(err)) == LH_ERR_PARSE, "100000 {: %s", err);
    free(s);
  }
  /* many keys: the duplicate check is not quadratic (200000 keys, one repeated at the end) */
  size_t nk = 200000, cap = nk * 16 + 64, n = 0;
  char* big = malloc(cap);
  if (big) {
    big[n++] = '{';
    for (size_t k = 0; k < nk; k++) n += (size_t)snprintf(big + n, cap - n, "\"k%zu\": 1, ", k);
    n += (size_t)snprintf(big + n, cap - n, "\"k7\": 2}");
    CHECK_TRUE(lh_json_check(big, n, err, sizeof(err)) == LH_ERR_PARSE &&
                   strstr(err, "k7: key given twice"),
               "many keys: %s", err);
    n -= strlen(", \"k7\": 2}"); /* the same object without the repeated key */
    big[n++] = '}';
    CHECK_TRUE(lh_json_check(big, n, err, sizeof(err)) == LH_OK, "many keys ok: %s", err);
    free(big);
  }
  return check_summary("test_json_check");
}
