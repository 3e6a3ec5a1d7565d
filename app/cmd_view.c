/* SPDX-License-Identifier: MIT */
/* lighthill view and lighthill animate: a run recorded at a frame rate (lh_record), written as
 * one self-contained HTML page (the template app/viewer.html, embedded at build time, with the
 * recording as JSON) or rendered into an MP4 or GIF by the Python package's renderer
 * (python/lighthill/animate.py, given the same JSON on its stdin). */
#define _GNU_SOURCE /* dladdr */
#include <dlfcn.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include "cli.h"
#include "lighthill/experiments.h"

/* the template, generated from app/viewer.html by cmake/embed.cmake */
extern const unsigned char lh_viewer_html[];
extern const unsigned long lh_viewer_html_len;
#define VIEW_MARK "__LH_RECORDING__"

#define VIEW_MAX_FPS 240.0        /* frames per second, --fps */
#define VIEW_MAX_FRAMES 100000.0  /* frames of one recording (a page of ~25 MB) */
#define VIEW_MAX_PERIODS 1000000L /* periods kept of one recording (the rest are counted) */
#define VIEW_MAX_SIDE 4096L       /* pixels, --size */
#define VIEW_MAX_ALSO 7           /* --also gaits of one page */
#define VIEW_MAX_SPEC 256         /* bytes of one --also SPEC */

static void view_help(void) {
  printf("usage: lighthill view --out FILE.html [--recording FILE.json] [OPTIONS]\n\n"
         "Simulate one gait as lighthill swim does and write one self-contained HTML page (no\n"
         "network, no server: the recorded midlines are embedded as JSON) that plays the robot\n"
         "swimming when opened in a browser: play/pause, a time slider, a speed control, the\n"
         "head's trail and the speed of every completed period.\n\noptions:\n");
  cli_sim_help(stdout);
  printf("  --fps F           frames recorded per simulated second (default 25, at most %g;\n"
         "                    1/F must be >= --dt; at least 2 frames: F >= 1/--duration)\n"
         "  --out FILE.html   the page to write (-: on stdout)\n"
         "  --recording FILE.json\n"
         "                    write the recording the page embeds, the same JSON text, alone\n"
         "                    (docs/file-formats.md, Recordings; python3 -m lighthill.animate\n"
         "                    renders it): besides --out, or instead of it; -: on stdout\n"
         "  --also SPEC       one more gait beside the first, drawn at the same scale (at most\n"
         "                    %d, each --also once more): the first gait changed by SPEC,\n"
         "                    comma-separated freq=HZ, amp=DEG, waves=K, turn=ALPHA, ramp=S,\n"
         "                    cpg or law, e.g. --also freq=1.5,amp=30\n"
         "  --quiet           no progress on stderr\n"
         "  --help            this text\n\n"
         "The page plays at real time (1x) by default. Open FILE.html#t=2.5 to show t = 2.5 s\n"
         "paused. --out must be a regular file or a new name (symlinks are followed; a device,\n"
         "FIFO or directory is refused, exit 2): it is written to FILE.tmp.PID and renamed over\n"
         "FILE at the end. Exit status: 0 ok, 1 the run failed (diverged) or the page could not\n"
         "be written, 2 bad usage or input.\n",
         VIEW_MAX_FPS, VIEW_MAX_ALSO);
}

