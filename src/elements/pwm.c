/* pwm.c — triangle carrier and regular-sampling crossing times (pwm.h). */
#include "pwm.h"

#include <math.h>

double pwm_carrier_value(const pwm_carrier *c, double t) {
  double tau = c->fc * t + c->ph;
  double f = tau - floor(tau);
  return f < 0.5 ? -1.0 + 4.0 * f : 3.0 - 4.0 * f;
}

/* Roundoff guard: a time computed as a vertex (the stop time IDA lands
 * on) must count as that vertex, not the end of the half before it.
 * 1e-9 of a half-period is 0.25 ns at 2 kHz. */
#define PWM_TAU_EPS 1e-9

long pwm_half(const pwm_carrier *c, double t) {
  return (long)floor(2.0 * (c->fc * t + c->ph) + PWM_TAU_EPS);
}

double pwm_vertex(const pwm_carrier *c, long m) { return (0.5 * (double)m - c->ph) / c->fc; }

double pwm_regular_cross(const pwm_carrier *c, long m, double x, double tmin, int *s0) {
  int rising = (m % 2 + 2) % 2 == 0; /* from a valley */
  double t0 = pwm_vertex(c, m), t1 = pwm_vertex(c, m + 1);
  /* rising: s = +1 until the carrier reaches x; falling: s = -1 until the
   * carrier comes down to x */
  *s0 = rising ? 1 : -1;
  double frac = rising ? (x + 1.0) / 2.0 : (1.0 - x) / 2.0; /* of the half-period */
  if (frac <= 0) { /* x below the valley (rising) or above the peak (falling) */
    *s0 = -*s0;
    return INFINITY;
  }
  if (frac >= 1) return INFINITY;
  double tx = t0 + frac * (t1 - t0);
  if (tx - t0 < tmin) { /* the whole half-period in the other state */
    *s0 = -*s0;
    return INFINITY;
  }
  if (t1 - tx < tmin) return INFINITY; /* the pulse at the far vertex is dropped */
  return tx;
}
