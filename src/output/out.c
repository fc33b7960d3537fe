/* out.c — the waveform writer object: opens the file, checks the variable
 * list, dispatches each point to the rawfile or CSV backend, keeps the point
 * count and turns every stdio failure into a diagnostic naming the path.
 *
 * out_point() and out_flush() take no diag argument (see out.h), so the
 * writer keeps the diag given to out_open(); it must outlive the writer.
 * The first write error is reported once and then sticks: later calls return
 * -1 quietly, because after a disk-full every point would fail the same way.
 *
 * A rawfile's points are formatted into memory and handed to out_safe.c at
 * each flush (and every OUT_RAW_CHUNK bytes), which keeps the file on disk
 * valid at every instant, kill or no kill.
 */
#include "out.h"

#include "out_safe.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

struct out_writer {
  out_format fmt;
  FILE *fp;
  char *path;
  diag *d;
  int nvars;
  long npoints;
  long npoints_pos; /* rawfile: offset of the padded "No. Points:" field */
  int failed;       /* a write error was reported; stop writing */
  int cplx;         /* a complex plot (out_open_complex) */
  out_safe *raw;    /* rawfile: the file on disk (fp is then the chunk) */
  char *chunk;      /* rawfile: points since the last commit (memstream) */
  size_t nchunk;
  size_t *ends;     /* rawfile: where each of the chunk's points ends in it */
  long nends, maxends;
};

/* A commit costs an fdatasync; committing when this much is pending bounds
 * the memory a fast run holds between the once-a-second flushes. */
#define OUT_RAW_CHUNK ((size_t)8 << 20)

/* Report a stdio failure once, with the errno the failing call left. */
static int fail(out_writer *w, const char *what, int err) {
  if (w->failed) return -1;
  w->failed = 1;
  nl_loc loc = {w->path, 0, 0};
  return diag_error(w->d, &loc, "%s: %s", what, err ? strerror(err) : "I/O error");
}

/* Names and types end up as whitespace-separated fields of the rawfile's
 * Variables: lines, so a blank inside one would shift every later column. */
static int bad_word(const char *s) {
  if (!s || !*s) return 1;
  for (; *s; s++)
    if ((unsigned char)*s <= ' ') return 1;
  return 0;
}

static int check_vars(const char *path, int nvars, const out_var *vars, const char *scale,
                      diag *d) {
  nl_loc loc = {path, 0, 0};
  if (nvars < 1 || !vars) return diag_error(d, &loc, "no output variables");
  if (!vars[0].name || strcasecmp(vars[0].name, scale) != 0 || !vars[0].type ||
      strcasecmp(vars[0].type, scale) != 0)
    return diag_error(d, &loc, "first output variable must be %s (got '%s')", scale,
                      vars[0].name ? vars[0].name : "(null)");
  for (int i = 0; i < nvars; i++) {
    if (bad_word(vars[i].name))
      return diag_error(d, &loc, "output variable %d: empty name or name with blanks '%s'", i,
                        vars[i].name ? vars[i].name : "(null)");
    if (bad_word(vars[i].type))
      return diag_error(d, &loc, "output variable '%s': bad type '%s'", vars[i].name,
                        vars[i].type ? vars[i].type : "(null)");
  }
  return 0;
}

static out_writer *open_writer(const char *path, out_format fmt, const char *title,
                               const char *plotname, int cplx, int log_grid, int nvars,
                               const out_var *vars, diag *d) {
  if (!path) {
    diag_error(d, NULL, "no output file name");
    return NULL;
  }
  if (check_vars(path, nvars, vars, cplx ? "frequency" : "time", d) < 0) return NULL;
  out_writer *w = calloc(1, sizeof *w);
  char *p = strdup(path);
  if (!w || !p) {
    free(w);
    free(p);
    diag_error(d, NULL, "out of memory opening '%s'", path);
    return NULL;
  }
  w->fmt = fmt;
  w->path = p;
  w->d = d;
  w->nvars = nvars;
  w->cplx = cplx;
  w->fp = fmt == OUT_CSV ? fopen(path, "w") : open_memstream(&w->chunk, &w->nchunk);
  if (!w->fp) {
    fail(w, "cannot open for writing", errno);
    free(w->path);
    free(w);
    return NULL;
  }
  int rc;
  errno = 0;
  if (fmt == OUT_CSV)
    rc = cplx ? out_csv_header_complex(w->fp, nvars, vars) : out_csv_header(w->fp, nvars, vars);
  else if (cplx)
    rc = out_raw_header_complex(w->fp, fmt == OUT_RAW_ASCII, title, plotname, log_grid, nvars,
                                vars, &w->npoints_pos);
  else
    rc = out_raw_header(w->fp, fmt == OUT_RAW_ASCII, title, plotname, nvars, vars, &w->npoints_pos);
  /* Flushing the header now makes the file valid (an empty plot) from the
   * start, and an unwritable device fails here rather than points later. */
  if (rc == 0 && fflush(w->fp) == EOF) rc = -1;
  if (rc == 0 && fmt != OUT_CSV) {
    w->raw = out_safe_open(path, w->chunk, w->nchunk, w->npoints_pos);
    if (!w->raw) rc = -1;
    else if (fseek(w->fp, 0, SEEK_SET) != 0) rc = -1; /* the chunk starts empty */
  }
  if (rc < 0) {
    /* ftell fails with ESPIPE on a pipe: the point count could never be
     * patched, so say so rather than leave a file that claims 0 points. */
    fail(w, errno == ESPIPE ? "rawfile output must be a seekable file" : "write failed", errno);
    fclose(w->fp);
    out_safe_close(w->raw);
    free(w->chunk);
    free(w->path);
    free(w);
    return NULL;
  }
  return w;
}

