/* test_hydro.c — physics tests of the hydrodynamic elements (propeller.c,
 * hull.c, sea.c, wageningen.c):
 *  - every KT/KQ coefficient against the checked transcription
 *    ../../shared/data/wageningen_b_series.txt (skipped when absent);
 *  - B4-70, P/D = 1, J = 0.5: KT = 0.27103, KQ = 0.043433 within 1e-4, from
 *    the tables and from the element's thrust and torque;
 *  - the element's four-quadrant extension: finite, continuous and with an
 *    exact Jacobian over a grid of shaft and ship speeds of both signs;
 *  - ITTC-1957 CF at Re = 1e7 and 1e9;
 *  - Pierson-Moskowitz discretization: m0 and Hs within 0.5 %, the time
 *    series variance against m0, Newman's long-time mean against the
 *    spectral mean added resistance (1 %), the same seed giving the same sea;
 *  - self-propulsion at 20 kn with machines/ (two propellers balance R(U))
 *    and the delivered power at 31 kn (~100,000 hp);
 *  - Holtrop & Mennen (1982): the paper's worked example (L 205 m, 25 kn)
 *    component by component, through the formulas and through a hull card,
 *    dR/dU of both editions against finite differences, and the DDG-51
 *    (machines/ddg51_hull.lib ddg51hm, Holtrop 1984) against the calibrated
 *    curve at 20, 25 and 31 kn.
 * Runs with working directory tests/. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "circuit/ckt.h"
#include "elements/el.h"
#include "elements/holtrop.h"
#include "elements/wageningen.h"
#include "netlist/nl.h"

#include "check.h"

double el_sea_rao(const el_inst *e, double w);
double el_hull_resistance(const el_inst *e, double U);
double el_sea_mean(el_inst *e, double U, double *exact);
void el_sea_info(const el_inst *e, double *A, double *B, double *wm, int *nk, const double **w,
                 const double **amp);

typedef struct built {
  diag d;
  nl_deck *deck;
  an_settings s;
  ckt *k;
  double *y, *yp, *F;
} built;

static int build(built *b, const char *text) {
  memset(b, 0, sizeof *b);
  diag_init(&b->d, stderr);
  nl_options o = {.shape = el_card_shape};
  b->deck = nl_read_string(text, "hydro.cir", &o, &b->d);
  if (!b->deck) return -1;
  if (an_read_directives(b->deck, &b->s, &b->d)) return -1;
  b->k = an_build(b->deck, &b->s, &b->d);
  if (!b->k) return -1;
  b->y = calloc((size_t)b->k->n + 1, sizeof(double));
  b->yp = calloc((size_t)b->k->n + 1, sizeof(double));
  b->F = calloc((size_t)b->k->n + 1, sizeof(double));
  return 0;
}

static void unbuild(built *b) {
  free(b->y);
  free(b->yp);
  free(b->F);
  ckt_free(b->k);
  an_settings_free(&b->s);
  nl_deck_free(b->deck);
}

static int yi(built *b, const char *node) { return ckt_find_node(b->k, node) - 1; }

static void signals(built *b, const char *el, double t, double *out) {
  ckt_element_signals(b->k, ckt_find_element(b->k, el), t, b->y, b->yp, out);
}

/* --- B-series tables --------------------------------------------------- */

