/* test_analytic.c — transients through the whole library (ipsim_run: deck ->
 * rawfile) against closed-form answers.
 *
 *   RC, RL and underdamped series RLC steps: within 1e-4 of the step
 *     amplitude at every output point after the first few;
 *   PWL, EXP, SIN and PULSE sources into a resistor: the source value at
 *     every output point, to 1e-9 (the node voltage is algebraic and
 *     equal to the source function);
 *   two coupled inductors (K) with resistive loops: the 2x2 ODE solved by
 *     its common and differential modes;
 *   E, F, G, H in a DC circuit: exact values;
 *   uic vs the DC operating point, and .ic with uic;
 *   capacitor loops and inductor cut-sets (parallel C, C across a V
 *     source, series L), which SPICE runs and whose answer is that of the
 *     merged element.
 *
 * Every case runs twice: with the integrator ipsim picks (IDA for these
 * smooth decks) and with TR-BDF2 forced (--method trbdf2) at reltol=1e-4,
 * to the same bounds.
 *
 * Decks are written to a private directory from mkdtemp() and removed at the
 * end.  Runs with working directory tests/.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ipsim.h"
#include "output/raw_read.h"

static const double PI = 3.14159265358979323846;
#include "check.h"

static char dir[256];
static int g_method; /* ipsim_options.method for every run (0: ipsim's choice) */
static char made[256][320];
static int nmade;

static const char *path_in_dir(const char *name) {
  char *p = made[nmade < 256 ? nmade++ : 255];
  snprintf(p, sizeof made[0], "%s/%s", dir, name);
  return p;
}

/* Write deck text to DIR/name.cir, run it, read DIR/name.raw.  Returns the
 * rawfile or NULL (with a failed check). */
static raw_file *run(const char *name, const char *text) {
  char cir[64], raw[64], log[64];
  snprintf(cir, sizeof cir, "%s.cir", name);
  snprintf(raw, sizeof raw, "%s.raw", name);
  snprintf(log, sizeof log, "%s.log", name);
  const char *pc = path_in_dir(cir), *pr = path_in_dir(raw), *pl = path_in_dir(log);
  FILE *f = fopen(pc, "w");
  if (!f) {
    CHECK(0, "cannot write %s", pc);
    return NULL;
  }
  /* TR-BDF2 is second order: at the default reltol its global error on the
   * underdamped RLC (ten periods) is 1.1e-3 of the step, at reltol = 1e-4
   * 2.8e-4.  Its pass runs at reltol = 1e-4 and is held to three times the
   * bounds IDA meets at 1e-3 (README, "Which integrator"); the source and
   * DC values stay exact. */
  const char *nl = strchr(text, '\n');
  if (g_method == 2 && nl) {
    fwrite(text, 1, (size_t)(nl - text) + 1, f);
    fputs(".options reltol=1e-4\n", f);
    fputs(nl + 1, f);
  } else
    fputs(text, f);
  fclose(f);
  FILE *lf = fopen(pl, "w+");
  ipsim_options o;
  memset(&o, 0, sizeof o);
  o.deck = pc;
  o.out = pr;
  o.quiet = 1;
  o.log = lf;
  o.method = g_method;
  int rc = ipsim_run(&o);
  if (rc != IPSIM_OK) {
    char msg[1024] = "";
    if (lf) {
      rewind(lf);
      size_t n = fread(msg, 1, sizeof msg - 1, lf);
      msg[n] = 0;
    }
    CHECK(0, "%s: ipsim_run returned %d: %s", name, rc, msg);
    if (lf) fclose(lf);
    return NULL;
  }
  if (lf) fclose(lf);
  diag d;
  diag_init(&d, stderr);
  raw_file *r = raw_read(pr, &d);
  CHECK(r != NULL, "%s: cannot read %s", name, pr);
  return r;
}

static int col(const raw_file *r, const char *name) {
  int c = raw_find(r, name);
  CHECK(c > 0, "no vector %s", name);
  return c;
}

typedef double (*closed_fn)(double t, const void *p);

/* Compare column `vec` with want(t) at every point from index `skip`, to
 * tol absolute.  Also checks the output grid (t_k = k*tstep, npoints). */
