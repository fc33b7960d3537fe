/* sol_tran.c — transient analysis with IDA over the circuit DAE.
 *
 * Loop: IDA takes one step at a time (IDA_ONE_STEP), with a stop time at the
 * next source corner.  After each step:
 *   - the output points inside the step are written: states interpolated,
 *     algebraic unknowns re-solved from them (output_state);
 *   - the root functions are checked on the step's solution; a fall through
 *     zero is located inside the step (sol_roots.c), the switching states
 *     are settled at that instant -- flip, recompute the consistent state,
 *     flip whatever that makes inconsistent, repeat, bounded: no consistent
 *     set or chattering is an error naming the elements -- and IDA restarts
 *     (IDAReInit, order 1) from the consistent state.  Differential states
 *     (inductor currents, capacitor voltages) are held through the event, so
 *     they are continuous.  Factorizations reuse the pivots (klu_refactor)
 *     and re-pivot only when the rcond check says the old ones are poor;
 *   - at a source corner IDA restarts too, unless the source reaches no
 *     differential unknown (a PWM carrier): then the step just stops there.
 */
#include "sol_tran.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "../elements/el.h"
#include "sol.h"
#include "sol_nvec.h"
#include "sol_event.h"
#include "sol_roots.h"

/* Steps for which jac_fn reuses a nonlinear circuit's G and C (see there). */
#ifndef JAC_REUSE_STEPS
#define JAC_REUSE_STEPS 20
#endif
/* IDA's relative tolerance is the deck's reltol times this.  SPICE's
 * reltol=1e-3 with its trapezoidal LTE control (trtol=7) is, on the
 * ngspice cross-check decks, about as accurate as IDA's BDF error test at
 * 1e-4 (rail2_op: 0.8% off at 1e-3, 0.01% at 2e-4;
 * rail without tmax: dc inductor current 0.56% off at 1e-3, 0.07% at 1e-4,
 * 0.001% at 1e-5 -- the many order-1 restarts at events make the global
 * error larger than the local test suggests); so a SPICE deck keeps
 * the accuracy its author expects. */
#define IDA_RTOL_FACTOR 0.01
_Static_assert(sizeof(sunindextype) == sizeof(long), "KLU's long and sunindextype differ");

typedef struct tran {
  ckt *k;
  const sol_tran_settings *s;
  SUNContext ctx;
  void *mem;
  N_Vector y, yp, id, atol;
  SUNMatrix A;
  SUNLinearSolver LS;
  sol_lu lu_ida, lu_ic;
  int jac_dirty;
  long njac_seen;      /* k->njac when jac_fn last looked (jac_fn) */
  long jac_step;       /* step_no at which G, C were last assembled */
  long solves_at_step; /* lu_ida.nsolve when the present step attempt began */
  long netf_at_step;   /* IDA's error-test failures then (since its restart) */
  /* Newton convergence test (conv_test) */
  SUNNonlinearSolver NLS;
  SUNNonlinSolConvTestFn ctest0; /* IDA's own test, and its data */
  void *ctest0_data;
  double cj_setup;     /* cj of the matrix IDA iterates on */
  double del0;         /* norm of the first correction of the present solve */
  double rate_extra;   /* contraction beyond the cj mismatch, as measured */
  int rate_live;       /* del0 belongs to a solve whose second iteration measures */
  long ctest_n;        /* first iterations accepted by conv_test */
  double *ymax;
  unsigned char *angle; /* per unknown: quantity "angle" (ewt_fn) */
  int nangle;
  int *angle_ix;        /* the angle unknowns' 0-based indices (nangle of them) */
  double *jac_ang;      /* the angles where G, C were last assembled (refresh_fn) */
  double *pred;         /* size n: the predicted state with the elements' predict ops */
  int npredict;         /* elements whose prediction turns with a frame (nls_solve) */
  int (*nls_solve0)(SUNNonlinearSolver, N_Vector, N_Vector, N_Vector, realtype, booleantype,
                    void *); /* IDA's Newton solve, which nls_solve wraps */
  double last_t;        /* the last residual's point (refresh_fn) */
  const double *last_y, *last_yp;
  double hmax;
  double minbreak;     /* breakpoints closer than this are merged */
  double tloud;        /* next breakpoint that needs a restart (next_break) */
  int debug;           /* IPSIM_DEBUG set: trace events on stderr */
  int check;           /* verify F(t, y, y') = 0 after every event (sol_check_consistent) */
  long *steplim;       /* IPSIM_STEPSTATS: per unknown, steps whose local error it led */
  long order_hist[6];  /* IPSIM_STEPSTATS: steps taken at each BDF order */
  sol_events ev;       /* settling, chattering (sol_event.c) */
  double *work;        /* size n, scratch for output_state() */
  long step_no;        /* IDA steps taken (output_state's matrix reuse) */
  long ic_mat_step;    /* step_no for which output_state last built lu_ic (nonlinear) */
  sol_tran_stats *st;
  char ida_msg[512];
} tran;


static int res_fn(realtype t, N_Vector y, N_Vector yp, N_Vector r, void *ud) {
  tran *T = ud;
  ckt_residual(T->k, t, NV_DATA_S(y), NV_DATA_S(yp), NV_DATA_S(r));
  T->last_t = t;
  T->last_y = NV_DATA_S(y);
  T->last_yp = NV_DATA_S(yp);
  return 0;
}

static void note_angles(tran *T, const double *y) {
  for (int j = 0; j < T->nangle; j++) T->jac_ang[T->angle_ix[j]] = y[T->angle_ix[j]];
}

/* Frame angles (a rotor-frame machine, a controller's theta_e) rotate the
 * Jacobian's entries: the phase currents are cos/sin(theta) of the frame
 * states.  IDA keeps its iteration matrix over several steps, and once an
 * angle has moved ~0.2 rad since, Newton contracts by ~0.2 per iteration
 * on the algebraic phase currents (whose polynomial predictor is poor: they
 * turn at the supply frequency) and fails after four: 41 % of the steps of
 * the averaged ship failed so, each a new setup and a retry (with the refresh:
 * 40 s of the ship 13,127 -> 9,963 steps, 5,408 -> 1,339 failures).  So before
 * each linear solve, when an angle has moved by more than ANGLE_REFRESH
 * since G and C were assembled, they are assembled again at the present
 * iterate (the cj IDA believes in is kept) and refactored. */
