/* checks.h — topology checks of an assembled circuit, before any solving.
 *
 * Each finding is an error "file:line:col: ..." at the card of an element
 * involved, naming the node or the elements (see checks.c for the rules):
 *   - a node with no path to ground at all (reached only by current sources
 *     or control inputs: a cut-set of current sources, an I in series with
 *     an open) -- always;
 *   - a loop of voltage sources (V, E, H outputs) -- always;
 *   - without uic: a node with no DC path to ground (reached only through
 *     capacitors and current sources) and a loop of voltage sources and
 *     inductors: the DC operating point does not determine them.
 * Linear in the circuit size (union-find). */
#ifndef IPSIM_CHECKS_H
#define IPSIM_CHECKS_H

#include "../circuit/ckt.h"
#include "analysis.h"

/* 0 if the circuit passes, -1 after reporting every finding (at most a
 * dozen messages) in d. */
int an_check_topology(ckt *k, const an_settings *s, diag *d);

#endif
