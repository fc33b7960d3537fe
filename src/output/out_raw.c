/* out_raw.c — the SPICE3 rawfile backend: header, points, in-place patch of
 * the point count.
 *
 * The layout is the one ngspice 39 writes with `-r` (outitf.c), so ngspice's
 * `load` and Python's spicelib read our files as their own:
 *
 *   Title: <title>
 *   Date: Mon Dec 14 00:49:26  2026
 *   Plotname: Transient Analysis
 *   Flags: real
 *   No. Variables: 3
 *   No. Points: 373<padding>
 *   Variables:
 *   \t0\ttime\ttime
 *   \t1\tv(out)\tvoltage
 *   Binary:                      (or "Values:")
 *   <npoints x nvars native doubles, time first>
 *
 * ASCII points are "<index>\t\t<v0>\n" then "\t<vk>\n" per further variable,
 * as ngspice streams them.  ngspice prints 16 significant digits (%.15e); we
 * print 17 (%.16e) so that an ASCII file round-trips doubles exactly, which
 * costs one character per value and changes nothing for any reader.
 *
 * No "Command:" line, although ngspice >= 44 writes one and spicelib uses it
 * to guess the dialect: ngspice 39's `load` runs the text of a Command: line
 * as a front-end command (checked: "Command: echo hi" prints hi; before
 * Plotname it also says "misplaced Command: line").  So spicelib users pass
 * dialect='ngspice', as they must for ngspice 39's own files.
 *
 * Binary doubles are written in host byte order, as ngspice does; every host
 * ipsim targets is little-endian, which is what other readers assume.
 */
#include "out.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

/* Header lines end at '\n' and the reader stops at the first line that says
 * "Binary:", so a title must be one line; we flatten control characters
 * rather than refuse a deck whose title line is odd. */
static int put_line_field(FILE *fp, const char *key, const char *val) {
  if (fputs(key, fp) == EOF) return -1;
  for (const char *p = val ? val : ""; *p; p++) {
    int c = (unsigned char)*p < 0x20 ? ' ' : *p;
    if (fputc(c, fp) == EOF) return -1;
  }
  return fputc('\n', fp) == EOF ? -1 : 0;
}

/* flags "real" or "complex"; grid: the scale's "grid=3" (a logarithmic
 * frequency axis, as ngspice marks dec/oct sweeps) */
static int header(FILE *fp, int ascii, const char *title, const char *plotname, const char *flags,
                  int log_grid, int nvars, const out_var *vars, long *npoints_pos) {
  /* ngspice's datestring(): asctime's fields with two spaces before the year. */
  char date[64] = "";
  time_t now = time(NULL);
  struct tm tm;
  if (localtime_r(&now, &tm)) strftime(date, sizeof date, "%a %b %d %H:%M:%S  %Y", &tm);

  if (put_line_field(fp, "Title: ", title) < 0) return -1;
  if (put_line_field(fp, "Date: ", date) < 0) return -1;
  if (put_line_field(fp, "Plotname: ", plotname ? plotname : "Transient Analysis") < 0) return -1;
  if (fprintf(fp, "Flags: %s\nNo. Variables: %d\nNo. Points: ", flags, nvars) < 0) return -1;
  long pos = ftell(fp);
  if (pos < 0) return -1;
  *npoints_pos = pos;
  /* Placeholder "0" padded to the field width, so the file read right now is
   * a valid empty plot; out_raw_patch() rewrites exactly these bytes. */
  if (fprintf(fp, "%-*d\n", OUT_RAW_NPOINTS_WIDTH, 0) < 0) return -1;
  if (fputs("Variables:\n", fp) == EOF) return -1;
  for (int i = 0; i < nvars; i++)
    if (fprintf(fp, "\t%d\t%s\t%s%s\n", i, vars[i].name, vars[i].type,
                i == 0 && log_grid ? "\tgrid=3" : "") < 0)
      return -1;
  return fputs(ascii ? "Values:\n" : "Binary:\n", fp) == EOF ? -1 : 0;
}

int out_raw_header(FILE *fp, int ascii, const char *title, const char *plotname, int nvars,
                   const out_var *vars, long *npoints_pos) {
  return header(fp, ascii, title, plotname, "real", 0, nvars, vars, npoints_pos);
}

/* ngspice's AC plot: "Flags: complex", every vector (the frequency scale
 * too) written as re, im; its ASCII points are " <index>\t<re>,<im>" then
 * "\t<re>,<im>" per further vector. */
int out_raw_header_complex(FILE *fp, int ascii, const char *title, const char *plotname,
                           int log_grid, int nvars, const out_var *vars, long *npoints_pos) {
  return header(fp, ascii, title, plotname, "complex", log_grid, nvars, vars, npoints_pos);
}

int out_raw_point_complex(FILE *fp, int ascii, long index, int nvars, const double *values) {
  if (!ascii)
    return fwrite(values, sizeof *values, 2 * (size_t)nvars, fp) == 2 * (size_t)nvars ? 0 : -1;
  for (int i = 0; i < nvars; i++)
    if ((i ? fprintf(fp, "\t%.16e,%.16e\n", values[2 * i], values[2 * i + 1])
           : fprintf(fp, "%ld\t\t%.16e,%.16e\n", index, values[0], values[1])) < 0)
      return -1;
  return 0;
}

int out_raw_point(FILE *fp, int ascii, long index, int nvars, const double *values) {
  if (!ascii) return fwrite(values, sizeof *values, (size_t)nvars, fp) == (size_t)nvars ? 0 : -1;
  if (fprintf(fp, "%ld\t\t%.16e\n", index, values[0]) < 0) return -1;
  for (int i = 1; i < nvars; i++)
    if (fprintf(fp, "\t%.16e\n", values[i]) < 0) return -1;
  return 0;
}

int out_raw_patch(FILE *fp, long npoints_pos, long npoints) {
  if (fseek(fp, npoints_pos, SEEK_SET) != 0) return -1;
  /* Exactly OUT_RAW_NPOINTS_WIDTH characters, so the newline after the
   * field and everything behind it stay where they are. */
  if (fprintf(fp, "%-*ld", OUT_RAW_NPOINTS_WIDTH, npoints) != OUT_RAW_NPOINTS_WIDTH) return -1;
  return fseek(fp, 0, SEEK_END) != 0 ? -1 : 0;
}
