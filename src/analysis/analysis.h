/* analysis.h — the deck's analysis directives (.tran, .options, .ic, .save)
 * and the construction of a circuit from a flat deck. */
#ifndef IPSIM_ANALYSIS_H
#define IPSIM_ANALYSIS_H

#include "../circuit/ckt.h"
#include "../netlist/nl.h"
#include "../solver/sol_tran.h"
#include "sampling_cards.h"

typedef struct an_ic {
  char *node;
  double value;
  nl_loc loc;
} an_ic;

typedef struct an_save {
  char *name; /* "v(n1)", "i(v1)" as written, lower-case */
  nl_loc loc;
} an_save;

typedef struct an_settings {
  int have_tran;
  nl_loc tran_loc;
  sol_tran_settings tran;
  double tran_tmax;   /* the .tran card's tmax, as written (0 = none) */
  nl_loc maxstep_loc; /* where .options maxstep= was given */
  double gmin;
  int fidelity;      /* EL_FIDELITY_* from .options fidelity= (0 = switching) */
  int fidelity_cli;  /* 0: not given on the command line; else 1 + EL_FIDELITY_* (wins) */
  double phasor_f;   /* .options phasor=F (Hz): the ac network as dynamic phasors; 0 = off */
  int phasor_cli;    /* --phasor F given (phasor_f_cli wins; 0 = instantaneous network) */
  double phasor_f_cli;
  int nic;
  an_ic *ic;
  int nsave;
  int save_all;
  an_save *save;
  const char *save_label; /* the card the names come from, for errors (NULL: ".save") */
  int save_keep_dups;     /* one column per name even when repeated (the measured vectors) */
  st_spec samp; /* .SAMPLING and .options SAMPLES (sampling.h) */
  /* .meas / .four / .step, as text (tokens joined; measure.h parses them) */
  int nmeas, nfour;
  char **meas, **four;
  nl_loc *meas_loc, *four_loc;
  char *step;
  nl_loc step_loc;
  int inert_warned, print_warned, tmax_warned; /* one warning each */
  /* .ac dec|oct|lin N fstart fstop (ac.c) */
  int have_ac;
  nl_loc ac_loc;
  int ac_sweep;      /* AN_AC_DEC, AN_AC_OCT, AN_AC_LIN */
  int ac_n;
  double ac_f1, ac_f2;
  /* .options ac_at=T: .ac linearizes at the .tran state at time T instead
   * of the DC operating point (0 = not given) */
  int have_ac_at;
  double ac_at;
  nl_loc ac_at_loc;
} an_settings;

enum { AN_AC_DEC, AN_AC_OCT, AN_AC_LIN };


/* Read every directive; errors for what ipsim does not understand.  A deck
 * without .tran is accepted when it has a .control block (which runs it). */
int an_read_directives(const nl_deck *deck, an_settings *s, diag *d);
/* One directive (also a .control command made into one: tran, options, save). */
int an_read_directive(const nl_directive *dv, an_settings *s, diag *d);
/* An option name .options reads (its own or an inert ngspice one). */
int an_option_known(const char *key);
/* The directive's tokens as text: numbers as written (their value when
 * written as {expr}), no blanks inside parentheses. */
char *an_directive_text(const nl_directive *dv);
void an_settings_free(an_settings *s);

/* Parse every card into an element, set up unknowns, declare the pattern,
 * compress.  Returns NULL on error. */
ckt *an_build(const nl_deck *deck, const an_settings *s, diag *d);

/* The ac network of a phasor run (phasor.c): flag its elements and give its
 * nodes their imaginary-part partners; between parse and setup. */
int an_phasor_domain(ckt *k, diag *d);
/* The phasor frequency (Hz) a run uses: --phasor wins; a run at switching
 * fidelity by the command line (--fidelity switching, --compare's switching
 * run) needs the instantaneous network and does not take the deck's. */
double an_phasor_freq(const an_settings *s);

/* Set parameter `name` of the flat deck to v: "r1:r" is parameter r of
 * element r1 (a key=value on its card, or its value: r of R, c of C, l of
 * L, dc of V and I), "dmod:is" a parameter of model dmod (added when the
 * .model does not give it); a name without ':' must be a top-level .param
 * (its value is set by the front end, nl_options.override_*: here it is
 * only checked).  Errors at loc. */
int an_set_param(nl_deck *deck, const char *name, double v, const nl_loc *loc, diag *d);

/* One deterministic run of o->deck (run.c).  A deck with a .SAMPLING card
 * (and not o->sample_run) is passed to `many` (the stochastic analysis,
 * src/stochastic/), which runs it many times; many == NULL: a single run. */
struct ipsim_options;
typedef int (*an_many_fn)(const struct ipsim_options *o, nl_deck *deck, an_settings *s, diag *d);
int an_run(const struct ipsim_options *o, an_many_fn many);

#endif
