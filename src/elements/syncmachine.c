/* syncmachine.c — N device, .model TYPE syncmachine: a three-phase wound-rotor
 * synchronous machine, qd0 model in the rotor reference frame (Krause,
 * Wasynczuk & Sudhoff, "Analysis of Electric Machinery and Drive Systems",
 * 2nd ed., ch. 5), with a field winding fd, one d-axis damper kd and two
 * q-axis dampers kq1, kq2 (kq2 may be left out), an optional built-in
 * voltage regulator (exciter), and a steady-state start.
 *
 *   Nname a b c n shaft [fld] model [key=value ...]
 *
 * a b c n  stator terminals and neutral (Y-connected windings).
 * shaft    mechanical node: its "voltage" is the MECHANICAL angular speed
 *          wm in rad/s, its "current" torque in N m.  The machine draws the
 *          electromagnetic torque Te from the shaft node (F[shaft] += Te,
 *          Te > 0 when generating), so an ideal prime mover is a V source
 *          on the shaft node (its branch current is then -Te), inertia a
 *          capacitor J from the shaft to ground, a driving torque a current
 *          source into the shaft node.  Electrical speed wr = (poles/2) wm.
 * fld      optional: v(fld) (to ground) is the field voltage v'fd referred
 *          to the stator, in volts; the machine draws no current from it.
 *          Without fld the field voltage is the constant `vfd` or, with
 *          exc=1, the output of the built-in regulator.
 *
 * Conventions (Krause 2nd ed. sec. 5.5): stator currents positive OUT of
 * the machine at a, b, c (generator convention), rotor currents into the
 * windings; rotor quantities referred to the stator; Park transformation
 * with the q axis at theta_r from the a axis, amplitude-invariant:
 *   fq = 2/3 [fa cos th + fb cos(th - 2pi/3) + fc cos(th + 2pi/3)],
 *   fd = 2/3 [fa sin th + ...],  f0 = (fa + fb + fc)/3,
 *   psiqs = -Lq iqs + Lmq (ikq1 + ikq2),   psids = -Ld ids + Lmd (ikd + ifd),
 *   vqs = -rs iqs + wr psids + p psiqs,    vds = -rs ids - wr psiqs + p psids,
 *   0 = rkq ikq + p psikq,  vfd = rfd ifd + p psifd,  0 = rkd ikd + p psikd,
 *   Te = 3/2 (poles/2) (psids iqs - psiqs ids).
 *
 * Unknowns (all differential): the three stator currents (branches
 * "<name>#ia" .. "#ic", so the network sees the machine like three coupled
 * inductors: the subtransient ones behind a voltage), the rotor flux
 * linkages "#psikq1" "#psikq2" "#psikd" "#psifd" (Wb, "voltage" quantity;
 * why fluxes and not currents: see sm_eval), the rotor angle "#delta" and, with exc=1, the regulator's
 * "#vm" (measured voltage) and "#xi" (integrator).  delta is the angle of
 * the q axis ahead of a frame turning at the synchronous speed ws = 2 pi f0
 * (theta_r = ws t + delta), and is carried scaled by the rated peak phase
 * voltage S (unknown = S * delta, "voltage" quantity): the solver's
 * absolute-tolerance floor is 1e-6 of the largest voltage, which makes the
 * angle's floor 1e-6 rad instead of kV-sized.
 *
 * STEADY-STATE START.  ipsim has no element hook that writes initial
 * values, so the machine's unknowns are DEVIATIONS from the operating
 * point named by vt0 (L-L rms), p0, q0 (W, var delivered) and phi0 (va =
 * sqrt(2/3) vt0 cos(ws t + phi0)): with `uic` the unknowns start at zero,
 * i.e. exactly at that steady state (field voltage, rotor angle, dampers,
 * field and stator currents consistent, the two-reaction phasor solution).
 * The deck must start the network at the matching state (IC= on its
 * inductors / capacitors, the shaft at 2 ws/poles).  init=0 turns the
 * offsets off (a start from zero currents).  Signals report total values.
 *
 * Rows are written through a small forward-mode differentiation type (ad):
 * every local residual carries its exact derivatives with respect to the
 * 16 local unknowns and their time derivatives, so the Jacobian is the
 * residual's own derivative by construction. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "el.h"

/* --- local unknowns and rows --------------------------------------------- */
enum { XA, XB, XC, KQ1, KQ2, KD, FD, DL, WM, VA, VB, VC, VN, VF, VM, XI, NL };
enum { RQ, RD, R0, RKQ1, RKQ2, RKD, RFD, RDL, RVM, RXI, NA, NB, NC, NN, NW, NR };

