/* test_stoch.c — the stochastic analysis against closed forms: Gauss rules
 * (exactness, orthonormality), the analytic collocation case of DESIGN.md,
 * Smolyak grids, and whole decks (tests/stoch/) through ipsim_run. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stochastic/quadrature.h"
#include "stochastic/sampling.h"
#include "stochastic/smolyak.h"
#include "stochastic/stoch.h"
#include "check.h"
#include "ipsim.h"
#include "output/raw_read.h"

/* E[x^k]: uniform on [-1,1] and standard normal */
static double moment(int fam, int k) {
  if (k % 2) return 0;
  if (fam == QD_LEGENDRE) return 1.0 / (k + 1);
  double m = 1;
  for (int j = k - 1; j > 0; j -= 2) m *= j;
  return m;
}

static void rules(void) {
  for (int fam = 0; fam < 2; fam++)
    for (int n = 1; n <= 12; n++) {
      double x[12], w[12];
      CHECK(qd_gauss(fam, n, x, w) == 0, "rule %d n=%d", fam, n);
      for (int k = 0; k <= 2 * n - 1; k++) {
        double s = 0, sa = 0; /* sa: the size of the terms, for rounding */
        for (int i = 0; i < n; i++) s += w[i] * pow(x[i], k), sa += w[i] * fabs(pow(x[i], k));
        double ref = moment(fam, k);
        CHECK(fabs(s - ref) <= 1e-13 * fmax(1, sa), "fam %d n %d: E[x^%d] = %.15g, want %.15g", fam, n, k, s, ref);
      }
      for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
          double s = 0;
          for (int i = 0; i < n; i++) s += w[i] * qd_poly(fam, a, x[i]) * qd_poly(fam, b, x[i]);
          CHECK(fabs(s - (a == b)) < 1e-12, "fam %d n %d: <P%d P%d> = %g", fam, n, a, b, s);
        }
    }
  /* Legendre nodes of n = 3: 0, +-sqrt(3/5), weights (4/9, 5/18) for density 1/2 */
  double x[3], w[3];
  qd_gauss(QD_LEGENDRE, 3, x, w);
  CHECK(fabs(x[2] - sqrt(0.6)) < 1e-15 && x[1] == 0 && fabs(w[1] - 4.0 / 9) < 1e-15 &&
        fabs(w[0] - 5.0 / 18) < 1e-15, "GL3: %.17g %.17g %.17g", x[2], w[1], w[0]);
}

/* DESIGN.md: y = exp(-k t), k = 1 + 0.2 xi, xi ~ U(-1,1), t = 1 */
static void analytic(void) {
  const double mean = 0.370336880513, var = 1.823800813788e-3;
  for (int n = 3; n <= 5; n++) {
    double x[5], w[5], m = 0, v = 0;
    qd_gauss(QD_LEGENDRE, n, x, w);
    for (int i = 0; i < n; i++) m += w[i] * exp(-(1 + 0.2 * x[i]));
    for (int i = 0; i < n; i++) v += w[i] * pow(exp(-(1 + 0.2 * x[i])) - m, 2);
    CHECK(fabs(m - mean) < 1e-9, "n=%d: mean %.13g, want %.13g", n, m, mean);
    if (n >= 4) CHECK(fabs(v - var) < 1e-9 * 1e-1, "n=%d: variance %.13g, want %.13g", n, v, var);
    else CHECK(fabs(v - var) < 1e-7, "n=%d: variance %.13g, want %.13g", n, v, var);
  }
}

