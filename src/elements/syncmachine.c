/* syncmachine.c — N device, .model TYPE syncmachine: a three-phase wound-rotor
 * synchronous machine, qd0 model in the rotor reference frame (Krause,
 * Wasynczuk & Sudhoff, "Analysis of Electric Machinery and Drive Systems",
 * 2nd ed., ch. 5), with a field winding fd, one d-axis damper kd and two
 * q-axis dampers kq1, kq2 (kq2 may be left out), an optional built-in
 * voltage regulator (exc=1: IEEE Std 421.5 type ST4B, simplified; equations
 * in syncmachine_model.inc), and a steady-state start.  A governor with
 * inertia is a subcircuit on the shaft node: machines/governor.lib.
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
 * why fluxes and not currents: see sm_eval), the rotor angle as an
 * oscillator pair "#cosd" "#sind" and, with exc=1, the regulator's "#vm"
 * (measured voltage), "#xi" (integrator) and "#va" (output lag).  delta is
 * the angle of the q axis ahead of a frame turning at the synchronous
 * speed ws = 2 pi f0 (theta_r = ws t + delta0 + phi); the unknowns are
 * S (cos phi - 1) and S sin phi, S the rated peak phase voltage, with
 *   (cos phi)' = -(wr - ws) sin phi,  (sin phi)' = (wr - ws) cos phi
 * plus a slow pull of the pair's magnitude to 1 (rate 1/s); the angle is
 * then bounded although a governor's droop makes phi grow without bound
 * (a plain angle unknown of 100s of rad gets a useless relative
 * tolerance), and S makes its absolute-tolerance floor ~1e-10 rad.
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
 * 18 local unknowns and their time derivatives, so the Jacobian is the
 * residual's own derivative by construction. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "el.h"

/* --- local unknowns and rows --------------------------------------------- */
/* In a phasor network (el_inst.phasor) XA, XB are iqs, ids themselves, XC
 * and XZ the zero-sequence current's envelope, VAI..VNI the imaginary parts
 * of the terminal envelopes; R0I and NAI..NNI their rows.  Unused (ground)
 * otherwise. */
enum { XA, XB, XC, KQ1, KQ2, KD, FD, DC, DS, WM, VA, VB, VC, VN, VF, VM, XI, XR,
       XZ, VAI, VBI, VCI, VNI, NL };
enum { RQ, RD, R0, RKQ1, RKQ2, RKD, RFD, RDC, RDS, RVM, RXI, RXR, NA, NB, NC, NN, NW,
       R0I, NAI, NBI, NCI, NNI, NR };