/* Forward-mode derivatives: value, d/dy and d/dy' of the NL local unknowns.
 * Only the Jacobian needs the derivatives: ad_w (the number of derivative
 * entries the operations compute) is NL there and 0 for the residual and
 * the signals, which then cost a tenth. */
typedef struct ad {
  double v, d[NL], p[NL];
} ad;
static _Thread_local int ad_w = NL;

static ad A_c(double v) {
  ad r;
  r.v = v;
  for (int i = 0; i < ad_w; i++) r.d[i] = r.p[i] = 0;
  return r;
}
static ad A_lin(double ca, ad a, double cb, ad b) {
  ad r;
  r.v = ca * a.v + cb * b.v;
  for (int i = 0; i < ad_w; i++) {
    r.d[i] = ca * a.d[i] + cb * b.d[i];
    r.p[i] = ca * a.p[i] + cb * b.p[i];
  }
  return r;
}
static ad A_add(ad a, ad b) { return A_lin(1, a, 1, b); }
static ad A_sub(ad a, ad b) { return A_lin(1, a, -1, b); }
static ad A_scale(double c, ad a) { return A_lin(c, a, 0, a); }
static ad A_mul(ad a, ad b) {
  ad r;
  r.v = a.v * b.v;
  for (int i = 0; i < ad_w; i++) {
    r.d[i] = a.d[i] * b.v + a.v * b.d[i];
    r.p[i] = a.p[i] * b.v + a.v * b.p[i];
  }
  return r;
}
/* f(a) with f'(a) = df */
static ad A_fn(ad a, double f, double df) {
  ad r = A_scale(df, a);
  r.v = f;
  return r;
}
/* c1 a1 + c2 a2 + c3 a3 */
static ad A_lin3(double c1, ad a1, double c2, ad a2, double c3, ad a3) {
  return A_lin(1, A_lin(c1, a1, c2, a2), c3, a3);
}

/* --- parameters ----------------------------------------------------------- */
typedef struct smp {
  double poles, fb, f0, vrated, srated;
  double rs, rkq1, rkq2, rkd, rfd;
  double xls, xmq, xmd, xlkq1, xlkq2, xlkd, xlfd; /* ohms at fb */
  double lls, lmq, lmd, llkq1, llkq2, llkd, llfd; /* henries */
  double init, vt0, p0, q0, phi0, vfd;
  double exc, kp, ki, tr, vref;
  double tau; /* regularization of the terminal currents (as inductors) */
} smp;

#define P_(f, u, d, h) {#f, offsetof(smp, f), u, d, h}
static const el_param sm_params[] = {
    P_(poles, "", 2, "number of poles"),
    P_(fb, "Hz", 60, "frequency at which the reactances x* are given"),
    P_(f0, "Hz", NAN, "synchronous frequency of the operating point and of delta (default fb)"),
    P_(vrated, "V", NAN, "rated line-line rms voltage (required)"),
    P_(srated, "VA", NAN, "rated apparent power (informative)"),
    P_(rs, "ohm", NAN, "stator resistance per phase (required)"),
    P_(rkq1, "ohm", NAN, "q-axis damper 1 resistance, referred (required)"),
    P_(rkq2, "ohm", NAN, "q-axis damper 2 resistance, referred (omit with xlkq2 for one q damper)"),
    P_(rkd, "ohm", NAN, "d-axis damper resistance, referred (required)"),
    P_(rfd, "ohm", NAN, "field resistance, referred (required)"),
    P_(xls, "ohm", NAN, "stator leakage reactance at fb (or lls)"),
    P_(xmq, "ohm", NAN, "q-axis magnetizing reactance at fb (or lmq)"),
    P_(xmd, "ohm", NAN, "d-axis magnetizing reactance at fb (or lmd)"),
    P_(xlkq1, "ohm", NAN, "kq1 leakage reactance at fb (or llkq1)"),
    P_(xlkq2, "ohm", NAN, "kq2 leakage reactance at fb (or llkq2)"),
    P_(xlkd, "ohm", NAN, "kd leakage reactance at fb (or llkd)"),
    P_(xlfd, "ohm", NAN, "field leakage reactance at fb (or llfd)"),
    P_(lls, "H", NAN, "stator leakage inductance"),
    P_(lmq, "H", NAN, "q-axis magnetizing inductance"),
    P_(lmd, "H", NAN, "d-axis magnetizing inductance"),
    P_(llkq1, "H", NAN, "kq1 leakage inductance"),
    P_(llkq2, "H", NAN, "kq2 leakage inductance"),
    P_(llkd, "H", NAN, "kd leakage inductance"),
    P_(llfd, "H", NAN, "field leakage inductance"),
    P_(init, "", 1, "1: start at the steady state of (vt0, p0, q0, phi0); 0: from zero"),
    P_(vt0, "V", NAN, "initial terminal voltage, line-line rms (default vrated)"),
    P_(p0, "W", 0, "initial real power delivered"),
    P_(q0, "var", 0, "initial reactive power delivered (> 0 lagging, to an inductive load)"),
    P_(phi0, "deg", 0, "phase of va at t = 0: va = sqrt(2/3) vt0 cos(ws t + phi0)"),
    P_(vfd, "V", NAN, "constant field voltage, referred (default: the initial steady value)"),
    P_(exc, "", 0, "1: built-in PI voltage regulator drives the field"),
    P_(kp, "pu/pu", 20, "regulator proportional gain (pu field voltage per pu voltage error)"),
    P_(ki, "pu/pu/s", 50, "regulator integral gain"),
    P_(tr, "s", 0.005, "voltage transducer time constant"),
    P_(vref, "V", NAN, "regulated terminal voltage, line-line rms (default vt0)"),
    P_(tau, "s", 1e-12, "terminal-current regularization (as ipsim's inductors)"),
    {NULL, 0, NULL, 0, NULL}};