static void test_tables(void) {
  const char *path = "../../shared/data/wageningen_b_series.txt";
  FILE *f = fopen(path, "r");
  if (!f) {
    printf("SKIP: %s not found (coefficient-by-coefficient check)\n", path);
  } else {
    char line[256], tab[8];
    int nkt = 0, nkq = 0, bad = 0;
    while (fgets(line, sizeof line, f)) {
      double c;
      int s, t, u, v;
      if (line[0] == '#' || sscanf(line, "%7s %lf %d %d %d %d", tab, &c, &s, &t, &u, &v) != 6)
        continue;
      const wag_term *w = NULL;
      if (!strcmp(tab, "KT") && nkt < 39) w = &wag_kt[nkt++];
      else if (!strcmp(tab, "KQ") && nkq < 47) w = &wag_kq[nkq++];
      else bad++;
      if (w && !(w->c == c && w->s == s && w->t == t && w->u == u && w->v == v)) {
        printf("  %s term %d: ipsim %g %d %d %d %d, transcription %g %d %d %d %d\n", tab,
               !strcmp(tab, "KT") ? nkt : nkq, w->c, w->s, w->t, w->u, w->v, c, s, t, u, v);
        bad++;
      }
    }
    fclose(f);
    CHECK(nkt == 39 && nkq == 47 && bad == 0, "tables: %d KT and %d KQ terms read, %d mismatches", nkt,
          nkq, bad);
  }
  double kt = wag_KT(0.5, 1.0, 0.7, 4), kq = wag_KQ(0.5, 1.0, 0.7, 4);
  CHECK(fabs(kt - 0.27103) < 1e-4, "B4-70 P/D=1 J=0.5 KT = %.6f, want 0.27103", kt);
  CHECK(fabs(kq - 0.043433) < 1e-4, "B4-70 P/D=1 J=0.5 KQ = %.6f, want 0.043433", kq);
  printf("B4-70 P/D=1.0 J=0.5: KT = %.6f (0.27103), KQ = %.7f (0.043433)\n", kt, kq);
  /* the collapsed cubic equals the full sum */
  wag_poly p;
  wag_collapse(&p, 1.2, 0.85, 5, 0);
  double worst = 0;
  for (double J = 0; J <= 1.2; J += 0.05) {
    worst = fmax(worst, fabs(wag_eval(p.kt, J, NULL) - wag_KT(J, 1.2, 0.85, 5)));
    worst = fmax(worst, fabs(wag_eval(p.kq, J, NULL) - wag_KQ(J, 1.2, 0.85, 5)));
  }
  CHECK(worst < 1e-14, "collapsed polynomial differs from the table sum by %g", worst);
  /* the Reynolds correction is (nearly) zero at the tables' own Rn = 2e6 */
  double dkt = wag_dKT(0.5, 1.0, 0.7, 4, 2e6), dkq = wag_dKQ(0.5, 1.0, 0.7, 4, 2e6);
  CHECK(fabs(dkt) < 2e-4 && fabs(dkq) < 2e-5, "dKT(2e6) = %g, dKQ(2e6) = %g", dkt, dkq);
  /* Properties of the O&vO 1975 correction that do not depend on where its
   * coefficients were copied from: over the series' range (Z 2..7, AE/A0
   * 0.30..1.05, P/D 0.5..1.4, 0 <= J <= 0.8 P/D) it nearly vanishes at the
   * tables' own Rn = 2e6, and at higher Rn the torque falls (thinner blade
   * boundary layers, less section drag): dKQ < 0 for Rn = 1e7..1e9. */
  double mt = 0, mq = 0;
  int qpos = 0, npts = 0;
  for (int z = 2; z <= 7; z++)
    for (double ear = 0.3; ear < 1.051; ear += 0.05)
      for (double pd = 0.5; pd < 1.401; pd += 0.05)
        for (double J = 0; J <= 0.8 * pd + 1e-9; J += 0.05) {
          mt = fmax(mt, fabs(wag_dKT(J, pd, ear, z, 2e6)));
          mq = fmax(mq, fabs(wag_dKQ(J, pd, ear, z, 2e6)));
          for (double rn = 1e7; rn < 1.01e9; rn *= 10) qpos += wag_dKQ(J, pd, ear, z, rn) >= 0;
          npts++;
        }
  CHECK(mt < 1.5e-3 && mq < 2e-4, "Reynolds correction at Rn 2e6: max |dKT| %.3g, max |dKQ| %.3g", mt, mq);
  CHECK(qpos == 0, "dKQ >= 0 at high Rn at %d of %d points", qpos, 3 * npts);
  printf("O&vO Reynolds correction over %d series points: at Rn 2e6 max |dKT| %.2e, |dKQ| %.2e; "
         "dKQ < 0 at Rn 1e7..1e9 everywhere; B5-80 P/D 1.4 J 0.9 at Rn 3e8: dKT %+.5f, dKQ %+.5f\n",
         npts, mt, mq, wag_dKT(0.9, 1.4, 0.8, 5, 3e8), wag_dKQ(0.9, 1.4, 0.8, 5, 3e8));
}

/* --- propeller element ----------------------------------------------------- */

static void test_propeller(void) {
  built b;
  if (build(&b, "t\nNp s u b470\nC1 s 0 1\nC2 u 0 1\n"
                ".model b470 propeller (d=5.2 pd=1.0 ear=0.7 z=4 w=0.1 t=0.12 etab=0.98 etar=1.01)\n"
                ".tran 1 1\n")) {
    CHECK(0, "propeller deck: %s", b.d.last);
    return;
  }
  int s = yi(&b, "s"), u = yi(&b, "u");
  /* n = 2 rev/s, Va = 0.5 n D: U = Va / (1 - w) */
  double n = 2.0, D = 5.2, rho = 1025;
  b.y[s] = 2 * M_PI * n;
  b.y[u] = 0.5 * n * D / 0.9;
  double sig[9];
  signals(&b, "np", 0, sig);
  CHECK(fabs(sig[4] - 0.5) < 1e-12, "J signal %.15g", sig[4]);
  CHECK(fabs(sig[2] - 0.27103) < 1e-4 && fabs(sig[3] - 0.043433) < 1e-4,
        "element KT %.6f KQ %.6f at J = 0.5", sig[2], sig[3]);
  double T = 0.27103 * rho * n * n * pow(D, 4), Q = 0.043433 * rho * n * n * pow(D, 5);
  CHECK(fabs(sig[0] / T - 1) < 5e-4 && fabs(sig[1] / Q - 1) < 5e-4, "Tp %.0f (%.0f), Qp %.0f (%.0f)",
        sig[0], T, sig[1], Q);
  ckt_residual(b.k, 0, b.y, b.yp, b.F);
  /* F[s] (C1 adds C*0, the state constraints are separate rows) */
  CHECK(fabs(b.F[s] - 0.98 * 1.01 * sig[1]) < 1e-6 * Q, "shaft load %.3f, want etab*etar*Qp %.3f",
        b.F[s], 0.98 * 1.01 * sig[1]);
  CHECK(fabs(b.F[u] + 0.88 * sig[0]) < 1e-6 * T, "hull force %.3f, want -(1-t) Tp %.3f", b.F[u],
        -0.88 * sig[0]);
  /* Four quadrants: finite everywhere, exact Jacobian, continuity across
   * the polynomial / extension joints (small steps give small changes). */
  int nbad = 0, njac = 0, jump = 0;
  double *G = b.k->G;
  for (double om = -25; om <= 25.01; om += 2.5)
    for (double U = -16; U <= 16.01; U += 2) {
      b.y[s] = om + 0.0123;
      b.y[u] = U + 0.0071;
      ckt_residual(b.k, 0, b.y, b.yp, b.F);
      double Fs = b.F[s], Fu = b.F[u];
      if (!isfinite(Fs) || !isfinite(Fu)) nbad++;
      ckt_jacobian(b.k, 0, b.y, b.yp);
      for (int j = 0; j < 2; j++) {
        int c = j ? u : s;
        double h = 1e-6 * (1 + fabs(b.y[c])), x0 = b.y[c];
        b.y[c] = x0 + h;
        ckt_residual(b.k, 0, b.y, b.yp, b.F);
        double fs1 = b.F[s], fu1 = b.F[u];
        b.y[c] = x0 - h;
        ckt_residual(b.k, 0, b.y, b.yp, b.F);
        double ds = (fs1 - b.F[s]) / (2 * h), du = (fu1 - b.F[u]) / (2 * h);
        b.y[c] = x0;
        /* dense lookup of the analytic entries (rows s,u; column c) */
        double as = 0, au = 0;
        for (long p = b.k->colptr[c]; p < b.k->colptr[c + 1]; p++) {
          if (b.k->rowind[p] == s) as = G[p + 1];
          if (b.k->rowind[p] == u) au = G[p + 1];
        }
        if (fabs(ds - as) > 1e-5 * (fabs(as) + 1e3) || fabs(du - au) > 1e-5 * (fabs(au) + 1e3)) {
          if (njac < 4) printf("  jac om=%g U=%g col %d: %g vs %g, %g vs %g\n", b.y[s], b.y[u], j, as, ds, au, du);
          njac++;
        }
      }
    }
  CHECK(nbad == 0, "%d non-finite propeller residuals", nbad);
  CHECK(njac == 0, "%d propeller Jacobian mismatches over the four quadrants", njac);
  /* continuity around the circle at fixed radius */
  double prev = NAN, maxstep = 0, scale = 0;
  for (int i = 0; i <= 20000; i++) {
    double be = 2 * M_PI * i / 20000.0;
    b.y[s] = 2 * M_PI * (10 * cos(be)) / (0.7 * M_PI); /* x = 10 */
    b.y[u] = 10 * sin(be) * D / 0.9;
    ckt_residual(b.k, 0, b.y, b.yp, b.F);
    if (i) maxstep = fmax(maxstep, fabs(b.F[u] - prev));
    scale = fmax(scale, fabs(b.F[u]));
    prev = b.F[u];
  }
  jump = maxstep > 2e-3 * scale;
  CHECK(!jump, "thrust around the advance-angle circle jumps by %g of %g", maxstep, scale);
  /* n = 0, ship ahead: a locked screw drags (thrust < 0) */
  b.y[s] = 0;
  b.y[u] = 10;
  signals(&b, "np", 0, sig);
  CHECK(sig[0] < 0 && isfinite(sig[2]), "locked screw thrust %g (want < 0)", sig[0]);
  unbuild(&b);
}

