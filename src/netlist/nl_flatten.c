/* nl_flatten.c — subcircuit expansion: the tree of definitions -> flat deck.
 *
 * A scope is one instance being expanded (the top level is a scope too).  It
 * owns the port map, the parameters and the models visible there; lookups go
 * to the instantiating scope when a name is not local, so subckt parameters
 * shadow globals and models of an enclosing instance stay visible.
 * Subcircuit *definitions* are looked up lexically (the definition nesting).
 * Which tokens are nodes or element references is asked of the shape callback.
 */
#include <ctype.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nl_internal.h"

typedef struct scope scope;
struct scope {
  const scope *parent;
  const nl_sub *def;
  char *prefix; /* "" at the top, "x1.x2." inside */
  int nports;
  const char **formal;
  char **actual;
  int np, capp;
  const char **pname;
  double *pval;
  int nm, capm;
  const char **mname;
  const char **mfull; /* the deck's model name */
  nl_loc *mloc;
};

typedef struct name_ent {
  char *name;
  nl_loc loc;
} name_ent;

typedef struct flat {
  nl_reader *r;
  diag *d;
  nl_deck *deck;
  int capcards, capmodels, capdirs;
  name_ent *names; /* open addressing, for duplicate element names */
  int hcap, hn;
  int nglob, capglob;
  const char **glob; /* .global nodes: never renamed */
  long ninst;
  int depth;
  int nwarned, capwarned;
  const nl_sub **warned; /* definitions already warned about (once, not per instance) */
} flat;

/* Limits that turn a pathological deck into an error instead of a crash:
 * instance nesting is recursion in C, and fan-out multiplies cards. */
#define MAX_INSTANCES 1000000L
#define MAX_DEPTH 500
#define MAX_CARDS 20000000

/* ---- duplicate element names */

static uint32_t hash(const char *s) {
  uint32_t h = 2166136261u;
  for (; *s; s++) h = (h ^ (unsigned char)*s) * 16777619u;
  return h;
}

static int add_name(flat *F, const char *name, const nl_loc *loc) {
  if (2 * (F->hn + 1) > F->hcap) {
    int nc = F->hcap ? F->hcap * 2 : 256;
    name_ent *nt = calloc((size_t)nc, sizeof *nt);
    if (!nt) return diag_error(F->d, loc, "out of memory");
    for (int i = 0; i < F->hcap; i++) {
      if (!F->names[i].name) continue;
      uint32_t h = hash(F->names[i].name) & (uint32_t)(nc - 1);
      while (nt[h].name) h = (h + 1) & (uint32_t)(nc - 1);
      nt[h] = F->names[i];
    }
    free(F->names);
    F->names = nt;
    F->hcap = nc;
  }
  uint32_t m = (uint32_t)(F->hcap - 1), h = hash(name) & m;
  for (; F->names[h].name; h = (h + 1) & m) {
    if (strcmp(F->names[h].name, name) == 0) {
      const nl_loc *p = &F->names[h].loc;
      return nl_err(F->d, loc, name, "duplicate element name '%s' (first defined at %s:%d:%d)",
                    name, p->file, p->line, p->col);
    }
  }
  F->names[h].name = nl_strdup(name);
  if (!F->names[h].name) return diag_error(F->d, loc, "out of memory");
  F->names[h].loc = *loc;
  F->hn++;
  return 0;
}

/* ---- scopes: parameters, models, nodes */

static int lookup(void *ctx, const char *name, double *out) {
  for (const scope *s = ctx; s; s = s->parent)
    for (int i = s->np - 1; i >= 0; i--)
      if (strcmp(s->pname[i], name) == 0) {
        *out = s->pval[i];
        return 0;
      }
  return -1;
}

static int set_param(flat *F, scope *s, const char *name, double v) {
  for (int i = 0; i < s->np; i++)
    if (strcmp(s->pname[i], name) == 0) {
      s->pval[i] = v; /* redefinition in the same scope: the last one wins, as in ngspice */
      return 0;
    }
  int c2 = s->capp;
  if (nl_grow((void **)&s->pname, &s->capp, s->np + 1, sizeof *s->pname) ||
      nl_grow((void **)&s->pval, &c2, s->np + 1, sizeof *s->pval))
    return diag_error(F->d, NULL, "out of memory");
  s->pname[s->np] = name;
  s->pval[s->np++] = v;
  return 0;
}

static const char *find_model(const scope *s, const char *name) {
  for (; s; s = s->parent)
    for (int i = 0; i < s->nm; i++)
      if (strcmp(s->mname[i], name) == 0) return s->mfull[i];
  return NULL;
}

static void scope_free(scope *s) {
  free(s->prefix);
  for (int i = 0; i < s->nports; i++) free(s->actual[i]);
  free(s->actual);
  free(s->pname);
  free(s->pval);
  free(s->mname);
  free(s->mfull);
  free(s->mloc);
}

