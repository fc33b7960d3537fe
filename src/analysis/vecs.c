/* vecs.c — the stored vectors of a run and ngspice's vector expressions
 * (vecs.h).  Evaluation is elementwise, a scalar (length 1) broadcast
 * against a vector, as ngspice does. */
#include "vecs.h"

#include <ctype.h>
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *sdup(const char *s) {
  char *r = malloc(strlen(s) + 1);
  if (r) strcpy(r, s);
  return r;
}

void an_plot_free(an_plot *p) {
  for (int i = 0; i < p->nvec; i++) {
    free(p->vec[i].name);
    free(p->vec[i].v);
  }
  free(p->vec);
  memset(p, 0, sizeof *p);
}

int an_plot_begin(an_plot *p, int nvars, const char *const *names) {
  an_plot_free(p);
  p->vec = calloc((size_t)nvars, sizeof *p->vec);
  if (!p->vec) return -1;
  p->nvec = nvars;
  for (int i = 0; i < nvars; i++)
    if (!(p->vec[i].name = sdup(names[i]))) return -1;
  return 0;
}

int an_plot_add_point(an_plot *p, const double *row) {
  if (p->npts == p->cap) {
    long nc = p->cap ? 2 * p->cap : 1024;
    for (int i = 0; i < p->nvec; i++) {
      double *v = realloc(p->vec[i].v, (size_t)nc * sizeof *v);
      if (!v) return -1;
      p->vec[i].v = v;
    }
    p->cap = nc;
  }
  for (int i = 0; i < p->nvec; i++) {
    p->vec[i].v[p->npts] = row[i];
    p->vec[i].n = p->npts + 1;
  }
  p->npts++;
  return 0;
}

const an_vec *an_plot_find(const an_plot *p, const char *name) {
  char buf[600];
  for (int pass = 0; pass < 2; pass++) {
    for (int i = p->nvec - 1; i >= 0; i--)
      if (!strcmp(p->vec[i].name, name)) return &p->vec[i];
    /* a bare node name is its voltage; "v(a, b)" written with blanks */
    if (pass || strchr(name, '(')) break;
    snprintf(buf, sizeof buf, "v(%.500s)", name);
    name = buf;
  }
  return NULL;
}

int an_plot_set(an_plot *p, const char *name, double *v, long n) {
  for (int i = 0; i < p->nvec; i++)
    if (!strcmp(p->vec[i].name, name)) {
      free(p->vec[i].v);
      p->vec[i].v = v;
      p->vec[i].n = n;
      return 0;
    }
  an_vec *nv = realloc(p->vec, (size_t)(p->nvec + 1) * sizeof *nv);
  if (!nv) return -1;
  p->vec = nv;
  char *nm = sdup(name);
  if (!nm) return -1;
  nv[p->nvec++] = (an_vec){nm, v, n};
  return 0;
}

/* ---- expressions */

typedef struct val {
  double *v;
  long n;
} val;

typedef struct vx {
  const char *s;
  size_t pos;
  const an_plot *p;
  an_scalar_fn look;
  void *ctx;
  const nl_loc *loc;
  diag *d;
  int depth;
} vx;

static int verr(vx *e, const char *msg) {
  return diag_error(e->d, e->loc, "%s in '%s' at '%.20s'", msg, e->s, e->s + e->pos);
}

static void ws(vx *e) {
  while (isspace((unsigned char)e->s[e->pos])) e->pos++;
}

static int mkval(val *r, long n) {
  r->v = calloc((size_t)(n > 0 ? n : 1), sizeof *r->v);
  r->n = n;
  return r->v ? 0 : -1;
}

static int expr(vx *e, val *r);

static int binop(vx *e, val *a, val *b, char op) {
  long n = a->n > b->n ? a->n : b->n;
  if (a->n != b->n && a->n != 1 && b->n != 1) {
    free(b->v);
    return verr(e, "vectors of different lengths");
  }
  val r;
  if (mkval(&r, n)) return verr(e, "out of memory");
  for (long i = 0; i < n; i++) {
    double x = a->v[a->n == 1 ? 0 : i], y = b->v[b->n == 1 ? 0 : i];
    switch (op) {
    case '+': r.v[i] = x + y; break;
    case '-': r.v[i] = x - y; break;
    case '*': r.v[i] = x * y; break;
    case '/': r.v[i] = y != 0 ? x / y : (x == 0 ? 0 : copysign(HUGE_VAL, x)); break;
    case '<': r.v[i] = x < y; break;
    case '>': r.v[i] = x > y; break;
    default: r.v[i] = pow(x, y); break;
    }
  }
  free(a->v);
  free(b->v);
  *a = r;
  return 0;
}

/* ngspice's vector functions that reduce a vector to a scalar or work on the
 * time axis; the others are elementwise. */
