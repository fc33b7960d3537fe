/* sea.c — Nname hull model, .model model SEA (...): the added resistance of
 * head seas on the hull node (a force leaving the node, i.e. opposing
 * forward motion), paper eqs. 3-4.
 *
 * Waves: one-parameter Pierson-Moskowitz spectrum S(w) = A w^-5 exp(-B w^-4),
 * A = 8.1e-3 g^2, B = 4A/Hs^2 (m0 = Hs^2/16, modal frequency
 * wm = (4B/5)^(1/4)); with wm given as well, B = 5 wm^4/4 and A = B Hs^2/4
 * (the two-parameter form).  Discretized into N equal intervals of
 * [wlo wm, whi wm] at their midpoints w_k, with A_k^2 = 2 * integral of S over
 * the interval (exact: the antiderivative is (A/4B) exp(-B w^-4)), random
 * phases phi_k uniform in [0, 2pi) from a seeded splitmix64 generator of
 * ipsim's own: the same seed gives the same sea on every platform.
 *
 * Mean added resistance: Rbar = sum A_k^2 R(w_k), R(w) = R_AW / zeta_a^2 the
 * response amplitude operator of the mean second-order force (paper: R(w) =
 * H(w,-w)/2).  Slowly varying force, Newman's approximation
 * H(wk, wl) ~ 2 R((wk + wl)/2) for |wk - wl| < dwmax (0.2 rad/s):
 *   F(t) = sum_k sum_l A_k A_l R((wk+wl)/2) cos((wk - wl) t + phi_k - phi_l)
 * whose diagonal is Rbar, so its long-time mean is Rbar (mode=1, default);
 * mode=0 applies Rbar alone.  Equal spacing makes F periodic with period
 * 2pi/dw (dw = (whi - wlo) wm / N).
 *
 * R(w): the STAwave-2 empirical formula (ITTC Recommended Procedure
 * 7.5-04-01-01.2, 2014; Liu & Papanikolaou), as implemented here:
 *   R_AW = R_AWM + R_AWR (head seas, per zeta_a^2)
 *   R_AWM = 4 rho g B^2/L wb^b1 exp(b1/d1 (1 - wb^d1)) a1 a2     (motions)
 *     a1 = 60.3 CB^1.34, a2 = Fr^1.5 exp(-3.5 Fr) (Fr >= 0.12; else 0.0072 + 0.1676 Fr)
 *     wb = sqrt(L/g) kyy^(1/3) / 1.17 * Fr^0.143 * w,  b1 = 11, d1 = 14 (wb < 1);
 *                                                       b1 = -8.5, d1 = -14 (wb >= 1)
 *   R_AWR = 1/2 rho g B alpha1, alpha1 = pi^2 I1^2(1.5kT) / (pi^2 I1^2 + K1^2) f1,
 *     f1 = 0.692 (U / sqrt(T g))^0.769 + 1.81 CB^6.95,  k = w^2/g   (reflection)
 * Caveat, stated in validation/hydro/README.md: the ITTC text itself is not
 * stored here; the formula was compared with one independent implementation
 * (same constants; it writes wb = sqrt(L/g) kyy^(1/3) w / (1.17 Fr^-0.143),
 * i.e. the Fr^+0.143 used here, peak at lambda/L ~ 1.26 at Fr = 0.28).
 * rscale multiplies R(w).
 *
 * Speed dependence (udep = 1, default): R(w; U) depends on the ship speed
 * through Fr (a2, wb) and f1.  The mean Rbar(U) and every Newman pair
 * coefficient are computed at grid speeds U_j = j dU, j = 0..J (dU = u0/16,
 * so u0 is a node and the force at u0 is exact; J dU >= umax), and the force
 * at the hull node's speed U is their C1 cubic Hermite (Catmull-Rom)
 * interpolation: F(t, U) = sum_j phi_j(U) F_j(t), dF/dU = sum_j phi_j'(U) F_j(t)
 * (the element's exact Jacobian).  The force is even in U (head seas push
 * the ship astern whichever way it moves: F(-U) = F(U), zero slope at rest)
 * and is held at its value at the top node (>= umax, >= 17/16 u0) above it.  udep = 0: the RAO at u0 for every U
 * (the paper's RAO is one MIT5D run at 20 kn). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "el.h"
#include "wageningen.h"

/* terms of the pair sum's Taylor polynomial, and its span times max|dw|
 * (sea_taylor) */
#define SEA_TAY 9
#define SEA_TAY_X 0.02

