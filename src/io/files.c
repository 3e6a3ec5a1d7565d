/* SPDX-License-Identifier: MIT */
/* The library's file and JSON-text helpers (files.h): what the sweep store and the recording
 * writer share, and through lighthill/io.h (Text files) the CLI's outputs, inputs and JSON. */
#include "io/files.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lighthill/lighthill.h"

const char* lh_file_kind(unsigned mode) {
  const mode_t m = (mode_t)mode;
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

int lh_file_read(const char* path, size_t limit, char** buf, size_t* len, char* why, size_t wn) {
  *buf = NULL;
  *len = 0;
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC); /* never blocks on a FIFO */
  if (fd < 0) {
    snprintf(why, wn, "%s", strerror(errno));
    return errno == ENOENT ? 1 : -1;
  }
  struct stat sb;
  if (fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
    snprintf(why, wn, "it is %s",
             fstat(fd, &sb) == 0 ? lh_file_kind((unsigned)sb.st_mode) : strerror(errno));
    close(fd);
    return -2;
  }
  if ((unsigned long long)sb.st_size > limit) {
    snprintf(why, wn, "it is larger than the limit of %zu bytes (%zu MiB)", limit, limit >> 20);
    close(fd);
    return -2;
  }
  size_t cap = (size_t)sb.st_size + 1, n = 0;
  char* b = malloc(cap + 1);
  if (!b) {
    snprintf(why, wn, "out of memory");
    close(fd);
    return -3;
  }
  for (;;) { /* read one byte more than the size: the file may have grown */
    if (n == cap) {
      snprintf(why, wn, "it grew while being read");
      free(b);
      close(fd);
      return -1;
    }
    ssize_t r = read(fd, b + n, cap - n);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      snprintf(why, wn, "%s", strerror(errno));
      free(b);
      close(fd);
      return -1;
    }
    if (r == 0) break;
    n += (size_t)r;
  }
  close(fd);
  b[n] = 0;
  *buf = b;
  *len = n;
  return 0;
}

int lh_write_all(int fd, const char* p, size_t n) {
  while (n > 0) {
    ssize_t w = write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return -1;
    }
    p += w;
    n -= (size_t)w;
  }
  return 0;
}

/* ---- outputs: a temporary file renamed over the target --------------------------------------- */

/* The temporary file of the resolved output path, in its directory: "<path>.tmp.<pid>", or,
 * when that name would exceed the directory's name limit (NAME_MAX, or the path PATH_MAX),
 * "<the name cut short>~<k>.tmp.<pid>" (k counts this process's short names), so that every
 * name legal for the output is legal for its temporary file too. */
static void tmp_name(char* b, size_t n, const char* path) {
  static unsigned seq;
  const char* slash = strrchr(path, '/'); /* resolved: absolute */
  const size_t dl = slash ? (size_t)(slash - path) + 1 : 0;
  char dir[LH_PATHMAX], suf[64];
  if (dl)
    snprintf(dir, sizeof(dir), "%.*s", dl > 1 ? (int)dl - 1 : 1, path);
  else
    snprintf(dir, sizeof(dir), ".");
  long name_max = pathconf(dir, _PC_NAME_MAX);
  if (name_max <= 0) name_max = 255;
  const long avail = name_max < LH_PATHMAX - 1 - (long)dl ? name_max : LH_PATHMAX - 1 - (long)dl;
  const char* base = path + dl;
  snprintf(suf, sizeof(suf), ".tmp.%ld", (long)getpid());
  if ((long)(strlen(base) + strlen(suf)) <= avail) {
    snprintf(b, n, "%s%s", path, suf);
    return;
  }
  snprintf(suf, sizeof(suf), "~%u.tmp.%ld", ++seq, (long)getpid());
  long keep = avail - (long)strlen(suf);
  if (keep < 0) keep = 0;
  while (keep > 0 && ((unsigned char)base[keep] & 0xC0) == 0x80) keep--; /* whole UTF-8 chars */
  snprintf(b, n, "%.*s%.*s%s", (int)dl, path, (int)keep, base, suf);
}

static void tmp_gone(lhAtomicOut* o) {
  if (o->on_temp) o->on_temp(o->user, o->tmp, 0);
  o->tmp[0] = 0;
}

