/* run.c — the single run (an_run): read the deck, build the circuit, run the
 * transient, stream the waveforms.  A deck with .SAMPLING is handed to the
 * analysis above (src/stochastic/, through the function it passes in), so
 * that this file does not depend on it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "../elements/el.h"
#include "../output/out.h"
#include "ac.h"
#include "analysis.h"
#include "checks.h"
#include "outputs.h"
#include "runner.h"
#include "ipsim.h"

int el_capacitor_ic(const el_inst *e, int *unknown, double *value);
int el_capacitor_nodes(const el_inst *e, int *a, int *b);
int el_inductor_ic(const el_inst *e, int *unknown, double *value);
int el_indmachine_ic(const el_inst *e, int *unknown, double *value); /* indmachine.c */
extern const el_ops el_indmachine;
extern const el_ops el_capacitor, el_inductor;

typedef struct run_ctx {
  out_writer *w;
  an_outputs *outs;
  an_outputs *probe; /* the vectors .meas/.four read (NULL: none) */
  an_run_extras *x;
  ckt *k;
  double *row, *prow;
  volatile sig_atomic_t *stop;
  double last_flush;
  int write_failed;
  /* .options ac_at=T: the sweep runs at the first output point at or after
   * T, inside the run, so that the switching elements' states are that
   * point's (after the run they would be tstop's) */
  int ac_pending, ac_done, ac_rc;
  double ac_at, ac_t, ac_eps;
  const an_settings *s;
  const char *acpath, *title;
  out_format acfmt;
  diag *d;
} run_ctx;

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int on_point(void *vctx, double t, const double *y, const double *yp) {
  run_ctx *c = vctx;
  if (c->ac_pending && t >= c->ac_at - c->ac_eps) {
    c->ac_pending = 0;
    c->ac_done = 1;
    c->ac_t = t;
    c->ac_rc = an_ac_sweep(c->k, c->s, t, y, yp, &c->s->ac_at_loc, c->acpath, c->acfmt, c->title,
                           c->d);
    /* the circuit's G and C (and the nonlinear part the solver may reuse,
     * ckt_jacobian_pwl) back to this point's, as the transient had them */
    ckt_jacobian(c->k, t, y, yp);
  }
  an_outputs_eval(c->outs, c->k, t, y, yp, c->row);
  if (c->x && c->x->plot && an_plot_add_point(c->x->plot, c->row)) {
    c->write_failed = 1;
    return 1;
  }
  if (c->probe) { /* prow[0] is time, the measured vectors follow */
    an_outputs_eval(c->probe, c->k, t, y, yp, c->prow);
    if (c->x->meas && c->x->meas->n) an_meas_point(c->x->meas, t, c->prow + 1);
    for (int i = 0; i < c->x->nfour; i++) an_four_point(&c->x->four[i], t, c->prow + 1 + c->x->four_off[i]);
  }
  if (out_point(c->w, c->row)) {
    c->write_failed = 1;
    return 1;
  }
  /* keep the file valid about once a second, so a crash loses little */
  double tn = now();
  if (tn - c->last_flush > 1.0) {
    c->last_flush = tn;
    if (out_flush(c->w)) {
      c->write_failed = 1;
      return 1;
    }
  }
  return 0;
}

static int on_stop(void *vctx) {
  run_ctx *c = vctx;
  return c->stop && *c->stop;
}

int el_syncmachine_start(const el_inst *e, int *nodes, double *cur); /* syncmachine.c */
int el_inductor_nodes(const el_inst *e, int *a, int *b);              /* inductor.c */
extern const el_ops el_syncmachine, el_resistor;

/* Terminals of element e that carry current (kind 's' only senses), or -1
 * when they are not known (a behavioral element with too many nodes). */
static int current_terminals(const el_inst *e, int *nodes) {
  char kinds[EL_MAX_TERMINALS + 1];
  int m = 0, n;
  if (e->ops->terminals) {
    int t[EL_MAX_TERMINALS + 1];
    n = e->ops->terminals(e, t, kinds);
    if (n > EL_MAX_TERMINALS) return -1;
    for (int j = 0; j < n; j++)
      if (kinds[j] != 's') nodes[m++] = t[j];
    return m;
  }
  if (e->nterm_seen > EL_MAX_TERMINALS) return -1;
  for (int j = 0; j < e->nterm_seen; j++) nodes[m++] = e->term_seen[j];
  return m;
}

