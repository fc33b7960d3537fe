/* indmachine_rotor.c — the induction machine (indmachine.c) with its
 * fundamental plane integrated in a frame that turns with the rotor
 * (frame=rotor).  Same machine, same terminals and signals; only the
 * unknowns the integrator carries differ.
 *
 * Why.  In the stationary frame the phase currents and rotor fluxes are
 * sinusoids at the supply frequency, and an integrator following them needs
 * ~20-50 steps per electrical period however steady the drive is; over long
 * steps its phase error also turns the rotor flux away from where a
 * field-oriented controller believes it is (the averaged ship lost 31 % of
 * its torque at reltol 1e-2).  In the rotor frame the fundamental-plane
 * states move at the slip frequency (~0.05 Hz in the ship's steady drive), so
 * an averaged drive's step is set by its real dynamics.  (PLECS and
 * Simscape integrate their machines in the rotor frame for the same reason.)
 *
 * Unknowns:
 *   i_k      the m phase currents (branch "#i<k>", ALGEBRAIC here: what the
 *            network and a controller's current sensing see),
 *   Iq, Id   "#iq", "#id": the stator qd currents in the frame at angle theta,
 *   h_k      "#h<k>", k = 1..m: phase k's current outside the fundamental
 *            plane (the harmonic planes h = 2 .. (m-1)/2 of an m-phase
 *            winding and the zero sequence; they see only rs and Lls and no
 *            rotor), per phase, stationary,
 *   vqs, vds "#vqs" "#vds" (ALGEBRAIC, quantity "voltage"): the stationary
 *            qd projection of the winding voltages,
 *   psiqr, psidr  "#psiqr" "#psidr": rotor flux linkages in the frame,
 *   theta    "#theta": the frame angle (quantity "angle", electrical rad).
 * The phase currents are i_k = P_k(theta) (Iq, Id) + h_k, with
 *   P_k(theta) (Iq, Id) = Iq cos(theta - alpha_k) + Id sin(theta - alpha_k)
 * (Krause's arbitrary-frame transform, which is the stationary one at
 * theta = 0: P_k = iqs c_k - ids s_k, c_k, s_k = cos, sin alpha_k, with
 * indmachine.c's fq = (2/m) sum f_k c_k, fd = -(2/m) sum f_k s_k).
 *
 * Rows (motor convention, p = d/dt, w = theta' the frame speed, wr =
 * (poles/2) wm, v_k = v(a_k) - v(b_k)):
 *   i_k:   i_k - P_k(theta) I - h_k = 0
 *   h_k:   v_k - (c_k vqs - s_k vds) - rs h_k - Lls h_k' = 0
 *   vqs:   vqs - (2/m) sum_k c_k v_k = 0,   vds:  vds + (2/m) sum_k s_k v_k = 0
 *   Iq:    vq - rs Iq - w lambda_d - p lambda_q = 0,  lambda_q = sLs Iq + kr psiqr
 *   Id:    vd - rs Id + w lambda_q - p lambda_d = 0,  lambda_d = sLs Id + kr psidr
 *          vq = cos(theta) vqs - sin(theta) vds,  vd = sin(theta) vqs + cos(theta) vds
 *          (= (2/m) sum_k v_k (cos, sin)(theta - alpha_k))
 *   psiqr: psiqr' + (rr/Lr)(psiqr - Lm Iq) + (w - wr) psidr = 0
 *   psidr: psidr' + (rr/Lr)(psidr - Lm Id) - (w - wr) psiqr = 0
 *   theta: theta' - wr + eps theta = 0
 *   Te = (m/2)(poles/2) kr (psidr Iq - psiqr Id) into the shaft,
 * sLs = Lls + Lm Llr/Lr, kr = Lm/Lr (Krause ch. 6; the stationary rows of
 * indmachine.c are these at w = 0 with the qd projection of the phase
 * rows).  The frame speed w is the angle's own derivative, so the model is
 * exact for ANY trajectory of theta; the theta row only chooses one that
 * follows the rotor.  eps = 1e-9 1/s pins theta at a DC operating point
 * (where theta' = 0 and the row would be singular) and costs nothing in a
 * transient: the frame then runs eps theta ~ 1e-5 rad/s behind the rotor
 * after 110 s at 100 rad/s, and the rows account for it exactly.
 *
 * The h rows.  c_k vqs - s_k vds is the fundamental-plane part Pi v of the
 * winding voltages (Pi = the projector onto (c_k), (s_k)), so the h rows are
 * (I - Pi) v = rs h + Lls h': the other planes' equations, written per
 * phase.  h has m components for m - 2 planes' worth of current; its
 * fundamental-plane part obeys (Pi of the h rows)
 *   d/dt (Pi h) = -(rs/Lls) Pi h,
 * so Pi h = 0 is an invariant that decays (tau Lls/rs, 56 ms for the 19 MW
 * machine) if anything disturbs it: starting from h = 0 (every start: zero
 * currents, or init=1's balanced state, which has h = 0) it stays 0 (the
 * 15-phase deck: |Pi h| <= 5e-12 A against 600 A phase currents), and
 * i = P I + h is the same current as the other planes' in any basis.
 * Why this form: an orthonormal basis B of the other planes (the earlier
 * z_j = B^T i, m - 2 unknowns) is dense, every i_k row held every z_j and
 * every z_j row all 2m terminal voltages, as did the Iq, Id rows; per
 * 15-phase machine 774 Jacobian entries, of which 195 + 390 were B's.
 * Here an i_k row has 5 entries, an h_k row 5, and only the two vqs, vds
 * rows see all 2m terminals: 272 entries.  The averaged ship
 * (netlists/ddg51.cir, two machines): 4818 -> 3814 nonzeros, KLU's L + U
 * ~11,200-13,100 -> ~8,850-9,700, KLU 60 % -> 54 % of the run, 110 s one
 * run 7.9 s -> 7.1 s wall; drive15 averaged: 1694 -> 1192 nonzeros.
 * (The ship's steps went 21,888 -> 24,422, which is not the formulation:
 * its step count moves with the number of unknowns (IDA's WRMS norm is over
 * all n), and the old form with 8 idle algebraic unknowns added took 24,998;
 * before t = 2 s, machines at rest, the two are bit-identical.)
 *
 * The error test: IDA measures the local error of the differential unknowns
 * (Iq, Id, h, psi, theta) only; the phase currents and vqs, vds follow from
 * them and the terminal voltages.  Each h_k gets phase 1's current as its
 * tolerance reference (tol_ref): it is ~0 in balance.  Known limits: a DC
 * operating point with the shaft turning has theta = wr/eps (valid, but a
 * meaningless 1e11 rad): start such a deck with uic.  Windings that carry
 * no current while the others do (an inverter rail out) make h_k of those
 * phases minus the fundamental's share there: it turns at the stator
 * frequency, and the steps are as short as in the stationary frame
 * (netlists/ddg51_rail_out.cir: 464k steps against the base's 8k). */
