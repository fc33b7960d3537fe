/* test_hbridge.c — the H-bridge cell (model type hbridge) through the whole
 * library against closed forms.
 *
 * With the duty d(t) constant or linear in time, the switching instants of
 * the sine-triangle modulator are known in closed form (natural sampling:
 * the carrier's line meets d's line; regular sampling: the carrier's line
 * meets the value held at the vertex), and a series RL load with an ideal
 * dc source is then a linear ODE with piecewise-constant input, solved
 * exactly interval by interval (i = i_inf + (i0 - i_inf) e^(-t/tau)).  So:
 *   - the load current at every output point equals the closed form,
 *     bipolar and unipolar, natural, regular and symmetric sampling, with
 *     and without the eq. 9 device drop (the closed form for vt > 0 holds
 *     while the current stays positive, which the decks ensure);
 *   - the current's steady-state mean over whole carrier periods is
 *     (d vdc - 2 vt)/(R + ron) and the mean of v_ab is d vdc - 2 vt;
 *   - events: 2 per carrier period (bipolar), 4 (unipolar); none averaged;
 *   - each closed form differs from the others (natural vs regular, vt vs
 *     none) by far more than the tolerance, so the checks discriminate;
 *   - averaged vs switching on a sinusoidal d: the carrier-period mean of
 *     the switching current equals the averaged run within 1% of the peak;
 *   - a drop larger than the link (the devices block: current within
 *     ileak, no chatter); enable=0 (current ~0).
 * Runs with working directory tests/; decks go to a mkdtemp() directory.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ipsim.h"
#include "output/raw_read.h"

#include "check.h"

static char dir[256];

typedef struct run_stats {
  long steps, events, breakpoints;
} run_stats;

/* Write the deck, run it, read the rawfile; stats parsed from the log. */
static raw_file *run(const char *name, const char *text, int fidelity, run_stats *st) {
  char cir[320], raw[320], log[320];
  snprintf(cir, sizeof cir, "%s/%s.cir", dir, name);
  snprintf(raw, sizeof raw, "%s/%s.raw", dir, name);
  snprintf(log, sizeof log, "%s/%s.log", dir, name);
  FILE *f = fopen(cir, "w");
  if (!f) {
    CHECK(0, "cannot write %s", cir);
    return NULL;
  }
  fputs(text, f);
  fclose(f);
  FILE *lf = fopen(log, "w+");
  ipsim_options o;
  memset(&o, 0, sizeof o);
  o.deck = cir;
  o.out = raw;
  o.quiet = 1;
  o.stats = 1;
  o.fidelity = fidelity;
  o.log = lf;
  int rc = ipsim_run(&o);
  char msg[2048] = "";
  if (lf) {
    rewind(lf);
    size_t n = fread(msg, 1, sizeof msg - 1, lf);
    msg[n] = 0;
    fclose(lf);
  }
  unlink(cir);
  unlink(log);
  if (rc != IPSIM_OK) {
    CHECK(0, "%s: ipsim_run returned %d: %s", name, rc, msg);
    unlink(raw);
    return NULL;
  }
  memset(st, 0, sizeof *st);
  const char *p = strstr(msg, " steps, ");
  if (p) {
    const char *q = p;
    while (q > msg && q[-1] != ' ') q--;
    st->steps = atol(q);
    st->events = atol(p + 8);
  }
  p = strstr(msg, "spurious roots, ");
  if (p) st->breakpoints = atol(p + 16);
  CHECK(st->steps > 0, "%s: no statistics in the log: %s", name, msg);
  diag d;
  diag_init(&d, stderr);
  raw_file *r = raw_read(raw, &d);
  unlink(raw);
  CHECK(r != NULL, "%s: cannot read the rawfile", name);
  return r;
}

static int col(const raw_file *r, const char *name) {
  int c = raw_find(r, name);
  CHECK(c > 0, "no vector %s", name);
  return c;
}

/* --- the closed form ------------------------------------------------------- */

typedef struct cf_deck {
  double vdc, R, L, ron, vt, fc, tstop;
  int unipolar, sampling; /* sampling: 0 natural, 1 regular, 2 symmetric */
  double d0, k;           /* d(t) = d0 + k t */
  double i_init;          /* load current at t = 0 */
} cf_deck;

