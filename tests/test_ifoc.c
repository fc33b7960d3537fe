/* test_ifoc.c — the field-oriented drive controller (src/elements/ifoc.c,
 * ifoc_law.c) against independent answers, through whole ipsim runs:
 *   1. torque limiter: a Te* step held by a source; the limiter output
 *      against its closed form (slew-limited ramp, then exponential with
 *      the gain K), and the magnitude limit Te,lim;
 *   2. theta_e: at a held speed and zero torque, cos/sin against
 *      cos(we t), sin(we t) with we = (P/2) wm (phase error);
 *   3. current regulator on an ideal inverter (E sources) and an uncoupled
 *      RL plant: every rail's measured iqs, ids reach the commands, the
 *      zero sequence / second plane stay at zero, and the phase-1 current
 *      is the inverse Park of the commands;
 *   3b. the regulator's step response against the closed-form PI + RL loop
 *       (z axis; x/y with rail 1's inductance four times the others'),
 *       and 3c. the slip gain over nine rotor time constants (issue 19);
 *   4. the 15-phase drive (netlists/drive15.cir, cells averaged, diodes
 *      switching): the torque follows a command step within 2 % at steady
 *      state with the rise set by the slew limit, the rotor flux stays at
 *      lambda_dr* within 2 %, the dc links stay bounded;
 *   5. the same with rail 3 out (drive15_rail_out.cir): two rails carry the
 *      torque, 1.5 x the current each, rail 3 none.
 * Runs with working directory tests/. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ipsim.h"
#include "output/raw_read.h"

#include "check.h"

static char dir[256], libdir[512];

static int run_text(const char *name, const char *text, int fidelity, raw_file **out) {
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
  o.fidelity = fidelity;
  int rc = ipsim_run(&o);
  if (rc != IPSIM_OK && lf) {
    rewind(lf);
    char buf[2000];
    size_t n = fread(buf, 1, sizeof buf - 1, lf);
    buf[n] = 0;
    printf("  %s: %s\n", name, buf);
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

/* value of column c at time t (linear interpolation) */
static double at(const raw_file *r, int c, double t) {
  for (long p = 1; p < r->npoints; p++) {
    double ta = raw_at(r, p - 1, 0), tb = raw_at(r, p, 0);
    if (tb >= t) {
      double a = raw_at(r, p - 1, c), b = raw_at(r, p, c);
      return tb > ta ? a + (b - a) * (t - ta) / (tb - ta) : b;
    }
  }
  return raw_at(r, r->npoints - 1, c);
}

/* mean, min, max of column c over [t0, t1] (trapezoidal mean) */
static void stats(const raw_file *r, int c, double t0, double t1, double *avg, double *mn,
                  double *mx) {
  double s = 0, T = 0, lo = INFINITY, hi = -INFINITY;
  for (long p = 1; p < r->npoints; p++) {
    double ta = raw_at(r, p - 1, 0), tb = raw_at(r, p, 0);
    if (ta < t0 - 1e-12 || tb > t1 + 1e-12) continue;
    double a = raw_at(r, p - 1, c), b = raw_at(r, p, c);
    s += 0.5 * (tb - ta) * (a + b);
    T += tb - ta;
    lo = fmin(lo, fmin(a, b));
    hi = fmax(hi, fmax(a, b));
  }
  if (avg) *avg = T > 0 ? s / T : NAN;
  if (mn) *mn = lo;
  if (mx) *mx = hi;
}

/* first time after t0 at which column c crosses level v upward */
static double crossing(const raw_file *r, int c, double t0, double v) {
  for (long p = 1; p < r->npoints; p++) {
    double ta = raw_at(r, p - 1, 0), tb = raw_at(r, p, 0);
    if (ta < t0) continue;
    double a = raw_at(r, p - 1, c), b = raw_at(r, p, c);
    if (a < v && b >= v) return ta + (tb - ta) * (v - a) / (b - a);
  }
  return NAN;
}

/* An ideal inverter (phase k voltage = d_k * 5618 V) on an RL plant, the
 * controller sensing the inductors (isense=l); tcmd and wrm given. */
static double rl_rail1_l = 6.79e-3; /* rail 1's phase inductance (3b: unbalanced) */
static char *rl_deck(const char *title, const char *vt, double wrm, const char *extra,
                     const char *tran) {
  size_t cap = 16000;
  char *s = malloc(cap);
  int n = snprintf(s, cap,
                   "%s\n.include %s/ifoc19mw.lib\nVt tc 0 %s\nVw w 0 %g\n"
                   "Vd1 p1 0 5618\nVd2 p2 0 5618\nVd3 p3 0 5618\n"
                   "N1 tc w p1 0 p2 0 p3 0 d1 d2 d3 d4 d5 d6 d7 d8 d9 d10 d11 d12 d13 d14 d15 "
                   "ifoc19mw isense=l %s\n",
                   title, libdir, vt, wrm, extra);
  for (int k = 1; k <= 15; k++) /* rail 1 feeds phases 1, 4, ..., 13 */
    n += snprintf(s + n, cap - n, "E%d x%d 0 d%d 0 5618\nR%d x%d y%d 0.122\nL%d y%d 0 %.9g\n", k,
                  k, k, k, k, k, k, k, (k - 1) % 3 == 0 ? rl_rail1_l : 6.79e-3);
  snprintf(s + n, cap - n, "%s\n.end\n", tran);
  return s;
}

