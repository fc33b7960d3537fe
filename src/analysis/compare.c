/* compare.c — `ipsim --compare deck.cir [-o prefix] [--compare-period T]`:
 * the deck at both fidelities of its switching cells, and what the
 * average-value models get wrong.
 *
 *   1. runs the deck with --fidelity switching into PREFIX_switching.raw and
 *      with --fidelity average into PREFIX_average.raw (PREFIX: -o, else the
 *      deck's name without .cir), on an output grid of at most T/200, timing
 *      each (process CPU and wall; when T/200 is finer than the deck's
 *      own output step, two more runs at the deck's step, output
 *      discarded, give the timing: the dense output would dominate it);
 *   2. takes every saved vector present in both files and forms the centred
 *      moving average over the window T of each run,
 *        W[x](t) = (1/T) * integral of x over [t - T/2, t + T/2]
 *      (exact for the piecewise-linear waveform between output points), for
 *      t in [max(tstart + T/2, --compare-from), tstop - T/2];
 *   3. writes PREFIX_compare.raw: time, then for each vector X three
 *      columns: "avm.X" the averaged run as computed, "sw.X" the
 *      window-averaged switching run, "diff.X" = W[switching] - W[average];
 *   4. prints a table: per vector the RMS and max of diff, both relative to
 *      the RMS of W[switching] (and the max also to its peak |W|), the
 *      switching ripple (peak-to-peak of x - W[x] in the switching run), and
 *      for an ac vector (fundamental above 10 % of its RMS) the fundamental's
 *      magnitude and phase in both runs over the last half of the run, in
 *      whole periods of the ac frequency; then steps, events, CPU and wall
 *      time of each run and the speed-up.
 *
 * The window centres: for an H-bridge deck the carrier's peaks and valleys
 * (T/2 apart; a window centred on a vertex holds symmetric pulses, see the
 * grid below), else every output point of the averaged run.  Both runs
 * write their output on a grid of at most T/200 (ipsim_options.tstep_max:
 * the window integrates the rawfile's linear interpolation, and a PWM edge
 * inside an output interval is integrated as a ramp).
 *
 * Both runs are filtered by the same window, so a slow signal that the
 * average model reproduces exactly gives diff = 0 even where the window
 * attenuates it (an ac fundamental over a window of 1/6 of its period loses
 * 4.5 % in both).
 *
 * The window T: --compare-period when given; else the carrier period 1/fc
 * of the deck's H-bridge cells (model type hbridge, the smallest fc, card
 * or model value); else, for a deck with diode-bridge cells (bridge6) only,
 * the bridge's pulse period 1/(6 f): the dc-side ripple of a six-pulse
 * bridge repeats six times per ac cycle, so that window removes it exactly
 * and keeps the ac fundamentals (a full ac period would average every ac
 * quantity to zero and hide the ac side from the comparison); else an
 * error asking for --compare-period.  The ac frequency for the fundamentals
 * is the bridges' f, else the H-bridges' output frequency is unknown and
 * the fundamentals are left out.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <unistd.h>

#include "../elements/el.h"
#include "../netlist/nl.h"
#include "../output/out.h"
#include "../output/raw_read.h"
#include "ipsim.h"
#include "units.h"

static char *cat(const char *a, const char *b);

/* A numeric key on an N card (key=value after the nodes and model), else
 * in its .model, else NAN. */
static double card_param(const nl_deck *deck, const nl_card *c, const char *key) {
  int words = 0;
  while (words < c->ntok && c->tok[words].kind == NL_WORD &&
         !(words + 1 < c->ntok && c->tok[words + 1].kind == NL_EQUALS))
    words++;
  for (int i = words; i + 2 < c->ntok; i++)
    if (c->tok[i].kind == NL_WORD && !strcmp(c->tok[i].text, key) &&
        c->tok[i + 1].kind == NL_EQUALS && c->tok[i + 2].kind == NL_NUMBER)
      return c->tok[i + 2].num;
  if (words < 1) return NAN;
  const nl_model *m = nl_find_model(deck, c->tok[words - 1].text);
  if (m)
    for (int i = 0; i < m->nparam; i++)
      if (!strcmp(m->param[i].key, key)) return m->param[i].num;
  return NAN;
}

static double param_default(const el_ops *o, const char *key) {
  for (const el_param *p = o->params; p && p->name; p++)
    if (!strcmp(p->name, key)) return p->def;
  return NAN;
}

/* The signal classes of the verdict, found on the deck's cards: a dc link
 * is the p, n pair of an hbridge or bridge6 cell, a cell output the a, b
 * pair of an hbridge (and the cell's @name[vdc] when saved), a machine
 * torque @name[te] of an indmachine or
 * syncmachine; currents are every i(...) vector of the files.  A single
 * node voltage is left out of the verdict: a floating node (a load's
 * neutral, one terminal of a cell's output) carries the switching common
 * mode, which the averaged cells do not model. */