/* --- parameters ----------------------------------------------------------- */
typedef struct smp {
  double poles, fb, f0, vrated, srated;
  double rs, rkq1, rkq2, rkd, rfd;
  double xls, xmq, xmd, xlkq1, xlkq2, xlkd, xlfd; /* ohms at fb */
  double lls, lmq, lmd, llkq1, llkq2, llkd, llfd; /* henries */
  double init, vt0, p0, q0, phi0, vfd;
  double exc, kpr, kir, ta, kpm, kpot, tr, vref, vref1, tvref;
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
    P_(exc, "", 0, "1: built-in voltage regulator (IEEE 421.5 type ST4B, simplified) drives the field"),
    P_(kpr, "pu/pu", 10.75, "ST4B KPR: regulator proportional gain"),
    P_(kir, "pu/pu/s", 10.75, "ST4B KIR: regulator integral gain"),
    P_(ta, "s", 0.02, "ST4B TA: regulator output time constant (> 0)"),
    P_(kpm, "pu/pu", 1, "ST4B KPM: inner-loop proportional gain (KIM = 0, KG = 0)"),
    P_(kpot, "pu/pu", 9.3, "ST4B KP: potential-source gain, VB = KP * VT (KI = XL = KC = 0)"),
    P_(tr, "s", 0.005, "voltage transducer time constant"),
    P_(vref, "V", NAN, "regulated terminal voltage, line-line rms (default vt0)"),
    P_(vref1, "V", NAN, "reference after tvref (a reference step), line-line rms"),
    P_(tvref, "s", NAN, "time of the reference step to vref1"),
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
  double ws, wb, S, delta0, vfd_c, vfdb, vref_pk, vref1_pk;
  double Lls, Lmq, Lmd, Llkq1, Llkq2, Llkd, Llfd;
  int nkq; /* 1 or 2 q dampers */
  double iq0, id0; /* the operating point's stator currents (phasor offsets) */
  int phasor;      /* stator on a phasor network (el_inst.phasor) */
  double w0;       /* its frequency, rad/s */
} syncm;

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
  s->iq0 = iq;
  s->id0 = id;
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
    /* regulator at rest: VC = VT, VR = VA = xi, EFD = KPM VA KP VT */
    double vt = vp / s->S, xr = s->vfd_c / s->vfdb / (p->kpm * p->kpot * vt);
    s->off[VM] = vp;
    s->off[XI] = xr;
    s->off[XR] = xr;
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
  if (el_model_params(b, m, p, sm_params)) return -1;
  if (el_read_params(b, p, sm_params)) return -1;
  if (s->node[4] == 0)
    return el_err(b, 4, "the shaft node must not be ground (its voltage is the speed)");
  if (!el_node_on_other_card(b, c->tok[4].text))
    return el_err(b, 4,
                  "shaft node is not connected to anything else (an ideal prime mover is a V "
                  "source on it, inertia a capacitor to ground)");
  if (!(p->poles >= 2) || fmod(p->poles, 2) != 0)
    return diag_error(b->d, el_param_loc(b, m, "poles"), "%s (model %s): poles must be even and >= 2",
                      c->name, m->name);
  if (!(p->fb > 0)) return diag_error(b->d, el_param_loc(b, m, "fb"), "%s: fb must be positive", c->name);
  if (isnan(p->f0)) p->f0 = p->fb;
  if (!(p->f0 > 0)) return diag_error(b->d, el_param_loc(b, m, "f0"), "%s: f0 must be positive", c->name);
  if (el_need_param(b, m, "vrated", p->vrated, 0) || el_need_param(b, m, "rs", p->rs, 1) ||
      el_need_param(b, m, "rkq1", p->rkq1, 0) || el_need_param(b, m, "rkd", p->rkd, 0) || el_need_param(b, m, "rfd", p->rfd, 0))
    return -1;
  s->wb = 2 * M_PI * p->fb;
  s->ws = 2 * M_PI * p->f0;
  double wb = s->wb;
  if (el_inductance(b, m, "xls", p->xls, "lls", p->lls, wb, 1, &s->Lls) ||
      el_inductance(b, m, "xmq", p->xmq, "lmq", p->lmq, wb, 1, &s->Lmq) ||
      el_inductance(b, m, "xmd", p->xmd, "lmd", p->lmd, wb, 1, &s->Lmd) ||
      el_inductance(b, m, "xlkq1", p->xlkq1, "llkq1", p->llkq1, wb, 1, &s->Llkq1) ||
      el_inductance(b, m, "xlkd", p->xlkd, "llkd", p->llkd, wb, 1, &s->Llkd) ||
      el_inductance(b, m, "xlfd", p->xlfd, "llfd", p->llfd, wb, 1, &s->Llfd) ||
      el_inductance(b, m, "xlkq2", p->xlkq2, "llkq2", p->llkq2, wb, 0, &s->Llkq2))
    return -1;
  s->nkq = isnan(s->Llkq2) && isnan(p->rkq2) ? 1 : 2;
  if (s->nkq == 2) {
    if (isnan(s->Llkq2))
      return diag_error(b->d, &c->loc, "%s (model %s): rkq2 given without xlkq2 (or llkq2)", c->name,
                        m->name);
    if (el_need_param(b, m, "rkq2", p->rkq2, 0)) return -1;
  } else {
    s->Llkq2 = 1;
    p->rkq2 = 0;
  }
  if (isnan(p->vt0)) p->vt0 = p->vrated;
  if (!(p->vt0 > 0)) return diag_error(b->d, el_param_loc(b, m, "vt0"), "%s: vt0 must be positive", c->name);
  if (isnan(p->vref)) p->vref = p->vt0;
  if (p->exc != 0 && (!(p->tr > 0) || !(p->ta > 0) || p->kpr < 0 || p->kir < 0 || !(p->kpm > 0) ||
                      !(p->kpot > 0) || !(p->vref > 0) || !(isnan(p->vref1) || p->vref1 > 0)))
    return diag_error(b->d, el_param_loc(b, m, "exc"),
                      "%s: exc=1 needs tr > 0, ta > 0, kpr >= 0, kir >= 0, kpm > 0, kpot > 0, "
                      "vref > 0 (and vref1 > 0)", c->name);
  if (isnan(p->vref1) != isnan(p->tvref))
    return diag_error(b->d, el_param_loc(b, m, isnan(p->vref1) ? "tvref" : "vref1"),
                      "%s: a reference step needs both vref1 and tvref", c->name);
  if (p->exc != 0 && s->has_fld)
    return el_err(b, 5, "a field node and exc=1 both set the field voltage: use one");
  s->S = p->vrated * sqrt(2.0 / 3.0);
  s->vfdb = p->rfd * s->S / (s->ws * s->Lmd);
  s->vref_pk = p->vref * sqrt(2.0 / 3.0);
  s->vref1_pk = isnan(p->vref1) ? s->vref_pk : p->vref1 * sqrt(2.0 / 3.0);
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

