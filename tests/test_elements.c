/* test_elements.c — the element conformance harness.
 *
 * Every element kind in the registry (el_count()/el_at()) must have at least
 * one deck below; for each deck the assembled circuit's Jacobian, as the
 * elements load it (ckt_jacobian: G = dF/dy, C = dF/dy' at CSC slots), is
 * compared entry by entry over the full dense n x n matrix with central
 * finite differences of ckt_residual at a seeded pseudo-random state.  An
 * entry outside the declared pattern reads as 0 in the dense matrix, so a
 * missing ckt_entry() shows up as a mismatch there.  Switching elements
 * (diode, switch) are driven into each state through ckt_settle and checked
 * in both.
 *
 * Then residuals at hand-chosen states against hand-computed values (the
 * sign convention of every element: F[node] = current leaving the node),
 * root functions (diode v - Vf, switch vc - threshold), the settle
 * hysteresis, and the diode's SPICE-model-to-line mapping (IS, N, RS, INOM ->
 * Vf, Ron) recovered from two residual evaluations.
 *
 * Runs with working directory tests/ (no files needed).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "circuit/ckt.h"
#include "elements/el.h"
#include "netlist/nl.h"

#include "check.h"

static int close_to(double got, double want, double rel, double abs_) {
  return fabs(got - want) <= rel * fabs(want) + abs_;
}

/* --- building a circuit from a deck string, as ipsim_run does ------------ */

typedef struct built {
  diag d;
  nl_deck *deck;
  an_settings s;
  ckt *k;
} built;

static int build(built *b, const char *text) {
  memset(b, 0, sizeof *b);
  diag_init(&b->d, stderr);
  b->d.quiet = 1;
  nl_options o = {.shape = el_card_shape};
  b->deck = nl_read_string(text, "conf.cir", &o, &b->d);
  if (!b->deck) return -1;
  if (an_read_directives(b->deck, &b->s, &b->d)) return -1;
  b->k = an_build(b->deck, &b->s, &b->d);
  return b->k ? 0 : -1;
}

static void unbuild(built *b) {
  ckt_free(b->k);
  an_settings_free(&b->s);
  nl_deck_free(b->deck);
}

/* 0-based index into y (size n) of a node, or -1 for ground / missing. */
static int node(const ckt *k, const char *name) {
  int i = ckt_find_node(k, name);
  return i > 0 ? i - 1 : -1;
}
/* 0-based index of an element's branch current. */
static int branch(const ckt *k, const char *el) {
  el_inst *e = ckt_find_element(k, el);
  if (!e || !e->ops->branch) return -1;
  return e->ops->branch(e) - 1;
}
/* 0-based index of an element's state unknown (capacitor voltage). */
static int state(const ckt *k, const char *el) {
  for (int i = 1; i <= k->n; i++)
    if (k->unk[i].kind == CKT_STATE && !strcmp(k->unk[i].name, el)) return i - 1;
  return -1;
}

/* --- the finite-difference Jacobian check --------------------------------- */

static unsigned long long rng_state;
static double rnd(void) { /* uniform in [-1, 1), 64-bit LCG (Knuth MMIX) */
  rng_state = rng_state * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(rng_state >> 11) / 4503599627370496.0 - 1.0;
}

/* Dense copy of the slot-indexed values vals (size nnz+1) of k's pattern. */
static void densify(const ckt *k, const double *vals, double *M) {
  int n = k->n;
  memset(M, 0, (size_t)n * (size_t)n * sizeof *M);
  for (int j = 0; j < n; j++)
    for (long p = k->colptr[j]; p < k->colptr[j + 1]; p++) M[k->rowind[p] * n + j] += vals[p + 1];
}

static double maxabs(const double *v, int n) {
  double m = 0;
  for (int i = 0; i < n; i++)
    if (fabs(v[i]) > m) m = fabs(v[i]);
  return m;
}

/* Compare ckt_jacobian with central differences of ckt_residual at (t, y, yp),
 * over every (row, col).  Returns the number of mismatches.  The elements
 * are piecewise linear (nonlinear == 0), so any step is exact up to
 * rounding; a large step keeps rounding (eps*|F|/h) far below the smallest
 * conductance we want to see (gmin = 1e-12). */
static int fd_check(const char *label, ckt *k, double t, const double *y, const double *yp) {
  int n = k->n, bad = 0;
  double *G = malloc((size_t)n * n * sizeof *G), *C = malloc((size_t)n * n * sizeof *C);
  double *yy = malloc((size_t)n * sizeof *yy), *yyp = malloc((size_t)n * sizeof *yyp);
  double *Fp = malloc((size_t)n * sizeof *Fp), *Fm = malloc((size_t)n * sizeof *Fm);
  ckt_jacobian(k, t, y, yp);
  densify(k, k->G, G);
  densify(k, k->C, C);
  /* the derivative of an algebraic unknown must not enter F: IDA would
   * integrate it without error control (and the consistent
   * initialization holds the wrong variables) */
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n && !k->unk[j + 1].differential; i++)
      if (C[i * n + j] != 0) {
        if (bad < 8)
          printf("  %s: dF/dy' nonzero in the column of algebraic unknown %s (row %s)\n", label,
                 k->unk[j + 1].name, k->unk[i + 1].name);
        bad++;
      }
  for (int wrt = 0; wrt < 2; wrt++) {      /* 0: d/dy, 1: d/dy' */
    for (int j = 0; j < n; j++) {
      memcpy(yy, y, (size_t)n * sizeof *yy);
      memcpy(yyp, yp, (size_t)n * sizeof *yyp);
      double *v = wrt ? yyp : yy;
      double x0 = v[j];
      double h = k->nonlinear ? 1e-6 * (1.0 + fabs(x0)) : 0.25 * (1.0 + fabs(x0));
      v[j] = x0 + h;
      ckt_residual(k, t, yy, yyp, Fp);
      v[j] = x0 - h;
      ckt_residual(k, t, yy, yyp, Fm);
      double fscale = fmax(maxabs(Fp, n), maxabs(Fm, n));
      for (int i = 0; i < n; i++) {
        double fd = (Fp[i] - Fm[i]) / (2 * h);
        double an = (wrt ? C : G)[i * n + j];
        double tol = k->nonlinear ? 1e-5 * (fabs(an) + 1.0)
                                  : 1e-10 * fabs(an) + 64 * 2.2e-16 * fscale / h +
                                        1e-15 /* FD noise on the 1e-12 tau_reg entries */;
        if (!(fabs(fd - an) <= tol)) {
          if (bad < 8)
            printf("  %s: %s[%d (%s)][%d (%s)] analytic %.17g, finite difference %.17g\n", label,
                   wrt ? "C" : "G", i + 1, k->unk[i + 1].name, j + 1, k->unk[j + 1].name, an, fd);
          bad++;
        }
      }
    }
  }
  free(G);
  free(C);
  free(yy);
  free(yyp);
  free(Fp);
  free(Fm);
  return bad;
}

static void random_state(int n, double *y, double *yp) {
  for (int i = 0; i < n; i++) {
    y[i] = 3.0 * rnd();
    yp[i] = 1e3 * rnd();
  }
}

/* Build deck, check the Jacobian at two random states. */
static void conform(const char *label, const char *text) {
  built b;
  if (build(&b, text)) {
    CHECK(0, "%s: deck does not build: %s", label, b.d.last);
    unbuild(&b);
    return;
  }
  ckt *k = b.k;
  double *y = calloc((size_t)k->n, sizeof *y), *yp = calloc((size_t)k->n, sizeof *yp);
  for (int rep = 0; rep < 2; rep++) {
    random_state(k->n, y, yp);
    int bad = fd_check(label, k, 1.234e-4, y, yp);
    CHECK(bad == 0, "%s: %d Jacobian entries differ from finite differences (rep %d)", label, bad,
          rep);
  }
  free(y);
  free(yp);
  unbuild(&b);
}

/* Switching elements: drive `el` into state on/off by choosing the voltage
 * between nodes pa and pb (for a diode: v(a)-v(b); for a switch: the
 * control nodes), settle, then check the Jacobian in that state. */
static void conform_switching(const char *label, const char *text, const char *pa,
                              const char *pb, double v_on, double v_off) {
  built b;
  if (build(&b, text)) {
    CHECK(0, "%s: deck does not build: %s", label, b.d.last);
    unbuild(&b);
    return;
  }
  ckt *k = b.k;
  int ia = node(k, pa), ib = node(k, pb);
  double *y = calloc((size_t)k->n, sizeof *y), *yp = calloc((size_t)k->n, sizeof *yp);
  double *F1 = calloc((size_t)k->n, sizeof *F1), *F2 = calloc((size_t)k->n, sizeof *F2);
  const double want[4] = {v_on, v_off, v_on, v_off};
  for (int rep = 0; rep < 4; rep++) {
    random_state(k->n, y, yp);
    double vb = ib >= 0 ? y[ib] : 0.0;
    y[ia] = vb + want[rep];
    int changed = ckt_settle(k, 0.0, y, yp, NULL);
    CHECK(changed == 1, "%s: settle to %s changed %d elements, want 1", label,
          rep % 2 ? "off" : "on", changed);
    CHECK(ckt_settle(k, 0.0, y, yp, NULL) == 0, "%s: a second settle must change nothing", label);
    char lab[128];
    snprintf(lab, sizeof lab, "%s (%s)", label, rep % 2 ? "off" : "on");
    /* a settled state is consistent: every root function is positive */
    double *g = calloc((size_t)k->nroots + 1, sizeof *g);
    ckt_roots(k, 0.0, y, yp, g);
    for (int r = 0; r < k->nroots; r++)
      CHECK(g[r] > 0, "%s: root %d = %g after settling, want > 0", lab, r, g[r]);
    free(g);
    int bad = fd_check(lab, k, 0.0, y, yp);
    CHECK(bad == 0, "%s: %d Jacobian entries differ from finite differences", lab, bad);
    /* the state really changed the residual: F in this state differs from
     * F after flipping (else both "states" could be the same stamp) */
    ckt_residual(k, 0.0, y, yp, rep % 2 ? F2 : F1);
    if (rep % 2) {
      double dif = 0;
      for (int i = 0; i < k->n; i++) dif = fmax(dif, fabs(F1[i] - F2[i]));
      CHECK(dif > 0, "%s: on and off states give the same residual", label);
    }
  }
  free(y);
  free(yp);
  free(F1);
  free(F2);
  unbuild(&b);
}

