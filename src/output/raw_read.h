/* raw_read.h — read a SPICE3 rawfile (binary or ASCII, real data) as written
 * by ipsim (out_raw.c) or by ngspice (`ngspice -b deck.cir -r out.raw`, or
 * `write`).  Used by rawstat and by the ngspice cross-check tests.
 *
 * A file may hold several plots (ngspice writes "Operating Point" before
 * "Transient Analysis" when a deck has .op and .tran); the first plot whose
 * Plotname starts with "Transient" is returned, else the first real plot with
 * a warning.  A file cut short (a run still going, or killed) yields the
 * points actually present, with a warning.
 */
#ifndef IPSIM_RAW_READ_H
#define IPSIM_RAW_READ_H

#include "../util/diag.h"

typedef struct raw_file {
  char *title;
  char *plotname;
  int nvars;
  long npoints; /* points present (may be fewer than the header said) */
  char **names; /* [nvars], as written in the file: "time", "v(out)", "i(v1)" */
  char **types; /* [nvars]: "time", "voltage", "current", ... */
  double *data; /* [npoints * nvars], row-major: data[p * nvars + v]; v = 0 is time */
} raw_file;

/* Read path.  Returns NULL (message in d) on error. */
raw_file *raw_read(const char *path, diag *d);

/* Index of vector name, or -1.  Case-insensitive, and a node or branch may
 * be named either way: "v(out)" finds "out" and "v(out)"; "i(v1)" finds
 * "v1#branch" and "i(v1)"; "i(x1.l5)" finds ngspice 39's subcircuit form
 * "i(l.x1.l5)" (and "l.x1.l5#branch"); a plain "out" finds "v(out)". */
int raw_find(const raw_file *f, const char *name);

/* Value of vector v at point p. */
static inline double raw_at(const raw_file *f, long p, int v) {
  return f->data[p * f->nvars + v];
}

/* Column v at time t, interpolated linearly between the points around t
 * (held constant outside the data). */
double raw_value_at(const raw_file *f, int v, double t);

typedef struct raw_stats {
  double avg, rms, min, max;
} raw_stats;
/* Statistics of column v over [t0, t1], t0 < t1 inside the data: the
 * trapezoidal rule on v and on v² over the file's own time points, with the
 * window ends interpolated, so a non-uniform grid needs no resampling.
 * avg = ∫v dt/(t1-t0), rms = sqrt(∫v² dt/(t1-t0)); min and max over the
 * samples inside the window and the two interpolated ends. */
raw_stats raw_window_stats(const raw_file *f, int v, double t0, double t1);

void raw_free(raw_file *f);

#endif
