/* vecs.h — the vectors of the last run kept in memory for a .control block
 * (ngspice's "plot"): time and every written column, plus what `let`
 * defines; and ngspice's vector expressions over them. */
#ifndef IPSIM_VECS_H
#define IPSIM_VECS_H

#include "../util/diag.h"

typedef struct an_vec {
  char *name; /* lower-case: "time", "v(out)", "i(v1)", a let name */
  double *v;
  long n;     /* the run's point count, or 1 for a scalar */
} an_vec;

typedef struct an_plot {
  int nvec;
  an_vec *vec; /* vec[0] is time once a run stored into the plot */
  long npts, cap;
} an_plot;

/* Start a run's vectors (names[0] = "time"); the let vectors are dropped. */
int an_plot_begin(an_plot *p, int nvars, const char *const *names);
int an_plot_add_point(an_plot *p, const double *row);
const an_vec *an_plot_find(const an_plot *p, const char *name);
/* Define (or replace) a vector; takes ownership of v. */
int an_plot_set(an_plot *p, const char *name, double *v, long n);
void an_plot_free(an_plot *p);

/* Evaluate an ngspice vector expression: + - * / ^, unary -, parentheses,
 * numbers with suffixes, vectors (v(a), v(a,b), i(x), a let name, a bare
 * node name, time), x[i] indexing, and the functions abs sqrt exp ln log
 * log10 sin cos tan atan mean avg rms vecmax vecmin maximum minimum length
 * deriv integ floor ceil.  scalar(name) lookups (meas results) go through
 * look when the plot has no such vector.  Result malloc'd in *out (*n
 * points).  0 ok; -1 error in d at loc. */
typedef int (*an_scalar_fn)(void *ctx, const char *name, double *v);
int an_vec_eval(const an_plot *p, const char *text, an_scalar_fn look, void *ctx,
                const nl_loc *loc, diag *d, double **out, long *n);

#endif
