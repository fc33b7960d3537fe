/* test_measure.c — .meas and .four on synthetic solution streams with exact answers:
 * points of irregular spacing (as an integrator's accepted steps come), an event's two
 * sides at one time, and ngspice's Fourier grid on waveforms with known harmonics. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/measure.h"
#include "check.h"

#define PI 3.14159265358979323846

static int close_to(double a, double b, double tol) { return fabs(a - b) <= tol; }

/* run the lines over x(t) = f(t) at the given times; results by name */
typedef double (*wave_fn)(double t);

static void feed(an_meas_set *s, const double *t, int n, wave_fn f, wave_fn g) {
  for (int i = 0; i < n; i++) {
    double v[8] = {0};
    for (int j = 0; j < s->nvar; j++) v[j] = !strcmp(s->var[j], "v(y)") ? g(t[i]) : f(t[i]);
    an_meas_point(s, t[i], v);
  }
}

static double ramp(double t) { return t; }
static double two(double t) { (void)t; return 2; }

/* times 0 .. 1, irregular (a step that grows and shrinks, as BDF steps do) */
static int irregular(double *t, int max, double hmax) {
  int n = 0;
  double x = 0, h = 1e-3;
  while (x < 1 && n < max - 1) {
    t[n++] = x;
    x += h;
    h = (n % 7 < 3) ? h * 1.7 : h * 0.7; /* grows on balance, to at most hmax */
    if (h > hmax) h = hmax;
  }
  t[n++] = 1;
  return n;
}

static void test_linear(void) {
  static double t[4000];
  int n = irregular(t, 4000, 0.01);
  an_meas_set s;
  memset(&s, 0, sizeof s);
  diag d;
  diag_init(&d, NULL);
  const char *lines[] = {
      "tran a avg v(x) from=0.2 to=0.7",     /* 0.45: the trapezoid is exact on a line */
      "tran b integ v(x) from=0.1 to=0.5",   /* 0.12 */
      "tran c when v(x)=0.3",                /* 0.3 */
      "tran e find v(x) at=0.4567",          /* 0.4567, between two points */
      "tran f max v(x) from=0.25 to=0.75",   /* 0.75 at the window's end */
      "tran g pp v(x)",                      /* 1 */
      "tran h deriv v(x) at=0.5",            /* 1 */
      "tran k trig v(x) val=0.1 rise=1 targ v(y) val=0.6 rise=1", /* no: v(y) = 2 never rises */
      "tran m when v(x)=v(y) cross=1",       /* never (x < 2) */
      "tran p trig at=0.2 targ v(x) val=0.9 rise=1", /* 0.7 */
      "tran q min_at v(x) from=0.3 to=0.6",  /* 0.3 */
      "tran r rms v(x) from=0 to=1",         /* 1/sqrt(3), to the trapezoid's error */
  };
  for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++)
    CHECK(an_meas_add(&s, lines[i], NULL, &d) == 0, "%s: %s", lines[i], d.last);
  feed(&s, t, n, ramp, two);
  double v;
  CHECK(an_meas_value(&s, "a", &v) == 0 && close_to(v, 0.45, 1e-12), "avg %.15g", v);
  CHECK(an_meas_value(&s, "b", &v) == 0 && close_to(v, 0.12, 1e-12), "integ %.15g", v);
  CHECK(an_meas_value(&s, "c", &v) == 0 && close_to(v, 0.3, 1e-12), "when %.15g", v);
  CHECK(an_meas_value(&s, "e", &v) == 0 && close_to(v, 0.4567, 1e-12), "find at %.15g", v);
  CHECK(an_meas_value(&s, "f", &v) == 0 && close_to(v, 0.75, 1e-12), "max %.15g", v);
  CHECK(an_meas_value(&s, "g", &v) == 0 && close_to(v, 1, 1e-12), "pp %.15g", v);
  CHECK(an_meas_value(&s, "h", &v) == 0 && close_to(v, 1, 1e-9), "deriv %.15g", v);
  CHECK(an_meas_value(&s, "k", &v) != 0, "trig/targ that never happens: %g", v);
  CHECK(an_meas_value(&s, "m", &v) != 0, "when v(x)=v(y) never: %g", v);
  CHECK(an_meas_value(&s, "p", &v) == 0 && close_to(v, 0.7, 1e-12), "trig at %.15g", v);
  CHECK(an_meas_value(&s, "q", &v) == 0 && close_to(v, 0.3, 1e-12), "min_at %.15g", v);
  CHECK(an_meas_value(&s, "r", &v) == 0 && close_to(v, 1 / sqrt(3), 2e-4), "rms %.15g", v);
  /* the same set again after a reset: the same answers (a .step family reuses it) */
  an_meas_reset(&s);
  feed(&s, t, n, ramp, two);
  CHECK(an_meas_value(&s, "a", &v) == 0 && close_to(v, 0.45, 1e-12), "avg after reset %.15g", v);
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  int bad = an_meas_print(&s, f, &d);
  fclose(f);
  CHECK(bad == 1 && strstr(buf, "a                   =  4.500000e-01 from=  2.000000e-01 to=  7.000000e-01\n") &&
            strstr(buf, "k                   =  failed\n"),
        "ngspice's layout:\n%s", buf);
  free(buf);
  an_meas_free(&s);
}

