/* control.c — the batch subset of ngspice's .control language (runner.h).
 *
 * Decks published for ngspice mostly put their analysis inside the block:
 *   .control / tran 1u 20m / run / meas tran vavg avg v(out) / write out.raw / .endc
 * Run here, in order: tran (runs at once, as in ngspice), run (the deck's
 * .tran; nothing when the last command already ran the same analysis), op
 * (noted: the transient starts from it), ac (warned: the .ac card runs it), write
 * file [vectors], wrdata file vectors, meas, fourier, print, let, set, option,
 * save, echo, quit/exit, linearize (ipsim's output is on the tstep grid
 * already).  Anything else (plot, alter, foreach ... end, ...) gets one
 * warning naming the command, and the rest of the block still runs. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../output/out.h"
#include "runner.h"

typedef struct ctl {
  const ipsim_options *o;
  const nl_deck *deck;
  an_settings *s;
  an_run_extras *x;
  diag *d;
  int ran, fresh;   /* a run happened; nothing changed since the last one */
  int ascii;        /* set filetype=ascii */
  int singlescale, vecnames; /* wrdata: one time column; a header line */
  int nwarned;
  char warned[64][24];
} ctl;

static void warn_once(ctl *c, const nl_loc *loc, const char *cmd, const char *why) {
  for (int i = 0; i < c->nwarned; i++)
    if (!strcmp(c->warned[i], cmd)) return;
  if (c->nwarned < 64) snprintf(c->warned[c->nwarned++], sizeof c->warned[0], "%s", cmd);
  diag_warn(c->d, loc, ".control: '%s' %s; the rest of the block runs", cmd, why);
}

/* A command's words as a directive, so the deck's own readers apply. */
static int as_directive(ctl *c, const char *name, char **w, int from, int n, const nl_loc *loc) {
  nl_directive dv = {0};
  dv.name = (char *)name;
  dv.loc = *loc;
  dv.tok = calloc((size_t)(n > from ? n - from : 1) * 4, sizeof *dv.tok);
  if (!dv.tok) return diag_error(c->d, loc, "out of memory");
  for (int i = from; i < n; i++) {
    /* "v(a)" is one word here: split it back into v ( a ) tokens */
    const char *p = w[i];
    const char *lp = strchr(p, '(');
    if (lp && p[strlen(p) - 1] == ')' && lp > p) {
      static char lpar[] = "(", rpar[] = ")", comma[] = ",";
      char *head = strndup(p, (size_t)(lp - p));
      char *inner = strndup(lp + 1, strlen(lp + 1) - 1);
      char *comma_at = inner ? strchr(inner, ',') : NULL;
      dv.tok[dv.ntok++] = (nl_tok){NL_WORD, head, 0, *loc};
      dv.tok[dv.ntok++] = (nl_tok){NL_LPAREN, lpar, 0, *loc};
      if (comma_at) {
        *comma_at = 0;
        dv.tok[dv.ntok++] = (nl_tok){NL_WORD, inner, 0, *loc};
        dv.tok[dv.ntok++] = (nl_tok){NL_COMMA, comma, 0, *loc};
        dv.tok[dv.ntok++] = (nl_tok){NL_WORD, strdup(comma_at + 1), 0, *loc};
      } else {
        dv.tok[dv.ntok++] = (nl_tok){NL_WORD, inner, 0, *loc};
      }
      dv.tok[dv.ntok++] = (nl_tok){NL_RPAREN, rpar, 0, *loc};
      continue;
    }
    nl_tok t = {NL_WORD, strdup(p), 0, *loc};
    if (!strcmp(p, "=")) t.kind = NL_EQUALS;
    else if (nl_parse_number(p, &t.num) == 0) t.kind = NL_NUMBER;
    dv.tok[dv.ntok++] = t;
  }
  int rc = an_read_directive(&dv, c->s, c->d);
  for (int i = 0; i < dv.ntok; i++)
    if (dv.tok[i].kind == NL_WORD || dv.tok[i].kind == NL_NUMBER || dv.tok[i].kind == NL_EQUALS)
      free(dv.tok[i].text);
  free(dv.tok);
  return rc;
}

static int run(ctl *c) {
  int rc = an_run_once(c->o, c->deck, c->s, c->x, c->d);
  c->ran = 1;
  c->fresh = rc == IPSIM_OK;
  return rc;
}

/* Vector expression -> values; n is the length (1 for a scalar).  meas results are
 * scalar vectors of the plot, so no other lookup is needed. */
static int eval(ctl *c, const char *text, const nl_loc *loc, double **v, long *n) {
  return an_vec_eval(c->x->plot, text, NULL, NULL, loc, c->d, v, n);
}

