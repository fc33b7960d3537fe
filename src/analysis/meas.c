/* meas.c — .meas tran on a stream of solution points (measure.h).
 *
 * Kinds, as ngspice 39 writes them:
 *   AVG RMS MIN MAX PP INTEG MIN_AT MAX_AT  var [FROM=] [TO=] [TD=]
 *   FIND var AT=t | FIND var WHEN cond | WHEN cond | DERIV var AT=t | DERIV var WHEN cond
 *   TRIG (cond | AT=t) TARG cond
 * with cond = var=value|var2 [RISE=n|FALL=n|CROSS=n|...=LAST] [TD=t] [FROM=] [TO=].
 * Each point is compared with the one before it: a crossing is the linear
 * interpolation between them, window integrals are trapezoids clipped to
 * FROM/TO by interpolation.  The printed lines follow ngspice's layout
 * ("%-20s=  %e" and the same trailing fields), so scripts reading ngspice's
 * output read ipsim's. */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "measure.h"

enum { M_AVG, M_RMS, M_MIN, M_MAX, M_PP, M_INTEG, M_MIN_AT, M_MAX_AT, M_FIND_AT, M_FIND_WHEN,
       M_WHEN, M_DERIV_AT, M_DERIV_WHEN, M_TRIG_TARG, M_PARAM };

enum { C_RISE, C_FALL, C_CROSS };

/* A crossing condition, or an AT= time */
typedef struct cond {
  int var, var2;    /* var2 >= 0: var = var2 */
  double val;
  int dir, n;       /* n = -1: LAST */
  double td, from, to;
  int is_at;
  double at;
  /* state */
  int count, found;
  double t, frac;   /* the crossing time, and its place in the segment */
  double fval;      /* FIND/DERIV at the crossing */
} cond;

struct an_meas {
  char *name;
  nl_loc loc;
  int kind;
  int var;          /* the measured vector */
  double from, to, td;
  double pval;      /* param=: its value */
  cond c1, c2;      /* WHEN/FIND/DERIV: c1; TRIG: c1, TARG: c2 */
  /* state */
  int have;
  double acc, acc2, lo, hi, t_lo, t_hi, w0, w1;
};

/* ---- words */

int an_words(const char *s, char ***out) {
  int n = 0, cap = 0;
  char **w = NULL;
  size_t len = strlen(s);
  char *buf = malloc(len + 1);
  if (!buf) return -1;
  size_t i = 0;
  while (s[i]) {
    if (isspace((unsigned char)s[i]) || s[i] == ',') {
      i++;
      continue;
    }
    size_t k = 0;
    if (s[i] == '=') {
      buf[k++] = s[i++];
    } else if (s[i] == '\'' || s[i] == '"') {
      char q = s[i++];
      while (s[i] && s[i] != q) buf[k++] = s[i++];
      if (s[i]) i++;
    } else {
      int depth = 0;
      while (s[i] && (depth > 0 || (!isspace((unsigned char)s[i]) && s[i] != '=' && s[i] != ','))) {
        if (s[i] == '(') depth++;
        if (s[i] == ')') depth--;
        if (!isspace((unsigned char)s[i])) buf[k++] = s[i];
        i++;
      }
    }
    buf[k] = 0;
    if (n == cap) {
      cap = cap ? 2 * cap : 16;
      char **nw = realloc(w, (size_t)cap * sizeof *nw);
      if (!nw) break;
      w = nw;
    }
    w[n] = malloc(k + 1);
    if (!w[n]) break;
    memcpy(w[n++], buf, k + 1);
  }
  free(buf);
  *out = w;
  return n;
}

void an_words_free(char **w, int n) {
  for (int i = 0; i < n; i++) free(w[i]);
  free(w);
}

/* ---- parsing */

/* The index of a vector in the set (added when new; s->cur_loc is where it is
 * read).  Out of memory sets s->oom and returns 0: an_meas_add then fails. */
