/* test_output.c — waveform output and the rawfile reader: round trips of
 * binary/ASCII rawfiles and CSV, streaming (a flushed file read mid-run, a
 * truncated file), write errors (/dev/full, missing directory), ngspice's
 * naming variants and multi-plot files, and the window statistics rawstat
 * uses.
 *
 *   test_output              run the tests (files under $TMPDIR or /tmp)
 *   test_output --emit DIR   only write the sample files that
 *                            tests/rawfile_ngspice.sh feeds to ngspice
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include "output/out.h"
#include "output/raw_read.h"

static const double PI = 3.14159265358979323846;
#include "check.h"

static char tmpdir[512];

static const char *tmp(const char *name) {
  static char buf[8][800]; /* tmpdir (512) + / + name: no truncation */
  static int k;
  char *b = buf[k++ % 8];
  snprintf(b, sizeof buf[0], "%s/%s", tmpdir, name);
  return b;
}

static const out_var VARS[] = {
    {"time", "time"}, {"v(n1)", "voltage"}, {"v(out)", "voltage"}, {"i(v1)", "current"}};
enum { NV = 4 };

/* Awkward doubles on a non-uniform time axis: repeating binary fractions,
 * tiny and huge magnitudes, a negative zero. */
static void sample(long k, double *v) {
  v[0] = 1e-6 * (double)k + 1e-7 * sin(0.3 * (double)k) * (k > 0);
  v[1] = 1.0 / 3.0 + (double)k;
  v[2] = k % 7 == 0 ? -0.0 : 1e-300 * (double)k - 1e300 / ((double)k + 1.0);
  v[3] = -0.25 * (double)k + PI;
}

static int write_file(const char *path, out_format fmt, long n, diag *d) {
  out_writer *w = out_open(path, fmt, "test title", "Transient Analysis", NV, VARS, d);
  if (!w) return -1;
  double v[NV];
  int rc = 0;
  for (long k = 0; k < n && rc == 0; k++) {
    sample(k, v);
    rc = out_point(w, v);
  }
  return out_close(w, d) < 0 || rc < 0 ? -1 : 0;
}

/* Compare a read file with sample(): exactly, or to rel relative. */
static void check_values(const raw_file *f, long n, double rel, const char *what) {
  CHECK(f && f->nvars == NV && f->npoints == n, "%s: shape %d x %ld", what, f ? f->nvars : -1,
        f ? f->npoints : -1);
  if (!f || f->nvars != NV || f->npoints != n) return;
  long bad = 0;
  for (long k = 0; k < n; k++) {
    double v[NV];
    sample(k, v);
    for (int i = 0; i < NV; i++) {
      double got = raw_at(f, k, i);
      int ok =
          rel == 0 ? memcmp(&got, &v[i], sizeof got) == 0 : fabs(got - v[i]) <= rel * fabs(v[i]);
      if (!ok && bad++ < 3)
        fprintf(stderr, "  %s: point %ld var %d: %.17g != %.17g\n", what, k, i, got, v[i]);
    }
  }
  CHECK(bad == 0, "%s: %ld wrong values", what, bad);
  for (int i = 0; i < NV; i++)
    CHECK(strcmp(f->names[i], VARS[i].name) == 0 && strcmp(f->types[i], VARS[i].type) == 0,
          "%s: var %d is %s %s", what, i, f->names[i], f->types[i]);
}

static char *slurp(const char *path, size_t *len) {
  FILE *fp = fopen(path, "rb");
  if (!fp) return NULL;
  fseek(fp, 0, SEEK_END);
  long n = ftell(fp);
  fseek(fp, 0, SEEK_SET);
  char *b = malloc((size_t)n + 1);
  if (b && fread(b, 1, (size_t)n, fp) != (size_t)n) {
    free(b);
    b = NULL;
  }
  if (b) b[n] = '\0';
  fclose(fp);
  *len = (size_t)n;
  return b;
}

static int spit(const char *path, const char *b, size_t n, const char *mode) {
  FILE *fp = fopen(path, mode);
  if (!fp) return -1;
  int ok = fwrite(b, 1, n, fp) == n;
  return fclose(fp) == 0 && ok ? 0 : -1;
}

