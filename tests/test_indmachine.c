/* test_indmachine.c — the m-phase induction machine (src/elements/indmachine.c)
 * against independent answers, through whole ipsim runs:
 *   1. fixed speed (shaft held by a V source), balanced sinusoidal supply:
 *      torque (shaft source current and the te signal), stator rms current
 *      and input power (from the sources' voltages and currents) against the
 *      per-phase equivalent circuit computed here, 0.5 %, at motoring,
 *      locked-rotor and generating slips, for Krause's 3-hp machine (Y,
 *      neutral floating or grounded) and the paper's 15-phase 19 MW machine
 *      (each winding its own source); started at the steady state (init=1)
 *      and, for two cases, from zero currents (so the start itself is not
 *      what is being checked); torque ripple in the window < 0.1 %;
 *   2. power balance in those steady states: input = Te wm + copper, 0.1 %;
 *   3. the harmonic plane and zero sequence of the 15-phase machine see only
 *      rs + j w Lls (current V/|Zs|, no torque);
 *   4. m-phase equivalence: a 5-, 9- and 15-phase machine with the 3-hp
 *      machine's impedances times m/3 at the same phase voltage and inertia follows
 *      the 3-phase machine's free-acceleration speed and torque within 0.5 %;
 *   5. free acceleration of the 3-hp machine (inertia only, floating Y
 *      neutral) to synchronous speed (the equivalent circuit's no-load
 *      speed); run-up time against the quasi-steady integral of
 *      J dw / Te_ss(w) over the equivalent-circuit torque-speed curve;
 *   6. with Krause's rated 11.9 N m load the speed settles where the
 *      equivalent circuit's torque equals the load (0.1 %);
 *   7. the parameter accessor el_indmachine_data, and the residual at a
 *      hand-chosen state against hand-computed values (sign conventions);
 *   8. bad cards and parameters are errors with file:line.
 * Runs with working directory tests/. */
#define _DEFAULT_SOURCE
#include <complex.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/analysis.h"
#include "circuit/ckt.h"
#include "elements/indmachine.h"
#include "ipsim.h"
#include "netlist/nl.h"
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

/* average, rms, min, max of column c over [t0, t1] (trapezoidal) */
typedef struct st {
  double avg, rms, min, max;
} st;
static st stats(const raw_file *r, int c, double t0, double t1) {
  double s = 0, s2 = 0, T = 0;
  st o = {0, 0, INFINITY, -INFINITY};
  for (long p = 1; p < r->npoints; p++) {
    double ta = raw_at(r, p - 1, 0), tb = raw_at(r, p, 0);
    if (ta < t0 - 1e-12 || tb > t1 + 1e-12) continue;
    double a = raw_at(r, p - 1, c), b = raw_at(r, p, c), h = tb - ta;
    s += 0.5 * h * (a + b);
    s2 += 0.5 * h * (a * a + b * b);
    T += h;
    o.min = fmin(o.min, b);
    o.max = fmax(o.max, b);
  }
  o.avg = s / T;
  o.rms = sqrt(s2 / T);
  return o;
}

/* product average of columns a and b over [t0, t1] */
static double avg_prod(const raw_file *r, int a, int b, double t0, double t1) {
  double s = 0, T = 0;
  for (long p = 1; p < r->npoints; p++) {
    double ta = raw_at(r, p - 1, 0), tb = raw_at(r, p, 0);
    if (ta < t0 - 1e-12 || tb > t1 + 1e-12) continue;
    double h = tb - ta;
    s += 0.5 * h * (raw_at(r, p - 1, a) * raw_at(r, p - 1, b) + raw_at(r, p, a) * raw_at(r, p, b));
    T += h;
  }
  return s / T;
}

static double rel(double got, double want) { return fabs(got - want) / fabs(want); }

/* --- machines and the per-phase equivalent circuit ------------------------ */
typedef struct mach {
  const char *name;
  int m;
  double poles, rs, xls, xm, rr, xlr; /* ohms at 60 Hz */
  double J, vph;                      /* kg m^2; rms phase voltage of the tests */
} mach;

typedef struct ec {
  double te, is, pin, pcu, wm;
  double psir, psis; /* peak rotor and stator flux linkage (Wb) */
} ec;

/* Steady state at slip s, 60 Hz, rms phasors: Is = V / (Zs + Zm || Zr),
 * Ir = Is Zm / (Zm + Zr), Te = m |Ir|^2 rr/s / ws_mech, Pin = m Re(V Is*). */
