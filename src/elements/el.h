/* el.h — the element interface: one ops table per element kind.
 *
 * Adding an element kind = one new file with a `const el_ops` table and one
 * line in el_registry.c.  A NULL op means "not needed".  Life of an element:
 *   parse    read the card (nodes resolved through the circuit, parameters
 *            through the el_param table or by hand) into the instance;
 *   setup    claim branch/state unknowns;
 *   stamp    declare every Jacobian entry it will ever touch (all states),
 *            resolve references to other elements (F, H, K);
 *   residual add its terms to F(t, y, y') (ckt_eval: F[node] = sum of
 *            currents *leaving* the node through the element);
 *   jacobian add dF/dy into G and dF/dy' into C at its cached slots;
 *   roots    event functions g(t, y) for IDA root finding (nroots of them,
 *            starting at inst->root0 in the circuit's root vector), each
 *            positive while the element's state is consistent: the event is
 *            g falling through zero (IDA watches only that direction);
 *   settle   switching elements pick the state consistent with the present
 *            solution (diode on/off, switch on/off); return 1 if changed;
 *   next_break  scheduled discontinuities (source corners) after t.
 */
#ifndef IPSIM_EL_H
#define IPSIM_EL_H

#include <math.h>
#include <stddef.h>

#include "../circuit/ckt.h"
#include "../netlist/nl.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct el_ops el_ops;

/* Common header: the first member of every instance struct. */
struct el_inst {
  const el_ops *ops;
  char *name;  /* full name, lower-case ("r1", "x1.d3") */
  nl_loc loc;  /* the card, for messages */
  int root0;   /* first root index (set by the circuit) */
  int quiet_breaks; /* its corners reach no differential unknown (ckt_mark_quiet_breaks) */
  int nonlinear;    /* this instance's Jacobian depends on y although its kind's
                       does not always (an averaged H-bridge): set by parse */
  /* The nodes its card named (el_read_node), recorded only for kinds
   * without a terminals op, for the topology checks (checks.c);
   * nterm_seen > EL_MAX_TERMINALS means some were not recorded. */
  int term_seen[8];
  int nterm_seen;
  /* Set before setup when the deck runs its ac network as dynamic phasors
   * (.options phasor=F) and this element is part of that network: its
   * nodes' imaginary parts are ckt_im(k, node), and its own branches and
   * states are complex envelopes (ckt_add_unknown_pair). */
  int phasor;
};
#define EL_MAX_TERMINALS 8

/* Context of parsing one card. */
typedef struct el_build {
  ckt *k;
  const nl_deck *deck;
  const nl_card *card;
  const el_ops *ops; /* the kind being parsed */
  el_inst *inst;     /* the instance being parsed (NULL outside build.c) */
  diag *d;
  int pos; /* next token to read */
  double tstep, tstop; /* from .tran, for SPICE's source-parameter defaults */
  /* Deck-wide fidelity of switching cells (H-bridges, legs, diode bridges):
   * EL_FIDELITY_SWITCHING or EL_FIDELITY_AVERAGE, from `.options
   * fidelity=` or the command line's `--fidelity` (which wins).  A cell's
   * own `fidelity=` parameter overrides it. */
  int fidelity;
} el_build;

enum { EL_FIDELITY_SWITCHING = 0, EL_FIDELITY_AVERAGE = 1 };

/* Declarative parameter table (drives key=value parsing and --help-element). */
typedef struct el_signal_unit {
  const char *quantity; /* "torque", "dc-link voltage" */
  const char *unit;     /* UTF-8 SI unit, "N·m"; "" when dimensionless */
} el_signal_unit;

typedef struct el_param {
  const char *name;    /* lower-case key */
  size_t offset;       /* offsetof(instance, field) of a double */
  const char *unit;
  double def;
  const char *help;
} el_param;

/* Parameters of an el_param table that a card may also give as a word:
 * `mode=unipolar` stores the word's index (1) in the parameter's double.
 * .model values are numbers only (the netlist evaluates them as
 * expressions), so there the index itself is written. */
