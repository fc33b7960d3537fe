/* outputs.h — which vectors a run writes, and their values at a point:
 * node voltages v(n), branch currents i(x), and element signals @x[s]. */
#ifndef IPSIM_OUTPUTS_H
#define IPSIM_OUTPUTS_H

#include "../output/out.h"
#include "analysis.h"

typedef struct an_column {
  int unknown; /* > 0: this unknown's value */
  int el;      /* else: element index in the circuit ... */
  int sig;     /* ... and its signal index */
  int diff;    /* v(a,b): unknown a (0 = ground) minus unknown `minus` */
  int minus;
} an_column;

typedef struct an_outputs {
  int nvars;          /* including time */
  out_var *vars;      /* nvars, vars[0] = time */
  an_column *col;     /* nvars - 1 */
  int *sigoff;        /* per element: offset of its signals in sigbuf, or -1 */
  unsigned char *used; /* per element: some signal of it is written */
  double *sigbuf;
} an_outputs;

/* The .save list in its order, or (no .save, or .save all) every node
 * voltage, every branch current and every element signal. */
int an_outputs_build(an_outputs *o, ckt *k, const an_settings *s, diag *d);
/* row[0] = t, row[1..] the columns. */
void an_outputs_eval(an_outputs *o, ckt *k, double t, const double *y, const double *yp,
                     double *row);
void an_outputs_free(an_outputs *o);

#endif
