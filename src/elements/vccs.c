/* vccs.c — G n+ n- nc+ nc- gm: current gm*(vc+ - vc-) from n+ through the
 * source to n-. */
#include "el.h"

typedef struct vccs {
  el_inst h;
  int a, b, c, d;
  double gm;
  int s_ac, s_ad, s_bc, s_bd;
} vccs;

static int g_parse(el_inst *e, el_build *b) {
  vccs *s = (vccs *)e;
  if (el_read_node(b, &s->a) || el_read_node(b, &s->b) || el_read_node(b, &s->c) ||
      el_read_node(b, &s->d))
    return -1;
  if (el_read_number(b, "transconductance", &s->gm)) return -1;
  return el_expect_end(b);
}

static int g_stamp(el_inst *e, ckt *k) {
  vccs *s = (vccs *)e;
  ckt_entry(k, s->a, s->c, &s->s_ac);
  ckt_entry(k, s->a, s->d, &s->s_ad);
  ckt_entry(k, s->b, s->c, &s->s_bc);
  ckt_entry(k, s->b, s->d, &s->s_bd);
  return 0;
}

static void g_residual(el_inst *e, const ckt_eval *ev) {
  vccs *s = (vccs *)e;
  double i = s->gm * (ev->y[s->c] - ev->y[s->d]);
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
}

static void g_jacobian(el_inst *e, const ckt_eval *ev) {
  vccs *s = (vccs *)e;
  ev->G[s->s_ac] += s->gm;
  ev->G[s->s_ad] -= s->gm;
  ev->G[s->s_bc] -= s->gm;
  ev->G[s->s_bd] += s->gm;
}

/* Terminals for the topology checks (el_ops.terminals). */
static int vccs_terminals(const el_inst *e, int *nodes, char *kinds) {
  const vccs *s = (const vccs *)e;
  nodes[0] = s->a;
  kinds[0] = 'i';
  nodes[1] = s->b;
  kinds[1] = 'i';
  nodes[2] = s->c;
  kinds[2] = 's';
  nodes[3] = s->d;
  kinds[3] = 's';
  return 4;
}

const el_ops el_vccs = {
    .kind = "voltage-controlled current source",
    .terminals = vccs_terminals,
    .letter = 'g',
    .n_nodes = 4,
    .size = sizeof(vccs),
    .syntax = "Gname n+ n- nc+ nc- gm",
    .parse = g_parse,
    .stamp = g_stamp,
    .residual = g_residual,
    .jacobian = g_jacobian,
};
