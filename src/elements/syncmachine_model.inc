/* syncmachine_model.inc -- the synchronous machine's equations, included
 * twice by syncmachine.c (see there): with AD_DERIV 1 every quantity
 * carries its derivatives (the Jacobian), with AD_DERIV 0 only its value
 * (the residual, the signals).  The names ad, A_*, sm_state and sm_eval are
 * macros there (suffix _d or _v). */

/* Forward-mode derivatives: value, d/dy and d/dy' of the NL local unknowns
 * (AD_DERIV 1), or the value alone (AD_DERIV 0). */
#if AD_DERIV
typedef struct ad {
  double v, d[NL], p[NL];
} ad;
#define AD_LOOP(body) for (int i = 0; i < NL; i++) body
#else
typedef struct ad {
  double v;
} ad;
#define AD_LOOP(body)
#endif

static ad A_c(double v) {
  ad r;
  r.v = v;
  AD_LOOP({ r.d[i] = r.p[i] = 0; });
  return r;
}
static ad A_lin(double ca, ad a, double cb, ad b) {
  ad r;
  r.v = ca * a.v + cb * b.v;
  AD_LOOP({
    r.d[i] = ca * a.d[i] + cb * b.d[i];
    r.p[i] = ca * a.p[i] + cb * b.p[i];
  });
  return r;
}
static ad A_add(ad a, ad b) { return A_lin(1, a, 1, b); }
static ad A_sub(ad a, ad b) { return A_lin(1, a, -1, b); }
static ad A_scale(double c, ad a) { return A_lin(c, a, 0, a); }
static ad A_mul(ad a, ad b) {
  ad r;
  r.v = a.v * b.v;
  AD_LOOP({
    r.d[i] = a.d[i] * b.v + a.v * b.d[i];
    r.p[i] = a.p[i] * b.v + a.v * b.p[i];
  });
  return r;
}
/* c1 a1 + c2 a2 + c3 a3 */
static ad A_lin3(double c1, ad a1, double c2, ad a2, double c3, ad a3) {
  return A_lin(1, A_lin(c1, a1, c2, a2), c3, a3);
}

/* Everything the rows and the signals need, at (t, y, y'). */
typedef struct sm_state {
  ad R[NR];
  ad csk[3], snk[3]; /* abc: cos, sin of each phase's rotor angle */
  double ia[3];      /* instantaneous phase currents (out of the machine) */
  double iq, id, i0, vq, vd, v0, psiq, psid, psi0, psikq1, psikq2, psikd, psifd, te, wr,
      ikq1, ikq2, ikd, ifd,
      theta, delta, vfd, x[NL];
} sm_state;