typedef struct syncm {
  el_inst h;
  smp p;
  int node[6], has_fld;
  int g[NL];  /* global unknown of each local one (0: none / ground) */
  int row[NR];
  int slot[NR][NL];
  double off[NL]; /* operating-point offsets (deviation unknowns) */
  double ws, wb, S, delta0, vfd_c, vfdb, vref_pk;
  double Lls, Lmq, Lmd, Llkq1, Llkq2, Llkd, Llfd;
  int nkq; /* 1 or 2 q dampers */
} syncm;

/* Where a parameter was written (instance token, else model param, else card). */
static const nl_loc *param_loc(el_build *b, const nl_model *m, const char *key) {
  const nl_card *c = b->card;
  for (int i = 0; i + 2 < c->ntok; i++)
    if (c->tok[i].kind == NL_WORD && c->tok[i + 1].kind == NL_EQUALS && !strcmp(c->tok[i].text, key))
      return &c->tok[i].loc;
  for (int i = 0; i < m->nparam; i++)
    if (!strcmp(m->param[i].key, key)) return &m->param[i].loc;
  return &c->loc;
}

/* An inductance from its x (ohms at fb) or l (H) parameter. */
static int inductance(el_build *b, const nl_model *m, const char *xk, double x, const char *lk,
                      double l, double wb, int required, double *out) {
  if (!isnan(x) && !isnan(l))
    return diag_error(b->d, param_loc(b, m, lk), "%s (model %s): give %s or %s, not both",
                      b->card->name, m->name, xk, lk);
  if (isnan(x) && isnan(l)) {
    if (!required) {
      *out = NAN;
      return 0;
    }
    return diag_error(b->d, &b->card->loc, "%s (model %s): missing required parameter %s (or %s)",
                      b->card->name, m->name, xk, lk);
  }
  double v = isnan(l) ? x / wb : l;
  if (!(v > 0) || !isfinite(v))
    return diag_error(b->d, param_loc(b, m, isnan(l) ? xk : lk),
                      "%s (model %s): %s must be positive (got %g)", b->card->name, m->name,
                      isnan(l) ? xk : lk, isnan(l) ? x : l);
  *out = v;
  return 0;
}

static int need(el_build *b, const nl_model *m, const char *key, double v, int allow_zero) {
  if (isnan(v))
    return diag_error(b->d, &b->card->loc, "%s (model %s): missing required parameter %s",
                      b->card->name, m->name, key);
  if (!isfinite(v) || v < 0 || (!allow_zero && v == 0))
    return diag_error(b->d, param_loc(b, m, key), "%s (model %s): %s must be %s (got %g)",
                      b->card->name, m->name, key, allow_zero ? "non-negative" : "positive", v);
  return 0;
}

/* Node tokens of another card (for the shaft connectivity check). */
static int card_nodes(const nl_card *c) {
  int nn = 0, nr = 0;
  if (el_card_shape(NULL, c->letter, c, &nn, &nr)) return 0;
  if (nn >= 0) return nn < c->ntok ? nn : c->ntok;
  int n = 0;
  while (n < c->ntok && c->tok[n].kind == NL_WORD &&
         !(n + 1 < c->ntok && c->tok[n + 1].kind == NL_EQUALS))
    n++;
  return n - 1;
}