/* 1. the torque limiter's output: per rail T* = Te* / 3; slope Te,slew while
 * K (T* - T^) > Te,slew, then T* - (slew/K) exp(-K (t - t1)). */
static void test_limiter(void) {
  const double slew = 4.03e6, K = 100, tlim = 403e3;
  const double Ts[2] = {600e3, 1.5e6}; /* per rail 200 kN m; 500 kN m > Te,lim */
  for (int c = 0; c < 2; c++) {
    char vt[64];
    snprintf(vt, sizeof vt, "PWL(0 0 1u %g)", Ts[c]);
    char *d = rl_deck("limiter", vt, 0, "",
                      ".tran 0.2m 0.25 uic\n.save @n1[that1] @n1[that2] @n1[that3] @n1[tstar1]");
    raw_file *r = NULL;
    CHECK(run_text("ifoc_limiter", d, 0, &r) == IPSIM_OK && r, "limiter deck runs");
    free(d);
    if (!r) continue;
    int c1 = col(r, "@n1[that1]"), c3 = col(r, "@n1[that3]"), cs = col(r, "@n1[tstar1]");
    double Tr = fmin(Ts[c] / 3, tlim); /* the magnitude limit acts first */
    CHECK(fabs(at(r, cs, 0.1) - Ts[c] / 3) < 1e-6 * Ts[c], "tstar1 = Te*/3: %g", at(r, cs, 0.1));
    double t1 = (Tr - slew / K) / slew;
    double worst = 0;
    for (int i = 1; i <= 40; i++) {
      double t = 0.25 * i / 40;
      double want = t < t1 ? slew * t : Tr - slew / K * exp(-K * (t - t1));
      double got = at(r, c1, t);
      worst = fmax(worst, fabs(got - want) / Tr);
      CHECK(fabs(at(r, c3, t) - got) < 1e-9 * Tr + 1e-6, "rails share equally at t=%g", t);
    }
    CHECK(worst < 2e-3, "limiter output vs closed form (T*=%g): worst error %.2e of T*", Ts[c],
          worst);
    printf("  limiter Te*=%g: T^ vs closed form, worst %.2e of %g N m; final %g\n", Ts[c], worst,
           Tr, at(r, c1, 0.25));
    raw_free(r);
  }
}

/* 1b. ton: the controller is down (states held, duties 0) until ton, then
 * the limiter ramps from 0 as in 1, shifted to ton.  abstol: the RL plant's
 * currents are all 0 until ton, so the solver's tolerance floor for
 * currents is SPICE's 1e-12 A, and the restart at ton fails its error test
 * down to h = 1.7e-10 s (the machine and cells of a real drive declare
 * their magnitudes; E sources and inductors do not). */
static void test_ton(void) {
  const double slew = 4.03e6, ton = 0.05;
  char *d = rl_deck("ton", "PWL(0 0 1u 600k)", 0, "ton=0.05",
                    ".options abstol=1e-6\n.tran 0.2m 0.1 uic\n.save @n1[that1] v(d1) v(d7) i(l1)");
  raw_file *r = NULL;
  CHECK(run_text("ifoc_ton", d, 0, &r) == IPSIM_OK && r, "ton deck runs");
  free(d);
  if (!r) return;
  int ct = col(r, "@n1[that1]"), cd = col(r, "v(d1)"), ci = col(r, "i(l1)");
  double lo, hi, ilo, ihi;
  stats(r, cd, 0, ton - 1e-3, NULL, &lo, &hi);
  stats(r, ci, 0, ton - 1e-3, NULL, &ilo, &ihi);
  CHECK(lo == 0 && hi == 0 && ilo == 0 && ihi == 0, "down until ton: duty in [%g, %g], current in [%g, %g]",
        lo, hi, ilo, ihi);
  CHECK(fabs(at(r, ct, 0.04)) < 1e-9, "limiter held at 0 before ton: %g", at(r, ct, 0.04));
  for (int i = 1; i <= 4; i++) {
    double t = ton + 0.002 * i, want = slew * (t - ton);
    CHECK(fabs(at(r, ct, t) - want) < 1e-3 * want, "after ton: T^(%g) = %g, want %g", t,
          at(r, ct, t), want);
  }
  stats(r, ci, 0.09, 0.1, NULL, &ilo, &ihi);
  CHECK(ihi - ilo > 10, "after ton the phase current flows: [%g, %g] A", ilo, ihi);
  printf("  ton = %g s: duty and current 0 before, T^(%g) = %g N m (slew ramp %g)\n", ton,
         ton + 0.008, at(r, ct, ton + 0.008), slew * 0.008);
  raw_free(r);
}

/* 2. theta_e: we = (P/2) wm exactly when Te* = 0 (no slip).  theta_e' = we
 * is integrated exactly by BDF at constant we; what is left is the DC pin
 * -1e-6 sin theta_e (ifoc_law.c), a periodic retard of at most 2e-6/we =
 * 2.2e-8 rad here (the cos/sin oscillator it replaced: 5.9e-5 rad) */
