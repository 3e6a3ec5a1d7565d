/* SPDX-License-Identifier: MIT */
/* Strict JSON (RFC 8259) validation, before cJSON (which is lenient) parses a text: see
 * lh_json_check in lighthill/io.h. One pass, no recursion: the nesting is an explicit stack of at
 * most LH_JSON_MAXDEPTH levels, and the keys of the open objects are kept (decoded) so that a key
 * given twice in one object is an error. */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lighthill/io.h"
#include "lighthill/lighthill.h"

#define LH_JSON_MAXDEPTH 64

typedef struct {
  size_t off, len; /* decoded key bytes in the arena */
  size_t pos;      /* where the key starts in the text */
} jKey;

typedef struct {
  char type;   /* '{' or '[' */
  size_t key0; /* first key of this object in keys[] */
  size_t arena0;
  long index; /* array: the index of the current element */
  size_t cur; /* object: the current key (index in keys[]), or (size_t)-1 */
} jLevel;

typedef struct {
  const unsigned char* s;
  size_t n, i;
  char* err;
  size_t errlen;
  jLevel st[LH_JSON_MAXDEPTH];
  int depth;
  jKey* keys;
  size_t nkeys, capkeys;
  char* arena;
  size_t narena, caparena;
  int oom;
  size_t key_nul; /* where the key being read has an escaped NUL, or (size_t)-1 */
} jP;

/* "LINE: column COL: " + the path of the value being read + what is wrong */
static int jfail(jP* p, size_t at, int with_path, const char* fmt, ...) {
  if (!p->err || !p->errlen) return LH_ERR_PARSE;
  long line = 1, col = 1;
  for (size_t k = 0; k < at && k < p->n; k++) {
    if (p->s[k] == '\n')
      line++, col = 1;
    else if ((p->s[k] & 0xC0) != 0x80) /* count characters, not UTF-8 continuation bytes */
      col++;
  }
  char path[200];
  size_t pl = 0;
  path[0] = 0;
  for (int d = 0; with_path && d < p->depth && pl + 40 < sizeof(path); d++) {
    const jLevel* L = &p->st[d];
    if (L->type == '[') {
      pl += (size_t)snprintf(path + pl, sizeof(path) - pl, "[%ld]", L->index);
    } else if (L->cur != (size_t)-1) {
      const jKey* k = &p->keys[L->cur];
      if (pl) path[pl++] = '.';
      for (size_t c = 0; c < k->len && pl + 10 < sizeof(path); c++) {
        unsigned char ch = (unsigned char)p->arena[k->off + c];
        if (ch >= 32 && ch != 127)
          path[pl++] = (char)ch;
        else /* as the text escapes it */
          pl += (size_t)snprintf(path + pl, sizeof(path) - pl, "\\u%04X", ch);
      }
      path[pl] = 0;
    }
  }
  char what[300];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof(what), fmt, ap);
  va_end(ap);
  snprintf(p->err, p->errlen, "%ld: column %ld: %s%s%s", line, col, path, pl ? ": " : "", what);
  return LH_ERR_PARSE;
}

static void skip_ws(jP* p) {
  while (p->i < p->n &&
         (p->s[p->i] == ' ' || p->s[p->i] == '\t' || p->s[p->i] == '\n' || p->s[p->i] == '\r'))
    p->i++;
}

/* The position to report for "the text ended": its last line, not the empty one after it. */
static size_t end_pos(const jP* p) {
  size_t e = p->n;
  while (e > 0 && (p->s[e - 1] == '\n' || p->s[e - 1] == '\r')) e--;
  return e < p->n ? e + 1 : e;
}