#define ANGLE_REFRESH 0.2 /* rad; 0.05: 6 % more steps on the ship, 1e9 (never): 30 % */
static int refresh_fn(void *ud) {
  tran *T = ud;
  ckt *k = T->k;
  if (!T->last_y) return 0;
  int moved = 0;
  for (int j = 0; j < T->nangle && !moved; j++) {
    int i = T->angle_ix[j];
    moved = fabs(T->last_y[i] - T->jac_ang[i]) > ANGLE_REFRESH;
  }
  if (!moved) return 0;
  ckt_jacobian(k, T->last_t, T->last_y, T->last_yp);
  note_angles(T, T->last_y);
  T->njac_seen = k->njac;
  T->jac_step = T->step_no;
  const double *G = k->G + 1, *C = k->C + 1;
  for (int p = 0; p < k->nnz; p++) T->lu_ida.values[p] = G[p] + T->cj_setup * C[p];
  return 1;
}

static int jac_fn(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix A,
                  void *ud, N_Vector t1, N_Vector t2, N_Vector t3) {
  (void)r;
  (void)t1;
  (void)t2;
  (void)t3;
  tran *T = ud;
  ckt *k = T->k;
  /* G and C assembled since the last call (by sol_ic at an event, for the
   * new switching state, or by output_state): as good as fresh */
  if (k->njac != T->njac_seen) {
    T->njac_seen = k->njac;
    T->jac_step = T->step_no;
  }
  /* Piecewise-linear elements only change G and C at events.  A nonlinear
   * element's G and C (the machines, the controller) are re-evaluated only
   * when they are JAC_REUSE_STEPS steps old, or when Newton iterations have
   * already been spent on this step attempt: a convergence failure on the
   * old matrix.  A retry after an error-test failure is a new attempt (a
   * shorter step, whose new cj is all the setup is for).  Most of IDA's
   * setups only follow a change of cj = alpha/h -- at a PWM drive's events
   * the step doubles from order 1 every step or two -- and G + cj C needs
   * no new G or C for that: IDA's modified Newton already iterates on a
   * matrix of an earlier step between setups.  The first setup after an
   * event gets the G and C that sol_ic has just assembled at the event.
   * Re-evaluating them at every setup was 13% of the switching ship run
   * (the generators' forward-mode derivatives, the controller's
   * differences), once per event for the restart alone. */
  long netf = 0;
  if (IDAGetNumErrTestFails(T->mem, &netf) == IDA_SUCCESS && netf != T->netf_at_step) {
    T->netf_at_step = netf;
    T->solves_at_step = T->lu_ida.nsolve;
  }
  int retry = T->lu_ida.nsolve != T->solves_at_step;
  /* A phasor network takes long steps over which the machines' Jacobian
   * moves; an old one there cost more steps than the evaluations it saved
   * (tests/phasor/gen_filter.cir: 3,472 steps with reuse, 1,532 without). */
  int reuse = k->phasor_w > 0 ? 1 : JAC_REUSE_STEPS;
  if (T->jac_dirty || (k->nonlinear && (retry || T->step_no - T->jac_step >= reuse))) {
    ckt_jacobian(k, t, NV_DATA_S(y), NV_DATA_S(yp));
    if (T->nangle) note_angles(T, NV_DATA_S(y));
    T->jac_dirty = 0;
    T->njac_seen = k->njac;
    T->jac_step = T->step_no;
  }
  T->cj_setup = cj;
  double *v = SM_DATA_S(A);
  const double *G = k->G + 1, *C = k->C + 1;
  for (int p = 0; p < k->nnz; p++) v[p] = G[p] + cj * C[p];
  return 0;
}


/* IDA's Newton convergence test, with a sharper rate for the first
 * iteration.  IDA accepts a corrector after one iteration only if
 * ss * |delta| <= tol, and without a measured rate it takes ss = 20 after a
 * setup and 100 after a change of cj: so nearly every step costs two
 * iterations (a residual, a solve, and IDA's vector work each), although
 * for a circuit that is linear between events an iteration on the matrix
 * of the present cj is exact.  The contraction of IDA's iteration is
 * bounded: on the matrix G + c0 C, with its solution scaled by 2/(1 + c/c0)
 * (IDA's default), a mode on which the matrix acts as g + c0 x and the
 * Jacobian as g + c x is multiplied by 1 - (2 c0/(c0 + c)) (g + c x)/(g + c0 x),
 * which lies between (c0 - c)/(c0 + c) (x dominant) and (c - c0)/(c0 + c)
 * (g dominant): at most |c - c0|/(c + c0).  The nonlinear elements' part
 * (the machines and controller, whose G and C may be up to JAC_REUSE_STEPS
 * steps old) adds rate_extra, measured here from the second iterations
 * that do happen (every eighth acceptable first iteration is sent on to
 * keep measuring; until then rate_extra = 1 accepts none).  With
 * rate = |c - c0|/(c + c0) + rate_extra, a first iteration is accepted when
 * rate/(1 - rate) * |delta| <= tol: IDA's own criterion, with the rate known
 * instead of assumed. */
static int conv_test(SUNNonlinearSolver NLS, N_Vector ycor, N_Vector del, realtype tol,
                     N_Vector ewt, void *ud) {
  tran *T = ud;
  int r = T->ctest0(NLS, ycor, del, tol, ewt, T->ctest0_data);
  int m = ((SUNNonlinearSolverContent_Newton)NLS->content)->curiter;
  double dn = N_VWrmsNorm(del, ewt), cj = 0;
  IDAGetCurrentCj(T->mem, &cj);
  double rcj = fabs(cj - T->cj_setup) / (cj + T->cj_setup);
  if (m == 1 && T->rate_live && T->del0 > 0) {
    double obs = dn / T->del0 - rcj; /* what the cj bound does not explain */
    T->rate_extra = fmax(obs, 0.9 * T->rate_extra);
  }
  T->rate_live = 0;
  if (m != 0 || r != SUN_NLS_CONTINUE) return r;
  T->del0 = dn;
  T->rate_live = 1;
  double rate = rcj + T->rate_extra;
  if (rate < 0.2 && rate / (1.0 - rate) * dn <= tol && (T->ctest_n++ & 7) != 7) {
    T->rate_live = 0;
    return SUN_NLS_SUCCESS;
  }
  return r;
}

