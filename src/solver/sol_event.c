/* sol_event.c — a switching instant, for both integrators (sol_event.h):
 * settling the switching states, the chattering watch, the consistency
 * check of the restart state, and the absolute-tolerance floors. */
#include "sol_event.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../elements/el.h"

/* Settle passes at one instant before "no consistent switching state". */
#define SETTLE_MAX 64

int sol_events_init(sol_events *E, ckt *k, double tstop, int debug) {
  memset(E, 0, sizeof *E);
  E->k = k;
  E->tstop = tstop;
  E->debug = debug;
  E->lock = calloc((size_t)k->nel + 1, 1);
  E->flips = calloc((size_t)k->nel + 1, sizeof *E->flips);
  return E->lock && E->flips ? 0 : diag_error(k->d, NULL, "out of memory");
}

void sol_events_free(sol_events *E) {
  free(E->lock);
  free(E->flips);
  E->lock = NULL;
  E->flips = NULL;
}

/* Settle all switching states at t (y, yp hold the integrator's solution there).
 * The first pass flips the elements whose threshold was crossed (their root
 * fired), judged on the integrator's interpolated solution.  Those are then locked for
 * this event: the consistent re-solve puts a control voltage that was just
 * crossed within roundoff of its threshold, and letting it flip back would
 * only make the integrator find the same root again a picosecond later.  Later passes
 * flip what the new topology forces (a diode taking over a switch's
 * current, ...).  Returns 1 if states changed, 0 if not, -1 on error. */
int sol_settle(sol_events *T, double t, double *y, double *yp, sol_consistent_fn ic, void *ctx) {
  ckt *k = T->k;
  unsigned char *lock = T->lock; /* 2 = locked; ckt_settle sets 1 on a flip */
  int passes = 0, phase = 0;
  memset(lock, 0, (size_t)k->nel);
  for (;;) {
    /* phase 0 with the event's elements locked; phase 1, once that has
     * settled, with everything free: a locked element that the re-solve
     * contradicts flips back here instead of waiting, unwatched, with a
     * negative root function */
    if (!ckt_settle(k, t, y, yp, lock)) {
      if (phase || passes == 0) break;
      phase = 1;
      memset(lock, 0, (size_t)k->nel);
      continue;
    }
    for (int i = 0; i < k->nel; i++)
      if (lock[i] == 1) {
        T->flips[i]++;
        if (T->debug) fprintf(stderr, "  pass %d t=%.12g flips %s\n", passes, t, k->el[i]->name);
      }
    if (++passes > SETTLE_MAX) {
      /* No consistent switching state exists at this instant: the answer
       * would be a sliding mode (infinitely fast switching), which a
       * piecewise-linear model cannot represent.  Say so, naming who keeps
       * flipping, rather than go on with an arbitrary state. */
      char who[256] = "";
      for (int i = 0, nw = 0; i < k->nel && nw < 4; i++)
        if (lock[i] == 1) {
          size_t l = strlen(who);
          snprintf(who + l, sizeof who - l, "%s%s", nw++ ? ", " : "", k->el[i]->name);
        }
      return diag_error(k->d, NULL,
                        "t=%.9g s: no consistent switching state: %s keep%s flipping (%d "
                        "passes); a switch controlled by its own terminal voltage without "
                        "hysteresis? (give its model VH > 0)",
                        t, who, strchr(who, ',') ? "" : "s", SETTLE_MAX);
    }
    for (int i = 0; i < k->nel; i++)
      if (lock[i] == 1) lock[i] = phase ? 0 : 2 * (passes == 1);
    T->settle_passes++;
    if (ic(ctx, t, y, yp)) return -1;
  }
  return passes > 0;
}

/* Chattering: ten thousand events within 1e-4 of the run (a pace that
 * would need 1e8 events to finish) is not power electronics but a state that
 * cannot settle (an inductor current cut by diodes with nothing to damp the
 * ringing, a comparator on its own output).  Stop and name who flips,
 * instead of crawling on forever.  A paper-scale drive (60,000 events per
 * simulated second) is three orders of magnitude below this. */
#define BURST_EVENTS 10000
int sol_chatter_check(sol_events *T, double t) {
  ckt *k = T->k;
  if (t - T->burst_t0 > 1e-4 * T->tstop) {
    T->burst_t0 = t;
    T->burst_n = 0;
    memset(T->flips, 0, (size_t)k->nel * sizeof *T->flips);
    return 0;
  }
  if (++T->burst_n < BURST_EVENTS) return 0;
  char who[300] = "";
  for (int nw = 0; nw < 3; nw++) { /* the three that flip most */
    int best = -1;
    for (int i = 0; i < k->nel; i++)
      if (T->flips[i] > 0 && (best < 0 || T->flips[i] > T->flips[best])) best = i;
    if (best < 0) break;
    size_t l = strlen(who);
    snprintf(who + l, sizeof who - l, "%s%s (%ld flips)", nw ? ", " : "", k->el[best]->name,
             T->flips[best]);
    T->flips[best] = 0;
  }
  return diag_error(k->d, NULL,
                    "t=%.9g s: chattering: %d switching events in %.3g s, mostly %s. An "
                    "undamped loop of diodes/switches and inductors? Add a snubber (RC) or "
                    "junction capacitance, or hysteresis (VH) to a switch.",
                    t, BURST_EVENTS, t - T->burst_t0, who);
}