static int need_plot(ctl *c, const nl_loc *loc, const char *cmd) {
  if (c->x->plot->npts > 0) return 0;
  diag_warn(c->d, loc, ".control: '%s' before any run has no vectors; skipped", cmd);
  return -1;
}

/* write [file] [vectors]: a rawfile, as ngspice's write (binary unless
 * `set filetype=ascii`); every vector of the run when none is named. */
static int cmd_write(ctl *c, char **w, int n, const nl_loc *loc) {
  if (need_plot(c, loc, "write")) return 0;
  const an_plot *p = c->x->plot;
  const char *file = n > 1 ? w[1] : "rawspice.raw";
  int nv = n > 2 ? n - 2 + 1 : p->nvec;
  out_var *vars = calloc((size_t)nv + 1, sizeof *vars);
  double **cols = calloc((size_t)nv + 1, sizeof *cols);
  double *row = calloc((size_t)nv + 1, sizeof *row);
  int rc = 0, nc = 0;
  if (!vars || !cols || !row) rc = diag_error(c->d, loc, "out of memory");
  if (!rc) {
    vars[0] = (out_var){"time", "time"};
    cols[0] = p->vec[0].v;
    nc = 1;
  }
  if (n <= 2) {
    for (int i = 1; i < p->nvec && !rc; i++)
      if (p->vec[i].n == p->npts) {
        vars[nc] = (out_var){p->vec[i].name, p->vec[i].name[0] == 'i' ? "current" : "voltage"};
        cols[nc++] = p->vec[i].v;
      }
  }
  double **own = calloc((size_t)n + 1, sizeof *own);
  int nown = 0;
  for (int i = 2; i < n && !rc && own; i++) {
    double *v;
    long len;
    if (eval(c, w[i], loc, &v, &len)) {
      rc = -1;
      break;
    }
    own[nown++] = v;
    if (len != p->npts) {
      diag_warn(c->d, loc, ".control: write: '%s' is not a vector of the run; not written", w[i]);
      continue;
    }
    vars[nc] = (out_var){w[i], w[i][0] == 'i' ? "current" : "voltage"};
    cols[nc++] = v;
  }
  if (!rc) {
    out_writer *ow = out_open(file, out_format_for_path(file, c->ascii), c->deck->title,
                              "Transient Analysis", nc, vars, c->d);
    if (!ow) rc = -1;
    for (long k = 0; ow && k < p->npts && !rc; k++) {
      for (int j = 0; j < nc; j++) row[j] = cols[j][k];
      if (out_point(ow, row)) rc = diag_error(c->d, loc, "write %s: write error", file);
    }
    if (ow && out_close(ow, c->d)) rc = -1;
  }
  for (int i = 0; i < nown; i++) free(own[i]);
  free(own);
  free(vars);
  free(cols);
  free(row);
  return rc;
}

/* wrdata file vectors: text columns, as ngspice's (time and value for each
 * vector; one time column with `set wr_singlescale`, names with wr_vecnames) */
static int cmd_wrdata(ctl *c, char **w, int n, const nl_loc *loc) {
  if (need_plot(c, loc, "wrdata")) return 0;
  if (n < 3) return diag_error(c->d, loc, ".control: wrdata needs a file and vectors");
  const an_plot *p = c->x->plot;
  double **v = calloc((size_t)n, sizeof *v);
  if (!v) return diag_error(c->d, loc, "out of memory");
  int rc = 0, nv = 0;
  for (int i = 2; i < n && !rc; i++) {
    long len;
    if (eval(c, w[i], loc, &v[nv], &len)) rc = -1;
    else if (len != p->npts) {
      free(v[nv]);
      rc = diag_error(c->d, loc, ".control: wrdata: '%s' is not a vector of the run", w[i]);
    } else nv++;
  }
  FILE *f = rc ? NULL : fopen(w[1], "w");
  if (!rc && !f) rc = diag_error(c->d, loc, "wrdata: cannot write '%s'", w[1]);
  if (f) {
    if (c->vecnames) {
      for (int j = 0; j < nv; j++)
        fprintf(f, "%s%-16s %-16s", j ? " " : "", c->singlescale && j ? "" : "time", w[2 + j]);
      fputc('\n', f);
    }
    for (long k = 0; k < p->npts; k++) {
      for (int j = 0; j < nv; j++) {
        if (!c->singlescale || j == 0) fprintf(f, " % .8e ", p->vec[0].v[k]);
        fprintf(f, " % .8e ", v[j][k]);
      }
      fputc('\n', f);
    }
    if (fclose(f)) rc = diag_error(c->d, loc, "wrdata %s: write error", w[1]);
  }
  for (int j = 0; j < nv; j++) free(v[j]);
  free(v);
  return rc;
}

