/* waveform.h — independent-source waveforms shared by V and I sources:
 * DC, SIN, PULSE, PWL, EXP (SPICE3 semantics and defaults). */
#ifndef IPSIM_WAVEFORM_H
#define IPSIM_WAVEFORM_H

#include "el.h"

typedef enum wf_kind { WF_DC, WF_SIN, WF_PULSE, WF_PWL, WF_EXP } wf_kind;

typedef struct waveform {
  wf_kind kind;
  double dc;      /* DC value (also the value of a plain "V1 a b 5") */
  double p[8];    /* SIN: vo va freq td theta phase; PULSE: v1 v2 td tr tf pw per np
                     (np: number of pulses, 0 = unbounded, ngspice 39);
                     EXP: v1 v2 td1 tau1 td2 tau2 */
  int npwl;
  double *pwl;    /* t0 v0 t1 v1 ... */
  double pwl_td;  /* PWL td=: the whole table delayed */
  int pwl_ri;     /* PWL r=: index of the point the table repeats from; -1 = no repeat */
  /* small-signal excitation of .ac ("AC mag [phase]", phase in degrees) */
  int has_ac;
  double ac_mag, ac_phase;
} waveform;

/* Parse "[DC] v | SIN(...) | PULSE(...) | PWL(...) | EXP(...) [AC mag [ph]]"
 * from b->pos.  tstep/tstop give SPICE's defaults for omitted times. */
int wf_parse(waveform *w, el_build *b, double tstep, double tstop);
double wf_eval(const waveform *w, double t);
/* Its complex envelope at w0 (phasor networks): v(t) = Re{(re + j im) e^{j w0 t}}.
 * A SIN source gives its analytic form (constant at f = w0 / 2 pi), every
 * other waveform v(t) e^{-j w0 t} (exact, but turning at -w0). */
void wf_envelope(const waveform *w, double t, double w0, double *re, double *im);
/* Next corner strictly after t (INFINITY if none). */
double wf_next_break(const waveform *w, double t);
/* A sixteenth of a SIN's period (0 for the other forms and for f = 0). */
double wf_step_hint(const waveform *w);
void wf_free(waveform *w);
/* The .ac excitation as a complex amplitude (0 when the card has no AC). */
void wf_ac(const waveform *w, double *re, double *im);

#endif
