/* ac.c — .ac dec|oct|lin N fstart fstop.
 *
 * The circuit is one DAE F(t, y, y') = 0.  Around an operating point
 * (y0, y0') a small perturbation dy obeys G dy + C dy' = -dF/du du, with
 * G = dF/dy, C = dF/dy' as ckt_jacobian computes them for the transient
 * solver; for du = U e^{jwt} that is (G + jwC) dY = b, b the sources' AC
 * excitation (el_ops.ac_excite).  This is SPICE's AC analysis when the
 * point is the DC operating point: controlled sources, K, the piecewise-
 * linear devices in their settled states and every behavioral element
 * enter through the same Jacobian the transient uses, so .ac needs no
 * per-element small-signal code.  At a transient state (.options ac_at=T)
 * the same linearization is the small-signal response of a time-invariant
 * form -- the averaged ship with its phasor network and rotor-frame
 * machines at steady state -- and is only meaningful when the state there
 * is (nearly) steady: the caller warns when it is not.
 *
 * The capacitors' and inductors' 1 ps regularization (capacitor.c,
 * inductor.c) is dropped here: it is a time constant the transient needs
 * for index reasons, and at 1 MHz it would already be a 6e-6 relative
 * error against ngspice; the complex matrix at w > 0 does not need it.
 * Nor is the DC solve's gmin from every node to ground added: ngspice's AC
 * has none either.
 *
 * The complex systems are factored by KLU (klu_zl_*) on the circuit's CSC
 * pattern, one symbolic analysis for the whole sweep.  Element signals
 * (@x[y]) are written too, linearized by central differences of the
 * signal along the solution (signal_columns). */
#include "ac.h"

#include <klu.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../elements/el.h"
#include "../solver/sol.h"
#include "ipsim.h"
#include "outputs.h"

long an_ac_freqs(const an_settings *s, double **fout) {
  /* ngspice 39 (acan.c): the step (a factor for dec/oct, Hz for lin), then
   * freq *= delta (freq += delta) from fstart while freq <= fstop + freqTol,
   * freqTol = delta * fstop * reltol (lin: delta * reltol), reltol the
   * deck's (1e-3).  A dec sweep divides the span into floor(decades * N)
   * equal ratios (so it ends on fstop).  The repeated multiplication is
   * kept: it is what makes the two grids equal to the last bit (checked,
   * tests/ac.sh).  Where ngspice 39 breaks down ipsim does not follow it:
   * fstart = fstop (ngspice: no point) is one point here, and a dec span
   * shorter than one step (ngspice loops forever) is refused when the
   * card is read (directives.c). */
  double f1 = s->ac_f1, f2 = s->ac_f2, delta;
  int n = s->ac_n;
  const double reltol = s->tran.reltol > 0 ? s->tran.reltol : 1e-3;
  switch (s->ac_sweep) {
  case AN_AC_DEC:
    delta = f2 == f1 ? 1.0 : exp(log(f2 / f1) / floor(fabs(log10(f2 / f1)) * n));
    break;
  case AN_AC_OCT: delta = exp(log(2.0) / n); break;
  default: delta = n - 1 > 1 ? (f2 - f1) / (n - 1) : 0; break; /* lin 1 and 2: one point, as ngspice */
  }
  double tol = s->ac_sweep == AN_AC_LIN ? delta * reltol : delta * f2 * reltol;
  long cap = 64, m = 0;
  double *f = malloc((size_t)cap * sizeof *f);
  if (!f) return -1;
  for (double fr = f1; fr <= f2 + tol;) {
    if (m == cap) {
      cap *= 2;
      double *g = realloc(f, (size_t)cap * sizeof *g);
      if (!g) {
        free(f);
        return -1;
      }
      f = g;
    }
    f[m++] = fr;
    if (s->ac_sweep == AN_AC_LIN) {
      if (delta == 0) break;
      fr += delta;
    } else {
      if (delta == 1) break;
      fr *= delta;
    }
  }
  *fout = f;
  return m;
}

/* The saved vectors: unknowns (or differences of two) straight from the
 * solution; element signals (@x[y], nonlinear functions of the state) by
 * their directional derivative along the solution, below. */
typedef struct ac_cols {
  an_outputs outs; /* the .save list as the transient has it (outputs.c) */
  out_var *vars;   /* outs.vars with vars[0] = frequency */
  int nsig;        /* columns that are element signals */
} ac_cols;