/* Feed a measurement set from the stored vectors (each needed vector found
 * in the plot or computed from it: v(a,b), an expression of a let). */
static int feed(ctl *c, an_meas_set *m, const nl_loc *loc) {
  const an_plot *p = c->x->plot;
  double **v = calloc((size_t)m->nvar + 1, sizeof *v);
  double *row = calloc((size_t)m->nvar + 1, sizeof *row);
  int rc = v && row ? 0 : diag_error(c->d, loc, "out of memory");
  for (int i = 0; i < m->nvar && !rc; i++) {
    long len;
    char buf[600];
    const char *name = m->var[i];
    if (!strncmp(name, "v(", 2) && strchr(name, ',')) { /* v(a,b) = v(a) - v(b) */
      const char *cm = strchr(name, ',');
      snprintf(buf, sizeof buf, "v(%.*s)-v(%s", (int)(cm - name - 2), name + 2, cm + 1);
      name = buf;
    }
    const an_vec *sc = NULL;
    if (!strncmp(name, "v(", 2) && !strchr(name, ',') && !an_plot_find(p, name)) {
      /* "vdiff" (a let vector) or WHEN v(x)=ymax (a meas result): the
       * measure parser made both v(...) */
      snprintf(buf, sizeof buf, "%.*s", (int)strlen(name) - 3, name + 2);
      sc = an_plot_find(p, buf);
      if (sc && sc->n != 1 && sc->n != p->npts) sc = NULL;
    }
    if (sc) {
      v[i] = malloc((size_t)p->npts * sizeof *v[i]);
      if (!v[i]) rc = diag_error(c->d, loc, "out of memory");
      for (long k = 0; v[i] && k < p->npts; k++) v[i][k] = sc->v[sc->n == 1 ? 0 : k];
    } else if (eval(c, name, loc, &v[i], &len)) {
      rc = -1;
    } else if (len != p->npts) {
      rc = diag_error(c->d, loc, "meas: '%s' is not a vector of the run", m->var[i]);
    }
  }
  for (long k = 0; k < p->npts && !rc; k++) {
    for (int i = 0; i < m->nvar; i++) row[i] = v[i][k];
    an_meas_point(m, p->vec[0].v[k], row);
  }
  for (int i = 0; v && i < m->nvar; i++) free(v[i]);
  free(v);
  free(row);
  return rc;
}

static int cmd_meas(ctl *c, const char *line, const nl_loc *loc) {
  if (need_plot(c, loc, "meas")) return 0;
  an_meas_set m;
  memset(&m, 0, sizeof m);
  const char *args = line + strcspn(line, " \t");
  int rc = an_meas_add(&m, args, loc, c->d);
  if (rc == 0 && !(rc = feed(c, &m, loc))) {
    an_meas_print(&m, stdout, c->d);
    /* the result becomes a scalar vector, as in ngspice (print it, let it) */
    double *sv = malloc(sizeof *sv);
    if (sv && m.n && an_meas_value_at(&m, 0, sv) == 0 &&
        an_plot_set(c->x->plot, an_meas_name(&m, 0), sv, 1) == 0)
      sv = NULL;
    free(sv);
  }
  an_meas_free(&m);
  return rc < 0 ? -1 : 0;
}

static int cmd_fourier(ctl *c, const char *line, const nl_loc *loc) {
  if (need_plot(c, loc, "fourier")) return 0;
  const an_plot *p = c->x->plot;
  an_four f;
  const char *args = line + strcspn(line, " \t");
  if (an_four_parse(&f, args, p->vec[0].v[p->npts - 1], loc, c->d)) return -1;
  double **v = calloc((size_t)f.nvar + 1, sizeof *v);
  double *row = calloc((size_t)f.nvar + 1, sizeof *row);
  int rc = v && row ? 0 : diag_error(c->d, loc, "out of memory");
  for (int i = 0; i < f.nvar && !rc; i++) {
    long len;
    if (eval(c, f.var[i], loc, &v[i], &len)) rc = -1;
    else if (len != p->npts) rc = diag_error(c->d, loc, "fourier: '%s' is not a vector of the run", f.var[i]);
  }
  for (long k = 0; k < p->npts && !rc; k++) {
    for (int i = 0; i < f.nvar; i++) row[i] = v[i][k];
    an_four_point(&f, p->vec[0].v[k], row);
  }
  if (!rc) an_four_print(&f, stdout, NULL, c->d);
  for (int i = 0; v && i < f.nvar; i++) free(v[i]);
  free(v);
  free(row);
  an_four_free(&f);
  return rc;
}