enum { CL_DC, CL_OUT, CL_TE, CL_IDC, CL_IAC, NCLASS };
static const char *const class_name[NCLASS] = {"dc links", "cell outputs", "machine torque",
                                               "dc currents", "ac currents"};
/* What a class is judged on: the dc ones on the mean difference (the
 * averaged model's bias), the ac ones on the RMS of the carrier-averaged
 * difference, or, when the deck's ac frequency is known (a bridge6 cell),
 * on the fundamental (phasor difference): the average-value model of a
 * diode bridge has no ac harmonics by design. */
static const int class_dc[NCLASS] = {1, 0, 1, 1, 0};
#define CLASS_MAX 256
typedef struct deck_classes {
  int n[3];
  char *name[3][CLASS_MAX]; /* "v(p,n)", "v(a,b)", "@nm[te]" (malloc'ed) */
} deck_classes;

static void class_add(deck_classes *dc, int cl, const char *a, const char *b) {
  char buf[600];
  if (!b) snprintf(buf, sizeof buf, "@%s[%s]", a, cl == CL_TE ? "te" : "vdc");
  else if (!strcmp(b, "0") || !strcmp(b, "gnd")) snprintf(buf, sizeof buf, "v(%s)", a);
  else snprintf(buf, sizeof buf, "v(%s,%s)", a, b);
  for (int i = 0; i < dc->n[cl]; i++)
    if (!strcmp(dc->name[cl][i], buf)) return;
  if (dc->n[cl] < CLASS_MAX && (dc->name[cl][dc->n[cl]] = cat(buf, ""))) dc->n[cl]++;
}

static void classes_free(deck_classes *dc) {
  for (int c = 0; c < 3; c++)
    for (int i = 0; i < dc->n[c]; i++) free(dc->name[c][i]);
}

/* The window and the ac frequency from the deck's cells (see the top), and
 * the verdict's class members (dc may be NULL). */
static int deck_periods(const char *path, double *fc_min, double *phase, double *fac,
                        deck_classes *dc, diag *d) {
  nl_options nlo = {.shape = el_card_shape};
  nl_deck *deck = nl_read_file(path, &nlo, d);
  if (!deck) return -1;
  *fc_min = INFINITY;
  *fac = NAN;
  for (int i = 0; i < deck->ncards; i++) {
    const nl_card *c = &deck->cards[i];
    if (c->letter != 'n') continue;
    diag quiet;
    diag_init(&quiet, NULL);
    quiet.quiet = 1;
    const el_ops *o = el_lookup_card(c, deck, &quiet);
    if (!o || !o->model_type) continue;
    const char *t0 = c->ntok > 0 ? c->tok[0].text : NULL, *t1 = c->ntok > 1 ? c->tok[1].text : NULL;
    const char *t2 = c->ntok > 2 ? c->tok[2].text : NULL, *t3 = c->ntok > 3 ? c->tok[3].text : NULL;
    const char *t4 = c->ntok > 4 ? c->tok[4].text : NULL;
    if (dc && !strcmp(o->model_type, "hbridge") && t3) {
      class_add(dc, CL_DC, t0, t1);
      class_add(dc, CL_DC, c->name, NULL); /* its own @name[vdc], when saved */
      class_add(dc, CL_OUT, t2, t3);
    } else if (dc && !strcmp(o->model_type, "bridge6") && t4) {
      class_add(dc, CL_DC, t3, t4);
      class_add(dc, CL_DC, c->name, NULL);
    } else if (dc && (!strcmp(o->model_type, "indmachine") || !strcmp(o->model_type, "syncmachine"))) {
      class_add(dc, CL_TE, c->name, NULL);
    }
    if (!strcmp(o->model_type, "hbridge")) {
      double fc = card_param(deck, c, "fc");
      if (isnan(fc)) fc = param_default(o, "fc");
      if (fc > 0 && fc < *fc_min) {
        *fc_min = fc;
        *phase = card_param(deck, c, "phase");
        if (isnan(*phase)) *phase = param_default(o, "phase");
        if (isnan(*phase)) *phase = 0;
      }
    } else if (!strcmp(o->model_type, "bridge6")) {
      double f = card_param(deck, c, "f");
      if (isnan(f)) f = param_default(o, "f");
      if (f > 0 && isnan(*fac)) *fac = f;
    }
  }
  nl_deck_free(deck);
  return 0;
}

#define COMPARE_GRID 200 /* output points per averaging window, at least */

static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static char *cat(const char *a, const char *b) {
  size_t na = strlen(a), nb = strlen(b);
  char *p = malloc(na + nb + 1);
  if (p) {
    memcpy(p, a, na);
    memcpy(p + na, b, nb + 1);
  }
  return p;
}

/* Cumulative trapezoidal integral of column v: S[p] = integral from t[0]. */
static void cumulate(const raw_file *f, int v, double *S) {
  S[0] = 0;
  for (long p = 1; p < f->npoints; p++)
    S[p] = S[p - 1] + 0.5 * (raw_at(f, p, 0) - raw_at(f, p - 1, 0)) *
                          (raw_at(f, p, v) + raw_at(f, p - 1, v));
}