static int var_index(an_meas_set *s, const char *name) {
  char buf[512];
  /* a bare node name is its voltage, as in ngspice's plots */
  if (!strchr(name, '(') && strcmp(name, "time")) snprintf(buf, sizeof buf, "v(%.500s)", name);
  else snprintf(buf, sizeof buf, "%.500s", name);
  for (int i = 0; i < s->nvar; i++)
    if (!strcmp(s->var[i], buf)) return i;
  char **v = realloc(s->var, (size_t)(s->nvar + 1) * sizeof *v);
  if (v) s->var = v;
  nl_loc *l = v ? realloc(s->var_loc, (size_t)(s->nvar + 1) * sizeof *l) : NULL;
  if (l) s->var_loc = l;
  char *t = l ? malloc(strlen(buf) + 1) : NULL;
  if (!t) {
    s->oom = 1;
    return 0;
  }
  strcpy(t, buf);
  s->var[s->nvar] = t;
  s->var_loc[s->nvar] = s->cur_loc;
  return s->nvar++;
}

static int number(const char *w, double *v) {
  char *end;
  /* engineering suffixes as in the netlist: 2m, 10u */
  double x = strtod(w, &end);
  if (end == w) return -1;
  static const struct { const char *s; double f; } suf[] = {
      {"meg", 1e6}, {"mil", 25.4e-6}, {"f", 1e-15}, {"p", 1e-12}, {"n", 1e-9}, {"u", 1e-6},
      {"m", 1e-3},  {"k", 1e3},       {"g", 1e9},   {"t", 1e12}};
  for (size_t i = 0; i < sizeof suf / sizeof suf[0]; i++)
    if (!strncmp(end, suf[i].s, strlen(suf[i].s))) {
      x *= suf[i].f;
      end += strlen(suf[i].s);
      break;
    }
  while (isalpha((unsigned char)*end)) end++; /* a unit: 5v, 2ms */
  if (*end) return -1;
  *v = x;
  return 0;
}

typedef struct parser {
  char **w;
  int n, i;
  const nl_loc *loc;
  diag *d;
  const char *name;
} parser;

static int perr(parser *p, const char *msg) {
  return diag_error(p->d, p->loc, "meas %s: %s%s%s%s", p->name ? p->name : "", msg,
                    p->i < p->n ? " near '" : "", p->i < p->n ? p->w[p->i] : "",
                    p->i < p->n ? "'" : "");
}

/* key = value at the parser position? */
static int is_kv(parser *p, const char *key) {
  return p->i + 2 < p->n && !strcmp(p->w[p->i], key) && !strcmp(p->w[p->i + 1], "=");
}

/* FROM= TO= TD= (and, in a condition, RISE= FALL= CROSS=) */
static int options(parser *p, cond *c, double *from, double *to, double *td) {
  while (p->i < p->n) {
    const char *k = p->w[p->i];
    if (!strcmp(k, "trig") || !strcmp(k, "targ")) return 0;
    if (p->i + 2 >= p->n || strcmp(p->w[p->i + 1], "=")) return perr(p, "expected key=value");
    const char *v = p->w[p->i + 2];
    double x = 0;
    if (c && (!strcmp(k, "rise") || !strcmp(k, "fall") || !strcmp(k, "cross"))) {
      c->dir = k[0] == 'r' ? C_RISE : k[0] == 'f' ? C_FALL : C_CROSS;
      if (!strcmp(v, "last")) c->n = -1;
      else if (number(v, &x) || x < 1) return perr(p, "RISE/FALL/CROSS needs a count >= 1 or LAST");
      else c->n = (int)x;
    } else if (!strcmp(k, "from") || !strcmp(k, "to") || !strcmp(k, "td")) {
      if (number(v, &x)) return perr(p, "expected a time");
      *(k[0] == 'f' ? from : k[1] == 'o' ? to : td) = x;
    } else {
      return perr(p, "unknown measurement option");
    }
    p->i += 3;
  }
  return 0;
}

