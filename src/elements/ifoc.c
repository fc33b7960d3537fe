/* ifoc.c — N device, .model TYPE ifoc: the indirect rotor-field-oriented,
 * dc-link-stabilized controller of the paper's 15-phase drive (Fig. 2 and
 * Fig. 3, Table III).  The control law is in ifoc_law.c; this file is the
 * element around it.
 *
 *   Nname tcmd wrm vdc1p vdc1n vdc2p vdc2n vdc3p vdc3n d1 ... d15 model
 *         im=<machine> | isense=<prefix>  [key=value ...]
 *
 * tcmd      v(tcmd) = total torque command Te* (N m), sensed;
 * wrm       v(wrm) = mechanical shaft speed (rad/s), sensed;
 * vdcjp/n   the three dc links (rail j = 1..3), sensed;
 * d1..d15   outputs: the duty command of the bridge feeding machine phase
 *           k, driven like ideal voltage sources to ground (one branch
 *           unknown each);
 * im=       the machine whose 15 phase currents (branch_n(k-1), positive
 *           into a_k) are sensed;
 * isense=   alternatively, phase k's current is the branch current of
 *           element <prefix>k (a V source or inductor), for tests and for
 *           a load built from discrete parts;
 * en1..en3  instance (or model) flags: which rails are enabled;
 * tinit     the limiter outputs' start (total N m), for a start at a torque.
 * The controller keeps its own estimates of the machine (rs, rr, lls, llr,
 * lm, poles: an indirect FOC's model, which a parameter study may detune
 * from the machine's), default Table II.
 *
 * Unknowns: 28 differential states (see ifoc.h) and the 15 output branches.
 * The state rows are  tau_i x_i' - f_i(x) = 0, the output rows v(d_k) -
 * duty_k(x) = 0.  f and duty are piecewise smooth (limiters, clamps); their
 * Jacobian is taken by forward differences of the law (52 evaluations of
 * ifoc_law.c per Jacobian) on the pattern found at stamp, tau_i exactly.
 * Writing it by hand (or with the ad type of syncmachine.c over 51 local
 * unknowns) would be faster; the differences were the safe first choice.
 *
 * Start: the states are deviations that are zero at the natural start: the
 * limiter outputs at tinit split over the rails (default 0), the dc filters
 * at vdcb, errors and integrators at 0, theta_e at 0.  Use
 * either a DC operating point with the shaft at rest and no torque command
 * (a pre-magnetized start: ids* flows, the rotor flux is lambda_dr*), or
 * `.tran ... uic` with the machine started at the matching steady state
 * (indmachine init=1, see netlists/drive15.cir).  A DC operating point
 * with the shaft turning has no steady state for theta_e. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "el.h"
#include "ifoc.h"

#define NNODE (8 + IFOC_PHASES)

typedef struct ifoc {
  el_inst h;
  ifoc_law L;
  int node[NNODE];
  char *im;      /* machine name, or NULL */
  char *prefix;  /* isense= prefix, or NULL */
  int on;        /* 0 while t < ton: states held, duties 0 (the drive is down) */
  int g[IF_NX];  /* global unknown of each local input/state (0 = ground) */
  int br[IFOC_PHASES];
  int row[IF_NS + IFOC_PHASES]; /* state rows, then output branch rows */
  int slot[IF_NS + IFOC_PHASES][IF_NX];
  int sl_cs[IF_NS];             /* dF/dx' of each state row (its diagonal) */
  int sl_dn[IFOC_PHASES], sl_nd[IFOC_PHASES]; /* branch row / node col, node row / branch col */
  /* the pattern by column: rows cr[j][0 .. ncr[j]-1] */
  unsigned char ncr[IF_NX], cr[IF_NX][IF_NS + IFOC_PHASES];
} ifoc;

