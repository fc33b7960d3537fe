/* sol_trbdf2.c — the switched-circuit integrator: TR-BDF2, one step at a
 * time, with switching instants located on the step's own interpolant and
 * the factorizations of the step matrix kept per switch configuration.
 *
 * Why not IDA for switching decks: IDA's variable-order BDF restarts at
 * order 1 with a small step after every event, and a PWM rail has an event
 * every 50 us: the restarts and the re-growth steps were 43 steps per event
 * on a snubbered rail (issue 15).  A one-step method loses nothing at an
 * event: the step after it is a full-order step from the settled state.
 *
 * The method (Bank et al. 1985; Hosea & Shampine 1996), gamma = 2 - sqrt 2:
 *   stage 1, trapezoidal rule over gamma h:
 *       y_g' = (2 / (gamma h)) (y_g - y_0) - y_0'
 *   stage 2, BDF2 through y_0, y_g, y_1:
 *       y_1' = (y_1 - b) / (d h),  b = (y_g - (1-gamma)^2 y_0) / (gamma (2-gamma)),
 *       d = (1 - gamma) / (2 - gamma)
 * Both stages solve F(t, y, cj y - c) = 0 with the same cj = (2 + sqrt 2)/h,
 * so one matrix G + cj C serves a whole step.  The method is L-stable: the
 * stiff modes of RC snubbers and of a switch's ROFF are damped in one step
 * instead of being followed.  Its local error is estimated from the three
 * stage derivatives,
 *       e = 2 k h (y_0'/gamma - y_g'/(gamma (1-gamma)) + y_1'/(1-gamma)),
 *       k = (-3 gamma^2 + 4 gamma - 2) / (12 (2 - gamma)),
 * and filtered through the step matrix, e_f = (G + cj C)^-1 cj C e
 * (Shampine's filtering): a mode of rate lambda is weighted by
 * cj / (cj - lambda), so the damped stiff modes do not set the step while
 * everything slower than 1/h keeps its full estimate.  A user who wants the
 * snubber ringing resolved limits the step (.options maxstep) or takes IDA
 * (.options method=ida).
 *
 * Step sizes come from a ladder, h = hmax / sqrt(2)^m, so the step matrix
 * of a configuration recurs exactly; its factorization is stored under a
 * fingerprint of (G, C, cj) (sol_lucache.c) and an event whose configuration
 * was seen before costs solves only.  A step cut short by a source corner is
 * off the ladder: its matrix is refactored in a scratch factorization and
 * not stored.
 *
 * Events: after each step the root functions are evaluated at its end; a
 * fall through zero is located on the step's interpolant (cubic Hermite on
 * (y, y') at both ends for differential unknowns, the quadratic through the
 * three stage values for algebraic ones; no solves) -- the old topology's
 * smooth solution, which is the solution up to the event.  The crossing is
 * then checked on the exact state there (polish_event: the algebraic
 * unknowns solved, not interpolated), the step is taken again from its start
 * to the event when the interpolated state is off the stiff modes' slow
 * manifold (its consistent derivatives disagree with the interpolant's),
 * the switching states are settled at that instant (sol_event.c), and the
 * next step starts from the settled state at full order.  Output points are
 * the interpolant's states with the algebraic unknowns re-solved.
 *
 * Nonlinear elements (machines, controllers, averaged cells): modified
 * Newton on the stored factorization (its nonlinear part from the last full
 * Jacobian); a step whose Newton iteration does not contract refreshes the
 * whole Jacobian and tries again, and only then shortens the step.
 */
#include "sol_tran.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <nvector/nvector_serial.h>

#include "../elements/el.h"
#include "sol.h"
#include "sol_event.h"
#include "sol_lucache.h"
#include "sol_roots.h"

#define SQRT2 1.41421356237309504880
#define GAMMA (2.0 - SQRT2)
/* cj of both stages, times h */
#define CJH (2.0 / GAMMA)
/* the BDF2 stage's d and the combination giving b */
#define D2 ((1.0 - GAMMA) / (2.0 - GAMMA))
#define B_G (1.0 / (GAMMA * (2.0 - GAMMA)))
#define B_0 ((1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA)))
#define ERR_K ((-3.0 * GAMMA * GAMMA + 4.0 * GAMMA - 2.0) / (12.0 * (2.0 - GAMMA)))
/* ratio between neighbouring rungs of the step-size ladder */
#define LADDER SQRT2
/* The relative tolerance of the local error test is the deck's reltol
 * times this (as IDA's, sol_tran.c: SPICE's reltol with its trapezoidal
 * LTE control is about this accurate). */
#define RTOL_FACTOR 0.1
/* Newton on a nonlinear circuit stops when the predicted remaining
 * correction is below this fraction of the error tolerance. */
#define NEWTON_TOL 0.05
#define NEWTON_MAX 6
/* The consistency check after an event (IPSIM_CHECK): roundoff for a
 * piecewise-linear circuit, whose consistent state is one exact solve; for
 * a nonlinear one the state is Newton's to NEWTON_TOL of the error
 * tolerance (about 1e-9 of a row's terms on the drive decks), so the bound
 * is 1e-6 -- a wrong topology leaves residuals of order 1. */
#define CHECK_REL(k) ((k)->nonlinear ? 1e-6 : 1e-9)
/* Steps in a row below 1e-9 of the ladder's top before the run is called
 * stalled (see the watchdog in sol_trbdf2_run). */
#define STALL_STEPS 100000
/* Bytes of factorizations kept (IPSIM_LUCACHE_MB overrides). */
#define LUCACHE_MB 64

