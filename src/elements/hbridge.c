/* hbridge.c — Nname p n a b ctl model [k=v ...], .model model HBRIDGE (...):
 * an H-bridge cell (four switches with antiparallel diodes, no dead time)
 * with its own sine-triangle PWM modulator (pwm.c), duty d = v(ctl).
 *
 * Switching model.  Each leg x (a, b) is a single-pole double-throw switch:
 * with q_x = 1 the output x is tied to p through the upper switch or its
 * diode, with q_x = 0 to n through the lower pair; which of the two devices
 * conducts follows the sign of the leg current.  So one unknown per leg, the
 * current i_x out of terminal x into the load, and one row:
 *     v(x) - v(n) - q_x (v(p) - v(n)) + drop_x(i_x) = 0,
 *     KCL: F[x] -= i_x,  F[p] += q_x i_x,  F[n] += (1 - q_x) i_x.
 * This is exact for ideal devices and costs two rows, instead of four PWL
 * switches and four diodes with their own events.  Two rows, not one
 * "v_ab = s v_dc" row: the legs also fix the output's common mode, which a
 * floating load (a machine winding, the RL load of netlists/hbridge_pwm.cir)
 * leaves to the bridge.  Floating load: i_b = -i_a, and
 *     v_ab = (q_a - q_b) v_dc - 2 vt sign(i) - ron i,   i_p = (q_a - q_b) i,
 * the paper's eq. 9 (its tie at i = 0 is replaced by the blocked state).
 *
 * Modulator.  Bipolar (paper eq. 8): s = +1 when d >= carrier, q_a = (1+s)/2,
 * q_b = 1 - q_a.  Unipolar: leg a compares d, leg b compares -d, s = q_a - q_b
 * in {-1, 0, 1}.  Natural sampling: root functions d - carrier(t) (one per
 * comparator).  Regular sampling: d is sampled at every carrier vertex
 * (`regular`) or at the valleys only (`symmetric`), and the switching
 * instants, then known in advance, are breakpoints: no root finding.  The
 * carrier vertices are breakpoints too (a step must not straddle a vertex:
 * it could hide two crossings), declared quiet (el_ops.breaks_quiet): they
 * stop the step but cost no IDA restart.
 *
 * Device drop (vt > 0).  Each leg has three conduction states: P (i_x > 0,
 * drop +vt + ron/2 i), N (i_x < 0, drop -vt + ron/2 i) and B, blocked: the
 * leg's current is ~0 while the voltage its devices would have to take,
 * v_d = v(n) + q_x v_dc - v(x), is inside the band |v_d| <= vt.  B is the
 * resistance rblk = vt/ileak (the leakage at the band's edge) rather than
 * i = 0 exactly: an inductor in series would make "i = 0" a constraint on a
 * differential unknown (index 2).  Without B, a current that the circuit
 * drives toward zero with less than 2 vt (a freewheeling leg in unipolar
 * PWM, a dc link below the back-emf) would flip P <-> N forever; with it,
 * P -> B happens at i = 0 and B -> P at i = +ileak: that is the hysteresis,
 * and B is the physical answer (the devices block).
 *
 * Averaged model (fidelity average; the paper's eqs. 11-12): q_a = (1 + d)/2,
 * q_b = (1 - d)/2 with d clamped to [-1, 1] (overmodulation saturates, as
 * the switching model's pulses drop there), so v_ab = d v_dc and
 * i_dc = d i; the drop is vt tanh(i_x/i0) + ron/2 i_x per leg (the switching
 * model's carrier-period mean while the current keeps its sign through the
 * period; it smooths the sign for Newton).  No events at all.
 *
 * enable = 0: all four gates off and the cell isolated from its dc link:
 * each output terminal reaches n through roff (1 MOhm), i.e. no output
 * current.  The diodes' rectification into the link when |v_ab| > v_dc is
 * not modelled (a disabled cell is one whose breakers are open). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "el.h"
#include "pwm.h"

enum { COND_N = -1, COND_B = 0, COND_P = 1 };

static const char *const mode_words[] = {"bipolar", "unipolar", NULL};
static const char *const sampling_words[] = {"natural", "regular", "symmetric", NULL};
static const char *const fidelity_words[] = {"switching", "average", NULL};

typedef struct hb_leg {
  int x;     /* output node */
  int br;    /* current out of x */
  int q;     /* 1: tied to p, 0: tied to n */
  int cond;  /* COND_* (vt > 0) */
  int s_x_br, s_p_br, s_n_br, s_br_x, s_br_p, s_br_n, s_br_br, s_br_c, s_p_c, s_n_c;
} hb_leg;