static int is_ground(const char *n) { return strcmp(n, "0") == 0 || strcmp(n, "gnd") == 0; }

static char *map_node(const flat *F, const scope *s, const char *n) {
  if (is_ground(n)) return nl_strdup("0");
  for (int i = 0; i < F->nglob; i++)
    if (strcmp(F->glob[i], n) == 0) return nl_strdup(n);
  for (int i = 0; i < s->nports; i++)
    if (strcmp(s->formal[i], n) == 0) return nl_strdup(s->actual[i]);
  return nl_concat(s->prefix, n);
}

static int is_name(const nl_rtok *t) {
  return t->kind == RT_WORD || t->kind == RT_NUMBER || t->kind == RT_BADNUM;
}

static int bad_number(flat *F, const nl_rtok *t) {
  return nl_err(F->d, &t->loc, t->text, t->err == -2 ? "number out of range" : "malformed number");
}

#define FUNCS(F) (F)->deck->funcs, (F)->deck->nfuncs

/* A value token: number, {expr}, or (for .param and models) a bare expression. */
static int eval_tok(flat *F, const scope *s, const nl_rtok *t, int bare, double *out) {
  switch (t->kind) {
  case RT_NUMBER: *out = t->num; return 0;
  case RT_EXPR:
    return nl_eval_fn(t->text, &t->loc, t->loc.col + 1, 1, lookup, (void *)s, FUNCS(F), F->d, out);
  case RT_BADNUM:
    if (t->err == -2 || !bare) return bad_number(F, t);
    return nl_eval_fn(t->text, &t->loc, t->loc.col, 1, lookup, (void *)s, FUNCS(F), F->d, out); /* "2*a" */
  case RT_WORD:
    if (bare) return nl_eval_fn(t->text, &t->loc, t->loc.col, 1, lookup, (void *)s, FUNCS(F), F->d, out);
    return nl_err(F->d, &t->loc, t->text, "expected a number");
  default: return nl_err(F->d, &t->loc, t->text, "expected a value");
  }
}

static int eval_kv(flat *F, const scope *s, const nl_kv *kv, double *out) {
  if (kv->nval == 1) return eval_tok(F, s, kv->val, 1, out);
  /* `a = b * 2` written with blanks: evaluate the tokens joined again */
  size_t n = 1;
  for (int i = 0; i < kv->nval; i++) n += strlen(kv->val[i].text) + 3;
  char *buf = malloc(n);
  if (!buf) return diag_error(F->d, &kv->loc, "out of memory");
  buf[0] = 0;
  for (int i = 0; i < kv->nval; i++) {
    const nl_rtok *t = &kv->val[i];
    if (t->kind == RT_BADNUM && t->err == -2) {
      free(buf);
      return bad_number(F, t);
    }
    strcat(buf, t->kind == RT_EXPR ? "(" : " ");
    strcat(buf, t->text);
    strcat(buf, t->kind == RT_EXPR ? ")" : " ");
  }
  int rc = nl_eval_fn(buf, &kv->val[0].loc, 0, 0, lookup, (void *)s, FUNCS(F), F->d, out);
  free(buf);
  return rc;
}

/* ---- cards */

static int default_shape(char letter, int *nn, int *nr) {
  *nr = 0;
  switch (letter) {
  case 'r': case 'l': case 'c': case 'd': case 'v': case 'i': case 'b': *nn = 2; return 0;
  case 'e': case 'g': case 's': *nn = 4; return 0;
  case 'f': case 'h': case 'w': *nn = 2, *nr = 1; return 0;
  case 'k': *nn = 0, *nr = 2; return 0;
  default: return -1;
  }
}

static void free_toks(nl_tok *t, int n) {
  for (int i = 0; i < n; i++) free(t[i].text);
  free(t);
}

/* Raw tokens -> public tokens, {expr} evaluated in s; words that look like
 * bad numbers stay words here (they may be node names). */
