/* main.c — the ipsim command line: a thin wrapper around ipsim_run(). */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/units.h"
#include "elements/el.h"
#include "netlist/nl.h"
#include "ipsim.h"
#include "output/plot.h"

static volatile sig_atomic_t stop_flag = 0;
static volatile sig_atomic_t writing = 0;

/* Before the output file exists (reading, flattening, building a deck of a
 * million instances takes seconds) there is nothing to save: end at once.
 * After, ask the run to stop; it leaves a valid file and exits 130. */
static void on_signal(int sig) {
  (void)sig;
  if (!writing) {
    static const char msg[] = "ipsim: interrupted\n";
    ssize_t n = write(2, msg, sizeof msg - 1);
    (void)n;
    _exit(130);
  }
  stop_flag = 1;
}

static void usage(FILE *f) {
  fprintf(f,
          "usage: ipsim [options] deck.cir\n"
          "  -o FILE            output file: .raw (SPICE3 rawfile) or .csv\n"
          "                     (default: the deck's name with .raw)\n"
          "  --ascii            ASCII rawfile instead of binary\n"
          "  --quiet, -q        no progress line (warnings and errors still print)\n"
          "  --no-warnings      no warnings (errors still print)\n"
          "  --stats            print run statistics (steps, events, factorizations, time)\n"
          "  --output W         rawfile instants: 'grid' (tstep, the default), 'events'\n"
          "                     (grid + both sides of every switching event), 'steps'\n"
          "                     (every accepted step + both sides of every event)\n"
          "  --method M         integrator: 'trbdf2' or 'ida' (overrides .options method=)\n"
          "  --fidelity F       switching cells run 'switching' or 'average' (overrides\n"
          "                     .options fidelity=; a cell's own fidelity= wins)\n"
          "  --phasor F         the ac network (machines' stators, bus, filters, bridges'\n"
          "                     ac sides) as dynamic phasors at F Hz, exact for R L C and\n"
          "                     sources (overrides .options phasor=; 0: instantaneous)\n"
          "  -j N               stochastic analysis (.SAMPLING): N runs at a time on this\n"
          "                     machine (under mpirun: per rank)\n"
          "  --keep-samples     also keep every sample's rawfile (OUT.sNNNNNN.raw) and\n"
          "                     the sample table OUT.samples.csv\n"
          "  --plot FILE        plot --signals against time into FILE.png, .svg or .pdf:\n"
          "                     of the rawfiles given (file.raw ...), or of the deck's\n"
          "                     output after its run; mean(s) +- std(s) of a stochastic\n"
          "                     run as a band; axes with quantity and unit\n"
          "  --signals LIST     comma-separated signals for --plot: \"v(a),v(a,b),@m[te]\"\n"
          "                     (default: every vector of a file with at most 8)\n"
          "  --plot-window T0,T1  --plot's time axis (default: the files' span)\n"
          "  --plot-title TEXT  a title above the panels\n"
          "  --plot-labels LIST legend labels, one per rawfile (default: file names)\n"
          "  --plot-ylabels LIST  y axis labels, one per signal, \"ship speed (m/s)\" (the\n"
          "                     unit in parentheses; empty: from the signal tables)\n"
          "  --compare          run the deck at switching and at average fidelity and print\n"
          "                     a verdict per signal class (pass/fail against --compare-tol),\n"
          "                     then the differences per vector\n"
          "  --compare-tol R    --compare's tolerance: relative RMS of the carrier-averaged\n"
          "                     difference (default 0.01)\n"
          "  --compare-all      --compare: every vector in the table, not only the top 20\n"
          "  --keep-raw         --compare: keep PREFIX_switching.raw, PREFIX_average.raw and\n"
          "                     PREFIX_compare.raw (-o PREFIX, default the deck's name)\n"
          "  --compare-period T averaging window for --compare (s; default: the hbridge\n"
          "                     cells' 1/fc, else the bridge6 cells' 1/(6 f))\n"
          "  --compare-from T0  --compare: statistics and PREFIX_compare.raw from T0 (s) on\n"
          "  --help-element X   syntax, parameters and signals of element letter X (e.g. d)\n"
          "                     or of an N-device model type\n"
          "  --list-elements    every element kind as Markdown (doc/elements.md)\n"
          "  --version          print the version\n"
          "  --help, -h         this text\n"
          "Before solving, the circuit is checked for nodes with no path to ground, loops of\n"
          "voltage sources (and, without uic, of sources and inductors) and nodes that only\n"
          "capacitors or current sources reach (without uic): each an error file:line:col.\n"
          "Environment: IPSIM_CHECK=1 verifies every restart state after an event;\n"
          "IPSIM_DEBUG=1 traces events and switching on stderr; IPSIM_STEPSTATS=1 prints\n"
          "which unknowns led the local error of the steps, and the BDF orders used.\n"
          "Exit status: 0 ok, 1 bad input, 2 solver failure, 3 output error, 130 interrupted.\n"
          "See ipsim(1) (doc/ipsim.1) and doc/netlist.md.\n");
}

