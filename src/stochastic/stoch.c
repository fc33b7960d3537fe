/* stoch.c — the stochastic analysis: the plan's samples as deterministic
 * runs, statistics of every saved signal on the .tran output grid.
 *
 * Each sample is one ipsim_run() in a child process (fork), writing a
 * binary rawfile to a private temporary directory; up to -j children run at
 * a time, and a child that fails or crashes is reported with its sample
 * number and parameter values.  Under mpirun (built with IPSIM_MPI) sample s
 * belongs to rank s mod size, which runs it the same way and sends the
 * values to rank 0.  The output points are the .tran grid (multiples of
 * tstep and tstop; sol_tran.c writes no event points), the same for every
 * sample whatever its switching instants; a sample whose grid differs
 * anyway (it should not) is interpolated linearly onto sample 0's.
 * Rank 0 sums in sample order, so the statistics are bitwise the same for
 * every -j and number of ranks (tests/stoch.sh checks it).
 */
#include "stoch.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "../output/out.h"
#include "../output/raw_read.h"
#include "../analysis/checks.h"
#include "../analysis/outputs.h"
#include "quadrature.h"
#include "stoch_par.h"

typedef struct st_ctx {
  const ipsim_options *o;
  const st_spec *spec;
  const st_plan *plan;
  diag *d;
  char dir[512];
  const char **names;
  const int *mine;
  raw_file **got; /* rank 0: every sample's rawfile as read (NULL: failed) */
} st_ctx;

static void sample_path(const st_ctx *c, int s, char *buf, size_t n) {
  snprintf(buf, n, "%s/s%06d.raw", c->dir, s);
}

static void describe(const st_ctx *c, int s, char *buf, size_t n) {
  int len = snprintf(buf, n, "sample %d (", s);
  for (int k = 0; k < c->plan->d && len < (int)n; k++)
    len += snprintf(buf + len, n - (size_t)len, "%s%s=%.9g", k ? ", " : "", c->spec->p[k].name,
                    c->plan->val[(size_t)s * c->plan->d + k]);
  if (len < (int)n) snprintf(buf + len, n - (size_t)len, ")");
}

static void run_child(const st_ctx *c, int s) {
  char path[600];
  sample_path(c, s, path, sizeof path);
  ipsim_options co = *c->o;
  co.out = path;
  co.ascii = 0;
  co.quiet = 1;
  co.no_warnings = 1; /* the deck's warnings, once per sample: the parent's check shows them */
  co.stats = 0;
  co.sample_run = 1;
  co.nset = c->plan->d;
  co.set_name = c->names;
  co.set_val = c->plan->val + (size_t)s * c->plan->d;
  /* tests/stoch_parallel.sh: a run that crashes must be named */
  const char *crash = getenv("IPSIM_TEST_CRASH_SAMPLE");
  if (crash && atoi(crash) == s) raise(SIGABRT); /* not SIGSEGV: AddressSanitizer would catch that */
  _exit(an_run(&co, NULL)); /* one run of this sample, never a nested analysis */
}

/* Run samples mine[0..nmine) with up to jobs children at a time; status[i]
 * = 0 ok, > 0 the child's exit code, < 0 - signal, 255 not run.  done(c, i)
 * is called as each run ends well (rank 0 reads its rawfile then, while the
 * other runs go on, so that little is left to do after the last). */
typedef void (*done_fn)(st_ctx *c, int i);
static void run_local(st_ctx *c, const int *mine, int nmine, int jobs, int *status, done_fn done) {
  pid_t *pid = calloc((size_t)nmine, sizeof *pid);
  int next = 0, running = 0, failed = 0, pending = -1;
  for (int i = 0; i < nmine; i++) status[i] = 255;
  if (!pid) return;
  while (next < nmine || running || pending >= 0) {
    int stop = c->o->stop && *c->o->stop;
    while (!failed && !stop && next < nmine && running < jobs) {
      fflush(NULL);
      pid_t p = fork();
      if (p < 0) {
        diag_error(c->d, NULL, "fork: %s", strerror(errno));
        failed = 1;
        break;
      }
      if (p == 0) run_child(c, mine[next]);
      pid[next++] = p;
      running++;
    }
    if (pending >= 0) { /* after refilling the slots: the read overlaps the runs */
      done(c, pending);
      pending = -1;
      continue;
    }
    if (!running) break;
    int ws;
    pid_t p = waitpid(-1, &ws, 0);
    if (p < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < next; i++)
      if (pid[i] == p) {
        pid[i] = 0;
        running--;
        status[i] = WIFEXITED(ws) ? WEXITSTATUS(ws) : -WTERMSIG(ws);
        if (status[i]) failed = 1; /* no new runs; the others finish */
        else if (done) pending = i;
      }
  }
  free(pid);
}