typedef struct trb {
  ckt *k;
  const sol_tran_settings *s;
  sol_tran_stats *st;
  int n;
  /* the step [t0, t0 + h]: start, stage, end */
  double *y0, *yp0, *yg, *ypg, *y1, *yp1;
  double t0, h;
  double *F, *bb, *e, *w, *atol, *ymax, *vals, *yo, *ypo, *yq, *ypq, *ys, *yps;
  unsigned char *angle, *dif;
  int ndif;
  double rtol;
  sol_lucache cache;
  sol_key cfg;         /* fingerprint of k->G, k->C: the present configuration */
  int cfg_valid;
  sol_lu lu_odd;       /* off-ladder step matrices (refactored, not stored) */
  sol_lu lu_dc;        /* the DC operating point */
  klu_l_numeric *A;    /* the step matrix in use (cache or lu_odd) */
  int A_odd;
  double A_cj;
  sol_events ev;
  sol_roots R;
  SUNContext sctx;
  N_Vector like;
  double hmax;         /* the ladder's top (hmax_of) */
  double rate;         /* Newton contraction measured (nonlinear circuits) */
  int rate_known;
  long nl_refresh;
  int debug, check;
} trb;


/* --- matrices ----------------------------------------------------------- */

/* k->G, k->C for the present switching states (the nonlinear elements'
 * part from their last full evaluation), and their fingerprint. */
static void load_cfg(trb *T, double t, const double *y, const double *yp, int full) {
  ckt *k = T->k;
  if (full || !k->nonlinear || ckt_jacobian_pwl(k, t, y, yp)) ckt_jacobian(k, t, y, yp);
  sol_key key = {0x243F6A8885A308D3ull, 0x13198A2E03707344ull};
  key = sol_key_mix(key, k->G + 1, k->nnz);
  key = sol_key_mix(key, k->C + 1, k->nnz);
  T->cfg = key;
  T->cfg_valid = 1;
}

static sol_key key_for(const trb *T, double cj) { return sol_key_mix(T->cfg, &cj, 1); }

/* cj > 0: the step matrix G + cj C; cj == 0: the consistent-initialization
 * matrix (column j from C if unknown j is differential, else from G). */
static void assemble(trb *T, double cj) {
  ckt *k = T->k;
  const double *G = k->G + 1, *C = k->C + 1;
  if (cj > 0) {
    for (int p = 0; p < k->nnz; p++) T->vals[p] = G[p] + cj * C[p];
    return;
  }
  for (int j = 1; j <= k->n; j++) {
    const double *src = k->unk[j].differential ? C : G;
    for (long p = k->colptr[j - 1]; p < k->colptr[j]; p++) T->vals[p] = src[p];
  }
}

/* Name what the singular matrix leaves undetermined. */
static int singular(trb *T, double t, long status, long col, const char *what) {
  ckt *k = T->k;
  if (status == KLU_SINGULAR && col >= 0 && col < k->n) {
    const ckt_unknown *q = &k->unk[col + 1];
    el_inst *e = q->kind == CKT_NODE ? NULL : ckt_find_element(k, q->name);
    return diag_error(k->d, e ? &e->loc : NULL,
                      "%s at t=%.9g s: singular matrix at %s '%s': a node left floating by "
                      "switches or diodes that are all off, a loop of voltage sources, or a "
                      "current source in series with an open switch",
                      what, t, q->kind == CKT_NODE ? "node" : "the unknown of", q->name);
  }
  return diag_error(k->d, NULL, "%s at t=%.9g s: the circuit matrix is singular", what, t);
}

/* The factorization of the matrix for cj (see assemble) in the present
 * configuration: from the store, or factored and stored.  odd: a one-off
 * step size, refactored in lu_odd and not stored. */
static klu_l_numeric *matrix(trb *T, double t, const double *y, const double *yp, double cj,
                             int odd) {
  if (!T->cfg_valid) load_cfg(T, t, y, yp, 0);
  if (odd) {
    /* k->G, k->C are this configuration's (loaded with cfg, and no one
     * else assembles between) */
    assemble(T, cj);
    memcpy(T->lu_odd.values, T->vals, (size_t)T->k->nnz * sizeof(double));
    if (sol_lu_factor(&T->lu_odd)) {
      singular(T, t, T->lu_odd.common.status, T->lu_odd.common.singular_col, "transient step");
      return NULL;
    }
    return T->lu_odd.num;
  }
  klu_l_numeric *num = sol_lucache_find(&T->cache, key_for(T, cj));
  if (num) return num;
  /* a miss: this configuration's G, C afresh (something may have
   * assembled another matrix since cfg was taken), under their own key */
  load_cfg(T, t, y, yp, 0);
  assemble(T, cj);
  num = sol_lucache_put(&T->cache, key_for(T, cj), T->vals);
  if (!num)
    singular(T, t, T->cache.common.status, T->cache.common.singular_col,
             cj > 0 ? "transient step" : "consistent initialization");
  return num;
}

static int lsolve(trb *T, klu_l_numeric *num, int odd, double *b) {
  if (odd) return sol_lu_solve(&T->lu_odd, b);
  return sol_lucache_solve(&T->cache, num, b);
}

/* --- weights and norms ---------------------------------------------------- */

static void weights(trb *T, const double *ya, const double *yb) {
  for (int i = 0; i < T->n; i++) {
    double m = T->angle[i] ? 1.0 : fmax(fabs(ya[i]), fabs(yb[i]));
    T->w[i] = 1.0 / (T->rtol * m + T->atol[i]);
  }
}

