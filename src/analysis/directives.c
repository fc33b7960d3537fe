/* directives.c — .tran, .options, .ic, .save/.probe and the directives that
 * ipsim accepts but does not act on (each with a warning, never silently). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis.h"

static char *dup(const char *s) {
  size_t n = strlen(s) + 1;
  char *p = malloc(n);
  if (p) memcpy(p, s, n);
  return p;
}

static int tok_err(diag *d, const nl_directive *dv, int i, const char *msg) {
  if (i < dv->ntok)
    return diag_error(d, &dv->tok[i].loc, ".%s: %s near '%s'", dv->name, msg, dv->tok[i].text);
  return diag_error(d, &dv->loc, ".%s: %s", dv->name, msg);
}

static int read_tran(const nl_directive *dv, an_settings *s, diag *d) {
  double v[4] = {0, 0, 0, 0};
  int nv = 0;
  for (int i = 0; i < dv->ntok; i++) {
    const nl_tok *t = &dv->tok[i];
    if (t->kind == NL_NUMBER && nv < 4) {
      v[nv++] = t->num;
    } else if (t->kind == NL_WORD && !strcmp(t->text, "uic")) {
      s->tran.uic = 1;
    } else {
      return tok_err(d, dv, i, "expected tstep tstop [tstart [tmax]] [uic]");
    }
  }
  if (nv < 2) return tok_err(d, dv, dv->ntok, "needs tstep and tstop");
  if (!(v[0] > 0)) return tok_err(d, dv, 0, "tstep must be positive");
  if (!(v[1] > 0)) return tok_err(d, dv, 1, "tstop must be positive");
  if (v[2] < 0 || v[2] >= v[1]) return tok_err(d, dv, 2, "tstart must be in [0, tstop)");
  if (v[3] < 0) return tok_err(d, dv, 3, "tmax must be positive");
  if (v[0] > v[1]) return tok_err(d, dv, 0, "tstep is larger than tstop");
  if (v[1] / v[0] > 1e9) return tok_err(d, dv, 0, "more than 1e9 output points");
  s->have_tran = 1;
  s->tran_loc = dv->loc;
  s->tran.tstep = v[0];
  s->tran.tstop = v[1];
  s->tran.tstart = v[2];
  /* tmax is kept aside: see the note in run.c */
  s->tran_tmax = v[3];
  return 0;
}

/* .ac dec|oct|lin N fstart fstop */
static int read_ac(const nl_directive *dv, an_settings *s, diag *d) {
  static const char *const sweeps[] = {"dec", "oct", "lin"};
  if (dv->ntok != 4) return tok_err(d, dv, dv->ntok > 4 ? 4 : dv->ntok, "expected dec|oct|lin N fstart fstop");
  const nl_tok *t = dv->tok;
  int k = 0;
  while (k < 3 && (t[0].kind != NL_WORD || strcmp(t[0].text, sweeps[k]))) k++;
  if (k == 3) return tok_err(d, dv, 0, "sweep must be dec, oct or lin");
  for (int i = 1; i < 4; i++)
    if (t[i].kind != NL_NUMBER) return tok_err(d, dv, i, "expected a number");
  if (!(t[1].num >= 1) || t[1].num != floor(t[1].num) || t[1].num > 1e7)
    return tok_err(d, dv, 1, "the number of points must be an integer 1..1e7");
  if (!(t[2].num > 0) || !isfinite(t[2].num)) return tok_err(d, dv, 2, "fstart must be positive");
  if (!(t[3].num >= t[2].num) || !isfinite(t[3].num)) return tok_err(d, dv, 3, "fstop must not be below fstart");
  if (k != AN_AC_LIN && t[1].num * log10(t[3].num / t[2].num) / (k == AN_AC_OCT ? log10(2.0) : 1) > 1e7)
    return tok_err(d, dv, 1, "more than 1e7 frequencies");
  if (k == AN_AC_DEC && t[3].num > t[2].num && floor(log10(t[3].num / t[2].num) * t[1].num) < 1)
    return tok_err(d, dv, 1, "fstart..fstop is shorter than one step of N points per decade "
                   "(ngspice 39 hangs on this sweep)");
  s->have_ac = 1;
  s->ac_loc = dv->loc;
  s->ac_sweep = k;
  s->ac_n = (int)t[1].num;
  s->ac_f1 = t[2].num;
  s->ac_f2 = t[3].num;
  return 0;
}