static void test_roundtrip(void) {
  diag d;
  diag_init(&d, stderr);
  const long n = 1000;
  CHECK(write_file(tmp("t_bin.raw"), OUT_RAW_BINARY, n, &d) == 0, "binary write");
  raw_file *f = raw_read(tmp("t_bin.raw"), &d);
  check_values(f, n, 0, "binary");
  CHECK(f && strcmp(f->title, "test title") == 0 && strcmp(f->plotname, "Transient Analysis") == 0,
        "binary title/plotname");
  raw_free(f);

  CHECK(write_file(tmp("t_asc.raw"), OUT_RAW_ASCII, n, &d) == 0, "ascii write");
  f = raw_read(tmp("t_asc.raw"), &d);
  check_values(f, n, 1e-12, "ascii");
  raw_free(f);
  CHECK(d.nerrors == 0 && d.nwarnings == 0, "round trip: %d errors %d warnings", d.nerrors,
        d.nwarnings);

  /* The header, byte for byte up to the data, but for the date. */
  size_t len;
  char *b = slurp(tmp("t_bin.raw"), &len);
  const char *want =
      "Plotname: Transient Analysis\nFlags: real\nNo. Variables: 4\n"
      "No. Points: 1000                \nVariables:\n\t0\ttime\ttime\n"
      "\t1\tv(n1)\tvoltage\n\t2\tv(out)\tvoltage\n\t3\ti(v1)\tcurrent\nBinary:\n";
  CHECK(b && strncmp(b, "Title: test title\nDate: ", 24) == 0, "header starts with Title/Date");
  const char *pn = b ? strstr(b, "Plotname:") : NULL;
  CHECK(pn && strncmp(pn, want, strlen(want)) == 0, "header layout");
  CHECK(pn && len == (size_t)(pn - b) + strlen(want) + (size_t)n * NV * sizeof(double),
        "binary size %zu", len);
  free(b);
  b = slurp(tmp("t_asc.raw"), &len);
  const char *vals = b ? strstr(b, "Values:\n") : NULL;
  const char *first = "Values:\n0\t\t0.0000000000000000e+00\n\t3.3333333333333331e-01\n";
  CHECK(vals && strncmp(vals, first, strlen(first)) == 0, "ascii layout: %.60s",
        vals ? vals : "(none)");
  free(b);
}

static void test_csv(void) {
  diag d;
  diag_init(&d, stderr);
  const long n = 200;
  CHECK(out_format_for_path("a/b.CSV", 0) == OUT_CSV &&
            out_format_for_path("x.raw", 1) == OUT_RAW_ASCII &&
            out_format_for_path("x.raw", 0) == OUT_RAW_BINARY &&
            out_format_for_path("csv", 0) == OUT_RAW_BINARY,
        "out_format_for_path");
  CHECK(write_file(tmp("t.csv"), out_format_for_path(tmp("t.csv"), 0), n, &d) == 0, "csv write");
  FILE *fp = fopen(tmp("t.csv"), "r");
  char line[1024];
  CHECK(fp && fgets(line, sizeof line, fp) && strcmp(line, "time,v(n1),v(out),i(v1)\n") == 0,
        "csv header");
  long k = 0, bad = 0;
  while (fp && fgets(line, sizeof line, fp)) {
    double v[NV];
    sample(k, v);
    char *p = line;
    for (int i = 0; i < NV; i++) {
      char *end;
      double x = strtod(p, &end);
      if (x != v[i] || signbit(x) != signbit(v[i]) || (*end != ',' && *end != '\n')) bad++;
      p = end + 1;
    }
    k++;
  }
  if (fp) fclose(fp);
  CHECK(k == n && bad == 0, "csv rows %ld, %ld wrong values", k, bad);

  /* Names numpy's genfromtxt(names=True) reads: no comma (it ignores
   * quotes), no '#' (its comment character). */
  out_var qv[] = {{"time", "time"}, {"v(a,b)", "voltage"}, {"i(n1#a)", "current"}};
  out_writer *w = out_open(tmp("q.csv"), OUT_CSV, "", "", 3, qv, &d);
  CHECK(w && out_close(w, &d) == 0, "csv names");
  size_t len;
  char *b = slurp(tmp("q.csv"), &len);
  CHECK(b && strcmp(b, "time,v(a)-v(b),i(n1.a)\n") == 0, "csv header without , or #: %s", b ? b : "");
  free(b);
}

