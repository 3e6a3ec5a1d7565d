/* SPDX-License-Identifier: MIT */
/* lighthill: command-line front end. Thin: parse, call the library, write files, exit codes. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#ifdef LH_HAVE_MPI
#include "lighthill/mpi.h"
#endif

static const struct {
  const char* name;
  int (*fn)(int, char**);
  const char* help;
} commands[] = {
    {"swim", cmd_swim, "simulate one gait and report speed, pose, thrust split, torques"},
    {"accel", cmd_accel, "forward or hybrid dynamics at one state (JSON stdin -> JSON stdout)"},
    {"bench", cmd_bench, "evaluations per second and real-time factor (a benchmark)"},
    {"model", cmd_model,
     "show a model as a model file, check a model file, list the shipped models"},
    {"sweep", cmd_sweep, "run a grid of gaits on all cores (section 5.3.1-5.3.2) into a CSV"},
    {"midlines", cmd_midlines, "midline snapshots over one cycle 3T-4T (Figs. 8, 12) as CSV"},
    {"lateral", cmd_lateral, "maximal lateral displacement of each segment (Fig. 9) as CSV"},
    {"thrust", cmd_thrust, "the four thrust components over one cycle (Fig. 10) as CSV"},
    {"transient", cmd_transient, "start from rest with the CPG, one snapshot a period (Fig. 13)"},
    {"view", cmd_view, "one gait as a self-contained HTML page that plays it (a browser)"},
    {"animate", cmd_animate, "one gait rendered swimming into an MP4 or GIF (matplotlib)"},
    {"optimize", cmd_optimize, "the fastest (or cheapest) gait under the servo torque limit"},
    {"fit", cmd_fit, "calibrate model values to measured runs (CSV), with uncertainties"},
};

static void usage(FILE* f) {
  fprintf(f,
          "lighthill %s - swimming-robot simulator (Porez, Boyer & Ijspeert model, AmphiBot "
          "III built in)\n\nusage: lighthill COMMAND [OPTIONS]   (lighthill COMMAND --help "
          "for its options)\n\ncommands:\n",
          LH_VERSION);
  for (size_t i = 0; i < sizeof(commands) / sizeof(commands[0]); i++)
    fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].help);
  fprintf(f, "\nexit status: 0 ok, 1 a run failed (diverged, I/O), 2 bad usage or input\n");
}

static int dispatch(int argc, char** argv);

int main(int argc, char** argv) {
  cli_std_fds();
  cli_signals_install();
#ifdef LH_HAVE_MPI
  /* Started as one of several MPI ranks: every command (those that share work over MPI and the
   * others alike) enters MPI here, and the ranks first check that they all run the same command
   * and options (docs/mpi.md): ranks started with different ones would otherwise wait forever
   * for each other. sweep and optimize use this MPI_COMM_WORLD. */
  if (cli_mpi_launched() > 1) {
    int provided;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    char err[LH_ERRLEN];
    int rc = lh_mpi_same_args(MPI_COMM_WORLD, argc, argv, err, sizeof(err)) ? CLI_EXIT_USAGE : 0;
    if (rc)
      fprintf(stderr, "lighthill: %s\n", err);
    else
      rc = dispatch(argc, argv);
    MPI_Finalize();
    return rc;
  }
#endif
  return dispatch(argc, argv);
}

static int dispatch(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return CLI_EXIT_USAGE;
  }
  if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
    usage(stdout);
    return cli_stdout_finish("--help");
  }
  if (!strcmp(argv[1], "--version")) {
    printf("lighthill %s\n", LH_VERSION);
    return cli_stdout_finish("--version");
  }
  for (size_t i = 0; i < sizeof(commands) / sizeof(commands[0]); i++)
    if (!strcmp(argv[1], commands[i].name)) {
      int rc = commands[i].fn(argc - 1, argv + 1);
      /* every command's results on stdout must have been written (full device, closed stdout) */
      int wr = cli_stdout_finish(commands[i].name);
      return rc ? rc : wr;
    }
  fprintf(stderr, "lighthill: unknown command '%s' (try 'lighthill --help')\n", argv[1]);
  return CLI_EXIT_USAGE;
}
