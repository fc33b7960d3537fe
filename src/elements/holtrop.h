/* holtrop.h — calm-water resistance by Holtrop & Mennen (1982, "An
 * approximate power prediction method", Int. Shipbuilding Progress 29) and
 * Holtrop (1984, "A statistical re-analysis of resistance and propulsion
 * data", ISP 31), for hull.c (method holtrop=1982|1984) and the tests.
 *
 *   Rtotal = RF (1 + k1) + Rapp + RW + RB + RTR + RA
 *
 * hm_prepare() does every speed-independent part once (form factor, c1..c17,
 * m1, m3, lambda, the wetted-surface and entrance-angle estimates, CA);
 * hm_eval() returns the components at one speed and dRtotal/dV (exact, for
 * the element's Jacobian).  See holtrop.c for the formulas and where the two
 * editions differ. */
#ifndef IPSIM_HOLTROP_H
#define IPSIM_HOLTROP_H

typedef struct hm_hull {
  int year;                 /* 1982 or 1984 */
  double L, B, T, TF, vol;  /* waterline length, beam, mean and forward draught, displacement volume */
  double cm, cwp, lcb;      /* midship and waterplane coefficients; lcb in % of L forward of L/2 */
  double abt, hb, at;       /* bulb transverse area, its centre above keel, immersed transom area */
  double cstern;            /* afterbody form: -25 pram, -10 V, 0 normal, 10 U (Hogner) */
  double s, ie;             /* wetted surface and half entrance angle (deg); <= 0: Holtrop's estimate */
  double sapp, k2;          /* appendage wetted surface and its equivalent 1 + k2 */
  double rho, g;
} hm_hull;

typedef struct hm_const {
  hm_hull h;
  double cb, cp, lr, s, ie, k1; /* k1 holds 1 + k1 */
  double c1, c2, c3, c5, c7, c15, c16, c17, m1, m3, lambda, ca;
  double rwa04, rwb055;         /* 1984: RW-A at Fn 0.40 and RW-B at Fn 0.55 */
} hm_const;

typedef struct hm_res {
  double fn, rf, rapp, rw, rb, rtr, ra, total, dtotal; /* N; dtotal = dRtotal/dV */
} hm_res;

/* Fill c from h; returns NULL or a message naming the offending input. */
const char *hm_prepare(hm_const *c, const hm_hull *h);
/* Components at speed V >= 0 with the friction coefficient cf and dcf/dV
 * supplied by the caller (hull.c: ITTC-1957, regularized at rest). */
void hm_eval(const hm_const *c, double V, double cf, double dcf_dv, hm_res *r);

#endif
