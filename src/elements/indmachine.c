/* indmachine.c — N device, .model TYPE indmachine: an m-phase squirrel-cage
 * induction machine (m = 3, 5, ..., 15), sinusoidally distributed windings,
 * rotor referred to the stator (Krause, Wasynczuk & Sudhoff, "Analysis of
 * Electric Machinery and Drive Systems", 2nd ed., ch. 6, generalised to m
 * phases as in Modelica MSL Machines.BasicMachines.AsynchronousInductionMachines).
 *
 *   Nname a1 b1 a2 b2 ... am bm shaft model [key=value ...]
 *
 * Phase k (1-based) is a floating winding from a_k to b_k, its current
 * positive INTO a_k (motor convention), its magnetic axis at the electrical
 * angle alpha_k = (k-1) 2 pi / m.  A Y connection joins the b_k on one
 * neutral node (floating or grounded).  shaft: mechanical node (voltage =
 * MECHANICAL speed wm in rad/s, current = torque in N m); the machine pushes
 * its electromagnetic torque Te into the shaft node (F[shaft] -= Te, Te > 0
 * motoring), so inertia is a capacitor J to ground and a load torque a
 * current source out of the shaft node.  wr = (poles/2) wm.
 *
 * Model.  Mutual inductance between stator phases j, k is Lms cos(alpha_j -
 * alpha_k) with Lm = (m/2) Lms the per-phase equivalent circuit's
 * magnetizing inductance.  With the amplitude-invariant stationary-frame
 * transform
 *     fq = (2/m) sum_k f_k cos alpha_k,   fd = -(2/m) sum_k f_k sin alpha_k
 * (for m = 3 Krause's stationary frame, theta = 0), the magnetizing flux
 * linking phase k is Lm [(iqs + iqr) cos alpha_k - (ids + idr) sin alpha_k]
 * and only this fundamental (qd) plane couples to the rotor; the other
 * planes (the xy harmonic planes of m >= 5 and the zero sequence) see rs and
 * Lls only.  Equations (p = d/dt):
 *     v_k = rs i_k + Lls p i_k + Lm p[(iqs+iqr) cos alpha_k - (ids+idr) sin alpha_k]
 *     0   = rr iqr - wr psidr + p psiqr,   psiqr = Llr iqr + Lm (iqs + iqr)
 *     0   = rr idr + wr psiqr + p psidr,   psidr = Llr idr + Lm (ids + idr)
 *     Te  = (m/2)(poles/2)(psids iqs - psiqs ids) = (m/2)(poles/2) Lm (iqs idr - ids iqr)
 * (the (m/2) is the amplitude-invariant power factor: p_in = (m/2)(vq iq +
 * vd id) + the other planes; tests/test_indmachine.c checks it by power
 * balance).
 With the rotor fluxes as unknowns (iqr = (psiqr - Lm iqs)/Lr) the rows are
 *     v_k = rs i_k + Lls i_k' + [Lmr (iqs', ids') + kr (psiqr', psidr')] . (cos a_k, -sin a_k)
 *     0   = (rr/Lr)(psiqr - Lm iqs) - wr psidr + psiqr'
 *     0   = (rr/Lr)(psidr - Lm ids) + wr psiqr + psidr'
 *     Te  = (m/2)(poles/2) kr (psidr iqs - psiqr ids),   kr = Lm/Lr.
 *
 * Unknowns (all differential): the m phase currents (branches "<name>#i1"
 * .. "#im", so the network sees the machine as m coupled inductors), the
 * stationary-frame rotor flux linkages "#psiqr" "#psidr" (fluxes, not rotor
 * currents: those fall to ~mA at no load where a relative tolerance on them
 * is meaningless), and "#uqs" "#uds", copies of iqs, ids that carry the
 * derivatives the phase rows need:
 *     Lmr (u' - iqs') + gl (u - iqs) = 0,   Lmr = Lm Llr/Lr,  gl = 2 pi f Lmr,
 * so that u = iqs exactly (the gl term also pins u at a DC operating point).
 * Without them every phase row holds every phase current's derivative (a
 * dense m x m block: Lls I + (2 Lmr/m) cos(alpha_j - alpha_k)); with them a
 * phase row has 5 derivative entries and the KLU refactorization of the
 * 15-phase deck costs half (validation/indmachine/README.md).
 * Everything is linear with CONSTANT coefficients except the two speed
 * voltages wr psidr, wr psiqr and Te: no trigonometry at run time (the rotor
 * is in the stationary frame, so no angle is carried), no allocation.
 *
 * Signals (.save @name[sig]); stationary frame, amplitude-invariant (a
 * balanced set of peak I has iqs = I cos(w t + ...), |(iqs, ids)| = I):
 *   te      electromagnetic torque, N m (> 0 motoring; pushed into the shaft)
 *   wr      electrical rotor speed (poles/2) wm, rad/s;  wrm  mechanical wm
 *   slip    (2 pi f - wr) / (2 pi f), with the model's f as the supply
 *           frequency (meaningful only when the supply is at f)
 *   iqs ids         stator qd currents, A
 *   iqr idr         rotor qd currents (referred, into the rotor), A
 *   psiqs psids     stator qd flux linkages, Wb
 *   psiqr psidr     rotor qd flux linkages (the rotor unknowns), Wb
 *   psir            |psi_r| = hypot(psiqr, psidr), Wb (what IFOC regulates)
 *   pe      electrical input sum_k (v(a_k) - v(b_k)) i_k, W
 *   pm      mechanical output te * wm, W
 *   pcu     copper loss rs sum_k i_k^2 + (m/2) rr (iqr^2 + idr^2), W
 *   psiqs1 psids1 .. psiqs3 psids3, iqs1 ids1 .. iqs3 ids3: per rail j, the
 *           qd of the phase subset k = j, j+3, ..., j+m-3 (rail j of the
 *           paper's drive; for m = 15 a symmetric 5-phase set at (j-1)*24 +
 *           (i-1)*72 degrees) with the transform scaled by 2/(m/3): iqsj =
 *           (2/(m/3)) sum_{k in rail j} i_k cos alpha_k, psiqsj = Lls iqsj +
 *           Lm (iqs + iqr) (each rail is itself symmetric, so the whole
 *           magnetizing flux projects onto it); the mean of the three rails'
 *           qd is the machine's.  Defined for m = 9 and 15, else 0.
 *
 * init=1 (with .tran ... uic): the stator currents and rotor fluxes start at
 * the balanced sinusoidal steady state of supply vinit (rms per phase, at
 * f, phase 1 at phinit) and slip sinit (el_indmachine_ic, called by
 * run.c); the deck must start the shaft at the matching speed.
 *
 * Known limit: a FLOATING Y neutral with a non-zero initial state (init=1,
 * or without uic a DC operating point) makes sol_ic's convergence test fail
 * (the neutral's KCL, sum_k (i_k + tau i_k') = 0, turns roundoff into
 * y' ~ eps |i| / tau); ground it through a large resistor (1 MEG).  A start
 * from zero currents with a floating neutral is fine. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "el.h"
#include "indmachine.h"
#include "indmachine_impl.h"

#define P_(f, u, d, h) {#f, offsetof(imp, f), u, d, h}
static const el_param im_params[] = {
    P_(phases, "", 3, "number of phases m: odd, 3 <= m <= 15 (fixes the node count 2m+1)"),
    P_(poles, "", NAN, "number of poles (required, even)"),
    P_(f, "Hz", 60, "frequency of the reactances x* and the supply frequency of the slip signal"),
    P_(rs, "ohm", NAN, "stator resistance per phase (required)"),
    P_(rr, "ohm", NAN, "rotor resistance per phase, referred to the stator (required)"),
    P_(xls, "ohm", NAN, "stator leakage reactance at f (or lls)"),
    P_(xm, "ohm", NAN, "magnetizing reactance at f, per-phase equivalent circuit (or lm)"),
    P_(xlr, "ohm", NAN, "rotor leakage reactance at f, referred (or llr)"),
    P_(lls, "H", NAN, "stator leakage inductance (or xls)"),
    P_(lm, "H", NAN, "magnetizing inductance of the per-phase equivalent circuit (or xm)"),
    P_(llr, "H", NAN, "rotor leakage inductance, referred (or xlr)"),
    P_(init, "", 0, "1: with .tran ... uic, start at the sinusoidal steady state of vinit, sinit"),
    P_(vinit, "V", NAN,
       "init: rms phase voltage of the balanced supply at f (v_k = sqrt2 vinit cos(2 pi f t + "
       "phinit - alpha_k))"),
    P_(sinit, "", NAN, "init: slip (the deck starts the shaft at (1 - sinit) 4 pi f/poles)"),
    P_(phinit, "deg", 0, "init: phase of phase 1's voltage at t = 0"),
    P_(frame, "", NAN,
       "0 stationary | 1 rotor: the frame the fundamental plane is integrated in (rotor: its "
       "states move at slip frequency, for long steps); default: rotor when the deck runs "
       "averaged cells (.options fidelity=average / --fidelity average), else stationary"),
    {NULL, 0, NULL, 0, NULL}};

static const char *const frame_words[] = {"stationary", "rotor", NULL};
static const el_words im_words[] = {{"frame", frame_words}, {NULL, NULL}};


/* The phase count, read before the nodes (it fixes how many there are):
 * the card's phases= if given, else the model's, else 3. */
