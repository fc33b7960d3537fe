/* bench.c -- instructions per indmachine residual / Jacobian call (validation/indmachine/README.md).
 * Build from the worktree root after cmake --build build:
 *   gcc -O3 -DNDEBUG -std=c11 -D_DEFAULT_SOURCE -Isrc -o bench validation/indmachine/bench.c build/libipsimcore.a \
 *     -lsundials_ida -lsundials_nvecserial -lsundials_sunmatrixsparse -lklu -lamd -lcolamd -lbtf -lsuitesparseconfig -lm
 *   valgrind --tool=callgrind ./bench res|jac|none CALLS PHASES */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "analysis/analysis.h"
#include "circuit/ckt.h"
#include "elements/el.h"
#include "netlist/nl.h"
int main(int argc, char **argv) {
  const char *what = argc > 1 ? argv[1] : "res";
  long N = argc > 2 ? atol(argv[2]) : 1000000;
  int m = argc > 3 ? atoi(argv[3]) : 15;
  char text[8192]; int w = snprintf(text, sizeof text, "t\nN1");
  for (int k = 0; k < m; k++) w += snprintf(text + w, sizeof text - w, " a%d n", k + 1);
  snprintf(text + w, sizeof text - w, " w im\nC1 w 0 1\nR1 n 0 1k\n.model im indmachine (phases=%d poles=12 rs=0.122 rr=0.0357 lls=6.79m llr=7.62m lm=145m)\n.tran 1u 1m\n.end\n", m);
  diag d; diag_init(&d, stderr);
  nl_options o = {.shape = el_card_shape};
  nl_deck *deck = nl_read_string(text, "b.cir", &o, &d);
  an_settings s; memset(&s, 0, sizeof s);
  if (!deck || an_read_directives(deck, &s, &d)) return 1;
  ckt *k = an_build(deck, &s, &d);
  if (!k) return 1;
  el_inst *e = ckt_find_element(k, "n1");
  int n = k->n;
  double *y = calloc(n + 1, 8), *yp = calloc(n + 1, 8), *F = calloc(n + 1, 8);
  for (int i = 1; i <= n; i++) { y[i] = 0.1 * i; yp[i] = 3.0 * i; }
  ckt_eval ev = {.t = 0, .y = y, .yp = yp, .F = F, .G = k->G, .C = k->C, .gmin = 1e-12, .tau_reg = 1e-12};
  double acc = 0;
  for (long it = 0; it < N; it++) {
    if (what[0] == 'r') e->ops->residual(e, &ev);
    else if (what[0] == 'j') e->ops->jacobian(e, &ev);
    y[1] += 1e-9; /* keep the compiler honest */
  }
  for (int i = 0; i <= n; i++) acc += F[i];
  printf("%s %ld calls, n=%d nnz=%d, acc %g\n", what, N, n, k->nnz, acc + k->G[1]);
  return 0;
}
