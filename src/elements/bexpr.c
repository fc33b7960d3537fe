/* bexpr.c — compiler and evaluator of B-source expressions (see bexpr.h).
 *
 * Recursive descent into a node array (children by index), loosest first:
 *   tern  := or ['?' tern ':' tern]
 *   or    := and {'||' and}          and := cmp {'&&' cmp}
 *   cmp   := sum [('<'|'<='|'>'|'>='|'=='|'!=') sum]
 *   sum   := prod {('+'|'-') prod}   prod := unary {('*'|'/') unary}
 *   unary := ('-'|'+'|'!') unary | power
 *   power := primary [('^'|'**') unary]
 *   primary := number | '(' tern ')' | v(n[,m]) | i(name) | time | pi | f(args)
 * The same precedence as the .param evaluator (nl_expr.c) plus the logic
 * operators, so a {} expression and a B expression mean the same thing.
 * Evaluation is forward mode: each node's value and its gradient over the
 * unknowns the expression reads (a slice of one scratch array). */
#include "bexpr.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
  N_NUM, N_TIME, N_REF, N_NEG, N_ADD, N_SUB, N_MUL, N_DIV, N_POW,
  N_CMP,           /* switching: fn = '<' 'l' '>' 'g' */
  N_EQ, N_NE, N_AND, N_OR, N_NOT, N_TERN,
  N_FN,            /* smooth function, fn = index into FNS */
  N_SW             /* switching function, fn = index into SWS */
};
/* How the value depends on time and the unknowns between events. */
enum { K_CONST, K_TIME, K_AFF, K_NL };

typedef struct bxn {
  int op, fn, a, b, c;
  int arg0, nargs; /* N_FN, N_SW: children in x->args */
  double num;
  int kind;
  int st;          /* switching nodes: the branch choice */
  double val;
} bxn;

typedef struct bxref {
  char kind;      /* 'v' node, 'i' branch current */
  int unk;        /* index into y */
  char *name;     /* 'i': the element, until bx_resolve */
} bxref;

struct bx {
  bxn *nd;
  int nn, capn;
  int *args;
  int na, capa;
  bxref *ref;
  int nref, capr;
  int root;
  int nroots;
  double *grad; /* nn * nref scratch */
  int want_grad;
  /* parser */
  const char *s;
  size_t pos;
  ckt *k;
  char *err;
  size_t nerr;
  int errpos;
  int depth;
};

static const char *const FNS[] = {"sqrt", "exp",  "log",  "ln",    "log10", "sin",  "cos",
                                  "tan",  "atan", "atan2", "pow",  "pwr",   "asin", "acos",
                                  "sinh", "cosh", "tanh", "floor", "ceil",  "int",  NULL};
static const int FN_NARGS[] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1};
enum { SW_ABS, SW_SGN, SW_U, SW_URAMP, SW_MIN, SW_MAX, SW_LIMIT, SW_PWL };
static const char *const SWS[] = {"abs", "sgn", "u", "uramp", "min", "max", "limit", "pwl", NULL};

static int fail(bx *x, const char *fmt, const char *arg) {
  if (x->err && !x->err[0]) {
    char near[24];
    snprintf(near, sizeof near, "%.20s", x->s + x->pos);
    char msg[200];
    snprintf(msg, sizeof msg, fmt, arg ? arg : "");
    snprintf(x->err, x->nerr, "%s%s%s%s", msg, near[0] ? " near '" : " at the end", near,
             near[0] ? "'" : "");
    x->errpos = (int)x->pos;
  }
  return -1;
}

static int grow(void **p, int *cap, int need, size_t elt) {
  if (need <= *cap) return 0;
  int c = *cap ? *cap : 16;
  while (c < need) c *= 2;
  void *q = realloc(*p, (size_t)c * elt);
  if (!q) return -1;
  *p = q;
  *cap = c;
  return 0;
}

static int node(bx *x, int op, int fn, int a, int b, int c) {
  if (grow((void **)&x->nd, &x->capn, x->nn + 1, sizeof *x->nd)) return fail(x, "out of memory", NULL);
  bxn *n = &x->nd[x->nn];
  memset(n, 0, sizeof *n);
  n->op = op, n->fn = fn, n->a = a, n->b = b, n->c = c;
  return x->nn++;
}

