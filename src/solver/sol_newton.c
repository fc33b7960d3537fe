/* sol_newton.c — Newton solves outside IDA's steps: the DC operating point
 * and the consistent initialization after a switching event.  Both reuse the
 * circuit's pattern and its G (dF/dy) and C (dF/dy') values; only which
 * columns are taken differs. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../elements/el.h"
#include "sol.h"

#define NEWTON_MAX 50
#define SETTLE_MAX 100

/* Converged when every correction is below 1e-9 of its unknown, or of the
 * largest unknown of the same quantity (voltages, currents): a node held
 * only by a 1 MOhm resistor next to kA currents (a source's neutral) sits
 * at ~0 V with a roundoff noise of eps * 1 kA * 1 MOhm ~ 1e-7 V, which a
 * fixed 1e-12 V floor would never accept. */
static int converged(const ckt *k, const double *dz, const double *z) {
  double sv = 0, si = 0;
  for (int i = 0; i < k->n; i++) {
    const char *q = k->unk[i + 1].quantity;
    if (!strcmp(q, "voltage")) sv = fmax(sv, fabs(z[i]));
    else if (strcmp(q, "angle")) si = fmax(si, fabs(z[i]));
  }
  for (int i = 0; i < k->n; i++) {
    const char *q = k->unk[i + 1].quantity;
    /* an angle (a frame angle, unbounded) against one radian */
    double sc = !strcmp(q, "voltage") ? sv : !strcmp(q, "angle") ? 1.0 : si;
    if (!(fabs(dz[i]) <= 1e-9 * (fabs(z[i]) + sc) + 1e-12)) return 0;
  }
  return 1;
}

/* Map KLU's singular column back to the circuit: the node, or the element
 * whose branch current / state it is (with the card's location). */
static int singular_error(ckt *k, sol_lu *lu, double t, const char *what) {
  const char *hint =
      !strcmp(what, "DC operating point")
          ? "a node with no DC path to ground (connected only through capacitors or current "
            "sources), or a loop of voltage sources and inductors"
          : "a loop of voltage sources (two sources in parallel), or a current source in "
            "series with a switch or diode that is off";
  int u = sol_lu_singular_unknown(lu);
  if (u > 0 && u <= k->n) {
    const ckt_unknown *q = &k->unk[u];
    if (q->kind == CKT_NODE)
      return diag_error(k->d, NULL, "%s at t=%g s: singular matrix at node '%s': %s", what, t,
                        q->name, hint);
    el_inst *e = ckt_find_element(k, q->name);
    return diag_error(k->d, e ? &e->loc : NULL,
                      "%s at t=%g s: singular matrix at the %s of %s: %s", what, t,
                      q->kind == CKT_BRANCH ? "branch current" : "state", q->name, hint);
  }
  return diag_error(k->d, NULL, "%s at t=%g s: the circuit matrix is singular: %s", what, t,
                    hint);
}

/* .ic without uic holds a node through this conductance during the DC
 * solve: 1 MS makes the held voltage exact to 1e-6 V per ampere drawn. */
#define IC_HOLD_G 1e6