/* --- hull -------------------------------------------------------------- */

static void test_hull(void) {
  double c1 = hyd_cf_ittc57(1e7), c2 = hyd_cf_ittc57(1e9);
  CHECK(fabs(c1 - 0.0030000) < 5e-8, "CF(1e7) = %.9f", c1);
  CHECK(fabs(c2 - 0.0015306) < 5e-8, "CF(1e9) = %.9f", c2);
  printf("ITTC-1957 CF(1e7) = %.7f, CF(1e9) = %.7f\n", c1, c2);
  built b;
  if (build(&b, "t\nNh u hm\nC1 u 0 1\n.model hm hull (l=142 s=3000 ca=0.0004)\n.tran 1 1\n")) {
    CHECK(0, "hull deck: %s", b.d.last);
    return;
  }
  int u = yi(&b, "u");
  double U = 10.2889, sig[9];
  b.y[u] = U;
  signals(&b, "nh", 0, sig);
  double re = U * 142 / 1.1883e-6, cf = hyd_cf_ittc57(re);
  CHECK(fabs(sig[1] / cf - 1) < 1e-8, "element CF %.9g vs ITTC %.9g", sig[1], cf);
  double R = 0.5 * 1025 * 3000 * U * U * (cf + sig[2] + 0.0004);
  CHECK(fabs(sig[0] / R - 1) < 1e-8, "R %.3f vs %.3f", sig[0], R);
  b.y[u] = -U;
  signals(&b, "nh", 0, sig);
  CHECK(fabs(sig[0] + R) < 1e-6 * R, "R(-U) = -R(U): %g", sig[0]);
  b.y[u] = 0;
  signals(&b, "nh", 0, sig);
  CHECK(sig[0] == 0 && isfinite(sig[1]), "R(0) = %g, CF(0) = %g", sig[0], sig[1]);
  unbuild(&b);
}

/* --- sea --------------------------------------------------------------- */

