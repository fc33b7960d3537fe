/* hull.c — Nname hull model, .model model HULL (...): calm-water resistance
 * of a ship as a nonlinear conductance from the hull node (speed U, m/s) to
 * ground ("current" = force, N):
 *
 *   R(U) = CD * 1/2 rho S U|U|,   CD = (1 + k) CF(Re) + CR(Fr) + CA
 *   Re = |U| L / nu,  Fr = |U| / sqrt(g L),  CF = 0.075 / (log10 Re - 2)^2
 *
 * (paper eq. 1 and the text below it; ITTC-1957 friction line).  CR(Fr) is a
 * table at Fr = 0, 0.05, ..., 0.60 (model parameters cr00 ... cr60, in units
 * of 1e-3), interpolated by a C1 cubic Hermite (Catmull-Rom) curve and
 * continued linearly beyond 0.60.  The defaults are ipsim's DDG-51 table
 * (machines/ddg51_hull.lib says where the numbers come from).  The hull mass
 * M + Ma is a capacitor on the same node; this element is the resistance.
 *
 * Smoothness at U = 0: Re enters CF as sqrt(Re^2 + Re0^2), Re0 = 1e5 (CF
 * stays finite, 0.0083, at rest; at ship Reynolds numbers, 1e8..2e9, the
 * change is below 1e-9 relative), and U|U| is C1, so R is C1 for every U. */
#include <math.h>
#include <string.h>

#include "el.h"
#include "wageningen.h"

#define HULL_NCR 13
#define HULL_RE0 1e5

typedef struct hull {
  el_inst h;
  int u;
  double l, s, rho, nu, g, k, ca, crscale;
  double cr[HULL_NCR]; /* 1e-3 units, Fr = 0.05 i */
  int s_uu;
} hull;

