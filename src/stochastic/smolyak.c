/* smolyak.c — tensor and Smolyak sparse grids from 1-D Gauss rules.
 *
 * Smolyak's combination formula (Wasilkowski & Wozniakowski 1995 form):
 *   A(q, d) = sum over i in N^d, i_k >= 1, q-d+1 <= |i| <= q, of
 *             (-1)^(q-|i|) C(d-1, q-|i|) U^{i_1} x ... x U^{i_d}
 * with U^l the l-point Gauss rule (exact to degree 2l-1).  A(q, d) is exact
 * on the sum of the tensor spaces P_{2 i_1 - 1} x ... x P_{2 i_d - 1} with
 * |i| = q (Novak & Ritter 1996), which contains every polynomial of total
 * degree 2(q - d): hence q = d + order.  The nodes are generated in a fixed
 * order (multi-indices in lexicographic order, then tensor order), so every
 * process that builds the grid gets the same nodes in the same order.
 */
#include "smolyak.h"

#include <stdlib.h>
#include <string.h>

#include "quadrature.h"

void sg_free(sg_grid *g) {
  free(g->x);
  free(g->w);
  memset(g, 0, sizeof *g);
}

/* Add node (x[d], w) to g, merging with an identical node. */
static int add_node(sg_grid *g, int *cap, const double *x, double w) {
  for (int j = 0; j < g->n; j++)
    if (!memcmp(g->x + (size_t)j * g->d, x, (size_t)g->d * sizeof *x)) {
      g->w[j] += w;
      return 0;
    }
  if (g->n == *cap) {
    int nc = *cap ? 2 * *cap : 64;
    double *nx = realloc(g->x, (size_t)nc * g->d * sizeof *nx);
    if (!nx) return -1;
    g->x = nx;
    double *nw = realloc(g->w, (size_t)nc * sizeof *nw);
    if (!nw) return -1;
    g->w = nw;
    *cap = nc;
  }
  memcpy(g->x + (size_t)g->n * g->d, x, (size_t)g->d * sizeof *x);
  g->w[g->n++] = w;
  return 0;
}

/* Add the tensor product of the rules with npts[k] points, times coef. */
static int add_tensor(sg_grid *g, int *cap, const int *fam, const int *npts, double coef) {
  int d = g->d, rc = 0;
  double *rx[64], *rw[64], pt[64];
  int idx[64];
  memset(rx, 0, sizeof rx);
  memset(rw, 0, sizeof rw);
  for (int k = 0; k < d && !rc; k++) {
    rx[k] = malloc((size_t)npts[k] * sizeof(double));
    rw[k] = malloc((size_t)npts[k] * sizeof(double));
    rc = !rx[k] || !rw[k] || qd_gauss(fam[k], npts[k], rx[k], rw[k]);
    idx[k] = 0;
  }
  while (!rc) {
    double w = coef;
    for (int k = 0; k < d; k++) {
      pt[k] = rx[k][idx[k]];
      w *= rw[k][idx[k]];
    }
    rc = add_node(g, cap, pt, w);
    int k = d - 1;
    while (k >= 0 && ++idx[k] == npts[k]) idx[k--] = 0;
    if (k < 0) break;
  }
  for (int k = 0; k < d; k++) {
    free(rx[k]);
    free(rw[k]);
  }
  return rc ? -1 : 0;
}

int sg_tensor(int d, const int *fam, int npts, sg_grid *g) {
  memset(g, 0, sizeof *g);
  if (d < 1 || d > 64 || npts < 1) return -1;
  g->d = d;
  int cap = 0, n[64];
  for (int k = 0; k < d; k++) n[k] = npts;
  if (add_tensor(g, &cap, fam, n, 1.0)) {
    sg_free(g);
    return -1;
  }
  return 0;
}

static double binom(int n, int k) {
  double r = 1;
  for (int i = 1; i <= k; i++) r = r * (n - k + i) / i;
  return r;
}

int sg_sparse(int d, const int *fam, int order, sg_grid *g) {
  memset(g, 0, sizeof *g);
  if (d < 1 || d > 64 || order < 0) return -1;
  g->d = d;
  int q = d + order, cap = 0, i[64], rc = 0;
  for (int k = 0; k < d; k++) i[k] = 1;
  for (;;) { /* every i with |i| <= q, lexicographic */
    int s = 0;
    for (int k = 0; k < d; k++) s += i[k];
    if (s >= q - d + 1 && s <= q) {
      double c = binom(d - 1, q - s) * ((q - s) % 2 ? -1 : 1);
      if ((rc = add_tensor(g, &cap, fam, i, c))) break;
    }
    int k = d - 1;
    for (; k >= 0; k--) { /* next index with sum <= q */
      i[k]++;
      int t = 0;
      for (int j = 0; j < d; j++) t += i[j];
      if (t <= q) break;
      i[k] = 1;
    }
    if (k < 0) break;
  }
  if (rc) {
    sg_free(g);
    return -1;
  }
  return 0;
}
