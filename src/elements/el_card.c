/* el_card.c — helpers that read an element card token by token, so that
 * every element reports errors the same way: "file:line:col: message near
 * 'token'" pointing at the token that is wrong. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "el.h"

const nl_loc *el_tok_loc(el_build *b, int i) {
  if (i >= 0 && i < b->card->ntok) return &b->card->tok[i].loc;
  return &b->card->loc;
}

int el_err(el_build *b, int tok, const char *fmt, ...) {
  char msg[768];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  if (tok >= 0 && tok < b->card->ntok)
    return diag_error(b->d, el_tok_loc(b, tok), "%s: %s near '%s'", b->card->name, msg,
                      b->card->tok[tok].text);
  return diag_error(b->d, &b->card->loc, "%s: %s", b->card->name, msg);
}

int el_read_node(el_build *b, int *node) {
  int i = b->pos;
  if (i >= b->card->ntok) return el_err(b, -1, "missing node (expected %d nodes)", b->card->ntok);
  const nl_tok *t = &b->card->tok[i];
  if (t->kind != NL_WORD && t->kind != NL_NUMBER) return el_err(b, i, "expected a node name");
  int n = ckt_node(b->k, t->text);
  if (n < 0) return el_err(b, i, "out of memory");
  *node = n;
  b->pos++;
  /* record it for the topology checks when the kind cannot list its
   * terminals itself (behavioral devices) */
  el_inst *e = b->inst;
  if (e && !e->ops->terminals) {
    if (e->nterm_seen < EL_MAX_TERMINALS) e->term_seen[e->nterm_seen] = n;
    e->nterm_seen++;
  }
  return 0;
}

int el_read_ref(el_build *b, const char **name) {
  int i = b->pos;
  if (i >= b->card->ntok) return el_err(b, -1, "missing element name");
  const nl_tok *t = &b->card->tok[i];
  if (t->kind != NL_WORD) return el_err(b, i, "expected an element name");
  *name = t->text;
  b->pos++;
  return 0;
}

int el_read_number(el_build *b, const char *what, double *v) {
  int i = b->pos;
  if (i >= b->card->ntok) return el_err(b, -1, "missing %s", what);
  const nl_tok *t = &b->card->tok[i];
  if (t->kind != NL_NUMBER) return el_err(b, i, "expected a number for %s", what);
  *v = t->num;
  b->pos++;
  return 0;
}

int el_maybe_number(el_build *b, double *v) {
  if (b->pos < b->card->ntok && b->card->tok[b->pos].kind == NL_NUMBER) {
    *v = b->card->tok[b->pos++].num;
    return 1;
  }
  return 0;
}

int el_accept_word(el_build *b, const char *w) {
  if (b->pos < b->card->ntok && b->card->tok[b->pos].kind == NL_WORD &&
      !strcmp(b->card->tok[b->pos].text, w)) {
    b->pos++;
    return 1;
  }
  return 0;
}

void el_param_defaults(void *base, const el_param *table) {
  for (const el_param *p = table; p && p->name; p++)
    *(double *)((char *)base + p->offset) = p->def;
}

static const el_param *find_param(const el_param *table, const char *key) {
  for (const el_param *p = table; p && p->name; p++)
    if (!strcmp(p->name, key)) return p;
  return NULL;
}

/* A word-valued "key = word" at b->pos for a parameter with a word list:
 * 1 if read (the index into *v), 0 if not that form, -1 on a bad word. */
static int read_word_kv(el_build *b, const el_param *table, const el_words *words,
                        const el_param **pp, double *v) {
  int i = b->pos;
  const nl_card *c = b->card;
  if (!words || i + 2 >= c->ntok || c->tok[i].kind != NL_WORD || c->tok[i + 1].kind != NL_EQUALS ||
      c->tok[i + 2].kind != NL_WORD)
    return 0;
  const el_param *p = find_param(table, c->tok[i].text);
  const el_words *ws = words;
  while (p && ws->name && strcmp(ws->name, p->name)) ws++;
  if (!p || !ws->name) return 0;
  const char *const *list_w = ws->words;
  for (int w = 0; list_w[w]; w++)
    if (!strcmp(list_w[w], c->tok[i + 2].text)) {
      *pp = p;
      *v = w;
      b->pos += 3;
      return 1;
    }
  char list[256] = "";
  for (int w = 0; list_w[w]; w++) {
    size_t l = strlen(list);
    snprintf(list + l, sizeof list - l, "%s'%s' (%d)", w ? ", " : "", list_w[w], w);
  }
  return el_err(b, i + 2, "%s must be one of %s", p->name, list);
}