typedef struct sea_pair {
  double dw, dphi; /* its coefficients at the grid speeds are in sea.cj */
} sea_pair;

typedef struct sea {
  el_inst h;
  int u;
  double hs, wm, n, seed, wlo, whi, dwmax, u0, l, b, tm, cb, kyy, rho, g, mode, rscale, udep, umax;
  double A, B, m0_disc;
  int nk, np, nj;       /* components, Newman pairs, speed grid nodes */
  double du;            /* grid step (m/s) */
  double *w, *amp, *phi;
  double *rbarj;        /* [nj]: mean at grid speed j */
  double *cj;           /* [nj * np]: pair coefficients at grid speed j */
  /* The slowly varying force of each grid speed as a Taylor polynomial in
   * time about tc (see sea_taylor): tay[j * SEA_TAY + m] = F_j^(m)(tc) / m!. */
  double *tay, tc, dwabs; /* dwabs: the largest |dw| of the pairs */
  sea_pair *pair;
  int s_uu;
} sea;

static const el_param sea_params[] = {
    {"hs", offsetof(sea, hs), "m", 5.0, "significant wave height H1/3"},
    {"wm", offsetof(sea, wm), "rad/s", 0.0, "modal frequency (0: from Hs, one-parameter PM)"},
    {"n", offsetof(sea, n), "", 100, "number of wave components"},
    {"seed", offsetof(sea, seed), "", 1, "random-phase seed"},
    {"wlo", offsetof(sea, wlo), "wm", 0.5, "lowest frequency, in units of wm"},
    {"whi", offsetof(sea, whi), "wm", 5.0, "highest frequency, in units of wm"},
    {"dwmax", offsetof(sea, dwmax), "rad/s", 0.2, "Newman: pairs with |wk - wl| below this"},
    {"u0", offsetof(sea, u0), "m/s", 10.2889, "ship speed at which R(w) is evaluated (20 kn)"},
    {"l", offsetof(sea, l), "m", 142.0, "length between perpendiculars"},
    {"b", offsetof(sea, b), "m", 20.12, "beam"},
    {"tm", offsetof(sea, tm), "m", 9.45, "draft"},
    {"cb", offsetof(sea, cb), "", 0.506, "block coefficient"},
    {"kyy", offsetof(sea, kyy), "", 0.25, "pitch radius of gyration / L"},
    {"rho", offsetof(sea, rho), "kg/m^3", 1025.0, "water density"},
    {"g", offsetof(sea, g), "m/s^2", 9.80665, "gravity"},
    {"mode", offsetof(sea, mode), "", 1, "0: mean added resistance only; 1: Newman slowly varying"},
    {"rscale", offsetof(sea, rscale), "", 1.0, "multiplier on R(w)"},
    {"udep", offsetof(sea, udep), "", 1, "1: R(w) follows the hull node's speed; 0: R(w) at u0 always"},
    {"umax", offsetof(sea, umax), "m/s", 18.0, "udep: top of the speed grid (held above)"},
    {NULL, 0, NULL, 0, NULL}};