/* Integral from t[0] to t of the piecewise-linear column v (S from cumulate);
 * *hint: a point index at or before t, advanced monotonically. */
static double integral_to(const raw_file *f, int v, const double *S, double t, long *hint) {
  long p = *hint;
  while (p + 1 < f->npoints - 1 && raw_at(f, p + 1, 0) <= t) p++;
  while (p > 0 && raw_at(f, p, 0) > t) p--;
  *hint = p;
  double t0 = raw_at(f, p, 0), t1 = raw_at(f, p + 1, 0);
  double x0 = raw_at(f, p, v), x1 = raw_at(f, p + 1, v);
  double h = t1 - t0, s = h > 0 ? (t - t0) / h : 0;
  if (s < 0) s = 0;
  if (s > 1) s = 1;
  /* x(tau) = x0 + (x1 - x0) tau / h: integral over [t0, t0 + s h] */
  return S[p] + h * s * (x0 + 0.5 * (x1 - x0) * s);
}

/* Column v at time t, linear between points; *hint as integral_to. */
static double value_at(const raw_file *f, int v, double t, long *hint) {
  long p = *hint;
  while (p + 1 < f->npoints - 1 && raw_at(f, p + 1, 0) <= t) p++;
  while (p > 0 && raw_at(f, p, 0) > t) p--;
  *hint = p;
  double t0 = raw_at(f, p, 0), t1 = raw_at(f, p + 1, 0);
  double s = t1 > t0 ? (t - t0) / (t1 - t0) : 1;
  if (s < 0) s = 0;
  if (s > 1) s = 1;
  return raw_at(f, p, v) + s * (raw_at(f, p + 1, v) - raw_at(f, p, v));
}

/* Moving average of column v at times tg[0..ng-1] into out. */
static void window_average(const raw_file *f, int v, double T, const double *tg, long ng,
                           double *S, double *out) {
  cumulate(f, v, S);
  long ha = 0, hb = 0;
  for (long i = 0; i < ng; i++) {
    double a = integral_to(f, v, S, tg[i] - 0.5 * T, &ha);
    double b = integral_to(f, v, S, tg[i] + 0.5 * T, &hb);
    out[i] = (b - a) / T;
  }
}

/* Fundamental at frequency fac over [t0, t1] (trapezoidal): peak magnitude
 * and phase (degrees) of x = M sin(w t + phase). */
static void fundamental(const raw_file *f, int v, double fac, double t0, double t1, double *mag,
                        double *ph) {
  double w = 2 * M_PI * fac, a = 0, b = 0;
  for (long p = 1; p < f->npoints; p++) {
    double ta = raw_at(f, p - 1, 0), tb = raw_at(f, p, 0);
    if (tb <= t0 || ta >= t1) continue;
    double xa = raw_at(f, p - 1, v), xb = raw_at(f, p, v);
    double dt = tb - ta;
    a += 0.5 * dt * (xa * sin(w * ta) + xb * sin(w * tb));
    b += 0.5 * dt * (xa * cos(w * ta) + xb * cos(w * tb));
  }
  a *= 2 / (t1 - t0);
  b *= 2 / (t1 - t0);
  *mag = sqrt(a * a + b * b);
  *ph = atan2(b, a) * 180 / M_PI;
}

#define CLASS_FLOOR 0.05 /* a member's RMS floor: this fraction of its class's largest */
#define DETAILS 20       /* rows of the details table without --compare-all */

/* One compared vector (or a class member such as v(p,n)): over the window
 * centres, the mean and RMS of the difference W[sw] - W[avm], the RMS of
 * W[sw], and for the details table max, peak, ripple, fundamentals. */
typedef struct vec_metric {
  double dmean, drms, smean, srms, rel, dmax, peak, ripple, ms, ps, ma, pa;
  int ac;
} vec_metric;

/* Trapezoid-weighted mean and RMS over the grid tg[0..ng-1] of the
 * difference dif[g * stride] and the RMS of the switching sw[g * stride]. */
static void grid_stats(const double *tg, long ng, const double *sw, const double *dif, size_t stride,
                       vec_metric *m) {
  double s1 = 0, s2 = 0, d1 = 0, d2 = 0, span = tg[ng - 1] - tg[0];
  for (long g = 0; g < ng; g++) {
    double h = g + 1 < ng ? tg[g + 1] - tg[g] : 0, hp = g > 0 ? tg[g] - tg[g - 1] : 0;
    double wt = 0.5 * (h + hp), dg = dif[g * stride], sg = sw[g * stride];
    d1 += wt * dg;
    d2 += wt * dg * dg;
    s1 += wt * sg;
    s2 += wt * sg * sg;
  }
  m->dmean = d1 / span;
  m->drms = sqrt(d2 / span);
  m->smean = s1 / span;
  m->srms = sqrt(s2 / span);
  m->rel = m->srms > 0 ? m->drms / m->srms : (m->drms > 0 ? INFINITY : 0);
}

