/* sol_tran.h — the transient driver: IDA (variable-order BDF) over the
 * circuit DAE, with switching events located by root finding and source
 * corners as stop times. */
#ifndef IPSIM_SOL_TRAN_H
#define IPSIM_SOL_TRAN_H

#include "../circuit/ckt.h"

/* Integrators: AUTO picks TR-BDF2 for circuits with switching events and
 * IDA for smooth ones (the README's table says why). */
enum { SOL_METHOD_AUTO = 0, SOL_METHOD_IDA = 1, SOL_METHOD_TRBDF2 = 2 };
/* Output instants: the tstep grid; the grid plus both sides of every event
 * (the state just before and just after, at the same time); every accepted
 * step and both sides of every event. */
enum { SOL_OUTPUT_GRID = 0, SOL_OUTPUT_EVENTS = 1, SOL_OUTPUT_STEPS = 2 };

typedef struct sol_tran_settings {
  double tstep, tstop, tstart, tmax;
  int uic;
  double reltol, abstol, vntol;
  int maxord;
  int method;          /* SOL_METHOD_*: which integrator (sol_tran_run) */
  int output;          /* SOL_OUTPUT_*: which instants reach the point callback */
  int quiet;           /* no progress line */
  /* initial values for uic: y0[i] for unknown i+1 where set[i] */
  const double *y0;
  const unsigned char *y0_set;
} sol_tran_settings;

typedef struct sol_tran_stats {
  long steps, resevals, jacevals, lsetups, errfails, nliters, nlfails;
  long events, breakpoints, quiet_breakpoints, settle_passes, spurious_roots, settle_cycles;
  long factor, refactor, refactor_fallback;
  long rejected;             /* TR-BDF2: steps rejected by the error test */
  long resteps_saved;        /* TR-BDF2: events whose interpolated state needed no re-step */
  long cache_hits, cache_misses, cache_evictions; /* TR-BDF2's factorization cache */
  int method;                /* the integrator that ran (SOL_METHOD_IDA / _TRBDF2) */
  long points;
  double wall;
} sol_tran_stats;

/* Called at every output time with the solution and its derivative (size n,
 * no ground).  Return non-zero to stop the run (write error, interrupt). */
typedef int (*sol_point_fn)(void *ctx, double t, const double *y, const double *yp);
/* Polled between steps; non-zero stops the run (e.g. SIGINT). */
typedef int (*sol_stop_fn)(void *ctx);

/* The TR-BDF2 integrator (sol_trbdf2.c); sol_tran_run dispatches to it. */
int sol_trbdf2_run(ckt *k, const sol_tran_settings *s, sol_point_fn point, sol_stop_fn stop,
                   void *ctx, sol_tran_stats *stats);
int sol_tran_run(ckt *k, const sol_tran_settings *s, sol_point_fn point, sol_stop_fn stop,
                 void *ctx, sol_tran_stats *stats);

#endif
