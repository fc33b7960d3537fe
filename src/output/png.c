/* png.c — PNG (ISO/IEC 15948) with the image data in stored ("no
 * compression") deflate blocks: a zlib stream of blocks of at most 65535
 * bytes, each with a 5-byte header, and the Adler-32 of the data; every
 * chunk ends with its CRC-32.  Plots are mostly white, so the files are
 * larger than zlib's (about 3 bytes a pixel) but need no library. */
#include "png.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint32_t crc_table[256];

static void crc_init(void) {
  for (uint32_t n = 0; n < 256; n++) {
    uint32_t c = n;
    for (int k = 0; k < 8; k++) c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
    crc_table[n] = c;
  }
}

static uint32_t crc(uint32_t c, const unsigned char *p, size_t n) {
  for (size_t i = 0; i < n; i++) c = crc_table[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return c;
}

static void be32(unsigned char *p, uint32_t v) {
  p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16);
  p[2] = (unsigned char)(v >> 8), p[3] = (unsigned char)v;
}

static int chunk(FILE *f, const char *type, const unsigned char *data, size_t n) {
  unsigned char h[8];
  be32(h, (uint32_t)n);
  memcpy(h + 4, type, 4);
  uint32_t c = crc(0xffffffffu, h + 4, 4);
  c = crc(c, data, n) ^ 0xffffffffu;
  unsigned char t[4];
  be32(t, c);
  return fwrite(h, 1, 8, f) != 8 || (n && fwrite(data, 1, n, f) != n) || fwrite(t, 1, 4, f) != 4 ? -1 : 0;
}

int png_write(const char *path, int w, int h, const unsigned char *rgb) {
  if (!crc_table[1]) crc_init();
  size_t row = (size_t)w * 3 + 1, raw = row * (size_t)h;
  size_t nblk = raw / 65535 + 1, zn = 2 + raw + 5 * nblk + 4;
  unsigned char *z = malloc(zn);
  if (!z) return -1;
  size_t o = 0;
  z[o++] = 0x78; /* deflate, 32K window */
  z[o++] = 0x01; /* no preset dictionary, fastest; (0x78 0x01) % 31 == 0 */
  uint32_t a = 1, b = 0;
  size_t left = 0;
  for (size_t i = 0; i < raw; i++) {
    if (!left) { /* a new stored block */
      left = raw - i < 65535 ? raw - i : 65535;
      z[o++] = raw - i <= 65535; /* BFINAL on the last, BTYPE 00 */
      z[o++] = (unsigned char)left, z[o++] = (unsigned char)(left >> 8);
      z[o++] = (unsigned char)~left, z[o++] = (unsigned char)(~left >> 8);
    }
    size_t y = i / row, x = i % row;
    unsigned char v = x == 0 ? 0 : rgb[y * (size_t)w * 3 + x - 1]; /* filter 0 = none */
    z[o++] = v;
    a = (a + v) % 65521;
    b = (b + a) % 65521;
    left--;
  }
  be32(z + o, (b << 16) | a);
  o += 4;
  FILE *f = fopen(path, "wb");
  int rc = -1;
  if (f) {
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    unsigned char ih[13];
    be32(ih, (uint32_t)w);
    be32(ih + 4, (uint32_t)h);
    ih[8] = 8, ih[9] = 2, ih[10] = 0, ih[11] = 0, ih[12] = 0; /* 8-bit RGB */
    rc = fwrite(sig, 1, 8, f) != 8 || chunk(f, "IHDR", ih, 13) || chunk(f, "IDAT", z, o) ||
                 chunk(f, "IEND", NULL, 0)
             ? -1
             : 0;
    if (fclose(f)) rc = -1;
  }
  free(z);
  return rc;
}
