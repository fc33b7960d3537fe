/* analysis.h — the deck's analysis directives (.tran, .options, .ic, .save)
 * and the construction of a circuit from a flat deck. */
#ifndef IPSIM_ANALYSIS_H
#define IPSIM_ANALYSIS_H

#include "../circuit/ckt.h"
#include "../netlist/nl.h"
#include "../solver/sol_tran.h"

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
  double gmin;
  int fidelity;      /* EL_FIDELITY_* from .options fidelity= (0 = switching) */
  int fidelity_cli;  /* 0: not given on the command line; else 1 + EL_FIDELITY_* (wins) */
  int nic;
  an_ic *ic;
  int nsave;
  int save_all;
  an_save *save;
} an_settings;

/* Read every directive; errors for what ipsim does not understand. */
int an_read_directives(const nl_deck *deck, an_settings *s, diag *d);
void an_settings_free(an_settings *s);

/* Parse every card into an element, set up unknowns, declare the pattern,
 * compress.  Returns NULL on error. */
ckt *an_build(const nl_deck *deck, const an_settings *s, diag *d);

#endif
