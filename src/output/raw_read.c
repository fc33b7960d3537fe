/* raw_read.c — SPICE3 rawfile reader (see raw_read.h).
 *
 * The whole file is read into memory and parsed in two passes: the first
 * walks the plots' headers (skipping their data) to choose the plot, the
 * second parses the chosen plot with its data.  Reading everything first
 * keeps truncation handling simple: the bytes present are all there is.
 *
 * Header lines are "Key: value".  ngspice pads "No. Points:" with trailing
 * spaces (it patches the count in place, as ipsim does), writes either data
 * layout for ASCII (" 0\t1.0e+00\n\t2.0e+00\n\n" from `write`, or
 * "0\t\t1.0e+00\n\t2.0e+00\n" from -r), and names vectors "v(out)",
 * "i(v1)" and, inside subcircuits, "v(x1.b)", "i(l.x1.l5)"; older versions
 * wrote "out" and "v1#branch".  raw_find() maps all of these to one form.
 */
#include "raw_read.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

typedef struct reader {
  const char *path;
  const char *buf;
  size_t len;
  diag *d;
} reader;

typedef struct plot {
  size_t start; /* offset of the plot's first header line */
  char *title, *plotname;
  int nvars;
  long npoints; /* as the header says */
  int is_complex, is_binary;
  char **names, **types;
  size_t data; /* offset of the first data byte */
} plot;

static int line_of(const reader *r, size_t pos) {
  int line = 1;
  for (size_t i = 0; i < pos && i < r->len; i++) line += r->buf[i] == '\n';
  return line;
}

static int err_at(const reader *r, size_t pos, const char *msg, const char *arg) {
  nl_loc loc = {r->path, line_of(r, pos), 0};
  return diag_error(r->d, &loc, "%s%s%s", msg, arg ? " " : "", arg ? arg : "");
}

static char *dup_range(const char *s, size_t n) {
  char *p = malloc(n + 1);
  if (p) {
    memcpy(p, s, n);
    p[n] = '\0';
  }
  return p;
}

static void plot_free(plot *p) {
  free(p->title);
  free(p->plotname);
  for (int i = 0; p->names && i < p->nvars; i++) free(p->names[i]);
  for (int i = 0; p->types && i < p->nvars; i++) free(p->types[i]);
  free(p->names);
  free(p->types);
  memset(p, 0, sizeof *p);
}

/* One header line [*pos, eol) without the '\r\n'; advances *pos past it. */
static int next_line(const reader *r, size_t *pos, const char **s, size_t *n) {
  if (*pos >= r->len) return 0;
  const char *b = r->buf + *pos;
  const char *e = memchr(b, '\n', r->len - *pos);
  size_t k = e ? (size_t)(e - b) : r->len - *pos;
  *pos += k + (e ? 1 : 0);
  while (k > 0 && (b[k - 1] == '\r' || b[k - 1] == ' ' || b[k - 1] == '\t')) k--;
  *s = b;
  *n = k;
  return 1;
}

static int key_is(const char *s, size_t n, const char *key) {
  size_t k = strlen(key);
  return n >= k && strncasecmp(s, key, k) == 0;
}

/* Value after "Key:", blanks skipped, as a new string. */
static char *value_of(const char *s, size_t n) {
  const char *c = memchr(s, ':', n);
  size_t i = c ? (size_t)(c - s) + 1 : n;
  while (i < n && (s[i] == ' ' || s[i] == '\t')) i++;
  return dup_range(s + i, n - i);
}

/* "\t<index>\t<name>\t<type>[\t<attributes>]". */
static int parse_var(const char *s, size_t n, char **name, char **type) {
  const char *w[3];
  size_t wl[3];
  size_t i = 0;
  for (int k = 0; k < 3; k++) {
    while (i < n && isspace((unsigned char)s[i])) i++;
    if (i >= n) return -1;
    w[k] = s + i;
    while (i < n && !isspace((unsigned char)s[i])) i++;
    wl[k] = (size_t)(s + i - w[k]);
  }
  *name = dup_range(w[1], wl[1]);
  *type = dup_range(w[2], wl[2]);
  return *name && *type ? 0 : -1;
}