static void animate_help(void) {
  printf("usage: lighthill animate --out FILE.mp4|FILE.gif [OPTIONS]\n\n"
         "Simulate one gait as lighthill swim does and render the robot swimming, seen from\n"
         "above and drawn to scale: its midline, the head's trail, the time and the speed of the\n"
         "last completed period. MP4 through matplotlib and ffmpeg, GIF through matplotlib and\n"
         "Pillow (python/lighthill/animate.py, run by the system python3).\n\noptions:\n");
  cli_sim_help(stdout);
  printf("  --out FILE        FILE.mp4 (H.264) or FILE.gif (required; the suffix chooses)\n"
         "  --fps F           frames per second of the video (default 25, at most %g)\n"
         "  --length S        length of the video, s (default: the --duration, real time;\n"
         "                    longer is slow motion); it has round(F S) + 1 frames\n"
         "  --size WxH        frame size in pixels (default 640x360; MP4: even numbers;\n"
         "                    16 to %ld)\n"
         "  --thrust          draw the four thrust components (reactive body, caudal, lateral\n"
         "                    drag, axial drag) as arrows at the body's centre\n"
         "  --quiet           no progress on stderr\n"
         "  --help            this text\n\n"
         "The interpreter is $LIGHTHILL_PYTHON, else /usr/bin/python3, else python3 on PATH; it\n"
         "needs numpy and matplotlib (Debian python3-matplotlib), and ffmpeg (MP4) or Pillow\n"
         "(GIF, python3-pil). --out is checked as by lighthill swim and written to\n"
         "FILE.tmp.PID, renamed over FILE once the renderer succeeded. Exit status: 0 ok, 1 the\n"
         "run or the renderer failed, 2 bad usage or input.\n",
         VIEW_MAX_FPS, VIEW_MAX_SIDE);
}

/* A run recorded: the arrays of lhRecording, malloc'd. */
typedef struct {
  lhRecording rec;
  lhExpResult res;
  double fps, length; /* frames per second of playback; seconds of video (0: real time) */
} viewRun;

typedef struct {
  int progress;
  double duration;
  long step;
  clock_t last;
} viewProgress;

static int on_sample(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  (void)m, (void)o;
  viewProgress* p = (viewProgress*)user;
  if (p->progress && p->step++ % 2000 == 0) {
    clock_t now = clock();
    if (now - p->last > CLOCKS_PER_SEC / 4) {
      fprintf(stderr, "\r  t = %.2f / %.2f s", d->time, p->duration);
      p->last = now;
    }
  }
  return 0;
}

static void run_free(viewRun* r) {
  free(r->rec.t);
  free(r->rec.x);
  free(r->rec.y);
  free(r->rec.z);
  free(r->rec.thrust);
  free(r->rec.periods);
  memset(&r->rec, 0, sizeof(r->rec));
}

/* Record the run of s at one frame every `interval` s (set by the options `opts`); 0, or the
 * exit status (printed, after `who`: "" or which --also gait). */
static int record(const char* cmd, const cliSim* s, const lhModel* m, const lhGait* g,
                  double interval, const char* opts, const char* who, int progress, viewRun* r) {
  const long n = lh_record_frames(s->duration, interval);
  const double npd = floor(s->duration * g->freq) + 2;
  const long np = npd < VIEW_MAX_PERIODS ? (long)npd : VIEW_MAX_PERIODS;
  if (n < 1 || n > VIEW_MAX_FRAMES) {
    cli_error(cmd, "%s: %.0f frames (--duration %g s at a frame every %g s): at most %g", opts,
              floor(s->duration / interval) + 1, s->duration, interval, VIEW_MAX_FRAMES);
    return CLI_EXIT_USAGE;
  }
  if (n < 2) { /* a page (or a video) of one frame shows no motion */
    cli_error(cmd,
              "%s: a frame every %g s over --duration %g s is 1 frame: at least 2 are needed "
              "(--fps >= %g frames/s, or a longer --duration)",
              opts, interval, s->duration, 1.0 / s->duration);
    return CLI_EXIT_USAGE;
  }
  if (!(interval >= s->dt)) {
    cli_error(cmd, "%s: a frame every %g s is shorter than the step --dt %g s", opts, interval,
              s->dt);
    return CLI_EXIT_USAGE;
  }
  lhRecording* rec = &r->rec;
  memset(rec, 0, sizeof(*rec));
  rec->interval = interval;
  rec->cap = n;
  rec->pcap = np;
  rec->t = malloc((size_t)n * sizeof(double));
  rec->stride = lh_midline_size(m);
  rec->x = malloc((size_t)n * (size_t)rec->stride * sizeof(double));
  rec->y = malloc((size_t)n * (size_t)rec->stride * sizeof(double));
  rec->thrust = malloc((size_t)n * 8 * sizeof(double));
  rec->periods = malloc((size_t)np * sizeof(lhPeriodStat));
  /* a 3-D model: the heights too (the side view) */
  if (lh_model_is_3d(m)) rec->z = malloc((size_t)n * (size_t)rec->stride * sizeof(double));
  lhData* d = lh_data_new(m);
  if (!rec->t || !rec->x || !rec->y || !rec->thrust || !rec->periods || !d ||
      (lh_model_is_3d(m) && !rec->z)) {
    lh_data_free(d);
    cli_error(cmd, "out of memory (%ld frames)", n);
    return CLI_EXIT_FAIL;
  }
  viewProgress p = {progress, s->duration, 0, 0};
  lhRunOpts ro = cli_run_opts(s);
  ro.on_sample = progress ? on_sample : NULL;
  ro.every = 1;
  ro.user = &p;
  int st = lh_record(m, d, g, &ro, rec, &r->res);
  if (progress) fprintf(stderr, "\r%40s\r", "");
  int rc = 0;
  if (st) {
    cli_error(cmd, "%s%s", who, d->msg[0] ? d->msg : lh_status_str(st));
    rc = CLI_EXIT_FAIL;
  }
  lh_data_free(d);
  return rc;
}