static void test_oscillator(void) {
  const double wm = 15, we = 6 * wm, T = 0.5;
  char *d = rl_deck("oscillator", "0", wm, "",
                    ".tran 0.1m 0.5 uic\n.save @n1[cos] @n1[sin] @n1[we] @n1[ws]");
  raw_file *r = NULL;
  CHECK(run_text("ifoc_osc", d, 0, &r) == IPSIM_OK && r, "oscillator deck runs");
  free(d);
  if (!r) return;
  int cc = col(r, "@n1[cos]"), cs = col(r, "@n1[sin]"), cw = col(r, "@n1[we]");
  CHECK(fabs(at(r, cw, 0.3) - we) < 1e-9, "we = (P/2) wm = %g: %g", we, at(r, cw, 0.3));
  double worst = 0;
  for (long p = 0; p < r->npoints; p++) {
    double t = raw_at(r, p, 0), c = raw_at(r, p, cc), s = raw_at(r, p, cs);
    /* phase error: angle of (c + j s) e^{-j we t} */
    double e = atan2(s * cos(we * t) - c * sin(we * t), c * cos(we * t) + s * sin(we * t));
    worst = fmax(worst, fabs(e));
  }
  CHECK(worst < 1e-6, "theta_e phase error over %g s (%g cycles) %.2e rad", T, we * T / 2 / M_PI,
        worst);
  printf("  theta_e: we = %g rad/s, worst phase error over %.1f cycles %.2e rad\n", we,
         we * T / 2 / M_PI, worst);
  raw_free(r);
}

/* 3. the regulator on the RL plant, rail 3 out or not */
static void test_regulator(void) {
  const double lam = 44, lm = 0.145, Lr = 0.15262, kt = 2.5 * 6 * lm / Lr;
  const double Tt = 300e3;
  for (int out = 0; out < 2; out++) {
    char vt[64];
    snprintf(vt, sizeof vt, "PWL(0 0 1u %g)", Tt);
    char *d = rl_deck("regulator", vt, 2, out ? "en3=0" : "",
                      ".tran 0.2m 0.6 uic\n.save @n1[iqs1] @n1[ids1] @n1[iqs2] @n1[ids2] @n1[iqs3] "
                      "@n1[ids3] @n1[iqsref1] @n1[idsref1] @n1[i01] @n1[ia2] @n1[ib3] "
                      "@n1[cos] @n1[sin] i(l1) i(l3)");
    raw_file *r = NULL;
    CHECK(run_text("ifoc_reg", d, 0, &r) == IPSIM_OK && r, "regulator deck runs");
    free(d);
    if (!r) continue;
    double n = out ? 2 : 3;
    double iq_want = Tt / n / (kt * lam), id_want = 3 * lam / (n * lm);
    double t = 0.6;
    CHECK(fabs(at(r, col(r, "@n1[iqsref1]"), t) - iq_want) < 1e-9 * iq_want, "iqs* = %g",
          iq_want);
    CHECK(fabs(at(r, col(r, "@n1[idsref1]"), t) - id_want) < 1e-9 * id_want, "ids* = %g",
          id_want);
    const char *q[3] = {"@n1[iqs1]", "@n1[iqs2]", "@n1[iqs3]"};
    const char *dd[3] = {"@n1[ids1]", "@n1[ids2]", "@n1[ids3]"};
    for (int j = 0; j < 3; j++) {
      double wq = out && j == 2 ? 0 : iq_want, wd = out && j == 2 ? 0 : id_want;
      double gq = at(r, col(r, q[j]), t), gd = at(r, col(r, dd[j]), t);
      /* rail 3 out: its cells are still E sources here (duty 0), so it
       * carries what the plant drives through 0 V: nothing */
      CHECK(fabs(gq - wq) < 5e-3 * iq_want, "rail %d iqs %g, want %g", j + 1, gq, wq);
      CHECK(fabs(gd - wd) < 5e-3 * id_want, "rail %d ids %g, want %g", j + 1, gd, wd);
    }
    double i0 = at(r, col(r, "@n1[i01]"), t), ia = at(r, col(r, "@n1[ia2]"), t),
           ib = at(r, col(r, "@n1[ib3]"), t);
    CHECK(fabs(i0) < 1e-3 && fabs(ia) < 1e-3 && fabs(ib) < 1e-3, "0/alpha/beta at zero: %g %g %g",
          i0, ia, ib);
    /* phase 1 current = inverse Park of the rail-1 commands at theta_e:
     * i1 = iqs cos(theta) + ids sin(theta) (phase 1's axis at 0) */
    double c = at(r, col(r, "@n1[cos]"), t), s = at(r, col(r, "@n1[sin]"), t);
    double i1 = at(r, col(r, "i(l1)"), t), want = iq_want * c + id_want * s;
    CHECK(fabs(i1 - want) < 5e-3 * hypot(iq_want, id_want), "i(l1) %g, inverse Park %g", i1, want);
    printf("  regulator (%s): iqs1 %.3f (want %.3f), ids1 %.3f (want %.3f), i(l1) %.3f vs %.3f\n",
           out ? "rail 3 out" : "3 rails", at(r, col(r, q[0]), t), iq_want,
           at(r, col(r, dd[0]), t), id_want, i1, want);
    raw_free(r);
  }
}