/* Parse the header at *pos into p; *pos ends at the first data byte.
 * Returns 1 on success, 0 if what is at *pos is not a plot header (end of
 * file, or the tail of a data section longer than its header said), -1 on a
 * malformed header. */
static int parse_header(const reader *r, size_t *pos, plot *p) {
  const char *s;
  size_t n;
  memset(p, 0, sizeof *p);
  while (*pos < r->len && isspace((unsigned char)r->buf[*pos])) (*pos)++;
  p->start = *pos;
  if (r->len - *pos < 6 || (strncasecmp(r->buf + *pos, "title:", 6) != 0 &&
                            (r->len - *pos < 9 || strncasecmp(r->buf + *pos, "plotname:", 9) != 0)))
    return 0;
  p->nvars = -1;
  p->npoints = -1;
  for (;;) {
    size_t here = *pos;
    if (!next_line(r, pos, &s, &n))
      return err_at(r, here, "header ends before 'Binary:' or 'Values:'", NULL);
    if (n == 7 && strncasecmp(s, "binary:", 7) == 0) {
      p->is_binary = 1;
      break;
    }
    if (n == 7 && strncasecmp(s, "values:", 7) == 0) break;
    if (key_is(s, n, "title:")) {
      if (p->title) {
        *pos = here; /* a second Title: means the previous plot had no data line */
        return err_at(r, here, "header ends before 'Binary:' or 'Values:'", NULL);
      }
      p->title = value_of(s, n);
    } else if (key_is(s, n, "plotname:")) {
      free(p->plotname);
      p->plotname = value_of(s, n);
    } else if (key_is(s, n, "flags:")) {
      char *v = value_of(s, n);
      if (!v) return err_at(r, here, "out of memory", NULL);
      for (char *t = strtok(v, " \t"); t; t = strtok(NULL, " \t"))
        if (strcasecmp(t, "complex") == 0) p->is_complex = 1;
      free(v);
    } else if (key_is(s, n, "no. variables:") || key_is(s, n, "no. points:")) {
      char *v = value_of(s, n), *end;
      if (!v) return err_at(r, here, "out of memory", NULL);
      errno = 0;
      long k = strtol(v, &end, 10);
      int bad = end == v || *end || k < 0 || errno;
      free(v);
      if (bad) return err_at(r, here, "bad number in", "header line");
      if (key_is(s, n, "no. points:"))
        p->npoints = k;
      else if (k < 1 || k > 1000000)
        return err_at(r, here, "bad variable count", NULL);
      else
        p->nvars = (int)k;
    } else if (key_is(s, n, "variables:")) {
      if (p->nvars < 1) return err_at(r, here, "'Variables:' before 'No. Variables:'", NULL);
      p->names = calloc((size_t)p->nvars, sizeof *p->names);
      p->types = calloc((size_t)p->nvars, sizeof *p->types);
      if (!p->names || !p->types) return err_at(r, here, "out of memory", NULL);
      /* Some writers put the first variable on the "Variables:" line itself. */
      const char *rest = (const char *)memchr(s, ':', n) + 1;
      size_t rn = n - (size_t)(rest - s);
      int i = 0;
      for (; rn > 0 && isspace((unsigned char)*rest); rn--) rest++;
      if (rn > 0 && parse_var(rest, rn, &p->names[i], &p->types[i]) == 0) i++;
      for (; i < p->nvars; i++) {
        size_t vl = *pos;
        if (!next_line(r, pos, &s, &n) || parse_var(s, n, &p->names[i], &p->types[i]) < 0)
          return err_at(r, vl, "bad or missing variable line", NULL);
      }
    }
    /* Date:, Command:, Option:, Dimensions: and unknown keys are ignored,
     * as ngspice itself ignores what it does not use. */
  }
  if (p->nvars < 1 || !p->names) return err_at(r, p->start, "plot without 'Variables:'", NULL);
  if (p->npoints < 0) return err_at(r, p->start, "plot without 'No. Points:'", NULL);
  if (!p->title) p->title = dup_range("", 0);
  if (!p->plotname) p->plotname = dup_range("", 0);
  if (!p->title || !p->plotname) return err_at(r, p->start, "out of memory", NULL);
  p->data = *pos;
  return 1;
}

