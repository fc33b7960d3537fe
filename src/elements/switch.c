/* switch.c — S n+ n- nc+ nc- model [on|off]: voltage-controlled switch with
 * the ngspice SW model (RON=1, ROFF=1/GMIN, VT=0, VH=0).  It turns on when
 * vc = v(nc+) - v(nc-) rises above VT+VH and off when vc falls below VT-VH,
 * and otherwise keeps its state (hysteresis).  The root function is the
 * distance to the threshold that would change the present state. */
#include <math.h>
#include <string.h>

#include "el.h"

typedef struct sw_model {
  double ron, roff, vt, vh;
} sw_model;

static const el_param sw_model_params[] = {
    {"ron", offsetof(sw_model, ron), "ohm", 1.0, "on resistance"},
    {"roff", offsetof(sw_model, roff), "ohm", 1e12, "off resistance"},
    {"vt", offsetof(sw_model, vt), "V", 0.0, "threshold voltage"},
    {"vh", offsetof(sw_model, vh), "V", 0.0, "hysteresis voltage"},
    {NULL, 0, NULL, 0, NULL}};

typedef struct vswitch {
  el_inst h;
  int a, b, c, d;
  double gon, goff, von, voff;
  int on;
  int s_aa, s_ab, s_ba, s_bb;
} vswitch;

static int s_parse(el_inst *e, el_build *b) {
  vswitch *s = (vswitch *)e;
  if (el_read_node(b, &s->a) || el_read_node(b, &s->b) || el_read_node(b, &s->c) ||
      el_read_node(b, &s->d))
    return -1;
  const nl_model *m = el_read_model(b, "sw");
  if (!m) return -1;
  sw_model p;
  /* ngspice's SW model has exactly these four (plus the deprecated flag
   * keywords): any other key is a typo */
  if (el_model_params_spice(b, m, &p, sw_model_params, NULL)) return -1;
  if (el_accept_word(b, "on")) s->on = 1;
  else el_accept_word(b, "off");
  if (el_expect_end(b)) return -1;
  if (!(p.ron > 0) || !(p.roff > 0))
    return diag_error(b->d, &m->loc, "model %s: RON and ROFF must be positive", m->name);
  if (p.vh < 0) return diag_error(b->d, &m->loc, "model %s: VH must be >= 0", m->name);
  s->gon = 1.0 / p.ron;
  s->goff = 1.0 / p.roff;
  s->von = p.vt + p.vh;
  s->voff = p.vt - p.vh;
  return 0;
}

static int s_stamp(el_inst *e, ckt *k) {
  vswitch *s = (vswitch *)e;
  ckt_entry(k, s->a, s->a, &s->s_aa);
  ckt_entry(k, s->a, s->b, &s->s_ab);
  ckt_entry(k, s->b, s->a, &s->s_ba);
  ckt_entry(k, s->b, s->b, &s->s_bb);
  return 0;
}

static void s_residual(el_inst *e, const ckt_eval *ev) {
  vswitch *s = (vswitch *)e;
  double i = (s->on ? s->gon : s->goff) * (ev->y[s->a] - ev->y[s->b]);
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
}

static void s_jacobian(el_inst *e, const ckt_eval *ev) {
  vswitch *s = (vswitch *)e;
  double g = s->on ? s->gon : s->goff;
  ev->G[s->s_aa] += g;
  ev->G[s->s_ab] -= g;
  ev->G[s->s_ba] -= g;
  ev->G[s->s_bb] += g;
}

static int s_nroots(const el_inst *e) {
  (void)e;
  return 1;
}

/* Root and state test share one function, positive while the present state
 * is consistent; the event is its fall through zero (IDA watches only that
 * direction).  The threshold is offset by EPS past the switching point so
 * that the control voltage re-solved right after a flip -- which IDA's
 * interpolation and roundoff put within a few microvolts of the threshold --
 * does not look like a new crossing.  1e-9 V of a ~1 V PWM signal moving at
 * 8 kV/s is a 1e-13 s timing error. */
static double s_margin(const vswitch *s, const ckt_eval *ev) {
  double vc = ev->y[s->c] - ev->y[s->d];
  double eps = 1e-9 * (1.0 + fabs(s->von) + fabs(s->voff));
  return s->on ? vc - s->voff + eps : s->von + eps - vc;
}

static void s_roots(el_inst *e, const ckt_eval *ev, double *g) {
  g[0] = s_margin((vswitch *)e, ev);
}

static int s_settle(el_inst *e, const ckt_eval *ev) {
  vswitch *s = (vswitch *)e;
  if (!(s_margin(s, ev) < 0)) return 0;
  s->on = !s->on;
  return 1;
}

/* Terminals for the topology checks (el_ops.terminals). */
static int switch_terminals(const el_inst *e, int *nodes, char *kinds) {
  const vswitch *s = (const vswitch *)e;
  nodes[0] = s->a;
  kinds[0] = 'r';
  nodes[1] = s->b;
  kinds[1] = 'r';
  nodes[2] = s->c;
  kinds[2] = 's';
  nodes[3] = s->d;
  kinds[3] = 's';
  return 4;
}

const el_ops el_switch = {
    .kind = "voltage-controlled switch",
    .terminals = switch_terminals,
    .letter = 's',
    .n_nodes = 4,
    .size = sizeof(vswitch),
    .syntax = "Sname n+ n- nc+ nc- model [on|off]",
    .params = sw_model_params,
    .parse = s_parse,
    .stamp = s_stamp,
    .residual = s_residual,
    .jacobian = s_jacobian,
    .nroots = s_nroots,
    .roots = s_roots,
    .settle = s_settle,
};