typedef struct el_words {
  const char *name;          /* the el_param's name */
  const char *const *words;  /* NULL-terminated */
} el_words;

struct el_ops {
  const char *kind;   /* "resistor" */
  char letter;        /* card letter, lower-case */
  const char *model_type; /* N devices ('n' cards): the .model type this kind
                             implements, e.g. "propeller"; NULL otherwise */
  int n_nodes;        /* leading node tokens on the card */
  int n_refs;         /* element-name tokens after the nodes */
  size_t size;        /* sizeof the instance struct */
  const char *syntax; /* one-line card syntax for help and errors */
  /* Model notes for --help-element and doc/elements.md (conventions,
   * sources, choices and their effect); NULL when there are none. */
  const char *notes;
  const el_param *params; /* NULL-terminated by name == NULL, or NULL */
  int nonlinear;      /* Jacobian depends on y (re-evaluate at every setup) */
  /* Its breakpoints (next_break) never need an IDA restart by themselves:
   * they only stop the step, and the solver settles the switching states
   * there (a PWM carrier's vertices; the switching instants of a
   * regular-sampled modulator, which settle turns into events). */
  int breaks_quiet;

  int (*parse)(el_inst *e, el_build *b);
  int (*setup)(el_inst *e, ckt *k);
  int (*stamp)(el_inst *e, ckt *k);
  void (*residual)(el_inst *e, const ckt_eval *ev);
  void (*jacobian)(el_inst *e, const ckt_eval *ev);
  int (*nroots)(const el_inst *e);
  void (*roots)(el_inst *e, const ckt_eval *ev, double *g);
  int (*settle)(el_inst *e, const ckt_eval *ev);
  double (*next_break)(el_inst *e, double t);
  int (*branch)(const el_inst *e);  /* its current unknown (V, L, E, H) or 0 */
  /* Multi-winding devices (a machine's stator phases, an H-bridge's output):
   * the current unknown of winding i (0-based), 0 when i is out of range.
   * Lets a controller sense "winding i of element X" (el_resolve_branch_n). */
  int (*branch_n)(const el_inst *e, int i);
  /* Internal signals for .save @name[signal] and the rawfile (a machine's
   * torque and fluxes, a propeller's thrust): NULL-terminated names, and
   * their values at (t, y, y') in that order. */
  const char *const *signals;
  /* What each signal is, parallel to signals (NULL: not described): the
   * quantity and its SI unit, for plot axes ("torque", "N·m") and the
   * element reference; unit "" for a dimensionless ratio. */
  const el_signal_unit *signal_units;
  void (*signal_values)(el_inst *e, const ckt_eval *ev, double *out);
  void (*destroy)(el_inst *e);      /* free what parse allocated */
  /* Optional: overwrite, in y (size n+1, y[0] = ground), the element's
   * ALGEBRAIC unknowns that are explicit functions of its differential ones
   * (a rotor-frame machine's phase currents, a controller's duty outputs).
   * The transient solver calls it on IDA's predicted state before each
   * Newton solve: a polynomial predictor extrapolates quantities that turn
   * at the supply frequency badly over long steps, and their products (an
   * averaged H-bridge's dc current d i) then linearize badly.  Returns 1
   * if what it wrote turns with a frame angle (a rotor-frame machine: the
   * predictor is then worth its cost), 0 if it only follows (a controller's
   * duties) or wrote nothing. */
  int (*predict)(el_inst *e, double t, double *y);
  /* The element's terminal nodes for the pre-run topology checks
   * (src/analysis/checks.c): up to EL_MAX_TERMINALS nodes, and for each
   * a kind: 'r' conductive (R, D, S: a diode or switch that is off still
   * conducts gmin/ROFF), 'c' capacitive, 'l' inductive, 'v' a voltage-source
   * branch (V, E and H outputs), 'i' a current source (I, F and G outputs),
   * 's' sensing only (control inputs).  Returns the count.  NULL: the
   * element is taken as conductive between all its nodes and ground (so a
   * behavioral device never causes a false error). */
  int (*terminals)(const el_inst *e, int *nodes, char *kinds);
  /* Dynamic-phasor network (src/analysis/phasor.c).  phasor_ok: the kind
   * has an envelope form (R, L, C, V) and may sit anywhere in the ac
   * network, which spreads through it.  phasor_ports: a boundary device
   * (a synchronous machine's stator, a diode bridge's ac side) writes its
   * ac terminals into nodes and returns their count; the network starts at
   * them and does not spread past them.  A SIN source at the network
   * frequency w0 (rad/s) also starts it (its nodes). */
  int phasor_ok;
  int (*phasor_ports)(const el_inst *e, double w0, int *nodes);
  /* phasor_follow: the ports do not start the network; they join it (all of
   * them) when it reaches one of them from elsewhere (an averaged H-bridge
   * whose duty is a SIN at w0: its ac side follows; one driven by a
   * controller stays instantaneous). */
  int phasor_follow;
  /* The longest step that still samples the element's own waveform (a SIN
   * source: a sixteenth of its period), or 0.  A source that only an off
   * diode or switch sees is in no error test: with longer steps its peaks
   * fall between step ends and the diode never turns on (an envelope
   * detector).  TR-BDF2 caps its step ladder with the smallest hint. */
  double (*step_hint)(const el_inst *e);
  /* .ac (src/analysis/ac.c): the complex right-hand side of its AC
   * excitation, b[rows[i]] += re[i] + j im[i] in G dy + jwC dy = b;
   * returns the count (<= 4), 0 when the element has none. */
  int (*ac_excite)(const el_inst *e, int *rows, double *re, double *im);
  /* .ac at a transient state (.options ac_at): an element whose states are
   * integrated in a frame that does not make its steady state constant (a
   * rotor-frame machine: the fundamental plane turns at the slip frequency
   * there) rewrites yp (size n+1, yp[0] ground) to the same instant seen in
   * the frame where that state is constant (its frame angle's derivative
   * and the frame states' derivatives), so that the linearization is the
   * time-invariant one.  Its rows hold for any frame trajectory, so this
   * is a change of coordinates, not of the model.  Returns 1 if it wrote. */
  int (*steady_frame)(const el_inst *e, const double *y, double *yp);
};