static double wrms(const trb *T, const double *v, int only_dif) {
  double s = 0;
  int m = 0;
  for (int i = 0; i < T->n; i++) {
    if (only_dif && !T->dif[i]) continue;
    double x = v[i] * T->w[i];
    s += x * x;
    m++;
  }
  return m ? sqrt(s / m) : 0.0;
}

static void update_tolerances(trb *T, const double *y) {
  for (int i = 0; i < T->n; i++)
    if (fabs(y[i]) > T->ymax[i]) T->ymax[i] = fabs(y[i]);
  sol_atol_floors(T->k, T->ymax, T->angle, T->s->abstol, T->s->vntol, T->atol);
}

/* --- consistent initialization -------------------------------------------- */

/* Hold the differential y; solve the algebraic y and the differential y'
 * (algebraic y' = 0).  A piecewise-linear circuit is solved by one solve on
 * the stored matrix; a nonlinear one by modified Newton on it, refreshed
 * once if it does not contract. */
static int ic_solve_x(trb *T, double t, double *y, double *yp, int last_resort) {
  ckt *k = T->k;
  int n = T->n;
  for (int i = 0; i < n; i++)
    if (!T->dif[i]) yp[i] = 0.0;
  double hs = T->h > 0 ? T->h : 1e-6; /* y' is weighted over a step */
  if (k->nonlinear) { /* the start, for the last resort below */
    memcpy(T->ys, y, (size_t)n * sizeof *y);
    memcpy(T->yps, yp, (size_t)n * sizeof *yp);
  }
  for (int attempt = 0; attempt < 2; attempt++) {
    klu_l_numeric *num = matrix(T, t, y, yp, 0.0, 0);
    if (!num) return -1;
    double prev = INFINITY;
    for (int it = 0; it < 2 * NEWTON_MAX; it++) {
      ckt_residual(k, t, y, yp, T->F);
      if (sol_lucache_solve(&T->cache, num, T->F)) return singular(T, t, 0, -1, "consistent initialization");
      for (int i = 0; i < n; i++) {
        if (T->dif[i]) yp[i] -= T->F[i];
        else y[i] -= T->F[i];
      }
      if (!k->nonlinear) return 0;
      weights(T, y, y);
      for (int i = 0; i < n; i++)
        if (T->dif[i]) T->F[i] *= hs;
      /* to a few percent of the integrator's tolerance, as the stages'
       * Newton: the next step's stages solve every unknown again, so a
       * tighter consistent state only costs iterations (they were a third
       * of the switching ship's run at 1e-3) */
      double nrm = wrms(T, T->F, 0);
      if (nrm <= 0.01 || (it > 0 && nrm <= NEWTON_TOL && nrm < 0.3 * prev)) return 0;
      if (it > 0 && nrm > 0.9 * prev) break;
      prev = nrm;
    }
    /* not contracting on the stored matrix: a fresh Jacobian here */
    load_cfg(T, t, y, yp, 1);
    T->nl_refresh++;
  }
  /* still not: the full Newton of sol_newton.c (fresh matrices, 50
   * iterations, to 1e-9), as IDA's restarts use -- a sudden short circuit
   * of a generator moves its currents by kA in one event */
  memcpy(y, T->ys, (size_t)n * sizeof *y); /* from where this solve started */
  memcpy(yp, T->yps, (size_t)n * sizeof *yp);
  if (!last_resort) return 1;
  T->cfg_valid = 0; /* it assembles its own G, C */
  return sol_ic(k, &T->lu_dc, t, y, yp);
}

static int ic_solve(trb *T, double t, double *y, double *yp) { return ic_solve_x(T, t, y, yp, 1); }

/* An output point's algebraic unknowns: re-solved when Newton on the stored
 * matrix converges, else the interpolant's values stand (an output must not
 * stop a run: the sudden short circuit's rotor-frame currents at 0.37 s). */
static void output_solve(trb *T, double t, double *y, double *yp) {
  if (T->k->nonlinear) ic_solve_x(T, t, y, yp, 0);
  else ic_solve(T, t, y, yp);
}

static int ic_after_flip(void *ud, double t, double *y, double *yp) {
  trb *T = ud;
  T->cfg_valid = 0; /* a switching state changed */
  return ic_solve(T, t, y, yp);
}

/* --- the step --------------------------------------------------------------- */

/* Solve F(t, z, cj z - bb) = 0 for z (z holds the predictor), zp = cj z - bb.
 * Returns 0, 1 (Newton did not converge), -1 (error). */
static int stage(trb *T, double t, double cj, klu_l_numeric *A, int odd, double *z, double *zp) {
  ckt *k = T->k;
  int n = T->n;
  double prev = 0;
  for (int it = 0; it < NEWTON_MAX; it++) {
    for (int i = 0; i < n; i++) zp[i] = cj * z[i] - T->bb[i];
    ckt_residual(k, t, z, zp, T->F);
    if (lsolve(T, A, odd, T->F)) return singular(T, t, 0, -1, "transient step");
    for (int i = 0; i < n; i++) z[i] -= T->F[i];
    if (!k->nonlinear) break;
    double nrm = wrms(T, T->F, 0);
    if (it > 0) {
      double r = nrm / prev;
      T->rate = it == 1 ? r : fmax(r, T->rate);
      T->rate_known = 1;
      if (r > 0.9) return 1;
    }
    double rate = T->rate_known ? T->rate : 1.0;
    if (nrm <= 1e-12 || (rate < 0.9 && rate / (1.0 - rate) * nrm <= NEWTON_TOL)) break;
    if (it == NEWTON_MAX - 1) return 1;
    prev = nrm;
  }
  for (int i = 0; i < n; i++) zp[i] = cj * z[i] - T->bb[i];
  return 0;
}

