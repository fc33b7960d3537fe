/* nl_expr.c — evaluator for {expressions} and .param values.
 *
 * Recursive descent, evaluated while parsing (no tree): a value is needed once,
 * where it is written.  Grammar, loosest first:
 *   ternary := compare ['?' ternary ':' ternary]
 *   compare := sum [('<'|'<='|'>'|'>='|'=='|'!=') sum]
 *   sum     := prod {('+'|'-') prod}
 *   prod    := unary {('*'|'/') unary}
 *   unary   := ('-'|'+') unary | power
 *   power   := primary [('^'|'**') unary]      right associative, -2^2 = -4
 *   primary := number | name | name '(' args ')' | '(' ternary ')'
 * Every error names the column of the offending character.
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "nl_internal.h"

#define EX_MAX_DEPTH 200
#define EX_PI 3.14159265358979323846

typedef struct ex {
  const char *s;
  size_t pos;
  const nl_loc *base;
  int col0, exact, depth;
  nl_lookup_fn look;
  void *ctx;
  const nl_func *funcs; /* .func definitions */
  int nfuncs;
  diag *d;
} ex;

static void skip_ws(ex *e) {
  while (isspace((unsigned char)e->s[e->pos])) e->pos++;
}

static int ex_err(ex *e, size_t at, const char *fmt, const char *arg) {
  nl_loc loc = *e->base;
  if (e->exact) loc.col = e->col0 + (int)at;
  char near[32];
  const char *p = e->s + at;
  if (!*p) {
    strcpy(near, "<end of expression>");
  } else {
    size_t n = 0;
    if (isalnum((unsigned char)*p) || *p == '_' || *p == '.') {
      while ((isalnum((unsigned char)p[n]) || p[n] == '_' || p[n] == '.') && n < sizeof near - 1) n++;
    } else {
      n = 1;
    }
    memcpy(near, p, n);
    near[n] = 0;
  }
  char msg[256];
  snprintf(msg, sizeof msg, fmt, arg ? arg : "");
  return nl_err(e->d, &loc, near, "%s", msg);
}

/* An arithmetic result is checked right away so the error points at its operator. */
static int check(ex *e, size_t at, double v, const char *what) {
  if (isnan(v)) return ex_err(e, at, "domain error in %s", what);
  if (isinf(v)) return ex_err(e, at, "number out of range in %s", what);
  return 0;
}

static int ternary(ex *e, double *v);

typedef struct fn_def {
  const char *name;
  int nargs; /* -2: two or more */
} fn_def;

static const fn_def fns[] = {
    {"sqrt", 1}, {"exp", 1},   {"log", 1},   {"ln", 1},    {"log10", 1}, {"sin", 1},
    {"cos", 1},  {"tan", 1},   {"atan", 1},  {"atan2", 2}, {"abs", 1},   {"min", -2},
    {"max", -2}, {"pow", 2},   {"floor", 1}, {"ceil", 1},  {"asin", 1},  {"acos", 1},
    {"sinh", 1}, {"cosh", 1},  {"tanh", 1},  {"sgn", 1},   {"int", 1},   {"pwr", 2},
};

