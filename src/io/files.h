/* SPDX-License-Identifier: MIT */
/* The library's file and JSON-text helpers (internal; src/io/files.c): whole-file reads that
 * never block, outputs written to a temporary file renamed over the target, JSON printed as the
 * CLI prints it. Every function returns a status and fills a message; none prints. The public
 * face of these (lh_output_*, lh_text_read, lh_format_exact, lh_json_print) is in
 * lighthill/io.h. */
#ifndef LH_IO_FILES_H
#define LH_IO_FILES_H

#include <cjson/cJSON.h>
#include <stddef.h>
#include <stdio.h>

#include "lighthill/io.h"

#define LH_PATHMAX 4096 /* longest path (bytes, with the NUL) */

/* Read a whole regular file (after following symlinks) of at most limit bytes, never blocking
 * (O_NONBLOCK). 0 ok (*buf malloc'd, NUL-terminated); 1 it does not exist; -1 an I/O error; -2 it
 * is not a regular file or is too large; -3 out of memory. why gets the reason (lh_text_read,
 * public, is this with an lhStatus). */
int lh_file_read(const char* path, size_t limit, char** buf, size_t* len, char* why, size_t wn);
/* write all n bytes (retrying on EINTR): 0, or -1 with errno set */
int lh_write_all(int fd, const char* p, size_t n);

/* An output written to "<path>.tmp.<pid>" ("<the name cut short>~<k>.tmp.<pid>" where that would
 * be too long a name; created O_EXCL), renamed over path on commit. on_temp (may be NULL) hears
 * of the temporary file's creation (1) and its end (0). The public lhOutput (lh_output_open) is
 * one of these, allocated. */
typedef struct lhOutput {
  FILE* f;
  char path[LH_PATHMAX];
  char tmp[LH_PATHMAX + 64];
  void (*on_temp)(void* user, const char* tmp, int live);
  void* user;
} lhAtomicOut;
/* LH_OK, or LH_ERR_IO ("cannot write 'TMP': why") */
int lh_atomic_open(lhAtomicOut* o, const char* path, void (*on_temp)(void*, const char*, int),
                   void* user, char* err, size_t errlen);
/* fflush + fclose + rename: LH_OK, or LH_ERR_IO (the temporary file removed) */
int lh_atomic_commit(lhAtomicOut* o, char* err, size_t errlen);
void lh_atomic_abort(lhAtomicOut* o); /* fclose + remove the temporary file */

/* v as a JSON number in lh_format_exact's text (a raw item), null when not finite; with a printf
 * format. */
cJSON* lh_json_exact(double v);
cJSON* lh_json_fmt(const char* fmt, double v);
/* root printed as lh_json_print prints it into a malloc'd text (*len its length, may be NULL); NULL
 * when out of memory */
char* lh_json_text(const cJSON* root, int lines, size_t* len);

#endif
