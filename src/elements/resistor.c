/* resistor.c — R n+ n- value: i = (v+ - v-)/R.  In a phasor network the
 * same conductance joins the imaginary parts of its nodes. */
#include <math.h>
#include <string.h>

#include "el.h"

typedef struct resistor {
  el_inst h;
  int a, b;
  double r, g;
  int s_aa, s_ab, s_ba, s_bb;
  int ai, bi; /* phasor network: the nodes' imaginary parts (the same conductance) */
  int s_ii[4];
} resistor;

static int r_parse(el_inst *e, el_build *b) {
  resistor *r = (resistor *)e;
  if (el_read_node(b, &r->a) || el_read_node(b, &r->b)) return -1;
  if (!el_maybe_number(b, &r->r)) {
    if (el_accept_word(b, "r") && b->pos < b->card->ntok &&
        b->card->tok[b->pos].kind == NL_EQUALS) {
      b->pos++;
      if (el_read_number(b, "resistance", &r->r)) return -1;
    } else {
      return el_err(b, b->pos, "missing resistance value");
    }
  }
  /* ngspice's optional tc1/tc2/temp keywords are accepted for decks
   * written for it (ipsim has no temperature model); m divides R. */
  const char *key;
  double v;
  int got;
  while ((got = el_read_kv(b, &key, &v)) > 0) {
    if (!strcmp(key, "m")) {
      if (v <= 0) return el_err(b, b->pos - 1, "m must be positive");
      r->r /= v;
    } else if (strcmp(key, "tc1") && strcmp(key, "tc2") && strcmp(key, "temp") &&
               strcmp(key, "dtemp")) {
      return el_err(b, b->pos - 3, "unknown resistor parameter");
    }
  }
  if (got < 0) return -1;
  if (r->r == 0) return el_err(b, -1, "zero resistance (use a voltage source for a short)");
  r->g = 1.0 / r->r;
  if (!isfinite(r->g) || !isfinite(r->r))
    return el_err(b, -1, "resistance %g is out of range (conductance %g)", r->r, r->g);
  return 0;
}

static int r_stamp(el_inst *e, ckt *k) {
  resistor *r = (resistor *)e;
  ckt_entry(k, r->a, r->a, &r->s_aa);
  ckt_entry(k, r->a, r->b, &r->s_ab);
  ckt_entry(k, r->b, r->a, &r->s_ba);
  ckt_entry(k, r->b, r->b, &r->s_bb);
  if (e->phasor) {
    r->ai = ckt_im(k, r->a);
    r->bi = ckt_im(k, r->b);
    ckt_entry(k, r->ai, r->ai, &r->s_ii[0]);
    ckt_entry(k, r->ai, r->bi, &r->s_ii[1]);
    ckt_entry(k, r->bi, r->ai, &r->s_ii[2]);
    ckt_entry(k, r->bi, r->bi, &r->s_ii[3]);
  }
  return 0;
}

static void r_residual(el_inst *e, const ckt_eval *ev) {
  resistor *r = (resistor *)e;
  double i = r->g * (ev->y[r->a] - ev->y[r->b]);
  ev->F[r->a] += i;
  ev->F[r->b] -= i;
  if (e->phasor) {
    double ii = r->g * (ev->y[r->ai] - ev->y[r->bi]);
    ev->F[r->ai] += ii;
    ev->F[r->bi] -= ii;
  }
}

static void r_jacobian(el_inst *e, const ckt_eval *ev) {
  resistor *r = (resistor *)e;
  ev->G[r->s_aa] += r->g;
  ev->G[r->s_ab] -= r->g;
  ev->G[r->s_ba] -= r->g;
  ev->G[r->s_bb] += r->g;
  if (e->phasor) {
    ev->G[r->s_ii[0]] += r->g;
    ev->G[r->s_ii[1]] -= r->g;
    ev->G[r->s_ii[2]] -= r->g;
    ev->G[r->s_ii[3]] += r->g;
  }
}

/* Terminals for the topology checks (el_ops.terminals). */
static int resistor_terminals(const el_inst *e, int *nodes, char *kinds) {
  const resistor *s = (const resistor *)e;
  nodes[0] = s->a;
  kinds[0] = 'r';
  nodes[1] = s->b;
  kinds[1] = 'r';
  return 2;
}

const el_ops el_resistor = {
    .kind = "resistor",
    .terminals = resistor_terminals,
    .letter = 'r',
    .n_nodes = 2,
    .size = sizeof(resistor),
    .syntax = "Rname n+ n- value [m=..]",
    .parse = r_parse,
    .stamp = r_stamp,
    .residual = r_residual,
    .jacobian = r_jacobian,
    .phasor_ok = 1,
};