static int apply(ex *e, size_t at, const char *name, const double *a, int n, double *out) {
  double v = 0;
  if (!strcmp(name, "sqrt")) {
    if (a[0] < 0) return ex_err(e, at, "domain error in '%s'", name);
    v = sqrt(a[0]);
  } else if (!strcmp(name, "exp")) v = exp(a[0]);
  else if (!strcmp(name, "log") || !strcmp(name, "ln") || !strcmp(name, "log10")) {
    if (a[0] <= 0) return ex_err(e, at, "domain error in '%s'", name);
    v = strcmp(name, "log10") == 0 ? log10(a[0]) : log(a[0]);
  } else if (!strcmp(name, "sin")) v = sin(a[0]);
  else if (!strcmp(name, "cos")) v = cos(a[0]);
  else if (!strcmp(name, "tan")) v = tan(a[0]);
  else if (!strcmp(name, "atan")) v = atan(a[0]);
  else if (!strcmp(name, "atan2")) v = atan2(a[0], a[1]);
  else if (!strcmp(name, "abs")) v = fabs(a[0]);
  else if (!strcmp(name, "min") || !strcmp(name, "max")) {
    v = a[0];
    for (int i = 1; i < n; i++) v = name[1] == 'i' ? fmin(v, a[i]) : fmax(v, a[i]);
  } else if (!strcmp(name, "pow") || !strcmp(name, "pwr")) v = pow(a[0], a[1]);
  else if (!strcmp(name, "floor")) v = floor(a[0]);
  else if (!strcmp(name, "ceil")) v = ceil(a[0]);
  else if (!strcmp(name, "asin") || !strcmp(name, "acos")) {
    if (a[0] < -1 || a[0] > 1) return ex_err(e, at, "domain error in '%s'", name);
    v = name[1] == 's' ? asin(a[0]) : acos(a[0]);
  } else if (!strcmp(name, "sinh")) v = sinh(a[0]);
  else if (!strcmp(name, "cosh")) v = cosh(a[0]);
  else if (!strcmp(name, "tanh")) v = tanh(a[0]);
  else if (!strcmp(name, "sgn")) v = a[0] > 0 ? 1 : a[0] < 0 ? -1 : 0;
  else if (!strcmp(name, "int")) v = trunc(a[0]);
  if (check(e, at, v, "function call")) return -1;
  *out = v;
  return 0;
}

/* A .func body sees its arguments first, then what the caller sees. */
typedef struct fn_frame {
  const nl_func *f;
  const double *a;
  nl_lookup_fn look;
  void *ctx;
} fn_frame;

static int frame_lookup(void *vctx, const char *name, double *out) {
  const fn_frame *fr = vctx;
  for (int i = 0; i < fr->f->nargs; i++)
    if (!strcmp(fr->f->args[i], name)) {
      *out = fr->a[i];
      return 0;
    }
  return fr->look ? fr->look(fr->ctx, name, out) : -1;
}

static int ternary(ex *e, double *v);

/* name(args) of a .func: the body evaluated with the arguments bound (the
 * depth carries over, so a function calling itself ends in an error). */
static int call_user(ex *e, size_t at, const nl_func *uf, double *v) {
  double a[16];
  int n = 0;
  e->pos++; /* '(' */
  skip_ws(e);
  if (e->s[e->pos] != ')') {
    for (;;) {
      if (n == 16) return ex_err(e, e->pos, "too many arguments to '%s'", uf->name);
      if (ternary(e, &a[n++])) return -1;
      skip_ws(e);
      if (e->s[e->pos] == ',') {
        e->pos++;
        continue;
      }
      break;
    }
  }
  if (e->s[e->pos] != ')') return ex_err(e, e->pos, "expected ')' to close '%s('", uf->name);
  e->pos++;
  if (n != uf->nargs) {
    char buf[160];
    snprintf(buf, sizeof buf, "function '%s' takes %d argument%s, got %d", uf->name, uf->nargs,
             uf->nargs == 1 ? "" : "s", n);
    return ex_err(e, at, "%s", buf);
  }
  fn_frame fr = {uf, a, e->look, e->ctx};
  ex sub = {uf->body, 0, &uf->loc, 0, 0, e->depth + 8, frame_lookup, &fr, e->funcs, e->nfuncs, e->d};
  if (sub.depth > EX_MAX_DEPTH) return ex_err(e, at, "function '%s' calls itself too deeply", uf->name);
  skip_ws(&sub);
  if (ternary(&sub, v)) return -1;
  skip_ws(&sub);
  if (sub.s[sub.pos]) return ex_err(&sub, sub.pos, "syntax error in .func body", NULL);
  return 0;
}