#define P_(f, u, d, h) {#f, offsetof(ifoc_par, f), u, d, h}
static const el_param if_params[] = {
    P_(tlim, "N m", 403e3, "Te,lim: torque limit per rail (Table III)"),
    P_(tslew, "N m/s", 4.03e6, "Te,slew: torque slew-rate limit per rail (Table III)"),
    P_(k, "1/s", 100, "K: gain on the limiter output's rate, T^' = K (Te* - T^) (Table III)"),
    P_(tau, "s", 0.02, "link-stabilizer dc-voltage filter time constant (Table III)"),
    P_(vdcb, "V", 5618, "base dc-link voltage: stabilizer filter start and division floor (Table III)"),
    P_(islim, "A", 1000, "Is,lim: stator current amplitude limit per rail, ids* kept (Table III)"),
    P_(kpx, "V/A", 17.07, "X-axis current PI proportional gain (Table III)"),
    P_(kix, "V/(A s)", 306.6, "X-axis integral gain (Table III)"),
    P_(taux, "s", 0.2e-3, "X-axis error low-pass time constant (Table III)"),
    P_(kpy, "V/A", 17.07, "Y-axis proportional gain (Table III)"),
    P_(kiy, "V/(A s)", 306.6, "Y-axis integral gain (Table III)"),
    P_(tauy, "s", 0.2e-3, "Y-axis error low-pass time constant (Table III)"),
    P_(kpz, "V/A", 61.65, "Z-axis proportional gain (Table III)"),
    P_(kiz, "V/(A s)", 504.9, "Z-axis integral gain (Table III)"),
    P_(tauz, "s", 0.2e-3, "Z-axis error low-pass time constant (Table III)"),
    P_(k0, "V/A", 4.175, "K0: zero-sequence / second-plane proportional gain (eq. 7)"),
    P_(tau0, "s", 4e-3, "tau0: zero-sequence filter time constant (eq. 7)"),
    P_(lambda, "V s", 44, "lambda_dr*: rotor flux command (Table III)"),
    P_(rs, "ohm", 0.122, "controller's stator resistance estimate (Table II)"),
    P_(rr, "ohm", 0.0357, "controller's rotor resistance estimate (Table II)"),
    P_(lls, "H", 6.79e-3, "controller's stator leakage estimate (Table II)"),
    P_(llr, "H", 7.62e-3, "controller's rotor leakage estimate (Table II)"),
    P_(lm, "H", 0.145, "controller's magnetizing inductance estimate, 15-phase qd (Table II)"),
    P_(poles, "", 12, "machine poles (Table II)"),
    P_(ks, "", 2, "stabilizer exponent: Te = T^ (vdc/vdcf)^ks (reconstruction, see ifoc_law.c)"),
    P_(vdcmin, "", 0.1, "floor of vdc in the duty division and stabilizer ratio, per unit of vdcb"),
    P_(tinit, "N m", 0, "start of the torque limiter's output (total; with uic, a start at a torque)"),
    P_(ton, "s", 0, "off (states held, duties 0) until t = ton: a drive that is down, then turned on"),
    P_(en1, "", 1, "rail 1 enabled (1) or out (0)"),
    P_(en2, "", 1, "rail 2 enabled (1) or out (0)"),
    P_(en3, "", 1, "rail 3 enabled (1) or out (0)"),
    {NULL, 0, NULL, 0, NULL}};

static const char NODE_NAMES[] =
    "tcmd wrm vdc1p vdc1n vdc2p vdc2n vdc3p vdc3n d1 ... d15";