static uint64_t splitmix64(uint64_t *x) {
  uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/* Modified Bessel functions by the trapezoidal rule on their integral
 * representations (spectrally accurate for these smooth integrands). */
static double bessel_i1(double x) {
  const int n = 200;
  double s = 0;
  for (int i = 0; i <= n; i++) {
    double th = M_PI * i / n, f = exp(x * cos(th)) * cos(th);
    s += (i == 0 || i == n) ? 0.5 * f : f;
  }
  return s / n;
}

static double bessel_k1(double x) {
  double tmax = acosh(60.0 / x + 1.0);
  const int n = 400;
  double s = 0, h = tmax / n;
  for (int i = 0; i <= n; i++) {
    double t = h * i, f = exp(-x * cosh(t)) * cosh(t);
    s += (i == 0 || i == n) ? 0.5 * f : f;
  }
  return s * h;
}

/* STAwave-2 R_AW / zeta_a^2 [N/m^2] at wave frequency w and ship speed U
 * (see the banner).  refl: the U-independent Bessel ratio of the reflection
 * term, pi^2 I1^2 / (pi^2 I1^2 + K1^2) at 1.5 k T (< 0: compute it). */
static double sea_rao_u(const sea *s, double w, double U, double refl) {
  if (!(w > 0)) return 0.0;
  double g = s->g, L = s->l, fr = fabs(U) / sqrt(g * L);
  double a1 = 60.3 * pow(s->cb, 1.34);
  double a2 = fr < 0.12 ? 0.0072 + 0.1676 * fr : pow(fr, 1.5) * exp(-3.5 * fr);
  double wb = sqrt(L / g) * cbrt(s->kyy) / 1.17 * pow(fmax(fr, 1e-6), 0.143) * w;
  double b1 = wb < 1 ? 11.0 : -8.5, d1 = wb < 1 ? 14.0 : -14.0;
  double rawm = 4 * s->rho * g * s->b * s->b / L * pow(wb, b1) * exp(b1 / d1 * (1 - pow(wb, d1))) *
                a1 * a2;
  if (refl < 0) {
    double x = 1.5 * (w * w / g) * s->tm, i1 = bessel_i1(x), k1 = bessel_k1(x);
    refl = M_PI * M_PI * i1 * i1 / (M_PI * M_PI * i1 * i1 + k1 * k1);
  }
  double f1 = 0.692 * pow(fabs(U) / sqrt(s->tm * g), 0.769) + 1.81 * pow(s->cb, 6.95);
  double rawr = 0.5 * s->rho * g * s->b * refl * f1;
  return s->rscale * (rawm + rawr);
}

double el_sea_rao(const el_inst *e, double w) { return sea_rao_u((const sea *)e, w, ((const sea *)e)->u0, -1); }
double el_sea_rao_u(const el_inst *e, double w, double U) { return sea_rao_u((const sea *)e, w, U, -1); }

/* Catmull-Rom weights of the grid values at speed U (>= 0): up to four
 * (node, weight, dweight/dU) triples; the ghost node below 0 mirrors node 1
 * (even in U), the one above J continues linearly.  Returns the count. */
static int sea_weights(const sea *s, double U, int *idx, double *wt, double *dwt) {
  int J = s->nj - 1;
  if (J == 0 || U >= J * s->du) {
    idx[0] = J;
    wt[0] = 1;
    dwt[0] = 0;
    return 1;
  }
  double x = U / s->du;
  int i = (int)x;
  if (i > J - 1) i = J - 1;
  double t = x - i, t2 = t * t, t3 = t2 * t;
  double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  double d00 = 6 * t2 - 6 * t, d10 = 3 * t2 - 4 * t + 1, d01 = -6 * t2 + 6 * t, d11 = 3 * t2 - 2 * t;
  double w4[4] = {-h10 / 2, h00 - h11 / 2, h01 + h10 / 2, h11 / 2};
  double d4[4] = {-d10 / 2, d00 - d11 / 2, d01 + d10 / 2, d11 / 2};
  int n = 0;
  for (int a = 0; a < 4; a++) {
    int j = i - 1 + a;
    double wa = w4[a], da = d4[a] / s->du;
    if (j < 0) j = 1; /* p(-1) = p(1) */
    if (j > J) {      /* p(J+1) = 2 p(J) - p(J-1) */
      idx[n] = J - 1;
      wt[n] = -wa;
      dwt[n++] = -da;
      wa *= 2;
      da *= 2;
      j = J;
    }
    idx[n] = j;
    wt[n] = wa;
    dwt[n++] = da;
  }
  return n;
}

static int sea_parse(el_inst *e, el_build *b) {
  sea *s = (sea *)e;
  int nodes[1];
  const nl_model *m;
  if (el_read_device_head(b, nodes, 1, "hull", &m)) return -1;
  s->u = nodes[0];
  if (el_model_params(b, m, s, sea_params)) return -1;
  if (el_read_params(b, s, sea_params)) return -1;
  if (!(s->hs > 0) || s->wm < 0 || !(s->n >= 1 && s->n <= 100000) || !(s->wlo > 0) ||
      !(s->whi > s->wlo) || !(s->g > 0) || !(s->l > 0) || !(s->b > 0) || !(s->tm > 0) ||
      !(s->cb > 0) || !(s->kyy > 0) || !(s->u0 >= 0))
    return el_err(b, -1, "bad sea parameters (hs, n, wlo < whi, l, b, tm, cb, kyy must be positive)");
  if (s->wm > 0) {
    s->B = 1.25 * pow(s->wm, 4);
    s->A = s->B * s->hs * s->hs / 4;
  } else {
    s->B = hyd_pm_B(s->hs, s->g);
    s->A = 8.1e-3 * s->g * s->g;
    s->wm = pow(0.8 * s->B, 0.25);
  }
  int nk = (int)s->n;
  s->nk = nk;
  s->w = calloc((size_t)nk, sizeof *s->w);
  s->amp = calloc((size_t)nk, sizeof *s->amp);
  s->phi = calloc((size_t)nk, sizeof *s->phi);
  if (!s->w || !s->amp || !s->phi) return el_err(b, -1, "out of memory");
  /* speed grid: u0 a node; one node (u0) when udep = 0 */
  if (s->udep > 0.5) {
    if (!(s->umax > 0)) return el_err(b, -1, "umax must be positive");
    s->du = s->u0 > 0 ? s->u0 / 16 : s->umax / 32;
    s->nj = (int)ceil(s->umax / s->du - 1e-9) + 1;
    if (s->nj < 18) s->nj = 18; /* u0 (node 16) inside the grid whatever umax */
  } else {
    s->nj = 1;
    s->du = 0;
  }
  double w0 = s->wlo * s->wm, dw = (s->whi - s->wlo) * s->wm / nk;
  uint64_t st = (uint64_t)llround(s->seed);
  double *refl = calloc((size_t)nk, sizeof *refl);
  s->rbarj = calloc((size_t)s->nj, sizeof *s->rbarj);
  if (!refl || !s->rbarj) {
    free(refl);
    return el_err(b, -1, "out of memory");
  }
  s->m0_disc = 0;
  for (int k = 0; k < nk; k++) {
    double lo = w0 + k * dw, hi = lo + dw;
    double a2 = 2 * (hyd_pm_cum(hi, s->A, s->B) - hyd_pm_cum(lo, s->A, s->B));
    s->w[k] = lo + 0.5 * dw;
    s->amp[k] = sqrt(a2);
    s->phi[k] = 2 * M_PI * (double)(splitmix64(&st) >> 11) / 9007199254740992.0;
    double x = 1.5 * (s->w[k] * s->w[k] / s->g) * s->tm, i1 = bessel_i1(x), k1 = bessel_k1(x);
    refl[k] = M_PI * M_PI * i1 * i1 / (M_PI * M_PI * i1 * i1 + k1 * k1);
    s->m0_disc += 0.5 * a2;
    for (int j = 0; j < s->nj; j++)
      s->rbarj[j] += a2 * sea_rao_u(s, s->w[k], s->nj > 1 ? j * s->du : s->u0, refl[k]);
  }
  free(refl);
  /* Newman pairs k < l (the sum over k != l is twice this) */
  int np = 0, cap = 0;
  for (int k = 0; k < nk && s->mode > 0.5; k++)
    for (int l = k + 1; l < nk && s->w[l] - s->w[k] < s->dwmax; l++) {
      if (np == cap) {
        cap = cap ? 2 * cap : 256;
        sea_pair *p = realloc(s->pair, (size_t)cap * sizeof *p);
        if (!p) return el_err(b, -1, "out of memory");
        s->pair = p;
      }
      s->pair[np].dw = s->w[k] - s->w[l];
      s->pair[np].dphi = s->phi[k] - s->phi[l];
      np++;
    }
  s->np = np;
  s->cj = calloc((size_t)s->nj * (size_t)(np > 0 ? np : 1), sizeof *s->cj);
  s->tay = calloc((size_t)s->nj * SEA_TAY, sizeof *s->tay);
  s->tc = NAN;
  s->dwabs = 0;
  for (int p = 0; p < np; p++) s->dwabs = fmax(s->dwabs, fabs(s->pair[p].dw));
  if (!s->cj || !s->tay) return el_err(b, -1, "out of memory");
  {
    /* the pairs' coefficients at every grid speed (same loops, same order) */
    int p = 0;
    for (int k = 0; k < nk && s->mode > 0.5; k++)
      for (int l = k + 1; l < nk && s->w[l] - s->w[k] < s->dwmax; l++, p++) {
        double wm2 = 0.5 * (s->w[k] + s->w[l]), x = 1.5 * (wm2 * wm2 / s->g) * s->tm;
        double i1 = bessel_i1(x), k1 = bessel_k1(x);
        double rf = M_PI * M_PI * i1 * i1 / (M_PI * M_PI * i1 * i1 + k1 * k1);
        for (int j = 0; j < s->nj; j++)
          s->cj[(size_t)j * np + p] =
              2 * s->amp[k] * s->amp[l] * sea_rao_u(s, wm2, s->nj > 1 ? j * s->du : s->u0, rf);
      }
  }
  return 0;
}

/* The pair sum F_j(t) = sum_p cj[j,p] cos(dw_p t + dphi_p) of every grid
 * speed j, as a Taylor polynomial about a time tc on a grid of spacing
 * span = SEA_TAY_X / max|dw|, kept while |t - tc| <= span:
 *   F_j(tc + tau) = sum_m tau^m / m! sum_p cj[j,p] dw_p^m cos(theta_p + m pi/2).
 * Why: the residual is evaluated at a new t thousands of times per
 * simulated millisecond (every Newton iteration, root search and output
 * point of a PWM drive), and the ~800 cosines of the pairs at each new t
 * were 17 % of the paper's switching ship run, for a force whose fastest
 * component has a period of 30 s.  Truncation: with |dw tau| <= 0.02 the
 * first dropped term is below 0.02^9 / 9! ~ 1.4e-21 of sum_p |cj|, far
 * under the roundoff of the sum itself, so this is the same force. */
static void sea_taylor(sea *s, double t) {
  double span = s->dwabs > 0 ? SEA_TAY_X / s->dwabs : INFINITY;
  /* keep the expansion while |t - tc| <= span (|dw tau| <= 0.02: a PWM
   * run's root searches and Newton iterations go back and forth across a
   * midpoint); a new one at the grid time nearest t */
  if (fabs(t - s->tc) <= span) return; /* (also false for tc = NAN) */
  double tc = isfinite(span) ? span * nearbyint(t / span) : 0.0;
  memset(s->tay, 0, (size_t)s->nj * SEA_TAY * sizeof *s->tay);
  double fact[SEA_TAY];
  fact[0] = 1;
  for (int m = 1; m < SEA_TAY; m++) fact[m] = fact[m - 1] * m;
  for (int p = 0; p < s->np; p++) {
    double th = s->pair[p].dw * tc + s->pair[p].dphi, c = cos(th), sn = sin(th);
    /* d^m/dt^m cos(dw t + phi) = dw^m cos(th + m pi/2): c, -s, -c, s, ... */
    double dm[SEA_TAY], pw = 1;
    for (int m = 0; m < SEA_TAY; m++) {
      double cm = (m % 4 == 0) ? c : (m % 4 == 1) ? -sn : (m % 4 == 2) ? -c : sn;
      dm[m] = pw * cm / fact[m];
      pw *= s->pair[p].dw;
    }
    for (int j = 0; j < s->nj; j++) {
      double cjp = s->cj[(size_t)j * s->np + p];
      double *tj = s->tay + (size_t)j * SEA_TAY;
      for (int m = 0; m < SEA_TAY; m++) tj[m] += cjp * dm[m];
    }
  }
  s->tc = tc;
}

static double sea_pairs_at(const sea *s, int j, double tau) {
  const double *tj = s->tay + (size_t)j * SEA_TAY;
  double f = tj[SEA_TAY - 1];
  for (int m = SEA_TAY - 2; m >= 0; m--) f = f * tau + tj[m];
  return f;
}

/* Force at time t and ship speed U (udep) with dF/dU; *mean = Rbar(U). */
static double sea_force(sea *s, double t, double U, double *dfdu, double *mean) {
  int idx[8];
  double wt[8], dwt[8];
  double sg = U < 0 ? -1.0 : 1.0;
  int n = sea_weights(s, fabs(U), idx, wt, dwt);
  double f = 0, df = 0;
  for (int a = 0; a < n; a++) {
    f += wt[a] * s->rbarj[idx[a]];
    df += dwt[a] * s->rbarj[idx[a]];
  }
  if (mean) *mean = f;
  if (s->np > 0) {
    sea_taylor(s, t);
    for (int a = 0; a < n; a++) {
      double c = sea_pairs_at(s, idx[a], t - s->tc);
      f += wt[a] * c;
      df += dwt[a] * c;
    }
  }
  if (dfdu) *dfdu = sg * df; /* F even in U */
  return f;
}

static int sea_stamp(el_inst *e, ckt *k) {
  sea *s = (sea *)e;
  ckt_entry(k, s->u, s->u, &s->s_uu);
  return 0;
}

static void sea_residual(el_inst *e, const ckt_eval *ev) {
  sea *s = (sea *)e;
  ev->F[s->u] += sea_force(s, ev->t, ev->y[s->u], NULL, NULL);
}

static void sea_jacobian(el_inst *e, const ckt_eval *ev) {
  sea *s = (sea *)e;
  double df;
  if (s->nj < 2) return; /* udep = 0: no dependence on y */
  sea_force(s, ev->t, ev->y[s->u], &df, NULL);
  ev->G[s->s_uu] += df;
}

static const char *const sea_signals[] = {"force", "mean", "eta", "m0", "hs", NULL};
static const el_signal_unit sea_signal_units[] = {
    {"added resistance", "N"}, /* force */
    {"mean added resistance", "N"}, /* mean */
    {"wave elevation", "m"}, /* eta */
    {"spectral moment m0", "m²"}, /* m0 */
    {"significant wave height", "m"}, /* hs */
};


static void sea_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  sea *s = (sea *)e;
  double eta = 0, mean;
  for (int k = 0; k < s->nk; k++) eta += s->amp[k] * cos(s->w[k] * ev->t + s->phi[k]);
  out[0] = sea_force(s, ev->t, ev->y[s->u], NULL, &mean);
  out[1] = mean; /* mean added resistance at the present speed */
  out[2] = eta;  /* first-order wave elevation at the origin */
  out[3] = s->m0_disc;
  out[4] = 4 * sqrt(s->m0_disc);
}

