/* el_registry.c — the table of element kinds.  A new kind is one line here. */
#include <string.h>

#include "el.h"

extern const el_ops el_resistor, el_capacitor, el_inductor, el_mutual, el_vsource,
    el_isource, el_vcvs, el_vccs, el_cccs, el_ccvs, el_diode, el_switch;
extern const el_ops el_bsource; /* behavioral source (bsource.c, bexpr.c) */
extern const el_ops el_cswitch; /* current-controlled switch (cswitch.c) */
extern const el_ops el_propeller, el_hull, el_sea; /* hydrodynamics (propeller.c, hull.c, sea.c) */
extern const el_ops el_syncmachine; /* synchronous machine (syncmachine.c) */
extern const el_ops el_bridge6; /* six-pulse diode bridge cell (bridge6.c) */
extern const el_ops el_hbridge;     /* H-bridge cell with its PWM modulator (hbridge.c) */
extern const el_ops el_indmachine;  /* m-phase induction machine (indmachine.c) */
extern const el_ops el_ifoc; /* field-oriented drive controller (ifoc.c, ifoc_law.c) */

static const el_ops *const registry[] = {
    &el_resistor, &el_capacitor, &el_inductor, &el_mutual, &el_vsource, &el_isource,
    &el_vcvs,     &el_vccs,      &el_cccs,     &el_ccvs,   &el_diode,   &el_switch,
    &el_bsource,  &el_cswitch,
    &el_propeller, &el_hull, &el_sea,
    &el_syncmachine,
    &el_bridge6,
    &el_hbridge,
    &el_indmachine,
    &el_ifoc,
};

int el_count(void) { return (int)(sizeof registry / sizeof registry[0]); }
const el_ops *el_at(int i) { return i >= 0 && i < el_count() ? registry[i] : NULL; }

const el_ops *el_lookup(char letter) {
  for (int i = 0; i < el_count(); i++)
    if (registry[i]->letter == letter && !registry[i]->model_type) return registry[i];
  return NULL;
}

const el_ops *el_lookup_model_type(const char *type) {
  for (int i = 0; i < el_count(); i++)
    if (registry[i]->model_type && !strcmp(registry[i]->model_type, type)) return registry[i];
  return NULL;
}

/* Index of an N card's model token: the last of the leading words. */
static int model_token(const nl_card *c) {
  int n = 0;
  while (n < c->ntok && c->tok[n].kind == NL_WORD && !(n + 1 < c->ntok && c->tok[n + 1].kind == NL_EQUALS))
    n++;
  return n - 1;
}

const el_ops *el_lookup_card(const nl_card *c, const nl_deck *deck, diag *d) {
  if (c->letter != 'n') {
    const el_ops *o = el_lookup(c->letter);
    if (!o) diag_error(d, &c->loc, "%s: unknown element type '%c'", c->name, c->letter);
    return o;
  }
  int i = model_token(c);
  if (i < 0) {
    diag_error(d, &c->loc, "%s: a device card needs nodes and a model name", c->name);
    return NULL;
  }
  const nl_model *m = nl_find_model(deck, c->tok[i].text);
  if (!m) {
    diag_error(d, &c->tok[i].loc, "%s: unknown model near '%s'", c->name, c->tok[i].text);
    return NULL;
  }
  const el_ops *o = el_lookup_model_type(m->type);
  if (!o) {
    char known[512] = "";
    for (int k = 0; k < el_count(); k++)
      if (registry[k]->model_type && strlen(known) + strlen(registry[k]->model_type) + 2 < sizeof known) {
        strcat(known, " ");
        strcat(known, registry[k]->model_type);
      }
    diag_error(d, &m->loc, "model %s: unknown device type '%s' (known:%s)", m->name, m->type,
               known[0] ? known : " none");
  }
  return o;
}

int el_card_shape(void *ctx, char letter, const nl_card *card, int *n_nodes, int *n_refs) {
  (void)ctx;
  (void)card;
  if (letter == 'n') { /* nodes, then the model name: the front end counts them */
    *n_nodes = -1;
    *n_refs = 0;
    return 0;
  }
  const el_ops *o = el_lookup(letter);
  if (!o) return -1;
  *n_nodes = o->n_nodes;
  *n_refs = o->n_refs;
  return 0;
}
