/* ckt.h — the assembled circuit: unknowns, elements, sparsity pattern, and
 * the evaluation of F(t, y, y') and its Jacobian pieces.
 *
 * Unknowns are numbered 1..n; index 0 is ground (and the "trash" row/column:
 * an element that stamps into row or column 0 writes into a scratch cell, so
 * element code never branches on ground).  Each unknown is a node voltage,
 * a branch current (V sources, inductors, E, H), or an internal state
 * (capacitor voltage, machine flux ...), and is differential (its y' appears
 * in F) or algebraic.
 *
 * The Jacobian pattern is declared by the elements at setup (ckt_entry) and
 * compressed once to CSC; it holds the entries of every switch state, so it
 * never changes with topology.  Values live in two arrays, G = dF/dy and
 * C = dF/dy', indexed by *slot* (1-based CSC position; slot 0 = trash).
 * IDA's iteration matrix is G + cj*C; the consistent-initialization matrix
 * takes column j from C if unknown j is differential, from G otherwise.
 */
#ifndef IPSIM_CKT_H
#define IPSIM_CKT_H

#include <stddef.h>

#include "../util/diag.h"
#include "../util/strmap.h"

typedef struct el_inst el_inst;

typedef enum ckt_unk_kind { CKT_NODE, CKT_BRANCH, CKT_STATE } ckt_unk_kind;

typedef struct ckt_unknown {
  char *name;         /* node name ("n1", "x1.n3") or owner name ("l1", "c2") */
  ckt_unk_kind kind;
  int differential;   /* 1 if y' of this unknown appears in F */
  /* "voltage", "current" or "angle" (rad, unbounded: its error is measured
   * against 1 rad, not its value; sol_tran.c ewt_fn): tolerances, output */
  const char *quantity;
  /* Typical magnitude (0 = unknown).  An unknown that is a deviation from an
   * operating point (a machine started at steady state) is ~0 while the
   * quantity it stands for is kA: the solver's absolute-tolerance floor is
   * 1e-6 of max(largest value so far, scale), see sol_tran.c. */
  double scale;
  /* > 0: another unknown whose largest magnitude so far also floors this
   * one's absolute tolerance (AUTO_ATOL of it, sol_tran.c): a quantity that
   * sits near zero in balance (a machine's harmonic-plane current) but
   * belongs to a kA winding gets that winding's tolerance, not a millionth
   * of its own rounding noise. */
  int tol_ref;
  /* Dynamic-phasor network (.options phasor=F, see src/analysis/phasor.c):
   * the unknown of a 60 Hz network quantity is the real part of its complex
   * envelope X, x(t) = Re{X e^{j w0 t}}; im > 0 is the unknown of its
   * imaginary part, im < 0 marks that imaginary part itself (-im = the real
   * one's index); 0: an ordinary (instantaneous) unknown. */
  int im;
  /* Held at d/dt = 0 in the phasor network's initial solve (its envelopes
   * start at the w0 steady state, see sol_tran.c). */
  int phasor_ss;
} ckt_unknown;

/* What an element sees when it evaluates: extended arrays with index 0 =
 * ground (y[0] = yp[0] = 0, F[0], G[0], C[0] are scratch). */
typedef struct ckt_eval {
  double t;
  const double *y, *yp; /* size n+1 */
  double *F;            /* size n+1, residual being accumulated */
  double *G, *C;        /* size nnz+1, Jacobian values being accumulated */
  double gmin;          /* conductance floor for off devices */
  double tau_reg;       /* regularization time constant of C and L (see capacitor.c) */
} ckt_eval;

typedef struct ckt_entry_req {
  int row, col;
  int *where; /* element's slot variable, written after compression */
} ckt_entry_req;

typedef struct ckt {
  diag *d;
  int n;               /* number of unknowns (ground excluded) */
  int cap;
  ckt_unknown *unk;    /* [0..n], unk[0] = ground */

  el_inst **el;
  int nel, elcap;
  strmap node_index;   /* node name -> unknown index */
  strmap el_index;     /* element name -> index in el */

  int nroots;          /* total root functions of all elements */

  /* pattern: requests during setup, CSC after ckt_compress */
  ckt_entry_req *req;
  int nreq, reqcap;
  int req_oom;         /* an entry request could not be stored */
  const void **warned; /* models already warned about (el_model_params) */
  int nwarned;
  int nnz;
  long *colptr;        /* size n+1, 0-based CSC over unknowns 1..n */
  long *rowind;        /* size nnz */
  double *G, *C;       /* size nnz+1 (slot 0 = scratch) */
  /* The nonlinear elements' part of G and C at the last ckt_jacobian
   * (ckt_jacobian_pwl); nl_valid = 0 until then, and after a nonlinear
   * element's own switching state changed (ckt_settle). */
  double *Gnl, *Cnl;
  int nl_valid;
  int *diag;           /* size n+1: slot of the diagonal entry of each unknown */
  int nonlinear;       /* some element's Jacobian depends on y */

  /* work buffers for evaluation */
  double *yx, *ypx, *Fx; /* size n+1 */
  double gmin;
  double tau_reg;      /* 1e-12 s */
  double phasor_w;     /* > 0: the ac network is solved as dynamic phasors at
                          this angular frequency (rad/s); see phasor.c */
  long nres, njac;     /* evaluation counters */
} ckt;