static int read_phases(el_build *b, const nl_model *m, double *ph) {
  const nl_card *c = b->card;
  *ph = 3;
  if (m)
    for (int i = 0; i < m->nparam; i++)
      if (!strcmp(m->param[i].key, "phases")) *ph = m->param[i].num;
  for (int i = 0; i + 2 < c->ntok; i++)
    if (c->tok[i].kind == NL_WORD && c->tok[i + 1].kind == NL_EQUALS &&
        !strcmp(c->tok[i].text, "phases") && c->tok[i + 2].kind == NL_NUMBER)
      *ph = c->tok[i + 2].num;
  if (!(*ph >= 3 && *ph <= IM_MMAX && fmod(*ph, 2) == 1))
    return diag_error(b->d, el_param_loc(b, m, "phases"),
                      "%s: phases must be an odd number from 3 to %d (got %g)", c->name, IM_MMAX,
                      *ph);
  return 0;
}

static int im_parse(el_inst *e, el_build *b) {
  indm *s = (indm *)e;
  const nl_card *c = b->card;
  int words = 0;
  while (words < c->ntok && c->tok[words].kind == NL_WORD &&
         !(words + 1 < c->ntok && c->tok[words + 1].kind == NL_EQUALS))
    words++;
  const nl_model *m0 = words > 0 ? nl_find_model(b->deck, c->tok[words - 1].text) : NULL;
  double ph;
  if (read_phases(b, m0, &ph)) return -1;
  int m = (int)ph, nn = 2 * m + 1;
  if (words - 1 != nn)
    return el_err(b, -1,
                  "phases=%d needs %d nodes (a1 b1 ... a%d b%d shaft) before the model name, "
                  "found %d",
                  m, nn, m, m, words > 0 ? words - 1 : 0);
  char names[64];
  snprintf(names, sizeof names, "a1 b1 ... a%d b%d shaft", m, m);
  const nl_model *mod;
  if (el_read_device_head(b, s->node, nn, names, &mod)) return -1;
  imp *p = &s->p;
  if (el_model_params_w(b, mod, p, im_params, im_words)) return -1;
  if (el_read_params_w(b, p, im_params, im_words)) return -1;
  if (!isnan(p->frame) && p->frame != 0 && p->frame != 1)
    return diag_error(b->d, el_param_loc(b, mod, "frame"),
                      "%s (model %s): frame must be stationary (0) or rotor (1), got %g", c->name,
                      mod->name, p->frame);
  /* Default: the rotor frame for an averaged deck, where nothing else keeps
   * the steps short (the averaged ship: 22k steps for 110 s against 555k
   * stationary, and more accurate: the stationary machine's and the
   * controller's supply-frequency phase errors do not cancel); the
   * stationary frame with switching cells, whose steps the PWM sets anyway
   * and where it is cheaper per step (drive15, 1 s switching: 5.1 s
   * against 9.5 s). */
  s->rotor = isnan(p->frame) ? b->fidelity == EL_FIDELITY_AVERAGE : p->frame == 1;
  for (int t = 0; t < 2 * m; t++) s->R.alone[t] = !el_node_on_other_card(b, c->tok[t].text);
  s->m = m;
  s->gw = s->node[2 * m];
  if (s->gw == 0)
    return el_err(b, 2 * m, "the shaft node must not be ground (its voltage is the speed)");
  if (!el_node_on_other_card(b, c->tok[2 * m].text))
    return el_err(b, 2 * m,
                  "shaft node is not connected to anything else (inertia is a capacitor to ground, "
                  "a speed source a V source on it)");
  for (int k = 0; k < m; k++)
    if (s->node[2 * k] == s->node[2 * k + 1])
      return el_err(b, 2 * k, "both terminals of phase %d on the same node (a shorted winding)",
                    k + 1);
  if (isnan(p->poles))
    return diag_error(b->d, &c->loc, "%s (model %s): missing required parameter poles", c->name,
                      mod->name);
  if (!(p->poles >= 2) || fmod(p->poles, 2) != 0)
    return diag_error(b->d, el_param_loc(b, mod, "poles"),
                      "%s (model %s): poles must be even and >= 2", c->name, mod->name);
  if (!(p->f > 0) || !isfinite(p->f))
    return diag_error(b->d, el_param_loc(b, mod, "f"), "%s (model %s): f must be positive", c->name,
                      mod->name);
  if (el_need_param(b, mod, "rs", p->rs, 1) || el_need_param(b, mod, "rr", p->rr, 1)) return -1;
  double wf = 2 * M_PI * p->f;
  if (el_inductance(b, mod, "xls", p->xls, "lls", p->lls, wf, 1, &s->Lls) ||
      el_inductance(b, mod, "xm", p->xm, "lm", p->lm, wf, 1, &s->Lm) ||
      el_inductance(b, mod, "xlr", p->xlr, "llr", p->llr, wf, 1, &s->Llr))
    return -1;
  s->Lr = s->Llr + s->Lm;
  s->hp = p->poles / 2;
  s->kr = s->Lm / s->Lr;
  s->Lmr = s->Lm * s->Llr / s->Lr;
  s->ar = s->p.rr / s->Lr;
  s->gl = s->Lmr * wf;
  s->K = 0.5 * m * s->hp * s->kr;
  s->ws = wf;
  for (int k = 0; k < m; k++) {
    double a = 2 * M_PI * k / m;
    s->c1[k] = cos(a);
    s->s1[k] = sin(a);
    s->ca[k] = 2.0 / m * s->c1[k];
    s->sa[k] = 2.0 / m * s->s1[k];
  }
  s->nrail = (m == 9 || m == 15) ? m / 3 : 0;
  if (p->init != 0 && (isnan(p->vinit) || isnan(p->sinit) || !isfinite(p->vinit) ||
                       !isfinite(p->sinit) || p->sinit == 0))
    return diag_error(b->d, el_param_loc(b, mod, "init"),
                      "%s (model %s): init=1 needs vinit (rms phase volts) and a non-zero sinit",
                      c->name, mod->name);
  return 0;
}

