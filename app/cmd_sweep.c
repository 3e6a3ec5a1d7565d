/* SPDX-License-Identifier: MIT */
/* lighthill sweep: a grid of gaits on all cores (or MPI ranks) into a resumable CSV (paper 5.3.1
 * forward, 5.3.2 turning; docs/reproduction.md): the options, the lock, the resume, the run and
 * the final file. The files (the grid, the rows, the metadata, the lock and the resume) are the
 * library's sweep store (lighthill/sweep_store.h, src/io/sweep_store.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli.h"
#include "exp_common.h"
#include "lighthill/experiments.h"
#include "lighthill/sweep_store.h"
#include "sweep_lists.h"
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

/* What the sweep's completion callback needs: the store, and the progress shown. */
typedef struct {
  const char* cmd;
  lhSweepStore* S;
  long ncell;
  int progress;
  double t0, last_prog;
  long ndone;
} sweepCtx;

/* A gait finished (lh_sweep serialises these calls): the store appends its row with one write(),
 * then the progress and a failed gait's warning. */
static int sweep_done(void* user, long i, const lhExpResult* r, const lhData* d) {
  sweepCtx* c = (sweepCtx*)user;
  if (lh_sweep_store_done(c->S, i, r, d)) return 1;
  c->ndone++;
  const double tn = now_s();
  const int st = r->res.status;
  if (st) {
    int ix[4];
    const char* t[4];
    lh_sweep_store_cell(c->S, lh_sweep_store_todo_cell(c->S, i), ix);
    for (int a = 0; a < 4; a++) t[a] = lh_sweep_store_value_text(c->S, a, ix[a]);
    if (c->progress) fprintf(stderr, "\r%40s\r", "");
    fprintf(stderr, "lighthill %s: gait nu = %s Hz, A = %s deg, k = %s, alpha = %s: %s\n", c->cmd,
            t[0], t[1], t[2], t[3], d->msg[0] ? d->msg : lh_status_str(st));
  }
  if (c->progress && (tn - c->last_prog > 0.2 || c->ndone == c->ncell)) {
    fprintf(stderr, "\r  %ld/%ld gaits, %.1f s", c->ndone, c->ncell, tn - c->t0);
    c->last_prog = tn;
  }
  return 0;
}

