/* cccs.c — F n+ n- Vctl gain: current gain*i(Vctl) from n+ through F to n-.
 * The controlling element is any element with a branch current (V, L, E, H). */
#include <stdlib.h>

#include "el.h"

typedef struct cccs {
  el_inst h;
  int a, b, ctl;
  char *ctl_name;
  double gain;
  int s_actl, s_bctl;
} cccs;

static int f_parse(el_inst *e, el_build *b) {
  cccs *s = (cccs *)e;
  const char *ref;
  if (el_read_node(b, &s->a) || el_read_node(b, &s->b) || el_read_ref(b, &ref)) return -1;
  if (el_read_number(b, "gain", &s->gain) || el_expect_end(b)) return -1;
  s->ctl_name = el_strdup(ref);
  return s->ctl_name ? 0 : el_err(b, -1, "out of memory");
}

static int f_stamp(el_inst *e, ckt *k) {
  cccs *s = (cccs *)e;
  if (el_resolve_branch(k, e, s->ctl_name, &s->ctl)) return -1;
  ckt_entry(k, s->a, s->ctl, &s->s_actl);
  ckt_entry(k, s->b, s->ctl, &s->s_bctl);
  return 0;
}

static void f_residual(el_inst *e, const ckt_eval *ev) {
  cccs *s = (cccs *)e;
  double i = s->gain * ev->y[s->ctl];
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
}

static void f_jacobian(el_inst *e, const ckt_eval *ev) {
  cccs *s = (cccs *)e;
  ev->G[s->s_actl] += s->gain;
  ev->G[s->s_bctl] -= s->gain;
}

static void f_destroy(el_inst *e) { free(((cccs *)e)->ctl_name); }

/* Terminals for the topology checks (el_ops.terminals). */
static int cccs_terminals(const el_inst *e, int *nodes, char *kinds) {
  const cccs *s = (const cccs *)e;
  nodes[0] = s->a;
  kinds[0] = 'i';
  nodes[1] = s->b;
  kinds[1] = 'i';
  return 2;
}

const el_ops el_cccs = {
    .kind = "current-controlled current source",
    .terminals = cccs_terminals,
    .letter = 'f',
    .n_nodes = 2,
    .n_refs = 1,
    .size = sizeof(cccs),
    .syntax = "Fname n+ n- Vctl gain",
    .parse = f_parse,
    .stamp = f_stamp,
    .residual = f_residual,
    .jacobian = f_jacobian,
    .destroy = f_destroy,
};