/* How many current-carrying terminals touch node x, and the one element
 * other than `prev` that does (NULL when it is not exactly one, or a
 * terminal is unknown). */
static el_inst *next_in_series(ckt *k, int x, const el_inst *prev) {
  el_inst *other = NULL;
  int count = 0;
  for (int i = 0; i < k->nel; i++) {
    int nd[EL_MAX_TERMINALS + 1], m = current_terminals(k->el[i], nd);
    if (m < 0) return NULL;
    for (int j = 0; j < m; j++)
      if (nd[j] == x) {
        count++;
        if (k->el[i] != prev) other = k->el[i];
      }
  }
  return count == 2 ? other : NULL;
}

/* uic with a synchronous machine's steady-state start (init=1): an inductor
 * in series with a stator terminal (through resistors and inductors only)
 * must carry the machine's phase current from t = 0, or the first step
 * meets a current jump that no finite voltage explains and IDA fails at
 * t = 0.  Inductors without IC= on such a path start at that current (said
 * in a warning); one with IC= keeps it (the user's choice).  Other paths (a
 * node with a capacitor or a second branch) are not touched. */
static void start_series_inductors(ckt *k, double *y0, unsigned char *set, diag *d) {
  for (int i = 0; i < k->nel; i++) {
    el_inst *m = k->el[i];
    int nodes[3];
    double cur[3];
    if (m->ops != &el_syncmachine || !el_syncmachine_start(m, nodes, cur)) continue;
    for (int ph = 0; ph < 3; ph++) {
      int x = nodes[ph];
      const el_inst *prev = m;
      for (int hop = 0; hop < 64 && x != 0; hop++) {
        el_inst *e = next_in_series(k, x, prev);
        if (!e || (e->ops != &el_resistor && e->ops != &el_inductor)) break;
        int nd[EL_MAX_TERMINALS + 1];
        if (current_terminals(e, nd) != 2) break;
        int to = nd[0] == x ? nd[1] : nd[0];
        if (e->ops == &el_inductor) {
          int u, a, b;
          double v;
          if (el_inductor_ic(e, &u, &v)) break; /* given: kept */
          el_inductor_nodes(e, &a, &b);
          y0[u - 1] = a == x ? cur[ph] : -cur[ph];
          set[u - 1] = 1;
          diag_warn(d, &e->loc, "%s: no IC=; started at %.6g A, the current of %s phase %c at its "
                    "steady-state start (init=1, uic)", e->name, y0[u - 1], m->name, 'a' + ph);
        }
        prev = e;
        x = to;
      }
    }
  }
}

/* uic: initial values from IC= and from .ic node voltages (a capacitor
 * without IC= starts at the .ic voltage across it, as in SPICE). */
static int initial_values(ckt *k, const an_settings *s, double **y0, unsigned char **set,
                          diag *d) {
  *y0 = calloc((size_t)k->n + 1, sizeof **y0);
  *set = calloc((size_t)k->n + 1, 1);
  double *vx = calloc((size_t)k->n + 1, sizeof *vx);
  if (!*y0 || !*set || !vx) return diag_error(d, NULL, "out of memory");
  for (int i = 0; i < s->nic; i++) {
    int n = ckt_find_node(k, s->ic[i].node);
    if (n < 0) {
      free(vx);
      return diag_error(d, &s->ic[i].loc, ".ic: no node named '%s'", s->ic[i].node);
    }
    if (n > 0) {
      vx[n] = s->ic[i].value;
      (*y0)[n - 1] = s->ic[i].value;
      (*set)[n - 1] = 1;
    }
  }
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    int u, a, b;
    double v;
    if (e->ops == &el_capacitor) {
      if (!el_capacitor_ic(e, &u, &v)) {
        el_capacitor_nodes(e, &a, &b);
        v = vx[a] - vx[b];
      }
      (*y0)[u - 1] = v;
      (*set)[u - 1] = 1;
    } else if (e->ops == &el_inductor && el_inductor_ic(e, &u, &v)) {
      (*y0)[u - 1] = v;
      (*set)[u - 1] = 1;
    } else if (e->ops == &el_indmachine) {
      int mu[32];
      double mv[32];
      int nm = el_indmachine_ic(e, mu, mv);
      for (int j = 0; j < nm; j++) {
        (*y0)[mu[j] - 1] = mv[j];
        (*set)[mu[j] - 1] = 1;
      }
    }
  }
  free(vx);
  start_series_inductors(k, *y0, *set, d);
  return 0;
}