/* The compared columns (indices into va) of a class member: "v(p,n)" ->
 * *ip (p) and *in (n), "v(p)" -> *ip and *in = -1, "@nm[te]" -> *ip.
 * 0, or -1 when a node is not in both files. */
static int member_columns(const char *nm, const raw_file *fa, const int *va, int nv, int *ip, int *in) {
  char a[600], b[600];
  *in = -1;
  const char *comma = strchr(nm, ',');
  if (nm[0] == 'v' && comma) {
    snprintf(a, sizeof a, "v(%.*s)", (int)(comma - nm - 2), nm + 2);
    snprintf(b, sizeof b, "v(%.*s)", (int)(strlen(comma + 1) - 1), comma + 1);
  } else {
    snprintf(a, sizeof a, "%s", nm);
    b[0] = 0;
  }
  *ip = -1;
  for (int i = 0; i < nv; i++) {
    if (!strcasecmp(fa->names[va[i]], a)) *ip = i;
    if (b[0] && !strcasecmp(fa->names[va[i]], b)) *in = i;
  }
  return *ip < 0 || (b[0] && *in < 0) ? -1 : 0;
}

/* v with an SI prefix on unit u ("1.23 kV"); a bare number when u is "" */
static void with_unit(double v, const char *u, char *buf, size_t n) {
  static const char *const pre[] = {"p", "n", "µ", "m", "", "k", "M", "G"};
  double a = fabs(v);
  int e = a > 0 ? (int)floor(log10(a) / 3) : 0;
  if (e < -4) e = -4;
  if (e > 3) e = 3;
  if (!*u || !strcmp(u, "rad/s") || !strcmp(u, "deg")) snprintf(buf, n, "%.4g%s%s", v, *u ? " " : "", u);
  else snprintf(buf, n, "%.4g %s%s", v / pow(1000, e), pre[e + 4], u);
}

static const vec_metric *sort_vm;
static int by_rel(const void *x, const void *y) {
  double a = sort_vm[*(const int *)x].rel, b = sort_vm[*(const int *)y].rel;
  return a < b ? 1 : a > b ? -1 : *(const int *)x - *(const int *)y;
}

static double rms_of(const raw_file *f, int v, double t0, double t1) {
  raw_stats st = raw_window_stats(f, v, t0, t1);
  return st.rms;
}


/* --phasor F applies to the averaged run only: the switching run's cells
 * (a diode bridge's diodes) have no envelope form, so it takes the
 * instantaneous network, as `--fidelity switching` alone would. */
static void switching_network(ipsim_options *ro) {
  if (ro->fidelity == 1) {
    ro->phasor_cli = 1;
    ro->phasor = 0;
  }
}