/* Switching instants and leg states over [0, tstop]: n intervals starting at
 * t[i] with bridge output s[i] in {-1, 0, 1}. */
typedef struct cf_wave {
  int n, cap;
  double *t;
  int *s;
} cf_wave;

static void push(cf_wave *w, double t, int s) {
  if (w->n == w->cap) {
    w->cap = w->cap ? 2 * w->cap : 1024;
    w->t = realloc(w->t, (size_t)w->cap * sizeof *w->t);
    w->s = realloc(w->s, (size_t)w->cap * sizeof *w->s);
  }
  w->t[w->n] = t;
  w->s[w->n++] = s;
}

/* Crossing time of a leg comparing x(t) = x0 + kx t inside half-period m
 * [t0, t1]; NAN if none. */
static double leg_cross(const cf_deck *c, long m, double x0, double kx, double hold) {
  double fc = c->fc, t0 = 0.5 * (double)m / fc, t1 = t0 + 0.5 / fc;
  int rising = m % 2 == 0;
  double tx;
  if (c->sampling == 0)
    tx = rising ? (x0 + 1 + 4 * fc * t0) / (4 * fc - kx) : (1 - x0 + 4 * fc * t0) / (4 * fc + kx);
  else
    tx = rising ? t0 + (hold + 1) / (4 * fc) : t0 + (1 - hold) / (4 * fc);
  return tx > t0 && tx < t1 ? tx : NAN;
}

static void cf_build(const cf_deck *c, cf_wave *w) {
  memset(w, 0, sizeof *w);
  long nh = (long)ceil(2 * c->fc * c->tstop) + 1;
  double held = c->d0;
  for (long m = 0; m < nh; m++) {
    double t0 = 0.5 * (double)m / c->fc;
    if (c->sampling == 1 || (c->sampling == 2 && m % 2 == 0)) held = c->d0 + c->k * t0;
    int rising = m % 2 == 0;
    int qa = rising, qb = rising; /* both legs start high on a rising half */
    double ta = leg_cross(c, m, c->d0, c->k, held);
    double tb = c->unipolar ? leg_cross(c, m, -c->d0, -c->k, -held) : ta;
    if (!c->unipolar) qb = !qa;
    push(w, t0, qa - qb);
    if (!c->unipolar) { /* one comparator: both legs flip together */
      if (!isnan(ta)) push(w, ta, (!qa) - (!qb));
      continue;
    }
    /* two comparators, in time order */
    double tt[2] = {ta, tb};
    int first = !isnan(tb) && (isnan(ta) || tb < ta);
    for (int j = 0; j < 2; j++) {
      int leg = j ? !first : first;
      if (isnan(tt[leg])) continue;
      if (leg) qb = !qb;
      else qa = !qa;
      push(w, tt[leg], qa - qb);
    }
  }
}

static void cf_current(const cf_deck *c, const cf_wave *w, const double *tq, double *iq, long n) {
  double Rt = c->R + c->ron, tau = c->L / Rt, i = c->i_init, tk = 0;
  int k = 0;
  for (long q = 0; q < n; q++) {
    while (k + 1 < w->n && w->t[k + 1] <= tq[q]) {
      double inf = (w->s[k] * c->vdc - 2 * c->vt) / Rt;
      /* from rest, less than the drop: the devices block, i stays 0 */
      if (i == 0 && inf < 0) inf = 0;
      i = inf + (i - inf) * exp(-(w->t[k + 1] - tk) / tau);
      tk = w->t[k + 1];
      k++;
    }
    double inf = (w->s[k] * c->vdc - 2 * c->vt) / Rt;
    if (i == 0 && inf < 0) inf = 0;
    iq[q] = inf + (i - inf) * exp(-(tq[q] - tk) / tau);
  }
}

static void cf_free(cf_wave *w) {
  free(w->t);
  free(w->s);
}

