/* A zero-dependency test harness: CHECK_NEAR / CHECK_TRUE record failures; main returns
 * check_summary(), which prints "N passed, N failed" and the exit status. */
#ifndef LH_CHECK_H
#define LH_CHECK_H
#include <math.h>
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

static inline int check_summary(const char* name) {
  printf("%s: %d passed, %d failed\n", name, check_pass_, check_fail_);
  return check_fail_ ? 1 : 0;
}
#endif