/* The recording JSON of runs r[0..n) of model m (docs/file-formats.md, Recordings), by the
 * library's writer (lh_recording_json, the CLI's digits): a malloc'd text or NULL. */
static char* recording_text(const lhModel* m, const lhGait* g, const cliSim* s, const viewRun* r,
                            int n, size_t* len) {
  lhRecordingInfo in[1 + VIEW_MAX_ALSO];
  for (int k = 0; k < n; k++) {
    const int full = r[k].res.res.periods >= 1 && isfinite(r[k].res.res.speed);
    in[k] = (lhRecordingInfo){m->name,
                              m->total_length,
                              g[k].freq,
                              g[k].amp * 180.0 / M_PI,
                              g[k].waves,
                              g[k].turn,
                              g[k].ramp,
                              g[k].cpg,
                              s->dt,
                              s->duration,
                              r[k].res.res.t_end,
                              r[k].fps,
                              full ? r[k].res.res.speed : NAN,
                              &r[k].rec};
  }
  return lh_recording_json(in, n, 0, len);
}

/* Options of view and animate. */
typedef struct {
  const char* out;
  const char* recording; /* view --recording FILE.json */
  double fps, length;
  long width, height;
  int thrust, quiet;
  const char* also[VIEW_MAX_ALSO]; /* --also SPECs */
  int nalso;
} viewOpts;

