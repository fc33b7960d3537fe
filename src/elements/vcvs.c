/* vcvs.c — E n+ n- nc+ nc- gain: v+ - v- = gain*(vc+ - vc-), branch current
 * from n+ through the source to n-. */
#include "el.h"

typedef struct vcvs {
  el_inst h;
  int a, b, c, d, br;
  double gain;
  int s_abr, s_bbr, s_bra, s_brb, s_brc, s_brd;
} vcvs;

static int e_parse(el_inst *e, el_build *b) {
  vcvs *s = (vcvs *)e;
  if (el_read_node(b, &s->a) || el_read_node(b, &s->b) || el_read_node(b, &s->c) ||
      el_read_node(b, &s->d))
    return -1;
  if (el_read_number(b, "gain", &s->gain)) return -1;
  return el_expect_end(b);
}

static int e_setup(el_inst *e, ckt *k) {
  vcvs *s = (vcvs *)e;
  s->br = ckt_add_unknown(k, e->name, CKT_BRANCH, 0, "current");
  return s->br < 0 ? -1 : 0;
}

static int e_stamp(el_inst *e, ckt *k) {
  vcvs *s = (vcvs *)e;
  ckt_entry(k, s->a, s->br, &s->s_abr);
  ckt_entry(k, s->b, s->br, &s->s_bbr);
  ckt_entry(k, s->br, s->a, &s->s_bra);
  ckt_entry(k, s->br, s->b, &s->s_brb);
  ckt_entry(k, s->br, s->c, &s->s_brc);
  ckt_entry(k, s->br, s->d, &s->s_brd);
  return 0;
}

static void e_residual(el_inst *e, const ckt_eval *ev) {
  vcvs *s = (vcvs *)e;
  double i = ev->y[s->br];
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
  ev->F[s->br] += ev->y[s->a] - ev->y[s->b] - s->gain * (ev->y[s->c] - ev->y[s->d]);
}

static void e_jacobian(el_inst *e, const ckt_eval *ev) {
  vcvs *s = (vcvs *)e;
  ev->G[s->s_abr] += 1.0;
  ev->G[s->s_bbr] -= 1.0;
  ev->G[s->s_bra] += 1.0;
  ev->G[s->s_brb] -= 1.0;
  ev->G[s->s_brc] -= s->gain;
  ev->G[s->s_brd] += s->gain;
}

static int e_branch(const el_inst *e) { return ((const vcvs *)e)->br; }

/* Terminals for the topology checks (el_ops.terminals). */
static int vcvs_terminals(const el_inst *e, int *nodes, char *kinds) {
  const vcvs *s = (const vcvs *)e;
  nodes[0] = s->a;
  kinds[0] = 'v';
  nodes[1] = s->b;
  kinds[1] = 'v';
  nodes[2] = s->c;
  kinds[2] = 's';
  nodes[3] = s->d;
  kinds[3] = 's';
  return 4;
}

const el_ops el_vcvs = {
    .kind = "voltage-controlled voltage source",
    .terminals = vcvs_terminals,
    .letter = 'e',
    .n_nodes = 4,
    .size = sizeof(vcvs),
    .syntax = "Ename n+ n- nc+ nc- gain",
    .parse = e_parse,
    .setup = e_setup,
    .stamp = e_stamp,
    .residual = e_residual,
    .jacobian = e_jacobian,
    .branch = e_branch,
};