/* Length of the valid UTF-8 sequence at s[i] (lead byte >= 0x80), or 0. */
static int utf8_len(const unsigned char* s, size_t n, size_t i) {
  unsigned c = s[i];
  int len;
  unsigned lo = 0x80, hi = 0xBF;
  if (c >= 0xC2 && c <= 0xDF)
    len = 2;
  else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    if (c == 0xE0) lo = 0xA0; /* no overlong */
    if (c == 0xED) hi = 0x9F; /* no UTF-16 surrogates */
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    if (c == 0xF0) lo = 0x90; /* no overlong */
    if (c == 0xF4) hi = 0x8F; /* at most U+10FFFF */
  } else
    return 0;
  if (i + (size_t)len > n) return 0;
  if (s[i + 1] < lo || s[i + 1] > hi) return 0;
  for (int k = 2; k < len; k++)
    if (s[i + (size_t)k] < 0x80 || s[i + (size_t)k] > 0xBF) return 0;
  return len;
}

static int hex4(const unsigned char* s, unsigned* v) {
  *v = 0;
  for (int k = 0; k < 4; k++) {
    unsigned c = s[k], d;
    if (c >= '0' && c <= '9')
      d = c - '0';
    else if (c >= 'a' && c <= 'f')
      d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F')
      d = c - 'A' + 10;
    else
      return 0;
    *v = *v * 16 + d;
  }
  return 1;
}

static void arena_put(jP* p, const char* b, size_t k) {
  if (p->oom || k == 0) return; /* (nothing to keep: the arena may still be NULL) */
  if (p->narena + k > p->caparena) {
    size_t cap = p->caparena ? p->caparena : 256;
    while (cap < p->narena + k) cap *= 2;
    char* na = realloc(p->arena, cap);
    if (!na) {
      p->oom = 1;
      return;
    }
    p->arena = na;
    p->caparena = cap;
  }
  memcpy(p->arena + p->narena, b, k);
  p->narena += k;
}

/* A string at s[i] == '"'; when key, its decoded bytes go to the arena. An escaped NUL (\u0000)
 * is refused: the readers (cJSON) end a string at a NUL, so "reactive\u0000x" would read as
 * "reactive"; a key's is refused by the caller once the whole key is read, to name it. */
static int jstring(jP* p, int key) {
  p->i++;
  p->key_nul = (size_t)-1;
  for (;;) {
    if (p->i >= p->n)
      return jfail(p, end_pos(p), 0,
                   "JSON syntax error at the end of the file (a string is not closed)");
    unsigned c = p->s[p->i];
    if (c == '"') {
      p->i++;
      return LH_OK;
    }
    if (c < 0x20)
      return jfail(p, p->i, 1, "control character U+%04X inside a string (write it as \\u%04X)", c,
                   c);
    if (c == '\\') {
      if (p->i + 1 >= p->n)
        return jfail(p, end_pos(p), 0,
                     "JSON syntax error at the end of the file (a string is not closed)");
      unsigned e = p->s[p->i + 1];
      const char* simple = strchr("\"\\/bfnrt", (int)e);
      if (e && simple) {
        static const char out[] = "\"\\/\b\f\n\r\t";
        if (key) arena_put(p, &out[simple - "\"\\/bfnrt"], 1);
        p->i += 2;
        continue;
      }
      if (e != 'u')
        return jfail(p, p->i, 1, "invalid escape '\\%c' in a string",
                     e >= 32 && e < 127 ? (int)e : '?');
      unsigned u, u2;
      if (p->i + 6 > p->n || !hex4(p->s + p->i + 2, &u))
        return jfail(p, p->i, 1, "invalid \\u escape (four hex digits expected)");
      size_t at = p->i;
      p->i += 6;
      if (u >= 0xDC00 && u <= 0xDFFF)
        return jfail(p, at, 1, "unpaired UTF-16 surrogate \\u%04X", u);
      if (u >= 0xD800 && u <= 0xDBFF) {
        if (p->i + 6 > p->n || p->s[p->i] != '\\' || p->s[p->i + 1] != 'u' ||
            !hex4(p->s + p->i + 2, &u2) || u2 < 0xDC00 || u2 > 0xDFFF)
          return jfail(p, at, 1, "unpaired UTF-16 surrogate \\u%04X", u);
        p->i += 6;
        u = 0x10000 + ((u - 0xD800) << 10) + (u2 - 0xDC00);
      }
      if (u == 0) {
        if (!key)
          return jfail(p, at, 1,
                       "an escaped NUL (\\u0000) inside a string is not allowed (the string "
                       "would end there)");
        if (p->key_nul == (size_t)-1) p->key_nul = at;
      }
      if (key) {
        char b[4];
        size_t k;
        if (u < 0x80)
          b[0] = (char)u, k = 1;
        else if (u < 0x800)
          b[0] = (char)(0xC0 | (u >> 6)), b[1] = (char)(0x80 | (u & 0x3F)), k = 2;
        else if (u < 0x10000)
          b[0] = (char)(0xE0 | (u >> 12)), b[1] = (char)(0x80 | ((u >> 6) & 0x3F)),
          b[2] = (char)(0x80 | (u & 0x3F)), k = 3;
        else
          b[0] = (char)(0xF0 | (u >> 18)), b[1] = (char)(0x80 | ((u >> 12) & 0x3F)),
          b[2] = (char)(0x80 | ((u >> 6) & 0x3F)), b[3] = (char)(0x80 | (u & 0x3F)), k = 4;
        arena_put(p, b, k);
      }
      continue;
    }
    if (c >= 0x80) {
      int k = utf8_len(p->s, p->n, p->i);
      if (!k) return jfail(p, p->i, 1, "invalid UTF-8 byte 0x%02X inside a string", c);
      if (key) arena_put(p, (const char*)p->s + p->i, (size_t)k);
      p->i += (size_t)k;
      continue;
    }
    if (key) arena_put(p, (const char*)p->s + p->i, 1);
    p->i++;
  }
}

