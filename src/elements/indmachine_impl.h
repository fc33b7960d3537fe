/* indmachine_impl.h — the induction machine's instance, shared by the
 * stationary-frame formulation (indmachine.c) and the rotor-frame one
 * (indmachine_rotor.c, frame=rotor).  Not for other elements: they use
 * indmachine.h. */
#ifndef IPSIM_INDMACHINE_IMPL_H
#define IPSIM_INDMACHINE_IMPL_H

#include "el.h"

#define IM_MMAX 15

typedef struct imp {
  double phases, poles, f;
  double rs, rr;
  double xls, xm, xlr; /* ohms at f */
  double lls, lm, llr; /* henries */
  double init, vinit, sinit, phinit;
  double frame; /* 0 stationary, 1 rotor (indmachine_rotor.c) */
} imp;

/* frame=rotor: unknowns and slots (indmachine_rotor.c) */
typedef struct im_rotor {
  int gI[2];              /* Iq, Id: stator qd in the frame at angle theta */
  int gh[IM_MMAX];        /* h_k: phase k's current outside the fundamental plane */
  int gv[2];              /* vqs, vds: stationary qd of the winding voltages (algebraic) */
  int gth;                /* theta, the frame angle (quantity "angle") */
  double sLs;             /* sigma Ls = Lls + Lm Llr / Lr */
  int s_kI[IM_MMAX][2], s_kth[IM_MMAX], s_kh[IM_MMAX];          /* i_k rows */
  int s_ha[IM_MMAX], s_hb[IM_MMAX], s_hv[IM_MMAX][2], s_hh[IM_MMAX]; /* h_k rows */
  int s_va[2][IM_MMAX], s_vb[2][IM_MMAX], s_vv[2];              /* vqs, vds rows */
  int s_Iv[2][2];                                               /* Iq, Id rows: vqs, vds */
  int s_Ith[2], s_II[2][2], s_Ip[2][2];                         /* ... theta, I, psi */
  int s_pp[2][2], s_pI[2], s_pth[2], s_pw[2];                   /* psi rows */
  int s_thth, s_thw;                                            /* theta row */
  /* KCL of a terminal on no other card (a floating Y neutral): its tau_reg
   * term, d i_k/dt from the states (columns Iq, Id, theta, h_k) */
  unsigned char alone[2 * IM_MMAX];
  int s_tr[2 * IM_MMAX][4];
  int s_wI[2], s_wp[2];                                         /* shaft row */
} im_rotor;

typedef struct indm {
  el_inst h;
  imp p;
  int m;
  int node[2 * IM_MMAX + 1];
  int br[IM_MMAX], gq, gd, gw;     /* phase currents, rotor fluxes, shaft */
  int gu, gv;                      /* iqs, ids up to a constant (only u', v' are used) */
  double ca[IM_MMAX], sa[IM_MMAX]; /* (2/m) cos alpha_k, (2/m) sin alpha_k */
  double c1[IM_MMAX], s1[IM_MMAX]; /* cos alpha_k, sin alpha_k */
  double Lls, Lm, Llr, Lr, hp, K, ws;
  double kr, Lmr, ar; /* Lm/Lr, Lm Llr/Lr, rr/Lr */
  double gl;          /* leak of u - iqs (see the u, v rows) */
  int nrail;          /* phases per rail (m/3 for m = 9, 15; else 0) */
  /* slots */
  int s_ak[IM_MMAX], s_bk[IM_MMAX]; /* KCL rows, column i_k */
  int s_ka[IM_MMAX], s_kb[IM_MMAX]; /* phase row, node columns */
  int s_kk[IM_MMAX];                /* phase row k, column i_k */
  int s_ku[IM_MMAX], s_kv[IM_MMAX]; /* phase row k, columns u, v */
  int s_uj[IM_MMAX], s_vj[IM_MMAX]; /* rows u, v, column i_j */
  int s_uu, s_vv;
  int s_kq[IM_MMAX], s_kd[IM_MMAX];                /* phase row k, rotor columns */
  int s_qj[IM_MMAX], s_dj[IM_MMAX], s_wj[IM_MMAX]; /* rotor q/d and shaft rows, column i_j */
  int s_qq, s_qd, s_qw, s_dq, s_dd, s_dw, s_wq, s_wd;
  int rotor;    /* frame=rotor */
  im_rotor R;
} indm;

/* frame=rotor (indmachine_rotor.c) */
int im_rotor_setup(indm *s, ckt *k, const char *name);
void im_rotor_stamp(indm *s, ckt *k);
void im_rotor_residual(indm *s, const ckt_eval *ev);
void im_rotor_jacobian(indm *s, const ckt_eval *ev);
/* the phase currents (algebraic) from the states, in y (el.h predict) */
void im_rotor_predict(const indm *s, double *y);
/* the stationary-frame iqs, ids, psiqr, psidr of the state y */
void im_rotor_stationary(const indm *s, const double *y, double *iqs, double *ids, double *psiqr,
                         double *psidr);
/* init=1: the rotor-frame unknowns at t = 0 (theta = 0: the frames agree) */
int im_rotor_ic(const indm *s, const double *iph, double iqs, double ids, double psiqr,
                double psidr, int *unknown, double *value);

#endif
