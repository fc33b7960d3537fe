/* main.c — the ipsim command line: a thin wrapper around ipsim_run(). */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "elements/el.h"
#include "ipsim.h"

static volatile sig_atomic_t stop_flag = 0;

static void on_signal(int sig) {
  (void)sig;
  stop_flag = 1;
}

static void usage(FILE *f) {
  fprintf(f,
          "usage: ipsim [options] deck.cir\n"
          "  -o FILE            output file: .raw (SPICE3 rawfile) or .csv\n"
          "                     (default: the deck's name with .raw)\n"
          "  --ascii            ASCII rawfile instead of binary\n"
          "  --quiet, -q        no progress line, no warnings\n"
          "  --stats            print run statistics\n"
          "  --help-element X   syntax, parameters and signals of element letter X (e.g. d)\n"
          "                     or of an N-device model type\n"
          "  --version          print the version\n"
          "  --help, -h         this text\n"
          "Exit status: 0 ok, 1 bad input, 2 solver failure, 3 output error, 130 interrupted.\n");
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
    printf("  %s parameters:\n", o->model_type || o->letter == 'd' || o->letter == 's' ? "model" : "card");
    for (const el_param *p = o->params; p->name; p++)
      printf("    %-8s %-6s default %-12g %s\n", p->name, p->unit, p->def, p->help);
  }
  if (o->signals) {
    printf("  signals (.save @name[signal]):");
    for (int i = 0; o->signals[i]; i++) printf(" %s", o->signals[i]);
    printf("\n");
  }
  return 0;
}

int main(int argc, char **argv) {
  ipsim_options o;
  memset(&o, 0, sizeof o);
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
    } else if (!strcmp(a, "--stats")) {
      o.stats = 1;
    } else if (!strcmp(a, "--version")) {
      printf("ipsim %s\n", ipsim_version());
      return 0;
    } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(stdout);
      return 0;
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
    } else if (o.deck) {
      fprintf(stderr, "ipsim: more than one deck given ('%s' and '%s')\n", o.deck, a);
      return 1;
    } else {
      o.deck = a;
    }
  }
  if (!o.deck) {
    usage(stderr);
    return 1;
  }
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  o.stop = &stop_flag;
  return ipsim_run(&o);
}
