/* nl.h — the netlist front end: SPICE3/ngspice dialect -> flat deck.
 *
 * nl_read_file() reads a deck (with .include/.lib, .param, .subckt/.ends,
 * X instances, .model, .control skipping, + continuation, comments) and
 * returns a *flat* deck: every element card of every subcircuit instance,
 * with hierarchical names and nodes already resolved, every {expression}
 * already evaluated to a number, and the directives the analysis layer
 * needs, as token lists.  The front end knows nothing about what elements
 * mean; it asks the caller, through nl_shape_fn, how many of a card's
 * leading tokens are node names and how many are element references (the
 * controlling V source of F/H, the inductors of K), because subcircuit
 * flattening must rename exactly those.
 *
 * Naming: in instance x1, node n3 becomes "x1.n3" and element r5 becomes
 * "x1.r5"; nested instances give "x1.x2.n3".  (ngspice names the element
 * "r.x1.r5"; ipsim keeps the path first so that names sort by instance.)
 * Ground is "0" (alias "gnd"), global.
 * Everything is lower-cased (SPICE is case-insensitive) except file names.
 */
#ifndef IPSIM_NL_H
#define IPSIM_NL_H

#include "../util/diag.h"

typedef enum nl_tok_kind {
  NL_WORD,   /* identifier / node name / keyword, lower-cased: "sin", "n1", "ic" */
  NL_NUMBER, /* a number: 10k, 1.5e-3, 2meg, or an evaluated {expression} */
  NL_LPAREN, /* ( */
  NL_RPAREN, /* ) */
  NL_EQUALS, /* = */
  NL_COMMA   /* , */
} nl_tok_kind;

typedef struct nl_tok {
  nl_tok_kind kind;
  char *text;   /* the token as written (lower-cased); for {expr} the expression text */
  double num;   /* value, for NL_NUMBER */
  nl_loc loc;   /* where it was written (after .include: the included file) */
} nl_tok;

/* One flattened element card: "R1 a b 10k" -> name "r1", tok = [a, b, 10k].
 * For instance x1 of a subckt, name "x1.r1" and node tokens renamed. */
typedef struct nl_card {
  char *name;     /* full hierarchical name, lower-case; name[0] after the last '.' is
                     NOT the letter -- use `letter` */
  char letter;    /* element letter, lower-case: 'r', 'l', 'c', 'k', 'v', 'i', 'e', ... */
  int ntok;
  nl_tok *tok;    /* tokens after the name */
  nl_loc loc;     /* location of the name token */
} nl_card;

/* .model name type (k=v ...) ; params evaluated to numbers. */
typedef struct nl_model_param {
  char *key;      /* lower-case */
  double num;
  char *word;     /* a bare word that is no parameter or constant ("mode=unipolar"):
                     the element maps it through its word list; num is NAN; else NULL */
  nl_loc loc;
} nl_model_param;

typedef struct nl_model {
  char *name;     /* lower-case; models in subcircuits get the instance prefix and
                     are looked up innermost-first by the flattener, which rewrites
                     the model token of the card to the resolved name */
  char *type;     /* lower-case: "d", "sw", ... */
  int nparam;
  nl_model_param *param;
  nl_loc loc;
} nl_model;

/* A directive other than .param/.subckt/.ends/.include/.lib/.model/.end/.control:
 * ".tran 1u 10m" -> name "tran", tok = [1u, 10m].  Kept: tran, options (also
 * .option/.opt -> "options"), ic, save, probe, print, plot, meas/measure,
 * op, temp, nodeset, sampling, and any other dot-card -- the analysis layer
 * decides whether it understands it (and errors otherwise). */
typedef struct nl_directive {
  char *name;
  int ntok;
  nl_tok *tok;
  nl_loc loc;
} nl_directive;

/* One line of a .control block (ngspice's script), kept as written but
 * lower-cased outside double quotes, comment cut; the analysis layer runs
 * the batch subset (src/analysis/control.c). */
typedef struct nl_ctl_line {
  char *text;
  nl_loc loc;
} nl_ctl_line;

/* .func name(a, b) expr: a user function of the .param language. */
typedef struct nl_func {
  char *name;
  int nargs;
  char **args;
  char *body;
  nl_loc loc;
} nl_func;

typedef struct nl_deck {
  char *title;            /* first line of the top file (or .title) */
  int nctl;
  nl_ctl_line *ctl;       /* every .control block's lines, in order */
  int nfuncs;
  nl_func *funcs;         /* top-level .func definitions */
  int ncards;
  nl_card *cards;
  int nmodels;
  nl_model *models;
  int ndirs;
  nl_directive *dirs;
  /* the top-level .param values, after overrides (for .SAMPLING checks) */
  int nparams;
  char **param_names;
  double *param_vals;
  /* storage for file names referenced by nl_loc.file (owned by the deck) */
  int nfiles;
  char **files;
} nl_deck;

/* How many leading tokens of an element card are nodes, and how many after
 * those are references to other elements' names (renamed in subcircuits).
 * letter is lower-case.  Return 0 if the letter is known, -1 if not (the
 * front end then reports "unknown element type 'q'" at the card).
 * n_nodes may be -1 for "variable": then the front end treats the leading
 * NL_WORD tokens (up to the first that is followed by '=', or is a number or
 * '(') as nodes, all but the last, which is the model name (N cards:
 * "Nname n1 ... nk model [k=v ...]", as ngspice's OSDI devices).  X cards
 * are handled by the front end itself the same way (the last word is the
 * subckt name). */
typedef int (*nl_shape_fn)(void *ctx, char letter, const nl_card *card, int *n_nodes,
                           int *n_refs);

#include <stddef.h>
#define NL_MAX_FILE_BYTES ((size_t)1 << 30) /* 1 GiB: a 2^20-instance deck is ~40 MB */

typedef struct nl_options {
  nl_shape_fn shape;
  void *shape_ctx;
  int max_include_depth; /* default 32 when 0 */
  /* Largest file (deck or include) read, in bytes; NL_MAX_FILE_BYTES when 0.
   * A bigger one is refused at the .include card rather than read until
   * memory runs out. */
  size_t max_file_bytes;
  /* Top-level .param values to replace (stochastic runs, sampling.c): the
   * .param card is still evaluated (and its errors reported), then the value
   * is replaced, so every later expression sees the new value. */
  int noverride;
  const char *const *override_name; /* lower-case */
  const double *override_val;
} nl_options;

/* Parse a deck from a file.  Returns NULL on error (messages in d). */
nl_deck *nl_read_file(const char *path, const nl_options *opt, diag *d);
/* Parse a deck from a string; `name` is used as the file name in messages and
 * includes are resolved relative to the current directory. */
nl_deck *nl_read_string(const char *text, const char *name, const nl_options *opt,
                        diag *d);
void nl_deck_free(nl_deck *deck);

/* Find a model by name (already resolved by the flattener), NULL if absent. */
const nl_model *nl_find_model(const nl_deck *deck, const char *name);

/* Parse a SPICE number with engineering suffix ("10k", "1meg", "2.5u", "1mil",
 * "3.3v" -> 3.3).  Returns 0 and sets *out, or -1 if the text is not a number. */
int nl_parse_number(const char *text, double *out);

#endif