/* 3b. the current regulator's dynamics, not only its steady state (issue
 * 19: every Kp/Ki scaled by 1.1 passed all tests).  The RL deck at rest
 * (wrm = 0, Te* = 0: we = ws = 0, theta_e held at 0, so the synchronous
 * frame is the stationary one and the axes do not couple), lambda_dr* = 1 V s
 * so that the ids* step at t = 0 (3 lambda/(3 Lm) = 6.9 A a rail) stays far
 * from the duty clamp.  Balanced rails: only the z axis carries it, and the
 * loop is linear:
 *   tau ef' = (i* - i) - ef,   xi' = Ki ef,   L i' = Kp ef + xi + rs^ i* - R i
 * (ef the low-passed error, xi the integrator, rs^ i* the regulator's
 * feed-forward with its resistance estimate rs^).  Its step response from
 * rest, integrated here by RK4 (10 or 100 ns steps), must match ids of rail 1: within
 * 0.3 % of i* over the first 5 ms with rs^ = R (the proportional path); and
 * with rs^ = 0 (the integrator must supply R i*, at the rate Ki/Kp) the
 * residual error i* - i from 10 ms to 0.3 s within 0.3 % of its largest
 * value (it is only 0.2 % of i*: Kp >> R).  The same decks with Kpz, resp.
 * Kiz, scaled by 1.1 must miss by more than 1 % (the check can fail). */
static double pi_rl_step(double kp, double ki, double tau, double rsc, double R, double L,
                         double istar, double t) {
  /* h far below the fastest time constant (tau = 0.2 ms): RK4's error is
   * (h/tau)^4, nothing at these steps */
  double y[3] = {0, 0, 0}, h = t > 0.01 ? 1e-7 : 1e-8; /* i, ef, xi */
  long n = (long)(t / h + 0.5);
  h = t / (double)n;
  for (long s = 0; s < n; s++) {
    double k[4][3], z[3];
    for (int st = 0; st < 4; st++) {
      double c = st == 0 ? 0 : st == 3 ? 1 : 0.5;
      for (int j = 0; j < 3; j++) z[j] = y[j] + (st ? c * h * k[st - 1][j] : 0);
      k[st][0] = (kp * z[1] + z[2] + rsc * istar - R * z[0]) / L;
      k[st][1] = ((istar - z[0]) - z[1]) / tau;
      k[st][2] = ki * z[1];
    }
    for (int j = 0; j < 3; j++) y[j] += h / 6 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
  }
  return y[0];
}

static void test_regulator_step(void) {
  const double kpz = 61.65, kiz = 504.9, tauz = 0.2e-3, R = 0.122, L = 6.79e-3;
  const double istar = 3 * 1.0 / (3 * 0.145);
  static const struct {
    const char *extra, *tran;
    double rsc, t[6];
    int mut; /* 0 tuned, 1 the mutation this case must reveal */
  } cs[4] = {
      {"lambda=1", ".tran 10u 5m uic", 0.122, {0.1e-3, 0.25e-3, 0.5e-3, 1e-3, 2e-3, 5e-3}, 0},
      {"lambda=1 kpz=67.815", ".tran 10u 5m uic", 0.122, {0.1e-3, 0.25e-3, 0.5e-3, 1e-3, 2e-3, 5e-3}, 1},
      {"lambda=1 rs=0", ".tran 1m 0.3 uic", 0, {0.01, 0.03, 0.06, 0.1, 0.2, 0.3}, 0},
      {"lambda=1 rs=0 kiz=555.39", ".tran 1m 0.3 uic", 0, {0.01, 0.03, 0.06, 0.1, 0.2, 0.3}, 1}};
  double worst[4] = {0, 0, 0, 0};
  for (int v = 0; v < 4; v++) {
    char tran[200];
    snprintf(tran, sizeof tran, "%s\n.options reltol=1e-6\n.save @n1[ids1] @n1[idsref1]", cs[v].tran);
    char *d = rl_deck("regulator step", "0", 0, cs[v].extra, tran);
    raw_file *r = NULL;
    CHECK(run_text("ifoc_step", d, 0, &r) == IPSIM_OK && r, "regulator step deck runs (%s)",
          cs[v].extra);
    free(d);
    if (!r) continue;
    if (v == 0)
      CHECK(fabs(at(r, col(r, "@n1[idsref1]"), 1e-3) - istar) < 1e-9 * istar, "ids* = %g", istar);
    /* rs^ = 0: the integrator's work is in the residual error (0.2 % of
     * i*, with Kp >> R), so that is what is compared, relative to its size */
    double emax = 0;
    for (int i = 0; cs[v].rsc == 0 && i < 6; i++)
      emax = fmax(emax, fabs(istar - pi_rl_step(kpz, kiz, tauz, 0, R, L, istar, cs[v].t[i])));
    for (int i = 0; i < 6; i++) {
      double want = pi_rl_step(kpz, kiz, tauz, cs[v].rsc, R, L, istar, cs[v].t[i]);
      double got = at(r, col(r, "@n1[ids1]"), cs[v].t[i]);
      worst[v] = fmax(worst[v], fabs(got - want) / (cs[v].rsc == 0 ? emax : istar));
      if (!cs[v].mut)
        printf("  regulator step (rs^ = %g): ids1(%g ms) = %.5f A, closed form %.5f A\n",
               cs[v].rsc, 1e3 * cs[v].t[i], got, want);
    }
    raw_free(r);
    if (cs[v].mut)
      CHECK(worst[v] > 1e-2, "%s must show: %.3g of i*", cs[v].extra, worst[v]);
    else
      CHECK(worst[v] < 3e-3, "ids1 step (%s) off the PI+RL closed form by %.3g of i*", cs[v].extra,
            worst[v]);
  }
  printf("  regulator step: worst %.2e of i* (Kpz x1.1: %.2e); rs^ = 0: %.2e of the residual "
         "error (Kiz x1.1: %.2e)\n", worst[0], worst[1], worst[2], worst[3]);
}

