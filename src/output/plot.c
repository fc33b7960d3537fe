/* plot.c — see plot.h.  Drawn with cairo: vector output (SVG, PDF) and
 * anti-aliased text from the system's fonts (fontconfig's "sans-serif",
 * DejaVu Sans on Debian), so a figure goes into a report as it is.
 *
 * Geometry is in points (1/72 in); a PNG is rendered at 2 px per point.
 * Each curve is reduced to at most four points per output column (first,
 * min, max, last of the samples falling there, in time order): the drawn
 * envelope is the same as with every sample, and a 110 s run with a million
 * points gives an SVG of a few hundred kB instead of tens of MB. */
#include "plot.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <ctype.h>
#include <fontconfig/fontconfig.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "raw_read.h"

enum { FMT_PNG, FMT_SVG, FMT_PDF };

/* page geometry, points */
#define PW 720.0    /* page width */
#define LM 74.0     /* left margin: y tick labels and the rotated axis label */
#define RM 14.0     /* right margin */
#define HEAD 17.0   /* a panel's heading line (vector name, legend) */
#define PH 150.0    /* a panel's plot area height */
#define TICKS 17.0  /* below a panel: x tick labels */
#define XLAB 20.0   /* below the last panel: the time axis label */
#define PNG_SCALE 2.0
#define BINS 1200   /* curve reduction: columns across the plot width */
#define FONT "sans-serif"

static const double palette[6][3] = {{0.122, 0.467, 0.706}, {0.839, 0.153, 0.157},
                                     {0.173, 0.627, 0.173}, {1.000, 0.498, 0.055},
                                     {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294}};

typedef struct series {
  const raw_file *f;
  int v, m, s; /* line: v; band: m (mean), s (std); -1 when absent */
  int vb;      /* v(a,b) not in the file: v = v(a), vb = v(b); else -1 */
} series;

static double val(const series *q, long p, int which) { /* which: 0 centre, -1 lo, +1 hi */
  if (q->v >= 0) return raw_at(q->f, p, q->v) - (q->vb >= 0 ? raw_at(q->f, p, q->vb) : 0);
  return raw_at(q->f, p, q->m) + which * raw_at(q->f, p, q->s);
}

typedef struct box {
  double x, y, w, h;      /* plot area, points */
  double x0, x1, y0, y1;  /* data range */
} box;

static double X(const box *b, double t) { return b->x + (t - b->x0) / (b->x1 - b->x0) * b->w; }
static double Y(const box *b, double v) { return b->y + b->h - (v - b->y0) / (b->y1 - b->y0) * b->h; }

