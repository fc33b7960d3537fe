/* rawstat.c — waveform statistics from SPICE3 rawfiles (ipsim's or ngspice's),
 * and the comparison the ngspice cross-check tests are built on.
 *
 *   rawstat FILE.raw [--from T0] [--to T1] [--csv] [--header] VEC...
 *       one line per vector: name avg rms min max over [T0, T1], under a
 *       header line ("# window ...", "# name avg rms min max") when stdout
 *       is a terminal or with --header (scripts read the bare lines)
 *   rawstat --compare A.raw B.raw [--from T0] [--to T1] [--tol 0.01] [--csv] VEC...
 *       avg and rms of each vector in both files, and their relative
 *       differences (always under its "#" header); exit 4 if any exceeds tol.
 *
 * Integrals (raw_window_stats() in raw_read.c) are trapezoidal over each
 * file's own non-uniform time points, with the window ends interpolated
 * linearly, so two simulators that chose different time steps are compared
 * on what each computed, without resampling one onto the other:
 *   avg = ∫v dt / (T1-T0),   rms = sqrt(∫v² dt / (T1-T0)).
 *
 * Relative difference of a and b: |a-b| / max(|a|, |b|, floor), with
 * floor = max(1e-12, 1e-3 * max(rms_A, rms_B)) for that vector.  Without a
 * floor, the average of an AC quantity (ideally 0, in practice ±1e-9)
 * would give a relative difference of order 1 from rounding alone; tying the
 * floor to the vector's rms makes "avg agrees" mean "agrees to tol of 0.1 %
 * of the signal's size".  The 1e-12 keeps two all-zero vectors equal.
 *
 * Times accept SPICE suffixes: 1m, 10u, 2.5meg.  Exit status, as ipsim's
 * where they overlap: 0 ok, 1 usage error, unreadable file or missing
 * vector (bad input), 4 comparison outside tolerance.
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "output/raw_read.h"
#include "util/diag.h"

typedef struct options {
  const char *files[2];
  int nfiles;
  int compare, csv, header;
  int have_from, have_to;
  double from, to, tol;
  const char **vecs;
  int nvecs;
} options;

static void usage(FILE *fp) {
  fputs(
      "usage: rawstat FILE.raw [--from T0] [--to T1] [--csv] [--header] VEC...\n"
      "       rawstat --compare A.raw B.raw [--from T0] [--to T1] [--tol 0.01] [--csv] VEC...\n"
      "Prints avg rms min max of each vector over [T0,T1] (trapezoidal, default: whole\n"
      "file), with a header line on a terminal or with --header; --compare prints avg/rms\n"
      "of both files and their relative differences |a-b|/max(|a|,|b|,floor),\n"
      "floor = max(1e-12, 1e-3*rms).\n"
      "Exit status: 0 ok, 1 usage error, unreadable file or missing vector, 4 a compared\n"
      "vector outside --tol.\n",
      fp);
}

/* A number with an optional SPICE scale suffix; trailing unit letters are
 * ignored, as SPICE does ("10us" is 10u). */
static int parse_number(const char *s, double *out) {
  char *end;
  double v = strtod(s, &end);
  if (end == s) return -1;
  static const struct {
    const char *sfx;
    double scale;
  } sfx[] = {{"meg", 1e6}, {"t", 1e12}, {"g", 1e9},   {"k", 1e3},  {"m", 1e-3},
             {"u", 1e-6},  {"n", 1e-9}, {"p", 1e-12}, {"f", 1e-15}};
  for (size_t i = 0; i < sizeof sfx / sizeof sfx[0]; i++) {
    size_t n = strlen(sfx[i].sfx);
    if (strncasecmp(end, sfx[i].sfx, n) == 0) {
      v *= sfx[i].scale;
      end += n;
      break;
    }
  }
  for (; *end; end++)
    if (!isalpha((unsigned char)*end)) return -1;
  *out = v;
  return 0;
}

static int parse_args(int argc, char **argv, options *o) {
  memset(o, 0, sizeof *o);
  o->tol = 0.01;
  o->vecs = calloc((size_t)argc, sizeof *o->vecs);
  if (!o->vecs) return -1;
  /* --compare decides how many leading names are files, wherever it is. */
  for (int i = 1; i < argc; i++) o->compare |= strcmp(argv[i], "--compare") == 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    double *num = NULL;
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      usage(stdout);
      exit(0);
    } else if (strcmp(a, "--csv") == 0) {
      o->csv = 1;
    } else if (strcmp(a, "--header") == 0) {
      o->header = 1;
    } else if (strcmp(a, "--compare") == 0) {
      /* counted above */
    } else if (strcmp(a, "--from") == 0) {
      num = &o->from;
      o->have_from = 1;
    } else if (strcmp(a, "--to") == 0) {
      num = &o->to;
      o->have_to = 1;
    } else if (strcmp(a, "--tol") == 0) {
      num = &o->tol;
    } else if (a[0] == '-' && a[1] == '-') {
      fprintf(stderr, "rawstat: unknown option '%s'\n", a);
      return -1;
    } else if (o->nfiles < (o->compare ? 2 : 1)) {
      o->files[o->nfiles++] = a;
    } else {
      o->vecs[o->nvecs++] = a;
    }
    if (num) {
      if (i + 1 >= argc || parse_number(argv[i + 1], num) < 0) {
        fprintf(stderr, "rawstat: %s needs a number\n", a);
        return -1;
      }
      i++;
    }
  }
  if (o->nfiles < (o->compare ? 2 : 1) || o->nvecs == 0) {
    fprintf(stderr, "rawstat: %s\n",
            o->nfiles < (o->compare ? 2 : 1) ? "missing file name" : "no vectors given");
    return -1;
  }
  if (o->tol < 0) {
    fprintf(stderr, "rawstat: --tol must be >= 0\n");
    return -1;
  }
  return 0;
}