static int ac_columns(ckt *k, const an_settings *s, ac_cols *c, diag *d) {
  memset(c, 0, sizeof *c);
  if (an_outputs_build(&c->outs, k, s, d)) return -1;
  c->vars = calloc((size_t)c->outs.nvars, sizeof *c->vars);
  if (!c->vars) return diag_error(d, NULL, "out of memory");
  memcpy(c->vars, c->outs.vars, (size_t)c->outs.nvars * sizeof *c->vars);
  c->vars[0] = (out_var){"frequency", "frequency"};
  for (int i = 0; i < c->outs.nvars - 1; i++)
    c->nsig += !c->outs.col[i].unknown && !c->outs.col[i].diff;
  return 0;
}

static void cols_free(ac_cols *c) {
  an_outputs_free(&c->outs);
  free(c->vars);
}

/* The element signals' small-signal values: for a signal s(y, y'),
 * ds = s_y dY + s_y' jw dY, taken as two central differences along
 * (Re dY, Re jw dY) and (Im dY, Im jw dY), the step a millionth of the
 * state's size.  Writes the signal columns of row (re, im pairs). */
static void signal_columns(ckt *k, ac_cols *c, double t, const double *y, const double *yp,
                           const double *x, double om, double *yy, double *pp, double *rp,
                           double *rm, double *row) {
  int n = k->n, nv = c->outs.nvars;
  double ymax = 1, xmax = 0;
  for (int i = 0; i < n; i++) {
    ymax = fmax(ymax, fabs(y[i]));
    xmax = fmax(xmax, hypot(x[2 * i], x[2 * i + 1]));
  }
  if (!(xmax > 0)) {
    for (int j = 0; j < nv - 1; j++)
      if (!c->outs.col[j].unknown && !c->outs.col[j].diff) row[2 * (j + 1)] = row[2 * (j + 1) + 1] = 0;
    return;
  }
  double h = 1e-6 * ymax / xmax;
  for (int part = 0; part < 2; part++) {
    /* part 0: along Re dY (y') = Re(jw dY) = -w Im dY; part 1: Im dY, w Re dY */
    for (int sgn = 0; sgn < 2; sgn++) {
      double hs = sgn ? -h : h;
      for (int i = 0; i < n; i++) {
        double re = x[2 * i], im = x[2 * i + 1];
        yy[i] = y[i] + hs * (part ? im : re);
        pp[i] = yp[i] + hs * (part ? om * re : -om * im);
      }
      an_outputs_eval(&c->outs, k, t, yy, pp, sgn ? rm : rp);
    }
    for (int j = 0; j < nv - 1; j++)
      if (!c->outs.col[j].unknown && !c->outs.col[j].diff)
        row[2 * (j + 1) + part] = (rp[j + 1] - rm[j + 1]) / (2 * h);
  }
}

/* Central differences of F in y (into G) and y' (into C) on the circuit's
 * pattern; *outside (if not NULL) gets the largest |dF| seen outside the
 * pattern relative to the row's scale.  Step: 1e-6 of the unknown's size
 * (its value, its declared scale, at least 1e-6). */
static int fd_jacobian(ckt *k, double t, const double *y, const double *yp, double *G, double *C,
                       double *outside) {
  int n = k->n;
  double *yy = malloc((size_t)n * sizeof *yy), *pp = malloc((size_t)n * sizeof *pp);
  double *Fp = malloc((size_t)n * sizeof *Fp), *Fm = malloc((size_t)n * sizeof *Fm);
  if (!yy || !pp || !Fp || !Fm) {
    free(yy), free(pp), free(Fp), free(Fm);
    return -1;
  }
  memcpy(yy, y, (size_t)n * sizeof *yy);
  memcpy(pp, yp, (size_t)n * sizeof *pp);
  if (outside) *outside = 0;
  for (int j = 0; j < n; j++)
    for (int which = 0; which < 2; which++) {
      double *v = which ? pp : yy, save = v[j];
      double h = 1e-6 * fmax(fmax(fabs(y[j]), k->unk[j + 1].scale), 1.0);
      if (which) h = 1e-6 * fmax(fmax(fabs(yp[j]), fabs(y[j])), 1.0);
      v[j] = save + h;
      ckt_residual(k, t, yy, pp, Fp);
      v[j] = save - h;
      ckt_residual(k, t, yy, pp, Fm);
      v[j] = save;
      double *dst = which ? C : G;
      for (long p = k->colptr[j]; p < k->colptr[j + 1]; p++) {
        long r = k->rowind[p];
        dst[p + 1] = (Fp[r] - Fm[r]) / (2 * h);
        Fp[r] = Fm[r] = 0; /* consumed: what is left is outside the pattern */
      }
      if (outside)
        for (int r = 0; r < n; r++) {
          double e = fabs(Fp[r] - Fm[r]) / (2 * h);
          if (e > *outside) *outside = e;
        }
    }
  free(yy), free(pp), free(Fp), free(Fm);
  return 0;
}

