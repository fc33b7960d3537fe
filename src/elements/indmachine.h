/* indmachine.h — what other parts need from the induction machine
 * (indmachine.c): its parameters for a controller that names the machine
 * (IFOC: slip gain rr/Lr, flux Lm, poles, phases), and the steady-state
 * start for the analysis (run.c). */
#ifndef IPSIM_INDMACHINE_H
#define IPSIM_INDMACHINE_H

#include "el.h"

extern const el_ops el_indmachine;

/* Per-phase equivalent-circuit parameters, SI (inductances in H, the
 * reactances of the card converted at the model's f). */
typedef struct el_im_data {
  int m;        /* phases */
  double poles; /* wr = poles/2 * wm */
  double rs, rr, lls, llr, lm;
  double f; /* the model's f (Hz) */
} el_im_data;

/* 1 if e is an induction machine integrated in the rotor frame (frame=),
 * 0 if in the stationary frame, -1 if e is not an induction machine. */
int el_indmachine_rotor(const el_inst *e);

/* 0 and *out filled if e is an induction machine, else -1. */
int el_indmachine_data(const el_inst *e, el_im_data *out);

/* init=1: the unknowns of the steady-state start and their values (up to
 * 17 = 15 phases + 2 rotor fluxes); returns the count, 0 without init. */
int el_indmachine_ic(const el_inst *e, int *unknown, double *value);

#endif
