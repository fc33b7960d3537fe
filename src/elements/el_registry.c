/* el_registry.c — the table of element kinds.  A new kind is one line here. */
#include "el.h"

extern const el_ops el_resistor, el_capacitor, el_inductor, el_mutual, el_vsource,
    el_isource, el_vcvs, el_vccs, el_cccs, el_ccvs, el_diode, el_switch;

static const el_ops *const registry[] = {
    &el_resistor, &el_capacitor, &el_inductor, &el_mutual, &el_vsource, &el_isource,
    &el_vcvs,     &el_vccs,      &el_cccs,     &el_ccvs,   &el_diode,   &el_switch,
};

int el_count(void) { return (int)(sizeof registry / sizeof registry[0]); }
const el_ops *el_at(int i) { return i >= 0 && i < el_count() ? registry[i] : NULL; }

const el_ops *el_lookup(char letter) {
  for (int i = 0; i < el_count(); i++)
    if (registry[i]->letter == letter) return registry[i];
  return NULL;
}

int el_card_shape(void *ctx, char letter, const nl_card *card, int *n_nodes, int *n_refs) {
  (void)ctx;
  (void)card;
  const el_ops *o = el_lookup(letter);
  if (!o) return -1;
  *n_nodes = o->n_nodes;
  *n_refs = o->n_refs;
  return 0;
}