static ec equiv(const mach *M, double s) {
  double complex Zs = M->rs + I * M->xls, Zm = I * M->xm, Zr = M->rr / s + I * M->xlr;
  double complex Is = M->vph / (Zs + Zm * Zr / (Zm + Zr)), Ir = Is * Zm / (Zm + Zr);
  double wsm = 2 * PI * 60 * 2 / M->poles;
  ec o;
  o.te = M->m * cabs(Ir) * cabs(Ir) * M->rr / s / wsm;
  o.is = cabs(Is);
  o.pin = M->m * creal(M->vph * conj(Is));
  o.pcu = M->m * (M->rs * cabs(Is) * cabs(Is) + M->rr * cabs(Ir) * cabs(Ir));
  o.wm = (1 - s) * wsm;
  /* fluxes with the rotor current INTO the rotor (Krause): Ir' = -Ir */
  double w = 2 * PI * 60;
  o.psir = sqrt(2.0) * cabs(((M->xlr + M->xm) * -Ir + M->xm * Is) / w);
  o.psis = sqrt(2.0) * cabs(((M->xls + M->xm) * Is + M->xm * -Ir) / w);
  return o;
}

/* the frame the machine is integrated in (frame=, indmachine_rotor.c): every
 * physical check runs in both */
static int g_frame;

static void model_card(const mach *M, double scale, char *buf, size_t n) {
  snprintf(buf, n,
           ".model %s indmachine (phases=%d poles=%g f=60 rs=%.15g xls=%.15g xm=%.15g rr=%.15g "
           "xlr=%.15g frame=%d)\n",
           M->name, M->m, M->poles, scale * M->rs, scale * M->xls, scale * M->xm, scale * M->rr,
           scale * M->xlr, g_frame);
}

enum { Y_FLOAT, Y_FLOAT_R, Y_GROUND, OWN };

/* Supply + machine cards.  Phase k gets sqrt2 V cos(w t - h alpha_k) (h = 1
 * positive sequence; h = 3 the third harmonic plane; h = 0 zero sequence). */
static int supply(char *p, size_t n, const mach *M, int conn, int h, const char *extra) {
  int w = 0;
  double vpk = sqrt(2.0) * M->vph;
  for (int k = 0; k < M->m; k++) {
    double deg = 90 - fmod(h * 360.0 * k / M->m, 360.0);
    w += snprintf(p + w, n - w, "V%d a%d 0 SIN(0 %.15g 60 0 0 %.15g)\n", k + 1, k + 1, vpk, deg);
  }
  w += snprintf(p + w, n - w, "Nim");
  for (int k = 0; k < M->m; k++)
    w += snprintf(p + w, n - w, " a%d %s", k + 1, conn == Y_GROUND || conn == OWN ? "0" : "nn");
  w += snprintf(p + w, n - w, " w %s %s\n", M->name, extra);
  if (conn == Y_FLOAT_R) w += snprintf(p + w, n - w, "Rn nn 0 1meg\n");
  return w;
}