static int if_parse(el_inst *e, el_build *b) {
  ifoc *s = (ifoc *)e;
  const nl_model *m;
  if (el_read_device_head(b, s->node, NNODE, NODE_NAMES, &m)) return -1;
  ifoc_par *p = &s->L.p;
  el_param_defaults(p, if_params);
  if (el_model_params(b, m, p, if_params)) return -1;
  const nl_card *c = b->card;
  /* key=value pairs; im= and isense= take a name */
  while (b->pos < c->ntok) {
    int i = b->pos;
    if (c->tok[i].kind != NL_WORD || i + 2 >= c->ntok || c->tok[i + 1].kind != NL_EQUALS)
      return el_err(b, i, "unexpected token (expected key=value)");
    const char *key = c->tok[i].text;
    if (!strcmp(key, "im") || !strcmp(key, "isense")) {
      if (c->tok[i + 2].kind != NL_WORD)
        return el_err(b, i + 2, "expected an element name after '%s='", key);
      char **dst = !strcmp(key, "im") ? &s->im : &s->prefix;
      free(*dst);
      *dst = el_strdup(c->tok[i + 2].text);
      if (!*dst) return el_err(b, i, "out of memory");
      b->pos += 3;
      continue;
    }
    const char *k2;
    double v;
    if (el_read_kv(b, &k2, &v) < 0) return -1;
    const el_param *q = NULL;
    for (const el_param *t = if_params; t->name; t++)
      if (!strcmp(t->name, k2)) q = t;
    if (!q) return el_err(b, i, "unknown parameter");
    *(double *)((char *)p + q->offset) = v;
  }
  if (!s->im == !s->prefix)
    return el_err(b, -1, "%s: name the sensed machine with im=<element> (or isense=<prefix>)",
                  s->im ? "give im= or isense=, not both" : "missing im=");
  const struct {
    const char *n;
    double v;
  } pos[] = {{"tlim", p->tlim}, {"tslew", p->tslew}, {"k", p->k}, {"tau", p->tau},
             {"vdcb", p->vdcb}, {"islim", p->islim}, {"taux", p->taux}, {"tauy", p->tauy},
             {"tauz", p->tauz}, {"tau0", p->tau0}, {"lambda", p->lambda}, {"rr", p->rr},
             {"lls", p->lls}, {"llr", p->llr}, {"lm", p->lm}, {"poles", p->poles},
             {"vdcmin", p->vdcmin}};
  for (size_t i = 0; i < sizeof pos / sizeof pos[0]; i++)
    if (!(pos[i].v > 0) || !isfinite(pos[i].v))
      return el_err(b, -1, "model %s: %s must be positive (got %g)", m->name, pos[i].n, pos[i].v);
  if (p->rs < 0 || p->kpx < 0 || p->kix < 0 || p->kpy < 0 || p->kiy < 0 || p->kpz < 0 ||
      p->kiz < 0 || p->k0 < 0 || p->ks < 0)
    return el_err(b, -1, "model %s: rs, the gains and ks must be non-negative", m->name);
  if (p->ton < 0 || !isfinite(p->ton)) return el_err(b, -1, "ton must be a time >= 0");
  s->on = !(p->ton > 0);
  ifoc_prepare(&s->L);
  if (s->L.nen == 0) return el_err(b, -1, "all three rails are disabled (en1 = en2 = en3 = 0)");
  for (int k = 0; k < 8 + IFOC_PHASES; k++)
    if (k >= 8 && s->node[k] == 0)
      return el_err(b, k, "output node d%d must not be ground (it is driven)", k - 7);
  return 0;
}

