/* SPDX-License-Identifier: MIT */
/* lighthill files: models (JSON, docs/model-format.md) and recordings (docs/file-formats.md).
 * The sweep files are lighthill/sweep_store.h's. */
#ifndef LIGHTHILL_IO_H
#define LIGHTHILL_IO_H

#include <stdio.h>

#include "lighthill/experiments.h"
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
/* The model as a JSON model file: the keys its spec gives and every value that differs from its
 * default rule (docs/model-format.md, Writing), each number written so that loading it back is
 * bitwise identical. Returns a malloc'd string the caller frees (lh_free), or NULL when out of
 * memory. */
char* lh_model_to_json(const lhModel* m);

/* A copy of the model `in` with n numeric values of its model file set: keys[k] is a key of the
 * file (docs/model-format.md) as group.key ("fluid.cd", "motor.torque_limit": the one value;
 * "segment.length": every item) or group.key[i] (item i from 0, head to tail: "segment.length[7]",
 * the tail fin of AmphiBot III), in the key's unit; a key the model's file leaves out at its
 * default (fluid.gravity, motor.speed_limit, segment.width, inertia_x, inertia_y, volume) is set
 * too, its other items keeping their values (a volume the neutral mass / density). The keys set
 * join the model's spec; those it leaves to their default rules are derived again from the new
 * values (a segment's length moves the joints behind it unless their offsets were given;
 * docs/api.md, Spec and compiled model): out is the model of the file edited by hand, bit for bit,
 * validated and finalized. A value that breaks a rule gets LH_ERR_MODEL with a message naming the
 * key ("segment.mass[3]: ..."). LH_ERR_ARG for a key the file format does not have, one that is
 * not numbers (joint.axis, segment.centre_of_buoyancy, motor.saturate, fluid.terms), the gait's
 * and the modules' keys (which are not model values), and a group the model has no items for;
 * LH_ERR_NOMEM. in and out may be the same model; out must have in's layout (lh_model_copy(in)
 * has; LH_ERR_ARG otherwise). On failure out is untouched. */
int lh_model_set_values(const lhModel* in, int n, const char* const* keys, const double* values,
                        lhModel* out, char* err, size_t errlen);

/* The value of a numeric key of the model's file (docs/model-format.md), in the key's unit
 * (degrees for the gait's *_deg keys): group.key for a key of one value ("fluid.cd",
 * "gait.freq") or of items that all agree, group.key[i] for item i from the head
 * ("segment.length[7]"). Keys and refusals as lh_model_set_values (which reads the same table),
 * except that the gait's keys can be read; LH_ERR_ARG for a per-item key whose items differ
 * given without [i]. */
int lh_model_get_value(const lhModel* m, const char* key, double* value, char* err, size_t errlen);

/* Strict JSON: LH_OK when text[0..len) is exactly one RFC 8259 JSON value with whitespace
 * around it (a leading UTF-8 byte order mark is allowed): valid UTF-8, no NUL byte (nor an
 * escaped one, \u0000, in a key or string: cJSON would end the string there), no control
 * character inside a string, numbers in the strict grammar (no 022, 5., +1, .5, inf), nesting at
 * most 64 levels deep, no object with the same key twice. Otherwise LH_ERR_PARSE and err gets
 * "LINE: column COL: [PATH: ]what is wrong" (so that "FILE:" + err reads like the loader's other
 * messages; PATH as in segment.mass[2]). Bounded: no recursion, memory linear in the keys. */
int lh_json_check(const char* text, size_t len, char* err, size_t errlen);

/* ---- recordings (docs/file-formats.md, Recordings) ---- */

/* A recorded run as its recording JSON describes it: what lh_record filled (rec) and the run's
 * context. */
typedef struct lhRecordingInfo {
  const char* model;                            /* the model's name */
  double body_length;                           /* m (lhModel.total_length) */
  double freq_hz, amp_deg, waves, turn, ramp_s; /* the gait (amp in degrees) */
  int cpg;                                      /* its controller: 1 the CPG, 0 the law */
  double dt, duration, t_end;                   /* s: the run's step and length, where it ended */
  double fps;                                   /* frames per second of playback */
  double speed;           /* the run's speed, m/s; NaN without a full period (status "short") */
  const lhRecording* rec; /* the frames (n, np, t, x, y, z, thrust) and the periods */
} lhRecordingInfo;

/* The recording JSON of n >= 1 runs (n > 1: {"format", "version", "runs": [...]}), one top-level
 * key a line, every '<' written \u003c (it can sit in a <script> element): the text lighthill
 * view embeds and writes, lighthill animate renders and lighthill.animate.to_json returns.
 * exact = 0: times, coordinates and the periods with 6 significant digits, thrusts with 5 (the
 * CLI's: a page of 25 frames a second stays small); exact = 1: every number the shortest text
 * that reads back the same. A malloc'd text (*len its length, len may be NULL) the caller frees,
 * or NULL (out of memory, or a run without its recording's arrays or with a stride below np). */