#include <math.h>
#include <stdio.h>

#include "el.h"
#include "indmachine_impl.h"

#define FRAME_EPS 1e-9

static int add(ckt *k, const char *el, const char *what, ckt_unk_kind kind, int diff,
               const char *q) {
  char buf[512];
  snprintf(buf, sizeof buf, "%s#%s", el, what);
  return ckt_add_unknown(k, buf, kind, diff, q);
}

int im_rotor_setup(indm *s, ckt *k, const char *name) {
  im_rotor *R = &s->R;
  int m = s->m;
  char nm[16];
  for (int j = 0; j < m; j++) {
    snprintf(nm, sizeof nm, "i%d", j + 1);
    if ((s->br[j] = add(k, name, nm, CKT_BRANCH, 0, "current")) < 0) return -1;
  }
  if ((R->gI[0] = add(k, name, "iq", CKT_BRANCH, 1, "current")) < 0 ||
      (R->gI[1] = add(k, name, "id", CKT_BRANCH, 1, "current")) < 0)
    return -1;
  for (int j = 0; j < m; j++) {
    snprintf(nm, sizeof nm, "h%d", j + 1);
    if ((R->gh[j] = add(k, name, nm, CKT_BRANCH, 1, "current")) < 0) return -1;
    /* ~0 in balance: the tolerance of the winding's current (phase 1's) */
    k->unk[R->gh[j]].tol_ref = s->br[0];
  }
  if ((R->gv[0] = add(k, name, "vqs", CKT_STATE, 0, "voltage")) < 0 ||
      (R->gv[1] = add(k, name, "vds", CKT_STATE, 0, "voltage")) < 0)
    return -1;
  /* rotor fluxes "voltage"-like, as in the stationary frame (indmachine.c) */
  if ((s->gq = add(k, name, "psiqr", CKT_STATE, 1, "voltage")) < 0 ||
      (s->gd = add(k, name, "psidr", CKT_STATE, 1, "voltage")) < 0 ||
      (R->gth = add(k, name, "theta", CKT_STATE, 1, "angle")) < 0)
    return -1;
  s->gu = s->gv = 0;
  R->sLs = s->Lls + s->Lmr;
  return 0;
}