/* T->F = (G + cj C)^-1 cj C e: Shampine's filtering of an error estimate e
 * (differential unknowns only) through the step matrix A. */
static int filter(trb *T, klu_l_numeric *A, int odd, double cj, const double *e) {
  ckt *k = T->k;
  const double *C = k->C + 1;
  memset(T->F, 0, (size_t)T->n * sizeof *T->F);
  for (int j = 0; j < T->n; j++) {
    if (e[j] == 0.0) continue;
    for (long p = k->colptr[j]; p < k->colptr[j + 1]; p++) T->F[k->rowind[p]] += cj * C[p] * e[j];
  }
  return lsolve(T, A, odd, T->F);
}

/* One TR-BDF2 step of size h from (t0, y0, yp0) into yg, y1 (and their
 * derivatives); *err gets the filtered local error's norm.  Returns 0, 1
 * (Newton failed: shorten the step), -1 (error). */
static int step(trb *T, double h, int odd, double *err, int estimate) {
  ckt *k = T->k;
  int n = T->n;
  double t0 = T->t0, cj = CJH / h;
  klu_l_numeric *A = matrix(T, t0, T->y0, T->yp0, cj, odd);
  if (!A) return -1;
  if (k->nonlinear) weights(T, T->y0, T->y0); /* Newton's norm */
  /* stage 1: trapezoidal over gamma h */
  for (int i = 0; i < n; i++) {
    T->bb[i] = cj * T->y0[i] + T->yp0[i];
    T->yg[i] = T->dif[i] ? T->y0[i] + GAMMA * h * T->yp0[i] : T->y0[i];
  }
  int r = stage(T, t0 + GAMMA * h, cj, A, odd, T->yg, T->ypg);
  if (r) return r;
  /* stage 2: BDF2 */
  for (int i = 0; i < n; i++) {
    double b = B_G * T->yg[i] - B_0 * T->y0[i];
    T->bb[i] = cj * b;
    T->y1[i] = T->y0[i] + (T->yg[i] - T->y0[i]) / GAMMA;
  }
  r = stage(T, t0 + h, cj, A, odd, T->y1, T->yp1);
  if (r) return r;
  *err = 0;
  if (!estimate) return 0;
  /* local error estimate, filtered: e_f = A^-1 (cj C e) */
  double *e = T->e;
  for (int j = 0; j < n; j++)
    e[j] = T->dif[j] ? 2.0 * ERR_K * h *
                           (T->yp0[j] / GAMMA - T->ypg[j] / (GAMMA * (1.0 - GAMMA)) +
                            T->yp1[j] / (1.0 - GAMMA))
                     : 0.0;
  weights(T, T->y0, T->y1);
  /* The filter only takes off (a mode of rate lambda <= 0 is weighted by
   * |cj / (cj - lambda)| <= 1): a raw estimate well inside the tolerance
   * needs no solve. */
  *err = wrms(T, e, 1);
  if (*err <= 0.5) return 0;
  if (filter(T, A, odd, cj, e)) return singular(T, t0, 0, -1, "transient step");
  *err = wrms(T, T->F, 1);
  /* A stiff mode excited at the step's start (a switching event kicks the
   * derivative of an inductor whose parallel damping resistor gives it a
   * 0.5 us time constant) leaves, after one filtering, an estimate that does
   * not shrink with h: the raw estimate grows as h and the filter takes off
   * a factor ~ 1/(|lambda| h).  The estimate is filtered once more when it
   * would reject the step (as RADAU5 does after a rejection): the slow modes
   * keep their estimate, the damped stiff one is weighted by
   * (cj / (cj - lambda))^2. */
  if (*err > 1.0) {
    for (int j = 0; j < n; j++) e[j] = T->dif[j] ? T->F[j] : 0.0;
    if (filter(T, A, odd, cj, e)) return singular(T, t0, 0, -1, "transient step");
    *err = wrms(T, T->F, 1);
  }
  if (isnan(*err)) *err = INFINITY;
  return 0;
}

/* The step's interpolant at t in [t0, t0 + h]: cubic Hermite for the
 * differential unknowns, the quadratic through the stage values for the
 * algebraic ones (their y' = 0). */
static void interp(const trb *T, double t, double *y, double *yp) {
  double h = T->h, th = (t - T->t0) / h;
  double t2 = th * th, t3 = t2 * th;
  double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + th, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  double d00 = (6 * t2 - 6 * th) / h, d10 = 3 * t2 - 4 * th + 1, d01 = (-6 * t2 + 6 * th) / h,
         d11 = 3 * t2 - 2 * th;
  double l0 = (th - GAMMA) * (th - 1) / GAMMA, lg = th * (th - 1) / (GAMMA * (GAMMA - 1)),
         l1 = th * (th - GAMMA) / (1 - GAMMA);
  for (int i = 0; i < T->n; i++) {
    if (T->dif[i]) {
      y[i] = h00 * T->y0[i] + h10 * h * T->yp0[i] + h01 * T->y1[i] + h11 * h * T->yp1[i];
      yp[i] = d00 * T->y0[i] + d10 * T->yp0[i] + d01 * T->y1[i] + d11 * T->yp1[i];
    } else {
      y[i] = l0 * T->y0[i] + lg * T->yg[i] + l1 * T->y1[i];
      yp[i] = 0.0;
    }
  }
}

static void roots_interp(void *ud, double t, N_Vector y, N_Vector yp, const double *gy,
                         const double *gyp) {
  (void)gy;
  (void)gyp;
  interp(ud, t, NV_DATA_S(y), NV_DATA_S(yp));
}

