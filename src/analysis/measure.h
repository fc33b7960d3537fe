/* measure.h — .meas tran and .four: measurements computed from a stream of
 * solution points (t, values) of any spacing, as the solver hands them to the
 * output callback (every output point, or every accepted step).  Integrals
 * are trapezoidal, crossings and window edges linearly interpolated between
 * consecutive points, so a finer stream only makes them more exact.
 *
 * A set holds the measurements of one run and the union of the vectors they
 * read ("v(out)", "v(a,b)", "i(v1)", or a vector of a .control `let`); the
 * driver evaluates those vectors at each point, in set->var order, and calls
 * an_meas_point().  The same set serves .meas cards (fed during the run) and
 * .control `meas` lines (fed from the stored vectors afterwards). */
#ifndef IPSIM_MEASURE_H
#define IPSIM_MEASURE_H

#include <stdio.h>

#include "../util/diag.h"

typedef struct an_meas an_meas;

typedef struct an_meas_set {
  int n;
  an_meas **m;
  int nvar;
  char **var; /* vector names, lower-case, without blanks: "v(a,b)" */
  nl_loc *var_loc; /* the measurement that first reads each */
  nl_loc cur_loc;
  int oom;
  double t_first, t_last;
  long npoints;
  double *prev; /* the previous point's values */
} an_meas_set;

/* Parse one measurement: the words after ".meas" / "meas" (tokens joined by
 * blanks; "tran" first, or the name).  Adds it to the set; 0 ok, 1 skipped
 * with a warning (another analysis, par('...')), -1 error (message at loc). */
int an_meas_add(an_meas_set *s, const char *text, const nl_loc *loc, diag *d);
/* One solution point; vals[i] is vector s->var[i] at t (t increasing). */
void an_meas_point(an_meas_set *s, double t, const double *vals);
/* Print every result as ngspice prints it ("name = value ..."), failures as
 * warnings in d; 0 if all succeeded. */
int an_meas_print(an_meas_set *s, FILE *out, diag *d);
/* A result by name (case-insensitive), for `let`, `print` and `param=`:
 * 0 and *v when it exists and succeeded. */
int an_meas_value(const an_meas_set *s, const char *name, double *v);
/* The i-th measurement's name, and its result (0 when it succeeded). */
const char *an_meas_name(const an_meas_set *s, int i);
int an_meas_value_at(const an_meas_set *s, int i, double *v);
/* Forget the points seen (a new run), keep the definitions. */
void an_meas_reset(an_meas_set *s);
void an_meas_free(an_meas_set *s);

/* .four freq v(x) ...: the last period before tstop, on ngspice's grid
 * (200 points, linear interpolation, 10 harmonics), and its table. */
typedef struct an_four {
  double f;
  int nvar;
  char **var;
  double tstop;
  /* the points from tstop - 1/f on (and the one before) */
  long n, cap;
  double *t;
  double *x; /* n x nvar, row-major */
  nl_loc loc;
} an_four;

int an_four_parse(an_four *f, const char *text, double tstop, const nl_loc *loc, diag *d);
void an_four_point(an_four *f, double t, const double *vals);
/* The table for every vector; thd[i] (when not NULL, size nvar) gets THD in %. */
int an_four_print(an_four *f, FILE *out, double *thd, diag *d);
void an_four_free(an_four *f);
/* The harmonics of one period sampled on a uniform grid (ngspice's CKTfour):
 * mag[0] the dc value, mag[i], phase[i] (degrees, sine reference) for i < nh;
 * returns THD in percent. */
double an_fourier(const double *x, int n, int nh, double *mag, double *phase);

/* Split a line into words: blanks separate, '=' is a word of its own,
 * blanks inside parentheses are dropped ("v( a , b )" -> "v(a,b)"),
 * 'quoted' text is one word.  Returns the count; *words is malloc'd, each
 * word too (an_words_free). */
int an_words(const char *text, char ***words);
void an_words_free(char **w, int n);

#endif
