/* plot.h — plots of rawfile signals against time, one panel per signal,
 * drawn with cairo into PNG, SVG or PDF (by the file name's extension): a
 * statistics file's mean(s) +- std(s) as a shaded band around the mean (the
 * paper's Figs. 4-7), any other vector as a line; several files are
 * overlaid in each panel in different colours, with a legend.  Axes carry
 * the quantity and unit (from plot_opts.unit_of) with an SI prefix or a
 * common x10^n; a long title is shrunk, then wrapped, to fit. */
#ifndef IPSIM_PLOT_H
#define IPSIM_PLOT_H

#include "../util/diag.h"

/* What vector name is: 1 with *quantity and *unit set (unit "" for a
 * dimensionless ratio), or 0 when unknown (the axis is then labelled with
 * the name alone).  The output layer knows no element kinds, so the caller
 * supplies this (main.c: an_vector_unit). */
typedef int (*plot_unit_fn)(const char *name, const char **quantity, const char **unit);

typedef struct plot_opts {
  double t0, t1;      /* time window; t1 <= t0: the files' whole span */
  const char *title;  /* a line above the panels, or NULL */
  const char *labels; /* comma-separated legend labels, one per file, or NULL
                         (the file names) */
  plot_unit_fn unit_of; /* NULL: v(), i() and time only */
  const char *ylabels;  /* comma-separated y axis labels, one per signal, "ship
                           speed (m/s)": the trailing (...) is the unit (SI
                           prefixes apply); an empty item: automatic.  NULL:
                           all automatic.  For the mechanical domain, whose
                           node voltages are speeds. */
} plot_opts;

/* out: *.png, *.svg or *.pdf.  signals: comma-separated names, commas
 * inside parentheses or brackets belong to the name ("v(a,b),i(l1)"); each
 * is looked up as mean(s)/std(s) first, then as s itself (raw_find's
 * rules), and a v(a,b) the file lacks is v(a) - v(b).  NULL or empty: every vector of the first file when it has at
 * most 8, else an error listing them.  po may be NULL.  0 ok, -1. */
int plot_rawfiles(const char *out, const char *signals, int nfiles, const char *const *files,
                  const plot_opts *po, diag *d);

/* cairo and fontconfig keep font caches for the process's life, which leak
 * checkers report.  A program that draws and then exits (the ipsim command
 * line, the tests) calls this once at the end; a program that embeds
 * ipsimcore and uses cairo or fontconfig itself must not (it frees their
 * global state). */
void plot_release_caches(void);

/* Split a --signals list at the commas outside () and [] (in place; blanks
 * around items dropped).  Returns the count, or -1 on unbalanced brackets. */
int plot_split_signals(char *list, char **item, int max);

#endif
