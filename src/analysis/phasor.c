/* phasor.c — which part of the circuit is the ac network that runs as
 * dynamic phasors (.options phasor=F, --phasor F).
 *
 * Why.  An averaged ship still carries its 60 Hz generator, bus and harmonic
 * filter as instantaneous (abc) waveforms: IDA then needs 20-40 steps per
 * cycle whatever the tolerance (BDF5 on a sinusoid, and a machine Jacobian
 * that turns with the rotor), ~5,000 steps per simulated second, and 110 s
 * of ship motion cost 49 s of CPU.  As complex envelopes X(t) of
 * x(t) = Re{X(t) e^{j w0 t}} (the shifted-frequency / dynamic-phasor form of
 * EMTP-type tools) the same network is constant in steady state and the
 * step follows the slow dynamics only.
 *
 * Exactness.  For R, L, C and sources the envelope equations are exact,
 * transients included: v = L di/dt becomes V = L (dI/dt + j w0 I), i = C dv/dt
 * becomes I = C (dV/dt + j w0 V), and Re{X e^{j w0 t}} of their solution is
 * the instantaneous solution (the network is linear with real coefficients).
 * The boundary devices are where modelling enters: the synchronous machine
 * couples to the positive-sequence envelope of its terminals (it sees no
 * negative-sequence voltage) and the diode bridge's average-value model to
 * the positive-sequence fundamental (as its abc form does) — see
 * syncmachine.c and bridge6.c.
 *
 * Which nodes.  The network starts at the ac ports of the boundary devices
 * (el_ops.phasor_ports: a machine's stator, a bridge's ac side, a SIN source
 * at the phasor frequency) and spreads
 * through every element whose kind has an envelope form (el_ops.phasor_ok);
 * it stops at ground and at the boundary devices.  Any other element that
 * touches one of its nodes is an error naming it (a diode or an H-bridge on
 * the 60 Hz bus has no envelope form).  Each network node gets a partner
 * "<node>#im" for its imaginary part (ckt_make_phasor_node) and each network
 * element is flagged (el_inst.phasor) before its setup claims unknowns. */
#include <stdlib.h>
#include <string.h>

#include "../elements/el.h"
#include "analysis.h"

/* The nodes an element touches: its terminals op, else the nodes its card
 * named (el_read_node's record); -1 when it named more than it recorded. */
static int element_nodes(const el_inst *e, int *nodes) {
  char kinds[EL_MAX_TERMINALS + 1];
  if (e->ops->terminals) {
    int m = e->ops->terminals(e, nodes, kinds);
    return m > EL_MAX_TERMINALS ? EL_MAX_TERMINALS : m;
  }
  if (e->nterm_seen > EL_MAX_TERMINALS) return -1;
  memcpy(nodes, e->term_seen, (size_t)e->nterm_seen * sizeof *nodes);
  return e->nterm_seen;
}

int an_phasor_domain(ckt *k, diag *d) {
  int n = k->n;
  unsigned char *ac = calloc((size_t)n + 1, 1);
  if (!ac) return diag_error(d, NULL, "out of memory");
  int nodes[64], nseed = 0;
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (!e->ops->phasor_ports || e->ops->phasor_follow) continue;
    int m = e->ops->phasor_ports(e, k->phasor_w, nodes);
    for (int j = 0; j < m; j++)
      if (nodes[j] > 0 && nodes[j] <= n) ac[nodes[j]] = 1;
    if (m > 0) {
      e->phasor = 1;
      nseed++;
    }
  }
  if (nseed == 0) {
    free(ac);
    return diag_error(d, NULL,
                      ".options phasor: the deck has no ac network (no synchronous machine "
                      "stator, diode-bridge ac side or SIN source at the phasor frequency to "
                      "start it from)");
  }
  /* spread through the kinds with an envelope form until nothing changes */
  for (int changed = 1; changed;) {
    changed = 0;
    for (int i = 0; i < k->nel; i++) {
      el_inst *e = k->el[i];
      if (e->ops->phasor_follow && e->ops->phasor_ports && !e->phasor) {
        int m = e->ops->phasor_ports(e, k->phasor_w, nodes), reached = 0;
        for (int j = 0; j < m; j++) reached |= nodes[j] > 0 && nodes[j] <= n && ac[nodes[j]];
        if (reached) {
          e->phasor = 1;
          changed = 1;
          for (int j = 0; j < m; j++)
            if (nodes[j] > 0 && nodes[j] <= n) ac[nodes[j]] = 1;
        }
        continue;
      }
      if (!e->ops->phasor_ok) continue;
      int m = element_nodes(e, nodes), touches = 0;
      for (int j = 0; j < m; j++) touches |= nodes[j] > 0 && ac[nodes[j]];
      if (!touches) continue;
      e->phasor = 1;
      for (int j = 0; j < m; j++)
        if (nodes[j] > 0 && !ac[nodes[j]]) ac[nodes[j]] = changed = 1;
    }
  }
  int rc = 0;
  for (int i = 0; i < k->nel && !rc; i++) {
    el_inst *e = k->el[i];
    if (e->ops->phasor_ok) continue;
    int m = element_nodes(e, nodes);
    int ports[64], np = e->ops->phasor_ports ? e->ops->phasor_ports(e, k->phasor_w, ports) : 0;
    for (int j = 0; j < m && !rc; j++) {
      if (nodes[j] <= 0 || !ac[nodes[j]]) continue;
      int is_port = 0;
      for (int q = 0; q < np; q++) is_port |= ports[q] == nodes[j];
      if (!is_port)
        rc = diag_error(d, &e->loc,
                        "%s: touches node '%s' of the phasor ac network (.options phasor), but a "
                        "%s has no envelope form there (run this deck without phasor, or "
                        "move it off the ac network)",
                        e->name, k->unk[nodes[j]].name, e->ops->kind);
    }
  }
  for (int i = 1; i <= n && !rc; i++)
    if (ac[i] && ckt_make_phasor_node(k, i)) rc = diag_error(d, NULL, "out of memory");
  free(ac);
  return rc;
}