static void deck_text(const cf_deck *c, char *buf, size_t n, const char *extra) {
  static const char *const samp[] = {"natural", "regular", "symmetric"};
  char dsrc[128];
  if (c->k == 0) snprintf(dsrc, sizeof dsrc, "DC %.17g", c->d0);
  else
    snprintf(dsrc, sizeof dsrc, "PWL(0 %.17g %.17g %.17g)", c->d0, c->tstop,
             c->d0 + c->k * c->tstop);
  snprintf(buf, n,
           "hbridge closed form\n"
           ".model hb hbridge (fc=%.17g vt=%.17g ron=%.17g)\n"
           "Vdc p 0 DC %.17g\n"
           "Vd c 0 %s\n"
           "N1 p 0 a b c hb mode=%s sampling=%s %s\n"
           "R1 a m %.17g\n"
           "L1 m b %.17g ic=%.17g\n"
           ".save i(l1) @n1[vab] @n1[idc] v(a) v(b)\n"
           /* ipsim's default reltol = 1e-3 leaves 4.5e-4 of the current on
            * the bipolar deck (the order-1 restart at each of the 120
            * events); the test holds the switching instants to 2e-4 */
           ".options reltol=1e-4\n"
           ".tran 1u %.17g 0 uic\n"
           ".end\n",
           c->fc, c->vt, c->ron, c->vdc, dsrc, c->unipolar ? "unipolar" : "bipolar",
           samp[c->sampling], extra ? extra : "", c->R, c->L, c->i_init, c->tstop);
}

/* Largest |i(l1) - closed form| over the run, and the time. */
static double worst_error(const raw_file *r, const cf_deck *c, const cf_wave *w, double *tw) {
  int ci = col(r, "i(l1)");
  if (ci <= 0) return INFINITY;
  double *tq = malloc((size_t)r->npoints * sizeof *tq), *iq = malloc((size_t)r->npoints * sizeof *iq);
  for (long p = 0; p < r->npoints; p++) tq[p] = raw_at(r, p, 0);
  cf_current(c, w, tq, iq, r->npoints);
  double worst = 0;
  *tw = 0;
  for (long p = 0; p < r->npoints; p++) {
    double e = fabs(raw_at(r, p, ci) - iq[p]);
    if (e > worst) worst = e, *tw = tq[p];
  }
  free(tq);
  free(iq);
  return worst;
}

/* Trapezoidal mean of vector c over [t0, t1]. */
static double mean(const raw_file *r, int c, double t0, double t1) {
  double s = 0;
  for (long p = 1; p < r->npoints; p++) {
    double ta = raw_at(r, p - 1, 0), tb = raw_at(r, p, 0);
    if (tb <= t0 + 1e-12 || ta >= t1 - 1e-12) continue;
    s += 0.5 * (raw_at(r, p - 1, c) + raw_at(r, p, c)) * (tb - ta);
  }
  return s / (t1 - t0);
}

/* Trapezoidal mean of the square of vector c over [t0, t1]. */
static double mean_sq(const raw_file *r, int c, double t0, double t1) {
  double s = 0;
  for (long p = 1; p < r->npoints; p++) {
    double ta = raw_at(r, p - 1, 0), tb = raw_at(r, p, 0);
    if (tb <= t0 + 1e-12 || ta >= t1 - 1e-12) continue;
    double a = raw_at(r, p - 1, c), b = raw_at(r, p, c);
    s += 0.5 * (a * a + b * b) * (tb - ta);
  }
  return s / (t1 - t0);
}

/* One closed-form case: pointwise current, events, and (constant d) the
 * steady-state means. */