/* ngspice options that change nothing in ipsim's formulation */
static const char *const inert_options[] = {
    "trtol", "chgtol", "itl1", "itl2", "itl3", "itl4", "itl5", "itl6", "temp", "tnom",
    "pivtol", "pivrel", "rshunt", "interp", "savecurrents", "noinit", "norefvalue", "numdgt",
    "acct", "noacct", "nomod", "nopage", "keepopinfo", "xmu", "gminsteps", "srcsteps",
    "klu", "sparse", "post", "ingold", "list", "node", "opts", "warn", "probe", "accurate",
    "noopiter", "ramptime", "cshunt", "autostop", "plotwinsize", "maxwarns", "seed", "lvltim",
    "trytocompact", "nopage", "reltolbranch", "brief", "captab", "defad", "defas", "defl",
    "defw", "bypass", "badmos3", "oldlimit", "gmindiff", NULL};

static int is_inert(const char *k) {
  for (int i = 0; inert_options[i]; i++)
    if (!strcmp(inert_options[i], k)) return 1;
  return 0;
}

int an_option_known(const char *k) {
  static const char *const own[] = {"reltol", "abstol", "vntol", "gmin", "maxord", "maxstep",
                                    "method", "phasor", "fidelity", "samples", "output", "ac_at", NULL};
  for (int i = 0; own[i]; i++)
    if (!strcmp(own[i], k)) return 1;
  return is_inert(k);
}

