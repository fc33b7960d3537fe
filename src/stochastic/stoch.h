/* stoch.h — the stochastic analysis driver (.SAMPLING): every sample a
 * deterministic run in its own process, the statistics on the output grid. */
#ifndef IPSIM_STOCH_H
#define IPSIM_STOCH_H

#include "../analysis/analysis.h"
#include "ipsim.h"
#include "sampling.h"

int st_run(const ipsim_options *o, nl_deck *deck, an_settings *s, diag *d);

/* Statistics of n samples (weights w, values y[s][p], p < np, stride ys
 * between samples): PCM (pcm != 0) mean = sum w y, var = sum w (y-mean)^2;
 * MC/LHS the sample mean and the unbiased variance, and 95% intervals
 * (normal approximation: mean +- 1.96 s/sqrt(n); the std's from the
 * asymptotic variance of s^2, (m4 - s^4 (n-3)/(n-1))/n).  Sums run in
 * sample order, so the result does not depend on who computed the runs. */
typedef struct st_moments {
  double mean, sd, mean_lo, mean_hi, sd_lo, sd_hi;
} st_moments;
st_moments st_moments_of(int n, const double *w, const double *y, long ystride, int pcm);

#endif
