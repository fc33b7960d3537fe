/* out_csv.c — the CSV backend: one header line of vector names, one row per
 * time point.
 *
 * Values are printed with %.17g: 17 significant digits is the shortest width
 * that round-trips every double, so a CSV is as exact as a binary rawfile and
 * a waveform compared after a CSV export differs from the solver's only where
 * the solver differs.  The price is longer lines than %.12g; CSV is the
 * interchange format, not the bulk one, so exactness wins.
 *
 * The header is written for the readers engineers use: numpy's
 * genfromtxt(names=True) treats '#' as a comment and splits at every comma
 * (it does not honour quotes), so a header holding "i(n1#a)" or a quoted
 * "v(a,b)" shifts every later column.  Names are therefore written with no
 * '#', ',' or '"': an element's internal unknown "n1#a" becomes "n1.a" (a
 * name no netlist can give: element names are not hierarchy levels), and a
 * difference "v(a,b)" becomes "v(a)-v(b)".  The rawfile keeps ngspice's
 * names; out_csv_name() is the one place that maps them.
 */
#include "out.h"

#include <stdio.h>
#include <string.h>

int out_csv_name(const char *name, char *buf, size_t n) {
  size_t o = 0;
  const char *comma = strchr(name, ',');
  size_t len = strlen(name);
  char tmp[1024];
  if (comma && (name[0] == 'v' || name[0] == 'V') && name[1] == '(' && len > 0 && name[len - 1] == ')') {
    /* v(a,b) -> v(a)-v(b) */
    snprintf(tmp, sizeof tmp, "%.*s)-%c(%.*s", (int)(comma - name), name, name[0],
             (int)(len - (size_t)(comma - name) - 1), comma + 1);
    name = tmp;
  }
  for (const char *p = name; *p; p++) {
    char c = *p == '#' ? '.' : *p == ',' ? ';' : *p == '"' ? '\'' : *p;
    if (o + 1 < n) buf[o++] = c;
  }
  if (n) buf[o < n ? o : n - 1] = 0;
  return o + 1 <= n ? 0 : -1;
}

int out_csv_header(FILE *fp, int nvars, const out_var *vars) {
  char buf[1100];
  for (int i = 0; i < nvars; i++) {
    if (i > 0 && fputc(',', fp) == EOF) return -1;
    out_csv_name(vars[i].name, buf, sizeof buf);
    if (fputs(buf, fp) == EOF) return -1;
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
  char buf[1100];
  out_csv_name(vars[0].name, buf, sizeof buf);
  if (fputs(buf, fp) == EOF) return -1;
  for (int i = 1; i < nvars; i++) {
    out_csv_name(vars[i].name, buf, sizeof buf); /* numpy-safe, as the real header */
    if (fprintf(fp, ",re(%s),im(%s)", buf, buf) < 0) return -1;
  }
  return fputc('\n', fp) == EOF ? -1 : 0;
}

int out_csv_point_complex(FILE *fp, int nvars, const double *values) {
  if (fprintf(fp, "%.17g", values[0]) < 0) return -1;
  for (int i = 1; i < nvars; i++)
    if (fprintf(fp, ",%.17g,%.17g", values[2 * i], values[2 * i + 1]) < 0) return -1;
  return fputc('\n', fp) == EOF ? -1 : 0;
}