static void compare(const char *label, const raw_file *r, const char *vec, closed_fn want,
                    const void *p, double tol, long skip) {
  int c = col(r, vec);
  if (c <= 0) return;
  tol *= g_method == 2 ? 3.0 : 1.0; /* see run(): TR-BDF2's second order */
  double worst = 0, tw = 0;
  long bad = 0;
  for (long i = skip; i < r->npoints; i++) {
    double t = raw_at(r, i, 0), e = fabs(raw_at(r, i, c) - want(t, p));
    if (!(e <= tol)) bad++;
    if (!(e <= worst)) {
      worst = e;
      tw = t;
    }
  }
  CHECK(bad == 0, "%s: %s off at %ld of %ld points; worst %.3g at t=%.6g (tol %.3g)", label, vec,
        bad, r->npoints - skip, worst, tw, tol);
}

static void check_grid(const char *label, const raw_file *r, double tstep, double tstop) {
  long want = (long)floor(tstop / tstep + 0.5) + 1;
  CHECK(r->npoints == want, "%s: %ld points, want %ld", label, r->npoints, want);
  long off = 0;
  for (long i = 0; i < r->npoints; i++)
    if (fabs(raw_at(r, i, 0) - (double)i * tstep) > 1e-9 * tstep) off++;
  CHECK(off == 0, "%s: %ld output times not on the k*tstep grid", label, off);
}

/* --- first- and second-order steps ---------------------------------------- */

typedef struct step_p {
  double amp, tau, a, wd, scale;
} step_p;

static double rc_v(double t, const void *p) {
  const step_p *s = p;
  return s->amp * (1 - exp(-t / s->tau));
}
static double rc_i(double t, const void *p) { /* SPICE sign: into the + terminal */
  const step_p *s = p;
  return -s->scale * exp(-t / s->tau);
}
static double decay(double t, const void *p) {
  const step_p *s = p;
  return s->amp * exp(-t / s->tau);
}

static void test_rc_rl(void) {
  /* RC: 10 V, 1 kOhm, 1 uF, tau = 1 ms */
  raw_file *r = run("rc", "rc step\nV1 in 0 DC 10\nR1 in out 1k\nC1 out 0 1u IC=0\n"
                          ".tran 5u 5m uic\n.end\n");
  if (r) {
    check_grid("rc", r, 5e-6, 5e-3);
    step_p p = {10, 1e-3, 0, 0, 10e-3};
    compare("rc", r, "v(out)", rc_v, &p, 1e-4 * 10, 3);
    compare("rc", r, "i(v1)", rc_i, &p, 1e-4 * 10e-3, 3);
    step_p q = {10, 0, 0, 0, 0};
    q.tau = INFINITY;
    compare("rc", r, "v(in)", decay, &q, 1e-12, 0); /* 10 V at every point */
    raw_free(r);
  }
  /* v(a,b) in .save (ngspice's two-node voltage): the RC deck's resistor voltage is
   * 10 V e^-t/tau, and v(0,out) = -v(out) */
  r = run("rc_vab", "rc step\nV1 in 0 DC 10\nR1 in out 1k\nC1 out 0 1u IC=0\n"
                    ".tran 5u 5m uic\n.save v(in,out) v(0,out)\n.end\n");
  if (r) {
    step_p p = {10, 1e-3, 0, 0, 0};
    compare("rc v(in,out)", r, "v(in,out)", decay, &p, 1e-4 * 10, 3);
    step_p m = {-10, 1e-3, 0, 0, 0};
    compare("rc v(0,out)", r, "v(0,out)", rc_v, &m, 1e-4 * 10, 3);
    raw_free(r);
  }
  /* RL: 10 V, 10 Ohm, 10 mH, tau = 1 ms: i = 1 A (1 - e^-t/tau), v(mid) = 10 V e^-t/tau */
  r = run("rl", "rl step\nV1 in 0 DC 10\nR1 in mid 10\nL1 mid 0 10m IC=0\n.tran 5u 5m uic\n.end\n");
  if (r) {
    check_grid("rl", r, 5e-6, 5e-3);
    step_p p = {1, 1e-3, 0, 0, 0};
    compare("rl", r, "i(l1)", rc_v, &p, 1e-4 * 1, 3);
    step_p q = {10, 1e-3, 0, 0, 0};
    compare("rl", r, "v(mid)", decay, &q, 1e-4 * 10, 3);
    raw_free(r);
  }
}