/* A switching event: the same time twice, the value before and after it. */
static void test_event(void) {
  an_meas_set s;
  memset(&s, 0, sizeof s);
  diag d;
  diag_init(&d, NULL);
  CHECK(an_meas_add(&s, "tran a avg v(x)", NULL, &d) == 0, "%s", d.last);
  CHECK(an_meas_add(&s, "tran b when v(x)=0.5 rise=1", NULL, &d) == 0, "%s", d.last);
  CHECK(an_meas_add(&s, "tran c when v(x)=0.5 fall=last", NULL, &d) == 0, "%s", d.last);
  CHECK(an_meas_add(&s, "tran e avg v(x) from=0.25 to=0.75", NULL, &d) == 0, "%s", d.last);
  /* 0 on [0, 0.5), 1 on [0.5, 0.8), 0 after: the jumps written as two points each */
  const double t[] = {0, 0.2, 0.5, 0.5, 0.6, 0.8, 0.8, 1};
  const double x[] = {0, 0, 0, 1, 1, 1, 0, 0};
  for (int i = 0; i < 8; i++) an_meas_point(&s, t[i], &x[i]);
  double v;
  CHECK(an_meas_value(&s, "a", &v) == 0 && close_to(v, 0.3, 1e-12), "avg over the jumps %.15g", v);
  CHECK(an_meas_value(&s, "b", &v) == 0 && close_to(v, 0.5, 1e-12), "rise at the event %.15g", v);
  CHECK(an_meas_value(&s, "c", &v) == 0 && close_to(v, 0.8, 1e-12), "last fall %.15g", v);
  CHECK(an_meas_value(&s, "e", &v) == 0 && close_to(v, 0.5, 1e-12), "window avg %.15g", v);
  an_meas_free(&s);
}

static void test_parse_errors(void) {
  an_meas_set s;
  memset(&s, 0, sizeof s);
  diag d;
  diag_init(&d, NULL);
  CHECK(an_meas_add(&s, "tran x avg v(a) from=", NULL, &d) < 0 && strstr(d.last, "meas x: expected key=value"), "%s", d.last);
  CHECK(an_meas_add(&s, "tran x bogus v(a)", NULL, &d) < 0 && strstr(d.last, "unknown measurement"), "%s", d.last);
  CHECK(an_meas_add(&s, "tran x trig v(a) val=1 rise=0 targ v(a) val=2", NULL, &d) < 0 &&
            strstr(d.last, "count >= 1"), "%s", d.last);
  CHECK(an_meas_add(&s, "ac x max vdb(out)", NULL, &d) == 1, "ac skipped");
  CHECK(an_meas_add(&s, "tran x find par('v(a)*2') at=1m", NULL, &d) == 1, "par skipped");
  CHECK(s.n == 0, "nothing added: %d", s.n);
  /* param= of .param values arrives as a number (the front end evaluated it) */
  CHECK(an_meas_add(&s, "tran yadd param = 12", NULL, &d) == 0, "%s", d.last);
  CHECK(an_meas_add(&s, "tran z param = 'yadd*2'", NULL, &d) == 1, "param of a measurement skipped");
  double v = 0;
  CHECK(s.n == 1 && an_meas_value(&s, "yadd", &v) == 0 && v == 12, "param value %g", v);
  an_meas_free(&s);
}