/* The AC plot's file when the deck also has a .tran: out.raw -> out.ac.raw
 * (out.csv -> out.ac.csv). */
static char *ac_out(const char *path) {
  size_t n = strlen(path);
  char *p = malloc(n + 5);
  if (!p) return NULL;
  strcpy(p, path);
  char *dot = strrchr(p, '.'), *slash = strrchr(p, '/');
  const char *ext = dot && (!slash || dot > slash) ? path + (dot - p) : "";
  if (*ext) *dot = 0;
  strcat(p, ".ac");
  strcat(p, ext);
  return p;
}

static char *default_out(const char *deck) {
  size_t n = strlen(deck);
  char *p = malloc(n + 5);
  if (!p) return NULL;
  strcpy(p, deck);
  char *dot = strrchr(p, '.'), *slash = strrchr(p, '/');
  if (dot && (!slash || dot > slash)) *dot = 0;
  strcat(p, ".raw");
  return p;
}

/* Writing the rawfile over the deck (or a file it includes) would destroy
 * the input: refuse when the output names an existing file that is one of
 * them (same device and inode, so "./x.cir", links and "x.raw" decks count). */
static int output_is_input(const char *out, const char *deck_path, const nl_deck *deck,
                           diag *d) {
  struct stat so, si;
  if (stat(out, &so) != 0) return 0;
  for (int i = -1; i < deck->nfiles; i++) {
    const char *in = i < 0 ? deck_path : deck->files[i];
    if (stat(in, &si) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino)
      return diag_error(d, NULL, "output file '%s' is the input file '%s': refusing to "
                        "overwrite it (choose another -o)", out, in);
  }
  return 0;
}

/* The vectors the measurements read, as an output set of their own (the
 * .save list may not write them): meas vectors first, then each .four's. */
static int build_probe(an_outputs *pr, ckt *k, an_run_extras *x, diag *d) {
  an_settings ps;
  memset(&ps, 0, sizeof ps);
  ps.save_label = ".meas/.four";
  int nm = x->meas ? x->meas->nvar : 0, n = nm;
  for (int i = 0; i < x->nfour; i++) n += x->four[i].nvar;
  ps.save = calloc((size_t)n + 1, sizeof *ps.save);
  if (!ps.save) return diag_error(d, NULL, "out of memory");
  for (int i = 0; i < nm; i++) ps.save[ps.nsave++] = (an_save){x->meas->var[i], x->meas->var_loc[i]};
  for (int i = 0, off = nm; i < x->nfour; i++) {
    x->four_off[i] = off;
    for (int j = 0; j < x->four[i].nvar; j++, off++)
      ps.save[ps.nsave++] = (an_save){x->four[i].var[j], x->four[i].loc};
  }
  /* a vector both a .meas and a .four read has a slot in each part */
  ps.save_keep_dups = 1;
  int rc = an_outputs_build(pr, k, &ps, d);
  free(ps.save);
  return rc;
}