void im_rotor_stamp(indm *s, ckt *k) {
  im_rotor *R = &s->R;
  int m = s->m, w = s->gw, th = R->gth;
  for (int q = 0; q < m; q++) {
    int a = s->node[2 * q], b = s->node[2 * q + 1], br = s->br[q], h = R->gh[q];
    ckt_entry(k, a, br, &s->s_ak[q]);
    ckt_entry(k, b, br, &s->s_bk[q]);
    ckt_entry(k, br, br, &s->s_kk[q]);
    for (int c = 0; c < 2; c++) {
      ckt_entry(k, br, R->gI[c], &R->s_kI[q][c]);
      ckt_entry(k, R->gv[c], a, &R->s_va[c][q]);
      ckt_entry(k, R->gv[c], b, &R->s_vb[c][q]);
      ckt_entry(k, h, R->gv[c], &R->s_hv[q][c]);
    }
    ckt_entry(k, br, th, &R->s_kth[q]);
    ckt_entry(k, br, h, &R->s_kh[q]);
    ckt_entry(k, h, a, &R->s_ha[q]);
    ckt_entry(k, h, b, &R->s_hb[q]);
    ckt_entry(k, h, h, &R->s_hh[q]);
  }
  const int gp[2] = {s->gq, s->gd};
  for (int c = 0; c < 2; c++) {
    ckt_entry(k, R->gv[c], R->gv[c], &R->s_vv[c]);
    ckt_entry(k, R->gI[c], th, &R->s_Ith[c]);
    for (int d = 0; d < 2; d++) {
      ckt_entry(k, R->gI[c], R->gI[d], &R->s_II[c][d]);
      ckt_entry(k, R->gI[c], R->gv[d], &R->s_Iv[c][d]);
      ckt_entry(k, R->gI[c], gp[d], &R->s_Ip[c][d]);
      ckt_entry(k, gp[c], gp[d], &R->s_pp[c][d]);
    }
    ckt_entry(k, gp[c], R->gI[c], &R->s_pI[c]);
    ckt_entry(k, gp[c], th, &R->s_pth[c]);
    ckt_entry(k, gp[c], w, &R->s_pw[c]);
    ckt_entry(k, w, R->gI[c], &R->s_wI[c]);
    ckt_entry(k, w, gp[c], &R->s_wp[c]);
  }
  ckt_entry(k, th, th, &R->s_thth);
  ckt_entry(k, th, w, &R->s_thw);
  for (int t = 0; t < 2 * m; t++) {
    int nd = s->node[t];
    if (!R->alone[t] || !nd) continue;
    ckt_entry(k, nd, R->gI[0], &R->s_tr[t][0]);
    ckt_entry(k, nd, R->gI[1], &R->s_tr[t][1]);
    ckt_entry(k, nd, th, &R->s_tr[t][2]);
    ckt_entry(k, nd, R->gh[t / 2], &R->s_tr[t][3]);
  }
}

/* cos, sin(theta - alpha_k) */
static void angles(const indm *s, double th, double *ck, double *sk) {
  double c = cos(th), sn = sin(th);
  for (int q = 0; q < s->m; q++) {
    ck[q] = c * s->c1[q] + sn * s->s1[q];
    sk[q] = sn * s->c1[q] - c * s->s1[q];
  }
}