#define TRAN ".tran 1u 1m\n"
#define DMODEL ".model dm D(IS=1e-12 N=1 RS=1m)\n"
/* the same diode as one line (the tangent at INOM, diode.c) */
#define DLINE ".model dm D(IS=1e-12 N=1 RS=1m INOM=100)\n"
#define SWMODEL ".model sm SW(RON=0.5 ROFF=1meg VT=1 VH=0.2)\n"
#define HBMODEL ".model hbm hbridge (fc=1k vt=1.5 ron=0.1 ileak=0.01)\n"
#define HBLOAD "R1 p n 7\nR2 a b 2\nL1 a b 1m\nR3 c n 1\n"
#define SMMODEL ".model smm syncmachine (vrated=100 rs=0.1 xls=1 xmq=10 xmd=12 rkq1=0.5 xlkq1=2 rkq2=0.3 xlkq2=1.5 rkd=0.4 xlkd=1.2 rfd=0.2 xlfd=1.1)\n"

/* One deck (or more) per registry kind, by the kind's name (el_ops.kind).  Each has the element
 * under test with enough company to exercise every slot it stamps, with
 * no terminal on ground (ground columns would hide wrong slots) plus one
 * with a grounded terminal (the scratch slot 0 path). */
typedef struct kind_deck {
  const char *kind; /* el_ops.kind */
  const char *label;
  const char *text;
} kind_deck;

static const kind_deck DECKS[] = {
    {"resistor", "resistor", "t\nR1 a b 2k\n" TRAN},
    {"resistor", "resistor to ground", "t\nR1 a 0 47\nR2 a b 10 m=2\n" TRAN},
    {"capacitor", "capacitor", "t\nC1 a b 1u\n" TRAN},
    {"capacitor", "capacitor to ground", "t\nC1 0 a 3.3u ic=1\n" TRAN},
    {"inductor", "inductor", "t\nL1 a b 10m\n" TRAN},
    {"inductor", "inductor to ground", "t\nL1 0 a 2m ic=1\n" TRAN},
    {"mutual inductance", "mutual", "t\nL1 a b 10m\nL2 c d 40m\nK1 L1 L2 0.7\n" TRAN},
    {"mutual inductance", "mutual negative", "t\nL1 a 0 1m\nL2 0 c 4m\nL3 c d 1m\nK1 L2 L1 -0.3\nK2 L3 L1 0.9\n" TRAN},
    {"voltage source", "vsource dc", "t\nV1 a b DC 5\n" TRAN},
    {"voltage source", "vsource sin", "t\nV1 a 0 SIN(1 2 1k)\nR1 a 0 1\n" TRAN},
    {"current source", "isource", "t\nI1 a b 2m\nR1 a b 1k\nR2 b 0 1k\n" TRAN},
    {"voltage-controlled voltage source", "vcvs", "t\nE1 a b c d 3.5\nR1 c d 1\n" TRAN},
    {"voltage-controlled voltage source", "vcvs grounded", "t\nE1 a 0 c 0 -2\nR1 c 0 1\n" TRAN},
    {"voltage-controlled current source", "vccs", "t\nG1 a b c d 0.25\nR1 a b 1\nR2 c d 1\n" TRAN},
    {"voltage-controlled current source", "vccs grounded", "t\nG1 0 a c 0 4m\nR1 a 0 1\nR2 c 0 1\n" TRAN},
    {"current-controlled current source", "cccs", "t\nV1 c d 0\nF1 a b V1 7\nR1 a b 1\n" TRAN},
    {"current-controlled current source", "cccs on inductor", "t\nL1 c 0 1m\nF1 a 0 L1 -2\nR1 a 0 1\n" TRAN},
    {"current-controlled voltage source", "ccvs", "t\nV1 c d 0\nH1 a b V1 50\n" TRAN},
    {"current-controlled voltage source", "ccvs on ccvs", "t\nV1 c 0 1\nH1 a 0 V1 2\nH2 b 0 H1 3\n" TRAN},
    {"diode", "diode", "t\nD1 a b dm\n" DMODEL TRAN},
    {"diode", "diode line", "t\nD1 a b dm\n" DLINE TRAN},
    {"voltage-controlled switch", "switch", "t\nS1 a b c d sm\n" SWMODEL TRAN},
    {"current-controlled switch", "cswitch", "t\nV1 c d 0\nR1 c d 1\nW1 a b V1 wm\n.model wm CSW(IT=0.5 IH=0.1 RON=2 ROFF=1k)\n" TRAN},
    /* B sources: the smooth part's exact derivative (nonlinear: small FD steps) */
    {"behavioral source", "bsource V nonlinear", "t\nV1 c 0 1\nR1 c d 1\nR2 d 0 2\n"
     "B1 a b V = v(c)*v(d) + sin(v(c,d)) + exp(0.1*v(d))/(2+v(c)*v(c)) + 3*i(V1) + time*v(d)"
     " + pwr(v(c), 1.5) + atan2(v(c), 2) + sqrt(4 + v(d)^2) + tanh(v(c))"
     " + pow(v(c), 3) + pow(v(d), 2.5) + v(c)**2 + pwr(v(d), 0.7) + log(v(c)) + log10(v(d)^2)\nR3 a b 1\n" TRAN},
    {"behavioral source", "bsource I switching", "t\nR1 c 0 1\nR2 d 0 1\n"
     "B1 a 0 I = (v(c) > v(d) ? 2*v(c) : v(d)^2) + abs(v(c)-v(d)) + max(v(c), v(d), 0.5)"
     " + pwl(v(c), -1, 0, 0, 1, 2, 3) + uramp(v(d)) + limit(v(c), -0.5, 0.5) + u(v(d))"
     " + (v(c) < 1 && v(d) >= -1) + min(v(c), 2*v(d))\nR3 a 0 1\n" TRAN},
    {"behavioral source", "bsource V affine", "t\nR1 c 0 1\nB1 a b V = 2*v(c) - 3*v(a,c) + (time > 1m ? 1 : 0)\nR2 a b 1\nR3 b 0 1\n" TRAN},
    {"synchronous machine", "syncmachine", "t\nN1 a b c n w smm p0=50 q0=20\nC1 w 0 1\n" SMMODEL TRAN}, {"synchronous machine", "syncmachine fld 1 kq", "t\nN1 a b c n w f smm1 init=0\nC1 w 0 1\nR1 f 0 1\n.model smm1 syncmachine (vrated=100 poles=4 rs=0.1 lls=1m lmq=20m lmd=30m rkq1=0.5 llkq1=2m rkd=0.4 llkd=1.2m rfd=0.2 llfd=1.1m)\n" TRAN}, {"synchronous machine", "syncmachine exciter", "t\nN1 a b c 0 w smm exc=1 tr=0.5 p0=-30\nV1 w 0 377\n" SMMODEL TRAN},
    {"diode bridge", "bridge6 average", "t\nN1 a b c p n b6 fidelity=average rp=50\nR1 p n 1\n.model b6 bridge6 (ls=2m is=1e-12 rs=1m)\n" TRAN},
    {"diode bridge", "bridge6 average ls=0 grounded", "t\nN1 a b c p 0 b6 fidelity=1\nR1 p 0 1\n.model b6 bridge6 (ls=0 von=0.8 ron=1m f=50)\n" TRAN},
    {"diode bridge", "bridge6 average phasor", "t\n.options phasor=60\nN1 a b c p n b6 fidelity=average rp=50\nR1 p n 1\nRa a 0 1\nRb b 0 2\nLb b c 1m\nCc c 0 1u\n.model b6 bridge6 (ls=2m is=1e-12 rs=1m)\n" TRAN},
    {"diode bridge", "bridge6 average phasor ls=0", "t\n.options phasor=50\nN1 a b c p 0 b6 fidelity=1\nR1 p 0 1\nRa a b 1\n.model b6 bridge6 (ls=0 von=0.8 ron=1m f=50)\n" TRAN},
    {"diode bridge", "bridge6 switching", "t\nN1 a b c p n b6 rp=100\nR1 p n 1\n.model b6 bridge6 (ls=2m is=1e-12 rs=1m)\n" TRAN},
    {"diode bridge", "bridge6 switching ls=0", "t\nN1 a b c p 0 b6\nR1 p 0 1\n.model b6 bridge6 (von=0.8 ron=1m)\n" TRAN},
    {"field-oriented controller", "ifoc (rail 3 out)", "t\nVt tc 0 1.5\nVw w 0 2\nVd1 p1 q1 30\nVd2 p2 q2 25\nVd3 p3 q3 20\nRq1 q1 0 1\nRq2 q2 0 1\nRq3 q3 0 1\n"
     "N1 tc w p1 q1 p2 q2 p3 q3 d1 d2 d3 d4 d5 d6 d7 d8 d9 d10 d11 d12 d13 d14 d15 ctl isense=l tlim=2 k=0.5 tslew=3 vdcb=30 islim=100 lambda=1.5 en3=0\n"
     "E1 x1 0 d1 0 3\nL1 x1 0 1m\n"
     "E2 x2 0 d2 0 3\nL2 x2 0 1m\n"
     "E3 x3 0 d3 0 3\nL3 x3 0 1m\n"
     "E4 x4 0 d4 0 3\nL4 x4 0 1m\n"
     "E5 x5 0 d5 0 3\nL5 x5 0 1m\n"
     "E6 x6 0 d6 0 3\nL6 x6 0 1m\n"
     "E7 x7 0 d7 0 3\nL7 x7 0 1m\n"
     "E8 x8 0 d8 0 3\nL8 x8 0 1m\n"
     "E9 x9 0 d9 0 3\nL9 x9 0 1m\n"
     "E10 x10 0 d10 0 3\nL10 x10 0 1m\n"
     "E11 x11 0 d11 0 3\nL11 x11 0 1m\n"
     "E12 x12 0 d12 0 3\nL12 x12 0 1m\n"
     "E13 x13 0 d13 0 3\nL13 x13 0 1m\n"
     "E14 x14 0 d14 0 3\nL14 x14 0 1m\n"
     "E15 x15 0 d15 0 3\nL15 x15 0 1m\n"
     ".model ctl ifoc (kpx=0.5 kpy=0.4 kpz=0.7 kix=3 kiy=2 kiz=4)\n" TRAN},
    {"field-oriented controller", "ifoc (all rails)", "t\nVt tc 0 1.5\nVw w 0 2\nVd1 p1 q1 30\nVd2 p2 q2 25\nVd3 p3 q3 20\nRq1 q1 0 1\nRq2 q2 0 1\nRq3 q3 0 1\n"
     "N1 tc w p1 q1 p2 q2 p3 q3 d1 d2 d3 d4 d5 d6 d7 d8 d9 d10 d11 d12 d13 d14 d15 ctl isense=l tlim=2 k=0.5 tslew=3 vdcb=30 islim=100 lambda=1.5\n"
     "E1 x1 0 d1 0 3\nL1 x1 0 1m\n"
     "E2 x2 0 d2 0 3\nL2 x2 0 1m\n"
     "E3 x3 0 d3 0 3\nL3 x3 0 1m\n"
     "E4 x4 0 d4 0 3\nL4 x4 0 1m\n"
     "E5 x5 0 d5 0 3\nL5 x5 0 1m\n"
     "E6 x6 0 d6 0 3\nL6 x6 0 1m\n"
     "E7 x7 0 d7 0 3\nL7 x7 0 1m\n"
     "E8 x8 0 d8 0 3\nL8 x8 0 1m\n"
     "E9 x9 0 d9 0 3\nL9 x9 0 1m\n"
     "E10 x10 0 d10 0 3\nL10 x10 0 1m\n"
     "E11 x11 0 d11 0 3\nL11 x11 0 1m\n"
     "E12 x12 0 d12 0 3\nL12 x12 0 1m\n"
     "E13 x13 0 d13 0 3\nL13 x13 0 1m\n"
     "E14 x14 0 d14 0 3\nL14 x14 0 1m\n"
     "E15 x15 0 d15 0 3\nL15 x15 0 1m\n"
     ".model ctl ifoc (kpx=0.5 kpy=0.4 kpz=0.7 kix=3 kiy=2 kiz=4)\n" TRAN},
    {"induction machine", "indmachine 3-phase floating Y", "t\nN1 a n b n c n w imm\nC1 w 0 1\nR1 n 0 1k\n.model imm indmachine (poles=4 rs=0.4 rr=0.8 xls=0.75 xm=26 xlr=0.75)\n" TRAN},
    {"induction machine", "indmachine 5-phase grounded", "t\nN1 a 0 b 0 c d e f g h w imm5 lls=2m lm=50m llr=3m\nV1 w 0 150\n.model imm5 indmachine (phases=5 poles=2 rs=0.4 rr=0.8)\n" TRAN},
    {"induction machine", "indmachine 15-phase", "t\nN1 a1 n a2 n a3 n a4 n a5 n a6 n a7 n a8 n a9 n a10 n a11 n a12 n a13 n a14 n a15 n w im15\nC1 w 0 1\nR1 n 0 1k\n.model im15 indmachine (phases=15 poles=12 rs=0.122 rr=0.0357 lls=6.79m llr=7.62m lm=145m)\n" TRAN},
    /* frame=rotor (indmachine_rotor.c): floating Y (the tau_reg cut-set columns), own windings */
    {"induction machine", "indmachine rotor frame 3-phase floating Y", "t\nN1 a n b n c n w imm frame=rotor\nC1 w 0 1\n.model imm indmachine (poles=4 rs=0.4 rr=0.8 xls=0.75 xm=26 xlr=0.75)\n" TRAN},
    {"induction machine", "indmachine rotor frame 15-phase", "t\nN1 a1 b1 a2 b2 a3 b3 a4 b4 a5 b5 a6 b6 a7 b7 a8 b8 a9 b9 a10 b10 a11 b11 a12 b12 a13 b13 a14 b14 a15 b15 w im15 frame=rotor\nC1 w 0 1\n.model im15 indmachine (phases=15 poles=12 rs=0.122 rr=0.0357 lls=6.79m llr=7.62m lm=145m)\n" TRAN},
    {"hbridge", "hbridge", "t\nN1 p n a b c hbm vt=0\n" HBLOAD HBMODEL TRAN},
    {"hbridge", "hbridge grounded regular", "t\nN1 p 0 a b c hbm sampling=regular\nR1 p 0 7\nR2 a b 2\nR3 c 0 1\n" HBMODEL TRAN},
    {"hbridge", "hbridge average", "t\nN1 p n a b c hbm fidelity=average\n" HBLOAD HBMODEL TRAN},
    {"hbridge", "hbridge average saturated", "t\nN1 p n a b c hbm fidelity=1 vt=0\n" HBLOAD HBMODEL TRAN},
    {"hbridge", "hbridge disabled", "t\nN1 p n a b c hbm enable=0\n" HBLOAD HBMODEL TRAN},
    {"propeller", "propeller", "t\nN1 s u pm\nC1 s 0 1\nC2 u 0 1\n.model pm propeller (d=5.2 pd=1.1 ear=0.8 z=5 w=0.09 t=0.09 etab=0.98)\n" TRAN}, {"hull", "hull", "t\nN1 u hm\nC1 u 0 1\n.model hm hull (l=142 s=2950)\n" TRAN}, {"hull", "hull holtrop 1982", "t\nN1 u hm\nC1 u 0 1\n.model hm hull (holtrop=1982 l=205 b=32 t=10 vol=37500 cm=0.98 cwp=0.75 lcb=-0.75 abt=20 hb=4 at=16 cstern=10 s=7381.45 sapp=50 ie=12.08)\n" TRAN}, {"hull", "hull holtrop 1984", "t\nN1 u hm\nC1 u 0 1\n.model hm hull (holtrop=1984 l=142 b=19 t=6 vol=8400 cm=0.82 cwp=0.78 at=10 s=0 sapp=200 k2=2.3 ca=1e-4 hca=0)\n" TRAN}, {"sea", "sea", "t\nN1 u sm2\nR1 u 0 1\n.model sm2 sea (hs=5 n=20)\n" TRAN},
};

