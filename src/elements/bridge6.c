/* bridge6.c — Nname a b c p n model [key=value ...], .model model BRIDGE6 (...):
 * a six-pulse diode bridge as one switching cell, at either fidelity.
 *
 * Terminals: ac phases a, b, c; dc rails p (+) and n (-).  The commutating
 * (source) inductance ls is INSIDE the cell, between each ac terminal and
 * its diode pair, so the cell's terminals sit on the stiff side of it.
 *
 * fidelity=switching: three inductors ls (each with an optional parallel
 * damping resistor rp, as netlists/rectifier6.cir puts across its source
 * inductors) to internal nodes xa, xb, xc, and six piecewise-linear diodes
 * of exactly diode.c's law (el_diode_line: the tangent of the exponential
 * at INOM, or VON/RON): D1 D3 D5 from xa, xb, xc up to p, D4 D6 D2 from n up
 * to xa, xb, xc.  Six root functions and the same settle rule as diode.c,
 * so a deck with this cell and one with six D cards and three L cards solve
 * the same equations (tests/bridge6_switching.sh compares them).  With
 * ls = 0 the diodes sit on a, b, c directly (the netlist then supplies the
 * commutating inductance, if any).
 *
 * fidelity=average: the classical average-value model of a six-pulse bridge
 * fed through a commutating inductance Lc = ls from a sinusoidal emf, in
 * commutation mode 1 (overlap u < 60 deg) and continuous conduction, as in
 * Krause, Wasynczuk, Sudhoff, "Analysis of Electric Machinery and Drive
 * Systems", ch. 11 (and Mohan/Undeland/Robbins ch. 5 for the dc side):
 *
 *   dc side (one state, the dc current Id out of p, a branch unknown):
 *     v(p) - v(n) = (3 sqrt3 / pi) Em - (3/pi) w Lc Id - 2 (Vf + Ron Id)
 *                   - 2 Lc dId/dt
 *   where Em is the peak phase voltage of the terminals, from the Clarke
 *   transform of the instantaneous v(a), v(b), v(c) (no PLL state):
 *     e_al = (2 va - vb - vc) / 3,  e_be = (vb - vc) / sqrt3,
 *     Em = sqrt(e_al^2 + e_be^2).  (3 sqrt3/pi) Em = 1.3505 V_LL.
 *   2 Lc: the dc current flows through two phase inductances outside the
 *   overlaps (1.5 Lc during them, so the exact time average is
 *   (2 - 3u/(2 pi)) Lc, 1.83 Lc at u = 21 deg); it only shapes transients.
 *
 *   ac side: phase currents drawn from a, b, c, a balanced set carrying
 *   the exact fundamental of the ideal commutation waveform with flat Id
 *   (Kimbark, "Direct Current Transmission" vol. 1, ch. 3), with
 *   x = 1 - cos u = 2 w Lc Id / (sqrt3 Em):
 *     in phase with e:   Ip = (2 sqrt3/pi) Id (1 - x/2)
 *     lagging e by 90:   Iq = (2 sqrt3/pi) Id (2u - sin 2u) / (4x)
 *   (peak values).  Ip is also exactly the active-power balance
 *   (3/2) Em Ip = ((3 sqrt3/pi) Em - (3/pi) w Lc Id) Id: the commutation
 *   "drop" is reactive, and the diode losses come out of it too.  The
 *   displacement angle is atan(Iq/Ip) (~ 2u/3 for small u).  The current
 *   space vector is (Ip e - Iq e_perp)/Em: it turns with the terminal
 *   voltage itself, so no angle is carried as a state.
 *   Iq ~ sqrt(Id) near Id = 0 (an infinite slope); below x = 1e-3 (Id at
 *   0.1 % of the short-circuit level) Iq follows a quadratic in x that
 *   matches value and slope at 1e-3, so the Jacobian stays finite.
 *   Above x = 0.5 (u = 60 deg: mode 2, Id > sqrt3 Em / (4 w Lc), about 7.7
 *   times the rated current of netlists/rectifier6.cir) the model is held
 *   at the mode-1 limit: short circuits are outside it.
 *
 *   The bridge blocks (Id = 0) when Id would turn negative: one event,
 *   conducting <-> blocked, like a diode on the dc side (blocked, Id
 *   decays to 0 with a 1 us time constant: avm_blocked_row).  The
 *   model has no discontinuous-conduction mode: it starts conducting when
 *   v(p) - v(n) falls below the AVERAGE rectified emf (3 sqrt3/pi) Em - 2 Vf,
 *   whereas the real bridge conducts in pulses below the PEAK sqrt3 Em.
 *   In continuous conduction the average model has no events at all.
 *
 * Where the inductance goes.  Put the commutating inductance into the cell
 * (ls=) and connect a, b, c to a stiff source (or a machine's terminals):
 * the AVM then sees the undistorted emf behind Lc.  An inductance in the
 * netlist between the source and the cell is seen by neither the
 * commutation formulas (the dc voltage misses the (3/pi) w L Id drop) nor
 * the terminal angle (in switching mode the terminal voltage has the
 * commutation notches; in average mode it is smooth); worse, a current
 * that is an algebraic function of its node voltage, forced through an
 * inductor, is an index-2 DAE.  So the cell's ac terminals must have a
 * voltage-defining path (source, capacitor or resistor); the topology
 * checks call them current-source terminals in average mode.
 *
 * Frequency: w = 2 pi f with f= (default 60 Hz) in the (3/pi) w Lc Id term
 * and x; it is not measured from the terminals.
 *
 * Phasor network (.options phasor=F, src/analysis/phasor.c).  The average
 * cell's a, b, c are ports of the ac network (a switching cell declares
 * none: it has no envelope form, and phasor.c refuses it on the network).
 * The terminals then carry complex envelopes Vk (x(t) = Re{X e^{j w0 t}}),
 * and the model turns with the positive-sequence envelope
 *   V1 = (Va + a Vb + a^2 Vc) / 3,  a = e^{j 2pi/3},  Em = |V1|
 * instead of the Clarke vector e(t): in balanced operation
 * e(t) = V1 e^{j w0 t} exactly (transients included: the abc model's
 * currents are a positive-sequence space vector, so a symmetric network
 * keeps e(t) positive-sequence), and the abc formulas with (e_al, e_be)
 * -> (Re V1, Im V1) give the phase-a envelope
 *   Ia = (Ip - j Iq) V1 / Em,  Ib = Ia a^-1,  Ic = Ia a^-2,
 * whose Re{Ik e^{j w0 t}} are the abc model's i_k(t).  Unbalance: the abc
 * model sees the 2 w0 ripple of |e(t)|, this one only |V1| (the negative
 * sequence draws no current).  The dc side, the blocking events and
 * their hysteresis are unchanged with this Em; ia..ic report the
 * instantaneous Re{Ik e^{j w0 t}}, em |V1|.  tests/phasor_bridge6.sh
 * compares a load step and a blocking start with the abc runs. */
