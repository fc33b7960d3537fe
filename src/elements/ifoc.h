/* ifoc.h — shared by ifoc.c (the element: card, unknowns, stamps, signals)
 * and ifoc_law.c (the control law of Figs. 2 and 3 of the seed paper as a
 * pure function of the controller's local unknowns).
 *
 * Local unknowns (the law sees only these; ifoc.c maps them to the circuit):
 *   inputs   TC (torque command node), WM (shaft speed node), the three
 *            dc links' + and - nodes, the 15 sensed machine phase currents;
 *   states   the per-rail torque-limiter outputs, the per-rail filtered dc
 *            voltages, the 6 filtered current errors and 6 PI integrators
 *            of the x/y/z regulators (q and d axes), the 9 zero-sequence /
 *            second-plane filters (0, alpha, beta per rail) and theta_e
 *            itself (rad, an "angle" unknown: it grows without bound);
 *   outputs  the 15 duty nodes (voltage-source outputs, one branch each).
 */
#ifndef IPSIM_IFOC_H
#define IPSIM_IFOC_H

#define IFOC_RAILS 3
#define IFOC_PPR 5 /* phases per rail */
#define IFOC_PHASES (IFOC_RAILS * IFOC_PPR)

/* local unknown indices */
enum {
  IF_TC,
  IF_WM,
  IF_VP,                          /* + 3: vdc1p vdc2p vdc3p */
  IF_VN = IF_VP + IFOC_RAILS,     /* + 3 */
  IF_I = IF_VN + IFOC_RAILS,      /* + 15 sensed phase currents */
  IF_NIN = IF_I + IFOC_PHASES,    /* number of inputs */
  IF_TH = IF_NIN,                 /* + 3 torque-limiter outputs (N m) */
  IF_VF = IF_TH + IFOC_RAILS,     /* + 3 filtered dc voltages minus vdcb (V) */
  IF_EF = IF_VF + IFOC_RAILS,     /* + 6 filtered errors: xq yq zq xd yd zd (A) */
  IF_XI = IF_EF + 6,              /* + 6 integrators, same order (V) */
  IF_Z0 = IF_XI + 6,              /* + 9: rail j's 0, alpha, beta filters (A) */
  IF_TE = IF_Z0 + 3 * IFOC_RAILS, /* theta_e (rad) */
  IF_NX                           /* inputs + states */
};
#define IF_NS (IF_NX - IF_NIN) /* number of states */

typedef struct ifoc_par {
  /* Table III */
  double tlim, tslew, k, tau, vdcb, islim;
  double kpx, kix, taux, kpy, kiy, tauy, kpz, kiz, tauz, k0, tau0, lambda;
  /* the controller's estimates of the machine (Table II) */
  double rs, rr, lls, llr, lm, poles;
  /* reconstruction choices */
  double ks, vdcmin;
  double tinit; /* the limiter outputs' start (total N m): states are deviations */
  double ton;   /* the controller is off (states held, duties 0) until t = ton */
  double en1, en2, en3;
} ifoc_par;

/* Everything the law computes at one point. */
typedef struct ifoc_out {
  double f[IF_NS];    /* state rows: tau_i x_i' = f_i(x) */
  double duty[IFOC_PHASES];
  /* signals */
  double tstar[IFOC_RAILS], that[IFOC_RAILS], tei[IFOC_RAILS];
  double iqref[IFOC_RAILS], idref[IFOC_RAILS], iq[IFOC_RAILS], id[IFOC_RAILS];
  double err[6], vxyz[6], ws, we, te_est, c, s, vdcf[IFOC_RAILS];
  double i0ab[3 * IFOC_RAILS];
} ifoc_out;

/* Derived constants (ifoc_prepare). */
typedef struct ifoc_law {
  ifoc_par p;
  int en[IFOC_RAILS], nen;
  double Lr, sLs, kt;   /* Lr = llr + lm, sigma*Ls, torque per (flux * iqs) of one rail */
  double cphi[IFOC_PHASES], sphi[IFOC_PHASES]; /* phase k's axis angle */
  double c3[IFOC_PPR], s3[IFOC_PPR];           /* second plane: 3 psi_i */
  double tauv[IF_NS];   /* x' coefficient of each state row */
  double th0[IFOC_RAILS]; /* limiter outputs at the start (tinit split) */
  int pattern;          /* 1: no limits or floors (ifoc.c's structural pattern) */
} ifoc_law;

/* Fill the derived constants from L->p (and L->en). */
void ifoc_prepare(ifoc_law *L);
/* The law at local unknowns x (size IF_NX). */
void ifoc_eval(const ifoc_law *L, const double *x, ifoc_out *o);

#endif