/* 1 + 2: fixed speed at slip s.  init: start at the steady state. */
static void fixed_speed(const mach *M, double s, int conn, int init, double tstop) {
  ec want = equiv(M, s);
  char deck[16384], extra[256], mc[512];
  if (init)
    snprintf(extra, sizeof extra, "init=1 vinit=%.15g sinit=%.15g", M->vph, s);
  else
    extra[0] = 0;
  int w = snprintf(deck, sizeof deck, "fixed speed\n");
  w += supply(deck + w, sizeof deck - w, M, conn, 1, extra);
  model_card(M, 1, mc, sizeof mc);
  w += snprintf(deck + w, sizeof deck - w, "%sVw w 0 %.15g\n.tran 0.2m %g uic\n.end\n", mc, want.wm,
                tstop);
  char name[64], log[4096];
  snprintf(name, sizeof name, "fs_%s_%g_%d_%d_f%d", M->name, s, conn, init, g_frame);
  raw_file *r = NULL;
  int rc = run_deck(name, deck, &r, log, sizeof log);
  CHECK(rc == 0 && r, "%s: run failed (%d): %s", name, rc, log);
  if (!r) return;
  double T = 1.0 / 60, t1 = tstop, t0 = t1 - 3 * T;
  /* torque from the network side: the speed source carries Te */
  st tv = stats(r, col(r, "i(vw)"), t0, t1), ts = stats(r, col(r, "@nim[te]"), t0, t1);
  double pin = 0, isum = 0, i2 = 0;
  char nm[64];
  for (int k = 0; k < M->m; k++) {
    snprintf(nm, sizeof nm, "v(a%d)", k + 1);
    int cv = col(r, nm);
    snprintf(nm, sizeof nm, "i(v%d)", k + 1);
    int ci = col(r, nm);
    pin -= avg_prod(r, cv, ci, t0, t1); /* SPICE: i(V) flows into + through the source */
    double ir = stats(r, ci, t0, t1).rms;
    isum += ir;
    i2 += ir * ir;
    CHECK(rel(ir, want.is) < 5e-3, "%s: phase %d current %g vs %g", name, k + 1, ir, want.is);
  }
  double pm = tv.avg * want.wm, pcu = stats(r, col(r, "@nim[pcu]"), t0, t1).avg;
  /* ripple against |Te|, or the 1 %-slip torque where Te itself is small
   * (locked rotor of the 19 MW machine: 1.6 kN m against 107 kN m) */
  double ripple = (tv.max - tv.min) / fmax(fabs(want.te), equiv(M, 0.01).te);
  printf(
      "%-4s s=%-6g conn %d init %d: Te %.7g (ec %.7g) te signal %.7g  I %.6g (%.6g)  Pin %.7g "
      "(%.7g)  ripple %.1e  balance %.2e\n",
      M->name, s, conn, init, tv.avg, want.te, ts.avg, isum / M->m, want.is, pin, want.pin, ripple,
      rel(pin, pm + pcu));
  CHECK(rel(tv.avg, want.te) < 5e-3, "%s: torque %g vs %g", name, tv.avg, want.te);
  CHECK(rel(ts.avg, want.te) < 5e-3, "%s: te signal %g vs %g", name, ts.avg, want.te);
  CHECK(rel(pin, want.pin) < 5e-3, "%s: input power %g vs %g", name, pin, want.pin);
  CHECK(ripple < 1e-3, "%s: torque ripple %g of Te in steady state", name, ripple);
  /* power balance: electrical in = mechanical out + stator and rotor copper;
   * the stator copper also from the measured currents */
  CHECK(rel(pin, pm + pcu) < 1e-3, "%s: power balance %g vs %g + %g", name, pin, pm, pcu);
  CHECK(rel(pcu, want.pcu) < 5e-3, "%s: copper loss %g vs %g", name, pcu, want.pcu);
  /* signals: |psi_r| (constant in steady state), |psi_s| from psiqs, psids,
   * the qd current's rms = the phase rms, slip, wr */
  st pr = stats(r, col(r, "@nim[psir]"), t0, t1);
  st iq = stats(r, col(r, "@nim[iqs]"), t0, t1);
  st sl = stats(r, col(r, "@nim[slip]"), t0, t1), wr = stats(r, col(r, "@nim[wr]"), t0, t1);
  long pe = r->npoints - 1;
  double psis = hypot(raw_at(r, pe, col(r, "@nim[psiqs]")), raw_at(r, pe, col(r, "@nim[psids]")));
  CHECK(rel(pr.avg, want.psir) < 5e-3 && (pr.max - pr.min) < 1e-3 * want.psis,
        "%s: |psi_r| %g (%g..%g) vs %g", name, pr.avg, pr.min, pr.max, want.psir);
  CHECK(rel(psis, want.psis) < 5e-3, "%s: |psi_s| %g vs %g", name, psis, want.psis);
  CHECK(rel(iq.rms, want.is) < 5e-3, "%s: iqs rms %g vs %g", name, iq.rms, want.is);
  CHECK(fabs(sl.avg - s) < 1e-9 && fabs(wr.avg - want.wm * M->poles / 2) < 1e-9 * 2 * PI * 60,
        "%s: slip %g wr %g", name, sl.avg, wr.avg);
  if (M->m == 15) {
    /* balanced supply: every rail (phases j, j+3, ...) carries the machine's qd
     * flux; and at every point the machine's qd current is the rails' mean */
    double worst = 0, ident = 0;
    char q1[32], q2[32];
    for (int j = 1; j <= 3; j++) {
      snprintf(q1, sizeof q1, "@nim[psiqs%d]", j);
      snprintf(q2, sizeof q2, "@nim[psids%d]", j);
      int cq = col(r, q1), cd = col(r, q2), mq = col(r, "@nim[psiqs]"), md = col(r, "@nim[psids]");
      for (long p = 0; p < r->npoints; p++)
        worst = fmax(
            worst, hypot(raw_at(r, p, cq) - raw_at(r, p, mq), raw_at(r, p, cd) - raw_at(r, p, md)));
    }
    int c1 = col(r, "@nim[iqs1]"), c2 = col(r, "@nim[iqs2]"), c3 = col(r, "@nim[iqs3]"),
        cm = col(r, "@nim[iqs]");
    for (long p = 0; p < r->npoints; p++)
      ident = fmax(ident, fabs((raw_at(r, p, c1) + raw_at(r, p, c2) + raw_at(r, p, c3)) / 3 -
                               raw_at(r, p, cm)));
    CHECK(worst < 1e-3 * want.psis, "%s: rail flux differs from the machine's by %g Wb", name,
          worst);
    CHECK(ident < 1e-9 * want.is, "%s: mean of the rails' iqs differs from iqs by %g A", name,
          ident);
  }
  CHECK(rel(M->rs * i2, M->m * M->rs * want.is * want.is) < 1e-2, "%s: stator copper", name);
  raw_free(r);
}