static void test_registry_coverage(void) {
  for (int i = 0; i < el_count(); i++) {
    const el_ops *o = el_at(i);
    int found = 0;
    for (size_t j = 0; j < sizeof DECKS / sizeof DECKS[0]; j++) found += !strcmp(DECKS[j].kind, o->kind);
    CHECK(found > 0, "element kind '%s' (%c) has no conformance deck: add one to DECKS", o->kind,
          o->letter);
    if (o->model_type)
      CHECK(o->letter == 'n' && el_lookup_model_type(o->model_type) == o,
            "device kind '%s' must be an N card found by its model type '%s'", o->kind, o->model_type);
    else
      CHECK(el_lookup(o->letter) == o, "el_lookup('%c') does not return registry entry %d",
            o->letter, i);
    CHECK(o->kind && o->syntax && o->parse, "kind %d lacks a name, syntax or parser", i);
    /* evaluation ops come in pairs: a residual needs its Jacobian (except a
     * source with no y dependence), roots need nroots */
    CHECK(!o->roots == !o->nroots, "%s: roots and nroots must both be given", o->kind);
    CHECK(o->residual != NULL, "%s: no residual", o->kind);
  }
  CHECK(el_at(-1) == NULL && el_at(el_count()) == NULL, "el_at out of range must be NULL");
  CHECK(el_lookup('q') == NULL, "el_lookup('q') must be NULL");
}

/* The H-bridge in each leg state and conduction state: drive ctl above and
 * below the carrier (t = 0: carrier at its valley, -1 ... so use t at the
 * peak too), and the leg voltages outside the +-vt band both ways, settle
 * until nothing changes, check the Jacobian, and that every root is > 0. */
static void conform_hbridge(const char *label, const char *text) {
  built b;
  if (build(&b, text)) {
    CHECK(0, "%s: deck does not build: %s", label, b.d.last);
    unbuild(&b);
    return;
  }
  ckt *k = b.k;
  int ip = node(k, "p"), in = node(k, "n"), ia = node(k, "a"), ib = node(k, "b"), ic = node(k, "c");
  double *y = calloc((size_t)k->n, sizeof *y), *yp = calloc((size_t)k->n, sizeof *yp);
  double *g = calloc((size_t)k->nroots + 1, sizeof *g);
  el_inst *hb = ckt_find_element(k, "n1");
  int bra = hb->ops->branch_n(hb, 0) - 1, brb = hb->ops->branch_n(hb, 1) - 1;
  const double tpeak = 0.5e-3; /* fc = 1 kHz: the carrier is +1 at 0.5 ms */
  for (int rep = 0; rep < 4; rep++) {
    random_state(k->n, y, yp);
    double t = rep % 2 ? tpeak : 0.0, vn = in >= 0 ? y[in] : 0.0;
    y[ip] = vn + 100.0;
    y[ic] = vn + (rep < 2 ? 0.3 : -0.3); /* d: above the valley, below the peak */
    /* leg outputs 10 V outside the band, one up and one down */
    int sgn = rep / 2 ? 1 : -1, passes = 0;
    for (; passes < 6; passes++) {
      /* vd = v(n) + q vdc - v(x) is then > vt or < -vt whatever q is:
       * the blocked legs conduct (P or N) */
      y[ia] = vn + 50.0 - sgn * 60.0;
      y[ib] = vn + 50.0 + sgn * 60.0;
      y[bra] = sgn * 3.0; /* and the currents of those conduction states */
      y[brb] = -sgn * 3.0;
      if (ckt_settle(k, t, y, yp, NULL) == 0) break;
    }
    CHECK(passes < 6, "%s rep %d: settle does not converge", label, rep);
    char lab[128];
    snprintf(lab, sizeof lab, "%s (state %d)", label, rep);
    int bad = fd_check(lab, k, t, y, yp);
    CHECK(bad == 0, "%s: %d Jacobian entries differ from finite differences", lab, bad);
    ckt_roots(k, t, y, yp, g);
    for (int r = 0; r < k->nroots; r++) CHECK(g[r] > 0, "%s: root %d = %g after settling", lab, r, g[r]);
  }
  free(g);
  free(y);
  free(yp);
  unbuild(&b);
}

