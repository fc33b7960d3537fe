/* sampling_cards.c — the .SAMPLING card and .options SAMPLES (the sample
 * points are built above the single run: src/stochastic/sampling.c).
 *
 * Syntax (Xyce's): lists are comma-separated, one entry per parameter in
 * param= order; a list a parameter's type does not use may hold any number
 * there (Xyce decks often write 0).  Uniform parameters need lower_bounds and
 * upper_bounds, normal and lognormal ones means and std_deviations (for
 * lognormal the mean and standard deviation of the parameter itself; it is
 * exp(mu + sigma xi) with sigma^2 = ln(1 + sd^2/mean^2), mu = ln mean - sigma^2/2).
 */
#include "sampling_cards.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int tok_err(diag *d, const nl_directive *dv, int i, const char *msg) {
  if (i < dv->ntok)
    return diag_error(d, &dv->tok[i].loc, ".%s: %s near '%s'", dv->name, msg, dv->tok[i].text);
  return diag_error(d, &dv->loc, ".%s: %s", dv->name, msg);
}

/* The list after `key =` at tok[*i]: advances *i past it; returns count. */
static int list_len(const nl_directive *dv, int i) {
  int n = 0;
  while (i < dv->ntok && (dv->tok[i].kind == NL_WORD || dv->tok[i].kind == NL_NUMBER)) {
    n++;
    if (i + 1 < dv->ntok && dv->tok[i + 1].kind == NL_COMMA) i += 2;
    else break;
  }
  return n;
}

void st_spec_free(st_spec *s) {
  for (int i = 0; i < s->nparam; i++) free(s->p[i].name);
  free(s->p);
  s->p = NULL;
  s->nparam = 0;
}

int st_read_sampling(const nl_directive *dv, st_spec *s, diag *d) {
  if (s->have) return diag_error(d, &dv->loc, ".sampling: a second .SAMPLING card (one per deck)");
  s->have = 1;
  s->loc = dv->loc;
  enum { K_PARAM, K_TYPE, K_LO, K_HI, K_MEAN, K_SD, K_N };
  static const char *const keys[K_N] = {"param", "type", "lower_bounds", "upper_bounds",
                                        "means", "std_deviations"};
  int at[K_N], cnt[K_N];
  for (int k = 0; k < K_N; k++) at[k] = -1, cnt[k] = 0;
  for (int i = 0; i < dv->ntok;) {
    const nl_tok *t = &dv->tok[i];
    int k = 0;
    while (k < K_N && (t->kind != NL_WORD || strcmp(t->text, keys[k]))) k++;
    if (k == K_N)
      return tok_err(d, dv, i, "expected param=, type=, lower_bounds=, upper_bounds=, means= "
                     "or std_deviations=");
    if (i + 2 >= dv->ntok || dv->tok[i + 1].kind != NL_EQUALS)
      return tok_err(d, dv, i, "expected key=value[,value...]");
    if (at[k] >= 0) return tok_err(d, dv, i, "given twice");
    at[k] = i + 2;
    cnt[k] = list_len(dv, i + 2);
    if (!cnt[k]) return tok_err(d, dv, i + 2, "expected a value");
    i += 2 + 2 * cnt[k] - 1;
  }
  if (at[K_PARAM] < 0) return tok_err(d, dv, dv->ntok, "needs param=");
  if (at[K_TYPE] < 0) return tok_err(d, dv, dv->ntok, "needs type=");
  int n = cnt[K_PARAM];
  for (int k = 1; k < K_N; k++)
    if (at[k] >= 0 && cnt[k] != n)
      return tok_err(d, dv, at[k], "list length differs from the number of param= names");
  s->p = calloc((size_t)n, sizeof *s->p);
  if (!s->p) return diag_error(d, &dv->loc, "out of memory");
  s->nparam = n;
  for (int j = 0; j < n; j++) {
    st_param *p = &s->p[j];
    const nl_tok *nt = &dv->tok[at[K_PARAM] + 2 * j], *tt = &dv->tok[at[K_TYPE] + 2 * j];
    if (nt->kind != NL_WORD) return tok_err(d, dv, at[K_PARAM] + 2 * j, "expected a parameter name");
    for (int q = 0; q < j; q++)
      if (!strcmp(s->p[q].name, nt->text)) return tok_err(d, dv, at[K_PARAM] + 2 * j, "parameter named twice");
    size_t len = strlen(nt->text) + 1;
    p->name = malloc(len);
    if (!p->name) return diag_error(d, &dv->loc, "out of memory");
    memcpy(p->name, nt->text, len);
    p->loc = nt->loc;
    if (tt->kind == NL_WORD && !strcmp(tt->text, "uniform")) p->type = ST_UNIFORM;
    else if (tt->kind == NL_WORD && (!strcmp(tt->text, "normal") || !strcmp(tt->text, "gaussian")))
      p->type = ST_NORMAL;
    else if (tt->kind == NL_WORD && !strcmp(tt->text, "lognormal")) p->type = ST_LOGNORMAL;
    else return tok_err(d, dv, at[K_TYPE] + 2 * j, "type must be uniform, normal or lognormal");
    int need[2] = {p->type == ST_UNIFORM ? K_LO : K_MEAN, p->type == ST_UNIFORM ? K_HI : K_SD};
    double v[2];
    for (int q = 0; q < 2; q++) {
      int k = need[q];
      if (at[k] < 0) {
        char msg[96];
        snprintf(msg, sizeof msg, "%s parameter '%s' needs %s=", p->type == ST_UNIFORM ? "uniform" :
                 p->type == ST_NORMAL ? "normal" : "lognormal", p->name, keys[k]);
        return tok_err(d, dv, at[K_PARAM] + 2 * j, msg);
      }
      const nl_tok *vt = &dv->tok[at[k] + 2 * j];
      if (vt->kind != NL_NUMBER) return tok_err(d, dv, at[k] + 2 * j, "expected a number");
      v[q] = vt->num;
    }
    if (p->type == ST_UNIFORM) {
      p->lo = v[0];
      p->hi = v[1];
      if (!(p->hi > p->lo)) return tok_err(d, dv, at[K_HI] + 2 * j, "upper bound must exceed the lower bound");
    } else {
      p->mean = v[0];
      p->sd = v[1];
      if (!(p->sd > 0)) return tok_err(d, dv, at[K_SD] + 2 * j, "standard deviation must be positive");
      if (p->type == ST_LOGNORMAL && !(p->mean > 0))
        return tok_err(d, dv, at[K_MEAN] + 2 * j, "a lognormal parameter needs a positive mean");
    }
  }
  return 0;
}