/* The event's state at troot, with its algebraic unknowns solved exactly
 * (old configuration) rather than interpolated.  The interpolant puts a
 * comparator's crossing within ~1e-9 s of the exact one (the quadratic
 * through the stage values of a 60 Hz reference), far more than the
 * search's tolerance: judged on the exact state, the crossing was then
 * often not yet reached, settle flipped the switch back, and the same
 * event was found again picoseconds later (5,600 events on the rail deck
 * instead of 4,144).  So the exact root functions are checked at troot and,
 * for a fired root still >= 0 there, troot moves to its exact crossing by
 * a secant on the interpolant's slope (a few tries at most). */
static double polish_event(trb *T, double troot, double tend, double *ye, double *ype, int *kick) {
  ckt *k = T->k;
  sol_roots *R = &T->R;
  double *g = R->gmid, *gi = R->glo; /* scratch: the search is over */
  double dt = 1e-4 * T->h, hlim = 1e-6 * T->h;
  for (int tries = 0; tries < 4; tries++) {
    interp(T, troot, ye, ype);
    memcpy(T->bb, ype, (size_t)T->n * sizeof *ype); /* the interpolant's y' */
    if (ic_solve(T, troot, ye, ype)) return NAN;
    /* Is the interpolated state on the slow manifold?  Its consistent
     * derivatives then agree with the interpolant's (to the tolerance over
     * a step); a stiff mode kicked by the interpolation error shows here as
     * a derivative off by its rate times that error (see the re-step). */
    for (int i = 0; i < T->n; i++) T->bb[i] = T->dif[i] ? T->h * (ype[i] - T->bb[i]) : 0.0;
    weights(T, ye, ye);
    *kick = wrms(T, T->bb, 1) > 0.3;
    if (T->debug && *kick) {
      int bi = 0;
      for (int i = 0; i < T->n; i++)
        if (fabs(T->bb[i] * T->w[i]) > fabs(T->bb[bi] * T->w[bi])) bi = i;
      fprintf(stderr, "kick t=%.12g %s %.3g (wrms %.3g)\n", troot, k->unk[bi + 1].name,
              T->bb[bi] * T->w[bi], wrms(T, T->bb, 1));
    }
    ckt_roots(k, troot, ye, ype, g);
    double tc = -INFINITY;
    for (int i = 0; i < R->n; i++) {
      if (!R->fired[i] || g[i] < 0) continue;
      if (!(tc > -INFINITY)) { /* the interpolant's slopes, once */
        interp(T, troot - dt, T->e, T->F);
        ckt_roots(k, troot - dt, T->e, T->F, gi);
        interp(T, troot, T->e, T->F);
        ckt_roots(k, troot, T->e, T->F, R->gend);
        tc = troot;
      }
      double slope = (R->gend[i] - gi[i]) / dt;
      double c = slope < 0 ? troot - g[i] / slope : troot + hlim;
      if (c > tc) tc = c;
    }
    if (!(tc > -INFINITY)) return troot;
    double tn = fmin(tc + hlim, tend);
    if (!(tn > troot)) return troot;
    troot = tn;
  }
  return troot;
}

/* A node driven to an absurd voltage after a switching event: a current
 * with nowhere to go but the gmin / ROFF of off diodes and switches (an
 * inductor's current cut off).  IDA used to fail on it with a tiny step;
 * TR-BDF2, L-stable, would integrate on through 1e12 V.  No power circuit
 * has a node at 1e9 V, so that is an error naming the node and what
 * drives current into it (a 1 A inductor current cut into a 1 MOhm ROFF is
 * a legitimate 1 MV spike; gmin = 1e-12 S makes 1e12 V). */
#define ABSURD_VOLTAGE 1e9
static int absurd_node(trb *T, double t, const double *y) {
  ckt *k = T->k;
  int bi = -1;
  for (int i = 1; i <= k->n; i++)
    if (k->unk[i].kind == CKT_NODE && fabs(y[i - 1]) > ABSURD_VOLTAGE &&
        (bi < 0 || fabs(y[i - 1]) > fabs(y[bi - 1])))
      bi = i;
  if (bi < 0) return 0;
  char who[200] = "";
  for (int e = 0, nw = 0; e < k->nel && nw < 3; e++) {
    const el_inst *el = k->el[e];
    int nodes[EL_MAX_TERMINALS];
    char kinds[EL_MAX_TERMINALS];
    int nt = el->ops->terminals ? el->ops->terminals(el, nodes, kinds) : 0;
    for (int j = 0; j < nt; j++)
      if (nodes[j] == bi && (kinds[j] == 'l' || kinds[j] == 'i')) {
        size_t l = strlen(who);
        snprintf(who + l, sizeof who - l, "%s%s", nw++ ? ", " : " (driven by ", el->name);
        break;
      }
  }
  if (who[0]) strncat(who, ")", sizeof who - strlen(who) - 1);
  return diag_error(k->d, NULL,
                    "t=%.9g s: node '%s' at %.3g V%s: a current with no path but the off "
                    "conductance of diodes and switches (an inductor current cut off?); give "
                    "it a path: a freewheeling diode, an RC snubber or a resistor",
                    t, k->unk[bi].name, y[bi - 1], who);
}

/* The next rung of the ladder at or below h. */
static double rung(const trb *T, double h) {
  double hmax = T->hmax;
  if (!(h < hmax)) return hmax;
  double m = ceil(log(hmax / h) / log(LADDER) - 1e-9);
  return hmax * pow(LADDER, -m);
}

/* The top of the step ladder: .options maxstep, else tstop/50, and never
 * past the elements' step hints (a SIN's period / 16, el.h). */