static void test_jacobians(void) {
  for (size_t j = 0; j < sizeof DECKS / sizeof DECKS[0]; j++) {
    if (!strcmp(DECKS[j].kind, "diode"))
      conform_switching(DECKS[j].label, DECKS[j].text, "a", "b", 1.5, 0.2);
    else if (!strcmp(DECKS[j].kind, "voltage-controlled switch"))
      conform_switching(DECKS[j].label, DECKS[j].text, "c", "d", 1.5, 0.5);
    else if (!strcmp(DECKS[j].kind, "hbridge")) {
      conform(DECKS[j].label, DECKS[j].text);
      conform_hbridge(DECKS[j].label, DECKS[j].text);
    } else
      conform(DECKS[j].label, DECKS[j].text);
  }
  /* the averaged cell on a phasor network (hbridge.c: envelopes on a, b, ctl; dc p, n) */
  conform("hbridge average on a phasor network",
          "t\n.options phasor=60\nV1 c 0 SIN(0 0.8 60)\nN1 p 0 a b c hbm fidelity=average\n"
          "R1 a m 2\nL1 m b 1m\nR2 p 0 50\nC1 p 0 1m\n.model hbm hbridge (fc=2000 ron=1m)\n" TRAN);
  conform_hbridge("hbridge vt unipolar",
                  "t\nN1 p n a b c hbm mode=unipolar\n" HBLOAD HBMODEL TRAN);
  conform_hbridge("hbridge vt bipolar", "t\nN1 p n a b c hbm\n" HBLOAD HBMODEL TRAN);
  /* a mix of everything in one circuit, sharing nodes (slots summed) */
  conform("mixed",
          "t\nV1 in 0 SIN(0 1 50)\nR1 in a 1\nL1 a b 1m\nL2 b 0 2m\nK1 L1 L2 0.5\nC1 b 0 1u\n"
          "E1 e 0 a b 2\nG1 a e b 0 0.1\nF1 e b V1 3\nH1 h 0 L2 4\nR2 h e 10\nI1 e 0 1\n" TRAN);
  conform_switching("diode in a mix", "t\nV1 in 0 1\nR1 in a 1\nD1 a b dm\nC1 b 0 1u\n" DMODEL TRAN,
                    "a", "b", 2.0, -1.0);
  conform_switching("switch in a mix",
                    "t\nV1 c 0 1\nS1 c b c d sm\nR1 d 0 1\nL1 b 0 1m\n" SWMODEL TRAN, "c", "d", 1.5,
                    0.5);
}

/* --- residuals at hand-chosen states -------------------------------------- */

typedef struct probe {
  built b;
  double *y, *yp, *F, *g;
} probe;

static int open_state(probe *s, const char *text) {
  memset(s, 0, sizeof *s);
  if (build(&s->b, text)) {
    CHECK(0, "deck does not build: %s\n%s", s->b.d.last, text);
    unbuild(&s->b);
    return -1;
  }
  int n = s->b.k->n;
  s->y = calloc((size_t)n, sizeof *s->y);
  s->yp = calloc((size_t)n, sizeof *s->yp);
  s->F = calloc((size_t)n, sizeof *s->F);
  s->g = calloc((size_t)s->b.k->nroots + 1, sizeof *s->g);
  return 0;
}
static void close_state(probe *s) {
  free(s->y);
  free(s->yp);
  free(s->F);
  free(s->g);
  unbuild(&s->b);
}
static void eval(probe *s, double t) { ckt_residual(s->b.k, t, s->y, s->yp, s->F); }

/* Root functions (el.h): positive while the element's state is consistent,
 * the event is the fall through zero; the value is the distance to the
 * threshold that would change the state, give or take a margin of a few
 * nV that the elements add against re-triggering (diode.c, switch.c). */
#define ROOT(got, want, what) \
  CHECK(fabs((got) - (want)) <= 1e-6, "%s = %.12g, want %.12g", what, (got), (want))

#define EQ(got, want, what) \
  CHECK(close_to((got), (want), 1e-12, 1e-15), "%s = %.17g, want %.17g", what, (got), (want))

static void test_residual_passives(void) {
  probe s;
  /* resistor: 2 kOhm, v(a) = 3, v(b) = 1: 1 mA leaves a, enters b */
  if (!open_state(&s, "t\nR1 a b 2k\n" TRAN)) {
    ckt *k = s.b.k;
    int a = node(k, "a"), b = node(k, "b");
    CHECK(k->n == 2, "resistor: n = %d, want 2", k->n);
    s.y[a] = 3;
    s.y[b] = 1;
    eval(&s, 0);
    EQ(s.F[a], 1e-3, "R F[a]");
    EQ(s.F[b], -1e-3, "R F[b]");
    close_state(&s);
  }
  /* m=4 divides R: 1 kOhm / 4 = 250 Ohm */
  if (!open_state(&s, "t\nR1 a 0 1k m=4\n" TRAN)) {
    s.y[node(s.b.k, "a")] = 1;
    eval(&s, 0);
    EQ(s.F[node(s.b.k, "a")], 4e-3, "R m=4 F[a]");
    close_state(&s);
  }
  /* capacitor 1 uF: state vc = 2 with vc' = 1000 V/s, v(a) = 3, v(b) = 0.5:
   * current C*vc' = 1 mA leaves a; constraint vc - (va - vb) = 2 - 2.5 */
  if (!open_state(&s, "t\nC1 a b 1u\n" TRAN)) {
    ckt *k = s.b.k;
    int a = node(k, "a"), b = node(k, "b"), x = state(k, "c1");
    CHECK(x >= 0 && k->unk[x + 1].differential, "capacitor has a differential state unknown");
    if (x >= 0) {
      s.y[a] = 3;
      s.y[b] = 0.5;
      s.y[x] = 2;
      s.yp[x] = 1000;
      s.yp[a] = 1e6; /* node derivatives must not enter F */
      eval(&s, 0);
      EQ(s.F[a], 1e-3, "C F[a]");
      EQ(s.F[b], -1e-3, "C F[b]");
      /* vc + tau_reg*vc' - (va - vb), tau_reg = 1 ps (capacitor.c) */
      EQ(s.F[x], -0.5 + 1e-12 * 1000, "C constraint");
    }
    close_state(&s);
  }
  /* inductor 10 mH, branch current 0.3 A rising at 50 A/s, v(a) = 2, v(b) = 0.5:
   * 0.3 A leaves a; branch equation va - vb - L i' = 1.5 - 0.5 */
  if (!open_state(&s, "t\nL1 a b 10m\n" TRAN)) {
    ckt *k = s.b.k;
    int a = node(k, "a"), b = node(k, "b"), br = branch(k, "l1");
    CHECK(br >= 0 && k->unk[br + 1].differential && k->unk[br + 1].kind == CKT_BRANCH,
          "inductor has a differential branch current");
    if (br >= 0) {
      s.y[a] = 2;
      s.y[b] = 0.5;
      s.y[br] = 0.3;
      s.yp[br] = 50;
      eval(&s, 0);
      /* terminal current i + tau_reg*i' (inductor.c) */
      EQ(s.F[a], 0.3 + 1e-12 * 50, "L F[a]");
      EQ(s.F[b], -0.3 - 1e-12 * 50, "L F[b]");
      EQ(s.F[br], 1.0, "L branch equation");
    }
    close_state(&s);
  }
  /* mutual: L1 = 10 mH, L2 = 40 mH, k = 0.7 -> M = 0.7*sqrt(4e-4) = 14 mH.
   * i1' = 100, i2' = -30, all node voltages 0:
   *   F[br1] = -L1 i1' - M i2' = -1 + 0.42,  F[br2] = -L2 i2' - M i1' = 1.2 - 1.4 */
  if (!open_state(&s, "t\nL1 a b 10m\nL2 c d 40m\nK1 L1 L2 0.7\n" TRAN)) {
    ckt *k = s.b.k;
    int b1 = branch(k, "l1"), b2 = branch(k, "l2");
    s.yp[b1] = 100;
    s.yp[b2] = -30;
    eval(&s, 0);
    EQ(s.F[b1], -1.0 + 0.42, "K F[br1]");
    EQ(s.F[b2], 1.2 - 1.4, "K F[br2]");
    close_state(&s);
  }
}

