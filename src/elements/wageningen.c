/* wageningen.c — the Wageningen B-screw series open-water polynomials
 * (Oosterveld, M.W.C. & van Oossanen, P., "Further computer-analyzed data of
 * the Wageningen B-screw series", Int. Shipbuilding Progress 22(251), 1975;
 * tabulated in Bernitsas, Ray & Kinley, "KT, KQ and efficiency curves for the
 * Wageningen B-series propellers", Univ. of Michigan report 237, 1981), with
 * their Reynolds-number correction, and the ITTC-1957 and Pierson-Moskowitz
 * formulas that hull.c and sea.c use.
 *
 * The coefficient tables are ipsim's own copy (nothing is read at run time);
 * tests/test_hydro.c compares every coefficient with the checked
 * transcription ../shared/data/wageningen_b_series.txt when it is present.
 * Valid 2 <= Z <= 7, 0.30 <= AE/A0 <= 1.05, 0.5 <= P/D <= 1.4, Rn = 2e6. */
#include <math.h>

#include "wageningen.h"

const wag_term wag_kt[39] = {
    {0.00880496, 0, 0, 0, 0},
    {-0.204554, 1, 0, 0, 0},
    {0.166351, 0, 1, 0, 0},
    {0.158114, 0, 2, 0, 0},
    {-0.147581, 2, 0, 1, 0},
    {-0.481497, 1, 1, 1, 0},
    {0.415437, 0, 2, 1, 0},
    {0.0144043, 0, 0, 0, 1},
    {-0.0530054, 2, 0, 0, 1},
    {0.0143481, 0, 1, 0, 1},
    {0.0606826, 1, 1, 0, 1},
    {-0.0125894, 0, 0, 1, 1},
    {0.0109689, 1, 0, 1, 1},
    {-0.133698, 0, 3, 0, 0},
    {0.00638407, 0, 6, 0, 0},
    {-0.00132718, 2, 6, 0, 0},
    {0.168496, 3, 0, 1, 0},
    {-0.0507214, 0, 0, 2, 0},
    {0.0854559, 2, 0, 2, 0},
    {-0.0504475, 3, 0, 2, 0},
    {0.010465, 1, 6, 2, 0},
    {-0.00648272, 2, 6, 2, 0},
    {-0.00841728, 0, 3, 0, 1},
    {0.0168424, 1, 3, 0, 1},
    {-0.00102296, 3, 3, 0, 1},
    {-0.0317791, 0, 3, 1, 1},
    {0.018604, 1, 0, 2, 1},
    {-0.00410798, 0, 2, 2, 1},
    {-0.000606848, 0, 0, 0, 2},
    {-0.0049819, 1, 0, 0, 2},
    {0.0025983, 2, 0, 0, 2},
    {-0.000560528, 3, 0, 0, 2},
    {-0.00163652, 1, 2, 0, 2},
    {-0.000328787, 1, 6, 0, 2},
    {0.000116502, 2, 6, 0, 2},
    {0.000690904, 0, 0, 1, 2},
    {0.00421749, 0, 3, 1, 2},
    {0.0000565229, 3, 6, 1, 2},
    {-0.00146564, 0, 3, 2, 2},
};

const wag_term wag_kq[47] = {
    {0.00379368, 0, 0, 0, 0},
    {0.00886523, 2, 0, 0, 0},
    {-0.032241, 1, 1, 0, 0},
    {0.00344778, 0, 2, 0, 0},
    {-0.0408811, 0, 1, 1, 0},
    {-0.108009, 1, 1, 1, 0},
    {-0.0885381, 2, 1, 1, 0},
    {0.188561, 0, 2, 1, 0},
    {-0.00370871, 1, 0, 0, 1},
    {0.00513696, 0, 1, 0, 1},
    {0.0209449, 1, 1, 0, 1},
    {0.00474319, 2, 1, 0, 1},
    {-0.00723408, 2, 0, 1, 1},
    {0.00438388, 1, 1, 1, 1},
    {-0.0269403, 0, 2, 1, 1},
    {0.0558082, 3, 0, 1, 0},
    {0.0161886, 0, 3, 1, 0},
    {0.00318086, 1, 3, 1, 0},
    {0.015896, 0, 0, 2, 0},
    {0.0471729, 1, 0, 2, 0},
    {0.0196283, 3, 0, 2, 0},
    {-0.0502782, 0, 1, 2, 0},
    {-0.030055, 3, 1, 2, 0},
    {0.0417122, 2, 2, 2, 0},
    {-0.0397722, 0, 3, 2, 0},
    {-0.00350024, 0, 6, 2, 0},
    {-0.0106854, 3, 0, 0, 1},
    {0.00110903, 3, 3, 0, 1},
    {-0.000313912, 0, 6, 0, 1},
    {0.0035985, 3, 0, 1, 1},
    {-0.00142121, 0, 6, 1, 1},
    {-0.00383637, 1, 0, 2, 1},
    {0.0126803, 0, 2, 2, 1},
    {-0.00318278, 2, 3, 2, 1},
    {0.00334268, 0, 6, 2, 1},
    {-0.00183491, 1, 1, 0, 2},
    {0.000112451, 3, 2, 0, 2},
    {-0.0000297228, 3, 6, 0, 2},
    {0.000269551, 1, 0, 1, 2},
    {0.00083265, 2, 0, 1, 2},
    {0.00155334, 0, 2, 1, 2},
    {0.000302683, 0, 6, 1, 2},
    {-0.0001843, 0, 0, 2, 2},
    {-0.000425399, 0, 3, 2, 2},
    {0.0000869243, 3, 3, 2, 2},
    {-0.0004659, 0, 6, 2, 2},
    {0.0000554194, 1, 6, 2, 2},
};