/* print expr ...: scalars as "name = value", vectors as a table */
static int cmd_print(ctl *c, char **w, int n, const nl_loc *loc) {
  if (n < 2) return 0;
  if (!strcmp(w[1], "all") || !strcmp(w[1], "line") || !strcmp(w[1], "col")) {
    warn_once(c, loc, "print all", "is not available (name the vectors)");
    return 0;
  }
  if (need_plot(c, loc, "print")) return 0;
  int rc = 0, nvec = 0;
  double **v = calloc((size_t)n, sizeof *v);
  const char **names = calloc((size_t)n, sizeof *names);
  if (!v || !names) rc = diag_error(c->d, loc, "out of memory");
  for (int i = 1; i < n && !rc; i++) {
    double *x;
    long len;
    if (eval(c, w[i], loc, &x, &len)) {
      rc = -1;
      break;
    }
    if (len == 1) {
      printf("%s = %e\n", w[i], x[0]);
      free(x);
    } else {
      names[nvec] = w[i];
      v[nvec++] = x;
    }
  }
  if (!rc && nvec) {
    const an_plot *p = c->x->plot;
    printf("%-8s%-16s", "Index", "time");
    for (int j = 0; j < nvec; j++) printf("%-16s", names[j]);
    printf("\n");
    for (long k = 0; k < p->npts; k++) {
      printf("%-8ld%-16e", k, p->vec[0].v[k]);
      for (int j = 0; j < nvec; j++) printf("%-16e", v[j][k]);
      printf("\n");
    }
  }
  for (int j = 0; j < nvec; j++) free(v[j]);
  free(v);
  free(names);
  fflush(stdout);
  return rc;
}

static int cmd_let(ctl *c, const char *line, const nl_loc *loc) {
  const char *eq = strchr(line, '=');
  if (!eq) return diag_error(c->d, loc, ".control: expected 'let name = expression'");
  const char *a = line + 3;
  while (isspace((unsigned char)*a)) a++;
  size_t len = (size_t)(eq - a);
  while (len && isspace((unsigned char)a[len - 1])) len--;
  if (!len || len > 200) return diag_error(c->d, loc, ".control: expected 'let name = expression'");
  char name[256];
  memcpy(name, a, len);
  name[len] = 0;
  double *v;
  long n;
  if (eval(c, eq + 1, loc, &v, &n)) return -1;
  if (an_plot_set(c->x->plot, name, v, n)) {
    free(v);
    return diag_error(c->d, loc, "out of memory");
  }
  return 0;
}

static void cmd_set(ctl *c, char **w, int n) {
  for (int i = 1; i < n; i++) {
    const char *v = i + 2 < n && !strcmp(w[i + 1], "=") ? w[i + 2] : NULL;
    if (!strcmp(w[i], "filetype")) c->ascii = v && !strcmp(v, "ascii");
    else if (!strcmp(w[i], "wr_singlescale")) c->singlescale = 1;
    else if (!strcmp(w[i], "wr_vecnames")) c->vecnames = 1;
    if (v) i += 2;
  }
}

static int is_block_start(const char *w) {
  return !strcmp(w, "foreach") || !strcmp(w, "if") || !strcmp(w, "while") ||
         !strcmp(w, "repeat") || !strcmp(w, "dowhile");
}