/* The largest |y'| relative to the unknown's own size, with the unknown
 * that has it: a linearization at a transient state is the response of a
 * time-invariant system only where the state is (nearly) steady.  Angles
 * turn by design and are skipped. */
static double unsteadiness(const ckt *k, const double *y, const double *yp, int *which) {
  double worst = 0;
  *which = 0;
  for (int i = 1; i <= k->n; i++) {
    if (!k->unk[i].differential || (k->unk[i].quantity && !strcmp(k->unk[i].quantity, "angle")))
      continue;
    double mag = fabs(y[i - 1]) > k->unk[i].scale ? fabs(y[i - 1]) : k->unk[i].scale;
    /* a quantity that sits near zero in balance but belongs to a larger
     * one (a machine's harmonic-plane current, ckt.h tol_ref) is measured
     * against that one */
    int r = k->unk[i].tol_ref;
    if (r > 0 && fabs(y[r - 1]) > mag) mag = fabs(y[r - 1]);
    double u = fabs(yp[i - 1]) / (mag > 1e-9 ? mag : 1e-9);
    if (u > worst) {
      worst = u;
      *which = i;
    }
  }
  return worst;
}

/* Environment-driven aids (doc/ipsim.1): IPSIM_AC_FDCHECK compares G and C
 * with finite differences of the residual (and prints the residual in the
 * reframed state); IPSIM_AC_DUMP writes G and C for an eigenvalue analysis. */
static void debug_aids(ckt *k, double t, const double *y, const double *ypl, const double *G,
                       const double *C, int reframed) {
  int n = k->n;
  size_t nnz = (size_t)k->nnz;
  double tau = k->tau_reg;
  if (getenv("IPSIM_AC_FDCHECK")) { /* debugging aid: analytic vs finite-difference Jacobian */
    double *Gf = calloc(nnz + 1, sizeof *Gf), *Cf = calloc(nnz + 1, sizeof *Cf), out;
    k->tau_reg = 0;
    if (Gf && Cf && !fd_jacobian(k, t, y, ypl, Gf, Cf, &out)) {
      fprintf(stderr, "ac fdcheck: largest dF outside the pattern %.3g\n", out);
      for (int j = 0; j < n; j++)
        for (long p = k->colptr[j]; p < k->colptr[j + 1]; p++) {
          long r = k->rowind[p];
          double eg = fabs(Gf[p + 1] - G[p + 1]), ec = fabs(Cf[p + 1] - C[p + 1]);
          double sg = fmax(fabs(G[p + 1]), fabs(Gf[p + 1])), sc = fmax(fabs(C[p + 1]), fabs(Cf[p + 1]));
          if (eg > 1e-4 * sg + 1e-9 || ec > 1e-4 * sc + 1e-9)
            fprintf(stderr, "ac fdcheck: row %s col %s: G %.6g fd %.6g   C %.6g fd %.6g\n",
                    k->unk[r + 1].name, k->unk[j + 1].name, G[p + 1], Gf[p + 1], C[p + 1], Cf[p + 1]);
        }
    }
    k->tau_reg = tau;
    free(Gf);
    free(Cf);
  }

  const char *dump = getenv("IPSIM_AC_DUMP");
  if (dump) { /* for an eigenvalue analysis elsewhere: "row col G C" (1-based) and the names */
    FILE *fp = fopen(dump, "w");
    if (fp) {
      fprintf(fp, "%d %zu\n", n, nnz);
      for (int i = 1; i <= n; i++) fprintf(fp, "%s\n", k->unk[i].name);
      for (int j = 0; j < n; j++)
        for (long p = k->colptr[j]; p < k->colptr[j + 1]; p++)
          fprintf(fp, "%ld %d %.17g %.17g\n", k->rowind[p] + 1, j + 1, G[p + 1], C[p + 1]);
      fclose(fp);
    }
  }
  if (getenv("IPSIM_AC_FDCHECK") && reframed) {
    double *F = calloc((size_t)n, sizeof *F);
    if (F) {
      ckt_residual(k, t, y, ypl, F);
      double worst = 0;
      int wat = 0;
      for (int i = 0; i < n; i++)
        if (fabs(F[i]) > worst) worst = fabs(F[i]), wat = i + 1;
      fprintf(stderr, "ac fdcheck: residual in the steady frames %.3g at '%s'\n", worst,
              wat ? k->unk[wat].name : "-");
      free(F);
    }
  }
}

