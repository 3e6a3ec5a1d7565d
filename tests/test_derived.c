/* SPDX-License-Identifier: MIT */
/* The records the hot loops read (src/internal.h): lhModel.planar_body (each body's in-plane
 * M_j + M_react,j entries, d_j, l_j, C_1, C_2), planar_seg (the segments in increasing j) and the
 * 3-D motors' laws (jnt_law3, jnt_law3_k, law3_count) are the bits of the fields they are derived
 * from, on every shipped model, on AmphiBot-like chains of 1 to 40 modules, under every set of
 * fluid terms and after lh_model_set_values edits (a segment longer, the fluid denser): a copy
 * made from a stale field, or not remade by a setter, fails here. Usage: test_derived SOURCE_DIR */
#include "check.h"
#include "internal.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"

#include <stdio.h>
#include <string.h>

static int same(double a, double b) { /* bitwise */
  return memcmp(&a, &b, sizeof(a)) == 0;
}

static void check_model(const lhModel* m, const char* what) {
  int nseg = 0, bad = 0;
  for (int j = 0; j <= m->njnt; j++) {
    const lhPlanarBody* p = &m->planar_body[j];
    const double* M = m->body_Mtot[j];
    bad +=
        !same(p->M00, M[0]) || !same(p->M11, M[7]) || !same(p->M15, M[11]) || !same(p->M55, M[35]);
    bad += !same(p->d, j >= 1 ? m->jnt_offset[j] : 0) || !same(p->l, m->body_length[j]);
    bad += !same(p->C1, m->seg_C1[j]) || !same(p->C2, m->seg_C2[j]);
    if (m->body_segment[j]) bad += nseg >= m->planar_nseg || m->planar_seg[nseg++] != j;
  }
  CHECK_TRUE(bad == 0 && nseg == m->planar_nseg,
             "%s: %d entries of planar_body or planar_seg "
             "differ from their fields (%d segments listed, %d in the model)",
             what, bad, m->planar_nseg, nseg);
  int count[3] = {0, 0, 0}, lawbad = 0;
  for (int j = 1; j <= m->njnt; j++) {
    const int L = m->jnt_motor[j] ? lh_axis_law(m->jnt_a[j]) : -1;
    lawbad += m->jnt_law3[j] != L || m->jnt_law3_k[j] != (L >= 0 ? ++count[L] : 0);
  }
  for (int L = 0; L < 3; L++) lawbad += m->law3_count[L] != count[L];
  CHECK_TRUE(lawbad == 0, "%s: %d motor laws differ from their joint axes", what, lawbad);
}

static void check_all_terms(lhModel* m, const char* name) {
  char err[LH_ERRLEN], what[128];
  const int h0 = m->hydro;
  for (int h = 0; h < 8; h++) {
    CHECK_TRUE(lh_model_set_hydro(m, h, err, sizeof(err)) == LH_OK, "%s: %s", name, err);
    snprintf(what, sizeof(what), "%s, fluid terms %d", name, h);
    check_model(m, what);
  }
  CHECK_TRUE(lh_model_set_hydro(m, h0, err, sizeof(err)) == LH_OK, "%s: %s", name, err);
}

int main(int argc, char** argv) {
  const char* src = argc > 1 ? argv[1] : ".";
  static const char* files[] = {"amphibot3", "amphibot3_3d", "eel12", "eel3d", "tapered"};
  char err[LH_ERRLEN], path[4096];
  for (size_t i = 0; i < sizeof(files) / sizeof(files[0]); i++) {
    snprintf(path, sizeof(path), "%s/models/%s.json", src, files[i]);
    lhModel* m = NULL;
    CHECK_TRUE(lh_model_load_file(path, &m, err, sizeof(err)) == LH_OK, "%s: %s", path, err);
    if (!m) continue;
    check_all_terms(m, files[i]);
    /* the setters recompile: a segment longer and a denser fluid move the records with them */
    const char* keys[2] = {"segment.length[1]", "fluid.density"};
    const double vals[2] = {1.5 * m->body_length[m->planar_seg[1]], 1.2 * m->rho_f};
    CHECK_TRUE(lh_model_set_values(m, 2, keys, vals, m, err, sizeof(err)) == LH_OK, "%s: %s",
               files[i], err);
    check_model(m, files[i]);
    lh_model_free(m);
  }
  for (int n = 1; n <= 40; n++) {
    lhModel* m = NULL;
    CHECK_TRUE(lh_model_amphibot_like(n, &m, err, sizeof(err)) == LH_OK, "%d modules: %s", n, err);
    if (!m) continue;
    char name[32];
    snprintf(name, sizeof(name), "%d modules", n);
    check_all_terms(m, name);
    lh_model_free(m);
  }
  return check_summary("test_derived");
}