/* 3b'. the x/y regulator (Kpx = Kpy, Kix = Kiy): rail 1's phases get four
 * times the inductance, so the rails answer the same ids* step differently and
 * the x, y axes (the rails' differences) carry error.  Per rail j (d axis,
 * we = 0), with T the rail transform of ifoc_law.c (x = (2a - b - c)/3,
 * y = (b - c)/sqrt3, z = mean) and K = diag(Kx, Ky, Kz) on each axis:
 *   tau_a ef_a' = [T (i* - i)]_a - ef_a,   xi_a' = Ki_a ef_a,
 *   L_j i_j' = [T^-1 (Kp ef + xi)]_j + rs^ i* - R i_j.
 * RK4 against ids of rails 1 and 2 over the first 5 ms (rs^ = R, within 0.3 %
 * of i*), and over 0.3 s with rs^ = 0 (the residual error within 0.5 % of its
 * largest value); Kpx x 1.1, resp. Kix x 1.1, must miss by more than 1 %. */
static void xyz_rhs(const double *kp, const double *ki, const double *tau, double rsc, double R,
                    const double *L, double istar, const double *z, double *dz) {
  const double *i = z, *ef = z + 3, *xi = z + 6, h = 0.5 * sqrt(3.0);
  double e[3] = {istar - i[0], istar - i[1], istar - i[2]};
  double te[3] = {(2 * e[0] - e[1] - e[2]) / 3, (e[1] - e[2]) / sqrt(3.0), (e[0] + e[1] + e[2]) / 3};
  double u[3];
  for (int a = 0; a < 3; a++) {
    dz[3 + a] = (te[a] - ef[a]) / tau[a];
    dz[6 + a] = ki[a] * ef[a];
    u[a] = kp[a] * ef[a] + xi[a];
  }
  double v[3] = {u[0] + u[2], -0.5 * u[0] + h * u[1] + u[2], -0.5 * u[0] - h * u[1] + u[2]};
  for (int j = 0; j < 3; j++) dz[j] = (v[j] + rsc * istar - R * i[j]) / L[j];
}

static void xyz_step(double rsc, const double *L, double istar, double t, double *i_out) {
  const double kp[3] = {17.07, 17.07, 61.65}, ki[3] = {306.6, 306.6, 504.9},
               tau[3] = {0.2e-3, 0.2e-3, 0.2e-3};
  double y[9] = {0}, h = t > 0.01 ? 1e-7 : 1e-8;
  long n = (long)(t / h + 0.5);
  h = t / (double)n;
  for (long s = 0; s < n; s++) {
    double k[4][9], z[9];
    for (int st = 0; st < 4; st++) {
      double c = st == 0 ? 0 : st == 3 ? 1 : 0.5;
      for (int j = 0; j < 9; j++) z[j] = y[j] + (st ? c * h * k[st - 1][j] : 0);
      xyz_rhs(kp, ki, tau, rsc, 0.122, L, istar, z, k[st]);
    }
    for (int j = 0; j < 9; j++) y[j] += h / 6 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
  }
  for (int j = 0; j < 3; j++) i_out[j] = y[j];
}

static void test_regulator_xy(void) {
  const double L[3] = {4 * 6.79e-3, 6.79e-3, 6.79e-3}, istar = 3 * 1.0 / (3 * 0.145);
  static const struct {
    const char *extra, *tran;
    double rsc, t[5];
    int mut;
  } cs[4] = {{"lambda=1", ".tran 10u 5m uic", 0.122, {0.1e-3, 0.3e-3, 0.6e-3, 1.5e-3, 5e-3}, 0},
             {"lambda=1 kpx=18.777 kpy=18.777", ".tran 10u 5m uic", 0.122, {0.1e-3, 0.3e-3, 0.6e-3, 1.5e-3, 5e-3}, 1},
             {"lambda=1 rs=0", ".tran 1m 0.3 uic", 0, {0.01, 0.03, 0.1, 0.2, 0.3}, 0},
             {"lambda=1 rs=0 kix=337.26 kiy=337.26", ".tran 1m 0.3 uic", 0, {0.01, 0.03, 0.1, 0.2, 0.3}, 1}};
  double worst[4] = {0, 0, 0, 0};
  rl_rail1_l = L[0];
  for (int v = 0; v < 4; v++) {
    char tran[200];
    snprintf(tran, sizeof tran, "%s\n.options reltol=1e-6\n.save @n1[ids1] @n1[ids2] @n1[ids3]", cs[v].tran);
    char *d = rl_deck("regulator xy", "0", 0, cs[v].extra, tran);
    raw_file *r = NULL;
    CHECK(run_text("ifoc_xy", d, 0, &r) == IPSIM_OK && r, "x/y deck runs (%s)", cs[v].extra);
    free(d);
    if (!r) continue;
    double want[5][3], emax = 0;
    for (int i = 0; i < 5; i++) {
      xyz_step(cs[v].rsc, L, istar, cs[v].t[i], want[i]);
      for (int j = 0; j < 2; j++) emax = fmax(emax, fabs(istar - want[i][j]));
    }
    const char *nm[2] = {"@n1[ids1]", "@n1[ids2]"};
    for (int i = 0; i < 5; i++)
      for (int j = 0; j < 2; j++) {
        double got = at(r, col(r, nm[j]), cs[v].t[i]);
        worst[v] = fmax(worst[v], fabs(got - want[i][j]) / (cs[v].rsc == 0 ? emax : istar));
        if (!cs[v].mut && i == 2)
          printf("  x/y regulator (rs^ = %g): ids%d(%g ms) = %.5f A, closed form %.5f A\n", cs[v].rsc,
                 j + 1, 1e3 * cs[v].t[i], got, want[i][j]);
      }
    raw_free(r);
    if (cs[v].mut) CHECK(worst[v] > 1e-2, "%s must show: %.3g", cs[v].extra, worst[v]);
    else CHECK(worst[v] < (cs[v].rsc == 0 ? 5e-3 : 3e-3), "x/y step (%s) off the closed form by %.3g",
               cs[v].extra, worst[v]);
  }
  rl_rail1_l = 6.79e-3;
  printf("  x/y regulator: worst %.2e of i* (Kpx x1.1: %.2e); rs^ = 0: %.2e of the residual error "
         "(Kix x1.1: %.2e)\n", worst[0], worst[1], worst[2], worst[3]);
}