/* ASCII token at *pos; 0 at end of file. */
static int next_token(const reader *r, size_t *pos, const char **t) {
  while (*pos < r->len && isspace((unsigned char)r->buf[*pos])) (*pos)++;
  if (*pos >= r->len) return 0;
  *t = r->buf + *pos;
  while (*pos < r->len && !isspace((unsigned char)r->buf[*pos])) (*pos)++;
  return 1;
}

/* strtod on a token that is not NUL-terminated: copy it first, because the
 * buffer is the file and a number may end exactly at its last byte. */
static int token_number(const char *t, size_t n, double *v, const char **stop) {
  char tmp[64];
  if (n == 0 || n >= sizeof tmp) return -1;
  memcpy(tmp, t, n);
  tmp[n] = '\0';
  char *end;
  *v = strtod(tmp, &end);
  if (end == tmp) return -1;
  *stop = t + (end - tmp);
  return 0;
}

/* Parse p's data (ASCII or binary) from p->data.  If out is not NULL, store
 * the real parts there (npoints*nvars doubles).  *got receives the number of
 * complete points present; *end the offset after them. */
static int read_data(const reader *r, const plot *p, double *out, long *got, size_t *end) {
  int per = p->is_complex ? 2 : 1;
  *got = 0;
  if (p->is_binary) {
    size_t row = (size_t)p->nvars * (size_t)per * sizeof(double);
    size_t have = (r->len - p->data) / row;
    long np = (size_t)p->npoints < have ? p->npoints : (long)have;
    if (out)
      for (long k = 0; k < np; k++)
        for (int v = 0; v < p->nvars; v++)
          memcpy(&out[k * p->nvars + v],
                 r->buf + p->data + (size_t)k * row + (size_t)(v * per) * sizeof(double),
                 sizeof(double));
    *got = np;
    *end = p->data + (size_t)np * row;
    return 0;
  }
  size_t pos = p->data;
  for (long k = 0; k < p->npoints; k++) {
    size_t point_start = pos;
    const char *t;
    double v;
    const char *stop;
    if (!next_token(r, &pos, &t) || token_number(t, (size_t)(r->buf + pos - t), &v, &stop) < 0 ||
        stop != r->buf + pos) {
      *end = point_start; /* end of file, or the next plot's Title: came early */
      return 0;
    }
    for (int i = 0; i < p->nvars; i++) {
      if (!next_token(r, &pos, &t)) {
        *end = point_start;
        return 0;
      }
      size_t n = (size_t)(r->buf + pos - t);
      if (token_number(t, n, &v, &stop) < 0 ||
          (p->is_complex ? *stop != ',' : stop != r->buf + pos))
        return err_at(r, (size_t)(t - r->buf), "bad number in data", NULL);
      if (out) out[k * p->nvars + i] = v;
    }
    /* A point is complete only once its last value's line has ended; without
     * the newline the last number may have been cut mid-digits. */
    if (pos >= r->len) {
      *end = point_start;
      return 0;
    }
    *got = k + 1;
    /* Only now is the point known to be complete. */
    *end = pos;
  }
  return 0;
}

static int is_transient(const plot *p) {
  return !p->is_complex && strncasecmp(p->plotname, "transient", 9) == 0;
}

