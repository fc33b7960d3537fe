/* ipsim.h — public interface of the ipsim engine.
 *
 * ipsim reads a SPICE-like netlist, assembles a sparse modified-nodal DAE,
 * and integrates it with SUNDIALS IDA, factoring with KLU at every switching
 * event.  Embedders call ipsim_run() with a deck; the command line `ipsim`
 * is a thin wrapper around it. */
#ifndef IPSIM_H
#define IPSIM_H

#include <signal.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What a run did (ipsim_options.result, when not NULL). */
typedef struct ipsim_result {
  long steps, events, points;
  double wall; /* the transient solve's wall time, s */
  double tstep; /* the deck's .tran output step, s */
} ipsim_result;

typedef struct ipsim_options {
  const char *deck;        /* netlist path */
  const char *out;         /* output path (.raw or .csv); NULL = deck name with .raw */
  int ascii;               /* ASCII rawfile instead of binary */
  int quiet;               /* no progress line, no warnings */
  int stats;               /* print run statistics at the end (stderr) */
  int fidelity;            /* 0: the deck's; 1: switching; 2: average (--fidelity) */
  int phasor_cli;          /* 1: --phasor given: phasor (Hz) replaces .options phasor= */
  double phasor;           /* the ac network as dynamic phasors at this frequency; 0 = off */
  FILE *log;               /* messages (stderr when NULL) */
  volatile sig_atomic_t *stop; /* set non-zero (e.g. from SIGINT) to stop the run */
  /* Stochastic analysis (.SAMPLING): */
  int jobs;                /* deterministic runs at a time on this machine (-j); 0 = 1 */
  int keep_samples;        /* keep each run's rawfile as OUT.sNNNN.raw (--keep-samples) */
  /* One deterministic run with parameters set (what the stochastic analysis
   * runs; embedders may use it too): names as in .SAMPLING ("rl", "r1:r"). */
  int nset;
  const char *const *set_name;
  const double *set_val;
  int sample_run;          /* run once, ignoring .SAMPLING */
  int step_run;            /* run once, ignoring .step (one member of the family) */
  ipsim_result *result;    /* filled at the end of a run when not NULL */
  double tstep_max;        /* > 0: output step at most this (finer than .tran's tstep) */
} ipsim_options;

/* Return codes of ipsim_run */
enum { IPSIM_OK = 0, IPSIM_EINPUT = 1, IPSIM_ESOLVE = 2, IPSIM_EOUTPUT = 3, IPSIM_EINTR = 130 };

/* Run the deck's transient analysis and write its waveforms. */
int ipsim_run(const ipsim_options *opt);

/* Run the deck at switching and at average fidelity and compare them
 * (src/analysis/compare.c): files PREFIX_{switching,average,compare}.raw
 * (prefix NULL: the deck's name), a table on stdout.  period > 0 sets the
 * averaging window, else it comes from the deck's cells; the statistics
 * start at `from` (s; e.g. past a start-up transient). */
int ipsim_compare(const ipsim_options *opt, double period, double from, const char *prefix);

const char *ipsim_version(void);

#ifdef __cplusplus
}
#endif
#endif