out_writer *out_open(const char *path, out_format fmt, const char *title, const char *plotname,
                     int nvars, const out_var *vars, diag *d) {
  return open_writer(path, fmt, title, plotname, 0, 0, nvars, vars, d);
}

out_writer *out_open_complex(const char *path, out_format fmt, const char *title,
                             const char *plotname, int log_grid, int nvars, const out_var *vars,
                             diag *d) {
  return open_writer(path, fmt, title, plotname, 1, log_grid, nvars, vars, d);
}

/* Hand the pending points to out_safe and start an empty chunk.  The
 * memstream is rewound, not reopened, so that its buffer is reused (a fresh
 * 8 MB buffer per commit costs page faults worth a third of a fast run);
 * glibc's memstream then reports the rewound position as its size. */
static int commit_chunk(out_writer *w, int sync) {
  if (fflush(w->fp) == EOF) return -1;
  long nends = w->nends;
  w->nends = 0;
  int rc = out_safe_commit(w->raw, w->chunk, w->nchunk, w->npoints, w->ends, nends, sync);
  if (fseek(w->fp, 0, SEEK_SET) != 0) rc = -1;
  return rc;
}

int out_point(out_writer *w, const double *values) {
  if (w->failed) return -1;
  errno = 0;
  int rc = w->cplx ? (w->fmt == OUT_CSV ? out_csv_point_complex(w->fp, w->nvars, values)
                                        : out_raw_point_complex(w->fp, w->fmt == OUT_RAW_ASCII,
                                                                w->npoints, w->nvars, values))
         : w->fmt == OUT_CSV
               ? out_csv_point(w->fp, w->nvars, values)
               : out_raw_point(w->fp, w->fmt == OUT_RAW_ASCII, w->npoints, w->nvars, values);
  if (rc < 0) return fail(w, "write failed", errno);
  w->npoints++;
  if (w->raw) {
    long pos = ftell(w->fp);
    if (pos < 0) return fail(w, "write failed", errno);
    if (w->nends == w->maxends) {
      long m = w->maxends ? 2 * w->maxends : 1024;
      size_t *e = realloc(w->ends, (size_t)m * sizeof *e);
      if (!e) return fail(w, "out of memory", ENOMEM);
      w->ends = e;
      w->maxends = m;
    }
    w->ends[w->nends++] = (size_t)pos;
    if ((size_t)pos >= OUT_RAW_CHUNK && commit_chunk(w, 0) < 0)
      return fail(w, "write failed", errno);
  }
  return 0;
}

/* Patching costs two seeks and one short write, plus the fflush that any
 * flush needs, so calling this every second of a run is cheap. */
int out_flush(out_writer *w) {
  if (w->failed) return -1;
  errno = 0;
  if (w->raw) return commit_chunk(w, 1) < 0 ? fail(w, "write failed", errno) : 0;
  if (fflush(w->fp) == EOF) return fail(w, "write failed", errno);
  return 0;
}

int out_close(out_writer *w, diag *d) {
  if (!w) return 0;
  if (d) w->d = d;
  int rc = 0;
  errno = 0;
  if (w->failed) rc = -1;
  else if (w->raw) rc = commit_chunk(w, 0) < 0 ? fail(w, "write failed", errno) : 0;
  else rc = out_flush(w);
  errno = 0;
  /* fclose also reports a delayed write error (NFS, quota); failed or not,
   * the FILE is gone afterwards. */
  if (w->fp && fclose(w->fp) == EOF && rc == 0) rc = fail(w, "close failed", errno);
  errno = 0;
  if (w->raw && out_safe_close(w->raw) < 0 && rc == 0) rc = fail(w, "close failed", errno);
  free(w->chunk);
  free(w->ends);
  if (w->failed) rc = -1;
  free(w->path);
  free(w);
  return rc;
}

long out_npoints(const out_writer *w) {
  return w->npoints;
}

out_format out_format_for_path(const char *path, int ascii) {
  size_t n = path ? strlen(path) : 0;
  if (n >= 4 && strcasecmp(path + n - 4, ".csv") == 0) return OUT_CSV;
  return ascii ? OUT_RAW_ASCII : OUT_RAW_BINARY;
}