ckt *ckt_new(diag *d);
void ckt_free(ckt *k);

/* Node index for a name, creating the node if new; "0" is ground (0). */
int ckt_node(ckt *k, const char *name);
/* Existing node index or -1. */
int ckt_find_node(const ckt *k, const char *name);
/* A new branch-current or state unknown owned by element `owner`. */
int ckt_add_unknown(ckt *k, const char *owner, ckt_unk_kind kind, int differential,
                    const char *quantity);
int ckt_add_element(ckt *k, el_inst *e);
/* Phasor network: the imaginary-part unknown of unknown i (a node of the ac
 * network, or an envelope branch/state made by ckt_add_unknown_pair); 0 for
 * ground and for every unknown outside the ac network. */
static inline int ckt_im(const ckt *k, int i) { return i > 0 && k->unk[i].im > 0 ? k->unk[i].im : 0; }
/* A complex envelope unknown: two unknowns "<owner>" (real part, returned)
 * and "<owner>#im", both of this kind; phasor_ss set on both when
 * differential (the initial solve starts them at the w0 steady state). */
int ckt_add_unknown_pair(ckt *k, const char *owner, ckt_unk_kind kind, int differential,
                         const char *quantity);
/* Give node i its imaginary-part partner node "<name>#im" (phasor.c). */
int ckt_make_phasor_node(ckt *k, int i);
/* The instantaneous value Re{(re + j im) e^{j w0 t}} of a complex envelope. */
static inline double ckt_envelope_at(double re, double im, double c, double s) {
  return re * c - im * s;
}
el_inst *ckt_find_element(const ckt *k, const char *name);

/* Declare Jacobian entry (row, col); *where receives its slot after
 * ckt_compress (0 if row or col is ground). */
void ckt_entry(ckt *k, int row, int col, int *where);
/* Build the CSC pattern (adds every diagonal), write all slots. */
int ckt_compress(ckt *k);

/* F(t, y, y') into F (size n, no ground). */
void ckt_residual(ckt *k, double t, const double *y, const double *yp, double *F);
/* dF/dy and dF/dy' into k->G and k->C at (t, y, y'). */
void ckt_jacobian(ckt *k, double t, const double *y, const double *yp);
/* Every element's predict op (el.h) on y (0-based, size n); returns the
 * sum of their results (elements whose prediction turns with a frame). */
int ckt_predict(ckt *k, double t, double *y);
/* G, C with only the elements whose Jacobian does not depend on y (linear
 * and piecewise-linear ones: their switching states) evaluated, the
 * nonlinear ones' part taken from the last ckt_jacobian.  Returns 0, or -1
 * (nothing done) when there is no valid nonlinear part (nl_valid). */
int ckt_jacobian_pwl(ckt *k, double t, const double *y, const double *yp);
/* Root functions of all elements into g (size nroots). */
void ckt_roots(ckt *k, double t, const double *y, const double *yp, double *g);
/* Let every switching element pick the state consistent with (t, y, y').
 * Returns the number of elements that changed state.  lock (size nel, or
 * NULL): elements with lock[i] == 2 keep their state; every element that
 * changes gets lock[i] = 1. */
int ckt_settle(ckt *k, double t, const double *y, const double *yp, unsigned char *lock);
/* Element e's internal signals at (t, y, y') into out (see el_ops.signals). */
void ckt_element_signals(ckt *k, el_inst *e, double t, const double *y, const double *yp,
                         double *out);
/* Earliest breakpoint of any element strictly after t (INFINITY if none);
 * *t_loud (if not NULL) gets the earliest of those whose corners reach a
 * differential unknown (see ckt_mark_quiet_breaks). */
double ckt_next_break(ckt *k, double t, double *t_loud);
/* The smallest positive step_hint of the elements (el.h), INFINITY if none. */
double ckt_step_hint(const ckt *k);
/* Mark the sources whose corners cannot reach a differential unknown. */
void ckt_mark_quiet_breaks(ckt *k);

#endif