typedef struct hbridge {
  el_inst h;
  int p, n, c;
  hb_leg leg[2];
  /* parameters (doubles for the el_param table) */
  double fc, phase, vt, ron, mode, sampling, fidelity, enable, ton, tmin, ileak, i0, roff;
  int unipolar, samp, avg, en;
  pwm_carrier car;
  double rblk;
  /* regular sampling: the half-period whose sample is held, and the sample */
  long mh;
  int have_sample;
  double dh;
  /* phasor network (averaged cell on it, see hb_phasor_ports): im partners and slots */
  double w0;
  int xi[2], bi[2], ci;  /* imaginary unknowns of x and br per leg, and of ctl */
  int s_ph[2][2][6];     /* leg, re/im row: cols x, ctl, p, n, br; KCL x col br */
  int s_dc[2][6];        /* rows p, n: cols ctl re/im, br_a re/im, br_b re/im */
} hbridge;

static const el_param hb_params[] = {
    {"fc", offsetof(hbridge, fc), "Hz", 2000, "carrier frequency"},
    {"phase", offsetof(hbridge, phase), "deg", 0,
     "carrier phase in degrees of its period: carrier(t) = tri(fc t + phase/360), 0 = a valley "
     "(-1) at t = 0"},
    {"vt", offsetof(hbridge, vt), "V", 0,
     "drop of one conducting device (paper eq. 9: v_ab = s vdc - 2 vt sign(i))"},
    {"ron", offsetof(hbridge, ron), "ohm", 1e-3,
     "on resistance of the conducting path (two devices, ron/2 each)"},
    {"mode", offsetof(hbridge, mode), "", 0,
     "0 bipolar (paper eq. 8) | 1 unipolar (legs compare d and -d)"},
    {"sampling", offsetof(hbridge, sampling), "", 0,
     "0 natural (root finding on d - carrier) | 1 regular (d sampled at every vertex) | 2 "
     "symmetric (sampled at valleys)"},
    {"fidelity", offsetof(hbridge, fidelity), "", NAN,
     "0 switching | 1 average (eqs. 11-12); default: .options fidelity= / --fidelity; the "
     "instance card's wins"},
    {"enable", offsetof(hbridge, enable), "", 1,
     "0: gates off and the cell isolated (each output to n through roff)"},
    {"tmin", offsetof(hbridge, tmin), "s", NAN,
     "regular sampling: pulses narrower than this are dropped (default max(1e-6/fc, 1e-4 "
     "tstep))"},
    {"ileak", offsetof(hbridge, ileak), "A", 1e-3,
     "blocked leg (vt > 0): leakage at the edge of the +-vt band (the resistance vt/ileak)"},
    {"i0", offsetof(hbridge, i0), "A", 1,
     "average model: the drop is vt tanh(i/i0) per leg"},
    {"roff", offsetof(hbridge, roff), "ohm", 1e6, "enable=0: each output terminal to n"},
    {"ton", offsetof(hbridge, ton), "s", 0,
     "blocked as enable=0 until t = ton, then running (a drive turned on at ton)"},
    {NULL, 0, NULL, 0, NULL}};

static const el_words hb_words[] = {
    {"mode", mode_words}, {"sampling", sampling_words}, {"fidelity", fidelity_words}, {NULL, NULL}};

