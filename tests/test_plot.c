/* test_plot.c — the cairo plotter (src/output/plot.c): a PNG of the right
 * size (read back by cairo's own PNG reader), a mean +- std band only where
 * the file has mean()/std(), the curve where the data puts it; an SVG whose
 * axes carry quantity and unit (its <desc>, as the labels are drawn: the
 * glyphs themselves are outlines) with an SI prefix; a PDF; --signals split
 * at the commas outside brackets; the errors. */
#include <cairo.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/units.h"
#include "check.h"
#include "output/out.h"
#include "output/plot.h"

static char *slurp(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  rewind(f);
  char *b = malloc((size_t)n + 1);
  if (b && fread(b, 1, (size_t)n, f) != (size_t)n) n = 0;
  fclose(f);
  if (b) b[n] = 0;
  return b;
}

/* pixels close to the curve colour (31, 119, 180) / the band tint over white */
static int is_curve(const unsigned char *p) { /* cairo RGB24: B G R x in memory (little endian) */
  return abs(p[2] - 31) < 12 && abs(p[1] - 119) < 12 && abs(p[0] - 180) < 12;
}
static int is_tint(const unsigned char *p) {
  return abs(p[2] - 192) <= 6 && abs(p[1] - 217) <= 6 && abs(p[0] - 234) <= 6;
}

