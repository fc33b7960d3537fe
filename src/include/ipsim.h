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
  int quiet;               /* no progress line (warnings still print) */
  int no_warnings;         /* no warnings (errors still print) */
  int stats;               /* print run statistics at the end (stderr) */
  int fidelity;            /* 0: the deck's; 1: switching; 2: average (--fidelity) */
  int phasor_cli;          /* 1: --phasor given: phasor (Hz) replaces .options phasor= */
  double phasor;           /* the ac network as dynamic phasors at this frequency; 0 = off */
  FILE *log;               /* messages (stderr when NULL) */
  volatile sig_atomic_t *stop; /* set non-zero (e.g. from SIGINT) to stop the run */
  /* When not NULL, ipsim_run sets *writing = 1 just before it creates an
   * output file.  Until then nothing is on disk and no state needs saving,
   * so a front end's signal handler may end the process at once (main.c:
   * _exit(130)) instead of waiting for a stop check in the parser,
   * flattener or builder; from then on it sets *stop and the run ends with
   * a valid file. */
  volatile sig_atomic_t *writing;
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
  int output;              /* 0: the deck's; 1 grid, 2 events, 3 steps (--output) */
  int method;              /* 0: the deck's; 1 ida, 2 trbdf2 (--method) */
} ipsim_options;

/* Return codes of ipsim_run */
enum { IPSIM_OK = 0, IPSIM_EINPUT = 1, IPSIM_ESOLVE = 2, IPSIM_EOUTPUT = 3, IPSIM_EINTR = 130 };

/* Run the deck's transient analysis and write its waveforms. */
int ipsim_run(const ipsim_options *opt);

typedef struct ipsim_compare_opts {
  double period; /* > 0: the averaging window (s); else from the deck's cells */
  double from;   /* the statistics start here (s; e.g. past a start-up transient) */
  double tol;    /* verdict: relative RMS of the carrier-averaged difference */
  int all;       /* the details table lists every vector (else the 20 worst) */
  int keep;      /* keep PREFIX_{switching,average,compare}.raw */
} ipsim_compare_opts;

/* Run the deck at switching and at average fidelity and compare them
 * (src/analysis/compare.c): a verdict per signal class and a table of the
 * differences on stdout; with co->keep the files
 * PREFIX_{switching,average,compare}.raw (prefix NULL: the deck's name). */
int ipsim_compare(const ipsim_options *opt, const ipsim_compare_opts *co, const char *prefix);

const char *ipsim_version(void);

#ifdef __cplusplus
}
#endif
#endif