/* init=1: the balanced sinusoidal steady state at slip sinit, from the
 * per-phase equivalent circuit (peak phasors at w = 2 pi f):
 *   Is = V / (Zs + Zm || Zr),  Ir = -Is Zm / (Zm + Zr),  Psir = Lr Ir + Lm Is,
 *   Zs = rs + j w Lls,  Zm = j w Lm,  Zr = rr/s + j w Llr;
 * at t = 0, i_k = Re(Is e^{-j alpha_k}) and (psiqr, psidr) = (Re, -Im) Psir
 * (the stationary-frame qd of a positive sequence is the phasor itself).
 * Called by the analysis (run.c) for .tran ... uic; returns the number of
 * unknowns written (0 without init). */
int el_indmachine_ic(const el_inst *e, int *unknown, double *value) {
  const indm *s = (const indm *)e;
  const imp *p = &s->p;
  if (p->init == 0) return 0;
  double w = s->ws, sl = p->sinit, ph = p->phinit * M_PI / 180;
  double vr = sqrt(2.0) * p->vinit * cos(ph), vi = sqrt(2.0) * p->vinit * sin(ph);
  /* complex arithmetic by hand (no <complex.h> in the element code) */
  double zrr = p->rr / sl, zri = w * s->Llr, zmi = w * s->Lm;
  /* Zm || Zr = Zm Zr / (Zm + Zr) */
  double nr = -zmi * zri, ni = zmi * zrr; /* Zm Zr */
  double dr = zrr, di = zri + zmi;        /* Zm + Zr */
  double dd = dr * dr + di * di;
  double pr = (nr * dr + ni * di) / dd, pi_ = (ni * dr - nr * di) / dd;
  double zr_ = p->rs + pr, zi_ = w * s->Lls + pi_, zz = zr_ * zr_ + zi_ * zi_;
  double isr = (vr * zr_ + vi * zi_) / zz, isi = (vi * zr_ - vr * zi_) / zz;
  /* Ir = -Is Zm / (Zm + Zr) */
  double qr = (0 * dr + zmi * di) / dd, qi = (zmi * dr - 0 * di) / dd; /* Zm/(Zm+Zr) */
  double irr = -(isr * qr - isi * qi), iri = -(isr * qi + isi * qr);
  double prr = s->Lr * irr + s->Lm * isr, pri = s->Lr * iri + s->Lm * isi;
  for (int k = 0; k < s->m; k++) {
    unknown[k] = s->br[k];
    value[k] = isr * s->c1[k] + isi * s->s1[k]; /* Re(Is e^{-j alpha}) */
  }
  if (s->rotor) return im_rotor_ic(s, value, isr, -isi, prr, -pri, unknown, value);
  unknown[s->m] = s->gq;
  value[s->m] = prr;
  unknown[s->m + 1] = s->gd;
  value[s->m + 1] = -pri;
  unknown[s->m + 2] = s->gu; /* u = iqs, v = ids at the start */
  value[s->m + 2] = isr;
  unknown[s->m + 3] = s->gv;
  value[s->m + 3] = -isi;
  return s->m + 4;
}