/* Newton's starting point: IDA's polynomial predictor for every unknown,
 * then the elements' predict ops (el.h) rewrite the algebraic unknowns that
 * follow explicitly from the predicted states (a rotor-frame machine's
 * phase currents, a controller's duties).  Over the averaged ship's long
 * steps those turn by ~0.8 rad per step; extrapolated, they were ~100 A
 * off, and the averaged H-bridges' dc current d i then linearized 16 A
 * wrong in every bridge: Newton contracted at ~0.5 and failed on every
 * fourth step (IPSIM_STEPSTATS). */
static int nls_solve(SUNNonlinearSolver NLS, N_Vector y0, N_Vector ycor, N_Vector w, realtype tol,
                     booleantype callLSetup, void *mem) {
  tran *T = ((SUNNonlinearSolverContent_Newton)NLS->content)->ctest_data;
  ckt *k = T->k;
  const double *yp0 = NV_DATA_S(y0);
  double *c = NV_DATA_S(ycor), *p = T->pred, t = 0;
  for (int i = 0; i < k->n; i++) p[i] = yp0[i] + c[i];
  IDAGetCurrentTime(T->mem, &t);
  ckt_predict(k, t, p);
  for (int i = 0; i < k->n; i++)
    if (!k->unk[i + 1].differential) c[i] = p[i] - yp0[i];
  return T->nls_solve0(NLS, y0, ycor, w, tol, callLSetup, mem);
}

/* IDA zeroes its matrix before every call of jac_fn, index arrays included
 * (2.5% of the switching ship run, with the pattern then copied back):
 * jac_fn writes every value, and the pattern never changes. */
static int mat_zero_keep(SUNMatrix A) {
  (void)A;
  return 0;
}

static void err_fn(int code, const char *module, const char *function, char *msg, void *ud) {
  tran *T = ud;
  if (code < 0) snprintf(T->ida_msg, sizeof T->ida_msg, "%s/%s: %s", module, function, msg);
}

/* Error weights when the circuit has angle unknowns (quantity "angle": a
 * machine's frame angle, a controller's theta_e).  An angle grows without
 * bound (11,000 rad in 110 s of a 100 rad/s rotor), so a tolerance relative
 * to its value, or an atol floor a millionth of its largest value, would let
 * it drift by 0.01 rad per step; its error is measured against one radian
 * (the weight 1/(rtol * 1 rad + atol)).  Every other unknown keeps IDA's
 * own weight 1/(rtol |y| + atol). */
#define ANGLE_REF 1.0
static int ewt_fn(N_Vector yv, N_Vector ewt, void *ud) {
  tran *T = ud;
  const double *y = NV_DATA_S(yv), *a = NV_DATA_S(T->atol);
  double *w = NV_DATA_S(ewt), rtol = IDA_RTOL_FACTOR * T->s->reltol;
  for (int i = 0; i < T->k->n; i++) w[i] = 1.0 / (rtol * fabs(y[i]) + a[i]);
  for (int j = 0; j < T->nangle; j++) {
    int i = T->angle_ix[j];
    w[i] = 1.0 / (rtol * ANGLE_REF + a[i]);
  }
  return 0;
}

static void set_tolerances(tran *T) {
  const sol_tran_settings *s = T->s;
  sol_atol_floors(T->k, T->ymax, T->angle, s->abstol, s->vntol, NV_DATA_S(T->atol));
  if (T->nangle) IDAWFtolerances(T->mem, ewt_fn);
  else IDASVtolerances(T->mem, IDA_RTOL_FACTOR * s->reltol, T->atol);
}

static void track_max(tran *T) {
  const double *y = NV_DATA_S(T->y);
  for (int i = 0; i < T->k->n; i++)
    if (fabs(y[i]) > T->ymax[i]) T->ymax[i] = fabs(y[i]);
}

/* IDA's counters restart at every IDAReInit: bank them first. */
static void bank_stats(tran *T) {
  long v;
  sol_tran_stats *st = T->st;
  if (IDAGetNumSteps(T->mem, &v) == IDA_SUCCESS) st->steps += v;
  if (IDAGetNumResEvals(T->mem, &v) == IDA_SUCCESS) st->resevals += v;
  if (IDAGetNumLinSolvSetups(T->mem, &v) == IDA_SUCCESS) st->lsetups += v;
  if (IDAGetNumErrTestFails(T->mem, &v) == IDA_SUCCESS) st->errfails += v;
  if (IDAGetNumNonlinSolvIters(T->mem, &v) == IDA_SUCCESS) st->nliters += v;
  if (IDAGetNumNonlinSolvConvFails(T->mem, &v) == IDA_SUCCESS) st->nlfails += v;
}

static int restart(tran *T, double t, double tstop_next) {
  /* The step in use: IDA shortens the last step to land on a stop time, so
   * the last step taken can be tiny; the one it planned next is not. */
  double hlast = 0, hcur = 0;
  IDAGetLastStep(T->mem, &hlast);
  IDAGetCurrentStep(T->mem, &hcur);
  if (hcur > hlast) hlast = hcur;
  bank_stats(T);
  if (IDAReInit(T->mem, t, T->y, T->yp) != IDA_SUCCESS)
    return diag_error(T->k->d, NULL, "IDA restart failed at t=%g s", t);
  /* No forced re-pivoting of IDA's matrix either (as sol_ic, sol_newton.c):
   * the refactorization's rcond check (sol_klu.c) falls back to klu_factor
   * when the old pivots are poor for the new topology.  A fresh
   * factorization at every event was 11% of a 15-cell drive's
   * instructions; with refactorization, 25 fresh ones in 1,863 events, the
   * same steps and the same waveforms to 1e-14 (validation/hbridge). */
  /* no jac_dirty here: every state change goes through sol_ic, which has
   * just assembled G and C for the new states (a second assembly per event
   * was work done twice) */
  track_max(T);
  set_tolerances(T);
  /* Start from half the step size in use before the event rather than
   * IDA's cautious default: between PWM events the solution is smooth and
   * the error test cuts the step if it is too long (rail deck: 0.5 gives the
   * fewest steps; 1.0 fails the first test twice as often). */
  if (hlast > 0) IDASetInitStep(T->mem, fmin(0.5 * hlast, T->hmax));
  if (T->debug) fprintf(stderr, "restart t=%.12g hin=%.3g\n", t, hlast);
  IDASetStopTime(T->mem, tstop_next);
  return 0;
}

