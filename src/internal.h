/* Internal stages of the pipeline (not part of the public API). */
#ifndef LH_INTERNAL_H
#define LH_INTERNAL_H
#include "lighthill/lighthill.h"

/* State offsets. */
#define LH_Q_R 6
static inline int lh_q_rdot(const lhModel* m) {
  return 6 + m->njnt;
}
static inline int lh_q_cpg(const lhModel* m) {
  return 6 + 2 * m->njnt;
}

/* Section 4.1: joint transforms, eta_j (2), zeta_j (5), Kirchhoff biases (7, 12). */
void lh_kinematics(const lhModel* m, lhData* d, const double* r, const double* rdot,
                   const double eta0[6]);
/* Section 3.3: caudal (15, note 9) and resistive (16) forces of the fluid, per source. */
void lh_hydro(const lhModel* m, lhData* d);
/* Sections 4.2-4.3 with notes 3-5: eta0_dot and rddot from tau (d->tau). */
int lh_recursion(const lhModel* m, lhData* d);
/* Section 5.2: set points (21, note 6) or CPG (23, note 7), PD (22), springs; fills d->tau,
 * d->rd, and the CPG derivatives into cpg_dot (may be NULL). */
void lh_control(const lhModel* m, lhData* d, double t, const double* q, double* cpg_dot);

#endif