static int add_unk(ckt *k, const char *el, const char *what) {
  char buf[512];
  snprintf(buf, sizeof buf, "%s#%s", el, what);
  /* rotor fluxes are "voltage"-like for the tolerances (vntol, 1e-6 Wb):
   * unlike the rotor currents they do not shrink to ~0 at no load */
  int flux = what[0] == 'p';
  return ckt_add_unknown(k, buf, flux ? CKT_STATE : CKT_BRANCH, 1, flux ? "voltage" : "current");
}

static int im_setup(el_inst *e, ckt *k) {
  indm *s = (indm *)e;
  if (s->rotor) return im_rotor_setup(s, k, e->name);
  char nm[16];
  for (int j = 0; j < s->m; j++) {
    snprintf(nm, sizeof nm, "i%d", j + 1);
    if ((s->br[j] = add_unk(k, e->name, nm)) < 0) return -1;
  }
  if ((s->gq = add_unk(k, e->name, "psiqr")) < 0 || (s->gd = add_unk(k, e->name, "psidr")) < 0 ||
      (s->gu = add_unk(k, e->name, "uqs")) < 0 || (s->gv = add_unk(k, e->name, "uds")) < 0)
    return -1;
  return 0;
}

static int im_stamp(el_inst *e, ckt *k) {
  indm *s = (indm *)e;
  if (s->rotor) {
    im_rotor_stamp(s, k);
    return 0;
  }
  for (int r = 0; r < s->m; r++) {
    int a = s->node[2 * r], b = s->node[2 * r + 1], br = s->br[r];
    ckt_entry(k, a, br, &s->s_ak[r]);
    ckt_entry(k, b, br, &s->s_bk[r]);
    ckt_entry(k, br, a, &s->s_ka[r]);
    ckt_entry(k, br, b, &s->s_kb[r]);
    ckt_entry(k, br, br, &s->s_kk[r]);
    ckt_entry(k, br, s->gu, &s->s_ku[r]);
    ckt_entry(k, br, s->gv, &s->s_kv[r]);
    ckt_entry(k, s->gu, br, &s->s_uj[r]);
    ckt_entry(k, s->gv, br, &s->s_vj[r]);
    ckt_entry(k, br, s->gq, &s->s_kq[r]);
    ckt_entry(k, br, s->gd, &s->s_kd[r]);
    ckt_entry(k, s->gq, br, &s->s_qj[r]);
    ckt_entry(k, s->gd, br, &s->s_dj[r]);
    ckt_entry(k, s->gw, br, &s->s_wj[r]);
  }
  ckt_entry(k, s->gq, s->gq, &s->s_qq);
  ckt_entry(k, s->gq, s->gd, &s->s_qd);
  ckt_entry(k, s->gq, s->gw, &s->s_qw);
  ckt_entry(k, s->gd, s->gq, &s->s_dq);
  ckt_entry(k, s->gd, s->gd, &s->s_dd);
  ckt_entry(k, s->gd, s->gw, &s->s_dw);
  ckt_entry(k, s->gw, s->gq, &s->s_wq);
  ckt_entry(k, s->gw, s->gd, &s->s_wd);
  ckt_entry(k, s->gu, s->gu, &s->s_uu);
  ckt_entry(k, s->gv, s->gv, &s->s_vv);
  return 0;
}

