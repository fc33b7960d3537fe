/* sol_roots.c — locating switching events inside the step IDA just took.
 *
 * Why not IDA's own root finding: it evaluates the root functions on an
 * interpolated solution (two vector linear combinations) after every step
 * and again at every return, which on the rail deck was 28% of the run.
 * Here the root functions are evaluated once per step, on the corrected
 * solution IDA returns in one-step mode, and the interpolant is used only
 * when a sign change says there is an event to locate.
 *
 * Convention (el.h): every root function is positive while its element's
 * state holds; the event is a fall through zero.  The search is IDA's
 * (Hiebert & Shampine's modified secant, "Illinois"): keep a bracket
 * [tlo, thi] with every crossing root >= 0 at tlo and some root < 0 at thi;
 * pick the secant estimate of the earliest crossing; stop when the bracket
 * is below ttol, and return thi, the side past the crossing.
 */
#include "sol_roots.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>

int sol_roots_init(sol_roots *r, ckt *k, N_Vector like, sol_interp_fn interp, void *ctx) {
  memset(r, 0, sizeof *r);
  r->k = k;
  r->interp = interp;
  r->interp_ctx = ctx;
  r->n = k->nroots;
  r->t_solved = NAN;
  if (r->n == 0) return 0;
  r->glo = malloc((size_t)r->n * sizeof *r->glo);
  r->ghi = malloc((size_t)r->n * sizeof *r->ghi);
  r->gmid = malloc((size_t)r->n * sizeof *r->gmid);
  r->gend = malloc((size_t)r->n * sizeof *r->gend);
  r->fired = calloc((size_t)r->n, sizeof *r->fired);
  r->yi = N_VClone(like);
  r->ypi = N_VClone(like);
  size_t nb = (size_t)k->n * sizeof(double);
  r->ylo = malloc(nb);
  r->yplo = malloc(nb);
  r->yhi = malloc(nb);
  r->yphi = malloc(nb);
  r->gy = malloc(nb);
  r->gyp = malloc(nb);
  r->tylo = r->tyhi = NAN;
  return r->glo && r->ghi && r->gmid && r->gend && r->fired && r->yi && r->ypi && r->ylo &&
                 r->yplo && r->yhi && r->yphi && r->gy && r->gyp
             ? 0
             : -1;
}

void sol_roots_free(sol_roots *r) {
  free(r->glo);
  free(r->ghi);
  free(r->gmid);
  free(r->gend);
  free(r->fired);
  free(r->ylo);
  free(r->yplo);
  free(r->yhi);
  free(r->yphi);
  free(r->gy);
  free(r->gyp);
  if (r->yi) N_VDestroy(r->yi);
  if (r->ypi) N_VDestroy(r->ypi);
  memset(r, 0, sizeof *r);
}

static void keep(double *dy, double *dyp, const double *y, const double *yp, int n) {
  memcpy(dy, y, (size_t)n * sizeof *dy);
  memcpy(dyp, yp, (size_t)n * sizeof *dyp);
}

void sol_roots_start(sol_roots *r, double t, const double *y, const double *yp) {
  if (!r->n) return;
  ckt_roots(r->k, t, y, yp, r->glo);
  r->tlo = t;
  keep(r->ylo, r->yplo, y, yp, r->k->n);
  r->tylo = t;
}

/* Root functions at t within the last step, on the solution with its
 * algebraic unknowns re-solved: IDA's raw interpolant of a control voltage
 * (algebraic, not error-controlled) put a PWL-stepped switch 36 us late.
 * The re-solve starts from the line between the consistent solutions at
 * the bracket's ends: once the bracket is a few ns wide that is exact to
 * the re-solve's tolerance and one iteration ends it, where IDA's
 * interpolant of the algebraic unknowns took two (the searches' re-solves
 * were as many solves as all of IDA's Newton iterations). */
static void eval_at(sol_roots *r, double t, double *g) {
  const double *gy = NULL, *gyp = NULL;
  if (r->tyhi > r->tylo) {
    double w = (t - r->tylo) / (r->tyhi - r->tylo);
    for (int j = 0; j < r->k->n; j++) {
      r->gy[j] = r->ylo[j] + w * (r->yhi[j] - r->ylo[j]);
      r->gyp[j] = r->yplo[j] + w * (r->yphi[j] - r->yplo[j]);
    }
    gy = r->gy;
    gyp = r->gyp;
  }
  r->interp(r->interp_ctx, t, r->yi, r->ypi, gy, gyp);
  ckt_roots(r->k, t, NV_DATA_S(r->yi), NV_DATA_S(r->ypi), g);
}

/* A fall through zero, judged as settle judges it (flip when < 0): a root
 * located exactly on zero must not count as crossed and then not flip. */
static int crossed(double lo, double hi) { return lo >= 0 && hi < 0; }