static int call(ex *e, size_t at, const char *name, double *v) {
  for (int i = 0; i < e->nfuncs; i++)
    if (!strcmp(e->funcs[i].name, name)) return call_user(e, at, &e->funcs[i], v);
  const fn_def *f = NULL;
  for (size_t i = 0; i < sizeof fns / sizeof fns[0]; i++)
    if (!strcmp(fns[i].name, name)) f = &fns[i];
  if (!f) return ex_err(e, at, "unknown function '%s'", name);
  double a[16];
  int n = 0;
  e->pos++; /* '(' */
  skip_ws(e);
  if (e->s[e->pos] != ')') {
    for (;;) {
      if (n == 16) return ex_err(e, e->pos, "too many arguments to '%s'", name);
      if (ternary(e, &a[n++])) return -1;
      skip_ws(e);
      if (e->s[e->pos] == ',') {
        e->pos++;
        continue;
      }
      break;
    }
  }
  if (e->s[e->pos] != ')') return ex_err(e, e->pos, "expected ')' to close '%s('", name);
  e->pos++;
  if ((f->nargs >= 0 && n != f->nargs) || (f->nargs == -2 && n < 2)) {
    char buf[192];
    snprintf(buf, sizeof buf, "function '%s' takes %s%d argument%s, got %d", name,
             f->nargs == -2 ? "at least " : "", f->nargs == -2 ? 2 : f->nargs,
             f->nargs == 1 ? "" : "s", n);
    return ex_err(e, at, "%s", buf);
  }
  return apply(e, at, name, a, n, v);
}

static int primary(ex *e, double *v) {
  skip_ws(e);
  size_t at = e->pos;
  const char *p = e->s + at;
  if (++e->depth > EX_MAX_DEPTH) return ex_err(e, at, "expression nested too deeply", NULL);
  int rc = 0;
  if (*p == '(') {
    e->pos++;
    if (ternary(e, v)) return -1;
    skip_ws(e);
    if (e->s[e->pos] != ')') return ex_err(e, e->pos, "expected ')' to close '(' in expression", NULL);
    e->pos++;
  } else if (isdigit((unsigned char)*p) || (*p == '.' && isdigit((unsigned char)p[1]))) {
    int range;
    size_t n = nl_scan_number(p, v, &range);
    if (isalnum((unsigned char)p[n]) || p[n] == '_' || p[n] == '.')
      return ex_err(e, at, "malformed number", NULL);
    if (range) return ex_err(e, at, "number out of range", NULL);
    e->pos += n;
  } else if (isalpha((unsigned char)*p) || *p == '_') {
    size_t n = 0;
    char name[64];
    while (isalnum((unsigned char)p[n]) || p[n] == '_') n++;
    if (n >= sizeof name) return ex_err(e, at, "name too long", NULL);
    memcpy(name, p, n);
    name[n] = 0;
    e->pos += n;
    skip_ws(e);
    if (e->s[e->pos] == '(') {
      rc = call(e, at, name, v);
    } else if (e->look && e->look(e->ctx, name, v) == 0) {
      rc = 0;
    } else if (!strcmp(name, "pi")) {
      *v = EX_PI;
    } else {
      return ex_err(e, at, "unknown identifier '%s'", name);
    }
  } else if (*p == 0) {
    return ex_err(e, at, "unexpected end of expression", NULL);
  } else {
    return ex_err(e, at, "unexpected character in expression", NULL);
  }
  e->depth--;
  return rc;
}

static int unary(ex *e, double *v);

static int power(ex *e, double *v) {
  if (primary(e, v)) return -1;
  skip_ws(e);
  const char *p = e->s + e->pos;
  size_t at = e->pos;
  if (*p == '^' || (p[0] == '*' && p[1] == '*')) {
    e->pos += *p == '^' ? 1 : 2;
    double r;
    if (unary(e, &r)) return -1;
    *v = pow(*v, r);
    return check(e, at, *v, "'^'");
  }
  return 0;
}

