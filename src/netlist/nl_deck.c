/* nl_deck.c — the deck object: entry points, allocation, free, model lookup.
 *
 * nl_read_* create the deck first because every token location points at a
 * file name the deck owns; on error the half-built deck is freed whole.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nl_internal.h"

int nl_grow(void **p, int *cap, int need, size_t elt) {
  if (need <= *cap) return 0;
  int nc = *cap ? *cap : 8;
  while (nc < need) nc *= 2;
  void *q = realloc(*p, (size_t)nc * elt);
  if (!q) return -1;
  *p = q;
  *cap = nc;
  return 0;
}

char *nl_strndup(const char *s, size_t n) {
  char *r = malloc(n + 1);
  if (!r) return NULL;
  memcpy(r, s, n);
  r[n] = 0;
  return r;
}

char *nl_strdup(const char *s) { return nl_strndup(s, strlen(s)); }

char *nl_concat(const char *a, const char *b) {
  size_t na = strlen(a), nb = strlen(b);
  char *r = malloc(na + nb + 1);
  if (!r) return NULL;
  memcpy(r, a, na);
  memcpy(r + na, b, nb + 1);
  return r;
}

const char *nl_intern_file(nl_deck *deck, const char *name) {
  for (int i = 0; i < deck->nfiles; i++)
    if (strcmp(deck->files[i], name) == 0) return deck->files[i];
  char *s = nl_strdup(name);
  if (!s) return NULL;
  char **f = realloc(deck->files, (size_t)(deck->nfiles + 1) * sizeof *f);
  if (!f) {
    free(s);
    return NULL;
  }
  deck->files = f;
  deck->files[deck->nfiles++] = s;
  return s;
}

int nl_err(diag *d, const nl_loc *loc, const char *near, const char *fmt, ...) {
  char buf[900];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (near) return diag_error(d, loc, "%s near '%.60s'", buf, near);
  return diag_error(d, loc, "%s", buf);
}

void nl_rcard_free(nl_rcard *c) {
  for (int i = 0; i < c->ntok; i++) free(c->tok[i].text);
  free(c->tok);
  free(c->rawargs);
  memset(c, 0, sizeof *c);
}

void nl_rlist_free(nl_rlist *l) {
  for (int i = 0; i < l->n; i++) nl_rcard_free(&l->v[i]);
  free(l->v);
  memset(l, 0, sizeof *l);
}

static void free_toks(nl_tok *t, int n) {
  for (int i = 0; i < n; i++) free(t[i].text);
  free(t);
}

void nl_deck_free(nl_deck *deck) {
  if (!deck) return;
  free(deck->title);
  for (int i = 0; i < deck->nctl; i++) free(deck->ctl[i].text);
  free(deck->ctl);
  for (int i = 0; i < deck->nfuncs; i++) {
    nl_func *f = &deck->funcs[i];
    free(f->name);
    for (int j = 0; j < f->nargs; j++) free(f->args[j]);
    free(f->args);
    free(f->body);
  }
  free(deck->funcs);
  for (int i = 0; i < deck->ncards; i++) {
    free(deck->cards[i].name);
    free_toks(deck->cards[i].tok, deck->cards[i].ntok);
  }
  free(deck->cards);
  for (int i = 0; i < deck->nmodels; i++) {
    nl_model *m = &deck->models[i];
    free(m->name);
    free(m->type);
    for (int j = 0; j < m->nparam; j++) free(m->param[j].key), free(m->param[j].word);
    free(m->param);
  }
  free(deck->models);
  for (int i = 0; i < deck->ndirs; i++) {
    free(deck->dirs[i].name);
    free_toks(deck->dirs[i].tok, deck->dirs[i].ntok);
  }
  free(deck->dirs);
  for (int i = 0; i < deck->nparams; i++) free(deck->param_names[i]);
  free(deck->param_names);
  free(deck->param_vals);
  for (int i = 0; i < deck->nfiles; i++) free(deck->files[i]);
  free(deck->files);
  free(deck);
}

const nl_model *nl_find_model(const nl_deck *deck, const char *name) {
  if (!deck || !name) return NULL;
  for (int i = 0; i < deck->nmodels; i++)
    if (strcmp(deck->models[i].name, name) == 0) return &deck->models[i];
  return NULL;
}

static nl_deck *read_any(const char *path, const char *text, const nl_options *opt,
                         diag *d) {
  static const nl_options none = {0};
  nl_reader r;
  nl_rlist cards = {0};
  memset(&r, 0, sizeof r);
  r.d = d;
  r.opt = opt ? opt : &none;
  r.max_depth = r.opt->max_include_depth > 0 ? r.opt->max_include_depth : 32;
  r.deck = calloc(1, sizeof *r.deck);
  if (!r.deck) {
    diag_error(d, NULL, "out of memory");
    return NULL;
  }
  int rc = nl_read_source(&r, path, NULL, NULL, 1, text, &cards);
  nl_sub *top = NULL;
  if (rc == 0) {
    top = nl_build_tree(&r, &cards);
    if (!top) rc = -1;
  }
  if (rc == 0) rc = nl_flatten(&r, top);
  nl_sub_free(top);
  nl_rlist_free(&cards);
  for (int i = 0; i < r.nstack; i++) free(r.stack[i]);
  free(r.stack);
  if (rc != 0) {
    nl_deck_free(r.deck);
    return NULL;
  }
  if (!r.deck->title) r.deck->title = nl_strdup("");
  return r.deck;
}

nl_deck *nl_read_file(const char *path, const nl_options *opt, diag *d) {
  if (!path) {
    diag_error(d, NULL, "no netlist file name");
    return NULL;
  }
  return read_any(path, NULL, opt, d);
}

nl_deck *nl_read_string(const char *text, const char *name, const nl_options *opt,
                        diag *d) {
  return read_any(name ? name : "<string>", text ? text : "", opt, d);
}