/* A reader looking while the run goes on sees every flushed point. */
static void test_streaming(out_format fmt, const char *name) {
  diag d;
  diag_init(&d, stderr);
  out_writer *w = out_open(tmp(name), fmt, "stream", "Transient Analysis", NV, VARS, &d);
  CHECK(w != NULL, "%s: open", name);
  if (!w) return;
  raw_file *f = raw_read(tmp(name), &d);
  CHECK(f && f->npoints == 0 && f->nvars == NV, "%s: empty file valid before the first point",
        name);
  raw_free(f);
  double v[NV];
  for (long k = 0; k < 100; k++) {
    sample(k, v);
    out_point(w, v);
  }
  CHECK(out_flush(w) == 0, "%s: flush", name);
  f = raw_read(tmp(name), &d);
  check_values(f, 100, fmt == OUT_RAW_ASCII ? 1e-12 : 0, name);
  raw_free(f);
  /* Points after the flush may be partly on disk already; the header still
   * says 100, which is what a reader must use. */
  for (long k = 100; k < 250; k++) {
    sample(k, v);
    out_point(w, v);
  }
  f = raw_read(tmp(name), &d);
  CHECK(f && f->npoints == 100, "%s: unflushed points not counted (%ld)", name,
        f ? f->npoints : -1);
  raw_free(f);
  CHECK(out_npoints(w) == 250, "%s: out_npoints", name);
  CHECK(out_close(w, &d) == 0, "%s: close", name);
  f = raw_read(tmp(name), &d);
  check_values(f, 250, fmt == OUT_RAW_ASCII ? 1e-12 : 0, name);
  raw_free(f);
  CHECK(d.nerrors == 0 && d.nwarnings == 0, "%s: %d errors %d warnings", name, d.nerrors,
        d.nwarnings);
}

/* A file cut mid-point (a killed writer, a copy taken mid-write) gives the
 * complete points and one warning. */
static void test_truncated(void) {
  diag d;
  diag_init(&d, NULL);
  size_t len;
  char *b = slurp(tmp("t_bin.raw"), &len);
  CHECK(b && spit(tmp("t_cut.raw"), b, len - 12, "wb") == 0, "write cut binary");
  raw_file *f = raw_read(tmp("t_cut.raw"), &d);
  check_values(f, 999, 0, "cut binary"); /* 12 bytes off the last 32-byte row */
  CHECK(d.nwarnings == 1 && d.nerrors == 0, "cut binary warns once (%d)", d.nwarnings);
  raw_free(f);
  free(b);

  diag_init(&d, NULL);
  b = slurp(tmp("t_asc.raw"), &len);
  CHECK(b && spit(tmp("t_cut2.raw"), b, len - 5, "wb") == 0, "write cut ascii");
  f = raw_read(tmp("t_cut2.raw"), &d);
  check_values(f, 999, 1e-12, "cut ascii");
  CHECK(d.nwarnings == 1 && d.nerrors == 0, "cut ascii warns once (%d)", d.nwarnings);
  raw_free(f);
  free(b);

  diag_init(&d, NULL);
  CHECK(spit(tmp("t_junk.raw"), "hello\n", 6, "wb") == 0 &&
            raw_read(tmp("t_junk.raw"), &d) == NULL && d.nerrors == 1 &&
            strstr(d.last, "t_junk.raw"),
        "not a rawfile: %s", d.last);
  diag_init(&d, NULL);
  CHECK(raw_read(tmp("does-not-exist.raw"), &d) == NULL && strstr(d.last, "does-not-exist.raw") &&
            strstr(d.last, "No such file"),
        "missing file: %s", d.last);
}