static int if_setup(el_inst *e, ckt *k) {
  ifoc *s = (ifoc *)e;
  static const char *const sn[] = {"th", "vf", "ef", "xi", "z0"};
  static const int base[] = {IF_TH, IF_VF, IF_EF, IF_XI, IF_Z0, IF_TE};
  /* Every state is a control signal, and control signals are "voltages"
   * (the project's convention): their absolute-tolerance floor is then
   * vntol or 1e-10 of the circuit's largest voltage.  As "currents" the
   * error and zero-sequence filters, which sit at ~1e-12 A in balance, got
   * the SPICE abstol 1e-12 A when no event re-scaled the tolerances, and IDA
   * chased their rounding noise (138878 error-test failures in 142408 steps
   * on a 3 s run of the machine at held speed; 1900 steps with "voltage"). */
  static const char *const q[] = {"voltage", "voltage", "voltage", "voltage", "voltage"};
  /* Their magnitudes (ckt.h scale): a regulator's error sits near zero,
   * but its natural size is the current it regulates.  Without a scale the
   * tolerance floor of the filtered errors was 1e-6 of their own largest
   * ripple (microamperes) and they limited nearly every step of the
   * switching drive.  The error filters carry the PWM ripple, and their
   * floor sets the switching run's step count and accuracy: 0.1 islim
   * (1e-4 A) gives 469,659 steps for 1 s of drive15 and the torque and
   * flux of the tight-tolerance run within 0.01 %; islim 279,887 steps but
   * 0.1 % drift of both over the second. */
  const ifoc_par *pp = &s->L.p;
  const double sc[] = {pp->tlim, pp->vdcb, 0.1 * pp->islim, pp->vdcb, pp->islim};
  for (int g = 0; g < 5; g++)
    for (int i = base[g]; i < base[g + 1]; i++) {
      char buf[512];
      snprintf(buf, sizeof buf, "%s#%s%d", e->name, sn[g], i - base[g] + 1);
      if ((s->g[i] = ckt_add_unknown(k, buf, CKT_STATE, 1, q[g])) < 0) return -1;
      k->unk[s->g[i]].scale = sc[g];
    }
  char buf[512];
  /* theta_e (rad): an "angle" unknown, whose error the solver measures
   * against 1 rad instead of its value (sol_tran.c ewt_fn); no scale */
  snprintf(buf, sizeof buf, "%s#theta", e->name);
  if ((s->g[IF_TE] = ckt_add_unknown(k, buf, CKT_STATE, 1, "angle")) < 0) return -1;
  for (int i = 0; i < IFOC_PHASES; i++) {
    snprintf(buf, sizeof buf, "%s#d%d", e->name, i + 1);
    if ((s->br[i] = ckt_add_unknown(k, buf, CKT_BRANCH, 0, "current")) < 0) return -1;
  }
  s->g[IF_TC] = s->node[0];
  s->g[IF_WM] = s->node[1];
  for (int j = 0; j < IFOC_RAILS; j++) {
    s->g[IF_VP + j] = s->node[2 + 2 * j];
    s->g[IF_VN + j] = s->node[3 + 2 * j];
  }
  for (int r = 0; r < IF_NS; r++) s->row[r] = s->g[IF_NIN + r];
  for (int i = 0; i < IFOC_PHASES; i++) s->row[IF_NS + i] = s->br[i];
  return 0;
}

