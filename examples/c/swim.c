/* SPDX-License-Identifier: MIT */
/* Swim AmphiBot III with the default gait of the paper (nu = 1 Hz, A = 25 deg, k = 0.5) for 10 s
 * and print the cruising speed. Build against an installed lighthill:
 *   cc swim.c $(pkg-config --cflags --libs lighthill) -o swim
 * or with CMake: find_package(lighthill) and target_link_libraries(swim lighthill::lighthill). */
#include <lighthill/lighthill.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(void) {
  if (strcmp(lh_version(), LH_VERSION) != 0)
    fprintf(stderr, "note: built against lighthill %s, running %s\n", LH_VERSION, lh_version());
  lhModel* m = lh_model_amphibot3();     /* the library's, sized to the robot: lh_model_free */
  lhData* d = m ? lh_data_new(m) : NULL; /* sized to m: lh_data_free */
  if (!m || !d) return 1;
  lhGait g = lh_gait_default();
  lhRunOpts o = lh_run_opts_default(); /* 10 s, RK4, dt = 5e-4 s */
  lhResult res;
  int st = lh_run(m, d, &g, &o, &res);
  if (st != LH_OK) {
    fprintf(stderr, "swim: %s\n", d->msg);
    lh_model_free(m);
    lh_data_free(d);
    return 1;
  }
  printf("lighthill %s: AmphiBot III swims at %.4f m/s (peak motor torque %.3f N m)\n",
         lh_version(), res.speed, res.max_motor_torque);
  lh_model_free(m);
  lh_data_free(d);
  return 0;
}
