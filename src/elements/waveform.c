/* waveform.c — DC, SIN, PULSE, PWL and EXP source functions with SPICE3
 * defaults, and their corners as breakpoints (a corner is where the source's
 * derivative jumps; the integrator must stop there rather than step over). */
#include "waveform.h"

#include <stdlib.h>
#include <string.h>

/* After PWL(...): `r=t` (repeat from the point at time t) and `td=t`
 * (delay), in any order, as ngspice 39 takes them. */
static int pwl_options(waveform *w, el_build *b) {
  const nl_card *c = b->card;
  while (b->pos + 2 < c->ntok && c->tok[b->pos].kind == NL_WORD &&
         c->tok[b->pos + 1].kind == NL_EQUALS &&
         (!strcmp(c->tok[b->pos].text, "r") || !strcmp(c->tok[b->pos].text, "td"))) {
    int at = b->pos;
    const nl_tok *v = &c->tok[b->pos + 2];
    if (v->kind != NL_NUMBER) return el_err(b, b->pos + 2, "expected a number for PWL %s=", c->tok[at].text);
    b->pos += 3;
    if (c->tok[at].text[0] == 't') {
      w->pwl_td = v->num;
      continue;
    }
    int i = 0;
    while (i < w->npwl && w->pwl[2 * i] != v->num) i++;
    if (i >= w->npwl - 1)
      return el_err(b, at + 2, "PWL r=%g must be one of the table's times before the last", v->num);
    w->pwl_ri = i;
  }
  return 0;
}

static const char *const kind_names[] = {"dc", "sin", "pulse", "pwl", "exp"};

/* Read up to max numbers after a function keyword, with or without
 * parentheses and commas. Returns the count or -1. */
static int read_args(el_build *b, double *out, int max, int *nout, double **grow) {
  int paren = 0, n = 0, cap = max;
  const nl_card *c = b->card;
  if (b->pos < c->ntok && c->tok[b->pos].kind == NL_LPAREN) {
    paren = 1;
    b->pos++;
  }
  for (;;) {
    if (b->pos >= c->ntok) {
      if (paren) return el_err(b, -1, "missing ')'");
      break;
    }
    const nl_tok *t = &c->tok[b->pos];
    if (t->kind == NL_COMMA) {
      b->pos++;
      continue;
    }
    if (paren && t->kind == NL_RPAREN) {
      b->pos++;
      break;
    }
    if (t->kind != NL_NUMBER) {
      if (paren) return el_err(b, b->pos, "expected a number in source function");
      break;
    }
    if (n == cap) {
      if (!grow) return el_err(b, b->pos, "too many arguments (at most %d)", max);
      cap = cap ? cap * 2 : 16;
      double *g = realloc(*grow, (size_t)cap * sizeof *g);
      if (!g) return el_err(b, b->pos, "out of memory");
      *grow = g;
    }
    (grow ? *grow : out)[n++] = t->num;
    b->pos++;
  }
  *nout = n;
  return 0;
}