static void ws(bx *x) {
  while (isspace((unsigned char)x->s[x->pos])) x->pos++;
}

static int tern(bx *x);

/* A reference v(...) / i(...): the names up to ',' / ')'. */
static int ref_index(bx *x, char kind, const char *name) {
  for (int r = 0; r < x->nref; r++)
    if (x->ref[r].kind == kind && x->ref[r].name && !strcmp(x->ref[r].name, name)) return r;
  if (grow((void **)&x->ref, &x->capr, x->nref + 1, sizeof *x->ref)) return fail(x, "out of memory", NULL);
  bxref *r = &x->ref[x->nref];
  r->kind = kind;
  r->unk = 0;
  r->name = el_strdup(name);
  if (!r->name) return fail(x, "out of memory", NULL);
  if (kind == 'v') {
    r->unk = ckt_node(x->k, name);
    if (r->unk < 0) return fail(x, "out of memory", NULL);
  }
  return x->nref++;
}

static int ref_term(bx *x, char kind) {
  x->pos++; /* '(' */
  int terms[2], nt = 0;
  for (;;) {
    ws(x);
    size_t b = x->pos;
    while (x->s[x->pos] && x->s[x->pos] != ',' && x->s[x->pos] != ')') x->pos++;
    size_t e = x->pos;
    while (e > b && isspace((unsigned char)x->s[e - 1])) e--;
    if (e == b) return fail(x, kind == 'v' ? "v() needs a node name" : "i() needs a V source name", NULL);
    if (nt == 2 || (kind == 'i' && nt == 1))
      return fail(x, kind == 'v' ? "v() takes one or two nodes" : "i() takes one element name", NULL);
    char name[256];
    if (e - b >= sizeof name) return fail(x, "name too long", NULL);
    memcpy(name, x->s + b, e - b);
    name[e - b] = 0;
    int gnd = kind == 'v' && (!strcmp(name, "0") || !strcmp(name, "gnd"));
    int r = gnd ? -2 : ref_index(x, kind, name);
    if (r == -1) return -1;
    terms[nt++] = r == -2 ? node(x, N_NUM, 0, 0, 0, 0) : node(x, N_REF, 0, r, 0, 0);
    if (terms[nt - 1] < 0) return -1;
    if (!x->s[x->pos]) return fail(x, "expected ')'", NULL);
    if (x->s[x->pos++] == ')') break;
  }
  return nt == 1 ? terms[0] : node(x, N_SUB, 0, terms[0], terms[1], 0);
}

static int lookup(const char *const *list, const char *name) {
  for (int i = 0; list[i]; i++)
    if (!strcmp(list[i], name)) return i;
  return -1;
}

static int call(bx *x, const char *name, size_t at) {
  int f = lookup(FNS, name), w = lookup(SWS, name), tf = !strcmp(name, "ternary_fcn");
  if (f < 0 && w < 0 && !tf) {
    x->pos = at;
    return fail(x, "unknown function '%s'", name);
  }
  int a[64], n = 0;
  x->pos++; /* '(' */
  ws(x);
  if (x->s[x->pos] != ')')
    for (;;) {
      if (n == 64) return fail(x, "too many arguments", NULL);
      if ((a[n++] = tern(x)) < 0) return -1;
      ws(x);
      if (x->s[x->pos] == ',') {
        x->pos++;
        continue;
      }
      break;
    }
  if (x->s[x->pos] != ')') return fail(x, "expected ')' to close '%s('", name);
  x->pos++;
  int want = f >= 0 ? FN_NARGS[f] : tf ? 3 : w == SW_LIMIT ? 3 : w <= SW_URAMP ? 1 : -1;
  if ((want >= 0 && n != want) || ((w == SW_MIN || w == SW_MAX) && n < 2) ||
      (w == SW_PWL && (n < 3 || n % 2 == 0))) {
    x->pos = at;
    return fail(x, w == SW_PWL ? "pwl() takes x and pairs x1,y1, x2,y2, ..." : "wrong number of arguments to '%s'",
                name);
  }
  if (tf) return node(x, N_TERN, 0, a[0], a[1], a[2]);
  if (grow((void **)&x->args, &x->capa, x->na + n, sizeof *x->args)) return fail(x, "out of memory", NULL);
  int id = node(x, f >= 0 ? N_FN : N_SW, f >= 0 ? f : w, n > 0 ? a[0] : 0, 0, 0);
  if (id < 0) return -1;
  x->nd[id].arg0 = x->na;
  x->nd[id].nargs = n;
  memcpy(x->args + x->na, a, (size_t)n * sizeof *a);
  x->na += n;
  return id;
}