int an_run_once(const ipsim_options *o, const nl_deck *deck, an_settings *s,
                an_run_extras *x, diag *d) {
  int rc = IPSIM_EINPUT;
  ckt *k = NULL;
  an_outputs outs, probe;
  memset(&outs, 0, sizeof outs);
  memset(&probe, 0, sizeof probe);
  double *y0 = NULL, *row = NULL, *prow = NULL;
  unsigned char *set = NULL;
  char *outpath = NULL, *acpath = NULL;
  out_writer *w = NULL;
  int have_probe = 0;
  int restore = 0;
  sol_tran_settings tran_saved = s->tran;
  if (!s->have_tran && !s->have_ac) {
    diag_error(d, NULL, "%s: no analysis to run (.tran, .ac, or tran in .control)", o->deck);
    return IPSIM_EINPUT;
  }
  restore = 1;
  outpath = o->out ? NULL : default_out(o->deck);
  /* SPICE decks for power electronics set a small tmax so that the
   * simulator does not step over switching edges.  ipsim locates every
   * switching instant by root finding and controls the error of every
   * step, so tmax would only slow it down (the rail deck: 1.5 s with
   * tmax = 1 us, 0.6 s without, same averages within 0.01%).  It is
   * therefore not used as a step limit unless .options maxstep asks. */
  if (s->tran_tmax > 0 && !(s->tran.tmax > 0) && !s->tmax_warned++)
    diag_warn(d, &s->tran_loc, ".tran tmax=%g is not used as a step limit: ipsim locates "
              "switching instants by root finding and controls each step's error "
              "(use .options maxstep=%g to force it)", s->tran_tmax, s->tran_tmax);
  k = an_build(deck, s, d);
  if (!k) goto done;
  if (an_check_topology(k, s, d)) goto done; /* floating nodes, source loops */
  /* a finer output grid (--compare): after the build, so that the
   * sources' tstep-based defaults (PULSE rise time) do not change */
  double tstep_deck = s->tran.tstep;
  if (o->tstep_max > 0 && o->tstep_max < s->tran.tstep) s->tran.tstep = o->tstep_max;
  if (o->output > 0) s->tran.output = o->output - 1; /* --output wins over .options output= */
  if (o->method > 0) s->tran.method = o->method;
  if (an_outputs_build(&outs, k, s, d)) goto done;
  if (x) {
    for (int i = 0; i < x->nfour; i++) an_four_free(&x->four[i]);
    x->nfour = 0;
    for (int i = 0; i < s->nfour; i++)
      if (an_four_parse(&x->four[x->nfour], s->four[i], s->tran.tstop, &s->four_loc[i], d)) goto done;
      else x->nfour++;
    if (x->meas) an_meas_reset(x->meas);
    if ((x->meas && x->meas->nvar) || x->nfour) {
      if (build_probe(&probe, k, x, d)) goto done;
      have_probe = 1;
      prow = calloc((size_t)probe.nvars, sizeof *prow);
      if (!prow) goto done;
    }
    if (x->plot) {
      const char **names = malloc((size_t)outs.nvars * sizeof *names);
      if (!names) goto done;
      for (int i = 0; i < outs.nvars; i++) names[i] = outs.vars[i].name;
      int e = an_plot_begin(x->plot, outs.nvars, names);
      free(names);
      if (e) {
        diag_error(d, NULL, "out of memory");
        goto done;
      }
    }
  }
  /* uic: the initial state; otherwise the .ic nodes held at the DC solve */
  if ((s->tran.uic || s->nic) && initial_values(k, s, &y0, &set, d)) goto done;
  if (!s->tran.uic && set)
    for (int i = 1; i <= k->n; i++)
      if (k->unk[i].kind != CKT_NODE) set[i - 1] = 0;
  s->tran.y0 = y0;
  s->tran.y0_set = set;
  s->tran.quiet = o->quiet;

  const char *path = o->out ? o->out : outpath;
  const char *title = deck->title ? deck->title : "";
  out_format fmt = out_format_for_path(path, o->ascii);
  if (!s->have_tran) { /* .ac alone: its plot is the output file */
    rc = an_ac_at_dc(k, s, y0, set, path, fmt, title, d);
    goto done;
  }
  if (s->have_ac) {
    acpath = ac_out(path);
    if (!acpath) goto done;
  }
  if (s->have_ac && !s->have_ac_at) { /* .ac at the DC point, then the .tran */
    rc = an_ac_at_dc(k, s, y0, set, acpath, out_format_for_path(acpath, o->ascii), title, d);
    if (rc) goto done;
    rc = IPSIM_EINPUT;
  }
  if (o->writing) *o->writing = 1;
  w = out_open(path, fmt, title, "Transient Analysis", outs.nvars, outs.vars, d);
  if (!w) {
    rc = IPSIM_EOUTPUT;
    goto done;
  }
  row = calloc((size_t)outs.nvars, sizeof *row);
  run_ctx ctx = {.w = w, .outs = &outs, .probe = have_probe ? &probe : NULL, .x = x, .k = k,
                 .row = row, .prow = prow, .stop = o->stop, .last_flush = now()};
  if (s->have_ac_at) {
    ctx.ac_pending = 1;
    ctx.ac_at = s->ac_at;
    ctx.ac_eps = 1e-9 * s->tran.tstep + 1e-12 * s->ac_at;
    ctx.s = s;
    ctx.acpath = acpath;
    ctx.acfmt = out_format_for_path(acpath, o->ascii);
    ctx.title = title;
    ctx.d = d;
  }
  sol_tran_stats st;
  int r = sol_tran_run(k, &s->tran, on_point, on_stop, &ctx, &st);
  if (o->result) {
    o->result->steps = st.steps;
    o->result->events = st.events;
    o->result->points = st.points;
    o->result->wall = st.wall;
    o->result->tstep = tstep_deck;
  }
  int wr = out_close(w, d);
  w = NULL;
  if (ctx.write_failed || wr) rc = IPSIM_EOUTPUT;
  else if (r < 0) rc = IPSIM_ESOLVE;
  else if (r > 0) {
    diag_warn(d, NULL, "interrupted: %s holds the %ld points computed so far", path, st.points);
    rc = IPSIM_EINTR;
  } else rc = IPSIM_OK;
  if (rc == IPSIM_OK && s->have_ac_at) {
    if (!ctx.ac_done) {
      diag_error(d, &s->ac_at_loc, ".options ac_at=%g: the run wrote no point at or after it", s->ac_at);
      rc = IPSIM_EINPUT;
    } else {
      if (fabs(ctx.ac_t - s->ac_at) > ctx.ac_eps)
        diag_warn(d, &s->ac_at_loc, ".options ac_at=%g: linearized at the output point t=%.12g "
                  "(put ac_at on the .tran's output grid)", s->ac_at, ctx.ac_t);
      rc = ctx.ac_rc;
    }
  }
  if (rc == IPSIM_OK && x) { /* as ngspice: the measurements after the run */
    if (x->meas && x->meas->n) {
      fprintf(stdout, "\n  Measurements for Transient Analysis\n\n");
      an_meas_print(x->meas, stdout, d);
      fputc('\n', stdout);
    }
    for (int i = 0; i < x->nfour; i++) an_four_print(&x->four[i], stdout, NULL, d);
    fflush(stdout);
  }
  if (o->stats) {
    FILE *f = o->log ? o->log : stderr;
      fprintf(f,
              "ipsim: %d unknowns, %d nonzeros, %d elements; %ld steps, %ld events "
              "(%ld settle passes, %ld spurious roots, %ld breakpoints of which %ld without "
              "restart), %ld error-test "
              "failures, %ld factorizations, %ld refactorizations (%ld re-pivoted), %ld "
              "residuals, %ld points, %.3f s wall\n",
              k->n, k->nnz, k->nel, st.steps, st.events, st.settle_passes, st.spurious_roots,
              st.breakpoints, st.quiet_breakpoints, st.errfails, st.factor, st.refactor, st.refactor_fallback,
              st.resevals, st.points, st.wall);
    if (st.method == SOL_METHOD_TRBDF2)
      fprintf(f, "ipsim: TR-BDF2: %ld steps rejected, factorization cache %ld hits / %ld misses "
                 "(%ld evicted), re-steps saved: %ld\n", st.rejected, st.cache_hits, st.cache_misses, st.cache_evictions, st.resteps_saved);
  }
done:
  if (w) out_close(w, d);
  an_outputs_free(&outs);
  an_outputs_free(&probe);
  free(y0);
  free(set);
  free(row);
  free(prow);
  free(outpath);
  free(acpath);
  ckt_free(k);
  if (restore) s->tran = tran_saved; /* a .control block may run the analysis again */
  return rc;
}