int el_read_params(el_build *b, void *base, const el_param *table) {
  return el_read_params_w(b, base, table, NULL);
}

int el_read_params_w(el_build *b, void *base, const el_param *table, const el_words *words) {
  const char *key;
  double v;
  int got;
  for (;;) {
    const el_param *wp = NULL;
    int w = read_word_kv(b, table, words, &wp, &v);
    if (w < 0) return -1;
    if (w) {
      *(double *)((char *)base + wp->offset) = v;
      continue;
    }
    if ((got = el_read_kv(b, &key, &v)) <= 0) break;
    const el_param *p = find_param(table, key);
    if (!p) return el_err(b, b->pos - 3, "unknown parameter");
    *(double *)((char *)base + p->offset) = v;
  }
  return got;
}

int el_expect_end(el_build *b) {
  if (b->pos < b->card->ntok) return el_err(b, b->pos, "unexpected extra token");
  return 0;
}

const nl_model *el_read_model(el_build *b, const char *type) {
  int i = b->pos;
  if (i >= b->card->ntok) {
    el_err(b, -1, "missing model name");
    return NULL;
  }
  const nl_tok *t = &b->card->tok[i];
  if (t->kind != NL_WORD) {
    el_err(b, i, "expected a model name");
    return NULL;
  }
  const nl_model *m = nl_find_model(b->deck, t->text);
  if (!m) {
    el_err(b, i, "unknown model");
    return NULL;
  }
  if (strcmp(m->type, type)) {
    el_err(b, i, "model '%s' is of type '%s', expected '%s'", m->name, m->type, type);
    return NULL;
  }
  b->pos++;
  return m;
}

/* A model's word value ("mode=unipolar") through the kind's word list: 0
 * and *v the word's index, or -1 (error at the model's card). */
static int model_word(el_build *b, const nl_model *m, const nl_model_param *mp, const el_param *p,
                      const el_words *words, double *v) {
  const el_words *ws = words;
  while (ws && ws->name && strcmp(ws->name, p->name)) ws++;
  if (!ws || !ws->name)
    return diag_error(b->d, &mp->loc, "model %s: %s=%s: expected a number", m->name, p->name, mp->word);
  char list[256] = "";
  for (int w = 0; ws->words[w]; w++) {
    if (!strcmp(ws->words[w], mp->word)) return *v = w, 0;
    size_t l = strlen(list);
    snprintf(list + l, sizeof list - l, "%s'%s' (%d)", w ? ", " : "", ws->words[w], w);
  }
  return diag_error(b->d, &mp->loc, "model %s: %s must be one of %s", m->name, p->name, list);
}

/* Edit distance of two short keys, for "did you mean" (capped: keys are
 * short, and a distant match would only mislead). */
static int key_distance(const char *a, const char *b) {
  size_t na = strlen(a), nb = strlen(b);
  if (na > 31 || nb > 31) return 99;
  int row[32];
  for (size_t j = 0; j <= nb; j++) row[j] = (int)j;
  for (size_t i = 1; i <= na; i++) {
    int diag = row[0];
    row[0] = (int)i;
    for (size_t j = 1; j <= nb; j++) {
      int up = row[j];
      int sub = diag + (a[i - 1] != b[j - 1]);
      int best = up + 1 < row[j - 1] + 1 ? up + 1 : row[j - 1] + 1;
      row[j] = sub < best ? sub : best;
      diag = up;
    }
  }
  return row[nb];
}

static int unknown_model_key(el_build *b, const nl_model *m, const nl_model_param *mp,
                             const el_param *table, const char *whose) {
  const char *best = NULL;
  int bd = 3;
  for (const el_param *p = table; p->name; p++) {
    int dd = key_distance(mp->key, p->name);
    if (dd < bd) bd = dd, best = p->name;
  }
  char hint[64] = "";
  if (best) snprintf(hint, sizeof hint, " (did you mean '%s'?)", best);
  return diag_error(b->d, &mp->loc, "model %s: unknown %s parameter '%s'%s%s", m->name,
                    m->type, mp->key, whose, hint);
}