/* Next stop time after t; T->tloud gets the next one that needs an IDA
 * restart.  A corner of a source that reaches no differential unknown (a
 * PWM carrier feeding comparators) only stops the step: the states are
 * smooth across it, and the events are located on algebraic unknowns
 * re-solved from the states (sol_roots.c), not on IDA's interpolant, which
 * would straddle the corner (that cost 0.6% of the rail's dc current when
 * roots were found on the raw interpolant). */
static double next_break(tran *T, double t) {
  return ckt_next_break(T->k, t + T->minbreak, &T->tloud);
}

static int ic_fn(void *ud, double t, double *y, double *yp) {
  tran *T = ud;
  return sol_ic(T->k, &T->lu_ic, t, y, yp);
}

/* Settle the switching states at t on IDA's solution (sol_event.c). */
static int settle_at(tran *T, double t) {
  long p0 = T->ev.settle_passes;
  int ch = sol_settle(&T->ev, t, NV_DATA_S(T->y), NV_DATA_S(T->yp), ic_fn, T);
  T->st->settle_passes += T->ev.settle_passes - p0;
  return ch;
}


static void free_tran(tran *T) {
  if (T->mem) IDAFree(&T->mem);
  if (T->NLS) SUNNonlinSolFree(T->NLS);
  if (T->LS) SUNLinSolFree(T->LS);
  if (T->A) SUNMatDestroy(T->A);
  if (T->y) N_VDestroy(T->y);
  if (T->yp) N_VDestroy(T->yp);
  if (T->id) N_VDestroy(T->id);
  if (T->atol) N_VDestroy(T->atol);
  sol_lu_free(&T->lu_ida);
  sol_lu_free(&T->lu_ic);
  free(T->ymax);
  free(T->angle);
  free(T->jac_ang);
  free(T->angle_ix);
  free(T->pred);
  sol_events_free(&T->ev);
  free(T->work);
  if (T->ctx) SUNContext_Free(&T->ctx);
}

/* Name the unknown with the largest weighted local error (for failures). */
static int leading_unknown(tran *T);

static const char *worst_unknown(tran *T) {
  int i = leading_unknown(T);
  return i >= 0 ? T->k->unk[i + 1].name : NULL;
}

/* A phasor network starts at its w0 steady state: its envelope states
 * (marked phasor_ss: the L currents, C voltages and machine stator currents
 * of the ac network) are solved with d/dt = 0, every other state held at
 * its initial value -- the dynamic-phasor counterpart of a load flow.  Why
 * not their IC= values: an instantaneous value fixes only the real part of
 * an envelope; a wrong imaginary part is an invisible component turning at
 * -w0 (Re{} of it is zero), which the step would then have to follow. */
static int phasor_steady_start(tran *T, double *y, double *yp) {
  ckt *k = T->k;
  int nss = 0;
  for (int i = 1; i <= k->n; i++)
    if (k->unk[i].phasor_ss && k->unk[i].differential) {
      k->unk[i].differential = 0;
      k->unk[i].phasor_ss = 2; /* restore below */
      nss++;
    }
  int rc = nss ? sol_ic(k, &T->lu_ic, 0.0, y, yp) : 0;
  for (int i = 1; i <= k->n; i++)
    if (k->unk[i].phasor_ss == 2) {
      k->unk[i].differential = 1;
      k->unk[i].phasor_ss = 1;
    }
  T->lu_ic.need_factor = 1; /* another column choice than the next solve's */
  return rc;
}

/* The differential unknown (0-based) with the largest weighted local error
 * of the last step, or -1: what limits the step (the algebraic unknowns are
 * not in IDA's error test, IDASetSuppressAlg). */
static int leading_unknown(tran *T) {
  N_Vector ele = N_VClone(T->y), w = N_VClone(T->y);
  int bi = -1;
  if (ele && w && IDAGetEstLocalErrors(T->mem, ele) == IDA_SUCCESS &&
      IDAGetErrWeights(T->mem, w) == IDA_SUCCESS) {
    double best = -1;
    for (int i = 0; i < T->k->n; i++) {
      double e = fabs(NV_Ith_S(ele, i) * NV_Ith_S(w, i)) * NV_Ith_S(T->id, i);
      if (e > best) {
        best = e;
        bi = i;
      }
    }
  }
  if (ele) N_VDestroy(ele);
  if (w) N_VDestroy(w);
  return bi;
}

/* IPSIM_STEPSTATS: which unknown's weighted local error led each step, and
 * at which order -- what limits the step size of a run that takes more steps
 * than its waveforms need. */
static void note_step_limit(tran *T) {
  int q = 0;
  if (IDAGetLastOrder(T->mem, &q) == IDA_SUCCESS && q >= 0 && q < 6) T->order_hist[q]++;
  int bi = leading_unknown(T);
  if (bi >= 0) T->steplim[bi]++;
}

