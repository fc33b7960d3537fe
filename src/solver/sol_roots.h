/* sol_roots.h — event location on IDA's steps (see sol_roots.c). */
#ifndef IPSIM_SOL_ROOTS_H
#define IPSIM_SOL_ROOTS_H

#include <sundials/sundials_nvector.h>

#include "../circuit/ckt.h"

/* The solution at t inside the last step, with consistent algebraic
 * unknowns (the transient driver's output_state).  guess_y, guess_yp (or
 * NULL): a starting point for the unknowns that the consistent re-solve
 * determines (algebraic y, differential y'), better than IDA's interpolant
 * of them. */
typedef void (*sol_interp_fn)(void *ctx, double t, N_Vector y, N_Vector yp, const double *guess_y,
                              const double *guess_yp);

typedef struct sol_roots {
  ckt *k;
  int n;                /* number of root functions */
  double tlo;           /* start of the step being checked */
  double *glo, *ghi, *gmid;
  double *gend;         /* the root functions at the end of the step */
  unsigned char *fired; /* roots that crossed at the located event */
  N_Vector yi, ypi;     /* interpolation scratch */
  /* consistent solutions at the ends of the bracket (sol_roots_step), and
   * the starting point blended from them */
  double *ylo, *yplo, *yhi, *yphi, *gy, *gyp;
  double tylo, tyhi;
  double t_solved;      /* tyhi when yhi is a re-solved evaluation (not IDA's
                           step end): the event's state, else NAN */
  sol_interp_fn interp;
  void *interp_ctx;
  long nevals;          /* interpolated evaluations spent locating */
  long nmerged;         /* events that took a simultaneous crossing along */
} sol_roots;

int sol_roots_init(sol_roots *r, ckt *k, N_Vector like, sol_interp_fn interp, void *ctx);
void sol_roots_free(sol_roots *r);
/* The root functions at the (re)start point t, where the state is consistent. */
void sol_roots_start(sol_roots *r, double t, const double *y, const double *yp);
/* After IDA's step to thi (y, yp its solution there): NAN if no root
 * function fell through zero in (tlo, thi]; otherwise the time just past the
 * earliest crossing, to max(100 eps (|t| + |h|), 1e-7 h) -- or two of
 * those past it, when that takes a simultaneous crossing along. */
double sol_roots_step(sol_roots *r, double thi, const double *y, const double *yp);

#endif