/* var=value|var2 [options], or AT=t (at_ok) */
static int condition(an_meas_set *s, parser *p, cond *c, int at_ok) {
  memset(c, 0, sizeof *c);
  c->var2 = -1;
  c->n = 1;
  c->dir = C_CROSS;
  c->from = -INFINITY;
  c->to = INFINITY;
  if (at_ok && is_kv(p, "at")) {
    if (number(p->w[p->i + 2], &c->at)) return perr(p, "expected a time after AT=");
    c->is_at = 1;
    p->i += 3;
    return options(p, NULL, &c->from, &c->to, &c->td);
  }
  if (p->i + 2 >= p->n || strcmp(p->w[p->i + 1], "=")) return perr(p, "expected var=value");
  const char *rhs = p->w[p->i + 2];
  if (!strcmp(p->w[p->i], "val")) return perr(p, "VAL= comes after the vector (TRIG v(x) VAL=0.5)");
  c->var = var_index(s, p->w[p->i]);
  if (number(rhs, &c->val)) c->var2 = var_index(s, rhs);
  p->i += 3;
  return options(p, c, &c->from, &c->to, &c->td);
}

/* TRIG v(x) VAL=0.5 RISE=1 ...: the same condition written with VAL= */
static int trig_cond(an_meas_set *s, parser *p, cond *c) {
  if (is_kv(p, "at")) return condition(s, p, c, 1);
  if (p->i >= p->n) return perr(p, "expected a vector");
  const char *var = p->w[p->i++];
  if (!is_kv(p, "val")) return perr(p, "expected VAL=");
  memset(c, 0, sizeof *c);
  c->var2 = -1;
  c->n = 1;
  c->dir = C_CROSS;
  c->from = -INFINITY;
  c->to = INFINITY;
  c->var = var_index(s, var);
  const char *rhs = p->w[p->i + 2];
  if (number(rhs, &c->val)) c->var2 = var_index(s, rhs);
  p->i += 3;
  return options(p, c, &c->from, &c->to, &c->td);
}

static const struct { const char *w; int kind; } window_kinds[] = {
    {"avg", M_AVG}, {"rms", M_RMS}, {"min", M_MIN}, {"max", M_MAX}, {"pp", M_PP},
    {"integ", M_INTEG}, {"integral", M_INTEG}, {"min_at", M_MIN_AT}, {"max_at", M_MAX_AT}};