/* Registry.  SPICE letters map to one kind each; behavioral devices are N
 * cards, "Nname n1 ... nk model [k=v ...]" with ".model model TYPE (...)",
 * and TYPE picks the kind (el_lookup_card). */
const el_ops *el_lookup(char letter);
const el_ops *el_lookup_model_type(const char *type);
/* The kind for a flattened card; NULL (and an error in d) if none. */
const el_ops *el_lookup_card(const nl_card *c, const nl_deck *deck, diag *d);
int el_count(void);
const el_ops *el_at(int i);
/* nl_shape_fn for the front end. */
int el_card_shape(void *ctx, char letter, const nl_card *card, int *n_nodes,
                  int *n_refs);

/* --- card-reading helpers (el_card.c) --------------------------------- */
int el_err(el_build *b, int tok, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* The location of token i (or the card when out of range). */
const nl_loc *el_tok_loc(el_build *b, int i);
/* Read the next token as a node name; returns the node index or -1. */
int el_read_node(el_build *b, int *node);
/* Read the next token as an element name (reference), returns its text. */
int el_read_ref(el_build *b, const char **name);
/* Read a required number (next token). */
int el_read_number(el_build *b, const char *what, double *v);
/* If the next token is a number, read it and return 1; else return 0. */
int el_maybe_number(el_build *b, double *v);
/* Next token is the word w (case-insensitive)? then consume it and return 1. */
int el_accept_word(el_build *b, const char *w);
/* Parse the remaining tokens as key=value pairs against the table into
 * the instance `base` (defaults applied first).  Unknown keys are errors. */
int el_read_params(el_build *b, void *base, const el_param *table);
/* The same, also accepting "key = word" for the keys listed in words
 * (NULL-terminated by name == NULL); a word not in the list is an error
 * that lists them. */
int el_read_params_w(el_build *b, void *base, const el_param *table, const el_words *words);
/* Apply table defaults to base. */
void el_param_defaults(void *base, const el_param *table);
/* Read "key = number" at b->pos: 1 if read, 0 at end of card, -1 error. */
int el_read_kv(el_build *b, const char **key, double *val);
/* Error unless every token has been read. */
int el_expect_end(el_build *b);
/* N cards: read exactly n node tokens, then the model name (of this kind's
 * model type); *m gets the model.  The error names the expected nodes. */
int el_read_device_head(el_build *b, int *nodes, int n, const char *node_names,
                        const nl_model **m);
/* Look up a .model of the given type for the model-name token just read. */
const nl_model *el_read_model(el_build *b, const char *type);
/* Copy model params into base through table.  For ipsim's own model types a
 * key the table lacks is an error at the model's line (a typo such as
 * fsw= for fc= would otherwise run at the default); -1 then. */
int el_model_params(el_build *b, const nl_model *m, void *base, const el_param *table);
/* The same, with the kind's word lists: "mode=unipolar" in a .model as on a
 * card; a word for any other parameter is an error (-1). */
int el_model_params_w(el_build *b, const nl_model *m, void *base, const el_param *table,
                      const el_words *words);
/* The same for a SPICE model type (d, sw): a key the table lacks but that
 * ngspice knows (spice_known, NULL-terminated) is accepted with a warning
 * that it is not modelled; one that neither knows is an error. */
int el_model_params_spice(el_build *b, const nl_model *m, void *base, const el_param *table,
                          const char *const *spice_known);

/* Upper bounds of el_need_param (resistances, ratings) and el_inductance:
 * far beyond any machine (a 1 MW machine has ohms and henries of order 1),
 * close enough to catch 1e30 typos before they reach the solver. */
#define EL_PARAM_MAX 1e9
#define EL_INDUCTANCE_MAX 1e6

/* Where parameter key was written: the instance's token, else the model's
 * parameter (m may be NULL), else the card. */
const nl_loc *el_param_loc(el_build *b, const nl_model *m, const char *key);
/* A required parameter v (NAN = not given): an error at the card when
 * missing, at the parameter when negative (or zero unless allow_zero). */
int el_need_param(el_build *b, const nl_model *m, const char *key, double v, int allow_zero);
/* An inductance given either as a reactance x at angular frequency w (key xk)
 * or in henries l (key lk): both given, neither (when required), or not
 * positive is an error; neither and not required gives *out = NAN. */
int el_inductance(el_build *b, const nl_model *m, const char *xk, double x, const char *lk,
                  double l, double w, int required, double *out);
/* Whether another card of the deck names node `name` (a machine's shaft
 * left unconnected is an error before the solver sees a singular matrix). */
int el_node_on_other_card(el_build *b, const char *name);

/* The branch-current unknown of element `name` (a V, L, E or H), for the
 * current-controlled sources; errors name e's card. */
int el_resolve_branch(ckt *k, const el_inst *e, const char *name, int *branch);
/* The current unknown of winding i (0-based) of element `name` (through its
 * branch_n op, or its branch op for i == 0); errors name e's card. */
int el_resolve_branch_n(ckt *k, const el_inst *e, const char *name, int i, int *branch);
/* The PWL diode line (diode.c): forward drop *vf and on resistance *ron
 * from IS, N, RS, INOM (the tangent at INOM), or VON / RON when not NaN. */
void el_diode_line(double is, double n, double rs, double inom, double von, double ron_set,
                   double *vf, double *ron);
/* A name written on e's card, as seen from e's subcircuit instance: for
 * e = "x1.x2.nctl" and name "nm", "x1.x2.nm" if that element exists (the
 * flattener renames nodes and element references, not word-valued
 * parameters), else name itself.  buf holds the result when prefixed. */
const char *el_local_name(ckt *k, const el_inst *e, const char *name, char *buf, size_t n);
/* malloc'ed copy of s (NULL when out of memory). */
char *el_strdup(const char *s);

/* Inline accessors used by residual/jacobian code. */
#define EL_V(ev, i) ((ev)->y[(i)])
#define EL_VP(ev, i) ((ev)->yp[(i)])

#endif
