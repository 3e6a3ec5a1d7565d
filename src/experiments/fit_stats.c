/* SPDX-License-Identifier: MIT */
/* The calibration's uncertainties at the optimum (docs/fit.md; experiments/fit_ctx.h): the
 * covariance by cminpack's covar, the standard errors and correlations, the identifiability by
 * the singular values of the column-scaled Jacobian (one-sided Jacobi). */
#include "experiments/fit_ctx.h"
#include "lighthill/io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef LH_HAVE_CMINPACK
#define __cminpack_double__
#include <cminpack.h>
#endif
#ifdef _OPENMP
#include <omp.h>
#endif

#ifdef LH_HAVE_CMINPACK
/* Singular values (largest first) and right singular vectors (columns of v, n x n column-major)
 * of a (m x n column-major, overwritten) by one-sided Jacobi. */
static void svd_jacobi(double* a, long m, int n, double* sv, double* v) {
  for (int i = 0; i < n * n; i++) v[i] = 0;
  for (int i = 0; i < n; i++) v[i * n + i] = 1;
  for (int sweep = 0; sweep < 60; sweep++) {
    double off = 0;
    for (int p = 0; p < n - 1; p++)
      for (int q = p + 1; q < n; q++) {
        double al = 0, be = 0, ga = 0;
        double *ap = a + (size_t)p * (size_t)m, *aq = a + (size_t)q * (size_t)m;
        for (long i = 0; i < m; i++) {
          al += ap[i] * ap[i];
          be += aq[i] * aq[i];
          ga += ap[i] * aq[i];
        }
        if (ga == 0 || fabs(ga) <= 1e-15 * sqrt(al * be)) continue;
        off = fmax(off, fabs(ga) / sqrt(al * be));
        const double zeta = (be - al) / (2 * ga);
        const double t = (zeta >= 0 ? 1 : -1) / (fabs(zeta) + sqrt(1 + zeta * zeta));
        const double cs = 1 / sqrt(1 + t * t), sn = cs * t;
        for (long i = 0; i < m; i++) {
          const double x = ap[i], y = aq[i];
          ap[i] = cs * x - sn * y;
          aq[i] = sn * x + cs * y;
        }
        for (int i = 0; i < n; i++) {
          const double x = v[p * n + i], y = v[q * n + i];
          v[p * n + i] = cs * x - sn * y;
          v[q * n + i] = sn * x + cs * y;
        }
      }
    if (off < 1e-15) break;
  }
  for (int j = 0; j < n; j++) {
    double s = 0;
    for (long i = 0; i < m; i++)
      s += a[(size_t)j * (size_t)m + (size_t)i] * a[(size_t)j * (size_t)m + (size_t)i];
    sv[j] = sqrt(s);
  }
  /* sort by decreasing singular value */
  for (int j = 1; j < n; j++)
    for (int k = j; k > 0 && sv[k] > sv[k - 1]; k--) {
      const double t = sv[k];
      sv[k] = sv[k - 1];
      sv[k - 1] = t;
      for (int i = 0; i < n; i++) {
        const double w = v[k * n + i];
        v[k * n + i] = v[(k - 1) * n + i];
        v[(k - 1) * n + i] = w;
      }
    }
}

/* The covariance, standard errors, correlations and the identifiability at x (residuals f,
 * Jacobian c->jx). */
