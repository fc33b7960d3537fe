/* plot.h — PNG plots of rawfile signals against time, one panel per signal:
 * a statistics file's mean(s) +- std(s) as a shaded band around the mean
 * (the paper's Figs. 4-7), any other vector as a line; several files are
 * overlaid in each panel in different colours, with a legend. */
#ifndef IPSIM_PLOT_H
#define IPSIM_PLOT_H

#include "../util/diag.h"

/* signals: comma-separated names ("v(a),i(l1)"); each is looked up as
 * mean(s)/std(s) first, then as s itself (raw_find's rules).  0 ok, -1. */
int plot_rawfiles(const char *png, const char *signals, int nfiles, const char *const *files,
                  diag *d);

/* 5x7 glyph of printable ASCII c (font5x7.c): 7 rows, bit 4 = left column. */
const unsigned char *plot_glyph(int c);

#endif
