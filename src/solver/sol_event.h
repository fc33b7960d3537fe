/* sol_event.h — what both transient integrators (IDA's BDF in sol_tran.c,
 * TR-BDF2 in sol_trbdf2.c) do at a switching instant: settle the switching
 * states to a consistent set, watch for chattering, check the restart
 * state, and the absolute-tolerance floors they share. */
#ifndef IPSIM_SOL_EVENT_H
#define IPSIM_SOL_EVENT_H

#include "../circuit/ckt.h"

/* Consistent state at t for the present switching states: hold the
 * differential y, solve the algebraic y and the differential y'. */
typedef int (*sol_consistent_fn)(void *ctx, double t, double *y, double *yp);

typedef struct sol_events {
  ckt *k;
  double tstop;
  int debug;            /* IPSIM_DEBUG: trace flips on stderr */
  unsigned char *lock;  /* per element, see sol_settle */
  long *flips;          /* per element: flips in the present burst */
  double burst_t0;      /* start of the present burst of events */
  long burst_n;         /* events in it */
  long settle_passes;   /* consistent re-solves spent settling */
} sol_events;

int sol_events_init(sol_events *E, ckt *k, double tstop, int debug);
void sol_events_free(sol_events *E);
/* Settle all switching states at t (y, yp: the solution there, updated).
 * Returns 1 if states changed, 0 if not, -1 on error (no consistent set). */
int sol_settle(sol_events *E, double t, double *y, double *yp, sol_consistent_fn ic, void *ctx);
/* After an event at t: non-zero (and an error naming who flips) when the
 * events come at a pace no power circuit needs. */
int sol_chatter_check(sol_events *E, double t);
/* F(t, y, y') = 0 to roundoff, row by row (debug builds, IPSIM_CHECK). */
int sol_check_consistent(ckt *k, double t, const double *y, const double *yp);

/* Monotonic wall clock (s), and the progress line on stderr (simulated time,
 * %, events/s, ETA) for runs longer than a second, twice a second at most;
 * *last: the wall time of the last line. */
double sol_wall_now(void);
void sol_progress(int quiet, double tstop, long events, double t, double wall0, double *last);

/* Absolute tolerance of each unknown (0-based, size n) from the SPICE
 * abstol / vntol and the largest magnitude each has had (ymax): see
 * sol_event.c.  Angles get 1e-9 rad (their weight is against 1 rad). */
void sol_atol_floors(const ckt *k, const double *ymax, const unsigned char *angle, double abstol,
                     double vntol, double *atol);

#endif
