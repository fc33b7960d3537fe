/* out.h — waveform output written as the run goes: SPICE3 rawfile (binary or
 * ASCII) and CSV.  A writer never holds the waveforms in memory; the point
 * count in the rawfile header is patched on out_flush() and out_close(), so a
 * run stopped by Ctrl-C leaves a valid file with every point written so far.
 * Write errors (disk full, unwritable path) are reported through diag. */
#ifndef IPSIM_OUT_H
#define IPSIM_OUT_H

#include <stddef.h>

#include "../util/diag.h"

typedef enum out_format { OUT_RAW_BINARY, OUT_RAW_ASCII, OUT_CSV } out_format;

typedef struct out_var {
  const char *name; /* "time", "v(n1)", "i(v1)" */
  const char *type; /* "time", "voltage", "current" (rawfile Variables: type) */
} out_var;

typedef struct out_writer out_writer;

/* Open path for writing.  vars[0] must be time.  Returns NULL on error. */
out_writer *out_open(const char *path, out_format fmt, const char *title,
                     const char *plotname, int nvars, const out_var *vars, diag *d);
/* A complex plot (ngspice's "AC Analysis"): vars[0] must be "frequency";
 * each point is 2*nvars doubles, re and im of every vector, the scale's im
 * 0.  log_grid: the scale is logarithmic (dec/oct sweep). */
out_writer *out_open_complex(const char *path, out_format fmt, const char *title,
                             const char *plotname, int log_grid, int nvars, const out_var *vars,
                             diag *d);
/* Append one point: values[0..nvars-1], values[0] = time (a complex
 * writer: 2*nvars values, see out_open_complex).  0 ok, -1 on write error. */
int out_point(out_writer *w, const double *values);
/* Make what was written so far a valid file (patch point count, fflush). */
int out_flush(out_writer *w);
/* Flush, patch, close and free.  0 ok, -1 on write error (reported in d). */
int out_close(out_writer *w, diag *d);
long out_npoints(const out_writer *w);

/* Guess the format from the file name: ".csv" -> CSV, else rawfile. */
out_format out_format_for_path(const char *path, int ascii);

/* --- Backends, called by out.c only.  Each writes to an open FILE and returns
 * 0 or -1 with errno set by the failing stdio call; out.c owns the FILE, the
 * point count and the error messages (which name the path). */

/* Width of the padded "No. Points:" field.  ngspice pads to 8 and patches in
 * place; 20 holds any long, and ngspice and spicelib both skip the spaces. */
#define OUT_RAW_NPOINTS_WIDTH 20
/* Write the header up to "Binary:"/"Values:"; *npoints_pos receives the file
 * offset of the padded point count, for out_raw_patch(). */
int out_raw_header(FILE *fp, int ascii, const char *title, const char *plotname,
                   int nvars, const out_var *vars, long *npoints_pos);
int out_raw_point(FILE *fp, int ascii, long index, int nvars, const double *values);
/* Overwrite the point count at npoints_pos and return to the end of file. */
int out_raw_patch(FILE *fp, long npoints_pos, long npoints);
int out_raw_header_complex(FILE *fp, int ascii, const char *title, const char *plotname,
                           int log_grid, int nvars, const out_var *vars, long *npoints_pos);
int out_raw_point_complex(FILE *fp, int ascii, long index, int nvars, const double *values);
int out_csv_header_complex(FILE *fp, int nvars, const out_var *vars);
int out_csv_point_complex(FILE *fp, int nvars, const double *values);
int out_csv_header(FILE *fp, int nvars, const out_var *vars);
/* The CSV header's name for vector name (no '#', ',' or '"'; see out_csv.c):
 * "i(n1#a)" -> "i(n1.a)", "v(a,b)" -> "v(a)-v(b)".  0, or -1 if cut to n. */
int out_csv_name(const char *name, char *buf, size_t n);
int out_csv_point(FILE *fp, int nvars, const double *values);

#endif
