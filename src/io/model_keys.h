/* SPDX-License-Identifier: MIT */
/* The key table of the model file format (docs/model-format.md): one row per key, which the
 * reader (model_read.c), the writer (model_write.c), the loader's fault messages,
 * lh_model_set_values (model_set.c) and lh_model_get_value read. Internal. */
#ifndef LH_IO_MODEL_KEYS_H
#define LH_IO_MODEL_KEYS_H

#include "lighthill/lighthill.h"

#include <stddef.h>

/* Which items a key has one value for (a per-item key), or ON_NONE (one value). */
enum { ON_NONE, ON_SEGMENT, ON_SHAFT, ON_JOINT, ON_MOTOR, ON_SPRING, ON_MODULE, ON_XYZ };
/* (ON_XYZ: the three components x, y, z of one earth-frame vector, environment.current, always
 * written as an array) */

/* What the file's value is. */
enum {
  KT_NUMBER, /* a number; per item: one for all or an array of one per item */
  KT_DEG,    /* a number in degrees, stored in radians (* M_PI / 180) */
  KT_INT,    /* an integer (gauss_points) */
  KT_BOOL,   /* true / false (motor.saturate) */
  KT_STRING, /* name, comment */
  KT_CHOICE, /* one of a few names (quadrature, gait.controller, modules.kind, environment.start) */
  KT_TERMS,  /* fluid.terms: an array of names */
  KT_VEC3,   /* [x, y, z] per item (segment.centre_of_buoyancy) */
  KT_AXIS,   /* an axis name or [x, y, z] per item (joint.axis, modules.axis) */
  KT_HEADER  /* format, version, modules.count */
};

/* The default rule of a key the file leaves out. */
enum {
  R_REQUIRED,    /* none: the key is required (where its group has items) */
  R_ALWAYS,      /* the header and the layout: always written, never derived */
  R_CONST,       /* the row's constant (def) */
  R_ZERO,        /* 0 (width, inertia_x, inertia_y: 0 stands for the rule of docs/3d.md) */
  R_HALF_ML,     /* m l / 2: a uniform segment's first moment */
  R_THIRD_ML2,   /* m l^2 / 3: a uniform slender segment's inertia about O_j */
  R_PREV_LENGTH, /* the length of the previous body: the joint at its end */
  R_NEUTRAL,     /* the neutral volume m / rho_f (where the segments have buoyancy; else none) */
  R_COM,         /* the centre of mass (first_moment / mass, 0, 0) (likewise) */
  R_YAW,         /* the axis z */
  R_GAIT,        /* lh_gait_default's */
  R_TERMS,       /* all three sources (LH_HYDRO_ALL) */
  R_UNNAMED,     /* "unnamed" */
  R_IGNORED      /* comment: not kept */
};

typedef struct lhKeyRow {
  const char* group; /* "segment", ...; NULL: the top level */
  const char* key;
  const char* field; /* the lhModel field (lhModelFault.field); NULL: none */
  int on;            /* ON_* */
  int type;          /* KT_* */
  int rule;          /* R_* */
  double def;        /* R_CONST: the default */
  const char* unit;  /* the file's unit ("" for a pure number, "-" for none) */
  int alias;         /* -1, or the row whose bit and field this key shares (modules.axis for
                        joint.axis, gait.amplitude_rad for gait.amplitude_deg) */
} lhKeyRow;

extern const lhKeyRow lh_key_table[];
extern const int lh_key_count;

/* the row of group.key (group NULL: top level), or -1 */
int lh_key_find(const char* group, const char* key);
/* the row's bit (its alias's) */
static inline int lh_key_bit(int row) {
  return lh_key_table[row].alias >= 0 ? lh_key_table[row].alias : row;
}
static inline int lh_given_get(const unsigned char* g, int row) {
  const int b = lh_key_bit(row);
  return (g[b / 8] >> (b % 8)) & 1;
}
static inline void lh_given_set(unsigned char* g, int row) {
  const int b = lh_key_bit(row);
  g[b / 8] = (unsigned char)(g[b / 8] | (1u << (b % 8)));
}

/* the number of items of kind on (ON_NONE: 1), and the body (segments, shafts) or joint (1..n)
 * of item i */
int lh_key_items(const lhModel* m, int on);
int lh_key_item_index(const lhModel* m, int on, int i);
/* the next body or joint after j (-1: the first) of a per-item kind on, or -1: for (j =
 * lh_key_next(m, on, -1); j >= 0; j = lh_key_next(m, on, j)) walks the items in O(n) */
int lh_key_next(const lhModel* m, int on, int j);
/* the item of body or joint j within its kind, and that kind (ON_SEGMENT/ON_SHAFT for a body,
 * ON_MOTOR/ON_SPRING for a joint) */
int lh_key_item_of_body(const lhModel* m, int j, int* on);
int lh_key_item_of_joint(const lhModel* m, int j, int* on);

/* The double of a KT_NUMBER / KT_DEG row at item index j (a body or joint; ignored for ON_NONE),
 * or NULL for a row that is not one. */
double* lh_key_slot(lhModel* m, int row, int j);
/* the value its default rule gives (R_CONST, R_ZERO, R_HALF_ML, ...; NAN where none) */
double lh_key_default(const lhModel* m, int row, int j);
/* Does the model's value of the row differ from its default rule (bitwise, any item)? */
int lh_key_differs(const lhModel* m, int row);

/* Fill every key that given leaves out by its default rule (the volume where the segments have
 * buoyancy: 0, and *neutral set: the neutral volume is computed once the rules passed). */
void lh_spec_derive(lhModel* m, const unsigned char* given, int* neutral);
/* derive, validate, set the neutral volumes, validate, finalize: LH_OK, or LH_ERR_MODEL with f */
int lh_spec_compile(lhModel* m, lhModelFault* f);
/* the spec bits as the writer and lh_model_set_values see them: given, the header and layout, and
 * every key whose value differs from its rule */
void lh_spec_effective(const lhModel* m, unsigned char out[16]);

/* Parse "group.key" or "group.key[i]" of a numeric key: *row and *index (-1: no index). LH_OK or
 * LH_ERR_ARG with a message naming the key. */
int lh_key_parse(const lhModel* m, const char* key, int* row, long* index, char* err,
                 size_t errlen);

/* the shortest of %.15g..%.17g that reads back as x ("null" when not finite) */
void lh_fmt_num(char* out, size_t outlen, double x);

#endif