#include <math.h>
#include <string.h>

#include "el.h"

#define SQ3 1.7320508075688772

typedef struct bridge6 {
  el_inst h;
  int a, b, c, p, n;
  /* parameters (model, then card) */
  double ls, rp, f, fid;
  double is, nn, rs, inom, von, ron;
  /* derived */
  int avg;
  double vf, gon;
  int t[3];   /* ac terminals a, b, c */
  int x[3];   /* switching: diode side of each phase (t[k] when ls = 0) */
  int il[3];  /* switching: inductor currents (ls > 0) */
  int on[6];  /* D1 D3 D5 (top, phases a b c), D4 D6 D2 (bottom) */
  int s_d[6][4];
  int s_l[3][5];
  int s_r[3][4];
  /* average */
  int id, cond;
  /* the ac side's unknowns: nv = 3 node voltages a, b, c (abc), or 6: the
   * real and imaginary parts of their envelopes a, b, c, a#im, b#im, c#im
   * (phasor network); the same nodes are the rows of the currents drawn.
   * D: d(e_al, e_be)/d(nd) (phasor: d(Re V1, Im V1)/d(nd)); T: row q's
   * current from (i_al, i_be) (phasor: from (Re Ia, Im Ia)). */
  int nv, nd[6];
  double D[2][6], T[6][2];
  double w0; /* phasor network: its angular frequency (signals) */
  int s_ac[6][6], s_aid[6], s_pid, s_nid, s_idp, s_idn, s_idv[6], s_idid;
  int s_rp[2][8]; /* rows p, n x columns nd[0..nv-1], p, n: the rp path */
} bridge6;

static const el_param b6_params[] = {
    {"ls", offsetof(bridge6, ls), "H", 0.0, "commutating inductance per phase, inside the cell"},
    {"rp", offsetof(bridge6, rp), "ohm", 0.0,
     "damping resistor across each ls (average: 2 rp across the dc side's 2 ls; 0 = none)"},
    {"f", offsetof(bridge6, f), "Hz", 60.0, "ac frequency (average model's w Lc terms)"},
    {"fidelity", offsetof(bridge6, fid), "", -1,
     "0 (or switching) / 1 (or average) for this cell; -1 = the deck's"},
    {"is", offsetof(bridge6, is), "A", 1e-14, "diode saturation current (as D)"},
    {"n", offsetof(bridge6, nn), "", 1.0, "diode emission coefficient"},
    {"rs", offsetof(bridge6, rs), "ohm", 0.0, "diode series resistance"},
    {"inom", offsetof(bridge6, inom), "A", 100.0, "current at which the diode is linearized"},
    {"von", offsetof(bridge6, von), "V", NAN, "diode forward drop of the line (overrides IS/N)"},
    {"ron", offsetof(bridge6, ron), "ohm", NAN, "diode on resistance of the line"},
    {NULL, 0, NULL, 0, NULL}};

/* Clarke: d(e_al, e_be)/d(va, vb, vc); inverse: phase k = T[k] . (al, be). */
static const double DE[2][3] = {{2.0 / 3, -1.0 / 3, -1.0 / 3}, {0, 1 / SQ3, -1 / SQ3}};
static const double TI[3][2] = {{1, 0}, {-0.5, SQ3 / 2}, {-0.5, -SQ3 / 2}};

/* The diode j: anode and cathode. */
static int d_an(const bridge6 *s, int j) { return j < 3 ? s->x[j] : s->n; }
static int d_ca(const bridge6 *s, int j) { return j < 3 ? s->p : s->x[j - 3]; }

static const el_ops el_bridge6_pwl;

