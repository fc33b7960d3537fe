/* test_plot.c — the PNG plotter: a valid PNG (signature, chunk CRCs,
 * stored deflate blocks, Adler-32, checked here by an independent reader),
 * the right size, a mean +- std band only where the file has mean()/std(),
 * and the curve where the data puts it. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "output/out.h"
#include "output/plot.h"

static uint32_t be(const unsigned char *p) {
  return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static uint32_t crc32_bitwise(const unsigned char *p, size_t n) {
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < n; i++) {
    c ^= p[i];
    for (int k = 0; k < 8; k++) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1)));
  }
  return ~c;
}

/* read back: returns RGB pixels, sets w, h */
static unsigned char *read_png(const char *path, int *w, int *h) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  rewind(f);
  unsigned char *b = malloc((size_t)n);
  if (!b || fread(b, 1, (size_t)n, f) != (size_t)n) return NULL;
  fclose(f);
  CHECK(!memcmp(b, "\x89PNG\r\n\x1a\n", 8), "PNG signature");
  unsigned char *z = NULL, *px = NULL;
  size_t zn = 0;
  for (long i = 8; i + 12 <= n;) {
    uint32_t len = be(b + i);
    CHECK(crc32_bitwise(b + i + 4, len + 4) == be(b + i + 8 + len), "chunk %.4s CRC", b + i + 4);
    if (!memcmp(b + i + 4, "IHDR", 4)) {
      *w = (int)be(b + i + 8), *h = (int)be(b + i + 12);
      CHECK(b[i + 16] == 8 && b[i + 17] == 2, "8-bit RGB");
    } else if (!memcmp(b + i + 4, "IDAT", 4)) {
      z = b + i + 8, zn = len;
    }
    i += 12 + len;
  }
  CHECK(z && zn > 6 && z[0] == 0x78 && ((z[0] << 8) | z[1]) % 31 == 0, "zlib header");
  size_t row = (size_t)*w * 3 + 1, raw = row * (size_t)*h, o = 0, k = 2;
  unsigned char *data = malloc(raw);
  int last = 0;
  while (data && !last && k + 5 <= zn) { /* stored blocks only */
    last = z[k] & 1;
    CHECK((z[k] & 6) == 0, "stored block");
    size_t len = z[k + 1] | (size_t)z[k + 2] << 8, nlen = z[k + 3] | (size_t)z[k + 4] << 8;
    CHECK((len ^ nlen) == 0xffff, "LEN/NLEN");
    if (o + len > raw) break;
    memcpy(data + o, z + k + 5, len);
    o += len, k += 5 + len;
  }
  CHECK(o == raw, "inflated %zu bytes, want %zu", o, raw);
  uint32_t a = 1, s = 0;
  for (size_t i = 0; i < o; i++) a = (a + data[i]) % 65521, s = (s + a) % 65521;
  CHECK(k + 4 <= zn && be(z + k) == (s << 16 | a), "Adler-32");
  px = malloc((size_t)*w * *h * 3);
  for (int y = 0; px && y < *h; y++) {
    CHECK(data[y * row] == 0 || y > 0, "filter type 0");
    memcpy(px + (size_t)y * *w * 3, data + y * row + 1, (size_t)*w * 3);
  }
  free(data);
  free(b);
  return px;
}

int main(void) {
  char dir[] = "/tmp/ipsim_test_plot.XXXXXX";
  if (!mkdtemp(dir)) return 1;
  char raw[600], png[600];
  snprintf(raw, sizeof raw, "%s/s.raw", dir);
  snprintf(png, sizeof png, "%s/s.png", dir);
  diag d;
  diag_init(&d, stderr);
  out_var vars[4] = {{"time", "time"}, {"mean(v(x))", "voltage"}, {"std(v(x))", "voltage"}, {"v(y)", "voltage"}};
  out_writer *w = out_open(raw, OUT_RAW_BINARY, "t", "Transient Analysis", 4, vars, &d);
  for (int p = 0; w && p <= 100; p++) {
    double t = p * 0.01, row[4] = {t, sin(6.283 * t), 0.1 + 0.1 * t, p < 50 ? 0.0 : 1.0};
    out_point(w, row);
  }
  CHECK(w && out_close(w, &d) == 0, "rawfile written");
  const char *files[1] = {raw};
  CHECK(plot_rawfiles(png, "v(x), v(y)", 1, files, NULL, &d) == 0, "plot");
  int W = 0, H = 0;
  unsigned char *px = read_png(png, &W, &H);
  CHECK(px && W == 960 && H == 10 + 2 * 260 + 30, "size %dx%d", W, H);
  if (px) {
    /* pure curve colour and band tint (blue at 28% over white) per panel */
    long curve[2] = {0, 0}, tint[2] = {0, 0};
    for (int y = 0; y < H; y++)
      for (int x = 0; x < W; x++) {
        const unsigned char *c = px + ((size_t)y * W + x) * 3;
        int panel = (y - 10) / 260;
        if (panel < 0 || panel > 1) continue;
        if (c[0] == 31 && c[1] == 119 && c[2] == 180) curve[panel]++;
        if (abs(c[0] - 192) <= 3 && abs(c[1] - 217) <= 3 && abs(c[2] - 234) <= 3) tint[panel]++;
      }
    CHECK(curve[0] > 800 && curve[1] > 800, "curves drawn: %ld, %ld px", curve[0], curve[1]);
    CHECK(tint[0] > 10000 && tint[1] == 0, "band only for mean/std: %ld, %ld px", tint[0], tint[1]);
    /* v(y) steps 0 -> 1 at t = 0.5: the left half of panel 2's curve lies
     * below the right half */
    int ylo = 0, yhi = 0;
    for (int y = 270; y < 540; y++) {
      const unsigned char *l = px + ((size_t)y * W + 300) * 3, *r = px + ((size_t)y * W + 800) * 3;
      if (l[0] == 31 && l[2] == 180 && !ylo) ylo = y;
      if (r[0] == 31 && r[2] == 180 && !yhi) yhi = y;
    }
    CHECK(ylo > yhi + 100, "step: left curve at y=%d, right at y=%d", ylo, yhi);
  }
  free(px);
  CHECK(plot_rawfiles(png, "v(nothere)", 1, files, NULL, &d) != 0, "unknown signal is an error");
  /* a window on the step's second half, a title, a label: v(y) is 1 there,
   * so its curve is one horizontal row (the y axis fits the window) */
  plot_opts po = {0.6, 0.9, "title", "run"};
  CHECK(plot_rawfiles(png, "v(y)", 1, files, &po, &d) == 0, "plot with window, title, label");
  px = read_png(png, &W, &H);
  CHECK(px && W == 960 && H == 10 + 30 + 260 + 30, "size with a title %dx%d", W, H);
  if (px) {
    int rows = 0;
    for (int y = 40; y < H - 30; y++) {
      int n = 0;
      for (int x = 200; x < 900; x++) {
        const unsigned char *c = px + ((size_t)y * W + x) * 3;
        n += c[0] == 31 && c[1] == 119 && c[2] == 180;
      }
      rows += n > 600; /* a row the curve crosses from end to end */
    }
    CHECK(rows == 2, "a flat 2-px curve across the window: %d rows", rows);
  }
  free(px);
  plot_opts bad = {0, 0, NULL, "a,b"};
  CHECK(plot_rawfiles(png, "v(y)", 1, files, &bad, &d) != 0, "two labels for one file is an error");
  char cmd[700];
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  if (system(cmd)) return 1;
  return CHECK_SUMMARY();
}