static void test_sea(void) {
  built b;
  if (build(&b, "t\nNs u ss6\nR1 u 0 1\n.include ../machines/sea_states.lib\n.tran 1 1\n")) {
    CHECK(0, "sea deck: %s", b.d.last);
    return;
  }
  el_inst *e = ckt_find_element(b.k, "ns");
  const double u20 = 10.2889; /* the sea's u0: its force there is the RAO-at-u0 force */
  b.y[yi(&b, "u")] = u20;
  double A, B, wm;
  int nk;
  const double *w, *amp;
  el_sea_info(e, &A, &B, &wm, &nk, &w, &amp);
  double g = 9.80665, hs = 5.0;
  double m0 = A / (4 * B), sig[5];
  signals(&b, "ns", 0, sig);
  CHECK(fabs(m0 - hs * hs / 16) < 1e-9 * m0, "PM m0 = A/4B = %g, want Hs^2/16", m0);
  CHECK(fabs(wm - pow(0.8 * B, 0.25)) < 1e-12 && fabs(A - 8.1e-3 * g * g) < 1e-12, "PM constants");
  CHECK(fabs(sig[3] / m0 - 1) < 0.005, "discretized m0 %.5f vs %.5f", sig[3], m0);
  CHECK(fabs(sig[4] / hs - 1) < 0.005, "discretized Hs %.4f vs %.4f", sig[4], hs);
  printf("PM Hs = 5 m: m0 %.5f m^2 (exact %.5f, %.3f%%), Hs %.4f m, wm %.4f rad/s, N = %d\n", sig[3],
         m0, 100 * (sig[3] / m0 - 1), sig[4], wm, nk);
  /* time series over one period 2pi/dw: variance of eta, mean of the force */
  double dw = w[1] - w[0], Tper = 2 * M_PI / dw;
  int ns = 40000;
  double se = 0, se2 = 0, sf = 0, fmin = INFINITY, fmax_ = -INFINITY;
  for (int i = 0; i < ns; i++) {
    double t = Tper * i / ns;
    signals(&b, "ns", t, sig);
    se += sig[2];
    se2 += sig[2] * sig[2];
    sf += sig[0];
    fmin = fmin < sig[0] ? fmin : sig[0];
    fmax_ = fmax_ > sig[0] ? fmax_ : sig[0];
  }
  double var = se2 / ns - (se / ns) * (se / ns), fmean = sf / ns;
  CHECK(fabs(var / sig[3] - 1) < 0.01, "eta variance %.5f vs m0 %.5f", var, sig[3]);
  CHECK(fabs(fmean / sig[1] - 1) < 0.01, "Newman long-time mean %.1f vs Rbar %.1f", fmean, sig[1]);
  /* spectral mean 2 int S R dw (fine quadrature) */
  double spec = 0;
  for (double x = 0.05; x < 8; x += 1e-4) spec += 2 * hyd_pm_S(x, A, B) * el_sea_rao(e, x) * 1e-4;
  CHECK(fabs(fmean / spec - 1) < 0.01, "Newman long-time mean %.1f vs spectral 2*int S R %.1f",
        fmean, spec);
  printf("sea state 6 (Hs 5 m), 20 kn: mean added resistance %.0f N (discrete), %.0f N (2 int S R),"
         " time mean %.0f N, force %.0f..%.0f N; variance of eta %.5f vs m0 %.5f; paper 331700 N "
         "(%+.1f%%)\n", sig[1], spec, fmean, fmin, fmax_, var, sig[3], 100 * (sig[1] / 331700 - 1));
  CHECK(fabs(sig[1] / 331700 - 1) < 0.15, "mean added resistance %.0f N, paper ~331700 N", sig[1]);
  /* same seed, same sea; another seed, another sea with the same mean */
  double f1, f2, f3, r3;
  signals(&b, "ns", 123.4, sig);
  f1 = sig[0];
  unbuild(&b);
  build(&b, "t\nNs u ss6\nR1 u 0 1\n.include ../machines/sea_states.lib\n.tran 1 1\n");
  b.y[yi(&b, "u")] = u20;
  signals(&b, "ns", 123.4, sig);
  f2 = sig[0];
  unbuild(&b);
  build(&b, "t\nNs u ss6 seed=7\nR1 u 0 1\n.include ../machines/sea_states.lib\n.tran 1 1\n");
  b.y[yi(&b, "u")] = u20;
  signals(&b, "ns", 123.4, sig);
  f3 = sig[0];
  r3 = sig[1];
  CHECK(f1 == f2, "same seed: %.17g vs %.17g", f1, f2);
  CHECK(f1 != f3, "different seed gives a different force");
  CHECK(fabs(r3 / fmean - 1) < 0.02, "mean does not depend on the seed: %g", r3);
  unbuild(&b);
  /* the paper's sea (sea_states.lib ss6p) */
  if (!build(&b, "t\nNs u ss6p\nR1 u 0 1\n.include ../machines/sea_states.lib\n.tran 1 1\n")) {
    b.y[yi(&b, "u")] = u20;
    signals(&b, "ns", 0, sig);
    printf("ss6p (Hs %.3f m discretized): mean added resistance %.0f N (paper 331700 N, %+.2f%%)\n",
           sig[4], sig[1], 100 * (sig[1] / 331700 - 1));
    CHECK(fabs(sig[1] / 331700 - 1) < 0.01, "ss6p mean %.0f", sig[1]);
    unbuild(&b);
  }
}


/* --- Holtrop & Mennen ---------------------------------------------------- */

/* The worked example at the end of Holtrop & Mennen (1982), 25 kn.  The
 * published numbers, as quoted from the paper's last page in the test file
 * of ydeos_hydrodynamics (tests/test_holtrop_mennen.py): 1 + k1 = 1.156,
 * CF = 0.00139, RF = 869.63 kN, c1 = 1.398, c2 = 0.7595, c5 = 0.9592,
 * m1 = -2.1274, m2 = -0.17087, lambda = 0.6513, RW = 557.11 kN, RA = 221.98 kN,
 * Rapp = 8.83 kN, RTR = 0 (FnT = 5.433 > 5), RB = 49 N (no difference marked); iE = 12.08 deg is
 * an input of the example.  Their sum is Rtotal = 1793.3 kN. */
static const hm_hull hm_example = {.year = 1982, .L = 205, .B = 32, .T = 10, .TF = 10, .vol = 37500,
                                   .cm = 0.98, .cwp = 0.75, .lcb = -0.75, .abt = 20, .hb = 4, .at = 16,
                                   .cstern = 10, .s = 7381.45, .ie = 12.08, .sapp = 50, .k2 = 1.5,
                                   .rho = 1025, .g = 9.81};

static double hm_cf(double V, double L, double nu, double *dcf) {
  double re = V * L / nu, x = log10(re) - 2;
  *dcf = -0.15 / (x * x * x) / (re * log(10.0)) * L / nu;
  return 0.075 / (x * x);
}