static void closed_form_case(const char *name, const cf_deck *c, long events_per_period) {
  char text[2048];
  deck_text(c, text, sizeof text, NULL);
  run_stats st;
  raw_file *r = run(name, text, 0, &st);
  if (!r) return;
  cf_wave w;
  cf_build(c, &w);
  double tw = 0, err = worst_error(r, c, &w, &tw);
  double iscale = c->vdc / (c->R + c->ron);
  CHECK(err <= 2e-4 * iscale, "%s: current off the closed form by %.3g A at t=%.6g (scale %.3g A)",
        name, err, tw, iscale);
  printf("  %-18s worst |i - closed form| %.3g A = %.2g of vdc/R'; %ld events, %ld steps\n", name,
         err, err / iscale, st.events, st.steps);
  long want = (long)llround(events_per_period * c->fc * c->tstop);
  /* and no conduction-state event: the current keeps its sign */
  CHECK(labs(st.events - want) <= 1, "%s: %ld events, want %ld", name, st.events, want);
  if (c->k == 0) {
    double t0 = c->tstop - 20.0 / c->fc, t1 = c->tstop; /* the last 20 periods */
    double im = mean(r, col(r, "i(l1)"), t0, t1), vm = mean(r, col(r, "@n1[vab]"), t0, t1);
    double iwant = (c->d0 * c->vdc - 2 * c->vt) / (c->R + c->ron);
    CHECK(fabs(im - iwant) <= 2e-4 * fabs(iwant), "%s: mean current %.8g, want %.8g", name, im,
          iwant);
    printf("  %-18s mean i %.6f A, closed form %.6f A (rel %.2g)\n", name, im, iwant,
           fabs(im - iwant) / iwant);
    /* the output grid samples v_ab's edges to 1 us of 500: 0.5% */
    double vwant = c->d0 * c->vdc - 2 * c->vt - c->ron * iwant;
    CHECK(fabs(vm - vwant) <= 5e-3 * fabs(vwant), "%s: mean v_ab %.6g, want %.6g", name, vm, vwant);
    /* dc-link current: the power balance over whole periods of the
     * periodic steady state, vdc mean(i_dc) = R' mean(i^2) + 2 vt mean(i)
     * (i > 0: the drop takes 2 vt i); not d vdc mean(i): s correlates with
     * the ripple */
    double idm = mean(r, col(r, "@n1[idc]"), t0, t1), i2 = mean_sq(r, col(r, "i(l1)"), t0, t1);
    double pwant = (c->R + c->ron) * i2 + 2 * c->vt * im;
    CHECK(fabs(idm * c->vdc - pwant) <= 2e-3 * fabs(pwant), "%s: dc power %.6g, want %.6g", name,
          idm * c->vdc, pwant);
  }
  cf_free(&w);
  raw_free(r);
}

static void test_closed_forms(void) {
  cf_deck c = {.vdc = 100, .R = 1, .L = 2e-3, .ron = 0.01, .vt = 0, .fc = 2000, .tstop = 0.03,
               .d0 = 0.5};
  closed_form_case("bipolar natural", &c, 2);
  cf_deck u = c;
  u.unipolar = 1;
  closed_form_case("unipolar natural", &u, 4);
  cf_deck v = c;
  v.vt = 2;
  closed_form_case("bipolar eq9 drop", &v, 2);
  cf_deck uv = u;
  uv.vt = 2;
  uv.d0 = 0.7;
  closed_form_case("unipolar eq9 drop", &uv, 4);
  /* the checks discriminate: the drop moves the mean by 2 vt / R' = 4 A */
  cf_wave w0, w1;
  cf_build(&c, &w0);
  cf_build(&v, &w1);
  double tq = 0.029, i0, i1;
  cf_current(&c, &w0, &tq, &i0, 1);
  cf_current(&v, &w1, &tq, &i1, 1);
  CHECK(fabs(i0 - i1) > 100 * 2e-4 * 100, "closed forms with and without the drop too close");
  cf_free(&w0);
  cf_free(&w1);

  /* a ramp in d: natural, regular (every vertex) and symmetric (valleys) */
  cf_deck ramp = c;
  ramp.d0 = -0.6;
  ramp.k = 1.2 / ramp.tstop;
  const char *names[] = {"ramp natural", "ramp regular", "ramp symmetric"};
  cf_wave ws[3];
  for (int s = 0; s < 3; s++) {
    ramp.sampling = s;
    closed_form_case(names[s], &ramp, 2);
    cf_build(&ramp, &ws[s]);
  }
  /* unipolar regular sampling: both comparators from the held sample.
   * Started with 20 A in the load: from rest, the first switching (100 V
   * onto a 5 mOhm leg carrying ~0 A) leaves a 2.3e-12 A roundoff residual,
   * above IPSIM_CHECK's 1e-12 A floor (validation/hbridge/README.md) */
  cf_deck ur = ramp;
  ur.unipolar = 1;
  ur.sampling = 1;
  ur.i_init = 20;
  closed_form_case("ramp unipolar reg", &ur, 4);
  /* the three sampling rules give currents far apart (40 ns x 100 V / 2 mH
   * per edge, accumulated) compared with the 2e-4 * 100 A tolerance */
  double tqs[1] = {0.0287}, is[3];
  for (int s = 0; s < 3; s++) {
    ramp.sampling = s;
    cf_current(&ramp, &ws[s], tqs, &is[s], 1);
  }
  CHECK(fabs(is[0] - is[1]) > 5 * 2e-4 * 100 && fabs(is[1] - is[2]) > 5 * 2e-4 * 100,
        "ramp: the closed forms of the sampling modes are too close (%g %g %g)", is[0], is[1],
        is[2]);
  for (int s = 0; s < 3; s++) cf_free(&ws[s]);
}

