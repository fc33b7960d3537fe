/* holtrop.c — Holtrop & Mennen (1982) / Holtrop (1984) calm-water resistance
 * (see holtrop.h).  Symbols as in the papers; L is the waterline length, V
 * the speed, Fn = V / sqrt(g L), CF supplied by the caller.
 *
 *   RF (1 + k1)  viscous:   RF = 1/2 rho V^2 S CF
 *     1982: 1 + k1 = c13 {0.93 + c12 (B/LR)^0.92497 (0.95 - CP)^-0.521448
 *                         (1 - CP + 0.0225 lcb)^0.6906},  c13 = 1 + 0.003 Cstern
 *           c12 = (T/L)^0.2228446 (T/L > 0.05), 48.20 (T/L - 0.02)^2.078 +
 *                 0.479948 (0.02..0.05), 0.479948 (< 0.02)
 *     1984: 1 + k1 = 0.93 + 0.487118 c14 (B/L)^1.06806 (T/L)^0.46106
 *                    (L/LR)^0.121563 (L^3/V)^0.36486 (1 - CP)^-0.604247,
 *           c14 = 1 + 0.011 Cstern
 *     LR = L (1 - CP + 0.06 CP lcb / (4 CP - 1))
 *   Rapp = 1/2 rho V^2 Sapp (1 + k2)eq CF
 *   RW   = c1 c2 c5 V rho g exp{m1 Fn^d + m cos(lambda Fn^-2)},  d = -0.9
 *     1982: m = m2 = c15 CP^2 exp(-0.1 Fn^-2), at every Fn;
 *     1984: m = m4 = 0.4 c15 exp(-0.034 Fn^-3.29); this RW-A for Fn <= 0.40,
 *           RW-B (c17 for c1, m3 for m1) for Fn >= 0.55, and between them the
 *           straight line RW-A(0.40) + (20 Fn - 8)/3 [RW-B(0.55) - RW-A(0.40)]
 *           through the two end values (so RW has a slope jump at 0.40 and
 *           0.55: the published method, kept as it is).
 *     c1 = 2223105 c7^3.78613 (T/B)^1.07961 (90 - iE)^-1.37565
 *     c7 = 0.229577 (B/L)^0.33333 (B/L < 0.11), B/L (0.11..0.25), 0.5 - 0.0625 L/B
 *     c2 = exp(-1.89 sqrt c3),  c3 = 0.56 ABT^1.5 / {B T (0.31 sqrt ABT + TF - hB)}
 *     c5 = 1 - 0.8 AT / (B T CM)
 *     m1 = 0.0140407 L/T - 1.75254 V^(1/3)/L - 4.79323 B/L - c16
 *     c16 = 8.07981 CP - 13.8673 CP^2 + 6.984388 CP^3 (CP < 0.8), 1.73014 - 0.7067 CP
 *     c15 = -1.69385 (L^3/V < 512), -1.69385 + (L/V^(1/3) - 8)/2.36 (..1726.91), 0
 *     lambda = 1.446 CP - 0.03 L/B (L/B < 12), 1.446 CP - 0.36
 *     c17 = 6919.3 CM^-1.3346 (V/L^3)^2.00977 (L/B - 2)^1.40692
 *     m3 = -7.2035 (B/L)^0.326869 (T/B)^0.605375
 *   RB   = 0.11 exp(-3 PB^-2) Fni^3 ABT^1.5 rho g / (1 + Fni^2)
 *     PB = 0.56 sqrt ABT / (TF - 1.5 hB),
 *     Fni = V / sqrt(g (TF - hB - 0.25 sqrt ABT) + 0.15 V^2)
 *   RTR  = 1/2 rho V^2 AT c6,  c6 = 0.2 (1 - 0.2 FnT) (FnT < 5), 0
 *     FnT = V / sqrt(2 g AT / (B + B CWP))
 *   RA   = 1/2 rho V^2 (S + Sapp) CA   (S + Sapp: as in the 1982 example)
 *     CA = 0.006 (L + 100)^-0.16 - 0.00205 + 0.003 sqrt(L/7.5) CB^4 c2 (0.04 - c4),
 *     c4 = min(TF/L, 0.04)
 * Estimates when not given: S = L (2T + B) sqrt CM (0.453 + 0.4425 CB -
 * 0.2862 CM - 0.003467 B/T + 0.3696 CWP) + 2.38 ABT/CB (1982) and
 * iE = 1 + 89 exp{-(L/B)^0.80856 (1 - CWP)^0.30484 (1 - CP - 0.0225 lcb)^0.6367
 * (LR/B)^0.34574 (100 V/L^3)^0.16302} (1984).
 * Written from the papers' formulas as reproduced in several independent
 * implementations (validation/hydro/README.md lists what was checked); the
 * 1982 paper's worked example is reproduced in tests/test_hydro.c. */
#include "holtrop.h"

#include <math.h>
#include <string.h>