static int b6_parse(el_inst *e, el_build *b) {
  bridge6 *s = (bridge6 *)e;
  int nodes[5];
  const nl_model *m;
  if (el_read_device_head(b, nodes, 5, "a b c p n", &m)) return -1;
  s->a = nodes[0];
  s->b = nodes[1];
  s->c = nodes[2];
  s->p = nodes[3];
  s->n = nodes[4];
  static const char *const fid_words[] = {"switching", "average", NULL};
  static const el_words b6_words[] = {{"fidelity", fid_words}, {NULL, NULL}};
  if (el_model_params_w(b, m, s, b6_params, b6_words)) return -1;
  /* key=value, where fidelity may also be the word */
  const nl_card *c = b->card;
  while (b->pos < c->ntok) {
    int i = b->pos;
    if (c->tok[i].kind == NL_WORD && !strcmp(c->tok[i].text, "fidelity") && i + 2 < c->ntok &&
        c->tok[i + 1].kind == NL_EQUALS && c->tok[i + 2].kind == NL_WORD) {
      const char *w = c->tok[i + 2].text;
      if (strcmp(w, "switching") && strcmp(w, "average"))
        return el_err(b, i + 2, "fidelity must be 'switching' or 'average' (or 0 / 1)");
      s->fid = strcmp(w, "average") ? 0 : 1;
      b->pos += 3;
      continue;
    }
    const char *key;
    double v;
    int got = el_read_kv(b, &key, &v);
    if (got < 0) return -1;
    const el_param *p = NULL;
    for (const el_param *q = b6_params; q->name; q++)
      if (!strcmp(q->name, key)) p = q;
    if (!p) return el_err(b, b->pos - 3, "unknown bridge6 parameter");
    *(double *)((char *)s + p->offset) = v;
  }
  if (s->fid != -1 && s->fid != 0 && s->fid != 1)
    return el_err(b, -1, "fidelity must be 0 (switching) or 1 (average)");
  s->avg = s->fid == -1 ? b->fidelity == EL_FIDELITY_AVERAGE : s->fid == 1;
  if (!(s->ls >= 0) || !isfinite(s->ls)) return el_err(b, -1, "ls must be >= 0 and finite");
  if (!(s->rp >= 0)) return el_err(b, -1, "rp must be >= 0 (0 = none)");
  if (s->rp > 0 && s->ls == 0) return el_err(b, -1, "rp damps ls: it needs ls > 0");
  if (!(s->f > 0) || !isfinite(s->f)) return el_err(b, -1, "f must be positive");
  if (!(s->is > 0) || !(s->nn > 0) || s->rs < 0 || !(s->inom > 0))
    return diag_error(b->d, &m->loc, "model %s: IS, N and INOM must be positive, RS >= 0",
                      m->name);
  double ron;
  el_diode_line(s->is, s->nn, s->rs, s->inom, s->von, s->ron, &s->vf, &ron);
  if (!(ron > 0)) return diag_error(b->d, &m->loc, "model %s: diode on resistance must be positive", m->name);
  s->gon = 1.0 / ron;
  if (s->a == s->b || s->b == s->c || s->a == s->c)
    return el_err(b, -1, "the three ac terminals must be different nodes");
  if (s->p == s->n) return el_err(b, 3, "p and n are the same node (the dc side shorted)");
  s->t[0] = s->a;
  s->t[1] = s->b;
  s->t[2] = s->c;
  s->cond = 1;
  if (!s->avg) e->ops = &el_bridge6_pwl;
  return 0;
}

static int b6_setup(el_inst *e, ckt *k) {
  bridge6 *s = (bridge6 *)e;
  char nm[256];
  static const char ph[3] = {'a', 'b', 'c'};
  if (s->avg) {
    if (e->phasor) {
      s->w0 = k->phasor_w;
      /* phasor.c lets a port's node pass; the dc side on it would read an
       * envelope's real part as a dc voltage */
      for (int j = 0; j < 2; j++) {
        int nd = j ? s->n : s->p;
        if (ckt_im(k, nd))
          return diag_error(k->d, &e->loc,
                            "%s: dc terminal %c (node '%s') is on the phasor ac network "
                            "(.options phasor): the dc side must be off it",
                            e->name, j ? 'n' : 'p', k->unk[nd].name);
      }
    }
    snprintf(nm, sizeof nm, "%s.idc", e->name);
    s->id = ckt_add_unknown(k, nm, CKT_BRANCH, s->ls > 0, "current");
    return s->id < 0 ? -1 : 0;
  }
  for (int j = 0; j < 3; j++) {
    if (s->ls > 0) {
      snprintf(nm, sizeof nm, "%s.x%c", e->name, ph[j]);
      s->x[j] = ckt_add_unknown(k, nm, CKT_NODE, 0, "voltage");
      snprintf(nm, sizeof nm, "%s.l%c", e->name, ph[j]);
      s->il[j] = ckt_add_unknown(k, nm, CKT_BRANCH, 1, "current");
      if (s->x[j] < 0 || s->il[j] < 0) return -1;
    } else {
      s->x[j] = s->t[j];
    }
  }
  return 0;
}

/* Average fidelity: an ac terminal whose only other connections are
 * inductors (or current sources) would force the model's current, an
 * algebraic function of that node's voltage, through an inductor: an
 * index-2 DAE that no consistent initialization solves.  Say so here. */
