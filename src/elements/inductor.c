/* inductor.c — L n+ n- value [ic=i]: branch current i (differential),
 * v+ - v- = L di/dt.  Coupling to other inductors is added by K elements. */
#include <math.h>
#include <string.h>

#include "el.h"

typedef struct inductor {
  el_inst h;
  int a, b, br;
  double l, ic;
  int has_ic;
  int s_abr, s_bbr, s_bra, s_brb, s_brbr;
} inductor;

static int l_parse(el_inst *e, el_build *b) {
  inductor *l = (inductor *)e;
  if (el_read_node(b, &l->a) || el_read_node(b, &l->b)) return -1;
  if (l->a == l->b) return el_err(b, 1, "both terminals on the same node (an inductor shorted on itself)");
  if (el_read_number(b, "inductance", &l->l)) return -1;
  const char *key;
  double v;
  int got;
  while ((got = el_read_kv(b, &key, &v)) > 0) {
    if (!strcmp(key, "ic")) {
      l->ic = v;
      l->has_ic = 1;
    } else if (!strcmp(key, "m")) {
      l->l /= v;
    } else {
      return el_err(b, b->pos - 3, "unknown inductor parameter");
    }
  }
  if (got < 0) return -1;
  if (!(l->l > 0) || !isfinite(l->l)) return el_err(b, 2, "inductance must be positive and finite");
  return 0;
}

static int l_setup(el_inst *e, ckt *k) {
  inductor *l = (inductor *)e;
  l->br = ckt_add_unknown(k, e->name, CKT_BRANCH, 1, "current");
  return l->br < 0 ? -1 : 0;
}

static int l_stamp(el_inst *e, ckt *k) {
  inductor *l = (inductor *)e;
  ckt_entry(k, l->a, l->br, &l->s_abr);
  ckt_entry(k, l->b, l->br, &l->s_bbr);
  ckt_entry(k, l->br, l->a, &l->s_bra);
  ckt_entry(k, l->br, l->b, &l->s_brb);
  ckt_entry(k, l->br, l->br, &l->s_brbr);
  return 0;
}

/* The terminal current carries a parallel conductance of tau_reg/L (the
 * dual of the capacitor's, see capacitor.c): i + tau_reg*i'.  It keeps two
 * inductors in series, or an inductor in series with a current source (a
 * cut-set: two states tied algebraically), index 1.  For 1 mH it is a
 * 1 GOhm resistor. */
static void l_residual(el_inst *e, const ckt_eval *ev) {
  inductor *l = (inductor *)e;
  double i = ev->y[l->br] + ev->tau_reg * ev->yp[l->br];
  ev->F[l->a] += i;
  ev->F[l->b] -= i;
  ev->F[l->br] += ev->y[l->a] - ev->y[l->b] - l->l * ev->yp[l->br];
}

static void l_jacobian(el_inst *e, const ckt_eval *ev) {
  inductor *l = (inductor *)e;
  ev->G[l->s_abr] += 1.0;
  ev->G[l->s_bbr] -= 1.0;
  ev->C[l->s_abr] += ev->tau_reg;
  ev->C[l->s_bbr] -= ev->tau_reg;
  ev->G[l->s_bra] += 1.0;
  ev->G[l->s_brb] -= 1.0;
  ev->C[l->s_brbr] -= l->l;
}

static int l_branch(const el_inst *e) { return ((const inductor *)e)->br; }

int el_inductor_ic(const el_inst *e, int *unknown, double *value) {
  const inductor *l = (const inductor *)e;
  *unknown = l->br;
  *value = l->ic;
  return l->has_ic;
}

double el_inductor_value(const el_inst *e) { return ((const inductor *)e)->l; }

/* Terminals for the topology checks (el_ops.terminals). */
static int inductor_terminals(const el_inst *e, int *nodes, char *kinds) {
  const inductor *s = (const inductor *)e;
  nodes[0] = s->a;
  kinds[0] = 'l';
  nodes[1] = s->b;
  kinds[1] = 'l';
  return 2;
}

const el_ops el_inductor = {
    .kind = "inductor",
    .terminals = inductor_terminals,
    .letter = 'l',
    .n_nodes = 2,
    .size = sizeof(inductor),
    .syntax = "Lname n+ n- value [ic=i]",
    .parse = l_parse,
    .setup = l_setup,
    .stamp = l_stamp,
    .residual = l_residual,
    .jacobian = l_jacobian,
    .branch = l_branch,
};