int wf_parse(waveform *w, el_build *b, double tstep, double tstop) {
  memset(w, 0, sizeof *w);
  w->kind = WF_DC;
  const nl_card *c = b->card;
  if (tstep <= 0) tstep = tstop > 0 ? tstop / 50 : 1e-6;
  if (tstop <= 0) tstop = 1.0;
  while (b->pos < c->ntok) {
    const nl_tok *t = &c->tok[b->pos];
    int start = b->pos, n = 0;
    if (t->kind == NL_NUMBER) {
      w->dc = t->num;
      b->pos++;
      continue;
    }
    if (t->kind != NL_WORD) return el_err(b, b->pos, "unexpected token in source");
    if (w->kind != WF_DC && strcmp(t->text, "dc") && strcmp(t->text, "ac"))
      return el_err(b, b->pos, "a second source function (the first was %s)", kind_names[w->kind]);
    b->pos++;
    if (!strcmp(t->text, "dc")) {
      if (el_read_number(b, "dc value", &w->dc)) return -1;
    } else if (!strcmp(t->text, "ac")) {
      /* small-signal amplitude and phase of .ac (SPICE: AC alone is 1, 0) */
      w->has_ac = 1;
      w->ac_mag = 1.0;
      w->ac_phase = 0.0;
      if (el_maybe_number(b, &w->ac_mag)) el_maybe_number(b, &w->ac_phase);
    } else if (!strcmp(t->text, "sin")) {
      double a[8] = {0, 0, 1.0 / tstop, 0, 0, 0, 0, 0};
      if (read_args(b, a, 8, &n, NULL)) return -1;
      if (n < 2) return el_err(b, start, "SIN needs at least vo and va");
      if (n > 6)
        diag_warn(b->d, el_tok_loc(b, start), "%s: SIN takes vo va freq td theta phase; the "
                  "%d further argument%s ignored, as ngspice 39 does", b->card->name, n - 6,
                  n == 7 ? " is" : "s are");
      w->kind = WF_SIN;
      memcpy(w->p, a, 6 * sizeof a[0]);
      if (n < 3 || a[2] == 0) w->p[2] = 1.0 / tstop;
    } else if (!strcmp(t->text, "pulse")) {
      double a[8] = {0, 0, 0, tstep, tstep, tstop, tstop, 0};
      double got[8];
      if (read_args(b, got, 8, &n, NULL)) return -1;
      if (n < 2) return el_err(b, start, "PULSE needs at least v1 and v2");
      for (int i = 0; i < n; i++) a[i] = got[i];
      if (a[3] <= 0) a[3] = tstep;
      if (a[4] <= 0) a[4] = tstep;
      if (n < 6 || a[5] <= 0) a[5] = tstop;
      if (n < 7 || a[6] <= 0) a[6] = tstop;
      if (a[7] < 0) return el_err(b, start, "PULSE's number of pulses must not be negative");
      a[7] = floor(a[7]);
      /* As ngspice: the period stays per even when tr + pw + tf is longer
       * (the pulse is cut by the next period).  Say so: the usual cause is
       * a triangle carrier written with pw = 0, which SPICE reads as "pw not
       * given" = tstop. */
      if (a[3] + a[4] + a[5] > a[6] * (1 + 1e-3)) /* ngspice decks add a 1 ps plateau */
        diag_warn(b->d, el_tok_loc(b, start),
                  "%s: PULSE tr + pw + tf = %g s is longer than the period %g s: each pulse is cut "
                  "at the next period, as in ngspice (a triangle carrier needs pw > 0, e.g. 1p: "
                  "pw = 0 means pw = tstop)",
                  b->card->name, a[3] + a[4] + a[5], a[6]);
      w->kind = WF_PULSE;
      memcpy(w->p, a, sizeof a);
    } else if (!strcmp(t->text, "pwl")) {
      double *v = NULL;
      if (read_args(b, NULL, 0, &n, &v)) {
        free(v);
        return -1;
      }
      if (n < 2 || n % 2) {
        free(v);
        return el_err(b, start, "PWL needs time-value pairs");
      }
      for (int i = 2; i < n; i += 2)
        if (v[i] < v[i - 2]) {
          free(v);
          return el_err(b, start, "PWL times must not decrease");
        }
      w->kind = WF_PWL;
      w->pwl = v;
      w->npwl = n / 2;
      w->pwl_ri = -1;
      if (pwl_options(w, b)) return -1;
    } else if (!strcmp(t->text, "exp")) {
      double a[6] = {0, 0, 0, tstep, 0, tstep}, got[6];
      if (read_args(b, got, 6, &n, NULL)) return -1;
      if (n < 2) return el_err(b, start, "EXP needs at least v1 and v2");
      for (int i = 0; i < n; i++) a[i] = got[i];
      if (n < 4 || a[3] <= 0) a[3] = tstep;
      if (n < 5) a[4] = a[2] + tstep;
      if (n < 6 || a[5] <= 0) a[5] = tstep;
      w->kind = WF_EXP;
      memcpy(w->p, a, sizeof a);
    } else {
      return el_err(b, start, "unknown source specification");
    }
  }
  return 0;
}

/* The PWL segment of t, by bisection: the smallest i >= 1 with t <= t_i
 * (a source with 20,000 points is evaluated at every residual). */
static int pwl_segment(const waveform *w, double t) {
  int lo = 1, hi = w->npwl - 1;
  while (lo < hi) {
    int mid = (lo + hi) / 2;
    if (t <= w->pwl[2 * mid]) hi = mid;
    else lo = mid + 1;
  }
  return lo;
}

double wf_eval(const waveform *w, double t) {
  const double *p = w->p;
  switch (w->kind) {
  case WF_DC:
    return w->dc;
  case WF_SIN: {
    double ph = p[5] * M_PI / 180.0;
    if (t <= p[3]) return p[0] + p[1] * sin(ph);
    double tt = t - p[3];
    return p[0] + p[1] * exp(-tt * p[4]) * sin(2 * M_PI * p[2] * tt + ph);
  }
  case WF_PULSE: {
    if (t <= p[2]) return p[0];
    if (p[7] > 0 && t - p[2] >= p[7] * p[6]) return p[0]; /* after np pulses */
    double tt = fmod(t - p[2], p[6]);
    if (tt < p[3]) return p[0] + (p[1] - p[0]) * tt / p[3];
    if (tt < p[3] + p[5]) return p[1];
    if (tt < p[3] + p[5] + p[4]) return p[1] + (p[0] - p[1]) * (tt - p[3] - p[5]) / p[4];
    return p[0];
  }
  case WF_PWL: {
    const double *v = w->pwl;
    int n = w->npwl;
    t -= w->pwl_td;
    if (t <= v[0]) return v[1];
    if (t >= v[2 * n - 2] && w->pwl_ri >= 0 && v[2 * n - 2] > v[2 * w->pwl_ri]) {
      double r = v[2 * w->pwl_ri], per = v[2 * n - 2] - r; /* repeats from r */
      t = r + fmod(t - r, per);
    }
    if (t >= v[2 * n - 2]) return v[2 * n - 1];
    int i = pwl_segment(w, t); /* v[2i-2] < t <= v[2i] */
    double t0 = v[2 * i - 2], t1 = v[2 * i];
    if (t1 <= t0) return v[2 * i + 1];
    return v[2 * i - 1] + (v[2 * i + 1] - v[2 * i - 1]) * (t - t0) / (t1 - t0);
  }
  case WF_EXP: {
    double v = p[0];
    if (t > p[2]) v += (p[1] - p[0]) * (1 - exp(-(t - p[2]) / p[3]));
    if (t > p[4]) v += (p[0] - p[1]) * (1 - exp(-(t - p[4]) / p[5]));
    return v;
  }
  }
  return 0.0;
}

