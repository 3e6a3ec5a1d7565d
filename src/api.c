/* SPDX-License-Identifier: MIT */
/* Small services of the public API: version, state layout, model counts, struct sizes and the
 * offsets that bindings use to view lhData without copying. */
#include "internal.h"
#include "lighthill/experiments.h"
#include "lighthill/fit.h"
#include "lighthill/io.h"
#include "lighthill/optimize.h"
#include "lighthill/sweep_store.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>

const char* lh_version(void) {
  return LH_VERSION;
}

lhStateLayout lh_state_layout(const lhModel* m) {
  lhStateLayout L;
  const int sh = m->dim3 ? LH_Q3_SHIFT : 0; /* 3-D: position and quaternion (7), twist (6) */
  L.pose = 0;
  L.twist = m->dim3 ? LH_Q3_TWIST : 3;
  L.r = LH_Q_R + sh;
  L.rdot = lh_q_rdot(m) + sh;
  L.cpg = lh_q_cpg(m) + sh;
  L.ncpg = 6 * m->nmotor;
  L.nq = lh_state_size(m);
  return L;
}

lhModelInfo lh_model_info(const lhModel* m) {
  lhModelInfo I;
  I.nmod = m->nmod;
  I.njnt = m->njnt;
  I.nbody = m->nbody;
  I.nmotor = m->nmotor;
  I.nq = lh_state_size(m);
  I.total_mass = m->total_mass;
  I.total_length = m->total_length;
  I.torque_limit = m->torque_limit;
  I.hydro = m->hydro;
  I.ngauss = m->ngauss;
  I.quadrature = m->quadrature;
  return I;
}

const char* lh_model_name(const lhModel* m) {
  return m ? m->name : "";
}

lhGait lh_model_gait(const lhModel* m) {
  return m ? m->gait : lh_gait_default();
}

int lh_model_joint_axis(const lhModel* m, int joint, double axis[3]) {
  if (!m || !axis || !m->finalized || joint < 1 || joint > m->njnt) return LH_ERR_ARG;
  for (int k = 0; k < 3; k++) axis[k] = m->jnt_a[joint][k];
  return LH_OK;
}

int lh_model_motor_law(const lhModel* m, int motor) {
  if (!m || !m->finalized || motor < 1 || motor > m->nmotor) return LH_ERR_ARG;
  for (int j = 1; j <= m->njnt; j++) {
    if (m->jnt_motor[j] != motor) continue;
    const double x = fabs(m->jnt_a[j][0]), y = fabs(m->jnt_a[j][1]), z = fabs(m->jnt_a[j][2]);
    return y > z && y >= x ? LH_LAW_PITCH : x > z && x > y ? LH_LAW_ROLL : LH_LAW_YAW;
  }
  return LH_ERR_ARG;
}

lhDataOffsets lh_data_offsets(void) {
  lhDataOffsets o;
  o.time = offsetof(lhData, time);
  o.nq = offsetof(lhData, nq);
  o.q = offsetof(lhData, q);
  o.gait = offsetof(lhData, gait);
  o.ctrl_mode = offsetof(lhData, ctrl_mode);
  o.ctrl = offsetof(lhData, ctrl);
  o.rd = offsetof(lhData, rd);
  o.tau = offsetof(lhData, tau);
  o.pose = offsetof(lhData, pose);
  o.eta = offsetof(lhData, eta);
  o.H = offsetof(lhData, H);
  o.rddot = offsetof(lhData, rddot);
  o.msg = offsetof(lhData, msg);
  return o;
}

size_t lh_sizeof(int which) {
  static const size_t size[] = {
      sizeof(lhModel),       sizeof(lhData),        sizeof(lhGait),       sizeof(lhObs),
      sizeof(lhResult),      sizeof(lhRunOpts),     sizeof(lhPeriodStat), sizeof(lhModelInfo),
      sizeof(lhExpResult),   sizeof(lhStateLayout), sizeof(lhLateral),    sizeof(lhModelFault),
      sizeof(lhDataOffsets), sizeof(lhAdaptive),    sizeof(lhRecording),  sizeof(lhOptVar),
      sizeof(lhOptProblem),  sizeof(lhOptEval),     sizeof(lhOptResult),  sizeof(lhFitParam),
      sizeof(lhFitRow),      sizeof(lhFitProblem),  sizeof(lhFitResult)};
  /* 23..25: the files' structs (sweep_store.h, io.h) */
  static const size_t files[] = {sizeof(lhSweepSpec), sizeof(lhSweepStoreInfo),
                                 sizeof(lhRecordingInfo)};
  if (which >= 23 && which < 26) return files[which - 23];
  if (which == 26) return sizeof(lhBatchSimArrays); /* (experiments.h) */
  return which >= 0 && which < (int)(sizeof(size) / sizeof(size[0])) ? size[which] : 0;
}

void lh_free(void* p) {
  free(p);
}
