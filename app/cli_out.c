/* SPDX-License-Identifier: MIT */
/* The lighthill command-line tool's files (see cli.h): outputs resolved, then written by the
 * library (lh_output_open: a temporary file renamed over the target, removed here on a fatal
 * signal), and standard output's end. */
#include "cli.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- temporary files removed on a fatal signal --------------------------------------------- */

#define CLI_MAXTMP 8
static char tmp_paths[CLI_MAXTMP][CLI_PATHMAX + 64];
static volatile sig_atomic_t tmp_used[CLI_MAXTMP];

void cli_tmp_register(const char* path) {
  for (int k = 0; k < CLI_MAXTMP; k++)
    if (!tmp_used[k]) {
      snprintf(tmp_paths[k], sizeof(tmp_paths[k]), "%s", path);
      tmp_used[k] = 1;
      return;
    }
}

void cli_tmp_unregister(const char* path) {
  for (int k = 0; k < CLI_MAXTMP; k++)
    if (tmp_used[k] && !strcmp(tmp_paths[k], path)) tmp_used[k] = 0;
}

static void on_fatal_signal(int sig) {
  for (int k = 0; k < CLI_MAXTMP; k++)
    if (tmp_used[k]) unlink(tmp_paths[k]); /* async-signal-safe */
  signal(sig, SIG_DFL);
  raise(sig);
}

void cli_signals_install(void) {
  static const int sigs[] = {SIGTERM, SIGINT, SIGHUP, SIGXFSZ, SIGPIPE};
  for (size_t k = 0; k < sizeof(sigs) / sizeof(sigs[0]); k++) {
    struct sigaction sa;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_fatal_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(sigs[k], &sa, NULL);
  }
}

/* ---- outputs -------------------------------------------------------------------------------- */