int sol_dc(ckt *k, sol_lu *lu, double t, double *y, const double *hold,
           const unsigned char *hold_set) {
  int n = k->n;
  double *F = calloc((size_t)n, sizeof *F), *yp = calloc((size_t)n, sizeof *yp);
  unsigned char *flipped = calloc((size_t)k->nel + 1, 1); /* ckt_settle's marks */
  if (!F || !yp || !flipped) {
    free(F);
    free(yp);
    free(flipped);
    return diag_error(k->d, NULL, "out of memory");
  }
  int rc = -1;
  lu->need_factor = 1;
  for (int outer = 0; outer < SETTLE_MAX; outer++) {
    for (int it = 0; it < NEWTON_MAX; it++) {
      ckt_residual(k, t, y, yp, F);
      ckt_jacobian(k, t, y, yp);
      for (int p = 0; p < k->nnz; p++) lu->values[p] = k->G[p + 1];
      /* gmin from every node to ground: keeps capacitor-only nodes defined */
      for (int i = 1; i <= n; i++)
        if (k->unk[i].kind == CKT_NODE) {
          lu->values[k->diag[i] - 1] += k->gmin;
          F[i - 1] += k->gmin * y[i - 1];
          if (hold_set && hold_set[i - 1]) {
            lu->values[k->diag[i] - 1] += IC_HOLD_G;
            F[i - 1] += IC_HOLD_G * (y[i - 1] - hold[i - 1]);
          }
        }
      if (sol_lu_factor(lu) || sol_lu_solve(lu, F)) {
        singular_error(k, lu, t, "DC operating point");
        goto done;
      }
      for (int i = 0; i < n; i++) y[i] -= F[i];
      if (!k->nonlinear || converged(k, F, y)) break;
      if (it == NEWTON_MAX - 1) {
        diag_error(k->d, NULL, "DC operating point at t=%g s: Newton did not converge", t);
        goto done;
      }
    }
    if (flipped) memset(flipped, 0, (size_t)k->nel + 1);
    if (!ckt_settle(k, t, y, yp, flipped)) {
      rc = 0;
      goto done;
    }
    lu->need_factor = 1;
  }
  {
    /* name who still flips on the last pass (as the transient's settle does) */
    char who[256] = "";
    for (int i = 0, nw = 0; flipped && i < k->nel && nw < 4; i++)
      if (flipped[i] == 1) {
        size_t l = strlen(who);
        snprintf(who + l, sizeof who - l, "%s%s", nw++ ? ", " : "", k->el[i]->name);
      }
    diag_error(k->d, NULL,
               "DC operating point: diode/switch states did not settle in %d passes%s%s "
               "(no consistent switching state: a switch controlled by its own terminal "
               "voltage without hysteresis? give its model VH > 0)",
               SETTLE_MAX, who[0] ? ": still flipping: " : "", who);
  }
done:
  free(flipped);
  free(F);
  free(yp);
  return rc;
}

/* Load the consistent-initialization matrix (column j from C if unknown j
 * is differential, from G otherwise) at (t, y, yp) and factor it. */
static int ic_matrix(ckt *k, sol_lu *lu, double t, const double *y, const double *yp, int pwl) {
  if (!pwl || ckt_jacobian_pwl(k, t, y, yp)) ckt_jacobian(k, t, y, yp);
  for (int j = 1; j <= k->n; j++) {
    const double *src = k->unk[j].differential ? k->C : k->G;
    for (long p = k->colptr[j - 1]; p < k->colptr[j]; p++) lu->values[p] = src[p + 1];
  }
  return sol_lu_factor(lu) ? singular_error(k, lu, t, "consistent initialization") : 0;
}

int sol_ic_matrix(ckt *k, sol_lu *lu, double t, const double *y, const double *yp) {
  return ic_matrix(k, lu, t, y, yp, 0);
}