/* --help-element: a letter (r, d, s, ...) or a device model type (N cards). */
static int help_element(const char *name) {
  const el_ops *o = el_lookup_model_type(name);
  if (!o && name[0] && !name[1]) o = el_lookup((char)(name[0] | 0x20));
  if (!o) {
    fprintf(stderr, "ipsim: unknown element '%s'; letters:", name);
    for (int i = 0; i < el_count(); i++)
      if (!el_at(i)->model_type) fprintf(stderr, " %c", el_at(i)->letter - 32);
    fprintf(stderr, "; N-device model types:");
    for (int i = 0; i < el_count(); i++)
      if (el_at(i)->model_type) fprintf(stderr, " %s", el_at(i)->model_type);
    fprintf(stderr, "\n");
    return 1;
  }
  printf("%c — %s%s%s\n  %s\n", o->letter - 32, o->kind, o->model_type ? ", .model type " : "",
         o->model_type ? o->model_type : "", o->syntax);
  if (o->params) {
    printf("  %s parameters:\n", o->model_type || o->letter == 'd' || o->letter == 's' || o->letter == 'w' ? "model" : "card");
    for (const el_param *p = o->params; p->name; p++) {
      char def[32]; /* NAN: computed when not given (a machine's f0, a cell's fidelity) */
      if (isnan(p->def)) snprintf(def, sizeof def, "(none)");
      else snprintf(def, sizeof def, "%g", p->def);
      printf("    %-8s %-6s default %-12s %s\n", p->name, p->unit, def, p->help);
    }
  }
  if (o->signals) {
    printf("  signals (.save @name[signal]):\n");
    for (int i = 0; o->signals[i]; i++) {
      const el_signal_unit *u = o->signal_units ? &o->signal_units[i] : NULL;
      printf("    %-10s %s%s%s%s\n", o->signals[i], u ? u->quantity : "", u && *u->unit ? " (" : "",
             u && *u->unit ? u->unit : "", u && *u->unit ? ")" : "");
    }
  }
  if (o->notes) printf("  notes:\n%s\n", o->notes);
  return 0;
}

/* Markdown cell: '|' escaped. */
static void md_cell(const char *t) {
  for (; t && *t; t++) {
    if (*t == '|') putchar('\\');
    putchar(*t);
  }
}

static void md_number(double v) {
  if (isnan(v)) printf("(none)");
  else printf("%g", v);
}

/* --list-elements: the element reference, from the el_ops tables (the
 * source of doc/elements.md; tests/doc_elements.sh keeps them equal). */
static int list_elements(void) {
  printf("# ipsim element reference\n\n"
         "Generated by `ipsim --list-elements` from the elements' parameter tables\n"
         "(src/elements/*.c); do not edit: regenerate with\n"
         "`build/ipsim --list-elements > doc/elements.md` (tests/doc_elements.sh checks it).\n"
         "Parameters without a unit are dimensionless; \"(none)\" means computed when not given.\n");
  for (int i = 0; i < el_count(); i++) {
    const el_ops *o = el_at(i);
    if (o->model_type)
      printf("\n## %s (N card, `.model name %s`)\n\n", o->kind, o->model_type);
    else
      printf("\n## %c — %s\n\n", o->letter - 32, o->kind);
    printf("    %s\n", o->syntax ? o->syntax : "");
    if (o->params) {
      int card = !(o->model_type || o->letter == 'd' || o->letter == 's');
      printf("\n%s parameters:\n\n| name | unit | default | meaning |\n|---|---|---|---|\n",
             card ? "Card" : "Model");
      for (const el_param *p = o->params; p->name; p++) {
        printf("| `%s` | ", p->name);
        md_cell(p->unit);
        printf(" | ");
        md_number(p->def);
        printf(" | ");
        md_cell(p->help);
        printf(" |\n");
      }
    }
    if (o->signals) {
      printf("\nSignals (`.save @name[signal]`, written to the rawfile):");
      for (int j = 0; o->signals[j]; j++) {
        const el_signal_unit *u = o->signal_units ? &o->signal_units[j] : NULL;
        printf("%s `%s`", j ? "," : "", o->signals[j]);
        if (u) printf(" %s%s%s%s", u->quantity, *u->unit ? " (" : "", u->unit, *u->unit ? ")" : "");
      }
      printf("\n");
    }
    if (o->notes) {
      printf("\nNotes:\n\n");
      md_cell(o->notes);
      printf("\n");
    }
  }
  return 0;
}