static double hmax_of(const trb *T) {
  double h = T->s->tmax > 0 ? T->s->tmax : T->s->tstop / 50;
  return fmin(h, ckt_step_hint(T->k));
}


/* The differential unknown with the largest weighted filtered error of the
 * last step attempt (T->F holds it), for failure messages. */
static const char *worst_unknown(const trb *T) {
  int bi = -1;
  double best = -1;
  for (int i = 0; i < T->n; i++)
    if (T->dif[i] && fabs(T->F[i] * T->w[i]) > best) best = fabs(T->F[i] * T->w[i]), bi = i;
  return bi >= 0 ? T->k->unk[bi + 1].name : "?";
}

static void free_trb(trb *T) {
  double **bufs[] = {&T->y0, &T->yp0, &T->yg, &T->ypg, &T->y1, &T->yp1, &T->F, &T->bb,
                     &T->e, &T->w, &T->atol, &T->ymax, &T->vals, &T->yo, &T->ypo, &T->yq, &T->ypq, &T->ys, &T->yps};
  for (size_t i = 0; i < sizeof bufs / sizeof *bufs; i++) free(*bufs[i]);
  free(T->angle);
  free(T->dif);
  sol_lucache_free(&T->cache);
  sol_lu_free(&T->lu_odd);
  sol_lu_free(&T->lu_dc);
  sol_events_free(&T->ev);
  sol_roots_free(&T->R);
  if (T->like) N_VDestroy(T->like);
  if (T->sctx) SUNContext_Free(&T->sctx);
}

static int emit(trb *T, sol_point_fn point, void *ctx, double t, const double *y, const double *yp) {
  if (t < T->s->tstart - 1e-9 * T->s->tstep) return 0;
  T->st->points++;
  return point(ctx, t, y, yp);
}

