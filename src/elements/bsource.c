/* bsource.c — B n+ n- V=expr | I=expr: ngspice's arbitrary (behavioral)
 * source.
 *
 *   V=expr: a voltage source, v(n+) - v(n-) = f(t, y), with a branch current
 *           (from n+ through the source to n-, as E) written as i(bname);
 *   I=expr: a current f(t, y) from n+ through the source to n-.
 *
 * The expression is compiled once (bexpr.c); the front end has already put
 * the .param values in and renamed v() nodes and i() elements inside
 * subcircuits (nl_flatten.c).  Its comparisons, u(), abs(), min/max,
 * limit() and pwl() corners are switching states with root functions, so a
 * comparator driving a switch switches at the exact crossing (an event
 * settled with the switch in the same instant); what remains smooth enters
 * Newton with its exact derivative, and the element is nonlinear only when
 * that remainder is not affine in the unknowns. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bexpr.h"
#include "el.h"

typedef struct bsource {
  el_inst h;
  int a, b, br;
  int current; /* I=expr */
  bx *x;
  double *grad;
  int *s_ref; /* slots (row, ref r): the branch row (V) or n+ (I) */
  int *s_ref2; /* I: the n- row */
  int s_abr, s_bbr, s_bra, s_brb;
} bsource;

static int b_parse(el_inst *e, el_build *b) {
  bsource *s = (bsource *)e;
  if (el_read_node(b, &s->a) || el_read_node(b, &s->b)) return -1;
  int i = b->pos;
  const nl_card *c = b->card;
  if (i + 2 >= c->ntok || c->tok[i + 1].kind != NL_EQUALS)
    return el_err(b, i, "expected V=expression or I=expression");
  s->current = !strcmp(c->tok[i].text, "i");
  char err[400];
  int at = 0;
  s->x = bx_compile(c->tok[i + 2].text, b->k, err, sizeof err, &at);
  if (!s->x) {
    /* the column is exact while the expression is on one line and holds no
     * .param name (the front end puts the values in) */
    nl_loc loc = c->tok[i + 2].loc;
    loc.col += at;
    return diag_error(b->d, &loc, "%s: in the expression '%s': %s", c->name, c->tok[i + 2].text, err);
  }
  b->pos = i + 3;
  if (el_expect_end(b)) return -1;
  int n = bx_nrefs(s->x);
  s->grad = calloc((size_t)(n ? n : 1), sizeof *s->grad);
  s->s_ref = calloc((size_t)(n ? n : 1), sizeof *s->s_ref);
  s->s_ref2 = calloc((size_t)(n ? n : 1), sizeof *s->s_ref2);
  if (!s->grad || !s->s_ref || !s->s_ref2) return el_err(b, -1, "out of memory");
  e->nonlinear = bx_nonlinear(s->x);
  return 0;
}

static int b_setup(el_inst *e, ckt *k) {
  bsource *s = (bsource *)e;
  if (s->current) return 0;
  s->br = ckt_add_unknown(k, e->name, CKT_BRANCH, 0, "current");
  return s->br < 0 ? -1 : 0;
}

static int b_stamp(el_inst *e, ckt *k) {
  bsource *s = (bsource *)e;
  if (bx_resolve(s->x, k, e)) return -1;
  int n = bx_nrefs(s->x);
  if (s->current) {
    for (int r = 0; r < n; r++) {
      ckt_entry(k, s->a, bx_ref(s->x, r), &s->s_ref[r]);
      ckt_entry(k, s->b, bx_ref(s->x, r), &s->s_ref2[r]);
    }
    return 0;
  }
  ckt_entry(k, s->a, s->br, &s->s_abr);
  ckt_entry(k, s->b, s->br, &s->s_bbr);
  ckt_entry(k, s->br, s->a, &s->s_bra);
  ckt_entry(k, s->br, s->b, &s->s_brb);
  for (int r = 0; r < n; r++) ckt_entry(k, s->br, bx_ref(s->x, r), &s->s_ref[r]);
  return 0;
}

static void b_residual(el_inst *e, const ckt_eval *ev) {
  bsource *s = (bsource *)e;
  double f = bx_eval(s->x, ev->t, ev->y, NULL);
  if (s->current) {
    ev->F[s->a] += f;
    ev->F[s->b] -= f;
    return;
  }
  double i = ev->y[s->br];
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
  ev->F[s->br] += ev->y[s->a] - ev->y[s->b] - f;
}

static void b_jacobian(el_inst *e, const ckt_eval *ev) {
  bsource *s = (bsource *)e;
  bx_eval(s->x, ev->t, ev->y, s->grad);
  int n = bx_nrefs(s->x);
  if (s->current) {
    for (int r = 0; r < n; r++) {
      ev->G[s->s_ref[r]] += s->grad[r];
      ev->G[s->s_ref2[r]] -= s->grad[r];
    }
    return;
  }
  ev->G[s->s_abr] += 1.0;
  ev->G[s->s_bbr] -= 1.0;
  ev->G[s->s_bra] += 1.0;
  ev->G[s->s_brb] -= 1.0;
  for (int r = 0; r < n; r++) ev->G[s->s_ref[r]] -= s->grad[r];
}

static int b_nroots(const el_inst *e) { return bx_nroots(((const bsource *)e)->x); }

static void b_roots(el_inst *e, const ckt_eval *ev, double *g) {
  bx_roots(((bsource *)e)->x, ev->t, ev->y, g);
}

static int b_settle(el_inst *e, const ckt_eval *ev) {
  return bx_settle(((bsource *)e)->x, ev->t, ev->y);
}

static int b_branch(const el_inst *e) { return ((const bsource *)e)->br; }

static void b_destroy(el_inst *e) {
  bsource *s = (bsource *)e;
  bx_free(s->x);
  free(s->grad);
  free(s->s_ref);
  free(s->s_ref2);
}

/* Terminals for the topology checks: the output, and the nodes it reads. */
static int b_terminals(const el_inst *e, int *nodes, char *kinds) {
  const bsource *s = (const bsource *)e;
  nodes[0] = s->a;
  nodes[1] = s->b;
  kinds[0] = kinds[1] = s->current ? 'i' : 'v';
  int m = 2;
  for (int r = 0; s->x && r < bx_nrefs(s->x) && m < EL_MAX_TERMINALS; r++) {
    int u = bx_ref(s->x, r);
    if (u <= 0 || bx_ref_kind(s->x, r) != 'v') continue;
    nodes[m] = u;
    kinds[m++] = 's';
  }
  return m;
}

const el_ops el_bsource = {
    .kind = "behavioral source",
    .terminals = b_terminals,
    .letter = 'b',
    .n_nodes = 2,
    .size = sizeof(bsource),
    .syntax = "Bname n+ n- V=expression | I=expression",
    .parse = b_parse,
    .setup = b_setup,
    .stamp = b_stamp,
    .residual = b_residual,
    .jacobian = b_jacobian,
    .nroots = b_nroots,
    .roots = b_roots,
    .settle = b_settle,
    .branch = b_branch,
    .destroy = b_destroy,
};