/* Stationary-frame qd of the phase currents (and of their derivatives). */
static void qd(const indm *s, const double *x, double *q, double *d) {
  double a = 0, b = 0;
  for (int j = 0; j < s->m; j++) {
    double v = x[s->br[j]];
    a += s->ca[j] * v;
    b -= s->sa[j] * v;
  }
  *q = a;
  *d = b;
}

static void im_residual(el_inst *e, const ckt_eval *ev) {
  indm *s = (indm *)e;
  if (s->rotor) {
    im_rotor_residual(s, ev);
    return;
  }
  const double *y = ev->y, *yp = ev->yp;
  double *F = ev->F;
  double iqs, ids, piqs, pids;
  qd(s, y, &iqs, &ids);
  qd(s, yp, &piqs, &pids);
  double psq = y[s->gq], psd = y[s->gd];
  /* p of the magnetizing flux Lm (is + ir) = Lmr is + kr psir, with u' for
   * iqs' (the rows of u, v below make u' = iqs', v' = ids') */
  double pmq = s->Lmr * yp[s->gu] + s->kr * yp[s->gq], pmd = s->Lmr * yp[s->gv] + s->kr * yp[s->gd];
  double tau = ev->tau_reg, rs = s->p.rs, Lls = s->Lls;
  for (int k = 0; k < s->m; k++) {
    int a = s->node[2 * k], b = s->node[2 * k + 1], br = s->br[k];
    double i = y[br], ip = yp[br];
    /* terminal current with the inductors' tau_reg conductance (inductor.c):
     * keeps a floating Y neutral (a cut-set of branch currents) index 1 */
    double it = i + tau * ip;
    F[a] += it;
    F[b] -= it;
    F[br] += y[a] - y[b] - rs * i - Lls * ip - (pmq * s->c1[k] - pmd * s->s1[k]);
  }
  double wr = s->hp * y[s->gw];
  F[s->gq] += s->ar * (psq - s->Lm * iqs) - wr * psd + yp[s->gq];
  F[s->gd] += s->ar * (psd - s->Lm * ids) + wr * psq + yp[s->gd];
  F[s->gw] -= s->K * (psd * iqs - psq * ids);
  F[s->gu] += s->Lmr * (yp[s->gu] - piqs) + s->gl * (y[s->gu] - iqs);
  F[s->gv] += s->Lmr * (yp[s->gv] - pids) + s->gl * (y[s->gv] - ids);
}