static void test_holtrop(void) {
  hm_const c;
  const char *msg = hm_prepare(&c, &hm_example);
  CHECK(!msg, "hm_prepare: %s", msg ? msg : "");
  double V = 25 * 1852.0 / 3600, nu = 1.18831e-6, dcf, cf = hm_cf(V, 205, nu, &dcf);
  hm_res r;
  hm_eval(&c, V, cf, dcf, &r);
  double m2 = c.c15 * c.cp * c.cp * exp(-0.1 / (r.fn * r.fn));
#define NEAR(got, want, tol, what) \
  CHECK(fabs((got) - (want)) <= (tol), "HM example %s = %.6g, published %.6g", what, (double)(got), (double)(want))
  NEAR(r.fn, 0.2868, 5e-5, "Fn");
  NEAR(c.lr, 81.385, 5e-3, "LR");
  NEAR(c.k1, 1.156, 5e-4, "1+k1");
  NEAR(cf, 0.00139, 5e-6, "CF");
  NEAR(r.rf / 1e3, 869.63, 0.9, "RF kN");
  NEAR(c.c1, 1.398, 5e-4, "c1");
  NEAR(c.c2, 0.7595, 5e-5, "c2");
  NEAR(c.c3, 0.02119, 5e-6, "c3");
  NEAR(c.c5, 0.9592, 5e-5, "c5");
  NEAR(c.c7, 0.1561, 5e-5, "c7");
  NEAR(c.m1, -2.1274, 5e-5, "m1");
  NEAR(m2, -0.17087, 2e-5, "m2");
  NEAR(c.lambda, 0.6513, 5e-5, "lambda");
  NEAR(r.rw / 1e3, 557.11, 0.6, "RW kN");
  NEAR(r.rapp / 1e3, 8.83, 0.01, "Rapp kN");
  NEAR(r.ra / 1e3, 221.98, 0.5, "RA kN");
  NEAR(r.rb, 49, 1, "RB N");
  NEAR(r.rtr, 0.0, 0.0, "RTR N");
  NEAR(r.total / 1e3, 1793.3, 1.8, "Rtotal kN");
#undef NEAR
  /* the 1984 entrance-angle estimate for the example ship (its 12.08 deg) */
  hm_hull h2 = hm_example;
  h2.ie = 0;
  hm_const c2;
  hm_prepare(&c2, &h2);
  CHECK(fabs(c2.ie - 12.08) < 0.01, "1984 iE estimate %.4f deg, example's input 12.08", c2.ie);
  printf("Holtrop-Mennen 1982 example, 25 kn: 1+k1 %.4f, RF %.2f kN, RW %.2f kN, RB %.3f kN, RTR %.2f, "
         "RA %.2f kN, Rapp %.2f kN, Rtotal %.2f kN (published 1793.3); iE estimate %.3f deg\n",
         c.k1, r.rf / 1e3, r.rw / 1e3, r.rb / 1e3, r.rtr, r.ra / 1e3, r.rapp / 1e3, r.total / 1e3, c2.ie);
  /* dRtotal/dV against central differences, both editions, away from the
   * 1984 interpolation's slope jumps at Fn 0.40 and 0.55 */
  int bad = 0;
  for (int year = 1982; year <= 1984; year += 2) {
    h2 = hm_example;
    h2.year = year;
    hm_prepare(&c2, &h2);
    for (double v = 0.05; v < 30; v += 0.37) {
      double fn = v / sqrt(9.81 * 205);
      if (fabs(fn - 0.40) < 1e-3 || fabs(fn - 0.55) < 1e-3) continue;
      double hh = 1e-6 * v, d1, d2, cfp = hm_cf(v + hh, 205, nu, &d1), cfm = hm_cf(v - hh, 205, nu, &d2);
      hm_res rp, rm, r0;
      hm_eval(&c2, v + hh, cfp, d1, &rp);
      hm_eval(&c2, v - hh, cfm, d2, &rm);
      cf = hm_cf(v, 205, nu, &dcf);
      hm_eval(&c2, v, cf, dcf, &r0);
      double fd = (rp.total - rm.total) / (2 * hh);
      if (!(fabs(fd - r0.dtotal) <= 1e-5 * fabs(fd) + 1e-3)) {
        if (bad < 4) printf("  %d v=%g dR/dV %g, FD %g\n", year, v, r0.dtotal, fd);
        bad++;
      }
    }
  }
  CHECK(bad == 0, "%d Holtrop dR/dV mismatches", bad);
  /* the hull card gives the same resistance, R(-U) = -R(U) */
  built b;
  if (build(&b, "t\nNh u hm\nC1 u 0 1\n.model hm hull (holtrop=1982 l=205 b=32 t=10 tf=10 vol=37500 cm=0.98"
                " cwp=0.75 lcb=-0.75 abt=20 hb=4 at=16 cstern=10 s=7381.45 sapp=50 k2=1.5 ie=12.08 nu=1.18831e-6"
                " g=9.81)\n.tran 1 1\n")) {
    CHECK(0, "holtrop deck: %s", b.d.last);
    return;
  }
  int u = yi(&b, "u");
  double sig[9];
  b.y[u] = V;
  signals(&b, "nh", 0, sig);
  /* the element regularizes Re (sqrt(Re^2 + 1e10)): 1e-12 relative here */
  CHECK(fabs(sig[0] / r.total - 1) < 1e-9, "hull card R %.3f vs formulas %.3f", sig[0], r.total);
  CHECK(fabs(sig[8] - c.k1) < 1e-12 && fabs(sig[7] - r.rw) < 1e-6 * r.rw, "hull card k1 %g rw %g", sig[8], sig[7]);
  b.y[u] = -V;
  signals(&b, "nh", 0, sig);
  CHECK(fabs(sig[0] + r.total) < 1e-6 * r.total, "R(-U) = %g", sig[0]);
  unbuild(&b);
  /* cb = 37500/(205 32 10) instead of vol: the same ship */
  if (!build(&b, "t\nNh u hm\nC1 u 0 1\n.model hm hull (holtrop=1982 l=205 b=32 t=10 tf=10 vol=1 cb=0.571646341"
                 " cm=0.98 cwp=0.75 lcb=-0.75 abt=20 hb=4 at=16 cstern=10 s=7381.45 sapp=50 k2=1.5 ie=12.08"
                 " nu=1.18831e-6 g=9.81)\n.tran 1 1\n")) {
    b.y[yi(&b, "u")] = V;
    signals(&b, "nh", 0, sig);
    CHECK(fabs(sig[0] / r.total - 1) < 1e-8, "hull card with cb: R %.3f vs %.3f", sig[0], r.total);
    unbuild(&b);
  }
}


