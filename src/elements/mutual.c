/* mutual.c — K Lname1 Lname2 k: mutual inductance M = k*sqrt(L1*L2) adds
 * -M di2/dt to L1's branch equation and -M di1/dt to L2's. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "el.h"

extern const el_ops el_inductor;
double el_inductor_value(const el_inst *e);

typedef struct mutual {
  el_inst h;
  char *n1, *n2;
  double k, m;
  int br1, br2;
  int s_12, s_21;
} mutual;


static int k_parse(el_inst *e, el_build *b) {
  mutual *m = (mutual *)e;
  const char *a, *c;
  if (el_read_ref(b, &a) || el_read_ref(b, &c)) return -1;
  if (el_read_number(b, "coupling coefficient", &m->k)) return -1;
  if (el_expect_end(b)) return -1;
  if (!(m->k > -1.0 && m->k <= 1.0) || m->k == 0)
    return el_err(b, 2, "coupling coefficient must be in (-1, 1] and non-zero");
  m->n1 = el_strdup(a);
  m->n2 = el_strdup(c);
  return m->n1 && m->n2 ? 0 : el_err(b, -1, "out of memory");
}

static int k_stamp(el_inst *e, ckt *k) {
  mutual *m = (mutual *)e;
  el_inst *l1 = ckt_find_element(k, m->n1), *l2 = ckt_find_element(k, m->n2);
  const char *bad = !l1 || l1->ops != &el_inductor ? m->n1 : (!l2 || l2->ops != &el_inductor ? m->n2 : NULL);
  if (bad) return diag_error(k->d, &e->loc, "%s: '%s' is not an inductor", e->name, bad);
  if (l1 == l2) return diag_error(k->d, &e->loc, "%s: couples %s to itself", e->name, m->n1);
  m->m = m->k * sqrt(el_inductor_value(l1) * el_inductor_value(l2));
  m->br1 = l1->ops->branch(l1);
  m->br2 = l2->ops->branch(l2);
  ckt_entry(k, m->br1, m->br2, &m->s_12);
  ckt_entry(k, m->br2, m->br1, &m->s_21);
  return 0;
}

static void k_residual(el_inst *e, const ckt_eval *ev) {
  mutual *m = (mutual *)e;
  ev->F[m->br1] -= m->m * ev->yp[m->br2];
  ev->F[m->br2] -= m->m * ev->yp[m->br1];
}

static void k_jacobian(el_inst *e, const ckt_eval *ev) {
  mutual *m = (mutual *)e;
  ev->C[m->s_12] -= m->m;
  ev->C[m->s_21] -= m->m;
}

static void k_destroy(el_inst *e) {
  mutual *m = (mutual *)e;
  free(m->n1);
  free(m->n2);
}

/* Terminals for the topology checks (el_ops.terminals). */
static int mutual_terminals(const el_inst *e, int *nodes, char *kinds) {
  (void)e;
  (void)nodes;
  (void)kinds;
  return 0; /* couples branches, adds no node connection */
}

const el_ops el_mutual = {
    .kind = "mutual inductance",
    .terminals = mutual_terminals,
    .letter = 'k',
    .n_nodes = 0,
    .n_refs = 2,
    .size = sizeof(mutual),
    .syntax = "Kname Lname1 Lname2 k",
    .parse = k_parse,
    .stamp = k_stamp,
    .residual = k_residual,
    .jacobian = k_jacobian,
    .destroy = k_destroy,
};