/* 3: a non-fundamental plane (h = 3 or h = 0) sees only Zs = rs + j w Lls */
static void harmonic_plane(const mach *M, int h) {
  char deck[16384], mc[512];
  int w = snprintf(deck, sizeof deck, "harmonic plane %d\n", h);
  w += supply(deck + w, sizeof deck - w, M, OWN, h, "");
  model_card(M, 1, mc, sizeof mc);
  w += snprintf(deck + w, sizeof deck - w, "%sVw w 0 %.15g\n.tran 0.2m 0.5 uic\n.end\n", mc,
                0.99 * 2 * PI * 60 * 2 / M->poles);
  char name[64], log[4096];
  snprintf(name, sizeof name, "plane_%s_%d_f%d", M->name, h, g_frame);
  raw_file *r = NULL;
  int rc = run_deck(name, deck, &r, log, sizeof log);
  CHECK(rc == 0 && r, "%s: run failed (%d): %s", name, rc, log);
  if (!r) return;
  double t1 = 0.5, t0 = t1 - 3.0 / 60;
  double want = M->vph / hypot(M->rs, M->xls);
  double ir = stats(r, col(r, "i(v1)"), t0, t1).rms, i8 = stats(r, col(r, "i(v8)"), t0, t1).rms;
  st te = stats(r, col(r, "@nim[te]"), t0, t1);
  double ten = equiv(M, 0.01).te; /* a torque scale */
  printf("%s plane h=%d: I %.7g (V/|Zs| %.7g), phase 8 %.7g, |Te| <= %.2e of Te(s=0.01)\n", M->name,
         h, ir, want, i8, fmax(fabs(te.min), fabs(te.max)) / ten);
  CHECK(rel(ir, want) < 5e-3 && rel(i8, want) < 5e-3, "%s: current %g %g vs V/|Zs| %g", name, ir,
        i8, want);
  CHECK(fmax(fabs(te.min), fabs(te.max)) < 1e-6 * ten, "%s: torque %g..%g", name, te.min, te.max);
  raw_free(r);
}

/* 4 + 5: free acceleration from standstill */
static raw_file *free_accel(const mach *M, double scale, int conn, double tstop, const char *name) {
  char deck[16384], mc[512];
  int w = snprintf(deck, sizeof deck, "free acceleration\n");
  w += supply(deck + w, sizeof deck - w, M, conn, 1, "");
  model_card(M, scale, mc, sizeof mc);
  w += snprintf(deck + w, sizeof deck - w, "%sCj w 0 %.15g\n.tran 0.5m %g uic\n.end\n", mc, M->J,
                tstop);
  char log[4096];
  raw_file *r = NULL;
  int rc = run_deck(name, deck, &r, log, sizeof log);
  CHECK(rc == 0 && r, "%s: run failed (%d): %s", name, rc, log);
  return r;
}

static void equivalence(const mach *k3, int m) {
  mach km = *k3;
  char nm[32];
  snprintf(nm, sizeof nm, "k%d", m);
  km.name = nm;
  km.m = m;
  snprintf(nm + 16, 16, "eq%d", m);
  raw_file *a = free_accel(k3, 1, Y_GROUND, 0.8, "eq3"),
           *b = free_accel(&km, m / 3.0, OWN, 0.8, nm + 16);
  if (!a || !b) return;
  CHECK(a->npoints == b->npoints, "output grids differ: %ld vs %ld", a->npoints, b->npoints);
  int wa = col(a, "v(w)"), wb = col(b, "v(w)"), ta = col(a, "@nim[te]"), tb = col(b, "@nim[te]");
  double wsm = 2 * PI * 60 * 2 / k3->poles, tpk = 0, dw = 0, dt = 0;
  for (long p = 0; p < a->npoints; p++) tpk = fmax(tpk, fabs(raw_at(a, p, ta)));
  for (long p = 0; p < a->npoints && p < b->npoints; p++) {
    dw = fmax(dw, fabs(raw_at(a, p, wa) - raw_at(b, p, wb)) / wsm);
    dt = fmax(dt, fabs(raw_at(a, p, ta) - raw_at(b, p, tb)) / tpk);
  }
  printf(
      "equivalence 3 vs %d phases (impedances x%d/3): max speed difference %.2e of ws, max "
      "torque difference %.2e of the peak torque %.4g N m\n",
      m, m, dw, dt, tpk);
  CHECK(dw < 5e-3, "speed trajectories differ by %g of ws", dw);
  CHECK(dt < 5e-3, "torque trajectories differ by %g of the peak", dt);
  raw_free(a);
  raw_free(b);
}