int an_control_run(const ipsim_options *o, const nl_deck *deck, an_settings *s,
                   an_run_extras *x, diag *d) {
  ctl c = {0};
  c.o = o;
  c.deck = deck;
  c.s = s;
  c.x = x;
  c.d = d;
  int rc = IPSIM_OK;
  for (int li = 0; li < deck->nctl && rc == IPSIM_OK; li++) {
    const char *line = deck->ctl[li].text;
    const nl_loc *loc = &deck->ctl[li].loc;
    char **w;
    int n = an_words(line, &w);
    if (n < 0) return IPSIM_EINPUT;
    if (n == 0) {
      an_words_free(w, n);
      continue;
    }
    const char *cmd = w[0];
    int e = 0, quit = 0;
    /* as in ngspice, a failing meas/print/let/write is reported and the
     * block goes on; only the analyses decide the exit status */
    diag cd;
    diag_init(&cd, d->stream);
    cd.quiet = d->quiet;
    c.d = &cd;
    int is_analysis = !strcmp(cmd, "tran") || !strcmp(cmd, "run") || !strcmp(cmd, "option") ||
                      !strcmp(cmd, "options") || !strcmp(cmd, "opt") || !strcmp(cmd, "save");
    if (is_analysis) c.d = d;
    if (!strcmp(cmd, "tran")) {
      s->have_tran = 0; /* no "second .tran" note: a script sets it */
      e = as_directive(&c, "tran", w, 1, n, loc);
      if (!e) rc = run(&c);
    } else if (!strcmp(cmd, "run")) {
      if (!c.fresh) rc = run(&c);
    } else if (!strcmp(cmd, "op")) {
      warn_once(&c, loc, "op", "is not run on its own (ipsim's transient starts from the DC "
                "operating point)");
    } else if (!strcmp(cmd, "ac") || !strcmp(cmd, "dc") || !strcmp(cmd, "noise") ||
               !strcmp(cmd, "pz") || !strcmp(cmd, "tf") || !strcmp(cmd, "sens")) {
      warn_once(&c, loc, cmd, "is not run from a .control block in ipsim (write .ac as a card; "
                "no .dc, .noise)");
    } else if (!strcmp(cmd, "write")) {
      e = cmd_write(&c, w, n, loc);
    } else if (!strcmp(cmd, "wrdata")) {
      e = cmd_wrdata(&c, w, n, loc);
    } else if (!strcmp(cmd, "meas") || !strcmp(cmd, "measure")) {
      e = cmd_meas(&c, line, loc);
    } else if (!strcmp(cmd, "fourier")) {
      e = cmd_fourier(&c, line, loc);
    } else if (!strcmp(cmd, "print")) {
      e = cmd_print(&c, w, n, loc);
    } else if (!strcmp(cmd, "let")) {
      e = cmd_let(&c, line, loc);
    } else if (!strcmp(cmd, "set")) {
      cmd_set(&c, w, n);
    } else if (!strcmp(cmd, "unset") || !strcmp(cmd, "linearize") || !strcmp(cmd, "destroy") ||
               !strcmp(cmd, "setplot") || !strcmp(cmd, "rusage") || !strcmp(cmd, "version")) {
      /* nothing to do here: one plot, already on the output grid */
    } else if (!strcmp(cmd, "option") || !strcmp(cmd, "options") || !strcmp(cmd, "opt")) {
      /* ngspice keeps any name as a variable: what ipsim does not read is a warning */
      int k = 1;
      for (int i = 1; i < n; i++) {
        int kv = i + 2 < n && !strcmp(w[i + 1], "=");
        if (an_option_known(w[i])) {
          for (int j = 0; j < (kv ? 3 : 1); j++) {
            char *t = w[k];
            w[k++] = w[i + j];
            w[i + j] = t;
          }
        } else {
          diag_warn(d, loc, ".control: option %s is not an ipsim option; ignored", w[i]);
        }
        if (kv) i += 2;
      }
      e = k > 1 ? as_directive(&c, "options", w, 1, k, loc) : 0;
      c.fresh = 0;
    } else if (!strcmp(cmd, "save")) {
      e = as_directive(&c, "save", w, 1, n, loc);
      c.fresh = 0;
    } else if (!strcmp(cmd, "echo")) {
      const char *t = line + 4;
      while (*t == ' ' || *t == '\t') t++;
      printf("%s\n", t);
      fflush(stdout);
    } else if (!strcmp(cmd, "quit") || !strcmp(cmd, "exit")) {
      quit = 1;
    } else if (is_block_start(cmd)) {
      warn_once(&c, loc, cmd, "(a control structure) is not available: its block up to 'end' "
                "is skipped");
      int depth = 1;
      while (depth > 0 && ++li < deck->nctl) {
        char first[24];
        sscanf(deck->ctl[li].text, "%23s", first);
        if (is_block_start(first)) depth++;
        else if (!strcmp(first, "end")) depth--;
      }
    } else {
      warn_once(&c, loc, cmd, "is not available in ipsim's batch subset of .control (tran run "
                "write wrdata meas fourier print let set option save echo quit)");
    }
    an_words_free(w, n);
    d->nwarnings += cd.nwarnings + cd.nerrors;
    c.d = d;
    if (e && is_analysis) rc = IPSIM_EINPUT;
    if (quit) break;
  }
  if (rc == IPSIM_OK && !c.ran) {
    /* a .control block that never runs the analysis: ipsim still writes
     * the deck's .tran waveforms, the output every ipsim run has */
    if (s->have_tran) rc = run(&c);
    else {
      diag_error(d, NULL, "%s: no .tran analysis in the deck or its .control block", o->deck);
      rc = IPSIM_EINPUT;
    }
  }
  return rc;
}