static int if_stamp(el_inst *e, ckt *k) {
  ifoc *s = (ifoc *)e;
  /* the sensed currents, resolved now that every element has its unknowns */
  for (int i = 0; i < IFOC_PHASES; i++) {
    int b;
    if (s->im) {
      char nm[512];
      if (el_resolve_branch_n(k, e, el_local_name(k, e, s->im, nm, sizeof nm), i, &b)) return -1;
    } else {
      char nm[512], full[512];
      snprintf(nm, sizeof nm, "%s%d", s->prefix, i + 1);
      if (el_resolve_branch(k, e, el_local_name(k, e, nm, full, sizeof full), &b)) return -1;
    }
    s->g[IF_I + i] = b;
  }
  /* Sensed currents that are algebraic (a rotor-frame machine's phase
   * currents, indmachine_rotor.c) are exact only to the Newton iteration's
   * tolerance, theirs; the 0.2 ms error filters pass that noise straight
   * through at the long steps such a machine allows, and a floor tighter
   * than their input's (0.1 islim * 1e-6 = 0.1 mA against the currents'
   * ~0.6 mA) made the averaged ship take order-1 steps led by them (84 % of
   * 33,187 steps over 110 s).  So their floor follows the sensed current's
   * own.  A differential (stationary-frame) current keeps the static scale
   * of if_setup, which the switching drive's accuracy was tuned with. */
  if (s->g[IF_I] && !k->unk[s->g[IF_I]].differential) {
    for (int i = IF_EF; i < IF_EF + 6; i++) k->unk[s->g[i]].tol_ref = s->g[IF_I];
    for (int i = IF_Z0; i < IF_Z0 + 3 * IFOC_RAILS; i++) k->unk[s->g[i]].tol_ref = s->g[IF_I];
  }
  /* The law's structural pattern, found by differencing it (limits and
   * floors off, L.pattern) at three generic deterministic pseudo-random
   * points: a dense
   * 43 x 51 block was 80 % of the drive's Jacobian entries and a quarter of
   * its run time in KLU.  An entry never seen stays at slot 0 (scratch). */
  static unsigned char nz[IF_NS + IFOC_PHASES][IF_NX];
  memset(nz, 0, sizeof nz);
  unsigned long long rs = 0x9e3779b97f4a7c15ULL;
  s->L.pattern = 1;
  for (int rep = 0; rep < 3; rep++) {
    double x[IF_NX];
    for (int j = 0; j < IF_NX; j++) {
      rs = rs * 6364136223846793005ULL + 1442695040888963407ULL;
      double u = (double)(rs >> 11) / 9007199254740992.0 - 0.5; /* [-0.5, 0.5) */
      double sc = j == IF_TC ? 1e4 : j == IF_WM ? 20 : j < IF_VN ? 0 : j < IF_I ? 100
                : j < IF_TH ? 300 : j < IF_VF ? 1e4 : j < IF_EF ? 100 : j < IF_XI ? 2
                : j < IF_Z0 ? 20 : j < IF_TE ? 2 : 3 /* theta_e, rad */;
      x[j] = sc * u + (j >= IF_VP && j < IF_VN ? s->L.p.vdcb : 0);
    }
    ifoc_out o0, o1;
    ifoc_eval(&s->L, x, &o0);
    for (int j = 0; j < IF_NX; j++) {
      double x0 = x[j], h = 1e-6 * (1 + fabs(x0));
      x[j] = x0 + h;
      ifoc_eval(&s->L, x, &o1);
      x[j] = x0;
      for (int r = 0; r < IF_NS + IFOC_PHASES; r++) {
        double a = r < IF_NS ? o0.f[r] : o0.duty[r - IF_NS];
        double b2 = r < IF_NS ? o1.f[r] : o1.duty[r - IF_NS];
        /* roundoff of a is ~eps |a|: anything 5000x above it is an entry.
         * (A threshold scaled by 1 + |x0| as well missed the dc links'
         * 5.6 kV columns of theta_e's row and of the duties -- the
         * stabilizer reaches them through the slip -- so their Jacobian
         * lacked those entries.) */
        if (fabs(b2 - a) > 1e-12 * (fabs(a) + 1)) nz[r][j] = 1;
      }
    }
  }
  s->L.pattern = 0;
  /* theta_e's own entry, d(-1e-6 sin theta_e)/d theta_e (ifoc_law.c), is
   * below the relative threshold above, and it is the row's only pivot at
   * a DC operating point (we = 0) */
  nz[IF_TE - IF_NIN][IF_TE] = 1;
  memset(s->ncr, 0, sizeof s->ncr);
  for (int r = 0; r < IF_NS + IFOC_PHASES; r++)
    for (int j = 0; j < IF_NX; j++) {
      s->slot[r][j] = 0;
      if (nz[r][j] && s->g[j]) {
        ckt_entry(k, s->row[r], s->g[j], &s->slot[r][j]);
        s->cr[j][s->ncr[j]++] = (unsigned char)r;
      }
    }
  for (int r = 0; r < IF_NS; r++) ckt_entry(k, s->row[r], s->row[r], &s->sl_cs[r]);
  for (int i = 0; i < IFOC_PHASES; i++) {
    ckt_entry(k, s->br[i], s->node[8 + i], &s->sl_dn[i]);
    ckt_entry(k, s->node[8 + i], s->br[i], &s->sl_nd[i]);
  }
  return 0;
}

static void gather(const ifoc *s, const ckt_eval *ev, double *x) {
  for (int j = 0; j < IF_NX; j++) x[j] = ev->y[s->g[j]];
}

