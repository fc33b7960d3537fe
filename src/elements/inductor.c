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
  /* phasor network: the envelope I = i_re + j i_im (br, bi) of the branch,
   * V = L (dI/dt + j w I); ai, bi the nodes' imaginary parts */
  int bi, ai, nbi;
  double w;
  int s_i[5], s_x[2];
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
  if (e->phasor) {
    l->br = ckt_add_unknown_pair(k, e->name, CKT_BRANCH, 1, "current");
    if (l->br < 0) return -1;
    l->bi = ckt_im(k, l->br);
    l->w = k->phasor_w;
    return 0;
  }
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
  if (e->phasor) {
    l->ai = ckt_im(k, l->a);
    l->nbi = ckt_im(k, l->b);
    ckt_entry(k, l->ai, l->bi, &l->s_i[0]);
    ckt_entry(k, l->nbi, l->bi, &l->s_i[1]);
    ckt_entry(k, l->bi, l->ai, &l->s_i[2]);
    ckt_entry(k, l->bi, l->nbi, &l->s_i[3]);
    ckt_entry(k, l->bi, l->bi, &l->s_i[4]);
    ckt_entry(k, l->br, l->bi, &l->s_x[0]);
    ckt_entry(k, l->bi, l->br, &l->s_x[1]);
  }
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
  if (e->phasor) {
    double ii = ev->y[l->bi] + ev->tau_reg * ev->yp[l->bi];
    ev->F[l->ai] += ii;
    ev->F[l->nbi] -= ii;
    ev->F[l->br] += l->l * l->w * ev->y[l->bi];
    ev->F[l->bi] += ev->y[l->ai] - ev->y[l->nbi] - l->l * (ev->yp[l->bi] + l->w * ev->y[l->br]);
  }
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
  if (e->phasor) {
    ev->G[l->s_i[0]] += 1.0;
    ev->G[l->s_i[1]] -= 1.0;
    ev->C[l->s_i[0]] += ev->tau_reg;
    ev->C[l->s_i[1]] -= ev->tau_reg;
    ev->G[l->s_i[2]] += 1.0;
    ev->G[l->s_i[3]] -= 1.0;
    ev->C[l->s_i[4]] -= l->l;
    ev->G[l->s_x[0]] += l->l * l->w;
    ev->G[l->s_x[1]] -= l->l * l->w;
  }
}

static int l_branch(const el_inst *e) { return ((const inductor *)e)->br; }

int el_inductor_ic(const el_inst *e, int *unknown, double *value) {
  const inductor *l = (const inductor *)e;
  *unknown = l->br;
  *value = l->ic;
  return l->has_ic;
}

double el_inductor_value(const el_inst *e) { return ((const inductor *)e)->l; }

int el_inductor_nodes(const el_inst *e, int *a, int *b) {
  const inductor *l = (const inductor *)e;
  *a = l->a;
  *b = l->b;
  return 0;
}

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
    .phasor_ok = 1,
};