/* A library status as the exit status: bad input 2, the rest (I/O, memory) 1. */
static int sweep_exit(int st) {
  return st == LH_ERR_ARG || st == LH_ERR_PARSE ? CLI_EXIT_USAGE : CLI_EXIT_FAIL;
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

  int rc = 0;
  numList L[4];
  memset(L, 0, sizeof(L));
  lhSweepStore* S = NULL;
  char err[3 * CLI_PATHMAX + 1024]; /* the store's messages name up to two paths and a line */
  lhModel* m = NULL;
  for (int k = 0; k < 4; k++) {
    const char* txt = lists[k] ? lists[k] : (is_turning ? turning : forward)[k];
    if (list_parse(cmd, lopt[k], txt, &L[k])) {
      rc = CLI_EXIT_USAGE;
      goto done;
    }
  }
  double cells = 1; /* in double: 4 axes of up to LIST_MAX values overflow a 32-bit long */
  for (int k = 0; k < 4; k++) cells *= (double)L[k].n;
  char size_err[LH_ERRLEN];
  if (lh_sweep_size_check(cells, size_err, sizeof(size_err))) {
    cli_error(cmd, "the grid (%d x %d x %d x %d) has %s", L[0].n, L[1].n, L[2].n, L[3].n, size_err);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  lhSweepSpec spec;
  memset(&spec, 0, sizeof(spec));
  if (cli_sim_finish(cmd, &s, &m, &spec.base)) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  for (int k = 0; k < 4; k++) {
    spec.values[k] = L[k].v;
    spec.n[k] = L[k].n;
  }
  spec.run = cli_run_opts(&s);
  spec.run.stop_distance = stop;
  spec.head_speed = head;
  spec.name = out;
  spec.option = "--out";
  spec.on_temp = cli_on_temp;
  int st = lh_sweep_store_new(m, &spec, &S, err, sizeof(err));
  if (st) {
    cli_error(cmd, "%s", err);
    rc = sweep_exit(st);
    goto done;
  }
  for (long c = 0; c < (long)cells; c++) {
    lhGait g;
    lh_sweep_store_gait(S, c, &g);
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

  /* ---- the lock, then resume an existing CSV or start a new one (the library's store) ---- */
  if ((st = lh_sweep_store_open(S, out_res, err, sizeof(err)))) {
    cli_error(cmd, "%s", err);
    rc = sweep_exit(st);
    goto done;
  }
  lhSweepStoreInfo in;
  lh_sweep_store_info(S, &in);
  if (in.dropped_bytes)
    fprintf(stderr, "lighthill %s: dropped a partial last row of '%s' (%zu bytes)\n", cmd, out,
            in.dropped_bytes);
  if (in.duplicates)
    fprintf(stderr, "lighthill %s: '%s' has %ld duplicate rows; the first of each is kept\n", cmd,
            out, in.duplicates);

  /* ---- run the gaits not yet in the file ---- */
  const lhGait* gaits;
  const long ntodo = lh_sweep_store_todo(S, &gaits);
  const int progress = !quiet && cli_progress_enabled();
  sweepCtx sc = {cmd, S, in.cells, progress, now_s(), 0, in.resumed};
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
    sst = lh_sweep_mpi(MPI_COMM_WORLD, m, gaits, ntodo, &spec.run, (int)threads, sweep_done, &sc,
                       serr, sizeof(serr));
  } else
#endif
    sst = lh_sweep(m, gaits, ntodo, &spec.run, nth, NULL, sweep_done, &sc, serr, sizeof(serr));
  if (progress) fprintf(stderr, "\r%40s\r", "");
  const double wall = now_s() - sc.t0;
  if ((st = lh_sweep_store_check(S, err, sizeof(err))) || sst == LH_ERR_NOMEM) {
    cli_error(cmd, "%s", st ? err : "out of memory");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (sst != LH_OK && sst != LH_ERR_STOPPED) { /* (MPI: a rank failed) */
    cli_error(cmd, "%s (the rows written so far are kept; rerun to resume)", serr);
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  /* ---- sync, then the rows in grid order, atomically over the appended file ---- */
  if ((st = lh_sweep_store_finish(S, err, sizeof(err)))) {
    cli_error(cmd, "%s", err);
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  lh_sweep_store_info(S, &in);
  if (json) { /* the summary as one JSON object (docs/file-formats.md, sweep --json) */
    if (sweep_summary_json(out_res, meta_path, S, wall, nth, mp->size)) rc = CLI_EXIT_FAIL;
  } else if (!quiet) {
    char where[64] = "";
    if (mp->size > 1) snprintf(where, sizeof(where), "%d MPI ranks, rank 0 on ", mp->size);
    printf("lighthill sweep: %ld gait%s (%ld run, %ld already in the file) in %.2f s on %s%d "
           "thread%s -> %s",
           in.cells, in.cells > 1 ? "s" : "", ntodo, in.resumed, wall, where, nth,
           nth > 1 ? "s" : "", out);
    if (in.failed) printf(" (%ld did not finish: see status)", in.failed);
    long ndrift = 0; /* rows whose speed is a sinking or rising (status drift) */
    for (long c = 0; c < in.cells; c++) {
      const char* row = lh_sweep_store_row(S, c);
      const size_t len = row ? strlen(row) : 0;
      ndrift += len > 7 && !strcmp(row + len - 7, ",drift\n");
    }
    if (ndrift)
      printf(" (%ld drift: the robot sinks or rises, the speed is no swimming speed)", ndrift);
    printf("\n");
  }
done:
  lh_sweep_store_close(S); /* releases the lock; the file stays */
  for (int k = 0; k < 4; k++) free(L[k].v);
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

#ifdef LH_HAVE_MPI
int cli_mpi_join(int* argc, char*** argv, int* size, int* rank) {
  int inited, provided; /* (inited by main, when started as one of several ranks) */
  MPI_Initialized(&inited);
  if (!inited) MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_size(MPI_COMM_WORLD, size);
  MPI_Comm_rank(MPI_COMM_WORLD, rank);
  return !inited;
}
#endif

int cmd_sweep(int argc, char** argv) {
  sweepMpi mp = {1, 0, 0};
  const long launched = cli_mpi_launched();
#ifdef LH_HAVE_MPI
  if (launched) {
    const int own = cli_mpi_join(&argc, &argv, &mp.size, &mp.rank);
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
    if (own) MPI_Finalize();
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
