/* sampling.c — the sample points of the stochastic analysis: Monte Carlo,
 * Latin hypercube, or collocation (tensor / Smolyak) with its chaos basis.
 * The cards themselves are read with the deck's directives
 * (src/analysis/sampling_cards.c). */
#include "sampling.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "quadrature.h"
#include "smolyak.h"

/* ---- random numbers: xoshiro256** seeded by splitmix64 (portable, so a
 * seed gives the same samples on every machine) */
typedef struct rng { uint64_t s[4]; } rng;
static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
static void rng_seed(rng *r, uint64_t seed) {
  for (int i = 0; i < 4; i++) {
    uint64_t z = (seed += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    r->s[i] = z ^ (z >> 31);
  }
}
static uint64_t rng_next(rng *r) {
  uint64_t *s = r->s, res = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return res;
}
/* uniform in (0, 1), never 0 or 1 */
static double rng_u(rng *r) { return ((double)(rng_next(r) >> 11) + 0.5) * 0x1.0p-53; }

/* Acklam's rational approximation, refined by one Halley step on erfc. */
double st_norm_quantile(double u) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double e[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  double x, q, r;
  if (u < 0.02425) {
    q = sqrt(-2 * log(u));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((e[0] * q + e[1]) * q + e[2]) * q + e[3]) * q + 1);
  } else if (u > 1 - 0.02425) {
    q = sqrt(-2 * log(1 - u));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((e[0] * q + e[1]) * q + e[2]) * q + e[3]) * q + 1);
  } else {
    q = u - 0.5;
    r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  double err = 0.5 * erfc(-x / sqrt(2.0)) - u;
  double g = err * 2.5066282746310002 * exp(x * x / 2);
  return x - g / (1 + x * g / 2);
}

void st_plan_free(st_plan *p) {
  free(p->xi);
  free(p->val);
  free(p->w);
  free(p->fam);
  free(p->alpha);
  memset(p, 0, sizeof *p);
}

double st_nominal(const st_param *p) {
  return p->type == ST_UNIFORM ? 0.5 * (p->lo + p->hi) : p->mean;
}

static double to_value(const st_param *p, double xi) {
  if (p->type == ST_UNIFORM) return 0.5 * (p->lo + p->hi) + 0.5 * (p->hi - p->lo) * xi;
  if (p->type == ST_NORMAL) return p->mean + p->sd * xi;
  double s2 = log1p(p->sd * p->sd / (p->mean * p->mean));
  return exp(log(p->mean) - 0.5 * s2 + sqrt(s2) * xi);
}

/* Chaos multi-indices: tensor max_k a_k <= p, sparse sum a_k <= p; in
 * graded order (total degree, then lexicographic), the constant first. */
static int add_alpha(st_plan *P, int *cap, const int *a) {
  if (P->nbasis == *cap) {
    *cap = *cap ? 2 * *cap : 16;
    int *na = realloc(P->alpha, (size_t)*cap * P->d * sizeof *na);
    if (!na) return -1;
    P->alpha = na;
  }
  memcpy(P->alpha + (size_t)P->nbasis * P->d, a, (size_t)P->d * sizeof *a);
  P->nbasis++;
  return 0;
}

/* every a[k..d) with entries <= p summing to left */
static int fill(st_plan *P, int *cap, int *a, int k, int left, int p) {
  if (k == P->d - 1) {
    if (left > p) return 0;
    a[k] = left;
    return add_alpha(P, cap, a);
  }
  for (int v = left < p ? left : p; v >= 0; v--) {
    a[k] = v;
    if (fill(P, cap, a, k + 1, left - v, p)) return -1;
  }
  return 0;
}

static int build_basis(st_plan *P, int order, int sparse) {
  int cap = 0, a[64];
  for (int deg = 0; deg <= (sparse ? order : P->d * order); deg++)
    if (fill(P, &cap, a, 0, deg, order)) return -1;
  return 0;
}

/* number of runs a grid needs, bounded (to refuse a grid that cannot run) */
static double grid_runs(int d, int order, int sparse) {
  if (!sparse) return pow(order + 1.0, d);
  double c = 1; /* multi-indices i >= 1 with |i| <= d + order: C(d + order, d) */
  for (int k = 1; k <= d; k++) c = c * (order + k) / k;
  return c;
}

int st_plan_build(const st_spec *s, st_plan *P, diag *d) {
  memset(P, 0, sizeof *P);
  int dim = s->nparam;
  P->d = dim;
  P->fam = malloc((size_t)dim * sizeof *P->fam);
  if (!P->fam || dim > 64) goto oom;
  for (int k = 0; k < dim; k++) P->fam[k] = s->p[k].type == ST_UNIFORM ? QD_LEGENDRE : QD_HERMITE;
  if (s->method == ST_PCM) {
    if (grid_runs(dim, s->order, s->sparse) > 1e6) {
      st_plan_free(P);
      return diag_error(d, &s->loc, ".sampling: a %s grid of order %d in %d parameters needs "
                        "more than a million runs%s", s->sparse ? "sparse" : "tensor", s->order, dim,
                        s->sparse ? "" : " (grid=sparse needs far fewer)");
    }
    sg_grid g;
    int rc = s->sparse ? sg_sparse(dim, P->fam, s->order, &g) : sg_tensor(dim, P->fam, s->order + 1, &g);
    if (rc) st_plan_free(P);
    if (rc) return diag_error(d, &s->loc, ".sampling: cannot build the %s grid of order %d in %d dimensions",
                              s->sparse ? "sparse" : "tensor", s->order, dim);
    P->n = g.n;
    P->xi = g.x;
    P->w = g.w;
    if (build_basis(P, s->order, s->sparse)) goto oom;
  } else {
    int n = s->nsamples;
    P->n = n;
    P->xi = malloc((size_t)n * dim * sizeof *P->xi);
    P->w = malloc((size_t)n * sizeof *P->w);
    if (!P->xi || !P->w) goto oom;
    rng r;
    rng_seed(&r, s->seed);
    if (s->method == ST_LHS) {
      /* one random permutation of the n strata per parameter */
      int *perm = malloc((size_t)n * sizeof *perm);
      if (!perm) goto oom;
      for (int k = 0; k < dim; k++) {
        for (int j = 0; j < n; j++) perm[j] = j;
        for (int j = n - 1; j > 0; j--) {
          int q = (int)(rng_next(&r) % (uint64_t)(j + 1)), t = perm[j];
          perm[j] = perm[q];
          perm[q] = t;
        }
        for (int j = 0; j < n; j++) {
          double u = (perm[j] + rng_u(&r)) / n;
          P->xi[(size_t)j * dim + k] = P->fam[k] == QD_LEGENDRE ? 2 * u - 1 : st_norm_quantile(u);
        }
      }
      free(perm);
    } else {
      for (int j = 0; j < n; j++)
        for (int k = 0; k < dim; k++) {
          double u = rng_u(&r);
          P->xi[(size_t)j * dim + k] = P->fam[k] == QD_LEGENDRE ? 2 * u - 1 : st_norm_quantile(u);
        }
    }
    for (int j = 0; j < n; j++) P->w[j] = 1.0 / n;
  }
  P->val = malloc((size_t)P->n * dim * sizeof *P->val);
  if (!P->val) goto oom;
  for (int j = 0; j < P->n; j++)
    for (int k = 0; k < dim; k++)
      P->val[(size_t)j * dim + k] = to_value(&s->p[k], P->xi[(size_t)j * dim + k]);
  return 0;
oom:
  st_plan_free(P);
  return diag_error(d, &s->loc, "out of memory");
}