int an_meas_add(an_meas_set *s, const char *text, const nl_loc *loc, diag *d) {
  char **w;
  int n = an_words(text, &w);
  if (n < 0) return diag_error(d, loc, "out of memory");
  parser p = {w, n, 0, loc, d, NULL};
  an_meas *m = calloc(1, sizeof *m);
  int rc = -1;
  s->cur_loc = loc ? *loc : (nl_loc){0};
  s->oom = 0;
  if (!m) goto done;
  if (p.i < n && (!strcmp(w[p.i], "ac") || !strcmp(w[p.i], "dc") || !strcmp(w[p.i], "sp") ||
                  !strcmp(w[p.i], "noise"))) {
    diag_warn(d, loc, "meas %s: only transient measurements are available; skipped", w[p.i]);
    rc = 1;
    goto done;
  }
  if (p.i < n && !strcmp(w[p.i], "tran")) p.i++;
  if (p.i + 1 >= n) {
    rc = perr(&p, "expected 'meas tran name kind ...'");
    goto done;
  }
  m->name = malloc(strlen(w[p.i]) + 1);
  if (!m->name) goto done;
  strcpy(m->name, w[p.i++]);
  p.name = m->name;
  m->loc = loc ? *loc : (nl_loc){0};
  m->from = -INFINITY;
  m->to = INFINITY;
  const char *k = w[p.i++];
  int wk = -1;
  for (size_t i = 0; i < sizeof window_kinds / sizeof window_kinds[0]; i++)
    if (!strcmp(window_kinds[i].w, k)) wk = window_kinds[i].kind;
  if (wk >= 0) {
    m->kind = wk;
    if (p.i >= n) {
      rc = perr(&p, "expected a vector");
      goto done;
    }
    m->var = var_index(s, w[p.i++]);
    if (options(&p, NULL, &m->from, &m->to, &m->td)) goto done;
    if (m->td > m->from) m->from = m->td;
  } else if (!strcmp(k, "find") || !strcmp(k, "deriv") || !strcmp(k, "derivative")) {
    if (p.i >= n) {
      rc = perr(&p, "expected a vector");
      goto done;
    }
    if (!strncmp(w[p.i], "par(", 4)) {
      diag_warn(d, loc, "meas %s: par('...') expressions are not available; skipped", m->name);
      rc = 1;
      goto done;
    }
    m->var = var_index(s, w[p.i++]);
    int deriv = k[0] == 'd';
    if (is_kv(&p, "at")) {
      m->kind = deriv ? M_DERIV_AT : M_FIND_AT;
      if (condition(s, &p, &m->c1, 1)) goto done;
    } else if (p.i < n && !strcmp(w[p.i], "when")) {
      p.i++;
      m->kind = deriv ? M_DERIV_WHEN : M_FIND_WHEN;
      if (condition(s, &p, &m->c1, 0)) goto done;
    } else {
      rc = perr(&p, "expected AT= or WHEN");
      goto done;
    }
  } else if (!strcmp(k, "when")) {
    m->kind = M_WHEN;
    if (condition(s, &p, &m->c1, 0)) goto done;
  } else if (!strcmp(k, "trig")) {
    m->kind = M_TRIG_TARG;
    if (trig_cond(s, &p, &m->c1)) goto done;
    if (p.i >= n || strcmp(w[p.i], "targ")) {
      rc = perr(&p, "expected TARG");
      goto done;
    }
    p.i++;
    if (trig_cond(s, &p, &m->c2)) goto done;
  } else if (!strcmp(k, "param")) {
    /* param='expr': the front end has evaluated an expression of .param values to a
     * number; one that reads other measurements stays text and is skipped */
    if (p.i + 1 < n && !strcmp(w[p.i], "=") && number(w[p.i + 1], &m->pval) == 0) {
      m->kind = M_PARAM;
      p.i += 2;
    } else {
      diag_warn(d, loc, "meas %s: param= of other measurements is not available; skipped", m->name);
      rc = 1;
      goto done;
    }
  } else {
    p.i--;
    rc = perr(&p, "unknown measurement (AVG RMS MIN MAX PP INTEG MIN_AT MAX_AT FIND WHEN DERIV "
                  "TRIG/TARG)");
    goto done;
  }
  if (p.i < n) {
    rc = perr(&p, "unexpected word");
    goto done;
  }
  if (s->oom) goto done;
  an_meas **mv = realloc(s->m, (size_t)(s->n + 1) * sizeof *mv);
  if (!mv) goto done;
  s->m = mv;
  mv[s->n++] = m;
  m = NULL;
  rc = 0;
done:
  if (rc < 0 && d->nerrors == 0) diag_error(d, loc, "out of memory");
  if (m) free(m->name);
  free(m);
  an_words_free(w, n);
  return rc;
}

/* ---- the stream */

static double lerp(double a, double b, double f) { return a + (b - a) * f; }

/* The segment (t0, x0) -> (t1, x1) against a condition; vals are the
 * previous and current rows. */
static void cond_step(cond *c, double t0, double t1, const double *p, const double *q,
                      int fvar) {
  if (c->found && c->n > 0) return;
  if (c->is_at) {
    if (c->at >= t0 && c->at <= t1) {
      c->found = 1;
      c->t = c->at;
      c->frac = t1 > t0 ? (c->at - t0) / (t1 - t0) : 1;
      if (fvar >= 0) c->fval = lerp(p[fvar], q[fvar], c->frac);
    }
    return;
  }
  double a0 = p[c->var] - (c->var2 >= 0 ? p[c->var2] : c->val);
  double a1 = q[c->var] - (c->var2 >= 0 ? q[c->var2] : c->val);
  int rise = a0 < 0 && a1 >= 0, fall = a0 > 0 && a1 <= 0;
  if (!(c->dir == C_RISE ? rise : c->dir == C_FALL ? fall : rise || fall)) return;
  double f = a1 != a0 ? -a0 / (a1 - a0) : 1;
  double tc = lerp(t0, t1, f);
  if (tc < c->td || tc < c->from || tc > c->to) return;
  c->count++;
  if (c->n > 0 && c->count != c->n) return;
  c->found = 1;
  c->t = tc;
  c->frac = f;
  c->fval = fvar >= 0 ? lerp(p[fvar], q[fvar], f) : 0;
}

