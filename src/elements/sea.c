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
 * Caveat, stated in validation/hydro/README.md: written from memory of the
 * procedure, not checked against its text in this session; the sign of the
 * Fr exponent in wb was chosen so that the peak falls at lambda/L ~ 1.26 at
 * Fr = 0.28 (the other sign puts it at lambda/L ~ 2.6, unphysical for a
 * destroyer).  rscale multiplies R(w).  The RAO is evaluated once, at the
 * design speed u0 (the paper's RAO is likewise one MIT5D run at 20 kn): the
 * force depends on time only, not on the hull's present speed. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "el.h"
#include "wageningen.h"

typedef struct sea_pair {
  double c, dw, dphi;
} sea_pair;

typedef struct sea {
  el_inst h;
  int u;
  double hs, wm, n, seed, wlo, whi, dwmax, u0, l, b, tm, cb, kyy, rho, g, mode, rscale;
  double A, B, m0_disc, rbar;
  int nk, np;
  double *w, *amp, *phi, *rao;
  sea_pair *pair;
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

/* STAwave-2 R_AW / zeta_a^2 [N/m^2] at wave frequency w (see the banner). */
double el_sea_rao(const el_inst *e, double w) {
  const sea *s = (const sea *)e;
  if (!(w > 0)) return 0.0;
  double g = s->g, L = s->l, fr = s->u0 / sqrt(g * L);
  double a1 = 60.3 * pow(s->cb, 1.34);
  double a2 = fr < 0.12 ? 0.0072 + 0.1676 * fr : pow(fr, 1.5) * exp(-3.5 * fr);
  double wb = sqrt(L / g) * cbrt(s->kyy) / 1.17 * pow(fmax(fr, 1e-6), 0.143) * w;
  double b1 = wb < 1 ? 11.0 : -8.5, d1 = wb < 1 ? 14.0 : -14.0;
  double rawm = 4 * s->rho * g * s->b * s->b / L * pow(wb, b1) * exp(b1 / d1 * (1 - pow(wb, d1))) *
                a1 * a2;
  double x = 1.5 * (w * w / g) * s->tm, i1 = bessel_i1(x), k1 = bessel_k1(x);
  double f1 = 0.692 * pow(s->u0 / sqrt(s->tm * g), 0.769) + 1.81 * pow(s->cb, 6.95);
  double alpha = M_PI * M_PI * i1 * i1 / (M_PI * M_PI * i1 * i1 + k1 * k1) * f1;
  double rawr = 0.5 * s->rho * g * s->b * alpha;
  return s->rscale * (rawm + rawr);
}

static int sea_parse(el_inst *e, el_build *b) {
  sea *s = (sea *)e;
  int nodes[1];
  const nl_model *m;
  if (el_read_device_head(b, nodes, 1, "hull", &m)) return -1;
  s->u = nodes[0];
  el_model_params(b, m, s, sea_params);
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
  s->rao = calloc((size_t)nk, sizeof *s->rao);
  if (!s->w || !s->amp || !s->phi || !s->rao) return el_err(b, -1, "out of memory");
  double w0 = s->wlo * s->wm, dw = (s->whi - s->wlo) * s->wm / nk;
  uint64_t st = (uint64_t)llround(s->seed);
  s->m0_disc = s->rbar = 0;
  for (int k = 0; k < nk; k++) {
    double lo = w0 + k * dw, hi = lo + dw;
    double a2 = 2 * (hyd_pm_cum(hi, s->A, s->B) - hyd_pm_cum(lo, s->A, s->B));
    s->w[k] = lo + 0.5 * dw;
    s->amp[k] = sqrt(a2);
    s->phi[k] = 2 * M_PI * (double)(splitmix64(&st) >> 11) / 9007199254740992.0;
    s->rao[k] = el_sea_rao(e, s->w[k]);
    s->m0_disc += 0.5 * a2;
    s->rbar += a2 * s->rao[k];
  }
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
      s->pair[np].c = 2 * s->amp[k] * s->amp[l] * el_sea_rao(e, 0.5 * (s->w[k] + s->w[l]));
      s->pair[np].dw = s->w[k] - s->w[l];
      s->pair[np].dphi = s->phi[k] - s->phi[l];
      np++;
    }
  s->np = np;
  return 0;
}

static double sea_force(const sea *s, double t) {
  double f = s->rbar;
  for (int i = 0; i < s->np; i++) f += s->pair[i].c * cos(s->pair[i].dw * t + s->pair[i].dphi);
  return f;
}

static void sea_residual(el_inst *e, const ckt_eval *ev) {
  sea *s = (sea *)e;
  ev->F[s->u] += sea_force(s, ev->t);
}

static const char *const sea_signals[] = {"force", "mean", "eta", "m0", "hs", NULL};

static void sea_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  sea *s = (sea *)e;
  double eta = 0;
  for (int k = 0; k < s->nk; k++) eta += s->amp[k] * cos(s->w[k] * ev->t + s->phi[k]);
  out[0] = sea_force(s, ev->t);
  out[1] = s->rbar;
  out[2] = eta; /* first-order wave elevation at the origin */
  out[3] = s->m0_disc;
  out[4] = 4 * sqrt(s->m0_disc);
}

static void sea_destroy(el_inst *e) {
  sea *s = (sea *)e;
  free(s->w);
  free(s->amp);
  free(s->phi);
  free(s->rao);
  free(s->pair);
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
    .params = sea_params,
    .parse = sea_parse,
    .residual = sea_residual,
    .signals = sea_signals,
    .signal_values = sea_signal_values,
    .destroy = sea_destroy,
};