#define CRP(i, name, def) \
  {name, offsetof(hull, cr) + (i) * sizeof(double), "1e-3", def, "residual resistance coefficient CR at Fr = " #i "*0.05"}

static const el_param hull_params[] = {
    {"l", offsetof(hull, l), "m", 142.0, "waterline length (Re and Fr)"},
    {"s", offsetof(hull, s), "m^2", 2950.0, "wetted surface"},
    {"rho", offsetof(hull, rho), "kg/m^3", 1025.0, "water density"},
    {"nu", offsetof(hull, nu), "m^2/s", 1.1883e-6, "kinematic viscosity (sea water, 15 C)"},
    {"g", offsetof(hull, g), "m/s^2", 9.80665, "gravity"},
    {"k", offsetof(hull, k), "", 0.0, "form factor (1+k) on CF"},
    {"ca", offsetof(hull, ca), "", 0.0, "correlation allowance CA"},
    {"crscale", offsetof(hull, crscale), "", 1.0, "multiplier on the CR table"},
    CRP(0, "cr00", 0.40), CRP(1, "cr05", 0.40), CRP(2, "cr10", 0.42), CRP(3, "cr15", 0.48),
    CRP(4, "cr20", 0.62), CRP(5, "cr25", 0.90), CRP(6, "cr30", 1.45), CRP(7, "cr35", 2.30),
    CRP(8, "cr40", 3.20), CRP(9, "cr45", 3.60), CRP(10, "cr50", 3.50), CRP(11, "cr55", 3.20),
    CRP(12, "cr60", 2.90),
    {NULL, 0, NULL, 0, NULL}};

/* CR(fr) (dimensionless) and dCR/dfr, fr >= 0. */
static double hull_cr(const hull *h, double fr, double *dfr) {
  const double dx = 0.05;
  const int n = HULL_NCR;
  double sc = 1e-3 * h->crscale;
  if (fr >= (n - 1) * dx) {
    double m = (h->cr[n - 1] - h->cr[n - 2]) / dx;
    *dfr = sc * m;
    return sc * (h->cr[n - 1] + m * (fr - (n - 1) * dx));
  }
  int i = (int)(fr / dx);
  if (i > n - 2) i = n - 2;
  double s = fr / dx - i;
  double m0 = i == 0 ? 0.0 : (h->cr[i + 1] - h->cr[i - 1]) / (2 * dx);
  double m1 = i + 2 >= n ? (h->cr[n - 1] - h->cr[n - 2]) / dx : (h->cr[i + 2] - h->cr[i]) / (2 * dx);
  double s2 = s * s, s3 = s2 * s;
  double v = (2 * s3 - 3 * s2 + 1) * h->cr[i] + (s3 - 2 * s2 + s) * dx * m0 +
             (-2 * s3 + 3 * s2) * h->cr[i + 1] + (s3 - s2) * dx * m1;
  double dv = ((6 * s2 - 6 * s) * (h->cr[i] - h->cr[i + 1])) / dx + (3 * s2 - 4 * s + 1) * m0 +
              (3 * s2 - 2 * s) * m1;
  *dfr = sc * dv;
  return sc * v;
}

typedef struct hull_state {
  double re, fr, cf, cr, cd, R, dR;
} hull_state;

static void hull_eval(const hull *h, double U, hull_state *st) {
  double au = fabs(U), q = 0.5 * h->rho * h->s;
  double re = au * h->l / h->nu, ree = sqrt(re * re + HULL_RE0 * HULL_RE0);
  double x = log10(ree) - 2.0, cf = 0.075 / (x * x);
  double dcf_dree = -0.15 / (x * x * x) / (ree * log(10.0));
  double dree_du = U * (h->l / h->nu) * (h->l / h->nu) / ree;
  double sg = sqrt(h->g * h->l), fr = au / sg, dcr_dfr;
  double cr = hull_cr(h, fr, &dcr_dfr);
  double cd = (1 + h->k) * cf + cr + h->ca;
  st->re = re;
  st->fr = fr;
  st->cf = cf;
  st->cr = cr;
  st->cd = cd;
  st->R = q * cd * U * au;
  /* d/dU [cd U|U|] = cd' U|U| + 2 cd |U|; d|U|/dU * U|U| = U^2 */
  st->dR = q * ((1 + h->k) * dcf_dree * dree_du * U * au + dcr_dfr * U * U / sg + 2 * cd * au);
}

static int hull_parse(el_inst *e, el_build *b) {
  hull *h = (hull *)e;
  int nodes[1];
  const nl_model *m;
  if (el_read_device_head(b, nodes, 1, "hull", &m)) return -1;
  h->u = nodes[0];
  el_model_params(b, m, h, hull_params);
  if (el_read_params(b, h, hull_params)) return -1;
  if (!(h->l > 0) || !(h->s > 0) || !(h->rho > 0) || !(h->nu > 0) || !(h->g > 0))
    return el_err(b, -1, "l, s, rho, nu and g must be positive");
  return 0;
}

static int hull_stamp(el_inst *e, ckt *k) {
  hull *h = (hull *)e;
  ckt_entry(k, h->u, h->u, &h->s_uu);
  return 0;
}

static void hull_residual(el_inst *e, const ckt_eval *ev) {
  hull *h = (hull *)e;
  hull_state st;
  hull_eval(h, ev->y[h->u], &st);
  ev->F[h->u] += st.R;
}

static void hull_jacobian(el_inst *e, const ckt_eval *ev) {
  hull *h = (hull *)e;
  hull_state st;
  hull_eval(h, ev->y[h->u], &st);
  ev->G[h->s_uu] += st.dR;
}

static const char *const hull_signals[] = {"resistance", "cf", "cr", "cd", "re", "fr", "pe", NULL};

static void hull_signal_values(el_inst *e, const ckt_eval *ev, double *out) {
  hull *h = (hull *)e;
  hull_state st;
  double U = ev->y[h->u];
  hull_eval(h, U, &st);
  out[0] = st.R;
  out[1] = st.cf;
  out[2] = st.cr;
  out[3] = st.cd;
  out[4] = st.re;
  out[5] = st.fr;
  out[6] = st.R * U; /* effective (towing) power */
}

/* For the physics tests: R(U) of a hull card's instance. */
double el_hull_resistance(const el_inst *e, double U) {
  hull_state st;
  hull_eval((const hull *)e, U, &st);
  return st.R;
}

const el_ops el_hull = {
    .kind = "hull",
    .letter = 'n',
    .model_type = "hull",
    .n_nodes = 1,
    .size = sizeof(hull),
    .syntax = "Nname hull model [key=value ...] (.model model HULL (l= s= cr00= ... cr60=))",
    .params = hull_params,
    .nonlinear = 1,
    .parse = hull_parse,
    .stamp = hull_stamp,
    .residual = hull_residual,
    .jacobian = hull_jacobian,
    .signals = hull_signals,
    .signal_values = hull_signal_values,
};
