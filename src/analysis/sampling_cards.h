/* sampling_cards.h — the uncertain parameters of a deck (.SAMPLING, Xyce syntax)
 * and the set of deterministic runs that propagates them (.options SAMPLES):
 * Monte Carlo, Latin hypercube or probabilistic collocation (PCM). */
#ifndef IPSIM_SAMPLING_CARDS_H
#define IPSIM_SAMPLING_CARDS_H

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

#endif
