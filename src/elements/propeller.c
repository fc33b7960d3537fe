/* propeller.c — Nname shaft hull model, .model model PROPELLER (...):
 * a fixed-pitch Wageningen B-screw between a shaft node (speed w, rad/s;
 * "current" = torque, N m) and a hull node (speed U, m/s; force, N).
 *
 *   n = w / 2pi [rev/s],  Va = (1 - w_f) U,  J = Va / (n D)
 *   Tp = KT(J) rho n^2 D^4,  Qp = KQ(J) rho n^2 D^5          (paper eq. 1-2)
 *   F[shaft] += etab*etar*Qp   (the load torque, as the paper's eq. 2 writes it)
 *   F[hull]  -= (1 - t) Tp     (thrust pushes the hull forward)
 *
 * Outside the first quadrant.  J = Va/(nD) is singular at n = 0, and the
 * polynomials are fitted only for 0 <= J <= J(KT = 0).  So the element works
 * in the four-quadrant form of MARIN (van Lammeren, van Manen & Oosterveld,
 * "The Wageningen B-screw series", SNAME 1969): with x = 0.7 pi n and
 * a = Va / D,
 *   Tp = rho D^4 (a^2 + x^2) gT(beta),  Qp = rho D^5 (a^2 + x^2) gQ(beta),
 *   beta = atan2(a, x)  (the advance angle at 0.7 R),
 * which is exactly n^2 KT(J) with gT = KT(J)/(J^2 + 0.49 pi^2), J = 0.7 pi
 * tan(beta), in the first quadrant, and is smooth (C1) through n = 0 and
 * U = 0.  For beta in [0, beta1] (beta1 where KT = 0, J <= 1.6) gT and gQ are
 * the B-series polynomials; over the rest of the circle (windmilling, locked
 * propeller, reversing, going astern) they follow a C1 cubic Hermite curve
 * through knots at beta = pi/2, pi, 3pi/2, back to the polynomial's value and
 * slope at beta = 0 (2pi).  The knots are multiples of the bollard values:
 *   beta = pi/2  (n = 0, ship ahead: locked screw, drag)   gT = -2.5 gT0, gQ = -2.0 gQ0
 *   beta = pi    (reversed screw, ship at rest)             gT = -0.75 gT0, gQ = -0.8 gQ0
 *   beta = 3pi/2 (n = 0, ship astern)                        gT = +2.0 gT0, gQ = +1.5 gQ0
 * chosen to follow the signs and rough magnitudes of the MARIN four-quadrant
 * curves of the B4-70 screw (C_T* ~ -0.6 at 90 deg, backing thrust ~ 3/4 of
 * the bollard thrust): not a fit, and documented as such in
 * validation/hydro/README.md.  The drive scenario starts with the motor off
 * (n = 0) and the ship under way: that is beta = pi/2, a locked-screw drag.
 *
 * Reynolds correction: with rn > 2e6 the O&vO dKT, dKQ at that fixed Rn are
 * added (a fixed design Rn, not one recomputed from the state). */
#include <math.h>
#include <string.h>

#include "el.h"
#include "wageningen.h"

typedef struct propeller {
  el_inst h;
  int s, u; /* shaft and hull nodes */
  double d, pd, ear, z, w, t, etab, etar, rho, rn;
  wag_poly p;
  double k;            /* 0.7 pi */
  double b1;           /* end of the polynomial range in beta */
  double kb[5], kgt[5], kdt[5], kgq[5], kdq[5]; /* Hermite knots */
  int s_ss, s_su, s_us, s_uu;
} propeller;

static const el_param prop_params[] = {
    {"d", offsetof(propeller, d), "m", 5.2, "diameter"},
    {"pd", offsetof(propeller, pd), "", 1.0, "pitch ratio P/D (0.5..1.4)"},
    {"ear", offsetof(propeller, ear), "", 0.7, "expanded area ratio AE/A0 (0.30..1.05)"},
    {"z", offsetof(propeller, z), "", 4, "number of blades (2..7)"},
    {"w", offsetof(propeller, w), "", 0.0, "wake fraction: Va = (1 - w) U"},
    {"t", offsetof(propeller, t), "", 0.0, "thrust deduction: the hull sees (1 - t) Tp"},
    {"etab", offsetof(propeller, etab), "", 1.0, "bearing efficiency (multiplies Qp, paper eq. 2)"},
    {"etar", offsetof(propeller, etar), "", 1.0, "relative rotative efficiency (multiplies Qp)"},
    {"rho", offsetof(propeller, rho), "kg/m^3", 1025.0, "water density"},
    {"rn", offsetof(propeller, rn), "", 0.0,
     "Reynolds number for the O&vO correction (<= 2e6: none)"},
    {NULL, 0, NULL, 0, NULL}};