static int read_whole(const char *path, diag *d, char **buf, size_t *len) {
  nl_loc loc = {path, 0, 0};
  FILE *fp = fopen(path, "rb");
  if (!fp) return diag_error(d, &loc, "cannot open: %s", strerror(errno));
  size_t cap = 1 << 16, n = 0;
  char *b = malloc(cap);
  for (;;) {
    if (!b) {
      fclose(fp);
      return diag_error(d, &loc, "out of memory");
    }
    n += fread(b + n, 1, cap - n, fp);
    if (n < cap) break;
    char *nb = realloc(b, cap *= 2);
    if (!nb) free(b);
    b = nb;
  }
  int bad = ferror(fp);
  int e = errno;
  fclose(fp);
  if (bad) {
    free(b);
    return diag_error(d, &loc, "read error: %s", strerror(e));
  }
  *buf = b;
  *len = n;
  return 0;
}

raw_file *raw_read(const char *path, diag *d) {
  reader r = {path, NULL, 0, d};
  char *buf = NULL;
  if (read_whole(path, d, &buf, &r.len) < 0) return NULL;
  r.buf = buf;

  /* Pass 1: find the plot. */
  size_t pos = 0, chosen = (size_t)-1, fallback = (size_t)-1;
  int nplots = 0;
  for (;;) {
    plot p;
    int rc = parse_header(&r, &pos, &p);
    if (rc <= 0) {
      plot_free(&p);
      if (rc < 0 || nplots == 0) {
        if (rc == 0) err_at(&r, pos, "not a rawfile (no 'Title:' header)", NULL);
        free(buf);
        return NULL;
      }
      break;
    }
    nplots++;
    if (!p.is_complex && fallback == (size_t)-1) fallback = p.start;
    if (is_transient(&p)) {
      chosen = p.start;
      plot_free(&p);
      break;
    }
    long got = 0, want = p.npoints;
    size_t end = r.len;
    int drc = read_data(&r, &p, NULL, &got, &end);
    plot_free(&p);
    if (drc < 0) {
      free(buf);
      return NULL;
    }
    if (got < want) break; /* a cut-short plot is the last one */
    pos = end;
  }
  if (chosen == (size_t)-1) {
    if (fallback == (size_t)-1) {
      err_at(&r, 0, "no real (non-complex) plot in file", NULL);
      free(buf);
      return NULL;
    }
    chosen = fallback;
  }

  /* Pass 2: read it. */
  plot p;
  pos = chosen;
  raw_file *f = NULL;
  if (parse_header(&r, &pos, &p) != 1) goto out;
  if (!is_transient(&p)) {
    nl_loc loc = {path, line_of(&r, p.start), 0};
    diag_warn(d, &loc, "no transient plot; reading '%s'", p.plotname);
  }
  f = calloc(1, sizeof *f);
  double *data = malloc(((size_t)p.npoints * (size_t)p.nvars + 1) * sizeof *data);
  if (!f || !data) {
    free(f);
    free(data);
    f = NULL;
    err_at(&r, p.start, "out of memory", NULL);
    goto out;
  }
  long got;
  size_t end;
  if (read_data(&r, &p, data, &got, &end) < 0) {
    free(f);
    free(data);
    f = NULL;
    goto out;
  }
  if (got < p.npoints) {
    nl_loc loc = {path, 0, 0};
    diag_warn(d, &loc, "file is truncated: %ld of %ld points present", got, p.npoints);
  }
  f->title = p.title;
  f->plotname = p.plotname;
  f->nvars = p.nvars;
  f->npoints = got;
  f->names = p.names;
  f->types = p.types;
  f->data = data;
  memset(&p, 0, sizeof p); /* ownership moved to f */
out:
  plot_free(&p);
  free(buf);
  return f;
}

/* One spelling for every way a vector may be named (see raw_read.h):
 * lower case, "x#branch" -> "i(x)", "i(l.x1.l5)" -> "i(x1.l5)", a plain
 * node "out" -> "v(out)".  type may be NULL (a name asked for by a user). */