static int read_options(const nl_directive *dv, an_settings *s, diag *d) {
  /* Xyce: .options SAMPLES numsamples=... (the stochastic analysis) */
  if (dv->ntok && dv->tok[0].kind == NL_WORD && !strcmp(dv->tok[0].text, "samples"))
    return st_read_options(dv, 1, &s->samp, d);
  for (int i = 0; i < dv->ntok;) {
    const nl_tok *t = &dv->tok[i];
    if (t->kind != NL_WORD) return tok_err(d, dv, i, "expected an option name");
    int has_val = i + 1 < dv->ntok && dv->tok[i + 1].kind == NL_EQUALS;
    const nl_tok *val = has_val && i + 2 < dv->ntok ? &dv->tok[i + 2] : NULL;
    if (has_val && !val) return tok_err(d, dv, i, "missing option value");
    const char *key = t->text;
    double num = val && val->kind == NL_NUMBER ? val->num : NAN;
    int step = has_val ? 3 : 1;
    if (!strcmp(key, "reltol") || !strcmp(key, "abstol") || !strcmp(key, "vntol") ||
        !strcmp(key, "gmin") || !strcmp(key, "maxord") || !strcmp(key, "maxstep")) {
      if (!val || val->kind != NL_NUMBER || !(num > 0))
        return tok_err(d, dv, i, "option needs a positive number");
      if (!strcmp(key, "reltol")) {
        if (num >= 1) return tok_err(d, dv, i + 2, "reltol must be below 1");
        /* doubles carry 16 digits: a step's error cannot be held below a
         * few ulps, so IDA would cut the step to nothing and fail */
        if (num < 1e-12)
          return tok_err(d, dv, i + 2, "reltol is below what double precision can meet "
                         "(at least 1e-12)");
        s->tran.reltol = num;
      } else if (!strcmp(key, "abstol")) s->tran.abstol = num;
      else if (!strcmp(key, "vntol")) s->tran.vntol = num;
      else if (!strcmp(key, "gmin")) s->gmin = num;
      else if (!strcmp(key, "maxstep")) s->tran.tmax = num, s->maxstep_loc = t->loc;
      else {
        if (num < 1 || num > 5) return tok_err(d, dv, i + 2, "maxord must be 1..5");
        s->tran.maxord = (int)num;
      }
    } else if (!strcmp(key, "method")) {
      /* ipsim's integrators: trbdf2 (one-step, for switched circuits) and
       * ida (variable-order BDF).  ngspice's words gear and trap select
       * ngspice's integration formula there; here they keep ipsim's own
       * choice (method=auto), so a deck tuned for ngspice runs as ipsim
       * would run it (README: which integrator runs which deck). */
      if (!val || val->kind != NL_WORD) return tok_err(d, dv, i, "method needs a name");
      const char *m = val->text;
      if (!strcmp(m, "trbdf2") || !strcmp(m, "tr-bdf2")) s->tran.method = SOL_METHOD_TRBDF2;
      else if (!strcmp(m, "ida")) s->tran.method = SOL_METHOD_IDA;
      else if (!strcmp(m, "auto")) s->tran.method = SOL_METHOD_AUTO;
      else if (strcmp(m, "gear") && strcmp(m, "trap") && strcmp(m, "trapezoidal") && strcmp(m, "bdf"))
        return tok_err(d, dv, i + 2, "unknown integration method (trbdf2, ida, auto; ngspice's gear, trap)");
    } else if (!strcmp(key, "output")) {
      /* which instants the rawfile gets (sol_tran.h SOL_OUTPUT_*) */
      if (!val || val->kind != NL_WORD) return tok_err(d, dv, i, "output needs grid, events or steps");
      if (!strcmp(val->text, "grid")) s->tran.output = SOL_OUTPUT_GRID;
      else if (!strcmp(val->text, "events")) s->tran.output = SOL_OUTPUT_EVENTS;
      else if (!strcmp(val->text, "steps")) s->tran.output = SOL_OUTPUT_STEPS;
      else return tok_err(d, dv, i + 2, "output must be grid, events or steps");
    } else if (!strcmp(key, "phasor")) {
      /* the ac network as dynamic phasors at this frequency (phasor.c) */
      if (!val || val->kind != NL_NUMBER || !(num >= 0) || !(num < 1e9))
        return tok_err(d, dv, has_val ? i + 2 : i,
                       "phasor needs the network frequency in Hz (0: instantaneous network)");
      s->phasor_f = num;
    } else if (!strcmp(key, "ac_at")) {
      /* .ac at the transient state at time T (ac.c) */
      if (!val || val->kind != NL_NUMBER || !(num > 0) || !isfinite(num))
        return tok_err(d, dv, has_val ? i + 2 : i, "ac_at needs a time in s (> 0)");
      s->have_ac_at = 1;
      s->ac_at = num;
      s->ac_at_loc = t->loc;
    } else if (!strcmp(key, "fidelity")) {
      /* switching cells' deck-wide fidelity (el.h EL_FIDELITY_*) */
      if (!val || val->kind != NL_WORD ||
          (strcmp(val->text, "switching") && strcmp(val->text, "average")))
        return tok_err(d, dv, has_val ? i + 2 : i, "fidelity must be 'switching' or 'average'");
      s->fidelity = strcmp(val->text, "average") ? 0 : 1;
    } else if (is_inert(key)) {
      if (!s->inert_warned++)
        diag_warn(d, &t->loc, ".options %s (and any other ngspice option that means nothing "
                  "here: probe, post, itl4, ...) has no effect in ipsim", key);
    } else {
      return tok_err(d, dv, i, "unknown option");
    }
    i += step;
  }
  return 0;
}

