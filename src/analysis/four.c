/* four.c — .four (ngspice's fourier): the harmonics of the last period of a
 * run (measure.h).  As ngspice 39 computes them: the period [tstop - 1/f,
 * tstop] sampled on a uniform grid of 200 points by linear interpolation of
 * the solution points, the first 10 harmonics by direct DFT, magnitude and
 * phase (degrees, of sine components), normalized to the fundamental, and
 * THD = sqrt(sum_{k>=2} (|X_k|/|X_1|)^2) in percent.  Only the points of the
 * last period are kept. */
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stdlib.h>
#include <string.h>

#include "measure.h"

#define FOUR_GRID 200
#define FOUR_HARMONICS 10

int an_four_parse(an_four *f, const char *text, double tstop, const nl_loc *loc, diag *d) {
  memset(f, 0, sizeof *f);
  char **w;
  int n = an_words(text, &w);
  if (n < 0) return diag_error(d, loc, "out of memory");
  int rc = 0;
  char *end = NULL;
  double fr = n > 0 ? strtod(w[0], &end) : 0;
  if (end && *end == 'k') fr *= 1e3, end++;
  else if (end && !strncmp(end, "meg", 3)) fr *= 1e6, end += 3;
  while (end && *end >= 'a' && *end <= 'z') end++; /* "hz" */
  if (n < 2 || !end || *end || !(fr > 0)) {
    rc = diag_error(d, loc, ".four: expected '.four freq vector ...' with freq > 0");
  } else if (tstop * fr < 1 - 1e-9) {
    rc = diag_error(d, loc, ".four %g: the run (tstop %g s) is shorter than one period", fr, tstop);
  } else {
    f->f = fr;
    f->tstop = tstop;
    f->loc = loc ? *loc : (nl_loc){0};
    f->var = calloc((size_t)n, sizeof *f->var);
    if (!f->var) rc = diag_error(d, loc, "out of memory");
    for (int i = 1; i < n && !rc; i++) {
      char buf[512];
      if (strchr(w[i], '(')) snprintf(buf, sizeof buf, "%s", w[i]);
      else snprintf(buf, sizeof buf, "v(%s)", w[i]);
      f->var[f->nvar] = malloc(strlen(buf) + 1);
      if (!f->var[f->nvar]) rc = diag_error(d, loc, "out of memory");
      else strcpy(f->var[f->nvar++], buf);
    }
  }
  an_words_free(w, n);
  return rc;
}

void an_four_point(an_four *f, double t, const double *vals) {
  double t0 = f->tstop - 1.0 / f->f;
  if (t < t0) { /* keep only the latest point before the period */
    f->n = 0;
  }
  if (f->n == f->cap) {
    long nc = f->cap ? 2 * f->cap : 1024;
    double *nt = realloc(f->t, (size_t)nc * sizeof *nt);
    if (!nt) return;
    f->t = nt;
    double *nx = realloc(f->x, (size_t)nc * (size_t)(f->nvar ? f->nvar : 1) * sizeof *nx);
    if (!nx) return;
    f->x = nx;
    f->cap = nc;
  }
  if (f->n > 0 && t <= f->t[f->n - 1]) f->n--; /* an event's two sides: the later counts
                                                  (the grid interpolates between times) */
  f->t[f->n] = t;
  memcpy(f->x + (size_t)f->n * (size_t)f->nvar, vals, (size_t)f->nvar * sizeof *vals);
  f->n++;
}

double an_fourier(const double *x, int n, int nh, double *mag, double *phase) {
  double thd = 0;
  for (int k = 0; k < nh; k++) {
    double s = 0, c = 0;
    for (int i = 0; i < n; i++) {
      s += x[i] * sin(k * 2.0 * M_PI * i / n);
      c += x[i] * cos(k * 2.0 * M_PI * i / n);
    }
    if (k == 0) {
      mag[0] = c / n;
      phase[0] = 0;
      continue;
    }
    s *= 2.0 / n;
    c *= 2.0 / n;
    mag[k] = hypot(s, c);
    phase[k] = atan2(c, s) * 180.0 / M_PI;
  }
  for (int k = 2; k < nh; k++) thd += (mag[k] / mag[1]) * (mag[k] / mag[1]);
  return 100 * sqrt(thd);
}

/* ngspice's %g with 6 digits (5 for negative numbers: the column width) */
static void num(char *buf, size_t n, double v) { snprintf(buf, n, "%.*g", v < 0 ? 5 : 6, v); }

int an_four_print(an_four *f, FILE *out, double *thd_out, diag *d) {
  if (f->n < 2) {
    diag_warn(d, &f->loc, ".four: no solution points in the last period");
    return -1;
  }
  double t1 = f->t[f->n - 1], t0 = t1 - 1.0 / f->f;
  double grid[FOUR_GRID];
  for (int v = 0; v < f->nvar; v++) {
    long j = 0;
    for (int i = 0; i < FOUR_GRID; i++) {
      double t = t0 + i * (t1 - t0) / FOUR_GRID;
      while (j + 1 < f->n - 1 && f->t[j + 1] < t) j++;
      double ta = f->t[j], tb = f->t[j + 1];
      double xa = f->x[j * f->nvar + v], xb = f->x[(j + 1) * f->nvar + v];
      double fr = tb > ta ? (t - ta) / (tb - ta) : 1;
      if (fr < 0) fr = 0;
      grid[i] = xa + (xb - xa) * fr;
    }
    double mag[FOUR_HARMONICS], ph[FOUR_HARMONICS];
    double thd = an_fourier(grid, FOUR_GRID, FOUR_HARMONICS, mag, ph);
    if (thd_out) thd_out[v] = thd;
    fprintf(out, "Fourier analysis for %s:\n", f->var[v]);
    fprintf(out, "  No. Harmonics: %d, THD: %g %%, Gridsize: %d, Interpolation Degree: 1\n\n",
            FOUR_HARMONICS, thd, FOUR_GRID);
    fprintf(out, "Harmonic %-11s %-11s %-11s %-11s %-11s\n", "Frequency", "Magnitude", "Phase",
            "Norm. Mag", "Norm. Phase");
    fprintf(out, "-------- %-11s %-11s %-11s %-11s %-11s\n", "---------", "---------", "-----",
            "---------", "-----------");
    for (int k = 0; k < FOUR_HARMONICS; k++) {
      char a[32], b[32], c[32], e[32], g[32];
      num(a, sizeof a, k * f->f);
      num(b, sizeof b, mag[k]);
      num(c, sizeof c, k ? ph[k] : 0);
      num(e, sizeof e, k ? mag[k] / mag[1] : 0);
      num(g, sizeof g, k ? ph[k] - ph[1] : 0);
      fprintf(out, " %-4d    %-11s %-11s %-11s %-11s %-11s\n", k, a, b, c, e, g);
    }
    fputc('\n', out);
  }
  fflush(out);
  return 0;
}

void an_four_free(an_four *f) {
  for (int i = 0; i < f->nvar; i++) free(f->var[i]);
  free(f->var);
  free(f->t);
  free(f->x);
  memset(f, 0, sizeof *f);
}