int sol_ic(ckt *k, sol_lu *lu, double t, double *y, double *yp) {
  int n = k->n;
  double *F = malloc((size_t)n * sizeof *F);
  if (!F) return diag_error(k->d, NULL, "out of memory");
  for (int i = 1; i <= n; i++)
    if (!k->unk[i].differential) yp[i - 1] = 0.0;
  int failed = 0, converged = 0;
  /* No forced re-pivoting here: the refactorization's rcond check (see
   * sol_klu.c) falls back to klu_factor when the old pivots are poor, and
   * this solve happens at every settle pass of every event. */
  /* Nonlinear circuits: modified Newton.  The matrix is factored fresh at
   * the first iteration (a switching event changed it) and again only when
   * the corrections stop shrinking fast (by 4x per iteration): the drive's
   * machines and controller turn their Jacobian slowly, and refactoring at
   * every iteration of every event's solve was a third of a switching run. */
  /* The first matrix of a nonlinear circuit takes its nonlinear elements'
   * part (the machines, the controller) from their last evaluation
   * (ckt_jacobian_pwl): a switching event changes only the piecewise-
   * linear elements' part, and at events the machines' and controller's
   * Jacobians -- the generators' forward-mode derivatives, the
   * controller's differences -- were 12% of the switching ship run.  The
   * event's jump is in the node voltages and branch currents, on which
   * those elements' rows are linear (a winding's v - R i - dpsi/dt), so the
   * old part iterates as well as a fresh one; if the corrections stop
   * shrinking fast, the refresh below evaluates everything. */
  double prev = INFINITY;
  int refresh = 1, pwl = k->nonlinear;
  for (int it = 0; it < NEWTON_MAX && !failed && !converged; it++) {
    ckt_residual(k, t, y, yp, F);
    /* a matrix with an old nonlinear part is not fresh for the roundoff
     * test below */
    int old_part = refresh && pwl && it == 0 && k->nl_valid;
    if (refresh && ic_matrix(k, lu, t, y, yp, old_part)) {
      failed = 1;
      break;
    }
    int fresh = refresh && !old_part;
    if (sol_lu_solve(lu, F)) {
      failed = singular_error(k, lu, t, "consistent initialization") || 1;
      break;
    }
    /* converged when every correction is below 1e-9 of its unknown or of
     * the largest unknown of its kind (y or y'): an absolute floor would
     * ask roundoff of a 1e5 A machine current to reach 1e-12 */
    double ymax = 0, ypmax = 0, xmax = 0;
    for (int j = 1; j <= n; j++) {
      if (k->unk[j].differential) ypmax = fmax(ypmax, fabs(yp[j - 1]));
      else ymax = fmax(ymax, fabs(y[j - 1]));
      if (k->unk[j].im) xmax = fmax(xmax, fabs(y[j - 1]));
    }
    /* A phasor network in steady state has all its derivatives at ~0
     * (1e-7 A/s at an event of a 1 kA network), below their own roundoff
     * noise (the tau_reg terms): the derivatives are then measured against
     * w0 times the largest envelope, the scale of the instantaneous
     * waveforms' derivatives, which the same run in abc form accepts. */
    ypmax = fmax(ypmax, k->phasor_w * xmax);
    double worst = 0; /* largest correction over its tolerance */
    for (int j = 1; j <= n; j++) {
      int d = k->unk[j].differential;
      double *z = d ? &yp[j - 1] : &y[j - 1];
      double dz = F[j - 1];
      *z -= dz;
      double r = fabs(dz) / (1e-9 * (fabs(*z) + (d ? ypmax : ymax)) + 1e-300);
      if (!(r <= worst)) worst = r; /* NaN propagates as "not converged" */
    }
    converged = worst <= 1;
    /* Roundoff floor: the 1 ps regularization (i + tau i' at an inductor's
     * or a machine's terminal) amplifies the residual's roundoff by 1/tau in
     * the derivatives (a generator starting on a light RL load: corrections
     * 1e-7 of their unknowns, not shrinking).  When a correction on a fresh
     * matrix has stopped shrinking (Newton on a converging problem shrinks
     * it quadratically) and is within 1e-6 of its unknowns, it is that noise. */
    if (!converged && fresh && it > 0 && worst <= 1e3 && worst > 0.25 * prev) converged = 1;
    /* a piecewise-linear circuit is solved exactly by one step */
    if (!k->nonlinear) converged = 1;
    refresh = !fresh && !(worst < 0.25 * prev);
    if (isnan(worst)) refresh = 1;
    prev = worst;
  }
  if (!failed && !converged)
    diag_error(k->d, NULL, "consistent initialization at t=%g s did not converge", t);
  free(F);
  return failed || !converged ? -1 : 0;
}
