/* sampling.h — the set of deterministic runs that propagates a deck's
 * uncertain parameters (sampling_cards.h): Monte Carlo, Latin hypercube or
 * probabilistic collocation (PCM). */
#ifndef IPSIM_SAMPLING_H
#define IPSIM_SAMPLING_H

#include "../analysis/sampling_cards.h"

/* The runs: n samples, each with standard variables xi (uniform on [-1,1]
 * or standard normal, by parameter), parameter values and a weight; and for
 * PCM the chaos basis (multi-indices, graded order, the constant first). */
typedef struct st_plan {
  int d, n;
  double *xi;   /* [n*d] */
  double *val;  /* [n*d] parameter values */
  double *w;    /* [n] quadrature weights (PCM) or 1/n */
  int *fam;     /* [d] QD_LEGENDRE or QD_HERMITE */
  int nbasis;
  int *alpha;   /* [nbasis*d] */
} st_plan;

int st_plan_build(const st_spec *s, st_plan *p, diag *d);
void st_plan_free(st_plan *p);

/* The parameter's centre: uniform midpoint, normal/lognormal mean. */
double st_nominal(const st_param *p);

/* Standard normal quantile (for LHS and MC), |error| ~ 1e-15. */
double st_norm_quantile(double u);

#endif
