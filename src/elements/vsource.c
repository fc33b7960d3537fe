/* vsource.c — V n+ n- [DC v | SIN(..) | PULSE(..) | PWL(..) | EXP(..)]:
 * branch current i flows from n+ through the source to n- (SPICE sign),
 * v+ - v- = E(t).  AC mag [phase] is its .ac excitation. */
#include <math.h>

#include "waveform.h"

typedef struct vsource {
  el_inst h;
  int a, b, br;
  waveform w;
  int s_abr, s_bbr, s_bra, s_brb;
  /* phasor network: envelope branch current (br, bi) and the nodes'
   * imaginary parts; the source's envelope from wf_envelope */
  int bi, ai, nbi;
  double w0;
  int s_i[4];
} vsource;

static int v_parse(el_inst *e, el_build *b) {
  vsource *v = (vsource *)e;
  if (el_read_node(b, &v->a) || el_read_node(b, &v->b)) return -1;
  if (v->a == v->b) return el_err(b, 1, "both terminals on the same node (a voltage source shorted on itself)");
  return wf_parse(&v->w, b, b->tstep, b->tstop);
}

static int v_setup(el_inst *e, ckt *k) {
  vsource *v = (vsource *)e;
  if (e->phasor) {
    v->br = ckt_add_unknown_pair(k, e->name, CKT_BRANCH, 0, "current");
    if (v->br < 0) return -1;
    v->bi = ckt_im(k, v->br);
    v->w0 = k->phasor_w;
    return 0;
  }
  v->br = ckt_add_unknown(k, e->name, CKT_BRANCH, 0, "current");
  return v->br < 0 ? -1 : 0;
}

static int v_stamp(el_inst *e, ckt *k) {
  vsource *v = (vsource *)e;
  ckt_entry(k, v->a, v->br, &v->s_abr);
  ckt_entry(k, v->b, v->br, &v->s_bbr);
  ckt_entry(k, v->br, v->a, &v->s_bra);
  ckt_entry(k, v->br, v->b, &v->s_brb);
  if (e->phasor) {
    v->ai = ckt_im(k, v->a);
    v->nbi = ckt_im(k, v->b);
    ckt_entry(k, v->ai, v->bi, &v->s_i[0]);
    ckt_entry(k, v->nbi, v->bi, &v->s_i[1]);
    ckt_entry(k, v->bi, v->ai, &v->s_i[2]);
    ckt_entry(k, v->bi, v->nbi, &v->s_i[3]);
  }
  return 0;
}

static void v_residual(el_inst *e, const ckt_eval *ev) {
  vsource *v = (vsource *)e;
  double i = ev->y[v->br];
  ev->F[v->a] += i;
  ev->F[v->b] -= i;
  if (e->phasor) {
    double er, ei;
    wf_envelope(&v->w, ev->t, v->w0, &er, &ei);
    double ii = ev->y[v->bi];
    ev->F[v->ai] += ii;
    ev->F[v->nbi] -= ii;
    ev->F[v->br] += ev->y[v->a] - ev->y[v->b] - er;
    ev->F[v->bi] += ev->y[v->ai] - ev->y[v->nbi] - ei;
    return;
  }
  ev->F[v->br] += ev->y[v->a] - ev->y[v->b] - wf_eval(&v->w, ev->t);
}

static void v_jacobian(el_inst *e, const ckt_eval *ev) {
  vsource *v = (vsource *)e;
  ev->G[v->s_abr] += 1.0;
  ev->G[v->s_bbr] -= 1.0;
  ev->G[v->s_bra] += 1.0;
  ev->G[v->s_brb] -= 1.0;
  if (e->phasor) {
    ev->G[v->s_i[0]] += 1.0;
    ev->G[v->s_i[1]] -= 1.0;
    ev->G[v->s_i[2]] += 1.0;
    ev->G[v->s_i[3]] -= 1.0;
  }
}

static double v_break(el_inst *e, double t) { return wf_next_break(&((vsource *)e)->w, t); }
/* on a phasor network the SIN at w0 is an envelope: nothing to sample */
static double v_step_hint(const el_inst *e) { return e->phasor ? 0.0 : wf_step_hint(&((const vsource *)e)->w); }
/* A SIN source at the phasor frequency starts an ac network (phasor.c). */
static int v_phasor_ports(const el_inst *e, double w0, int *nodes) {
  const vsource *v = (const vsource *)e;
  if (v->w.kind != WF_SIN || fabs(2 * M_PI * v->w.p[2] - w0) > 1e-9 * w0) return 0;
  nodes[0] = v->a;
  nodes[1] = v->b;
  return 2;
}

/* Its row reads v+ - v- - E = 0, so the excitation E enters b at the
 * branch row. */
static int v_ac(const el_inst *e, int *rows, double *re, double *im) {
  const vsource *v = (const vsource *)e;
  if (!v->w.has_ac) return 0;
  rows[0] = v->br;
  wf_ac(&v->w, re, im);
  return 1;
}

static int v_branch(const el_inst *e) { return ((const vsource *)e)->br; }
static void v_destroy(el_inst *e) { wf_free(&((vsource *)e)->w); }

/* Terminals for the topology checks (el_ops.terminals). */
static int vsource_terminals(const el_inst *e, int *nodes, char *kinds) {
  const vsource *s = (const vsource *)e;
  nodes[0] = s->a;
  kinds[0] = 'v';
  nodes[1] = s->b;
  kinds[1] = 'v';
  return 2;
}

const el_ops el_vsource = {
    .kind = "voltage source",
    .terminals = vsource_terminals,
    .letter = 'v',
    .n_nodes = 2,
    .size = sizeof(vsource),
    .syntax = "Vname n+ n- [DC] v | SIN(vo va f td theta ph) | PULSE(v1 v2 td tr tf pw per) | "
              "PWL(t1 v1 ...) | EXP(v1 v2 td1 tau1 td2 tau2) [AC mag [phase]]",
    .parse = v_parse,
    .setup = v_setup,
    .stamp = v_stamp,
    .residual = v_residual,
    .jacobian = v_jacobian,
    .next_break = v_break,
    .step_hint = v_step_hint,
    .branch = v_branch,
    .destroy = v_destroy,
    .phasor_ok = 1,
    .phasor_ports = v_phasor_ports,
    .ac_excite = v_ac,
};