static double ipow(double x, int n) {
  double r = 1.0;
  for (int i = 0; i < n; i++) r *= x;
  return r;
}

static double wag_sum(const wag_term *tab, int n, double J, double pd, double ear, double z) {
  double s = 0.0;
  for (int i = 0; i < n; i++)
    s += tab[i].c * ipow(J, tab[i].s) * ipow(pd, tab[i].t) * ipow(ear, tab[i].u) * ipow(z, tab[i].v);
  return s;
}

double wag_KT(double J, double pd, double ear, double z) { return wag_sum(wag_kt, 39, J, pd, ear, z); }
double wag_KQ(double J, double pd, double ear, double z) { return wag_sum(wag_kq, 47, J, pd, ear, z); }

/* Reynolds correction (Oosterveld & van Oossanen 1975, as reproduced by
 * Bernitsas et al. 1981), x = log10 Rn - 0.301.  The original table is not
 * stored here; these 9 + 13 coefficients equal those of four independent
 * third-party transcriptions (validation/hydro/README.md), and the tests
 * check two properties of the correction (near zero at Rn = 2e6, dKQ < 0 at
 * ship Reynolds numbers).  The propeller uses it only when rn is given. */
double wag_dKT(double J, double pd, double ear, double z, double rn) {
  double x = log10(rn) - 0.301, pd6 = ipow(pd, 6), J2 = J * J;
  return 0.000353485 - 0.00333758 * ear * J2 - 0.00478125 * ear * pd * J +
         0.000257792 * x * x * ear * J2 + 0.0000643192 * x * pd6 * J2 -
         0.0000110636 * x * x * pd6 * J2 - 0.0000276305 * x * x * z * ear * J2 +
         0.0000954 * x * z * ear * pd * J + 0.0000032049 * x * z * z * ear * pd * pd * pd * J;
}

double wag_dKQ(double J, double pd, double ear, double z, double rn) {
  double x = log10(rn) - 0.301, pd6 = ipow(pd, 6), J2 = J * J;
  return -0.000591412 + 0.00696898 * pd - 0.0000666654 * z * pd6 + 0.0160818 * ear * ear -
         0.000938091 * x * pd - 0.00059593 * x * pd * pd + 0.0000782099 * x * x * pd * pd +
         0.0000052199 * x * z * ear * J2 - 0.00000088528 * x * x * z * ear * pd * J +
         0.0000230171 * x * z * pd6 - 0.00000184341 * x * x * z * pd6 -
         0.00400252 * x * ear * ear + 0.000220915 * x * x * ear * ear;
}

void wag_collapse(wag_poly *p, double pd, double ear, double z, double rn) {
  for (int i = 0; i < 4; i++) p->kt[i] = p->kq[i] = 0.0;
  for (int i = 0; i < 39; i++)
    p->kt[wag_kt[i].s] += wag_kt[i].c * ipow(pd, wag_kt[i].t) * ipow(ear, wag_kt[i].u) * ipow(z, wag_kt[i].v);
  for (int i = 0; i < 47; i++)
    p->kq[wag_kq[i].s] += wag_kq[i].c * ipow(pd, wag_kq[i].t) * ipow(ear, wag_kq[i].u) * ipow(z, wag_kq[i].v);
  if (rn > 2e6) { /* both corrections are quadratic in J: recover coefficients */
    double t0 = wag_dKT(0, pd, ear, z, rn), t1 = wag_dKT(1, pd, ear, z, rn), tm = wag_dKT(-1, pd, ear, z, rn);
    double q0 = wag_dKQ(0, pd, ear, z, rn), q1 = wag_dKQ(1, pd, ear, z, rn), qm = wag_dKQ(-1, pd, ear, z, rn);
    p->kt[0] += t0;
    p->kt[1] += 0.5 * (t1 - tm);
    p->kt[2] += 0.5 * (t1 + tm) - t0;
    p->kq[0] += q0;
    p->kq[1] += 0.5 * (q1 - qm);
    p->kq[2] += 0.5 * (q1 + qm) - q0;
  }
}

double wag_eval(const double c[4], double J, double *dJ) {
  if (dJ) *dJ = c[1] + J * (2 * c[2] + 3 * c[3] * J);
  return c[0] + J * (c[1] + J * (c[2] + J * c[3]));
}

double hyd_cf_ittc57(double re) {
  double x = log10(re) - 2.0;
  return 0.075 / (x * x);
}

double hyd_pm_B(double hs, double g) { return 4.0 * 8.1e-3 * g * g / (hs * hs); }

double hyd_pm_S(double w, double A, double B) {
  if (!(w > 0)) return 0.0;
  double w4 = w * w * w * w;
  return A / (w4 * w) * exp(-B / w4);
}

double hyd_pm_cum(double w, double A, double B) {
  if (!(w > 0)) return 0.0;
  return A / (4.0 * B) * exp(-B / (w * w * w * w));
}