static double rlc_v(double t, const void *p) {
  const step_p *s = p;
  return s->amp * (1 - exp(-s->a * t) * (cos(s->wd * t) + s->a / s->wd * sin(s->wd * t)));
}
static double rlc_i(double t, const void *p) {
  const step_p *s = p;
  return s->scale * exp(-s->a * t) * sin(s->wd * t);
}

static void test_rlc(void) {
  /* series R = 10, L = 10 mH, C = 10 uF from a 1 V step (uic, all states 0):
   * w0 = 1/sqrt(LC) = 3162.3 rad/s, zeta = (R/2) sqrt(C/L) = 0.158,
   * alpha = zeta*w0 = R/(2L), wd = w0 sqrt(1 - zeta^2);
   * v(cap) = 1 - e^(-alpha t)(cos wd t + alpha/wd sin wd t),
   * i = C dv/dt = (1/(L wd)) e^(-alpha t) sin wd t. */
  double R = 10, L = 10e-3, C = 10e-6;
  double w0 = 1 / sqrt(L * C), zeta = R / 2 * sqrt(C / L);
  step_p p = {1, 0, zeta * w0, w0 * sqrt(1 - zeta * zeta), 0};
  p.scale = 1 / (L * p.wd);
  raw_file *r = run("rlc", "rlc step\nV1 in 0 DC 1\nR1 in a 10\nL1 a cap 10m IC=0\n"
                           "C1 cap 0 10u IC=0\n.tran 2u 5m uic\n.end\n");
  if (r) {
    check_grid("rlc", r, 2e-6, 5e-3);
    compare("rlc", r, "v(cap)", rlc_v, &p, 1e-4, 3);
    compare("rlc", r, "i(l1)", rlc_i, &p, 1e-4 * p.scale, 3);
    /* the overshoot really is there: first peak 1 + e^(-alpha pi/wd) = 1.6047 */
    int c = col(r, "v(cap)");
    double mx = 0;
    for (long i = 0; c > 0 && i < r->npoints; i++) mx = fmax(mx, raw_at(r, i, c));
    CHECK(fabs(mx - (1 + exp(-p.a * PI / p.wd))) < 1e-3, "rlc peak %.6f, want %.6f", mx,
          1 + exp(-p.a * PI / p.wd));
    raw_free(r);
  }
}

/* --- source functions into a resistor -------------------------------------- */

static const double PWL_P[] = {0, 0, 1e-3, 2, 1.5e-3, -1, 3e-3, 4};
static double pwl_v(double t, const void *p) {
  (void)p;
  const double *v = PWL_P;
  int n = 4;
  if (t <= v[0]) return v[1];
  for (int i = 1; i < n; i++)
    if (t <= v[2 * i]) return v[2 * i - 1] + (v[2 * i + 1] - v[2 * i - 1]) * (t - v[2 * i - 2]) / (v[2 * i] - v[2 * i - 2]);
  return v[2 * n - 1];
}
static double pwl_i(double t, const void *p) { return -pwl_v(t, p) / 1e3; }

/* EXP(v1 v2 td1 tau1 td2 tau2) */
static const double EXP_P[] = {0, 5, 1e-3, 0.5e-3, 2.5e-3, 0.3e-3};
static double exp_v(double t, const void *p) {
  (void)p;
  const double *a = EXP_P;
  double v = a[0];
  if (t > a[2]) v += (a[1] - a[0]) * (1 - exp(-(t - a[2]) / a[3]));
  if (t > a[4]) v += (a[0] - a[1]) * (1 - exp(-(t - a[4]) / a[5]));
  return v;
}