static int hb_parse(el_inst *e, el_build *b) {
  hbridge *h = (hbridge *)e;
  int nodes[5];
  const nl_model *m;
  if (el_read_device_head(b, nodes, 5, "p n a b ctl", &m)) return -1;
  h->p = nodes[0];
  h->n = nodes[1];
  h->leg[0].x = nodes[2];
  h->leg[1].x = nodes[3];
  h->c = nodes[4];
  if (el_model_params_w(b, m, h, hb_params, hb_words)) return -1;
  if (el_read_params_w(b, h, hb_params, hb_words)) return -1;
  if (h->p == h->n) return el_err(b, 0, "dc terminals p and n on the same node");
  if (h->leg[0].x == h->leg[1].x) return el_err(b, 2, "ac terminals a and b on the same node");
  /* range errors name the model too: its values may come from there */
  if (!(h->fc > 0) || !isfinite(h->fc))
    return el_err(b, -1, "fc must be positive (model %s)", m->name);
  /* fc=1e30 leaked an IDA error (a carrier period below the time
   * resolution); 1 GHz is far above any power converter */
  if (h->fc > 1e9)
    return diag_error(b->d, el_param_loc(b, m, "fc"),
                      "%s: fc=%g Hz is out of range (at most 1e9 Hz) (model %s)", b->card->name,
                      h->fc, m->name);
  if (!isfinite(h->phase)) return el_err(b, -1, "phase must be finite (model %s)", m->name);
  if (!(h->vt >= 0)) return el_err(b, -1, "vt must be >= 0 (model %s)", m->name);
  if (h->vt > 1e4)
    return diag_error(b->d, el_param_loc(b, m, "vt"),
                      "%s: vt=%g V is out of range for a device drop (at most 1e4 V) (model %s)",
                      b->card->name, h->vt, m->name);
  if (!(h->ron > 0))
    return el_err(b, -1, "ron must be positive: the leg rows need it (model %s)", m->name);
  if (h->ron > 1e9 || h->roff > 1e15 || h->ileak > 1e9 || h->i0 > 1e9)
    return el_err(b, -1, "ron (<= 1e9), roff (<= 1e15), ileak and i0 (<= 1e9) out of range (model %s)",
                  m->name);
  if (!(h->ileak > 0) || !(h->i0 > 0) || !(h->roff > 0))
    return el_err(b, -1, "ileak, i0 and roff must be positive (model %s)", m->name);
  /* word-valued keys given as numbers must be one of the codes */
  static const char *const enable_words[] = {"0 (off)", "1 (on)", NULL};
  const struct {
    double v;
    const char *name;
    const char *const *words;
  } codes[] = {{h->mode, "mode", mode_words},
               {h->sampling, "sampling", sampling_words},
               {h->enable, "enable", enable_words},
               {isnan(h->fidelity) ? 0 : h->fidelity, "fidelity", fidelity_words}};
  for (int i = 0; i < 4; i++) {
    int n = 0;
    while (codes[i].words[n]) n++;
    if (!(codes[i].v == floor(codes[i].v) && codes[i].v >= 0 && codes[i].v < n)) {
      char list[160] = "";
      for (int w = 0; w < n; w++) {
        size_t l = strlen(list);
        snprintf(list + l, sizeof list - l, "%s%d = %s", w ? ", " : "", w, codes[i].words[w]);
      }
      if (i == 2) snprintf(list, sizeof list, "0 or 1");
      return el_err(b, -1, "%s=%g is not one of %s (model %s)", codes[i].name, codes[i].v, list,
                    m->name);
    }
  }
  h->unipolar = h->mode == 1;
  h->samp = (int)h->sampling;
  /* ton > 0: blocked until ton (a drive that is down, then turned on); the
   * root count and the pattern are those of the running cell throughout */
  h->en = h->enable == 1 && !(h->ton > 0);
  h->avg = isnan(h->fidelity) ? b->fidelity == EL_FIDELITY_AVERAGE : h->fidelity == 1;
  h->car.fc = h->fc;
  h->car.ph = h->phase / 360.0;
  if (isnan(h->tmin)) h->tmin = fmax(1e-6 / h->fc, 1e-4 * b->tstep);
  /* the solver merges breakpoints closer than 5e-5 tstep: a narrower pulse
   * would lose one of its edges */
  h->tmin = fmax(h->tmin, 1e-4 * b->tstep);
  h->rblk = h->vt > 0 ? h->vt / h->ileak : 0;
  /* initial state: bipolar s = -1 (leg a low, leg b high) until settle;
   * the gated switch of each leg conducts (the tie rule of eq. 9) */
  h->leg[0].q = 0;
  h->leg[1].q = 1;
  for (int l = 0; l < 2; l++) h->leg[l].cond = h->leg[l].q ? COND_P : COND_N;
  h->have_sample = 0;
  /* averaged: d multiplies v_dc and i; the Jacobian turns with the state */
  e->nonlinear = h->avg && h->enable == 1;
  return 0;
}

/* On a phasor network (.options phasor=F, src/analysis/phasor.c) the
 * averaged cell's ac side is a boundary of the network: a, b and ctl carry
 * envelopes, p and n stay instantaneous (dc).  With D the duty's envelope
 * (ctl driven by a SIN at F) and vdc the link voltage:
 *   V_a = D vdc / 2 - (ron/2) I_a,   V_b = -D vdc / 2 - (ron/2) I_b,
 *   i_dc = mean(q_a i_a + q_b i_b) = Re{D conj(I_a - I_b)} / 4.
 * Not represented: the legs' common mode (vn + vdc/2 on both a and b: only a
 * load floating between a and b, as a winding, is right), the single-phase
 * cell's 2 w ripple of i_dc (it cancels over a balanced set of cells on one
 * link, as a rail's five), overmodulation (|D| > 1) and the vt drop (vt
 * must be 0).  A cell that is blocked (enable=0, ton > 0) has no envelope
 * form here. */
