/* sol.h — the solver layer: KLU factorizations, the SUNLinearSolver that IDA
 * uses, Newton solves for the DC operating point and for consistent
 * initialization after events, and the transient driver. */
#ifndef IPSIM_SOL_H
#define IPSIM_SOL_H

#include <klu.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

#include "../circuit/ckt.h"

/* One KLU factorization of a matrix with the circuit's CSC pattern. */
typedef struct sol_lu {
  klu_l_symbolic *sym;
  klu_l_numeric *num;
  klu_l_common common;
  long n;
  long *colptr, *rowind; /* the circuit's pattern (not owned) */
  double *values;        /* size nnz, the matrix being factored */
  double *rowmax;        /* size n, scratch of scaled_rcond (sol_klu.c) */
  int need_factor;       /* next factorization must re-pivot (after an event) */
  double rcond_fresh;    /* rcond estimate right after the last klu_factor */
  long nfactor, nrefactor, nfallback;
  long nsolve;  /* solves (as IDA's linear solver: Newton iterations) */
  /* As IDA's linear solver: called before each solve; when it returns 1 it
   * has written a fresher matrix (same cj) into values, which is factored
   * before solving (sol_tran.c refresh_fn: frame angles that moved). */
  int (*refresh)(void *ud);
  void *refresh_ud;
  long nrefresh;
  diag *d;
} sol_lu;

int sol_lu_init(sol_lu *lu, ckt *k);
/* Factor lu->values: klu_factor when need_factor (fresh pivots), else
 * klu_refactor with an rcond check falling back to klu_factor. */
int sol_lu_factor(sol_lu *lu);
int sol_lu_solve(sol_lu *lu, double *b);
void sol_lu_free(sol_lu *lu);
/* The pivot column KLU found singular, as an unknown index (1-based), or 0. */
int sol_lu_singular_unknown(const sol_lu *lu);

/* IDA's linear solver around an sol_lu (values taken from the SUNMatrix). */
SUNLinearSolver sol_klu_linsol(SUNContext ctx, sol_lu *lu);

/* DC operating point at time t: F(t, y, 0) = 0, switching states settled.
 * y has size n (no ground).  hold/hold_set (may be NULL): unknowns held at
 * hold[i] during the solve (.ic without uic, as SPICE does). */
int sol_dc(ckt *k, sol_lu *lu, double t, double *y, const double *hold,
           const unsigned char *hold_set);
/* Load and factor the consistent-initialization matrix at (t, y, yp). */
int sol_ic_matrix(ckt *k, sol_lu *lu, double t, const double *y, const double *yp);
/* Consistent initialization at t: hold differential y, solve algebraic y and
 * differential y'.  Algebraic y' are set to 0. */
int sol_ic(ckt *k, sol_lu *lu, double t, double *y, double *yp);

#endif