/* OUT.raw -> OUT.stepK.raw (the extension kept: .csv stays .csv) */
static char *step_path(const char *out, int k) {
  size_t n = strlen(out);
  char *p = malloc(n + 24);
  if (!p) return NULL;
  const char *dot = strrchr(out, '.'), *slash = strrchr(out, '/');
  if (!dot || (slash && dot < slash)) dot = out + n;
  snprintf(p, n + 24, "%.*s.step%d%s", (int)(dot - out), out, k, dot);
  return p;
}

/* .step: one run per value, each a deterministic run with the parameter set
 * (the deck re-read, so expressions using it follow), OUT.stepK.raw. */
static int step_family(const ipsim_options *o, const nl_deck *deck, const an_settings *s,
                       diag *d) {
  an_step st;
  if (an_step_parse(&st, s->step, deck, &s->step_loc, d)) return IPSIM_EINPUT;
  char *def = o->out ? NULL : default_out(o->deck);
  const char *base = o->out ? o->out : def;
  const char **names = malloc(((size_t)o->nset + 1) * sizeof *names);
  double *vals = malloc(((size_t)o->nset + 1) * sizeof *vals);
  int rc = names && vals && (def || o->out) ? IPSIM_OK : IPSIM_EINPUT;
  for (int i = 0; i < o->nset && rc == IPSIM_OK; i++) {
    names[i] = o->set_name[i];
    vals[i] = o->set_val[i];
  }
  for (int k = 0; k < st.n && rc == IPSIM_OK; k++) {
    ipsim_options ro = *o;
    char *path = step_path(base, k + 1);
    if (!path) {
      rc = IPSIM_EINPUT;
      break;
    }
    names[o->nset] = st.set;
    vals[o->nset] = st.v[k];
    ro.set_name = names;
    ro.set_val = vals;
    ro.nset = o->nset + 1;
    ro.out = path;
    ro.step_run = 1;
    fprintf(stdout, ".step %s=%g (run %d of %d: %s)\n", st.name, st.v[k], k + 1, st.n, path);
    fflush(stdout);
    rc = ipsim_run(&ro);
    free(path);
  }
  free(names);
  free(vals);
  free(def);
  an_step_free(&st);
  return rc;
}