/* y[p*nv + v] of raw file f resampled onto grid t[np] (exact copy when the
 * time points agree). */
static double *on_grid(raw_file *f, const double *t, long np, int nv) {
  double *y = malloc((size_t)np * nv * sizeof *y);
  if (!y) return NULL;
  int same = f->npoints == np;
  for (long p = 0; same && p < np; p++) same = raw_at(f, p, 0) == t[p];
  for (long p = 0; p < np; p++)
    for (int v = 0; v < nv; v++)
      y[p * nv + v] = same ? raw_at(f, p, v) : v ? raw_value_at(f, v, t[p]) : t[p];
  return y;
}

static const char *status_text(int st, char *buf, size_t n) {
  if (st < 0) snprintf(buf, n, "crashed (signal %d, %s)", -st, strsignal(-st));
  else if (st == IPSIM_EINPUT) snprintf(buf, n, "bad input (exit 1)");
  else if (st == IPSIM_ESOLVE) snprintf(buf, n, "solver failure (exit 2)");
  else if (st == IPSIM_EOUTPUT) snprintf(buf, n, "output error (exit 3)");
  else if (st == IPSIM_EINTR) snprintf(buf, n, "interrupted");
  else if (st == 255) snprintf(buf, n, "not run (an earlier sample failed)");
  else snprintf(buf, n, "exit status %d", st);
  return buf;
}

static char *fmt(const char *f, const char *a, const char *b) {
  size_t n = strlen(f) + strlen(a) + (b ? strlen(b) : 0) + 1;
  char *p = malloc(n);
  if (p) snprintf(p, n, f, a, b ? b : "");
  return p;
}

static char *out_stem(const ipsim_options *o) {
  const char *src = o->out ? o->out : o->deck;
  size_t n = strlen(src);
  char *p = malloc(n + 1);
  if (!p) return NULL;
  memcpy(p, src, n + 1);
  char *dot = strrchr(p, '.'), *slash = strrchr(p, '/');
  if (dot && (!slash || dot > slash)) *dot = 0;
  return p;
}