static void krause_free(const mach *M) {
  raw_file *r = free_accel(M, 1, Y_FLOAT, 1.0, "krause_free");
  if (!r) return;
  int cw = col(r, "v(w)"), ct = col(r, "@nim[te]");
  double wsm = 2 * PI * 60 * 2 / M->poles;
  double wend = raw_at(r, r->npoints - 1, cw);
  /* time to 95 % of synchronous speed, simulated and quasi-steady */
  double t95 = NAN, tpk = 0;
  for (long p = 1; p < r->npoints; p++) {
    tpk = fmax(tpk, raw_at(r, p, ct));
    if (isnan(t95) && raw_at(r, p, cw) >= 0.95 * wsm) {
      double w0 = raw_at(r, p - 1, cw), w1 = raw_at(r, p, cw), t0 = raw_at(r, p - 1, 0),
             t1 = raw_at(r, p, 0);
      t95 = t0 + (0.95 * wsm - w0) / (w1 - w0) * (t1 - t0);
    }
  }
  double tq = 0, temax = 0;
  const int N = 20000;
  for (int i = 0; i < N; i++) {
    double w = (i + 0.5) / N * 0.95 * wsm, s = 1 - w / wsm, te = equiv(M, s).te;
    tq += M->J * (0.95 * wsm / N) / te;
    temax = fmax(temax, te);
  }
  printf(
      "krause 3-hp free acceleration: speed at 1 s %.7g rad/s (synchronous %.7g, slip %.1e); "
      "95%% speed at %.4f s (quasi-steady %.4f s); peak torque %.4g N m (steady-state "
      "breakdown %.4g)\n",
      wend, wsm, 1 - wend / wsm, t95, tq, tpk, temax);
  /* no load torque, no friction: the equivalent circuit's no-load speed is
   * synchronous (Te = 0 only at s = 0); after 1 s the slip has decayed with
   * the rotor's time constant to well below 1e-4 */
  CHECK(fabs(1 - wend / wsm) < 1e-4, "final speed %g vs synchronous %g", wend, wsm);
  /* the dynamic torque of a small machine differs from the steady-state
   * curve during the run-up (Krause ch. 6: electrical transients, the
   * torque overshoots then oscillates about the curve near breakdown); the
   * run-up time agrees with the quasi-steady integral (3 % here) */
  CHECK(fabs(t95 - tq) < 0.10 * tq, "run-up time %g vs quasi-steady %g", t95, tq);
  raw_free(r);
}

/* 5b: with a constant load torque the machine settles where the equivalent
 * circuit's torque equals the load (Krause's 3-hp rating: 11.9 N m at 1710
 * r/min nameplate; the circuit gives 1724.4 r/min) */
static void krause_loaded(const mach *M, double TL) {
  char deck[16384], mc[512];
  int w = snprintf(deck, sizeof deck, "loaded acceleration\n");
  w += supply(deck + w, sizeof deck - w, M, Y_GROUND, 1, "");
  model_card(M, 1, mc, sizeof mc);
  /* the current source draws TL out of the shaft node: a load torque */
  w += snprintf(deck + w, sizeof deck - w,
                "%sCj w 0 %.15g\nIload w 0 %.15g\n.tran 1m 1.5 uic\n.end\n", mc, M->J, TL);
  char log[4096];
  raw_file *r = NULL;
  int rc = run_deck("krause_loaded", deck, &r, log, sizeof log);
  CHECK(rc == 0 && r, "krause_loaded: run failed (%d): %s", rc, log);
  if (!r) return;
  double lo = 1e-5, hi = 0.5; /* Te(s) rises with s below breakdown */
  for (int i = 0; i < 200; i++) {
    double mid = 0.5 * (lo + hi);
    if (equiv(M, mid).te < TL)
      lo = mid;
    else
      hi = mid;
  }
  double wsm = 2 * PI * 60 * 2 / M->poles, want = (1 - lo) * wsm;
  st wm = stats(r, col(r, "v(w)"), 1.4, 1.5), te = stats(r, col(r, "@nim[te]"), 1.4, 1.5);
  printf(
      "krause 3-hp with %.4g N m load: %.7g rad/s = %.6g r/min (equivalent circuit %.7g = %.6g "
      "r/min, slip %.5f), Te %.6g\n",
      TL, wm.avg, wm.avg * 30 / PI, want, want * 30 / PI, lo, te.avg);
  CHECK(rel(wm.avg, want) < 1e-3, "loaded speed %g vs %g", wm.avg, want);
  CHECK(rel(te.avg, TL) < 1e-3, "loaded torque %g vs %g", te.avg, TL);
  raw_free(r);
}