static void test_residual_sources(void) {
  probe s;
  /* V source: branch current 2 A leaves a through the source; branch
   * equation v(a) - v(b) - E(t), SIN(1 2 1k) at t = 0.1 ms: 1 + 2 sin(0.2 pi) */
  if (!open_state(&s, "t\nV1 a b SIN(1 2 1k)\n" TRAN)) {
    ckt *k = s.b.k;
    int a = node(k, "a"), b = node(k, "b"), br = branch(k, "v1");
    CHECK(br >= 0 && !k->unk[br + 1].differential, "V source branch current is algebraic");
    s.y[a] = 4;
    s.y[b] = 1;
    s.y[br] = 2;
    eval(&s, 1e-4);
    EQ(s.F[a], 2.0, "V F[a]");
    EQ(s.F[b], -2.0, "V F[b]");
    EQ(s.F[br], 3.0 - (1.0 + 2.0 * sin(0.2 * M_PI)), "V branch equation");
    close_state(&s);
  }
  /* I source 2 mA: leaves a (n+), enters b */
  if (!open_state(&s, "t\nI1 a b DC 2m\nR1 a b 1\n" TRAN)) {
    ckt *k = s.b.k;
    eval(&s, 0);
    EQ(s.F[node(k, "a")], 2e-3, "I F[a]");
    EQ(s.F[node(k, "b")], -2e-3, "I F[b]");
    close_state(&s);
  }
  /* E: gain 3.5, v(a)=10 v(b)=2 v(c)=3 v(d)=1, i = 0.1:
   * branch: 8 - 3.5*2 = 1; F[a] = 0.1 */
  if (!open_state(&s, "t\nE1 a b c d 3.5\n" TRAN)) {
    ckt *k = s.b.k;
    int br = branch(k, "e1");
    s.y[node(k, "a")] = 10;
    s.y[node(k, "b")] = 2;
    s.y[node(k, "c")] = 3;
    s.y[node(k, "d")] = 1;
    s.y[br] = 0.1;
    eval(&s, 0);
    EQ(s.F[br], 1.0, "E branch equation");
    EQ(s.F[node(k, "a")], 0.1, "E F[a]");
    EQ(s.F[node(k, "b")], -0.1, "E F[b]");
    EQ(s.F[node(k, "c")], 0.0, "E F[c] (control draws no current)");
    close_state(&s);
  }
  /* G: gm 0.25, vc = 3 - 1: 0.5 A leaves a */
  if (!open_state(&s, "t\nG1 a b c d 0.25\n" TRAN)) {
    ckt *k = s.b.k;
    s.y[node(k, "c")] = 3;
    s.y[node(k, "d")] = 1;
    eval(&s, 0);
    EQ(s.F[node(k, "a")], 0.5, "G F[a]");
    EQ(s.F[node(k, "b")], -0.5, "G F[b]");
    EQ(s.F[node(k, "c")], 0.0, "G F[c]");
    close_state(&s);
  }
  /* F: gain 7 times i(V1) = 0.01 -> 0.07 A leaves a */
  if (!open_state(&s, "t\nV1 c d 0\nF1 a b V1 7\n" TRAN)) {
    ckt *k = s.b.k;
    s.y[branch(k, "v1")] = 0.01;
    eval(&s, 0);
    EQ(s.F[node(k, "a")], 0.07, "F F[a]");
    EQ(s.F[node(k, "b")], -0.07, "F F[b]");
    close_state(&s);
  }
  /* H: r = 50 Ohm, i(V1) = 0.1, v(a) - v(b) = 4, own current 0.2:
   * branch: 4 - 5 = -1 */
  if (!open_state(&s, "t\nV1 c d 0\nH1 a b V1 50\n" TRAN)) {
    ckt *k = s.b.k;
    int bh = branch(k, "h1");
    CHECK(bh >= 0 && bh != branch(k, "v1"), "H has a branch current of its own");
    s.y[branch(k, "v1")] = 0.1;
    s.y[node(k, "a")] = 5;
    s.y[node(k, "b")] = 1;
    s.y[bh] = 0.2;
    eval(&s, 0);
    EQ(s.F[bh], -1.0, "H branch equation");
    EQ(s.F[node(k, "a")], 0.2, "H F[a]");
    close_state(&s);
  }
}

/* v(i) of the exponential diode with series resistance */
static double vdiode(double i, double is, double n, double rs) {
  return n * 0.025864186 * log(1 + i / is) + rs * i;
}

static void test_diode(void) {
  probe s;
  /* Expected line: the tangent of v(i) at INOM = 100 A.  Ron by a central
   * difference of v(i) (not the closed form the code uses), Vf = v(INOM) -
   * Ron*INOM.  Numbers: nVt = 25.864 mV, ln(1e14) = 32.236,
   * v(100) = 0.83376 + 0.1 = 0.93376 V, Ron = 25.864e-3/100 + 1e-3 =
   * 1.25864 mOhm, Vf = 0.93376 - 0.125864 = 0.80790 V. */
  double I0 = 100, hI = 1e-3;
  double ron = (vdiode(I0 + hI, 1e-12, 1, 1e-3) - vdiode(I0 - hI, 1e-12, 1, 1e-3)) / (2 * hI);
  double vf = vdiode(I0, 1e-12, 1, 1e-3) - ron * I0;
  CHECK(fabs(vf - 0.808) < 5e-4, "expected Vf %.6f is not ~0.808 V", vf);
  CHECK(fabs(ron - 1.259e-3) < 1e-6, "expected Ron %.6g is not ~1.259 mOhm", ron);

  if (!open_state(&s, "t\nD1 a 0 dm\n" DLINE TRAN)) {
    ckt *k = s.b.k;
    int a = node(k, "a");
    CHECK(k->nroots == 1, "diode: %d roots, want 1", k->nroots);
    /* on: from two points of the line, its slope and intercept */
    s.y[a] = 1.5;
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 1, "diode at 1.5 V turns on");
    eval(&s, 0);
    double i1 = s.F[a];
    s.y[a] = 1.0;
    eval(&s, 0);
    double i2 = s.F[a];
    double ron_got = (1.5 - 1.0) / (i1 - i2), vf_got = 1.0 - i2 * ron_got;
    CHECK(close_to(ron_got, ron, 1e-6, 0), "Ron from residuals %.9g, want %.9g", ron_got, ron);
    CHECK(close_to(vf_got, vf, 1e-6, 0), "Vf from residuals %.9g, want %.9g", vf_got, vf);
    CHECK(close_to(i2, (1.0 - vf) / ron, 1e-6, 0), "diode current at 1 V %.9g, want %.9g", i2,
          (1.0 - vf) / ron);
    /* root v - Vf, in both states */
    s.y[a] = 0.9;
    ckt_roots(k, 0, s.y, s.yp, s.g);
    ROOT(s.g[0], 0.9 - vf, "diode root, on at 0.9 V (v - Vf)");
    /* hysteresis-free: on stays on down to v = Vf (inclusive) */
    s.y[a] = vf + 1e-9;
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 0, "diode on just above Vf stays on");
    s.y[a] = vf - 1e-6;
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 1, "diode on below Vf turns off");
    /* off: i = gmin*v (default gmin 1e-12); the root is still v - Vf */
    s.y[a] = -100;
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 0, "diode off at -100 V stays off");
    eval(&s, 0);
    EQ(s.F[a], -100e-12, "diode off current at -100 V");
    ckt_roots(k, 0, s.y, s.yp, s.g);
    ROOT(s.g[0], vf + 100, "diode root, off at -100 V (Vf - v)");
    s.y[a] = 1.0;
    ckt_roots(k, 0, s.y, s.yp, s.g);
    ROOT(s.g[0], vf - 1.0, "diode root, off at 1 V (inconsistent: negative)");
    s.y[a] = vf - 1e-9;
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 0, "diode off just below Vf stays off");
    close_state(&s);
  }
  /* gmin from .options reaches the off diode */
  if (!open_state(&s, "t\nD1 a b dm\n.options gmin=1e-6\n" DLINE TRAN)) {
    ckt *k = s.b.k;
    s.y[node(k, "a")] = 0.3;
    s.y[node(k, "b")] = 0.5;
    eval(&s, 0);
    EQ(s.F[node(k, "a")], -0.2e-6, "off diode with gmin=1e-6");
    close_state(&s);
  }
  /* area 2: IS, INOM scale up, RS down: the line of two diodes in parallel,
   * i.e. the same Vf and half the Ron */
  if (!open_state(&s, "t\nD1 a 0 dm 2\n" DLINE TRAN)) {
    ckt *k = s.b.k;
    int a = node(k, "a");
    s.y[a] = 1.2;
    ckt_settle(k, 0, s.y, s.yp, NULL);
    eval(&s, 0);
    CHECK(close_to(s.F[a], 2 * (1.2 - vf) / ron, 1e-6, 0), "area=2 diode current %.9g, want %.9g",
          s.F[a], 2 * (1.2 - vf) / ron);
    close_state(&s);
  }
  /* VON / RON set the line directly, and INOM moves the tangent point */
  if (!open_state(&s, "t\nD1 a 0 dl\n.model dl D(VON=0.7 RON=10m)\n" TRAN)) {
    ckt *k = s.b.k;
    int a = node(k, "a");
    s.y[a] = 1.2;
    ckt_settle(k, 0, s.y, s.yp, NULL);
    eval(&s, 0);
    EQ(s.F[a], 50.0, "VON=0.7 RON=10m diode at 1.2 V");
    close_state(&s);
  }
  if (!open_state(&s, "t\nD1 a 0 di\n.model di D(IS=1e-12 N=1 RS=1m INOM=1k)\n" TRAN)) {
    ckt *k = s.b.k;
    int a = node(k, "a");
    double r2 = (vdiode(1000 + hI, 1e-12, 1, 1e-3) - vdiode(1000 - hI, 1e-12, 1, 1e-3)) / (2 * hI);
    double v2 = vdiode(1000, 1e-12, 1, 1e-3) - r2 * 1000;
    s.y[a] = 2.5;
    ckt_settle(k, 0, s.y, s.yp, NULL);
    eval(&s, 0);
    CHECK(close_to(s.F[a], (2.5 - v2) / r2, 1e-6, 0), "INOM=1k diode current %.9g, want %.9g",
          s.F[a], (2.5 - v2) / r2);
    /* the line passes through the exponential's point at INOM */
    s.y[a] = vdiode(1000, 1e-12, 1, 1e-3);
    eval(&s, 0);
    CHECK(close_to(s.F[a], 1000, 1e-6, 0), "line at v(INOM) gives %.9g A, want 1000", s.F[a]);
    close_state(&s);
  }
  /* "off" on the card: starts off even at a forward bias until settled */
  if (!open_state(&s, "t\nD1 a 0 dm off\n" DLINE TRAN)) {
    ckt *k = s.b.k;
    s.y[node(k, "a")] = 2;
    eval(&s, 0);
    EQ(s.F[node(k, "a")], 2e-12, "diode declared off conducts gmin only");
    close_state(&s);
  }
}