int an_ac_sweep(ckt *k, const an_settings *s, double t, const double *y, const double *yp,
                const nl_loc *at, const char *path, out_format fmt, const char *title, diag *d) {
  int n = k->n, rc = IPSIM_EINPUT;
  double *f = NULL, *Ax = NULL, *b = NULL, *x = NULL, *row = NULL, *G = NULL, *C = NULL;
  double *sy = NULL, *sp = NULL, *srp = NULL, *srm = NULL, *ypkeep = NULL;
  klu_l_symbolic *sym = NULL;
  klu_l_numeric *num = NULL;
  klu_l_common kc;
  out_writer *w = NULL;
  ac_cols cols;
  memset(&cols, 0, sizeof cols);
  if (ac_columns(k, s, &cols, d)) goto done;
  long nf = an_ac_freqs(s, &f);
  size_t nnz = (size_t)k->nnz;
  Ax = malloc(2 * nnz * sizeof *Ax);
  b = calloc(2 * (size_t)n, sizeof *b);
  x = malloc(2 * (size_t)n * sizeof *x);
  int nv = cols.outs.nvars;
  row = calloc(2 * (size_t)nv, sizeof *row);
  sy = malloc((size_t)n * sizeof *sy);
  sp = malloc((size_t)n * sizeof *sp);
  srp = malloc((size_t)nv * sizeof *srp);
  srm = malloc((size_t)nv * sizeof *srm);
  G = malloc((nnz + 1) * sizeof *G);
  C = malloc((nnz + 1) * sizeof *C);
  if (nf < 0 || !Ax || !b || !x || !row || !G || !C || !sy || !sp || !srp || !srm) {
    diag_error(d, NULL, "out of memory");
    goto done;
  }
  /* the operating point's y' in the frames that make it steady
   * (el_ops.steady_frame: rotor-frame machines); index 0 = ground */
  double *ypx = calloc((size_t)n + 1, sizeof *ypx);
  if (!ypx) {
    diag_error(d, NULL, "out of memory");
    goto done;
  }
  memcpy(ypx + 1, yp, (size_t)n * sizeof *yp);
  int reframed = 0;
  for (int e = 0; e < k->nel; e++)
    if (k->el[e]->ops->steady_frame) {
      double *ye = calloc((size_t)n + 1, sizeof *ye);
      if (!ye) {
        free(ypx);
        diag_error(d, NULL, "out of memory");
        goto done;
      }
      memcpy(ye + 1, y, (size_t)n * sizeof *y);
      reframed += k->el[e]->ops->steady_frame(k->el[e], ye, ypx);
      free(ye);
    }
  const double *ypl = ypx + 1;
  if (at) {
    int which;
    double u = unsteadiness(k, y, ypl, &which);
    if (u > 1e-2)
      diag_warn(d, at, ".options ac_at=%g: the state is not steady there (|dy/dt|/|y| = %.3g /s "
                "at '%s'%s): the linearization is the frozen-time response", t, u,
                k->unk[which].name, reframed ? ", in the machines' steady frames" : "");
  }
  /* the Jacobian at the operating point, without the 1 ps regularization */
  double tau = k->tau_reg;
  k->tau_reg = 0;
  ckt_jacobian(k, t, y, ypl);
  k->tau_reg = tau;
  memcpy(G, k->G, (nnz + 1) * sizeof *G);
  memcpy(C, k->C, (nnz + 1) * sizeof *C);
  debug_aids(k, t, y, ypl, G, C, reframed);
  ypkeep = malloc((size_t)n * sizeof *ypkeep);
  if (!ypkeep) {
    free(ypx);
    diag_error(d, NULL, "out of memory");
    goto done;
  }
  memcpy(ypkeep, ypl, (size_t)n * sizeof *ypkeep);
  free(ypx);
  int nexc = 0;
  for (int e = 0; e < k->nel; e++) {
    const el_inst *el = k->el[e];
    if (!el->ops->ac_excite) continue;
    int rows[4];
    double re[4], im[4];
    int m = el->ops->ac_excite(el, rows, re, im);
    for (int j = 0; j < m; j++)
      if (rows[j] > 0) {
        b[2 * (rows[j] - 1)] += re[j];
        b[2 * (rows[j] - 1) + 1] += im[j];
      }
    nexc += m > 0;
  }
  if (!nexc)
    diag_warn(d, &s->ac_loc, ".ac: no source has an AC amplitude (V or I ... AC mag [phase]): "
              "every response is zero");

  klu_l_defaults(&kc);
  sym = klu_l_analyze(n, k->colptr, k->rowind, &kc);
  if (!sym) {
    diag_error(d, NULL, ".ac: KLU analysis failed (status %ld)", (long)kc.status);
    rc = IPSIM_ESOLVE;
    goto done;
  }
  w = out_open_complex(path, fmt, title, "AC Analysis", s->ac_sweep != AN_AC_LIN, nv, cols.vars,
                       d);
  if (!w) {
    rc = IPSIM_EOUTPUT;
    goto done;
  }
  for (long i = 0; i < nf; i++) {
    double om = 2.0 * M_PI * f[i];
    for (size_t p = 0; p < nnz; p++) {
      Ax[2 * p] = G[p + 1];
      Ax[2 * p + 1] = om * C[p + 1];
    }
    if (num) klu_zl_free_numeric(&num, &kc);
    num = klu_zl_factor(k->colptr, k->rowind, Ax, sym, &kc);
    if (!num || kc.status != KLU_OK) {
      long col = kc.singular_col;
      diag_error(d, &s->ac_loc, ".ac: the small-signal matrix is singular at %g Hz%s%s%s", f[i],
                 col >= 0 && col < n ? " (at unknown '" : "",
                 col >= 0 && col < n ? k->unk[col + 1].name : "", col >= 0 && col < n ? "')" : "");
      rc = IPSIM_ESOLVE;
      goto done;
    }
    memcpy(x, b, 2 * (size_t)n * sizeof *x);
    if (!klu_zl_solve(sym, num, n, 1, x, &kc)) {
      diag_error(d, &s->ac_loc, ".ac: KLU solve failed at %g Hz", f[i]);
      rc = IPSIM_ESOLVE;
      goto done;
    }
    row[0] = f[i];
    row[1] = 0;
    for (int j = 1; j < nv; j++) {
      const an_column *cl = &cols.outs.col[j - 1];
      if (!cl->unknown && !cl->diff) continue; /* a signal: signal_columns */
      int a = cl->unknown, bb = cl->diff ? cl->minus : 0;
      double re = a ? x[2 * (a - 1)] : 0, im = a ? x[2 * (a - 1) + 1] : 0;
      if (bb) {
        re -= x[2 * (bb - 1)];
        im -= x[2 * (bb - 1) + 1];
      }
      row[2 * j] = re;
      row[2 * j + 1] = im;
    }
    if (cols.nsig) signal_columns(k, &cols, t, y, ypkeep, x, om, sy, sp, srp, srm, row);
    if (out_point(w, row)) {
      rc = IPSIM_EOUTPUT;
      goto done;
    }
  }
  rc = out_close(w, d) ? IPSIM_EOUTPUT : IPSIM_OK;
  w = NULL;
done:
  if (w) out_close(w, d);
  if (num) klu_zl_free_numeric(&num, &kc);
  if (sym) klu_l_free_symbolic(&sym, &kc);
  cols_free(&cols);
  free(sy);
  free(sp);
  free(srp);
  free(srm);
  free(ypkeep);
  free(f);
  free(Ax);
  free(b);
  free(x);
  free(row);
  free(G);
  free(C);
  return rc;
}

int an_ac_at_dc(ckt *k, const an_settings *s, const double *hold, const unsigned char *hold_set,
                const char *path, out_format fmt, const char *title, diag *d) {
  sol_lu lu;
  memset(&lu, 0, sizeof lu);
  double *y = calloc((size_t)k->n + 1, sizeof *y), *yp = calloc((size_t)k->n + 1, sizeof *yp);
  int rc = IPSIM_ESOLVE;
  if (!y || !yp) {
    diag_error(d, NULL, "out of memory");
    goto done;
  }
  if (sol_lu_init(&lu, k)) goto done;
  if (sol_dc(k, &lu, 0.0, y, hold, hold_set)) {
    diag_error(d, &s->ac_loc, ".ac: no DC operating point to linearize at (a deck whose "
               "steady state moves, machines at speed, needs a .tran and .options ac_at=T)");
    goto done;
  }
  rc = an_ac_sweep(k, s, 0.0, y, yp, NULL, path, fmt, title, d);
done:
  sol_lu_free(&lu);
  free(y);
  free(yp);
  return rc;
}