/* 6: the two frames are one machine: the same free acceleration (floating
 * neutral: the rotor frame's tau_reg cut-set path) and the same 15-phase
 * start, integrated stationary and in the rotor frame, agree to the
 * integration error (both at reltol 1e-3) */
static void frames_agree(const mach *M, int conn, double tstop) {
  raw_file *r[2];
  for (int f = 0; f < 2; f++) {
    char nm[64];
    g_frame = f;
    snprintf(nm, sizeof nm, "frames_%s_f%d", M->name, f);
    r[f] = free_accel(M, 1, conn, tstop, nm);
  }
  g_frame = 0;
  if (!r[0] || !r[1]) return;
  CHECK(r[0]->npoints == r[1]->npoints, "output grids differ");
  int w0 = col(r[0], "v(w)"), w1 = col(r[1], "v(w)"), t0 = col(r[0], "@nim[te]"),
      t1 = col(r[1], "@nim[te]"), i0 = col(r[0], "i(v1)"), i1 = col(r[1], "i(v1)");
  double wsm = 2 * PI * 60 * 2 / M->poles, tpk = 0, ipk = 0, dw = 0, dt = 0, di = 0;
  for (long p = 0; p < r[0]->npoints; p++) {
    tpk = fmax(tpk, fabs(raw_at(r[0], p, t0)));
    ipk = fmax(ipk, fabs(raw_at(r[0], p, i0)));
  }
  for (long p = 0; p < r[0]->npoints && p < r[1]->npoints; p++) {
    dw = fmax(dw, fabs(raw_at(r[0], p, w0) - raw_at(r[1], p, w1)) / wsm);
    dt = fmax(dt, fabs(raw_at(r[0], p, t0) - raw_at(r[1], p, t1)) / tpk);
    di = fmax(di, fabs(raw_at(r[0], p, i0) - raw_at(r[1], p, i1)) / ipk);
  }
  printf("%s free acceleration, stationary vs rotor frame: max difference speed %.2e of ws, "
         "torque %.2e of peak, phase-1 current %.2e of peak\n",
         M->name, dw, dt, di);
  CHECK(dw < 2e-4 && dt < 2e-3 && di < 2e-3, "%s: frames differ: speed %g torque %g current %g",
        M->name, dw, dt, di);
  raw_free(r[0]);
  raw_free(r[1]);
}

/* 7: the parameter accessor a controller uses (el_indmachine_data) */
static void accessor(void) {
  const char *text =
      "t\nN1 a1 n a2 n a3 n a4 n a5 n w m5 rr=0.9\nC1 w 0 1\nR1 n 0 1k\n"
      ".model m5 indmachine (phases=5 poles=6 f=50 rs=0.4 rr=0.8 xls=0.75 lm=0.1 "
      "xlr=0.5)\n.tran 1u 1m\n.end\n";
  diag d;
  diag_init(&d, stderr);
  d.quiet = 1;
  nl_options o = {.shape = el_card_shape};
  nl_deck *deck = nl_read_string(text, "acc.cir", &o, &d);
  an_settings s;
  memset(&s, 0, sizeof s);
  ckt *k = deck && !an_read_directives(deck, &s, &d) ? an_build(deck, &s, &d) : NULL;
  CHECK(k != NULL, "accessor deck does not build: %s", d.last);
  if (k) {
    el_im_data x;
    int rc = el_indmachine_data(ckt_find_element(k, "n1"), &x);
    double w = 2 * PI * 50;
    CHECK(rc == 0 && x.m == 5 && x.poles == 6 && x.rs == 0.4 && x.rr == 0.9 && x.f == 50 &&
              rel(x.lls, 0.75 / w) < 1e-15 && x.lm == 0.1 && rel(x.llr, 0.5 / w) < 1e-15,
          "el_indmachine_data: rc %d m %d poles %g rs %g rr %g lls %g lm %g llr %g", rc, x.m,
          x.poles, x.rs, x.rr, x.lls, x.lm, x.llr);
    CHECK(el_indmachine_data(ckt_find_element(k, "r1"), &x) == -1, "accessor accepts a resistor");
    ckt_free(k);
  }
  an_settings_free(&s);
  nl_deck_free(deck);
}

/* 7b: the residual at a hand-chosen state, against hand-computed values (the
 * sign conventions: current into a_k leaves node a_k through the machine,
 * Te > 0 is pushed into the shaft node, F[shaft] -= Te) */