/* Write the statistics (rank 0). */
static int write_stats(st_ctx *c, const an_outputs *outs, double **Y, long np, const char *path,
                       const char *title) {
  const st_plan *P = c->plan;
  int nv = outs->nvars, pcm = c->spec->method == ST_PCM;
  int per = pcm ? 2 + P->nbasis : 6, ncol = 1 + (nv - 1) * per;
  out_var *vars = calloc((size_t)ncol, sizeof *vars);
  double *row = malloc((size_t)ncol * sizeof *row), *ys = malloc((size_t)P->n * sizeof *ys);
  double *psi = malloc((size_t)P->n * (pcm ? P->nbasis : 1) * sizeof *psi);
  int rc = -1;
  if (!vars || !row || !ys || !psi) goto done;
  vars[0] = outs->vars[0];
  static const char *const mc_names[6] = {"mean(%s)", "std(%s)", "mean_lo95(%s)", "mean_hi95(%s)",
                                          "std_lo95(%s)", "std_hi95(%s)"};
  for (int v = 1; v < nv; v++) {
    const char *nm = outs->vars[v].name;
    for (int q = 0; q < per; q++) {
      out_var *x = &vars[1 + (v - 1) * per + q];
      x->type = outs->vars[v].type;
      if (!pcm || q < 2) x->name = fmt(mc_names[q], nm, NULL);
      else { /* pc_<a1>_<a2>...(signal): the chaos coefficient of that multi-index */
        char idx[256] = "pc";
        const int *a = P->alpha + (size_t)(q - 2) * P->d;
        for (int k = 0; k < P->d && strlen(idx) < 200; k++)
          snprintf(idx + strlen(idx), sizeof idx - strlen(idx), "_%d", a[k]);
        x->name = fmt("%s(%s)", idx, nm);
      }
      if (!x->name) goto done;
    }
  }
  /* orthonormal chaos polynomials at the nodes */
  if (pcm)
    for (int b = 0; b < P->nbasis; b++)
      for (int s = 0; s < P->n; s++) {
        double v = 1;
        for (int k = 0; k < P->d; k++)
          v *= qd_poly(P->fam[k], P->alpha[(size_t)b * P->d + k], P->xi[(size_t)s * P->d + k]);
        psi[(size_t)b * P->n + s] = v;
      }
  out_writer *w = out_open(path, out_format_for_path(path, c->o->ascii), title,
                           pcm ? "Transient Analysis (collocation statistics)"
                               : "Transient Analysis (sampling statistics)", ncol, vars, c->d);
  if (!w) goto done;
  int werr = 0;
  for (long p = 0; p < np && !werr; p++) {
    row[0] = Y[0][p * nv];
    for (int v = 1; v < nv; v++) {
      for (int s = 0; s < P->n; s++) ys[s] = Y[s][p * nv + v];
      st_moments m = st_moments_of(P->n, P->w, ys, 1, pcm);
      double *r = row + 1 + (v - 1) * per;
      r[0] = m.mean;
      r[1] = m.sd;
      if (!pcm) {
        r[2] = m.mean_lo, r[3] = m.mean_hi, r[4] = m.sd_lo, r[5] = m.sd_hi;
      } else {
        for (int b = 0; b < P->nbasis; b++) {
          double cb = 0;
          for (int s = 0; s < P->n; s++) cb += P->w[s] * ys[s] * psi[(size_t)b * P->n + s];
          r[2 + b] = cb;
        }
      }
    }
    werr = out_point(w, row);
  }
  rc = out_close(w, c->d) || werr ? -1 : 0;
done:
  if (vars)
    for (int q = 1; q < ncol; q++) free((char *)vars[q].name);
  free(vars);
  free(row);
  free(ys);
  free(psi);
  return rc;
}

/* --keep-samples: OUT.sNNNNNN.raw and OUT.samples.csv (index, weight, values) */
static void keep_files(st_ctx *c, const int *mine, int nmine, int rank) {
  char *stem = out_stem(c->o);
  if (!stem) return;
  char from[600], to[1200];
  for (int i = 0; i < nmine; i++) {
    sample_path(c, mine[i], from, sizeof from);
    snprintf(to, sizeof to, "%s.s%06d.raw", stem, mine[i]);
    if (rename(from, to)) diag_warn(c->d, NULL, "--keep-samples: cannot move %s to %s: %s", from, to,
                                    strerror(errno));
  }
  if (rank == 0) {
    snprintf(to, sizeof to, "%s.samples.csv", stem);
    FILE *f = fopen(to, "w");
    if (f) {
      fprintf(f, "sample,weight");
      for (int k = 0; k < c->plan->d; k++) fprintf(f, ",%s,xi_%s", c->spec->p[k].name, c->spec->p[k].name);
      fprintf(f, "\n");
      for (int s = 0; s < c->plan->n; s++) {
        fprintf(f, "%d,%.17g", s, c->plan->w[s]);
        for (int k = 0; k < c->plan->d; k++)
          fprintf(f, ",%.17g,%.17g", c->plan->val[(size_t)s * c->plan->d + k],
                  c->plan->xi[(size_t)s * c->plan->d + k]);
        fprintf(f, "\n");
      }
      fclose(f);
    }
  }
  free(stem);
}

