/* diag.c — formatting of errors and warnings (see diag.h). */
#include "diag.h"

#include <string.h>

void diag_init(diag *d, FILE *stream) {
  memset(d, 0, sizeof *d);
  d->stream = stream;
}

static void format_msg(char *buf, size_t n, const nl_loc *loc, const char *kind,
                       const char *fmt, va_list ap) {
  int k = 0;
  if (loc && loc->file) {
    if (loc->line > 0 && loc->col > 0)
      k = snprintf(buf, n, "%s:%d:%d: %s: ", loc->file, loc->line, loc->col, kind);
    else if (loc->line > 0)
      k = snprintf(buf, n, "%s:%d: %s: ", loc->file, loc->line, kind);
    else
      k = snprintf(buf, n, "%s: %s: ", loc->file, kind);
  } else {
    k = snprintf(buf, n, "ipsim: %s: ", kind);
  }
  if (k < 0) k = 0;
  if ((size_t)k < n) vsnprintf(buf + k, n - (size_t)k, fmt, ap);
}

int diag_verror(diag *d, const nl_loc *loc, const char *fmt, va_list ap) {
  format_msg(d->last, sizeof d->last, loc, "error", fmt, ap);
  d->nerrors++;
  if (d->stream) fprintf(d->stream, "%s\n", d->last);
  return -1;
}

int diag_error(diag *d, const nl_loc *loc, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  diag_verror(d, loc, fmt, ap);
  va_end(ap);
  return -1;
}

void diag_warn(diag *d, const nl_loc *loc, const char *fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  format_msg(buf, sizeof buf, loc, "warning", fmt, ap);
  va_end(ap);
  d->nwarnings++;
  if (d->stream && !d->quiet) fprintf(d->stream, "%s\n", buf);
}