static void residual_signs(void) {
  const char *text = "t\nN1 a1 n a2 n a3 n w m3\nC1 w 0 1\nR1 n 0 1k\nR2 a1 0 1\nR3 a2 0 1\n"
                     "R4 a3 0 1\n.model m3 indmachine (poles=4 rs=0.5 rr=0.8 lls=2m lm=70m llr=3m)\n"
                     ".tran 1u 1m\n.end\n";
  diag d;
  diag_init(&d, stderr);
  d.quiet = 1;
  nl_options o = {.shape = el_card_shape};
  nl_deck *deck = nl_read_string(text, "sign.cir", &o, &d);
  an_settings s;
  memset(&s, 0, sizeof s);
  ckt *k = deck && !an_read_directives(deck, &s, &d) ? an_build(deck, &s, &d) : NULL;
  CHECK(k != NULL, "sign deck does not build: %s", d.last);
  if (!k) goto out;
  int n = k->n;
  double *y = calloc(n, sizeof *y), *yp = calloc(n, sizeof *yp), *F = calloc(n, sizeof *F);
  int a1 = ckt_find_node(k, "a1"), nn = ckt_find_node(k, "n"), w = ckt_find_node(k, "w"), i1 = -1,
      pq = -1, pd = -1;
  for (int j = 1; j <= n; j++) {
    if (!strcmp(k->unk[j].name, "n1#i1")) i1 = j;
    if (!strcmp(k->unk[j].name, "n1#psiqr")) pq = j;
    if (!strcmp(k->unk[j].name, "n1#psidr")) pd = j;
  }
  CHECK(i1 > 0 && pq > 0 && pd > 0, "unknown names n1#i1, n1#psiqr, n1#psidr");
  if (i1 > 0 && pq > 0 && pd > 0) {
    /* i1 = 2 A, psidr = 0.5 Wb, v(a1) = 3 V, everything else 0 */
    y[i1 - 1] = 2;
    y[pd - 1] = 0.5;
    y[a1 - 1] = 3;
    ckt_residual(k, 0, y, yp, F);
    double Lr = 0.073, iqs = 2.0 / 3 * 2, te = 1.5 * 2 * (0.07 / Lr) * 0.5 * iqs;
    /* node a1: the machine's 2 A plus R2's 3 A; n: -2 A; the winding: v - rs i */
    CHECK(fabs(F[a1 - 1] - (2 + 3)) < 1e-9, "F[a1] %g, want 5", F[a1 - 1]);
    CHECK(fabs(F[nn - 1] + 2) < 1e-9, "F[n] %g, want -2", F[nn - 1]);
    CHECK(fabs(F[i1 - 1] - (3 - 0.5 * 2)) < 1e-9, "F[i1] %g, want 2", F[i1 - 1]);
    CHECK(fabs(F[w - 1] + te) < 1e-9 * te, "F[w] %g, want -Te = %g", F[w - 1], -te);
    CHECK(fabs(F[pq - 1] - 0.8 / Lr * (0 - 0.07 * iqs)) < 1e-9, "F[psiqr] %g", F[pq - 1]);
    CHECK(fabs(F[pd - 1] - 0.8 / Lr * 0.5) < 1e-9, "F[psidr] %g", F[pd - 1]);
    /* a speed turns the rotor flux: wr psidr enters the q row with a minus */
    y[w - 1] = 10; /* wm: wr = 20 */
    ckt_residual(k, 0, y, yp, F);
    CHECK(fabs(F[pq - 1] - (0.8 / Lr * (0 - 0.07 * iqs) - 20 * 0.5)) < 1e-9, "F[psiqr] at speed %g",
          F[pq - 1]);
  }
  free(y);
  free(yp);
  free(F);
  ckt_free(k);
out:
  an_settings_free(&s);
  nl_deck_free(deck);
}

/* --- bad input ---------------------------------------------------------------- */
static void bad(const char *label, const char *text, const char *want) {
  char log[4096];
  int rc = run_deck(label, text, NULL, log, sizeof log);
  CHECK(rc == IPSIM_EINPUT && strstr(log, want), "%s: rc %d, want '%s' in: %s", label, rc, want,
        log);
}