/* CPU seconds (user + system) of this process or of its waited-for children */
static double cpu(int who) {
  struct rusage ru;
  if (getrusage(who, &ru)) return 0;
  return (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* a rawfile as read, or one assembled from an MPI message (data only) */
static void got_free(raw_file *f) {
  if (f && !f->names) {
    free(f->data);
    free(f);
  } else {
    raw_free(f);
  }
}

/* rank 0, as run mine[i] ends: its rawfile into got[] */
static void read_done(st_ctx *c, int i) {
  char path[600];
  int j = c->mine[i];
  sample_path(c, j, path, sizeof path);
  c->got[j] = raw_read(path, c->d);
  if (c->got[j] && c->got[j]->npoints < 1) {
    raw_free(c->got[j]);
    c->got[j] = NULL;
  }
}

int st_run(const ipsim_options *o, nl_deck *deck, an_settings *s, diag *d) {
  double t0 = now();
  st_ctx c = {.o = o, .spec = &s->samp, .d = d};
  st_plan P;
  an_outputs outs;
  memset(&outs, 0, sizeof outs);
  int rc = IPSIM_EINPUT, rank = 0, size = 1, nmine = 0, *mine = NULL, *status = NULL, *all = NULL;
  double **Y = NULL;
  if (st_plan_build(&s->samp, &P, d)) return IPSIM_EINPUT;
  c.plan = &P;
  c.names = malloc((size_t)P.d * sizeof *c.names);
  if (!c.names) goto done;
  /* every name must exist: checked on the nominal deck, at the .SAMPLING token */
  for (int k = 0; k < P.d; k++) {
    c.names[k] = s->samp.p[k].name;
    if (an_set_param(deck, s->samp.p[k].name, st_nominal(&s->samp.p[k]), &s->samp.p[k].loc, d))
      goto done;
  }
  /* the deck must build: its errors once, not once per sample; the output
   * variables come from here */
  ckt *k = an_build(deck, s, d);
  if (!k) goto done;
  if (an_check_topology(k, s, d) || an_outputs_build(&outs, k, s, d)) {
    ckt_free(k);
    goto done;
  }
  ckt_free(k);
  char perr[256];
  if (par_start(&rank, &size, perr, sizeof perr)) {
    diag_error(d, NULL, "%s", perr);
    goto done;
  }
  if (rank) d->quiet = 1;
  const char *tmp = getenv("TMPDIR");
  snprintf(c.dir, sizeof c.dir, "%s/ipsim_st.XXXXXX", tmp && *tmp ? tmp : "/tmp");
  if (!mkdtemp(c.dir)) {
    diag_error(d, NULL, "cannot create a temporary directory %s: %s", c.dir, strerror(errno));
    rc = IPSIM_EOUTPUT;
    if (size > 1) par_abort(rc);
    goto done_par;
  }
  mine = malloc((size_t)(P.n / size + 1) * sizeof *mine);
  status = malloc((size_t)(P.n / size + 1) * sizeof *status);
  Y = calloc((size_t)P.n, sizeof *Y);
  all = calloc((size_t)P.n, sizeof *all);
  c.got = calloc((size_t)P.n, sizeof *c.got);
  if (!mine || !status || !Y || !all || !c.got) {
    diag_error(d, NULL, "out of memory");
    if (size > 1) par_abort(IPSIM_EOUTPUT);
    goto done_dir;
  }
  for (int j = rank; j < P.n; j += size) mine[nmine++] = j;
  int jobs = o->jobs > 0 ? o->jobs : 1;
  if (!o->quiet && rank == 0)
    fprintf(o->log ? o->log : stderr, "ipsim: %s, %d parameter%s, %d runs on %d rank%s x %d job%s\n",
            s->samp.method == ST_PCM ? (s->samp.sparse ? "collocation (sparse grid)" : "collocation (tensor grid)")
            : s->samp.method == ST_LHS ? "Latin hypercube" : "Monte Carlo",
            P.d, P.d > 1 ? "s" : "", P.n, size, size > 1 ? "s" : "", jobs, jobs > 1 ? "s" : "");
  c.mine = mine;
  run_local(&c, mine, nmine, jobs, status, rank == 0 ? read_done : NULL);
  double t_runs = now();
  /* gather: rank 0 holds every sample's values on the grid */
  long np = 0;
  int nv = outs.nvars, failed = 0, notrun = 0;
  char desc[512], why[128], path[600];
  if (rank == 0) {
    for (int i = 0; i < nmine; i++) all[mine[i]] = status[i] ? status[i] : c.got[mine[i]] ? 0 : IPSIM_EOUTPUT;
    for (int r = 0; r < P.n - nmine; r++) { /* the other ranks', in the order they come */
      long hdr[4];
      double *y;
      if (par_recv(hdr, &y) || hdr[3] < 0 || hdr[3] >= P.n || hdr[3] % size == 0) {
        diag_error(d, NULL, "MPI: a bad message from another rank");
        free(y);
        failed = 1;
        break;
      }
      int j = (int)hdr[3];
      all[j] = (int)hdr[0];
      if (!all[j] && (hdr[2] != nv || hdr[1] < 1)) all[j] = IPSIM_EOUTPUT;
      if (!all[j]) {
        c.got[j] = calloc(1, sizeof **c.got);
        if (!c.got[j]) all[j] = IPSIM_EOUTPUT;
        else c.got[j]->nvars = nv, c.got[j]->npoints = hdr[1], c.got[j]->data = y, y = NULL;
      }
      free(y);
    }
    /* in sample order: the messages, then every sample on sample 0's grid */
    for (int j = 0; j < P.n && !failed; j++) {
      int st = all[j];
      if (st && st != 255) {
        describe(&c, j, desc, sizeof desc);
        diag_error(d, NULL, "%s: %s%s", desc, status_text(st, why, sizeof why),
                   st > 0 && st != IPSIM_EINTR ? "; its messages are above" : "");
        failed++;
      } else if (st) {
        notrun++;
      }
    }
    if (!failed && !notrun) {
      np = c.got[0]->npoints;
      double *grid = malloc((size_t)np * sizeof *grid);
      for (long p = 0; grid && p < np; p++) grid[p] = raw_at(c.got[0], p, 0);
      for (int j = 0; j < P.n && grid; j++) {
        Y[j] = on_grid(c.got[j], grid, np, nv);
        got_free(c.got[j]);
        c.got[j] = NULL;
        if (!Y[j]) {
          diag_error(d, NULL, "out of memory");
          failed = 1;
          break;
        }
      }
      if (!grid) failed = 1;
      free(grid);
    }
  } else {
    for (int i = 0; i < nmine; i++) {
      long hdr[4] = {status[i], 0, nv, mine[i]};
      raw_file *f = NULL;
      if (!hdr[0]) {
        sample_path(&c, mine[i], path, sizeof path);
        f = raw_read(path, d);
        if (!f || f->nvars != nv) hdr[0] = IPSIM_EOUTPUT;
        else hdr[1] = f->npoints;
      }
      par_send(hdr, f ? f->data : NULL);
      raw_free(f);
    }
  }
  if (rank == 0 && notrun)
    diag_error(d, NULL, "%d of %d samples not run after %s", notrun, P.n,
               failed ? "the failures above" : "an error");
  if (rank == 0 && !failed && !notrun) {
    char *stem = out_stem(o);
    char *op = o->out ? NULL : stem ? fmt("%s.raw", stem, NULL) : NULL;
    free(stem);
    const char *opath = o->out ? o->out : op;
    rc = opath && !write_stats(&c, &outs, Y, np, opath, deck->title ? deck->title : "") ? IPSIM_OK
                                                                                        : IPSIM_EOUTPUT;
    /* the runs' CPU time against this process's (reading, statistics,
     * writing): the serial part that bounds the speed-up of -j */
    if (o->stats)
      fprintf(o->log ? o->log : stderr, "ipsim: %d runs, %ld output points, statistics in %s; %.3f s "
              "wall (%.3f s after the last run), CPU %.3f s in the runs%s + %.3f s in this process\n",
              P.n, np, opath ? opath : "?", now() - t0, now() - t_runs, cpu(RUSAGE_CHILDREN),
              size > 1 ? " of rank 0" : "", cpu(RUSAGE_SELF));
    free(op);
  } else if (rank == 0) {
    rc = IPSIM_ESOLVE;
    for (int i = 0; i < nmine; i++)
      if (status[i] == IPSIM_EINTR) rc = IPSIM_EINTR;
  } else {
    rc = IPSIM_OK;
  }
  if (o->keep_samples) keep_files(&c, mine, nmine, rank);
done_dir:
  for (int i = 0; i < nmine; i++) {
    sample_path(&c, mine[i], path, sizeof path);
    unlink(path);
  }
  rmdir(c.dir);
done_par:
  par_end();
done:
  if (Y)
    for (int j = 0; j < P.n; j++) free(Y[j]);
  free(Y);
  if (c.got)
    for (int j = 0; j < P.n; j++) got_free(c.got[j]);
  free(c.got);
  free(all);
  free(mine);
  free(status);
  free(c.names);
  an_outputs_free(&outs);
  st_plan_free(&P);
  return rc;
}