/* .ic v(node)=value ... */
static int read_ic(const nl_directive *dv, an_settings *s, diag *d) {
  for (int i = 0; i < dv->ntok;) {
    const nl_tok *t = dv->tok;
    if (i + 5 >= dv->ntok) return tok_err(d, dv, i, "expected v(node)=value");
    if (t[i].kind != NL_WORD || strcmp(t[i].text, "v") || t[i + 1].kind != NL_LPAREN ||
        (t[i + 2].kind != NL_WORD && t[i + 2].kind != NL_NUMBER) || t[i + 3].kind != NL_RPAREN ||
        t[i + 4].kind != NL_EQUALS || t[i + 5].kind != NL_NUMBER)
      return tok_err(d, dv, i, "expected v(node)=value");
    an_ic *p = realloc(s->ic, (size_t)(s->nic + 1) * sizeof *p);
    if (!p) return diag_error(d, &dv->loc, "out of memory");
    s->ic = p;
    p[s->nic].node = dup(t[i + 2].text);
    p[s->nic].value = t[i + 5].num;
    p[s->nic].loc = t[i + 2].loc;
    s->nic++;
    i += 6;
  }
  return 0;
}

/* .save all | v(node) | i(element) ... */
static int read_save(const nl_directive *dv, an_settings *s, diag *d) {
  int i0 = 0;
  /* .probe tran v(x) ..., .save tran ...: the analysis keyword (ipsim runs one) */
  if (dv->ntok && dv->tok[0].kind == NL_WORD &&
      (!strcmp(dv->tok[0].text, "tran") || !strcmp(dv->tok[0].text, "dc") ||
       !strcmp(dv->tok[0].text, "ac") || !strcmp(dv->tok[0].text, "op")))
    i0 = 1;
  if (dv->ntok == i0) s->save_all = 1; /* .probe alone: everything */
  for (int i = i0; i < dv->ntok;) {
    const nl_tok *t = dv->tok;
    if (t[i].kind == NL_WORD && !strcmp(t[i].text, "all")) {
      s->save_all = 1;
      i++;
      continue;
    }
    if (t[i].kind == NL_WORD && t[i].text[0] == '@') { /* @element[signal] */
      const char *lb = strchr(t[i].text, '['), *rb = strrchr(t[i].text, ']');
      if (!lb || lb == t[i].text + 1 || !rb || rb < lb + 2 || rb[1])
        return tok_err(d, dv, i, "expected @element[signal]");
      an_save *p = realloc(s->save, (size_t)(s->nsave + 1) * sizeof *p);
      if (!p) return diag_error(d, &dv->loc, "out of memory");
      s->save = p;
      p[s->nsave].name = dup(t[i].text);
      p[s->nsave].loc = t[i].loc;
      s->nsave++;
      i++;
      continue;
    }
    /* v(a,b): the voltage between two nodes, as ngspice writes it */
    if (i + 5 < dv->ntok && t[i].kind == NL_WORD && !strcmp(t[i].text, "v") &&
        t[i + 1].kind == NL_LPAREN && (t[i + 2].kind == NL_WORD || t[i + 2].kind == NL_NUMBER) &&
        t[i + 3].kind == NL_COMMA && (t[i + 4].kind == NL_WORD || t[i + 4].kind == NL_NUMBER) &&
        t[i + 5].kind == NL_RPAREN) {
      char buf[512];
      snprintf(buf, sizeof buf, "v(%s,%s)", t[i + 2].text, t[i + 4].text);
      an_save *p = realloc(s->save, (size_t)(s->nsave + 1) * sizeof *p);
      if (!p) return diag_error(d, &dv->loc, "out of memory");
      s->save = p;
      p[s->nsave].name = dup(buf);
      p[s->nsave].loc = t[i].loc;
      s->nsave++;
      i += 6;
      continue;
    }
    if (i + 3 >= dv->ntok || t[i].kind != NL_WORD || (strcmp(t[i].text, "v") && strcmp(t[i].text, "i")) ||
        t[i + 1].kind != NL_LPAREN || (t[i + 2].kind != NL_WORD && t[i + 2].kind != NL_NUMBER) ||
        t[i + 3].kind != NL_RPAREN)
      return tok_err(d, dv, i, "expected all, v(node), v(node,node), i(element) or @element[signal]");
    char buf[512];
    snprintf(buf, sizeof buf, "%s(%s)", t[i].text, t[i + 2].text);
    an_save *p = realloc(s->save, (size_t)(s->nsave + 1) * sizeof *p);
    if (!p) return diag_error(d, &dv->loc, "out of memory");
    s->save = p;
    p[s->nsave].name = dup(buf);
    p[s->nsave].loc = t[i].loc;
    s->nsave++;
    i += 4;
  }
  return 0;
}