static int avm_check_terminal(const bridge6 *s, ckt *k, int node, char which) {
  if (node == 0) return 0;
  int ind = 0;
  for (int i = 0; i < k->nel; i++) {
    el_inst *o = k->el[i];
    if (o == &s->h) continue;
    int nodes[EL_MAX_TERMINALS];
    char kinds[EL_MAX_TERMINALS];
    int m;
    if (o->ops->terminals) {
      m = o->ops->terminals(o, nodes, kinds);
    } else { /* no op: conductive between its nodes (checks.c) */
      m = o->nterm_seen > EL_MAX_TERMINALS ? 0 : o->nterm_seen;
      for (int j = 0; j < m; j++) {
        nodes[j] = o->term_seen[j];
        kinds[j] = 'r';
      }
      if (o->nterm_seen > EL_MAX_TERMINALS) return 0; /* unknown: do not guess */
    }
    for (int j = 0; j < m; j++)
      if (nodes[j] == node) {
        if (kinds[j] != 'l' && kinds[j] != 'i') return 0;
        if (kinds[j] == 'l') ind = 1;
      }
  }
  if (!ind) return 0; /* nothing else there: checks.c reports the floating node */
  return diag_error(k->d, &s->h.loc,
                    "%s: ac terminal %c (node '%s') of the average-value bridge is reached only "
                    "through inductors: put the commutating inductance into the cell (ls=) and "
                    "connect it to the source node, or give the node a resistor or capacitor",
                    s->h.name, which, k->unk[node].name);
}

/* Average model: the ac side's unknowns and transforms (see the struct).
 * Phasor network: with a = e^{j 2pi/3} = e^{j phi_1}, phi_k = 0, 2pi/3,
 * -2pi/3 for phases a, b, c (TI[k] = (cos phi_k, sin phi_k), DE[.][k] =
 * (2/3) TI[k]), the positive-sequence envelope is
 *   V1 = (1/3) sum_k e^{j phi_k} Vk,
 * and the phase currents Ik = Ia e^{-j phi_k}:
 *   Re Ik = cos phi_k Re Ia + sin phi_k Im Ia,
 *   Im Ik = -sin phi_k Re Ia + cos phi_k Im Ia. */
static void avm_ports(bridge6 *s, ckt *k) {
  memset(s->D, 0, sizeof s->D);
  memset(s->T, 0, sizeof s->T);
  s->nv = s->h.phasor ? 6 : 3;
  for (int q = 0; q < 3; q++) {
    s->nd[q] = s->t[q];
    s->T[q][0] = TI[q][0];
    s->T[q][1] = TI[q][1];
    if (!s->h.phasor) {
      s->D[0][q] = DE[0][q];
      s->D[1][q] = DE[1][q];
      continue;
    }
    s->nd[3 + q] = ckt_im(k, s->t[q]);
    s->D[0][q] = DE[0][q] / 2;
    s->D[0][3 + q] = -DE[1][q] / 2;
    s->D[1][q] = DE[1][q] / 2;
    s->D[1][3 + q] = DE[0][q] / 2;
    s->T[3 + q][0] = -TI[q][1];
    s->T[3 + q][1] = TI[q][0];
  }
}

static int b6_stamp(el_inst *e, ckt *k) {
  bridge6 *s = (bridge6 *)e;
  if (s->avg)
    for (int r = 0; r < 3; r++)
      if (avm_check_terminal(s, k, s->t[r], "abc"[r])) return -1;
  if (s->avg) {
    avm_ports(s, k);
    for (int r = 0; r < s->nv; r++) {
      for (int q = 0; q < s->nv; q++) ckt_entry(k, s->nd[r], s->nd[q], &s->s_ac[r][q]);
      ckt_entry(k, s->nd[r], s->id, &s->s_aid[r]);
      ckt_entry(k, s->id, s->nd[r], &s->s_idv[r]);
    }
    ckt_entry(k, s->p, s->id, &s->s_pid);
    ckt_entry(k, s->n, s->id, &s->s_nid);
    ckt_entry(k, s->id, s->p, &s->s_idp);
    ckt_entry(k, s->id, s->n, &s->s_idn);
    ckt_entry(k, s->id, s->id, &s->s_idid);
    if (s->rp > 0) {
      int col[8];
      for (int q = 0; q < s->nv; q++) col[q] = s->nd[q];
      col[6] = s->p;
      col[7] = s->n;
      for (int q = 0; q < 8; q++) {
        if (q >= s->nv && q < 6) continue;
        ckt_entry(k, s->p, col[q], &s->s_rp[0][q]);
        ckt_entry(k, s->n, col[q], &s->s_rp[1][q]);
      }
    }
    return 0;
  }
  for (int j = 0; j < 6; j++) {
    int an = d_an(s, j), ca = d_ca(s, j);
    ckt_entry(k, an, an, &s->s_d[j][0]);
    ckt_entry(k, an, ca, &s->s_d[j][1]);
    ckt_entry(k, ca, an, &s->s_d[j][2]);
    ckt_entry(k, ca, ca, &s->s_d[j][3]);
  }
  if (s->ls > 0)
    for (int j = 0; j < 3; j++) {
      int a = s->t[j], x = s->x[j], br = s->il[j];
      ckt_entry(k, a, br, &s->s_l[j][0]);
      ckt_entry(k, x, br, &s->s_l[j][1]);
      ckt_entry(k, br, a, &s->s_l[j][2]);
      ckt_entry(k, br, x, &s->s_l[j][3]);
      ckt_entry(k, br, br, &s->s_l[j][4]);
      if (s->rp > 0) {
        ckt_entry(k, a, a, &s->s_r[j][0]);
        ckt_entry(k, a, x, &s->s_r[j][1]);
        ckt_entry(k, x, a, &s->s_r[j][2]);
        ckt_entry(k, x, x, &s->s_r[j][3]);
      }
    }
  return 0;
}

