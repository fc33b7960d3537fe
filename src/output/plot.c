/* plot.c — see plot.h.  Everything is drawn into an RGB buffer by hand
 * (lines by Bresenham, bands column by column, text from font5x7.c) and
 * written with png.c: no graphics library. */
#include "plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "png.h"
#include "raw_read.h"

typedef struct img {
  int w, h;
  unsigned char *px;
} img;

enum { W = 960, PH = 260, TOP = 10, LM = 130, RM = 30, TITLE = 34, BOT = 40, XLAB = 30, SC = 2 };

static const unsigned char palette[6][3] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44},
                                            {255, 127, 14}, {148, 103, 189}, {140, 86, 75}};

static void put(img *m, int x, int y, const unsigned char *c, double alpha) {
  if (x < 0 || y < 0 || x >= m->w || y >= m->h) return;
  unsigned char *p = m->px + ((size_t)y * m->w + x) * 3;
  for (int k = 0; k < 3; k++) p[k] = (unsigned char)lround(p[k] + alpha * (c[k] - p[k]));
}

static void text(img *m, int x, int y, const char *s, const unsigned char *c) {
  for (; *s; s++, x += 6 * SC) {
    const unsigned char *g = plot_glyph((unsigned char)*s);
    for (int r = 0; r < 7; r++)
      for (int b = 0; b < 5; b++)
        if (g[r] & (0x10 >> b))
          for (int i = 0; i < SC; i++)
            for (int j = 0; j < SC; j++) put(m, x + b * SC + i, y + r * SC + j, c, 1);
  }
}

static int text_w(const char *s) { return (int)strlen(s) * 6 * SC; }

typedef struct box {
  int x, y, w, h;
  double x0, x1, y0, y1;
} box;

static double X(const box *b, double t) { return b->x + (t - b->x0) / (b->x1 - b->x0) * (b->w - 1); }
static double Y(const box *b, double v) { return b->y + b->h - 1 - (v - b->y0) / (b->y1 - b->y0) * (b->h - 1); }

static void line(img *m, const box *b, double xa, double ya, double xb, double yb, const unsigned char *c) {
  /* clip the ends to the panel (values far outside do not wrap) */
  ya = fmin(fmax(ya, b->y - 1), b->y + b->h);
  yb = fmin(fmax(yb, b->y - 1), b->y + b->h);
  int x0 = (int)lround(xa), y0 = (int)lround(ya), x1 = (int)lround(xb), y1 = (int)lround(yb);
  int dx = abs(x1 - x0), sx = x0 < x1 ? 1 : -1, dy = -abs(y1 - y0), sy = y0 < y1 ? 1 : -1, e = dx + dy;
  for (;;) {
    if (x0 >= b->x && x0 < b->x + b->w && y0 >= b->y && y0 < b->y + b->h) {
      put(m, x0, y0, c, 1);
      if (y0 + 1 < b->y + b->h) put(m, x0, y0 + 1, c, 1); /* 2 px thick */
    }
    if (x0 == x1 && y0 == y1) break;
    int e2 = 2 * e;
    if (e2 >= dy) e += dy, x0 += sx;
    if (e2 <= dx) e += dx, y0 += sy;
  }
}