static int primary(bx *x) {
  ws(x);
  const char *p = x->s + x->pos;
  size_t at = x->pos;
  if (*p == '(') {
    x->pos++;
    int r = tern(x);
    if (r < 0) return -1;
    ws(x);
    if (x->s[x->pos] != ')') return fail(x, "expected ')'", NULL);
    x->pos++;
    return r;
  }
  if (isdigit((unsigned char)*p) || (*p == '.' && isdigit((unsigned char)p[1]))) {
    size_t j = 0;
    while (isdigit((unsigned char)p[j]) || p[j] == '.') j++;
    if ((p[j] == 'e' || p[j] == 'E') &&
        (isdigit((unsigned char)p[j + 1]) ||
         ((p[j + 1] == '+' || p[j + 1] == '-') && isdigit((unsigned char)p[j + 2])))) {
      j += 2;
      while (isdigit((unsigned char)p[j])) j++;
    }
    while (isalpha((unsigned char)p[j])) j++;
    char buf[64];
    double v;
    if (j >= sizeof buf) return fail(x, "malformed number", NULL);
    memcpy(buf, p, j);
    buf[j] = 0;
    if (nl_parse_number(buf, &v)) return fail(x, "malformed number", NULL);
    x->pos += j;
    int id = node(x, N_NUM, 0, 0, 0, 0);
    if (id >= 0) x->nd[id].num = v;
    return id;
  }
  if (isalpha((unsigned char)*p) || *p == '_') {
    size_t j = 0;
    char name[64];
    while (isalnum((unsigned char)p[j]) || p[j] == '_') j++;
    if (j >= sizeof name) return fail(x, "name too long", NULL);
    memcpy(name, p, j);
    name[j] = 0;
    x->pos += j;
    ws(x);
    if (x->s[x->pos] == '(') {
      if (!strcmp(name, "v") || !strcmp(name, "i")) return ref_term(x, name[0]);
      return call(x, name, at);
    }
    if (!strcmp(name, "time")) return node(x, N_TIME, 0, 0, 0, 0);
    int id = -1;
    if (!strcmp(name, "pi")) {
      id = node(x, N_NUM, 0, 0, 0, 0);
      if (id >= 0) x->nd[id].num = M_PI;
      return id;
    }
    x->pos = at;
    return fail(x, "unknown name '%s' (not a .param, time, pi, v() or i())", name);
  }
  if (!*p) return fail(x, "unexpected end of expression", NULL);
  return fail(x, "unexpected character", NULL);
}

static int unary(bx *x);

static int power(bx *x) {
  int a = primary(x);
  if (a < 0) return -1;
  ws(x);
  const char *p = x->s + x->pos;
  if (*p == '^' || (p[0] == '*' && p[1] == '*')) {
    x->pos += *p == '^' ? 1 : 2;
    int b = unary(x);
    return b < 0 ? -1 : node(x, N_POW, 0, a, b, 0);
  }
  return a;
}

static int unary(bx *x) {
  ws(x);
  char c = x->s[x->pos];
  if (c == '-' || c == '+' || (c == '!' && x->s[x->pos + 1] != '=')) {
    x->pos++;
    if (++x->depth > 200) return fail(x, "expression nested too deeply", NULL);
    int a = unary(x);
    x->depth--;
    if (a < 0) return -1;
    return c == '+' ? a : node(x, c == '-' ? N_NEG : N_NOT, 0, a, 0, 0);
  }
  return power(x);
}

static int prod(bx *x) {
  int a = unary(x);
  while (a >= 0) {
    ws(x);
    const char *p = x->s + x->pos;
    if (!((p[0] == '*' && p[1] != '*') || p[0] == '/')) break;
    x->pos++;
    int b = unary(x);
    a = b < 0 ? -1 : node(x, *p == '*' ? N_MUL : N_DIV, 0, a, b, 0);
  }
  return a;
}

static int sum(bx *x) {
  int a = prod(x);
  while (a >= 0) {
    ws(x);
    char c = x->s[x->pos];
    if (c != '+' && c != '-') break;
    x->pos++;
    int b = prod(x);
    a = b < 0 ? -1 : node(x, c == '+' ? N_ADD : N_SUB, 0, a, b, 0);
  }
  return a;
}