static void if_residual(el_inst *e, const ckt_eval *ev) {
  ifoc *s = (ifoc *)e;
  double x[IF_NX];
  gather(s, ev, x);
  ifoc_out o;
  if (s->on) ifoc_eval(&s->L, x, &o);
  else memset(&o, 0, sizeof o); /* down: every state held, duties 0 */
  for (int r = 0; r < IF_NS; r++)
    ev->F[s->row[r]] += s->L.tauv[r] * ev->yp[s->row[r]] - o.f[r];
  for (int i = 0; i < IFOC_PHASES; i++) {
    ev->F[s->br[i]] += ev->y[s->node[8 + i]] - o.duty[i];
    ev->F[s->node[8 + i]] += ev->y[s->br[i]];
  }
}

/* The 15 sensed-current columns, exactly: the law is linear in the phase
 * currents (ifoc_law.c: rail r's iq, id = 2/5 sum i_k cos, sin(theta_e -
 * phi_k) enter the error rows through T, its 0, alpha, beta the filters),
 * so differencing them (15 of the 52 evaluations) is wasted. */
static void sensed_columns(ifoc *s, const ckt_eval *ev, double ch, double sh) {
  const ifoc_law *L = &s->L;
  const double r3 = 1 / sqrt(3.0);
  const double T[3][3] = {{2.0 / 3, -1.0 / 3, -1.0 / 3}, {0, r3, -r3}, {1.0 / 3, 1.0 / 3, 1.0 / 3}};
  for (int k = 0; k < IFOC_PHASES; k++) {
    int j = IF_I + k, r = k % IFOC_RAILS, i = k / IFOC_RAILS;
    if (!s->g[j]) continue;
    double cq = ch * L->cphi[k] + sh * L->sphi[k], sd = sh * L->cphi[k] - ch * L->sphi[k];
    if (L->en[r])
      for (int a = 0; a < 3; a++) {
        /* rows tau ef' - (T e - ef), e = i* - i: dF/di = +T[a][r] d(iq)/di */
        ev->G[s->slot[IF_EF - IF_NIN + a][j]] += T[a][r] * 0.4 * cq;
        ev->G[s->slot[IF_EF - IF_NIN + 3 + a][j]] += T[a][r] * 0.4 * sd;
      }
    int z = IF_Z0 - IF_NIN + 3 * r;
    ev->G[s->slot[z][j]] -= 1.0 / IFOC_PPR;
    ev->G[s->slot[z + 1][j]] -= 0.4 * L->c3[i];
    ev->G[s->slot[z + 2][j]] -= 0.4 * L->s3[i];
  }
}

static void if_jacobian(el_inst *e, const ckt_eval *ev) {
  ifoc *s = (ifoc *)e;
  double x[IF_NX];
  gather(s, ev, x);
  /* forward differences (half the cost of central ones, the law's
   * evaluations are a third of a switching run): error ~ h f'' with h =
   * 1e-7 (1 + |x|), the law being at most bilinear between kinks */
  ifoc_out om;
  ifoc_eval(&s->L, x, &om);
  if (s->on) sensed_columns(s, ev, om.c, om.s); /* cos, sin theta_e */
  for (int j = 0; j < IF_NX && s->on; j++) {
    if (!s->ncr[j] || (j >= IF_I && j < IF_I + IFOC_PHASES)) continue;
    /* theta_e grows without bound (1e4 rad in a long run); its natural
     * scale is 1 rad, so its step is 1e-7 rad, not 1e-7 |theta_e| */
    double x0 = x[j], h = 1e-7 * (j == IF_TE ? 1.0 : 1.0 + fabs(x0));
    ifoc_out op;
    x[j] = x0 + h;
    h = x[j] - x0; /* the step as represented */
    ifoc_eval(&s->L, x, &op);
    x[j] = x0;
    double inv = 1.0 / h;
    for (int m = 0; m < s->ncr[j]; m++) {
      int r = s->cr[j][m];
      double d = r < IF_NS ? op.f[r] - om.f[r] : op.duty[r - IF_NS] - om.duty[r - IF_NS];
      ev->G[s->slot[r][j]] -= d * inv;
    }
  }
  for (int r = 0; r < IF_NS; r++) ev->C[s->sl_cs[r]] += s->L.tauv[r];
  for (int i = 0; i < IFOC_PHASES; i++) {
    ev->G[s->sl_dn[i]] += 1;
    ev->G[s->sl_nd[i]] += 1;
  }
}