static int shaft_connected(el_build *b, const char *name) {
  for (int i = 0; i < b->deck->ncards; i++) {
    const nl_card *c = &b->deck->cards[i];
    if (c == b->card) continue;
    int n = card_nodes(c);
    for (int j = 0; j < n; j++)
      if (c->tok[j].kind != NL_EQUALS && !strcmp(c->tok[j].text, name)) return 1;
  }
  return 0;
}

/* Steady state of the operating point (two-reaction phasor solution). */
static void sm_operating_point(syncm *s) {
  const smp *p = &s->p;
  double ws = s->ws;
  double Xq = ws * (s->Lls + s->Lmq), Xd = ws * (s->Lls + s->Lmd);
  double vp = p->vt0 * sqrt(2.0 / 3.0), ph = p->phi0 * M_PI / 180.0;
  double vr = vp * cos(ph), vi = vp * sin(ph);
  /* I = conj(2 S / (3 V)), peak phasors */
  double sr = 2.0 * p->p0 / 3.0, si = 2.0 * p->q0 / 3.0, den = vr * vr + vi * vi;
  double qr = (sr * vr + si * vi) / den, qi = (si * vr - sr * vi) / den; /* S/V */
  double ir = qr, ii = -qi;
  double er = vr + p->rs * ir - Xq * ii, ei = vi + p->rs * ii + Xq * ir;
  double dl = atan2(ei, er);
  double c = cos(dl), sn = sin(dl);
  /* f e^{-j delta} = fq - j fd */
  double iq = ir * c + ii * sn, id = -(ii * c - ir * sn);
  double vq = vr * c + vi * sn;
  double E = vq + p->rs * iq + Xd * id;
  double ifd = E / (ws * s->Lmd);
  double im = hypot(ir, ii), beta = atan2(ii, ir);
  s->delta0 = dl;
  s->off[XA] = im * cos(beta);
  s->off[XB] = im * cos(beta - 2 * M_PI / 3);
  s->off[XC] = im * cos(beta + 2 * M_PI / 3);
  /* rotor flux linkages (the rotor unknowns): damper currents are zero */
  double psimq = -s->Lmq * iq, psimd = s->Lmd * (ifd - id);
  s->off[KQ1] = psimq;
  s->off[KQ2] = s->nkq == 2 ? psimq : 0;
  s->off[KD] = psimd;
  s->off[FD] = s->Llfd * ifd + psimd;
  s->vfd_c = p->rfd * ifd;
  if (p->exc != 0) {
    s->off[VM] = vp;
    s->off[XI] = s->vfd_c;
  }
}