static int hb_phasor_ports(const el_inst *e, double w0, int *nodes) {
  const hbridge *h = (const hbridge *)e;
  (void)w0;
  if (!h->avg) return 0;
  nodes[0] = h->leg[0].x;
  nodes[1] = h->leg[1].x;
  nodes[2] = h->c;
  return 3;
}

static int hb_setup(el_inst *e, ckt *k) {
  hbridge *h = (hbridge *)e;
  int ph = e->phasor && h->avg;
  if (ph) {
    const char *why = !(h->enable == 1) || h->ton > 0 ? "a blocked cell (enable=0 or ton > 0)"
                      : h->vt > 0                      ? "the device drop vt (set vt=0)"
                                                       : NULL;
    if (why)
      return diag_error(k->d, &e->loc,
                        "%s: averaged H-bridge on the phasor ac network (.options phasor): %s "
                        "has no envelope form",
                        e->name, why);
    for (int j = 0; j < 2; j++)
      if (ckt_im(k, j ? h->n : h->p))
        return diag_error(k->d, &e->loc,
                          "%s: dc terminal %c (node '%s') is on the phasor ac network: the dc "
                          "side must be off it",
                          e->name, j ? 'n' : 'p', k->unk[j ? h->n : h->p].name);
    int nd[3] = {h->leg[0].x, h->leg[1].x, h->c};
    for (int j = 0; j < 3; j++)
      if (nd[j] && !ckt_im(k, nd[j]))
        return diag_error(k->d, &e->loc,
                          "%s: %s terminal (node '%s') is not on the phasor ac network: on it "
                          "the cell's ac side and duty are envelopes (drive ctl by a SIN at the "
                          "network frequency)",
                          e->name, j == 2 ? "ctl" : j ? "b" : "a", k->unk[nd[j]].name);
    h->w0 = k->phasor_w;
    h->xi[0] = ckt_im(k, h->leg[0].x);
    h->xi[1] = ckt_im(k, h->leg[1].x);
    h->ci = ckt_im(k, h->c);
  }
  for (int l = 0; l < 2; l++) {
    /* "n1#a", "n1#b": i(n1#a) is the current out of terminal a */
    char buf[512];
    snprintf(buf, sizeof buf, "%s#%s", e->name, l ? "b" : "a");
    h->leg[l].br = ph ? ckt_add_unknown_pair(k, buf, CKT_BRANCH, 0, "current")
                      : ckt_add_unknown(k, buf, CKT_BRANCH, 0, "current");
    if (h->leg[l].br < 0) return -1;
    if (ph) h->bi[l] = ckt_im(k, h->leg[l].br);
  }
  return 0;
}

static void hb_phasor_stamp(hbridge *h, ckt *k) {
  for (int l = 0; l < 2; l++)
    for (int ri = 0; ri < 2; ri++) {
      int row = ri ? h->bi[l] : h->leg[l].br, x = ri ? h->xi[l] : h->leg[l].x;
      int *sl = h->s_ph[l][ri];
      ckt_entry(k, row, x, &sl[0]);
      ckt_entry(k, row, ri ? h->ci : h->c, &sl[1]);
      ckt_entry(k, row, h->p, &sl[2]);
      ckt_entry(k, row, h->n, &sl[3]);
      ckt_entry(k, row, row, &sl[4]);
      ckt_entry(k, x, row, &sl[5]);
    }
  for (int r = 0; r < 2; r++) {
    int row = r ? h->n : h->p;
    const int col[6] = {h->c, h->ci, h->leg[0].br, h->bi[0], h->leg[1].br, h->bi[1]};
    for (int j = 0; j < 6; j++) ckt_entry(k, row, col[j], &h->s_dc[r][j]);
  }
}