static void test_errors(void) {
  diag d;
  /* Missing directory: out_open fails and names the path and the reason. */
  for (int fmt = 0; fmt < 3; fmt++) {
    diag_init(&d, NULL);
    out_writer *w =
        out_open("/nonexistent-dir/x/out.raw", (out_format)fmt, "t", NULL, NV, VARS, &d);
    CHECK(!w && d.nerrors == 1 && strstr(d.last, "/nonexistent-dir/x/out.raw") &&
              strstr(d.last, "No such file or directory"),
          "nonexistent dir (fmt %d): %s", fmt, d.last);
  }
  /* Disk full: noticed at flush or close at the latest, reported once. */
  for (int fmt = 0; fmt < 3; fmt++) {
    diag_init(&d, NULL);
    out_writer *w = out_open("/dev/full", (out_format)fmt, "t", NULL, NV, VARS, &d);
    int bad = w == NULL;
    if (w) {
      double v[NV];
      for (long k = 0; k < 10000; k++) {
        sample(k, v);
        bad |= out_point(w, v) < 0;
      }
      bad |= out_flush(w) < 0;
      bad |= out_close(w, &d) < 0;
    }
    CHECK(bad && d.nerrors == 1 && strstr(d.last, "/dev/full") && strstr(d.last, "No space left"),
          "/dev/full (fmt %d): %d errors, %s", fmt, d.nerrors, d.last);
  }
  /* Disk full in mid-run: a file size limit makes a write fail (EFBIG)
   * after the header went through; out_point, out_flush or out_close must
   * say so, once. */
  struct rlimit old;
  if (getrlimit(RLIMIT_FSIZE, &old) == 0) {
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    for (int fmt = 0; fmt < 3; fmt++) {
      diag_init(&d, NULL);
      const char *path = tmp("limited.raw");
      out_writer *w = out_open(path, (out_format)fmt, "t", NULL, NV, VARS, &d);
      CHECK(w != NULL, "limited: open");
      if (!w) continue;
      struct rlimit lim = old;
      lim.rlim_cur = 4096;
      setrlimit(RLIMIT_FSIZE, &lim);
      int bad = 0;
      double v[NV];
      for (long k = 0; k < 2000; k++) {
        sample(k, v);
        bad |= out_point(w, v) < 0;
      }
      bad |= out_flush(w) < 0;
      bad |= out_close(w, &d) < 0;
      setrlimit(RLIMIT_FSIZE, &old);
      CHECK(bad && d.nerrors == 1 && strstr(d.last, "limited.raw") && strstr(d.last, "too large"),
            "file size limit (fmt %d): %d errors, %s", fmt, d.nerrors, d.last);
      /* What made it to disk before the limit is still a readable file. */
      if (fmt != OUT_CSV) {
        diag_init(&d, NULL);
        raw_file *f = raw_read(path, &d);
        CHECK(f && f->nvars == NV, "limited: file still readable: %s", d.last);
        raw_free(f);
      }
    }
    signal(SIGXFSZ, prev);
  }
  /* A rawfile's count must be patched, so a pipe is refused up front. */
  diag_init(&d, NULL);
  int pfd[2];
  if (pipe(pfd) == 0) {
    char path[64];
    snprintf(path, sizeof path, "/dev/fd/%d", pfd[1]);
    out_writer *w = out_open(path, OUT_RAW_BINARY, "t", NULL, NV, VARS, &d);
    CHECK(!w && strstr(d.last, "seekable"), "pipe refused: %s", d.last);
    if (w) out_close(w, &d);
    close(pfd[0]);
    close(pfd[1]);
  }
  /* vars[0] must be time; names must be single words. */
  out_var notime[] = {{"v(a)", "voltage"}, {"time", "time"}};
  diag_init(&d, NULL);
  CHECK(!out_open(tmp("x.raw"), OUT_RAW_BINARY, "t", NULL, 2, notime, &d) && strstr(d.last, "time"),
        "vars[0] not time: %s", d.last);
  out_var blank[] = {{"time", "time"}, {"v(a b)", "voltage"}};
  diag_init(&d, NULL);
  CHECK(!out_open(tmp("x.raw"), OUT_RAW_BINARY, "t", NULL, 2, blank, &d) && d.nerrors == 1,
        "blank in name: %s", d.last);
}

/* A rawfile as ngspice 39 writes it: an operating point plot first, then
 * the transient, with ngspice's names. */
