/* quadrature.h — Gauss rules and orthonormal polynomials for the
 * probabilistic collocation method (sampling.c, smolyak.c).
 *
 * Both rules are for a probability measure, so the weights sum to 1:
 *   Legendre: xi uniform on [-1, 1] (density 1/2),
 *   Hermite:  xi standard normal (density exp(-xi^2/2)/sqrt(2 pi)),
 * and the polynomials are orthonormal under the same measure
 * (E[P_i P_j] = delta_ij), so a chaos coefficient is c = E[y P]. */
#ifndef IPSIM_QUADRATURE_H
#define IPSIM_QUADRATURE_H

enum { QD_LEGENDRE = 0, QD_HERMITE = 1 };

/* n-point Gauss rule of family fam (QD_*) into x[n] (ascending), w[n]:
 * exact for polynomials of degree 2n-1.  0 ok, -1 for n outside 1..200 or
 * if the eigenvalue iteration does not converge. */
int qd_gauss(int fam, int n, double *x, double *w);

/* Orthonormal polynomial of degree k of family fam at x. */
double qd_poly(int fam, int k, double x);

#endif