/* exp{mA Fn^d + m(Fn) cos(lambda Fn^-2)} with m = A exp(-beta Fn^-gam), and
 * its Fn-derivative. */
static double hm_wave_exp(double fn, double mA, double lambda, double A, double beta, double gam,
                          double *dfn) {
  const double d = -0.9;
  double m = A * exp(-beta * pow(fn, -gam));
  double dm = m * beta * gam * pow(fn, -gam - 1);
  double ph = lambda / (fn * fn), cs = cos(ph), sn = sin(ph);
  double e = exp(mA * pow(fn, d) + m * cs);
  *dfn = e * (mA * d * pow(fn, d - 1) + dm * cs + m * sn * 2 * lambda / (fn * fn * fn));
  return e;
}

const char *hm_prepare(hm_const *c, const hm_hull *h) {
  memset(c, 0, sizeof *c);
  c->h = *h;
  double L = h->L, B = h->B, T = h->T, TF = h->TF > 0 ? h->TF : h->T, V = h->vol;
  c->h.TF = TF;
  if (h->year != 1982 && h->year != 1984) return "holtrop must be 0 (table), 1982 or 1984";
  if (!(L > 0 && B > 0 && T > 0 && V > 0)) return "holtrop: l, b, t and vol must be positive";
  if (!(h->cm > 0 && h->cm <= 1 && h->cwp > 0 && h->cwp <= 1))
    return "holtrop: cm and cwp must be in (0, 1]";
  c->cb = V / (L * B * T);
  c->cp = c->cb / h->cm;
  double cp = c->cp, lcb = h->lcb;
  if (!(cp > 0.3 && cp < 0.95)) return "holtrop: CP = vol/(l b t cm) must be in (0.3, 0.95)";
  if (!(1 - cp + 0.0225 * lcb > 0) || !(1 - cp - 0.0225 * lcb > 0)) return "holtrop: lcb out of range";
  c->lr = L * (1 - cp + 0.06 * cp * lcb / (4 * cp - 1));
  if (!(c->lr > 0)) return "holtrop: length of run LR <= 0 (lcb)";
  if (h->abt < 0 || h->at < 0 || h->sapp < 0) return "holtrop: abt, at and sapp must be >= 0";
  if (h->abt > 0 && !(TF - h->hb - 0.25 * sqrt(h->abt) > 0 && TF - 1.5 * h->hb > 0))
    return "holtrop: bulb (abt, hb) does not fit under the forward draught tf";
  c->s = h->s > 0 ? h->s
                  : L * (2 * T + B) * sqrt(h->cm) *
                            (0.453 + 0.4425 * c->cb - 0.2862 * h->cm - 0.003467 * B / T + 0.3696 * h->cwp) +
                        2.38 * h->abt / c->cb;
  c->ie = h->ie > 0 ? h->ie
                    : 1 + 89 * exp(-pow(L / B, 0.80856) * pow(1 - h->cwp, 0.30484) *
                                   pow(1 - cp - 0.0225 * lcb, 0.6367) * pow(c->lr / B, 0.34574) *
                                   pow(100 * V / (L * L * L), 0.16302));
  if (!(c->ie < 90)) return "holtrop: ie must be below 90 degrees";
  if (h->year == 1982) {
    double tl = T / L;
    double c12 = tl > 0.05 ? pow(tl, 0.2228446) : tl > 0.02 ? 48.20 * pow(tl - 0.02, 2.078) + 0.479948 : 0.479948;
    double c13 = 1 + 0.003 * h->cstern;
    c->k1 = c13 * (0.93 + c12 * pow(B / c->lr, 0.92497) * pow(0.95 - cp, -0.521448) *
                              pow(1 - cp + 0.0225 * lcb, 0.6906));
  } else {
    double c14 = 1 + 0.011 * h->cstern;
    c->k1 = 0.93 + 0.487118 * c14 * pow(B / L, 1.06806) * pow(T / L, 0.46106) * pow(L / c->lr, 0.121563) *
                       pow(L * L * L / V, 0.36486) * pow(1 - cp, -0.604247);
  }
  double bl = B / L;
  c->c7 = bl < 0.11 ? 0.229577 * pow(bl, 0.33333) : bl < 0.25 ? bl : 0.5 - 0.0625 / bl;
  c->c1 = 2223105 * pow(c->c7, 3.78613) * pow(T / B, 1.07961) * pow(90 - c->ie, -1.37565);
  c->c3 = h->abt > 0 ? 0.56 * pow(h->abt, 1.5) / (B * T * (0.31 * sqrt(h->abt) + TF - h->hb)) : 0;
  c->c2 = exp(-1.89 * sqrt(c->c3));
  c->c5 = 1 - 0.8 * h->at / (B * T * h->cm);
  if (!(c->c5 > 0)) return "holtrop: transom area at too large (c5 <= 0)";
  c->c16 = cp < 0.8 ? 8.07981 * cp - 13.8673 * cp * cp + 6.984388 * cp * cp * cp : 1.73014 - 0.7067 * cp;
  c->m1 = 0.0140407 * L / T - 1.75254 * cbrt(V) / L - 4.79323 * B / L - c->c16;
  double l3v = L * L * L / V;
  c->c15 = l3v < 512 ? -1.69385 : l3v < 1726.91 ? -1.69385 + (L / cbrt(V) - 8.0) / 2.36 : 0.0;
  c->lambda = L / B < 12 ? 1.446 * cp - 0.03 * L / B : 1.446 * cp - 0.36;
  c->c17 = 6919.3 * pow(h->cm, -1.3346) * pow(V / (L * L * L), 2.00977) * pow(L / B - 2, 1.40692);
  c->m3 = -7.2035 * pow(B / L, 0.326869) * pow(T / B, 0.605375);
  if (!(c->m1 < 0)) return "holtrop: m1 >= 0 (hull outside the regression: l/t too large?)";
  double c4 = fmin(TF / L, 0.04);
  c->ca = 0.006 * pow(L + 100, -0.16) - 0.00205 + 0.003 * sqrt(L / 7.5) * pow(c->cb, 4) * c->c2 * (0.04 - c4);
  if (h->year == 1984) {
    double base = c->c2 * c->c5 * V * h->rho * h->g, dummy;
    c->rwa04 = c->c1 * base * hm_wave_exp(0.40, c->m1, c->lambda, 0.4 * c->c15, 0.034, 3.29, &dummy);
    c->rwb055 = c->c17 * base * hm_wave_exp(0.55, c->m3, c->lambda, 0.4 * c->c15, 0.034, 3.29, &dummy);
  }
  return NULL;
}