int ipsim_compare(const ipsim_options *o, const ipsim_compare_opts *co, const char *prefix_opt) {
  double period = co->period, from = co->from, tol = co->tol > 0 ? co->tol : 0.01;
  deck_classes classes;
  memset(&classes, 0, sizeof classes);
  FILE *log = o->log ? o->log : stderr;
  diag d;
  diag_init(&d, log);
  d.quiet = o->quiet;
  int rc = IPSIM_EINPUT;
  char *prefix = NULL, *p_sw = NULL, *p_av = NULL, *p_cmp = NULL;
  raw_file *fs = NULL, *fa = NULL;
  out_var *vars = NULL;
  int *vs = NULL, *va = NULL;
  double *tg = NULL, *S = NULL, *ws = NULL, *wa = NULL, *row = NULL, *dall = NULL;
  out_writer *w = NULL;

  double fc = INFINITY, fac = NAN, phase = 0;
  if (deck_periods(o->deck, &fc, &phase, &fac, &classes, &d)) goto done;
  const char *why;
  double T = period;
  if (T > 0) why = "--compare-period";
  else if (isfinite(fc)) {
    T = 1 / fc;
    why = "the H-bridges' carrier period 1/fc";
  } else if (fac > 0) {
    T = 1 / (6 * fac);
    why = "the diode bridge's pulse period 1/(6 f)";
  } else {
    diag_error(&d, NULL, "%s: no hbridge or bridge6 cell to take the averaging window from: "
               "give --compare-period T", o->deck);
    goto done;
  }

  if (prefix_opt) prefix = cat(prefix_opt, "");
  else {
    prefix = cat(o->deck, "");
    char *dot = prefix ? strrchr(prefix, '.') : NULL, *slash = prefix ? strrchr(prefix, '/') : NULL;
    if (dot && (!slash || dot > slash)) *dot = 0;
  }
  p_sw = cat(prefix, "_switching.raw");
  p_av = cat(prefix, "_average.raw");
  p_cmp = cat(prefix, "_compare.raw");
  if (!prefix || !p_sw || !p_av || !p_cmp) {
    diag_error(&d, NULL, "out of memory");
    goto done;
  }

  /* the two runs */
  ipsim_result res[2];
  double cpu[2];
  const char *paths[2] = {p_sw, p_av};
  for (int r = 0; r < 2; r++) {
    ipsim_options ro = *o;
    ro.fidelity = r == 0 ? 1 : 2;
    switching_network(&ro);
    ro.out = paths[r];
    ro.ascii = 0;
    ro.stats = 0;
    ro.result = &res[r];
    /* the rawfile holds the waveform at the output grid only, and the
     * window average integrates its linear interpolation: a PWM edge
     * between two points is integrated as a ramp, an error of up to
     * vdc * h / T per edge.  A grid of T / COMPARE_GRID keeps that below
     * 0.5 % of vdc per edge (and the two edges of a pulse land at
     * unrelated places in their intervals, so the errors partly cancel) */
    ro.tstep_max = T / COMPARE_GRID;
    ro.quiet = 1; /* no progress lines; the deck's warnings once (the first run) */
    ro.no_warnings = o->no_warnings || r > 0;
    memset(&res[r], 0, sizeof res[r]);
    double c0 = cpu_now();
    int k = ipsim_run(&ro);
    cpu[r] = cpu_now() - c0;
    if (k != IPSIM_OK) {
      diag_error(&d, NULL, "the %s run failed (exit %d)", r == 0 ? "switching" : "average", k);
      rc = k;
      goto done;
    }
  }
  /* timing: when the comparison grid is finer than the deck's own output
   * step, the output dominates a small deck's time; so the speed is
   * measured by two more runs at the deck's step, their waveforms
   * discarded */
  int retimed = 0;
  if (T / COMPARE_GRID < res[0].tstep) {
    retimed = 1;
    for (int r = 0; r < 2; r++) {
      ipsim_options ro = *o;
      ro.fidelity = r == 0 ? 1 : 2;
      switching_network(&ro);
      ro.out = "/dev/null";
      ro.ascii = 0;
      ro.stats = 0;
      ro.quiet = 1;
      ro.no_warnings = 1;
      ro.result = &res[r];
      ro.tstep_max = 0;
      double c0 = cpu_now();
      int k = ipsim_run(&ro);
      cpu[r] = cpu_now() - c0;
      if (k != IPSIM_OK) {
        diag_error(&d, NULL, "the %s timing run failed (exit %d)", r == 0 ? "switching" : "average", k);
        rc = k;
        goto done;
      }
    }
  }
  rc = IPSIM_EOUTPUT;
  fs = raw_read(p_sw, &d);
  fa = raw_read(p_av, &d);
  if (!fs || !fa) goto done;
  double t0 = fmax(raw_at(fa, 0, 0), raw_at(fs, 0, 0));
  double t1 = fmin(raw_at(fa, fa->npoints - 1, 0), raw_at(fs, fs->npoints - 1, 0));
  double ga = fmax(t0 + 0.5 * T, from), gb = t1 - 0.5 * T;
  if (!(gb > ga)) {
    diag_error(&d, NULL, "nothing to compare: the run ends at %g s, the averaging window is %g s "
               "and the statistics start at %g s", t1, T, ga);
    rc = IPSIM_EINPUT;
    goto done;
  }
  /* vectors in both files */
  vs = calloc((size_t)fa->nvars, sizeof *vs);
  va = calloc((size_t)fa->nvars, sizeof *va);
  int nv = 0;
  for (int v = 1; v < fa->nvars; v++) {
    int j = raw_find(fs, fa->names[v]);
    if (j > 0) {
      va[nv] = v;
      vs[nv++] = j;
    }
  }
  /* the grid of window centres.  H-bridge decks: the carrier's peaks and
   * valleys, T/2 apart.  A moving average of PWM whose duty d(t) moves
   * by d' T within the window is not d: a window that cuts pulses
   * unevenly leaves a carrier-frequency ripple of order vdc d' T / 4 (200
   * V in netlists/hbridge_cell.cir); a window centred on a carrier
   * vertex holds symmetric pulses, so the first-order term cancels and
   * W = d vdc + O((d' T)^2).  Other decks: the averaged run's points (a
   * six-pulse ripple is periodic in T, any window removes it). */
  long ng = 0;
  int aligned = isfinite(fc) && !(period > 0);
  long cap = fa->npoints + (aligned ? (long)((gb - ga) / (0.5 * T)) + 4 : 0);
  tg = malloc((size_t)cap * sizeof *tg);
  if (tg && aligned) {
    double tc = phase / 360.0 * T; /* a carrier valley (hbridge.c: phase 0 = valley at t = 0) */
    double k0 = ceil((ga - tc) / (0.5 * T) - 1e-9);
    for (double kk = k0;; kk++) {
      double t = tc + kk * 0.5 * T;
      if (t > gb + 1e-9 * T || ng >= cap) break;
      tg[ng++] = t;
    }
  } else
    for (long p = 0; p < fa->npoints && tg; p++) {
      double t = raw_at(fa, p, 0);
      if (t >= ga - 1e-12 * T && t <= gb + 1e-12 * T) tg[ng++] = t;
    }
  long nmax = fs->npoints > fa->npoints ? fs->npoints : fa->npoints;
  S = malloc((size_t)nmax * sizeof *S);
  ws = malloc((size_t)(ng + 1) * sizeof *ws);
  if (!tg) ng = 0;
  wa = malloc((size_t)(ng + 1) * sizeof *wa);
  dall = malloc((size_t)(ng + 1) * (size_t)(3 * nv + 1) * sizeof *dall);
  vars = calloc((size_t)(3 * nv + 1), sizeof *vars);
  row = malloc((size_t)(3 * nv + 1) * sizeof *row);
  if (!vs || !va || !tg || !S || !ws || !wa || !dall || !vars || !row || ng < 2) {
    diag_error(&d, NULL, ng < 2 ? "too few output points inside the window" : "out of memory");
    goto done;
  }
  vars[0].name = "time";
  vars[0].type = "time";
  char **names = calloc((size_t)(3 * nv + 1), sizeof *names);
  if (!names) goto done;
  for (int i = 0; i < nv; i++) {
    names[3 * i + 1] = cat("avm.", fa->names[va[i]]);
    names[3 * i + 2] = cat("sw.", fa->names[va[i]]);
    names[3 * i + 3] = cat("diff.", fa->names[va[i]]);
    for (int q = 1; q <= 3; q++) {
      vars[3 * i + q].name = names[3 * i + q] ? names[3 * i + q] : "?";
      vars[3 * i + q].type = fa->types[va[i]];
    }
  }
  /* the fundamental's window: the last half of the run in whole periods */
  double ft1 = t1, ft0 = NAN;
  if (fac > 0) {
    double nper = floor(0.5 * (t1 - t0) * fac + 1e-9);
    if (nper >= 1) ft0 = ft1 - nper / fac;
  }

  FILE *out = stdout;
  size_t stride = (size_t)(3 * nv + 1);
  vec_metric *vm = calloc((size_t)nv + 1, sizeof *vm);
  if (!vm) goto done_names;
  for (int i = 0; i < nv; i++) {
    window_average(fs, vs[i], T, tg, ng, S, ws);
    window_average(fa, va[i], T, tg, ng, S, wa);
    double lo = INFINITY, hi = -INFINITY, rip_lo = INFINITY, rip_hi = -INFINITY;
    long hs = 0, ha = 0;
    for (long g = 0; g < ng; g++) {
      double dg = ws[g] - wa[g];
      if (fabs(dg) > vm[i].dmax) vm[i].dmax = fabs(dg);
      if (ws[g] < lo) lo = ws[g];
      if (ws[g] > hi) hi = ws[g];
      dall[g * stride + 3 * i + 1] = value_at(fa, va[i], tg[g], &ha);
      dall[g * stride + 3 * i + 2] = ws[g];
      dall[g * stride + 3 * i + 3] = dg;
    }
    grid_stats(tg, ng, dall + 3 * i + 2, dall + 3 * i + 3, stride, &vm[i]);
    /* ripple: the switching waveform about its window average, at every
     * point of the switching run (W interpolated between the centres) */
    for (long p = 0; p < fs->npoints; p++) {
      double t = raw_at(fs, p, 0);
      if (t < tg[0] || t > tg[ng - 1]) continue;
      while (hs + 2 < ng && tg[hs + 1] <= t) hs++;
      double s01 = tg[hs + 1] > tg[hs] ? (t - tg[hs]) / (tg[hs + 1] - tg[hs]) : 0;
      double dev = raw_at(fs, p, vs[i]) - (ws[hs] + s01 * (ws[hs + 1] - ws[hs]));
      if (dev < rip_lo) rip_lo = dev;
      if (dev > rip_hi) rip_hi = dev;
    }
    vm[i].ripple = rip_hi - rip_lo;
    vm[i].peak = fmax(fabs(hi), fabs(lo));
    vm[i].ac = 0;
    if (!isnan(ft0)) {
      fundamental(fs, vs[i], fac, ft0, ft1, &vm[i].ms, &vm[i].ps);
      fundamental(fa, va[i], fac, ft0, ft1, &vm[i].ma, &vm[i].pa);
      double r = rms_of(fs, vs[i], ft0, ft1);
      vm[i].ac = r > 0 && vm[i].ms / sqrt(2) > 0.1 * r; /* an ac vector */
    }
  }

  /* the verdict: per class, the worst member's relative difference */
  fprintf(out, "ipsim --compare %s: window T = %.6g s (%s); %s; statistics over [%.6g, %.6g] s\n",
          o->deck, T, why, aligned ? "windows centred on the carrier's peaks and valleys"
                                   : "windows centred on every output point", ga, gb);
  fprintf(out, "summary: switching minus averaged, both averaged over T; a class passes when every "
          "member is within %.3g %% (--compare-tol)\n"
          "  on the mean diff / mean (dc links, torque, dc currents), the rms diff / rms (cell "
          "outputs, ac currents)\n"
          "  or the fundamental |X1sw - X1avm| / |X1sw| (ac, when the ac frequency is known); "
          "sizes floored at %g %% of the class's largest\n", 100 * tol, 100 * CLASS_FLOOR);
  fprintf(out, "%-15s %3s  %-22s %14s %14s %9s %-5s %s\n", "class", "n", "worst", "mean diff", "rms diff",
          "rel", "on", "verdict");
  int nfail = 0, npresent = 0;
  char failed[512] = "";
  double *pw = malloc((size_t)ng * sizeof *pw), *pd = malloc((size_t)ng * sizeof *pd);
  vec_metric *cm = calloc(CLASS_MAX + (size_t)nv + 1, sizeof *cm);
  const char **cname = calloc(CLASS_MAX + (size_t)nv + 1, sizeof *cname);
  for (int cl = 0; pw && pd && cm && cname && cl < NCLASS; cl++) {
    int n = 0;
    if (cl == CL_IDC || cl == CL_IAC) { /* every current in both files; ac: mostly not dc */
      for (int i = 0; i < nv; i++)
        if ((!strncasecmp(fa->names[va[i]], "i(", 2) || strstr(fa->names[va[i]], "#branch")) &&
            (fabs(vm[i].smean) < 0.5 * vm[i].srms) == (cl == CL_IAC)) {
          cm[n] = vm[i];
          cname[n++] = fa->names[va[i]];
        }
    } else
      for (int k = 0; k < classes.n[cl]; k++) {
        /* v(p,n): the difference of the members' columns (the window
         * average is linear); @nm[te]: the column itself */
        const char *nm = classes.name[cl][k];
        int ip = -1, in = -2;
        if (member_columns(nm, fa, va, nv, &ip, &in)) continue;
        for (long g = 0; g < ng; g++) {
          const double *row_g = dall + g * stride;
          pw[g] = row_g[3 * ip + 2] - (in >= 0 ? row_g[3 * in + 2] : 0);
          pd[g] = row_g[3 * ip + 3] - (in >= 0 ? row_g[3 * in + 3] : 0);
        }
        memset(&cm[n], 0, sizeof cm[n]);
        grid_stats(tg, ng, pw, pd, 1, &cm[n]);
        cname[n++] = nm;
      }
    if (!n) continue;
    npresent++;
    /* relative to the member's own size, floored at CLASS_FLOOR of the
     * class's largest (a current near zero must not fail the class) */
    double big = 0;
    for (int k = 0; k < n; k++) big = fmax(big, class_dc[cl] ? fabs(cm[k].smean) : cm[k].srms);
    int worst = 0, fund = 0;
    for (int k = 0; k < n; k++) {
      if (class_dc[cl]) cm[k].rel = fabs(cm[k].dmean) / fmax(fabs(cm[k].smean), CLASS_FLOOR * big);
      else if (cm[k].ac) { /* |X1sw - X1avm| / |X1sw| */
        double re = cm[k].ms * cos(cm[k].ps * M_PI / 180) - cm[k].ma * cos(cm[k].pa * M_PI / 180);
        double im = cm[k].ms * sin(cm[k].ps * M_PI / 180) - cm[k].ma * sin(cm[k].pa * M_PI / 180);
        cm[k].rel = hypot(re, im) / fmax(cm[k].ms, CLASS_FLOOR * big * sqrt(2));
        fund = 1;
      } else cm[k].rel = cm[k].drms / fmax(cm[k].srms, CLASS_FLOOR * big);
      if (!(cm[k].rel <= cm[worst].rel)) worst = k;
    }
    int pass = cm[worst].rel <= tol;
    const char *q, *u;
    if (!an_vector_unit(cname[worst], &q, &u)) u = "";
    char mbuf[64], rbuf[64];
    with_unit(cm[worst].dmean, u, mbuf, sizeof mbuf);
    with_unit(cm[worst].drms, u, rbuf, sizeof rbuf);
    fprintf(out, "%-15s %3d  %-22s %14s %14s %8.3g%% %-5s %s\n", class_name[cl], n, cname[worst], mbuf,
            rbuf, 100 * cm[worst].rel, class_dc[cl] ? "mean" : fund ? "X1" : "rms", pass ? "PASS" : "FAIL");
    if (!pass) {
      nfail++;
      snprintf(failed + strlen(failed), sizeof failed - strlen(failed), "%s%s (%s %.3g %%)",
               nfail > 1 ? ", " : "", class_name[cl], cname[worst], 100 * cm[worst].rel);
    }
  }
  if (!npresent)
    fprintf(out, "verdict: none (no dc link, cell output, machine torque or current in both runs; "
            "see the details)\n");
  else if (nfail)
    fprintf(out, "verdict: FAIL at %.3g %%: %s\n", 100 * tol, failed);
  else
    fprintf(out, "verdict: PASS: every class within %.3g %%\n", 100 * tol);
  free(pw);
  free(pd);
  free(cm);
  free(cname);

  /* the details, worst first */
  int *ord = malloc((size_t)nv * sizeof *ord + 1);
  if (!ord) goto done_vm;
  for (int i = 0; i < nv; i++) ord[i] = i;
  sort_vm = vm;
  qsort(ord, (size_t)nv, sizeof *ord, by_rel);
  int shown = co->all || nv <= DETAILS ? nv : DETAILS;
  if (shown < nv)
    fprintf(out, "details: %d of %d vectors, worst relative RMS difference first (--compare-all: "
            "every one)\n", shown, nv);
  else
    fprintf(out, "details: %d vector%s, worst relative RMS difference first\n", nv, nv == 1 ? "" : "s");
  fprintf(out, "%-24s %12s %12s %12s %9s %9s %12s", "vector", "mean diff", "rms diff", "max diff",
          "rms/rms", "max/peak", "sw ripple");
  if (!isnan(ft0)) fprintf(out, " %12s %8s %12s %8s", "|X1| sw", "deg", "|X1| avm", "deg");
  fprintf(out, "\n");
  for (int k = 0; k < shown; k++) {
    const vec_metric *m = &vm[ord[k]];
    /* the max relative to the peak, not the range: a dc quantity's range
     * is its small residual ripple */
    fprintf(out, "%-24s %12.5g %12.5g %12.5g %9.3g %9.3g %12.5g", fa->names[va[ord[k]]], m->dmean, m->drms,
            m->dmax, m->srms > 0 ? m->drms / m->srms : 0.0, m->peak > 0 ? m->dmax / m->peak : 0.0,
            m->ripple);
    if (m->ac) fprintf(out, " %12.6g %8.3f %12.6g %8.3f", m->ms, m->ps, m->ma, m->pa);
    fprintf(out, "\n");
  }
  free(ord);
  for (long g = 0; g < ng; g++) dall[g * stride] = tg[g];
  int wr = 0;
  if (co->keep) {
    w = out_open(p_cmp, OUT_RAW_BINARY, fa->title ? fa->title : "", "Transient Analysis", 3 * nv + 1,
                 vars, &d);
    if (!w) goto done_vm;
    for (long g = 0; g < ng; g++)
      if (out_point(w, dall + g * stride)) break;
    wr = out_close(w, &d);
    w = NULL;
  }
  fprintf(out, "%-10s %10s %8s %10s %10s %10s\n", "run", "steps", "events", "points", "cpu s",
          "wall s");
  const char *rn[2] = {"switching", "average"};
  for (int r = 0; r < 2; r++)
    fprintf(out, "%-10s %10ld %8ld %10ld %10.3f %10.3f\n", rn[r], res[r].steps, res[r].events,
            res[r].points, cpu[r], res[r].wall);
  fprintf(out, "speed-up (cpu) %.3g x, (run wall) %.3g x, (steps) %.3g x; ",
          cpu[1] > 0 ? cpu[0] / cpu[1] : 0.0, res[1].wall > 0 ? res[0].wall / res[1].wall : 0.0,
          res[1].steps > 0 ? (double)res[0].steps / (double)res[1].steps : 0.0);
  if (co->keep) fprintf(out, "files %s %s %s\n", p_sw, p_av, p_cmp);
  else fprintf(out, "rawfiles removed (--keep-raw keeps them)\n");
  if (retimed)
    fprintf(out, "(timed by two more runs at the deck's output step %g s; the compared files "
            "are on a grid of T/%d)\n", res[0].tstep, COMPARE_GRID);
  if (nv < fa->nvars - 1 || nv < fs->nvars - 1)
    fprintf(out, "(%d vectors of the switching run and %d of the averaged run are in one run only: "
            "internal nodes of switching cells; .save the vectors to compare)\n",
            fs->nvars - 1 - nv, fa->nvars - 1 - nv);
  rc = wr ? IPSIM_EOUTPUT : IPSIM_OK;
done_vm:
  free(vm);
done_names:
  for (int i = 0; i < 3 * nv + 1; i++) free(names[i]);
  free(names);
done:
  if (w) out_close(w, &d);
  classes_free(&classes);
  if (!co->keep) { /* 130 MB for a 0.2 s deck: kept only when asked for */
    if (p_sw) unlink(p_sw);
    if (p_av) unlink(p_av);
  }
  raw_free(fs);
  raw_free(fa);
  free(vars);
  free(vs);
  free(va);
  free(tg);
  free(S);
  free(ws);
  free(wa);
  free(row);
  free(dall);
  free(prefix);
  free(p_sw);
  free(p_av);
  free(p_cmp);
  return rc;
}