int st_read_options(const nl_directive *dv, int from, st_spec *s, diag *d) {
  s->opt_loc = dv->loc;
  for (int i = from; i < dv->ntok; i += 3) {
    const nl_tok *t = &dv->tok[i];
    if (t->kind != NL_WORD || i + 2 >= dv->ntok || dv->tok[i + 1].kind != NL_EQUALS)
      return tok_err(d, dv, i, "expected key=value");
    const nl_tok *v = &dv->tok[i + 2];
    if (!strcmp(t->text, "numsamples") || !strcmp(t->text, "order") || !strcmp(t->text, "seed")) {
      if (v->kind != NL_NUMBER || v->num < 0 || v->num != floor(v->num) || v->num > 1e15)
        return tok_err(d, dv, i + 2, "expected a non-negative integer");
      if (!strcmp(t->text, "numsamples")) {
        if (v->num < 2 || v->num > 1e7) return tok_err(d, dv, i + 2, "numsamples must be 2..1e7");
        s->nsamples = (int)v->num;
      } else if (!strcmp(t->text, "order")) {
        if (v->num > 30) return tok_err(d, dv, i + 2, "order must be 0..30");
        s->order = (int)v->num;
        s->have_order = 1;
      } else s->seed = (unsigned long long)v->num;
    } else if (!strcmp(t->text, "sample_type")) {
      if (v->kind == NL_WORD && !strcmp(v->text, "mc")) s->method = ST_MC;
      else if (v->kind == NL_WORD && !strcmp(v->text, "lhs")) s->method = ST_LHS;
      else if (v->kind == NL_WORD && (!strcmp(v->text, "pcm") || !strcmp(v->text, "pce")))
        s->method = ST_PCM;
      else return tok_err(d, dv, i + 2, "sample_type must be mc, lhs or pcm");
    } else if (!strcmp(t->text, "grid")) {
      if (v->kind == NL_WORD && !strcmp(v->text, "tensor")) s->sparse = 0;
      else if (v->kind == NL_WORD && !strcmp(v->text, "sparse")) s->sparse = 1;
      else return tok_err(d, dv, i + 2, "grid must be tensor or sparse");
    } else {
      return tok_err(d, dv, i, "unknown SAMPLES option (numsamples, sample_type, order, grid, seed)");
    }
  }
  return 0;
}

int st_check(st_spec *s, diag *d) {
  if (!s->have) return 0;
  if (!s->have_order) s->order = 4; /* 5 Gauss points per parameter */
  if (s->method != ST_PCM && !s->nsamples)
    return diag_error(d, &s->loc, ".sampling: Monte Carlo and LHS need .options SAMPLES numsamples=");
  return 0;
}
