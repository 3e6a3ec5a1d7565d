/* Placeholder: the experiment commands of section 5 (issue 3) are written in this file. */
#include "cli.h"

static int todo(const char* cmd) {
  cli_error(cmd, "not implemented yet");
  return CLI_EXIT_USAGE;
}
int cmd_sweep(int argc, char** argv) { (void)argc; (void)argv; return todo("sweep"); }
int cmd_midlines(int argc, char** argv) { (void)argc; (void)argv; return todo("midlines"); }
int cmd_lateral(int argc, char** argv) { (void)argc; (void)argv; return todo("lateral"); }
int cmd_thrust(int argc, char** argv) { (void)argc; (void)argv; return todo("thrust"); }
int cmd_transient(int argc, char** argv) { (void)argc; (void)argv; return todo("transient"); }