static void test_ngspice_layout(int ascii) {
  diag d;
  diag_init(&d, stderr);
  const char *path = tmp(ascii ? "ng_multi_asc.raw" : "ng_multi_bin.raw");
  FILE *fp = fopen(path, "wb");
  CHECK(fp != NULL, "open %s", path);
  if (!fp) return;
  double op[3] = {1.0, 0.5, -1e-3};
  fprintf(fp,
          "Title: rc\nDate: Mon Dec 14 00:49:42  2026\nPlotname: Operating Point\n"
          "Flags: real\nNo. Variables: 3\nNo. Points: 1       \nVariables:\n"
          "\t0\tv(in)\tvoltage\n\t1\tv(out)\tvoltage\n\t2\ti(v1)\tcurrent\n%s",
          ascii ? "Values:\n" : "Binary:\n");
  if (ascii)
    fprintf(fp, " 0\t%.15e\n\t%.15e\n\t%.15e\n\n", op[0], op[1], op[2]);
  else
    fwrite(op, sizeof op[0], 3, fp);
  const char *names[] = {"time", "in", "v(x1.b)", "i(l.x1.l5)", "v1#branch", "l2#branch"};
  const char *types[] = {"time", "voltage", "voltage", "current", "current", "current"};
  fprintf(fp,
          "Title: rc\nDate: Mon Dec 14 00:49:42  2026\nPlotname: Transient Analysis\n"
          "Flags: real\nNo. Variables: 6\nNo. Points: 3       \nVariables:\n");
  for (int i = 0; i < 6; i++) fprintf(fp, "\t%d\t%s\t%s\n", i, names[i], types[i]);
  fputs(ascii ? "Values:\n" : "Binary:\n", fp);
  for (int k = 0; k < 3; k++) {
    double row[6];
    for (int i = 0; i < 6; i++) row[i] = k * 10 + i;
    if (ascii) {
      fprintf(fp, " %d\t%.15e\n", k, row[0]);
      for (int i = 1; i < 6; i++) fprintf(fp, "\t%.15e\n", row[i]);
      fputc('\n', fp);
    } else {
      fwrite(row, sizeof row[0], 6, fp);
    }
  }
  fclose(fp);
  raw_file *f = raw_read(path, &d);
  CHECK(f && f->npoints == 3 && f->nvars == 6 && strcmp(f->plotname, "Transient Analysis") == 0,
        "multi-plot (%s): transient plot chosen", ascii ? "ascii" : "binary");
  if (!f) return;
  CHECK(raw_at(f, 2, 5) == 25 && raw_at(f, 1, 0) == 10, "multi-plot values");
  struct {
    const char *q;
    int want;
  } q[] = {{"time", 0},       {"TIME", 0},           {"v(in)", 1},    {"in", 1},
           {"V(IN)", 1},      {"v(x1.b)", 2},        {"x1.b", 2},     {"i(x1.l5)", 3},
           {"i(l.x1.l5)", 3}, {"l.x1.l5#branch", 3}, {"i(v1)", 4},    {"v1#branch", 4},
           {"I(V1)", 4},      {"i(l2)", 5},          {"v(nope)", -1}, {"i(in)", -1},
           {"v(v1)", -1},     {"x1.l5", -1}};
  for (size_t i = 0; i < sizeof q / sizeof q[0]; i++)
    CHECK(raw_find(f, q[i].q) == q[i].want, "raw_find(%s) = %d, want %d", q[i].q,
          raw_find(f, q[i].q), q[i].want);
  raw_free(f);
  CHECK(d.nerrors == 0 && d.nwarnings == 0, "multi-plot: no diagnostics");
}

/* Window statistics on known waveforms over non-uniform grids. */
static void test_stats(void) {
  const long n = 20001;
  const double A = 3.0, F = 50.0, T = 4.0 / F; /* four whole periods */
  raw_file f = {0};
  char *names[2] = {"time", "v(s)"}, *types[2] = {"time", "voltage"};
  f.nvars = 2;
  f.npoints = n;
  f.names = names;
  f.types = types;
  f.data = malloc(sizeof(double) * 2 * (size_t)n);
  for (long k = 0; k < n; k++) {
    /* Monotone but uneven steps: dt/du = T (1 + 0.7 cos 6πu), h varies 5.7x. */
    double u = (double)k / (double)(n - 1);
    double t = T * (u + 0.7 * sin(2 * PI * 3.0 * u) / (2 * PI * 3.0));
    f.data[2 * k] = t;
    f.data[2 * k + 1] = A * sin(2 * PI * F * t);
  }
  f.data[0] = 0;
  f.data[2 * (n - 1)] = T;
  raw_stats s = raw_window_stats(&f, 1, 0, T);
  CHECK(fabs(s.avg) < 1e-6 * A, "sine avg %g", s.avg);
  CHECK(fabs(s.rms - A / sqrt(2.0)) < 1e-6 * A, "sine rms %.12g want %.12g", s.rms, A / sqrt(2.0));
  CHECK(s.max <= A && s.max > A * (1 - 1e-6) && s.min >= -A && s.min < -A * (1 - 1e-6),
        "sine min %g max %g", s.min, s.max);
  /* Three whole periods starting between grid points. */
  s = raw_window_stats(&f, 1, 0.123 / F, 3.123 / F);
  CHECK(fabs(s.avg) < 1e-6 * A && fabs(s.rms - A / sqrt(2.0)) < 1e-6 * A,
        "shifted window avg %g rms %.12g", s.avg, s.rms);
  /* A ramp: the trapezoid is exact, the window ends are interpolated. */
  for (long k = 0; k < n; k++) f.data[2 * k + 1] = 2.0 * f.data[2 * k] + 1.0;
  double a = 0.0123, b = 0.0678;
  s = raw_window_stats(&f, 1, a, b);
  CHECK(fabs(s.avg - (a + b + 1.0)) < 1e-12, "ramp avg %.15g", s.avg);
  CHECK(fabs(s.min - (2 * a + 1)) < 1e-12 && fabs(s.max - (2 * b + 1)) < 1e-12, "ramp min/max");
  /* A step with a repeated time point (how a switching edge is written). */
  double st[] = {0, 0, 1, 0, 1, 2, 2, 2};
  raw_file g = f;
  g.npoints = 4;
  g.data = st;
  s = raw_window_stats(&g, 1, 0, 2);
  CHECK(fabs(s.avg - 1.0) < 1e-15 && fabs(s.rms - sqrt(2.0)) < 1e-15 && s.max == 2 && s.min == 0,
        "step avg %g rms %g", s.avg, s.rms);
  CHECK(raw_value_at(&g, 1, 0.5) == 0 && raw_value_at(&g, 1, 1.5) == 2, "value_at step");
  free(f.data);
}