/* gT, gQ and their beta-derivatives in the polynomial range. */
static void poly_g(const propeller *p, double beta, double *gt, double *dgt, double *gq,
                   double *dgq) {
  double k = p->k, J = k * tan(beta), den = J * J + k * k, dkt, dkq;
  double kt = wag_eval(p->p.kt, J, &dkt), kq = wag_eval(p->p.kq, J, &dkq);
  *gt = kt / den;
  *gq = kq / den;
  *dgt = (dkt - 2 * J * kt / den) / k;
  *dgq = (dkq - 2 * J * kq / den) / k;
}

static void hermite(const double *xb, const double *g, const double *dg, double x, double *v,
                    double *dv) {
  int i = 0;
  while (i < 3 && x > xb[i + 1]) i++;
  double h = xb[i + 1] - xb[i], s = (x - xb[i]) / h;
  if (s < 0) s = 0;
  if (s > 1) s = 1;
  double s2 = s * s, s3 = s2 * s;
  double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  *v = h00 * g[i] + h10 * h * dg[i] + h01 * g[i + 1] + h11 * h * dg[i + 1];
  double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
  *dv = (d00 * g[i] + d01 * g[i + 1]) / h + d10 * dg[i] + d11 * dg[i + 1];
}

/* gT, gQ (and d/dbeta) anywhere on the circle, beta in [0, 2pi). */
static void prop_g(const propeller *p, double beta, double *gt, double *dgt, double *gq,
                   double *dgq) {
  if (beta <= p->b1) {
    poly_g(p, beta, gt, dgt, gq, dgq);
    return;
  }
  hermite(p->kb, p->kgt, p->kdt, beta, gt, dgt);
  hermite(p->kb, p->kgq, p->kdq, beta, gq, dgq);
}

static void knots(propeller *p) {
  /* beta1: KT's first zero on (0, 1.6], else 1.6 */
  double J1 = 1.6;
  for (double J = 0.01; J <= 1.6; J += 0.01)
    if (wag_eval(p->p.kt, J, NULL) <= 0) {
      double lo = J - 0.01, hi = J;
      for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi);
        if (wag_eval(p->p.kt, mid, NULL) > 0) lo = mid; else hi = mid;
      }
      J1 = 0.5 * (lo + hi);
      break;
    }
  p->b1 = atan(J1 / p->k);
  double gt0, dgt0, gq0, dgq0, gt1, dgt1, gq1, dgq1;
  poly_g(p, 0.0, &gt0, &dgt0, &gq0, &dgq0);
  poly_g(p, p->b1, &gt1, &dgt1, &gq1, &dgq1);
  const double bb[5] = {p->b1, 0.5 * M_PI, M_PI, 1.5 * M_PI, 2 * M_PI};
  const double ft[5] = {0, -2.5, -0.75, 2.0, 1.0}, fq[5] = {0, -2.0, -0.8, 1.5, 1.0};
  for (int i = 0; i < 5; i++) {
    p->kb[i] = bb[i];
    p->kgt[i] = ft[i] * gt0;
    p->kgq[i] = fq[i] * gq0;
  }
  p->kgt[0] = gt1;
  p->kgq[0] = gq1;
  p->kdt[0] = dgt1;
  p->kdq[0] = dgq1;
  p->kdt[4] = dgt0;
  p->kdq[4] = dgq0;
  for (int i = 1; i < 4; i++) { /* Catmull-Rom slopes at the interior knots */
    p->kdt[i] = (p->kgt[i + 1] - p->kgt[i - 1]) / (bb[i + 1] - bb[i - 1]);
    p->kdq[i] = (p->kgq[i + 1] - p->kgq[i - 1]) / (bb[i + 1] - bb[i - 1]);
  }
}

/* The model type of an N card (NULL if none): the last of its leading
 * words that are not keys; *nn gets the number of nodes before it. */
static const char *n_card_type(const nl_deck *deck, const nl_card *c, int *nn) {
  int n = 0;
  while (n < c->ntok && c->tok[n].kind == NL_WORD &&
         !(n + 1 < c->ntok && c->tok[n + 1].kind == NL_EQUALS))
    n++;
  if (c->letter != 'n' || n < 2) return NULL;
  const nl_model *m = nl_find_model(deck, c->tok[n - 1].text);
  *nn = n - 1;
  return m ? m->type : NULL;
}