#define IMM ".model m indmachine (poles=4 rs=0.4 rr=0.8 xls=0.75 xm=26 xlr=0.75"
static void bad_params(void) {
  bad("bad_nodes", "t\nN1 a n b n w m\nC1 w 0 1\n" IMM ")\n.tran 1m 1m uic\n.end\n",
      "bad_nodes.cir:2:");
  bad("bad_nodes_msg", "t\nN1 a n b n w m\nC1 w 0 1\n" IMM ")\n.tran 1m 1m uic\n.end\n",
      "phases=3 needs 7 nodes (a1 b1 ... a3 b3 shaft) before the model name, found 5");
  bad("bad_phases",
      "t\nN1 a n b n c n d n w m\nC1 w 0 1\n" IMM " phases=4)\n.tran 1m 1m uic\n.end\n",
      "bad_phases.cir:4:");
  bad("bad_phases_msg",
      "t\nN1 a n b n c n d n w m\nC1 w 0 1\n" IMM " phases=4)\n.tran 1m 1m uic\n.end\n",
      "phases must be an odd number from 3 to 15");
  bad("bad_phases17",
      "t\nN1 a n b n c n w m phases=17\nC1 w 0 1\n" IMM ")\n.tran 1m 1m uic\n.end\n",
      "bad_phases17.cir:2:");
  bad("bad_neg", "t\nN1 a n b n c n w m\nC1 w 0 1\n" IMM "\n+ lm=-1)\n.tran 1m 1m uic\n.end\n",
      "give xm or lm, not both");
  bad("bad_neg2",
      "t\nN1 a n b n c n w m xlr=-3\nC1 w 0 1\n.model m indmachine (poles=4 rs=0.4 "
      "rr=0.8 xls=0.75 xm=26)\n.tran 1m 1m uic\n.end\n",
      "bad_neg2.cir:2:");
  bad("bad_missing",
      "t\nN1 a n b n c n w m\nC1 w 0 1\n.model m indmachine (poles=4 rs=0.4 "
      "xls=0.75 xm=26 xlr=0.75)\n.tran 1m 1m uic\n.end\n",
      "missing required parameter rr");
  bad("bad_poles", "t\nN1 a n b n c n w m poles=3\nC1 w 0 1\n" IMM ")\n.tran 1m 1m uic\n.end\n",
      "poles must be even");
  bad("bad_shaft", "t\nN1 a n b n c n w m\n" IMM ")\n.tran 1m 1m uic\n.end\n",
      "shaft node is not connected");
  bad("bad_shaft0", "t\nN1 a n b n c n 0 m\n" IMM ")\n.tran 1m 1m uic\n.end\n",
      "bad_shaft0.cir:2:");
  bad("bad_short", "t\nN1 a a b n c n w m\nC1 w 0 1\n" IMM ")\n.tran 1m 1m uic\n.end\n",
      "both terminals of phase 1");
  bad("bad_init", "t\nN1 a n b n c n w m init=1\nC1 w 0 1\n" IMM ")\n.tran 1m 1m uic\n.end\n",
      "init=1 needs vinit");
}

int main(void) {
  snprintf(dir, sizeof dir, "/tmp/ipsim_im_%d", (int)getpid());
  char cmd[300];
  snprintf(cmd, sizeof cmd, "mkdir -p %s", dir);
  if (system(cmd)) return 1;
  if (!realpath("../machines", libdir)) return 1;
  /* Krause's 3-hp machine (machines/krause3hp.lib) at 220 V line-line */
  const mach k3 = {"k3", 3, 4, 0.435, 0.754, 26.13, 0.816, 0.754, 0.089, 220 / sqrt(3.0)};
  /* the paper's 15-phase 19 MW machine (machines/im19mw.lib), reactances at
   * 60 Hz from its inductances; 2400 V rms per phase is a test point */
  const double w60 = 2 * PI * 60;
  const mach m15 = {"m15",         15,    12,  0.122, w60 * 6.79e-3, w60 * 145e-3, 0.0357,
                    w60 * 7.62e-3, 15000, 2400};
  for (g_frame = 0; g_frame < 2; g_frame++) {
  printf("--- frame=%s ---\n", g_frame ? "rotor" : "stationary");
  const double slips[] = {0.01, 0.03, 0.1, 1, -0.02};
  const int conns[] = {Y_FLOAT_R, Y_GROUND, Y_FLOAT_R, Y_GROUND, Y_FLOAT_R};
  for (int i = 0; i < 5; i++) fixed_speed(&k3, slips[i], conns[i], 1, 0.1);
  /* from zero currents: the transient must die out into the same state */
  fixed_speed(&k3, 0.03, Y_FLOAT, 0, 0.6);
  fixed_speed(&k3, -0.02, Y_GROUND, 0, 0.6);
  const double slips15[] = {0.005, 0.01, 0.03, 1, -0.01};
  for (int i = 0; i < 5; i++) fixed_speed(&m15, slips15[i], OWN, 1, 0.1);
  harmonic_plane(&m15, 3);
  harmonic_plane(&m15, 0);
  equivalence(&k3, 5);
  equivalence(&k3, 9);
  equivalence(&k3, 15);
  krause_free(&k3);
  krause_loaded(&k3, 11.9);
  }
  g_frame = 0;
  frames_agree(&k3, Y_FLOAT, 1.0);
  frames_agree(&m15, OWN, 1.0);
  accessor();
  residual_signs();
  bad_params();
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  if (getenv("IM_KEEP") == NULL && system(cmd)) {
  }
  return CHECK_SUMMARY();
}