/* The files tests/rawfile_ngspice.sh loads into ngspice: 11 points, time
 * 0..1 ms, v(n1) = 0.5 k, i(v1) = -0.25 k, values ngspice prints exactly. */
static int emit(const char *dir) {
  diag d;
  diag_init(&d, stderr);
  char path[4][600];
  const char *file[4] = {"ipsim_bin.raw", "ipsim_ascii.raw", "ipsim.csv", "ipsim_partial.raw"};
  out_format fmt[4] = {OUT_RAW_BINARY, OUT_RAW_ASCII, OUT_CSV, OUT_RAW_BINARY};
  out_var vars[] = {{"time", "time"}, {"v(n1)", "voltage"}, {"i(v1)", "current"}};
  int rc = 0;
  for (int i = 0; i < 4; i++) {
    snprintf(path[i], sizeof path[i], "%s/%s", dir, file[i]);
    out_writer *w = out_open(path[i], fmt[i], "ipsim emit", "Transient Analysis", 3, vars, &d);
    if (!w) return 1;
    for (int k = 0; k <= 10; k++) {
      double v[3] = {k * 1e-4, 0.5 * k, -0.25 * k};
      rc |= out_point(w, v);
      if (i == 3 && k == 4) {
        /* Snapshot of a run in progress: 5 points flushed, then copy the
         * file as a reader would find it. */
        rc |= out_flush(w);
        size_t len;
        char *b = slurp(path[i], &len);
        char snap[620];
        snprintf(snap, sizeof snap, "%s/ipsim_snapshot.raw", dir);
        rc |= !b || spit(snap, b, len, "wb");
        free(b);
      }
    }
    rc |= out_close(w, &d);
  }
  return rc ? 1 : 0;
}

int main(int argc, char **argv) {
  if (argc == 3 && strcmp(argv[1], "--emit") == 0) return emit(argv[2]);
  const char *t = getenv("TMPDIR");
  snprintf(tmpdir, sizeof tmpdir, "%s/ipsim_test_output_XXXXXX", t && *t ? t : "/tmp");
  if (!mkdtemp(tmpdir)) {
    perror("mkdtemp");
    return 1;
  }
  test_roundtrip();
  test_csv();
  test_streaming(OUT_RAW_BINARY, "s_bin.raw");
  test_streaming(OUT_RAW_ASCII, "s_asc.raw");
  test_truncated();
  test_errors();
  test_ngspice_layout(0);
  test_ngspice_layout(1);
  test_stats();
  printf("%d passed, %d failed\n", npass, nfail);
  if (nfail == 0) {
    /* Leave the files behind on failure, for a look. */
    DIR *dir = opendir(tmpdir);
    for (struct dirent *e; dir && (e = readdir(dir));)
      if (e->d_name[0] != '.') remove(tmp(e->d_name));
    if (dir) closedir(dir);
    if (rmdir(tmpdir) != 0) fprintf(stderr, "note: could not remove %s\n", tmpdir);
  } else {
    fprintf(stderr, "files kept in %s\n", tmpdir);
  }
  return nfail ? 1 : 0;
}