/* One basis for the correlation allowance (issue 19): with hca = 0 and ca = 0
 * the appendages add exactly Rapp = q Sapp (1 + k2) CF (the worked example:
 * 8,836 N at 25 kn, where Holtrop's CA used to stay on Sapp: 10,330 N), and a
 * user's ca adds q (S + Sapp) ca, the area Holtrop's own RA uses. */
static void test_holtrop_ca(void) {
  const double V = 25 * 1852.0 / 3600, nu = 1.18831e-6, rho = 1025, S = 7381.45;
  double dcf, cf = hm_cf(V, 205, nu, &dcf), q = 0.5 * rho * V * V;
  double R[4];
  const char *var[4] = {"sapp=50 hca=0", "sapp=0 hca=0", "sapp=50 hca=0 ca=0.0004", "sapp=50 hca=1"};
  for (int i = 0; i < 4; i++) {
    char deck[700];
    snprintf(deck, sizeof deck,
             "t\nNh u hm\nC1 u 0 1\n.model hm hull (holtrop=1982 l=205 b=32 t=10 tf=10 vol=37500 "
             "cm=0.98 cwp=0.75 lcb=-0.75 abt=20 hb=4 at=16 cstern=10 s=7381.45 k2=1.5 ie=12.08 "
             "nu=1.18831e-6 g=9.81 %s)\n.tran 1 1\n", var[i]);
    built b;
    R[i] = NAN;
    if (build(&b, deck)) {
      CHECK(0, "holtrop ca deck (%s): %s", var[i], b.d.last);
      continue;
    }
    double sig[9];
    b.y[yi(&b, "u")] = V;
    signals(&b, "nh", 0, sig);
    R[i] = sig[0];
    unbuild(&b);
  }
  double rapp = q * 50 * 1.5 * cf;
  /* CF here is the plain ITTC-1957 line; the element's Re regularization is
   * 1e-12 relative at this Re */
  CHECK(fabs((R[0] - R[1]) - rapp) < 1e-6 * rapp, "hca=0: R(sapp=50) - R(sapp=0) = %.1f N, "
        "q Sapp (1+k2) CF = %.1f N", R[0] - R[1], rapp);
  CHECK(fabs((R[2] - R[0]) - q * (S + 50) * 4e-4) < 1e-6 * q * (S + 50) * 4e-4,
        "ca=0.0004 adds %.1f N, q (S + Sapp) ca = %.1f N", R[2] - R[0], q * (S + 50) * 4e-4);
  printf("  Holtrop CA basis: hca=0 appendages add %.1f N (q Sapp (1+k2) CF %.1f N); Holtrop's CA "
         "on S + Sapp %.1f N\n", R[0] - R[1], rapp, R[3] - R[0]);
}

/* The added resistance follows the ship speed (udep = 1): the interpolated
 * mean against sum A_k^2 R(w_k; U) computed directly, exact at u0, even in
 * U, its Jacobian against finite differences; udep = 0 is the RAO at u0. */
