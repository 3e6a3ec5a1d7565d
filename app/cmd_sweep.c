/* SPDX-License-Identifier: MIT */
/* lighthill sweep: a grid of gaits on all cores (or MPI ranks) into a resumable CSV (paper 5.3.1
 * forward, 5.3.2 turning; docs/reproduction.md): the options, the lock, the resume, the run and
 * the final file. The grid, the rows and the metadata are sweep_store.c's. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli.h"
#include "exp_common.h"
#include "lighthill/experiments.h"
#include "sweep_rows.h"
#include "sweep_store.h"
#ifdef LH_HAVE_MPI
#include "lighthill/mpi.h"
#endif

static void sweep_help(void) {
  printf("usage: lighthill sweep --out FILE.csv [OPTIONS]\n\n"
         "Run a grid of gaits (the cartesian product of the --freq, --amp, --waves and --turn\n"
         "values), each from rest, on all cores, and write one CSV row per gait (columns:\n"
         "docs/reproduction.md) plus FILE.csv.json, the metadata of the sweep. Rerunning with\n"
         "the same --out resumes: rows already in the file are kept and not rerun; the metadata\n"
         "must match. The finished file lists the rows in grid order (freq, amp, waves, turn,\n"
         "the last fastest), identical whatever the thread count. The rows of a 3-D model\n"
         "(docs/3d.md) also have vz_mps, the depth rate over the last full period (m/s, earth\n"
         "z up; < 0: diving), and pitch_mean_rad, the period mean of the head's pitch (rad),\n"
         "before status.\n\n"
         "grid (each a comma list 0.4,0.6 or an inclusive range start:stop:step: start,\n"
         "start + step, ... up to stop; a step longer than stop - start gives start alone):\n"
         "  --preset NAME     forward (default): paper 5.3.1, --freq 0.4:1.0:0.2 --amp 25:45:5\n"
         "                    --waves 0.5:1.5:0.25 --turn 0, --stop-distance 5;\n"
         "                    turning: paper 5.3.2 / Table 2, --freq 0.6 --amp 25,35\n"
         "                    --waves 0.5,1.0 --turn 0.1:0.4:0.1, --stop-distance 0;\n"
         "                    the options below override the preset's values\n"
         "  --freq LIST       wave frequencies nu, Hz\n"
         "  --amp LIST        wave amplitudes A, degrees\n"
         "  --waves LIST      numbers of waves k\n"
         "  --turn LIST       turning offsets alpha\n\n"
         "run (shared with swim; --freq/--amp/--waves/--turn take lists here):\n");
  cli_sim_help(stdout);
  printf("  --stop-distance M stop a run once the head is M m from its start (0: never)\n"
         "  --speed-metric W  earth (default): head displacement over the last full period / T\n"
         "                    (docs/conventions.md, Cruising speed); head: |period mean of V_0|\n"
         "                    in the head frame, the paper's printed formula (5.3.1)\n\n"
         "output:\n"
         "  --out FILE.csv    the CSV (required); FILE.csv.json gets the metadata\n"
         "  --threads N       worker threads (default: all cores, or OMP_NUM_THREADS); under\n"
         "                    MPI, of each rank\n"
         "  --quiet           no progress on stderr and no summary on stdout\n"
         "  --json            the summary as one JSON object on stdout (keys:\n"
         "                    docs/file-formats.md): the files, gaits run and resumed, wall\n"
         "                    time and the fastest gait (its row); --out - is refused: a sweep\n"
         "                    resumes from its file\n"
         "  --help            this text\n\n"
         "Rows are appended as the gaits finish (one write each), so a run killed at any moment\n"
         "keeps every finished row; a partial last line is dropped on resume. A gait that\n"
         "diverges gets status 'diverged' (a warning on stderr) and the sweep goes on; a 3-D\n"
         "robot whose net weight (gravity minus buoyancy) does more work than its motors, so\n"
         "that it sinks or rises, gets status 'drift' (docs/file-formats.md, Warnings).\n"
         "The output is locked while a sweep runs: FILE.csv.lock (left in place) is flock'd\n"
         "before anything is read or written; a second sweep on it exits 1 (\"is locked\").\n"
         "--out must be a regular file or a new name (symlinks are followed; a directory,\n"
         "device or FIFO is refused, exit 2). On resume FILE.csv.json (at most 64 MiB, strict\n"
         "JSON) and FILE.csv (at most 64 MiB, or 640 bytes a gait) must be regular files and\n"
         "every row a row of this sweep, else exit 2 naming the file and line. At most 1e7\n"
         "gaits, 10000 values an axis, each option once.\n"
         "Started by mpirun, mpiexec or srun (a lighthill built with MPI), the ranks share the\n"
         "grid: rank 0 deals batches of gaits, runs some and alone reads, locks and writes the\n"
         "files; the finished file is the same bytes as on one process (docs/mpi.md).\n"
         "Exit status: 0 ok, 1 I/O error or a locked output, 2 bad usage, bad input or a\n"
         "mismatched resume.\n");
}

/* What the sweep's completion callback needs: the grid, the rows kept, the CSV's descriptor. */
typedef struct {
  const char* cmd;
  const sweepGrid* G;
  const long* todo; /* gait index -> grid cell */
  char** rows;      /* grid cell -> its CSV row (malloc'd) */
  int fd, head, progress;
  double t0, last_sync, last_prog;
  int dim3; /* a 3-D model: the columns vz_mps, pitch_mean_rad */
  long ndone, ndiv;
  int failed, werr; /* 1 out of memory, 2 write error (errno in werr) */
} sweepCtx;

