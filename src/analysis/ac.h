/* ac.h — .ac: the small-signal frequency response of the circuit's DAE
 * linearized at an operating point (the DC point, or a transient state with
 * .options ac_at=T), written as ngspice's "AC Analysis" rawfile. */
#ifndef IPSIM_AC_H
#define IPSIM_AC_H

#include "../output/out.h"
#include "analysis.h"

/* The sweep's frequencies, computed as ngspice 39 computes them (so the two
 * grids are identical to the last bit).  *f malloc'ed; returns the count,
 * -1 out of memory. */
long an_ac_freqs(const an_settings *s, double **f);

/* Solve (G + jwC) dy = b at every frequency, G = dF/dy and C = dF/dy' at
 * (t, y, yp) (size n, no ground), b the sources' AC excitation, and write
 * the saved node voltages and branch currents to path.  at: a transient
 * state (.options ac_at, where the warning for a state that is not steady
 * points), NULL at the DC point.  0 ok, else an IPSIM_E* code (messages
 * in d). */
int an_ac_sweep(ckt *k, const an_settings *s, double t, const double *y, const double *yp,
                const nl_loc *at, const char *path, out_format fmt, const char *title, diag *d);

/* The DC operating point (hold/hold_set: .ic node voltages, as sol_dc),
 * then the sweep there. */
int an_ac_at_dc(ckt *k, const an_settings *s, const double *hold, const unsigned char *hold_set,
                const char *path, out_format fmt, const char *title, diag *d);

#endif