static int is_digit(unsigned c) {
  return c >= '0' && c <= '9';
}

static int jnumber(jP* p) {
  const size_t at = p->i;
  if (p->s[p->i] == '-') p->i++;
  if (p->i >= p->n || !is_digit(p->s[p->i]))
    return jfail(p, at, 1, "invalid number (a digit must follow '-')");
  if (p->s[p->i] == '0') {
    p->i++;
    if (p->i < p->n && is_digit(p->s[p->i]))
      return jfail(p, at, 1, "invalid number (no leading zeros: write 22, not 022)");
  } else
    while (p->i < p->n && is_digit(p->s[p->i])) p->i++;
  if (p->i < p->n && p->s[p->i] == '.') {
    p->i++;
    if (p->i >= p->n || !is_digit(p->s[p->i]))
      return jfail(p, at, 1, "invalid number (a digit must follow the '.': write 5.0, not 5.)");
    while (p->i < p->n && is_digit(p->s[p->i])) p->i++;
  }
  if (p->i < p->n && (p->s[p->i] == 'e' || p->s[p->i] == 'E')) {
    p->i++;
    if (p->i < p->n && (p->s[p->i] == '+' || p->s[p->i] == '-')) p->i++;
    if (p->i >= p->n || !is_digit(p->s[p->i]))
      return jfail(p, at, 1, "invalid number (digits must follow the exponent)");
    while (p->i < p->n && is_digit(p->s[p->i])) p->i++;
  }
  return LH_OK;
}

static int key_cmp(const void* a, const void* b, void* arena) {
  const jKey *x = a, *y = b;
  const char* ar = arena;
  size_t n = x->len < y->len ? x->len : y->len;
  int c = n ? memcmp(ar + x->off, ar + y->off, n) : 0; /* (empty keys: the arena may be NULL) */
  if (c) return c;
  if (x->len != y->len) return x->len < y->len ? -1 : 1;
  return x->pos < y->pos ? -1 : x->pos > y->pos;
}