int sol_trbdf2_run(ckt *k, const sol_tran_settings *s, sol_point_fn point, sol_stop_fn stop,
                   void *ctx, sol_tran_stats *st) {
  trb T;
  memset(&T, 0, sizeof T);
  memset(st, 0, sizeof *st);
  st->method = SOL_METHOD_TRBDF2;
  T.k = k;
  T.s = s;
  T.st = st;
  int n = T.n = k->n, rc = -1;
  double wall0 = sol_wall_now(), lastprog = wall0;
  T.debug = getenv("IPSIM_DEBUG") != NULL;
#ifdef NDEBUG
  T.check = getenv("IPSIM_CHECK") != NULL;
#else
  T.check = 1;
#endif
  if (n == 0) return diag_error(k->d, NULL, "the circuit has no unknowns");
  double **bufs[] = {&T.y0, &T.yp0, &T.yg, &T.ypg, &T.y1, &T.yp1, &T.F, &T.bb,
                     &T.e, &T.w, &T.atol, &T.ymax, &T.vals, &T.yo, &T.ypo, &T.yq, &T.ypq, &T.ys, &T.yps};
  int oom = 0;
  for (size_t i = 0; i < sizeof bufs / sizeof *bufs; i++)
    oom |= !(*bufs[i] = calloc((size_t)(n > k->nnz ? n : k->nnz) + 1, sizeof(double)));
  T.angle = calloc((size_t)n, 1);
  T.dif = calloc((size_t)n, 1);
  if (oom || !T.angle || !T.dif) {
    diag_error(k->d, NULL, "out of memory");
    goto out;
  }
  for (int i = 1; i <= n; i++) {
    T.angle[i - 1] = !strcmp(k->unk[i].quantity, "angle");
    T.dif[i - 1] = (unsigned char)k->unk[i].differential;
    T.ndif += T.dif[i - 1];
    T.ymax[i - 1] = fabs(k->unk[i].scale);
  }
  T.rtol = RTOL_FACTOR * s->reltol;
  const char *mb = getenv("IPSIM_LUCACHE_MB");
  size_t budget = (size_t)(mb ? atof(mb) : LUCACHE_MB) << 20;
  if (sol_lucache_init(&T.cache, k, budget) || sol_lu_init(&T.lu_odd, k) ||
      sol_lu_init(&T.lu_dc, k) || sol_events_init(&T.ev, k, s->tstop, T.debug))
    goto out;
  if (SUNContext_Create(NULL, &T.sctx) || !(T.like = N_VNew_Serial(n, T.sctx)) ||
      sol_roots_init(&T.R, k, T.like, roots_interp, &T)) {
    diag_error(k->d, NULL, "out of memory");
    goto out;
  }

  /* the initial state: DC operating point, or the given initial values */
  double *y0 = T.y0, *yp0 = T.yp0;
  if (s->uic) {
    for (int i = 0; i < n; i++)
      if (s->y0_set && s->y0_set[i]) y0[i] = s->y0[i];
  } else if (sol_dc(k, &T.lu_dc, 0.0, y0, s->y0, s->y0_set))
    goto out;
  update_tolerances(&T, y0);
  if (ic_solve(&T, 0.0, y0, yp0)) goto out;
  long p0 = T.ev.settle_passes;
  if (sol_settle(&T.ev, 0.0, y0, yp0, ic_after_flip, &T) < 0) goto out;
  if (absurd_node(&T, 0.0, y0)) goto out;

  const double tstop = s->tstop, tstep = s->tstep, teps = 1e-9 * tstep;
  const double hmax = T.hmax = hmax_of(&T);
  const double minbreak = 5e-5 * fmin(hmax, tstep);
  const double hmin = 1e-14 * fmax(tstop, 1e-6);
  ckt_mark_quiet_breaks(k);
  double tloud = INFINITY;
  double tb = ckt_next_break(k, 0.0 + minbreak, &tloud);
  if (s->tstart <= 0 && emit(&T, point, ctx, 0.0, y0, yp0)) goto interrupted;
  long kout = 1;
  /* The first step: a millionth of the run (a rung), shortened by the
   * error test if the circuit moves faster.  Not tstep: the output grid must
   * not decide whether a run starts. */
  double h = rung(&T, 1e-6 * tstop);
  T.h = h;
  update_tolerances(&T, y0);
  sol_roots_start(&T.R, 0.0, y0, yp0);
  T.t0 = 0.0;
  long since_tol = 0;
  /* Watchdog: steps in a row that advanced t by less than a billionth of
   * the ladder's top.  A run that goes on like that for STALL_STEPS steps is
   * stuck (events or corners closer than its steps can follow), not slow:
   * stop with the time and what leads, rather than run on for hours. */
  long stalled = 0;
  int retry = 0; /* the last attempt at this t was rejected */
  for (;;) {
    double t = T.t0;
    double hs = h;
    int odd = 0;
    /* A step that would end within minbreak of a corner ends on it: shorter,
     * or up to minbreak longer -- but never longer after a rejection, or a
     * rejected lengthened step is tried again and again (the switching ship
     * at 11.605 s: h = 1.4e-7 lengthened to 2.2e-7, rejected, the rung
     * unchanged, 700,000 times) */
    if (t + hs > tb - minbreak && (tb - t <= hs || !retry)) hs = tb - t, odd = 1;
    if (t + hs > tstop - teps) hs = tstop - t, odd = 1;
    if (odd && fabs(hs - h) <= 1e-12 * h) odd = 0, hs = h;
    double err = 0;
    T.h = hs;
    int r = step(&T, hs, odd, &err, 1);
    if (r < 0) goto out;
    if (r == 1 && k->nonlinear) {
      /* Newton did not contract on the stored matrix: refresh the
       * nonlinear part (a new configuration key) and try once more */
      load_cfg(&T, t, y0, yp0, 1);
      T.nl_refresh++;
      r = step(&T, hs, odd, &err, 1);
      if (r < 0) goto out;
    }
    if (r == 1 || err > 1.0) {
      st->rejected++;
      retry = 1;
      if (T.debug) fprintf(stderr, "reject t=%.12g h=%.3g odd=%d r=%d err=%.3g (%s)\n", t, hs, odd, r, err, worst_unknown(&T));
      double fac = r == 1 ? 0.25 : fmax(0.2, 0.9 * pow(err, -1.0 / 3.0));
      h = rung(&T, fmin(h, hs * fac));
      if (h >= hs) h = rung(&T, 0.5 * hs); /* strictly shorter than the rejected one */
      if (h < hmin) {
        diag_error(k->d, NULL,
                   "transient failed at t=%.9g s: the step fell below %.3g s (%s; largest "
                   "error in %s)",
                   t, hmin, r == 1 ? "Newton did not converge" : "local error test",
                   worst_unknown(&T));
        goto out;
      }
      continue;
    }
    st->steps++;
    retry = 0;
    stalled = hs < 1e-9 * hmax ? stalled + 1 : 0;
    if (stalled > STALL_STEPS) {
      diag_error(k->d, NULL,
                 "transient stalled at t=%.12g s: %d steps in a row below %.3g s (the last "
                 "%.3g s%s; largest error in %s); events or source corners closer than the "
                 "steps can follow",
                 t, STALL_STEPS, 1e-9 * hmax, hs, odd ? ", cut at a source corner" : "",
                 worst_unknown(&T));
      goto out;
    }
    double t1 = t + hs;
    if (odd && t1 > tb - minbreak && t1 < tb) t1 = tb; /* land on the corner */
    double troot = sol_roots_step(&T.R, t1, T.y1, T.yp1);
    int event = !isnan(troot);
    /* step-size control: from the error of this step; a step cut short
     * (odd) says what the rung in use would have made of it */
    double hnext;
    if (odd && hs < h) {
      double e_rung = err * pow(h / hs, 3.0);
      hnext = h * fmin(2.0, fmax(0.2, 0.9 * pow(fmax(e_rung, 1e-10), -1.0 / 3.0)));
    } else
      hnext = hs * fmin(2.0, fmax(0.2, 0.9 * pow(fmax(err, 1e-10), -1.0 / 3.0)));
    double *ye = T.yo, *ype = T.ypo;
    if (event) {
      int kick = 1;
      double tr = polish_event(&T, troot, t1, ye, ype, &kick);
      if (isnan(tr)) goto out;
      troot = tr;
      /* The step is cut at the event: taken again from t0 to troot, so
       * that the event's state is a step's end, not the interpolant's.
       * An interpolated state is off the slow manifold of the stiff modes
       * by its interpolation error (a line inductor with a 1 kOhm damping
       * resistor across it: 0.05 A off in its 0.5 us mode), and the
       * consistent derivatives at the event then amplify that by R/L
       * (dla/dt -64 kA/s where the solution has +43 kA/s): the next steps'
       * error test rejected them down to the stiff time constant, 2,400
       * times on the rail deck.  The L-stable step lands on the manifold. */
      double hcut = troot - t;
      if (!kick) st->resteps_saved++;
      if (hcut > 0 && kick) {
        double err2 = 0;
        T.h = hcut;
        r = step(&T, hcut, 1, &err2, 0);
        if (r < 0) goto out;
        if (r == 0) {
          memcpy(ye, T.y1, (size_t)n * sizeof *ye);
          memcpy(ype, T.yp1, (size_t)n * sizeof *ype);
        } else
          T.h = hs; /* keep the long step's interpolant (ye from polish) */
      }
    }
    double tend = event ? troot : t1;
    for (; fmin((double)kout * tstep, tstop) <= tend + teps; kout++) {
      double to = fmin((double)kout * tstep, tstop);
      /* the states from the interpolant, the algebraic unknowns re-solved
       * from them (one solve on the stored consistent-initialization
       * matrix; exact for a piecewise-linear circuit): the interpolant's
       * quadratic put a node driven by a SIN source 1e-3 off its value */
      interp(&T, fmin(to, tend), T.yq, T.ypq);
      output_solve(&T, fmin(to, tend), T.yq, T.ypq);
      if (emit(&T, point, ctx, to, T.yq, T.ypq)) goto interrupted;
      if (to >= tstop - teps) break;
    }
    h = rung(&T, fmax(hnext, 0.25 * h));
    if (event) {
      if (s->output != SOL_OUTPUT_GRID && emit(&T, point, ctx, troot, ye, ype)) goto interrupted;
      memcpy(y0, ye, (size_t)n * sizeof *y0);
      memcpy(yp0, ype, (size_t)n * sizeof *yp0);
      p0 = T.ev.settle_passes;
      int ch = sol_settle(&T.ev, troot, y0, yp0, ic_after_flip, &T);
      st->settle_passes += T.ev.settle_passes - p0;
      if (ch < 0) goto out;
      if (troot >= tb - minbreak) tb = ckt_next_break(k, troot + minbreak, &tloud);
      if (ch == 0)
        st->spurious_roots++;
      else {
        st->events++;
        if (sol_chatter_check(&T.ev, troot)) goto out;
        if (absurd_node(&T, troot, y0)) goto out;
        if (T.check && sol_check_consistent(k, troot, y0, yp0, CHECK_REL(k))) goto out;
      }
      if (s->output != SOL_OUTPUT_GRID && emit(&T, point, ctx, troot, y0, yp0)) goto interrupted;
      update_tolerances(&T, y0);
      since_tol = 0;
      sol_roots_start(&T.R, troot, y0, yp0);
      T.t0 = troot;
      if (troot >= tstop - teps) break; /* an event at tstop ends the run */
      if (T.debug) {
        fprintf(stderr, "event t=%.12g h=%.3g\n", troot, h);
        if (getenv("IPSIM_DEBUG_STATE"))
          for (int i = 0; i < n; i++)
            fprintf(stderr, "   %s = %.9g (y' %.6g)\n", k->unk[i + 1].name, y0[i], yp0[i]);
      }
    } else {
      memcpy(y0, T.y1, (size_t)n * sizeof *y0);
      memcpy(yp0, T.yp1, (size_t)n * sizeof *yp0);
      T.t0 = t1;
      if (s->output == SOL_OUTPUT_STEPS && t1 < tstop - teps &&
          emit(&T, point, ctx, t1, y0, yp0))
        goto interrupted;
      if (t1 >= tstop - teps) break;
      if (t1 >= tb - minbreak) {
        st->breakpoints++;
        int loud = t1 >= tloud - minbreak;
        p0 = T.ev.settle_passes;
        int ch = sol_settle(&T.ev, t1, y0, yp0, ic_after_flip, &T);
        st->settle_passes += T.ev.settle_passes - p0;
        if (ch < 0) goto out;
        /* a corner of a source that reaches a differential unknown moves
         * the derivatives: start the next step from consistent ones */
        if (loud && !ch && ic_solve(&T, t1, y0, yp0)) goto out;
        if (!loud && !ch) st->quiet_breakpoints++;
        if (ch) {
          st->events++;
          if (sol_chatter_check(&T.ev, t1)) goto out;
          if (T.check && sol_check_consistent(k, t1, y0, yp0, CHECK_REL(k))) goto out;
        }
        if (loud || ch) sol_roots_start(&T.R, t1, y0, yp0);
        tb = ckt_next_break(k, t1 + minbreak, &tloud);
      }
      if (++since_tol >= 32) {
        update_tolerances(&T, y0);
        since_tol = 0;
      }
    }
    if (stop && stop(ctx)) goto interrupted;
    sol_progress(s->quiet, s->tstop, st->events, T.t0, wall0, &lastprog);
  }
  rc = 0;
  goto out;
interrupted:
  rc = 1;
out:
  st->factor = T.cache.misses - T.cache.refactors + T.lu_odd.nfactor + T.lu_dc.nfactor;
  st->refactor = T.cache.refactors + T.lu_odd.nrefactor + T.lu_dc.nrefactor;
  st->refactor_fallback = T.lu_odd.nfallback;
  st->cache_hits = T.cache.hits;
  st->cache_misses = T.cache.misses;
  st->cache_evictions = T.cache.evictions;
  st->resevals = k->nres;
  st->jacevals = k->njac;
  st->wall = sol_wall_now() - wall0;
  if (getenv("IPSIM_STEPSTATS"))
    fprintf(stderr, "trbdf2: %ld steps, %ld rejected, %ld nonlinear refreshes, cache %ld hits / %ld misses / %ld evictions, %ld refactored (%d kept, %.1f MB), Newton rate %.3g\n",
            st->steps, st->rejected, T.nl_refresh, T.cache.hits, T.cache.misses,
            T.cache.evictions, T.cache.refactors, T.cache.nused, (double)T.cache.bytes / 1048576.0, T.rate);
  if (!s->quiet && st->wall >= 1.0) fprintf(stderr, "\n");
  free_trb(&T);
  return rc;
}