static int cmp(bx *x) {
  int a = sum(x);
  if (a < 0) return -1;
  ws(x);
  const char *p = x->s + x->pos;
  int op = 0, len = 1;
  if (p[0] == '<') op = p[1] == '=' ? (len = 2, 'l') : '<';
  else if (p[0] == '>') op = p[1] == '=' ? (len = 2, 'g') : '>';
  else if (p[0] == '=' && p[1] == '=') op = '=', len = 2;
  else if (p[0] == '!' && p[1] == '=') op = '!', len = 2;
  if (!op) return a;
  x->pos += (size_t)len;
  int b = sum(x);
  if (b < 0) return -1;
  if (op == '=' || op == '!') return node(x, op == '=' ? N_EQ : N_NE, 0, a, b, 0);
  return node(x, N_CMP, op, a, b, 0);
}

static int and_(bx *x) {
  int a = cmp(x);
  while (a >= 0) {
    ws(x);
    if (!(x->s[x->pos] == '&' && x->s[x->pos + 1] == '&')) break;
    x->pos += 2;
    int b = cmp(x);
    a = b < 0 ? -1 : node(x, N_AND, 0, a, b, 0);
  }
  return a;
}

static int or_(bx *x) {
  int a = and_(x);
  while (a >= 0) {
    ws(x);
    if (!(x->s[x->pos] == '|' && x->s[x->pos + 1] == '|')) break;
    x->pos += 2;
    int b = and_(x);
    a = b < 0 ? -1 : node(x, N_OR, 0, a, b, 0);
  }
  return a;
}

static int tern(bx *x) {
  if (++x->depth > 200) return fail(x, "expression nested too deeply", NULL);
  int c = or_(x);
  if (c < 0) return -1;
  ws(x);
  if (x->s[x->pos] == '?') {
    x->pos++;
    int a = tern(x);
    if (a < 0) return -1;
    ws(x);
    if (x->s[x->pos] != ':') return fail(x, "expected ':' of '?:'", NULL);
    x->pos++;
    int b = tern(x);
    if (b < 0) return -1;
    c = node(x, N_TERN, 0, c, a, b);
  }
  x->depth--;
  return c;
}

/* ---- analysis: kinds and root counts */

static int kmax(int a, int b) { return a > b ? a : b; }

static int roots_of(const bxn *n) {
  if (n->op == N_CMP) return 1;
  if (n->op != N_SW) return 0;
  switch (n->fn) {
  case SW_MIN: case SW_MAX: return n->nargs - 1;
  case SW_LIMIT: case SW_PWL: return 2;
  default: return 1;
  }
}

/* Children are created before their parents: one pass in index order. */
static void analyse(bx *x) {
  x->nroots = 0;
  for (int i = 0; i < x->nn; i++) {
    bxn *n = &x->nd[i];
    int ka = x->nd[n->a].kind, kb = x->nd[n->b].kind;
    switch (n->op) {
    case N_NUM: n->kind = K_CONST; break;
    case N_TIME: n->kind = K_TIME; break;
    case N_REF: n->kind = K_AFF; break;
    case N_NEG: n->kind = ka; break;
    case N_ADD: case N_SUB: n->kind = kmax(ka, kb); break;
    case N_MUL:
      n->kind = ka == K_CONST ? kb : kb == K_CONST ? ka : kmax(ka, kb) <= K_TIME ? K_TIME : K_NL;
      break;
    case N_DIV: case N_POW:
      n->kind = (n->op == N_DIV && kb == K_CONST) ? ka : kmax(ka, kb) <= K_TIME ? kmax(ka, kb) : K_NL;
      break;
    case N_TERN: n->kind = kmax(x->nd[n->b].kind, x->nd[n->c].kind); break;
    case N_FN: {
      int k = K_CONST;
      for (int j = 0; j < n->nargs; j++) k = kmax(k, x->nd[x->args[n->arg0 + j]].kind);
      n->kind = k <= K_TIME ? k : (n->fn >= 17 ? K_CONST : K_NL); /* floor ceil int: steps */
      break;
    }
    case N_SW: {
      int k = K_CONST;
      int to = n->fn == SW_PWL ? 1 : n->nargs; /* pwl: only x moves */
      for (int j = 0; j < to; j++) k = kmax(k, x->nd[x->args[n->arg0 + j]].kind);
      n->kind = (n->fn == SW_SGN || n->fn == SW_U) ? K_CONST : k;
      break;
    }
    default: n->kind = K_CONST; break; /* comparisons, logic: constant between events */
    }
    x->nroots += roots_of(n);
  }
}