void im_rotor_residual(indm *s, const ckt_eval *ev) {
  const im_rotor *R = &s->R;
  const double *y = ev->y, *yp = ev->yp;
  double *F = ev->F;
  int m = s->m;
  double ck[IM_MMAX], sk[IM_MMAX];
  double th = y[R->gth], c = cos(th), sn = sin(th);
  angles(s, th, ck, sk);
  double Iq = y[R->gI[0]], Id = y[R->gI[1]], pq = y[s->gq], pd = y[s->gd];
  double vqs = y[R->gv[0]], vds = y[R->gv[1]], pvq = 0, pvd = 0;
  double rs = s->p.rs, Lls = s->Lls;
  for (int q = 0; q < m; q++) {
    int a = s->node[2 * q], b = s->node[2 * q + 1], br = s->br[q], h = R->gh[q];
    double v = y[a] - y[b];
    pvq += s->ca[q] * v;
    pvd -= s->sa[q] * v;
    /* A terminal on no other card (a floating Y neutral) closes a cut-set
     * of phase currents: its KCL gets the inductors' tau_reg term
     * (inductor.c), with d i_k/dt = d/dt (P_k(theta) I + h_k) from the
     * states (i_k is algebraic here) */
    double it = y[br], ip = 0;
    if (R->alone[2 * q] || R->alone[2 * q + 1])
      ip = ev->tau_reg * (ck[q] * yp[R->gI[0]] + sk[q] * yp[R->gI[1]] +
                          yp[R->gth] * (Id * ck[q] - Iq * sk[q]) + yp[h]);
    F[a] += it + (R->alone[2 * q] ? ip : 0);
    F[b] -= it + (R->alone[2 * q + 1] ? ip : 0);
    F[br] += y[br] - Iq * ck[q] - Id * sk[q] - y[h];
    F[h] += v - (s->c1[q] * vqs - s->s1[q] * vds) - rs * y[h] - Lls * yp[h];
  }
  F[R->gv[0]] += vqs - pvq;
  F[R->gv[1]] += vds - pvd;
  /* the frame's qd of the winding voltages */
  double vq = c * vqs - sn * vds, vd = sn * vqs + c * vds;
  double w = yp[R->gth], wr = s->hp * y[s->gw];
  double lq = R->sLs * Iq + s->kr * pq, ld = R->sLs * Id + s->kr * pd;
  F[R->gI[0]] += vq - rs * Iq - w * ld - R->sLs * yp[R->gI[0]] - s->kr * yp[s->gq];
  F[R->gI[1]] += vd - rs * Id + w * lq - R->sLs * yp[R->gI[1]] - s->kr * yp[s->gd];
  F[s->gq] += yp[s->gq] + s->ar * (pq - s->Lm * Iq) + (w - wr) * pd;
  F[s->gd] += yp[s->gd] + s->ar * (pd - s->Lm * Id) - (w - wr) * pq;
  F[R->gth] += yp[R->gth] - wr + FRAME_EPS * y[R->gth];
  F[s->gw] -= s->K * (pd * Iq - pq * Id);
}

void im_rotor_jacobian(indm *s, const ckt_eval *ev) {
  const im_rotor *R = &s->R;
  const double *y = ev->y, *yp = ev->yp;
  double *G = ev->G, *C = ev->C;
  int m = s->m;
  double ck[IM_MMAX], sk[IM_MMAX];
  double th = y[R->gth], c = cos(th), sn = sin(th);
  angles(s, th, ck, sk);
  double Iq = y[R->gI[0]], Id = y[R->gI[1]], pq = y[s->gq], pd = y[s->gd];
  double vqs = y[R->gv[0]], vds = y[R->gv[1]], tau = ev->tau_reg, rs = s->p.rs;
  for (int q = 0; q < m; q++) {
    G[s->s_ak[q]] += 1.0;
    G[s->s_bk[q]] -= 1.0;
    for (int e = 0; e < 2; e++) {
      int t = 2 * q + e;
      if (!R->alone[t] || !s->node[t]) continue;
      double sg = e ? -tau : tau; /* the tau_reg term's C part (its G part is ~tau, dropped) */
      C[R->s_tr[t][0]] += sg * ck[q];
      C[R->s_tr[t][1]] += sg * sk[q];
      C[R->s_tr[t][2]] += sg * (Id * ck[q] - Iq * sk[q]);
      C[R->s_tr[t][3]] += sg;
    }
    /* i_k row: i_k - (Iq cos(theta - a) + Id sin(theta - a)) - h_k */
    G[s->s_kk[q]] += 1.0;
    G[R->s_kI[q][0]] -= ck[q];
    G[R->s_kI[q][1]] -= sk[q];
    G[R->s_kth[q]] += Iq * sk[q] - Id * ck[q];
    G[R->s_kh[q]] -= 1.0;
    /* h_k row: v_k - (c_k vqs - s_k vds) - rs h_k - Lls h_k' */
    G[R->s_ha[q]] += 1.0;
    G[R->s_hb[q]] -= 1.0;
    G[R->s_hv[q][0]] -= s->c1[q];
    G[R->s_hv[q][1]] += s->s1[q];
    G[R->s_hh[q]] -= rs;
    C[R->s_hh[q]] -= s->Lls;
    /* vqs row: vqs - (2/m) sum c_k v_k;  vds row: vds + (2/m) sum s_k v_k */
    G[R->s_va[0][q]] -= s->ca[q];
    G[R->s_vb[0][q]] += s->ca[q];
    G[R->s_va[1][q]] += s->sa[q];
    G[R->s_vb[1][q]] -= s->sa[q];
  }
  G[R->s_vv[0]] += 1.0;
  G[R->s_vv[1]] += 1.0;
  double vq = c * vqs - sn * vds, vd = sn * vqs + c * vds;
  double w = yp[R->gth], wr = s->hp * y[s->gw], sLs = R->sLs, kr = s->kr;
  double lq = sLs * Iq + kr * pq, ld = sLs * Id + kr * pd;
  /* Iq row: vq - rs Iq - w ld - sLs Iq' - kr psiqr',  vq = c vqs - sn vds */
  G[R->s_Iv[0][0]] += c;
  G[R->s_Iv[0][1]] -= sn;
  G[R->s_Ith[0]] -= vd; /* d vq / d theta = -vd */
  C[R->s_Ith[0]] -= ld; /* w = theta' */
  G[R->s_II[0][0]] -= rs;
  C[R->s_II[0][0]] -= sLs;
  G[R->s_II[0][1]] -= w * sLs;
  G[R->s_Ip[0][1]] -= w * kr;
  C[R->s_Ip[0][0]] -= kr;
  /* Id row: vd - rs Id + w lq - sLs Id' - kr psidr',  vd = sn vqs + c vds */
  G[R->s_Iv[1][0]] += sn;
  G[R->s_Iv[1][1]] += c;
  G[R->s_Ith[1]] += vq;
  C[R->s_Ith[1]] += lq;
  G[R->s_II[1][1]] -= rs;
  C[R->s_II[1][1]] -= sLs;
  G[R->s_II[1][0]] += w * sLs;
  G[R->s_Ip[1][0]] += w * kr;
  C[R->s_Ip[1][1]] -= kr;
  /* rotor rows */
  C[R->s_pp[0][0]] += 1.0;
  G[R->s_pp[0][0]] += s->ar;
  G[R->s_pI[0]] -= s->ar * s->Lm;
  G[R->s_pp[0][1]] += w - wr;
  C[R->s_pth[0]] += pd;
  G[R->s_pw[0]] -= s->hp * pd;
  C[R->s_pp[1][1]] += 1.0;
  G[R->s_pp[1][1]] += s->ar;
  G[R->s_pI[1]] -= s->ar * s->Lm;
  G[R->s_pp[1][0]] -= w - wr;
  C[R->s_pth[1]] -= pq;
  G[R->s_pw[1]] += s->hp * pq;
  /* theta row */
  C[R->s_thth] += 1.0;
  G[R->s_thth] += FRAME_EPS;
  G[R->s_thw] -= s->hp;
  /* shaft: -K (pd Iq - pq Id) */
  G[R->s_wI[0]] -= s->K * pd;
  G[R->s_wI[1]] += s->K * pq;
  G[R->s_wp[0]] += s->K * Id;
  G[R->s_wp[1]] -= s->K * Iq;
}

