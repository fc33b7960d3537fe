/* test_syncmachine.c — the synchronous machine (src/elements/syncmachine.c)
 * against independent answers, through whole ipsim runs:
 *   1. steady state with a balanced Y RL load (Krause's 835 MVA round-rotor
 *      machine and the 21 MW salient-ish gen21mw): terminal voltage, current,
 *      P, Q, torque and field current against the two-reaction phasor
 *      solution computed here from the parameters (0.5 %); power balance
 *      prime-mover power = load power + stator copper loss (0.1 %);
 *   2. three-phase short circuit at the terminals of Krause's machine from
 *      no load: the symmetrical-current envelope against an RK4 integration
 *      of the same qd0 equations done here, and the fitted I''(0), I'(0),
 *      I_inf, T''d, T'd against the classical formulas (5 %) and the exact
 *      short-circuit eigenvalues;
 *   3. the ST4B regulator: an open-circuit reference step against an RK4 of
 *      the same loop, a rated RL load step (recovery time);
 *   4. the droop governor (machines/governor.lib): the speed after a load
 *      step against the closed-form droop value;
 *   5. bad parameters are errors with file:line.
 * Runs with working directory tests/. */
#define _DEFAULT_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ipsim.h"
#include "output/raw_read.h"

#include "check.h"

static const double PI = 3.14159265358979323846;
static char dir[256], libdir[512];

static int run_deck(const char *name, const char *text, raw_file **out, char *log, size_t nlog) {
  char cir[400], raw[400], lg[400];
  snprintf(cir, sizeof cir, "%s/%s.cir", dir, name);
  snprintf(raw, sizeof raw, "%s/%s.raw", dir, name);
  snprintf(lg, sizeof lg, "%s/%s.log", dir, name);
  FILE *f = fopen(cir, "w");
  if (!f) return -99;
  fputs(text, f);
  fclose(f);
  FILE *lf = fopen(lg, "w+");
  ipsim_options o;
  memset(&o, 0, sizeof o);
  o.deck = cir;
  o.out = raw;
  o.quiet = 1;
  o.log = lf;
  int rc = ipsim_run(&o);
  if (log && lf) {
    rewind(lf);
    size_t n = fread(log, 1, nlog - 1, lf);
    log[n] = 0;
  }
  if (lf) fclose(lf);
  if (rc == IPSIM_OK && out) {
    diag d;
    diag_init(&d, stderr);
    *out = raw_read(raw, &d);
  }
  return rc;
}

static int col(const raw_file *r, const char *name) {
  int c = raw_find(r, name);
  CHECK(c > 0, "no vector %s", name);
  return c;
}

/* average and rms of column c over [t0, t1] (trapezoidal) */
static void stats(const raw_file *r, int c, double t0, double t1, double *avg, double *rms) {
  double s = 0, s2 = 0, T = 0;
  for (long p = 1; p < r->npoints; p++) {
    double ta = raw_at(r, p - 1, 0), tb = raw_at(r, p, 0);
    if (ta < t0 - 1e-12 || tb > t1 + 1e-12) continue;
    double a = raw_at(r, p - 1, c), b = raw_at(r, p, c), h = tb - ta;
    s += 0.5 * h * (a + b);
    s2 += 0.5 * h * (a * a + b * b);
    T += h;
  }
  if (avg) *avg = s / T;
  if (rms) *rms = sqrt(s2 / T);
}

static double rel(double got, double want) { return fabs(got - want) / fabs(want); }

/* --- machine data for the independent phasor solution ---------------------- */
typedef struct mach {
  const char *lib, *model;
  double poles, vrated, rs, xls, xmq, xmd, xlfd, rfd; /* ohms at 60 Hz */
} mach;

/* Balanced Y load R + jX per phase, field EMF E (peak phase, E = Xmd i'fd):
 * rotor-frame steady state (p = 0, wr = ws):
 *   vq = -rs iq - Xd id + E,  vd = -rs id + Xq iq,  vq = R iq + X id,  vd = R id - X iq. */