static raw_file *load(const char *path) {
  diag d;
  diag_init(&d, stderr);
  raw_file *f = raw_read(path, &d);
  if (f && f->npoints < 2) {
    fprintf(stderr, "rawstat: %s: %ld time point(s); need at least 2\n", path, f->npoints);
    raw_free(f);
    return NULL;
  }
  return f;
}

static int find_vec(const raw_file *f, const char *path, const char *name) {
  int v = raw_find(f, name);
  if (v >= 0) return v;
  fprintf(stderr, "rawstat: %s: no vector '%s'; the file has:", path, name);
  for (int i = 0; i < f->nvars; i++) fprintf(stderr, " %s", f->names[i]);
  fputc('\n', stderr);
  return -1;
}

/* Resolve the window against the time span [a, b] the files cover; ends
 * within a billionth of the span of the data are clamped (a simulator's last
 * point is 3e-3 give or take rounding), anything further out is an error. */
static int window(const options *o, double a, double b, double *t0, double *t1) {
  double eps = 1e-9 * fabs(b - a);
  *t0 = o->have_from ? o->from : a;
  *t1 = o->have_to ? o->to : b;
  if (*t0 < a && *t0 >= a - eps) *t0 = a;
  if (*t1 > b && *t1 <= b + eps) *t1 = b;
  if (*t0 < a || *t1 > b || !(*t1 > *t0)) {
    fprintf(stderr, "rawstat: window [%g, %g] is empty or outside the data [%g, %g]\n", *t0, *t1, a,
            b);
    return -1;
  }
  return 0;
}

static double rel_diff(double a, double b, double floor) {
  double den = fmax(fmax(fabs(a), fabs(b)), floor);
  return fabs(a - b) / den;
}

static int run_stats(const options *o) {
  raw_file *f = load(o->files[0]);
  if (!f) return 1;
  int rc = 0;
  double t0, t1;
  if (window(o, raw_at(f, 0, 0), raw_at(f, f->npoints - 1, 0), &t0, &t1) < 0) rc = 1;
  int *col = calloc((size_t)o->nvecs, sizeof *col);
  for (int i = 0; rc == 0 && i < o->nvecs; i++)
    if ((col[i] = find_vec(f, o->files[0], o->vecs[i])) < 0) rc = 1;
  if (rc == 0) {
    if (o->csv) printf("name,avg,rms,min,max\n");
    else if (o->header || isatty(STDOUT_FILENO))
      printf("# %s, window [%.10g, %.10g] s\n# name avg rms min max\n", o->files[0], t0, t1);
    for (int i = 0; i < o->nvecs; i++) {
      raw_stats s = raw_window_stats(f, col[i], t0, t1);
      printf(o->csv ? "%s,%.17g,%.17g,%.17g,%.17g\n" : "%s %.10g %.10g %.10g %.10g\n", o->vecs[i],
             s.avg, s.rms, s.min, s.max);
    }
  }
  free(col);
  raw_free(f);
  return rc;
}

static int run_compare(const options *o) {
  raw_file *f[2] = {load(o->files[0]), load(o->files[1])};
  int rc = f[0] && f[1] ? 0 : 1;
  double t0 = 0, t1 = 0;
  if (rc == 0) {
    /* Default window: the time both files cover. */
    double a = fmax(raw_at(f[0], 0, 0), raw_at(f[1], 0, 0));
    double b = fmin(raw_at(f[0], f[0]->npoints - 1, 0), raw_at(f[1], f[1]->npoints - 1, 0));
    if (window(o, a, b, &t0, &t1) < 0) rc = 1;
  }
  int *col = calloc(2 * (size_t)o->nvecs, sizeof *col);
  for (int i = 0; rc == 0 && i < o->nvecs; i++)
    for (int k = 0; k < 2; k++)
      if ((col[2 * i + k] = find_vec(f[k], o->files[k], o->vecs[i])) < 0) rc = 1;
  if (rc == 0) {
    if (o->csv)
      printf("name,avg_a,avg_b,rel_avg,rms_a,rms_b,rel_rms,result\n");
    else
      printf(
          "# window [%.10g, %.10g], tol %g\n"
          "# name avg_a avg_b rel_avg rms_a rms_b rel_rms result\n",
          t0, t1, o->tol);
    for (int i = 0; i < o->nvecs; i++) {
      raw_stats a = raw_window_stats(f[0], col[2 * i], t0, t1);
      raw_stats b = raw_window_stats(f[1], col[2 * i + 1], t0, t1);
      double floor = fmax(1e-12, 1e-3 * fmax(a.rms, b.rms));
      double ra = rel_diff(a.avg, b.avg, floor), rr = rel_diff(a.rms, b.rms, floor);
      int ok = ra <= o->tol && rr <= o->tol; /* NaN fails */
      if (!ok) rc = 4;
      printf(o->csv ? "%s,%.17g,%.17g,%.6g,%.17g,%.17g,%.6g,%s\n"
                    : "%s %.10g %.10g %.3g %.10g %.10g %.3g %s\n",
             o->vecs[i], a.avg, b.avg, ra, a.rms, b.rms, rr, ok ? "ok" : "FAIL");
    }
  }
  free(col);
  raw_free(f[0]);
  raw_free(f[1]);
  return rc;
}

int main(int argc, char **argv) {
  options o;
  if (parse_args(argc, argv, &o) < 0) {
    fprintf(stderr, "(rawstat --help for the usage)\n");
    free(o.vecs);
    return 1;
  }
  int rc = o.compare ? run_compare(&o) : run_stats(&o);
  free(o.vecs);
  return rc;
}
