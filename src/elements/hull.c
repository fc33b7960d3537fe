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
 * holtrop=1982 or 1984 replaces the table by a prediction from the hull's
 * form (holtrop.c: Holtrop & Mennen 1982 / Holtrop 1984):
 *   R(U) = sign(U) [RF (1 + k1) + Rapp + RW + RB + RTR + RA](|U|) + ca-part
 * with RF from the same CF(Re); `k` and the cr table are then unused, `ca`
 * adds to Holtrop's CA when hca = 1 and replaces it when hca = 0, both on
 * the wetted area S + Sapp (Holtrop's basis for RA), cb > 0
 * stands for vol = cb l b t, and s <= 0
 * or ie <= 0 ask for Holtrop's estimates.  The 1984 RW has slope jumps at
 * Fn = 0.40 and 0.55 (the published interpolation); R stays continuous.
 *
 * Smoothness at U = 0: Re enters CF as sqrt(Re^2 + Re0^2), Re0 = 1e5 (CF
 * stays finite, 0.0083, at rest; at ship Reynolds numbers, 1e8..2e9, the
 * change is below 1e-9 relative), and U|U| is C1, so R is C1 for every U
 * (every Holtrop term is O(U^2) at rest). */
#include <math.h>
#include <string.h>

#include "el.h"
#include "holtrop.h"
#include "wageningen.h"

#define HULL_NCR 13
#define HULL_RE0 1e5

typedef struct hull {
  el_inst h;
  int u;
  double l, s, rho, nu, g, k, ca, crscale;
  double cr[HULL_NCR]; /* 1e-3 units, Fr = 0.05 i */
  double holtrop, b, t, tf, vol, cb, cm, cwp, lcb, abt, hb, at, cstern, sapp, k2, ie, hca;
  hm_const hm;
  int s_uu;
} hull;

#define CRP(i, name, def) \
  {name, offsetof(hull, cr) + (i) * sizeof(double), "1e-3", def, "residual resistance coefficient CR at Fr = " #i "*0.05"}

static const el_param hull_params[] = {
    {"l", offsetof(hull, l), "m", 142.0, "waterline length (Re and Fr)"},
    {"s", offsetof(hull, s), "m^2", 2950.0, "wetted surface (Holtrop: 0 = Holtrop's estimate)"},
    {"rho", offsetof(hull, rho), "kg/m^3", 1025.0, "water density"},
    {"nu", offsetof(hull, nu), "m^2/s", 1.1883e-6, "kinematic viscosity (sea water, 15 C)"},
    {"g", offsetof(hull, g), "m/s^2", 9.80665, "gravity"},
    {"k", offsetof(hull, k), "", 0.0, "form factor (1+k) on CF (table; Holtrop computes its own)"},
    {"ca", offsetof(hull, ca), "", 0.0, "correlation allowance CA (Holtrop: on S + sapp, see hca)"},
    {"crscale", offsetof(hull, crscale), "", 1.0, "multiplier on the CR table (table only)"},
    CRP(0, "cr00", 0.40), CRP(1, "cr05", 0.40), CRP(2, "cr10", 0.42), CRP(3, "cr15", 0.48),
    CRP(4, "cr20", 0.62), CRP(5, "cr25", 0.90), CRP(6, "cr30", 1.45), CRP(7, "cr35", 2.30),
    CRP(8, "cr40", 3.20), CRP(9, "cr45", 3.60), CRP(10, "cr50", 3.50), CRP(11, "cr55", 3.20),
    CRP(12, "cr60", 2.90),
    {"holtrop", offsetof(hull, holtrop), "", 0, "0: CR table; 1982 or 1984: Holtrop(-Mennen) prediction"},
    {"b", offsetof(hull, b), "m", 19.06, "Holtrop: waterline beam"},
    {"t", offsetof(hull, t), "m", 6.15, "Holtrop: mean moulded draught"},
    {"tf", offsetof(hull, tf), "m", 0.0, "Holtrop: forward draught (0: t)"},
    {"vol", offsetof(hull, vol), "m^3", 8424.4, "Holtrop: displacement volume (CB = vol/(l b t), CP = CB/cm)"},
    {"cb", offsetof(hull, cb), "", 0.0, "Holtrop: block coefficient; > 0 sets vol = cb l b t"},
    {"cm", offsetof(hull, cm), "", 0.821, "Holtrop: midship section coefficient"},
    {"cwp", offsetof(hull, cwp), "", 0.78, "Holtrop: waterplane area coefficient"},
    {"lcb", offsetof(hull, lcb), "%L", -0.683, "Holtrop: centre of buoyancy, % of l forward of l/2"},
    {"abt", offsetof(hull, abt), "m^2", 0.0, "Holtrop: transverse area of the bulb at the FP"},
    {"hb", offsetof(hull, hb), "m", 0.0, "Holtrop: centre of abt above the keel"},
    {"at", offsetof(hull, at), "m^2", 0.0, "Holtrop: immersed transom area at rest"},
    {"cstern", offsetof(hull, cstern), "", 0.0, "Holtrop: afterbody form (-25 pram, -10 V, 0 normal, 10 U)"},
    {"sapp", offsetof(hull, sapp), "m^2", 0.0, "Holtrop: appendage wetted surface"},
    {"k2", offsetof(hull, k2), "", 1.5, "Holtrop: appendages' equivalent 1 + k2"},
    {"ie", offsetof(hull, ie), "deg", 0.0, "Holtrop: half angle of entrance (0: Holtrop 1984 estimate)"},
    {"hca", offsetof(hull, hca), "", 1, "Holtrop: 1 adds Holtrop's CA (1982) to ca, 0 uses ca alone; either on S + sapp"},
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
  double re, fr, cf, cr, cd, R, dR, rw, k1;
} hull_state;

static void hull_eval(const hull *h, double U, hull_state *st) {
  double au = fabs(U), q = 0.5 * h->rho * h->s;
  double re = au * h->l / h->nu, ree = sqrt(re * re + HULL_RE0 * HULL_RE0);
  double x = log10(ree) - 2.0, cf = 0.075 / (x * x);
  double dcf_dree = -0.15 / (x * x * x) / (ree * log(10.0));
  double dree_du = U * (h->l / h->nu) * (h->l / h->nu) / ree;
  double sg = sqrt(h->g * h->l), fr = au / sg, dcr_dfr;
  st->re = re;
  st->fr = fr;
  st->cf = cf;
  if (h->holtrop > 0) {
    /* R(U) = sign(U) R(|U|): dR/dU = R'(|U|); the extra ca (hca) on S */
    hm_res r;
    double dcf_dv = dcf_dree * (h->l / h->nu) * re / ree;
    hm_eval(&h->hm, au, cf, dcf_dv, &r);
    /* One basis for every correlation allowance: S + Sapp, the area
     * Holtrop's RA uses (his 1982 example).  hca = 0 removes Holtrop's CA
     * from all of it (before, it stayed on Sapp: +1,494 N at the example's
     * 25 kn with Sapp = 50 m^2), and the user's ca goes on the same area. */
    double qs = 0.5 * h->rho * h->hm.s, sgn = U < 0 ? -1.0 : 1.0;
    double qa = 0.5 * h->rho * (h->hm.s + h->sapp);
    double ca = h->ca - (h->hca > 0.5 ? 0.0 : h->hm.ca);
    st->R = sgn * (r.total + qa * ca * au * au);
    st->dR = r.dtotal + 2 * qa * ca * au;
    st->rw = r.rw;
    st->k1 = h->hm.k1;
    st->cd = au > 0 ? fabs(st->R) / (qs * au * au) : 0.0;
    st->cr = au > 0 ? (r.rw + r.rb + r.rtr) / (qs * au * au) : 0.0;
    return;
  }
  double cr = hull_cr(h, fr, &dcr_dfr);
  double cd = (1 + h->k) * cf + cr + h->ca;
  st->cr = cr;
  st->cd = cd;
  st->R = q * cd * U * au;
  st->rw = q * cr * U * au;
  st->k1 = 1 + h->k;
  /* d/dU [cd U|U|] = cd' U|U| + 2 cd |U|; d|U|/dU * U|U| = U^2 */
  st->dR = q * ((1 + h->k) * dcf_dree * dree_du * U * au + dcr_dfr * U * U / sg + 2 * cd * au);
}

static int hull_parse(el_inst *e, el_build *b) {
  hull *h = (hull *)e;
  int nodes[1];
  const nl_model *m;
  if (el_read_device_head(b, nodes, 1, "hull", &m)) return -1;
  h->u = nodes[0];
  if (el_model_params(b, m, h, hull_params)) return -1;
  if (el_read_params(b, h, hull_params)) return -1;
  int hm = h->holtrop > 0;
  if (!(h->l > 0) || !(h->s > 0 || hm) || !(h->rho > 0) || !(h->nu > 0) || !(h->g > 0))
    return el_err(b, -1, "l, s, rho, nu and g must be positive");
  if (hm) {
    hm_hull in = {.year = (int)lround(h->holtrop), .L = h->l, .B = h->b, .T = h->t, .TF = h->tf,
                  .vol = h->cb > 0 ? h->cb * h->l * h->b * h->t : h->vol, .cm = h->cm, .cwp = h->cwp, .lcb = h->lcb, .abt = h->abt,
                  .hb = h->hb, .at = h->at, .cstern = h->cstern, .s = h->s, .ie = h->ie,
                  .sapp = h->sapp, .k2 = h->k2, .rho = h->rho, .g = h->g};
    const char *msg = hm_prepare(&h->hm, &in);
    if (msg) return el_err(b, -1, "%s", msg);
  }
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

static const char *const hull_signals[] = {"resistance", "cf", "cr", "cd", "re", "fr", "pe", "rw", "k1", NULL};
static const el_signal_unit hull_signal_units[] = {
    {"resistance", "N"}, /* resistance */
    {"friction coefficient", ""}, /* cf */
    {"residual coefficient", ""}, /* cr */
    {"drag coefficient", ""}, /* cd */
    {"Reynolds number", ""}, /* re */
    {"Froude number", ""}, /* fr */
    {"effective power", "W"}, /* pe */
    {"wave resistance", "N"}, /* rw */
    {"form factor", ""}, /* k1 */
};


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
  out[7] = st.rw;     /* wave (Holtrop RW) or residual (table CR) resistance */
  out[8] = st.k1;     /* form factor 1 + k */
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
    .syntax = "Nname hull model [key=value ...] (.model model HULL (l= s= cr00= ... cr60=) or (holtrop=1984 l= b= t= vol= cm= cwp= ...))",
    .notes =
        "    CF is the ITTC-1957 line 0.075/(log10 Re - 2)^2 with Re replaced by\n"
        "    sqrt(Re^2 + 1e10), so that CF stays finite at rest (0.0083) and R is C1 through\n"
        "    U = 0.  For L = 142 m this lowers CF by 5e-8 (relative) at 1 m/s, 6e-6 at 0.1 m/s,\n"
        "    7e-4 at 0.01 m/s and 7 % at 1 mm/s.\n"
        "    The CR table is interpolated between its nodes by a C1 cubic Hermite (Catmull-Rom)\n"
        "    curve, not linearly: with the DDG-51 table CR at 31 kn (Fr 0.427) is 3.480e-3,\n"
        "    against 3.418e-3 linear (+1.8 %).\n"
        "    Holtrop: Holtrop's CA and the user's ca act on one area, S + sapp (the basis of\n"
        "    Holtrop's RA in the 1982 example); hca=0 removes Holtrop's CA from all of it, so\n"
        "    that appendages add exactly Rapp = q sapp (1 + k2) CF.",
    .params = hull_params,
    .nonlinear = 1,
    .parse = hull_parse,
    .stamp = hull_stamp,
    .residual = hull_residual,
    .jacobian = hull_jacobian,
    .signals = hull_signals,
    .signal_units = hull_signal_units,
    .signal_values = hull_signal_values,
};