/* ---- evaluation */

#define GR(x, i) ((x)->grad + (size_t)(i) * (size_t)(x)->nref)

static int truth(double v) { return v != 0; }

static double arg_val(const bx *x, const bxn *n, int j) { return x->nd[x->args[n->arg0 + j]].val; }

static void eval_node(bx *x, int i, double t, const double *y);

static void lin(bx *x, int i, double ca, int a, double cb, int b) { /* grad_i = ca g_a + cb g_b */
  if (!x->want_grad) return;
  double *g = GR(x, i);
  for (int r = 0; r < x->nref; r++)
    g[r] = (ca != 0 ? ca * GR(x, a)[r] : 0) + (cb != 0 ? cb * GR(x, b)[r] : 0);
}

/* Functions whose slope is unbounded at 0 (sqrt, log, x^y with y < 1) take
 * their slope at D_FLOOR there.  Only Newton's iteration matrix sees it (the
 * value is exact): after an event IDA predicts an algebraic input as
 * constant, and an exact 1/sqrt(1e-9) slope times the input's change over
 * the first step made corrections of kilovolts, which IDA took for
 * divergence down to h = 1e-10 (sqrt(abs(v(a))) of a sine at its zero). */
#define D_FLOOR 1e-6

static double smooth(int fn, const double *a, double *d0, double *d1) {
  double v = a[0];
  *d1 = 0;
  switch (fn) {
  case 0: { /* the slope is capped near 0 (see D_FLOOR) */
    double s = v > 0 ? sqrt(v) : 0;
    *d0 = v > 0 ? 0.5 / sqrt(fmax(v, D_FLOOR)) : 0;
    return s;
  }
  case 1: { double e = exp(v); *d0 = e; return e; }
  case 2: case 3: case 4: { /* log(|x|), as ngspice */
    double m = fmax(fabs(v), 1e-300), ms = fmax(fabs(v), D_FLOOR), k = fn == 4 ? log(10.0) : 1;
    *d0 = 1 / ((v < 0 ? -ms : ms) * k);
    return fn == 4 ? log10(m) : log(m);
  }
  case 5: *d0 = cos(v); return sin(v);
  case 6: *d0 = -sin(v); return cos(v);
  case 7: { double c = cos(v); *d0 = 1 / (c * c); return tan(v); }
  case 8: *d0 = 1 / (1 + v * v); return atan(v);
  case 9: { double q = v * v + a[1] * a[1]; q = q > 0 ? q : 1e-300; *d0 = a[1] / q; *d1 = -v / q; return atan2(v, a[1]); }
  case 10: case 11: { /* as ngspice (measured): pow(x, y), x^y, x**y are |x|^y where x < 0
                        and y is not an integer; pwr(x, y) = sgn(x) |x|^y */
    double y = a[1], b = fabs(v), p = pow(b, y);
    int neg = v < 0, odd = y == floor(y) && fmod(y, 2) != 0;
    double sv = 1, sd = 1; /* signs of the value and of d/dx, from |x|^y's */
    if (neg && fn == 11) sv = -1;                  /* pwr: odd in x, slope y|x|^(y-1) */
    else if (neg && y == floor(y)) sv = odd ? -1 : 1, sd = odd ? 1 : -1; /* x^n */
    else if (neg) sd = -1;                          /* |x|^y */
    double db = b > 0 || y > 1 ? y * pow(y < 1 ? fmax(b, D_FLOOR) : b, y - 1) : (y == 1 ? 1 : 0);
    *d0 = isfinite(db) ? sd * db : 0;
    *d1 = b > 0 ? sv * p * log(b) : 0;
    return sv * p;
  }
  case 12: case 13: {
    double c = fmin(fmax(v, -1), 1), s = sqrt(fmax(1 - c * c, 1e-300));
    *d0 = fn == 12 ? 1 / s : -1 / s;
    return fn == 12 ? asin(c) : acos(c);
  }
  case 14: *d0 = cosh(v); return sinh(v);
  case 15: *d0 = sinh(v); return cosh(v);
  case 16: { double th = tanh(v); *d0 = 1 - th * th; return th; }
  case 17: *d0 = 0; return floor(v);
  case 18: *d0 = 0; return ceil(v);
  default: *d0 = 0; return trunc(v);
  }
}