int lh_atomic_open(lhAtomicOut* o, const char* path, void (*on_temp)(void*, const char*, int),
                   void* user, char* err, size_t errlen) {
  memset(o, 0, sizeof(*o));
  o->on_temp = on_temp;
  o->user = user;
  snprintf(o->path, sizeof(o->path), "%s", path);
  tmp_name(o->tmp, sizeof(o->tmp), o->path);
  if (on_temp) on_temp(user, o->tmp, 1);
  int fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0 && errno == EEXIST) { /* left by a killed run of the same pid: ours to replace */
    struct stat sb;
    if (lstat(o->tmp, &sb) == 0 && S_ISREG(sb.st_mode) && unlink(o->tmp) == 0)
      fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  }
  if (fd < 0 || !(o->f = fdopen(fd, "w"))) {
    int e = errno;
    if (fd >= 0) close(fd), unlink(o->tmp);
    snprintf(err, errlen, "cannot write '%s': %s", o->tmp, strerror(e));
    tmp_gone(o);
    return LH_ERR_IO;
  }
  return LH_OK;
}

int lh_atomic_commit(lhAtomicOut* o, char* err, size_t errlen) {
  int bad = ferror(o->f), e = 0;
  if (fflush(o->f) != 0) bad = 1, e = errno;
  if (fclose(o->f) != 0) bad = 1, e = e ? e : errno;
  o->f = NULL;
  if (bad) {
    snprintf(err, errlen, "error writing '%s'%s%s", o->path, e ? ": " : "", e ? strerror(e) : "");
    lh_atomic_abort(o);
    return LH_ERR_IO;
  }
  struct stat sb; /* never rename over anything but a regular file (it may have changed) */
  if (lstat(o->path, &sb) == 0 && !S_ISREG(sb.st_mode)) {
    snprintf(err, errlen, "'%s' became %s during the run: not replaced", o->path,
             lh_file_kind((unsigned)sb.st_mode));
    lh_atomic_abort(o);
    return LH_ERR_IO;
  }
  if (rename(o->tmp, o->path) != 0) {
    snprintf(err, errlen, "cannot rename '%s' to '%s': %s", o->tmp, o->path, strerror(errno));
    lh_atomic_abort(o);
    return LH_ERR_IO;
  }
  tmp_gone(o);
  return LH_OK;
}

void lh_atomic_abort(lhAtomicOut* o) {
  if (o->f) fclose(o->f);
  o->f = NULL;
  if (o->tmp[0]) {
    remove(o->tmp);
    tmp_gone(o);
  }
}

/* ---- JSON text ------------------------------------------------------------------------------ */

void lh_format_exact(double v, char* b, size_t n) {
  for (int p = 15; p <= 17; p++) {
    snprintf(b, n, "%.*g", p, v);
    if (strtod(b, NULL) == v) return;
  }
}

cJSON* lh_json_exact(double v) {
  char b[40];
  if (!isfinite(v)) return cJSON_CreateNull();
  lh_format_exact(v, b, sizeof(b)); /* the shortest text that reads back as v */
  return cJSON_CreateRaw(b);
}

cJSON* lh_json_fmt(const char* fmt, double v) {
  char b[64];
  if (!isfinite(v)) return cJSON_CreateNull();
  snprintf(b, sizeof(b), fmt, v);
  return cJSON_CreateRaw(b);
}

static void json_string(FILE* f, const char* s) {
  cJSON* t = cJSON_CreateString(s ? s : "");
  char* p = t ? cJSON_PrintUnformatted(t) : NULL;
  fputs(p ? p : "\"\"", f);
  free(p);
  cJSON_Delete(t);
}

static void json_item(FILE* f, const cJSON* it, int depth, int lines) {
  if (cJSON_IsRaw(it)) {
    fputs(it->valuestring, f);
  } else if (cJSON_IsNumber(it)) {
    char b[40];
    lh_format_exact(it->valuedouble, b, sizeof(b));
    fputs(isfinite(it->valuedouble) ? b : "null", f);
  } else if (cJSON_IsString(it)) {
    json_string(f, it->valuestring);
  } else if (cJSON_IsTrue(it)) {
    fputs("true", f);
  } else if (cJSON_IsFalse(it)) {
    fputs("false", f);
  } else if (cJSON_IsArray(it) || cJSON_IsObject(it)) {
    const int obj = cJSON_IsObject(it), nl = lines && depth == 0 && obj;
    fputc(obj ? '{' : '[', f);
    if (nl) fputs("\n  ", f);
    int first = 1;
    for (const cJSON* c = it->child; c; c = c->next) {
      if (!first) fputs(nl ? ",\n  " : ", ", f);
      first = 0;
      if (obj) {
        json_string(f, c->string);
        fputs(": ", f);
      }
      json_item(f, c, depth + 1, lines);
    }
    if (nl) fputs("\n", f);
    fputc(obj ? '}' : ']', f);
  } else {
    fputs("null", f);
  }
}

