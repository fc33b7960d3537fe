/* sampling.h — the uncertain parameters of a deck (.SAMPLING, Xyce syntax)
 * and the set of deterministic runs that propagates them (.options SAMPLES):
 * Monte Carlo, Latin hypercube or probabilistic collocation (PCM). */
#ifndef IPSIM_SAMPLING_H
#define IPSIM_SAMPLING_H

#include "../netlist/nl.h"

enum { ST_UNIFORM, ST_NORMAL, ST_LOGNORMAL };
enum { ST_MC, ST_LHS, ST_PCM };

typedef struct st_param {
  char *name;  /* "rl" (a .param) or "r1:r" (element or model parameter) */
  nl_loc loc;
  int type;    /* ST_UNIFORM, ... */
  double lo, hi;   /* uniform */
  double mean, sd; /* normal; lognormal: of the parameter itself */
} st_param;

typedef struct st_spec {
  int have;      /* a .SAMPLING card was read */
  nl_loc loc;
  int nparam;
  st_param *p;
  int method;    /* ST_MC (default), ST_LHS, ST_PCM */
  int nsamples;  /* MC/LHS; 0 = not given */
  int order;     /* PCM: chaos order p (tensor: p+1 points per parameter); default 4 */
  int have_order;
  int sparse;    /* PCM: Smolyak grid instead of the tensor product */
  unsigned long long seed;
  nl_loc opt_loc;
} st_spec;

/* .SAMPLING param=a,b type=uniform,normal lower_bounds=.. upper_bounds=..
 * means=.. std_deviations=.. ; and .options SAMPLES k=v ... (tokens after
 * the word "samples", from index `from`).  Errors at the token. */
int st_read_sampling(const nl_directive *dv, st_spec *s, diag *d);
int st_read_options(const nl_directive *dv, int from, st_spec *s, diag *d);
/* Consistency once the whole deck is read (bounds, numsamples). */
int st_check(st_spec *s, diag *d);
void st_spec_free(st_spec *s);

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
