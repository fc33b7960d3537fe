/* cswitch.c — W n+ n- Vctl model [on|off]: current-controlled switch with
 * the ngspice CSW model (IT=0, IH=0, RON=1, ROFF=1/GMIN).  It turns on when
 * the controlling element's branch current (a V source, L, E, H or V-form B)
 * rises above IT+IH and off when it falls below IT-IH, and otherwise keeps
 * its state -- the voltage-controlled switch (switch.c) with a current for
 * the control voltage, and the same root function and margin. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "el.h"

typedef struct csw_model {
  double ron, roff, it, ih;
} csw_model;

static const el_param csw_model_params[] = {
    {"ron", offsetof(csw_model, ron), "ohm", 1.0, "on resistance"},
    {"roff", offsetof(csw_model, roff), "ohm", 1e12, "off resistance"},
    {"it", offsetof(csw_model, it), "A", 0.0, "threshold current"},
    {"ih", offsetof(csw_model, ih), "A", 0.0, "hysteresis current"},
    {NULL, 0, NULL, 0, NULL}};

typedef struct cswitch {
  el_inst h;
  int a, b, ctl;
  char *ctl_name;
  double gon, goff, ion, ioff;
  int on;
  int s_aa, s_ab, s_ba, s_bb;
} cswitch;

static int w_parse(el_inst *e, el_build *b) {
  cswitch *s = (cswitch *)e;
  const char *ref;
  if (el_read_node(b, &s->a) || el_read_node(b, &s->b) || el_read_ref(b, &ref)) return -1;
  const nl_model *m = el_read_model(b, "csw");
  if (!m) return -1;
  csw_model p;
  if (el_model_params(b, m, &p, csw_model_params)) return -1;
  if (el_accept_word(b, "on")) s->on = 1;
  else el_accept_word(b, "off");
  if (el_expect_end(b)) return -1;
  if (!(p.ron > 0) || !(p.roff > 0))
    return diag_error(b->d, &m->loc, "model %s: RON and ROFF must be positive", m->name);
  if (p.ih < 0) return diag_error(b->d, &m->loc, "model %s: IH must be >= 0", m->name);
  s->gon = 1.0 / p.ron;
  s->goff = 1.0 / p.roff;
  s->ion = p.it + p.ih;
  s->ioff = p.it - p.ih;
  s->ctl_name = el_strdup(ref);
  return s->ctl_name ? 0 : el_err(b, -1, "out of memory");
}

static int w_stamp(el_inst *e, ckt *k) {
  cswitch *s = (cswitch *)e;
  if (el_resolve_branch(k, e, s->ctl_name, &s->ctl)) return -1;
  ckt_entry(k, s->a, s->a, &s->s_aa);
  ckt_entry(k, s->a, s->b, &s->s_ab);
  ckt_entry(k, s->b, s->a, &s->s_ba);
  ckt_entry(k, s->b, s->b, &s->s_bb);
  return 0;
}

static void w_residual(el_inst *e, const ckt_eval *ev) {
  cswitch *s = (cswitch *)e;
  double i = (s->on ? s->gon : s->goff) * (ev->y[s->a] - ev->y[s->b]);
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
}

static void w_jacobian(el_inst *e, const ckt_eval *ev) {
  cswitch *s = (cswitch *)e;
  double g = s->on ? s->gon : s->goff;
  ev->G[s->s_aa] += g;
  ev->G[s->s_ab] -= g;
  ev->G[s->s_ba] -= g;
  ev->G[s->s_bb] += g;
}

static int w_nroots(const el_inst *e) {
  (void)e;
  return 1;
}

/* Positive while the state is consistent; margin as switch.c's. */
static double w_margin(const cswitch *s, const ckt_eval *ev) {
  double ic = ev->y[s->ctl];
  double eps = 1e-9 * (1.0 + fabs(s->ion) + fabs(s->ioff));
  return s->on ? ic - s->ioff + eps : s->ion + eps - ic;
}

static void w_roots(el_inst *e, const ckt_eval *ev, double *g) {
  g[0] = w_margin((cswitch *)e, ev);
}

static int w_settle(el_inst *e, const ckt_eval *ev) {
  cswitch *s = (cswitch *)e;
  if (!(w_margin(s, ev) < 0)) return 0;
  s->on = !s->on;
  return 1;
}

static void w_destroy(el_inst *e) { free(((cswitch *)e)->ctl_name); }

static int w_terminals(const el_inst *e, int *nodes, char *kinds) {
  const cswitch *s = (const cswitch *)e;
  nodes[0] = s->a;
  kinds[0] = 'r';
  nodes[1] = s->b;
  kinds[1] = 'r';
  return 2;
}

const el_ops el_cswitch = {
    .kind = "current-controlled switch",
    .terminals = w_terminals,
    .letter = 'w',
    .n_nodes = 2,
    .n_refs = 1,
    .size = sizeof(cswitch),
    .syntax = "Wname n+ n- Vctl model [on|off]",
    .params = csw_model_params,
    .parse = w_parse,
    .stamp = w_stamp,
    .residual = w_residual,
    .jacobian = w_jacobian,
    .nroots = w_nroots,
    .roots = w_roots,
    .settle = w_settle,
    .destroy = w_destroy,
};
