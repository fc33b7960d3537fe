/* capacitor.c — C n+ n- value [ic=v].
 *
 * The capacitor voltage is an unknown of its own (vc, differential) with the
 * algebraic constraint vc = v+ - v-, and the current C*vc' enters the nodes.
 * Why not the textbook MNA stamp (C*(v+ - v-)' in KCL)?  With a state per
 * capacitor every node voltage is algebraic, so the consistent
 * initialization after a switching event (solve for node voltages and for
 * the derivatives of the states, with the states held) is a square,
 * well-posed linear system for any index-1 circuit, floating capacitors
 * included.  The cost is one unknown per capacitor. */
#include <math.h>
#include <string.h>

#include "el.h"

typedef struct capacitor {
  el_inst h;
  int a, b, x;  /* nodes, state unknown */
  double c, ic;
  int has_ic;
  int s_ax, s_bx, s_xx, s_xa, s_xb;
  /* phasor network: the envelope Vc = x + j xi, I = C (dVc/dt + j w Vc);
   * ai, bi the nodes' imaginary parts */
  int xi, ai, bi;
  double w;
  int s_i[5], s_x[4];
} capacitor;

static int c_parse(el_inst *e, el_build *b) {
  capacitor *c = (capacitor *)e;
  if (el_read_node(b, &c->a) || el_read_node(b, &c->b)) return -1;
  if (el_read_number(b, "capacitance", &c->c)) return -1;
  const char *key;
  double v;
  int got;
  while ((got = el_read_kv(b, &key, &v)) > 0) {
    if (!strcmp(key, "ic")) {
      c->ic = v;
      c->has_ic = 1;
    } else if (!strcmp(key, "m")) {
      c->c *= v;
    } else {
      return el_err(b, b->pos - 3, "unknown capacitor parameter");
    }
  }
  if (got < 0) return -1;
  if (!(c->c > 0) || !isfinite(c->c)) return el_err(b, 2, "capacitance must be positive and finite");
  return 0;
}

static int c_setup(el_inst *e, ckt *k) {
  capacitor *c = (capacitor *)e;
  if (e->phasor) {
    c->x = ckt_add_unknown_pair(k, e->name, CKT_STATE, 1, "voltage");
    if (c->x < 0) return -1;
    c->xi = ckt_im(k, c->x);
    c->w = k->phasor_w;
    return 0;
  }
  c->x = ckt_add_unknown(k, e->name, CKT_STATE, 1, "voltage");
  return c->x < 0 ? -1 : 0;
}

static int c_stamp(el_inst *e, ckt *k) {
  capacitor *c = (capacitor *)e;
  ckt_entry(k, c->a, c->x, &c->s_ax);
  ckt_entry(k, c->b, c->x, &c->s_bx);
  ckt_entry(k, c->x, c->x, &c->s_xx);
  ckt_entry(k, c->x, c->a, &c->s_xa);
  ckt_entry(k, c->x, c->b, &c->s_xb);
  if (e->phasor) {
    c->ai = ckt_im(k, c->a);
    c->bi = ckt_im(k, c->b);
    ckt_entry(k, c->ai, c->xi, &c->s_i[0]);
    ckt_entry(k, c->bi, c->xi, &c->s_i[1]);
    ckt_entry(k, c->xi, c->xi, &c->s_i[2]);
    ckt_entry(k, c->xi, c->ai, &c->s_i[3]);
    ckt_entry(k, c->xi, c->bi, &c->s_i[4]);
    ckt_entry(k, c->a, c->xi, &c->s_x[0]);
    ckt_entry(k, c->b, c->xi, &c->s_x[1]);
    ckt_entry(k, c->ai, c->x, &c->s_x[2]);
    ckt_entry(k, c->bi, c->x, &c->s_x[3]);
  }
  return 0;
}

/* The constraint carries a series resistance of tau_reg/C (1 ps time
 * constant): vc + tau_reg*vc' = v+ - v-.  Without it two capacitors in
 * parallel, or a capacitor across a voltage source (a dc link on an ideal
 * bus), tie two states -- or a state and a source -- algebraically: an
 * index-2 DAE whose consistent initialization is singular.  ngspice's
 * formulation never sees this; with tau_reg ipsim does not either, and the
 * resistance (0.5 nOhm for 2 mF) changes nothing measurable. */
static void c_residual(el_inst *e, const ckt_eval *ev) {
  capacitor *c = (capacitor *)e;
  double i = c->c * ev->yp[c->x];
  ev->F[c->a] += i;
  ev->F[c->b] -= i;
  ev->F[c->x] += ev->y[c->x] + ev->tau_reg * ev->yp[c->x] - (ev->y[c->a] - ev->y[c->b]);
  if (e->phasor) {
    double wc = c->w * c->c;
    double ire = -wc * ev->y[c->xi], iim = c->c * ev->yp[c->xi] + wc * ev->y[c->x];
    ev->F[c->a] += ire;
    ev->F[c->b] -= ire;
    ev->F[c->ai] += iim;
    ev->F[c->bi] -= iim;
    ev->F[c->xi] += ev->y[c->xi] + ev->tau_reg * ev->yp[c->xi] - (ev->y[c->ai] - ev->y[c->bi]);
  }
}

static void c_jacobian(el_inst *e, const ckt_eval *ev) {
  capacitor *c = (capacitor *)e;
  ev->C[c->s_ax] += c->c;
  ev->C[c->s_bx] -= c->c;
  ev->C[c->s_xx] += ev->tau_reg;
  ev->G[c->s_xx] += 1.0;
  ev->G[c->s_xa] -= 1.0;
  ev->G[c->s_xb] += 1.0;
  if (e->phasor) {
    double wc = c->w * c->c;
    ev->C[c->s_i[0]] += c->c;
    ev->C[c->s_i[1]] -= c->c;
    ev->C[c->s_i[2]] += ev->tau_reg;
    ev->G[c->s_i[2]] += 1.0;
    ev->G[c->s_i[3]] -= 1.0;
    ev->G[c->s_i[4]] += 1.0;
    ev->G[c->s_x[0]] -= wc;
    ev->G[c->s_x[1]] += wc;
    ev->G[c->s_x[2]] += wc;
    ev->G[c->s_x[3]] -= wc;
  }
}

/* Initial value for uic / .ic (used by the transient setup). */
int el_capacitor_ic(const el_inst *e, int *unknown, double *value) {
  const capacitor *c = (const capacitor *)e;
  *unknown = c->x;
  *value = c->ic;
  return c->has_ic;
}

/* Terminals for the topology checks (el_ops.terminals). */
static int capacitor_terminals(const el_inst *e, int *nodes, char *kinds) {
  const capacitor *s = (const capacitor *)e;
  nodes[0] = s->a;
  kinds[0] = 'c';
  nodes[1] = s->b;
  kinds[1] = 'c';
  return 2;
}

const el_ops el_capacitor = {
    .kind = "capacitor",
    .terminals = capacitor_terminals,
    .letter = 'c',
    .n_nodes = 2,
    .size = sizeof(capacitor),
    .syntax = "Cname n+ n- value [ic=v]",
    .parse = c_parse,
    .setup = c_setup,
    .stamp = c_stamp,
    .residual = c_residual,
    .jacobian = c_jacobian,
    .phasor_ok = 1,
};

int el_capacitor_nodes(const el_inst *e, int *a, int *b) {
  const capacitor *c = (const capacitor *)e;
  *a = c->a;
  *b = c->b;
  return 0;
}
