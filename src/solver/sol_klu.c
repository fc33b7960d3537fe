/* sol_klu.c — KLU factorizations and ipsim's SUNLinearSolver for IDA.
 *
 * Why not SUNDIALS' own SUNLinSol_KLU: after the first factorization it only
 * calls klu_refactor (old pivots) and re-pivots only when the condition
 * estimate collapses, while a switching event can make the old pivot
 * sequence poor without making it singular.  Here every refactorization is
 * checked against the rcond of the last fresh factorization and re-pivots
 * (klu_factor) when it drops; that holds across events too (a PWM drive's
 * topologies differ by a few entries: 25 re-pivots in 1,863 events of a
 * 15-cell drive).  need_factor forces a fresh one (a new matrix: the DC
 * operating point's). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "sol.h"

/* klu_rcond is min|u_kk| / max|u_kk|: for power circuits, whose conductances
 * span 1e-12 (off) to 1e3 (on) siemens, it is tiny even for a perfect
 * factorization.  So the test is relative: re-pivot when the refactored
 * estimate falls far below the one of the last fresh factorization. */
#define RCOND_DROP 1e-3

/* KLU's defaults: AMD ordering with BTF.  Measured on the averaged ship's
 * 534-unknown matrix: L+U 9,800 entries (COLAMD 15,200; without BTF 10,300). */
int sol_lu_init(sol_lu *lu, ckt *k) {
  memset(lu, 0, sizeof *lu);
  lu->d = k->d;
  lu->n = k->n;
  lu->colptr = k->colptr;
  lu->rowind = k->rowind;
  lu->values = calloc((size_t)k->nnz + 1, sizeof(double));
  lu->rowmax = calloc((size_t)k->n + 1, sizeof(double));
  if (!lu->values || !lu->rowmax) return diag_error(k->d, NULL, "out of memory");
  klu_l_defaults(&lu->common);
  lu->sym = klu_l_analyze(lu->n, lu->colptr, lu->rowind, &lu->common);
  if (!lu->sym) return diag_error(k->d, NULL, "KLU analysis failed (status %ld)", (long)lu->common.status);
  lu->need_factor = 1;
  return 0;
}

/* Row scaling (KLU's default, scale = 2: each row by its largest entry)
 * matters for the pivot choice of klu_factor, whose threshold compares the
 * entries of a column: a power circuit's rows span 1e-12 to 1e6 siemens.
 * Once the pivots are chosen it changes nothing but roundoff (elimination
 * in a fixed order commutes with scaling the rows), so the
 * refactorizations, tens of thousands per switching run, skip it
 * (scale = -1: no scale factors, no check of a pattern that never
 * changes): klu_scale was a quarter of each refactorization.  (A fresh
 * factorization stays scaled until the next refactorization: the DC
 * operating point's solves are those of before.)  The rcond test of a
 * refactorization keeps its meaning: scaled_rcond is KLU's rcond of the
 * row-scaled factorization, computed from the unscaled one. */
#define SCALE_FACTOR 2
#define SCALE_REFACTOR (-1)

/* With R the row maxima, R^-1 A = L U and A = L' U' in the same pivot order
 * give U' = R^-1 U row by row: the scaled pivot k is Udiag[k] / R[Pnum[k]].
 * KLU's rcond is the smallest pivot magnitude over the largest (0 if one
 * is 0); its scale = 2 takes an empty row's factor as 1. */
static double scaled_rcond(sol_lu *lu) {
  double *rm = lu->rowmax;
  memset(rm, 0, (size_t)lu->n * sizeof *rm);
  long nnz = lu->colptr[lu->n];
  for (long p = 0; p < nnz; p++) {
    double a = fabs(lu->values[p]);
    long i = lu->rowind[p];
    if (a > rm[i]) rm[i] = a;
  }
  const double *ud = lu->num->Udiag;
  const long *pn = lu->num->Pnum;
  double umin = INFINITY, umax = 0;
  for (long k = 0; k < lu->n; k++) {
    double r = rm[pn[k]], u = fabs(ud[k]) / (r > 0 ? r : 1.0);
    if (!(u > 0)) return 0.0; /* zero or NaN */
    if (u < umin) umin = u;
    if (u > umax) umax = u;
  }
  return umax > 0 ? umin / umax : 0.0;
}