static nl_tok *convert(flat *F, const scope *s, const nl_rtok *rt, int n, int soft) {
  nl_tok *t = calloc((size_t)(n ? n : 1), sizeof *t);
  if (!t) {
    diag_error(F->d, n ? &rt[0].loc : NULL, "out of memory");
    return NULL;
  }
  for (int i = 0; i < n; i++) {
    t[i].loc = rt[i].loc;
    t[i].text = nl_strdup(rt[i].text);
    if (!t[i].text) {
      diag_error(F->d, &rt[i].loc, "out of memory");
      free_toks(t, n);
      return NULL;
    }
    switch (rt[i].kind) {
    case RT_NUMBER: t[i].kind = NL_NUMBER, t[i].num = rt[i].num; break;
    case RT_EXPR:
      t[i].kind = NL_NUMBER;
      if (soft) { /* .meas par('v(2)*v(1)'): not a .param expression, kept as text */
        diag q;
        diag_init(&q, NULL);
        if (nl_eval_fn(rt[i].text, &rt[i].loc, 0, 0, lookup, (void *)s, FUNCS(F), &q, &t[i].num)) {
          t[i].kind = NL_WORD;
          char *qt = malloc(strlen(rt[i].text) + 3);
          if (qt) sprintf(qt, "'%s'", rt[i].text);
          free(t[i].text);
          t[i].text = qt;
          if (!qt) {
            free_toks(t, n);
            return NULL;
          }
        }
        break;
      }
      if (eval_tok(F, s, &rt[i], 0, &t[i].num)) {
        free_toks(t, n);
        return NULL;
      }
      break;
    case RT_LPAREN: t[i].kind = NL_LPAREN; break;
    case RT_RPAREN: t[i].kind = NL_RPAREN; break;
    case RT_EQUALS: t[i].kind = NL_EQUALS; break;
    case RT_COMMA: t[i].kind = NL_COMMA; break;
    default: t[i].kind = NL_WORD; break;
    }
  }
  return t;
}

static int retext(flat *F, nl_tok *t, char *text) {
  if (!text) return diag_error(F->d, &t->loc, "out of memory");
  free(t->text);
  t->text = text;
  t->kind = NL_WORD;
  return 0;
}

static int push_card(flat *F, nl_card *c) {
  if (nl_grow((void **)&F->deck->cards, &F->capcards, F->deck->ncards + 1, sizeof *c)) {
    free(c->name);
    free_toks(c->tok, c->ntok);
    return diag_error(F->d, &c->loc, "out of memory");
  }
  F->deck->cards[F->deck->ncards++] = *c;
  return 0;
}

/* ---- B sources: "Bname n+ n- V=expr" / "I=expr"
 *
 * The expression is not evaluated here (it reads the solution: v(), i(),
 * time); the element compiles it (src/elements/bexpr.c).  The front end
 * hands it over as one word, rebuilt from the raw tokens with the original
 * spacing (so `>=`, `==` split at '=' by the lexer join again), with the
 * names that only the front end can resolve already resolved: parameters in
 * scope become their values, v() nodes are mapped like card nodes, i()
 * elements renamed like F/H references.  Card: n+ n- v|i = <expr>. */

typedef struct sbuf {
  char *p;
  size_t n, cap;
} sbuf;

static int sb_put(sbuf *b, const char *s, size_t n) {
  if (b->n + n + 1 > b->cap) {
    size_t c = 2 * (b->n + n + 1);
    char *q = realloc(b->p, c);
    if (!q) return -1;
    b->p = q;
    b->cap = c;
  }
  memcpy(b->p + b->n, s, n);
  b->n += n;
  b->p[b->n] = 0;
  return 0;
}

/* The raw tokens tok[0..n) as written (columns kept on one line). */
static int b_rejoin(const nl_rtok *t, int n, sbuf *out) {
  const nl_rtok *prev = NULL;
  int prev_end = 0;
  for (int i = 0; i < n; i++) {
    if (prev) {
      int gap = (prev->loc.file == t[i].loc.file && prev->loc.line == t[i].loc.line)
                    ? t[i].loc.col - prev_end : 1;
      for (int g = 0; g < gap; g++)
        if (sb_put(out, " ", 1)) return -1;
    }
    int len = (int)strlen(t[i].text);
    if (t[i].kind == RT_EXPR) {
      if (sb_put(out, "(", 1) || sb_put(out, t[i].text, (size_t)len) || sb_put(out, ")", 1))
        return -1;
      len += 2;
    } else if (sb_put(out, t[i].text, (size_t)len)) {
      return -1;
    }
    prev = &t[i];
    prev_end = t[i].loc.col + len;
  }
  return out->p ? 0 : sb_put(out, "", 0);
}