static int sm_parse(el_inst *e, el_build *b) {
  syncm *s = (syncm *)e;
  const nl_card *c = b->card;
  int words = 0;
  while (words < c->ntok && c->tok[words].kind == NL_WORD &&
         !(words + 1 < c->ntok && c->tok[words + 1].kind == NL_EQUALS))
    words++;
  int nn = words - 1 == 6 ? 6 : 5;
  const nl_model *m;
  if (el_read_device_head(b, s->node, nn, nn == 6 ? "a b c n shaft fld" : "a b c n shaft [fld]", &m))
    return -1;
  s->has_fld = nn == 6;
  smp *p = &s->p;
  el_model_params(b, m, p, sm_params);
  if (el_read_params(b, p, sm_params)) return -1;
  if (s->node[4] == 0)
    return el_err(b, 4, "the shaft node must not be ground (its voltage is the speed)");
  if (!shaft_connected(b, c->tok[4].text))
    return el_err(b, 4,
                  "shaft node is not connected to anything else (an ideal prime mover is a V "
                  "source on it, inertia a capacitor to ground)");
  if (!(p->poles >= 2) || fmod(p->poles, 2) != 0)
    return diag_error(b->d, param_loc(b, m, "poles"), "%s (model %s): poles must be even and >= 2",
                      c->name, m->name);
  if (!(p->fb > 0)) return diag_error(b->d, param_loc(b, m, "fb"), "%s: fb must be positive", c->name);
  if (isnan(p->f0)) p->f0 = p->fb;
  if (!(p->f0 > 0)) return diag_error(b->d, param_loc(b, m, "f0"), "%s: f0 must be positive", c->name);
  if (need(b, m, "vrated", p->vrated, 0) || need(b, m, "rs", p->rs, 1) ||
      need(b, m, "rkq1", p->rkq1, 0) || need(b, m, "rkd", p->rkd, 0) || need(b, m, "rfd", p->rfd, 0))
    return -1;
  s->wb = 2 * M_PI * p->fb;
  s->ws = 2 * M_PI * p->f0;
  double wb = s->wb;
  if (inductance(b, m, "xls", p->xls, "lls", p->lls, wb, 1, &s->Lls) ||
      inductance(b, m, "xmq", p->xmq, "lmq", p->lmq, wb, 1, &s->Lmq) ||
      inductance(b, m, "xmd", p->xmd, "lmd", p->lmd, wb, 1, &s->Lmd) ||
      inductance(b, m, "xlkq1", p->xlkq1, "llkq1", p->llkq1, wb, 1, &s->Llkq1) ||
      inductance(b, m, "xlkd", p->xlkd, "llkd", p->llkd, wb, 1, &s->Llkd) ||
      inductance(b, m, "xlfd", p->xlfd, "llfd", p->llfd, wb, 1, &s->Llfd) ||
      inductance(b, m, "xlkq2", p->xlkq2, "llkq2", p->llkq2, wb, 0, &s->Llkq2))
    return -1;
  s->nkq = isnan(s->Llkq2) && isnan(p->rkq2) ? 1 : 2;
  if (s->nkq == 2) {
    if (isnan(s->Llkq2))
      return diag_error(b->d, &c->loc, "%s (model %s): rkq2 given without xlkq2 (or llkq2)", c->name,
                        m->name);
    if (need(b, m, "rkq2", p->rkq2, 0)) return -1;
  } else {
    s->Llkq2 = 1;
    p->rkq2 = 0;
  }
  if (isnan(p->vt0)) p->vt0 = p->vrated;
  if (!(p->vt0 > 0)) return diag_error(b->d, param_loc(b, m, "vt0"), "%s: vt0 must be positive", c->name);
  if (isnan(p->vref)) p->vref = p->vt0;
  if (p->exc != 0 && (!(p->tr > 0) || p->kp < 0 || p->ki < 0 || !(p->vref > 0)))
    return diag_error(b->d, param_loc(b, m, "tr"), "%s: exc=1 needs tr > 0, kp >= 0, ki >= 0, vref > 0",
                      c->name);
  if (p->exc != 0 && s->has_fld)
    return el_err(b, 5, "a field node and exc=1 both set the field voltage: use one");
  s->S = p->vrated * sqrt(2.0 / 3.0);
  s->vfdb = p->rfd * s->S / (s->ws * s->Lmd);
  s->vref_pk = p->vref * sqrt(2.0 / 3.0);
  memset(s->off, 0, sizeof s->off);
  s->delta0 = 0;
  s->vfd_c = 0;
  if (p->init != 0) sm_operating_point(s);
  if (!isnan(p->vfd)) s->vfd_c = p->vfd;
  else if (p->init == 0 && p->exc == 0 && !s->has_fld)
    return diag_error(b->d, &c->loc, "%s (model %s): init=0 needs vfd (or a field node, or exc=1)",
                      c->name, m->name);
  return 0;
}

static int add_unk(ckt *k, const char *el, const char *what, ckt_unk_kind kind, const char *q) {
  char buf[512];
  snprintf(buf, sizeof buf, "%s#%s", el, what);
  return ckt_add_unknown(k, buf, kind, 1, q);
}

static int sm_setup(el_inst *e, ckt *k) {
  syncm *s = (syncm *)e;
  memset(s->g, 0, sizeof s->g);
  const char *nm = e->name;
  s->g[XA] = add_unk(k, nm, "ia", CKT_BRANCH, "current");
  s->g[XB] = add_unk(k, nm, "ib", CKT_BRANCH, "current");
  s->g[XC] = add_unk(k, nm, "ic", CKT_BRANCH, "current");
  s->g[KQ1] = add_unk(k, nm, "psikq1", CKT_STATE, "voltage");
  if (s->nkq == 2) s->g[KQ2] = add_unk(k, nm, "psikq2", CKT_STATE, "voltage");
  s->g[KD] = add_unk(k, nm, "psikd", CKT_STATE, "voltage");
  s->g[FD] = add_unk(k, nm, "psifd", CKT_STATE, "voltage");
  s->g[DL] = add_unk(k, nm, "delta", CKT_STATE, "voltage");
  if (s->p.exc != 0) {
    s->g[VM] = add_unk(k, nm, "vm", CKT_STATE, "voltage");
    s->g[XI] = add_unk(k, nm, "xi", CKT_STATE, "voltage");
  }
  for (int j = 0; j < NL; j++)
    if (s->g[j] < 0) return -1;
  /* The unknowns are deviations from the operating point (~0 at a steady
   * start): give the solver their magnitudes, or its absolute-tolerance floor
   * falls to microamperes on kA currents and IDA takes ~460 steps per cycle
   * (gen_rl_load: 8,259 steps in 0.3 s; 1,640 with the scales). */
  double ipk = s->S > 0 && s->p.srated > 0 ? s->p.srated / (1.5 * s->S) : 0;
  for (int j = XA; j <= FD; j++)
    if (s->g[j] > 0) k->unk[s->g[j]].scale = ipk;
  if (s->g[DL] > 0) k->unk[s->g[DL]].scale = s->S; /* S * delta: 1e-6 rad floor */
  if (s->p.exc != 0) {
    k->unk[s->g[VM]].scale = s->S;
    k->unk[s->g[XI]].scale = s->S;
  }
  s->g[VA] = s->node[0];
  s->g[VB] = s->node[1];
  s->g[VC] = s->node[2];
  s->g[VN] = s->node[3];
  s->g[WM] = s->node[4];
  s->g[VF] = s->has_fld ? s->node[5] : 0;
  int r[NR] = {s->g[XA], s->g[XB], s->g[XC], s->g[KQ1], s->g[KQ2], s->g[KD], s->g[FD],
               s->g[DL], s->g[VM], s->g[XI], s->node[0], s->node[1], s->node[2], s->node[3],
               s->node[4]};
  memcpy(s->row, r, sizeof r);
  return 0;
}