char* lh_recording_json(const lhRecordingInfo* runs, int n, int exact, size_t* len);

/* ---- text files: how lighthill writes and reads them (the CLI's outputs, the sweep store's) ----
 * docs/api.md, Text files. */

/* An output being written: a temporary file in the target's directory, "<path>.tmp.<pid>"
 * ("<the name cut short>~<k>.tmp.<pid>" where that would be too long a name, so that every name
 * legal for the target is legal for it; created O_EXCL, never through a symbolic link), renamed
 * over path by lh_output_commit: the target is its old self or the whole new file, never a part.
 * path should be resolved (absolute, symbolic links followed: realpath). */
typedef struct lhOutput lhOutput;
/* on_temp (may be NULL) hears of the temporary file (user, its name, live): live 1 before it is
 * created, 0 once it is gone (renamed or removed); a program that removes it on a fatal signal
 * keeps the name from there (the CLI does). */
typedef void (*lhTempFn)(void* user, const char* tmp, int live);
/* Create the temporary file of path: *out the output to write (lh_output_stream), which
 * lh_output_commit or lh_output_abort ends and frees. LH_OK; LH_ERR_IO, "cannot write 'TMP':
 * why", when it cannot be created; LH_ERR_NOMEM; LH_ERR_ARG (path or out NULL, path of 4096
 * bytes or more). *out NULL on failure. */
int lh_output_open(const char* path, lhTempFn on_temp, void* user, lhOutput** out, char* err,
                   size_t errlen);
/* The stream to write the output to, and the temporary file's name (another program may write
 * that file instead: lighthill animate's renderer). */
FILE* lh_output_stream(const lhOutput* o);
const char* lh_output_temp(const lhOutput* o);
/* Flush, close and rename the temporary file over the target, and free o (whatever the result).
 * LH_OK; LH_ERR_IO, the temporary file removed, when a write failed ("error writing 'PATH':
 * why": a full disk, a file too large), the target became something other than a regular file
 * during the run ("'PATH' became a directory during the run: not replaced") or the rename
 * failed. */
int lh_output_commit(lhOutput* o, char* err, size_t errlen);
/* Close and remove the temporary file, the target untouched, and free o (NULL: nothing). */
void lh_output_abort(lhOutput* o);
/* The whole output at once: len bytes of text written to path through its temporary file
 * (lh_output_open, lh_output_commit; their statuses and messages). */
int lh_output_write(const char* path, const char* text, size_t len, lhTempFn on_temp, void* user,
                    char* err, size_t errlen);

/* Read a whole regular file (symbolic links followed) of at most limit bytes, never blocking (a
 * FIFO is refused without waiting for a writer): *text a malloc'd copy with a NUL after its *len
 * bytes, which the caller frees (lh_free). LH_OK; LH_ERR_IO when it does not exist or cannot be
 * read, LH_ERR_ARG when it is not a regular file or is larger than limit, LH_ERR_NOMEM; err gets
 * the reason alone ("No such file or directory", "it is a directory", "it is larger than the
 * limit of N bytes (M MiB)"), for a message that names the file as its caller calls it. *text
 * NULL and *len 0 on failure. */
int lh_text_read(const char* path, size_t limit, char** text, size_t* len, char* err,
                 size_t errlen);
/* What a file that is not a regular one is, for messages: "a directory", "a character device",
 * "a block device", "a FIFO", "a socket", else "not a regular file" (mode: stat's st_mode). */
const char* lh_file_kind(unsigned mode);

/* v as the shortest %.Ng (N = 15, 16, 17) that reads back as exactly v (0.0005, not
 * 0.00050000000000000001): the text of every exact number lighthill writes. buf of n >= 32
 * bytes. */
void lh_format_exact(double v, char* buf, size_t n);

/* Print a cJSON tree and a newline as lighthill prints JSON: `{"a": 1, "b": [1, 2]}` (", " and
 * ": " between items), one top-level member a line when lines is 1; numbers as lh_format_exact
 * writes them (null when not finite), raw items (cJSON_CreateRaw) as their text, strings escaped
 * by cJSON. For programs that build their JSON with cJSON: the libcjson this library links (the
 * tree is read through cJSON's struct). 0, or -1 when root is NULL or a write failed. */
struct cJSON;
int lh_json_print(FILE* f, const struct cJSON* root, int lines);

#ifdef __cplusplus
}
#endif
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility pop
#endif
#endif