/* --- switching ------------------------------------------------------------ */

static double d_current(const bridge6 *s, int j, const ckt_eval *ev) {
  double v = ev->y[d_an(s, j)] - ev->y[d_ca(s, j)];
  return s->on[j] ? (v - s->vf) * s->gon : v * ev->gmin;
}

static void sw_residual(bridge6 *s, const ckt_eval *ev) {
  for (int j = 0; j < 6; j++) {
    double i = d_current(s, j, ev);
    ev->F[d_an(s, j)] += i;
    ev->F[d_ca(s, j)] -= i;
  }
  if (s->ls > 0)
    for (int j = 0; j < 3; j++) {
      int a = s->t[j], x = s->x[j], br = s->il[j];
      /* as inductor.c, with its tau_reg parallel conductance */
      double i = ev->y[br] + ev->tau_reg * ev->yp[br];
      ev->F[a] += i;
      ev->F[x] -= i;
      ev->F[br] += ev->y[a] - ev->y[x] - s->ls * ev->yp[br];
      if (s->rp > 0) {
        double ir = (ev->y[a] - ev->y[x]) / s->rp;
        ev->F[a] += ir;
        ev->F[x] -= ir;
      }
    }
}

static void sw_jacobian(bridge6 *s, const ckt_eval *ev) {
  for (int j = 0; j < 6; j++) {
    double g = s->on[j] ? s->gon : ev->gmin;
    ev->G[s->s_d[j][0]] += g;
    ev->G[s->s_d[j][1]] -= g;
    ev->G[s->s_d[j][2]] -= g;
    ev->G[s->s_d[j][3]] += g;
  }
  if (s->ls > 0)
    for (int j = 0; j < 3; j++) {
      ev->G[s->s_l[j][0]] += 1.0;
      ev->G[s->s_l[j][1]] -= 1.0;
      ev->C[s->s_l[j][0]] += ev->tau_reg;
      ev->C[s->s_l[j][1]] -= ev->tau_reg;
      ev->G[s->s_l[j][2]] += 1.0;
      ev->G[s->s_l[j][3]] -= 1.0;
      ev->C[s->s_l[j][4]] -= s->ls;
      if (s->rp > 0) {
        double g = 1.0 / s->rp;
        ev->G[s->s_r[j][0]] += g;
        ev->G[s->s_r[j][1]] -= g;
        ev->G[s->s_r[j][2]] -= g;
        ev->G[s->s_r[j][3]] += g;
      }
    }
}

/* diode.c's margin: positive while diode j's state is consistent. */
static double d_margin(const bridge6 *s, int j, const ckt_eval *ev) {
  const double eps = 1e-8;
  double v = ev->y[d_an(s, j)] - ev->y[d_ca(s, j)] - s->vf;
  return s->on[j] ? v + eps : eps - v;
}

/* --- average -------------------------------------------------------------- */

/* The reactive shape g(x) = (2u - sin 2u) / (4x), u = acos(1 - x), and
 * dg/dx; regularized below X0 and held above 0.5 (see the top). */
static void g_exact(double x, double *g, double *dg) {
  double u = acos(1.0 - x), su = sin(u), bb = 2 * u - sin(2 * u);
  *g = bb / (4 * x);
  *dg = (4 * x * su - bb) / (4 * x * x);
}

static double g_react(double x, double *dg) {
  const double x0 = 1e-3, xm = 0.5;
  double g, d;
  if (x >= xm) {
    g_exact(xm, &g, &d);
    *dg = 0;
    return g;
  }
  if (x >= x0) {
    g_exact(x, &g, &d);
    *dg = d;
    return g;
  }
  double g0, d0;
  g_exact(x0, &g0, &d0);
  double bq = (d0 * x0 - g0) / (x0 * x0), aq = (2 * g0 - d0 * x0) / x0;
  if (x <= 0) {
    *dg = aq;
    return aq * x;
  }
  *dg = aq + 2 * bq * x;
  return aq * x + bq * x * x;
}

typedef struct avm_state {
  double eal, ebe, em, id, x, vd, ial, ibe;
  double dvd_id, dvd_em;
  double J[2][3]; /* d(i_al, i_be)/d(e_al, e_be, Id) */
  double u;       /* overlap angle, rad */
} avm_state;

#define AVM_EFLOOR 1e-3 /* V: keeps Em > 0 when the source is off */

/* The voltage vector the model turns with: the Clarke components of the
 * instantaneous terminal voltages, or in a phasor network the real and
 * imaginary parts of the positive-sequence envelope V1 (its magnitude is
 * the same peak phase voltage in balanced operation, and e(t) = V1 e^{j w0 t}
 * then: the phase-a envelope Ia = ial + j ibe makes Re{Ia e^{j w0 t}} the
 * abc model's i_a(t)). */
static void avm_e(const bridge6 *s, const double *y, double *eal, double *ebe) {
  if (!s->h.phasor) {
    double va = y[s->a], vb = y[s->b], vc = y[s->c];
    *eal = (2 * va - vb - vc) / 3;
    *ebe = (vb - vc) / SQ3;
    return;
  }
  double al = 0, be = 0;
  for (int q = 0; q < 6; q++) {
    al += s->D[0][q] * y[s->nd[q]];
    be += s->D[1][q] * y[s->nd[q]];
  }
  *eal = al;
  *ebe = be;
}

