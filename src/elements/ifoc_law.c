/* ifoc_law.c — the indirect rotor-field-oriented, dc-link-stabilized
 * controller of the seed paper (sec. II.B, Figs. 2 and 3, eqs. 5-7, Table
 * III; after Sudhoff, Wasynczuk & Krause's 1996 report [16] and Sudhoff et
 * al., IEEE Trans. EC 13(1) 1998 [13]) as a pure function: local unknowns
 * in, state-row right-hand sides and the 15 duty commands out.  The PDF
 * text is garbled; each reconstruction is marked RECONSTRUCTION below and
 * listed in validation/drive/README.md.
 *
 * Frames and signs (Krause, "Analysis of Electric Machinery and Drive
 * Systems", 2nd ed., with m phases): rail j (1..3) feeds machine phases
 * k = j + 3 (i - 1), i = 1..5, whose axes are at phi_k = (k - 1) 24 deg =
 * (j - 1) 24 + (i - 1) 72 deg.  Rail j's synchronous-frame components are
 *   fq_j = 2/5 sum_i f_k cos(theta_e - phi_k),
 *   fd_j = 2/5 sum_i f_k sin(theta_e - phi_k),
 *   f0_j = 1/5 sum_i f_k,
 *   falpha_j = 2/5 sum_i f_k cos(3 psi_i),  fbeta_j = 2/5 sum_i f_k sin(3 psi_i)
 * (RECONSTRUCTION: the paper names 0, alpha, beta only), psi_i = (i - 1) 72 deg
 * (the 5-phase set's second plane, stationary), and
 * the inverse f_k = fq cos(theta_e - phi_k) + fd sin(...) + f0 + falpha
 * cos(3 psi_i) + fbeta sin(3 psi_i).  Rotor flux on the d axis (lambda_qr =
 * 0), so Te = (m/2)(P/2)(Lm/Lr) lambda_dr iqs and the slip is eq. 5.
 *
 * Why the x/y/z split decouples the rails (the reason for eq. 6): with
 * sinusoidal windings the rails couple only through the air gap, so with
 * Lm the 15-phase magnetizing inductance rail j's flux is
 *   lambda_qdj = Lls i_qdj + Lm (i_qd,z + i_qdr),  i_qd,z = (i_1 + i_2 + i_3)/3,
 * and eliminating the rotor current with lambda_dr,
 *   v_qj = rs i_qj + we [Lls (i_dj - i_dz) + sigma Ls i_dz + (Lm/Lr) lambda_dr]
 *          + p[Lls (i_qj - i_qz) + sigma Ls i_qz] (and the d axis alike),
 * sigma Ls = Lls + Lm Llr/Lr.  The differences between rails (x, y) see only
 * the leakage Lls, the mean (z) sees sigma Ls and the rotor: three
 * independent plants, hence the separate X/Y and Z gains of Table III. */
#include <math.h>
#include <string.h>

#include "ifoc.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Limits and floors; with L->pattern set they pass their input through, so
 * that differencing the law finds every entry any state can reach. */
static double clamp_(const ifoc_law *L, double v, double lo, double hi) {
  return L->pattern ? v : v < lo ? lo : v > hi ? hi : v;
}
static double floor_(const ifoc_law *L, double v, double lo) { return L->pattern || v > lo ? v : lo; }
#define clamp(v, lo, hi) clamp_(L, v, lo, hi)

/* RECONSTRUCTION of eq. 6 (T).  The garbled matrix shows a first row
 * proportional to (2, -1, -1), a second to (0, 1, -1) and a third of equal
 * entries, and the text says T is not orthogonal and that in balance x = y
 * = 0 and z "equals the corresponding i component": z is the mean.  The
 * scale of the x and y rows is not recoverable, and it does not matter:
 * the regulator is T^-1 K T with K diagonal (equal gains on x and y), and
 * for any diagonal row scaling D, (DT)^-1 K (DT) = T^-1 K T.  We take
 *   x = (2 a - b - c)/3,  y = (b - c)/sqrt 3,  z = (a + b + c)/3. */
static void T_fwd(const double *r, double *x) {
  x[0] = (2 * r[0] - r[1] - r[2]) / 3;
  x[1] = (r[1] - r[2]) / sqrt(3.0);
  x[2] = (r[0] + r[1] + r[2]) / 3;
}
static void T_inv(const double *x, double *r) {
  const double h = 0.5 * sqrt(3.0);
  r[0] = x[0] + x[2];
  r[1] = -0.5 * x[0] + h * x[1] + x[2];
  r[2] = -0.5 * x[0] - h * x[1] + x[2];
}

