/* step.c — .step as LTspice users write it (runner.h):
 *   .step param R list 1k 2k 5k
 *   .step param R 1k 5k 1k            (start stop increment)
 *   .step dec param R 1k 1meg 3       (points per decade; oct: per octave)
 * NAME is a top-level .param (each member of the family is the deck re-read
 * with it set, so every expression using it follows), or, as LTspice, a V/I
 * source's value (.step V1 1 5 1; R/C/L values too) or a model parameter
 * (.step dmod(is) list 1e-14 1e-12), set as the stochastic runs set them. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "measure.h"
#include "runner.h"

#define STEP_MAX 10000

static int push(an_step *st, double v, const nl_loc *loc, diag *d) {
  if (st->n >= STEP_MAX) return diag_error(d, loc, ".step: more than %d runs", STEP_MAX);
  double *nv = realloc(st->v, (size_t)(st->n + 1) * sizeof *nv);
  if (!nv) return diag_error(d, loc, "out of memory");
  st->v = nv;
  nv[st->n++] = v;
  return 0;
}

int an_step_parse(an_step *st, const char *text, const nl_deck *deck, const nl_loc *loc, diag *d) {
  memset(st, 0, sizeof *st);
  char **w;
  int n = an_words(text, &w), i = 0, rc = 0;
  if (n < 0) return diag_error(d, loc, "out of memory");
  int mode = 0; /* 0 lin, 1 dec, 2 oct */
  if (i < n && (!strcmp(w[i], "lin") || !strcmp(w[i], "dec") || !strcmp(w[i], "oct")))
    mode = w[i][0] == 'l' ? 0 : w[i][0] == 'd' ? 1 : 2, i++;
  if (i < n && !strcmp(w[i], "param")) i++;
  if (i >= n) {
    rc = diag_error(d, loc, ".step: expected '.step param name list v1 v2 ...' or '.step param "
                    "name start stop increment'");
    goto done;
  }
  int known = 0;
  for (int j = 0; j < deck->nparams; j++) known |= !strcmp(deck->param_names[j], w[i]);
  /* LTspice also steps a source's value (.step V1 1 5 1) and a model parameter
   * (.step dmod(is) ...): the stochastic runs' names "v1:dc", "dmod:is" */
  char set[600] = "";
  const char *lp = strchr(w[i], '(');
  if (!known && lp && w[i][strlen(w[i]) - 1] == ')') {
    snprintf(set, sizeof set, "%.*s:%.*s", (int)(lp - w[i]), w[i], (int)strlen(lp + 1) - 1, lp + 1);
    char mname[300];
    snprintf(mname, sizeof mname, "%.*s", (int)(lp - w[i]), w[i]);
    known = nl_find_model(deck, mname) != NULL;
  } else if (!known) {
    for (int j = 0; j < deck->ncards && !known; j++)
      if (!strcmp(deck->cards[j].name, w[i]) && (deck->cards[j].letter == 'v' || deck->cards[j].letter == 'i' ||
                                                 deck->cards[j].letter == 'r' || deck->cards[j].letter == 'c' ||
                                                 deck->cards[j].letter == 'l')) {
        char letter = deck->cards[j].letter;
        snprintf(set, sizeof set, "%s:%s", w[i],
                 letter == 'v' || letter == 'i' ? "dc" : letter == 'r' ? "r" : letter == 'c' ? "c" : "l");
        known = 1;
      }
  }
  if (!known) {
    rc = diag_error(d, loc, ".step %s: no top-level .param, V/I/R/C/L element or model(parameter) "
                    "named '%s'", w[i], w[i]);
    goto done;
  }
  st->name = malloc(strlen(w[i]) + 1);
  st->set = malloc(strlen(set[0] ? set : w[i]) + 1);
  if (!st->name || !st->set) {
    rc = diag_error(d, loc, "out of memory");
    goto done;
  }
  strcpy(st->set, set[0] ? set : w[i]);
  strcpy(st->name, w[i++]);
  double a[3];
  if (i < n && !strcmp(w[i], "list")) {
    for (i++; i < n && !rc; i++) {
      if (nl_parse_number(w[i], &a[0])) rc = diag_error(d, loc, ".step: '%s' is not a number", w[i]);
      else rc = push(st, a[0], loc, d);
    }
    if (!rc && st->n == 0) rc = diag_error(d, loc, ".step %s list: no values", st->name);
    goto done;
  }
  if (n - i != 3) {
    rc = diag_error(d, loc, ".step %s: expected 'list v1 v2 ...' or 'start stop %s'", st->name,
                    mode ? "points" : "increment");
    goto done;
  }
  for (int j = 0; j < 3; j++)
    if (nl_parse_number(w[i + j], &a[j])) {
      rc = diag_error(d, loc, ".step: '%s' is not a number", w[i + j]);
      goto done;
    }
  if (mode == 0) {
    if (a[2] == 0 || (a[1] - a[0]) / a[2] < 0) {
      rc = diag_error(d, loc, ".step %s: the increment %g does not go from %g to %g", st->name,
                      a[2], a[0], a[1]);
      goto done;
    }
    long cnt = (long)floor((a[1] - a[0]) / a[2] * (1 + 1e-12) + 1e-9) + 1;
    for (long k = 0; k < cnt && !rc; k++) rc = push(st, a[0] + (double)k * a[2], loc, d);
  } else {
    if (!(a[0] > 0) || !(a[1] >= a[0]) || !(a[2] >= 1)) {
      rc = diag_error(d, loc, ".step %s: %s needs 0 < start <= stop and points >= 1", st->name,
                      mode == 1 ? "dec" : "oct");
      goto done;
    }
    double r = pow(mode == 1 ? 10.0 : 2.0, 1.0 / floor(a[2]));
    for (double v = a[0]; v <= a[1] * (1 + 1e-9) && !rc; v *= r) rc = push(st, v, loc, d);
  }
done:
  an_words_free(w, n);
  if (rc) an_step_free(st);
  return rc;
}

void an_step_free(an_step *st) {
  free(st->name);
  free(st->set);
  free(st->v);
  memset(st, 0, sizeof *st);
}