/* init=1 (abc frame): the stator terminals a, b, c and the currents out of
 * them at t = 0 of the steady-state start, for run.c to start inductors in
 * series with them at the same currents under uic.  0 when there is no such
 * start (init=0, or the machine on a phasor network). */
int el_syncmachine_start(const el_inst *e, int *nodes, double *cur) {
  const syncm *s = (const syncm *)e;
  if (s->p.init == 0 || e->phasor) return 0;
  for (int j = 0; j < 3; j++) {
    nodes[j] = s->node[j];
    cur[j] = s->off[XA + j];
  }
  return 1;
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
  s->phasor = e->phasor;
  s->w0 = k->phasor_w;
  if (s->phasor) {
    /* rotor-frame stator currents and the zero-sequence envelope, starting
     * at the operating point (phasor_ss: the initial solve starts them at
     * the steady state of the network around them) */
    char buf[512];
    s->g[XA] = add_unk(k, nm, "iq", CKT_STATE, "current");
    s->g[XB] = add_unk(k, nm, "id", CKT_STATE, "current");
    snprintf(buf, sizeof buf, "%s#i0", nm);
    s->g[XC] = ckt_add_unknown_pair(k, buf, CKT_STATE, 1, "current");
    s->g[XZ] = ckt_im(k, s->g[XC]);
    if (s->g[XA] > 0) k->unk[s->g[XA]].phasor_ss = 1;
    if (s->g[XB] > 0) k->unk[s->g[XB]].phasor_ss = 1;
    if (s->p.init != 0) {
      s->off[XA] = s->iq0;
      s->off[XB] = s->id0;
      s->off[XC] = 0;
    }
  } else {
    s->g[XA] = add_unk(k, nm, "ia", CKT_BRANCH, "current");
    s->g[XB] = add_unk(k, nm, "ib", CKT_BRANCH, "current");
    s->g[XC] = add_unk(k, nm, "ic", CKT_BRANCH, "current");
  }
  s->g[KQ1] = add_unk(k, nm, "psikq1", CKT_STATE, "voltage");
  if (s->nkq == 2) s->g[KQ2] = add_unk(k, nm, "psikq2", CKT_STATE, "voltage");
  s->g[KD] = add_unk(k, nm, "psikd", CKT_STATE, "voltage");
  s->g[FD] = add_unk(k, nm, "psifd", CKT_STATE, "voltage");
  s->g[DC] = add_unk(k, nm, "cosd", CKT_STATE, "voltage");
  s->g[DS] = add_unk(k, nm, "sind", CKT_STATE, "voltage");
  if (s->p.exc != 0) {
    s->g[VM] = add_unk(k, nm, "vm", CKT_STATE, "voltage");
    s->g[XI] = add_unk(k, nm, "xi", CKT_STATE, "voltage");
    s->g[XR] = add_unk(k, nm, "va", CKT_STATE, "voltage");
  }
  for (int j = 0; j < NL; j++)
    if (s->g[j] < 0) return -1;
  /* The unknowns are deviations from the operating point (~0 at a steady
   * start): give the solver their magnitudes, or its absolute-tolerance floor
   * falls to microamperes on kA currents and IDA takes ~460 steps per cycle
   * (gen_rl_load: 8,259 steps in 0.3 s; 1,640 with the scales). */
  double ipk = s->S > 0 && s->p.srated > 0 ? s->p.srated / (1.5 * s->S) : 0;
  for (int j = XA; j <= XC; j++) k->unk[s->g[j]].scale = ipk;
  if (s->g[XZ] > 0) k->unk[s->g[XZ]].scale = ipk;
  for (int j = KQ1; j <= FD; j++) /* fluxes: the rated peak flux S/ws */
    if (s->g[j] > 0) k->unk[s->g[j]].scale = s->S / s->ws;
  /* S (cos phi - 1), S sin phi: a floor of 1e-6 rad */
  k->unk[s->g[DC]].scale = k->unk[s->g[DS]].scale = s->S;
  if (s->p.exc != 0) {
    k->unk[s->g[VM]].scale = s->S;
    k->unk[s->g[XI]].scale = 1; /* per unit */
    k->unk[s->g[XR]].scale = 1;
  }
  s->g[VA] = s->node[0];
  s->g[VB] = s->node[1];
  s->g[VC] = s->node[2];
  s->g[VN] = s->node[3];
  s->g[WM] = s->node[4];
  s->g[VF] = s->has_fld ? s->node[5] : 0;
  if (s->phasor) {
    s->g[VAI] = ckt_im(k, s->node[0]);
    s->g[VBI] = ckt_im(k, s->node[1]);
    s->g[VCI] = ckt_im(k, s->node[2]);
    s->g[VNI] = ckt_im(k, s->node[3]);
  }
  int r[NR] = {s->g[XA], s->g[XB], s->g[XC], s->g[KQ1], s->g[KQ2], s->g[KD], s->g[FD],
               s->g[DC], s->g[DS], s->g[VM], s->g[XI], s->g[XR], s->node[0], s->node[1], s->node[2], s->node[3],
               s->node[4], s->g[XZ], s->g[VAI], s->g[VBI], s->g[VCI], s->g[VNI]};
  memcpy(s->row, r, sizeof r);
  return 0;
}

