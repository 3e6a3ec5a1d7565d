/* SPDX-License-Identifier: MIT */
/* lighthill model: print a model as a model file, or check a model file and print what it
 * derives (docs/model-format.md). */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char* const cmd = "model";

static void usage(FILE* f) {
  fprintf(f, "usage: lighthill model show [--model FILE]\n"
             "       lighthill model check FILE\n"
             "       lighthill model list\n\n"
             "  show    print the model (default: the built-in AmphiBot III) as a model file on\n"
             "          stdout; loading that output gives back the identical model\n"
             "  check   validate FILE and print what it derives: masses, lengths, added mass\n"
             "          per length mu, C_1, C_2, numbers of bodies, joints and motors\n"
             "  list    the shipped models (models/, installed in share/lighthill/models), one\n"
             "          line each, and where they are: --model NAME (or NAME.json) loads one\n"
             "          wherever the command runs (FILE: a file, else a shipped model's name)\n\n"
             "The format is described in docs/model-format.md. Exit status: 0 ok, 1 output\n"
             "could not be written, 2 bad usage or a bad model file (the message names the\n"
             "file, line and key).\n");
}

static void usage_show(FILE* f) {
  fprintf(f, "usage: lighthill model show [--model FILE]\n\n"
             "Print the model as a model file (JSON) on stdout: the built-in AmphiBot III, or\n"
             "FILE after validation: the keys it gives and every value that differs from its\n"
             "default rule (docs/model-format.md, Writing), every number exact.\n");
}

static void usage_check(FILE* f) {
  fprintf(f, "usage: lighthill model check FILE\n\n"
             "Validate the model file FILE and print what it derives: total mass (kg), straight\n"
             "length (m), added mass per length mu (kg/m), C_1 and C_2 (kg/m^2) per segment (once\n"
             "if all segments agree), and the numbers of bodies, joints and motors.\n"
             "Exit status 2 and a message naming the file, line, key and rule when it is bad.\n");
}

static int is_help(const char* a) {
  return !strcmp(a, "--help") || !strcmp(a, "-h");
}

static int show(int argc, char** argv) {
  const char* path = NULL;
  cliSeen seen = {{0}, 0};
  for (int i = 1; i < argc; i++) {
    if (cli_once("model show", &seen, argv[i])) return CLI_EXIT_USAGE;
    if (is_help(argv[i])) {
      usage_show(stdout);
      return 0;
    } else if (!strcmp(argv[i], "--model")) {
      if (!(path = cli_value("model show", argc, argv, &i))) return CLI_EXIT_USAGE;
    } else {
      cli_error(cmd, "show: unknown argument '%s' (see 'lighthill model show --help')", argv[i]);
      return CLI_EXIT_USAGE;
    }
  }
  lhModel* m = NULL;
  if (cli_load_model(cmd, path, &m)) {
    lh_model_free(m);
    return m || !path ? CLI_EXIT_FAIL : CLI_EXIT_USAGE; /* (out of memory: no model) */
  }
  char* s = lh_model_to_json(m);
  lh_model_free(m);
  if (!s) {
    cli_error(cmd, "out of memory");
    return CLI_EXIT_FAIL;
  }
  fputs(s, stdout); /* a failed write is reported once, by main (cli_stdout_finish) */
  free(s);
  return 0;
}

/* one line "label: v unit" when all segments agree, else the values in segment order */
static void per_segment(const lhModel* m, const char* label, const double* v, const char* unit) {
  int all = 1, first = -1;
  for (int j = 0; j < m->nbody; j++)
    if (m->body_segment[j]) {
      if (first < 0) first = j;
      all &= v[j] == v[first];
    }
  if (all) {
    printf("%-28s %.8g %s (all segments)\n", label, v[first], unit);
    return;
  }
  printf("%-28s", label);
  for (int j = 0; j < m->nbody; j++)
    if (m->body_segment[j]) printf(" %.8g", v[j]);
  printf(" %s (segments, head to tail)\n", unit);
}