int an_run(const ipsim_options *o, an_many_fn many) {
  diag d;
  diag_init(&d, o->log ? o->log : stderr);
  d.quiet = o->no_warnings;
  int rc = IPSIM_EINPUT;
  an_settings s;
  memset(&s, 0, sizeof s);
  s.fidelity_cli = o->fidelity;
  s.phasor_cli = o->phasor_cli;
  s.phasor_f_cli = o->phasor;
  char *outpath = NULL;
  an_meas_set meas;
  memset(&meas, 0, sizeof meas);
  an_run_extras x;
  memset(&x, 0, sizeof x);
  an_plot plot;
  memset(&plot, 0, sizeof plot);

  nl_options nlo = {.shape = el_card_shape};
  /* parameters set for this run: a plain name is a .param (set by the front
   * end, so expressions using it follow), element:param is set below */
  const char **pn = o->nset > 0 ? malloc((size_t)o->nset * sizeof *pn) : NULL;
  double *pv = o->nset > 0 ? malloc((size_t)o->nset * sizeof *pv) : NULL;
  if (o->nset > 0 && (!pn || !pv)) {
    free(pn);
    free(pv);
    return IPSIM_EINPUT;
  }
  for (int i = 0; i < o->nset; i++)
    if (!strchr(o->set_name[i], ':')) {
      pn[nlo.noverride] = o->set_name[i];
      pv[nlo.noverride++] = o->set_val[i];
    }
  nlo.override_name = pn;
  nlo.override_val = pv;
  nl_deck *deck = nl_read_file(o->deck, &nlo, &d);
  free(pn);
  free(pv);
  if (!deck) goto done;
  if (an_read_directives(deck, &s, &d)) goto done;
  outpath = o->out ? NULL : default_out(o->deck);
  if (output_is_input(o->out ? o->out : outpath ? outpath : "", o->deck, deck, &d)) goto done;
  for (int i = 0; i < o->nset; i++)
    if (an_set_param(deck, o->set_name[i], o->set_val[i], NULL, &d)) goto done;
  {
    /* mpirun -np N of a deterministic deck: N copies would write one file */
    const char *np = getenv("OMPI_COMM_WORLD_SIZE");
    if (!s.samp.have && !o->sample_run && np && atoi(np) > 1) {
      diag_error(&d, NULL, "%s has no .SAMPLING card: under mpirun only a stochastic analysis is "
                 "spread over the ranks; run it without mpirun", o->deck);
      goto done;
    }
  }
  if (s.samp.have && !o->sample_run && many) { /* the stochastic analysis: many runs of this deck */
    if (o->writing) *o->writing = 1; /* it stops its runs gracefully on *stop */
    rc = many(o, deck, &s, &d);
    goto done;
  }
  if (s.step && !o->step_run && !o->sample_run) {
    rc = step_family(o, deck, &s, &d);
    goto done;
  }
  for (int i = 0; i < s.nmeas; i++)
    if (an_meas_add(&meas, s.meas[i], &s.meas_loc[i], &d) < 0) goto done;
  x.meas = &meas;
  x.four = calloc((size_t)s.nfour + 1, sizeof *x.four);
  x.four_off = calloc((size_t)s.nfour + 1, sizeof *x.four_off);
  if (!x.four || !x.four_off) goto done;
  if (deck->nctl) {
    x.plot = &plot;
    rc = an_control_run(o, deck, &s, &x, &d);
  } else {
    rc = an_run_once(o, deck, &s, &x, &d);
  }
done:
  for (int i = 0; i < x.nfour; i++) an_four_free(&x.four[i]);
  free(x.four);
  free(x.four_off);
  an_meas_free(&meas);
  an_plot_free(&plot);
  free(outpath);
  an_settings_free(&s);
  nl_deck_free(deck);
  return rc;
}
