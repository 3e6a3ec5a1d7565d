/* SPDX-License-Identifier: MIT */
/* lighthill model files (JSON, docs/model-format.md). */
#ifndef LIGHTHILL_IO_H
#define LIGHTHILL_IO_H

#include "lighthill/lighthill.h"
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility push(default)
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Most modules a model file may have ("modules.count", or entries of "modules.kind"): a bound
 * against unbounded allocation, far above any robot (docs/model-format.md). */
#define LH_FILE_MAXMOD 100000
/* Parse a model from JSON text of len bytes; filename is only used in messages (may be NULL).
 * *out gets a new model sized to the file's modules, finalized (lh_model_free it), or NULL on
 * failure, when err names the file, the key (line where possible) and the rule broken. Returns
 * LH_OK, LH_ERR_PARSE, LH_ERR_MODEL, LH_ERR_NOMEM or LH_ERR_ARG (out NULL). Never exits, never
 * crashes. */
int lh_model_load_json(const char* text, size_t len, const char* filename, lhModel** out, char* err,
                       size_t errlen);
/* Read and parse a model file: a regular file (symbolic links followed) of at most 16 MiB.
 * LH_ERR_IO if it cannot be opened or read, or is a directory, FIFO, device or socket (refused
 * before any read, without blocking); LH_ERR_PARSE if larger (refused without reading it). */
int lh_model_load_file(const char* path, lhModel** out, char* err, size_t errlen);
/* The model as a JSON model file (every value written so that loading it back is bitwise
 * identical). Returns a malloc'd string the caller frees, or NULL when out of memory. */
char* lh_model_to_json(const lhModel* m);

/* A copy of the model `in` with n numeric values of its model file set: keys[k] is a key of the
 * file (docs/model-format.md) as group.key ("fluid.cd", "motor.torque_limit": the one value;
 * "segment.length": every item) or group.key[i] (item i from 0, head to tail: "segment.length[7]",
 * the tail fin of AmphiBot III); a key the model's file leaves out at its default (fluid.gravity,
 * motor.speed_limit, segment.width, inertia_x, inertia_y, volume) is set too, its other items
 * keeping their values (a volume the neutral mass / density). The result is the file with those
 * values, bit for bit, loaded again: out is validated and finalized like any loaded model, and a
 * value that breaks a rule gets LH_ERR_MODEL with the loader's message naming the key. LH_ERR_ARG
 * for a key the file format does not have, one that is not numbers (joint.axis,
 * segment.centre_of_buoyancy, motor.saturate, fluid.terms), the gait's and the modules' keys
 * (which are not model values), and a group the model has no items for; LH_ERR_NOMEM. in and
 * out may be the same model; out must have in's layout (lh_model_copy(in) has; LH_ERR_ARG
 * otherwise). Refused: out bitwise unchanged. */
int lh_model_set_values(const lhModel* in, int n, const char* const* keys, const double* values,
                        lhModel* out, char* err, size_t errlen);

/* Strict JSON: LH_OK when text[0..len) is exactly one RFC 8259 JSON value with whitespace
 * around it (a leading UTF-8 byte order mark is allowed): valid UTF-8, no NUL byte (nor an
 * escaped one, \u0000, in a key or string: cJSON would end the string there), no control
 * character inside a string, numbers in the strict grammar (no 022, 5., +1, .5, inf), nesting at
 * most 64 levels deep, no object with the same key twice. Otherwise LH_ERR_PARSE and err gets
 * "LINE: column COL: [PATH: ]what is wrong" (so that "FILE:" + err reads like the loader's other
 * messages; PATH as in segment.mass[2]). Bounded: no recursion, memory linear in the keys. */
int lh_json_check(const char* text, size_t len, char* err, size_t errlen);

#ifdef __cplusplus
}
#endif
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility pop
#endif
#endif