static void print_step_limits(tran *T) {
  ckt *k = T->k;
  long tot = 0;
  for (int i = 0; i < k->n; i++) tot += T->steplim[i];
  fprintf(stderr, "step orders:");
  for (int q = 1; q < 6; q++) fprintf(stderr, " %d:%ld", q, T->order_hist[q]);
  fprintf(stderr, "\nunknowns leading the local error (of %ld steps):\n", tot);
  for (int r = 0; r < 12; r++) {
    int bi = -1;
    for (int i = 0; i < k->n; i++)
      if (T->steplim[i] > 0 && (bi < 0 || T->steplim[i] > T->steplim[bi])) bi = i;
    if (bi < 0) break;
    fprintf(stderr, "  %-32s %8ld  %5.1f%%\n", k->unk[bi + 1].name, T->steplim[bi],
            100.0 * (double)T->steplim[bi] / (double)(tot ? tot : 1));
    T->steplim[bi] = -T->steplim[bi];
  }
  for (int i = 0; i < k->n; i++)
    if (T->steplim[i] < 0) T->steplim[i] = -T->steplim[i];
}

/* The solution at an output time inside the last step.  IDA's polynomial
 * interpolates the states well, but an algebraic unknown (a node set by a
 * SIN source, a comparator input) is not error-controlled and may be off
 * by percent between long steps.  So the states and their derivatives are
 * interpolated, and the algebraic unknowns re-solved from them: one Newton
 * step with the consistent-initialization matrix of the present topology
 * (exact for piecewise-linear circuits). */
/* loose: converged at a tenth of the integrator's own tolerance (an output
 * point), else to 1e-9 of each unknown (the root search's evaluations,
 * whose comparator margins must be exact) */
static void solve_state(tran *T, double t, N_Vector yo, N_Vector ypo, const double *gy,
                        const double *gyp, int loose);
static void output_state_from(void *vT, double t, N_Vector yo, N_Vector ypo, const double *gy,
                              const double *gyp) {
  solve_state(vT, t, yo, ypo, gy, gyp, 0);
}

static void solve_state(tran *T, double t, N_Vector yo, N_Vector ypo, const double *gy,
                        const double *gyp, int loose) {
  ckt *k = T->k;
  IDAGetDky(T->mem, t, 0, yo);
  IDAGetDky(T->mem, t, 1, ypo);
  double *y = NV_DATA_S(yo), *yp = NV_DATA_S(ypo), *F = T->work;
  /* the root search's starting point for what the re-solve determines
   * (sol_roots.c); the states themselves are IDA's */
  if (gy && gyp)
    for (int j = 1; j <= k->n; j++) {
      if (k->unk[j].differential) yp[j - 1] = gyp[j - 1];
      else y[j - 1] = gy[j - 1];
    }
  /* a nonlinear element's Jacobian turns with its state (a machine's rotor
   * angle): the matrix of the last event is not this one.  Its algebraic
   * unknowns are not linear in the interpolation error either (an average
   * -value converter's ac currents scale with the terminal voltages over
   * their magnitude): between 3 ms steps one Newton step left them 2.5 %
   * off, so it takes up to three, on the same matrix. */
  /* Nonlinear circuits: modified Newton on the matrix lu_ic already holds
   * (this topology's: every event's sol_ic factors it), refreshed at this
   * step's state only when three iterations on it do not converge.  A fresh
   * matrix per IDA step was 37 % of the 15-phase drive's run (the root
   * location calls this at every step). */
  int iters = k->nonlinear ? 3 : 1, fresh = 0;
  for (int it = 0; it < iters; it++) {
    ckt_residual(k, t, y, yp, F);
    if (sol_lu_solve(&T->lu_ic, F)) return; /* keep the interpolated values */
    double big = 0;
    for (int j = 1; j <= k->n; j++) {
      if (k->unk[j].differential)
        yp[j - 1] -= F[j - 1];
      else {
        y[j - 1] -= F[j - 1];
        double tol = loose ? 0.1 * (IDA_RTOL_FACTOR * T->s->reltol * fabs(y[j - 1]) +
                                    NV_Ith_S(T->atol, j - 1))
                           : 1e-9 * fabs(y[j - 1]) + 1e-9;
        big = fmax(big, fabs(F[j - 1]) / tol);
      }
    }
    if (big <= 1) break;
    if (it == iters - 1 && !fresh && k->nonlinear) {
      if (T->ic_mat_step == T->step_no) break; /* this step's matrix: give up */
      if (sol_ic_matrix(k, &T->lu_ic, t, y, yp)) return;
      T->ic_mat_step = T->step_no;
      fresh = 1;
      it = -1; /* three more on the fresh matrix */
    }
  }
}

/* An output point: the algebraic unknowns re-solved from IDA's interpolated
 * states only to the integrator's tolerance (IDA's interpolant of them is
 * not error-controlled: 2.5 % off over the averaged ship's 3 ms steps),
 * on the consistent-initialization matrix in hand.  At 1e-9 this was 44 %
 * of the averaged ship's run (issue 15). */
static void output_state(void *vT, double t, N_Vector yo, N_Vector ypo) {
  tran *T = vT;
  /* On a phasor network every 60 Hz quantity is an envelope, smooth over
   * IDA's steps, and what still turns with a frame (a rotor-frame machine's
   * phase currents, a controller's duties) the elements' predict ops compute
   * from the interpolated states: no solve at all.  The averaged ship, 110 s
   * at 10 ms: every saved vector within 2e-8 (pointwise, of its largest
   * value) of the re-solved output, 1.58 -> 1.24 s user. */
  if (T->k->phasor_w > 0) {
    IDAGetDky(T->mem, t, 0, yo);
    IDAGetDky(T->mem, t, 1, ypo);
    ckt_predict(T->k, t, NV_DATA_S(yo));
    return;
  }
  /* Elsewhere re-solved to 1e-9 as before: at the integrator's tolerance
   * (loose = 1) the averaged rail_cells deck's trajectory moved by 2.6e-5
   * (the re-solve's matrix refreshes feed IDA's Jacobian reuse), past
   * tests/phasor.sh's 2e-5 bound. */
  solve_state(vT, t, yo, ypo, NULL, NULL, 0);
}

