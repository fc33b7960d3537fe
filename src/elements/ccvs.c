/* ccvs.c — H n+ n- Vctl r: v+ - v- = r*i(Vctl), with a branch current of
 * its own (from n+ through H to n-).  The controlling element is any element
 * with a branch current (V, L, E, H). */
#include <stdlib.h>

#include "el.h"

typedef struct ccvs {
  el_inst h;
  int a, b, br, ctl;
  char *ctl_name;
  double r;
  int s_abr, s_bbr, s_bra, s_brb, s_brctl;
} ccvs;

static int h_parse(el_inst *e, el_build *b) {
  ccvs *s = (ccvs *)e;
  const char *ref;
  if (el_read_node(b, &s->a) || el_read_node(b, &s->b) || el_read_ref(b, &ref)) return -1;
  if (el_read_number(b, "transresistance", &s->r) || el_expect_end(b)) return -1;
  s->ctl_name = el_strdup(ref);
  return s->ctl_name ? 0 : el_err(b, -1, "out of memory");
}

static int h_setup(el_inst *e, ckt *k) {
  ccvs *s = (ccvs *)e;
  s->br = ckt_add_unknown(k, e->name, CKT_BRANCH, 0, "current");
  return s->br < 0 ? -1 : 0;
}

static int h_stamp(el_inst *e, ckt *k) {
  ccvs *s = (ccvs *)e;
  if (el_resolve_branch(k, e, s->ctl_name, &s->ctl)) return -1;
  ckt_entry(k, s->a, s->br, &s->s_abr);
  ckt_entry(k, s->b, s->br, &s->s_bbr);
  ckt_entry(k, s->br, s->a, &s->s_bra);
  ckt_entry(k, s->br, s->b, &s->s_brb);
  ckt_entry(k, s->br, s->ctl, &s->s_brctl);
  return 0;
}

static void h_residual(el_inst *e, const ckt_eval *ev) {
  ccvs *s = (ccvs *)e;
  double i = ev->y[s->br];
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
  ev->F[s->br] += ev->y[s->a] - ev->y[s->b] - s->r * ev->y[s->ctl];
}

static void h_jacobian(el_inst *e, const ckt_eval *ev) {
  ccvs *s = (ccvs *)e;
  ev->G[s->s_abr] += 1.0;
  ev->G[s->s_bbr] -= 1.0;
  ev->G[s->s_bra] += 1.0;
  ev->G[s->s_brb] -= 1.0;
  ev->G[s->s_brctl] -= s->r;
}

static int h_branch(const el_inst *e) { return ((const ccvs *)e)->br; }
static void h_destroy(el_inst *e) { free(((ccvs *)e)->ctl_name); }

/* Terminals for the topology checks (el_ops.terminals). */
static int ccvs_terminals(const el_inst *e, int *nodes, char *kinds) {
  const ccvs *s = (const ccvs *)e;
  nodes[0] = s->a;
  kinds[0] = 'v';
  nodes[1] = s->b;
  kinds[1] = 'v';
  return 2;
}

const el_ops el_ccvs = {
    .kind = "current-controlled voltage source",
    .terminals = ccvs_terminals,
    .letter = 'h',
    .n_nodes = 2,
    .n_refs = 1,
    .size = sizeof(ccvs),
    .syntax = "Hname n+ n- Vctl transresistance",
    .parse = h_parse,
    .setup = h_setup,
    .stamp = h_stamp,
    .residual = h_residual,
    .jacobian = h_jacobian,
    .branch = h_branch,
    .destroy = h_destroy,
};