/* Smolyak: exact for total degree 2p, one dimension = Gauss, fewer nodes */
static void sparse(void) {
  int fam[3] = {QD_LEGENDRE, QD_HERMITE, QD_LEGENDRE};
  for (int p = 0; p <= 4; p++) {
    sg_grid g;
    CHECK(sg_sparse(3, fam, p, &g) == 0, "sparse p=%d", p);
    double wsum = 0;
    for (int j = 0; j < g.n; j++) wsum += g.w[j];
    CHECK(fabs(wsum - 1) < 1e-13, "p=%d: weights sum %g", p, wsum);
    for (int a = 0; a <= 2 * p; a++)
      for (int b = 0; a + b <= 2 * p; b++)
        for (int c = 0; a + b + c <= 2 * p; c++) {
          double s = 0;
          for (int j = 0; j < g.n; j++)
            s += g.w[j] * pow(g.x[j * 3], a) * pow(g.x[j * 3 + 1], b) * pow(g.x[j * 3 + 2], c);
          double ref = moment(fam[0], a) * moment(fam[1], b) * moment(fam[2], c);
          CHECK(fabs(s - ref) < 1e-11 * fmax(1, ref), "p=%d x^%d y^%d z^%d: %g want %g", p, a, b, c, s, ref);
        }
    sg_free(&g);
    CHECK(sg_sparse(1, fam + 1, p, &g) == 0 && g.n == p + 1, "1-D sparse = %d-point Gauss (%d)", p + 1, g.n);
    sg_free(&g);
  }
  /* the point of sparse grids: many parameters (6 at order 2: tensor 3^6 = 729) */
  int fam6[6] = {0, 0, 0, 1, 1, 1};
  sg_grid g6;
  CHECK(sg_sparse(6, fam6, 2, &g6) == 0 && g6.n < 729 / 4, "6-D order 2: %d nodes", g6.n);
  sg_free(&g6);
  CHECK(fabs(st_norm_quantile(0.975) - 1.959963984540054) < 1e-14, "quantile 0.975: %.17g",
        st_norm_quantile(0.975));
  CHECK(fabs(st_norm_quantile(1e-10) + 6.361340902404056) < 1e-12, "quantile 1e-10");
}

/* Run a deck of tests/stoch/ into dir/name.raw and read it */
static raw_file *run(const char *deck, const char *out, int jobs) {
  ipsim_options o;
  memset(&o, 0, sizeof o);
  o.deck = deck;
  o.out = out;
  o.quiet = 1;
  o.jobs = jobs;
  int rc = ipsim_run(&o);
  CHECK(rc == 0, "%s: ipsim_run returned %d", deck, rc);
  diag d;
  diag_init(&d, stderr);
  return rc ? NULL : raw_read(out, &d);
}

/* E over R ~ U(a,b) of g(R), composite Simpson (error ~1e-15 here) */
static double eu(double (*g)(double, double), double t, double a, double b) {
  int n = 4000;
  double h = (b - a) / n, s = g(a, t) + g(b, t);
  for (int i = 1; i < n; i++) s += (i % 2 ? 4 : 2) * g(a + i * h, t);
  return s * h / 3 / (b - a);
}
static double f1(double r, double t) { return (1 - exp(-r * t)) / r; }
static double f2(double r, double t) { return f1(r, t) * f1(r, t); }