static void hb_phasor_residual(const hbridge *h, const ckt_eval *ev) {
  const double *y = ev->y;
  double vdc = y[h->p] - y[h->n], D[2] = {y[h->c], y[h->ci]}, I[2][2];
  for (int l = 0; l < 2; l++) {
    double sg = l ? -0.5 : 0.5;
    for (int ri = 0; ri < 2; ri++) {
      int row = ri ? h->bi[l] : h->leg[l].br, x = ri ? h->xi[l] : h->leg[l].x;
      I[l][ri] = y[row];
      ev->F[row] += y[x] - sg * D[ri] * vdc + 0.5 * h->ron * y[row];
      ev->F[x] -= y[row];
    }
  }
  double idc = 0.25 * (D[0] * (I[0][0] - I[1][0]) + D[1] * (I[0][1] - I[1][1]));
  ev->F[h->p] += idc;
  ev->F[h->n] -= idc;
}

static void hb_phasor_jacobian(const hbridge *h, const ckt_eval *ev) {
  const double *y = ev->y;
  double *G = ev->G;
  double vdc = y[h->p] - y[h->n], D[2] = {y[h->c], y[h->ci]};
  for (int l = 0; l < 2; l++) {
    double sg = l ? -0.5 : 0.5;
    for (int ri = 0; ri < 2; ri++) {
      const int *sl = h->s_ph[l][ri];
      G[sl[0]] += 1.0;
      G[sl[1]] -= sg * vdc;
      G[sl[2]] -= sg * D[ri];
      G[sl[3]] += sg * D[ri];
      G[sl[4]] += 0.5 * h->ron;
      G[sl[5]] -= 1.0;
    }
  }
  /* d i_dc / d(ctl re, ctl im, Ia re, Ia im, Ib re, Ib im), the slot order */
  double Ia[2] = {y[h->leg[0].br], y[h->bi[0]]}, Ib[2] = {y[h->leg[1].br], y[h->bi[1]]};
  const double d[6] = {0.25 * (Ia[0] - Ib[0]), 0.25 * (Ia[1] - Ib[1]), 0.25 * D[0],
                       0.25 * D[1],           -0.25 * D[0],          -0.25 * D[1]};
  for (int j = 0; j < 6; j++) {
    G[h->s_dc[0][j]] += d[j];
    G[h->s_dc[1][j]] -= d[j];
  }
}

static int hb_stamp(el_inst *e, ckt *k) {
  hbridge *h = (hbridge *)e;
  if (e->phasor && h->avg) {
    hb_phasor_stamp(h, k);
    return 0;
  }
  for (int l = 0; l < 2; l++) {
    hb_leg *g = &h->leg[l];
    ckt_entry(k, g->x, g->br, &g->s_x_br);
    ckt_entry(k, h->p, g->br, &g->s_p_br);
    ckt_entry(k, h->n, g->br, &g->s_n_br);
    ckt_entry(k, g->br, g->x, &g->s_br_x);
    ckt_entry(k, g->br, h->p, &g->s_br_p);
    ckt_entry(k, g->br, h->n, &g->s_br_n);
    ckt_entry(k, g->br, g->br, &g->s_br_br);
    if (h->avg) {
      ckt_entry(k, g->br, h->c, &g->s_br_c);
      ckt_entry(k, h->p, h->c, &g->s_p_c);
      ckt_entry(k, h->n, h->c, &g->s_n_c);
    }
  }
  return 0;
}

/* Averaged leg duty q (and dq/dv(ctl)) for leg l. */
static double avg_q(const hbridge *h, const ckt_eval *ev, int l, double *dq) {
  double d = ev->y[h->c], dc = d, dd = 0.5;
  if (dc > 1) dc = 1, dd = 0;
  if (dc < -1) dc = -1, dd = 0;
  double sg = l ? -1.0 : 1.0;
  *dq = sg * dd;
  return 0.5 * (1.0 + sg * dc);
}

/* Switching leg: the drop and its slope d(drop)/di. */
static double leg_drop(const hbridge *h, const hb_leg *g, double i, double *r) {
  if (!h->en) return *r = h->roff, h->roff * i;
  if (h->vt <= 0) return *r = 0.5 * h->ron, 0.5 * h->ron * i;
  switch (g->cond) {
  case COND_P: return *r = 0.5 * h->ron, h->vt + 0.5 * h->ron * i;
  case COND_N: return *r = 0.5 * h->ron, -h->vt + 0.5 * h->ron * i;
  default: return *r = h->rblk, h->rblk * i;
  }
}