static int model_params(el_build *b, const nl_model *m, void *base, const el_param *table,
                        const char *const *spice_known, const el_words *words) {
  el_param_defaults(base, table);
  /* warnings once per model, not once per instance of it */
  int first = 1;
  for (int i = 0; i < b->k->nwarned && first; i++) first = b->k->warned[i] != (const void *)m;
  if (first) {
    const void **w = realloc(b->k->warned, (size_t)(b->k->nwarned + 1) * sizeof *w);
    if (w) {
      w[b->k->nwarned++] = m;
      b->k->warned = w;
    }
  }
  for (int i = 0; i < m->nparam; i++) {
    const el_param *p = find_param(table, m->param[i].key);
    if (p && m->param[i].word) {
      double v;
      if (model_word(b, m, &m->param[i], p, words, &v)) return -1;
      *(double *)((char *)base + p->offset) = v;
      continue;
    } else if (p) {
      *(double *)((char *)base + p->offset) = m->param[i].num;
      /* a parameter ipsim accepts but does not model, set to a value that
       * would matter: say so rather than drop it silently */
      if (first && p->help && strstr(p->help, "not modelled") && m->param[i].num != p->def)
        diag_warn(b->d, &m->param[i].loc, "model %s: %s=%g is not modelled by ipsim (%s)",
                  m->name, p->name, m->param[i].num, p->help);
      continue;
    }
    if (!spice_known)
      return unknown_model_key(b, m, &m->param[i], table, "");
    int known = 0;
    for (int j = 0; spice_known[j] && !known; j++) known = !strcmp(spice_known[j], m->param[i].key);
    if (!known)
      return unknown_model_key(b, m, &m->param[i], table, " (ngspice does not know it either)");
    if (first)
      diag_warn(b->d, &m->param[i].loc,
                "model %s: %s=%g (an ngspice %s model parameter) is not modelled by ipsim's "
                "piecewise-linear model",
                m->name, m->param[i].key, m->param[i].num, m->type);
  }
  return 0;
}

int el_model_params(el_build *b, const nl_model *m, void *base, const el_param *table) {
  return model_params(b, m, base, table, NULL, NULL);
}

int el_model_params_w(el_build *b, const nl_model *m, void *base, const el_param *table,
                      const el_words *words) {
  return model_params(b, m, base, table, NULL, words);
}

int el_model_params_spice(el_build *b, const nl_model *m, void *base, const el_param *table,
                          const char *const *spice_known) {
  static const char *const none[] = {NULL};
  return model_params(b, m, base, table, spice_known ? spice_known : none, NULL);
}

int el_read_kv(el_build *b, const char **key, double *val) {
  int i = b->pos;
  const nl_card *c = b->card;
  if (i >= c->ntok) return 0;
  if (c->tok[i].kind != NL_WORD || i + 1 >= c->ntok || c->tok[i + 1].kind != NL_EQUALS)
    return el_err(b, i, "unexpected token (expected key=value)");
  if (i + 2 >= c->ntok || c->tok[i + 2].kind != NL_NUMBER)
    return el_err(b, i + 2 < c->ntok ? i + 2 : i, "expected a number after '='");
  *key = c->tok[i].text;
  *val = c->tok[i + 2].num;
  b->pos += 3;
  return 1;
}

int el_resolve_branch(ckt *k, const el_inst *e, const char *name, int *branch) {
  el_inst *c = ckt_find_element(k, name);
  if (!c) return diag_error(k->d, &e->loc, "%s: controlling element '%s' not found", e->name, name);
  if (!c->ops->branch || !c->ops->branch(c))
    return diag_error(k->d, &e->loc, "%s: '%s' has no branch current to sense (use a V source)",
                      e->name, name);
  *branch = c->ops->branch(c);
  return 0;
}

const nl_loc *el_param_loc(el_build *b, const nl_model *m, const char *key) {
  const nl_card *c = b->card;
  for (int i = 0; i + 2 < c->ntok; i++)
    if (c->tok[i].kind == NL_WORD && c->tok[i + 1].kind == NL_EQUALS &&
        !strcmp(c->tok[i].text, key))
      return &c->tok[i].loc;
  if (m)
    for (int i = 0; i < m->nparam; i++)
      if (!strcmp(m->param[i].key, key)) return &m->param[i].loc;
  return &c->loc;
}

int el_need_param(el_build *b, const nl_model *m, const char *key, double v, int allow_zero) {
  if (isnan(v))
    return diag_error(b->d, &b->card->loc, "%s (model %s): missing required parameter %s",
                      b->card->name, m->name, key);
  if (!isfinite(v) || v < 0 || (!allow_zero && v == 0))
    return diag_error(b->d, el_param_loc(b, m, key), "%s (model %s): %s must be %s (got %g)",
                      b->card->name, m->name, key, allow_zero ? "non-negative" : "positive", v);
  /* a machine's resistances and ratings: 1e30 is a typo (or a unit slip),
   * and it ends in a solver failure far from the card */
  if (v > EL_PARAM_MAX)
    return diag_error(b->d, el_param_loc(b, m, key),
                      "%s (model %s): %s=%g is out of range (at most %g)", b->card->name, m->name,
                      key, v, EL_PARAM_MAX);
  return 0;
}