/* ngspice's grid: 200 points of one period; a square wave's harmonics are 4/(pi k) for
 * odd k; the 120-degree block of a six-pulse line current has no triplen harmonics and
 * 2 sqrt(3)/(pi k) for k = 6m +- 1 */
static void test_fourier(void) {
  enum { N = 200, M = 240, H = 10 };
  double x[M], mag[H], ph[H];
  for (int i = 0; i < N; i++) x[i] = sin(2 * PI * i / N + 0.5) + 0.2 * sin(3 * 2 * PI * i / N);
  double thd = an_fourier(x, N, H, mag, ph);
  CHECK(close_to(mag[1], 1, 1e-12) && close_to(ph[1], 0.5 * 180 / PI, 1e-9) && close_to(mag[3], 0.2, 1e-12),
        "sines: %g %g %g", mag[1], ph[1], mag[3]);
  CHECK(close_to(thd, 20, 1e-9), "THD of 0.2 third harmonic: %g %%", thd);
  /* the block wave on 240 cells, its edges between cells (80 cells each way) */
  for (int i = 0; i < M; i++) {
    double a = (i + 0.5) * 360.0 / M;
    x[i] = (a > 30 && a < 150) ? 1 : (a > 210 && a < 330) ? -1 : 0;
  }
  an_fourier(x, M, H, mag, ph);
  double h1 = 2 * sqrt(3) / PI;
  CHECK(close_to(mag[1], h1, 1e-3 * h1) && close_to(mag[5], h1 / 5, 1e-2 * h1 / 5) &&
            close_to(mag[7], h1 / 7, 1e-2 * h1 / 7) && mag[3] < 1e-12 && mag[2] < 1e-12 &&
            mag[9] < 1e-12,
        "block: %g %g %g (%g %g)", mag[1], mag[5], mag[7], mag[3], mag[2]);
  /* .four through the stream: a sine over three periods, any spacing */
  an_four f;
  diag d;
  diag_init(&d, NULL);
  CHECK(an_four_parse(&f, "50 v(a)", 0.06, NULL, &d) == 0, "%s", d.last);
  /* steps up to 120 us: the linear interpolation onto the grid keeps the fifth within 0.3 % */
  static double t[8000];
  int n = irregular(t, 8000, 0.002);
  for (int i = 0; i < n; i++) {
    double tt = t[i] * 0.06, v = 3 * sin(2 * PI * 50 * tt) + 0.3 * sin(2 * PI * 250 * tt);
    an_four_point(&f, tt, &v);
  }
  char *buf = NULL;
  size_t len = 0;
  FILE *o = open_memstream(&buf, &len);
  double th = -1;
  an_four_print(&f, o, &th, &d);
  fclose(o);
  CHECK(close_to(th, 10, 0.05), "THD 10 %% (fifth at 0.1) from an irregular stream: %g", th);
  CHECK(buf && strstr(buf, "Fourier analysis for v(a):\n  No. Harmonics: 10, THD: "), "%s", buf);
  free(buf);
  an_four_free(&f);
  CHECK(an_four_parse(&f, "1k v(a)", 1e-4, NULL, &d) < 0 && strstr(d.last, "shorter than one period"), "%s", d.last);
}

int main(void) {
  test_linear();
  test_event();
  test_parse_errors();
  test_fourier();
  return CHECK_SUMMARY();
}