static int func(vx *e, const char *name, val *a) {
  const an_vec *tv = e->p->nvec ? &e->p->vec[0] : NULL;
  const double *t = tv && tv->n == a->n ? tv->v : NULL;
  long n = a->n;
  double acc = 0;
  if (!strcmp(name, "mean") || !strcmp(name, "vecmax") || !strcmp(name, "vecmin") ||
      !strcmp(name, "maximum") || !strcmp(name, "minimum") || !strcmp(name, "length") ||
      !strcmp(name, "rms")) {
    if (!strcmp(name, "length")) acc = (double)n;
    else if (!strcmp(name, "mean")) {
      for (long i = 0; i < n; i++) acc += a->v[i];
      acc /= (double)n;
    } else if (!strcmp(name, "rms")) { /* over time, trapezoidal, as ngspice's rms() */
      if (!t || n < 2) {
        for (long i = 0; i < n; i++) acc += a->v[i] * a->v[i];
        acc = sqrt(acc / (double)n);
      } else {
        for (long i = 1; i < n; i++)
          acc += 0.5 * (t[i] - t[i - 1]) * (a->v[i] * a->v[i] + a->v[i - 1] * a->v[i - 1]);
        acc = sqrt(acc / (t[n - 1] - t[0]));
      }
    } else {
      int mx = strstr(name, "max") != NULL;
      acc = a->v[0];
      for (long i = 1; i < n; i++) acc = mx ? fmax(acc, a->v[i]) : fmin(acc, a->v[i]);
    }
    free(a->v);
    if (mkval(a, 1)) return verr(e, "out of memory");
    a->v[0] = acc;
    return 0;
  }
  if (!strcmp(name, "integ") || !strcmp(name, "deriv") || !strcmp(name, "avg")) {
    if (!t) return verr(e, "integ/deriv/avg need a vector of the run");
    val r;
    if (mkval(&r, n)) return verr(e, "out of memory");
    for (long i = 0; i < n; i++) {
      if (name[0] == 'i' || name[1] == 'v') {
        if (i) acc += 0.5 * (t[i] - t[i - 1]) * (a->v[i] + a->v[i - 1]);
        r.v[i] = name[0] == 'i' ? acc : (i && t[i] > t[0] ? acc / (t[i] - t[0]) : a->v[0]);
      } else {
        long i0 = i ? i - 1 : 0, i1 = i < n - 1 ? i + 1 : n - 1;
        r.v[i] = t[i1] > t[i0] ? (a->v[i1] - a->v[i0]) / (t[i1] - t[i0]) : 0;
      }
    }
    free(a->v);
    *a = r;
    return 0;
  }
  static const char *const el[] = {"abs", "sqrt", "exp", "ln", "log", "log10", "sin", "cos",
                                   "tan", "atan", "floor", "ceil", "mag", "real", "db", NULL};
  int k = 0;
  while (el[k] && strcmp(el[k], name)) k++;
  if (!el[k]) return verr(e, "unknown vector function");
  for (long i = 0; i < n; i++) {
    double x = a->v[i];
    switch (k) {
    case 0: case 12: x = fabs(x); break;
    case 1: x = sqrt(x); break;
    case 2: x = exp(x); break;
    case 3: case 4: x = log(x); break;
    case 5: x = log10(x); break;
    case 6: x = sin(x); break;
    case 7: x = cos(x); break;
    case 8: x = tan(x); break;
    case 9: x = atan(x); break;
    case 10: x = floor(x); break;
    case 11: x = ceil(x); break;
    case 13: break;
    default: x = 20 * log10(fabs(x)); break;
    }
    a->v[i] = x;
  }
  return 0;
}

static int number(const char *s, size_t *len, double *v) {
  char *end;
  double x = strtod(s, &end);
  if (end == s) return -1;
  static const struct { const char *s; double f; } suf[] = {
      {"meg", 1e6}, {"f", 1e-15}, {"p", 1e-12}, {"n", 1e-9}, {"u", 1e-6},
      {"m", 1e-3},  {"k", 1e3},   {"g", 1e9},   {"t", 1e12}};
  for (size_t i = 0; i < sizeof suf / sizeof suf[0]; i++)
    if (!strncmp(end, suf[i].s, strlen(suf[i].s))) {
      x *= suf[i].f;
      end += strlen(suf[i].s);
      break;
    }
  while (isalpha((unsigned char)*end)) end++;
  *len = (size_t)(end - s);
  *v = x;
  return 0;
}