/* Resolve parameters and v()/i() names in the rejoined text. */
static int b_resolve(flat *F, const scope *s, const char *x, sbuf *out) {
  size_t i = 0;
  while (x[i]) {
    unsigned char c = (unsigned char)x[i];
    if (isdigit(c) || (c == '.' && isdigit((unsigned char)x[i + 1]))) { /* a number, suffix and all */
      size_t j = i;
      while (isdigit((unsigned char)x[j]) || x[j] == '.') j++;
      if ((x[j] == 'e') && (isdigit((unsigned char)x[j + 1]) ||
                            ((x[j + 1] == '+' || x[j + 1] == '-') && isdigit((unsigned char)x[j + 2])))) {
        j += 2;
        while (isdigit((unsigned char)x[j])) j++;
      }
      while (isalpha((unsigned char)x[j])) j++;
      if (sb_put(out, x + i, j - i)) return -1;
      i = j;
      continue;
    }
    if (!(isalpha(c) || c == '_')) {
      if (sb_put(out, x + i, 1)) return -1;
      i++;
      continue;
    }
    size_t j = i;
    while (isalnum((unsigned char)x[j]) || x[j] == '_') j++;
    size_t k = j;
    while (x[k] == ' ') k++;
    int is_vi = j - i == 1 && (x[i] == 'v' || x[i] == 'i') && x[k] == '(';
    if (is_vi) { /* v(a[,b]) / i(name): names up to ',' / ')' */
      char kind = x[i];
      if (sb_put(out, x + i, 1) || sb_put(out, "(", 1)) return -1;
      k++;
      for (;;) {
        while (x[k] == ' ') k++;
        size_t e = k;
        while (x[e] && x[e] != ',' && x[e] != ')') e++;
        size_t te = e;
        while (te > k && x[te - 1] == ' ') te--;
        char *name = nl_strndup(x + k, te - k);
        if (!name) return -1;
        char *m = te == k ? nl_strdup("") : kind == 'v' ? map_node(F, s, name) : nl_concat(s->prefix, name);
        free(name);
        if (!m) return -1;
        int rc = sb_put(out, m, strlen(m));
        free(m);
        if (rc) return -1;
        if (!x[e]) return 0; /* unclosed: the element's parser says so */
        if (sb_put(out, x + e, 1)) return -1;
        k = e + 1;
        if (x[e] == ')') break;
      }
      i = k;
      continue;
    }
    char name[128];
    double v;
    if (x[k] != '(' && j - i < sizeof name) {
      memcpy(name, x + i, j - i);
      name[j - i] = 0;
      if (lookup((void *)s, name, &v) == 0) {
        char num[40];
        snprintf(num, sizeof num, "(%.17g)", v);
        if (sb_put(out, num, strlen(num))) return -1;
        i = j;
        continue;
      }
    }
    if (sb_put(out, x + i, j - i)) return -1;
    i = j;
  }
  return out->p ? 0 : sb_put(out, "", 0);
}

static int emit_bcard(flat *F, const scope *s, const nl_rcard *rc) {
  const nl_rtok *rt = rc->tok + 1;
  int n = rc->ntok - 1;
  const char *name0 = rc->tok[0].text;
  if (n < 4 || !is_name(&rt[0]) || !is_name(&rt[1]) || rt[2].kind != RT_WORD ||
      (strcmp(rt[2].text, "v") && strcmp(rt[2].text, "i")) || rt[3].kind != RT_EQUALS || n < 5)
    return nl_err(F->d, &rc->tok[0].loc, name0,
                  "a B source is 'Bname n+ n- V=expression' or 'Bname n+ n- I=expression'");
  nl_card c = {0};
  c.letter = 'b';
  c.loc = rc->tok[0].loc;
  c.ntok = 5;
  c.name = nl_concat(s->prefix, name0);
  c.tok = calloc(5, sizeof *c.tok);
  sbuf raw = {0}, res = {0};
  int err = !c.name || !c.tok || b_rejoin(rt + 4, n - 4, &raw) || b_resolve(F, s, raw.p, &res);
  if (!err) {
    const char *text[5] = {NULL, NULL, rt[2].text, "=", res.p};
    nl_tok_kind kind[5] = {NL_WORD, NL_WORD, NL_WORD, NL_EQUALS, NL_WORD};
    for (int i = 0; i < 5 && !err; i++) {
      c.tok[i].kind = kind[i];
      c.tok[i].loc = rt[i < 4 ? i : 4].loc;
      c.tok[i].text = i < 2 ? map_node(F, s, rt[i].text) : nl_strdup(text[i]);
      err = !c.tok[i].text;
    }
  }
  free(raw.p);
  free(res.p);
  if (err) {
    diag_error(F->d, &c.loc, "out of memory");
  } else if (!(err = add_name(F, c.name, &c.loc))) {
    return push_card(F, &c);
  }
  free(c.name);
  if (c.tok) free_toks(c.tok, 5);
  return -1;
}

