/* SPDX-License-Identifier: MIT */
/* Recordings: the midline (and the thrust components) at a fixed frame interval of a run, and
 * the statistics of every completed period: what animations and the viewer draw. */
#include "lighthill/experiments.h"
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

long lh_record_frames(double duration, double interval) {
  if (!(duration >= 0) || !(interval > 0) || !isfinite(duration / interval) ||
      duration / interval > 1e9)
    return 0;
  return (long)floor(duration / interval + 1e-9) + 1;
}

typedef struct {
  lhRecording* rec;
  const lhRunOpts* user_opts;
  double tol; /* a sample stands for frame k when t >= k interval - tol (half a step) */
} recCtx;

static int rec_sample(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  recCtx* c = (recCtx*)user;
  lhRecording* r = c->rec;
  if (r->n < r->cap && d->time >= (double)r->n * r->interval - c->tol) {
    double *x = d->work->lx, *y = d->work->ly, *z = d->work->lz; /* d's scratch */
    const int np = r->z ? lh_midline3d(m, d, x, y, z, NULL) : lh_midline(m, d, x, y, NULL);
    const long k = r->n;
    r->np = np;
    r->t[k] = d->time;
    const long S = r->stride;
    for (int p = 0; p < r->stride; p++) {
      r->x[k * S + p] = p < np ? x[p] : NAN;
      r->y[k * S + p] = p < np ? y[p] : NAN;
      if (r->z) r->z[k * S + p] = p < np ? z[p] : NAN;
    }
    if (r->thrust)
      for (int s = 0; s < 4; s++) {
        r->thrust[8 * k + 2 * s] = o->thrust[s][0];
        r->thrust[8 * k + 2 * s + 1] = o->thrust[s][1];
      }
    r->n++;
  }
  const lhRunOpts* uo = c->user_opts;
  return uo->on_sample ? uo->on_sample(uo->user, m, d, o) : 0;
}

static void rec_period(void* user, const lhPeriodStat* s) {
  recCtx* c = (recCtx*)user;
  lhRecording* r = c->rec;
  if (r->periods && r->nperiods < r->pcap) r->periods[r->nperiods] = *s;
  if (!r->periods || r->nperiods < r->pcap) r->nperiods++;
  const lhRunOpts* uo = c->user_opts;
  if (uo->on_period) uo->on_period(uo->user, s);
}

int lh_record(const lhModel* m, lhData* d, const lhGait* g, const lhRunOpts* o, lhRecording* rec,
              lhExpResult* r) {
  if (!m || !d || !g || !o || !rec || !r) return LH_ERR_ARG;
  rec->n = rec->nperiods = 0;
  rec->np = 0;
  if (!(rec->interval >= o->dt) || !isfinite(rec->interval) || rec->cap < 1 || !rec->t || !rec->x ||
      !rec->y || rec->pcap < 0 || (rec->pcap > 0 && !rec->periods)) {
    snprintf(d->msg, sizeof(d->msg),
             "record: the frame interval (%g s) must be finite and >= dt (%g s), and the "
             "recording needs arrays for at least one frame",
             rec->interval, o->dt);
    memset(r, 0, sizeof(*r));
    r->res.status = LH_ERR_ARG;
    return LH_ERR_ARG;
  }
  if (rec->stride < lh_midline_size(m) || !lh_fits(m, d)) {
    snprintf(d->msg, sizeof(d->msg), "%s",
             !lh_fits(m, d) ? "record: the data was made for a smaller model (lh_data_new(m))"
                            : "record: the recording's stride must be at least lh_midline_size(m)");
    memset(r, 0, sizeof(*r));
    r->res.status = LH_ERR_ARG;
    return LH_ERR_ARG;
  }
  recCtx c = {rec, o, 0.5 * o->dt};
  lhRunOpts ro = *o;
  ro.on_sample = rec_sample;
  ro.on_period = NULL;
  ro.every = 1;
  ro.user = &c;
  return lh_run_experiment(m, d, g, &ro, rec_period, &c, r);
}