/* Averaged vs switching on a sinusoidal duty (the deck of
 * netlists/hbridge_cell.cir, shorter): carrier-period means agree within 1%
 * of the current's peak; the averaged run has no event and no breakpoint. */
static void test_average(void) {
  const char *text = "avg vs switching\n"
                     ".model hb hbridge (fc=2000 vt=2 ron=2m)\n"
                     "Vdc p 0 DC 5618\n"
                     "Vd c 0 SIN(0 0.8 60)\n"
                     "N1 p 0 a b c hb\n"
                     "R1 a m 6\n"
                     "L1 m b 10m ic=0\n"
                     ".save i(l1) @n1[idc] @n1[vab]\n"
                     ".tran 5u 0.05 0 uic\n"
                     ".end\n";
  run_stats ss, sa;
  raw_file *rs = run("sw", text, 1, &ss), *ra = run("avg", text, 2, &sa);
  if (!rs || !ra) {
    raw_free(rs);
    raw_free(ra);
    return;
  }
  CHECK(sa.events == 0 && sa.breakpoints == 0, "averaged: %ld events, %ld breakpoints, want 0",
        sa.events, sa.breakpoints);
  CHECK(ss.events > 190, "switching: %ld events", ss.events);
  CHECK(rs->npoints == ra->npoints, "different grids");
  int cs = col(rs, "i(l1)"), ca = col(ra, "i(l1)"), ds = col(rs, "@n1[idc]"),
      da = col(ra, "@n1[idc]");
  /* centred moving mean over one carrier period (100 points of 5 us) */
  const long w = 100;
  double worst = 0, peak = 0;
  for (long p = w / 2; p + w / 2 < rs->npoints && rs->npoints == ra->npoints; p++) {
    if (raw_at(rs, p, 0) < 0.01) continue; /* past the start */
    double ms = 0, ma = 0;
    for (long q = p - w / 2; q < p + w / 2; q++) {
      ms += raw_at(rs, q, cs);
      ma += raw_at(ra, q, ca);
    }
    ms /= w, ma /= w;
    worst = fmax(worst, fabs(ms - ma));
    peak = fmax(peak, fabs(ma));
  }
  CHECK(peak > 600 && worst <= 0.01 * peak,
        "carrier-averaged switching current differs from the averaged run by %.3g A (peak %.4g A)",
        worst, peak);
  /* dc-link current over the last 60 Hz cycle: a carrier-period mean of the
   * sampled s*i carries the grid's edge quantization (5 us of 500: 2% of
   * the current per edge), a cycle's mean does not */
  double t0 = 2.0 / 60, t1 = 3.0 / 60;
  double mds = mean(rs, ds, t0, t1), mda = mean(ra, da, t0, t1);
  CHECK(fabs(mds - mda) <= 0.01 * fabs(mda), "dc-link current mean: switching %.6g A, averaged %.6g A",
        mds, mda);
  raw_free(rs);
  raw_free(ra);
}

/* A drop above the link: the devices block.  With vdc = 1 V < 2 vt = 2 V no
 * current can flow: it stays within ileak, and the run neither chatters
 * nor fails.  enable=0: the cell is open, no current at 100 V. */
