/* quadrature.c — Gauss-Legendre and Gauss-Hermite rules by Golub-Welsch.
 *
 * The orthonormal polynomials of a measure satisfy a three-term recurrence
 * x p_k = b_{k+1} p_{k+1} + a_k p_k + b_k p_{k-1}; the nodes of the n-point
 * Gauss rule are the eigenvalues of the symmetric tridiagonal Jacobi matrix
 * J (diagonal a, off-diagonal b) and the weights are mu0 times the squares
 * of the first components of its normalized eigenvectors (Golub & Welsch,
 * Math. Comp. 23, 1969).  Both measures here are symmetric (a = 0) and of
 * total mass mu0 = 1:
 *   Legendre on [-1,1] with density 1/2:  b_k = k / sqrt(4k^2 - 1)
 *   Hermite (probabilists'), N(0,1):      b_k = sqrt(k)
 * The eigenproblem is solved by the implicit QL iteration with Wilkinson
 * shifts, carrying only the first row of the eigenvector matrix (all the
 * weights need).  The nodes are then polished by one Newton step on the
 * recurrence, which brings them to full precision near +-1.
 */
#include "quadrature.h"

#include <math.h>
#include <stdlib.h>

static double beta(int fam, int k) {
  return fam == QD_LEGENDRE ? k / sqrt(4.0 * k * k - 1.0) : sqrt((double)k);
}

double qd_poly(int fam, int k, double x) {
  double pm = 0, p = 1; /* p_{-1}, p_0 */
  for (int j = 0; j < k; j++) {
    double bj = j ? beta(fam, j) : 0, bn = beta(fam, j + 1);
    double pn = (x * p - bj * pm) / bn;
    pm = p;
    p = pn;
  }
  return p;
}

/* p_n(x) and its derivative, by the same recurrence */
static void poly_d(int fam, int n, double x, double *p, double *dp) {
  double pm = 0, pc = 1, dm = 0, dc = 0;
  for (int j = 0; j < n; j++) {
    double bj = j ? beta(fam, j) : 0, bn = beta(fam, j + 1);
    double pn = (x * pc - bj * pm) / bn, dn = (pc + x * dc - bj * dm) / bn;
    pm = pc;
    pc = pn;
    dm = dc;
    dc = dn;
  }
  *p = pc;
  *dp = dc;
}

/* tql1 restricted to the first eigenvector row z (EISPACK tql2 idea). */
static int tridiag_eig(int n, double *d, double *e, double *z) {
  for (int i = 0; i < n; i++) z[i] = i == 0;
  e[n - 1] = 0;
  for (int l = 0; l < n; l++) {
    int iter = 0, m;
    do {
      for (m = l; m < n - 1; m++) {
        double dd = fabs(d[m]) + fabs(d[m + 1]);
        if (fabs(e[m]) <= 1e-300 + 2.2e-16 * dd) break;
      }
      if (m != l) {
        if (iter++ == 100) return -1;
        double g = (d[l + 1] - d[l]) / (2.0 * e[l]);
        double r = hypot(g, 1.0);
        g = d[m] - d[l] + e[l] / (g + copysign(r, g));
        double s = 1, c = 1, p = 0;
        int i;
        for (i = m - 1; i >= l; i--) {
          double f = s * e[i], b = c * e[i];
          r = hypot(f, g);
          e[i + 1] = r;
          if (r == 0) {
            d[i + 1] -= p;
            e[m] = 0;
            break;
          }
          s = f / r;
          c = g / r;
          g = d[i + 1] - p;
          r = (d[i] - g) * s + 2.0 * c * b;
          p = s * r;
          d[i + 1] = g + p;
          g = c * r - b;
          f = z[i + 1];
          z[i + 1] = s * z[i] + c * f;
          z[i] = c * z[i] - s * f;
        }
        if (r == 0 && i >= l) continue;
        d[l] -= p;
        e[l] = g;
        e[m] = 0;
      }
    } while (m != l);
  }
  return 0;
}

int qd_gauss(int fam, int n, double *x, double *w) {
  if (n < 1 || n > 200) return -1;
  double *e = malloc((size_t)n * sizeof *e);
  if (!e) return -1;
  for (int i = 0; i < n; i++) {
    x[i] = 0;
    e[i] = i + 1 < n ? beta(fam, i + 1) : 0;
  }
  int rc = tridiag_eig(n, x, e, w);
  free(e);
  if (rc) return -1;
  for (int i = 0; i < n; i++) w[i] *= w[i];
  /* sort ascending (insertion: n is small) */
  for (int i = 1; i < n; i++)
    for (int j = i; j > 0 && x[j] < x[j - 1]; j--) {
      double t = x[j]; x[j] = x[j - 1]; x[j - 1] = t;
      t = w[j]; w[j] = w[j - 1]; w[j - 1] = t;
    }
  /* Newton polish of each node on p_n, and the weights from the
   * Christoffel numbers w_i = 1 / sum_k p_k(x_i)^2 (orthonormal p_k),
   * which are accurate to rounding where the eigenvector's are not. */
  for (int i = 0; i < n; i++) {
    double p, dp;
    poly_d(fam, n, x[i], &p, &dp);
    if (dp != 0) x[i] -= p / dp;
    double s = 0;
    for (int k = 0; k < n; k++) {
      double q = qd_poly(fam, k, x[i]);
      s += q * q;
    }
    w[i] = 1.0 / s;
  }
  /* exact symmetry: the measures are even */
  for (int i = 0; i < n / 2; i++) {
    double xs = 0.5 * (x[n - 1 - i] - x[i]), ws = 0.5 * (w[i] + w[n - 1 - i]);
    x[i] = -xs;
    x[n - 1 - i] = xs;
    w[i] = w[n - 1 - i] = ws;
  }
  if (n % 2) x[n / 2] = 0;
  return 0;
}
