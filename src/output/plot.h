/* plot.h — PNG plots of rawfile signals against time, one panel per signal:
 * a statistics file's mean(s) +- std(s) as a shaded band around the mean
 * (the paper's Figs. 4-7), any other vector as a line; several files are
 * overlaid in each panel in different colours, with a legend. */
#ifndef IPSIM_PLOT_H
#define IPSIM_PLOT_H

#include "../util/diag.h"

typedef struct plot_opts {
  double t0, t1;      /* time window; t1 <= t0: the files' whole span */
  const char *title;  /* a line above the panels, or NULL */
  const char *labels; /* comma-separated legend labels, one per file, or NULL
                         (the file names) */
} plot_opts;

/* signals: comma-separated names ("v(a),i(l1)"); each is looked up as
 * mean(s)/std(s) first, then as s itself (raw_find's rules).  po may be
 * NULL.  0 ok, -1. */
int plot_rawfiles(const char *png, const char *signals, int nfiles, const char *const *files,
                  const plot_opts *po, diag *d);

/* 5x7 glyph of printable ASCII c (font5x7.c): 7 rows, bit 4 = left column. */
const unsigned char *plot_glyph(int c);

#endif