static int emit_card(flat *F, const scope *s, const nl_rcard *rc) {
  if (rc->tok[0].text[0] == 'b') return emit_bcard(F, s, rc);
  const nl_rtok *rt = rc->tok + 1;
  const char *name0 = rc->tok[0].text;
  nl_card c = {0};
  c.letter = name0[0];
  c.loc = rc->tok[0].loc;
  c.ntok = rc->ntok - 1;
  c.name = nl_concat(s->prefix, name0);
  if (!c.name) return diag_error(F->d, &c.loc, "out of memory");
  c.tok = convert(F, s, rt, c.ntok, 0);
  if (!c.tok) {
    free(c.name);
    return -1;
  }
  int nn = 0, nr = 0, err;
  const nl_options *o = F->r->opt;
  err = o->shape ? o->shape(o->shape_ctx, c.letter, &c, &nn, &nr) : default_shape(c.letter, &nn, &nr);
  if (err != 0 && c.letter == 'a') {
    err = nl_err(F->d, &c.loc, name0,
                 "'%s' is an XSPICE code-model device (A card): ipsim does not run XSPICE "
                 "models; replace it by an equivalent circuit (a B/E source, a switch)",
                 name0);
    goto fail;
  }
  if (err != 0) {
    err = nl_err(F->d, &c.loc, name0, "unknown element type '%c'", c.letter);
    goto fail;
  }
  if (nn < 0) {
    /* variable node count: leading words, the last of them the model name */
    nn = 0; /* node names may be numbers ("N1 3 0 mod") */
    while (nn < c.ntok && is_name(&rt[nn]) && !(nn + 1 < c.ntok && rt[nn + 1].kind == RT_EQUALS))
      nn++;
    if (nn == 0) {
      err = nl_err(F->d, &c.loc, name0, "element '%s' needs nodes and a model name", name0);
      goto fail;
    }
    nn--;
  }
  if (nr < 0) nr = 0;
  if (nn + nr > c.ntok) {
    err = nl_err(F->d, &c.loc, name0, "element '%s' needs %d node%s%s%s", name0, nn,
                 nn == 1 ? "" : "s", nr ? " and element references" : "",
                 c.ntok ? "" : ", found none");
    goto fail;
  }
  for (int i = 0; i < nn + nr; i++) {
    if (!is_name(&rt[i])) {
      err = nl_err(F->d, &rt[i].loc, rt[i].text, i < nn ? "expected a node name" : "expected an element name");
      goto fail;
    }
    char *t = i < nn ? map_node(F, s, rt[i].text) : nl_concat(s->prefix, rt[i].text);
    if ((err = retext(F, &c.tok[i], t))) goto fail;
  }
  for (int i = nn + nr; i < c.ntok; i++) {
    const nl_rtok *t = &rt[i];
    int followed_eq = i + 1 < c.ntok && rt[i + 1].kind == RT_EQUALS;
    const char *m = NULL;
    if (is_name(t) && !followed_eq && (t->kind != RT_NUMBER || strpbrk(t->text, "abcdefghijklmnopqrstuvwxyz")))
      m = find_model(s, t->text);
    double pv;
    if (m) {
      if ((err = retext(F, &c.tok[i], nl_strdup(m)))) goto fail;
    } else if (t->kind == RT_WORD && !followed_eq && !(i + 1 < c.ntok && rt[i + 1].kind == RT_LPAREN) &&
               lookup((void *)s, t->text, &pv) == 0) {
      /* a bare .param name as a value (ngspice substitutes it: PULSE(0 vdd 1n ...)) */
      c.tok[i].kind = NL_NUMBER;
      c.tok[i].num = pv;
    } else if (t->kind == RT_BADNUM) {
      err = bad_number(F, t);
      goto fail;
    }
  }
  if ((err = add_name(F, c.name, &c.loc))) goto fail;
  return push_card(F, &c);
fail:
  free(c.name);
  free_toks(c.tok, c.ntok);
  return -1;
}

/* ---- models */

static int emit_model(flat *F, scope *s, const nl_rcard *rc) {
  const nl_rtok *t = rc->tok;
  if (rc->ntok < 3 || !is_name(&t[1]) || t[2].kind != RT_WORD)
    return nl_err(F->d, &t[0].loc, rc->ntok > 1 ? t[1].text : t[0].text,
                  "'.model' needs a name and a type");
  for (int i = 0; i < s->nm; i++)
    if (strcmp(s->mname[i], t[1].text) == 0)
      return nl_err(F->d, &t[1].loc, t[1].text, "duplicate model '%s' (first defined at %s:%d)",
                    t[1].text, s->mloc[i].file, s->mloc[i].line);
  nl_model m = {0};
  int cap = 0;
  m.loc = t[0].loc;
  m.name = nl_concat(s->prefix, t[1].text);
  m.type = nl_strdup(t[2].text);
  if (!m.name || !m.type) goto oom;
  for (int i = 3; i < rc->ntok;) {
    if (t[i].kind == RT_LPAREN || t[i].kind == RT_RPAREN || t[i].kind == RT_COMMA) {
      i++;
      continue;
    }
    /* ngspice also takes `RON 0.001` without '=' */
    int eq = i + 1 < rc->ntok && t[i + 1].kind == RT_EQUALS;
    int vi = eq ? i + 2 : i + 1;
    if (t[i].kind != RT_WORD || vi >= rc->ntok ||
        (!eq && t[vi].kind != RT_NUMBER && t[vi].kind != RT_EXPR && t[vi].kind != RT_BADNUM)) {
      nl_err(F->d, &t[i].loc, t[i].text, "expected 'name=value' in .model '%s'", t[1].text);
      goto fail;
    }
    if (nl_grow((void **)&m.param, &cap, m.nparam + 1, sizeof *m.param)) goto oom;
    nl_model_param *p = &m.param[m.nparam];
    p->loc = t[i].loc;
    p->word = NULL;
    diag quiet;
    diag_init(&quiet, NULL);
    quiet.quiet = 1;
    double dummy;
    if (t[vi].kind == RT_WORD &&
        nl_eval(t[vi].text, &t[vi].loc, t[vi].loc.col, 1, lookup, (void *)s, &quiet, &dummy)) {
      /* a word value (hbridge mode=unipolar): the element checks it */
      if (!(p->word = nl_strdup(t[vi].text))) goto oom;
      p->num = NAN;
    } else if (eval_tok(F, s, &t[vi], 1, &p->num)) goto fail;
    if (!(p->key = nl_strdup(t[i].text))) goto oom;
    m.nparam++;
    i = vi + 1;
  }
  nl_deck *dk = F->deck;
  int c2 = s->capm, c3 = s->capm;
  if (nl_grow((void **)&dk->models, &F->capmodels, dk->nmodels + 1, sizeof *dk->models) ||
      nl_grow((void **)&s->mname, &s->capm, s->nm + 1, sizeof *s->mname) ||
      nl_grow((void **)&s->mfull, &c2, s->nm + 1, sizeof *s->mfull) ||
      nl_grow((void **)&s->mloc, &c3, s->nm + 1, sizeof *s->mloc))
    goto oom;
  dk->models[dk->nmodels++] = m;
  s->mname[s->nm] = t[1].text;
  s->mfull[s->nm] = m.name;
  s->mloc[s->nm++] = m.loc;
  return 0;
oom:
  diag_error(F->d, &t[0].loc, "out of memory");
fail:
  free(m.name);
  free(m.type);
  for (int i = 0; i < m.nparam; i++) free(m.param[i].key), free(m.param[i].word);
  free(m.param);
  return -1;
}