static void im_jacobian(el_inst *e, const ckt_eval *ev) {
  indm *s = (indm *)e;
  if (s->rotor) {
    im_rotor_jacobian(s, ev);
    return;
  }
  const double *y = ev->y;
  double *G = ev->G, *C = ev->C;
  double iqs, ids;
  qd(s, y, &iqs, &ids);
  double psq = y[s->gq], psd = y[s->gd];
  double wr = s->hp * y[s->gw], tau = ev->tau_reg, rs = s->p.rs, K = s->K;
  double arL = s->ar * s->Lm;
  for (int k = 0; k < s->m; k++) {
    G[s->s_ak[k]] += 1.0;
    G[s->s_bk[k]] -= 1.0;
    C[s->s_ak[k]] += tau;
    C[s->s_bk[k]] -= tau;
    G[s->s_ka[k]] += 1.0;
    G[s->s_kb[k]] -= 1.0;
    G[s->s_kk[k]] -= rs;
    C[s->s_kk[k]] -= s->Lls;
    C[s->s_ku[k]] -= s->Lmr * s->c1[k];
    C[s->s_kv[k]] += s->Lmr * s->s1[k];
    C[s->s_uj[k]] -= s->Lmr * s->ca[k];
    C[s->s_vj[k]] += s->Lmr * s->sa[k];
    G[s->s_uj[k]] -= s->gl * s->ca[k];
    G[s->s_vj[k]] += s->gl * s->sa[k];
    C[s->s_kq[k]] -= s->kr * s->c1[k];
    C[s->s_kd[k]] += s->kr * s->s1[k];
    /* rotor rows: d iqs/d i_k = ca[k], d ids/d i_k = -sa[k] */
    G[s->s_qj[k]] -= arL * s->ca[k];
    G[s->s_dj[k]] += arL * s->sa[k];
    G[s->s_wj[k]] -= K * (s->ca[k] * psd + s->sa[k] * psq);
  }
  G[s->s_qq] += s->ar;
  C[s->s_qq] += 1.0;
  G[s->s_qd] -= wr;
  G[s->s_qw] -= s->hp * psd;
  G[s->s_dd] += s->ar;
  C[s->s_dd] += 1.0;
  G[s->s_dq] += wr;
  G[s->s_dw] += s->hp * psq;
  G[s->s_wq] += K * ids;
  G[s->s_wd] -= K * iqs;
  C[s->s_uu] += s->Lmr;
  C[s->s_vv] += s->Lmr;
  G[s->s_uu] += s->gl;
  G[s->s_vv] += s->gl;
}