int el_inductance(el_build *b, const nl_model *m, const char *xk, double x, const char *lk,
                  double l, double w, int required, double *out) {
  if (!isnan(x) && !isnan(l))
    return diag_error(b->d, el_param_loc(b, m, lk), "%s (model %s): give %s or %s, not both",
                      b->card->name, m->name, xk, lk);
  if (isnan(x) && isnan(l)) {
    if (!required) {
      *out = NAN;
      return 0;
    }
    return diag_error(b->d, &b->card->loc, "%s (model %s): missing required parameter %s (or %s)",
                      b->card->name, m->name, xk, lk);
  }
  double v = isnan(l) ? x / w : l;
  if (!(v > 0) || !isfinite(v))
    return diag_error(b->d, el_param_loc(b, m, isnan(l) ? xk : lk),
                      "%s (model %s): %s must be positive (got %g)", b->card->name, m->name,
                      isnan(l) ? xk : lk, isnan(l) ? x : l);
  /* lm=1e30 gave fluxes of 5.7e16 V s and a solver failure: refuse at the card */
  if (v > EL_INDUCTANCE_MAX)
    return diag_error(b->d, el_param_loc(b, m, isnan(l) ? xk : lk),
                      "%s (model %s): %s=%g is out of range (an inductance of %g H; at most %g H)",
                      b->card->name, m->name, isnan(l) ? xk : lk, isnan(l) ? x : l, v,
                      EL_INDUCTANCE_MAX);
  *out = v;
  return 0;
}

/* Node tokens of a card (its shape as the front end reads it). */
static int card_nodes(const nl_card *c) {
  int nn = 0, nr = 0;
  if (el_card_shape(NULL, c->letter, c, &nn, &nr)) return 0;
  if (nn >= 0) return nn < c->ntok ? nn : c->ntok;
  int n = 0;
  while (n < c->ntok && c->tok[n].kind == NL_WORD &&
         !(n + 1 < c->ntok && c->tok[n + 1].kind == NL_EQUALS))
    n++;
  return n - 1;
}

int el_node_on_other_card(el_build *b, const char *name) {
  for (int i = 0; i < b->deck->ncards; i++) {
    const nl_card *c = &b->deck->cards[i];
    if (c == b->card) continue;
    int n = card_nodes(c);
    for (int j = 0; j < n; j++)
      if (c->tok[j].kind != NL_EQUALS && !strcmp(c->tok[j].text, name)) return 1;
  }
  return 0;
}

int el_resolve_branch_n(ckt *k, const el_inst *e, const char *name, int i, int *branch) {
  el_inst *c = ckt_find_element(k, name);
  if (!c) return diag_error(k->d, &e->loc, "%s: sensed element '%s' not found", e->name, name);
  int b = 0;
  if (c->ops->branch_n) b = c->ops->branch_n(c, i);
  else if (i == 0 && c->ops->branch) b = c->ops->branch(c);
  if (b <= 0)
    return diag_error(k->d, &e->loc, "%s: '%s' has no winding current %d to sense", e->name, name,
                      i + 1);
  *branch = b;
  return 0;
}

const char *el_local_name(ckt *k, const el_inst *e, const char *name, char *buf, size_t n) {
  const char *dot = strrchr(e->name, '.');
  if (!dot) return name;
  int np = (int)(dot - e->name + 1);
  if ((size_t)snprintf(buf, n, "%.*s%s", np, e->name, name) >= n) return name;
  return ckt_find_element(k, buf) ? buf : name;
}

char *el_strdup(const char *s) {
  size_t n = strlen(s) + 1;
  char *p = malloc(n);
  if (p) memcpy(p, s, n);
  return p;
}

int el_read_device_head(el_build *b, int *nodes, int n, const char *node_names,
                        const nl_model **m) {
  int have = 0;
  const nl_card *c = b->card;
  while (have < c->ntok && c->tok[have].kind == NL_WORD &&
         !(have + 1 < c->ntok && c->tok[have + 1].kind == NL_EQUALS))
    have++;
  if (have - 1 != n)
    return el_err(b, -1, "expected %d nodes (%s) and a model name, found %d word%s", n, node_names,
                  have, have == 1 ? "" : "s");
  for (int i = 0; i < n; i++)
    if (el_read_node(b, &nodes[i])) return -1;
  *m = el_read_model(b, b->ops->model_type);
  return *m ? 0 : -1;
}