static void hb_residual(el_inst *e, const ckt_eval *ev) {
  hbridge *h = (hbridge *)e;
  if (e->phasor && h->avg) {
    hb_phasor_residual(h, ev);
    return;
  }
  double vp = ev->y[h->p], vn = ev->y[h->n], vdc = vp - vn;
  for (int l = 0; l < 2; l++) {
    const hb_leg *g = &h->leg[l];
    double i = ev->y[g->br], q, drop, r, dq;
    if (h->avg && h->en) {
      q = avg_q(h, ev, l, &dq);
      drop = h->vt * tanh(i / h->i0) + 0.5 * h->ron * i;
    } else {
      q = h->en ? g->q : 0;
      drop = leg_drop(h, g, i, &r);
    }
    ev->F[g->br] += ev->y[g->x] - vn - q * vdc + drop;
    ev->F[g->x] -= i;
    ev->F[h->p] += q * i;
    ev->F[h->n] += (1 - q) * i;
  }
}

static void hb_jacobian(el_inst *e, const ckt_eval *ev) {
  hbridge *h = (hbridge *)e;
  if (e->phasor && h->avg) {
    hb_phasor_jacobian(h, ev);
    return;
  }
  double vdc = ev->y[h->p] - ev->y[h->n];
  for (int l = 0; l < 2; l++) {
    const hb_leg *g = &h->leg[l];
    double i = ev->y[g->br], q, r, dq = 0;
    if (h->avg && h->en) {
      q = avg_q(h, ev, l, &dq);
      double th = tanh(i / h->i0);
      r = h->vt * (1 - th * th) / h->i0 + 0.5 * h->ron;
      ev->G[g->s_br_c] -= dq * vdc;
      ev->G[g->s_p_c] += dq * i;
      ev->G[g->s_n_c] -= dq * i;
    } else {
      q = h->en ? g->q : 0;
      leg_drop(h, g, i, &r);
    }
    ev->G[g->s_br_x] += 1.0;
    ev->G[g->s_br_p] -= q;
    ev->G[g->s_br_n] += q - 1.0;
    ev->G[g->s_br_br] += r;
    ev->G[g->s_x_br] -= 1.0;
    ev->G[g->s_p_br] += q;
    ev->G[g->s_n_br] += 1.0 - q;
  }
}

/* --- events ------------------------------------------------------------ */

static int n_carrier_roots(const hbridge *h) {
  if (h->avg || h->enable != 1 || h->samp) return 0;
  return h->unipolar ? 2 : 1;
}
static int n_cond_roots(const hbridge *h) {
  return !h->avg && h->enable == 1 && h->vt > 0 ? 4 : 0;
}

static int hb_nroots(const el_inst *e) {
  const hbridge *h = (const hbridge *)e;
  return n_carrier_roots(h) + n_cond_roots(h);
}

/* Comparator margin of leg l: positive while its state agrees with
 * (x >= carrier), x = d for leg a, -d for leg b.  Offset by EPS past the
 * crossing, as switch.c: the re-solved d right after a flip sits within
 * roundoff of the carrier and must not look like a new crossing (1e-9 of
 * the carrier's span moving at 4 fc per second is 1e-13 s at 2 kHz). */
#define CMP_EPS 1e-9
static double cmp_margin(const hbridge *h, const ckt_eval *ev, int l) {
  double c = pwm_carrier_value(&h->car, ev->t), x = l ? -ev->y[h->c] : ev->y[h->c];
  int s = h->leg[l].q ? 1 : -1;
  return s > 0 ? x - c + CMP_EPS : c - x + CMP_EPS;
}

/* Voltage the leg's devices take: v(n) + q v_dc - v(x). */
static double leg_vd(const hbridge *h, const hb_leg *g, const ckt_eval *ev) {
  return ev->y[h->n] + g->q * (ev->y[h->p] - ev->y[h->n]) - ev->y[g->x];
}

static void hb_roots(el_inst *e, const ckt_eval *ev, double *gout) {
  hbridge *h = (hbridge *)e;
  int nc = n_carrier_roots(h), r = 0;
  if (!h->en) { /* waiting for ton: nothing can happen before it */
    for (int j = 0; j < nc + n_cond_roots(h); j++) gout[j] = 1.0;
    return;
  }
  for (int l = 0; l < nc; l++) gout[r++] = cmp_margin(h, ev, l);
  if (!n_cond_roots(h)) return;
  for (int l = 0; l < 2; l++) {
    const hb_leg *g = &h->leg[l];
    double i = ev->y[g->br];
    if (g->cond == COND_P) gout[r] = i, gout[r + 1] = 1.0;
    else if (g->cond == COND_N) gout[r] = -i, gout[r + 1] = 1.0;
    else {
      double vd = leg_vd(h, g, ev);
      gout[r] = h->vt - vd;
      gout[r + 1] = h->vt + vd;
    }
    r += 2;
  }
}