/* .save @name[signal]: per rail j (1..3) tstar j (Te* share), that j
 * (limiter output), tei j (stabilized), iqsref j / idsref j (limited
 * commands), iqs j / ids j (measured, synchronous frame), vdcf j; the
 * filtered errors exq eyq ezq exd eyd ezd, the regulator outputs vxq ...
 * vzd, ws, we (rad/s, electrical), te_est (N m: the rails' measured iqs
 * with the commanded flux), cos / sin of theta_e. */
static const char *const if_signals[] = {
    "tstar1", "tstar2", "tstar3", "that1", "that2", "that3", "tei1", "tei2", "tei3",
    "iqsref1", "iqsref2", "iqsref3", "idsref1", "idsref2", "idsref3", "iqs1", "iqs2", "iqs3",
    "ids1", "ids2", "ids3", "vdcf1", "vdcf2", "vdcf3", "exq", "eyq", "ezq", "exd", "eyd", "ezd",
    "vxq", "vyq", "vzq", "vxd", "vyd", "vzd", "ws", "we", "te_est", "cos", "sin",
    "i01", "ia1", "ib1", "i02", "ia2", "ib2", "i03", "ia3", "ib3", NULL};
static const el_signal_unit if_signal_units[] = {
    {"torque command", "N·m"}, /* tstar1 */
    {"torque command", "N·m"}, /* tstar2 */
    {"torque command", "N·m"}, /* tstar3 */
    {"limited torque", "N·m"}, /* that1 */
    {"limited torque", "N·m"}, /* that2 */
    {"limited torque", "N·m"}, /* that3 */
    {"stabilized torque", "N·m"}, /* tei1 */
    {"stabilized torque", "N·m"}, /* tei2 */
    {"stabilized torque", "N·m"}, /* tei3 */
    {"q-axis current command", "A"}, /* iqsref1 */
    {"q-axis current command", "A"}, /* iqsref2 */
    {"q-axis current command", "A"}, /* iqsref3 */
    {"d-axis current command", "A"}, /* idsref1 */
    {"d-axis current command", "A"}, /* idsref2 */
    {"d-axis current command", "A"}, /* idsref3 */
    {"q-axis current", "A"}, /* iqs1 */
    {"q-axis current", "A"}, /* iqs2 */
    {"q-axis current", "A"}, /* iqs3 */
    {"d-axis current", "A"}, /* ids1 */
    {"d-axis current", "A"}, /* ids2 */
    {"d-axis current", "A"}, /* ids3 */
    {"filtered dc-link voltage", "V"}, /* vdcf1 */
    {"filtered dc-link voltage", "V"}, /* vdcf2 */
    {"filtered dc-link voltage", "V"}, /* vdcf3 */
    {"current error (filtered)", "A"}, /* exq */
    {"current error (filtered)", "A"}, /* eyq */
    {"current error (filtered)", "A"}, /* ezq */
    {"current error (filtered)", "A"}, /* exd */
    {"current error (filtered)", "A"}, /* eyd */
    {"current error (filtered)", "A"}, /* ezd */
    {"regulator output", "V"}, /* vxq */
    {"regulator output", "V"}, /* vyq */
    {"regulator output", "V"}, /* vzq */
    {"regulator output", "V"}, /* vxd */
    {"regulator output", "V"}, /* vyd */
    {"regulator output", "V"}, /* vzd */
    {"slip frequency", "rad/s"}, /* ws */
    {"stator frequency", "rad/s"}, /* we */
    {"estimated torque", "N·m"}, /* te_est */
    {"cos θe", ""}, /* cos */
    {"sin θe", ""}, /* sin */
    {"rail current", "A"}, /* i01 */
    {"rail current", "A"}, /* ia1 */
    {"rail current", "A"}, /* ib1 */
    {"rail current", "A"}, /* i02 */
    {"rail current", "A"}, /* ia2 */
    {"rail current", "A"}, /* ib2 */
    {"rail current", "A"}, /* i03 */
    {"rail current", "A"}, /* ia3 */
    {"rail current", "A"}, /* ib3 */
};


