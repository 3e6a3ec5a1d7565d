/* SPDX-License-Identifier: MIT */
/* The model file reader's helpers (model_parse.c): where a key path is in the source text, messages
 * "FILE:LINE: KEY: rule", and reading typed values. Internal to src/io. */
#ifndef LH_IO_MODEL_PARSE_H
#define LH_IO_MODEL_PARSE_H

#include "lighthill/lighthill.h"
#include "model_keys.h"

#include <cjson/cJSON.h>

#include <stdarg.h>
#include <stddef.h>

/* ---- where a key path is in the source text ------------------------------------------------ */

typedef struct Step {
  const char* key; /* object member, or NULL: array element */
  int index;       /* array index, or which occurrence of key (0: the first) */
} Step;

#define MAXDEPTH 6

typedef struct Ctx {
  const char* text; /* the source, NUL-free */
  size_t len;
  char file[160]; /* the file name as shown in messages */
  char* err;
  size_t errlen;
  Step path[MAXDEPTH];
  int depth;
  struct {
    const char* group; /* NULL: top level */
    const char* key;
    int given; /* GIVEN_SCALAR or GIVEN_ARRAY */
  } given[64]; /* the numeric keys the file gives, and how (for messages) */
  int ngiven;
} Ctx;

enum { GIVEN_NONE = 0, GIVEN_SCALAR = 1, GIVEN_ARRAY = 2 };

int jp_is_ws(char ch);
size_t jp_skip_ws(const char* t, size_t n, size_t p);
size_t jp_skip_string(const char* t, size_t n, size_t p);
size_t jp_skip_value(const char* t, size_t n, size_t p);
size_t jp_start_of(const char* t, size_t n);
size_t jp_locate(const char* t, size_t n, const Step* path, int depth);
long jp_line_of(const char* t, size_t n, size_t off);
void jp_show_key(char* out, size_t outlen, const char* key);
void jp_path_str(char* out, size_t outlen, const Step* path, int depth);
int jp_vfail_at(Ctx* c, int code, const Step* path, int depth, const char* fmt, va_list ap);
int jp_fail(Ctx* c, const char* fmt, ...);
int jp_fail_key(Ctx* c, const char* key, int occ, const char* fmt, ...);
int jp_fail_elem(Ctx* c, const char* key, int idx, const char* fmt, ...);
void jp_push(Ctx* c, const char* key);
void jp_pop(Ctx* c);
const char* jp_type_name(const cJSON* v);
size_t jp_edit_distance(const char* a, const char* b);
int jp_check_keys(Ctx* c, const cJSON* obj, const char* const* allowed);
const cJSON* jp_member(const cJSON* obj, const char* key);
void jp_note_given(Ctx* c, const char* key, int given);
int jp_how_given(const Ctx* c, const char* group, const char* key);
int jp_get_per(Ctx* c, const cJSON* obj, lhModel* m, int row, int required, const char* items);
int jp_get_num(Ctx* c, const cJSON* obj, const char* key, int required, double def, double* out,
               int* given);
int jp_get_int(Ctx* c, const cJSON* obj, const char* key, int required, int def, int* out);
int jp_get_obj(Ctx* c, const cJSON* root, const char* key, int required, const cJSON** out);
int jp_get_vec3(Ctx* c, const cJSON* v, const char* key, int idx, double out[3]);
int jp_is_vec3(const cJSON* v);
int jp_get_vec3_per(Ctx* c, const cJSON* obj, const char* key, int n, const char* items,
                    double (*out)[3], int* given);
int jp_axis_of(Ctx* c, const cJSON* e, const char* key, int idx, double out[3]);
int jp_get_axes(Ctx* c, const cJSON* obj, int n, const char* items, double (*out)[3], int* given);
size_t jp_bad_text(const unsigned char* s, size_t n, int* is_control);
void jp_set_file(Ctx* c, const char* filename);
int jp_plain_fail(Ctx* c, int code, long line, const char* fmt, ...);

#endif