/* ---- directives */

static int emit_dir(flat *F, const scope *s, const nl_rcard *rc) {
  nl_directive dv = {0};
  const char *n = rc->tok[0].text + 1;
  if (strcmp(n, "option") == 0 || strcmp(n, "opt") == 0) n = "options";
  dv.name = nl_strdup(n);
  dv.loc = rc->tok[0].loc;
  dv.ntok = rc->ntok - 1;
  int soft = !strcmp(n, "meas") || !strcmp(n, "measure");
  dv.tok = dv.name ? convert(F, s, rc->tok + 1, dv.ntok, soft) : NULL;
  int err = dv.tok ? 0 : -1;
  for (int i = 0; i < dv.ntok && !err; i++) {
    if (rc->tok[i + 1].kind == RT_BADNUM) err = bad_number(F, &rc->tok[i + 1]);
    else if (dv.tok[i].kind == NL_WORD && strcmp(dv.tok[i].text, "gnd") == 0)
      err = retext(F, &dv.tok[i], nl_strdup("0"));
  }
  nl_deck *dk = F->deck;
  if (!err && nl_grow((void **)&dk->dirs, &F->capdirs, dk->ndirs + 1, sizeof *dk->dirs))
    err = diag_error(F->d, &dv.loc, "out of memory");
  if (err) {
    if (!dv.name) diag_error(F->d, &dv.loc, "out of memory");
    free(dv.name);
    if (dv.tok) free_toks(dv.tok, dv.ntok);
    return -1;
  }
  dk->dirs[dk->ndirs++] = dv;
  return 0;
}

/* ---- instances */

static int flatten_body(flat *F, scope *s);

static const nl_sub *find_sub(const nl_sub *where, const char *name) {
  for (; where; where = where->parent)
    for (int i = 0; i < where->nsubs; i++)
      if (strcmp(where->subs[i]->name, name) == 0) return where->subs[i];
  return NULL;
}