static void window_step(an_meas *m, double t0, double t1, double x0, double x1) {
  double a = fmax(t0, m->from), b = fmin(t1, m->to);
  if (b < a) return;
  double xa = t1 > t0 ? lerp(x0, x1, (a - t0) / (t1 - t0)) : x1;
  double xb = t1 > t0 ? lerp(x0, x1, (b - t0) / (t1 - t0)) : x1;
  if (!m->have) {
    m->have = 1;
    m->lo = m->hi = xa;
    m->t_lo = m->t_hi = a;
    m->w0 = a;
  }
  m->acc += 0.5 * (b - a) * (xa + xb);
  m->acc2 += 0.5 * (b - a) * (xa * xa + xb * xb);
  if (xb < m->lo) m->lo = xb, m->t_lo = b;
  if (xb > m->hi) m->hi = xb, m->t_hi = b;
  m->w1 = b;
}

void an_meas_point(an_meas_set *s, double t, const double *q) {
  if (s->npoints == 0 || !s->prev) {
    free(s->prev);
    s->prev = malloc((size_t)(s->nvar ? s->nvar : 1) * sizeof *s->prev);
    if (!s->prev) return;
    s->t_first = t;
    /* the first point: a window starting at or before it, and AT= on it */
    for (int i = 0; i < s->n; i++) {
      an_meas *m = s->m[i];
      if (m->kind <= M_MAX_AT) window_step(m, t, t, q[m->var], q[m->var]);
      cond *c = &m->c1;
      if (c->is_at && c->at == t) {
        c->found = 1;
        c->t = t;
        c->frac = 1;
        c->fval = q[m->var];
      }
    }
  } else if (t >= s->t_last) { /* t == t_last: an event's two sides, a zero-length segment */
    const double *p = s->prev;
    double t0 = s->t_last;
    for (int i = 0; i < s->n; i++) {
      an_meas *m = s->m[i];
      switch (m->kind) {
      case M_FIND_AT: case M_FIND_WHEN: case M_WHEN:
        cond_step(&m->c1, t0, t, p, q, m->var);
        break;
      case M_DERIV_AT: case M_DERIV_WHEN:
        if (!m->c1.found || m->c1.n < 0) {
          int was = m->c1.count;
          cond_step(&m->c1, t0, t, p, q, -1);
          if (m->c1.found && (m->c1.count != was || m->c1.is_at))
            m->c1.fval = t > t0 ? (q[m->var] - p[m->var]) / (t - t0) : 0;
        }
        break;
      case M_TRIG_TARG:
        cond_step(&m->c1, t0, t, p, q, -1);
        cond_step(&m->c2, t0, t, p, q, -1);
        break;
      default:
        window_step(m, t0, t, p[m->var], q[m->var]);
      }
    }
  } else {
    return; /* time going back: not a solution stream */
  }
  memcpy(s->prev, q, (size_t)s->nvar * sizeof *q);
  s->t_last = t;
  s->npoints++;
}

static void fail(diag *d, const an_meas *m, FILE *out, const char *why) {
  diag_warn(d, m->loc.file ? &m->loc : NULL, "meas %s failed: %s", m->name, why);
  fprintf(out, "%-20s=  failed\n", m->name);
}