/* pwl(x, x1,y1, ...) as ngspice: linear between the points, the first and
 * last segments extended linearly beyond them; segment s spans points s,
 * s+1 (one point: the constant y1). */
static double pwl_at(const bx *x, const bxn *n, int seg, double xv, double *slope) {
  int np = (n->nargs - 1) / 2;
  *slope = 0;
  if (np < 2) return arg_val(x, n, 2);
  double x0 = arg_val(x, n, 1 + 2 * seg), y0 = arg_val(x, n, 2 + 2 * seg);
  double x1 = arg_val(x, n, 3 + 2 * seg), y1 = arg_val(x, n, 4 + 2 * seg);
  *slope = (y1 - y0) / (x1 - x0);
  return y0 + *slope * (xv - x0);
}

static void eval_node(bx *x, int i, double t, const double *y) {
  bxn *n = &x->nd[i];
  /* every child first: the switching nodes of an unselected branch still
   * need their arguments for their root functions */
  if (n->op == N_FN || n->op == N_SW) {
    for (int j = 0; j < n->nargs; j++) eval_node(x, x->args[n->arg0 + j], t, y);
  } else if (n->op >= N_NEG && n->op != N_REF) {
    eval_node(x, n->a, t, y);
    if (n->op != N_NEG && n->op != N_NOT) eval_node(x, n->b, t, y);
    if (n->op == N_TERN) eval_node(x, n->c, t, y);
  }
  double a = x->nd[n->a].val, b = x->nd[n->b].val, v = 0;
  double *g = x->want_grad ? GR(x, i) : NULL;
  switch (n->op) {
  case N_NUM: v = n->num; lin(x, i, 0, 0, 0, 0); break;
  case N_TIME: v = t; lin(x, i, 0, 0, 0, 0); break;
  case N_REF:
    v = y[x->ref[n->a].unk];
    if (g) {
      memset(g, 0, (size_t)x->nref * sizeof *g);
      g[n->a] = 1;
    }
    break;
  case N_NEG: v = -a; lin(x, i, -1, n->a, 0, 0); break;
  case N_ADD: v = a + b; lin(x, i, 1, n->a, 1, n->b); break;
  case N_SUB: v = a - b; lin(x, i, 1, n->a, -1, n->b); break;
  case N_MUL: v = a * b; lin(x, i, b, n->a, a, n->b); break;
  case N_DIV: {
    double d = b != 0 ? b : 1e-300;
    v = a / d;
    lin(x, i, 1 / d, n->a, -a / (d * d), n->b);
    break;
  }
  case N_POW: {
    double ab[2] = {a, b}, d0, d1;
    v = smooth(10, ab, &d0, &d1);
    lin(x, i, d0, n->a, d1, n->b);
    break;
  }
  case N_CMP: case N_SW:
    break; /* below */
  case N_EQ: v = a == b; lin(x, i, 0, 0, 0, 0); break;
  case N_NE: v = a != b; lin(x, i, 0, 0, 0, 0); break;
  case N_AND: v = truth(a) && truth(b); lin(x, i, 0, 0, 0, 0); break;
  case N_OR: v = truth(a) || truth(b); lin(x, i, 0, 0, 0, 0); break;
  case N_NOT: v = !truth(a); lin(x, i, 0, 0, 0, 0); break;
  case N_TERN: {
    int k = truth(a) ? n->b : n->c;
    v = x->nd[k].val;
    lin(x, i, 1, k, 0, 0);
    break;
  }
  case N_FN: {
    double av[2] = {a, n->nargs > 1 ? arg_val(x, n, 1) : 0}, d0, d1;
    v = smooth(n->fn, av, &d0, &d1);
    lin(x, i, d0, x->args[n->arg0], d1, n->nargs > 1 ? x->args[n->arg0 + 1] : 0);
    break;
  }
  }
  if (n->op == N_CMP) {
    v = n->st;
    lin(x, i, 0, 0, 0, 0);
  } else if (n->op == N_SW) {
    int a0 = x->args[n->arg0];
    switch (n->fn) {
    case SW_ABS: v = n->st ? a : -a; lin(x, i, n->st ? 1 : -1, a0, 0, 0); break;
    case SW_SGN: v = n->st ? 1 : -1; lin(x, i, 0, 0, 0, 0); break;
    case SW_U: v = n->st; lin(x, i, 0, 0, 0, 0); break;
    case SW_URAMP: v = n->st ? a : 0; lin(x, i, n->st, a0, 0, 0); break;
    case SW_MIN: case SW_MAX: {
      int k = x->args[n->arg0 + n->st];
      v = x->nd[k].val;
      lin(x, i, 1, k, 0, 0);
      break;
    }
    case SW_LIMIT: {
      int k = x->args[n->arg0 + (n->st == 0 ? 1 : n->st == 1 ? 0 : 2)];
      v = x->nd[k].val;
      lin(x, i, 1, k, 0, 0);
      break;
    }
    default: { /* pwl: the points are constants (bx_compile checks) */
      double s;
      v = pwl_at(x, n, n->st, a, &s);
      lin(x, i, s, a0, 0, 0);
      break;
    }
    }
  }
  n->val = v;
}

