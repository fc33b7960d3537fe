/* smolyak.h — collocation grids in several stochastic dimensions: the full
 * tensor product of Gauss rules and the Smolyak sparse grid. */
#ifndef IPSIM_SMOLYAK_H
#define IPSIM_SMOLYAK_H

typedef struct sg_grid {
  int d, n;  /* dimensions, nodes */
  double *x; /* [n*d]: node j is x[j*d .. j*d+d-1] (standard variables) */
  double *w; /* [n]: weights, summing to 1 (sparse-grid weights may be negative) */
} sg_grid;

/* Tensor product of npts-point Gauss rules of family fam[k] (QD_*) per
 * dimension: exact for degree 2*npts-1 in each variable. */
int sg_tensor(int d, const int *fam, int npts, sg_grid *g);

/* Smolyak sparse grid of the given order p >= 0 built from Gauss rules with
 * l points at level l: exact for every polynomial of total degree <= 2p, so
 * the chaos coefficients of total degree <= p are computed exactly for a
 * polynomial response of degree p.  In one dimension it is the (p+1)-point
 * Gauss rule.  Coincident nodes (the centre) are merged. */
int sg_sparse(int d, const int *fam, int order, sg_grid *g);

void sg_free(sg_grid *g);

#endif