/* Regular sampling: the comparator states at ev->t from the held sample. */
static int regular_settle(hbridge *h, const ckt_eval *ev) {
  long m = pwm_half(&h->car, ev->t);
  if (!h->have_sample || m != h->mh) {
    /* symmetric sampling holds the valley's sample through the peak's half */
    if (!h->have_sample || h->samp == 1 || (m % 2 + 2) % 2 == 0 || m != h->mh + 1)
      h->dh = ev->y[h->c];
    h->mh = m;
    h->have_sample = 1;
  }
  int changed = 0;
  double ttol = 1e-9 / h->fc; /* roundoff of a stop time landed on */
  for (int l = 0; l < 2; l++) {
    int s0, q;
    if (!h->unipolar && l == 1) {
      q = !h->leg[0].q;
    } else {
      double tx = pwm_regular_cross(&h->car, m, l ? -h->dh : h->dh, h->tmin, &s0);
      int s = isfinite(tx) && ev->t >= tx - ttol ? -s0 : s0;
      q = s > 0;
    }
    if (q != h->leg[l].q) h->leg[l].q = q, changed = 1;
  }
  return changed;
}

static int hb_settle(el_inst *e, const ckt_eval *ev) {
  hbridge *h = (hbridge *)e;
  int changed = 0;
  if (!h->en && h->enable == 1 && ev->t >= h->ton - 1e-12 * (1.0 + h->ton)) {
    h->en = 1; /* turned on (the ton breakpoint); the gates follow below */
    changed = 1;
    for (int l = 0; l < 2; l++) h->leg[l].cond = h->leg[l].q ? COND_P : COND_N;
  }
  if (h->avg || !h->en) return changed;
  /* conduction first, judged on the solution of the present q */
  if (h->vt > 0)
    for (int l = 0; l < 2; l++) {
      hb_leg *g = &h->leg[l];
      double i = ev->y[g->br];
      int c = g->cond;
      if (c == COND_P && i < 0) c = COND_B;
      else if (c == COND_N && i > 0) c = COND_B;
      else if (c == COND_B) {
        double vd = leg_vd(h, g, ev);
        if (vd > h->vt) c = COND_P;
        else if (vd < -h->vt) c = COND_N;
      }
      if (c != g->cond) g->cond = c, changed = 1;
    }
  int q0[2] = {h->leg[0].q, h->leg[1].q};
  if (h->samp) changed |= regular_settle(h, ev);
  else {
    if (cmp_margin(h, ev, 0) < 0) h->leg[0].q = !h->leg[0].q;
    if (h->unipolar && cmp_margin(h, ev, 1) < 0) h->leg[1].q = !h->leg[1].q;
    /* bipolar: leg b is leg a's complement, also before the first event */
    if (!h->unipolar) h->leg[1].q = !h->leg[0].q;
  }
  if (h->leg[0].q == q0[0] && h->leg[1].q == q0[1]) return changed;
  /* A gate changed.  A blocked leg, or one whose current is below ileak
   * (i.e. zero), now conducts through its gated switch: eq. 9's rule at
   * i = 0.  Waiting in B for the current to grow to ileak would be right
   * too, but a current growing from exactly zero through rblk is a
   * sub-microsecond transient that IDA's relative error test cannot step
   * over (the tolerance of a current that has been zero so far is
   * abstol).  If the circuit drives the current the other way, P/N -> B
   * follows at i = 0 as usual. */
  for (int l = 0; l < 2 && h->vt > 0; l++) {
    hb_leg *g = &h->leg[l];
    if (g->cond == COND_B || fabs(ev->y[g->br]) < h->ileak) g->cond = g->q ? COND_P : COND_N;
  }
  return 1;
  return changed;
}

static int later(double tb, double t) { return tb > t + 1e-13 * (1.0 + fabs(t)); }

/* Carrier vertices (both sampling modes) and, with regular sampling, the
 * switching instants of the half-period in progress. */
static double hb_next_break(el_inst *e, double t) {
  hbridge *h = (hbridge *)e;
  if (!h->en) return h->enable == 1 && later(h->ton, t) ? h->ton : INFINITY;
  if (h->avg) return INFINITY;
  long m = pwm_half(&h->car, t);
  double tb = pwm_vertex(&h->car, m + 1);
  if (!later(tb, t)) tb = pwm_vertex(&h->car, m + 2);
  if (h->samp && h->have_sample && h->mh == m)
    for (int l = 0; l < (h->unipolar ? 2 : 1); l++) {
      int s0;
      double tx = pwm_regular_cross(&h->car, m, l ? -h->dh : h->dh, h->tmin, &s0);
      if (isfinite(tx) && later(tx, t) && tx < tb) tb = tx;
    }
  return tb;
}