int main(void) {
  char dir[] = "/tmp/ipsim_test_plot.XXXXXX";
  if (!mkdtemp(dir)) return 1;
  char raw[600], png[600], svg[600], pdf[600], raw2[600];
  snprintf(raw, sizeof raw, "%s/s.raw", dir);
  snprintf(raw2, sizeof raw2, "%s/m.raw", dir);
  snprintf(png, sizeof png, "%s/s.png", dir);
  snprintf(svg, sizeof svg, "%s/s.svg", dir);
  snprintf(pdf, sizeof pdf, "%s/s.pdf", dir);
  diag d;
  diag_init(&d, stderr);
  out_var vars[4] = {{"time", "time"}, {"mean(v(x))", "voltage"}, {"std(v(x))", "voltage"}, {"v(y)", "voltage"}};
  out_writer *w = out_open(raw, OUT_RAW_BINARY, "t", "Transient Analysis", 4, vars, &d);
  for (int p = 0; w && p <= 100; p++) {
    double t = p * 0.01, row[4] = {t, sin(6.283 * t), 0.1 + 0.1 * t, p < 50 ? 0.0 : 1.0};
    out_point(w, row);
  }
  CHECK(w && out_close(w, &d) == 0, "rawfile written");
  /* a machine's torque (~720 kN·m), a difference voltage, a slip, 0.2 s */
  out_var mv[4] = {{"time", "time"}, {"@x1.nm[te]", "signal"}, {"v(a,b)", "voltage"}, {"@x1.nm[slip]", "signal"}};
  w = out_open(raw2, OUT_RAW_BINARY, "m", "Transient Analysis", 4, mv, &d);
  for (int p = 0; w && p <= 200; p++) {
    double t = p * 1e-3, row[4] = {t, 7.2e5 * (1 - exp(-t / 0.03)), 4000 * sin(377 * t), 0.004 + 0.001 * t};
    out_point(w, row);
  }
  CHECK(w && out_close(w, &d) == 0, "machine rawfile written");

  /* --signals: commas inside () and [] belong to the name */
  char list[] = " v(a,b), i(l1) ,@x1.nm[te],v(c)";
  char *item[8];
  int n = plot_split_signals(list, item, 8);
  CHECK(n == 4 && !strcmp(item[0], "v(a,b)") && !strcmp(item[1], "i(l1)") && !strcmp(item[2], "@x1.nm[te]") &&
            !strcmp(item[3], "v(c)"),
        "split v(a,b),i(l1),@x1.nm[te],v(c): %d items", n);
  char bad1[] = "v(a,b";
  CHECK(plot_split_signals(bad1, item, 8) < 0, "unbalanced parenthesis is an error");

  /* units from the element tables */
  const char *q = NULL, *u = NULL;
  CHECK(an_vector_unit("@x1.nm[te]", &q, &u) && !strcmp(q, "torque") && !strcmp(u, "N·m"), "te: torque N·m");
  CHECK(an_vector_unit("mean(v(x))", &q, &u) && !strcmp(u, "V"), "mean(v(x)): V");
  CHECK(an_vector_unit("diff.i(l1)", &q, &u) && !strcmp(u, "A"), "diff.i(l1): A");
  CHECK(an_vector_unit("@p1[thrust]", &q, &u) && !strcmp(u, "N"), "thrust: N");
  CHECK(!an_vector_unit("@x[nosuch]", &q, &u), "unknown signal: no unit");

  const char *files[1] = {raw};
  CHECK(plot_rawfiles(png, "v(x), v(y)", 1, files, NULL, &d) == 0, "plot");
  cairo_surface_t *img = cairo_image_surface_create_from_png(png);
  int W = cairo_image_surface_get_width(img), H = cairo_image_surface_get_height(img);
  /* 720 pt x (8 + 2 panels of 17 + 150 + 17 + 20 + 4) pt at 2 px/pt */
  CHECK(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS && W == 1440 && H == 800, "PNG size %dx%d", W, H);
  if (cairo_surface_status(img) == CAIRO_STATUS_SUCCESS) {
    cairo_surface_flush(img);
    const unsigned char *px = cairo_image_surface_get_data(img);
    int stride = cairo_image_surface_get_stride(img);
    /* panel k's plot area: y from (8 + k 184 + 17) to + 150 pt */
    long curve[2] = {0, 0}, tint[2] = {0, 0};
    for (int k = 0; k < 2; k++)
      for (int y = 2 * (8 + k * 184 + 17); y < 2 * (8 + k * 184 + 167); y++)
        for (int x = 0; x < W; x++) {
          const unsigned char *c = px + (size_t)y * stride + 4 * x;
          curve[k] += is_curve(c);
          tint[k] += is_tint(c);
        }
    CHECK(curve[0] > 1500 && curve[1] > 1500, "curves drawn: %ld, %ld px", curve[0], curve[1]);
    CHECK(tint[0] > 20000 && tint[1] < 300, "band only for mean/std (anti-aliased edges aside): %ld, %ld px", tint[0], tint[1]);
    /* v(y) steps 0 -> 1 at t = 0.5: left of the step the curve lies lower */
    int ylo = 0, yhi = 0, x_l = 2 * (74 + 632 / 4), x_r = 2 * (74 + 3 * 632 / 4);
    for (int y = 2 * (8 + 184 + 17); y < 2 * (8 + 184 + 167); y++) {
      if (is_curve(px + (size_t)y * stride + 4 * x_l) && !ylo) ylo = y;
      if (is_curve(px + (size_t)y * stride + 4 * x_r) && !yhi) yhi = y;
    }
    CHECK(ylo > yhi + 200, "step: left curve at y=%d, right at y=%d", ylo, yhi);
  }
  cairo_surface_destroy(img);

  /* SVG with units: torque in kN·m, v(a,b) in kV, slip dimensionless with
   * ×10⁻³, time in ms; the title in <title> */
  const char *mfiles[1] = {raw2};
  plot_opts po = {0, 0, "Drive & <rail> torque", NULL, an_vector_unit, NULL};
  CHECK(plot_rawfiles(svg, "@x1.nm[te],v(a,b),@x1.nm[slip]", 1, mfiles, &po, &d) == 0, "SVG plot");
  char *s = slurp(svg);
  CHECK(s && !strncmp(s, "<?xml", 5) && strstr(s, "<svg") && strstr(s, "</svg>"), "an SVG document");
  CHECK(s && strstr(s, "<title>Drive &amp; &lt;rail&gt; torque</title>"), "title, XML-escaped");
  CHECK(s && strstr(s, "panel 1: @x1.nm[te]; y axis: torque (kN·m); x axis: time (ms)"), "torque axis in kN·m");
  CHECK(s && strstr(s, "panel 2: v(a,b); y axis: voltage (kV)"), "v(a,b) axis in kV");
  CHECK(s && strstr(s, "panel 3: @x1.nm[slip]; y axis: slip (×10⁻³)"), "slip axis x10^-3: %s",
        s && strstr(s, "panel 3") ? strstr(s, "panel 3") : "");
  CHECK(s && strstr(s, "glyph"), "text drawn as glyphs");
  free(s);
  /* --plot-ylabels: a shaft speed node, prefixes on the given unit */
  po.ylabels = ",shaft power (W),";
  CHECK(plot_rawfiles(svg, "@x1.nm[te],v(a,b),@x1.nm[slip]", 1, mfiles, &po, &d) == 0, "SVG with ylabels");
  s = slurp(svg);
  CHECK(s && strstr(s, "panel 2: v(a,b); y axis: shaft power (kW)") && strstr(s, "y axis: torque (kN·m)"),
        "a given label keeps the prefix logic, the empty ones stay automatic");
  free(s);
  po.ylabels = "a,b";
  CHECK(plot_rawfiles(svg, "@x1.nm[te],v(a,b),@x1.nm[slip]", 1, mfiles, &po, &d) != 0, "2 ylabels for 3 signals");
  po.ylabels = NULL;
  CHECK(plot_rawfiles(pdf, "@x1.nm[te]", 1, mfiles, &po, &d) == 0, "PDF plot");
  s = slurp(pdf);
  CHECK(s && !strncmp(s, "%PDF-", 5), "a PDF document");
  free(s);
  /* no --signals: a file with at most 8 vectors is drawn whole */
  CHECK(plot_rawfiles(png, NULL, 1, mfiles, &po, &d) == 0, "every vector of a small file");

  CHECK(plot_rawfiles(png, "v(nothere)", 1, files, NULL, &d) != 0, "unknown signal is an error");
  /* v(a,b) that the file does not hold: v(a) - v(b) when it has both.  s.raw
   * has v(y) only, m.raw v(a,b) itself */
  CHECK(plot_rawfiles(png, "v(x,y)", 1, files, NULL, &d) != 0, "v(x,y) without v(x) is an error");
  char raw3[600];
  snprintf(raw3, sizeof raw3, "%s/ab.raw", dir);
  out_var av[3] = {{"time", "time"}, {"v(a)", "voltage"}, {"v(b)", "voltage"}};
  w = out_open(raw3, OUT_RAW_BINARY, "ab", "Transient Analysis", 3, av, &d);
  for (int p = 0; w && p <= 10; p++) {
    double row[3] = {p * 0.1, 5.0 + p, 5.0};
    out_point(w, row);
  }
  CHECK(w && out_close(w, &d) == 0, "v(a), v(b) rawfile");
  const char *abf[1] = {raw3};
  CHECK(plot_rawfiles(svg, "v(a,b)", 1, abf, &po, &d) == 0, "v(a,b) from v(a) and v(b)");
  s = slurp(svg);
  /* v(a,b) runs 0 .. 10 V: a volt axis without prefix (v(a) alone would be 5 .. 15) */
  CHECK(s && strstr(s, "panel 1: v(a,b); y axis: voltage (V); x axis: time (s); data 0 to 10"),
        "derived v(a,b) panel: %s", s && strstr(s, "panel 1") ? strstr(s, "panel 1") : "");
  free(s);
  char bmp[600];
  snprintf(bmp, sizeof bmp, "%s/s.bmp", dir);
  CHECK(plot_rawfiles(bmp, "v(y)", 1, files, NULL, &d) != 0, "unknown extension is an error");
  /* a window on the step's second half: v(y) is 1 there, one flat row */
  plot_opts pw = {0.6, 0.9, "title", "run", NULL, NULL};
  CHECK(plot_rawfiles(png, "v(y)", 1, files, &pw, &d) == 0, "plot with window, title, label");
  plot_opts bad = {0, 0, NULL, "a,b", NULL, NULL};
  CHECK(plot_rawfiles(png, "v(y)", 1, files, &bad, &d) != 0, "two labels for one file is an error");
  plot_release_caches(); /* for LeakSanitizer */
  char cmd[700];
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  if (system(cmd)) return 1;
  return CHECK_SUMMARY();
}