static void steady_rl(const mach *m, double R, double L, double pf_unused, double Vwant) {
  (void)pf_unused;
  const double ws = 2 * PI * 60, wm = ws * 2 / m->poles;
  double X = ws * L, Xd = m->xls + m->xmd, Xq = m->xls + m->xmq;
  /* E for the wanted terminal voltage: solve with E = 1, scale (linear) */
  double a11 = R + m->rs, a12 = X + Xd, a21 = -(X + Xq), a22 = R + m->rs;
  double det = a11 * a22 - a12 * a21;
  double iq1 = a22 / det, id1 = -a21 / det; /* E = 1 */
  double vq1 = R * iq1 + X * id1, vd1 = R * id1 - X * iq1;
  double Vp = Vwant * sqrt(2.0 / 3.0), E = Vp / hypot(vq1, vd1);
  double iq = E * iq1, id = E * id1, vq = E * vq1, vd = E * vd1;
  double P = 1.5 * (vq * iq + vd * id), Q = 1.5 * (vq * id - vd * iq);
  double Ip = hypot(iq, id);
  double Te = (P + 1.5 * m->rs * Ip * Ip) / wm;
  double ifd = E / m->xmd; /* E = ws Lmd i'fd = Xmd i'fd */
  double vfd = m->rfd * ifd;
  /* phasors with va = Vp cos(ws t): V = (vq - j vd) e^{j delta}, arg V = 0 */
  double delta = -atan2(-vd, vq);
  double ir = iq * cos(delta) + id * sin(delta), ii = iq * sin(delta) - id * cos(delta);
  double beta = atan2(ii, ir);
  double i0[3];
  for (int k = 0; k < 3; k++) i0[k] = Ip * cos(beta - 2 * PI / 3 * (k == 1) + 2 * PI / 3 * (k == 2));
  char deck[4096];
  snprintf(deck, sizeof deck,
           "steady state, balanced RL load\n"
           ".include %s/%s\n"
           "Ngen a b c 0 w %s vt0=%.12g p0=%.12g q0=%.12g vfd=%.12g\n"
           "Vpm w 0 %.15g\n"
           "Ra a ma %.12g\nLa ma 0 %.12g IC=%.12g\n"
           "Rb b mb %.12g\nLb mb 0 %.12g IC=%.12g\n"
           "Rc c mc %.12g\nLc mc 0 %.12g IC=%.12g\n"
           ".options %s\n.tran 0.1m 0.3 uic\n.end\n",
           libdir, m->lib, m->model, Vwant, P, Q, vfd, wm, R, L, i0[0], R, L, i0[1], R, L, i0[2],
           getenv("SM_OPTS") ? getenv("SM_OPTS") : "reltol=1e-3"); /* ipsim defaults */
  raw_file *r = NULL;
  char log[2048];
  char name[64];
  snprintf(name, sizeof name, "ss_%s", m->model);
  int rc = run_deck(name, deck, &r, log, sizeof log);
  CHECK(rc == 0 && r, "%s: run failed (%d): %s", name, rc, log);
  if (!r) return;
  double t0 = 0.2, t1 = 0.3, va, ia, p, q, tpm, ifds, dummy;
  stats(r, col(r, "v(a)"), t0, t1, &dummy, &va);
  stats(r, col(r, "i(la)"), t0, t1, &dummy, &ia);
  stats(r, col(r, "@ngen[p]"), t0, t1, &p, NULL);
  stats(r, col(r, "@ngen[q]"), t0, t1, &q, NULL);
  stats(r, col(r, "i(vpm)"), t0, t1, &tpm, NULL);
  stats(r, col(r, "@ngen[ifd]"), t0, t1, &ifds, NULL);
  double ib, ic;
  stats(r, col(r, "i(lb)"), t0, t1, &dummy, &ib);
  stats(r, col(r, "i(lc)"), t0, t1, &dummy, &ic);
  double Vll = va * sqrt(3.0), Irms = Ip / sqrt(2.0), Tm = -tpm;
  printf("%s: V_LL %.6g (phasor %.6g)  I %.6g (%.6g)  P %.6g (%.6g)  Q %.6g (%.6g)  "
         "T %.6g (%.6g)  ifd %.6g (%.6g)\n",
         m->model, Vll, Vwant, ia, Irms, p, P, q, Q, Tm, Te, ifds, ifd);
  CHECK(rel(Vll, Vwant) < 5e-3, "%s: terminal voltage %g vs %g", m->model, Vll, Vwant);
  CHECK(rel(ia, Irms) < 5e-3 && rel(ib, Irms) < 5e-3 && rel(ic, Irms) < 5e-3,
        "%s: currents %g %g %g vs %g", m->model, ia, ib, ic, Irms);
  CHECK(rel(p, P) < 5e-3, "%s: P %g vs %g", m->model, p, P);
  CHECK(rel(q, Q) < 5e-3, "%s: Q %g vs %g", m->model, q, Q);
  CHECK(rel(Tm, Te) < 5e-3, "%s: torque %g vs %g", m->model, Tm, Te);
  CHECK(rel(ifds, ifd) < 5e-3, "%s: field current %g vs %g", m->model, ifds, ifd);
  /* power balance from the network side: shaft power = load + stator copper */
  double Pm = Tm * wm, Pload = R * (ia * ia + ib * ib + ic * ic),
         Pcu = m->rs * (ia * ia + ib * ib + ic * ic);
  printf("%s: power balance: Pm %.9g, Pload + Pcu %.9g, rel %.2e\n", m->model, Pm, Pload + Pcu,
         rel(Pm, Pload + Pcu));
  CHECK(rel(Pm, Pload + Pcu) < 1e-3, "%s: power balance %g vs %g", m->model, Pm, Pload + Pcu);
  raw_free(r);
}

/* --- three-phase short circuit ------------------------------------------- */

/* A sampled trace: time (s after the fault) and the rotor-frame currents. */
typedef struct trace {
  long n;
  double *t, *iq, *id;
} trace;

/* Triangular-window average (two cycles wide, the convolution of two
 * one-cycle boxes) of f around tc.  The window has a double zero at the
 * fundamental and its harmonics: it removes the rotor-frame ripple of the
 * decaying dc offset (60 Hz) and of the subtransient saliency (120 Hz) down
 * to (sigma/w)^2 of their amplitude, where a one-cycle box leaves about
 * (W/Ta)/(2 pi) = 2% of I'' (Ta = 0.15 s).  An exponential exp(-t/T) comes
 * out multiplied by (sinh(x)/x)^2, x = W/(2T): tri_gain. */
static double tri_avg(const trace *r, const double *f, double tc, double W) {
  double s = 0, wsum = 0;
  for (long p = 1; p < r->n; p++) {
    double ta = r->t[p - 1], tb = r->t[p];
    if (tb < tc - W || ta > tc + W) continue;
    double tm = 0.5 * (ta + tb), w = 1 - fabs(tm - tc) / W;
    if (w <= 0) continue;
    s += w * 0.5 * (f[p - 1] + f[p]) * (tb - ta);
    wsum += w * (tb - ta);
  }
  return s / wsum;
}
static double tri_gain(double T, double W) {
  double x = W / (2 * T);
  return x < 1e-8 ? 1 : (sinh(x) / x) * (sinh(x) / x);
}
/* symmetrical-current envelope: magnitude of the window-averaged (iqs, ids) */
static double envelope(const trace *r, double tc, double W) {
  return hypot(tri_avg(r, r->iq, tc, W), tri_avg(r, r->id, tc, W));
}

typedef struct scfit {
  double Ipp, Ip, Iinf, Tpp, Tp;
} scfit;

