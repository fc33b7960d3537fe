/* sol_tran.h — the transient driver: IDA (variable-order BDF) over the
 * circuit DAE, with switching events located by root finding and source
 * corners as stop times. */
#ifndef IPSIM_SOL_TRAN_H
#define IPSIM_SOL_TRAN_H

#include "../circuit/ckt.h"

typedef struct sol_tran_settings {
  double tstep, tstop, tstart, tmax;
  int uic;
  double reltol, abstol, vntol;
  int maxord;
  int quiet;           /* no progress line */
  /* initial values for uic: y0[i] for unknown i+1 where set[i] */
  const double *y0;
  const unsigned char *y0_set;
} sol_tran_settings;

typedef struct sol_tran_stats {
  long steps, resevals, jacevals, lsetups, errfails, nliters, nlfails;
  long events, breakpoints, quiet_breakpoints, settle_passes, spurious_roots, settle_cycles;
  long factor, refactor, refactor_fallback;
  long points;
  double wall;
} sol_tran_stats;

/* Called at every output time with the solution and its derivative (size n,
 * no ground).  Return non-zero to stop the run (write error, interrupt). */
typedef int (*sol_point_fn)(void *ctx, double t, const double *y, const double *yp);
/* Polled between steps; non-zero stops the run (e.g. SIGINT). */
typedef int (*sol_stop_fn)(void *ctx);

int sol_tran_run(ckt *k, const sol_tran_settings *s, sol_point_fn point, sol_stop_fn stop,
                 void *ctx, sol_tran_stats *stats);

#endif
