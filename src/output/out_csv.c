/* out_csv.c — the CSV backend: one header line of vector names, one row per
 * time point.
 *
 * Values are printed with %.17g: 17 significant digits is the shortest width
 * that round-trips every double, so a CSV is as exact as a binary rawfile and
 * a waveform compared after a CSV export differs from the solver's only where
 * the solver differs.  The price is longer lines than %.12g; CSV is the
 * interchange format, not the bulk one, so exactness wins.
 */
#include "out.h"

#include <stdio.h>
#include <string.h>

/* RFC 4180 quoting, needed for names such as "v(a,b)"; plain names go out
 * unquoted so the header reads "time,v(n1),i(v1)". */
static int put_name(FILE *fp, const char *name) {
  if (!strpbrk(name, ",\"\r\n")) return fputs(name, fp) == EOF ? -1 : 0;
  if (fputc('"', fp) == EOF) return -1;
  for (const char *p = name; *p; p++) {
    if (*p == '"' && fputc('"', fp) == EOF) return -1;
    if (fputc(*p, fp) == EOF) return -1;
  }
  return fputc('"', fp) == EOF ? -1 : 0;
}

int out_csv_header(FILE *fp, int nvars, const out_var *vars) {
  for (int i = 0; i < nvars; i++) {
    if (i > 0 && fputc(',', fp) == EOF) return -1;
    if (put_name(fp, vars[i].name) < 0) return -1;
  }
  return fputc('\n', fp) == EOF ? -1 : 0;
}

int out_csv_point(FILE *fp, int nvars, const double *values) {
  for (int i = 0; i < nvars; i++)
    if (fprintf(fp, i ? ",%.17g" : "%.17g", values[i]) < 0) return -1;
  return fputc('\n', fp) == EOF ? -1 : 0;
}

/* A complex plot (.ac): the scale, then re(x) and im(x) of every vector. */
int out_csv_header_complex(FILE *fp, int nvars, const out_var *vars) {
  if (put_name(fp, vars[0].name) < 0) return -1;
  for (int i = 1; i < nvars; i++)
    for (int part = 0; part < 2; part++) {
      if (fputs(part ? ",\"im(" : ",\"re(", fp) == EOF) return -1;
      for (const char *p = vars[i].name; *p; p++)
        if ((*p == '"' && fputc('"', fp) == EOF) || fputc(*p, fp) == EOF) return -1;
      if (fputs(")\"", fp) == EOF) return -1;
    }
  return fputc('\n', fp) == EOF ? -1 : 0;
}

int out_csv_point_complex(FILE *fp, int nvars, const double *values) {
  if (fprintf(fp, "%.17g", values[0]) < 0) return -1;
  for (int i = 1; i < nvars; i++)
    if (fprintf(fp, ",%.17g,%.17g", values[2 * i], values[2 * i + 1]) < 0) return -1;
  return fputc('\n', fp) == EOF ? -1 : 0;
}