int lh_json_print(FILE* f, const cJSON* root, int lines) {
  if (!root) return -1;
  json_item(f, root, 0, lines);
  fputc('\n', f);
  return ferror(f) ? -1 : 0;
}

char* lh_json_text(const cJSON* root, int lines, size_t* len) {
  char* text = NULL;
  size_t n = 0;
  FILE* f = open_memstream(&text, &n);
  int bad = !f || lh_json_print(f, root, lines);
  if (f && fclose(f) != 0) bad = 1;
  if (bad) {
    free(text);
    return NULL;
  }
  if (len) *len = n;
  return text;
}

/* ---- the public face (lighthill/io.h, Text files) ------------------------------------------- */

int lh_text_read(const char* path, size_t limit, char** text, size_t* len, char* err,
                 size_t errlen) {
  char why[512] = "";
  if (text) *text = NULL;
  if (len) *len = 0;
  if (!path || !text || !len) {
    if (err && errlen) snprintf(err, errlen, "read: no path or no place for the text");
    return LH_ERR_ARG;
  }
  const int r = lh_file_read(path, limit, text, len, why, sizeof(why));
  if (r && err && errlen) snprintf(err, errlen, "%s", why);
  return r == 0 ? LH_OK : r == -2 ? LH_ERR_ARG : r == -3 ? LH_ERR_NOMEM : LH_ERR_IO;
}

int lh_output_open(const char* path, lhTempFn on_temp, void* user, lhOutput** out, char* err,
                   size_t errlen) {
  if (out) *out = NULL;
  if (!path || !out || strlen(path) >= LH_PATHMAX) {
    if (err && errlen)
      snprintf(err, errlen, "output: %s",
               !path || !out ? "no path or no place for the output"
                             : "the path is too long (4096 bytes or more)");
    return LH_ERR_ARG;
  }
  lhOutput* o = malloc(sizeof(*o));
  if (!o) {
    if (err && errlen) snprintf(err, errlen, "cannot write '%s': out of memory", path);
    return LH_ERR_NOMEM;
  }
  char msg[2 * LH_PATHMAX + 256];
  const int st = lh_atomic_open(o, path, on_temp, user, msg, sizeof(msg));
  if (st) {
    if (err && errlen) snprintf(err, errlen, "%s", msg);
    free(o);
    return st;
  }
  *out = o;
  return LH_OK;
}

FILE* lh_output_stream(const lhOutput* o) {
  return o ? o->f : NULL;
}

const char* lh_output_temp(const lhOutput* o) {
  return o ? o->tmp : NULL;
}

int lh_output_commit(lhOutput* o, char* err, size_t errlen) {
  if (!o) {
    if (err && errlen) snprintf(err, errlen, "output: none to commit");
    return LH_ERR_ARG;
  }
  char msg[2 * LH_PATHMAX + 256];
  const int st = lh_atomic_commit(o, msg, sizeof(msg));
  if (st && err && errlen) snprintf(err, errlen, "%s", msg);
  free(o);
  return st;
}

void lh_output_abort(lhOutput* o) {
  if (!o) return;
  lh_atomic_abort(o);
  free(o);
}

int lh_output_write(const char* path, const char* text, size_t len, lhTempFn on_temp, void* user,
                    char* err, size_t errlen) {
  if (!text && len) {
    if (err && errlen) snprintf(err, errlen, "output: no text");
    return LH_ERR_ARG;
  }
  lhOutput* o;
  const int st = lh_output_open(path, on_temp, user, &o, err, errlen);
  if (st) return st;
  if (len) fwrite(text, 1, len, o->f); /* (a failed write is seen by the commit: ferror) */
  return lh_output_commit(o, err, errlen);
}