/* 3c. the slip gain (eq. 5) over many rotor time constants (issue 19: the
 * slip gain scaled by 1.05 passed, the drive decks run 0.3 s of a 4.3 s
 * rotor time constant).  The 15-phase machine on an ideal inverter, shaft
 * held at 10 rad/s, Te* = 338.2 kN m, started from zero currents; machine
 * and controller both with rr = 0.357 ohm (10 x Table II, so that
 * tau_r = Lr/rr = 0.43 s and 4 s are 9 tau_r).  Tuned, the rotor flux must
 * settle at lambda_dr* = 44 V s within 0.1 % and the torque at Te* within
 * 0.1 %; the slip frequency must be rr iqs* / (Lr ids*) (10 x 1.386 rad/s).
 * Detuned by 5 % (the controller's rr), flux and torque must miss by more
 * than 0.5 %. */
static void test_slip_gain(void) {
  const double rr = 0.357, Lr = 7.62e-3 + 0.145, lam = 44, Tt = 338216;
  double dflux[2] = {0, 0}, dte[2] = {0, 0};
  for (int v = 0; v < 2; v++) {
    size_t cap = 8000;
    char *s = malloc(cap), nodes[400] = "";
    int n = snprintf(s, cap,
                     "ifoc slip\n.include %s/ifoc19mw.lib\n"
                     ".model imt indmachine (phases=15 poles=12 f=60 rs=0.122 rr=%g lls=6.79m "
                     "llr=7.62m lm=145m frame=1)\nVt tc 0 %g\nVw w 0 10\n"
                     "Vd1 p1 0 5618\nVd2 p2 0 5618\nVd3 p3 0 5618\n"
                     "N1 tc w p1 0 p2 0 p3 0 d1 d2 d3 d4 d5 d6 d7 d8 d9 d10 d11 d12 d13 d14 d15 "
                     "ifoc19mw im=nm rr=%g\n",
                     libdir, rr, Tt, v ? 1.05 * rr : rr);
    for (int k = 1; k <= 15; k++) {
      n += snprintf(s + n, cap - n, "E%d x%d 0 d%d 0 5618\n", k, k, k);
      size_t l = strlen(nodes);
      snprintf(nodes + l, sizeof nodes - l, " x%d 0", k);
    }
    snprintf(s + n, cap - n,
             "Nm%s w imt\n.tran 1m 4 uic\n.save @nm[te] @nm[psir] @n1[ws] @n1[iqsref1] "
             "@n1[iqsref2] @n1[iqsref3] @n1[idsref1] @n1[idsref2] @n1[idsref3]\n.end\n",
             nodes);
    raw_file *r = NULL;
    CHECK(run_text("ifoc_slip", s, 0, &r) == IPSIM_OK && r, "slip deck runs (%s)", v ? "detuned" : "tuned");
    free(s);
    if (!r) continue;
    double psi, te;
    stats(r, col(r, "@nm[psir]"), 3.5, 4, &psi, NULL, NULL);
    stats(r, col(r, "@nm[te]"), 3.5, 4, &te, NULL, NULL);
    dflux[v] = psi / lam - 1;
    dte[v] = te / Tt - 1;
    if (v == 0) {
      double sq = 0, sd = 0;
      for (int j = 1; j <= 3; j++) {
        char q[32], d[32];
        snprintf(q, sizeof q, "@n1[iqsref%d]", j);
        snprintf(d, sizeof d, "@n1[idsref%d]", j);
        sq += at(r, col(r, q), 4);
        sd += at(r, col(r, d), 4);
      }
      double ws = at(r, col(r, "@n1[ws]"), 4), want = rr * sq / (Lr * sd);
      CHECK(fabs(ws - want) < 1e-9 * want, "slip %g rad/s, rr iqs*/(Lr ids*) = %g", ws, want);
      printf("  slip gain: ws %.6f rad/s (rr iqs*/(Lr ids*) %.6f)\n", ws, want);
    }
    printf("  slip gain (%s): psir %.4f V s (%.2e), Te %.1f N m (%.2e) after 9 tau_r\n",
           v ? "rr x 1.05" : "tuned", psi, dflux[v], te, dte[v]);
    raw_free(r);
  }
  CHECK(fabs(dflux[0]) < 1e-3 && fabs(dte[0]) < 1e-3, "tuned: flux %.3g, torque %.3g off", dflux[0],
        dte[0]);
  CHECK(fabs(dflux[1]) > 5e-3 && fabs(dte[1]) > 5e-3, "detuned 5 %%: flux %.3g, torque %.3g off",
        dflux[1], dte[1]);
}