static void sm_eval(syncm *s, const ckt_eval *ev, sm_state *o) {
  const smp *p = &s->p;
  ad X[NL], XP[NL];
  for (int j = 0; j < NL; j++) {
    X[j] = A_c(ev->y[s->g[j]] + s->off[j]);
    XP[j] = A_c(ev->yp[s->g[j]]);
#if AD_DERIV
    X[j].d[j] = 1;
    XP[j].p[j] = 1;
#endif
    o->x[j] = X[j].v;
  }
  const double a3 = 2 * M_PI / 3, ws = s->ws;
  /* rotor angle theta = ws t + delta0 + phi, phi from the normalized pair */
  ad pc = A_scale(1.0 / s->S, X[DC]), ps = A_scale(1.0 / s->S, X[DS]);
  pc.v += 1;
  double c = pc.v, sv = ps.v, m = sqrt(c * c + sv * sv), m3 = m * m * m;
  ad cn = A_lin(sv * sv / m3, pc, -c * sv / m3, ps), snn = A_lin(c * c / m3, ps, -c * sv / m3, pc);
  cn.v = c / m;
  snn.v = sv / m;
  const double alpha = ws * ev->t + s->delta0;
  o->delta = s->delta0 + atan2(sv, c);
  o->theta = alpha + atan2(sv, c);
  ad iq, id, i0, vq, vd, v0, diq, did;
  ad wr = A_scale(p->poles / 2, X[WM]);
  ad cdl = A_c(0), sdl = A_c(0), v0i = A_c(0);
  if (s->phasor) {
    /* Phasor network: delta' = theta - w0 t, the rotor's angle ahead of the
     * envelopes' frame; the machine sees the positive-sequence envelope
     * V1 = (Va + a Vb + a^2 Vc)/3 of its terminals, vq - j vd = V1 e^{-j delta'}
     * (exact for a balanced network, which has no negative sequence), and
     * draws Ix = (iq - j id) e^{j delta'} a^-k + I0 (exact: Re{Ix e^{j w0 t}}
     * is the inverse Park transform).  Its iq, id are unknowns, so their
     * rotor-frame derivatives are plain y'. */
    double be = (ws - s->w0) * ev->t + s->delta0, cb = cos(be), sb = sin(be);
    cdl = A_lin(cb, cn, -sb, snn);
    sdl = A_lin(sb, cn, cb, snn);
    const double h = 0.5, r3 = 0.5 * sqrt(3.0), t1 = 1.0 / 3.0;
    ad v1r = A_scale(t1, A_add(A_lin3(1, X[VA], -h, X[VB], -r3, X[VBI]), A_lin(-h, X[VC], r3, X[VCI])));
    ad v1i = A_scale(t1, A_add(A_lin3(1, X[VAI], -h, X[VBI], r3, X[VB]), A_lin(-h, X[VCI], -r3, X[VC])));
    vq = A_add(A_mul(v1r, cdl), A_mul(v1i, sdl));
    vd = A_sub(A_mul(v1r, sdl), A_mul(v1i, cdl));
    v0 = A_sub(A_lin3(t1, X[VA], t1, X[VB], t1, X[VC]), X[VN]);
    v0i = A_sub(A_lin3(t1, X[VAI], t1, X[VBI], t1, X[VCI]), X[VNI]);
    iq = X[XA];
    id = X[XB];
    i0 = X[XC];
    diq = XP[XA];
    did = XP[XB];
  } else {
    ad cs[3], sn[3];
    for (int k = 0; k < 3; k++) {
      double a = alpha - a3 * (k == 1) + a3 * (k == 2);
      cs[k] = A_lin(cos(a), cn, -sin(a), snn);
      sn[k] = A_lin(sin(a), cn, cos(a), snn);
    }
    ad vx[3];
    for (int k = 0; k < 3; k++) vx[k] = A_sub(X[VA + k], X[VN]);
    const double t3 = 2.0 / 3.0;
    iq = A_scale(t3, A_add(A_add(A_mul(cs[0], X[XA]), A_mul(cs[1], X[XB])), A_mul(cs[2], X[XC])));
    id = A_scale(t3, A_add(A_add(A_mul(sn[0], X[XA]), A_mul(sn[1], X[XB])), A_mul(sn[2], X[XC])));
    i0 = A_lin3(1.0 / 3, X[XA], 1.0 / 3, X[XB], 1.0 / 3, X[XC]);
    ad ipq = A_scale(t3, A_add(A_add(A_mul(cs[0], XP[XA]), A_mul(cs[1], XP[XB])), A_mul(cs[2], XP[XC])));
    ad ipd = A_scale(t3, A_add(A_add(A_mul(sn[0], XP[XA]), A_mul(sn[1], XP[XB])), A_mul(sn[2], XP[XC])));
    vq = A_scale(t3, A_add(A_add(A_mul(cs[0], vx[0]), A_mul(cs[1], vx[1])), A_mul(cs[2], vx[2])));
    vd = A_scale(t3, A_add(A_add(A_mul(sn[0], vx[0]), A_mul(sn[1], vx[1])), A_mul(sn[2], vx[2])));
    v0 = A_lin3(1.0 / 3, vx[0], 1.0 / 3, vx[1], 1.0 / 3, vx[2]);
    /* rotor-frame time derivatives of iqs, ids (theta' = wr) */
    diq = A_sub(ipq, A_mul(wr, id));
    did = A_add(ipd, A_mul(wr, iq));
    for (int k = 0; k < 3; k++) {
      o->csk[k] = cs[k];
      o->snk[k] = sn[k];
    }
  }
  /* The rotor unknowns are its flux linkages (the voltage-behind-reactance
   * arrangement of Pekarek, Wasynczuk et al.), not its currents: with
   * currents, every rotor equation carries Lm * d(iqs, ids)/dt, whose BDF
   * error on the stator's 60 Hz carrier (the error test accepts about
   * rtol/(ws h) of it on every step, coherently from step to step) the
   * field then integrates over its seconds-long time constant: the field of
   * Krause's short circuit decayed 15% too slowly at reltol=1e-3, worse with
   * smaller steps.  With fluxes the rotor equations need no stator
   * derivative at all, and the stator's own carrier error multiplies only
   * the subtransient inductances L''q, L''d.
   *   psimq = L''mq (-iqs + psikq1/Llkq1 + psikq2/Llkq2),
   *   psimd = L''md (-ids + psikd/Llkd + psifd/Llfd),
   *   ikq = (psikq - psimq)/Llkq, ...;  psiqs = -Lls iqs + psimq, ... */
  double Lmq = s->Lmq, Lmd = s->Lmd, Ls = s->Lls;
  double Lmq2 = 1 / (1 / Lmq + 1 / s->Llkq1 + (s->nkq == 2 ? 1 / s->Llkq2 : 0));
  double Lmd2 = 1 / (1 / Lmd + 1 / s->Llkd + 1 / s->Llfd);
  ad kqs = A_lin(1 / s->Llkq1, X[KQ1], s->nkq == 2 ? 1 / s->Llkq2 : 0, X[KQ2]);
  ad kqsp = A_lin(1 / s->Llkq1, XP[KQ1], s->nkq == 2 ? 1 / s->Llkq2 : 0, XP[KQ2]);
  ad kds = A_lin(1 / s->Llkd, X[KD], 1 / s->Llfd, X[FD]);
  ad kdsp = A_lin(1 / s->Llkd, XP[KD], 1 / s->Llfd, XP[FD]);
  ad psimq = A_lin(-Lmq2, iq, Lmq2, kqs), psimd = A_lin(-Lmd2, id, Lmd2, kds);
  ad psiq = A_lin(-Ls, iq, 1, psimq);
  ad psid = A_lin(-Ls, id, 1, psimd);
  ad ppsiq = A_lin(-(Ls + Lmq2), diq, Lmq2, kqsp);
  ad ppsid = A_lin(-(Ls + Lmd2), did, Lmd2, kdsp);
  ad ikq1 = A_scale(1 / s->Llkq1, A_sub(X[KQ1], psimq));
  ad ikq2 = s->nkq == 2 ? A_scale(1 / s->Llkq2, A_sub(X[KQ2], psimq)) : A_c(0);
  ad ikd = A_scale(1 / s->Llkd, A_sub(X[KD], psimd));
  ad ifd = A_scale(1 / s->Llfd, A_sub(X[FD], psimd));
  ad *R = o->R;
  R[RQ] = A_sub(A_lin(1, vq, p->rs, iq), A_add(A_mul(wr, psid), ppsiq));
  R[RD] = A_sub(A_add(A_lin(1, vd, p->rs, id), A_mul(wr, psiq)), ppsid);
  if (s->phasor) {
    /* zero sequence as an envelope: V0 + rs I0 + Lls (I0' + j w0 I0) = 0 */
    double wl = s->w0 * s->Lls;
    R[R0] = A_add(A_lin3(1, v0, p->rs, X[XC], s->Lls, XP[XC]), A_scale(-wl, X[XZ]));
    R[R0I] = A_add(A_lin3(1, v0i, p->rs, X[XZ], s->Lls, XP[XZ]), A_scale(wl, X[XC]));
  } else {
    ad i0p = A_lin3(1.0 / 3, XP[XA], 1.0 / 3, XP[XB], 1.0 / 3, XP[XC]);
    R[R0] = A_lin3(1, v0, p->rs, i0, s->Lls, i0p);
    R[R0I] = A_c(0);
    /* The branch rows are the PHASE voltage equations, K(theta)^-1 applied
     * to the q, d, 0 ones: their node-voltage columns are then the constant
     * v_x - v_n (as an inductor's), and only the current columns turn with
     * the rotor. */
    ad q = R[RQ], d = R[RD], z = R[R0];
    for (int k = 0; k < 3; k++)
      R[RQ + k] = A_add(A_add(A_mul(o->csk[k], q), A_mul(o->snk[k], d)), z);
  }
  R[RKQ1] = A_lin(1, XP[KQ1], p->rkq1, ikq1);
  R[RKQ2] = s->nkq == 2 ? A_lin(1, XP[KQ2], p->rkq2, ikq2) : A_c(0);
  R[RKD] = A_lin(1, XP[KD], p->rkd, ikd);
  ad vfd;
  if (p->exc != 0) {
    /* IEEE Std 421.5 type ST4B (static, potential source), simplified: no
     * limits, inner loop proportional (KPM, KIM = 0, KG = 0), power stage
     * VB = KP VT (KI = XL = KC = 0: no compounding, no commutation drop).
     *   VC = VT/(1 + s TR),  VR = (KPR + KIR/s)(VREF - VC),
     *   VA = VR/(1 + s TA),  EFD = KPM VA VB,  VB = KP VT,
     * per unit: VT on the rated peak phase voltage, EFD on the field voltage
     * of rated open-circuit voltage on the air-gap line (vfdb). */
    double m2 = vq.v * vq.v + vd.v * vd.v + 1e-30, mag = sqrt(m2);
    ad vmag = A_lin(vq.v / mag, vq, vd.v / mag, vd);
    vmag.v = mag;
    double vref = !isnan(p->tvref) && ev->t >= p->tvref ? s->vref1_pk : s->vref_pk;
    ad e = A_scale(-1.0 / s->S, X[VM]);
    e.v += vref / s->S;
    ad vr = A_lin(p->kpr, e, 1, X[XI]);
    vfd = A_scale(s->vfdb * p->kpm * p->kpot / s->S, A_mul(X[XR], vmag));
    R[RVM] = A_lin3(p->tr, XP[VM], -1, vmag, 1, X[VM]);
    R[RXI] = A_lin(1, XP[XI], -p->kir, e);
    R[RXR] = A_lin3(p->ta, XP[XR], 1, X[XR], -1, vr);
  } else {
    vfd = s->has_fld ? X[VF] : A_c(s->vfd_c);
    R[RVM] = A_c(0);
    R[RXI] = A_c(0);
    R[RXR] = A_c(0);
  }
  R[RFD] = A_sub(A_lin(1, XP[FD], p->rfd, ifd), vfd);
  {
    ad dw = wr; /* wr - ws */
    dw.v -= ws;
    ad pull = A_add(A_mul(pc, pc), A_mul(ps, ps)); /* 1 - |pair|^2, rate 1/s */
    pull = A_scale(-s->S, pull);
    pull.v += s->S;
    R[RDC] = A_sub(A_add(XP[DC], A_mul(dw, X[DS])), A_mul(pull, pc));
    ad Sc = X[DC];
    Sc.v += s->S;
    R[RDS] = A_sub(A_sub(XP[DS], A_mul(dw, Sc)), A_mul(pull, ps));
  }
  if (s->phasor) {
    /* currents out of the machine, Ix = P a^-k + I0, P = (iq - j id) e^{j delta'} */
    ad pr = A_add(A_mul(iq, cdl), A_mul(id, sdl)), pi = A_sub(A_mul(iq, sdl), A_mul(id, cdl));
    const double h = 0.5, r3 = 0.5 * sqrt(3.0);
    ad ire[3] = {pr, A_lin(-h, pr, r3, pi), A_lin(-h, pr, -r3, pi)};
    ad iim[3] = {pi, A_lin(-h, pi, -r3, pr), A_lin(-h, pi, r3, pr)};
    double c0 = cos(s->w0 * ev->t), s0 = sin(s->w0 * ev->t);
    for (int k = 0; k < 3; k++) {
      R[NA + k] = A_scale(-1, A_add(ire[k], X[XC]));
      R[NAI + k] = A_scale(-1, A_add(iim[k], X[XZ]));
      o->ia[k] = (ire[k].v + X[XC].v) * c0 - (iim[k].v + X[XZ].v) * s0;
    }
    R[NN] = A_scale(3, X[XC]);
    R[NNI] = A_scale(3, X[XZ]);
  } else {
    for (int k = 0; k < 3; k++) {
      R[NA + k] = A_lin(-1, X[XA + k], -p->tau, XP[XA + k]);
      R[NAI + k] = A_c(0);
      o->ia[k] = X[XA + k].v;
    }
    R[NN] = A_scale(-1, A_lin3(1, R[NA], 1, R[NB], 1, R[NC]));
    R[NNI] = A_c(0);
  }
  ad te = A_scale(1.5 * p->poles / 2, A_sub(A_mul(psid, iq), A_mul(psiq, id)));
  R[NW] = te;
  o->iq = iq.v;
  o->id = id.v;
  o->i0 = i0.v;
  o->vq = vq.v;
  o->vd = vd.v;
  o->v0 = v0.v;
  o->psiq = psiq.v;
  o->psid = psid.v;
  o->psi0 = -s->Lls * i0.v;
  o->psikq1 = X[KQ1].v;
  o->psikq2 = s->nkq == 2 ? X[KQ2].v : 0;
  o->psikd = X[KD].v;
  o->psifd = X[FD].v;
  o->ikq1 = ikq1.v;
  o->ikq2 = ikq2.v;
  o->ikd = ikd.v;
  o->ifd = ifd.v;
  o->te = te.v;
  o->wr = wr.v;
  o->vfd = vfd.v;
}

#undef AD_LOOP