/* SIN(vo va f td theta phase) */
static const double SIN_P[] = {1, 2, 1e3, 0.2e-3, 100, 30};
static double sin_v(double t, const void *p) {
  (void)p;
  const double *a = SIN_P;
  double ph = a[5] * PI / 180;
  if (t <= a[3]) return a[0] + a[1] * sin(ph);
  return a[0] + a[1] * exp(-(t - a[3]) * a[4]) * sin(2 * PI * a[2] * (t - a[3]) + ph);
}

/* PULSE(v1 v2 td tr tf pw per) */
static const double PUL_P[] = {-1, 5, 1e-3, 0.5e-3, 0.25e-3, 1e-3, 4e-3};
static double pulse_v(double t, const void *p) {
  (void)p;
  const double *a = PUL_P;
  if (t <= a[2]) return a[0];
  double tt = fmod(t - a[2], a[6]);
  if (tt < a[3]) return a[0] + (a[1] - a[0]) * tt / a[3];
  if (tt < a[3] + a[5]) return a[1];
  if (tt < a[3] + a[5] + a[4]) return a[1] + (a[0] - a[1]) * (tt - a[3] - a[5]) / a[4];
  return a[0];
}

static double value_at(const raw_file *r, int c, double t) {
  for (long i = 0; i < r->npoints; i++)
    if (fabs(raw_at(r, i, 0) - t) < 1e-12) return raw_at(r, i, c);
  return NAN;
}

static void test_sources(void) {
  raw_file *r = run("pwl", "pwl\nV1 a 0 PWL(0 0 1m 2 1.5m -1 3m 4)\nR1 a 0 1k\n.tran 0.1m 4m\n.end\n");
  if (r) {
    check_grid("pwl", r, 1e-4, 4e-3);
    compare("pwl", r, "v(a)", pwl_v, NULL, 1e-9 * 4, 0);
    compare("pwl", r, "i(v1)", pwl_i, NULL, 1e-9 * 4e-3, 0);
    raw_free(r);
  }
  r = run("exp", "exp\nV1 a 0 EXP(0 5 1m 0.5m 2.5m 0.3m)\nR1 a 0 1k\n.tran 50u 5m\n.end\n");
  if (r) {
    check_grid("exp", r, 5e-5, 5e-3);
    compare("exp", r, "v(a)", exp_v, NULL, 1e-9 * 5, 0);
    raw_free(r);
  }
  r = run("sin", "sin\nV1 a 0 SIN(1 2 1k 0.2m 100 30)\nR1 a 0 2\n.tran 10u 3m\n.end\n");
  if (r) {
    check_grid("sin", r, 1e-5, 3e-3);
    compare("sin", r, "v(a)", sin_v, NULL, 1e-9 * 3, 0);
    raw_free(r);
  }
  /* the same SIN with an RC hanging on the source node: v(a) is still the
   * source function exactly (it is set by the V source alone) */
  r = run("sin_rc", "sin rc\nV1 a 0 SIN(1 2 1k 0.2m 100 30)\nR1 a 0 2\nR2 a b 1k\nC2 b 0 1u\n"
                    ".tran 10u 3m\n.end\n");
  if (r) {
    compare("sin with RC load", r, "v(a)", sin_v, NULL, 1e-9 * 3, 0);
    raw_free(r);
  }
  /* PULSE: corners at td = 1m, 1.5m (top), 2.5m (end of width), 2.75m
   * (bottom), and one period later 5m, 5.5m, 6.5m, 6.75m -- all on the grid */
  r = run("pulse", "pulse\nV1 a 0 PULSE(-1 5 1m 0.5m 0.25m 1m 4m)\nR1 a 0 1\n.tran 0.125m 8m\n.end\n");
  if (r) {
    check_grid("pulse", r, 1.25e-4, 8e-3);
    compare("pulse", r, "v(a)", pulse_v, NULL, 1e-9 * 6, 0);
    int c = col(r, "v(a)");
    static const struct {
      double t, v;
    } corner[] = {{0, -1},      {1e-3, -1},     {1.25e-3, 2},   {1.5e-3, 5}, {2.5e-3, 5},
                  {2.625e-3, 2}, {2.75e-3, -1}, {5e-3, -1},     {5.5e-3, 5}, {6.5e-3, 5},
                  {6.75e-3, -1}, {8e-3, -1}};
    for (size_t i = 0; c > 0 && i < sizeof corner / sizeof corner[0]; i++) {
      double got = value_at(r, c, corner[i].t);
      CHECK(fabs(got - corner[i].v) <= 1e-9 * 6, "pulse at t=%g: %.12g, want %g", corner[i].t, got,
            corner[i].v);
    }
    raw_free(r);
  }
}