/* Shaft and hull swapped, or tied to another element's wrong kind of
 * node: the shaft node carries rad/s (a machine's shaft), the hull node m/s
 * (a hull's or sea's node).  Swapped, the run is silent and meaningless. */
static int prop_check_nodes(el_build *b) {
  const nl_card *pc = b->card;
  const char *shaft = pc->tok[0].text, *hull = pc->tok[1].text;
  for (int i = 0; i < b->deck->ncards; i++) {
    const nl_card *c = &b->deck->cards[i];
    int nn = 0;
    const char *type = n_card_type(b->deck, c, &nn);
    if (!type || c == pc) continue;
    int is_hull = !strcmp(type, "hull") || !strcmp(type, "sea");
    int sh = !strcmp(type, "indmachine") ? nn - 1 : !strcmp(type, "syncmachine") ? 4 : -1;
    if (is_hull && !strcmp(c->tok[0].text, shaft))
      return el_err(b, 0, "shaft node '%s' is the speed node of %s %s (line %d): shaft and hull "
                    "swapped? (Nname shaft hull model)", shaft, type, c->name, c->loc.line);
    if (sh >= 0 && sh < nn && !strcmp(c->tok[sh].text, hull))
      return el_err(b, 1, "hull node '%s' is the shaft of %s %s (line %d): shaft and hull "
                    "swapped? (Nname shaft hull model)", hull, type, c->name, c->loc.line);
  }
  return 0;
}

static int prop_parse(el_inst *e, el_build *b) {
  propeller *p = (propeller *)e;
  int nodes[2];
  const nl_model *m;
  if (el_read_device_head(b, nodes, 2, "shaft hull", &m)) return -1;
  p->s = nodes[0];
  p->u = nodes[1];
  /* ground is 0 rad/s or 0 m/s for ever: a propeller there does nothing */
  if (p->s == 0) return el_err(b, 0, "the shaft node must not be ground (its voltage is the speed)");
  if (p->u == 0) return el_err(b, 1, "the hull node must not be ground (its voltage is the ship's speed)");
  if (p->s == p->u) return el_err(b, 1, "shaft and hull on the same node");
  if (prop_check_nodes(b)) return -1;
  if (el_model_params(b, m, p, prop_params)) return -1;
  if (el_read_params(b, p, prop_params)) return -1;
  if (!(p->d > 0) || !(p->rho > 0)) return el_err(b, -1, "d and rho must be positive");
  /* z enters the B-series polynomials as a power: z=1e30 overflows them
   * into a solver failure; a blade count outside 2..7 has no B-series data */
  if (!(p->z >= 2 && p->z <= 7) || p->z != floor(p->z))
    return diag_error(b->d, el_param_loc(b, m, "z"),
                      "%s: z=%g blades is out of range (the B-series has 2 to 7)", e->name, p->z);
  if (!(p->d <= 100) || !(p->rho <= 2e4) || !(p->pd > 0 && p->pd <= 3) || !(p->ear > 0 && p->ear <= 2) ||
      !(fabs(p->rn) <= 1e12))
    return el_err(b, -1, "out of range: d (<= 100 m), rho (<= 2e4 kg/m^3), pd (0..3), ear (0..2), "
                  "rn (<= 1e12) (model %s)", m->name);
  if (p->pd < 0.5 || p->pd > 1.4 || p->ear < 0.3 || p->ear > 1.05)
    diag_warn(b->d, &b->card->loc,
              "%s: outside the B-series range (0.5<=P/D<=1.4, 0.30<=AE/A0<=1.05)", e->name);
  if (!(p->w < 1) || !(p->t < 1)) return el_err(b, -1, "w and t must be below 1");
  p->k = 0.7 * M_PI;
  wag_collapse(&p->p, p->pd, p->ear, p->z, p->rn);
  if (!(wag_eval(p->p.kt, 0, NULL) > 0) || !(wag_eval(p->p.kq, 0, NULL) > 0))
    return el_err(b, -1, "bollard KT or KQ is not positive for these parameters");
  knots(p);
  return 0;
}

static int prop_stamp(el_inst *e, ckt *k) {
  propeller *p = (propeller *)e;
  ckt_entry(k, p->s, p->s, &p->s_ss);
  ckt_entry(k, p->s, p->u, &p->s_su);
  ckt_entry(k, p->u, p->s, &p->s_us);
  ckt_entry(k, p->u, p->u, &p->s_uu);
  return 0;
}