static void test_sea_speed(void) {
  built b;
  if (build(&b, "t\nNs u ss6\nR1 u 0 1\n.include ../machines/sea_states.lib\n.tran 1 1\n")) {
    CHECK(0, "sea deck: %s", b.d.last);
    return;
  }
  el_inst *e = ckt_find_element(b.k, "ns");
  double exact, m20 = el_sea_mean(e, 10.2889, &exact), worst = 0, wU = 0, worst0 = 0;
  CHECK(fabs(m20 - 301150) < 1 && fabs(m20 / exact - 1) < 1e-12, "mean at u0 %.3f, exact %.3f", m20, exact);
  for (double U = 0; U <= 18.0; U += 0.0937) {
    double m = el_sea_mean(e, U, &exact), err = fabs(m - exact) / m20;
    /* below 2 m/s STAwave-2's f1 ~ U^0.769 has an infinite slope at rest,
     * which the even C1 interpolation rounds off: reported, checked loosely */
    if (U < 2) worst0 = fmax(worst0, err);
    else if (err > worst) worst = err, wU = U;
    double mm = el_sea_mean(e, -U, NULL);
    if (mm != m) {
      CHECK(0, "mean not even in U at %g: %g vs %g", U, mm, m);
      break;
    }
  }
  CHECK(worst < 0.005, "interpolated mean differs from the direct sum by %.3g of Rbar(u0) at U = %g", worst, wU);
  CHECK(worst0 < 0.06, "interpolated mean below 2 m/s off by %.3g of Rbar(u0)", worst0);
  printf("sea state 6 mean added resistance vs speed (interpolation error <= %.2g%% of Rbar(20 kn) "
         "above 2 m/s, %.2g%% below):", 100 * worst, 100 * worst0);
  for (int kn = 0; kn <= 35; kn += 5) printf(" %d kn %.0f N;", kn, el_sea_mean(e, kn * 1852.0 / 3600, NULL));
  printf("\n");
  /* exact Jacobian (R1 adds 1 to the diagonal, in both) */
  int u = yi(&b, "u"), nbad = 0;
  for (double U = 0.3; U < 20; U += 1.13)
    for (double t = 0; t < 300; t += 61.7) {
      b.y[u] = U;
      ckt_jacobian(b.k, t, b.y, b.yp);
      double an = 0;
      for (long p = b.k->colptr[u]; p < b.k->colptr[u + 1]; p++)
        if (b.k->rowind[p] == u) an = b.k->G[p + 1];
      double h = 1e-6 * (1 + U);
      b.y[u] = U + h;
      ckt_residual(b.k, t, b.y, b.yp, b.F);
      double fp = b.F[u];
      b.y[u] = U - h;
      ckt_residual(b.k, t, b.y, b.yp, b.F);
      double fd = (fp - b.F[u]) / (2 * h);
      if (fabs(fd - an) > 1e-5 * fabs(an) + 1e-3 * 1e3) {
        if (nbad < 3) printf("  sea jac U=%g t=%g: %g vs FD %g\n", U, t, an, fd);
        nbad++;
      }
    }
  CHECK(nbad == 0, "%d sea Jacobian mismatches", nbad);
  unbuild(&b);
  /* a grid top below u0 still keeps u0 on the grid */
  if (!build(&b, "t\nNs u ss6 umax=5\nR1 u 0 1\n.include ../machines/sea_states.lib\n.tran 1 1\n")) {
    double a = el_sea_mean(ckt_find_element(b.k, "ns"), 10.2889, NULL);
    CHECK(fabs(a - m20) < 1e-9 * m20, "umax=5: mean at u0 %g, want %g", a, m20);
    unbuild(&b);
  }
  if (!build(&b, "t\nNs u ss6 udep=0\nR1 u 0 1\n.include ../machines/sea_states.lib\n.tran 1 1\n")) {
    e = ckt_find_element(b.k, "ns");
    double a = el_sea_mean(e, 0, NULL), c = el_sea_mean(e, 15, NULL);
    CHECK(a == c && fabs(a - m20) < 1e-6 * m20, "udep=0: mean %g at rest, %g at 15 m/s, %g at u0", a, c, m20);
    unbuild(&b);
  }
}

/* --- self-propulsion with the machines/ libraries -------------------------- */

static void solve_speed(built *b, double U, double *om, double *sp, double *sh) {
  int s1 = yi(b, "s1"), s2 = yi(b, "s2"), u = yi(b, "hull");
  double lo = 0.1, hi = 60;
  for (int it = 0; it < 200; it++) {
    double m = 0.5 * (lo + hi);
    b->y[s1] = b->y[s2] = m;
    b->y[u] = U;
    ckt_residual(b->k, 0, b->y, b->yp, b->F);
    if (b->F[u] > 0) lo = m; else hi = m; /* net force leaving the hull node: R - 2(1-t)T */
  }
  *om = 0.5 * (lo + hi);
  b->y[s1] = b->y[s2] = *om;
  signals(b, "np1", 0, sp);
  signals(b, "nh", 0, sh);
}

static void test_self_propulsion(void) {
  built b;
  if (build(&b, "t\nNp1 s1 hull b5\nNp2 s2 hull b5\nNh hull ddg51\nC1 s1 0 1\nC2 s2 0 1\nC3 hull 0 1\n"
                ".include ../machines/ddg51_hull.lib\n.include ../machines/propeller_b5.lib\n.tran 1 1\n")) {
    CHECK(0, "self-propulsion deck: %s", b.d.last);
    return;
  }
  double om, sp[9], sh[9];
  solve_speed(&b, 20 * 1852.0 / 3600, &om, sp, sh);
  double tded = 0.09;
  double bal = 2 * (1 - tded) * sp[0] / sh[0];
  CHECK(fabs(bal - 1) < 1e-6, "20 kn: 2(1-t)Tp / R = %.8f", bal);
  printf("20 kn self-propelled: R = %.0f N, 2(1-t)Tp = %.0f N, %.1f rpm, Qp = %.0f N m per shaft, "
         "PD = %.2f MW (paper's torque command 720609 N m)\n",
         sh[0], 2 * (1 - tded) * sp[0], sp[6], sp[1], 2 * sp[8] / 1e6);
  solve_speed(&b, 31 * 1852.0 / 3600, &om, sp, sh);
  double hp = 2 * sp[8] / 745.7;
  printf("31 kn self-propelled: R = %.0f N, PE = %.1f MW, %.1f rpm, PD = %.1f MW = %.0f hp\n", sh[0],
         sh[6] / 1e6, sp[6], 2 * sp[8] / 1e6, hp);
  CHECK(hp > 90000 && hp < 110000, "delivered power at 31 kn %.0f hp (~100000)", hp);
  /* HYDRO_CSV=path writes the power-speed curve (validation/hydro/power_speed.csv) */
  const char *csv = getenv("HYDRO_CSV");
  FILE *f = csv ? fopen(csv, "w") : NULL;
  if (f) {
    fprintf(f, "speed_kn,speed_mps,Fr,CF,CR,R_N,PE_MW,rpm,J,KT,KQ,Q_per_shaft_Nm,PD_MW,PD_hp,etaD\n");
    for (int kn = 4; kn <= 33; kn++) {
      double U = kn * 1852.0 / 3600;
      solve_speed(&b, U, &om, sp, sh);
      fprintf(f, "%d,%.4f,%.4f,%.6f,%.6f,%.0f,%.3f,%.2f,%.4f,%.4f,%.5f,%.0f,%.3f,%.0f,%.3f\n", kn, U,
              sh[5], sh[1], sh[2], sh[0], sh[6] / 1e6, sp[6], sp[4], sp[2], sp[3], sp[1],
              2 * sp[8] / 1e6, 2 * sp[8] / 745.7, sh[6] / (2 * sp[8]));
    }
    fclose(f);
  }
  unbuild(&b);
}