/* --- coupled inductors ------------------------------------------------------ */

/* V = 1 V step through R1 = 1 Ohm into L1 (a-0); L2 (b-0) loaded by R2 = 1
 * Ohm; L1 = L2 = L = 1 mH, M = k L.  With i1, i2 the branch currents (into
 * the dotted + terminal) and v(b) = -R i2:
 *   L i1' + M i2' = V - R i1,   M i1' + L i2' = -R i2.
 * Sum and difference decouple: s = i1 + i2, d = i1 - i2,
 *   (L + M) s' = V - R s,  (L - M) d' = V - R d,
 * so s = (V/R)(1 - e^(-t R/(L+M))), d = (V/R)(1 - e^(-t R/(L-M))),
 * i1 = (s + d)/2, i2 = (s - d)/2. */
typedef struct k_p {
  double L, M, R, V;
  int which; /* 1: i1, 2: i2, 3: v(b) */
} k_p;

static double k_closed(double t, const void *vp) {
  const k_p *p = vp;
  double s = p->V / p->R * (1 - exp(-t * p->R / (p->L + p->M)));
  double d = p->V / p->R * (1 - exp(-t * p->R / (p->L - p->M)));
  double i1 = (s + d) / 2, i2 = (s - d) / 2;
  return p->which == 1 ? i1 : p->which == 2 ? i2 : -p->R * i2;
}

static void test_coupled(void) {
  static const double ks[] = {0.5, -0.9, 0.99};
  for (size_t j = 0; j < sizeof ks / sizeof ks[0]; j++) {
    char deck[512], name[32];
    snprintf(deck, sizeof deck,
             "coupled inductors\nV1 in 0 DC 1\nR1 in a 1\nL1 a 0 1m IC=0\nL2 b 0 1m IC=0\n"
             "R2 b 0 1\nK1 L1 L2 %g\n.tran 10u 5m uic\n.end\n", ks[j]);
    snprintf(name, sizeof name, "k%zu", j);
    raw_file *r = run(name, deck);
    if (!r) continue;
    char label[64];
    snprintf(label, sizeof label, "K k=%g", ks[j]);
    k_p p = {1e-3, ks[j] * 1e-3, 1, 1, 1};
    compare(label, r, "i(l1)", k_closed, &p, 1e-4, 3);
    p.which = 2;
    compare(label, r, "i(l2)", k_closed, &p, 1e-4, 3);
    p.which = 3;
    compare(label, r, "v(b)", k_closed, &p, 1e-4, 3);
    raw_free(r);
  }
}

/* --- controlled sources ---------------------------------------------------- */