void ifoc_prepare(ifoc_law *L) {
  const ifoc_par *p = &L->p;
  L->en[0] = p->en1 != 0;
  L->en[1] = p->en2 != 0;
  L->en[2] = p->en3 != 0;
  L->nen = L->en[0] + L->en[1] + L->en[2];
  for (int j = 0; j < IFOC_RAILS; j++) L->th0[j] = L->en[j] && L->nen ? p->tinit / L->nen : 0;
  L->Lr = p->llr + p->lm;
  L->sLs = p->lls + p->lm * p->llr / L->Lr;
  /* one rail's 5 phases carry iqs_j: its share of Te = (m/2)(P/2)(Lm/Lr)
   * lambda_dr iqs of the 15-phase machine (equal rail currents) is
   * (5/2)(P/2)(Lm/Lr) lambda_dr iqs_j */
  L->kt = 0.5 * IFOC_PPR * 0.5 * p->poles * p->lm / L->Lr;
  for (int k = 0; k < IFOC_PHASES; k++) {
    double a = k * 2 * M_PI / IFOC_PHASES;
    L->cphi[k] = cos(a);
    L->sphi[k] = sin(a);
  }
  for (int i = 0; i < IFOC_PPR; i++) {
    double a = 3 * i * 2 * M_PI / IFOC_PPR;
    L->c3[i] = cos(a);
    L->s3[i] = sin(a);
  }
  for (int j = 0; j < IFOC_RAILS; j++) {
    L->tauv[IF_TH - IF_NIN + j] = 1;
    L->tauv[IF_VF - IF_NIN + j] = p->tau;
    for (int c = 0; c < 3; c++) L->tauv[IF_Z0 - IF_NIN + 3 * j + c] = p->tau0;
  }
  const double te[3] = {p->taux, p->tauy, p->tauz};
  for (int a = 0; a < 6; a++) {
    L->tauv[IF_EF - IF_NIN + a] = te[a % 3];
    L->tauv[IF_XI - IF_NIN + a] = 1;
  }
  L->tauv[IF_TE - IF_NIN] = 1;
}