static int sm_stamp(el_inst *e, ckt *k) {
  syncm *s = (syncm *)e;
  for (int r = 0; r < NR; r++)
    for (int j = 0; j < NL; j++) ckt_entry(k, s->row[r], s->g[j], &s->slot[r][j]);
  return 0;
}

/* The model (the ad type, its operations, sm_state and sm_eval) is
 * compiled twice from syncmachine_model.inc: with derivatives for the
 * Jacobian (names ending _d) and values only for the residual and the
 * signals (_v), which then cost a fraction: the residual is evaluated about
 * twice as often as the Jacobian, and a full-width derivative of every
 * operation was 45% of a generator + rectifier run. */
#define AD_DERIV 1
#define ad ad_d
#define A_c A_c_d
#define A_lin A_lin_d
#define A_add A_add_d
#define A_sub A_sub_d
#define A_scale A_scale_d
#define A_mul A_mul_d
#define A_lin3 A_lin3_d
#define sm_state sm_state_d
#define sm_eval sm_eval_d
#include "syncmachine_model.inc"
#undef AD_DERIV
#undef ad
#undef A_c
#undef A_lin
#undef A_add
#undef A_sub
#undef A_scale
#undef A_mul
#undef A_lin3
#undef sm_state
#undef sm_eval
#define AD_DERIV 0
#define ad ad_v
#define A_c A_c_v
#define A_lin A_lin_v
#define A_add A_add_v
#define A_sub A_sub_v
#define A_scale A_scale_v
#define A_mul A_mul_v
#define A_lin3 A_lin3_v
#define sm_state sm_state_v
#define sm_eval sm_eval_v
#include "syncmachine_model.inc"
#undef AD_DERIV
#undef ad
#undef A_c
#undef A_lin
#undef A_add
#undef A_sub
#undef A_scale
#undef A_mul
#undef A_lin3
#undef sm_state
#undef sm_eval

static void sm_residual(el_inst *e, const ckt_eval *ev) {
  syncm *s = (syncm *)e;
  sm_state_v o;
  sm_eval_v(s, ev, &o);
  for (int r = 0; r < NR; r++) ev->F[s->row[r]] += o.R[r].v;
}

static void sm_jacobian(el_inst *e, const ckt_eval *ev) {
  syncm *s = (syncm *)e;
  sm_state_d o;
  sm_eval_d(s, ev, &o);
  for (int r = 0; r < NR; r++)
    for (int j = 0; j < NL; j++) {
      ev->G[s->slot[r][j]] += o.R[r].d[j];
      ev->C[s->slot[r][j]] += o.R[r].p[j];
    }
}

/* the reference step is a discontinuity: the step must end there */
static double sm_next_break(el_inst *e, double t) {
  const syncm *s = (const syncm *)e;
  return s->p.exc != 0 && !isnan(s->p.tvref) && s->p.tvref > t ? s->p.tvref : INFINITY;
}