/* The multi-segment curve (diode.c, no INOM/VON/RON): at every current from
 * 1 uA to 10 kA the voltage at which the element carries that current
 * (bisection on its residual, the segment settled at each trial voltage) is
 * within 10 mV of the exponential v(i) for a power, a rectifier and a
 * small-signal model, and it is not the old single line (which is 0.4 V off
 * at 1 mA); the segments' states are consistent (roots > 0) where settled. */
static void test_diode_curve(void) {
  static const struct {
    const char *model;
    double is, n, rs;
  } M[] = {{".model dm D(IS=1e-12 N=1 RS=1m)\n", 1e-12, 1, 1e-3},
           {".model dm D(IS=7.02767n RS=0.0341512 N=1.80803)\n", 7.02767e-9, 1.80803, 0.0341512},
           {".model dm D(IS=2.52n RS=0.568 N=1.752)\n", 2.52e-9, 1.752, 0.568}};
  for (size_t m = 0; m < sizeof M / sizeof M[0]; m++) {
    probe s;
    char deck[256];
    snprintf(deck, sizeof deck, "t\nD1 a 0 dm\n%s" TRAN, M[m].model);
    if (open_state(&s, deck)) continue;
    ckt *k = s.b.k;
    int a = node(k, "a");
    double worst = 0, worst_i = 0;
    for (double i = 1e-6; i <= 1.0001e4; i *= 1.9953) { /* 0.3 decade steps */
      double lo = -1, hi = 1e4;
      for (int it = 0; it < 200; it++) {
        double v = 0.5 * (lo + hi);
        s.y[a] = v;
        for (int p = 0; p < 100 && ckt_settle(k, 0, s.y, s.yp, NULL); p++) {}
        eval(&s, 0);
        if (s.F[a] > i) hi = v;
        else lo = v;
      }
      ckt_roots(k, 0, s.y, s.yp, s.g);
      CHECK(s.g[0] > 0 && s.g[1] > 0, "model %zu at %g A: settled state has a root %g, %g", m, i,
            s.g[0], s.g[1]);
      double err = fabs(0.5 * (lo + hi) - vdiode(i, M[m].is, M[m].n, M[m].rs));
      if (err > worst) worst = err, worst_i = i;
    }
    CHECK(worst <= 8.0001e-3, "model %zu: the curve is %.4g V off the exponential at %g A", m, worst,
          worst_i);
    CHECK(worst > 1e-3, "model %zu: %.3g V off at most: no segments at all?", m, worst);
    close_state(&s);
  }
}

/* B sources: the switching states settle to a consistent set (every root
 * function positive) from random solutions, and in each the Jacobian matches
 * finite differences; a comparator's output follows its settled choice; an
 * affine expression keeps the circuit piecewise linear, a product does not. */
static void test_bsource(void) {
  static const char *deck =
      "t\nR1 c 0 1\nR2 d 0 1\n"
      "B1 a 0 I = (v(c) > v(d) ? 2*v(c) : v(d)^2) + abs(v(c)-v(d)) + max(v(c), v(d), 0.5)"
      " + pwl(v(c), -1, 0, 0, 1, 2, 5) + uramp(v(d)) + limit(v(c), -0.5, 0.5) + u(v(d))"
      " + min(v(c), 2*v(d))\nR3 a 0 1\n" TRAN;
  built b;
  if (build(&b, deck)) {
    CHECK(0, "bsource deck does not build: %s", b.d.last);
    unbuild(&b);
    return;
  }
  ckt *k = b.k;
  CHECK(k->nroots == 1 + 1 + 2 + 2 + 1 + 2 + 1 + 1, "bsource: %d roots, want 11", k->nroots);
  double *y = calloc((size_t)k->n, sizeof *y), *yp = calloc((size_t)k->n, sizeof *yp);
  double *g = calloc((size_t)k->nroots, sizeof *g), *F = calloc((size_t)k->n, sizeof *F);
  int ic = node(k, "c"), id = node(k, "d"), ia = node(k, "a");
  for (int rep = 0; rep < 6; rep++) {
    random_state(k->n, y, yp);
    int passes = 0;
    while (passes < 10 && ckt_settle(k, 0, y, yp, NULL)) passes++;
    CHECK(passes < 10, "bsource rep %d: settle does not converge", rep);
    ckt_roots(k, 0, y, yp, g);
    for (int r = 0; r < k->nroots; r++) CHECK(g[r] > 0, "bsource rep %d: root %d = %g after settling", rep, r, g[r]);
    char lab[64];
    snprintf(lab, sizeof lab, "bsource settled state %d", rep);
    CHECK(fd_check(lab, k, 0, y, yp) == 0, "%s: Jacobian differs from finite differences", lab);
    /* the value, computed here independently */
    double c = y[ic], d = y[id];
    double pw = c < 0 ? c + 1 : 1 + 2 * c; /* ngspice: the end segments extended */
    double want = (c > d ? 2 * c : d * d) + fabs(c - d) + fmax(fmax(c, d), 0.5) + pw +
                  (d > 0 ? d : 0) + fmin(fmax(c, -0.5), 0.5) + (d > 0) + fmin(c, 2 * d);
    ckt_residual(k, 0, y, yp, F);
    CHECK(close_to(F[ia] - y[ia], want, 1e-12, 1e-12), "bsource rep %d: I = %.15g, want %.15g", rep,
          F[ia] - y[ia], want);
  }
  free(y);
  free(yp);
  free(g);
  free(F);
  unbuild(&b);
  if (!build(&b, "t\nR1 c 0 1\nB1 a 0 V = 2*v(c) - 3*v(a,c) + (v(c) > 1 ? 1 : 0)\n" TRAN)) {
    CHECK(!b.k->nonlinear, "an affine B expression made the circuit nonlinear");
    unbuild(&b);
  }
  if (!build(&b, "t\nR1 c 0 1\nB1 a 0 V = v(c)*v(c)\n" TRAN)) {
    CHECK(b.k->nonlinear, "v(c)*v(c) must make the circuit nonlinear");
    unbuild(&b);
  }
}

static void test_switch(void) {
  probe s;
  /* RON=0.5 ROFF=1meg VT=1 VH=0.2: on above 1.2 V, off below 0.8 V */
  if (!open_state(&s, "t\nS1 a b c 0 sm\n" SWMODEL TRAN)) {
    ckt *k = s.b.k;
    int a = node(k, "a"), b = node(k, "b"), c = node(k, "c");
    CHECK(k->nroots == 1, "switch: %d roots, want 1", k->nroots);
    s.y[a] = 3;
    s.y[b] = 1;
    s.y[c] = 1.1; /* inside the hysteresis band: stays off */
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 0, "switch off at vc = 1.1 stays off");
    eval(&s, 0);
    EQ(s.F[a], 2e-6, "switch off: 2 V / 1 MOhm");
    EQ(s.F[c], 0.0, "switch control draws no current");
    ckt_roots(k, 0, s.y, s.yp, s.g);
    ROOT(s.g[0], 1.2 - 1.1, "switch root while off (VT+VH - vc)");
    s.y[c] = 1.25;
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 1, "switch turns on at vc = 1.25");
    eval(&s, 0);
    EQ(s.F[a], 4.0, "switch on: 2 V / 0.5 Ohm");
    EQ(s.F[b], -4.0, "switch on F[b]");
    s.y[c] = 0.9;
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 0, "switch on at vc = 0.9 stays on");
    ckt_roots(k, 0, s.y, s.yp, s.g);
    ROOT(s.g[0], 0.9 - 0.8, "switch root while on (vc - (VT-VH))");
    s.y[c] = 0.7;
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 1, "switch turns off at vc = 0.7");
    ckt_roots(k, 0, s.y, s.yp, s.g);
    ROOT(s.g[0], 1.2 - 0.7, "switch root after turning off");
    close_state(&s);
  }
  /* "on" on the card, default model (RON=1, VT=0): conducts before any settle */
  if (!open_state(&s, "t\nS1 a 0 c 0 sd on\n.model sd SW\n" TRAN)) {
    ckt *k = s.b.k;
    s.y[node(k, "a")] = 2;
    s.y[node(k, "c")] = -1;
    eval(&s, 0);
    EQ(s.F[node(k, "a")], 2.0, "switch declared on, RON=1");
    ckt_roots(k, 0, s.y, s.yp, s.g);
    ROOT(s.g[0], -1.0, "default switch declared on at vc = -1 (inconsistent)");
    close_state(&s);
  }
  /* lock = 2 keeps a state; an element that changes gets lock = 1 */
  if (!open_state(&s, "t\nS1 a 0 c 0 sm\nS2 b 0 c 0 sm\n" SWMODEL TRAN)) {
    ckt *k = s.b.k;
    unsigned char lock[2] = {2, 0};
    s.y[node(k, "c")] = 5;
    CHECK(ckt_settle(k, 0, s.y, s.yp, lock) == 1, "only the unlocked switch changes");
    CHECK(lock[0] == 2 && lock[1] == 1, "lock after settle: %d %d, want 2 1", lock[0], lock[1]);
    close_state(&s);
  }
}

/* Roots of several switching elements land at their root0 offsets. */
static void test_root_layout(void) {
  probe s;
  if (!open_state(&s, "t\nR1 a 0 1\nD1 a 0 dl\nS1 b 0 a 0 sm\nD2 0 b dl\n"
                      ".model dl D(VON=0.5 RON=1)\n" SWMODEL TRAN)) {
    ckt *k = s.b.k;
    CHECK(k->nroots == 3, "three switching elements, %d roots", k->nroots);
    s.y[node(k, "a")] = 2;
    s.y[node(k, "b")] = -3;
    ckt_roots(k, 0, s.y, s.yp, s.g);
    /* all start off with a forward bias: every root negative (inconsistent) */
    ROOT(s.g[0], 0.5 - 2, "D1 root (off)");
    ROOT(s.g[1], 1.2 - 2, "S1 root (off)");
    ROOT(s.g[2], 0.5 - 3, "D2 root (off)");
    CHECK(ckt_settle(k, 0, s.y, s.yp, NULL) == 3, "all three turn on");
    ckt_roots(k, 0, s.y, s.yp, s.g);
    ROOT(s.g[0], 2 - 0.5, "D1 root (on)");
    ROOT(s.g[1], 2 - 0.8, "S1 root (on)");
    ROOT(s.g[2], 3 - 0.5, "D2 root (on)");
    close_state(&s);
  }
}