static int result(const an_meas *m, double *v) {
  switch (m->kind) {
  case M_AVG:
    if (!m->have || !(m->w1 > m->w0)) return -1;
    *v = m->acc / (m->w1 - m->w0);
    return 0;
  case M_RMS:
    if (!m->have || !(m->w1 > m->w0)) return -1;
    *v = sqrt(fmax(m->acc2, 0) / (m->w1 - m->w0));
    return 0;
  case M_INTEG: *v = m->acc; return m->have ? 0 : -1;
  case M_MIN: *v = m->lo; return m->have ? 0 : -1;
  case M_MAX: *v = m->hi; return m->have ? 0 : -1;
  case M_MIN_AT: *v = m->t_lo; return m->have ? 0 : -1;
  case M_MAX_AT: *v = m->t_hi; return m->have ? 0 : -1;
  case M_PP: *v = m->hi - m->lo; return m->have ? 0 : -1;
  case M_WHEN: *v = m->c1.t; return m->c1.found ? 0 : -1;
  case M_FIND_AT: case M_FIND_WHEN: case M_DERIV_AT: case M_DERIV_WHEN:
    *v = m->c1.fval;
    return m->c1.found ? 0 : -1;
  case M_TRIG_TARG:
    *v = m->c2.t - m->c1.t;
    return m->c1.found && m->c2.found ? 0 : -1;
  case M_PARAM: *v = m->pval; return 0;
  }
  return -1;
}

int an_meas_print(an_meas_set *s, FILE *out, diag *d) {
  int bad = 0;
  for (int i = 0; i < s->n; i++) {
    const an_meas *m = s->m[i];
    double v;
    if (result(m, &v)) {
      const char *why = m->kind <= M_MAX_AT ? "no solution point inside FROM..TO"
                        : m->c1.is_at && !m->c1.found ? "AT= is outside the run"
                        : m->kind == M_TRIG_TARG && m->c1.found ? "the TARG condition was not met"
                                                              : "the condition was not met";
      fail(d, m, out, why);
      bad = 1;
      continue;
    }
    fprintf(out, "%-20s=  %e", m->name, v);
    switch (m->kind) {
    case M_TRIG_TARG: fprintf(out, " targ=  %e trig=  %e", m->c2.t, m->c1.t); break;
    case M_MIN: fprintf(out, " at=  %e", m->t_lo); break;
    case M_MAX: fprintf(out, " at=  %e", m->t_hi); break;
    case M_MIN_AT: fprintf(out, " with=  %e", m->lo); break;
    case M_MAX_AT: fprintf(out, " with=  %e", m->hi); break;
    case M_AVG: case M_RMS: case M_PP: case M_INTEG:
      fprintf(out, " from=  %e to=  %e", m->w0, m->w1);
      break;
    default: break;
    }
    fputc('\n', out);
  }
  fflush(out);
  return bad;
}

int an_meas_value(const an_meas_set *s, const char *name, double *v) {
  for (int i = s->n - 1; i >= 0; i--)
    if (!strcmp(s->m[i]->name, name)) return result(s->m[i], v);
  return -1;
}

const char *an_meas_name(const an_meas_set *s, int i) { return s->m[i]->name; }

int an_meas_value_at(const an_meas_set *s, int i, double *v) { return result(s->m[i], v); }

static void reset_cond(cond *c) {
  c->count = c->found = 0;
  c->t = c->frac = c->fval = 0;
}

void an_meas_reset(an_meas_set *s) {
  for (int i = 0; i < s->n; i++) {
    an_meas *m = s->m[i];
    m->have = 0;
    m->acc = m->acc2 = m->lo = m->hi = m->t_lo = m->t_hi = m->w0 = m->w1 = 0;
    reset_cond(&m->c1);
    reset_cond(&m->c2);
  }
  s->npoints = 0;
  free(s->prev);
  s->prev = NULL;
}

void an_meas_free(an_meas_set *s) {
  for (int i = 0; i < s->n; i++) {
    free(s->m[i]->name);
    free(s->m[i]);
  }
  free(s->m);
  for (int i = 0; i < s->nvar; i++) free(s->var[i]);
  free(s->var);
  free(s->var_loc);
  free(s->prev);
  memset(s, 0, sizeof *s);
}