static void decks(const char *dir) {
  char out[600];
  /* the analytic case through a netlist: i(L1) = 1 - exp(-k t) */
  snprintf(out, sizeof out, "%s/decay.raw", dir);
  raw_file *f = run("stoch/decay.cir", out, 1);
  if (f) {
    long p = f->npoints - 1;
    int m = raw_find(f, "mean(i(l1))"), s = raw_find(f, "std(i(l1))");
    CHECK(m > 0 && s > 0 && fabs(raw_at(f, p, 0) - 1) < 1e-15, "decay: vectors, t = %g", raw_at(f, p, 0));
    CHECK(fabs(1 - raw_at(f, p, m) - 0.370336880513) < 1e-9, "decay: mean %.13g", 1 - raw_at(f, p, m));
    CHECK(fabs(pow(raw_at(f, p, s), 2) - 1.823800813788e-3) < 1e-9, "decay: variance %.13g",
          pow(raw_at(f, p, s), 2));
    /* chaos: the variance is the sum of the squared non-constant coefficients */
    double v = 0;
    for (int k = 1; k <= 4; k++) {
      char nm[64];
      snprintf(nm, sizeof nm, "pc_%d(i(l1))", k);
      int c = raw_find(f, nm);
      CHECK(c > 0, "decay: %s", nm);
      if (c > 0) v += pow(raw_at(f, p, c), 2);
    }
    CHECK(fabs(v - pow(raw_at(f, p, s), 2)) < 1e-12, "decay: sum pc^2 %.13g vs var", v);
    CHECK(fabs(raw_at(f, p, raw_find(f, "pc_0(i(l1))")) - raw_at(f, p, m)) < 1e-15, "pc_0 = mean");
    raw_free(f);
  }
  /* RL with uniform R: mean and std of the current, closed form, 1e-6 */
  snprintf(out, sizeof out, "%s/rl.raw", dir);
  f = run("stoch/rl_uniform.cir", out, 2);
  if (f) {
    int m = raw_find(f, "mean(i(l1))"), s = raw_find(f, "std(i(l1))");
    double worst = 0;
    for (long p = 0; p < f->npoints; p++) {
      double t = raw_at(f, p, 0), em = eu(f1, t, 0.8, 1.2), es = sqrt(fmax(0, eu(f2, t, 0.8, 1.2) - em * em));
      worst = fmax(worst, fmax(fabs(raw_at(f, p, m) - em), fabs(raw_at(f, p, s) - es)));
    }
    CHECK(f->npoints == 21 && worst < 1e-6, "rl: %ld points, worst error %.3g", f->npoints, worst);
    raw_free(f);
  }
  /* two parameters on a sparse grid: i = V f(R), V ~ N(1, 0.1) independent of R */
  snprintf(out, sizeof out, "%s/two.raw", dir);
  f = run("stoch/rl_two.cir", out, 1);
  if (f) {
    int m = raw_find(f, "mean(i(l1))"), s = raw_find(f, "std(i(l1))");
    double worst = 0;
    for (long p = 0; p < f->npoints; p++) {
      double t = raw_at(f, p, 0), em = eu(f1, t, 0.8, 1.2), e2 = (1 + 0.01) * eu(f2, t, 0.8, 1.2);
      double es = sqrt(fmax(0, e2 - em * em));
      worst = fmax(worst, fmax(fabs(raw_at(f, p, m) - em), fabs(raw_at(f, p, s) - es)));
    }
    CHECK(worst < 1e-6, "two-parameter sparse grid: worst error %.3g", worst);
    raw_free(f);
  }
  /* lognormal R: E over z ~ N(0,1) of f(exp(mu + sigma z)), by Simpson on [-12, 12] */
  snprintf(out, sizeof out, "%s/logn.raw", dir);
  f = run("stoch/rl_lognormal.cir", out, 1);
  if (f) {
    int m = raw_find(f, "mean(i(l1))"), s = raw_find(f, "std(i(l1))");
    double s2 = log1p(0.01), mu = -0.5 * s2, sg = sqrt(s2), worst = 0;
    for (long p = 0; p < f->npoints; p++) {
      double t = raw_at(f, p, 0), e1 = 0, e2 = 0, h = 24.0 / 4000;
      for (int i = 0; i <= 4000; i++) {
        double z = -12 + i * h, c = (i == 0 || i == 4000 ? 1 : i % 2 ? 4 : 2) * h / 3 * exp(-z * z / 2) / 2.5066282746310002;
        double y = f1(exp(mu + sg * z), t);
        e1 += c * y;
        e2 += c * y * y;
      }
      worst = fmax(worst, fmax(fabs(raw_at(f, p, m) - e1), fabs(raw_at(f, p, s) - sqrt(fmax(0, e2 - e1 * e1)))));
    }
    CHECK(worst < 1e-6, "lognormal: worst error %.3g", worst);
    raw_free(f);
  }
  /* Monte Carlo: the exact mean and std inside the 95% intervals */
  snprintf(out, sizeof out, "%s/mc.raw", dir);
  f = run("stoch/rl_mc.cir", out, 2);
  if (f) {
    int lo = raw_find(f, "mean_lo95(i(l1))"), hi = raw_find(f, "mean_hi95(i(l1))");
    int slo = raw_find(f, "std_lo95(i(l1))"), shi = raw_find(f, "std_hi95(i(l1))");
    long p = f->npoints - 1;
    double em = eu(f1, 2, 0.8, 1.2), es = sqrt(eu(f2, 2, 0.8, 1.2) - em * em);
    CHECK(raw_at(f, p, lo) < em && em < raw_at(f, p, hi), "mc: mean %.6g not in [%.6g, %.6g]", em,
          raw_at(f, p, lo), raw_at(f, p, hi));
    CHECK(raw_at(f, p, slo) < es && es < raw_at(f, p, shi), "mc: std %.6g not in [%.6g, %.6g]", es,
          raw_at(f, p, slo), raw_at(f, p, shi));
    /* the interval is ~ 1.96 * 2 sigma / sqrt(200) wide */
    double wdt = raw_at(f, p, hi) - raw_at(f, p, lo);
    CHECK(fabs(wdt - 2 * 1.96 * es / sqrt(200.0)) < 0.2 * wdt, "mc: width %g", wdt);
    raw_free(f);
  }
}

int main(void) {
  rules();
  analytic();
  sparse();
  char dir[] = "/tmp/ipsim_test_stoch.XXXXXX";
  if (mkdtemp(dir)) {
    decks(dir);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd)) return 1;
  }
  return CHECK_SUMMARY();
}