/* Source corners are breakpoints (ckt_next_break). */
static void test_breaks(void) {
  probe s;
  if (!open_state(&s, "t\nV1 a 0 PULSE(0 1 1m 0.1m 0.2m 0.5m 2m)\nI1 b 0 PWL(0 0 0.3m 1 1.6m 2)\n"
                      "R1 a 0 1\nR2 b 0 1\n" TRAN)) {
    ckt *k = s.b.k;
    /* corners: PWL 0.3m, 1.6m; PULSE 1m, 1.1m, 1.6m (= 1m + 0.1m + 0.5m, the
     * same instant as the PWL corner: reported once), 1.8m, then 3m */
    const double want[6] = {0.3e-3, 1e-3, 1.1e-3, 1.6e-3, 1.8e-3, 3e-3};
    double t = 0;
    for (int i = 0; i < 6; i++) {
      double got = ckt_next_break(k, t, NULL);
      CHECK(close_to(got, want[i], 1e-12, 0), "break %d after t=%g: %g, want %g", i, t, got,
            want[i]);
      t = got;
    }
    CHECK(ckt_next_break(k, 2.5e-3, NULL) == 3e-3 || close_to(ckt_next_break(k, 2.5e-3, NULL), 3e-3, 1e-12, 0),
          "next period's corner");
    close_state(&s);
  }
}

/* --- the diode-bridge cell (bridge6.c) ------------------------------------ */

/* The Jacobian in many switching states: random node voltages, settle
 * (the six diodes' states, or the average model's conducting / blocked),
 * then the finite-difference check.  Distinct states are told apart by
 * their Jacobian G (a fingerprint), and at least want of them must occur,
 * so the check cannot pass by seeing one state only. */
static void bridge6_states(const char *label, const char *text, int want) {
  built b;
  if (build(&b, text)) {
    CHECK(0, "%s: deck does not build: %s", label, b.d.last);
    unbuild(&b);
    return;
  }
  ckt *k = b.k;
  double *y = calloc((size_t)k->n, sizeof *y), *yp = calloc((size_t)k->n, sizeof *yp);
  double *g = calloc((size_t)k->nroots + 1, sizeof *g);
  double prints[64];
  int nprint = 0;
  /* its own seed: the draws must not depend on how many other decks ran
   * before (a merge that added decks once left only 9 states drawn) */
  unsigned long long saved_rng = rng_state;
  rng_state = 0x6272696467653655ULL;
  for (int rep = 0; rep < 80; rep++) {
    random_state(k->n, y, yp);
    /* a random state is no solution: the average model's two criteria
     * (Id < 0 blocks, the emf above v(p) - v(n) conducts) may both hold,
     * and settle then toggles; the roots are checked once it stops */
    int moving = 1;
    for (int i = 0; i < 10 && moving; i++) moving = ckt_settle(k, 0.0, y, yp, NULL);
    ckt_roots(k, 0.0, y, yp, g);
    for (int r = 0; r < k->nroots && !moving; r++)
      CHECK(g[r] > 0, "%s: root %d = %g after settling, want > 0", label, r, g[r]);
    char lab[160];
    snprintf(lab, sizeof lab, "%s (draw %d)", label, rep);
    int bad = fd_check(lab, k, 0.0, y, yp);
    CHECK(bad == 0, "%s: %d Jacobian entries differ from finite differences", lab, bad);
    /* fingerprint of the state: the diagonal of G, rounded (a state
     * change moves a diagonal entry by gon or 1/gmin, far above noise) */
    double fp = 0;
    for (int i = 1; i <= k->n; i++) fp += (double)i * round(log10(fabs(k->G[k->diag[i]]) + 1e-30));
    /* the average model: conducting, the dc row depends on v(p); blocked,
     * it does not */
    for (int i = 1; i <= k->n; i++)
      if (!strcmp(k->unk[i].name, "n1.idc")) {
        int ip = node(k, "p");
        double *Gd = malloc((size_t)k->n * k->n * sizeof *Gd);
        densify(k, k->G, Gd);
        fp = Gd[(i - 1) * k->n + ip] != 0 ? 1 : 2;
        free(Gd);
      }
    int seen = 0;
    for (int j = 0; j < nprint; j++) seen |= prints[j] == fp;
    if (!seen && nprint < 64) prints[nprint++] = fp;
  }
  rng_state = saved_rng;
  CHECK(nprint >= want, "%s: only %d distinct switching states drawn, want >= %d", label, nprint,
        want);
  free(y);
  free(yp);
  free(g);
  unbuild(&b);
}

/* The average model's currents at a balanced sinusoidal state against
 * independent closed forms: zero sum, the active power
 * sum v_k i_k = ((3 sqrt3/pi) Em - (3/pi) w Ls Id) Id, the reactive
 * power (3/2) Em Iq with Kimbark's Iq = (2 sqrt3/pi) Id (2u - sin 2u) /
 * (4 (1 - cos u)), cos u = 1 - 2 w Ls Id / (sqrt3 Em), and the dc row
 * v(p) - v(n) = (3 sqrt3/pi) Em - (3/pi) w Ls Id - 2 (Vf + Ron Id) at
 * dId/dt = 0 (von/ron given, so Vf, Ron are known exactly). */
static void test_bridge6_average(void) {
  built b;
  const char *text = "t\nN1 a b c p 0 b6 fidelity=average\nR1 p 0 1\nRa a 0 1\nRb b 0 1\nRc c 0 1\n"
                     ".model b6 bridge6 (ls=0.5m von=0.9 ron=1.2m f=60)\n" TRAN;
  if (build(&b, text)) {
    CHECK(0, "bridge6 average: deck does not build: %s", b.d.last);
    unbuild(&b);
    return;
  }
  ckt *k = b.k;
  int n = k->n;
  double *y = calloc((size_t)n, sizeof *y), *yp = calloc((size_t)n, sizeof *yp);
  double *F = calloc((size_t)n, sizeof *F), *F0 = calloc((size_t)n, sizeof *F0);
  int ia = node(k, "a"), ib = node(k, "b"), ic = node(k, "c"), ip = node(k, "p"), iid = -1;
  for (int i = 1; i <= n; i++)
    if (!strcmp(k->unk[i].name, "n1.idc")) iid = i - 1;
  CHECK(iid >= 0, "bridge6 average: no n1.idc unknown");
  const double pi = 3.14159265358979323846, em = 3396.6, w = 2 * pi * 60, ls = 0.5e-3;
  const double th = 0.7, id = 1000.0, vf = 0.9, ron = 1.2e-3;
  y[ia] = em * cos(th);
  y[ib] = em * cos(th - 2 * pi / 3);
  y[ic] = em * cos(th + 2 * pi / 3);
  y[iid] = id;
  /* currents drawn by the cell alone: F with the cell minus F without it
   * (the resistors' share, v/R, removed by hand) */
  ckt_residual(k, 0.0, y, yp, F);
  double cur[3] = {F[ia] - y[ia], F[ib] - y[ib], F[ic] - y[ic]};
  double vp = 3 * sqrt(3) / pi * em - 3 / pi * w * ls * id - 2 * (vf + ron * id);
  double psum = y[ia] * cur[0] + y[ib] * cur[1] + y[ic] * cur[2];
  double pwant = (3 * sqrt(3) / pi * em - 3 / pi * w * ls * id) * id;
  double cosu = 1 - 2 * w * ls * id / (sqrt(3) * em), u = acos(cosu);
  double iq = 2 * sqrt(3) / pi * id * (2 * u - sin(2 * u)) / (4 * (1 - cosu));
  /* reactive power of the balanced set: with the voltages delayed by 90
   * degrees, q = sum v_k(th - pi/2) i_k = (3/2) Em I1 sin(phi) = (3/2) Em Iq,
   * positive for a lagging current */
  double q = em * (cos(th - pi / 2) * cur[0] + cos(th - pi / 2 - 2 * pi / 3) * cur[1] +
                   cos(th - pi / 2 + 2 * pi / 3) * cur[2]);
  CHECK(fabs(cur[0] + cur[1] + cur[2]) < 1e-9 * id, "bridge6 average: ac currents sum to %g",
        cur[0] + cur[1] + cur[2]);
  CHECK(close_to(psum, pwant, 1e-9, 0), "bridge6 average: ac power %.9g W, want %.9g W", psum, pwant);
  CHECK(close_to(q, 1.5 * em * iq, 1e-9, 0), "bridge6 average: reactive %.9g var, want %.9g (lagging)", q,
        1.5 * em * iq);
  CHECK(u > 0.3 && u < 0.4, "bridge6 average: overlap %g rad out of the expected range", u);
  /* dc row: with v(p) = the predicted voltage, the row is zero */
  y[ip] = vp;
  ckt_residual(k, 0.0, y, yp, F);
  CHECK(fabs(F[iid]) < 1e-9 * vp, "bridge6 average: dc row %g V at the predicted Vdc %g V", F[iid], vp);
  CHECK(close_to(F[ip] - y[ip], -id, 1e-12, 0), "bridge6 average: the cell must push Id = %g A out of p (F %g)", id, F[ip] - y[ip]);
  (void)F0;
  free(y);
  free(yp);
  free(F);
  free(F0);
  unbuild(&b);
}

/* Phasor network (.options phasor=60): the envelope currents Ik against the
 * abc model's at the instantaneous voltages of the same balanced set, at
 * three instants: Re{Ik e^{j w0 t}} = i_k(t), the dc rows equal, and the
 * @n1[ia..ic] signals report the instantaneous values.  Then a negative-
 * and a zero-sequence component added to the envelopes must leave the
 * currents and the dc row unchanged (the model sees V1 only). */