static void if_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  ifoc *s = (ifoc *)e;
  double x[IF_NX];
  gather(s, ev, x);
  ifoc_out o;
  ifoc_eval(&s->L, x, &o);
  int n = 0;
  for (int j = 0; j < 3; j++) out[n++] = o.tstar[j];
  for (int j = 0; j < 3; j++) out[n++] = o.that[j];
  for (int j = 0; j < 3; j++) out[n++] = o.tei[j];
  for (int j = 0; j < 3; j++) out[n++] = o.iqref[j];
  for (int j = 0; j < 3; j++) out[n++] = o.idref[j];
  for (int j = 0; j < 3; j++) out[n++] = o.iq[j];
  for (int j = 0; j < 3; j++) out[n++] = o.id[j];
  for (int j = 0; j < 3; j++) out[n++] = o.vdcf[j];
  for (int j = 0; j < 6; j++) out[n++] = o.err[j];
  for (int j = 0; j < 6; j++) out[n++] = o.vxyz[j];
  out[n++] = o.ws;
  out[n++] = o.we;
  out[n++] = o.te_est;
  out[n++] = o.c;
  out[n++] = o.s;
  for (int j = 0; j < 9; j++) out[n++] = o.i0ab[j];
}

/* The duty outputs from the states (el.h predict): they turn at the stator
 * frequency, and the averaged H-bridges' dc current is duty x current. */
static int if_predict(el_inst *e, double t, double *y) {
  (void)t;
  ifoc *s = (ifoc *)e;
  double x[IF_NX];
  for (int j = 0; j < IF_NX; j++) x[j] = y[s->g[j]];
  ifoc_out o;
  if (s->on) ifoc_eval(&s->L, x, &o);
  else memset(&o, 0, sizeof o);
  for (int i = 0; i < IFOC_PHASES; i++) {
    y[s->node[8 + i]] = o.duty[i];
    y[s->br[i]] = 0; /* the output's branch current: the duty inputs draw none */
  }
  return 0; /* worth it only beside a rotor-frame machine */
}

/* ton: the drive is turned on at a scheduled instant (a breakpoint). */
static int if_settle(el_inst *e, const ckt_eval *ev) {
  ifoc *s = (ifoc *)e;
  if (s->on || ev->t < s->L.p.ton - 1e-12 * (1.0 + s->L.p.ton)) return 0;
  s->on = 1;
  return 1;
}

static double if_next_break(el_inst *e, double t) {
  ifoc *s = (ifoc *)e;
  return !s->on && s->L.p.ton > t + 1e-13 * (1.0 + t) ? s->L.p.ton : INFINITY;
}

static void if_destroy(el_inst *e) {
  ifoc *s = (ifoc *)e;
  free(s->im);
  free(s->prefix);
}

const el_ops el_ifoc = {
    .kind = "field-oriented controller",
    .letter = 'n',
    .model_type = "ifoc",
    .n_nodes = -1,
    .size = sizeof(ifoc),
    .syntax = "Nname tcmd wrm vdc1p vdc1n vdc2p vdc2n vdc3p vdc3n d1 ... d15 model im=<machine> "
              "[en1=0|1 en2= en3= key=value ...]",
    .params = if_params,
    .nonlinear = 1,
    .parse = if_parse,
    .setup = if_setup,
    .stamp = if_stamp,
    .residual = if_residual,
    .jacobian = if_jacobian,
    .settle = if_settle,
    .next_break = if_next_break,
    .signals = if_signals,
    .signal_units = if_signal_units,
    .signal_values = if_signal_values,
    .predict = if_predict,
    .destroy = if_destroy,
};