static int primary(vx *e, val *r) {
  ws(e);
  const char *s = e->s + e->pos;
  if (++e->depth > 200) return verr(e, "expression nested too deeply");
  if (*s == '(') {
    e->pos++;
    if (expr(e, r)) return -1;
    ws(e);
    if (e->s[e->pos] != ')') {
      free(r->v);
      return verr(e, "expected ')'");
    }
    e->pos++;
  } else if (isdigit((unsigned char)*s) || (*s == '.' && isdigit((unsigned char)s[1]))) {
    size_t len = 1;
    double x = 0;
    number(s, &len, &x);
    e->pos += len;
    if (mkval(r, 1)) return verr(e, "out of memory");
    r->v[0] = x;
  } else if (isalpha((unsigned char)*s) || *s == '_' || *s == '@') {
    size_t n = 0;
    while (s[n] && (isalnum((unsigned char)s[n]) || strchr("_#@.[]:", s[n]) != NULL)) {
      if (s[n] == '[' && s[0] != '@') break; /* indexing, not @x[sig] */
      n++;
      if (s[0] == '@' && s[n - 1] == ']') break;
    }
    char name[512];
    if (n >= sizeof name - 8) return verr(e, "name too long");
    memcpy(name, s, n);
    name[n] = 0;
    e->pos += n;
    ws(e);
    int is_vi = (!strcmp(name, "v") || !strcmp(name, "i")) && e->s[e->pos] == '(';
    if (is_vi) { /* v(a), v(a,b), i(x): one vector name, blanks dropped */
      size_t k = n;
      name[k++] = '(';
      e->pos++;
      while (e->s[e->pos] && e->s[e->pos] != ')' && k < sizeof name - 2) {
        if (!isspace((unsigned char)e->s[e->pos])) name[k++] = e->s[e->pos];
        e->pos++;
      }
      if (e->s[e->pos] != ')') return verr(e, "expected ')'");
      e->pos++;
      name[k++] = ')';
      name[k] = 0;
    } else if (e->s[e->pos] == '(') {
      e->pos++;
      if (expr(e, r)) return -1;
      ws(e);
      if (e->s[e->pos] != ')') {
        free(r->v);
        return verr(e, "expected ')'");
      }
      e->pos++;
      if (func(e, name, r)) {
        free(r->v);
        return -1;
      }
      goto index;
    }
    const an_vec *v = an_plot_find(e->p, name);
    double sc;
    if (v) {
      if (mkval(r, v->n)) return verr(e, "out of memory");
      memcpy(r->v, v->v, (size_t)v->n * sizeof *r->v);
    } else if (e->look && e->look(e->ctx, name, &sc) == 0) {
      if (mkval(r, 1)) return verr(e, "out of memory");
      r->v[0] = sc;
    } else if (!strcmp(name, "pi")) {
      if (mkval(r, 1)) return verr(e, "out of memory");
      r->v[0] = M_PI;
    } else {
      return diag_error(e->d, e->loc, "no vector or measurement named '%s'", name);
    }
  } else {
    return verr(e, "unexpected character");
  }
index:
  ws(e);
  if (e->s[e->pos] == '[') { /* x[i]: one element */
    char *end;
    double ix = strtod(e->s + e->pos + 1, &end);
    if (*end != ']' || ix < 0 || ix >= (double)r->n) {
      free(r->v);
      return verr(e, "bad index");
    }
    r->v[0] = r->v[(long)ix];
    r->n = 1;
    e->pos = (size_t)(end - e->s) + 1;
  }
  e->depth--;
  return 0;
}

static int unary(vx *e, val *r) {
  ws(e);
  char c = e->s[e->pos];
  if (c == '-' || c == '+') {
    e->pos++;
    if (++e->depth > 200) return verr(e, "expression nested too deeply");
    if (unary(e, r)) return -1;
    e->depth--;
    if (c == '-')
      for (long i = 0; i < r->n; i++) r->v[i] = -r->v[i];
    return 0;
  }
  if (primary(e, r)) return -1;
  ws(e);
  if (e->s[e->pos] == '^') {
    e->pos++;
    val b;
    if (unary(e, &b)) {
      free(r->v);
      return -1;
    }
    if (binop(e, r, &b, '^')) {
      free(r->v);
      return -1;
    }
  }
  return 0;
}

static int level(vx *e, val *r, int lv) {
  static const char *const ops[] = {"<>", "+-", "*/"};
  if (lv == 3) return unary(e, r);
  if (level(e, r, lv + 1)) return -1;
  for (;;) {
    ws(e);
    char c = e->s[e->pos];
    if (!c || !strchr(ops[lv], c)) return 0;
    e->pos++;
    val b;
    if (level(e, &b, lv + 1) || binop(e, r, &b, c)) {
      free(r->v);
      return -1;
    }
  }
}

static int expr(vx *e, val *r) { return level(e, r, 0); }

int an_vec_eval(const an_plot *p, const char *text, an_scalar_fn look, void *ctx,
                const nl_loc *loc, diag *d, double **out, long *n) {
  vx e = {text, 0, p, look, ctx, loc, d, 0};
  val r = {0};
  if (expr(&e, &r)) return -1;
  ws(&e);
  if (text[e.pos]) {
    free(r.v);
    return verr(&e, "syntax error");
  }
  *out = r.v;
  *n = r.n;
  return 0;
}