static void sea_destroy(el_inst *e) {
  sea *s = (sea *)e;
  free(s->w);
  free(s->amp);
  free(s->phi);
  free(s->pair);
  free(s->rbarj);
  free(s->cj);
  free(s->tay);
}

/* For the physics tests: the mean added resistance at speed U as the
 * element interpolates it, and exactly (sum A_k^2 R(w_k; U)). */
double el_sea_mean(el_inst *e, double U, double *exact) {
  sea *s = (sea *)e;
  double m;
  sea_force(s, 0, U, NULL, &m);
  if (exact) {
    *exact = 0;
    for (int k = 0; k < s->nk; k++)
      *exact += s->amp[k] * s->amp[k] * sea_rao_u(s, s->w[k], s->udep > 0.5 ? U : s->u0, -1);
  }
  return m;
}

/* For the physics tests: spectrum constants and the discretization. */
void el_sea_info(const el_inst *e, double *A, double *B, double *wm, int *nk, const double **w,
                 const double **amp) {
  const sea *s = (const sea *)e;
  *A = s->A;
  *B = s->B;
  *wm = s->wm;
  *nk = s->nk;
  *w = s->w;
  *amp = s->amp;
}

const el_ops el_sea = {
    .kind = "sea",
    .letter = 'n',
    .model_type = "sea",
    .n_nodes = 1,
    .size = sizeof(sea),
    .syntax = "Nname hull model [key=value ...] (.model model SEA (hs= [wm=] n= seed= u0= ...))",
    .notes =
        "    The RAO R(w) is STAwave-2 (Liu & Papanikolaou; ITTC Recommended Procedure\n"
        "    7.5-04-01-01.2, 2014 edition): a1 = 60.3 CB^1.34; a2 = Fr^1.5 exp(-3.5 Fr) for\n"
        "    Fr >= 0.12 and the low-Froude line 0.0072 + 0.1676 Fr below it (this branch's\n"
        "    revision is not verified: the ITTC text is not stored here); b1 = 11, d1 = 14 for\n"
        "    wb < 1 and b1 = -8.5, d1 = -14 above (the 2014 constants, not a later revision's\n"
        "    d1 = -566 (L/B)^-2.66); f1 = 0.692 (U/sqrt(T g))^0.769 + 1.81 CB^6.95 with U in m/s;\n"
        "    the reflection term with I1, K1 at 1.5 k T.  Checked term by term against one\n"
        "    independent implementation (validation/hydro/README.md).\n"
        "    Dimensions: the DDG-51 models (machines/sea_states.lib) take the paper's Table I\n"
        "    beam 20.12 m and draft 9.45 m with CB 0.506, a block coefficient defined on the\n"
        "    Holtrop hull's Lwl 142 m, B 19.06 m, T 6.15 m (vol 8424.4 m^3).  Kept as the paper\n"
        "    has it; made consistent (b=19.06 tm=6.15 cb=0.506) the mean added resistance in\n"
        "    Hs = 5 m at 20 kn falls 20.8 % (301,150 -> 238,370 N).",
    .params = sea_params,
    .nonlinear = 1,
    .parse = sea_parse,
    .stamp = sea_stamp,
    .residual = sea_residual,
    .jacobian = sea_jacobian,
    .signals = sea_signals,
    .signal_units = sea_signal_units,
    .signal_values = sea_signal_values,
    .destroy = sea_destroy,
};
