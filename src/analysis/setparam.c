/* setparam.c — set one parameter of a flat deck, for the stochastic runs
 * (Xyce's names: "r1:r" = instance parameter r of element r1, "dmod:is" =
 * parameter is of model dmod, a plain name = a .param). */
#include <stdlib.h>
#include <string.h>

#include "../elements/el.h"
#include "analysis.h"

/* the card's own value, by letter: R 10k, C 1u, L 1m, V/I [dc] 5 */
static const char *primary_key(char letter) {
  switch (letter) {
  case 'r': return "r";
  case 'c': return "c";
  case 'l': return "l";
  case 'v': case 'i': return "dc";
  default: return NULL;
  }
}

static int set_card(nl_card *c, const char *key, double v) {
  for (int i = 0; i + 2 < c->ntok; i++)
    if (c->tok[i].kind == NL_WORD && !strcmp(c->tok[i].text, key) &&
        c->tok[i + 1].kind == NL_EQUALS && c->tok[i + 2].kind == NL_NUMBER) {
      c->tok[i + 2].num = v;
      return 0;
    }
  const char *pk = primary_key(c->letter);
  int nn, nr;
  if (!pk || strcmp(pk, key) || el_card_shape(NULL, c->letter, c, &nn, &nr) || nn < 0) return -1;
  int i = nn + nr;
  if (i < c->ntok && c->tok[i].kind == NL_WORD && !strcmp(c->tok[i].text, "dc")) i++;
  if (i < c->ntok && c->tok[i].kind == NL_NUMBER) {
    c->tok[i].num = v;
    return 0;
  }
  return -1;
}

static int set_model(nl_deck *deck, nl_model *m, const char *key, double v, const nl_loc *loc) {
  (void)deck;
  for (int i = 0; i < m->nparam; i++)
    if (!strcmp(m->param[i].key, key)) {
      m->param[i].num = v;
      free(m->param[i].word); /* a sampled value replaces a word ("mode=unipolar") */
      m->param[i].word = NULL;
      return 0;
    }
  /* not written on the .model card: add it (the element's own parse then
   * rejects a key it does not know, with the model named) */
  nl_model_param *p = realloc(m->param, (size_t)(m->nparam + 1) * sizeof *p);
  if (!p) return -1;
  m->param = p;
  size_t n = strlen(key) + 1;
  p[m->nparam].key = malloc(n);
  if (!p[m->nparam].key) return -1;
  memcpy(p[m->nparam].key, key, n);
  p[m->nparam].num = v;
  p[m->nparam].word = NULL;
  p[m->nparam].loc = *loc;
  m->nparam++;
  return 0;
}

int an_set_param(nl_deck *deck, const char *name, double v, const nl_loc *loc, diag *d) {
  const char *colon = strrchr(name, ':');
  if (!colon) {
    for (int i = 0; i < deck->nparams; i++)
      if (!strcmp(deck->param_names[i], name)) return 0;
    return diag_error(d, loc, ".sampling: no top-level .param named '%s' (an element or model "
                      "parameter is written element:param, e.g. r1:r)", name);
  }
  char obj[256];
  size_t n = (size_t)(colon - name);
  if (n == 0 || n >= sizeof obj || !colon[1])
    return diag_error(d, loc, ".sampling: expected element:param or model:param, not '%s'", name);
  memcpy(obj, name, n);
  obj[n] = 0;
  const char *key = colon + 1;
  for (int i = 0; i < deck->ncards; i++)
    if (!strcmp(deck->cards[i].name, obj)) {
      if (!set_card(&deck->cards[i], key, v)) return 0;
      return diag_error(d, loc, ".sampling: element %s has no numeric parameter '%s' on its card "
                        "(write it as %s=value, or use its value's name: r, c, l or dc)", obj, key, key);
    }
  for (int i = 0; i < deck->nmodels; i++)
    if (!strcmp(deck->models[i].name, obj)) {
      if (set_model(deck, &deck->models[i], key, v, loc)) return diag_error(d, loc, "out of memory");
      return 0;
    }
  return diag_error(d, loc, ".sampling: no element or model named '%s' (in '%s')", obj, name);
}