/* qsort has no context argument in C11: a small merge sort over keys[lo, hi) */
static void key_sort(jKey* k, jKey* tmp, size_t n, const char* arena) {
  if (n < 2) return;
  size_t h = n / 2;
  key_sort(k, tmp, h, arena);
  key_sort(k + h, tmp, n - h, arena);
  size_t a = 0, b = h, o = 0;
  while (a < h && b < n) tmp[o++] = key_cmp(&k[a], &k[b], (void*)arena) <= 0 ? k[a++] : k[b++];
  while (a < h) tmp[o++] = k[a++];
  while (b < n) tmp[o++] = k[b++];
  memcpy(k, tmp, n * sizeof(jKey));
}

/* On closing an object: a key given twice is an error at its second occurrence. */
static int close_object(jP* p) {
  jLevel* L = &p->st[p->depth - 1];
  const size_t n = p->nkeys - L->key0;
  if (n > 1) {
    jKey* k = p->keys + L->key0;
    jKey* tmp = malloc(n * sizeof(jKey));
    if (!tmp) return jfail(p, p->i, 0, "out of memory");
    key_sort(k, tmp, n, p->arena);
    free(tmp);
    size_t worst = (size_t)-1;
    for (size_t a = 1; a < n; a++)
      if (k[a].len == k[a - 1].len &&
          (k[a].len == 0 || !memcmp(p->arena + k[a].off, p->arena + k[a - 1].off, k[a].len)) &&
          (worst == (size_t)-1 || k[a].pos < k[worst].pos))
        worst = a;
    if (worst != (size_t)-1) {
      /* report with this key as the current one */
      jKey dup = k[worst];
      p->keys[L->key0] = dup;
      L->cur = L->key0;
      return jfail(p, dup.pos, 1, "key given twice");
    }
  }
  p->nkeys = L->key0;
  p->narena = L->arena0;
  return LH_OK;
}

