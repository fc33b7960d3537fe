/* bexpr.h — the compiled expression of a B source (bsource.c).
 *
 * An expression of the solution: v(n), v(a,b), i(vsrc), time, numbers, the
 * .param functions (sqrt exp log ... min max pow), ngspice's u() uramp()
 * sgn() limit() pwl(x, x1,y1, ...), comparisons, && || !, ?:.  Compiled once
 * into a node array; evaluated with its exact derivative with respect to the
 * unknowns it reads (forward mode).
 *
 * Its discontinuities -- comparisons, u(), sgn(), abs(), uramp(), min/max,
 * limit(), the corners of pwl() -- are switching states: each is evaluated
 * from a stored branch choice (so F is smooth between events and a
 * comparator's output is constant), and has root functions of its argument,
 * positive while that choice is consistent (el.h).  bx_settle re-picks the
 * choices from the solution.  So a B comparator changes its output at the
 * exact crossing, located by the solver like a switch's.  What is left is
 * smooth (nonlinear when it multiplies, divides or applies a function to
 * unknowns: bx_nonlinear).  floor/ceil/int are steps without events (their
 * derivative is taken as 0); == and != compare values directly. */
#ifndef IPSIM_BEXPR_H
#define IPSIM_BEXPR_H

#include "el.h"

typedef struct bx bx;

/* Compile text.  Node names inside v() are resolved with ckt_node; names
 * inside i() are kept for bx_resolve.  On error returns NULL, writes a
 * message (without location) into err and the offset in text into *errpos. */
bx *bx_compile(const char *text, ckt *k, char *err, size_t nerr, int *errpos);
void bx_free(bx *x);
/* Resolve the i() references to branch unknowns (el_resolve_branch). */
int bx_resolve(bx *x, ckt *k, const el_inst *owner);
/* The unknowns it reads (node voltages and branch currents): count and
 * indices into y (1-based, 0 = ground). */
int bx_nrefs(const bx *x);
int bx_ref(const bx *x, int r);
/* 'v' for a node voltage, 'i' for a branch current. */
char bx_ref_kind(const bx *x, int r);
/* 1 if its value is not affine in the unknowns between events. */
int bx_nonlinear(const bx *x);
/* Root functions (see the top). */
int bx_nroots(const bx *x);
/* Value at (t, y); grad (size bx_nrefs, may be NULL) gets d value / d y[ref]. */
double bx_eval(bx *x, double t, const double *y, double *grad);
/* Root functions at (t, y) into g (size bx_nroots). */
void bx_roots(bx *x, double t, const double *y, double *g);
/* Re-pick every inconsistent branch choice; returns 1 if any changed. */
int bx_settle(bx *x, double t, const double *y);

#endif
