/* wageningen.h — Wageningen B-screw series open-water polynomials and the
 * other hydrodynamic formulas shared by propeller.c, hull.c and sea.c (and the
 * physics tests): KT/KQ (Oosterveld & van Oossanen 1975), their Reynolds
 * correction, ITTC-1957 friction, the Pierson-Moskowitz spectrum. */
#ifndef IPSIM_WAGENINGEN_H
#define IPSIM_WAGENINGEN_H

/* One polynomial term: C * J^s * (P/D)^t * (AE/A0)^u * Z^v. */
typedef struct wag_term {
  double c;
  int s, t, u, v;
} wag_term;

extern const wag_term wag_kt[39]; /* KT at Rn = 2e6, 39 terms */
extern const wag_term wag_kq[47]; /* KQ at Rn = 2e6, 47 terms */

/* A propeller's coefficients collapsed to polynomials in J:
 * KT(J) = kt[0] + kt[1] J + kt[2] J^2 + kt[3] J^3 (same for KQ), with the
 * Reynolds correction (rn > 2e6; rn <= 0: none) folded in. */
typedef struct wag_poly {
  double kt[4], kq[4];
} wag_poly;

void wag_collapse(wag_poly *p, double pd, double ear, double z, double rn);
/* KT, KQ at (J, P/D, AE/A0, Z) straight from the tables (Rn = 2e6). */
double wag_KT(double J, double pd, double ear, double z);
double wag_KQ(double J, double pd, double ear, double z);
/* Reynolds corrections dKT, dKQ at Rn (Oosterveld & van Oossanen 1975). */
double wag_dKT(double J, double pd, double ear, double z, double rn);
double wag_dKQ(double J, double pd, double ear, double z, double rn);
/* Value and derivative of a cubic in J. */
double wag_eval(const double c[4], double J, double *dJ);

/* ITTC-1957 model-ship correlation line CF = 0.075 / (log10 Re - 2)^2. */
double hyd_cf_ittc57(double re);

/* Pierson-Moskowitz S(w) = A w^-5 exp(-B w^-4) [m^2 s]; A = 8.1e-3 g^2,
 * B = 4 A / Hs^2 (one-parameter form: m0 = A/(4B) = Hs^2/16). */
double hyd_pm_B(double hs, double g);
double hyd_pm_S(double w, double A, double B);
/* Integral of S from 0 to w: (A/4B) exp(-B w^-4). */
double hyd_pm_cum(double w, double A, double B);

#endif
