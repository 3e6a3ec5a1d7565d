/* SPDX-License-Identifier: MIT */
/* Going ashore (docs/3d.md): AmphiBot III of models/amphibot3_amphibious.json swims towards the
 * beach with its model's gait (k = 0.5), switches to a crawling wave (k = 1, 40 deg) when its
 * head leaves the water (head z above the surface) and stops (amplitude 0) once its whole body is
 * out of the water. A loop of lh_step calls: the gait is changed between steps (d->gait).
 *   go_ashore [MODEL.json]   (default: models/amphibot3_amphibious.json from the source root)
 * Build: cc go_ashore.c $(pkg-config --cflags --libs lighthill) -o go_ashore, or examples' CMake.
 */
#include <lighthill/io.h>
#include <lighthill/experiments.h>
#include <lighthill/lighthill.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define PI 3.14159265358979323846

static int fail(const char* what, const char* msg, lhModel* m, lhData* d) {
  fprintf(stderr, "go_ashore: %s: %s\n", what, msg);
  lh_data_free(d);
  lh_model_free(m);
  return 1;
}

int main(int argc, char** argv) {
  const char* path = argc > 1 ? argv[1] : "models/amphibot3_amphibious.json";
  char err[512];
  lhModel* m = NULL;
  if (lh_model_load_file(path, &m, err, sizeof err) != LH_OK) return fail(path, err, NULL, NULL);
  if (isnan(m->surface_z)) return fail(path, "the model has no surface", m, NULL);
  lhData* d = lh_data_new(m);
  int nv = lh_midline_size(m);
  double* xyz = malloc(3 * (size_t)nv * sizeof *xyz);
  if (!d || !xyz) {
    free(xyz);
    return fail(path, "out of memory", m, d);
  }
  double half_h = 0; /* the deepest belly below the midline: the largest a_b */
  for (int j = 0; j < m->nbody; j++)
    if (m->body_height[j] / 2 > half_h) half_h = m->body_height[j] / 2;
  const double dt = 5e-4, duration = 40, rest = 2;
  lhGait swim = lh_model_gait(m), crawl = swim, stop;
  crawl.waves = 1.0;
  crawl.amp = 40 * PI / 180;
  stop = crawl;
  stop.amp = 0;
  const lhGait* gaits[3] = {&swim, &crawl, &stop};
  for (int i = 0; i < 3; i++)
    if (lh_run_check(m, gaits[i], dt, err, sizeof err) != LH_OK) {
      free(xyz);
      return fail("gait", err, m, d);
    }
  lh_data_reset(m, d, &swim);
  double t_touch = NAN, t_switch = NAN, t_stop = NAN, pos[3], quat[4], ypr[3];
  for (long k = 0; k < (long)(duration / dt + 0.5); k++) {
    if (lh_step(m, d, dt) != LH_OK) {
      free(xyz);
      return fail("step", d->msg, m, d);
    }
    lh_head_pose(m, d, pos, quat, ypr);
    /* neutral and level, the head stays at z = 0 in open water: only the ground lifts it */
    if (isnan(t_touch) && pos[2] > 1e-3) t_touch = d->time;
    if (isnan(t_switch) && pos[2] > m->surface_z) { /* the head leaves the water */
      t_switch = d->time;
      d->gait = crawl;
    }
    if (!isnan(t_switch) && isnan(t_stop)) {
      lh_midline3d(m, d, xyz, xyz + nv, xyz + 2 * nv, NULL);
      double zmin = INFINITY;
      for (int i = 0; i < nv; i++)
        if (xyz[2 * nv + i] < zmin) zmin = xyz[2 * nv + i];
      if (zmin - half_h > m->surface_z) { /* every belly above the surface */
        t_stop = d->time;
        d->gait = stop;
      }
    }
    if (!isnan(t_stop) && d->time >= t_stop + rest) break;
  }
  printf("touch-down %.2f s, gait switch %.2f s, stop %.2f s\n", t_touch, t_switch, t_stop);
  printf("final position at %.2f s: x %.3f m, y %.3f m, z %.3f m (surface %.3f m)\n", d->time,
         pos[0], pos[1], pos[2], m->surface_z);
  free(xyz);
  lh_data_free(d);
  lh_model_free(m);
  return isnan(t_stop) ? 1 : 0;
}