/* 1-2-5 step for about n ticks over r */
static double nice_step(double r, int n) {
  double s = r / n, p = pow(10, floor(log10(s))), f = s / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

static void axes(img *m, const box *b, int xlabels) {
  static const unsigned char grid[3] = {225, 225, 225}, ink[3] = {0, 0, 0};
  char buf[64];
  double st = nice_step(b->y1 - b->y0, 5);
  for (double v = ceil(b->y0 / st) * st; v <= b->y1 + 1e-9 * st; v += st) {
    int y = (int)lround(Y(b, v));
    for (int x = b->x; x < b->x + b->w; x++) put(m, x, y, grid, 1);
    for (int x = b->x - 6; x < b->x; x++) put(m, x, y, ink, 1);
    snprintf(buf, sizeof buf, "%.6g", fabs(v) < 1e-9 * st ? 0.0 : v);
    text(m, b->x - 10 - text_w(buf), y - 7, buf, ink);
  }
  st = nice_step(b->x1 - b->x0, 8);
  for (double t = ceil(b->x0 / st) * st; t <= b->x1 + 1e-9 * st; t += st) {
    int x = (int)lround(X(b, t));
    for (int y = b->y; y < b->y + b->h; y++) put(m, x, y, grid, 1);
    for (int y = b->y + b->h; y < b->y + b->h + 6; y++) put(m, x, y, ink, 1);
    if (xlabels) {
      snprintf(buf, sizeof buf, "%.6g", fabs(t) < 1e-9 * st ? 0.0 : t);
      text(m, x - text_w(buf) / 2, b->y + b->h + 10, buf, ink);
    }
  }
  for (int x = b->x - 1; x <= b->x + b->w; x++) put(m, x, b->y - 1, ink, 1), put(m, x, b->y + b->h, ink, 1);
  for (int y = b->y - 1; y <= b->y + b->h; y++) put(m, b->x - 1, y, ink, 1), put(m, b->x + b->w, y, ink, 1);
}

typedef struct series {
  const raw_file *f;
  int v, m, s; /* line: v; band: m (mean), s (std); -1 when absent */
} series;

static double val(const series *q, long p, int which) { /* which: 0 centre, -1 lo, +1 hi */
  if (q->v >= 0) return raw_at(q->f, p, q->v);
  return raw_at(q->f, p, q->m) + which * raw_at(q->f, p, q->s);
}

static void band(img *m, const box *b, const series *q, const unsigned char *c) {
  int n = b->w;
  double *lo = malloc((size_t)n * sizeof *lo), *hi = malloc((size_t)n * sizeof *hi);
  if (!lo || !hi) goto out;
  for (int i = 0; i < n; i++) lo[i] = INFINITY, hi[i] = -INFINITY;
  const raw_file *f = q->f;
  for (long p = 0; p < f->npoints; p++) { /* the points, and the segments' column centres */
    double xa = X(b, raw_at(f, p, 0)) - b->x;
    int ia = (int)lround(xa);
    if (ia >= 0 && ia < n) lo[ia] = fmin(lo[ia], val(q, p, -1)), hi[ia] = fmax(hi[ia], val(q, p, 1));
    if (p + 1 == f->npoints) break;
    double xb = X(b, raw_at(f, p + 1, 0)) - b->x;
    for (int i = (int)ceil(xa); i <= (int)floor(xb); i++) {
      if (i < 0 || i >= n || xb <= xa) continue;
      double u = (i - xa) / (xb - xa);
      double l = (1 - u) * val(q, p, -1) + u * val(q, p + 1, -1), h = (1 - u) * val(q, p, 1) + u * val(q, p + 1, 1);
      lo[i] = fmin(lo[i], l), hi[i] = fmax(hi[i], h);
    }
  }
  for (int i = 0; i < n; i++) {
    if (!(lo[i] <= hi[i])) continue;
    int ya = (int)lround(fmax(Y(b, hi[i]), b->y)), yb = (int)lround(fmin(Y(b, lo[i]), b->y + b->h - 1));
    for (int y = ya; y <= yb; y++) put(m, b->x + i, y, c, 0.28);
  }
out:
  free(lo);
  free(hi);
}

static void curve(img *m, const box *b, const series *q, const unsigned char *c) {
  const raw_file *f = q->f;
  for (long p = 0; p + 1 < f->npoints; p++)
    line(m, b, X(b, raw_at(f, p, 0)), Y(b, val(q, p, 0)), X(b, raw_at(f, p + 1, 0)), Y(b, val(q, p + 1, 0)), c);
  if (f->npoints == 1) line(m, b, X(b, raw_at(f, 0, 0)), Y(b, val(q, 0, 0)), X(b, raw_at(f, 0, 0)), Y(b, val(q, 0, 0)), c);
}

static char *mkname(const char *f, const char *s) {
  size_t n = strlen(f) + strlen(s) + 1;
  char *p = malloc(n);
  if (p) snprintf(p, n, f, s);
  return p;
}

/* split a comma list in place (spaces before an item dropped) */
static int split(char *list, char **item, int max) {
  int n = 0;
  for (char *tok = strtok(list, ","); tok && n < max; tok = strtok(NULL, ",")) {
    while (*tok == ' ') tok++;
    if (*tok) item[n++] = tok;
  }
  return n;
}

int plot_rawfiles(const char *png, const char *signals, int nfiles, const char *const *files,
                  const plot_opts *po, diag *d) {
  static const plot_opts none = {0, 0, NULL, NULL};
  if (!po) po = &none;
  int rc = -1, nsig = 0, nlab = 0, top = TOP + (po->title ? 30 : 0);
  char *list = malloc(strlen(signals) + 1), *sig[64], *lab[64];
  char *labs = po->labels ? malloc(strlen(po->labels) + 1) : NULL;
  raw_file **rf = calloc((size_t)(nfiles > 0 ? nfiles : 1), sizeof *rf);
  series *ser = NULL;
  img m = {0, 0, NULL};
  if (nfiles < 1 || nfiles > 64) {
    diag_error(d, NULL, "--plot: give 1 to 64 rawfiles");
    goto done;
  }
  if (!list || !rf) goto done;
  strcpy(list, signals);
  nsig = split(list, sig, 64);
  if (labs) {
    strcpy(labs, po->labels);
    nlab = split(labs, lab, 64);
    if (nlab != nfiles) {
      diag_error(d, NULL, "--plot-labels: %d labels for %d files", nlab, nfiles);
      goto done;
    }
  }
  if (!nsig) {
    diag_error(d, NULL, "--plot: no signals given (--signals \"v(a),i(l1)\")");
    goto done;
  }
  for (int i = 0; i < nfiles; i++)
    if (!(rf[i] = raw_read(files[i], d))) goto done;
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
      free(mn);
      free(sn);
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
  m.w = W;
  m.h = top + nsig * PH + XLAB;
  m.px = malloc((size_t)m.w * m.h * 3);
  if (!m.px) goto done;
  memset(m.px, 255, (size_t)m.w * m.h * 3);
  double t0 = INFINITY, t1 = -INFINITY;
  for (int i = 0; i < nfiles; i++) {
    t0 = fmin(t0, raw_at(rf[i], 0, 0));
    t1 = fmax(t1, raw_at(rf[i], rf[i]->npoints - 1, 0));
  }
  if (po->t1 > po->t0) t0 = po->t0, t1 = po->t1;
  if (!(t1 > t0)) t1 = t0 + 1;
  if (po->title) text(&m, LM, TOP + 4, po->title, (const unsigned char[3]){0, 0, 0});
  static const unsigned char ink[3] = {0, 0, 0};
  for (int s = 0; s < nsig; s++) {
    box b = {LM, top + s * PH + TITLE, W - LM - RM, PH - TITLE - BOT, t0, t1, INFINITY, -INFINITY};
    for (int i = 0; i < nfiles; i++) {
      const series *q = &ser[s * nfiles + i];
      for (long p = 0; p < q->f->npoints; p++)
        for (int w = -1; w <= 1; w++) {
          double t = raw_at(q->f, p, 0);
          if (t < t0 || t > t1) continue; /* the y range of the window only */
          double v = val(q, p, q->v >= 0 ? 0 : w);
          if (isfinite(v)) b.y0 = fmin(b.y0, v), b.y1 = fmax(b.y1, v);
        }
    }
    if (!isfinite(b.y0)) b.y0 = 0, b.y1 = 1;
    double pad = 0.05 * (b.y1 - b.y0);
    if (pad <= 1e-12 * fmax(fabs(b.y0), fabs(b.y1))) pad = fmax(0.05 * fabs(b.y0), 1e-12) + (b.y0 == 0);
    b.y0 -= pad, b.y1 += pad;
    axes(&m, &b, 1);
    text(&m, LM, top + s * PH + 8, sig[s], ink);
    for (int i = 0; i < nfiles; i++)
      if (ser[s * nfiles + i].v < 0) band(&m, &b, &ser[s * nfiles + i], palette[i % 6]);
    for (int i = 0; i < nfiles; i++) curve(&m, &b, &ser[s * nfiles + i], palette[i % 6]);
    /* legend, right-aligned on the title line of the first panel */
    if (s == 0 && (nfiles > 1 || anyband || nlab)) {
      int x = W - RM;
      for (int i = nfiles - 1; i >= 0; i--) {
        const char *base = strrchr(files[i], '/');
        char txt[256];
        const char *name = nlab ? lab[i] : base ? base + 1 : files[i];
        int named = nfiles > 1 || nlab;
        snprintf(txt, sizeof txt, "%s%s", named ? name : "",
                 ser[i].v < 0 ? (named ? " (mean +- std)" : "mean +- std") : "");
        x -= text_w(txt);
        text(&m, x, top + 8, txt, ink);
        x -= 30;
        for (int k = 0; k < 22; k++)
          for (int j = -5; j <= 5; j++) put(&m, x + k, top + 15 + j, palette[i % 6], j == 0 || j == 1 ? 1 : 0.28);
        x -= 20;
      }
    }
  }
  text(&m, LM + (W - LM - RM) / 2 - text_w("time (s)") / 2, m.h - XLAB + 2, "time (s)", ink);
  if (png_write(png, m.w, m.h, m.px)) {
    diag_error(d, NULL, "cannot write %s", png);
    goto done;
  }
  rc = 0;
done:
  for (int i = 0; rf && i < nfiles; i++) raw_free(rf[i]);
  free(rf);
  free(ser);
  free(list);
  free(labs);
  free(m.px);
  return rc;
}