static int check(int argc, char** argv) {
  const char* path = NULL;
  for (int i = 1; i < argc; i++) {
    if (is_help(argv[i])) {
      usage_check(stdout);
      return 0;
    } else if (argv[i][0] == '-' && argv[i][1]) {
      cli_error(cmd, "check: unknown option '%s' (see 'lighthill model check --help')", argv[i]);
      return CLI_EXIT_USAGE;
    } else if (path) {
      cli_error(cmd, "check: one FILE only ('%s' and '%s')", path, argv[i]);
      return CLI_EXIT_USAGE;
    } else {
      path = argv[i];
    }
  }
  if (!path) {
    cli_error(cmd, "check: needs a FILE (see 'lighthill model check --help')");
    return CLI_EXIT_USAGE;
  }
  lhModel* m = NULL;
  char err[LH_ERRLEN], file[CLI_PATHMAX];
  if (cli_model_find(cmd, path, file, sizeof(file))) /* a file, or a shipped model's name */
    return CLI_EXIT_USAGE;
  int st = lh_model_load_file(file, &m, err, sizeof(err));
  if (st) {
    cli_error(cmd, "%s", err);
    return st == LH_ERR_NOMEM ? CLI_EXIT_FAIL : CLI_EXIT_USAGE;
  }
  int nsea = 0, nmot = 0, npas = 0, nseg = 0;
  for (int i = 0; i < m->nmod; i++) {
    nsea += m->mod_kind[i] == LH_MODULE_SEA;
    nmot += m->mod_kind[i] == LH_MODULE_MOTOR;
    npas += m->mod_kind[i] == LH_MODULE_PASSIVE;
  }
  for (int j = 0; j < m->nbody; j++) nseg += m->body_segment[j];
  printf("%s: ok\n", file);
  printf("%-28s %s\n", "name:", m->name);
  printf("%-28s %d (%d sea, %d motor, %d passive)\n", "modules:", m->nmod, nsea, nmot, npas);
  printf("%-28s %d (%d segments, %d shafts)\n", "bodies:", m->nbody, nseg, m->nbody - nseg);
  printf("%-28s %d (%d motor, %d spring)\n", "joints:", m->njnt, m->nmotor, m->njnt - m->nmotor);
  printf("%-28s %d\n", "motors:", m->nmotor);
  printf("%-28s %.8g kg\n", "total mass:", m->total_mass);
  printf("%-28s %.8g m\n", "straight length:", m->total_length);
  per_segment(m, "added mass per length mu:", m->seg_ma, "kg/m");
  per_segment(m, "C_1 (axial, C_f rho P):", m->seg_C1, "kg/m^2");
  per_segment(m, "C_2 (lateral, C_d rho h):", m->seg_C2, "kg/m^2");
  if (lh_model_is_3d(m)) { /* docs/3d.md */
    int ax[3] = {0, 0, 0}; /* yaw, pitch, roll joints, by the largest axis component */
    double net = 0;
    for (int j = 1; j <= m->njnt; j++) {
      const double x = fabs(m->jnt_a[j][0]), y = fabs(m->jnt_a[j][1]), z = fabs(m->jnt_a[j][2]);
      ax[z >= x && z >= y ? 0 : y >= x ? 1 : 2]++;
    }
    for (int j = 0; j <= m->njnt; j++) net += m->grav_f[j];
    printf("%-28s 3-D: %d yaw, %d pitch, %d roll joints\n", "path:", ax[0], ax[1], ax[2]);
    per_segment(m, "added mass across b mu_b:", m->seg_mb, "kg/m");
    printf("%-28s %.8g N (weight - buoyancy, g = %g m/s^2)\n", "net weight:", net, m->gravity);
  }
  lh_model_free(m);
  return 0; /* a failed write is reported once, by main (cli_stdout_finish) */
}

int cmd_model(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return CLI_EXIT_USAGE;
  }
  if (is_help(argv[1]) || !strcmp(argv[1], "help")) {
    usage(stdout);
    return 0;
  }
  if (!strcmp(argv[1], "show")) return show(argc - 1, argv + 1);
  if (!strcmp(argv[1], "check")) return check(argc - 1, argv + 1);
  if (!strcmp(argv[1], "list")) {
    if (argc > 2 && is_help(argv[2])) {
      usage(stdout);
      return 0;
    }
    if (argc > 2) {
      cli_error(cmd, "list: takes no argument ('%s'; see 'lighthill model --help')", argv[2]);
      return CLI_EXIT_USAGE;
    }
    return cli_model_list("model list");
  }
  cli_error(cmd, "unknown subcommand '%s' (show, check or list; see 'lighthill model --help')",
            argv[1]);
  return CLI_EXIT_USAGE;
}