void ifoc_eval(const ifoc_law *L, const double *x, ifoc_out *o) {
  const ifoc_par *p = &L->p;
  double *f = o->f;
#define F(i) f[(i) - IF_NIN]
  const double n = L->nen > 0 ? L->nen : 1;
  const double wr = 0.5 * p->poles * x[IF_WM];
  double vdc[IFOC_RAILS], iqr[IFOC_RAILS], idr[IFOC_RAILS];

  /* --- paralleling control, torque limiter, link stabilizer, current
   * commands and current limiter, per rail ------------------------------ */
  for (int j = 0; j < IFOC_RAILS; j++) {
    const int en = L->en[j];
    vdc[j] = x[IF_VP + j] - x[IF_VN + j];
    /* paralleling: Te* and lambda_dr* split equally over the enabled rails */
    double tj = en ? x[IF_TC] / n : 0;
    o->tstar[j] = tj;
    /* RECONSTRUCTION, torque limiter: magnitude limit Te,lim, then the output follows the
     * limited command at the rate K (Te,c - T^) ("the rate of change of the
     * output T^e command is governed by a constant gain K"), that rate
     * itself limited to +-Te,slew */
    double th = x[IF_TH + j] + L->th0[j];
    double tc = clamp(tj, -p->tlim, p->tlim);
    F(IF_TH + j) = clamp(p->k * (tc - th), -p->tslew, p->tslew);
    o->that[j] = th;
    /* RECONSTRUCTION, link-stabilizing control [13]: vdcf is vdc through
     * the first-order filter tau (Table III, 20 ms); the torque command is
     * scaled by (vdc/vdcf)^ks.  Below the filter's corner vdc = vdcf and
     * the command passes unchanged (the drive stays a torque transducer,
     * a constant-power load in steady state); above it the inverter power
     * Te wr varies as vdc^ks, i.e. for ks = 2 the drive looks to the LC
     * link like a resistance vdc^2/P instead of the negative incremental
     * resistance -vdc^2/P of a tightly regulated drive, which is what
     * destabilizes the link (the negative-impedance instability of [13]).
     * vdcb (5618 V = 3 sqrt2/pi 4160 V, the six-pulse bridge's no-load
     * output) is the filter's start value (its state is vdcf - vdcb) and
     * sets the floor vdcmin of the divisions. */
    double vf = x[IF_VF + j] + p->vdcb;
    F(IF_VF + j) = vdc[j] - vf;
    o->vdcf[j] = vf;
    double vmin = p->vdcmin * p->vdcb;
    double ratio = floor_(L, vdc[j], vmin) / floor_(L, vf, vmin);
    /* pow() was 10 % of a switching run's time: the default ks = 2 is a square */
    double tei = th * (p->ks == 2 ? ratio * ratio : pow(ratio, p->ks));
    o->tei[j] = tei;
    /* RECONSTRUCTION, qd current commands: lambda_dr* split the same way; rail j's share
     * of the flux, Lm ids_j / 3 (each rail is a third of the air-gap MMF),
     * is lambda_dr* / n, so ids_j* = 3 lambda_dr* / (n Lm); its torque share
     * tei = kt lambda_dr* iqs_j* (kt above) */
    double ids = en ? 3 * p->lambda / (n * p->lm) : 0;
    double iqs = en ? tei / (L->kt * p->lambda) : 0;
    /* current limiter: ids* kept (it holds the flux), iqs* cut to the
     * remaining amplitude sqrt(Is,lim^2 - ids*^2) */
    ids = clamp(ids, -p->islim, p->islim);
    double iqmax = sqrt(fmax(p->islim * p->islim - ids * ids, 0));
    iqs = clamp(iqs, -iqmax, iqmax);
    iqr[j] = iqs;
    idr[j] = ids;
    o->iqref[j] = iqs;
    o->idref[j] = ids;
  }

  /* --- supervisory: eq. 5, ws = rr sum iqs* / (Lr sum ids*), we = wr + ws,
   * theta_e' = we.  theta_e is one state (an "angle" unknown, ifoc.c), not
   * a cos/sin oscillator pair: over long steps (the phasor runs, steps of
   * milliseconds) a pair's BDF phase error and the machine's own drifted
   * apart and the drive lost its field orientation.
   *
   * The pin -eps sin(theta_e): at a DC operating point (we = 0) every angle
   * is an equilibrium and the row theta' - we would be singular; this makes
   * theta_e = 0 the operating point (a pre-magnetized start; the row's
   * pivot there is eps, as the old pair's -1e-6 s term was).  A linear pin
   * eps theta_e would drift: with theta_e ~ we t its phase error grows as
   * eps we t^2 / 2 (6e-4 rad over 110 s at 100 rad/s for eps = 1e-9 1/s).
   * With sin the perturbation is periodic in theta_e: a turning controller
   * is retarded by at most ~2 eps / we (2e-8 rad at 100 rad/s), bounded,
   * however long the run; the pin costs no extra libm call. --- */
  double sq = iqr[0] + iqr[1] + iqr[2], sd = idr[0] + idr[1] + idr[2];
  double ws = sd != 0 ? p->rr * sq / (L->Lr * sd) : 0;
  double we = wr + ws;
  o->ws = ws;
  o->we = we;
  const double th_e = x[IF_TE], ch = cos(th_e), sh = sin(th_e);
  F(IF_TE) = we - 1e-6 * sh;
  o->c = ch;
  o->s = sh;

  /* --- measured currents to qd (synchronous) and 0 alpha beta ------------ */
  double cq[IFOC_PHASES], sd_[IFOC_PHASES]; /* cos, sin of theta_e - phi_k */
  for (int k = 0; k < IFOC_PHASES; k++) {
    cq[k] = ch * L->cphi[k] + sh * L->sphi[k];
    sd_[k] = sh * L->cphi[k] - ch * L->sphi[k];
  }
  double iqm[IFOC_RAILS], idm[IFOC_RAILS];
  o->te_est = 0;
  for (int j = 0; j < IFOC_RAILS; j++) {
    double q = 0, d = 0, z = 0, a = 0, b = 0;
    for (int i = 0; i < IFOC_PPR; i++) {
      int k = j + IFOC_RAILS * i;
      double ik = x[IF_I + k];
      q += ik * cq[k];
      d += ik * sd_[k];
      z += ik;
      a += ik * L->c3[i];
      b += ik * L->s3[i];
    }
    iqm[j] = 0.4 * q;
    idm[j] = 0.4 * d;
    o->iq[j] = iqm[j];
    o->id[j] = idm[j];
    double i0ab[3] = {z / IFOC_PPR, 0.4 * a, 0.4 * b};
    for (int m = 0; m < 3; m++) {
      o->i0ab[3 * j + m] = i0ab[m];
      F(IF_Z0 + 3 * j + m) = i0ab[m] - x[IF_Z0 + 3 * j + m];
    }
    /* estimated torque: the rails' measured iqs with the commanded flux */
    o->te_est += L->kt * p->lambda * iqm[j];
  }

  /* --- decoupled current regulator (Fig. 3) ------------------------------ */
  double rq[3], rd[3];
  T_fwd(iqr, rq);
  T_fwd(idr, rd);
  const double kp[3] = {p->kpx, p->kpy, p->kpz}, ki[3] = {p->kix, p->kiy, p->kiz};
  const double Lx[3] = {p->lls, p->lls, L->sLs};
  double vq[3], vd[3], pq[3], pd[3]; /* pq, pd: the PI part alone */
  for (int a = 0; a < 3; a++) {
    /* PI on the filtered error plus the feed-forward of the plant above:
     * rs i* and the speed voltages we L i* (L = Lls for x, y; sigma Ls for
     * z), and on z's q axis the back-EMF we (Lm/Lr) lambda_dr with
     * lambda_dr = Lm i_dz* (steady state) */
    double eq = x[IF_EF + a], ed = x[IF_EF + 3 + a];
    double ffq = p->rs * rq[a] + we * Lx[a] * rd[a];
    double ffd = p->rs * rd[a] - we * Lx[a] * rq[a];
    if (a == 2) ffq += we * p->lm * p->lm / L->Lr * rd[2];
    pq[a] = kp[a] * eq + x[IF_XI + a];
    pd[a] = kp[a] * ed + x[IF_XI + 3 + a];
    vq[a] = pq[a] + ffq;
    vd[a] = pd[a] + ffd;
    o->err[a] = eq;
    o->err[3 + a] = ed;
    o->vxyz[a] = vq[a];
    o->vxyz[3 + a] = vd[a];
    F(IF_XI + a) = ki[a] * eq;
    F(IF_XI + 3 + a) = ki[a] * ed;
  }
  double vqr[3], vdr[3], pqr[3], pdr[3];
  T_inv(vq, vqr);
  T_inv(vd, vdr);
  T_inv(pq, pqr);
  T_inv(pd, pdr);
  /* The error low-pass (switching noise) on T (i* - i).  RECONSTRUCTION: a rail that is
   * out has no current to regulate; its error is replaced by -vpi_j / Kpz,
   * vpi_j the PI part of its (unused) voltage command, which the regulator
   * then drives to zero (the feed-forward part, the open rail's back-EMF,
   * would be a ramp disturbance while the machine accelerates).
   * Without it one combination of the three integrators would reach
   * neither a used output nor an error: a neutral mode, and a singular
   * operating point. */
  double eqr[3], edr[3], eqx[3], edx[3];
  for (int j = 0; j < IFOC_RAILS; j++) {
    eqr[j] = L->en[j] ? iqr[j] - iqm[j] : -pqr[j] / p->kpz;
    edr[j] = L->en[j] ? idr[j] - idm[j] : -pdr[j] / p->kpz;
  }
  T_fwd(eqr, eqx);
  T_fwd(edr, edx);
  for (int a = 0; a < 3; a++) {
    F(IF_EF + a) = eqx[a] - x[IF_EF + a];
    F(IF_EF + 3 + a) = edx[a] - x[IF_EF + 3 + a];
  }

  /* --- back to phases, zero sequence / second plane, duty --------------- */
  for (int j = 0; j < IFOC_RAILS; j++) {
    /* eq. 7: v0ab = -K0/(tau0 s + 1) i0ab (the filter state is the filtered
     * current) */
    double v0 = -p->k0 * x[IF_Z0 + 3 * j], va = -p->k0 * x[IF_Z0 + 3 * j + 1],
           vb = -p->k0 * x[IF_Z0 + 3 * j + 2];
    double vdiv = floor_(L, vdc[j], p->vdcmin * p->vdcb);
    for (int i = 0; i < IFOC_PPR; i++) {
      int k = j + IFOC_RAILS * i;
      double v = vqr[j] * cq[k] + vdr[j] * sd_[k] + v0 + va * L->c3[i] + vb * L->s3[i];
      o->duty[k] = L->en[j] ? clamp(v / vdiv, -1, 1) : 0;
    }
  }
#undef F
}
