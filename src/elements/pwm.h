/* pwm.h — the sine-triangle modulator of the H-bridge cell (hbridge.c):
 * a triangle carrier in [-1, 1] and the crossing times of regular sampling.
 *
 * Carrier: with tau = fc*t + phase/360, c = -1 + 4*frac(tau) on the first
 * half of each period (rising from a valley, c = -1, to a peak, c = +1) and
 * 3 - 4*frac(tau) on the second.  Vertex m (integer) is at tau = m/2: even m
 * a valley, odd m a peak; half-period m runs from vertex m to vertex m+1.
 * phase = 0 puts a valley at t = 0, as the PULSE(-1 1 0 T/2 T/2 ...)
 * carrier of netlists/hbridge_pwm.cir. */
#ifndef IPSIM_PWM_H
#define IPSIM_PWM_H

typedef struct pwm_carrier {
  double fc;   /* Hz */
  double ph;   /* phase as a fraction of a period: phase_degrees / 360 */
} pwm_carrier;

/* Carrier value at t. */
double pwm_carrier_value(const pwm_carrier *c, double t);
/* Index of the half-period holding t (t exactly on a vertex, or within
 * roundoff of it, belongs to the half-period it starts). */
long pwm_half(const pwm_carrier *c, double t);
/* Time of vertex m. */
double pwm_vertex(const pwm_carrier *c, long m);
/* Regular sampling: the leg compares the held value x with the carrier over
 * half-period m.  Returns the time at which the leg's state flips inside
 * that half-period (s = +1 while x >= carrier), or INFINITY when it does
 * not (|x| >= 1: saturation), with crossings closer than tmin to either
 * vertex moved onto that vertex (a pulse narrower than tmin is dropped or
 * merged: a minimum pulse width).  *s0 gets the state at the start of the
 * half-period. */
double pwm_regular_cross(const pwm_carrier *c, long m, double x, double tmin, int *s0);

#endif