double bx_eval(bx *x, double t, const double *y, double *grad) {
  x->want_grad = grad != NULL;
  eval_node(x, x->root, t, y);
  if (grad) memcpy(grad, GR(x, x->root), (size_t)x->nref * sizeof *grad);
  return x->nd[x->root].val;
}

/* ---- switching: roots and settle */

static double eps_of(double a, double b) { return 1e-9 * (1 + fabs(a) + fabs(b)); }

/* The signed distance d > 0 that makes choice "1" right, for the two-way
 * nodes (comparisons, abs, sgn, u, uramp). */
static double two_way(const bx *x, const bxn *n, double *eps) {
  double a = x->nd[n->a].val, b = n->op == N_CMP ? x->nd[n->b].val : 0;
  *eps = eps_of(a, b);
  if (n->op == N_CMP) return (n->fn == '>' || n->fn == 'g') ? a - b : b - a;
  return a;
}

static int pwl_seg(const bx *x, const bxn *n, double xv) {
  int np = (n->nargs - 1) / 2, s = 0;
  while (s < np - 2 && xv >= arg_val(x, n, 3 + 2 * s)) s++;
  return s;
}

/* Root functions of node n into g, positive while its choice holds. */
static int node_roots(const bx *x, const bxn *n, double *g) {
  if (n->op == N_CMP || (n->op == N_SW && n->fn <= SW_URAMP)) {
    double eps, d = two_way(x, n, &eps);
    g[0] = n->st ? d + eps : eps - d;
    return 1;
  }
  if (n->op != N_SW) return 0;
  if (n->fn == SW_MIN || n->fn == SW_MAX) {
    double vs = arg_val(x, n, n->st);
    int m = 0;
    for (int j = 0; j < n->nargs; j++) {
      if (j == n->st) continue;
      double vj = arg_val(x, n, j), eps = eps_of(vs, vj);
      g[m++] = (n->fn == SW_MAX ? vs - vj : vj - vs) + eps;
    }
    return m;
  }
  double xv = arg_val(x, n, 0);
  if (n->fn == SW_LIMIT) {
    double lo = arg_val(x, n, 1), hi = arg_val(x, n, 2), e = eps_of(xv, fmax(fabs(lo), fabs(hi)));
    g[0] = n->st == 0 ? lo - xv + e : n->st == 1 ? xv - lo + e : xv - hi + e;
    g[1] = n->st == 1 ? hi - xv + e : 1.0;
    return 2;
  }
  int np = (n->nargs - 1) / 2, s = n->st; /* the interior points are the corners */
  double e = eps_of(xv, 0);
  g[0] = s > 0 ? xv - arg_val(x, n, 1 + 2 * s) + e : 1.0;
  g[1] = s < np - 2 ? arg_val(x, n, 3 + 2 * s) - xv + e : 1.0;
  return 2;
}

void bx_roots(bx *x, double t, const double *y, double *g) {
  bx_eval(x, t, y, NULL);
  int m = 0;
  for (int i = 0; i < x->nn; i++) m += node_roots(x, &x->nd[i], g + m);
}