static int emit_inst(flat *F, const scope *s, const nl_rcard *rc) {
  const nl_rtok *t = rc->tok;
  const char *name0 = t[0].text;
  int j = 1;
  while (j < rc->ntok && is_name(&t[j]) && !(j + 1 < rc->ntok && t[j + 1].kind == RT_EQUALS) &&
         strncmp(t[j].text, "params:", 7) != 0)
    j++;
  if (j < 2) return nl_err(F->d, &t[0].loc, name0, "missing subcircuit name");
  const nl_rtok *st = &t[j - 1];
  int nn = j - 2;
  const nl_sub *def = find_sub(s->def, st->text);
  if (!def) return nl_err(F->d, &st->loc, st->text, "unknown subcircuit '%s'", st->text);
  for (const scope *p = s; p; p = p->parent)
    if (p->def == def)
      return nl_err(F->d, &t[0].loc, name0, "recursive subcircuit '%s' (instantiated inside itself)",
                    def->name);
  if (nn != def->nports)
    return nl_err(F->d, &t[0].loc, name0, "'%s' connects %d node%s but subcircuit '%s' has %d port%s",
                  name0, nn, nn == 1 ? "" : "s", def->name, def->nports, def->nports == 1 ? "" : "s");
  if (++F->ninst > MAX_INSTANCES || F->deck->ncards > MAX_CARDS)
    return nl_err(F->d, &t[0].loc, name0, "more than %ld subcircuit instances", MAX_INSTANCES);
  if (F->depth >= MAX_DEPTH)
    return nl_err(F->d, &t[0].loc, name0, "subcircuits nested deeper than %d", MAX_DEPTH);
  if (j < rc->ntok && strcmp(t[j].text, "params:") == 0) j++;
  nl_kv *kv = NULL;
  int nkv = 0, err = 0;
  double *val = NULL;
  scope in = {0};
  if (nl_parse_kvs(F->d, t, rc->ntok, j, &kv, &nkv)) return -1;
  val = calloc((size_t)(nkv ? nkv : 1), sizeof *val);
  if (!val) err = diag_error(F->d, &t[0].loc, "out of memory");
  for (int i = 0; i < nkv && !err; i++) {
    int k = 0;
    while (k < def->nparams && strcmp(def->params[k].key, kv[i].key) != 0) k++;
    if (k == def->nparams)
      err = nl_err(F->d, &kv[i].loc, kv[i].key, "unknown parameter '%s' for subcircuit '%s'",
                   kv[i].key, def->name);
    else
      err = eval_kv(F, s, &kv[i], &val[i]); /* instance values: in the caller's scope */
  }
  in.parent = s;
  in.def = def;
  if (!err) {
    char *p1 = nl_concat(s->prefix, name0);
    in.prefix = p1 ? nl_concat(p1, ".") : NULL;
    if (!in.prefix) err = diag_error(F->d, &t[0].loc, "out of memory");
    else err = add_name(F, p1, &t[0].loc);
    free(p1);
  }
  if (!err && nn) {
    in.formal = def->ports;
    in.actual = calloc((size_t)nn, sizeof *in.actual);
    if (!in.actual) err = diag_error(F->d, &t[0].loc, "out of memory");
    for (int i = 0; i < nn && !err; i++) {
      in.actual[i] = map_node(F, s, t[1 + i].text);
      in.nports = i + 1;
      if (!in.actual[i]) err = diag_error(F->d, &t[0].loc, "out of memory");
    }
  }
  /* defaults in order, each seeing the ones before it (and overrides) */
  for (int k = 0; k < def->nparams && !err; k++) {
    int o = -1;
    for (int i = 0; i < nkv; i++)
      if (strcmp(kv[i].key, def->params[k].key) == 0) o = i;
    double v;
    if (o >= 0) v = val[o];
    else err = eval_kv(F, &in, &def->params[k], &v);
    if (!err) err = set_param(F, &in, def->params[k].key, v);
  }
  F->depth++;
  if (!err) err = flatten_body(F, &in);
  F->depth--;
  scope_free(&in);
  free(kv);
  free(val);
  return err;
}

static int add_global(flat *F, const nl_rcard *rc) {
  for (int i = 1; i < rc->ntok; i++) {
    if (!is_name(&rc->tok[i])) return nl_err(F->d, &rc->tok[i].loc, rc->tok[i].text, "expected a node name");
    if (nl_grow((void **)&F->glob, &F->capglob, F->nglob + 1, sizeof *F->glob))
      return diag_error(F->d, NULL, "out of memory");
    F->glob[F->nglob++] = rc->tok[i].text;
  }
  return 0;
}

static int warn_once(flat *F, const nl_sub *def, const nl_rcard *c) {
  for (int i = 0; i < F->nwarned; i++)
    if (F->warned[i] == def) return 0;
  if (nl_grow((void **)&F->warned, &F->capwarned, F->nwarned + 1, sizeof *F->warned))
    return diag_error(F->d, NULL, "out of memory");
  F->warned[F->nwarned++] = def;
  diag_warn(F->d, &c->tok[0].loc, "'%s' inside subcircuit '%s' ignored", c->tok[0].text, def->name);
  return 0;
}

/* .func name(a, b) {expr} | = expr | expr: the body kept as text, evaluated
 * at each call (nl_expr.c) */