/* least squares of y = a + b exp(-t/T) for a fixed T; returns the SSE */
static double fit_exp_const(const double *t, const double *y, int n, double T, double *a, double *b) {
  double s1 = 0, se = 0, see = 0, sy = 0, sey = 0;
  for (int i = 0; i < n; i++) {
    double e = exp(-t[i] / T);
    s1 += 1, se += e, see += e * e, sy += y[i], sey += e * y[i];
  }
  double det = s1 * see - se * se;
  *a = (see * sy - se * sey) / det;
  *b = (s1 * sey - se * sy) / det;
  double sse = 0;
  for (int i = 0; i < n; i++) {
    double d = y[i] - *a - *b * exp(-t[i] / T);
    sse += d * d;
  }
  return sse;
}

/* Envelope I(t) = Iinf + (I' - Iinf) e^(-t/T'd) + (I'' - I') e^(-t/T''d):
 * (1) from 0.3 s on (the subtransient term is below 1e-4 of I''): the best
 * T'd by golden-section search, Iinf and the transient amplitude by linear
 * least squares at each trial; (2) the remainder over 1.5 cycles .. 0.12 s
 * is the subtransient term: a line through its logarithm. */
static scfit fit_short_circuit(const trace *r, double tend) {
  const double W = 1.0 / 60;
  double ts[400], ys[400];
  int n = 0;
  for (double t = 0.3; t <= tend - W && n < 400; t += 0.01, n++) {
    ts[n] = t;
    ys[n] = envelope(r, t, W);
  }
  double lo = 0.2, hi = 5, g = (sqrt(5.0) - 1) / 2, a, b;
  for (int it = 0; it < 80; it++) {
    double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (fit_exp_const(ts, ys, n, m1, &a, &b) < fit_exp_const(ts, ys, n, m2, &a, &b)) hi = m2;
    else lo = m1;
  }
  scfit f;
  f.Tp = 0.5 * (lo + hi);
  fit_exp_const(ts, ys, n, f.Tp, &a, &b);
  f.Iinf = a;
  double B = b / tri_gain(f.Tp, W);
  f.Ip = a + B;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (double t = 1.5 * W; t <= 0.12; t += 0.002) {
    double res = envelope(r, t, W) - a - b * exp(-t / f.Tp);
    if (!(res > 0)) continue;
    double y = log(res);
    sx += t, sy += y, sxx += t * t, sxy += t * y, m++;
  }
  double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx), icpt = (sy - slope * sx) / m;
  f.Tpp = -1 / slope;
  f.Ipp = f.Ip + exp(icpt) / tri_gain(f.Tpp, W);
  return f;
}

/* Independent answer: the same qd0 equations (Krause ch. 5) integrated here
 * by classical RK4 at a fixed 10 us step, rotor frame, constant speed,
 * stator shorted through r (rs plus the fault switches' RON): states are
 * the flux linkages psi = M i of the q circuits (qs, kq1, kq2) and the d
 * circuits (ds, kd, fd), currents from M^-1.  Starts from no load. */
typedef struct krause_ref {
  double r, wr, vfd, rq[3], rd[3], Mqi[3][3], Mdi[3][3];
} krause_ref;

static void inv3(double M[3][3], double I[3][3]) {
  double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
               M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
               M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      int a = (j + 1) % 3, bb = (j + 2) % 3, c = (i + 1) % 3, d = (i + 2) % 3;
      I[i][j] = (M[a][c] * M[bb][d] - M[a][d] * M[bb][c]) / det;
    }
}

/* x = [psiqs psikq1 psikq2 psids psikd psifd], currents [-iqs ikq1 ikq2 -ids ikd ifd] */
static void kref_f(const krause_ref *k, const double *x, double *dx, double *i) {
  for (int a = 0; a < 3; a++) {
    i[a] = i[3 + a] = 0;
    for (int c = 0; c < 3; c++) {
      i[a] += k->Mqi[a][c] * x[c];
      i[3 + a] += k->Mdi[a][c] * x[3 + c];
    }
  }
  double iqs = -i[0], ids = -i[3];
  dx[0] = k->r * iqs - k->wr * x[3]; /* vqs = 0 = -r iqs + wr psids + p psiqs */
  dx[3] = k->r * ids + k->wr * x[0]; /* vds = 0 = -r ids - wr psiqs + p psids */
  dx[1] = -k->rq[1] * i[1];
  dx[2] = -k->rq[2] * i[2];
  dx[4] = -k->rd[1] * i[4];
  dx[5] = k->vfd - k->rd[2] * i[5];
}