static int sm_stamp(el_inst *e, ckt *k) {
  syncm *s = (syncm *)e;
  for (int r = 0; r < NR; r++)
    for (int j = 0; j < NL; j++) ckt_entry(k, s->row[r], s->g[j], &s->slot[r][j]);
  return 0;
}

/* Everything the rows and the signals need, at (t, y, y'). */
typedef struct sm_state {
  ad R[NR];
  double iq, id, i0, vq, vd, v0, psiq, psid, psi0, psikq1, psikq2, psikd, psifd, te, wr,
      ikq1, ikq2, ikd, ifd,
      theta, delta, vfd, x[NL];
} sm_state;

static void sm_eval(syncm *s, const ckt_eval *ev, sm_state *o) {
  const smp *p = &s->p;
  ad X[NL], XP[NL];
  for (int j = 0; j < NL; j++) {
    X[j] = A_c(ev->y[s->g[j]] + s->off[j]);
    XP[j] = A_c(ev->yp[s->g[j]]);
    if (ad_w) {
      X[j].d[j] = 1;
      XP[j].p[j] = 1;
    }
    o->x[j] = X[j].v;
  }
  const double a3 = 2 * M_PI / 3, ws = s->ws;
  ad th = A_scale(1.0 / s->S, X[DL]);
  th.v += ws * ev->t + s->delta0;
  o->theta = th.v;
  o->delta = th.v - ws * ev->t;
  ad cs[3], sn[3];
  for (int k = 0; k < 3; k++) {
    double a = th.v - a3 * (k == 1) + a3 * (k == 2);
    cs[k] = A_fn(th, cos(a), -sin(a));
    sn[k] = A_fn(th, sin(a), cos(a));
  }
  ad vx[3];
  for (int k = 0; k < 3; k++) vx[k] = A_sub(X[VA + k], X[VN]);
  const double t3 = 2.0 / 3.0;
  ad iq = A_scale(t3, A_add(A_add(A_mul(cs[0], X[XA]), A_mul(cs[1], X[XB])), A_mul(cs[2], X[XC])));
  ad id = A_scale(t3, A_add(A_add(A_mul(sn[0], X[XA]), A_mul(sn[1], X[XB])), A_mul(sn[2], X[XC])));
  ad i0 = A_lin3(1.0 / 3, X[XA], 1.0 / 3, X[XB], 1.0 / 3, X[XC]);
  ad ipq = A_scale(t3, A_add(A_add(A_mul(cs[0], XP[XA]), A_mul(cs[1], XP[XB])), A_mul(cs[2], XP[XC])));
  ad ipd = A_scale(t3, A_add(A_add(A_mul(sn[0], XP[XA]), A_mul(sn[1], XP[XB])), A_mul(sn[2], XP[XC])));
  ad i0p = A_lin3(1.0 / 3, XP[XA], 1.0 / 3, XP[XB], 1.0 / 3, XP[XC]);
  ad vq = A_scale(t3, A_add(A_add(A_mul(cs[0], vx[0]), A_mul(cs[1], vx[1])), A_mul(cs[2], vx[2])));
  ad vd = A_scale(t3, A_add(A_add(A_mul(sn[0], vx[0]), A_mul(sn[1], vx[1])), A_mul(sn[2], vx[2])));
  ad v0 = A_lin3(1.0 / 3, vx[0], 1.0 / 3, vx[1], 1.0 / 3, vx[2]);
  ad wr = A_scale(p->poles / 2, X[WM]);
  /* rotor-frame time derivatives of iqs, ids (theta' = wr) */
  ad diq = A_sub(ipq, A_mul(wr, id));
  ad did = A_add(ipd, A_mul(wr, iq));
  /* The rotor unknowns are its flux linkages (the voltage-behind-reactance
   * arrangement of Pekarek, Wasynczuk et al.), not its currents: with
   * currents, every rotor equation carries Lm * d(iqs, ids)/dt, whose BDF
   * error on the stator's 60 Hz carrier (the error test accepts about
   * rtol/(ws h) of it on every step, coherently from step to step) the
   * field then integrates over its seconds-long time constant: the field of
   * Krause's short circuit decayed 15% too slowly at reltol=1e-3, worse with
   * smaller steps.  With fluxes the rotor equations need no stator
   * derivative at all, and the stator's own carrier error multiplies only
   * the subtransient inductances L''q, L''d.
   *   psimq = L''mq (-iqs + psikq1/Llkq1 + psikq2/Llkq2),
   *   psimd = L''md (-ids + psikd/Llkd + psifd/Llfd),
   *   ikq = (psikq - psimq)/Llkq, ...;  psiqs = -Lls iqs + psimq, ... */
  double Lmq = s->Lmq, Lmd = s->Lmd, Ls = s->Lls;
  double Lmq2 = 1 / (1 / Lmq + 1 / s->Llkq1 + (s->nkq == 2 ? 1 / s->Llkq2 : 0));
  double Lmd2 = 1 / (1 / Lmd + 1 / s->Llkd + 1 / s->Llfd);
  ad kqs = A_lin(1 / s->Llkq1, X[KQ1], s->nkq == 2 ? 1 / s->Llkq2 : 0, X[KQ2]);
  ad kqsp = A_lin(1 / s->Llkq1, XP[KQ1], s->nkq == 2 ? 1 / s->Llkq2 : 0, XP[KQ2]);
  ad kds = A_lin(1 / s->Llkd, X[KD], 1 / s->Llfd, X[FD]);
  ad kdsp = A_lin(1 / s->Llkd, XP[KD], 1 / s->Llfd, XP[FD]);
  ad psimq = A_lin(-Lmq2, iq, Lmq2, kqs), psimd = A_lin(-Lmd2, id, Lmd2, kds);
  ad psiq = A_lin(-Ls, iq, 1, psimq);
  ad psid = A_lin(-Ls, id, 1, psimd);
  ad ppsiq = A_lin(-(Ls + Lmq2), diq, Lmq2, kqsp);
  ad ppsid = A_lin(-(Ls + Lmd2), did, Lmd2, kdsp);
  ad ikq1 = A_scale(1 / s->Llkq1, A_sub(X[KQ1], psimq));
  ad ikq2 = s->nkq == 2 ? A_scale(1 / s->Llkq2, A_sub(X[KQ2], psimq)) : A_c(0);
  ad ikd = A_scale(1 / s->Llkd, A_sub(X[KD], psimd));
  ad ifd = A_scale(1 / s->Llfd, A_sub(X[FD], psimd));
  ad *R = o->R;
  R[RQ] = A_sub(A_lin(1, vq, p->rs, iq), A_add(A_mul(wr, psid), ppsiq));
  R[RD] = A_sub(A_add(A_lin(1, vd, p->rs, id), A_mul(wr, psiq)), ppsid);
  R[R0] = A_lin3(1, v0, p->rs, i0, s->Lls, i0p);
  /* The branch rows are the PHASE voltage equations, K(theta)^-1 applied
   * to the q, d, 0 ones: their node-voltage columns are then the constant
   * v_x - v_n (as an inductor's), and only the current columns turn with
   * the rotor. */
  {
    ad q = R[RQ], d = R[RD], z = R[R0];
    for (int k = 0; k < 3; k++) R[RQ + k] = A_add(A_add(A_mul(cs[k], q), A_mul(sn[k], d)), z);
  }
  R[RKQ1] = A_lin(1, XP[KQ1], p->rkq1, ikq1);
  R[RKQ2] = s->nkq == 2 ? A_lin(1, XP[KQ2], p->rkq2, ikq2) : A_c(0);
  R[RKD] = A_lin(1, XP[KD], p->rkd, ikd);
  ad vfd;
  if (p->exc != 0) {
    double m2 = vq.v * vq.v + vd.v * vd.v + 1e-30, mag = sqrt(m2);
    ad vmag = A_lin(vq.v / mag, vq, vd.v / mag, vd);
    vmag.v = mag;
    ad e = A_scale(-1.0 / s->vref_pk, X[VM]);
    e.v += 1.0;
    vfd = A_lin(1, X[XI], p->kp * s->vfdb, e);
    R[RVM] = A_lin3(p->tr, XP[VM], -1, vmag, 1, X[VM]);
    R[RXI] = A_lin(1, XP[XI], -p->ki * s->vfdb, e);
  } else {
    vfd = s->has_fld ? X[VF] : A_c(s->vfd_c);
    R[RVM] = A_c(0);
    R[RXI] = A_c(0);
  }
  R[RFD] = A_sub(A_lin(1, XP[FD], p->rfd, ifd), vfd);
  R[RDL] = A_sub(XP[DL], A_scale(s->S, wr));
  R[RDL].v += s->S * ws;
  for (int k = 0; k < 3; k++) R[NA + k] = A_lin(-1, X[XA + k], -p->tau, XP[XA + k]);
  R[NN] = A_scale(-1, A_lin3(1, R[NA], 1, R[NB], 1, R[NC]));
  ad te = A_scale(1.5 * p->poles / 2, A_sub(A_mul(psid, iq), A_mul(psiq, id)));
  R[NW] = te;
  o->iq = iq.v;
  o->id = id.v;
  o->i0 = i0.v;
  o->vq = vq.v;
  o->vd = vd.v;
  o->v0 = v0.v;
  o->psiq = psiq.v;
  o->psid = psid.v;
  o->psi0 = -s->Lls * i0.v;
  o->psikq1 = X[KQ1].v;
  o->psikq2 = s->nkq == 2 ? X[KQ2].v : 0;
  o->psikd = X[KD].v;
  o->psifd = X[FD].v;
  o->ikq1 = ikq1.v;
  o->ikq2 = ikq2.v;
  o->ikd = ikd.v;
  o->ifd = ifd.v;
  o->te = te.v;
  o->wr = wr.v;
  o->vfd = vfd.v;
}