/* Read netlists/<name>.cir, shorten its run to tstop, run it with the cells
 * averaged. */
static raw_file *run_drive_f(const char *name, double tstop, const char *ctl_extra, int fid);
static raw_file *run_drive(const char *name, double tstop, const char *ctl_extra) {
  return run_drive_f(name, tstop, ctl_extra, 2 /* --fidelity average */);
}
static raw_file *run_drive_f(const char *name, double tstop, const char *ctl_extra, int fid) {
  char path[300];
  snprintf(path, sizeof path, "../netlists/%s.cir", name);
  FILE *f = fopen(path, "r");
  CHECK(f != NULL, "open %s", path);
  if (!f) return NULL;
  size_t cap = 200000, n = 0;
  char *txt = malloc(cap), line[2000];
  while (fgets(line, sizeof line, f)) {
    if (!strncmp(line, ".tran", 5)) snprintf(line, sizeof line, ".tran 1m %g uic\n", tstop);
    if (!strncmp(line, "Nctl ", 5) && ctl_extra) { /* extra controller parameters */
      line[strcspn(line, "\n")] = 0;
      strncat(line, " ", sizeof line - strlen(line) - 1);
      strncat(line, ctl_extra, sizeof line - strlen(line) - 2);
      strncat(line, "\n", sizeof line - strlen(line) - 1);
    }
    char *m = strstr(line, "../machines/");
    if (m) { /* the copy runs elsewhere: absolute library paths */
      *m = 0;
      n += snprintf(txt + n, cap - n, "%s%s/%s", line, libdir, m + strlen("../machines/"));
    } else
      n += snprintf(txt + n, cap - n, "%s", line);
  }
  fclose(f);
  raw_file *r = NULL;
  int rc = run_text(name, txt, fid, &r);
  CHECK(rc == IPSIM_OK && r, "%s runs (rc %d)", name, rc);
  free(txt);
  return r;
}

/* 4, 5. the drive.  T0 = k w0^2 = 338.2 kN m at the start (steady), step to
 * 720.6 kN m at 0.1 s: per rail (n rails) dT = (720.6 - 338.2)/n kN m,
 * first at the slew limit (n * 4.03 MN m/s in total) until K (T* - T^)
 * falls below the slew, then exponential with 1/K = 10 ms. */
static void test_drive(int out) {
  const double T0 = 338.216e3, T1 = 720.6e3, ts = 0.1, slew = 4.03e6, K = 100, lam = 44;
  const double kt15 = 7.5 * 6 * 0.145 / 0.15262;
  raw_file *r = run_drive(out ? "drive15_rail_out" : "drive15", 0.3, NULL);
  if (!r) return;
  int cte = col(r, "@nm[te]"), cps = col(r, "@nm[psir]");
  double n = out ? 2 : 3;
  double tb, ta, lo, hi;
  stats(r, cte, 0.05, ts, &tb, NULL, NULL);
  stats(r, cte, 0.2, 0.3, &ta, NULL, NULL);
  CHECK(fabs(tb - T0) < 0.02 * T0, "torque before the step %g, want %g", tb, T0);
  CHECK(fabs(ta - T1) < 0.02 * T1, "torque after the step %g, want %g (2%%)", ta, T1);
  /* rise: the closed form of the limiter (total slope n * slew) */
  double tot = n * slew, t1 = ts + (T1 - T0 - n * slew / K) / tot;
  double mid = T0 + 0.5 * (T1 - T0);
  double tmid = crossing(r, cte, ts, mid), tmid_want = ts + (mid - T0) / tot;
  CHECK(t1 > tmid_want, "the midpoint is on the slew-limited ramp");
  CHECK(fabs(tmid - tmid_want) < 1.5e-3, "torque midpoint at %g s, slew limit gives %g s", tmid,
        tmid_want);
  double ta20 = crossing(r, cte, ts, T0 + 0.2 * (T1 - T0)),
         ta60 = crossing(r, cte, ts, T0 + 0.6 * (T1 - T0));
  double slope = 0.4 * (T1 - T0) / (ta60 - ta20);
  CHECK(fabs(slope - tot) < 0.05 * tot, "torque slope %g N m/s, slew limit %g", slope, tot);
  stats(r, cps, 0.0, 0.3, NULL, &lo, &hi);
  CHECK(fabs(lo - lam) < 0.02 * lam && fabs(hi - lam) < 0.02 * lam,
        "rotor flux in [%g, %g], want %g within 2%%", lo, hi, lam);
  double vlo = INFINITY, vhi = -INFINITY;
  const char *vd[3] = {"v(p1)", "v(p2)", "v(p3)"};
  for (int j = 0; j < 3; j++) {
    stats(r, col(r, vd[j]), 0.0, 0.3, NULL, &lo, &hi);
    vlo = fmin(vlo, lo);
    vhi = fmax(vhi, hi);
  }
  CHECK(vlo > 0.9 * 5618 && vhi < 1.1 * 5618, "dc links in [%g, %g] V", vlo, vhi);
  /* rail currents: the enabled rails carry Te/(n kt lambda) * 3 each */
  double iq1, iq3;
  stats(r, col(r, "@nctl[iqs1]"), 0.2, 0.3, &iq1, NULL, NULL);
  stats(r, col(r, "@nctl[iqs3]"), 0.2, 0.3, &iq3, NULL, NULL);
  double iq_want = 3 * T1 / (n * kt15 * lam);
  CHECK(fabs(iq1 - iq_want) < 0.02 * iq_want, "rail 1 iqs %g, want %g", iq1, iq_want);
  if (out) CHECK(fabs(iq3) < 0.01 * iq_want, "rail 3 (out) iqs %g, want 0", iq3);
  else CHECK(fabs(iq3 - iq_want) < 0.02 * iq_want, "rail 3 iqs %g, want %g", iq3, iq_want);
  printf("  drive (%s): Te %.1f -> %.1f N m (want %.1f -> %.1f), midpoint %.4f s (slew %.4f), "
         "slope %.4g N m/s (%.4g)\n",
         out ? "rail 3 out" : "3 rails", tb, ta, T0, T1, tmid, tmid_want, slope, tot);
  stats(r, cps, 0.0, 0.3, NULL, &lo, &hi);
  printf("    psir [%.4f, %.4f] V s, vdc [%.1f, %.1f] V, iqs rail1 %.2f A (want %.2f), rail3 %.2f A\n",
         lo, hi, vlo, vhi, iq1, iq_want, iq3);
  raw_free(r);
}