static int fresh_factor(sol_lu *lu) {
  if (lu->num) klu_l_free_numeric(&lu->num, &lu->common);
  lu->common.scale = SCALE_FACTOR;
  lu->num = klu_l_factor(lu->colptr, lu->rowind, lu->values, lu->sym, &lu->common);
  lu->nfactor++;
  if (!lu->num) return 1; /* singular: recoverable for IDA (smaller step) */
  lu->need_factor = 0;
  lu->rcond_fresh = klu_l_rcond(lu->sym, lu->num, &lu->common) ? lu->common.rcond : 0.0;
  return 0;
}

int sol_lu_factor(sol_lu *lu) {
  if (lu->need_factor || !lu->num) return fresh_factor(lu);
  lu->common.scale = SCALE_REFACTOR;
  int ok = klu_l_refactor(lu->colptr, lu->rowind, lu->values, lu->sym, lu->num, &lu->common);
  lu->nrefactor++;
  if (ok && scaled_rcond(lu) >= RCOND_DROP * lu->rcond_fresh) return 0;
  lu->nfallback++;
  return fresh_factor(lu);
}

int sol_lu_solve(sol_lu *lu, double *b) {
  if (!lu->num) return -1;
  return klu_l_solve(lu->sym, lu->num, lu->n, 1, b, &lu->common) ? 0 : -1;
}

int sol_lu_singular_unknown(const sol_lu *lu) {
  if (lu->common.status != KLU_SINGULAR) return 0;
  return (int)lu->common.singular_col + 1;
}

void sol_lu_free(sol_lu *lu) {
  if (lu->num) klu_l_free_numeric(&lu->num, &lu->common);
  if (lu->sym) klu_l_free_symbolic(&lu->sym, &lu->common);
  free(lu->values);
  free(lu->rowmax);
  lu->values = NULL;
  lu->rowmax = NULL;
}

/* --- SUNLinearSolver --------------------------------------------------- */

static SUNLinearSolver_Type ls_type(SUNLinearSolver S) {
  (void)S;
  return SUNLINEARSOLVER_DIRECT;
}
static SUNLinearSolver_ID ls_id(SUNLinearSolver S) {
  (void)S;
  return SUNLINEARSOLVER_CUSTOM;
}
static int ls_initialize(SUNLinearSolver S) {
  (void)S;
  return 0;
}

static int ls_setup(SUNLinearSolver S, SUNMatrix A) {
  sol_lu *lu = S->content;
  /* A's values are in the circuit's CSC order (see the Jacobian function) */
  memcpy(lu->values, SM_DATA_S(A), (size_t)SM_NNZ_S(A) * sizeof(double));
  return sol_lu_factor(lu) ? SUNLS_LUFACT_FAIL : 0;
}

static int ls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol) {
  (void)A;
  (void)tol;
  sol_lu *lu = S->content;
  lu->nsolve++;
  if (lu->refresh && lu->refresh(lu->refresh_ud)) {
    lu->nrefresh++;
    if (sol_lu_factor(lu)) return SUNLS_LUFACT_FAIL;
  }
  N_VScale(1.0, b, x);
  int rc = sol_lu_solve(lu, N_VGetArrayPointer(x)) ? SUNLS_PACKAGE_FAIL_REC : 0;
  return rc;
}

static sunindextype ls_lastflag(SUNLinearSolver S) {
  sol_lu *lu = S->content;
  return lu->common.status;
}

static int ls_free(SUNLinearSolver S) {
  /* the sol_lu is owned by the transient driver */
  S->content = NULL;
  SUNLinSolFreeEmpty(S);
  return 0;
}

SUNLinearSolver sol_klu_linsol(SUNContext ctx, sol_lu *lu) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return NULL;
  S->ops->gettype = ls_type;
  S->ops->getid = ls_id;
  S->ops->initialize = ls_initialize;
  S->ops->setup = ls_setup;
  S->ops->solve = ls_solve;
  S->ops->lastflag = ls_lastflag;
  S->ops->free = ls_free;
  S->content = lu;
  return S;
}