/* A gait finished (lh_sweep serialises these calls): append its row with one write(). */
static int sweep_done(void* user, long i, const lhExpResult* r, const lhData* d) {
  sweepCtx* c = (sweepCtx*)user;
  const long cell = c->todo[i];
  char line[2048];
  sweep_row(line, sizeof(line), c->G, cell, r, c->head, c->dim3);
  char* copy = strdup(line);
  if (!copy) {
    c->failed = 1;
    return 1;
  }
  if (write_all(c->fd, line, strlen(line))) {
    c->werr = errno;
    c->failed = 2;
    free(copy);
    return 1;
  }
  c->rows[cell] = copy;
  c->ndone++;
  double tn = now_s();
  if (tn - c->last_sync > 1.0) {
    fdatasync(c->fd);
    c->last_sync = tn;
  }
  const int st = r->res.status;
  if (st) {
    int ix[4];
    grid_cell(c->G, cell, ix);
    c->ndiv++;
    if (c->progress) fprintf(stderr, "\r%40s\r", "");
    fprintf(stderr, "lighthill %s: gait nu = %s Hz, A = %s deg, k = %s, alpha = %s: %s\n", c->cmd,
            c->G->txt[0][ix[0]], c->G->txt[1][ix[1]], c->G->txt[2][ix[2]], c->G->txt[3][ix[3]],
            d->msg[0] ? d->msg : lh_status_str(st));
  }
  if (c->progress && (tn - c->last_prog > 0.2 || c->ndone == c->G->ncell)) {
    fprintf(stderr, "\r  %ld/%ld gaits, %.1f s", c->ndone, c->G->ncell, tn - c->t0);
    c->last_prog = tn;
  }
  return 0;
}

/* The MPI job this sweep runs in (docs/mpi.md): one rank, or rank 0 of size ranks. */
typedef struct {
  int size, rank;
  int served; /* rank 0 called lh_sweep_mpi (else the other ranks are released at the end) */
} sweepMpi;