static void avm_eval(const bridge6 *s, const double *y, avm_state *st) {
  double id = y[s->id];
  double w = 2 * M_PI * s->f, kv = 3 * SQ3 / M_PI, rc = 3 * w * s->ls / M_PI, kc = 2 * SQ3 / M_PI;
  double eal, ebe;
  avm_e(s, y, &eal, &ebe);
  double em = sqrt(eal * eal + ebe * ebe + AVM_EFLOOR * AVM_EFLOOR);
  double kx = 2 * w * s->ls / SQ3, x = kx * id / em;
  double ron = 1.0 / s->gon;
  st->eal = eal;
  st->ebe = ebe;
  st->em = em;
  st->id = id;
  st->x = x;
  st->vd = kv * em - rc * id - 2 * (s->vf + ron * id);
  st->dvd_id = -rc - 2 * ron;
  st->dvd_em = kv;
  double xc = fmin(fmax(x, 0.0), 0.5);
  st->u = acos(1.0 - xc);
  double dg, g = g_react(x, &dg);
  /* P = Ip/Em, Q = Iq/Em and their partials */
  double P = kc * id * (1 - 0.5 * x) / em, Q = kc * id * g / em;
  double P_id = kc * (1 - x) / em, P_em = -kc * id * (1 - x) / (em * em);
  double Q_id = kc * (g + x * dg) / em, Q_em = -kc * id * (g + x * dg) / (em * em);
  st->ial = P * eal + Q * ebe;
  st->ibe = P * ebe - Q * eal;
  double ua = eal / em, ub = ebe / em; /* dEm/de_al, dEm/de_be */
  st->J[0][0] = P + (eal * P_em + ebe * Q_em) * ua;
  st->J[0][1] = Q + (eal * P_em + ebe * Q_em) * ub;
  st->J[1][0] = -Q + (ebe * P_em - eal * Q_em) * ua;
  st->J[1][1] = P + (ebe * P_em - eal * Q_em) * ub;
  st->J[0][2] = eal * P_id + ebe * Q_id;
  st->J[1][2] = ebe * P_id - eal * Q_id;
}

static double avm_leq(const bridge6 *s) { return 2 * s->ls; }

/* Conducting: v(p) - v(n) - Vd + 2 ls dId/dt. */
static double avm_dc_row(const bridge6 *s, const ckt_eval *ev, const avm_state *st) {
  double r = ev->y[s->p] - ev->y[s->n] - st->vd;
  if (s->ls > 0) r += avm_leq(s) * ev->yp[s->id];
  return r;
}

/* Blocked: Id decays to zero with AVM_TAU_BLOCK, whatever the voltages.
 * (An off diode's gmin, Id = gmin (Vd - v(p) + v(n)), would be the
 * literal dual, but behind 2 ls it is a 1e-15 s time constant: the ~1 uA
 * left at the blocking instant then needs femtosecond steps.  1 us is far
 * below any dc-link time constant and costs a few steps per block.)
 * With ls = 0 Id is algebraic and the row is simply Id (times the cell's
 * resistance, to keep the row in volts like the conducting one). */
#define AVM_TAU_BLOCK 1e-6
static double avm_blocked_row(const bridge6 *s, const ckt_eval *ev) {
  double id = ev->y[s->id];
  if (s->ls > 0) return avm_leq(s) * (ev->yp[s->id] + id / AVM_TAU_BLOCK);
  return (2 / s->gon) * id;
}

static void avm_residual(bridge6 *s, const ckt_eval *ev) {
  avm_state st;
  avm_eval(s, ev->y, &st);
  for (int k = 0; k < s->nv; k++) ev->F[s->nd[k]] += s->T[k][0] * st.ial + s->T[k][1] * st.ibe;
  /* the dc terminal current carries inductor.c's tau_reg parallel
   * conductance when Id is an inductor current (2 ls): keeps the cell in
   * series with a dc-link inductor (a cut-set of two inductors) index 1 */
  double it = st.id + (s->ls > 0 ? ev->tau_reg * ev->yp[s->id] : 0.0);
  /* rp: the switching cell's damping resistors, rp per phase across ls,
   * are two in series (2 rp) across the dc side's 2 ls while conducting:
   * they carry (Vd - v(p) + v(n)) / (2 rp), ~0 on average, but like the
   * switching cell they let the dc link's inductor start at a current the
   * bridge's ls does not have (uic).  Kept when blocked (not physical
   * there: the off diodes isolate the real rp), so that the terminal
   * current is continuous through the blocking event, Id being ~0 at it,
   * and the dc-link inductor keeps a path, as through a bleeder */
  if (s->rp > 0) it += (st.vd - ev->y[s->p] + ev->y[s->n]) / (2 * s->rp);
  ev->F[s->p] -= it;
  ev->F[s->n] += it;
  ev->F[s->id] += s->cond ? avm_dc_row(s, ev, &st) : avm_blocked_row(s, ev);
}