/* Debug check (IPSIM_CHECK set, or a build without NDEBUG): the state an integrator
 * restarts from after a switching event must satisfy F(t, y, y') = 0 to roundoff, row by row,
 * relative to the size of the terms in that row.  This is the check that
 * catches a silent wrong answer after a topology change. */
int sol_check_consistent(ckt *k, double t, const double *y, const double *yp) {
  int n = k->n;
  double *F = malloc((size_t)n * sizeof *F), *scale = calloc((size_t)n, sizeof *scale);
  int bad = 0;
  if (!F || !scale) goto done;
  ckt_residual(k, t, y, yp, F);
  ckt_jacobian(k, t, y, yp);
  for (int j = 0; j < n; j++)
    for (long p = k->colptr[j]; p < k->colptr[j + 1]; p++)
      scale[k->rowind[p]] += fabs(k->G[p + 1] * y[j]) + fabs(k->C[p + 1] * yp[j]);
  for (int i = 0; i < n; i++) {
    /* algebraic rows hold exactly; rows with y' terms hold through the
     * y' just computed; both to roundoff of the row's terms */
    if (fabs(F[i]) > 1e-9 * scale[i] + 1e-12) {
      if (!bad)
        diag_error(k->d, NULL,
                   "t=%.12g s: inconsistent state after an event: residual %g in the "
                   "equation of %s (terms of size %g)",
                   t, F[i], k->unk[i + 1].name, scale[i]);
      bad = 1;
    }
  }
done:
  free(F);
  free(scale);
  return bad ? -1 : 0;
}


/* Absolute tolerance floor of each unknown: a millionth of the largest value
 * it has had so far (updated at every restart) -- 1 mA for a kA current.
 * Why a floor: a star point grounded through 1 MOhm makes the sum of three
 * line-inductor currents a 0.2 ns mode; every diode event kicks it by about
 * a milliampere, and abstol = 1e-12 A makes the integrator chase the kick
 * down to h = 1e-10 s and fail.  Why per unknown and not per quantity: one
 * scale for all "currents" let a 2.3 MN m shaft torque (a V source's branch
 * current) set a 2.3 A tolerance on a generator's rotor currents, and the
 * field current drifted 3.6% in 0.3 s. */
#define AUTO_ATOL 1e-6
/* ... and never below 1e-10 of the largest value of its quantity in the
 * circuit: an unknown that is a deviation from an operating point (the
 * machine's stator currents) is ~0 but sits in a 10 kA circuit. */
#define AUTO_ATOL_CIRCUIT 1e-10

void sol_atol_floors(const ckt *k, const double *ymax, const unsigned char *angle, double abstol,
                     double vntol, double *a) {
  double vscale = 0, iscale = 0; /* largest voltage, current of the circuit so far */
  for (int i = 1; i <= k->n; i++) {
    if (angle[i - 1]) continue;
    double *sc = k->unk[i].quantity[0] == 'c' ? &iscale : &vscale;
    if (ymax[i - 1] > *sc) *sc = ymax[i - 1];
  }
  for (int i = 1; i <= k->n; i++) {
    if (angle[i - 1]) {
      a[i - 1] = 1e-9; /* rad; the weight's rtol * 1 rad dominates */
      continue;
    }
    int cur = k->unk[i].quantity[0] == 'c'; /* "current" */
    double base = cur ? abstol : vntol;
    double aut = fmax(AUTO_ATOL * ymax[i - 1], AUTO_ATOL_CIRCUIT * (cur ? iscale : vscale));
    int r = k->unk[i].tol_ref;
    if (r > 0 && r <= k->n) aut = fmax(aut, AUTO_ATOL * ymax[r - 1]);
    a[i - 1] = base > aut ? base : aut;
  }
}

double sol_wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void sol_progress(int quiet, double tstop, long events, double t, double wall0, double *last) {
  if (quiet) return;
  double now = sol_wall_now(), el = now - wall0;
  if (el < 1.0 || now - *last < 0.5) return;
  *last = now;
  double frac = t / tstop;
  double eta = frac > 0 ? el * (1 - frac) / frac : 0;
  fprintf(stderr, "\rt = %-11.6g s  %5.1f%%  %8.0f events/s  ETA %6.1f s ", t, 100 * frac,
          (double)events / el, eta);
  fflush(stderr);
}