static void report_failure(tran *T, int flag, double tret) {
  const char *u = worst_unknown(T);
  double hl = 0;
  long nef = 0, ncf = 0;
  IDAGetLastStep(T->mem, &hl);
  IDAGetNumErrTestFails(T->mem, &nef);
  IDAGetNumNonlinSolvConvFails(T->mem, &ncf);
  char *fname = IDAGetReturnFlagName(flag); /* malloc'ed by SUNDIALS */
  if (!(tret > 0)) IDAGetCurrentTime(T->mem, &tret);
  diag_error(T->k->d, NULL,
             "transient failed at t=%.9g s (%s)%s%s; last step %.3g s, %ld error-test and "
             "%ld convergence failures since the last event%s%s%s",
             tret, fname ? fname : "?", u ? ": largest error in " : "", u ? u : "", hl, nef, ncf,
             T->ida_msg[0] ? "; " : "", T->ida_msg,
             flag == IDA_ERR_FAIL || flag == IDA_CONV_FAIL
                 ? " (a step that cannot be made small enough usually means a discontinuity "
                   "that is not an event: an inductor current that a diode or switch cuts with "
                   "nothing in parallel -- add an RC snubber or diode capacitance -- or a "
                   "floating node)"
                 : "");
  free(fname);
}

/* IPSIM_DEBUG: which elements' roots fired. */
static void trace_roots(tran *T, const sol_roots *R, double t) {
  ckt *k = T->k;
  for (int e = 0; e < k->nel; e++) {
    const el_inst *el = k->el[e];
    int nr = el->ops->nroots ? el->ops->nroots(el) : 0;
    for (int r = el->root0; r < el->root0 + nr; r++)
      if (R->fired[r]) fprintf(stderr, "root t=%.12g %s\n", t, el->name);
  }
}

