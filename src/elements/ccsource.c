/* ccsource.c — current-controlled sources, which share the lookup of the
 * controlling element's branch current:
 *   F n+ n- Vctl gain : current gain*i(Vctl) from n+ through F to n-;
 *   H n+ n- Vctl r    : v+ - v- = r*i(Vctl), with a branch current of its own.
 * The controlling element is any element with a branch current (V, L, E, H). */
#include <stdlib.h>
#include <string.h>

#include "el.h"

typedef struct ccsource {
  el_inst h;
  int a, b, br, ctl;
  char *ctl_name;
  double gain;
  int s_actl, s_bctl;                 /* F */
  int s_abr, s_bbr, s_bra, s_brb, s_brctl; /* H */
} ccsource;

static int cc_parse(el_inst *e, el_build *b) {
  ccsource *s = (ccsource *)e;
  const char *ref;
  if (el_read_node(b, &s->a) || el_read_node(b, &s->b) || el_read_ref(b, &ref)) return -1;
  if (el_read_number(b, e->ops->letter == 'f' ? "gain" : "transresistance", &s->gain)) return -1;
  if (el_expect_end(b)) return -1;
  size_t n = strlen(ref) + 1;
  s->ctl_name = malloc(n);
  if (!s->ctl_name) return el_err(b, -1, "out of memory");
  memcpy(s->ctl_name, ref, n);
  return 0;
}

static int h_setup(el_inst *e, ckt *k) {
  ccsource *s = (ccsource *)e;
  s->br = ckt_add_unknown(k, e->name, CKT_BRANCH, 0, "current");
  return s->br < 0 ? -1 : 0;
}

static int resolve(ccsource *s, ckt *k) {
  el_inst *c = ckt_find_element(k, s->ctl_name);
  if (!c) return diag_error(k->d, &s->h.loc, "%s: controlling element '%s' not found", s->h.name, s->ctl_name);
  if (!c->ops->branch || !c->ops->branch(c))
    return diag_error(k->d, &s->h.loc, "%s: '%s' has no branch current to sense (use a V source)",
                      s->h.name, s->ctl_name);
  s->ctl = c->ops->branch(c);
  return 0;
}

static int f_stamp(el_inst *e, ckt *k) {
  ccsource *s = (ccsource *)e;
  if (resolve(s, k)) return -1;
  ckt_entry(k, s->a, s->ctl, &s->s_actl);
  ckt_entry(k, s->b, s->ctl, &s->s_bctl);
  return 0;
}

static void f_residual(el_inst *e, const ckt_eval *ev) {
  ccsource *s = (ccsource *)e;
  double i = s->gain * ev->y[s->ctl];
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
}

static void f_jacobian(el_inst *e, const ckt_eval *ev) {
  ccsource *s = (ccsource *)e;
  ev->G[s->s_actl] += s->gain;
  ev->G[s->s_bctl] -= s->gain;
}

static int h_stamp(el_inst *e, ckt *k) {
  ccsource *s = (ccsource *)e;
  if (resolve(s, k)) return -1;
  ckt_entry(k, s->a, s->br, &s->s_abr);
  ckt_entry(k, s->b, s->br, &s->s_bbr);
  ckt_entry(k, s->br, s->a, &s->s_bra);
  ckt_entry(k, s->br, s->b, &s->s_brb);
  ckt_entry(k, s->br, s->ctl, &s->s_brctl);
  return 0;
}

static void h_residual(el_inst *e, const ckt_eval *ev) {
  ccsource *s = (ccsource *)e;
  double i = ev->y[s->br];
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
  ev->F[s->br] += ev->y[s->a] - ev->y[s->b] - s->gain * ev->y[s->ctl];
}

static void h_jacobian(el_inst *e, const ckt_eval *ev) {
  ccsource *s = (ccsource *)e;
  ev->G[s->s_abr] += 1.0;
  ev->G[s->s_bbr] -= 1.0;
  ev->G[s->s_bra] += 1.0;
  ev->G[s->s_brb] -= 1.0;
  ev->G[s->s_brctl] -= s->gain;
}

static int h_branch(const el_inst *e) { return ((const ccsource *)e)->br; }
static void cc_destroy(el_inst *e) { free(((ccsource *)e)->ctl_name); }

const el_ops el_cccs = {
    .kind = "current-controlled current source",
    .letter = 'f',
    .n_nodes = 2,
    .n_refs = 1,
    .size = sizeof(ccsource),
    .syntax = "Fname n+ n- Vctl gain",
    .parse = cc_parse,
    .stamp = f_stamp,
    .residual = f_residual,
    .jacobian = f_jacobian,
    .destroy = cc_destroy,
};

const el_ops el_ccvs = {
    .kind = "current-controlled voltage source",
    .letter = 'h',
    .n_nodes = 2,
    .n_refs = 1,
    .size = sizeof(ccsource),
    .syntax = "Hname n+ n- Vctl transresistance",
    .parse = cc_parse,
    .setup = h_setup,
    .stamp = h_stamp,
    .residual = h_residual,
    .jacobian = h_jacobian,
    .branch = h_branch,
    .destroy = cc_destroy,
};
