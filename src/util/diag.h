/* diag.h — diagnostics: errors and warnings that name a place.
 *
 * Every message the library emits goes through a diag object owned by the
 * caller (no globals).  Errors are values: functions return a negative code
 * and leave the message here; the command line prints it and exits non-zero.
 * Format: "file:line:col: error: message" (line/col omitted when unknown).
 */
#ifndef IPSIM_DIAG_H
#define IPSIM_DIAG_H

#include <stdarg.h>
#include <stdio.h>

/* A place in a netlist.  file points to a string owned by the deck. */
typedef struct nl_loc {
  const char *file;
  int line; /* 1-based; 0 = unknown */
  int col;  /* 1-based; 0 = unknown */
} nl_loc;

typedef struct diag {
  FILE *stream;   /* where messages go as they happen (stderr); NULL = silent */
  int nerrors;
  int nwarnings;
  int quiet;      /* suppress warnings (errors still printed) */
  char last[1024]; /* text of the last error, for embedders and tests */
} diag;

void diag_init(diag *d, FILE *stream);
/* Report an error at loc (loc may be NULL).  Always returns -1 so callers can
 * write `return diag_error(...)`. */
int diag_error(diag *d, const nl_loc *loc, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
void diag_warn(diag *d, const nl_loc *loc, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
int diag_verror(diag *d, const nl_loc *loc, const char *fmt, va_list ap);

#endif