int sol_tran_run(ckt *k, const sol_tran_settings *s, sol_point_fn point, sol_stop_fn stop,
                 void *ctx, sol_tran_stats *st) {
  int method = s->method;
  /* AUTO: TR-BDF2 for piecewise-linear switched circuits (the rail decks:
   * 4.6x fewer steps than IDA, the same events), IDA for everything with
   * nonlinear elements (machines, controllers, averaged cells), where
   * TR-BDF2 is not faster yet (README: "Which integrator") */
  if (method == SOL_METHOD_AUTO)
    method = k->nroots > 0 && !k->nonlinear && !(k->phasor_w > 0) ? SOL_METHOD_TRBDF2
                                                                   : SOL_METHOD_IDA;
  if (method == SOL_METHOD_TRBDF2) return sol_trbdf2_run(k, s, point, stop, ctx, st);
  tran T;
  memset(&T, 0, sizeof T);
  T.ic_mat_step = -1;
  memset(st, 0, sizeof *st);
  st->method = SOL_METHOD_IDA;
  T.k = k;
  T.s = s;
  T.debug = getenv("IPSIM_DEBUG") != NULL;
  if (getenv("IPSIM_STEPSTATS")) T.steplim = calloc((size_t)k->n + 1, sizeof *T.steplim);
#ifdef NDEBUG
  T.check = getenv("IPSIM_CHECK") != NULL;
#else
  T.check = 1;
#endif
  T.st = st;
  int n = k->n, rc = -1;
  double wall0 = sol_wall_now(), lastprog = wall0;
  N_Vector yout = NULL, ypout = NULL;
  sol_roots R;
  memset(&R, 0, sizeof R);
  if (n == 0) return diag_error(k->d, NULL, "the circuit has no unknowns");
  if (SUNContext_Create(NULL, &T.ctx)) return diag_error(k->d, NULL, "SUNDIALS context failed");
  T.y = N_VNew_Serial(n, T.ctx);
  T.yp = N_VNew_Serial(n, T.ctx);
  T.id = N_VNew_Serial(n, T.ctx);
  T.atol = N_VNew_Serial(n, T.ctx);
  T.ymax = calloc((size_t)n, sizeof(double));
  T.angle = calloc((size_t)n, 1);
  T.jac_ang = calloc((size_t)n, sizeof(double));
  T.angle_ix = calloc((size_t)n, sizeof(int));
  if (T.angle && T.angle_ix)
    for (int i = 1; i <= n; i++)
      if (!strcmp(k->unk[i].quantity, "angle")) T.angle[i - 1] = 1, T.angle_ix[T.nangle++] = i - 1;
  if (T.ymax) /* an element's declared magnitude seeds the atol floor (ckt.h) */
    for (int i = 1; i <= n; i++) T.ymax[i - 1] = fabs(k->unk[i].scale);
  if (sol_events_init(&T.ev, k, s->tstop, T.debug)) goto out;
  if (!T.y || !T.yp || !T.id || !T.atol || !T.ymax || !T.angle || !T.jac_ang || !T.angle_ix) {
    diag_error(k->d, NULL, "out of memory");
    goto out;
  }
  if (sol_lu_init(&T.lu_ida, k) || sol_lu_init(&T.lu_ic, k)) goto out;
  /* Fused vector operations are off by default in NVECTOR_SERIAL; without
   * them IDA builds every linear combination (predictor, interpolation)
   * from one N_VScale and k N_VLinearSum calls.  IDA clones its work
   * vectors from y, so enabling them on y enables them everywhere. */
  N_VEnableFusedOps_Serial(T.y, SUNTRUE);
  N_VEnableFusedOps_Serial(T.yp, SUNTRUE);
  /* and the loops compiled here, not the library's (sol_nvec.c) */
  sol_nvec_fast(T.y);
  sol_nvec_fast(T.yp);
  sol_nvec_fast(T.id);
  sol_nvec_fast(T.atol);
  double *y = NV_DATA_S(T.y), *yp = NV_DATA_S(T.yp);
  N_VConst(0.0, T.y);
  N_VConst(0.0, T.yp);
  for (int i = 1; i <= n; i++) NV_Ith_S(T.id, i - 1) = k->unk[i].differential ? 1.0 : 0.0;

  /* initial state: DC operating point, or the given initial conditions */
  if (s->uic) {
    for (int i = 0; i < n; i++)
      if (s->y0_set && s->y0_set[i]) y[i] = s->y0[i];
    if (k->phasor_w > 0 && phasor_steady_start(&T, y, yp)) goto out;
    if (sol_ic(k, &T.lu_ic, 0.0, y, yp)) goto out;
  } else {
    if (sol_dc(k, &T.lu_ic, 0.0, y, s->y0, s->y0_set)) goto out;
    T.lu_ic.need_factor = 1; /* the DC matrix's pivots are for another matrix */
    if (sol_ic(k, &T.lu_ic, 0.0, y, yp)) goto out;
  }
  if (settle_at(&T, 0.0) < 0) goto out;

  T.hmax = s->tmax > 0 ? s->tmax : s->tstop / 50;
  T.mem = IDACreate(T.ctx);
  if (!T.mem || IDAInit(T.mem, res_fn, 0.0, T.y, T.yp) != IDA_SUCCESS) {
    diag_error(k->d, NULL, "IDA initialization failed");
    goto out;
  }
  IDASetUserData(T.mem, &T);
  IDASetErrHandlerFn(T.mem, err_fn, &T);
  track_max(&T);
  set_tolerances(&T);
  IDASetId(T.mem, T.id);
  /* Algebraic unknowns (node voltages) jump at every switching event and
   * follow the differential states exactly; leaving them out of the error
   * test keeps IDA from shrinking the step for a jump it cannot integrate. */
  IDASetSuppressAlg(T.mem, SUNTRUE);
  IDASetMaxStep(T.mem, T.hmax);
  /* one-step mode: a call is one step; this only bounds a stuck step */
  IDASetMaxNumSteps(T.mem, 200000L);
  /* After an event the restart step is half the last one, but a current
   * that was zero until then has a nanoampere tolerance: the step may have
   * to fall 1e7-fold, which IDA's default 10 error-test failures (4x each)
   * cannot reach (a bridge with 10 nH source inductors failed at 1.5 ms). */
  IDASetMaxErrTestFails(T.mem, 20);
  /* IDA's default maximum order (5).  Order 2 (A-stable) was tried: 5.5%
   * fewer instructions on the rail deck, but 5x the error on a smooth
   * underdamped RLC, and 25% more steps on the snubbered rail3 deck. */
  if (s->maxord > 0) IDASetMaxOrd(T.mem, s->maxord);
  T.A = SUNSparseMatrix(n, n, k->nnz, CSC_MAT, T.ctx);
  if (T.A) {
    memcpy(SM_INDEXPTRS_S(T.A), k->colptr, ((size_t)k->n + 1) * sizeof(long));
    memcpy(SM_INDEXVALS_S(T.A), k->rowind, (size_t)k->nnz * sizeof(long));
    T.A->ops->zero = mat_zero_keep;
  }
  T.LS = sol_klu_linsol(T.ctx, &T.lu_ida);
  if (T.nangle && k->nonlinear) {
    T.lu_ida.refresh = refresh_fn;
    T.lu_ida.refresh_ud = &T;
  }
  T.NLS = SUNNonlinSol_Newton(T.y, T.ctx);
  if (!T.A || !T.LS || !T.NLS || IDASetLinearSolver(T.mem, T.LS, T.A) != IDA_SUCCESS ||
      IDASetJacFn(T.mem, jac_fn) != IDA_SUCCESS ||
      IDASetNonlinearSolver(T.mem, T.NLS) != IDA_SUCCESS) {
    diag_error(k->d, NULL, "IDA linear solver setup failed");
    goto out;
  }
  T.jac_dirty = 1;
  /* conv_test wraps IDA's test, which IDA has just installed */
  T.ctest0 = ((SUNNonlinearSolverContent_Newton)T.NLS->content)->CTest;
  T.ctest0_data = ((SUNNonlinearSolverContent_Newton)T.NLS->content)->ctest_data;
  T.rate_extra = 1.0; /* nothing measured yet: no first iteration accepted */
  if (T.ctest0) SUNNonlinSolSetConvTestFn(T.NLS, conv_test, &T);
  /* only where something turns with a frame (a rotor-frame machine): on a
   * switching drive, where the steps are short, the prediction changed
   * nothing and cost ~4 % (the controller's law once more per step) */
  T.pred = malloc((size_t)n * sizeof(double));
  if (T.pred) {
    memcpy(T.pred, NV_DATA_S(T.y), (size_t)n * sizeof(double));
    T.npredict = ckt_predict(k, 0.0, T.pred);
  }
  if (T.ctest0 && T.pred && T.npredict > 0) {
    T.nls_solve0 = T.NLS->ops->solve;
    T.NLS->ops->solve = nls_solve;
  }

  const double tstop = s->tstop, tstep = s->tstep;
  const double teps = 1e-9 * tstep;
  long kout = 1;
  if (s->tstart <= 0 && point(ctx, 0.0, y, yp)) goto interrupted;
  st->points++;
  /* Breakpoints closer together than minbreak are merged (as ngspice does):
   * a PULSE with a 1 ps plateau would otherwise force a 1 ps step, where
   * the iteration matrix of a circuit with nearly floating parts (all
   * diodes off) is too ill-conditioned for Newton's convergence test. */
  T.minbreak = 5e-5 * fmin(T.hmax, tstep);
  ckt_mark_quiet_breaks(k);
  double tb = next_break(&T, 0.0);
  IDASetStopTime(T.mem, fmin(tb, tstop));
  /* IDA's own first step after a (re)start can be many orders below the
   * time scales of the circuit, for the same conditioning reason. */
  /* not from tstep: the output grid must not decide whether a run starts
   * (a rectifier deck with tstep = 2 ms failed at t = 0) */
  IDASetInitStep(T.mem, 1e-3 * fmin(T.hmax, 1e-5 * tstop));

  /* One IDA step per call: the output grid is interpolated inside the step
   * just taken (IDAGetDky), instead of stopping IDA at every output time
   * (which costs a root-function check and an interpolation per call). */
  yout = N_VClone(T.y);
  ypout = N_VClone(T.y);
  T.work = malloc((size_t)n * sizeof *T.work);
  if (!yout || !ypout || !T.work) {
    diag_error(k->d, NULL, "out of memory");
    goto out;
  }
  if (sol_roots_init(&R, k, T.y, output_state_from, &T)) {
    diag_error(k->d, NULL, "out of memory");
    goto out;
  }
  sol_roots_start(&R, 0.0, y, yp);
  for (;;) {
    double tret = 0;
    T.solves_at_step = T.lu_ida.nsolve;
    T.netf_at_step = 0;
    IDAGetNumErrTestFails(T.mem, &T.netf_at_step);
    int flag = IDASolve(T.mem, tstop, &tret, T.y, T.yp, IDA_ONE_STEP);
    T.step_no++;
    if (flag < 0) {
      report_failure(&T, flag, tret);
      goto out;
    }
    if (T.steplim) note_step_limit(&T);
    double troot = sol_roots_step(&R, tret, y, yp);
    int event = !isnan(troot);
    double tend = event ? troot : tret;
    /* grid points in the step, up to tend (past a root the solution is
     * discarded by the restart) */
    for (; fmin((double)kout * tstep, tstop) <= tend + teps; kout++) {
      /* the last point is tstop itself, also when tstep does not divide it */
      double to = fmin((double)kout * tstep, tstop);
      /* also at tret itself: the corrector holds the algebraic unknowns
       * only to Newton's tolerance */
      output_state(&T, to, yout, ypout);
      if (to >= s->tstart - teps) {
        if (point(ctx, to, NV_DATA_S(yout), NV_DATA_S(ypout))) goto interrupted;
        st->points++;
      }
      if (to >= tstop - teps) break;
    }
    /* an event within teps of tstop ends the run there: a restart at tstop
     * would fail ("tout too close to t0") with the file complete */
    if (tend >= tstop - teps) break;
    /* --output steps: every accepted step (the grid loop wrote tstop) */
    if (!event && s->output == SOL_OUTPUT_STEPS && tret >= s->tstart - teps &&
        fabs(tret - fmin((double)(kout - 1) * tstep, tstop)) > teps) {
      if (point(ctx, tret, y, yp)) goto interrupted;
      st->points++;
    }
    if (event) {
      if (T.debug) trace_roots(&T, &R, troot);
      /* the solution at the event: the root search's evaluation there
       * when it made one (the usual case: the search ends on the side
       * past the crossing) -- the state its root functions were judged on
       * -- else (troot is the step's end) re-solved from IDA's */
      if (troot == R.t_solved) {
        memcpy(y, R.yhi, (size_t)n * sizeof *y);
        memcpy(yp, R.yphi, (size_t)n * sizeof *yp);
      } else
        output_state_from(&T, troot, T.y, T.yp, NULL, NULL); /* exact: a restart state */
      /* --output events|steps: the state just before the event ... */
      if (s->output != SOL_OUTPUT_GRID && troot >= s->tstart - teps) {
        if (point(ctx, troot, y, yp)) goto interrupted;
        st->points++;
      }
      int ch = settle_at(&T, troot);
      /* a root on a source corner: that corner is passed with the restart
       * (after settle: a modulator's next switching instant follows from
       * the state settle just gave it) */
      if (troot >= tb - T.minbreak) tb = next_break(&T, troot);
      if (ch < 0) goto out;
      if (ch == 0) st->spurious_roots++;
      else st->events++;
      if (ch && sol_chatter_check(&T.ev, troot)) goto out;
      if (ch && T.check && sol_check_consistent(k, troot, y, yp)) goto out;
      /* ... and just after it */
      if (s->output != SOL_OUTPUT_GRID && troot >= s->tstart - teps) {
        if (point(ctx, troot, y, yp)) goto interrupted;
        st->points++;
      }
      if (restart(&T, troot, fmin(tb, tstop))) goto out;
      sol_roots_start(&R, troot, y, yp);
    } else if (flag == IDA_TSTOP_RETURN) {
      st->breakpoints++;
      int loud = tret >= T.tloud - T.minbreak;
      /* Elements that switch at scheduled instants (a regular-sampled
       * modulator: its breakpoints are its switching times) and sample at
       * them (a carrier vertex) do it here.  Every root function is >= 0
       * at a step end without an event, so nothing else changes. */
      int ch = settle_at(&T, tret);
      if (ch < 0) goto out;
      tb = next_break(&T, tret);
      if (!loud && !ch) {
        st->quiet_breakpoints++;
        IDASetStopTime(T.mem, fmin(tb, tstop));
      } else {
        if (ch) {
          st->events++;
          if (sol_chatter_check(&T.ev, tret)) goto out;
        }
        /* restart from exactly consistent algebraic unknowns, not the
         * corrector's (a PWL step moves them at the corner); settle has
         * re-solved them if it changed a state */
        if (!ch && sol_ic(k, &T.lu_ic, tret, y, yp)) goto out;
        if (ch && T.check && sol_check_consistent(k, tret, y, yp)) goto out;
        if (restart(&T, tret, fmin(tb, tstop))) goto out;
        sol_roots_start(&R, tret, y, yp);
      }
    }
    if (stop && stop(ctx)) goto interrupted;
    sol_progress(s->quiet, s->tstop, st->events, tend, wall0, &lastprog);
  }
  rc = 0;
  goto out;
interrupted:
  rc = 1;
out:
  if (yout) N_VDestroy(yout);
  if (ypout) N_VDestroy(ypout);
  if (T.mem) bank_stats(&T);
  if (T.steplim && T.mem) {
    print_step_limits(&T);
    fprintf(stderr, "whole run: %ld circuit Jacobians, %ld IDA setups, %ld Newton iterations (%ld convergence failures), %ld residuals, %ld root-search evaluations, %ld events merged with a simultaneous one, %ld first Newton iterations accepted on the known rate (now %.3g beyond the cj bound)\n",
            k->njac, st->lsetups, st->nliters, st->nlfails, st->resevals, R.nevals, R.nmerged, T.ctest_n - T.ctest_n / 8, T.rate_extra);
  }
  free(T.steplim);
  sol_roots_free(&R);
  st->factor = T.lu_ida.nfactor + T.lu_ic.nfactor;
  st->refactor = T.lu_ida.nrefactor + T.lu_ic.nrefactor;
  st->refactor_fallback = T.lu_ida.nfallback + T.lu_ic.nfallback;
  st->jacevals = k->njac;
  st->wall = sol_wall_now() - wall0;
  if (!s->quiet && st->wall >= 1.0) fprintf(stderr, "\n");
  free_tran(&T);
  return rc;
}