static void avm_jacobian(bridge6 *s, const ckt_eval *ev) {
  avm_state st;
  avm_eval(s, ev->y, &st);
  /* d(i_al, i_be)/dv_q through e_al, e_be */
  double Jv[2][6];
  int nv = s->nv;
  for (int r = 0; r < 2; r++)
    for (int q = 0; q < nv; q++) Jv[r][q] = st.J[r][0] * s->D[0][q] + st.J[r][1] * s->D[1][q];
  for (int k = 0; k < nv; k++) {
    for (int q = 0; q < nv; q++)
      ev->G[s->s_ac[k][q]] += s->T[k][0] * Jv[0][q] + s->T[k][1] * Jv[1][q];
    ev->G[s->s_aid[k]] += s->T[k][0] * st.J[0][2] + s->T[k][1] * st.J[1][2];
    /* dF_id/dv_k = -kv dEm/dv_k */
    double dem = (st.eal * s->D[0][k] + st.ebe * s->D[1][k]) / st.em;
    if (s->cond) ev->G[s->s_idv[k]] -= st.dvd_em * dem;
  }
  ev->G[s->s_pid] -= 1.0;
  ev->G[s->s_nid] += 1.0;
  if (s->ls > 0) {
    ev->C[s->s_pid] -= ev->tau_reg;
    ev->C[s->s_nid] += ev->tau_reg;
  }
  if (s->rp > 0) {
    double g2 = 1 / (2 * s->rp);
    for (int q = 0; q < nv; q++) {
      double dem = (st.eal * s->D[0][q] + st.ebe * s->D[1][q]) / st.em;
      ev->G[s->s_rp[0][q]] -= g2 * st.dvd_em * dem;
      ev->G[s->s_rp[1][q]] += g2 * st.dvd_em * dem;
    }
    ev->G[s->s_rp[0][6]] += g2;
    ev->G[s->s_rp[0][7]] -= g2;
    ev->G[s->s_rp[1][6]] -= g2;
    ev->G[s->s_rp[1][7]] += g2;
    ev->G[s->s_pid] -= g2 * st.dvd_id;
    ev->G[s->s_nid] += g2 * st.dvd_id;
  }
  if (s->cond) {
    ev->G[s->s_idp] += 1.0;
    ev->G[s->s_idn] -= 1.0;
    ev->G[s->s_idid] -= st.dvd_id;
    if (s->ls > 0) ev->C[s->s_idid] += avm_leq(s);
  } else if (s->ls > 0) {
    ev->G[s->s_idid] += avm_leq(s) / AVM_TAU_BLOCK;
    ev->C[s->s_idid] += avm_leq(s);
  } else {
    ev->G[s->s_idid] += 2 / s->gon;
  }
}

/* Conducting: Id above -1 uA.  Blocked: the rectified emf at Id = 0 below
 * the dc voltage plus a hysteresis of 1e-4 of the emf, or Id not yet back
 * above -0.5 uA.  Why the hysteresis: the model has no discontinuous
 * conduction, so an unloaded link (a drive that is down, an inverter rail
 * that is out) sits at the boundary; with a 10 nV margin the cell toggled
 * blocked/conducting thousands of times a second (891,215 events in 110 s
 * of a down IPS) and once found no consistent state (conducting right after
 * a block, with Id still below -1 uA).  1e-4 of the emf (0.56 V on a 4160 V
 * bus) stands for the peak-charging the real bridge does there. */
#define AVM_HYST 1e-4
static double avm_margin(const bridge6 *s, const ckt_eval *ev) {
  if (s->cond) return ev->y[s->id] + 1e-6;
  double eal, ebe;
  avm_e(s, ev->y, &eal, &ebe);
  double em = sqrt(eal * eal + ebe * ebe + AVM_EFLOOR * AVM_EFLOOR);
  double erect = 3 * SQ3 / M_PI * em;
  double fwd = erect - 2 * s->vf - (ev->y[s->p] - ev->y[s->n]);
  return fmax(1e-8 + AVM_HYST * erect - fwd, -(ev->y[s->id] + 0.5e-6));
}

/* --- ops ------------------------------------------------------------------ */

static void b6_residual(el_inst *e, const ckt_eval *ev) {
  bridge6 *s = (bridge6 *)e;
  if (s->avg) avm_residual(s, ev);
  else sw_residual(s, ev);
}

static void b6_jacobian(el_inst *e, const ckt_eval *ev) {
  bridge6 *s = (bridge6 *)e;
  if (s->avg) avm_jacobian(s, ev);
  else sw_jacobian(s, ev);
}

static int b6_nroots(const el_inst *e) { return ((const bridge6 *)e)->avg ? 1 : 6; }

static void b6_roots(el_inst *e, const ckt_eval *ev, double *g) {
  bridge6 *s = (bridge6 *)e;
  if (s->avg) {
    g[0] = avm_margin(s, ev);
    return;
  }
  for (int j = 0; j < 6; j++) g[j] = d_margin(s, j, ev);
}

static int b6_settle(el_inst *e, const ckt_eval *ev) {
  bridge6 *s = (bridge6 *)e;
  if (s->avg) {
    if (!(avm_margin(s, ev) < 0)) return 0;
    s->cond = !s->cond;
    return 1;
  }
  int changed = 0;
  for (int j = 0; j < 6; j++)
    if (d_margin(s, j, ev) < 0) {
      s->on[j] = !s->on[j];
      changed = 1;
    }
  return changed;
}

static int b6_branch(const el_inst *e) {
  const bridge6 *s = (const bridge6 *)e;
  return s->avg ? s->id : 0;
}

/* Winding i = phase a, b, c: the inductor current (switching, ls > 0). */
static int b6_branch_n(const el_inst *e, int i) {
  const bridge6 *s = (const bridge6 *)e;
  if (s->avg || !(s->ls > 0) || i < 0 || i > 2) return 0;
  return s->il[i];
}

