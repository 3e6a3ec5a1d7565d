/* SPDX-License-Identifier: MIT */
/* Replays files (or every file of directories) through LLVMFuzzerTestOneInput without libFuzzer:
 * the seed corpus and any crash reproducers saved there run in every normal build (ctest). */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

static int run_file(const char* path) {
  FILE* f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "fuzz_main: cannot open %s\n", path);
    return 1;
  }
  size_t cap = 1 << 16, n = 0;
  uint8_t* buf = malloc(cap);
  for (size_t got; buf && (got = fread(buf + n, 1, cap - n, f)) > 0;) {
    n += got;
    if (n == cap) {
      uint8_t* nb = realloc(buf, cap *= 2);
      if (!nb) free(buf);
      buf = nb;
    }
  }
  fclose(f);
  if (!buf) return 1;
  LLVMFuzzerTestOneInput(buf, n);
  free(buf);
  return 0;
}

int main(int argc, char** argv) {
  int files = 0, bad = 0;
  for (int a = 1; a < argc; a++) {
    struct stat sb;
    if (stat(argv[a], &sb) != 0) {
      fprintf(stderr, "fuzz_main: no such file or directory: %s\n", argv[a]);
      bad++;
      continue;
    }
    if (!S_ISDIR(sb.st_mode)) {
      bad += run_file(argv[a]);
      files++;
      continue;
    }
    DIR* d = opendir(argv[a]);
    for (struct dirent* e; d && (e = readdir(d));) {
      if (e->d_name[0] == '.') continue;
      char p[4096];
      snprintf(p, sizeof(p), "%s/%s", argv[a], e->d_name);
      if (stat(p, &sb) == 0 && S_ISREG(sb.st_mode)) bad += run_file(p), files++;
    }
    if (d) closedir(d);
  }
  printf("fuzz_main: %d inputs replayed, %d unreadable\n", files, bad);
  return bad || files == 0;
}