/* Open-water Tp, Qp and their derivatives with respect to w (shaft) and U. */
typedef struct prop_state {
  double n, a, x, beta, T, Q, dT_w, dT_u, dQ_w, dQ_u;
} prop_state;

static void prop_eval(const propeller *p, double om, double U, prop_state *st) {
  double n = om / (2 * M_PI), a = (1 - p->w) * U / p->d, x = p->k * n;
  double beta = atan2(a, x);
  if (beta < 0) beta += 2 * M_PI;
  double gt, dgt, gq, dgq;
  prop_g(p, beta, &gt, &dgt, &gq, &dgq);
  double r2 = x * x + a * a, d4 = p->rho * pow(p->d, 4), d5 = d4 * p->d;
  double dx_w = p->k / (2 * M_PI), da_u = (1 - p->w) / p->d;
  st->n = n;
  st->a = a;
  st->x = x;
  st->beta = beta;
  st->T = d4 * r2 * gt;
  st->Q = d5 * r2 * gq;
  st->dT_w = d4 * (2 * x * gt - a * dgt) * dx_w;
  st->dT_u = d4 * (2 * a * gt + x * dgt) * da_u;
  st->dQ_w = d5 * (2 * x * gq - a * dgq) * dx_w;
  st->dQ_u = d5 * (2 * a * gq + x * dgq) * da_u;
}

static void prop_residual(el_inst *e, const ckt_eval *ev) {
  propeller *p = (propeller *)e;
  prop_state st;
  prop_eval(p, ev->y[p->s], ev->y[p->u], &st);
  ev->F[p->s] += p->etab * p->etar * st.Q;
  ev->F[p->u] -= (1 - p->t) * st.T;
}

static void prop_jacobian(el_inst *e, const ckt_eval *ev) {
  propeller *p = (propeller *)e;
  prop_state st;
  prop_eval(p, ev->y[p->s], ev->y[p->u], &st);
  double eq = p->etab * p->etar, et = 1 - p->t;
  ev->G[p->s_ss] += eq * st.dQ_w;
  ev->G[p->s_su] += eq * st.dQ_u;
  ev->G[p->s_us] -= et * st.dT_w;
  ev->G[p->s_uu] -= et * st.dT_u;
}

static const char *const prop_signals[] = {"thrust", "torque", "kt", "kq", "j", "n",
                                           "rpm", "va", "power", NULL};
static const el_signal_unit prop_signal_units[] = {
    {"thrust", "N"}, /* thrust */
    {"torque", "N·m"}, /* torque */
    {"thrust coefficient", ""}, /* kt */
    {"torque coefficient", ""}, /* kq */
    {"advance ratio", ""}, /* j */
    {"shaft speed", "rev/s"}, /* n */
    {"shaft speed", "rpm"}, /* rpm */
    {"advance speed", "m/s"}, /* va */
    {"power", "W"}, /* power */
};


static void prop_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  propeller *p = (propeller *)e;
  prop_state st;
  double om = ev->y[p->s];
  prop_eval(p, om, ev->y[p->u], &st);
  double n2 = st.n * st.n, ok = fabs(st.n) > 1e-9;
  out[0] = st.T;
  out[1] = st.Q;
  out[2] = ok ? st.T / (p->rho * n2 * pow(p->d, 4)) : 0.0;
  out[3] = ok ? st.Q / (p->rho * n2 * pow(p->d, 5)) : 0.0;
  out[4] = ok ? st.a / st.n : 0.0;
  out[5] = st.n;
  out[6] = 60 * st.n;
  out[7] = st.a * p->d;
  out[8] = p->etab * p->etar * st.Q * om; /* power taken from the shaft */
}

const el_ops el_propeller = {
    .kind = "propeller",
    .letter = 'n',
    .model_type = "propeller",
    .n_nodes = 2,
    .size = sizeof(propeller),
    .syntax = "Nname shaft hull model [key=value ...] (.model model PROPELLER (d= pd= ear= z= w= t= ...))",
    .params = prop_params,
    .nonlinear = 1,
    .parse = prop_parse,
    .stamp = prop_stamp,
    .residual = prop_residual,
    .jacobian = prop_jacobian,
    .signals = prop_signals,
    .signal_units = prop_signal_units,
    .signal_values = prop_signal_values,
};