void im_rotor_stationary(const indm *s, const double *y, double *iqs, double *ids, double *psiqr,
                         double *psidr) {
  const im_rotor *R = &s->R;
  double th = y[R->gth], c = cos(th), sn = sin(th);
  /* f_q = cos th fq^s - sin th fd^s, f_d = sin th fq^s + cos th fd^s, inverted */
  double Iq = y[R->gI[0]], Id = y[R->gI[1]], pq = y[s->gq], pd = y[s->gd];
  *iqs = c * Iq + sn * Id;
  *ids = -sn * Iq + c * Id;
  *psiqr = c * pq + sn * pd;
  *psidr = -sn * pq + c * pd;
}

int im_rotor_ic(const indm *s, const double *iph, double iqs, double ids, double psiqr,
                double psidr, int *unknown, double *value) {
  const im_rotor *R = &s->R;
  int m = s->m, n = m;
  for (int q = 0; q < m; q++) {
    unknown[q] = s->br[q];
    value[q] = iph[q];
  }
  /* theta = 0 at the start: the frame quantities are the stationary ones;
   * the balanced state has h = 0 (every unknown's default) */
  const int u[4] = {R->gI[0], R->gI[1], s->gq, s->gd};
  const double v[4] = {iqs, ids, psiqr, psidr};
  for (int j = 0; j < 4; j++) {
    unknown[n] = u[j];
    value[n++] = v[j];
  }
  return n;
}

/* The phase currents from the states (they are algebraic here; the
 * predictor's extrapolation of them is off by ~100 A over a 12 ms step). */
void im_rotor_predict(const indm *s, double *y) {
  const im_rotor *R = &s->R;
  double ck[IM_MMAX], sk[IM_MMAX];
  angles(s, y[R->gth], ck, sk);
  double Iq = y[R->gI[0]], Id = y[R->gI[1]];
  for (int q = 0; q < s->m; q++) y[s->br[q]] = Iq * ck[q] + Id * sk[q] + y[R->gh[q]];
}
