/* stoch_stats.c — moments and confidence intervals (see stoch.h). */
#include <math.h>

#include "stoch.h"

st_moments st_moments_of(int n, const double *w, const double *y, long ys, int pcm) {
  st_moments m = {0, 0, 0, 0, 0, 0};
  double mean = 0;
  if (pcm) {
    for (int s = 0; s < n; s++) mean += w[s] * y[s * ys];
    double v = 0;
    for (int s = 0; s < n; s++) {
      double e = y[s * ys] - mean;
      v += w[s] * e * e;
    }
    m.mean = m.mean_lo = m.mean_hi = mean;
    m.sd = m.sd_lo = m.sd_hi = sqrt(v > 0 ? v : 0);
    return m;
  }
  for (int s = 0; s < n; s++) mean += y[s * ys];
  mean /= n;
  double s2 = 0, m4 = 0;
  for (int s = 0; s < n; s++) {
    double e = y[s * ys] - mean;
    s2 += e * e;
    m4 += e * e * e * e;
  }
  s2 /= n - 1;
  m4 /= n;
  double sd = sqrt(s2), hw = 1.959963984540054 * sd / sqrt((double)n);
  double v2 = (m4 - s2 * s2 * (n - 3.0) / (n - 1.0)) / n; /* variance of s^2 */
  double hs = sd > 0 && v2 > 0 ? 1.959963984540054 * sqrt(v2) / (2 * sd) : 0;
  m.mean = mean;
  m.mean_lo = mean - hw;
  m.mean_hi = mean + hw;
  m.sd = sd;
  m.sd_lo = sd - hs > 0 ? sd - hs : 0;
  m.sd_hi = sd + hs;
  return m;
}