static int unary(ex *e, double *v) {
  skip_ws(e);
  char c = e->s[e->pos];
  if (c == '-' || c == '+') {
    e->pos++;
    if (++e->depth > EX_MAX_DEPTH) return ex_err(e, e->pos, "expression nested too deeply", NULL);
    if (unary(e, v)) return -1;
    e->depth--;
    if (c == '-') *v = -*v;
    return 0;
  }
  return power(e, v);
}

static int prod(ex *e, double *v) {
  if (unary(e, v)) return -1;
  for (;;) {
    skip_ws(e);
    const char *p = e->s + e->pos;
    size_t at = e->pos;
    if (!((*p == '*' && p[1] != '*') || *p == '/')) return 0;
    e->pos++;
    double r;
    if (unary(e, &r)) return -1;
    if (*p == '/') {
      if (r == 0) return ex_err(e, at, "division by zero", NULL);
      *v /= r;
    } else {
      *v *= r;
    }
    if (check(e, at, *v, *p == '/' ? "'/'" : "'*'")) return -1;
  }
}

static int sum(ex *e, double *v) {
  if (prod(e, v)) return -1;
  for (;;) {
    skip_ws(e);
    char c = e->s[e->pos];
    size_t at = e->pos;
    if (c != '+' && c != '-') return 0;
    e->pos++;
    double r;
    if (prod(e, &r)) return -1;
    *v = c == '+' ? *v + r : *v - r;
    if (check(e, at, *v, c == '+' ? "'+'" : "'-'")) return -1;
  }
}

static int compare(ex *e, double *v) {
  if (sum(e, v)) return -1;
  skip_ws(e);
  const char *p = e->s + e->pos;
  int op = 0, len = 1;
  if (p[0] == '<') op = p[1] == '=' ? (len = 2, 'l') : '<';
  else if (p[0] == '>') op = p[1] == '=' ? (len = 2, 'g') : '>';
  else if (p[0] == '=' && p[1] == '=') op = '=', len = 2;
  else if (p[0] == '!' && p[1] == '=') op = '!', len = 2;
  if (!op) return 0;
  e->pos += (size_t)len;
  double r;
  if (sum(e, &r)) return -1;
  switch (op) {
  case '<': *v = *v < r; break;
  case 'l': *v = *v <= r; break;
  case '>': *v = *v > r; break;
  case 'g': *v = *v >= r; break;
  case '=': *v = *v == r; break;
  default: *v = *v != r; break;
  }
  return 0;
}

static int ternary(ex *e, double *v) {
  if (++e->depth > EX_MAX_DEPTH) return ex_err(e, e->pos, "expression nested too deeply", NULL);
  if (compare(e, v)) return -1;
  skip_ws(e);
  if (e->s[e->pos] == '?') {
    double a, b;
    e->pos++;
    if (ternary(e, &a)) return -1;
    skip_ws(e);
    if (e->s[e->pos] != ':') return ex_err(e, e->pos, "expected ':' in expression", NULL);
    e->pos++;
    if (ternary(e, &b)) return -1;
    *v = *v != 0 ? a : b;
  }
  e->depth--;
  return 0;
}

int nl_eval(const char *text, const nl_loc *base, int col0, int exact, nl_lookup_fn look,
            void *ctx, diag *d, double *out) {
  return nl_eval_fn(text, base, col0, exact, look, ctx, NULL, 0, d, out);
}

int nl_eval_fn(const char *text, const nl_loc *base, int col0, int exact, nl_lookup_fn look,
               void *ctx, const nl_func *funcs, int nfuncs, diag *d, double *out) {
  ex e = {text, 0, base, col0, exact, 0, look, ctx, funcs, nfuncs, d};
  skip_ws(&e);
  if (!text[e.pos]) return ex_err(&e, e.pos, "empty expression", NULL);
  if (ternary(&e, out)) return -1;
  skip_ws(&e);
  if (text[e.pos]) return ex_err(&e, e.pos, "syntax error in expression", NULL);
  return 0;
}
