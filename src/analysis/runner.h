/* runner.h — one transient run of a deck and what rides along with it: the
 * .meas/.four measurements fed from the solution points, and (for a
 * .control block) the vectors kept in memory.  run.c runs it; control.c
 * (the .control script) and .step (step.c) call it per analysis. */
#ifndef IPSIM_RUNNER_H
#define IPSIM_RUNNER_H

#include "analysis.h"
#include "ipsim.h"
#include "measure.h"
#include "vecs.h"

typedef struct an_run_extras {
  an_meas_set *meas; /* the deck's .meas, printed after each run (NULL: none) */
  an_four *four;     /* the .four tables of the run (parsed from the settings at its start) */
  int nfour;
  int *four_off;     /* where each .four's vectors sit in the measured row */
  an_plot *plot;     /* NULL, or every written column stored (for .control) */
} an_run_extras;

/* Build the circuit from the deck and the settings, run the transient into
 * the output file (o->out or the deck's name .raw), feed x.  IPSIM_* code. */
int an_run_once(const ipsim_options *o, const nl_deck *deck, an_settings *s,
                an_run_extras *x, diag *d);

/* The .control block (control.c): runs its commands in order. */
int an_control_run(const ipsim_options *o, const nl_deck *deck, an_settings *s,
                   an_run_extras *x, diag *d);

/* .step [lin|oct|dec] [param] name (list v1 v2 ... | start stop step|points) */
typedef struct an_step {
  char *name;   /* as written: "rl", "v1", "dmod(is)" */
  char *set;    /* as ipsim_options.set_name takes it: "rl", "v1:dc", "dmod:is" */
  int n;
  double *v;
} an_step;
int an_step_parse(an_step *st, const char *text, const nl_deck *deck, const nl_loc *loc, diag *d);
void an_step_free(an_step *st);

#endif