static int keep_text(const nl_directive *dv, char ***v, nl_loc **loc, int *n, diag *d) {
  char *t = an_directive_text(dv);
  char **nv = t ? realloc(*v, (size_t)(*n + 1) * sizeof *nv) : NULL;
  if (nv) *v = nv;
  nl_loc *nl = nv ? realloc(*loc, (size_t)(*n + 1) * sizeof *nl) : NULL;
  if (!nl) {
    free(t);
    return diag_error(d, &dv->loc, "out of memory");
  }
  *loc = nl;
  nv[*n] = t;
  nl[(*n)++] = dv->loc;
  return 0;
}

char *an_directive_text(const nl_directive *dv) {
  size_t n = 1;
  for (int i = 0; i < dv->ntok; i++) n += strlen(dv->tok[i].text) + 32;
  char *b = malloc(n);
  if (!b) return NULL;
  b[0] = 0;
  for (int i = 0; i < dv->ntok; i++) {
    const nl_tok *t = &dv->tok[i], *p = i ? &dv->tok[i - 1] : NULL;
    int glue = t->kind == NL_LPAREN || t->kind == NL_RPAREN || t->kind == NL_COMMA ||
               (p && (p->kind == NL_LPAREN || p->kind == NL_COMMA));
    if (i && !glue) strcat(b, " ");
    double v;
    if (t->kind == NL_NUMBER && (nl_parse_number(t->text, &v) || v != t->num))
      snprintf(b + strlen(b), 32, "%.17g", t->num); /* a {expression}: its value */
    else
      strcat(b, t->text);
  }
  return b;
}

int an_read_directive(const nl_directive *dv, an_settings *s, diag *d) {
  const char *n = dv->name;
  if (!strcmp(n, "tran")) {
    if (s->have_tran) diag_warn(d, &dv->loc, "a second .tran replaces the first");
    return read_tran(dv, s, d);
  }
  if (!strcmp(n, "options")) return read_options(dv, s, d);
  if (!strcmp(n, "ic")) return read_ic(dv, s, d);
  if (!strcmp(n, "save") || !strcmp(n, "probe")) return read_save(dv, s, d);
  if (!strcmp(n, "sampling")) return st_read_sampling(dv, &s->samp, d);
  if (!strcmp(n, "meas") || !strcmp(n, "measure"))
    return keep_text(dv, &s->meas, &s->meas_loc, &s->nmeas, d);
  if (!strcmp(n, "four") || !strcmp(n, "fourier"))
    return keep_text(dv, &s->four, &s->four_loc, &s->nfour, d);
  if (!strcmp(n, "step")) {
    if (s->step) return diag_error(d, &dv->loc, "only one .step per deck (nested sweeps are not available)");
    s->step_loc = dv->loc;
    s->step = an_directive_text(dv);
    return s->step ? 0 : diag_error(d, &dv->loc, "out of memory");
  }
  if (!strcmp(n, "nodeset")) {
    /* a DC guess: ipsim's piecewise-linear operating point needs none */
    diag_warn(d, &dv->loc, ".nodeset is not needed by ipsim (the piecewise-linear DC operating "
              "point is solved without an initial guess) and is ignored");
    return 0;
  }
  if (!strcmp(n, "savecurrents")) {
    diag_warn(d, &dv->loc, ".savecurrents: ipsim writes the currents of V, L, E and H elements "
              "(i(name)) and element signals (@name[signal]); other device currents are not saved");
    return 0;
  }
  if (!strcmp(n, "print") || !strcmp(n, "plot") || !strcmp(n, "op") || !strcmp(n, "temp") ||
      !strcmp(n, "width") || !strcmp(n, "global") || !strcmp(n, "csparam") || !strcmp(n, "end")) {
    if (!s->print_warned++)
      diag_warn(d, &dv->loc, ".%s is ignored: ipsim runs the .tran analysis and writes the "
                "waveforms to its output file", n);
    return 0;
  }
  if (!strcmp(n, "ac")) {
    if (s->have_ac) diag_warn(d, &dv->loc, "a second .ac replaces the first");
    return read_ac(dv, s, d);
  }
  if (!strcmp(n, "dc") || !strcmp(n, "noise") || !strcmp(n, "tf") ||
      !strcmp(n, "disto") || !strcmp(n, "pz") || !strcmp(n, "sens")) {
    diag_warn(d, &dv->loc, ".%s analysis is not available in ipsim and is skipped (ipsim runs "
              ".tran)", n);
    return 0;
  }
  return diag_error(d, &dv->loc, "unsupported directive '.%s'", n);
}