/* 6. the link stabilizer at rated power (drive15_stab.cir: 19 MW, the shaft
 * held at 17.8 rad/s, a 10 % torque dip at 0.1 s).  By the criterion in
 * machines/drive_links.lib the LC links are unstable under a constant-power
 * drive (r < L/(R C)); with the stabilizer (ks = 2) the links must settle to
 * the six-pulse ripple, without it (ks = 0) they must not. */
static void test_stabilizer(void) {
  double pp[2];
  for (int c = 0; c < 2; c++) {
    raw_file *r = run_drive("drive15_stab", 0.5, c ? "ks=0" : NULL);
    if (!r) return;
    double lo, hi, avg;
    stats(r, col(r, "v(p1)"), 0.3, 0.5, &avg, &lo, &hi);
    pp[c] = (hi - lo) / avg;
    printf("  stabilizer ks=%d: v(p1) over 0.3-0.5 s in [%.1f, %.1f] V (peak-peak %.2f %%)\n",
           c ? 0 : 2, lo, hi, 100 * pp[c]);
    raw_free(r);
  }
  CHECK(pp[0] < 0.01, "stabilized link ripple %.3g of vdc, want < 1 %%", pp[0]);
  CHECK(pp[1] > 0.1, "without the stabilizer the link oscillates: %.3g of vdc, want > 10 %%",
        pp[1]);
}

/* 7. the switching drive (2 kHz, natural sampling) for 60 ms of its start:
 * the steady state it starts at must hold (torque = the load's, flux),
 * against the same quantities of the averaged run. */
static void test_drive_switching(void) {
  raw_file *r = run_drive_f("drive15", 0.06, NULL, 1 /* --fidelity switching */);
  raw_file *a = run_drive("drive15", 0.06, NULL);
  if (!r || !a) return;
  const double T0 = 338.216e3;
  double ts, ta, ps, pa, vs, va, lo, hi;
  stats(r, col(r, "@nm[te]"), 0.02, 0.06, &ts, NULL, NULL);
  stats(a, col(a, "@nm[te]"), 0.02, 0.06, &ta, NULL, NULL);
  stats(r, col(r, "@nm[psir]"), 0.0, 0.06, &ps, &lo, &hi);
  stats(a, col(a, "@nm[psir]"), 0.0, 0.06, &pa, NULL, NULL);
  stats(r, col(r, "v(p1)"), 0.02, 0.06, &vs, NULL, NULL);
  stats(a, col(a, "v(p1)"), 0.02, 0.06, &va, NULL, NULL);
  CHECK(fabs(ts - T0) < 0.02 * T0, "switching: torque %g, want %g", ts, T0);
  CHECK(fabs(ts - ta) < 0.005 * ta, "switching torque %g vs averaged %g", ts, ta);
  CHECK(fabs(lo - 44) < 0.88 && fabs(hi - 44) < 0.88, "switching: flux in [%g, %g]", lo, hi);
  CHECK(fabs(vs - va) < 0.002 * va, "switching vdc %g vs averaged %g", vs, va);
  printf("  switching 60 ms: Te %.1f (averaged %.1f, load %.1f), psir %.4f (%.4f), vdc %.1f (%.1f)\n",
         ts, ta, T0, ps, pa, vs, va);
  raw_free(r);
  raw_free(a);
}

int main(void) {
  snprintf(dir, sizeof dir, "/tmp/ipsim_ifoc_%d", (int)getpid());
  char cmd[300];
  snprintf(cmd, sizeof cmd, "mkdir -p %s", dir);
  if (system(cmd)) return 1;
  if (!realpath("../machines", libdir)) return 1;
  test_limiter();
  test_ton();
  test_oscillator();
  test_regulator();
  test_regulator_step();
  test_regulator_xy();
  test_slip_gain();
  test_drive(0);
  test_drive(1);
  test_stabilizer();
  test_drive_switching();
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  if (system(cmd)) return 1;
  return CHECK_SUMMARY();
}
