/* ipsim_run.c — the public entry point: a deck with .SAMPLING is the
 * stochastic analysis (many single runs, stoch.c), any other deck one single
 * run (src/analysis/run.c).  It lives here, above both, so that the single
 * run never calls up into the stochastic analysis. */
#include "ipsim.h"
#include "stoch.h"

const char *ipsim_version(void) { return IPSIM_VERSION; }

int ipsim_run(const ipsim_options *o) { return an_run(o, st_run); }