static int add_func(flat *F, const nl_rcard *c) {
  const nl_rtok *t = c->tok;
  int n = c->ntok, i = 2;
  if (n < 4 || t[1].kind != RT_WORD || t[2].kind != RT_LPAREN)
    return nl_err(F->d, &t[0].loc, n > 1 ? t[1].text : t[0].text, "expected '.func name(args) {expression}'");
  nl_deck *dk = F->deck;
  nl_func *fv = realloc(dk->funcs, (size_t)(dk->nfuncs + 1) * sizeof *fv);
  if (!fv) return diag_error(F->d, &t[0].loc, "out of memory");
  dk->funcs = fv;
  nl_func *f = memset(&fv[dk->nfuncs++], 0, sizeof *f);
  f->loc = t[0].loc;
  if (!(f->name = nl_strdup(t[1].text))) return diag_error(F->d, &t[0].loc, "out of memory");
  for (i = 3; i < n && t[i].kind != RT_RPAREN; i++) {
    if (t[i].kind == RT_COMMA) continue;
    if (t[i].kind != RT_WORD) return nl_err(F->d, &t[i].loc, t[i].text, "expected an argument name");
    char **a = realloc(f->args, (size_t)(f->nargs + 1) * sizeof *a);
    if (!a) return diag_error(F->d, &t[i].loc, "out of memory");
    f->args = a;
    if (!(a[f->nargs++] = nl_strdup(t[i].text))) return diag_error(F->d, &t[i].loc, "out of memory");
  }
  i++;
  if (i < n && t[i].kind == RT_EQUALS) i++;
  if (i >= n) return nl_err(F->d, &t[0].loc, f->name, "'.func %s' has no body", f->name);
  size_t len = 1;
  for (int j = i; j < n; j++) len += strlen(t[j].text) + 3;
  if (!(f->body = malloc(len))) return diag_error(F->d, &t[0].loc, "out of memory");
  f->body[0] = 0;
  for (int j = i; j < n; j++) { /* a body written with blanks or as {expr} */
    strcat(f->body, t[j].kind == RT_EXPR ? "(" : " ");
    strcat(f->body, t[j].text);
    strcat(f->body, t[j].kind == RT_EXPR ? ")" : " ");
  }
  f->loc = t[i].loc;
  return 0;
}

static int flatten_body(flat *F, scope *s) {
  const nl_sub *def = s->def;
  if (!s->parent) /* .func before .param: a value may call a function */
    for (int i = 0; i < def->nitems; i++)
      if (nl_is_dot(def->items[i], "func") && add_func(F, def->items[i])) return -1;
  /* .param and .model first: a card may use a value written below it */
  for (int i = 0; i < def->nitems; i++) {
    const nl_rcard *c = def->items[i];
    if (nl_is_dot(c, "param")) {
      nl_kv *kv;
      int nkv;
      if (nl_parse_kvs(F->d, c->tok, c->ntok, 1, &kv, &nkv)) return -1;
      int err = 0;
      for (int k = 0; k < nkv && !err; k++) {
        double v;
        err = eval_kv(F, s, &kv[k], &v);
        const nl_options *o = F->r->opt;
        if (!s->parent && o)
          for (int j = 0; j < o->noverride; j++)
            if (!strcmp(o->override_name[j], kv[k].key)) v = o->override_val[j];
        if (!err) err = set_param(F, s, kv[k].key, v);
      }
      free(kv);
      if (err) return -1;
    } else if (nl_is_dot(c, "global")) {
      if (add_global(F, c)) return -1;
    }
  }
  if (!s->parent && s->np) { /* record the top-level values */
    nl_deck *dk = F->deck;
    dk->param_names = calloc((size_t)s->np, sizeof *dk->param_names);
    dk->param_vals = calloc((size_t)s->np, sizeof *dk->param_vals);
    if (!dk->param_names || !dk->param_vals) return diag_error(F->d, NULL, "out of memory");
    for (int i = 0; i < s->np; i++) {
      dk->param_names[i] = nl_strdup(s->pname[i]);
      if (!dk->param_names[i]) return diag_error(F->d, NULL, "out of memory");
      dk->param_vals[i] = s->pval[i];
      dk->nparams = i + 1;
    }
  }
  for (int i = 0; i < def->nitems; i++)
    if (nl_is_dot(def->items[i], "model") && emit_model(F, s, def->items[i])) return -1;
  for (int i = 0; i < def->nitems; i++) {
    const nl_rcard *c = def->items[i];
    const char *w = c->tok[0].text;
    int err = 0;
    if (w[0] != '.') {
      err = w[0] == 'x' ? emit_inst(F, s, c) : emit_card(F, s, c);
    } else if (nl_is_dot(c, "param") || nl_is_dot(c, "model") || nl_is_dot(c, "global") ||
               nl_is_dot(c, "endl") || (!def->name && nl_is_dot(c, "func"))) {
      continue;
    } else if (def->name) {
      err = warn_once(F, def, c);
    } else {
      err = emit_dir(F, s, c);
    }
    if (err) return -1;
  }
  return 0;
}

int nl_flatten(nl_reader *r, const nl_sub *top) {
  flat F = {0};
  F.r = r;
  F.d = r->d;
  F.deck = r->deck;
  scope s = {0};
  s.def = top;
  s.prefix = nl_strdup("");
  int rc = s.prefix ? flatten_body(&F, &s) : diag_error(r->d, NULL, "out of memory");
  scope_free(&s);
  for (int i = 0; i < F.hcap; i++) free(F.names[i].name);
  free(F.names);
  free(F.glob);
  free(F.warned);
  return rc;
}
