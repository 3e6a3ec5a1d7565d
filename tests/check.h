/* SPDX-License-Identifier: MIT */
/* A zero-dependency test harness: CHECK_NEAR / CHECK_TRUE record failures; main returns
 * check_summary(), which prints "N passed, N failed" and the exit status. */
#ifndef LH_CHECK_H
#define LH_CHECK_H
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

static int check_pass_, check_fail_;

#define CHECK_TRUE(cond, ...)                                                                      \
  do {                                                                                             \
    if (cond) {                                                                                    \
      check_pass_++;                                                                               \
    } else {                                                                                       \
      check_fail_++;                                                                               \
      fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);                              \
      fprintf(stderr, __VA_ARGS__);                                                                \
      fprintf(stderr, "\n");                                                                       \
    }                                                                                              \
  } while (0)

/* |a - b| <= abs_tol + rel_tol |b| */
#define CHECK_NEAR(a, b, abs_tol, rel_tol, what)                                                   \
  do {                                                                                             \
    double a_ = (a), b_ = (b);                                                                     \
    CHECK_TRUE(fabs(a_ - b_) <= (abs_tol) + (rel_tol)*fabs(b_), "%s: got %.12g, want %.12g", what, \
               a_, b_);                                                                            \
  } while (0)

/* xorshift64*: uniform in [lo, hi), reproducible on every platform (unlike rand()). */
static inline double check_urand(unsigned long long* state, double lo, double hi) {
  *state ^= *state >> 12;
  *state ^= *state << 25;
  *state ^= *state >> 27;
  unsigned long long x = *state * 0x2545F4914F6CDD1Dull;
  return lo + (hi - lo) * (double)(x >> 11) / 9007199254740992.0;
}

/* A random state and torque of an n-joint robot for the dynamics cross-checks: r in +-0.6 rad,
 * rdot in +-3 rad/s, tau in +-0.5 N m, planar head twist V in +-0.5 m/s, Omega_z in +-1 rad/s. */
static inline void check_random_state(unsigned long long* state, int n, double* r, double* rdot,
                                      double* tau, double eta0[6]) {
  for (int k = 0; k < n; k++) {
    r[k] = check_urand(state, -0.6, 0.6);
    rdot[k] = check_urand(state, -3, 3);
    tau[k] = check_urand(state, -0.5, 0.5);
  }
  for (int k = 0; k < 6; k++) eta0[k] = 0;
  eta0[0] = check_urand(state, -0.5, 0.5);
  eta0[1] = check_urand(state, -0.5, 0.5);
  eta0[5] = check_urand(state, -1, 1);
}

/* Appends printf-style text to buf (size cap) at *len: 0, or -1 when it would not fit (the MJCF
 * builders of the MuJoCo cross-checks). */
static inline int check_append(char* buf, size_t cap, size_t* len, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int k = vsnprintf(buf + *len, cap - *len, fmt, ap);
  va_end(ap);
  if (k < 0 || (size_t)k >= cap - *len) return -1;
  *len += (size_t)k;
  return 0;
}

static inline int check_summary(const char* name) {
  printf("%s: %d passed, %d failed\n", name, check_pass_, check_fail_);
  return check_fail_ ? 1 : 0;
}
#endif