int cli_out_resolve(const char* cmd, const char* opt, const char* path, char* res, size_t n) {
  const char* o = opt ? opt : "output";
  if (!path || !path[0]) {
    cli_error(cmd, "%s: the file name is empty", o);
    return CLI_EXIT_USAGE;
  }
  if (strlen(path) >= CLI_PATHMAX) {
    cli_error(cmd, "%s: the file name is too long (%zu bytes, at most %d)", o, strlen(path),
              CLI_PATHMAX - 1);
    return CLI_EXIT_USAGE;
  }
  if (cli_is_stdout(path)) { /* standard output: cli_out_open writes there */
    snprintf(res, n, "-");
    return cli_output_add(cmd, opt, "-");
  }
  char buf[PATH_MAX + 1], dir[CLI_PATHMAX];
  struct stat sb;
  const char* base = NULL;
  int st = stat(path, &sb), err = errno;
  if (st != 0 && err == ENOENT && lstat(path, &sb) == 0 && !S_ISLNK(sb.st_mode)) {
    /* created between the two calls (another process's output): look again */
    st = stat(path, &sb);
    err = errno;
  }
  if (st == 0) { /* it exists: follow symlinks to the file itself */
    if (!S_ISREG(sb.st_mode)) {
      cli_error(cmd,
                "%s: '%s' is %s: outputs are written to a temporary file and renamed over the "
                "target, so only a regular file (or a new name) can be one",
                o, path, lh_file_kind((unsigned)sb.st_mode));
      return CLI_EXIT_USAGE;
    }
    if (!realpath(path, buf)) {
      cli_error(cmd, "%s: cannot resolve '%s': %s", o, path, strerror(errno));
      return CLI_EXIT_USAGE;
    }
  } else if (err != ENOENT) {
    cli_error(cmd, "%s: cannot write '%s': %s", o, path, strerror(err));
    return CLI_EXIT_USAGE;
  } else {
    if (lstat(path, &sb) == 0 && S_ISLNK(sb.st_mode)) {
      cli_error(cmd, "%s: '%s' is a symbolic link to a file that does not exist", o, path);
      return CLI_EXIT_USAGE;
    }
    const char* slash = strrchr(path, '/');
    base = slash ? slash + 1 : path;
    if (!base[0] || !strcmp(base, ".") || !strcmp(base, "..")) {
      cli_error(cmd, "%s: '%s' names a directory, not a file", o, path);
      return CLI_EXIT_USAGE;
    }
    if (!slash)
      snprintf(dir, sizeof(dir), ".");
    else if (slash == path)
      snprintf(dir, sizeof(dir), "/");
    else
      snprintf(dir, sizeof(dir), "%.*s", (int)(slash - path), path);
    if (!realpath(dir, buf) || stat(buf, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
      cli_error(cmd, "%s: cannot write '%s': the directory '%s' %s", o, path, dir,
                errno == ENOENT ? "does not exist" : strerror(errno ? errno : ENOTDIR));
      return CLI_EXIT_USAGE;
    }
  }
  /* the directory the temporary file goes to must be writable */
  char full[PATH_MAX + CLI_PATHMAX + 2];
  if (base)
    snprintf(full, sizeof(full), "%s%s%s", buf, strcmp(buf, "/") ? "/" : "", base);
  else
    snprintf(full, sizeof(full), "%s", buf);
  if (strlen(full) >= n || strlen(full) >= CLI_PATHMAX) {
    cli_error(cmd, "%s: the file name '%s' is too long once resolved", o, path);
    return CLI_EXIT_USAGE;
  }
  snprintf(dir, sizeof(dir), "%s", full);
  char* ls = strrchr(dir, '/');
  if (ls == dir)
    dir[1] = 0;
  else if (ls)
    *ls = 0;
  if (access(dir, W_OK | X_OK) != 0) {
    cli_error(cmd, "%s: cannot write '%s': the directory '%s' is not writable: %s", o, path, dir,
              strerror(errno));
    return CLI_EXIT_USAGE;
  }
  snprintf(res, n, "%s", full);
  return cli_output_add(cmd, opt, res); /* never one of the inputs */
}

int cli_same_file(const char* a, const char* b) {
  if (cli_is_stdout(a) || cli_is_stdout(b)) return cli_same_stdout(a, b);
  if (!strcmp(a, b)) return 1;
  struct stat sa, sb;
  return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

int cli_outs_distinct(const char* cmd, int n, const char* const* opts, const char* const* paths) {
  char r[8][CLI_PATHMAX];
  for (int i = 0; i < n && i < 8; i++) {
    if (!paths[i]) {
      r[i][0] = 0;
      continue;
    }
    int rc = cli_out_resolve(cmd, opts[i], paths[i], r[i], sizeof(r[i]));
    if (rc) return rc;
    for (int j = 0; j < i; j++)
      if (r[j][0] && cli_same_file(r[i], r[j])) {
        cli_error(cmd, "%s and %s name the same file ('%s'): give two different files", opts[j],
                  opts[i], r[i]);
        return CLI_EXIT_USAGE;
      }
  }
  return 0;
}

/* The library's temporary files (lh_output_open, the sweep store's): removed on a fatal signal. */
void cli_on_temp(void* user, const char* tmp, int live) {
  (void)user;
  if (live)
    cli_tmp_register(tmp);
  else
    cli_tmp_unregister(tmp);
}

/* (room for the library's messages: two paths and the reason) */
#define CLI_ERRMAX (2 * CLI_PATHMAX + 512)

int cli_out_open(const char* cmd, cliOut* o, const char* path) {
  memset(o, 0, sizeof(*o));
  o->tmp = "";
  int rc = cli_out_resolve(cmd, NULL, path, o->path, sizeof(o->path));
  if (rc) return rc;
  if (!strcmp(o->path, "-")) { /* standard output: written as it comes, no temporary file */
    o->f = stdout;
    return 0;
  }
  char err[CLI_ERRMAX];
  if (lh_output_open(o->path, cli_on_temp, NULL, &o->out, err, sizeof(err)) != LH_OK) {
    cli_error(cmd, "%s", err);
    return CLI_EXIT_FAIL;
  }
  o->f = lh_output_stream(o->out);
  o->tmp = lh_output_temp(o->out);
  return 0;
}

/* 1 once a failed write to stdout was reported (cli_stdout_finish then says it no more). */
static int stdout_error_said;

int cli_out_commit(const char* cmd, cliOut* o) {
  if (o->f == stdout) { /* flushed here, closed at exit (cli_stdout_finish) */
    o->f = NULL;
    errno = 0;
    if (fflush(stdout) != 0 || ferror(stdout)) {
      const int e = errno;
      cli_error(cmd, "error writing the output to stdout%s%s", e ? ": " : "", e ? strerror(e) : "");
      stdout_error_said = 1;
      return CLI_EXIT_FAIL;
    }
    return 0;
  }
  lhOutput* out = o->out; /* (ended and freed by the commit, whatever its result) */
  o->out = NULL;
  o->f = NULL;
  o->tmp = "";
  char err[CLI_ERRMAX];
  if (lh_output_commit(out, err, sizeof(err)) != LH_OK) {
    cli_error(cmd, "%s", err);
    return CLI_EXIT_FAIL;
  }
  return 0;
}

void cli_out_abort(cliOut* o) {
  /* (what was written to stdout stays written) */
  lh_output_abort(o->out);
  o->out = NULL;
  o->f = NULL;
  o->tmp = "";
}

/* ---- stdout --------------------------------------------------------------------------------- */

void cli_std_fds(void) {
  for (int fd = 0; fd <= 2; fd++)
    if (fcntl(fd, F_GETFD) < 0 && errno == EBADF) {
      /* a closed descriptor: put /dev/null there read-only, so that writes to a closed stdout
       * fail (and are reported) instead of landing in the next file opened */
      int nfd = open("/dev/null", O_RDONLY);
      if (nfd >= 0 && nfd != fd) close(nfd);
    }
}

int cli_stdout_finish(const char* cmd) {
  int bad = ferror(stdout);
  errno = 0;
  if (fflush(stdout) != 0) bad = 1;
  int e = errno;
  if (fclose(stdout) != 0) bad = 1, e = e ? e : errno;
  if (bad) {
    if (!stdout_error_said)
      cli_error(cmd, "error writing the results to stdout%s%s", e ? ": " : "",
                e ? strerror(e) : "");
    return CLI_EXIT_FAIL;
  }
  return 0;
}