static const char *const sm_signals[] = {
    "te", "wr", "delta", "theta", "ia", "ib", "ic", "iqs", "ids", "i0s", "vqs", "vds", "v0s", "vt",
    "psiqs", "psids", "psi0s", "psikq1", "psikq2", "psikd", "psifd", "ifd", "ikq1", "ikq2", "ikd",
    "vfd", "p", "q", "pm", NULL};
static const el_signal_unit sm_signal_units[] = {
    {"torque", "N·m"}, /* te */
    {"speed", "rad/s"}, /* wr */
    {"load angle", "rad"}, /* delta */
    {"rotor angle", "rad"}, /* theta */
    {"phase current", "A"}, /* ia */
    {"phase current", "A"}, /* ib */
    {"phase current", "A"}, /* ic */
    {"q-axis current", "A"}, /* iqs */
    {"d-axis current", "A"}, /* ids */
    {"zero-sequence current", "A"}, /* i0s */
    {"q-axis voltage", "V"}, /* vqs */
    {"d-axis voltage", "V"}, /* vds */
    {"zero-sequence voltage", "V"}, /* v0s */
    {"terminal voltage", "V"}, /* vt */
    {"q-axis flux linkage", "V·s"}, /* psiqs */
    {"d-axis flux linkage", "V·s"}, /* psids */
    {"zero-sequence flux linkage", "V·s"}, /* psi0s */
    {"kq1 flux linkage", "V·s"}, /* psikq1 */
    {"kq2 flux linkage", "V·s"}, /* psikq2 */
    {"kd flux linkage", "V·s"}, /* psikd */
    {"field flux linkage", "V·s"}, /* psifd */
    {"field current", "A"}, /* ifd */
    {"kq1 current", "A"}, /* ikq1 */
    {"kq2 current", "A"}, /* ikq2 */
    {"kd current", "A"}, /* ikd */
    {"field voltage", "V"}, /* vfd */
    {"active power", "W"}, /* p */
    {"reactive power", "var"}, /* q */
    {"mechanical power", "W"}, /* pm */
};


static void sm_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  syncm *s = (syncm *)e;
  sm_state_v o;
  sm_eval_v(s, ev, &o);
  double v[] = {o.te,
                o.wr,
                o.delta,
                o.theta,
                o.ia[0],
                o.ia[1],
                o.ia[2],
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

/* The stator terminals start a phasor network (src/analysis/phasor.c). */
static int sm_phasor_ports(const el_inst *e, double w0, int *nodes) {
  (void)w0;
  const syncm *s = (const syncm *)e;
  memcpy(nodes, s->node, 4 * sizeof *nodes);
  return 4;
}

const el_ops el_syncmachine = {
    .phasor_ports = sm_phasor_ports,
    .kind = "synchronous machine",
    .letter = 'n',
    .model_type = "syncmachine",
    .n_nodes = -1,
    .size = sizeof(syncm),
    .syntax = "Nname a b c n shaft [fld] model [key=value ...]",
    .notes =
        "    fld (optional 6th node): v(fld) to ground is the field voltage v'fd referred to\n"
        "    the stator, in volts; the machine draws no current from it.  Without it the field\n"
        "    voltage is vfd (default: the steady value of the init=1 operating point) or, with\n"
        "    exc=1, the built-in regulator's output (a field node and exc=1 are refused).\n"
        "    Angles: theta (signal) is the q axis's angle from phase a's axis (Krause 2nd ed.\n"
        "    sec. 5.5, q axis at theta_r); delta (signal) = theta - w0 t, w0 = 2 pi f0: the\n"
        "    q axis's lead on the frame turning at the synchronous speed whose angle is 0 at\n"
        "    t = 0.  It includes phi0 (phase a's voltage is sqrt(2/3) vt0 cos(w0 t + phi0) at\n"
        "    the operating point): the load angle measured from the terminal voltage, Krause's\n"
        "    delta, is delta - phi0 (checked: phi0 = 30 deg adds 0.5236 rad to delta).\n"
        "    init=1 with uic: the machine starts at its operating point; inductors in series\n"
        "    with a stator terminal (through R and L only) that have no IC= start at the\n"
        "    machine's phase current (a warning names each); the rest of the network needs\n"
        "    IC= values matching the operating point.",
    .params = sm_params,
    .nonlinear = 1,
    .parse = sm_parse,
    .setup = sm_setup,
    .stamp = sm_stamp,
    .residual = sm_residual,
    .jacobian = sm_jacobian,
    .next_break = sm_next_break,
    .signals = sm_signals,
    .signal_units = sm_signal_units,
    .signal_values = sm_signal_values,
};