static int hb_branch(const el_inst *e) { return ((const hbridge *)e)->leg[0].br; }
static int hb_branch_n(const el_inst *e, int i) {
  return i == 0 || i == 1 ? ((const hbridge *)e)->leg[i].br : 0;
}

static const char *const hb_signals[] = {"s", "carrier", "vab", "vdc", "idc", "ploss", NULL};
static const el_signal_unit hb_signal_units[] = {
    {"switch state", ""}, /* s */
    {"carrier", ""}, /* carrier */
    {"output voltage", "V"}, /* vab */
    {"dc-link voltage", "V"}, /* vdc */
    {"dc current", "A"}, /* idc */
    {"loss", "W"}, /* ploss */
};


static void hb_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  hbridge *h = (hbridge *)e;
  double q[2], dq;
  for (int l = 0; l < 2; l++)
    q[l] = !h->en ? 0 : h->avg ? avg_q(h, ev, l, &dq) : h->leg[l].q;
  double vp = ev->y[h->p], vn = ev->y[h->n], ia = ev->y[h->leg[0].br], ib = ev->y[h->leg[1].br];
  double va = ev->y[h->leg[0].x], vb = ev->y[h->leg[1].x];
  if (e->phasor && h->avg) { /* instantaneous values of the envelopes (a, b without common mode) */
    const double *y = ev->y, cs = cos(h->w0 * ev->t), sn = sin(h->w0 * ev->t);
    double d = ckt_envelope_at(y[h->c], y[h->ci], cs, sn);
    q[0] = 0.5 * (1 + d);
    q[1] = 0.5 * (1 - d);
    ia = ckt_envelope_at(y[h->leg[0].br], y[h->bi[0]], cs, sn);
    ib = ckt_envelope_at(y[h->leg[1].br], y[h->bi[1]], cs, sn);
    va = ckt_envelope_at(y[h->leg[0].x], y[h->xi[0]], cs, sn);
    vb = ckt_envelope_at(y[h->leg[1].x], y[h->xi[1]], cs, sn);
  }
  double ip = q[0] * ia + q[1] * ib, in = (1 - q[0]) * ia + (1 - q[1]) * ib;
  out[0] = q[0] - q[1];
  out[1] = pwm_carrier_value(&h->car, ev->t);
  out[2] = va - vb;
  out[3] = vp - vn;
  out[4] = ip;
  out[5] = vp * ip + vn * in - va * ia - vb * ib; /* power into the cell */
}

static int hb_terminals(const el_inst *e, int *nodes, char *kinds) {
  const hbridge *h = (const hbridge *)e;
  /* the legs tie a and b to p or n (through ron): conductive */
  nodes[0] = h->p, kinds[0] = 'r';
  nodes[1] = h->n, kinds[1] = 'r';
  nodes[2] = h->leg[0].x, kinds[2] = 'r';
  nodes[3] = h->leg[1].x, kinds[3] = 'r';
  nodes[4] = h->c, kinds[4] = 's';
  return 5;
}

const el_ops el_hbridge = {
    .kind = "hbridge",
    .letter = 'n',
    .model_type = "hbridge",
    .n_nodes = 5,
    .size = sizeof(hbridge),
    .syntax = "Nname p n a b ctl model [key=value ...] (.model model HBRIDGE (fc= vt= ron= ...)); "
              "duty d = v(ctl) in [-1, 1]; branch_n(0) = current out of a, (1) out of b",
    .params = hb_params,
    .breaks_quiet = 1,
    .parse = hb_parse,
    .setup = hb_setup,
    .stamp = hb_stamp,
    .residual = hb_residual,
    .jacobian = hb_jacobian,
    .nroots = hb_nroots,
    .roots = hb_roots,
    .settle = hb_settle,
    .next_break = hb_next_break,
    .branch = hb_branch,
    .branch_n = hb_branch_n,
    .signals = hb_signals,
    .signal_units = hb_signal_units,
    .signal_values = hb_signal_values,
    .terminals = hb_terminals,
    .phasor_ports = hb_phasor_ports,
    .phasor_follow = 1,
};