int lh_fit_statistics(fitCtx* c, const double* x, lhFitResult* out) {
  const lhFitProblem* p = c->p;
  const int n = p->npar;
  const long m = c->nres;
  double* a = malloc(sizeof(double) * (size_t)m * (size_t)n);
  if (!a) return LH_ERR_NOMEM;
  /* covariance of x: (J^T J)^-1 by QR with pivoting and covar */
  memcpy(a, c->jx, sizeof(double) * (size_t)m * (size_t)n);
  int ipvt[LH_FIT_MAXPAR];
  double rdiag[LH_FIT_MAXPAR], acnorm[LH_FIT_MAXPAR], wa[LH_FIT_MAXPAR];
  qrfac((int)m, n, a, (int)m, 1, ipvt, n, rdiag, acnorm, wa);
  for (int j = 0; j < n; j++) a[(size_t)j * (size_t)m + (size_t)j] = rdiag[j];
  const double tol = 1e-14;
  covar(n, a, (int)m, ipvt, tol, wa);
  int singular[LH_FIT_MAXPAR] = {0};
  for (int k = 0; k < n; k++)
    if (!(fabs(rdiag[k]) > tol * fabs(rdiag[0]))) singular[ipvt[k] - 1] = 1;
  const double scale = out->weighted ? 1.0 : out->chi2_red;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      /* covar fills the upper triangle and the lower; read the upper */
      const double v =
          i <= j ? a[(size_t)j * (size_t)m + (size_t)i] : a[(size_t)i * (size_t)m + (size_t)j];
      out->cov[i * n + j] = singular[i] || singular[j] ? NAN : v * scale;
    }
  for (int i = 0; i < n; i++) out->se[i] = sqrt(out->cov[i * n + i]);
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      out->corr[i * n + j] = !(out->se[i] > 0 && out->se[j] > 0) ? NAN
                             : i == j                            ? 1.0
                                      : out->cov[i * n + j] / (out->se[i] * out->se[j]);
  /* identifiability: the column-scaled Jacobian's singular values */
  double norm[LH_FIT_MAXPAR];
  for (int j = 0; j < n; j++) {
    double s = 0;
    for (long i = 0; i < m; i++)
      s += c->jx[(size_t)j * (size_t)m + (size_t)i] * c->jx[(size_t)j * (size_t)m + (size_t)i];
    norm[j] = sqrt(s);
    for (long i = 0; i < m; i++)
      a[(size_t)j * (size_t)m + (size_t)i] =
          norm[j] > 0 ? c->jx[(size_t)j * (size_t)m + (size_t)i] / norm[j] : 0;
  }
  double v[LH_FIT_MAXPAR * LH_FIT_MAXPAR];
  svd_jacobi(a, m, n, out->sv, v);
  free(a);
  const double* vn = v + (size_t)(n - 1) * (size_t)n;
  int big = 0;
  for (int k = 1; k < n; k++)
    if (fabs(vn[k]) > fabs(vn[big])) big = k;
  const double sgn = vn[big] < 0 ? -1 : 1;
  for (int k = 0; k < n; k++) out->null_vec[k] = sgn * vn[k];
  const double rcond = p->rcond > 0 ? p->rcond : 1e-4;
  out->identifiable = out->sv[0] > 0 && out->sv[n - 1] >= rcond * out->sv[0];
  out->identifiability[0] = 0;
  if (!out->identifiable) {
    /* the combination: the values with the largest entries, as relative steps where x != 0 */
    char* b = out->identifiability;
    const size_t bn = sizeof(out->identifiability);
    size_t o = (size_t)snprintf(b, bn,
                                "not identifiable: the smallest singular value of the "
                                "column-scaled Jacobian is %.3g of the largest; the data do not "
                                "determine the combination",
                                out->sv[0] > 0 ? out->sv[n - 1] / out->sv[0] : 0.0);
    double rel[LH_FIT_MAXPAR], rmax = 0;
    int relok = 1;
    for (int k = 0; k < n; k++) {
      rel[k] = norm[k] > 0 && x[k] != 0 ? out->null_vec[k] / (norm[k] * x[k]) : NAN;
      if (fabs(out->null_vec[k]) >= 0.1 * fabs(out->null_vec[big])) {
        if (!isfinite(rel[k]))
          relok = 0;
        else if (fabs(rel[k]) > rmax)
          rmax = fabs(rel[k]);
        if (o < bn)
          o += (size_t)snprintf(b + o, bn - o, " %+.3f %s", out->null_vec[k], p->par[k].key);
      }
    }
    if (o < bn) o += (size_t)snprintf(b + o, bn - o, " (in values scaled by their columns' norms)");
    if (relok && rmax > 0 && o < bn) {
      o += (size_t)snprintf(b + o, bn - o, ": relative changes dx/x in the ratio");
      int first = 1;
      for (int k = 0; k < n && o < bn; k++)
        if (fabs(out->null_vec[k]) >= 0.1 * fabs(out->null_vec[big])) {
          o += (size_t)snprintf(b + o, bn - o, "%s %s %+.3g", first ? "" : " :", p->par[k].key,
                                rel[k] / rmax);
          first = 0;
        }
      if (o < bn) snprintf(b + o, bn - o, " leave every residual unchanged to first order");
    }
  }
  return LH_OK;
}
#endif