static void sm_residual(el_inst *e, const ckt_eval *ev) {
  syncm *s = (syncm *)e;
  sm_state o;
  ad_w = 0;
  sm_eval(s, ev, &o);
  ad_w = NL;
  for (int r = 0; r < NR; r++) ev->F[s->row[r]] += o.R[r].v;
}

static void sm_jacobian(el_inst *e, const ckt_eval *ev) {
  syncm *s = (syncm *)e;
  sm_state o;
  sm_eval(s, ev, &o);
  for (int r = 0; r < NR; r++)
    for (int j = 0; j < NL; j++) {
      ev->G[s->slot[r][j]] += o.R[r].d[j];
      ev->C[s->slot[r][j]] += o.R[r].p[j];
    }
}

static const char *const sm_signals[] = {
    "te", "wr", "delta", "theta", "ia", "ib", "ic", "iqs", "ids", "i0s", "vqs", "vds", "v0s", "vt",
    "psiqs", "psids", "psi0s", "psikq1", "psikq2", "psikd", "psifd", "ifd", "ikq1", "ikq2", "ikd",
    "vfd", "p", "q", "pm", NULL};

static void sm_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  syncm *s = (syncm *)e;
  sm_state o;
  ad_w = 0;
  sm_eval(s, ev, &o);
  ad_w = NL;
  double v[] = {o.te,
                o.wr,
                o.delta,
                o.theta,
                o.x[XA],
                o.x[XB],
                o.x[XC],
                o.iq,
                o.id,
                o.i0,
                o.vq,
                o.vd,
                o.v0,
                hypot(o.vq, o.vd) * sqrt(1.5), /* line-line rms for a balanced set */
                o.psiq,
                o.psid,
                o.psi0,
                o.psikq1,
                o.psikq2,
                o.psikd,
                o.psifd,
                o.ifd,
                o.ikq1,
                o.ikq2,
                o.ikd,
                o.vfd,
                1.5 * (o.vq * o.iq + o.vd * o.id) + 3 * o.v0 * o.i0,
                1.5 * (o.vq * o.id - o.vd * o.iq),
                o.te * o.x[WM]};
  memcpy(out, v, sizeof v);
}

const el_ops el_syncmachine = {
    .kind = "synchronous machine",
    .letter = 'n',
    .model_type = "syncmachine",
    .n_nodes = -1,
    .size = sizeof(syncm),
    .syntax = "Nname a b c n shaft [fld] model [key=value ...]",
    .params = sm_params,
    .nonlinear = 1,
    .parse = sm_parse,
    .setup = sm_setup,
    .stamp = sm_stamp,
    .residual = sm_residual,
    .jacobian = sm_jacobian,
    .signals = sm_signals,
    .signal_values = sm_signal_values,
};