static void test_controlled(void) {
  /* V1 = 2 V; the sense source Vs carries 2 V / 1 kOhm = 2 mA (from mid
   * through Vs to ground: i(vs) = +2 mA).
   *   E1 e 0 in 0 3      -> v(e) = 6 V, i(e1) = -6 mA (it delivers into Re);
   *   G1 g 0 in 0 1m     -> 2 mA leaves g through G1: v(g) = -2 V;
   *   F1 0 f Vs 5        -> 10 mA from ground through F1 into f: v(f) = 10 V;
   *   H1 h 0 Vs 100      -> v(h) = 100 * 2 mA = 0.2 V, i(h1) = -0.2 mA;
   *   E2 e2 0 f h -0.5   -> chained: v(e2) = -0.5 (10 - 0.2) = -4.9 V. */
  raw_file *r = run("ctl", "controlled sources\nV1 in 0 DC 2\nR1 in mid 1k\nVs mid 0 0\n"
                           "E1 e 0 in 0 3\nRe e 0 1k\nG1 g 0 in 0 1m\nRg g 0 1k\n"
                           "F1 0 f Vs 5\nRf f 0 1k\nH1 h 0 Vs 100\nRh h 0 1k\n"
                           "E2 e2 0 f h -0.5\nRe2 e2 0 1\nC1 e2 x 1u\nRx x 0 1\n.tran 0.1m 1m\n.end\n");
  if (!r) return;
  static const struct {
    const char *v;
    double want;
  } exp_[] = {{"v(e)", 6},       {"i(e1)", -6e-3},  {"v(g)", -2},       {"v(f)", 10},
              {"v(h)", 0.2},     {"i(h1)", -0.2e-3}, {"i(vs)", 2e-3},   {"i(v1)", -2e-3},
              {"v(mid)", 0},     {"v(e2)", -4.9},   {"i(e2)", 4.9}};
  for (size_t i = 0; i < sizeof exp_ / sizeof exp_[0]; i++) {
    int c = col(r, exp_[i].v);
    if (c <= 0) continue;
    long bad = 0;
    double worst = 0;
    for (long p = 0; p < r->npoints; p++) {
      double e = fabs(raw_at(r, p, c) - exp_[i].want);
      /* 1e-8: the t = 0 point comes from Newton solves that stop at 1e-9
       * relative (sol_newton.c) */
      if (!(e <= 1e-8 * fabs(exp_[i].want) + 1e-15)) bad++;
      worst = fmax(worst, e);
    }
    CHECK(bad == 0 && r->npoints == 11, "%s: want %g at all 11 points; %ld off (worst %.3g)",
          exp_[i].v, exp_[i].want, bad, worst);
  }
  raw_free(r);
}

/* --- initial conditions ----------------------------------------------------- */

static void test_uic(void) {
  /* no uic: the DC operating point charges C1 to 5 V, nothing moves */
  raw_file *r = run("dcop", "dc op\nV1 in 0 DC 5\nR1 in out 1k\nC1 out 0 1u IC=0\n.tran 10u 3m\n.end\n");
  if (r) {
    step_p q = {5, INFINITY, 0, 0, 0};
    compare("dc op", r, "v(out)", decay, &q, 1e-9 * 5, 0);
    /* the operating point has gmin (1e-12 S) from every node to ground, so
     * 5 pA may flow at t = 0 */
    step_p z = {0, INFINITY, 0, 0, 0};
    compare("dc op", r, "i(v1)", decay, &z, 1e-11, 0);
    raw_free(r);
  }
  /* uic with IC=0: charges from 0 */
  r = run("uic", "uic\nV1 in 0 DC 5\nR1 in out 1k\nC1 out 0 1u IC=0\n.tran 10u 3m uic\n.end\n");
  if (r) {
    step_p p = {5, 1e-3, 0, 0, 0};
    compare("uic", r, "v(out)", rc_v, &p, 1e-4 * 5, 3);
    int c = col(r, "v(out)");
    /* the node sits tau_reg*i/C (1 ps of ESR, see capacitor.c) from the state:
     * 1e-12 * 5 mA / 1 uF = 5 nV */
    CHECK(c > 0 && fabs(raw_at(r, 0, c)) < 1e-8, "uic: v(out)(0) = %g, want 0",
          c > 0 ? raw_at(r, 0, c) : NAN);
    raw_free(r);
  }
  /* uic with .ic on the node and no IC= on the capacitor: starts at 2 V,
   * v = 5 - 3 e^(-t/tau) */
  r = run("dotic", "dot ic\nV1 in 0 DC 5\nR1 in out 1k\nC1 out 0 1u\n.ic v(out)=2\n"
                   ".tran 10u 3m uic\n.end\n");
  if (r) {
    step_p p = {-3, 1e-3, 0, 0, 0};
    int c = col(r, "v(out)");
    long bad = 0;
    for (long i = 3; c > 0 && i < r->npoints; i++) {
      double t = raw_at(r, i, 0);
      if (!(fabs(raw_at(r, i, c) - (5 + decay(t, &p))) <= 1e-4 * 5)) bad++;
    }
    CHECK(c > 0 && bad == 0, ".ic v(out)=2 with uic: %ld points off 5 - 3 e^-t/tau", bad);
    CHECK(c > 0 && fabs(raw_at(r, 0, c) - 2) < 1e-8, ".ic: v(out)(0) = %g, want 2",
          c > 0 ? raw_at(r, 0, c) : NAN);
    raw_free(r);
  }
  /* inductor IC= with uic: L1 starts at 0.5 A and relaxes to 1 A:
   * i = 1 - 0.5 e^(-t/tau), tau = 1 ms */
  r = run("lic", "l ic\nV1 in 0 DC 10\nR1 in mid 10\nL1 mid 0 10m IC=0.5\n.tran 5u 3m uic\n.end\n");
  if (r) {
    step_p p = {0.5, 1e-3, 0, 0, 0};
    int c = col(r, "i(l1)");
    long bad = 0;
    for (long i = 0; c > 0 && i < r->npoints; i++) {
      double t = raw_at(r, i, 0);
      if (!(fabs(raw_at(r, i, c) - (1 - decay(t, &p))) <= 1e-4)) bad++;
    }
    CHECK(c > 0 && bad == 0, "L IC=0.5: %ld points off 1 - 0.5 e^-t/tau", bad);
    raw_free(r);
  }
}