static void test_bridge6_phasor(void) {
  const char *body = "N1 a b c p 0 b6 fidelity=average\nR1 p 0 1\nRa a 0 1\nRb b 0 1\nRc c 0 1\n"
                     ".model b6 bridge6 (ls=0.5m von=0.9 ron=1.2m f=60)\n" TRAN;
  char ta[512], tp[512];
  snprintf(ta, sizeof ta, "t\n%s", body);
  snprintf(tp, sizeof tp, "t\n.options phasor=60\n%s", body);
  built A, P;
  if (build(&A, ta) || build(&P, tp)) {
    CHECK(0, "bridge6 phasor: decks do not build: %s %s", A.d.last, P.d.last);
    return;
  }
  const double pi = 3.14159265358979323846, w0 = 2 * pi * 60, em = 3396.6, th = 0.4;
  const double phi[3] = {0, 2 * pi / 3, -2 * pi / 3};
  ckt *ka = A.k, *kp = P.k;
  int na = ka->n, np = kp->n, ra[3], rp[3], rq[3], ida = -1, idp = -1;
  CHECK(np == na + 3, "bridge6 phasor: %d unknowns, want %d (a#im, b#im, c#im added)", np, na + 3);
  for (int q = 0; q < 3; q++) {
    const char nm[2] = {"abc"[q], 0};
    ra[q] = node(ka, nm);
    rp[q] = node(kp, nm);
    rq[q] = ckt_im(kp, rp[q] + 1) - 1;
    CHECK(rq[q] >= 0, "bridge6 phasor: node %s has no imaginary part", nm);
  }
  for (int i = 1; i <= na; i++)
    if (!strcmp(ka->unk[i].name, "n1.idc")) ida = i - 1;
  for (int i = 1; i <= np; i++)
    if (!strcmp(kp->unk[i].name, "n1.idc")) idp = i - 1;
  if (ida < 0 || idp < 0 || rq[0] < 0 || rq[1] < 0 || rq[2] < 0) {
    CHECK(0, "bridge6 phasor: unknowns missing");
    unbuild(&A);
    unbuild(&P);
    return;
  }
  double *ya = calloc((size_t)na, sizeof *ya), *ypa = calloc((size_t)na, sizeof *ypa);
  double *yp = calloc((size_t)np, sizeof *yp), *ypp = calloc((size_t)np, sizeof *ypp);
  double *Fa = calloc((size_t)na, sizeof *Fa), *Fp = calloc((size_t)np, sizeof *Fp);
  double *F2 = calloc((size_t)np, sizeof *F2), sig[8];
  el_inst *ep = ckt_find_element(kp, "n1");
  ya[ida] = yp[idp] = 1000.0;
  ya[node(ka, "p")] = yp[node(kp, "p")] = 5300.0;
  /* Vk = Em e^{j (th - phi_k)}: vk(t) = Em cos(w0 t + th - phi_k) */
  for (int q = 0; q < 3; q++) {
    yp[rp[q]] = em * cos(th - phi[q]);
    yp[rq[q]] = em * sin(th - phi[q]);
  }
  ckt_residual(kp, 0.0, yp, ypp, Fp);
  double Ir[3], Ii[3]; /* the cell's envelope currents (the 1 Ohm resistors' removed) */
  for (int q = 0; q < 3; q++) {
    Ir[q] = Fp[rp[q]] - yp[rp[q]];
    Ii[q] = Fp[rq[q]] - yp[rq[q]];
  }
  const double ts[3] = {0.0, 1.1e-3, 6.7e-3};
  for (int j = 0; j < 3; j++) {
    double t = ts[j], c = cos(w0 * t), sn = sin(w0 * t);
    for (int q = 0; q < 3; q++) ya[ra[q]] = em * cos(w0 * t + th - phi[q]);
    ckt_residual(ka, t, ya, ypa, Fa);
    ckt_residual(kp, t, yp, ypp, F2);
    ckt_element_signals(kp, ep, t, yp, ypp, sig);
    for (int q = 0; q < 3; q++) {
      double ia = Fa[ra[q]] - ya[ra[q]], ip = Ir[q] * c - Ii[q] * sn;
      CHECK(fabs(ia - ip) <= 1e-9 * 1000, "bridge6 phasor: t=%g phase %c: Re{I e^{jwt}} %.12g, abc %.12g",
            t, "abc"[q], ip, ia);
      CHECK(fabs(sig[q] - ia) <= 1e-9 * 1000, "bridge6 phasor: t=%g signal i%c %.12g, abc %.12g", t,
            "abc"[q], sig[q], ia);
    }
    CHECK(fabs(Fa[ida] - F2[idp]) <= 1e-9 * 5300, "bridge6 phasor: t=%g dc row %.12g vs abc %.12g", t,
          F2[idp], Fa[ida]);
    CHECK(fabs(sig[5] - em) <= 1e-9 * em, "bridge6 phasor: em signal %.12g, want %.12g", sig[5], em);
  }
  /* + a negative sequence (2e-1 Em) and a zero sequence (1e-1 Em) */
  for (int q = 0; q < 3; q++) {
    yp[rp[q]] += 0.2 * em * cos(1.3 + phi[q]) + 0.1 * em * cos(-0.5);
    yp[rq[q]] += 0.2 * em * sin(1.3 + phi[q]) + 0.1 * em * sin(-0.5);
  }
  ckt_residual(kp, 0.0, yp, ypp, F2);
  for (int q = 0; q < 3; q++)
    CHECK(fabs(F2[rp[q]] - yp[rp[q]] - Ir[q]) + fabs(F2[rq[q]] - yp[rq[q]] - Ii[q]) <= 1e-9 * 1000,
          "bridge6 phasor: a negative/zero sequence changed phase %c's current", "abc"[q]);
  CHECK(fabs(F2[idp] - Fp[idp]) <= 1e-9 * 5300, "bridge6 phasor: a negative/zero sequence changed the dc row");
  free(ya);
  free(ypa);
  free(yp);
  free(ypp);
  free(Fa);
  free(Fp);
  free(F2);
  unbuild(&A);
  unbuild(&P);
}

static void test_bridge6(void) {
  bridge6_states("bridge6 switching states",
                 "t\nN1 a b c p n b6 rp=100\nR1 p n 1\n.model b6 bridge6 (ls=2m is=1e-12 rs=1m)\n" TRAN, 12);
  bridge6_states("bridge6 switching ls=0 states",
                 "t\nN1 a b c p 0 b6\nR1 p 0 1\n.model b6 bridge6 (von=0.8 ron=1m)\n" TRAN, 10);
  bridge6_states("bridge6 average states",
                 "t\nN1 a b c p n b6 fidelity=average rp=20\nR1 p n 1\n.model b6 bridge6 (ls=2m von=0.8 ron=1m)\n" TRAN, 2);
  bridge6_states("bridge6 average phasor states",
                 "t\n.options phasor=60\nN1 a b c p n b6 fidelity=average rp=20\nR1 p n 1\nRa a 0 1\n.model b6 bridge6 (ls=2m von=0.8 ron=1m)\n" TRAN, 2);
  test_bridge6_average();
  test_bridge6_phasor();
}

/* The predict op (el.h): the algebraic unknowns it writes must satisfy
 * their own rows afterwards (they are explicit functions of the others),
 * at random states; and it must write some (else it would be a no-op). */
static void test_predict(void) {
  int decks = 0;
  for (size_t j = 0; j < sizeof DECKS / sizeof DECKS[0]; j++) {
    built b;
    if (build(&b, DECKS[j].text)) {
      unbuild(&b);
      continue;
    }
    ckt *k = b.k;
    int has = 0;
    for (int i = 0; i < k->nel; i++) has |= k->el[i]->ops->predict != NULL;
    if (!has) {
      unbuild(&b);
      continue;
    }
    decks++;
    int n = k->n;
    double *y = calloc((size_t)n, sizeof *y), *yp = calloc((size_t)n, sizeof *yp);
    double *y0 = calloc((size_t)n, sizeof *y0), *F = calloc((size_t)n, sizeof *F);
    for (int rep = 0; rep < 2; rep++) {
      random_state(n, y, yp);
      memcpy(y0, y, (size_t)n * sizeof *y);
      ckt_predict(k, 0.0, y);
      ckt_residual(k, 0.0, y, yp, F);
      double ymax = 0;
      for (int u = 0; u < n; u++) ymax = fmax(ymax, fabs(y[u]));
      int changed = 0, bad = 0;
      for (int u = 0; u < n; u++) {
        if (y[u] == y0[u]) continue;
        changed++;
        CHECK(!k->unk[u + 1].differential, "%s: predict wrote differential unknown %s",
              DECKS[j].label, k->unk[u + 1].name);
        if (!(fabs(F[u]) <= 1e-9 * (1 + ymax))) {
          bad++;
          CHECK(0, "%s: after predict the row of %s is %g", DECKS[j].label, k->unk[u + 1].name,
                F[u]);
        }
      }
      /* a stationary-frame machine has nothing algebraic to predict */
      if (strstr(DECKS[j].label, "rotor frame") || strstr(DECKS[j].label, "ifoc"))
        CHECK(changed > 0, "%s: predict changed nothing", DECKS[j].label);
      (void)bad;
    }
    free(y);
    free(yp);
    free(y0);
    free(F);
    unbuild(&b);
  }
  CHECK(decks >= 3, "only %d decks with a predict op (rotor-frame machines, ifoc)", decks);
}

int main(void) {
  rng_state = 20240607ULL;
  test_registry_coverage();
  test_jacobians();
  test_residual_passives();
  test_residual_sources();
  test_diode();
  test_diode_curve();
  test_bsource();
  test_switch();
  test_root_layout();
  test_breaks();
  test_bridge6();
  test_predict();
  printf("%d passed, %d failed\n", npass, nfail);
  return nfail ? 1 : 0;
}