/* 1-2-5 step for about n ticks over r */
static double nice_step(double r, int n) {
  double s = r / n, p = pow(10, floor(log10(s))), f = s / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

/* --- axis labels: quantity (prefix unit) or quantity (×10ⁿ unit) */

/* Units that do not take an SI prefix in a report: angles, ratios in
 * percent, per-minute speeds; these get a common ×10ⁿ instead. */
static int prefixable(const char *u) {
  static const char *const no[] = {"", "deg", "rad", "%", "rpm", "rev/s", "rad/s", "m/s", "m²", NULL};
  for (int i = 0; no[i]; i++)
    if (!strcmp(u, no[i])) return 0;
  return 1;
}

static const char *si_prefix(int e3) {
  static const char *const p[] = {"f", "p", "n", "µ", "m", "", "k", "M", "G", "T"};
  return e3 >= -15 && e3 <= 12 ? p[(e3 + 15) / 3] : NULL;
}

/* ×10ⁿ with superscript digits (UTF-8) */
static void times_ten(int e, char *buf, size_t n) {
  static const char *const sup[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  char digits[16];
  snprintf(digits, sizeof digits, "%d", e < 0 ? -e : e);
  snprintf(buf, n, "×10%s", e < 0 ? "⁻" : "");
  for (char *c = digits; *c; c++) strncat(buf, sup[*c - '0'], n - strlen(buf) - 1);
}

/* The scale exponent (a multiple of 3) for an axis over [lo, hi], and its
 * label; values are divided by 10^e for the ticks. */
static int axis_scale(double lo, double hi, const char *quantity, const char *unit,
                      const char *fallback, char *label, size_t n) {
  /* the values' own prefix, also for a range far narrower than its values
   * (a dc link at 5552.5 +- 0.5 V reads 5.5520 ... 5.5525 kV) */
  double m = fmax(fabs(lo), fabs(hi));
  int e = m > 0 ? 3 * (int)floor(log10(m) / 3 + 1e-9) : 0;
  const char *q = quantity ? quantity : fallback;
  if (!unit) {
    if (e) {
      char t[64];
      times_ten(e, t, sizeof t);
      snprintf(label, n, "%s (%s)", q, t);
    } else
      snprintf(label, n, "%s", q);
    return e;
  }
  const char *pre = prefixable(unit) ? si_prefix(e) : NULL;
  if (!e) snprintf(label, n, *unit ? "%s (%s)" : "%s", q, unit);
  else if (pre) snprintf(label, n, "%s (%s%s)", q, pre, unit);
  else {
    char t[64];
    times_ten(e, t, sizeof t);
    snprintf(label, n, *unit ? "%s (%s %s)" : "%s (%s)", q, t, unit);
  }
  return e;
}

/* tick label: v / 10^e with as many decimals as the step needs; a
 * typographic minus */
static void tick_text(double v, double st, int e, char *buf, size_t n) {
  double s = st / pow(10, e), x = v / pow(10, e);
  int dec = s >= 1 ? 0 : (int)ceil(-log10(s) - 1e-9);
  if (fabs(x) < 1e-9 * s) x = 0;
  char t[48];
  snprintf(t, sizeof t, "%.*f", dec, fabs(x));
  snprintf(buf, n, "%s%s", x < 0 ? "−" : "", t);
}

/* --- text */

static void font(cairo_t *cr, double size, int bold) {
  cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

static double text_w(cairo_t *cr, const char *s) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s, &e);
  return e.x_advance;
}

/* s at (x, y baseline), aligned: 0 left, 0.5 centre, 1 right */
static void text(cairo_t *cr, double x, double y, const char *s, double align) {
  cairo_move_to(cr, x - align * text_w(cr, s), y);
  cairo_show_text(cr, s);
}

/* The title's lines at the largest size from 14 down to 10 pt at which it
 * fits in width w in at most 2 lines (else 3 and more at 10 pt), broken at
 * blanks.  lines[] point into buf.  Returns the line count, *size set. */
static int fit_title(cairo_t *cr, const char *title, double w, char *buf, size_t bn, char **lines,
                     int maxl, double *size) {
  for (double sz = 14; sz >= 10; sz -= 1) {
    font(cr, sz, 1);
    snprintf(buf, bn, "%s", title);
    int nl = 0;
    char *p = buf;
    while (*p && nl < maxl) {
      char *best = NULL, *q = p;
      for (;;) { /* the longest prefix of p ending at a blank that fits */
        char *sp = strchr(q, ' ');
        char save = 0;
        if (sp) save = *sp, *sp = 0;
        int fits = text_w(cr, p) <= w;
        if (sp) *sp = save;
        if (!fits) break;
        best = sp;
        if (!sp) {
          best = p + strlen(p);
          break;
        }
        q = sp + 1;
      }
      if (!best) best = strchr(p, ' ') ? strchr(p, ' ') : p + strlen(p); /* one long word */
      lines[nl++] = p;
      if (!*best) break;
      *best = 0;
      p = best + 1;
    }
    *size = sz;
    if (nl <= 2 || sz <= 10) return nl;
  }
  return 0;
}

/* --- data */

/* Reduce series q (component which) over [t0, t1] to at most four points per
 * column: returns the count written to (tx, vy), both sized 4 * BINS + 2.
 * One point each side of the window is kept so the line reaches the edge. */
static long reduce(const series *q, int which, double t0, double t1, double *tx, double *vy) {
  const raw_file *f = q->f;
  long n = 0, p0 = 0, p1 = f->npoints - 1;
  while (p0 + 1 < f->npoints && raw_at(f, p0 + 1, 0) <= t0) p0++;
  while (p1 > 0 && raw_at(f, p1 - 1, 0) >= t1) p1--;
  long p = p0;
  while (p <= p1) {
    double t = raw_at(f, p, 0);
    long bin = (long)floor((t - t0) / (t1 - t0) * BINS);
    long a = p, lo = p, hi = p;
    while (p + 1 <= p1 && (long)floor((raw_at(f, p + 1, 0) - t0) / (t1 - t0) * BINS) == bin) {
      p++;
      if (val(q, p, which) < val(q, lo, which)) lo = p;
      if (val(q, p, which) > val(q, hi, which)) hi = p;
    }
    long pts[4] = {a, lo < hi ? lo : hi, lo < hi ? hi : lo, p};
    for (int k = 0; k < 4; k++) {
      if (k > 0 && pts[k] == pts[k - 1]) continue;
      if (n >= 4 * BINS + 2) break;
      tx[n] = raw_at(f, pts[k], 0);
      vy[n++] = val(q, pts[k], which);
    }
    p++;
  }
  return n;
}

static void curve(cairo_t *cr, const box *b, const series *q, double *tx, double *vy, const double *c) {
  long n = reduce(q, 0, b->x0, b->x1, tx, vy);
  if (n < 1) return;
  cairo_set_source_rgb(cr, c[0], c[1], c[2]);
  cairo_set_line_width(cr, 1.1);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_move_to(cr, X(b, tx[0]), Y(b, vy[0]));
  for (long i = 1; i < n; i++) cairo_line_to(cr, X(b, tx[i]), Y(b, vy[i]));
  if (n == 1) cairo_line_to(cr, X(b, tx[0]) + 0.5, Y(b, vy[0]));
  cairo_stroke(cr);
}

static void band(cairo_t *cr, const box *b, const series *q, double *tx, double *vy, const double *c) {
  long n = reduce(q, 1, b->x0, b->x1, tx, vy);
  if (n < 1) return;
  cairo_move_to(cr, X(b, tx[0]), Y(b, vy[0]));
  for (long i = 1; i < n; i++) cairo_line_to(cr, X(b, tx[i]), Y(b, vy[i]));
  n = reduce(q, -1, b->x0, b->x1, tx, vy);
  for (long i = n - 1; i >= 0; i--) cairo_line_to(cr, X(b, tx[i]), Y(b, vy[i]));
  cairo_close_path(cr);
  cairo_set_source_rgba(cr, c[0], c[1], c[2], 0.28);
  cairo_fill(cr);
}

/* grid, frame, ticks and tick labels; the x labels scaled by 10^ex */
static void axes(cairo_t *cr, const box *b, double yst, int ey, double xst, int ex) {
  char buf[64];
  cairo_set_line_width(cr, 0.5);
  cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
  for (double v = ceil(b->y0 / yst) * yst; v <= b->y1 + 1e-9 * yst; v += yst) {
    cairo_move_to(cr, b->x, Y(b, v));
    cairo_line_to(cr, b->x + b->w, Y(b, v));
  }
  for (double t = ceil(b->x0 / xst) * xst; t <= b->x1 + 1e-9 * xst; t += xst) {
    cairo_move_to(cr, X(b, t), b->y);
    cairo_line_to(cr, X(b, t), b->y + b->h);
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 0.8);
  cairo_rectangle(cr, b->x, b->y, b->w, b->h);
  cairo_stroke(cr);
  font(cr, 9, 0);
  for (double v = ceil(b->y0 / yst) * yst; v <= b->y1 + 1e-9 * yst; v += yst) {
    cairo_move_to(cr, b->x - 4, Y(b, v));
    cairo_line_to(cr, b->x, Y(b, v));
    cairo_stroke(cr);
    tick_text(v, yst, ey, buf, sizeof buf);
    text(cr, b->x - 6, Y(b, v) + 3.2, buf, 1);
  }
  for (double t = ceil(b->x0 / xst) * xst; t <= b->x1 + 1e-9 * xst; t += xst) {
    cairo_move_to(cr, X(b, t), b->y + b->h);
    cairo_line_to(cr, X(b, t), b->y + b->h + 4);
    cairo_stroke(cr);
    tick_text(t, xst, ex, buf, sizeof buf);
    text(cr, X(b, t), b->y + b->h + 13, buf, 0.5);
  }
}

/* --- the figure */

static int split_list(char *list, char **item, int max, int keep_empty) {
  int n = 0, depth = 0;
  char *start = list;
  for (char *p = list;; p++) {
    if (*p == '(' || *p == '[') depth++;
    else if (*p == ')' || *p == ']') {
      if (--depth < 0) return -1;
    }
    if ((*p == ',' && depth == 0) || !*p) {
      char *end = p, last = *p;
      while (end > start && isspace((unsigned char)end[-1])) end--;
      *end = 0;
      while (isspace((unsigned char)*start)) start++;
      if ((*start || keep_empty) && n < max) item[n++] = start;
      if (!last) break;
      start = p + 1;
    }
  }
  return depth ? -1 : n;
}

int plot_split_signals(char *list, char **item, int max) { return split_list(list, item, max, 0); }

void plot_release_caches(void) {
  cairo_debug_reset_static_data();
  FcFini();
}

/* "ship speed (m/s)" -> quantity "ship speed", unit "m/s" (in place);
 * without a trailing (...) the whole text is the quantity, unit NULL. */
static void split_label(char *s, const char **q, const char **u) {
  size_t n = strlen(s);
  char *lp = n && s[n - 1] == ')' ? strrchr(s, '(') : NULL;
  *q = s;
  *u = NULL;
  if (lp) {
    s[n - 1] = 0;
    *u = lp + 1;
    while (lp > s && lp[-1] == ' ') lp--;
    *lp = 0;
  }
}

static int format_of(const char *path) {
  const char *dot = strrchr(path, '.');
  if (dot && !strcasecmp(dot, ".png")) return FMT_PNG;
  if (dot && !strcasecmp(dot, ".svg")) return FMT_SVG;
  if (dot && !strcasecmp(dot, ".pdf")) return FMT_PDF;
  return -1;
}

static char *mkname(const char *f, const char *s) {
  size_t n = strlen(f) + strlen(s) + 1;
  char *p = malloc(n);
  if (p) snprintf(p, n, f, s);
  return p;
}

/* XML text escape into the growing buffer *b (size *cap) */
static void xml_append(char **b, size_t *cap, const char *s) {
  size_t have = *b ? strlen(*b) : 0, need = have + 6 * strlen(s) + 1;
  if (need > *cap) {
    char *nb = realloc(*b, need * 2);
    if (!nb) return;
    if (!*b) nb[0] = 0;
    *b = nb;
    *cap = need * 2;
  }
  char *o = *b + have;
  for (; *s; s++) {
    const char *r = *s == '<' ? "&lt;" : *s == '>' ? "&gt;" : *s == '&' ? "&amp;" : NULL;
    if (r) o += sprintf(o, "%s", r);
    else *o++ = *s;
  }
  *o = 0;
}

/* An SVG from cairo holds its text as glyph outlines: a reader (or a
 * screen reader, or a test) cannot find the words.  So the figure's title
 * and every panel's axis labels go into <title> and <desc> right after the
 * opening <svg> tag, the SVG way of giving a graphic its text. */
static int svg_add_desc(const char *path, const char *title, const char *desc) {
  FILE *f = fopen(path, "rb");
  if (!f) return -1;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  rewind(f);
  char *b = malloc((size_t)n + 1);
  if (!b || fread(b, 1, (size_t)n, f) != (size_t)n) {
    fclose(f);
    free(b);
    return -1;
  }
  fclose(f);
  b[n] = 0;
  char *svg = strstr(b, "<svg"), *gt = svg ? strchr(svg, '>') : NULL;
  int rc = -1;
  if (gt && (f = fopen(path, "wb"))) {
    fwrite(b, 1, (size_t)(gt + 1 - b), f);
    fprintf(f, "\n<title>%s</title>\n<desc>%s</desc>", title ? title : "", desc ? desc : "");
    fwrite(gt + 1, 1, (size_t)(b + n - gt - 1), f);
    rc = fclose(f) ? -1 : 0;
  }
  free(b);
  return rc;
}

int plot_rawfiles(const char *out, const char *signals, int nfiles, const char *const *files,
                  const plot_opts *po, diag *d) {
  static const plot_opts none = {0, 0, NULL, NULL, NULL, NULL};
  if (!po) po = &none;
  int rc = -1, nsig = 0, nlab = 0, fmt = format_of(out);
  char *list = NULL, *sig[64], *lab[64], *labs = NULL, *desc = NULL, *xtitle = NULL, *ylabs = NULL;
  char *ylab[64];
  int nylab = 0;
  size_t dcap = 0;
  raw_file **rf = calloc((size_t)(nfiles > 0 ? nfiles : 1), sizeof *rf);
  series *ser = NULL;
  double *tx = malloc((4 * BINS + 2) * sizeof *tx), *vy = malloc((4 * BINS + 2) * sizeof *vy);
  cairo_surface_t *sf = NULL;
  cairo_t *cr = NULL;
  if (fmt < 0) {
    diag_error(d, NULL, "--plot %s: the file name must end in .png, .svg or .pdf", out);
    goto done;
  }
  if (nfiles < 1 || nfiles > 64) {
    diag_error(d, NULL, "--plot: give 1 to 64 rawfiles");
    goto done;
  }
  if (!rf || !tx || !vy) goto done;
  for (int i = 0; i < nfiles; i++)
    if (!(rf[i] = raw_read(files[i], d))) goto done;
  if (signals && *signals) {
    if (!(list = malloc(strlen(signals) + 1))) goto done;
    strcpy(list, signals);
    nsig = plot_split_signals(list, sig, 64);
    if (nsig < 0) {
      diag_error(d, NULL, "--signals '%s': unbalanced parentheses or brackets", signals);
      goto done;
    }
  } else if (rf[0]->nvars - 1 <= 8) { /* a small file: all of it */
    for (int v = 1; v < rf[0]->nvars; v++) sig[nsig++] = rf[0]->names[v];
  } else {
    char names[600] = "";
    for (int v = 1; v < rf[0]->nvars && strlen(names) < 500; v++)
      snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", v > 1 ? " " : "",
               rf[0]->names[v]);
    diag_error(d, NULL, "--plot: %s has %d vectors; choose with --signals \"v(a),i(l1)\": %s%s",
               files[0], rf[0]->nvars - 1, names, strlen(names) >= 500 ? " ..." : "");
    goto done;
  }
  if (po->labels) {
    if (!(labs = malloc(strlen(po->labels) + 1))) goto done;
    strcpy(labs, po->labels);
    nlab = plot_split_signals(labs, lab, 64);
    if (nlab != nfiles) {
      diag_error(d, NULL, "--plot-labels: %d labels for %d files", nlab, nfiles);
      goto done;
    }
  }
  if (!nsig) {
    diag_error(d, NULL, "--plot: no signals given (--signals \"v(a),i(l1)\")");
    goto done;
  }
  if (po->ylabels) {
    if (!(ylabs = malloc(strlen(po->ylabels) + 1))) goto done;
    strcpy(ylabs, po->ylabels);
    nylab = split_list(ylabs, ylab, 64, 1);
    if (nylab != nsig) {
      diag_error(d, NULL, "--plot-ylabels: %d labels for %d signals (an empty one keeps the "
                 "automatic label)", nylab, nsig);
      goto done;
    }
  }
  ser = calloc((size_t)(nsig * nfiles), sizeof *ser);
  if (!ser) goto done;
  int anyband = 0;
  for (int s = 0; s < nsig; s++)
    for (int i = 0; i < nfiles; i++) {
      series *q = &ser[s * nfiles + i];
      char *mn = mkname("mean(%s)", sig[s]), *sn = mkname("std(%s)", sig[s]);
      q->f = rf[i];
      q->m = mn ? raw_find(rf[i], mn) : -1;
      q->s = sn ? raw_find(rf[i], sn) : -1;
      q->v = q->m > 0 && q->s > 0 ? -1 : raw_find(rf[i], sig[s]);
      q->vb = -1;
      free(mn);
      free(sn);
      const char *comma = strchr(sig[s], ',');
      size_t sl = strlen(sig[s]);
      if (q->v < 0 && q->m < 0 && comma && (sig[s][0] | 0x20) == 'v' && sig[s][1] == '(' &&
          sig[s][sl - 1] == ')') { /* v(a,b) from v(a) and v(b) */
        char a[300], b[300];
        snprintf(a, sizeof a, "v(%.*s)", (int)(comma - sig[s] - 2), sig[s] + 2);
        snprintf(b, sizeof b, "v(%.*s)", (int)(sl - (size_t)(comma - sig[s]) - 2), comma + 1);
        int ia = raw_find(rf[i], a), ib = raw_find(rf[i], b);
        if (ia > 0 && ib > 0) q->v = ia, q->vb = ib;
      }
      if (q->v < 0 && !(q->m > 0 && q->s > 0)) {
        diag_error(d, NULL, "--plot: %s has no vector '%s' (nor mean(%s) and std(%s))", files[i], sig[s],
                   sig[s], sig[s]);
        goto done;
      }
      if (q->v < 0) anyband = 1;
      if (rf[i]->npoints < 1) {
        diag_error(d, NULL, "--plot: %s has no points", files[i]);
        goto done;
      }
    }
  double t0 = INFINITY, t1 = -INFINITY;
  for (int i = 0; i < nfiles; i++) {
    t0 = fmin(t0, raw_at(rf[i], 0, 0));
    t1 = fmax(t1, raw_at(rf[i], rf[i]->npoints - 1, 0));
  }
  if (po->t1 > po->t0) t0 = po->t0, t1 = po->t1;
  if (!(t1 > t0)) t1 = t0 + 1;

  /* the title's lines need a cairo context to measure: a scratch one */
  char tbuf[1024], *tl[8];
  int ntl = 0;
  double tsize = 14;
  {
    cairo_surface_t *m = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    cairo_t *mc = cairo_create(m);
    if (po->title) ntl = fit_title(mc, po->title, PW - 2 * RM, tbuf, sizeof tbuf, tl, 8, &tsize);
    cairo_destroy(mc);
    cairo_surface_destroy(m);
  }
  double top = 8 + (ntl ? ntl * (tsize + 4) + 4 : 0);
  double ph = top + nsig * (HEAD + PH + TICKS) + XLAB + 4;
  if (fmt == FMT_PNG)
    sf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, (int)ceil(PW * PNG_SCALE), (int)ceil(ph * PNG_SCALE));
  else if (fmt == FMT_SVG)
    sf = cairo_svg_surface_create(out, PW, ph);
  else
    sf = cairo_pdf_surface_create(out, PW, ph);
  if (cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS) {
    diag_error(d, NULL, "cannot write %s: %s", out, cairo_status_to_string(cairo_surface_status(sf)));
    goto done;
  }
  if (fmt == FMT_PDF && po->title) cairo_pdf_surface_set_metadata(sf, CAIRO_PDF_METADATA_TITLE, po->title);
  cr = cairo_create(sf);
  if (fmt == FMT_PNG) cairo_scale(cr, PNG_SCALE, PNG_SCALE);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  font(cr, tsize, 1);
  for (int l = 0; l < ntl; l++) text(cr, PW / 2, 8 + (l + 1) * (tsize + 4) - 4, tl[l], 0.5);

  /* the time axis: its step, prefix and label */
  const char *tq = "time", *tu = "s";
  double xst = nice_step(t1 - t0, 8);
  char xlabel[128];
  int ex = axis_scale(t0, t1, tq, tu, "time", xlabel, sizeof xlabel);

  for (int s = 0; s < nsig; s++) {
    double py = top + s * (HEAD + PH + TICKS);
    box b = {LM, py + HEAD, PW - LM - RM, PH, t0, t1, INFINITY, -INFINITY};
    for (int i = 0; i < nfiles; i++) {
      const series *q = &ser[s * nfiles + i];
      for (long p = 0; p < q->f->npoints; p++) {
        double t = raw_at(q->f, p, 0);
        if (t < t0 || t > t1) continue; /* the y range of the window only */
        for (int w = -1; w <= 1; w++) {
          double v = val(q, p, q->v >= 0 ? 0 : w);
          if (isfinite(v)) b.y0 = fmin(b.y0, v), b.y1 = fmax(b.y1, v);
        }
      }
    }
    if (!isfinite(b.y0)) b.y0 = 0, b.y1 = 1;
    double pad = 0.05 * (b.y1 - b.y0);
    if (pad <= 1e-12 * fmax(fabs(b.y0), fabs(b.y1))) pad = fmax(0.05 * fabs(b.y0), 1e-12) + (b.y0 == 0);
    double dmin = b.y0, dmax = b.y1; /* the data's range, for the SVG's <desc> */
    b.y0 -= pad, b.y1 += pad;
    double yst = nice_step(b.y1 - b.y0, 5);
    const char *q = NULL, *u = NULL;
    if (nylab && *ylab[s]) split_label(ylab[s], &q, &u);
    else if (po->unit_of) po->unit_of(sig[s], &q, &u);
    else if (!strncasecmp(sig[s], "v(", 2)) q = "voltage", u = "V";
    else if (!strncasecmp(sig[s], "i(", 2)) q = "current", u = "A";
    char ylabel[256];
    int ey = axis_scale(b.y0, b.y1, q, u, sig[s], ylabel, sizeof ylabel);
    axes(cr, &b, yst, ey, xst, ex);
    /* the rotated axis label, centred on the panel; shrunk to its height */
    font(cr, 10, 0);
    double lw = text_w(cr, ylabel);
    if (lw > PH) font(cr, 10 * PH / lw, 0), lw = PH;
    cairo_save(cr);
    cairo_move_to(cr, 14, b.y + b.h / 2 + lw / 2);
    cairo_rotate(cr, -1.5707963267948966); /* -pi/2 */
    cairo_show_text(cr, ylabel);
    cairo_restore(cr);
    /* heading: the vector's name */
    font(cr, 10, 1);
    text(cr, LM, py + HEAD - 5, sig[s], 0);
    double name_end = LM + text_w(cr, sig[s]) + 12;
    cairo_save(cr);
    cairo_rectangle(cr, b.x, b.y, b.w, b.h);
    cairo_clip(cr);
    for (int i = 0; i < nfiles; i++)
      if (ser[s * nfiles + i].v < 0) band(cr, &b, &ser[s * nfiles + i], tx, vy, palette[i % 6]);
    for (int i = 0; i < nfiles; i++) curve(cr, &b, &ser[s * nfiles + i], tx, vy, palette[i % 6]);
    cairo_restore(cr);
    char line[800];
    snprintf(line, sizeof line, "%spanel %d: %s; y axis: %s; x axis: %s; data %.6g to %.6g", s ? "\n" : "",
             s + 1, sig[s], ylabel, xlabel, dmin, dmax);
    xml_append(&desc, &dcap, line);
    /* legend, right-aligned on the first panel's heading line */
    if (s == 0 && (nfiles > 1 || anyband || nlab)) {
      double fs = 9.5;
      for (;;) { /* shrink until it fits beside the name */
        font(cr, fs, 0);
        double wsum = 0;
        for (int i = 0; i < nfiles; i++) {
          const char *base = strrchr(files[i], '/');
          const char *name = nlab ? lab[i] : base ? base + 1 : files[i];
          int named = nfiles > 1 || nlab;
          char txt[256];
          snprintf(txt, sizeof txt, "%s%s", named ? name : "",
                   ser[i].v < 0 ? (named ? " (mean ± std)" : "mean ± std") : "");
          wsum += text_w(cr, txt) + 30;
        }
        if (PW - RM - wsum >= name_end || fs <= 6) break;
        fs -= 0.5;
      }
      double x = PW - RM;
      for (int i = nfiles - 1; i >= 0; i--) {
        const char *base = strrchr(files[i], '/');
        const char *name = nlab ? lab[i] : base ? base + 1 : files[i];
        int named = nfiles > 1 || nlab;
        char txt[256];
        snprintf(txt, sizeof txt, "%s%s", named ? name : "",
                 ser[i].v < 0 ? (named ? " (mean ± std)" : "mean ± std") : "");
        x -= text_w(cr, txt);
        cairo_set_source_rgb(cr, 0, 0, 0);
        text(cr, x, py + HEAD - 5, txt, 0);
        x -= 22;
        const double *c = palette[i % 6];
        if (ser[i].v < 0) {
          cairo_set_source_rgba(cr, c[0], c[1], c[2], 0.28);
          cairo_rectangle(cr, x, py + HEAD - 12, 18, 8);
          cairo_fill(cr);
        }
        cairo_set_source_rgb(cr, c[0], c[1], c[2]);
        cairo_set_line_width(cr, 1.4);
        cairo_move_to(cr, x, py + HEAD - 8);
        cairo_line_to(cr, x + 18, py + HEAD - 8);
        cairo_stroke(cr);
        x -= 10;
      }
    }
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  font(cr, 10, 0);
  text(cr, LM + (PW - LM - RM) / 2, ph - 8, xlabel, 0.5);
  cairo_show_page(cr);
  cairo_status_t st = cairo_status(cr);
  cairo_destroy(cr);
  cr = NULL;
  if (st == CAIRO_STATUS_SUCCESS && fmt == FMT_PNG) st = cairo_surface_write_to_png(sf, out);
  cairo_surface_finish(sf);
  if (st == CAIRO_STATUS_SUCCESS) st = cairo_surface_status(sf);
  cairo_surface_destroy(sf);
  sf = NULL;
  size_t tcap = 0;
  if (po->title) xml_append(&xtitle, &tcap, po->title);
  if (st == CAIRO_STATUS_SUCCESS && fmt == FMT_SVG && svg_add_desc(out, xtitle, desc))
    st = CAIRO_STATUS_WRITE_ERROR;
  if (st != CAIRO_STATUS_SUCCESS) {
    diag_error(d, NULL, "cannot write %s: %s", out, cairo_status_to_string(st));
    goto done;
  }
  rc = 0;
done:
  if (cr) cairo_destroy(cr);
  if (sf) cairo_surface_destroy(sf);
  for (int i = 0; rf && i < nfiles; i++) raw_free(rf[i]);
  free(rf);
  free(ser);
  free(list);
  free(labs);
  free(ylabs);
  free(desc);
  free(xtitle);
  free(tx);
  free(vy);
  return rc;
}