static trace krause_rk4(double r, double E, double tend) {
  const double wb = 2 * PI * 60, lls = 0.1538 / wb, lm = 1.3032 / wb;
  const double lq[3] = {lls, 0.6578 / wb, 0.07602 / wb}, ld[3] = {lls, 0.06577 / wb, 0.1145 / wb};
  krause_ref k = {.r = r, .wr = wb, .rq = {0, 0.00144, 0.00681}, .rd = {0, 0.0108, 0.00075}};
  double Mq[3][3], Md[3][3];
  for (int a = 0; a < 3; a++)
    for (int c = 0; c < 3; c++) {
      Mq[a][c] = lm + (a == c ? lq[a] : 0);
      Md[a][c] = lm + (a == c ? ld[a] : 0);
    }
  inv3(Mq, k.Mqi);
  inv3(Md, k.Mdi);
  double ifd = E / (wb * lm);
  k.vfd = k.rd[2] * ifd;
  double x[6] = {0, lm * ifd, lm * ifd, lm * ifd, lm * ifd, (lm + ld[2]) * ifd};
  x[1] = x[2] = 0; /* q circuits: no current, no flux */
  const double h = 1e-5;
  const int every = 10;
  long nst = (long)(tend / h + 0.5);
  trace tr = {nst / every + 1, NULL, NULL, NULL};
  tr.t = malloc(tr.n * sizeof(double));
  tr.iq = malloc(tr.n * sizeof(double));
  tr.id = malloc(tr.n * sizeof(double));
  double k1[6], k2[6], k3[6], k4[6], y[6], cur[6];
  for (long s = 0, o = 0; s <= nst; s++) {
    kref_f(&k, x, k1, cur);
    if (s % every == 0 && o < tr.n) {
      tr.t[o] = s * h;
      tr.iq[o] = -cur[0];
      tr.id[o] = -cur[3];
      o++;
    }
    for (int j = 0; j < 6; j++) y[j] = x[j] + 0.5 * h * k1[j];
    kref_f(&k, y, k2, cur);
    for (int j = 0; j < 6; j++) y[j] = x[j] + 0.5 * h * k2[j];
    kref_f(&k, y, k3, cur);
    for (int j = 0; j < 6; j++) y[j] = x[j] + h * k3[j];
    kref_f(&k, y, k4, cur);
    for (int j = 0; j < 6; j++) x[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  return tr;
}

static void short_circuit(void) {
  /* classical values from the parameters (Krause 2nd ed. sec. 5.10/7.x:
   * X'd = Xls + Xmd Xlfd/(Xmd + Xlfd), X''d = Xls + 1/(1/Xmd + 1/Xlfd + 1/Xlkd),
   * T'do = (Xlfd + Xmd)/(wb rfd), T''do = (Xlkd + Xmd Xlfd/(Xmd + Xlfd))/(wb rkd),
   * T'd = T'do X'd/Xd, T''d = T''do X''d/X'd) */
  const double xls = 0.1538, xmd = 1.3032, xlfd = 0.1145, xlkd = 0.06577, rfd = 0.00075,
               rkd = 0.0108, wb = 2 * PI * 60, rs = 0.00243, ron = 1e-3;
  const double Xd = xls + xmd, Xp = xls + xmd * xlfd / (xmd + xlfd),
               Xpp = xls + 1 / (1 / xmd + 1 / xlfd + 1 / xlkd);
  const double Tdo = (xlfd + xmd) / (wb * rfd), Td = Tdo * Xp / Xd;
  const double Tddo = (xlkd + xmd * xlfd / (xmd + xlfd)) / (wb * rkd), Tdd = Tddo * Xpp / Xp;
  const double E = 26e3 * sqrt(2.0 / 3.0), tf = 0.01, tend = 2.5;
  char deck[2048];
  /* the open switches (ROFF) load the machine with V^2/ROFF: the initial
   * operating point says so, so the start is exactly steady */
  snprintf(deck, sizeof deck,
           "Krause 835 MVA: three-phase short circuit from no load\n"
           ".include %s/krause835.lib\n"
           "Ngen a b c 0 w krause835 p0={26k*26k/1e6}\n"
           "Vpm w 0 {2*pi*60}\n"
           "S1 a s ctl 0 swf\nS2 b s ctl 0 swf\nS3 c s ctl 0 swf\n"
           ".model swf SW(RON=%g ROFF=1e6 VT=0.5 VH=0.1)\n"
           "Vctl ctl 0 PULSE(0 1 %g 1n 1n 100 200)\n"
           ".save @ngen[iqs] @ngen[ids] @ngen[ia] @ngen[ib] @ngen[ic] @ngen[ifd]\n"
           ".tran 0.2m %g uic\n.end\n",
           libdir, ron, tf, tf + tend);
  raw_file *r = NULL;
  char msg[2048];
  int rc = run_deck("krause_sc", deck, &r, msg, sizeof msg);
  CHECK(rc == 0 && r, "short circuit: run failed (%d): %s", rc, msg);
  if (!r) return;
  int cq = col(r, "@ngen[iqs]"), cd = col(r, "@ngen[ids]");
  trace sim = {0, malloc(r->npoints * sizeof(double)), malloc(r->npoints * sizeof(double)),
               malloc(r->npoints * sizeof(double))};
  for (long p = 0; p < r->npoints; p++) {
    double t = raw_at(r, p, 0) - tf;
    if (t < 0) continue;
    sim.t[sim.n] = t;
    sim.iq[sim.n] = raw_at(r, p, cq);
    sim.id[sim.n] = raw_at(r, p, cd);
    sim.n++;
  }
  /* the switch closes 1 ns ramp + root location after tf: the first sample
   * after the fault is at 0.2 ms; the fit starts at 1.5 cycles */
  trace ref = krause_rk4(rs + ron, E, tend);
  /* ipsim against the independent integration: the envelope at fixed times */
  const double W = 1.0 / 60;
  double worst = 0;
  for (double t = 0.05; t <= tend - W; t += 0.05) {
    double a = envelope(&sim, t, W), b = envelope(&ref, t, W);
    worst = fmax(worst, fabs(a - b) / (E / Xpp));
  }
  printf("short circuit: ipsim vs RK4 (same equations): envelope within %.2e of E/X''d "
         "(0.05 .. %.2f s)\n", worst, tend - W);
  CHECK(worst < 2e-3, "short circuit: envelope differs from the RK4 integration by %.3g of I''",
        worst);
  scfit fs = fit_short_circuit(&sim, tend), fr = fit_short_circuit(&ref, tend);
  printf("short circuit (ipsim | RK4 | classical formula):\n"
         "  I''(0) %.6g | %.6g | E/X''d %.6g A\n  I'(0)  %.6g | %.6g | E/X'd  %.6g A\n"
         "  I_inf  %.6g | %.6g | E/Xd   %.6g A\n  T''d   %.5g | %.5g | %.5g s\n"
         "  T'd    %.5g | %.5g | %.5g s\n",
         fs.Ipp, fr.Ipp, E / Xpp, fs.Ip, fr.Ip, E / Xp, fs.Iinf, fr.Iinf, E / Xd, fs.Tpp, fr.Tpp,
         Tdd, fs.Tp, fr.Tp, Td);
  CHECK(rel(fs.Ipp, E / Xpp) < 0.05, "I''(0) %g vs E/X''d %g", fs.Ipp, E / Xpp);
  CHECK(rel(fs.Ip, E / Xp) < 0.05, "I'(0) %g vs E/X'd %g", fs.Ip, E / Xp);
  CHECK(rel(fs.Iinf, E / Xd) < 0.05, "sustained %g vs E/Xd %g", fs.Iinf, E / Xd);
  CHECK(rel(fs.Tpp, Tdd) < 0.05, "T''d %g vs %g", fs.Tpp, Tdd);
  CHECK(rel(fs.Tp, Td) < 0.05, "T'd %g vs %g", fs.Tp, Td);
  /* The classical T'd, T''d decouple the field and the damper; the exact
   * short-circuit time constants (stator shorted, rs -> 0: psids = 0) are
   * the eigenvalues of R^-1 L' of the two d-axis rotor circuits with
   * L' = L - Lmd^2/Ld: the fit must find those (the 2% gaps to the
   * classical values above are the approximation, not the simulation). */
  double a0 = xmd * xmd / Xd, l11 = xlkd + xmd - a0, l12 = xmd - a0, l22 = xlfd + xmd - a0;
  double m11 = l11 / rkd, m12 = l12 / rkd, m21 = l12 / rfd, m22 = l22 / rfd;
  double tr = m11 + m22, det = m11 * m22 - m12 * m21, disc = sqrt(tr * tr / 4 - det);
  double Tp_exact = (tr / 2 + disc) / wb, Tpp_exact = (tr / 2 - disc) / wb;
  printf("  exact short-circuit time constants (rs -> 0): T'd %.5g s, T''d %.5g s\n", Tp_exact,
         Tpp_exact);
  CHECK(rel(fs.Tp, Tp_exact) < 5e-3 && rel(fs.Tpp, Tpp_exact) < 1e-2,
        "short circuit: T'd %g, T''d %g vs the exact %g, %g", fs.Tp, fs.Tpp, Tp_exact, Tpp_exact);
  /* and the fitted values of ipsim and of the reference agree closely */
  CHECK(rel(fs.Ipp, fr.Ipp) < 5e-3 && rel(fs.Ip, fr.Ip) < 5e-3 && rel(fs.Iinf, fr.Iinf) < 5e-3 &&
            rel(fs.Tpp, fr.Tpp) < 5e-3 && rel(fs.Tp, fr.Tp) < 5e-3,
        "short circuit: fitted ipsim and RK4 values differ");
  /* the peak phase current right after the fault is about twice the
   * symmetrical level (full offset in one phase), never more */
  double pk = 0;
  int ca = col(r, "@ngen[ia]"), cb = col(r, "@ngen[ib]"), cc = col(r, "@ngen[ic]");
  for (long p = 0; p < r->npoints && raw_at(r, p, 0) < tf + 0.02; p++)
    for (int k = 0; k < 3; k++) pk = fmax(pk, fabs(raw_at(r, p, k == 0 ? ca : k == 1 ? cb : cc)));
  printf("short circuit: peak phase current in the first cycle %.6g A (%.3f x E/X''d)\n", pk,
         pk / (E / Xpp));
  CHECK(pk > 1.5 * E / Xpp && pk < 2.0 * E / Xpp, "first-cycle peak %g", pk);
  free(sim.t), free(sim.iq), free(sim.id), free(ref.t), free(ref.iq), free(ref.id);
  raw_free(r);
}

/* --- voltage regulator (IEEE 421.5 ST4B, simplified) ------------------------ */

/* gen21mw in ohms (machines/gen21mw.lib's per-unit data, Zb = 4160^2/26.25e6) */
typedef struct g21d {
  double zb, xl, xmd, xlfd, xlkd, rfd, rkd;
} g21d;
static g21d g21_data(void) {
  g21d g;
  const double wb = 2 * PI * 60;
  g.zb = 4160.0 * 4160 / 26.25e6;
  g.xl = 0.12;
  g.xmd = 1.68;
  g.xlfd = g.xmd * (0.25 - g.xl) / (g.xmd - 0.25 + g.xl);
  g.xlkd = 1 / (1 / (0.16 - g.xl) - 1 / g.xmd - 1 / g.xlfd);
  g.rfd = (g.xmd + g.xlfd) / (wb * 5.0);
  g.rkd = (g.xlkd + g.xmd * g.xlfd / (g.xmd + g.xlfd)) / (wb * 0.035);
  g.xl *= g.zb, g.xmd *= g.zb, g.xlfd *= g.zb, g.xlkd *= g.zb, g.rfd *= g.zb, g.rkd *= g.zb;
  return g;
}

/* Independent answer for a reference step at open circuit: with no stator
 * current only the d-axis rotor circuits move (psifd, psikd), vt = wr psimd;
 * the regulator's states vm, xi, va as in the element's comment (ST4B
 * defaults KPR = KIR = 10.75, TA = 0.02, KPM = 1, KP = 9.3, TR = 5 ms).
 * RK4 at 10 us.  Returns vt (L-L rms) at the times asked. */
static void oc_vref_rk4(double v0, double v1, double tstep, const double *tq, double *vq, int nq) {
  const g21d g = g21_data();
  const double wb = 2 * PI * 60, S = 4160 * sqrt(2.0 / 3.0);
  const double Lm = g.xmd / wb, Lf = (g.xmd + g.xlfd) / wb, Lk = (g.xmd + g.xlkd) / wb;
  const double det = Lf * Lk - Lm * Lm, vfdb = g.rfd * S / g.xmd;
  const double kpr = 10.75, kir = 10.75, ta = 0.02, kpm = 1, kp = 9.3, tr = 0.005;
  double E0 = v0 * sqrt(2.0 / 3.0), ifd0 = E0 / g.xmd;
  double xr0 = g.rfd * ifd0 / vfdb / (kpm * kp * E0 / S);
  /* x = psifd psikd vm xi va */
  double x[5] = {Lf * ifd0, Lm * ifd0, E0, xr0, xr0};
  const double h = 1e-5;
  int q = 0;
  for (long st = 0; q < nq; st++) {
    double t = st * h;
    double k[4][5], y[5];
    for (int stage = 0; stage < 4; stage++) {
      const double c = stage == 0 ? 0 : stage == 3 ? 1 : 0.5;
      for (int j = 0; j < 5; j++) y[j] = x[j] + (stage ? c * h * k[stage - 1][j] : 0);
      double tt = t + c * h, vref = (tt >= tstep ? v1 : v0) * sqrt(2.0 / 3.0);
      double ifd = (Lk * y[0] - Lm * y[1]) / det, ikd = (Lf * y[1] - Lm * y[0]) / det;
      double vt = wb * Lm * (ifd + ikd), e = (vref - y[2]) / S;
      double vfd = vfdb * kpm * y[4] * kp * vt / S;
      k[stage][0] = vfd - g.rfd * ifd;
      k[stage][1] = -g.rkd * ikd;
      k[stage][2] = (vt - y[2]) / tr;
      k[stage][3] = kir * e;
      k[stage][4] = (kpr * e + y[3] - y[4]) / ta;
      if (stage == 0 && q < nq && t >= tq[q] - 0.5 * h) {
        vq[q++] = vt * sqrt(1.5);
      }
    }
    for (int j = 0; j < 5; j++) x[j] += h / 6 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
  }
}

/* value of column c at time t (linear interpolation) */
static double at_time(const raw_file *r, int c, double t) {
  for (long p = 1; p < r->npoints; p++)
    if (raw_at(r, p, 0) >= t) {
      double ta = raw_at(r, p - 1, 0), tb = raw_at(r, p, 0), w = (t - ta) / (tb - ta);
      return (1 - w) * raw_at(r, p - 1, c) + w * raw_at(r, p, c);
    }
  return raw_at(r, r->npoints - 1, c);
}

/* last time |f - want| > tol*want in [t0, t1] (settling time), -1 if never */
static double settle_time(const raw_file *r, int c, double t0, double t1, double want, double tol) {
  double last = -1;
  for (long p = 0; p < r->npoints; p++) {
    double t = raw_at(r, p, 0);
    if (t >= t0 && t <= t1 && fabs(raw_at(r, p, c) - want) > tol * want) last = t;
  }
  return last < 0 ? -1 : last - t0;
}

static void exciter(void) {
  /* 1. reference step +5% at open circuit (the terminals connect to nothing:
   * the regularized cut-set holds the stator currents at zero), against the
   * RK4 of the same loop.  (Not a 1 MOhm load: the terminal voltage would be
   * 1 MOhm times a current whose absolute tolerance is 1e-6 of the rated
   * current, 5 mA: kilovolts.) */
  const double v0 = 4160, v1 = 4368, ts = 0.1, tend = 2.1;
  char deck[2048];
  snprintf(deck, sizeof deck,
           "gen21mw, ST4B regulator: reference step at open circuit\n"
           ".include %s/gen21mw.lib\n"
           "Ngen a b c 0 w gen21mw exc=1 vref1=%g tvref=%g\n"
           "Vpm w 0 {2*pi*30}\n"
           ".save @ngen[vt] @ngen[vfd]\n.tran 1m %g uic\n.end\n",
           libdir, v1, ts, tend);
  raw_file *r = NULL;
  char msg[2048];
  int rc = run_deck("exc_vref", deck, &r, msg, sizeof msg);
  CHECK(rc == 0 && r, "reference step: run failed (%d): %s", rc, msg);
  if (!r) return;
  int cv = col(r, "@ngen[vt]");
  double tq[40], vref[40], worst = 0;
  int nq = 0;
  for (double t = 0.0; t <= tend - 0.05 && nq < 40; t += 0.05) tq[nq++] = t;
  oc_vref_rk4(v0, v1, ts, tq, vref, nq);
  double pk = 0;
  for (int i = 0; i < nq; i++) {
    double v = at_time(r, cv, tq[i]);
    worst = fmax(worst, fabs(v - vref[i]) / (v1 - v0));
  }
  for (long p = 0; p < r->npoints; p++) pk = fmax(pk, raw_at(r, p, cv));
  double t2 = settle_time(r, cv, ts, tend, v1, 0.02 * (v1 - v0) / v1);
  printf("exciter: reference step %g -> %g V: ipsim vs RK4 of the same loop within %.2e of the "
         "step; overshoot %.1f%%, settles within 2%% of the step in %.3f s; final %.6g V\n",
         v0, v1, worst, 100 * (pk - v1) / (v1 - v0), t2, at_time(r, cv, tend - 1e-3));
  CHECK(worst < 5e-3, "reference step: ipsim and RK4 differ by %g of the step", worst);
  CHECK(rel(at_time(r, cv, tend - 1e-3), v1) < 1e-3, "reference step: final voltage");
  raw_free(r);
  r = NULL;

  /* 2. load step: the rated 0.8 pf RL load is in series with 50 ohm per
   * phase (a light load, 0.34 MW 0.02 Mvar) that a switch bypasses at tl.
   * The run starts in the steady state of the light load (p0, q0 and the
   * inductor currents from the phasor solution, va = Vp cos(ws t)). */
  const double zg = 4160.0 * 4160 / 26.25e6, w = 2 * PI * 60, tl = 0.1, tend2 = 3.1;
  const double Rl = 0.8 * zg, Ll = 0.6 * zg / w, Rb = 50.0 * 1e9 / (50.0 + 1e9), Vp = v0 * sqrt(2.0 / 3.0);
  double zr = Rl + Rb, zx = w * Ll, z2 = zr * zr + zx * zx, p0 = 1.5 * Vp * Vp * zr / z2,
         q0 = 1.5 * Vp * Vp * zx / z2, il[3];
  for (int k = 0; k < 3; k++) {
    double ph = -2 * PI / 3 * k; /* Re(Vp e^{j ph} / (zr + j zx)) */
    il[k] = Vp * (cos(ph) * zr + sin(ph) * zx) / z2;
  }
  snprintf(deck, sizeof deck,
           "gen21mw, ST4B regulator: light load -> rated RL load\n"
           ".include %s/gen21mw.lib\n"
           "Ngen a b c 0 w gen21mw p0=%.12g q0=%.12g exc=1\n"
           "Vpm w 0 {2*pi*30}\n"
           "Rba a la 50\nRbb b lb 50\nRbc c lc 50\n"
           "S1 a la ctl 0 swl\nS2 b lb ctl 0 swl\nS3 c lc ctl 0 swl\n"
           ".model swl SW(RON=1m ROFF=1e9 VT=0.5 VH=0.1)\n"
           "Vctl ctl 0 PULSE(0 1 %g 1n 1n 100 200)\n"
           "R1 la ma %.12g\nL1 ma 0 %.12g IC=%.12g\nR2 lb mb %.12g\nL2 mb 0 %.12g IC=%.12g\n"
           "R3 lc mc %.12g\nL3 mc 0 %.12g IC=%.12g\n"
           ".save @ngen[vt] @ngen[p] @ngen[q]\n.tran 1m %g uic\n.end\n",
           libdir, p0, q0, tl, Rl, Ll, il[0], Rl, Ll, il[1], Rl, Ll, il[2], tend2);
  rc = run_deck("exc_load", deck, &r, msg, sizeof msg);
  CHECK(rc == 0 && r, "load step: run failed (%d): %s", rc, msg);
  if (!r) return;
  cv = col(r, "@ngen[vt]");
  double vmin = 1e30, tmin = 0, vpre;
  stats(r, cv, 0.0, tl, &vpre, NULL);
  printf("exciter: light load before the step: vt %.7g V (reference %g)\n", vpre, v0);
  CHECK(rel(vpre, v0) < 2e-4, "load step: the start is not steady (vt %g)", vpre);
  for (long p = 0; p < r->npoints; p++)
    if (raw_at(r, p, 0) > tl && raw_at(r, p, cv) < vmin) vmin = raw_at(r, p, cv), tmin = raw_at(r, p, 0);
  double t1 = settle_time(r, cv, tl + 0.02, tend2, v0, 0.01), vend, pend;
  stats(r, cv, tend2 - 0.1, tend2, &vend, NULL);
  stats(r, col(r, "@ngen[p]"), tend2 - 0.1, tend2, &pend, NULL);
  printf("exciter: rated load step: dip to %.5g V (%.1f%%) at %.3f s after the step, back within "
         "1%% %.3f s after it, %.6g V (P %.4g MW) at the end\n",
         vmin, 100 * (v0 - vmin) / v0, tmin - tl, t1 + 0.02, vend, pend / 1e6);
  CHECK(rel(vend, v0) < 2e-3, "load step: final voltage %g vs the reference %g", vend, v0);
  /* expected time: the loop settles a reference step at open circuit (its
   * slowest case: the plant is the 5 s open-circuit field) within 2% in
   * t2 (checked against the RK4 above); a load step must recover to 1%
   * sooner */
  CHECK(t1 >= 0 && t1 + 0.02 < t2, "load step: recovery time %g s (open-circuit settling %g s)", t1 + 0.02, t2);
  raw_free(r);
}

/* --- governor (machines/governor.lib) --------------------------------------- */
static void governor(void) {
  /* gen21mw with the ST4B regulator, droop governor R = 4 %, Tt = 0.5 s,
   * H = 2 s; 0.25 pu resistive load, a switch adds 0.5 pu at tl. */
  const double V = 4160, S = 26.25e6, wref = 2 * PI * 30, Rd = 0.04, tl = 0.5, tend = 6.5;
  const double Kd = S / wref / (Rd * wref), rs = 0.004 * V * V / S;
  const double P1 = 0.25 * S, P2 = 0.75 * S, R1 = V * V / P1, R2 = V * V / (P2 - P1);
  /* shaft power = load + stator copper loss (Y load, phase current V/(sqrt3 R)) */
  double Rt1 = R1, Rt2 = R1 * R2 / (R1 + R2);
  double Ps1 = V * V / Rt1 * (1 + rs / Rt1), Ps2 = V * V / Rt2 * (1 + rs / Rt2);
  double T0 = Ps1 / wref;
  /* closed form: Kd (wref - w) = Ps2/w - T0  ->  Kd w^2 - (Kd wref + T0) w + Ps2 = 0 */
  double bq = Kd * wref + T0, wss = (bq + sqrt(bq * bq - 4 * Kd * Ps2)) / (2 * Kd);
  char deck[2048];
  snprintf(deck, sizeof deck,
           "gen21mw with the droop governor: load step\n"
           ".include %s/gen21mw.lib\n.include %s/governor.lib\n"
           "Ngen a b c 0 w gen21mw p0=%.12g exc=1\n"
           "Xgov w droopgov T0=%.12g R=%g\n"
           "Ra a 0 %.12g\nRb b 0 %.12g\nRc c 0 %.12g\n"
           "S1 a xa ctl 0 swl\nS2 b xb ctl 0 swl\nS3 c xc ctl 0 swl\n"
           ".model swl SW(RON=1u ROFF=1e12 VT=0.5 VH=0.1)\n"
           "Vctl ctl 0 PULSE(0 1 %g 1n 1n 100 200)\n"
           "R2a xa 0 %.12g\nR2b xb 0 %.12g\nR2c xc 0 %.12g\n"
           ".save v(w) @ngen[vt] @ngen[te] @ngen[p]\n.tran 5m %g uic\n.end\n",
           libdir, libdir, V * V / R1 + 3 * (V * V / 3) / 1e12, T0, Rd, R1, R1, R1, tl, R2, R2,
           R2, tend);
  raw_file *r = NULL;
  char msg[2048];
  int rc = run_deck("governor", deck, &r, msg, sizeof msg);
  CHECK(rc == 0 && r, "governor: run failed (%d): %s", rc, msg);
  if (!r) return;
  int cw = col(r, "v(w)"), cv = col(r, "@ngen[vt]");
  double w0, wend, vend, wmin = 1e30;
  stats(r, cw, 0, tl, &w0, NULL);
  stats(r, cw, tend - 0.2, tend, &wend, NULL);
  stats(r, cv, tend - 0.2, tend, &vend, NULL);
  for (long p = 0; p < r->npoints; p++) wmin = fmin(wmin, raw_at(r, p, cw));
  printf("governor: speed %.6g rad/s before the step, dips to %.6g, settles at %.6g "
         "(closed-form droop value %.6g; drop %.3f%% for +0.5 pu); vt %.6g V\n",
         w0, wmin, wend, wss, 100 * (wref - wss) / wref, vend);
  CHECK(rel(w0, wref) < 1e-5, "governor: not steady before the step (%g)", w0);
  CHECK(fabs(wend - wss) < 0.02 * (wref - wss), "governor: final speed %g vs droop %g", wend, wss);
  CHECK(wmin < wss, "governor: no dip below the final speed");
  CHECK(rel(vend, V) < 2e-3, "governor: the regulator holds %g V", vend);
  raw_free(r);
}

/* --- bad parameters --------------------------------------------------------- */
static void bad(const char *label, const char *text, const char *want) {
  char log[2048];
  int rc = run_deck(label, text, NULL, log, sizeof log);
  CHECK(rc == IPSIM_EINPUT && strstr(log, want), "%s: rc %d, want '%s' in: %s", label, rc, want,
        log);
}

#define M0 ".model m syncmachine (vrated=100 rs=0.1 xls=1 xmq=10 xmd=12 rkq1=0.5 xlkq1=2 rkd=0.4 xlkd=1.2 rfd=0.2"

static void bad_params(void) {
  bad("bad_neg", "t\nN1 a b c 0 w m\nV1 w 0 377\n" M0 "\n+ xlfd=-1.1)\n.tran 1m 1m uic\n.end\n",
      "bad_neg.cir:5:");
  bad("bad_neg2", "t\nN1 a b c 0 w m lmd=-3\nV1 w 0 377\n" M0 " xlfd=1)\n.tran 1m 1m uic\n.end\n",
      "bad_neg2.cir:2:");
  bad("bad_missing", "t\nV1 w 0 377\nN1 a b c 0 w m\n.model m syncmachine (vrated=100 xls=1 xmq=10 "
      "xmd=12 rkq1=0.5 xlkq1=2 rkd=0.4 xlkd=1.2 rfd=0.2 xlfd=1)\n.tran 1m 1m uic\n.end\n",
      "bad_missing.cir:3:");
  bad("bad_shaft", "t\nN1 a b c 0 w m\n" M0 " xlfd=1)\n.tran 1m 1m uic\n.end\n", "bad_shaft.cir:2:");
  bad("bad_shaft_msg", "t\nN1 a b c 0 w m\n" M0 " xlfd=1)\n.tran 1m 1m uic\n.end\n",
      "shaft node is not connected");
  bad("bad_nodes", "t\nN1 a b c m\nV1 w 0 1\n" M0 " xlfd=1)\n.tran 1m 1m uic\n.end\n",
      "bad_nodes.cir:2:");
}

int main(void) {
  snprintf(dir, sizeof dir, "/tmp/ipsim_sm_%d", (int)getpid());
  char cmd[300];
  snprintf(cmd, sizeof cmd, "mkdir -p %s", dir);
  if (system(cmd)) return 1;
  if (!realpath("../machines", libdir)) return 1;
  const mach krause = {"krause835.lib", "krause835", 2, 26e3, 0.00243, 0.1538, 1.3032, 1.3032,
                       0.1145, 0.00075};
  /* gen21mw: per-unit data of machines/gen21mw.lib, Zb = 4160^2/26.25e6 */
  double zb = 4160.0 * 4160 / 26.25e6, xmd = 1.68, xlfd = xmd * (0.25 - 0.12) / (xmd - 0.25 + 0.12);
  const mach g21 = {"gen21mw.lib", "gen21mw", 4, 4160, 0.004 * zb, 0.12 * zb, 1.58 * zb, 1.68 * zb,
                    xlfd * zb, (xmd + xlfd) / (2 * PI * 60 * 5.0) * zb};
  /* rated load at 0.85 pf (Krause) and 0.8 pf (gen21) */
  double zk = 26e3 * 26e3 / 835e6, zg = 4160.0 * 4160 / 26.25e6, w = 2 * PI * 60;
  steady_rl(&krause, 0.85 * zk, sqrt(1 - 0.85 * 0.85) * zk / w, 0.85, 26e3);
  steady_rl(&g21, 0.8 * zg, 0.6 * zg / w, 0.8, 4160);
  short_circuit();
  exciter();
  governor();
  bad_params();
  snprintf(cmd, sizeof cmd, getenv("SM_KEEP") ? "true %s" : "rm -rf %s", dir);
  if (getenv("SM_KEEP") == NULL && system(cmd)) {}
  return CHECK_SUMMARY();
}