static const char *const b6_signals[] = {"ia", "ib", "ic", "idc", "vdc", "em", "u", NULL};
static const el_signal_unit b6_signal_units[] = {
    {"ac current", "A"}, /* ia */
    {"ac current", "A"}, /* ib */
    {"ac current", "A"}, /* ic */
    {"dc current", "A"}, /* idc */
    {"dc voltage", "V"}, /* vdc */
    {"ac voltage magnitude", "V"}, /* em */
    {"overlap angle", "deg"}, /* u */
};


/* ia..ic: current drawn from terminals a..c (in a phasor network the
 * instantaneous values); idc: out of p; em: Clarke magnitude of the
 * terminal voltages (peak phase; in a phasor network |V1|); u: the overlap
 * angle (degrees) the average model uses at this idc and em. */
static void b6_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  bridge6 *s = (bridge6 *)e;
  double eal, ebe, idc;
  if (s->avg) {
    avm_e(s, ev->y, &eal, &ebe);
  } else {
    double va = ev->y[s->a], vb = ev->y[s->b], vc = ev->y[s->c];
    eal = (2 * va - vb - vc) / 3;
    ebe = (vb - vc) / SQ3;
  }
  double em = sqrt(eal * eal + ebe * ebe);
  if (s->avg) {
    avm_state st;
    avm_eval(s, ev->y, &st);
    /* phasor network: the instantaneous Re{Ik e^{j w0 t}} */
    double cs = cos(s->w0 * ev->t), sn = sin(s->w0 * ev->t);
    for (int k = 0; k < 3; k++) {
      out[k] = s->T[k][0] * st.ial + s->T[k][1] * st.ibe;
      if (e->phasor)
        out[k] = ckt_envelope_at(out[k], s->T[3 + k][0] * st.ial + s->T[3 + k][1] * st.ibe, cs, sn);
    }
    idc = st.id;
  } else {
    idc = 0;
    for (int j = 0; j < 3; j++) idc += d_current(s, j, ev);
    for (int k = 0; k < 3; k++) {
      if (s->ls > 0) {
        out[k] = ev->y[s->il[k]];
        if (s->rp > 0) out[k] += (ev->y[s->t[k]] - ev->y[s->x[k]]) / s->rp;
      } else {
        out[k] = d_current(s, k, ev) - d_current(s, k + 3, ev);
      }
    }
  }
  out[3] = idc;
  out[4] = ev->y[s->p] - ev->y[s->n];
  out[5] = em;
  double x = em > 0 ? 2 * 2 * M_PI * s->f * s->ls * idc / (SQ3 * em) : 0;
  out[6] = acos(1.0 - fmin(fmax(x, 0.0), 0.5)) * 180 / M_PI;
}

/* Switching: every terminal and internal node conductive (an off diode
 * still conducts gmin, and no path through the cell is inductors only), so
 * the internal nodes are seen as connected.  Average: the ac terminals are
 * current injections (they need a voltage-defining path elsewhere: see the
 * top), the dc side a source behind 2 ls (inductive) or a resistance. */
static int b6_terminals(const el_inst *e, int *nodes, char *kinds) {
  const bridge6 *s = (const bridge6 *)e;
  int m = 0;
  for (int k = 0; k < 3; k++) {
    nodes[m] = s->t[k];
    kinds[m++] = s->avg ? 'i' : 'r';
  }
  nodes[m] = s->p;
  kinds[m++] = s->avg && s->ls > 0 ? 'l' : 'r';
  nodes[m] = s->n;
  kinds[m++] = s->avg && s->ls > 0 ? 'l' : 'r';
  if (!s->avg && s->ls > 0)
    for (int k = 0; k < 3; k++) {
      nodes[m] = s->x[k];
      kinds[m++] = 'r';
    }
  return m;
}

/* The average model's ac side (a, b, c) is a boundary of the phasor ac
 * network (phasor.c): it draws the positive-sequence currents of its
 * terminals' envelopes.  A switching cell has no envelope form, so it
 * declares none (and phasor.c names it if it touches the network). */
static int b6_phasor_ports(const el_inst *e, double w0, int *nodes) {
  const bridge6 *s = (const bridge6 *)e;
  (void)w0;
  if (!s->avg) return 0;
  for (int k = 0; k < 3; k++) nodes[k] = s->t[k];
  return 3;
}

#define B6_OPS \
    .kind = "diode bridge", \
    .letter = 'n', \
    .model_type = "bridge6", \
    .n_nodes = 5, \
    .size = sizeof(bridge6), \
    .syntax = "Nname a b c p n model [ls= rp= f= fidelity=switching|average] (.model model " \
              "BRIDGE6 (ls= is= n= rs= ...))", \
    .params = b6_params, \
    .parse = b6_parse, \
    .setup = b6_setup, \
    .stamp = b6_stamp, \
    .residual = b6_residual, \
    .jacobian = b6_jacobian, \
    .nroots = b6_nroots, \
    .roots = b6_roots, \
    .settle = b6_settle, \
    .branch = b6_branch, \
    .branch_n = b6_branch_n, \
    .signals = b6_signals, \
    .signal_units = b6_signal_units, \
    .signal_values = b6_signal_values, \
    .terminals = b6_terminals,

/* The kind in the registry.  Its average model is nonlinear (the Jacobian
 * is re-evaluated at every Newton setup); a switching instance is
 * piecewise linear like six D cards, so parse points it at this copy with
 * nonlinear = 0 (the solver then reuses a factorization between events). */
const el_ops el_bridge6 = {B6_OPS .nonlinear = 1, .phasor_ports = b6_phasor_ports};
static const el_ops el_bridge6_pwl = {B6_OPS .nonlinear = 0};