int bx_settle(bx *x, double t, const double *y) {
  bx_eval(x, t, y, NULL);
  int changed = 0;
  for (int i = 0; i < x->nn; i++) {
    bxn *n = &x->nd[i];
    double g[64];
    int m = node_roots(x, n, g), bad = 0;
    for (int j = 0; j < m; j++) bad |= g[j] < 0;
    if (!bad) continue;
    int st = n->st;
    if (n->op == N_CMP || n->fn <= SW_URAMP) {
      double eps;
      st = two_way(x, n, &eps) > 0;
    } else if (n->fn == SW_MIN || n->fn == SW_MAX) {
      st = 0;
      for (int j = 1; j < n->nargs; j++) {
        double vj = arg_val(x, n, j), vs = arg_val(x, n, st);
        if (n->fn == SW_MAX ? vj > vs : vj < vs) st = j;
      }
    } else if (n->fn == SW_LIMIT) {
      double xv = arg_val(x, n, 0);
      st = xv < arg_val(x, n, 1) ? 0 : xv > arg_val(x, n, 2) ? 2 : 1;
    } else {
      st = pwl_seg(x, n, arg_val(x, n, 0));
    }
    if (st != n->st) {
      n->st = st;
      changed = 1;
    }
  }
  return changed;
}

/* ---- life */

bx *bx_compile(const char *text, ckt *k, char *err, size_t nerr, int *errpos) {
  bx *x = calloc(1, sizeof *x);
  if (!x) {
    snprintf(err, nerr, "out of memory");
    return NULL;
  }
  x->s = text;
  x->k = k;
  x->err = err;
  x->nerr = nerr;
  if (nerr) err[0] = 0;
  ws(x);
  if (!text[x->pos]) fail(x, "empty expression", NULL);
  else x->root = tern(x);
  if (!err[0] && x->root >= 0) {
    ws(x);
    if (x->s[x->pos]) fail(x, "unexpected text after the expression", NULL);
  }
  if (!err[0]) {
    analyse(x);
    /* pwl(): the points must not move between events (their corners are
     * the root functions' thresholds) */
    for (int i = 0; i < x->nn && !err[0]; i++) {
      bxn *n = &x->nd[i];
      if (n->op == N_SW && (n->fn == SW_PWL || n->fn == SW_LIMIT))
        for (int j = 1; j < n->nargs; j++)
          if (x->nd[x->args[n->arg0 + j]].kind != K_CONST) {
            x->pos = 0;
            snprintf(err, nerr, "the points of pwl() and the bounds of limit() must be constants");
            break;
          }
      if (n->op == N_SW && n->fn == SW_PWL)
        for (int j = 3; j + 1 < n->nargs; j += 2) {
          x->want_grad = 0; /* constants: y is not read */
          eval_node(x, x->args[n->arg0 + j], 0, NULL);
          eval_node(x, x->args[n->arg0 + j - 2], 0, NULL);
          if (!(arg_val(x, n, j) > arg_val(x, n, j - 2))) {
            snprintf(err, nerr, "the x values of pwl() must increase");
            break;
          }
        }
    }
  }
  x->grad = calloc((size_t)x->nn * (size_t)(x->nref ? x->nref : 1), sizeof *x->grad);
  if (!err[0] && !x->grad) snprintf(err, nerr, "out of memory");
  if (err[0]) {
    *errpos = x->errpos;
    bx_free(x);
    return NULL;
  }
  x->s = NULL;
  return x;
}

void bx_free(bx *x) {
  if (!x) return;
  for (int r = 0; r < x->nref; r++) free(x->ref[r].name);
  free(x->ref);
  free(x->nd);
  free(x->args);
  free(x->grad);
  free(x);
}

int bx_resolve(bx *x, ckt *k, const el_inst *owner) {
  for (int r = 0; r < x->nref; r++)
    if (x->ref[r].kind == 'i' && el_resolve_branch(k, owner, x->ref[r].name, &x->ref[r].unk)) return -1;
  return 0;
}

int bx_nrefs(const bx *x) { return x->nref; }
int bx_ref(const bx *x, int r) { return x->ref[r].unk; }
char bx_ref_kind(const bx *x, int r) { return x->ref[r].kind; }
int bx_nonlinear(const bx *x) { return x->nd[x->root].kind == K_NL; }
int bx_nroots(const bx *x) { return x->nroots; }