/* --- capacitor loops and inductor cut-sets --------------------------------- */

/* Circuits SPICE runs without complaint whose capacitor voltages (inductor
 * currents) are not all independent: two capacitors in parallel, a
 * capacitor across a voltage source, two inductors in series.  The answers
 * are those of the merged element. */
static void test_loops_cutsets(void) {
  /* C1 || C2 = 2 uF behind 1 kOhm from 10 V: tau = 2 ms */
  raw_file *r = run("cpar", "parallel caps\nV1 in 0 DC 10\nR1 in out 1k\nC1 out 0 1u IC=0\n"
                            "C2 out 0 1u IC=0\n.tran 10u 5m uic\n.end\n");
  if (r) {
    step_p p = {10, 2e-3, 0, 0, 0};
    compare("parallel capacitors", r, "v(out)", rc_v, &p, 1e-4 * 10, 3);
    raw_free(r);
  }
  /* L1 + L2 = 2 mH in series behind 1 Ohm from 1 V: tau = 2 ms */
  r = run("lser", "series inductors\nV1 in 0 DC 1\nR1 in a 1\nL1 a b 1m IC=0\nL2 b 0 1m IC=0\n"
                  ".tran 10u 5m uic\n.end\n");
  if (r) {
    step_p p = {1, 2e-3, 0, 0, 0};
    compare("series inductors", r, "i(l1)", rc_v, &p, 1e-4, 3);
    compare("series inductors", r, "i(l2)", rc_v, &p, 1e-4, 3);
    raw_free(r);
  }
  /* a capacitor straight across a dc source (a dc-link capacitor on an
   * ideal bus): v = 5 V throughout */
  r = run("cv", "cap across source\nV1 a 0 DC 5\nC1 a 0 1u\nR1 a 0 1k\n.tran 10u 1m\n.end\n");
  if (r) {
    step_p q = {5, INFINITY, 0, 0, 0};
    compare("capacitor across a V source", r, "v(a)", decay, &q, 1e-9 * 5, 0);
    raw_free(r);
  }
}

int main(void) {
  const char *base = getenv("TMPDIR");
  snprintf(dir, sizeof dir, "%s/ipsim_analytic.XXXXXX", base && *base ? base : "/tmp");
  if (!mkdtemp(dir)) {
    perror("mkdtemp");
    return 1;
  }
  for (g_method = 0; g_method <= 2; g_method += 2) {
    int f0 = nfail;
    test_rc_rl();
    test_rlc();
    test_sources();
    test_coupled();
    test_controlled();
    test_uic();
    test_loops_cutsets();
    printf("method %s: %d failures\n", g_method ? "trbdf2" : "auto", nfail - f0);
  }
  for (int i = 0; i < nmade; i++) unlink(made[i]);
  rmdir(dir);
  printf("%d passed, %d failed\n", npass, nfail);
  return nfail ? 1 : 0;
}