void hm_eval(const hm_const *c, double V, double cf, double dcf_dv, hm_res *r) {
  const hm_hull *h = &c->h;
  double rho = h->rho, g = h->g, q = 0.5 * rho * V * V, dq = rho * V;
  double sg = sqrt(g * h->L), fn = V / sg, drw = 0;
  memset(r, 0, sizeof *r);
  r->fn = fn;
  /* viscous: hull with its form factor, appendages with theirs */
  double sv = c->s * c->k1 + h->sapp * h->k2;
  r->rf = q * c->s * cf;
  r->rapp = q * h->sapp * h->k2 * cf;
  double dvisc = dq * sv * cf + q * sv * dcf_dv;
  /* wave: below Fn 0.02 it is below 1e-30 of its scale (exp(m1 Fn^-0.9)),
   * and the powers of Fn would overflow near rest */
  if (fn > 0.02) {
    double base = c->c2 * c->c5 * h->vol * rho * g, de;
    if (h->year == 1982) {
      r->rw = c->c1 * base * hm_wave_exp(fn, c->m1, c->lambda, c->c15 * c->cp * c->cp, 0.1, 2.0, &de);
      drw = c->c1 * base * de / sg;
    } else if (fn <= 0.40) {
      r->rw = c->c1 * base * hm_wave_exp(fn, c->m1, c->lambda, 0.4 * c->c15, 0.034, 3.29, &de);
      drw = c->c1 * base * de / sg;
    } else if (fn >= 0.55) {
      r->rw = c->c17 * base * hm_wave_exp(fn, c->m3, c->lambda, 0.4 * c->c15, 0.034, 3.29, &de);
      drw = c->c17 * base * de / sg;
    } else {
      r->rw = c->rwa04 + (20 * fn - 8) / 3 * (c->rwb055 - c->rwa04);
      drw = 20.0 / 3 * (c->rwb055 - c->rwa04) / sg;
    }
  }
  /* bulb near the surface */
  double drb = 0;
  if (h->abt > 0) {
    double pb = 0.56 * sqrt(h->abt) / (h->TF - 1.5 * h->hb);
    double a = g * (h->TF - h->hb - 0.25 * sqrt(h->abt)), D = sqrt(a + 0.15 * V * V);
    double F = V / D, dF = a / (D * D * D), F2 = F * F;
    double K = 0.11 * exp(-3 / (pb * pb)) * pow(h->abt, 1.5) * rho * g;
    r->rb = K * F2 * F / (1 + F2);
    drb = K * (3 * F2 + F2 * F2) / ((1 + F2) * (1 + F2)) * dF;
  }
  /* immersed transom */
  double drtr = 0;
  if (h->at > 0) {
    double sgt = sqrt(2 * g * h->at / (h->B + h->B * h->cwp)), fnt = V / sgt;
    if (fnt < 5) {
      double c6 = 0.2 * (1 - 0.2 * fnt);
      r->rtr = q * h->at * c6;
      drtr = dq * h->at * c6 + q * h->at * (-0.04 / sgt);
    }
  }
  /* model-ship correlation */
  r->ra = q * (c->s + h->sapp) * c->ca;
  double dra = dq * (c->s + h->sapp) * c->ca;
  r->total = r->rf * c->k1 + r->rapp + r->rw + r->rb + r->rtr + r->ra;
  r->dtotal = dvisc + drw + drb + drtr + dra;
}