static int im_predict(el_inst *e, double t, double *y) {
  (void)t;
  const indm *s = (const indm *)e;
  if (!s->rotor) return 0; /* the phase currents are differential states */
  im_rotor_predict(s, y);
  return 1;
}

int el_indmachine_rotor(const el_inst *e) {
  if (!e || e->ops != &el_indmachine) return -1;
  return ((const indm *)e)->rotor;
}

int el_indmachine_data(const el_inst *e, el_im_data *out) {
  if (!e || e->ops != &el_indmachine) return -1;
  const indm *s = (const indm *)e;
  out->m = s->m;
  out->poles = s->p.poles;
  out->rs = s->p.rs;
  out->rr = s->p.rr;
  out->lls = s->Lls;
  out->llr = s->Llr;
  out->lm = s->Lm;
  out->f = s->p.f;
  return 0;
}

static int im_branch_n(const el_inst *e, int i) {
  const indm *s = (const indm *)e;
  return i >= 0 && i < s->m ? s->br[i] : 0;
}

static const char *const im_signals[] = {
    "te",     "wr",     "wrm",  "slip", "iqs",  "ids",  "iqr",    "idr",    "psiqs",  "psids",
    "psiqr",  "psidr",  "psir", "pe",   "pm",   "pcu",  "psiqs1", "psids1", "psiqs2", "psids2",
    "psiqs3", "psids3", "iqs1", "ids1", "iqs2", "ids2", "iqs3",   "ids3",   NULL};
static const el_signal_unit im_signal_units[] = {
    {"torque", "N·m"}, /* te */
    {"speed (electrical)", "rad/s"}, /* wr */
    {"shaft speed", "rad/s"}, /* wrm */
    {"slip", ""}, /* slip */
    {"q-axis stator current", "A"}, /* iqs */
    {"d-axis stator current", "A"}, /* ids */
    {"q-axis rotor current", "A"}, /* iqr */
    {"d-axis rotor current", "A"}, /* idr */
    {"q-axis stator flux", "V·s"}, /* psiqs */
    {"d-axis stator flux", "V·s"}, /* psids */
    {"q-axis rotor flux", "V·s"}, /* psiqr */
    {"d-axis rotor flux", "V·s"}, /* psidr */
    {"rotor flux magnitude", "V·s"}, /* psir */
    {"electrical power", "W"}, /* pe */
    {"mechanical power", "W"}, /* pm */
    {"copper loss", "W"}, /* pcu */
    {"harmonic-plane stator flux", "V·s"}, /* psiqs1 */
    {"harmonic-plane stator flux", "V·s"}, /* psids1 */
    {"harmonic-plane stator flux", "V·s"}, /* psiqs2 */
    {"harmonic-plane stator flux", "V·s"}, /* psids2 */
    {"harmonic-plane stator flux", "V·s"}, /* psiqs3 */
    {"harmonic-plane stator flux", "V·s"}, /* psids3 */
    {"harmonic-plane stator current", "A"}, /* iqs1 */
    {"harmonic-plane stator current", "A"}, /* ids1 */
    {"harmonic-plane stator current", "A"}, /* iqs2 */
    {"harmonic-plane stator current", "A"}, /* ids2 */
    {"harmonic-plane stator current", "A"}, /* iqs3 */
    {"harmonic-plane stator current", "A"}, /* ids3 */
};