double sol_roots_step(sol_roots *r, double thi, const double *y, const double *yp) {
  if (!r->n) return NAN;
  r->t_solved = NAN;
  int n = r->n, any = 0;
  ckt_roots(r->k, thi, y, yp, r->ghi);
  for (int i = 0; i < n && !any; i++) any = crossed(r->glo[i], r->ghi[i]);
  if (!any) {
    memcpy(r->glo, r->ghi, (size_t)n * sizeof *r->glo);
    r->tlo = thi;
    keep(r->ylo, r->yplo, y, yp, r->k->n);
    r->tylo = thi;
    return NAN;
  }
  keep(r->yhi, r->yphi, y, yp, r->k->n);
  r->tyhi = thi;
  const double tend = thi;
  memcpy(r->gend, r->ghi, (size_t)n * sizeof *r->gend);
  double tlo = r->tlo, h = thi - tlo;
  /* IDA's tolerance, or 1e-7 of the step if that is larger: 1e-13 s at
   * PWM steps.  1e-9 of the step (30% fewer evaluations than roundoff-level
   * location) still left a PWM drive's searches bisecting below the noise
   * of the re-solved comparator inputs; 1e-7 took 8% of the switching
   * ship's evaluations off, for an event time 1e-13 s later at most (a
   * 2 kHz pulse is 2.5e-4 s). */
  double ttol = fmax(100.0 * DBL_EPSILON * (fabs(thi) + fabs(h)), 1e-7 * h);
  int side = 0; /* last bracket end moved: 1 = lo, 2 = hi (Illinois) */
  double alpha = 1.0, wmark = thi - tlo;
  for (int it = 0; it < 200 && thi - tlo > ttol; it++) {
    /* earliest secant estimate among the crossing roots */
    double tmid = thi;
    for (int i = 0; i < n; i++) {
      if (!crossed(r->glo[i], r->ghi[i])) continue;
      double lo = r->glo[i], hi = r->ghi[i];
      double ts = thi - (thi - tlo) * hi / (hi - alpha * lo);
      if (ts < tmid) tmid = ts;
    }
    /* guaranteed progress: a bisection every fourth iteration, unless the
     * three before it have shrunk the bracket fourfold anyway (the secant
     * on a comparator's nearly linear margin closes in from 1e-5 to 1e-11
     * of the step in two evaluations; a bisection there only added two
     * more evaluations to a quarter of a PWM drive's events) */
    if (it % 4 == 0) wmark = thi - tlo;
    if (it % 4 == 3 && thi - tlo > 0.25 * wmark) tmid = 0.5 * (tlo + thi);
    /* stay strictly inside, half a tolerance from either end */
    double m = 0.5 * ttol;
    if (tmid - tlo < m) tmid = tlo + m;
    if (thi - tmid < m) tmid = thi - m;
    eval_at(r, tmid, r->gmid);
    int past = 0;
    for (int i = 0; i < n && !past; i++) past = crossed(r->glo[i], r->gmid[i]);
    if (past) {
      thi = tmid;
      memcpy(r->ghi, r->gmid, (size_t)n * sizeof *r->ghi);
      keep(r->yhi, r->yphi, NV_DATA_S(r->yi), NV_DATA_S(r->ypi), r->k->n);
      r->tyhi = r->t_solved = tmid;
      /* lo kept twice: halve its weight (Illinois) */
      alpha = side == 2 ? alpha * 0.5 : 1.0;
      side = 2;
    } else {
      tlo = tmid;
      memcpy(r->glo, r->gmid, (size_t)n * sizeof *r->glo);
      keep(r->ylo, r->yplo, NV_DATA_S(r->yi), NV_DATA_S(r->ypi), r->k->n);
      r->tylo = tmid;
      alpha = side == 1 ? alpha * 2.0 : 1.0; /* hi kept twice */
      side = 1;
    }
    r->nevals++;
  }
  /* Simultaneous crossings.  Two roots that fall through zero within the
   * tolerance of each other (identical cells fed by identical controllers:
   * the ship's two power systems, the three parallel rectifiers of a bus,
   * whose states differ by roundoff) are one event, but the search above
   * stops as soon as one has crossed: the other is found again half a
   * tolerance after the restart, which costs a second settle, consistent
   * initialization and order-1 restart, and halves the next step once more.
   * That was 19% of the events of the paper's switching ship run.  So a root
   * still >= 0 here whose secant to the step's end puts its crossing within
   * ttol is taken along: the event moves to 2 ttol past, if the root
   * functions there confirm it (each crossed one still crossed, the
   * straggler now too).  Moving an event by 1e-13 s is below the location
   * tolerance of any of them that matters (a pulse of a 2 kHz carrier). */
  {
    double tw = -INFINITY;
    for (int i = 0; i < n; i++)
      if (!crossed(r->glo[i], r->ghi[i]) && crossed(r->glo[i], r->gend[i]) && tend > thi) {
        double tc = thi + (tend - thi) * r->ghi[i] / (r->ghi[i] - r->gend[i]);
        if (tc - thi <= ttol && tc > tw) tw = tc;
      }
    double tp = thi + 2.0 * ttol;
    if (tw > -INFINITY && tp < tend) {
      eval_at(r, tp, r->gmid);
      r->nevals++;
      int ok = 1, more = 0;
      for (int i = 0; i < n && ok; i++) {
        if (crossed(r->glo[i], r->ghi[i])) ok = crossed(r->glo[i], r->gmid[i]);
        else if (crossed(r->glo[i], r->gmid[i])) more = 1;
      }
      if (ok && more) {
        thi = tp;
        memcpy(r->ghi, r->gmid, (size_t)n * sizeof *r->ghi);
        keep(r->yhi, r->yphi, NV_DATA_S(r->yi), NV_DATA_S(r->ypi), r->k->n);
        r->tyhi = r->t_solved = tp;
        r->nmerged++;
      }
    }
  }
  for (int i = 0; i < n; i++) r->fired[i] = crossed(r->glo[i], r->ghi[i]);
  r->tlo = thi;
  return thi;
}