int lh_json_check(const char* text, size_t len, char* err, size_t errlen) {
  jP P;
  memset(&P, 0, sizeof(P));
  jP* p = &P;
  p->s = (const unsigned char*)text;
  p->n = text ? len : 0;
  p->err = err;
  p->errlen = errlen;
  if (err && errlen) err[0] = 0;
  const unsigned char* nul = p->n ? memchr(p->s, 0, p->n) : NULL;
  if (nul) return jfail(p, (size_t)(nul - p->s), 0, "a NUL byte (this is not a text file)");
  if (p->n >= 3 && p->s[0] == 0xEF && p->s[1] == 0xBB && p->s[2] == 0xBF) p->i = 3; /* BOM */
  skip_ws(p);
  if (p->i >= p->n) return jfail(p, 0, 0, "the text is empty (no JSON value)");
  int st = LH_OK;
  /* states: 'v' a value is expected, 'k' a key (or '}' when first), 'a' after a value */
  char state = 'v';
  int first = 1; /* the container just opened: its close is allowed */
  while (st == LH_OK) {
    skip_ws(p);
    if (p->oom) {
      st = jfail(p, p->i, 0, "out of memory");
      break;
    }
    if (p->i >= p->n) {
      if (state == 'a' && p->depth == 0) break;
      st = jfail(p, end_pos(p), 0,
                 "JSON syntax error at the end of the file (an object or array is not closed?)");
      break;
    }
    const size_t at = p->i;
    const unsigned c = p->s[p->i];
    if (state == 'a') {
      if (p->depth == 0) {
        st = jfail(p, at, 0, "text after the end of the top-level value");
        break;
      }
      jLevel* L = &p->st[p->depth - 1];
      if (c == ',') {
        p->i++;
        if (L->type == '[') {
          L->index++;
          state = 'v';
        } else
          state = 'k';
        first = 0;
      } else if ((c == ']' && L->type == '[') || (c == '}' && L->type == '{')) {
        p->i++;
        if (L->type == '{' && (st = close_object(p))) break;
        p->depth--;
        state = 'a';
      } else {
        st = jfail(p, at, 1, "expected ',' or '%c'", L->type == '[' ? ']' : '}');
      }
      continue;
    }
    if (state == 'k') {
      jLevel* L = &p->st[p->depth - 1];
      if (c == '}' && first) {
        p->i++;
        p->depth--;
        state = 'a';
        continue;
      }
      if (c != '"') {
        st = jfail(p, at, 1, "expected a key (a string in double quotes)");
        continue;
      }
      if (p->nkeys == p->capkeys) {
        size_t cap = p->capkeys ? 2 * p->capkeys : 64;
        jKey* nk = realloc(p->keys, cap * sizeof(jKey));
        if (!nk) {
          st = jfail(p, at, 0, "out of memory");
          continue;
        }
        p->keys = nk;
        p->capkeys = cap;
      }
      jKey* k = &p->keys[p->nkeys];
      k->off = p->narena;
      k->pos = at;
      if ((st = jstring(p, 1))) continue;
      k->len = p->narena - k->off;
      L->cur = p->nkeys++;
      if (p->key_nul != (size_t)-1) {
        st = jfail(p, p->key_nul, 1,
                   "an escaped NUL (\\u0000) in a key is not allowed (the key would end there)");
        continue;
      }
      skip_ws(p);
      if (p->i >= p->n || p->s[p->i] != ':') {
        st = p->i >= p->n ? jfail(p, end_pos(p), 0,
                                  "JSON syntax error at the end of the file (':' expected)")
                          : jfail(p, p->i, 1, "expected ':' after the key");
        continue;
      }
      p->i++;
      state = 'v';
      continue;
    }
    /* a value */
    if (c == ']' && first && p->depth > 0 && p->st[p->depth - 1].type == '[') {
      p->i++;
      p->depth--;
      state = 'a';
      continue;
    }
    first = 0;
    if (c == '{' || c == '[') {
      if (p->depth >= LH_JSON_MAXDEPTH) {
        st = jfail(p, at, 1, "nested deeper than %d levels", LH_JSON_MAXDEPTH);
        continue;
      }
      jLevel* L = &p->st[p->depth++];
      L->type = (char)c;
      L->index = 0;
      L->cur = (size_t)-1;
      L->key0 = p->nkeys;
      L->arena0 = p->narena;
      p->i++;
      state = c == '{' ? 'k' : 'v';
      first = 1;
      continue;
    }
    if (c == '"') {
      st = jstring(p, 0);
    } else if (c == '-' || is_digit(c)) {
      st = jnumber(p);
    } else if (p->n - p->i >= 4 && !memcmp(p->s + p->i, "true", 4)) {
      p->i += 4;
    } else if (p->n - p->i >= 5 && !memcmp(p->s + p->i, "false", 5)) {
      p->i += 5;
    } else if (p->n - p->i >= 4 && !memcmp(p->s + p->i, "null", 4)) {
      p->i += 4;
    } else {
      char near[20];
      size_t k = 0;
      for (size_t q = p->i; q < p->n && k < 12 && p->s[q] != '\n'; q++)
        near[k++] = p->s[q] >= 32 && p->s[q] < 127 ? (char)p->s[q] : '?';
      near[k] = 0;
      st = jfail(p, at, 1, "JSON syntax error near '%s' (a value expected)", near);
      continue;
    }
    if (st == LH_OK && p->i < p->n) {
      /* a literal or number must end at a delimiter: "truex", "1x", "0.5.5" */
      unsigned d = p->s[p->i];
      if (!(d == ',' || d == ']' || d == '}' || d == ' ' || d == '\t' || d == '\n' || d == '\r' ||
            d == ':'))
        st = jfail(p, p->i, 1, "JSON syntax error near '%c'", d >= 32 && d < 127 ? (int)d : '?');
    }
    state = 'a';
  }
  free(p->keys);
  free(p->arena);
  return st;
}