static int ends_with(const char *s, const char *t) {
  size_t n = strlen(s), m = strlen(t);
  return n >= m && !strcmp(s + n - m, t);
}

int main(int argc, char **argv) {
  ipsim_options o;
  memset(&o, 0, sizeof o);
  const char *plot = NULL, *signals = NULL, *files[64];
  plot_opts po = {0, 0, NULL, NULL, an_vector_unit, NULL};
  int nfiles = 0;
  int compare = 0;
  ipsim_compare_opts co = {0, 0, 0.01, 0, 0};
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "-o")) {
      if (++i >= argc) {
        fprintf(stderr, "ipsim: -o needs a file name\n");
        return 1;
      }
      o.out = argv[i];
    } else if (!strcmp(a, "--ascii")) {
      o.ascii = 1;
    } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
      o.quiet = 1;
    } else if (!strcmp(a, "--no-warnings")) {
      o.no_warnings = 1;
    } else if (!strcmp(a, "--stats")) {
      o.stats = 1;
    } else if (!strcmp(a, "--output")) {
      const char *v = ++i < argc ? argv[i] : "";
      o.output = !strcmp(v, "grid") ? 1 : !strcmp(v, "events") ? 2 : !strcmp(v, "steps") ? 3 : 0;
      if (!o.output) {
        fprintf(stderr, "ipsim: --output needs 'grid', 'events' or 'steps'\n");
        return 1;
      }
    } else if (!strcmp(a, "--method")) {
      const char *v = ++i < argc ? argv[i] : "";
      o.method = !strcmp(v, "ida") ? 1 : !strcmp(v, "trbdf2") ? 2 : 0;
      if (!o.method) {
        fprintf(stderr, "ipsim: --method needs 'ida' or 'trbdf2'\n");
        return 1;
      }
    } else if (!strcmp(a, "--fidelity")) {
      if (++i >= argc || (strcmp(argv[i], "switching") && strcmp(argv[i], "average"))) {
        fprintf(stderr, "ipsim: --fidelity needs 'switching' or 'average'\n");
        return 1;
      }
      o.fidelity = strcmp(argv[i], "average") ? 1 : 2;
    } else if (!strcmp(a, "--phasor")) {
      char *end = NULL;
      double f = ++i < argc ? strtod(argv[i], &end) : NAN;
      if (!end || *end || !(f >= 0) || !(f < 1e9)) {
        fprintf(stderr, "ipsim: --phasor needs the network frequency in Hz (0: instantaneous)\n");
        return 1;
      }
      o.phasor_cli = 1;
      o.phasor = f;
    } else if (!strcmp(a, "-j") || (!strncmp(a, "-j", 2) && a[2])) {
      const char *v = a[2] ? a + 2 : ++i < argc ? argv[i] : NULL;
      char *end;
      long n = v ? strtol(v, &end, 10) : 0;
      if (!v || *end || n < 1 || n > 4096) {
        fprintf(stderr, "ipsim: -j needs a number of jobs (1..4096)\n");
        return 1;
      }
      o.jobs = (int)n;
    } else if (!strcmp(a, "--plot") || !strcmp(a, "--signals")) {
      if (++i >= argc) {
        fprintf(stderr, "ipsim: %s needs %s\n", a, a[2] == 'p' ? "a file name (.png, .svg or .pdf)" : "a list of signals");
        return 1;
      }
      *(a[2] == 'p' ? &plot : &signals) = argv[i];
    } else if (!strcmp(a, "--plot-window")) {
      char *end = NULL;
      if (++i < argc) {
        po.t0 = strtod(argv[i], &end);
        if (*end == ',') po.t1 = strtod(end + 1, &end);
      }
      if (i >= argc || *end || !(po.t1 > po.t0)) {
        fprintf(stderr, "ipsim: --plot-window needs T0,T1 with T1 > T0 (seconds)\n");
        return 1;
      }
    } else if (!strcmp(a, "--plot-title") || !strcmp(a, "--plot-labels")) {
      if (++i >= argc) {
        fprintf(stderr, "ipsim: %s needs a value\n", a);
        return 1;
      }
      *(a[7] == 't' ? &po.title : &po.labels) = argv[i];
    } else if (!strcmp(a, "--plot-ylabels")) {
      if (++i >= argc) {
        fprintf(stderr, "ipsim: --plot-ylabels needs a list (\",ship speed (m/s)\")\n");
        return 1;
      }
      po.ylabels = argv[i];
    } else if (!strcmp(a, "--keep-samples")) {
      o.keep_samples = 1;
    } else if (!strcmp(a, "--compare")) {
      compare = 1;
    } else if (!strcmp(a, "--compare-period")) {
      if (++i >= argc || nl_parse_number(argv[i], &co.period) || !(co.period > 0)) {
        fprintf(stderr, "ipsim: --compare-period needs a positive time (e.g. 1m, 200u)\n");
        return 1;
      }
      compare = 1;
    } else if (!strcmp(a, "--compare-from")) {
      if (++i >= argc || nl_parse_number(argv[i], &co.from) || !(co.from >= 0)) {
        fprintf(stderr, "ipsim: --compare-from needs a time >= 0 (e.g. 0.1, 50m)\n");
        return 1;
      }
      compare = 1;
    } else if (!strcmp(a, "--compare-tol")) {
      if (++i >= argc || nl_parse_number(argv[i], &co.tol) || !(co.tol > 0)) {
        fprintf(stderr, "ipsim: --compare-tol needs a positive relative tolerance (e.g. 0.01)\n");
        return 1;
      }
      compare = 1;
    } else if (!strcmp(a, "--compare-all")) {
      co.all = 1;
      compare = 1;
    } else if (!strcmp(a, "--keep-raw")) {
      co.keep = 1;
      compare = 1;
    } else if (!strcmp(a, "--version")) {
      printf("ipsim %s\n", ipsim_version());
      return 0;
    } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(stdout);
      return 0;
    } else if (!strcmp(a, "--list-elements")) {
      return list_elements();
    } else if (!strcmp(a, "--help-element")) {
      if (++i >= argc) {
        fprintf(stderr, "ipsim: --help-element needs an element letter\n");
        return 1;
      }
      return help_element(argv[i]);
    } else if (a[0] == '-' && a[1]) {
      fprintf(stderr, "ipsim: unknown option '%s'\n", a);
      usage(stderr);
      return 1;
    } else if (nfiles == 64) {
      fprintf(stderr, "ipsim: too many files\n");
      return 1;
    } else {
      files[nfiles++] = a;
      o.deck = files[0];
    }
  }
  if (signals && !plot) {
    fprintf(stderr, "ipsim: --signals chooses what --plot draws: give --plot FILE.png|svg|pdf\n");
    return 1;
  }
  int rawonly = nfiles > 0;
  for (int i = 0; i < nfiles; i++) rawonly &= ends_with(files[i], ".raw");
  if (plot && rawonly) { /* plot existing rawfiles */
    diag d;
    diag_init(&d, stderr);
    int prc = plot_rawfiles(plot, signals, nfiles, files, &po, &d) ? 1 : 0;
    plot_release_caches();
    return prc;
  }
  if (nfiles > 1) {
    fprintf(stderr, "ipsim: more than one deck given ('%s' and '%s')\n", files[0], files[1]);
    return 1;
  }
  if (!o.deck) {
    if (argc == 1) usage(stderr); /* bare `ipsim`: the usage; with options, one line */
    else fprintf(stderr, "ipsim: no deck given (ipsim [options] deck.cir; ipsim --help)\n");
    return 1;
  }
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  o.stop = &stop_flag;
  o.writing = &writing;
  if (compare) {
    writing = 1; /* ipsim_compare stops its runs on stop_flag */
    if (o.fidelity) {
      fprintf(stderr, "ipsim: --compare runs both fidelities: drop --fidelity\n");
      return 1;
    }
    return ipsim_compare(&o, &co, o.out);
  }
  int rc = ipsim_run(&o);
  if (rc == 0 && plot) { /* the deck's output, as ipsim_run named it */
    char buf[4096];
    const char *out = o.out;
    if (!out) {
      snprintf(buf, sizeof buf, "%s", o.deck);
      char *dot = strrchr(buf, '.'), *slash = strrchr(buf, '/');
      if (dot && (!slash || dot > slash)) *dot = 0;
      strncat(buf, ".raw", sizeof buf - strlen(buf) - 1);
      out = buf;
    }
    if (!ends_with(out, ".raw")) {
      fprintf(stderr, "ipsim: --plot reads a rawfile; the output is %s\n", out);
      return 1;
    }
    diag d;
    diag_init(&d, stderr);
    rc = plot_rawfiles(plot, signals, 1, &out, &po, &d) ? 3 : 0;
    plot_release_caches();
  }
  return rc;
}