/* Parse argv; 0 ok, else the exit status (help: -1). */
static int parse(const char* cmd, int argc, char** argv, int animate, cliSim* s, viewOpts* v) {
  cli_sim_init(s);
  memset(v, 0, sizeof(*v));
  v->fps = 25;
  v->width = 640;
  v->height = 360;
  for (int i = 1; i < argc; i++) {
    int r = cli_sim_option(cmd, argc, argv, &i, s);
    if (r < 0) return CLI_EXIT_USAGE;
    if (r > 0) continue;
    const char* a = argv[i];
    if (!animate && !strcmp(a, "--also")) { /* repeatable */
      const char* val = cli_value(cmd, argc, argv, &i);
      if (!val) return CLI_EXIT_USAGE;
      if (v->nalso == VIEW_MAX_ALSO) {
        cli_error(cmd, "--also: at most %d more gaits", VIEW_MAX_ALSO);
        return CLI_EXIT_USAGE;
      }
      v->also[v->nalso++] = val;
      continue;
    }
    if (cli_once(cmd, &s->seen, a)) return CLI_EXIT_USAGE;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      (animate ? animate_help : view_help)();
      return -1;
    } else if (!strcmp(a, "--quiet")) {
      v->quiet = 1;
    } else if (!strcmp(a, "--out")) {
      if (!(v->out = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else if (!animate && !strcmp(a, "--recording")) {
      if (!(v->recording = cli_value(cmd, argc, argv, &i))) return CLI_EXIT_USAGE;
    } else if (!strcmp(a, "--fps")) {
      const char* val = cli_value(cmd, argc, argv, &i);
      if (!val || !cli_double(cmd, a, val, &v->fps)) return CLI_EXIT_USAGE;
      if (!(v->fps > 0) || v->fps > VIEW_MAX_FPS) {
        cli_error(cmd, "--fps: %g frames/s must be > 0 and <= %g", v->fps, VIEW_MAX_FPS);
        return CLI_EXIT_USAGE;
      }
    } else if (animate && !strcmp(a, "--length")) {
      const char* val = cli_value(cmd, argc, argv, &i);
      if (!val || !cli_double(cmd, a, val, &v->length)) return CLI_EXIT_USAGE;
      if (!(v->length > 0) || v->length > CLI_MAX_DURATION) {
        cli_error(cmd, "--length: %g s must be > 0 and <= %g", v->length, CLI_MAX_DURATION);
        return CLI_EXIT_USAGE;
      }
    } else if (animate && !strcmp(a, "--size")) {
      const char* val = cli_value(cmd, argc, argv, &i);
      if (!val) return CLI_EXIT_USAGE;
      char w[32], h[32], extra;
      const char* xp = strchr(val, 'x');
      if (!xp || xp == val || (size_t)(xp - val) >= sizeof(w) || strlen(xp + 1) >= sizeof(h) ||
          sscanf(val, "%*[0-9]%c", &extra) != 1 || extra != 'x') {
        cli_error(cmd, "--size: '%s' is not WIDTHxHEIGHT in pixels (e.g. 640x360)", val);
        return CLI_EXIT_USAGE;
      }
      memcpy(w, val, (size_t)(xp - val));
      w[xp - val] = 0;
      strcpy(h, xp + 1);
      if (!cli_int(cmd, "--size (width)", w, 16, VIEW_MAX_SIDE, &v->width) ||
          !cli_int(cmd, "--size (height)", h, 16, VIEW_MAX_SIDE, &v->height))
        return CLI_EXIT_USAGE;
    } else if (animate && !strcmp(a, "--thrust")) {
      v->thrust = 1;
    } else {
      cli_error(cmd, "unknown option '%s' (see 'lighthill %s --help')", a, cmd);
      return CLI_EXIT_USAGE;
    }
  }
  if (!v->out && !v->recording) {
    cli_error(cmd, "--out FILE is required (%ssee 'lighthill %s --help')",
              animate ? "" : "or --recording FILE.json; ", cmd);
    return CLI_EXIT_USAGE;
  }
  return 0;
}

/* Model, gait, output path; 0 or the exit status (printed). */
static int prepare(const char* cmd, cliSim* s, const viewOpts* v, lhModel** m, lhGait* g, char* res,
                   size_t rn) {
  if (cli_sim_finish(cmd, s, m, g)) return CLI_EXIT_USAGE;
  return cli_out_resolve(cmd, "--out", v->out, res, rn);
}

/* The gait of --also SPEC: base changed by SPEC's key=value pairs, checked as the first gait is
 * (lh_gait_validate, lh_run_check_opts). 0 ok, else CLI_EXIT_USAGE (printed). */
static int also_gait(const char* cmd, const char* spec, const lhGait* base, const lhModel* m,
                     const cliSim* s, lhGait* g) {
  static const char* const keys[] = {"freq", "amp", "waves", "turn", "ramp"};
  char buf[VIEW_MAX_SPEC];
  *g = *base;
  if (!spec[0] || strlen(spec) >= sizeof(buf)) {
    cli_error(cmd,
              "--also: '%.40s%s' must be 1 to %d bytes of key=value pairs (freq, amp, "
              "waves, turn, ramp) or cpg/law",
              spec, strlen(spec) > 40 ? "..." : "", VIEW_MAX_SPEC - 1);
    return CLI_EXIT_USAGE;
  }
  strcpy(buf, spec);
  int seen = 0; /* a bit per key, and 1 << 5 for cpg/law */
  char* save = NULL;
  for (char* tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    if (!strcmp(tok, "cpg") || !strcmp(tok, "law")) {
      if (seen & 32) {
        cli_error(cmd, "--also '%s': cpg/law given twice", spec);
        return CLI_EXIT_USAGE;
      }
      seen |= 32;
      g->cpg = !strcmp(tok, "cpg");
      continue;
    }
    char* eq = strchr(tok, '=');
    int k = -1;
    if (eq) {
      *eq = 0;
      for (int j = 0; j < 5; j++)
        if (!strcmp(tok, keys[j])) k = j;
    }
    if (k < 0) {
      cli_error(cmd,
                "--also '%s': '%s' is not key=value with a key of freq, amp, waves, turn, "
                "ramp (or cpg, law)",
                spec, tok);
      return CLI_EXIT_USAGE;
    }
    if (seen & (1 << k)) {
      cli_error(cmd, "--also '%s': %s given twice", spec, keys[k]);
      return CLI_EXIT_USAGE;
    }
    seen |= 1 << k;
    char opt[48];
    snprintf(opt, sizeof(opt), "--also %s", keys[k]);
    double x;
    if (!cli_double(cmd, opt, eq + 1, &x)) return CLI_EXIT_USAGE;
    if (k == 0) g->freq = x;
    if (k == 1) g->amp = x * M_PI / 180.0;
    if (k == 2) g->waves = x;
    if (k == 3) g->turn = x;
    if (k == 4) g->ramp = x;
  }
  if (!seen) {
    cli_error(cmd, "--also '%s': no key=value pair", spec);
    return CLI_EXIT_USAGE;
  }
  lhModelFault f;
  char err[LH_ERRLEN];
  lhRunOpts ro = cli_run_opts(s);
  if (!(g->freq > 0) || !(g->ramp >= 0)) {
    cli_error(cmd, "--also '%s': freq must be > 0 Hz and ramp >= 0 s", spec);
    return CLI_EXIT_USAGE;
  }
  if (lh_gait_validate(g, &f)) {
    cli_error(cmd, "--also '%s': %s", spec, f.msg);
    return CLI_EXIT_USAGE;
  }
  if (lh_run_check_opts(m, g, &ro, err, sizeof(err))) {
    cli_error(cmd, "--also '%s': %s", spec, err);
    return CLI_EXIT_USAGE;
  }
  return 0;
}

int cmd_view(int argc, char** argv) {
  const char* cmd = "view";
  cliSim s;
  viewOpts v;
  int rc = parse(cmd, argc, argv, 0, &s, &v);
  if (rc) return rc < 0 ? 0 : rc;
  lhModel* m = NULL;
  lhGait g[1 + VIEW_MAX_ALSO];
  viewRun r[1 + VIEW_MAX_ALSO];
  memset(r, 0, sizeof(r));
  const int nrun = 1 + v.nalso;
  char* text = NULL;
  if (cli_sim_finish(cmd, &s, &m, &g[0])) {
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  { /* the page and the recording: two files (or one of them on stdout) */
    static const char* const opts[2] = {"--out", "--recording"};
    const char* const paths[2] = {v.out, v.recording};
    if ((rc = cli_outs_distinct(cmd, 2, opts, paths))) goto done;
  }
  for (int k = 1; k < nrun; k++)
    if ((rc = also_gait(cmd, v.also[k - 1], &g[0], m, &s, &g[k]))) goto done;
  for (int k = 0; k < nrun; k++) {
    r[k].fps = v.fps;
    char who[VIEW_MAX_SPEC + 32] = "";
    if (k > 0) snprintf(who, sizeof(who), "--also '%s': ", v.also[k - 1]);
    if ((rc = record(cmd, &s, m, &g[k], 1.0 / v.fps, "--fps", who,
                     !v.quiet && cli_progress_enabled(), &r[k])))
      goto done;
  }
  size_t len = 0; /* one gait, or several: {"format", "version", "runs": [recording, ...]} */
  if (!(text = recording_text(m, g, &s, r, nrun, &len))) {
    cli_error(cmd, "out of memory (the recording's JSON)");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  const char* tpl = (const char*)lh_viewer_html;
  const char* mark = strstr(tpl, VIEW_MARK);
  if (!mark) { /* a broken build: the template lost its marker */
    cli_error(cmd, "the embedded viewer template has no %s", VIEW_MARK);
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  cliOut o;
  if (v.out) {
    if ((rc = cli_out_open(cmd, &o, v.out))) goto done;
    fwrite(tpl, 1, (size_t)(mark - tpl), o.f);
    fwrite(text, 1, len, o.f);
    const char* rest = mark + strlen(VIEW_MARK);
    fwrite(rest, 1, lh_viewer_html_len - (size_t)(rest - tpl), o.f);
    if (cli_out_commit(cmd, &o)) {
      rc = CLI_EXIT_FAIL;
      goto done;
    }
  }
  if (v.recording) { /* the same JSON text as the page's, alone (docs/file-formats.md) */
    if ((rc = cli_out_open(cmd, &o, v.recording))) goto done;
    fwrite(text, 1, len, o.f);
    if (cli_out_commit(cmd, &o)) {
      rc = CLI_EXIT_FAIL;
      goto done;
    }
  }
  if (!v.quiet && v.out)
    fprintf(stderr, "lighthill view: %s: %d gait%s, %ld frames of %g s, open it in a browser\n",
            v.out, nrun, nrun > 1 ? "s" : "", r[0].rec.n, s.duration);
  if (!v.quiet && v.recording)
    fprintf(stderr, "lighthill view: %s: the recording (%d gait%s, %ld frames; JSON)\n",
            v.recording, nrun, nrun > 1 ? "s" : "", r[0].rec.n);
done:
  free(text);
  for (int k = 0; k < nrun; k++) run_free(&r[k]);
  lh_model_free(m);
  return rc;
}

/* ---- animate ------------------------------------------------------------------------------- */

/* The directory holding lighthill/<module>.py: the installed package beside this executable
 * (<bindir>/../LH_PYTHON_DIR), else the source tree's python/. 0 ok. */
static int python_dir(char* dir, size_t n, const char* module) {
  char exe[CLI_PATHMAX];
  ssize_t k = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  struct stat sb;
  char probe[CLI_PATHMAX + 64];
  if (k > 0) {
    exe[k] = 0;
    char* sl = strrchr(exe, '/');
    if (sl) {
      *sl = 0;
      if (snprintf(dir, n, "%s/../%s", exe, LH_PYTHON_DIR) < (int)n &&
          snprintf(probe, sizeof(probe), "%s/lighthill/%s.py", dir, module) < (int)sizeof(probe) &&
          stat(probe, &sb) == 0 && S_ISREG(sb.st_mode))
        return 0;
    }
  }
  if (snprintf(dir, n, "%s", LH_SOURCE_PYTHON_DIR) >= (int)n ||
      snprintf(probe, sizeof(probe), "%s/lighthill/%s.py", dir, module) >= (int)sizeof(probe))
    return -1;
  return stat(probe, &sb) == 0 && S_ISREG(sb.st_mode) ? 0 : -1;
}

/* The path of the liblighthill this process runs (for the package to load the same one). */
static const char* library_path(void) {
  Dl_info info;
  union {
    const char* (*fn)(void);
    void* p;
  } sym; /* a function's address as dladdr takes it */
  sym.fn = lh_version;
  if (dladdr(sym.p, &info) && info.dli_fname && info.dli_fname[0] == '/') return info.dli_fname;
  return NULL;
}

static const char* python_interp(void) {
  const char* p = getenv("LIGHTHILL_PYTHON");
  if (p && *p) return p;
  return access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
}

int cli_python_run(const char* cmd, const char* module, const char* const* opts, const char* text,
                   size_t len) {
  char pydir[CLI_PATHMAX], mod[64];
  snprintf(mod, sizeof(mod), "lighthill.%s", module);
  if (python_dir(pydir, sizeof(pydir), module)) {
    cli_error(cmd, "the renderer lighthill/%s.py is not installed (looked in %s)", module, pydir);
    return CLI_EXIT_FAIL;
  }
  const char* py = python_interp();
  const char* args[24];
  int na = 0;
  args[na++] = py;
  args[na++] = "-m";
  args[na++] = mod;
  for (int k = 0; opts[k] && na < 22; k++) args[na++] = opts[k];
  args[na++] = "-";
  args[na] = NULL;
  int pfd[2];
  if (pipe(pfd) != 0) {
    cli_error(cmd, "cannot start the renderer: %s", strerror(errno));
    return CLI_EXIT_FAIL;
  }
  fflush(stdout);
  fflush(stderr);
  const pid_t parent = getpid();
  pid_t pid = fork();
  if (pid < 0) {
    cli_error(cmd, "cannot start the renderer: %s", strerror(errno));
    close(pfd[0]);
    close(pfd[1]);
    return CLI_EXIT_FAIL;
  }
  if (pid == 0) {
#ifdef __linux__
    /* the renderer dies with this process (a killed CLI must not leave it writing the
     * temporary file its signal handler removed) */
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
#endif
    dup2(pfd[0], 0);
    close(pfd[0]);
    close(pfd[1]);
    const char* old = getenv("PYTHONPATH");
    size_t pl = strlen(pydir) + (old ? strlen(old) + 1 : 0) + 1;
    char* pp = malloc(pl);
    if (pp) {
      snprintf(pp, pl, "%s%s%s", pydir, old && *old ? ":" : "", old ? old : "");
      setenv("PYTHONPATH", pp, 1);
    }
    const char* lib = library_path();
    if (lib) setenv("LIGHTHILL_LIBRARY", lib, 1);
    signal(SIGPIPE, SIG_DFL);
    execvp(py, (char* const*)args);
    fprintf(stderr, "lighthill %s: cannot run %s: %s\n", cmd, py, strerror(errno));
    _exit(127);
  }
  close(pfd[0]);
  /* the renderer may exit before reading everything: a write error then, not SIGPIPE */
  struct sigaction ign, old;
  memset(&ign, 0, sizeof(ign));
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  sigaction(SIGPIPE, &ign, &old);
  size_t off = 0;
  while (off < len) {
    ssize_t w = write(pfd[1], text + off, len - off);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) break;
    off += (size_t)w;
  }
  close(pfd[1]);
  sigaction(SIGPIPE, &old, NULL);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) {
      cli_error(cmd, "lost the renderer: %s", strerror(errno));
      return CLI_EXIT_FAIL;
    }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && off == len) return 0;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
    cli_error(cmd, "the renderer (%s -m %s) exited before reading the whole %s", py, mod,
              strcmp(module, "animate") ? "input" : "recording");
  else if (WIFEXITED(status))
    cli_error(cmd, "the renderer (%s -m %s) failed with exit status %d", py, mod,
              WEXITSTATUS(status));
  else if (WIFSIGNALED(status))
    cli_error(cmd, "the renderer (%s -m %s) was killed by signal %d", py, mod, WTERMSIG(status));
  return CLI_EXIT_FAIL;
}

/* Run the renderer on the recording text, writing `path` in format fmt; 0 or the exit status. */
static int render(const char* cmd, const char* text, size_t len, const char* path, const char* fmt,
                  const viewOpts* v, int progress) {
  char fps[32], size[64];
  snprintf(fps, sizeof(fps), "%.17g", v->fps);
  snprintf(size, sizeof(size), "%ldx%ld", v->width, v->height);
  const char* opts[12];
  int na = 0;
  opts[na++] = "--out";
  opts[na++] = path;
  opts[na++] = "--format";
  opts[na++] = fmt;
  opts[na++] = "--fps";
  opts[na++] = fps;
  opts[na++] = "--size";
  opts[na++] = size;
  if (v->thrust) opts[na++] = "--thrust";
  if (progress) opts[na++] = "--progress";
  opts[na] = NULL;
  return cli_python_run(cmd, "animate", opts, text, len);
}

int cmd_animate(int argc, char** argv) {
  const char* cmd = "animate";
  cliSim s;
  viewOpts v;
  int rc = parse(cmd, argc, argv, 1, &s, &v);
  if (rc) return rc < 0 ? 0 : rc;
  if (cli_no_stdout(cmd, "--out", v.out,
                    "the video is binary, and the renderer writes a file that is renamed at the "
                    "end"))
    return CLI_EXIT_USAGE;
  size_t ol = strlen(v.out);
  const char* fmt = NULL;
  if (ol > 4 && !strcasecmp(v.out + ol - 4, ".mp4")) fmt = "mp4";
  if (ol > 4 && !strcasecmp(v.out + ol - 4, ".gif")) fmt = "gif";
  if (!fmt) {
    cli_error(cmd, "--out: '%s' must end in .mp4 or .gif (the format)", v.out);
    return CLI_EXIT_USAGE;
  }
  if (!strcmp(fmt, "mp4") && (v.width % 2 || v.height % 2)) {
    cli_error(cmd, "--size: %ldx%ld: an MP4 (H.264, yuv420p) needs an even width and height",
              v.width, v.height);
    return CLI_EXIT_USAGE;
  }
  lhModel* m = NULL;
  lhGait g;
  viewRun r;
  memset(&r, 0, sizeof(r));
  char res[CLI_PATHMAX];
  char* text = NULL;
  if ((rc = prepare(cmd, &s, &v, &m, &g, res, sizeof(res)))) goto done;
  const double length = v.length > 0 ? v.length : s.duration;
  const double nf = floor(v.fps * length + 0.5);
  if (!(nf >= 1) || nf > VIEW_MAX_FRAMES) {
    cli_error(cmd, "--fps %g x --length %g s gives %.0f frames: need 1 to %g", v.fps, length, nf,
              VIEW_MAX_FRAMES);
    rc = CLI_EXIT_USAGE;
    goto done;
  }
  r.fps = v.fps;
  r.length = length;
  const int progress = !v.quiet && cli_progress_enabled();
  if ((rc = record(cmd, &s, m, &g, s.duration / nf, "--fps/--length", "", progress, &r))) goto done;
  size_t len = 0;
  if (!(text = recording_text(m, &g, &s, &r, 1, &len))) {
    cli_error(cmd, "out of memory (the recording's JSON)");
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  cliOut o;
  if ((rc = cli_out_open(cmd, &o, v.out))) goto done;
  if ((rc = render(cmd, text, len, o.tmp, fmt, &v, progress))) {
    cli_out_abort(&o);
    goto done;
  }
  struct stat sb;
  if (stat(o.tmp, &sb) != 0 || sb.st_size == 0) {
    cli_error(cmd, "the renderer wrote nothing into '%s'", o.tmp);
    cli_out_abort(&o);
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (cli_out_commit(cmd, &o)) {
    rc = CLI_EXIT_FAIL;
    goto done;
  }
  if (!v.quiet)
    fprintf(stderr, "lighthill animate: %s: %ld frames, %ldx%ld, %g frames/s\n", v.out, r.rec.n,
            v.width, v.height, v.fps);
done:
  free(text);
  run_free(&r);
  lh_model_free(m);
  return rc;
}
