/* build.c — from a flat deck to an assembled circuit: one element per card,
 * unknowns claimed, Jacobian pattern declared and compressed, root
 * functions numbered. */
#include <stdlib.h>
#include <string.h>

#include "../elements/el.h"
#include "analysis.h"
#include "../elements/indmachine.h"

static el_inst *new_element(const el_ops *o, const nl_card *c) {
  el_inst *e = calloc(1, o->size);
  if (!e) return NULL;
  size_t n = strlen(c->name) + 1;
  e->name = malloc(n);
  if (!e->name) {
    free(e);
    return NULL;
  }
  memcpy(e->name, c->name, n);
  e->ops = o;
  e->loc = c->loc;
  return e;
}

double an_phasor_freq(const an_settings *s) {
  if (s->phasor_cli) return s->phasor_f_cli;
  return s->fidelity_cli == 1 + EL_FIDELITY_SWITCHING ? 0 : s->phasor_f;
}

ckt *an_build(const nl_deck *deck, const an_settings *s, diag *d) {
  ckt *k = ckt_new(d);
  if (!k) {
    diag_error(d, NULL, "out of memory");
    return NULL;
  }
  k->gmin = s->gmin;
  k->phasor_w = 2 * M_PI * an_phasor_freq(s);
  for (int i = 0; i < deck->ncards; i++) {
    const nl_card *c = &deck->cards[i];
    const el_ops *o = el_lookup_card(c, deck, d);
    if (!o) goto fail;
    el_inst *e = new_element(o, c);
    if (!e || ckt_add_element(k, e)) {
      if (e) {
        free(e->name);
        free(e);
      }
      diag_error(d, &c->loc, "out of memory");
      goto fail;
    }
    el_build b = {.k = k, .deck = deck, .card = c, .ops = o, .inst = e, .d = d, .pos = 0,
                  .tstep = s->tran.tstep, .tstop = s->tran.tstop,
                  .fidelity = s->fidelity_cli ? s->fidelity_cli - 1 : s->fidelity};
    if (o->parse && o->parse(e, &b)) goto fail;
  }
  if (k->phasor_w > 0 && an_phasor_domain(k, d)) goto fail;
  /* Measured on netlists/ddg51.cir (averaged, 10 s, phasor network, reltol
   * 1e-2): with the motors in the stationary frame their torque came out
   * 31 % low -- over long steps the machines' supply-frequency states and
   * the controller's angle collect different phase errors and the field
   * orientation is lost; in the rotor frame (indmachine_rotor.c) with the
   * controller's theta_e as an angle, 0.063 %.  So warn for that mix only. */
  if (k->phasor_w > 0 && s->tran.reltol > 1.0001e-3)
    for (int i = 0; i < k->nel; i++)
      if (el_indmachine_rotor(k->el[i]) == 0) {
        diag_warn(d, NULL,
                  "%s: a stationary-frame induction machine with a phasor network at reltol=%g "
                  "loses field orientation over long steps (the ship's torque 31 %% off at "
                  "1e-2); use frame=rotor or reltol <= 1e-3",
                  k->el[i]->name, s->tran.reltol);
        break;
      }
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (e->ops->setup && e->ops->setup(e, k)) goto fail;
  }
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (e->ops->stamp && e->ops->stamp(e, k)) goto fail;
    e->root0 = k->nroots;
    if (e->ops->nroots) k->nroots += e->ops->nroots(e);
  }
  if (k->n == 0) {
    diag_error(d, NULL, "%s: the deck has no elements", deck->nfiles ? deck->files[0] : "deck");
    goto fail;
  }
  if (ckt_compress(k)) goto fail;
  return k;
fail:
  ckt_free(k);
  return NULL;
}