int an_read_directives(const nl_deck *deck, an_settings *s, diag *d) {
  /* the command line's fidelity is set before the deck is read: keep it
   * (clearing it made --fidelity a no-op) */
  int fidelity_cli = s->fidelity_cli, phasor_cli = s->phasor_cli;
  double phasor_f_cli = s->phasor_f_cli;
  memset(s, 0, sizeof *s);
  s->fidelity_cli = fidelity_cli;
  s->phasor_cli = phasor_cli;
  s->phasor_f_cli = phasor_f_cli;
  s->tran.reltol = 1e-3;
  s->tran.abstol = 1e-12;
  s->tran.vntol = 1e-6;
  s->gmin = 1e-12;
  for (int i = 0; i < deck->ndirs; i++)
    if (an_read_directive(&deck->dirs[i], s, d)) return -1;
  if (!s->have_tran && !s->have_ac && deck->nctl == 0)
    return diag_error(d, NULL, "%s: no .tran or .ac analysis in the deck",
                      deck->nfiles ? deck->files[0] : "deck");
  if (s->have_ac_at && !s->have_ac)
    return diag_error(d, &s->ac_at_loc, ".options ac_at: the deck has no .ac");
  if (s->have_ac_at && !s->have_tran)
    return diag_error(d, &s->ac_at_loc, ".options ac_at: linearizing at a transient state needs a .tran");
  if (s->have_ac_at && s->ac_at > s->tran.tstop * (1 + 1e-12))
    return diag_error(d, &s->ac_at_loc, ".options ac_at=%g is past the .tran's tstop %g", s->ac_at,
                      s->tran.tstop);
  if (s->have_ac && s->samp.have)
    return diag_error(d, &s->ac_loc, ".ac with .SAMPLING is not supported");
  if (s->samp.nsamples && !s->samp.have)
    diag_warn(d, &s->samp.opt_loc, ".options SAMPLES without a .SAMPLING card: a single run");
  /* maxstep=1e-12 over a 1 s run is 1e12 steps: it would run for days
   * without a word.  (Checked here, after both .options and .tran.) */
  double nsteps = s->tran.tmax > 0 ? (s->tran.tstop - s->tran.tstart) / s->tran.tmax : 0;
  if (nsteps > 1e8)
    diag_warn(d, &s->maxstep_loc, ".options maxstep=%g forces at least %.3g steps over the "
              "%g s run (days of run time at ~1e5 steps/s): is it meant?", s->tran.tmax, nsteps,
              s->tran.tstop - s->tran.tstart);
  return st_check(&s->samp, d);
}

void an_settings_free(an_settings *s) {
  for (int i = 0; i < s->nic; i++) free(s->ic[i].node);
  free(s->ic);
  for (int i = 0; i < s->nsave; i++) free(s->save[i].name);
  free(s->save);
  for (int i = 0; i < s->nmeas; i++) free(s->meas[i]);
  free(s->meas);
  free(s->meas_loc);
  for (int i = 0; i < s->nfour; i++) free(s->four[i]);
  free(s->four);
  free(s->four_loc);
  free(s->step);
  st_spec_free(&s->samp);
  memset(s, 0, sizeof *s);
}