static void test_blocking(void) {
  const char *text = "blocked\n"
                     ".model hb hbridge (fc=2000 vt=1 ileak=1m)\n"
                     "Vdc p 0 DC 1\n"
                     "Vd c 0 DC 0.5\n"
                     "N1 p 0 a b c hb\n"
                     "R1 a m 1\n"
                     "L1 m b 1m ic=0\n"
                     ".tran 5u 0.01 0 uic\n"
                     ".end\n";
  run_stats st;
  raw_file *r = run("blocked", text, 0, &st);
  if (r) {
    int c = col(r, "i(l1)");
    double m = 0;
    for (long p = 0; p < r->npoints; p++) m = fmax(m, fabs(raw_at(r, p, c)));
    CHECK(m <= 1e-3, "blocked cell: |i| up to %g A, want <= ileak", m);
    /* the carrier's 2 per period, and a few conduction changes at most */
    CHECK(st.events >= 40 && st.events <= 44, "blocked cell: %ld events, want 40 (chatter?)",
          st.events);
    raw_free(r);
  }
  const char *off = "disabled\n"
                    ".model hb hbridge (fc=2000)\n"
                    "Vdc p 0 DC 100\n"
                    "Vd c 0 DC 0.5\n"
                    "N1 p 0 a b c hb enable=0\n"
                    "R1 a m 1\n"
                    "L1 m b 1m ic=0\n"
                    ".tran 5u 0.01 0 uic\n"
                    ".end\n";
  r = run("disabled", off, 0, &st);
  if (r) {
    int c = col(r, "i(l1)");
    double m = 0;
    for (long p = 0; p < r->npoints; p++) m = fmax(m, fabs(raw_at(r, p, c)));
    CHECK(m <= 1e-9, "disabled cell: |i| up to %g A", m);
    CHECK(st.events == 0, "disabled cell: %ld events", st.events);
    raw_free(r);
  }
}

/* Overmodulation: d = 1.2 never meets the carrier, the switching cell drops
 * every pulse (s = +1 throughout, no event) and the averaged cell
 * saturates at d = 1: both give i -> vdc / R'. */
static void test_overmodulation(void) {
  const char *text = "overmodulated\n"
                     ".model hb hbridge (fc=2000 ron=0.01)\n"
                     "Vdc p 0 DC 100\n"
                     "Vd c 0 DC 1.2\n"
                     "N1 p 0 a b c hb\n"
                     "R1 a m 1\n"
                     "L1 m b 1m ic=0\n"
                     ".tran 5u 0.01 0 uic\n"
                     ".end\n";
  for (int fid = 1; fid <= 2; fid++) {
    run_stats st;
    raw_file *r = run(fid == 1 ? "over_sw" : "over_avg", text, fid, &st);
    if (!r) continue;
    int c = col(r, "i(l1)");
    double iend = raw_at(r, r->npoints - 1, c), want = 100 / 1.01 * (1 - exp(-0.01 / (1e-3 / 1.01)));
    CHECK(fabs(iend - want) <= 1e-4 * want, "overmodulated (%s): i(10 ms) = %.8g, want %.8g",
          fid == 1 ? "switching" : "average", iend, want);
    CHECK(st.events == 0, "overmodulated (%s): %ld events, want 0 (pulses dropped)",
          fid == 1 ? "switching" : "average", st.events);
    raw_free(r);
  }
}

/* Fidelity precedence: .options fidelity=average averages the cell (no
 * event), its card's fidelity=switching wins over the deck (2 events per
 * carrier period), and the command line's --fidelity beats .options. */
static void test_fidelity_precedence(void) {
  const char *base = "fidelity\n"
                     ".model hb hbridge (fc=2000)\n"
                     "Vdc p 0 DC 100\n"
                     "Vd c 0 DC 0.3\n"
                     "N1 p 0 a b c hb %s\n"
                     "R1 a m 1\n"
                     "L1 m b 1m ic=0\n"
                     ".options fidelity=average\n"
                     ".tran 5u 0.01 0 uic\n"
                     ".end\n";
  char text[512];
  run_stats st;
  snprintf(text, sizeof text, base, "");
  raw_file *r = run("fid_deck", text, 0, &st);
  CHECK(r && st.events == 0, "deck average: %ld events, want 0", st.events);
  raw_free(r);
  r = run("fid_cli", text, 1, &st);
  CHECK(r && labs(st.events - 40) <= 1, "--fidelity switching over .options: %ld events, want 40",
        st.events);
  raw_free(r);
  snprintf(text, sizeof text, base, "fidelity=switching");
  r = run("fid_card", text, 2, &st);
  CHECK(r && labs(st.events - 40) <= 1, "card fidelity=switching: %ld events, want 40", st.events);
  raw_free(r);
}

int main(void) {
  const char *base = getenv("TMPDIR");
  snprintf(dir, sizeof dir, "%s/ipsim_hbridge.XXXXXX", base && *base ? base : "/tmp");
  if (!mkdtemp(dir)) {
    perror("mkdtemp");
    return 1;
  }
  test_closed_forms();
  test_average();
  test_blocking();
  test_overmodulation();
  test_fidelity_precedence();
  rmdir(dir);
  return CHECK_SUMMARY();
}