static void canon(const char *name, const char *type, char *out, size_t n) {
  char s[256];
  size_t k = 0;
  for (; name[k] && k + 1 < sizeof s; k++) s[k] = (char)tolower((unsigned char)name[k]);
  s[k] = '\0';
  if (k > 7 && strcmp(s + k - 7, "#branch") == 0) {
    s[k - 7] = '\0';
    snprintf(out, n, "i(%s)", s);
  } else if (s[0] && !strchr(s, '(') && strcmp(s, "time") != 0 &&
             (isalnum((unsigned char)s[0]) || s[0] == '_')) {
    int cur = type && strcasecmp(type, "current") == 0;
    snprintf(out, n, "%c(%s)", cur ? 'i' : 'v', s);
  } else {
    snprintf(out, n, "%s", s);
  }
  /* ngspice 39 names an element inside subcircuit x1 "l.x1.l5": its letter,
   * then the path.  The element's own name starts with that letter, which
   * tells this form from a node or element whose name has a dot. */
  size_t m = strlen(out);
  if (m > 6 && out[0] == 'i' && out[1] == '(' && out[3] == '.' && out[m - 1] == ')') {
    const char *last = strrchr(out, '.');
    if (last > out + 3 && last[1] == out[2]) memmove(out + 2, out + 4, m - 3);
  }
}

int raw_find(const raw_file *f, const char *name) {
  for (int i = 0; i < f->nvars; i++)
    if (strcasecmp(f->names[i], name) == 0) return i;
  char want[300], have[300];
  canon(name, NULL, want, sizeof want);
  for (int i = 0; i < f->nvars; i++) {
    canon(f->names[i], f->types[i], have, sizeof have);
    if (strcmp(have, want) == 0) return i;
  }
  return -1;
}

/* Value of column v at time t, interpolated within the segment holding t. */
double raw_value_at(const raw_file *f, int v, double t) {
  long n = f->npoints;
  if (t <= raw_at(f, 0, 0)) return raw_at(f, 0, v);
  for (long k = 0; k + 1 < n; k++) {
    double ta = raw_at(f, k, 0), tb = raw_at(f, k + 1, 0);
    if (t <= tb) {
      if (tb <= ta) return raw_at(f, k + 1, v);
      double s = (t - ta) / (tb - ta);
      return raw_at(f, k, v) + s * (raw_at(f, k + 1, v) - raw_at(f, k, v));
    }
  }
  return raw_at(f, n - 1, v);
}

raw_stats raw_window_stats(const raw_file *f, int v, double t0, double t1) {
  double s1 = 0, s2 = 0;
  raw_stats st;
  st.min = st.max = raw_value_at(f, v, t0);
  double e = raw_value_at(f, v, t1);
  st.min = fmin(st.min, e);
  st.max = fmax(st.max, e);
  for (long k = 0; k + 1 < f->npoints; k++) {
    double ta = raw_at(f, k, 0), tb = raw_at(f, k + 1, 0);
    double va = raw_at(f, k, v), vb = raw_at(f, k + 1, v);
    if (ta >= t0 && ta <= t1) {
      st.min = fmin(st.min, va);
      st.max = fmax(st.max, va);
    }
    double lo = fmax(ta, t0), hi = fmin(tb, t1);
    if (hi <= lo || tb <= ta) continue; /* outside, or a zero-width step */
    double a = va + (lo - ta) / (tb - ta) * (vb - va);
    double b = va + (hi - ta) / (tb - ta) * (vb - va);
    s1 += 0.5 * (hi - lo) * (a + b);
    s2 += 0.5 * (hi - lo) * (a * a + b * b);
  }
  double last_t = raw_at(f, f->npoints - 1, 0);
  if (last_t >= t0 && last_t <= t1) {
    st.min = fmin(st.min, raw_at(f, f->npoints - 1, v));
    st.max = fmax(st.max, raw_at(f, f->npoints - 1, v));
  }
  st.avg = s1 / (t1 - t0);
  st.rms = sqrt(fmax(s2, 0.0) / (t1 - t0));
  return st;
}

void raw_free(raw_file *f) {
  if (!f) return;
  free(f->title);
  free(f->plotname);
  for (int i = 0; i < f->nvars; i++) {
    free(f->names[i]);
    free(f->types[i]);
  }
  free(f->names);
  free(f->types);
  free(f->data);
  free(f);
}