static int sweep_main(int argc, char** argv, sweepMpi* mp) {
  const char* cmd = "sweep";
  cliSim s;
  cli_sim_init(&s);
  s.grid = 1; /* each gait of the grid is checked below (lh_run_check_opts) */
  static const char* lopt[4] = {"--freq", "--amp", "--waves", "--turn"};
  const char* lists[4] = {NULL, NULL, NULL, NULL};
  const char* out = NULL;
  const char* preset = "forward";
  double stop = NAN;
  long threads = 0;
  int quiet = 0, head = 0, json = 0;
  for (int i = 1; i < argc; i++) {
    const char* a = argv[i];
    int li = -1;
    for (int k = 0; k < 4; k++)
      if (!strcmp(a, lopt[k])) li = k;
    if (li >= 0 && cli_once(cmd, &s.seen, a)) return CLI_EXIT_USAGE;
    if (li >= 0) {
      if (!(lists[li] = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
      continue;
    }
    int r = cli_sim_option(cmd, argc, argv, &i, &s);
    if (r < 0) return CLI_EXIT_USAGE;
    if (r > 0) continue;
    if (cli_once(cmd, &s.seen, a)) return CLI_EXIT_USAGE;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      sweep_help();
      return 0;
    } else if (!strcmp(a, "--quiet")) {
      quiet = 1;
    } else if (!strcmp(a, "--json")) {
      json = 1;
    } else if (!strcmp(a, "--out")) {
      if (!(out = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--preset")) {
      static const char* const names[] = {"forward", "turning"};
      int k = cli_choice(cmd, argc, argv, &i, "a preset", names, 2);
      if (k < 0) return CLI_EXIT_USAGE;
      preset = names[k];
    } else if (!strcmp(a, "--speed-metric")) {
      static const char* const names[] = {"earth", "head"};
      if ((head = cli_choice(cmd, argc, argv, &i, "a metric", names, 2)) < 0) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--threads")) {
      const char* v = cli_value(cmd, argc, argv, &i);
      if (!v || !cli_int(cmd, a, v, 1, 4096, &threads)) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--stop-distance")) {
      if (!cli_value_min(cmd, argc, argv, &i, 0, "m", &stop)) return CLI_EXIT_USAGE;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill sweep --help')", a);
      return CLI_EXIT_USAGE;
    }
  }
  if (!out) {
    cli_error(cmd, "--out FILE.csv is required (see 'lighthill sweep --help')");
    return CLI_EXIT_USAGE;
  }
  if (cli_no_stdout(cmd, "--out", out,
                    "a sweep appends its rows to the file as they finish, resumes from it, and "
                    "writes FILE.csv.json and FILE.csv.lock beside it"))
    return CLI_EXIT_USAGE;
  /* the CSV and its siblings, beside the resolved target (symlinks followed) */
  char out_res[CLI_PATHMAX], meta_path[CLI_PATHMAX], lock_path[CLI_PATHMAX];
  int orc = cli_out_resolve(cmd, "--out", out, out_res, sizeof(out_res));
  if (orc) return orc;
  if (strlen(out_res) + 6 >= sizeof(meta_path)) {
    cli_error(cmd, "--out: '%s' is too long", out);
    return CLI_EXIT_USAGE;
  }
  snprintf(meta_path, sizeof(meta_path), "%s.json", out_res);
  snprintf(lock_path, sizeof(lock_path), "%s.lock", out_res);
  {
    char tmp[CLI_PATHMAX];
    if ((orc = cli_out_resolve(cmd, "--out (its metadata FILE.csv.json)", meta_path, tmp,
                               sizeof(tmp))))
      return orc;
    struct stat lb;
    if (lstat(lock_path, &lb) == 0 && !S_ISREG(lb.st_mode)) {
      cli_error(cmd, "--out: the lock file '%s' is %s, not a regular file", lock_path,
                S_ISLNK(lb.st_mode) ? "a symbolic link" : "something else");
      return CLI_EXIT_USAGE;
    }
  }
  static const char* forward[4] = {"0.4:1.0:0.2", "25:45:5", "0.5:1.5:0.25", "0"};
  static const char* turning[4] = {"0.6", "25,35", "0.5,1.0", "0.1:0.4:0.1"};
  const int is_turning = !strcmp(preset, "turning");
  if (isnan(stop)) stop = is_turning ? 0 : 5;

  int rc = 0, fd = -1, lockfd = -1;
  sweepGrid G;
  memset(&G, 0, sizeof(G));
  char** rows = NULL;
  long* todo = NULL;
  char *meta = NULL, *old_meta = NULL, *csv = NULL;
  lhModel* m = NULL;
  for (int k = 0; k < 4; k++) {
    const char* txt = lists[k] ? lists[k] : (is_turning ? turning : forward)[k];
    if (list_parse(cmd, lopt[k], txt, &G.ax[k])) {
      rc = CLI_EXIT_USAGE;
      goto done;
    }
  }
  double cells = 1; /* in double: 4 axes of up to LIST_MAX values overflow a 32-bit long */
  for (int k = 0; k < 4; k++) cells *= (double)G.ax[k].n;
  char size_err[LH_ERRLEN];
  if (lh_sweep_size_check(cells, size_err, sizeof(size_err))) {
    cli_error(cmd, "the grid (%d x %d x %d x %d) has %s", G.ax[0].n, G.ax[1].n, G.ax[2].n,
              G.ax[3].n, size_err);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  G.ncell = (long)cells;
  lhGait base;
  if (cli_sim_finish(cmd, &s, &m, &base)) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  const int dim3 = lh_model_is_3d(m); /* the columns vz_mps and pitch_mean_rad (docs/3d.md) */
  for (long c = 0; c < G.ncell; c++) {
    lhGait g = grid_gait(&G, &base, c);
    char err[LH_ERRLEN];
    if (!(g.freq > 0)) {
      cli_error(cmd, "--freq: %g Hz must be > 0", g.freq);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    if (cli_gait_check(cmd, &g)) {
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    const lhRunOpts rc_opts = cli_run_opts(&s);
    if (lh_run_check_opts(m, &g, &rc_opts, err, sizeof(err))) {
      cli_error(cmd, "gait nu = %g Hz, A = %g deg, k = %g, alpha = %g: %s", g.freq,
                g.amp * 180 / M_PI, g.waves, g.turn, err);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
  }
  rows = calloc((size_t)G.ncell, sizeof(char*));
  todo = malloc((size_t)G.ncell * sizeof(long));
  if (!rows || !todo || grid_texts(&G) || !(meta = sweep_metadata(m, &base, &s, stop, head, &G))) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }

  /* ---- the lock: FILE.csv.lock, never replaced, held for the whole run, taken before the
   * metadata or the CSV is read or written; left in place at the end ---- */
  lockfd = open(lock_path, O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
  struct stat sb;
  if (lockfd < 0 || fstat(lockfd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
    cli_error(cmd, "cannot create the lock file '%s': %s", lock_path,
              lockfd < 0 ? strerror(errno) : "not a regular file");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (flock(lockfd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK)
      cli_error(cmd,
                "'%s' is locked (its lock file '%s' is held): another lighthill sweep is "
                "writing it; wait for it to finish or choose another --out",
                out, lock_path);
    else
      cli_error(cmd, "cannot lock '%s': %s", lock_path, strerror(errno));
    rc = CLI_EXIT_FAIL;
    goto done;
  }

  /* ---- open: resume an existing CSV or start a new one ---- */
  long nresumed = 0, ndup = 0;
  if (stat(out_res, &sb) == 0) {
    size_t mlen;
    char why[300];
    int r = cli_read_file(meta_path, SWEEP_MAXMETA, &old_meta, &mlen, why, sizeof(why));
    if (r) {
      cli_error(cmd,
                "'%s' exists but its metadata '%s' %s%s: cannot tell how its rows were made; "
                "remove it or choose another --out",
                out, meta_path, r > 0 ? "does not exist" : "cannot be read: ", r > 0 ? "" : why);
      rc = r == -1 ? CLI_EXIT_FAIL : CLI_EXIT_USAGE;
      goto done;
    }
    char jerr[LH_ERRLEN];
    if (lh_json_check(old_meta, mlen, jerr, sizeof(jerr)) != LH_OK) {
      cli_error(cmd, "cannot resume '%s': its metadata is not valid JSON: %s:%s", out, meta_path,
                jerr);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    char* diff = metadata_diff(old_meta, meta);
    if (diff) {
      cli_error(cmd,
                "cannot resume '%s': its metadata '%s' does not match this run: %s; "
                "remove both files or choose another --out",
                out, meta_path, diff);
      free(diff);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    size_t clen;
    /* no valid file of this grid is larger: ~540 bytes a row at most */
    size_t csv_limit = SWEEP_MAXCSV;
    if ((double)G.ncell * 640.0 > (double)csv_limit) csv_limit = (size_t)G.ncell * 640;
    r = cli_read_file(out_res, csv_limit, &csv, &clen, why, sizeof(why));
    if (r) {
      cli_error(cmd, "cannot read '%s': %s", out, why);
      rc = r == -2 ? CLI_EXIT_USAGE : CLI_EXIT_FAIL;
      goto done;
    }
    const char* header = dim3 ? SWEEP_HEADER_3D : SWEEP_HEADER;
    size_t hl = strlen(header), hl1 = strlen(SWEEP_HEADER_V1);
    if (clen >= hl1 && !memcmp(csv, SWEEP_HEADER_V1, hl1)) {
      cli_error(cmd,
                "cannot resume '%s': it was written by an older lighthill, without the energy "
                "columns (power_motor_w ... saturated_fraction); remove it and its metadata or "
                "choose another --out",
                out);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    if (dim3 && clen >= strlen(SWEEP_HEADER) && !memcmp(csv, SWEEP_HEADER, strlen(SWEEP_HEADER))) {
      cli_error(cmd,
                "cannot resume '%s': it has the columns of a planar model's sweep, without "
                "vz_mps and pitch_mean_rad, but the model is 3-D (docs/3d.md); remove it and its "
                "metadata or choose another --out",
                out);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    if (clen < hl || memcmp(csv, header, hl)) {
      cli_error(cmd,
                "'%s' is not a lighthill sweep CSV (its first line is not the header); "
                "remove it or choose another --out",
                out);
      rc = CLI_EXIT_USAGE;
      goto done;
    }
    /* an interrupted run may have left a partial last row: dropped below */
    size_t keep = clen;
    while (keep > hl && csv[keep - 1] != '\n') keep--;
    /* every complete row must be a row of this sweep (checked before anything is changed) */
    long lineno = 1;
    for (size_t p = hl; p < keep; lineno++) {
      const char* line = csv + p;
      const char* e = memchr(line, '\n', keep - p); /* every line before keep ends with one */
      const size_t len = (size_t)(e - line);
      sweepRow row;
      char rwhy[200];
      long c = -1;
      if (sweep_row_parse(line, len, dim3, &row, rwhy, sizeof(rwhy)) == 0) {
        c = grid_find(&G, &row);
        if (c < 0) snprintf(rwhy, sizeof(rwhy), "its gait is not in this sweep's grid");
      }
      if (c < 0) {
        char shown[124];
        size_t k = 0;
        for (; k < len && k < 120; k++) {
          unsigned char ch = (unsigned char)line[k];
          shown[k] = ch >= 32 && ch < 127 ? (char)ch : '?';
        }
        shown[k] = 0;
        cli_error(cmd,
                  "'%s' line %ld is not a row of this sweep (%s): '%s'; remove the file or "
                  "choose another --out",
                  out, lineno + 1, rwhy, shown);
        rc = CLI_EXIT_USAGE;
        goto done;
      }
      if (rows[c]) {
        ndup++;
      } else {
        if (!(rows[c] = malloc(len + 2))) {
          cli_error(cmd, "out of memory");
          rc = CLI_EXIT_FAIL;
          goto done;
        }
        memcpy(rows[c], line, len + 1);
        rows[c][len + 1] = 0;
        nresumed++;
      }
      p += len + 1;
    }
    fd = open(out_res, O_RDWR | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) {
      cli_error(cmd, "cannot open '%s': %s", out, strerror(errno));
      rc = CLI_EXIT_FAIL;
      goto done;
    }
    if (keep < clen) {
      if (ftruncate(fd, (off_t)keep) != 0) {
        cli_error(cmd, "cannot truncate the partial last row of '%s': %s", out, strerror(errno));
        rc = CLI_EXIT_FAIL;
        goto done;
      }
      fprintf(stderr, "lighthill %s: dropped a partial last row of '%s' (%zu bytes)\n", cmd, out,
              clen - keep);
    }
    if (ndup)
      fprintf(stderr, "lighthill %s: '%s' has %ld duplicate rows; the first of each is kept\n", cmd,
              out, ndup);
  } else {
    cliOut mo, co;
    if ((rc = cli_out_open(cmd, &mo, meta_path))) goto done;
    fputs(meta, mo.f);
    if (cli_out_commit(cmd, &mo)) {
      rc = CLI_EXIT_FAIL;
      goto done;
    }
    if ((rc = cli_out_open(cmd, &co, out_res))) goto done;
    fputs(dim3 ? SWEEP_HEADER_3D : SWEEP_HEADER, co.f);
    if (cli_out_commit(cmd, &co)) {
      rc = CLI_EXIT_FAIL;
      goto done;
    }
    fd = open(out_res, O_RDWR | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) {
      cli_error(cmd, "cannot open '%s': %s", out, strerror(errno));
      rc = CLI_EXIT_FAIL;
      goto done;
    }
  }

  /* ---- run the gaits not yet in the file ---- */
  long ntodo = 0;
  for (long c = 0; c < G.ncell; c++)
    if (!rows[c]) todo[ntodo++] = c;
  const int progress = !quiet && cli_progress_enabled();
  lhGait* gaits = malloc((size_t)(ntodo > 0 ? ntodo : 1) * sizeof(lhGait));
  if (!gaits) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  for (long t = 0; t < ntodo; t++) gaits[t] = grid_gait(&G, &base, todo[t]);
  lhRunOpts ro = cli_run_opts(&s);
  ro.stop_distance = stop;
  sweepCtx sc = {cmd, &G, todo, rows, fd, head, progress, now_s(), 0, 0, dim3, nresumed, 0, 0, 0};
  sc.last_sync = sc.t0;
  int nth = (int)threads;
#ifdef _OPENMP
  if (nth <= 0) nth = omp_get_max_threads();
#else
  nth = 1;
#endif
  if (ntodo < nth) nth = ntodo > 0 ? (int)ntodo : 1;
  char serr[LH_ERRLEN];
  int sst;
#ifdef LH_HAVE_MPI
  if (mp->size > 1) { /* rank 0 deals, the others run (each rank's --threads or OMP_NUM_THREADS) */
    mp->served = 1;
    sst = lh_sweep_mpi(MPI_COMM_WORLD, m, gaits, ntodo, &ro, (int)threads, sweep_done, &sc, serr,
                       sizeof(serr));
  } else
#endif
    sst = lh_sweep(m, gaits, ntodo, &ro, nth, NULL, sweep_done, &sc, serr, sizeof(serr));
  free(gaits);
  const double t0 = sc.t0;
  const long ndiv = sc.ndiv;
  const int failed = sc.failed ? sc.failed : sst == LH_ERR_NOMEM ? 1 : 0, werr = sc.werr;
  if (progress) fprintf(stderr, "\r%40s\r", "");
  const double wall = now_s() - t0;
  if (failed) {
    if (failed == 2)
      cli_error(cmd,
                "cannot write to '%s': %s (the rows written so far are kept; rerun to "
                "resume)",
                out, strerror(werr));
    else
      cli_error(cmd, "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (sst != LH_OK && sst != LH_ERR_STOPPED) { /* (MPI: a rank failed) */
    cli_error(cmd, "%s (the rows written so far are kept; rerun to resume)", serr);
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (fdatasync(fd) != 0 && errno != EINVAL) {
    cli_error(cmd, "cannot sync '%s': %s", out, strerror(errno));
    rc = CLI_EXIT_FAIL;
    goto done;
  }

  /* ---- canonicalise: the rows in grid order, atomically over the appended file ---- */
  cliOut fo;
  if ((rc = cli_out_open(cmd, &fo, out_res))) goto done;
  fputs(dim3 ? SWEEP_HEADER_3D : SWEEP_HEADER, fo.f);
  for (long c = 0; c < G.ncell; c++)
    if (rows[c]) fputs(rows[c], fo.f);
  if (cli_out_commit(cmd, &fo)) {
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (json) { /* the summary as one JSON object (docs/file-formats.md, sweep --json) */
    if (sweep_summary_json(out_res, meta_path, dim3 ? SWEEP_HEADER_3D : SWEEP_HEADER, rows, G.ncell,
                           ntodo, nresumed, ndup, ndiv, wall, nth, mp->size))
      rc = CLI_EXIT_FAIL;
  } else if (!quiet) {
    char where[64] = "";
    if (mp->size > 1) snprintf(where, sizeof(where), "%d MPI ranks, rank 0 on ", mp->size);
    printf("lighthill sweep: %ld gait%s (%ld run, %ld already in the file) in %.2f s on %s%d "
           "thread%s -> %s",
           G.ncell, G.ncell > 1 ? "s" : "", ntodo, nresumed, wall, where, nth, nth > 1 ? "s" : "",
           out);
    if (ndiv) printf(" (%ld did not finish: see status)", ndiv);
    long ndrift = 0; /* rows whose speed is a sinking or rising (status drift) */
    for (long c = 0; c < G.ncell; c++) {
      const size_t len = rows[c] ? strlen(rows[c]) : 0;
      ndrift += len > 7 && !strcmp(rows[c] + len - 7, ",drift\n");
    }
    if (ndrift)
      printf(" (%ld drift: the robot sinks or rises, the speed is no swimming speed)", ndrift);
    printf("\n");
  }
done:
  if (fd >= 0) close(fd);
  if (lockfd >= 0) close(lockfd); /* releases the lock; the file stays */
  if (rows)
    for (long c = 0; c < G.ncell; c++) free(rows[c]);
  free(rows);
  free(todo);
  free(meta);
  free(old_meta);
  free(csv);
  grid_free(&G);
  lh_model_free(m);
  return rc;
}

long cli_mpi_launched(void) {
  static const char* const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"};
  for (int k = 0; k < 3; k++) {
    const char* v = getenv(vars[k]);
    char* e;
    long n = v ? strtol(v, &e, 10) : 0;
    if (v && e != v && *e == 0 && n > 0) return n;
  }
  return getenv("PMIX_RANK") || getenv("PMI_RANK") ? 1 : 0;
}

int cmd_sweep(int argc, char** argv) {
  sweepMpi mp = {1, 0, 0};
  const long launched = cli_mpi_launched();
#ifdef LH_HAVE_MPI
  if (launched) {
    int provided;
    int inited; /* (by main, when started as one of several ranks) */
    MPI_Initialized(&inited);
    if (!inited) MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_size(MPI_COMM_WORLD, &mp.size);
    MPI_Comm_rank(MPI_COMM_WORLD, &mp.rank);
    int rc;
    if (mp.size > 1 && mp.rank > 0) { /* a worker: everything comes from rank 0 */
      char err[LH_ERRLEN];
      int st = lh_sweep_mpi(MPI_COMM_WORLD, NULL, NULL, 0, NULL, 0, NULL, NULL, err, sizeof(err));
      if (st == LH_ERR_NOMEM) fprintf(stderr, "lighthill sweep: %s\n", err);
      /* (LH_ERR_STOPPED: rank 0 had nothing to run; other failures: rank 0 reports them) */
      rc = st == LH_OK || st == LH_ERR_STOPPED ? 0 : CLI_EXIT_FAIL;
    } else {
      rc = sweep_main(argc, argv, &mp);
      if (mp.size > 1 && !mp.served) lh_sweep_mpi_cancel(MPI_COMM_WORLD);
    }
    if (!inited) MPI_Finalize();
    return rc;
  }
#else
  if (launched > 1) {
    cli_error("sweep",
              "started as one of %ld MPI ranks, but this lighthill was built without MPI (every "
              "rank would run the whole sweep): run it without mpirun, or rebuild it with MPI "
              "(docs/mpi.md)",
              launched);
    return CLI_EXIT_USAGE;
  }
#endif
  return sweep_main(argc, argv, &mp);
}