void wf_envelope(const waveform *w, double t, double w0, double *re, double *im) {
  const double *p = w->p;
  double c = cos(w0 * t), s = sin(w0 * t);
  if (w->kind == WF_SIN && t >= p[3]) {
    /* vo + va e^{-theta tt} sin(2 pi f tt + ph) = Re{(vo e^{-j w0 t} + va e^{-theta tt}
     * (-j) e^{j (2 pi f tt + ph - w0 t)}) e^{j w0 t}}, tt = t - td */
    double tt = t - p[3], a = 2 * M_PI * p[2] * tt + p[5] * M_PI / 180.0 - w0 * t;
    double m = p[1] * exp(-tt * p[4]);
    *re = p[0] * c + m * sin(a);
    *im = -p[0] * s - m * cos(a);
    return;
  }
  /* any other waveform: the exact (if turning) envelope v(t) e^{-j w0 t} */
  double v = wf_eval(w, t);
  *re = v * c;
  *im = -v * s;
}

/* A corner counts as "after t" only if it is clearly later: IDA returns
 * exactly at a stop time, and we must not stop there twice. */
static int later(double tb, double t) { return tb > t + 1e-13 * (1.0 + fabs(t)); }

double wf_next_break(const waveform *w, double t) {
  const double *p = w->p;
  switch (w->kind) {
  case WF_DC:
    return INFINITY;
  case WF_SIN:
    return later(p[3], t) && p[3] > 0 ? p[3] : INFINITY;
  case WF_PULSE: {
    if (later(p[2], t)) return p[2];
    double per = p[6];
    double off[4] = {0, p[3], p[3] + p[5], p[3] + p[5] + p[4]};
    double k = floor((t - p[2]) / per);
    for (int j = 0; j < 3; j++, k += 1.0)
      for (int i = 0; i < 4; i++) {
        if (p[7] > 0 && k >= p[7]) return INFINITY; /* the np pulses are over */
        double tb = p[2] + k * per + off[i];
        if (later(tb, t)) return tb;
      }
    return INFINITY;
  }
  case WF_PWL: {
    const double *v = w->pwl, td = w->pwl_td;
    int n = w->npwl;
    if (n < 2 || t < v[0] + td) return later(v[0] + td, t) ? v[0] + td : INFINITY;
    if (t - td < v[2 * n - 2])
      for (int i = pwl_segment(w, t - td); i < n; i++)
        if (later(v[2 * i] + td, t)) return v[2 * i] + td;
    if (w->pwl_ri < 0 || !(v[2 * n - 2] > v[2 * w->pwl_ri])) return INFINITY;
    /* the repeated part: corners at td + r + k per + (t_i - r) */
    double r = v[2 * w->pwl_ri], per = v[2 * n - 2] - r;
    double k = floor((t - td - r) / per);
    if (k < 0) k = 0;
    for (int j = 0; j < 3; j++, k += 1.0)
      for (int i = w->pwl_ri; i < n; i++) {
        double tb = td + r + k * per + (v[2 * i] - r);
        if (later(tb, t)) return tb;
      }
    return INFINITY;
  }
  case WF_EXP:
    if (later(p[2], t)) return p[2];
    if (later(p[4], t)) return p[4];
    return INFINITY;
  }
  return INFINITY;
}

void wf_free(waveform *w) {
  free(w->pwl);
  w->pwl = NULL;
}

void wf_ac(const waveform *w, double *re, double *im) {
  double ph = w->ac_phase * M_PI / 180.0;
  *re = w->has_ac ? w->ac_mag * cos(ph) : 0.0;
  *im = w->has_ac ? w->ac_mag * sin(ph) : 0.0;
}

double wf_step_hint(const waveform *w) {
  if (w->kind != WF_SIN || !(w->p[2] > 0)) return 0.0;
  return 1.0 / (16.0 * w->p[2]);
}