static void im_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  indm *s = (indm *)e;
  const double *y = ev->y;
  double iqs, ids, psiqr, psidr, Lm = s->Lm;
  if (s->rotor) im_rotor_stationary(s, y, &iqs, &ids, &psiqr, &psidr);
  else {
    qd(s, y, &iqs, &ids);
    psiqr = y[s->gq];
    psidr = y[s->gd];
  }
  double iqr = (psiqr - Lm * iqs) / s->Lr, idr = (psidr - Lm * ids) / s->Lr;
  double wm = y[s->gw], wr = s->hp * wm;
  double psiqs = s->Lls * iqs + Lm * (iqs + iqr), psids = s->Lls * ids + Lm * (ids + idr);
  double te = s->K * (psidr * iqs - psiqr * ids);
  double pe = 0, i2 = 0;
  for (int k = 0; k < s->m; k++) {
    double i = y[s->br[k]];
    pe += (y[s->node[2 * k]] - y[s->node[2 * k + 1]]) * i;
    i2 += i * i;
  }
  double rail[12] = {0};
  if (s->nrail) {
    double g = 2.0 / s->nrail;
    for (int j = 0; j < 3; j++) {
      double q = 0, d = 0;
      for (int k = j; k < s->m; k += 3) {
        double i = y[s->br[k]];
        q += g * s->c1[k] * i;
        d -= g * s->s1[k] * i;
      }
      /* each rail is a symmetric set: the magnetizing flux projects whole */
      rail[2 * j] = s->Lls * q + Lm * (iqs + iqr);
      rail[2 * j + 1] = s->Lls * d + Lm * (ids + idr);
      rail[6 + 2 * j] = q;
      rail[6 + 2 * j + 1] = d;
    }
  }
  double v[] = {te,
                wr,
                wm,
                (s->ws - wr) / s->ws,
                iqs,
                ids,
                iqr,
                idr,
                psiqs,
                psids,
                psiqr,
                psidr,
                hypot(psiqr, psidr),
                pe,
                te * wm,
                s->p.rs * i2 + 0.5 * s->m * s->p.rr * (iqr * iqr + idr * idr)};
  memcpy(out, v, sizeof v);
  memcpy(out + sizeof v / sizeof v[0], rail, sizeof rail);
}

/* el_ops.steady_frame: in the rotor frame (w = theta' = wr) a steady
 * machine's fundamental-plane states turn at the slip rate Omega (the psi
 * rows: psi' = (w - w1) J psi for the frame w1 where they stand still), so
 * the frame that makes them constant turns at w - Omega, Omega =
 * (psiq psid' - psid psiq') / |psi|^2; there every frame state's
 * derivative is 0. */
static int im_steady_frame(const el_inst *e, const double *y, double *yp) {
  const indm *s = (const indm *)e;
  if (!s->rotor) return 0;
  double q = y[s->gq], d = y[s->gd], n2 = q * q + d * d;
  if (!(n2 > 0)) return 0;
  double om = (q * yp[s->gd] - d * yp[s->gq]) / n2;
  yp[s->R.gth] -= om;
  yp[s->gq] = yp[s->gd] = yp[s->R.gI[0]] = yp[s->R.gI[1]] = 0;
  return 1;
}

const el_ops el_indmachine = {
    .kind = "induction machine",
    .letter = 'n',
    .model_type = "indmachine",
    .n_nodes = -1,
    .size = sizeof(indm),
    .syntax = "Nname a1 b1 a2 b2 ... am bm shaft model [key=value ...]",
    .params = im_params,
    .nonlinear = 1,
    .parse = im_parse,
    .setup = im_setup,
    .stamp = im_stamp,
    .residual = im_residual,
    .jacobian = im_jacobian,
    .branch_n = im_branch_n,
    .signals = im_signals,
    .signal_units = im_signal_units,
    .signal_values = im_signal_values,
    .predict = im_predict,
    .steady_frame = im_steady_frame,
};