/* The DDG-51 (DTMB 5415 form) with Holtrop 1984 against the calibrated
 * table hull, both with the two B5-80 screws of propeller_b5.lib. */
static void test_ddg_holtrop(void) {
  const char *fmt = "t\nNp1 s1 hull b5\nNp2 s2 hull b5\nNh hull %s\nC1 s1 0 1\nC2 s2 0 1\nC3 hull 0 1\n"
                    ".include ../machines/ddg51_hull.lib\n.include ../machines/propeller_b5.lib\n.tran 1 1\n";
  char deck[512];
  built bt, bh;
  snprintf(deck, sizeof deck, fmt, "ddg51");
  if (build(&bt, deck)) {
    CHECK(0, "ddg51 deck: %s", bt.d.last);
    return;
  }
  snprintf(deck, sizeof deck, fmt, "ddg51hm");
  if (build(&bh, deck)) {
    CHECK(0, "ddg51hm deck: %s", bh.d.last);
    unbuild(&bt);
    return;
  }
  const double kn[3] = {20, 25, 31};
  double om, sp[9], sh[9], spt[9], sht[9];
  for (int i = 0; i < 3; i++) {
    double U = kn[i] * 1852.0 / 3600;
    solve_speed(&bt, U, &om, spt, sht);
    solve_speed(&bh, U, &om, sp, sh);
    double bal = 2 * (1 - 0.09) * sp[0] / sh[0];
    CHECK(fabs(bal - 1) < 1e-6, "Holtrop hull %g kn: 2(1-t)Tp / R = %.8f", kn[i], bal);
    printf("DDG-51 %2.0f kn (Fn %.3f): Holtrop 1984 R = %.0f N (1+k1 %.4f, RW %.0f N), PE = %.2f MW; "
           "calibrated R = %.0f N, PE = %.2f MW (Holtrop %+.1f%%); self-propelled: %.1f rpm, "
           "Q = %.0f N m per shaft (calibrated %.0f), PD = %.1f MW = %.0f hp (calibrated %.0f hp)\n",
           kn[i], sh[5], sh[0], sh[8], sh[7], sh[6] / 1e6, sht[0], sht[6] / 1e6, 100 * (sh[0] / sht[0] - 1),
           sp[6], sp[1], spt[1], 2 * sp[8] / 1e6, 2 * sp[8] / 745.7, 2 * spt[8] / 745.7);
  }
  CHECK(sh[8] > 1.0 && sh[8] < 1.4, "DDG-51 Holtrop 1+k1 = %.4f", sh[8]);
  /* the self-propelled speed at the paper's torque command (720,609.4 N m
   * per shaft) and at Table I's 100,000 hp, for both hulls */
  built *bb[2] = {&bt, &bh};
  double uq[2], up[2];
  for (int m = 0; m < 2; m++)
    for (int which = 0; which < 2; which++) {
      double lo = 2, hi = 25;
      for (int it = 0; it < 50; it++) {
        double mid = 0.5 * (lo + hi);
        solve_speed(bb[m], mid, &om, sp, sh);
        double v = which ? 2 * sp[8] / 745.7 - 100000 : sp[1] - 720609.4;
        if (v < 0) lo = mid; else hi = mid;
      }
      (which ? up : uq)[m] = 0.5 * (lo + hi) * 3600 / 1852;
    }
  printf("self-propelled speed at 720,609 N m per shaft: calibrated %.2f kn, Holtrop %.2f kn; "
         "at 100,000 hp delivered: calibrated %.2f kn, Holtrop %.2f kn\n", uq[0], uq[1], up[0], up[1]);
  CHECK(up[0] > 30.9 && up[0] < 31.1, "calibrated hull: 100,000 hp at %.2f kn (31)", up[0]);
  /* R(U) increases with U over 4..35 kn (no spurious hump from the cos term) */
  int nonmono = 0;
  double prev = 0;
  for (double k = 4; k <= 35; k += 0.25) {
    el_inst *e = ckt_find_element(bh.k, "nh");
    double R = el_hull_resistance(e, k * 1852.0 / 3600);
    if (!(R > prev)) nonmono++;
    prev = R;
  }
  CHECK(nonmono == 0, "Holtrop DDG-51 resistance not increasing at %d speeds", nonmono);
  const char *csv = getenv("HYDRO_HM_CSV");
  FILE *f = csv ? fopen(csv, "w") : NULL;
  if (f) {
    fprintf(f, "speed_kn,Fn,R_holtrop_N,RW_N,PE_holtrop_MW,R_calibrated_N,PE_calibrated_MW,rpm,"
               "Q_per_shaft_Nm,PD_MW,PD_hp\n");
    for (int k = 4; k <= 33; k++) {
      double U = k * 1852.0 / 3600;
      solve_speed(&bt, U, &om, spt, sht);
      solve_speed(&bh, U, &om, sp, sh);
      fprintf(f, "%d,%.4f,%.0f,%.0f,%.3f,%.0f,%.3f,%.2f,%.0f,%.3f,%.0f\n", k, sh[5], sh[0], sh[7],
              sh[6] / 1e6, sht[0], sht[6] / 1e6, sp[6], sp[1], 2 * sp[8] / 1e6, 2 * sp[8] / 745.7);
    }
    fclose(f);
  }
  unbuild(&bt);
  unbuild(&bh);
}

int main(void) {
  test_tables();
  test_propeller();
  test_hull();
  test_sea();
  test_sea_speed();
  test_self_propulsion();
  test_holtrop();
  test_holtrop_ca();
  test_ddg_holtrop();
  return CHECK_SUMMARY();
}
