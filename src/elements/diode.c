/* diode.c — D n+ n- model [area] [off]: piecewise-linear power diode.
 *
 *   on :  i = (v - Vf) / Ron        off :  i = gmin * v
 *
 * The state changes where v crosses Vf (one root function, v - Vf, for both
 * directions: on->off is i crossing zero, off->on is v crossing Vf).  The
 * matrix is therefore constant between events, as DESIGN.md requires.
 *
 * Mapping from the SPICE model (IS, N, RS), documented in the README: the
 * line is the tangent of the exponential characteristic v(i) =
 * N*Vt*ln(1 + i/IS) + RS*i at the nominal current INOM (an ipsim model
 * parameter, default 100 A, which suits power rectifiers from ~10 A to a
 * few kA; ngspice ignores it with a warning):
 *   Ron = N*Vt/(INOM + IS) + RS,   Vf = v(INOM) - Ron*INOM.
 * With IS=1e-12, N=1, RS=1m this gives Vf = 0.808 V, Ron = 1.26 mOhm, within
 * 0.2 V of ngspice's drop from 10 A to 1 kA -- far below 1% of a 5.6 kV rail.
 * VON / RON model parameters (also ipsim's) set the line directly.
 * Junction capacitance, transit time and breakdown are not modelled. */
#include <math.h>
#include <string.h>

#include "el.h"

typedef struct diode_model {
  double is, n, rs, inom, von, ron;
  double cjo, vj, m, tt, bv, ibv, eg, xti, kf, af, fc, tnom, area_unused;
} diode_model;

static const el_param diode_model_params[] = {
    {"is", offsetof(diode_model, is), "A", 1e-14, "saturation current"},
    {"n", offsetof(diode_model, n), "", 1.0, "emission coefficient"},
    {"rs", offsetof(diode_model, rs), "ohm", 0.0, "series resistance"},
    {"inom", offsetof(diode_model, inom), "A", 100.0,
     "current at which the exponential is linearized (ipsim)"},
    {"von", offsetof(diode_model, von), "V", NAN, "forward drop of the line (ipsim; overrides IS/N)"},
    {"ron", offsetof(diode_model, ron), "ohm", NAN, "on resistance of the line (ipsim)"},
    {"cjo", offsetof(diode_model, cjo), "F", 0, "junction capacitance (not modelled)"},
    {"cj0", offsetof(diode_model, cjo), "F", 0, "junction capacitance (not modelled)"},
    {"vj", offsetof(diode_model, vj), "V", 1, "junction potential (not modelled)"},
    {"m", offsetof(diode_model, m), "", 0.5, "grading coefficient (not modelled)"},
    {"tt", offsetof(diode_model, tt), "s", 0, "transit time (not modelled)"},
    {"bv", offsetof(diode_model, bv), "V", INFINITY, "breakdown voltage (not modelled)"},
    {"ibv", offsetof(diode_model, ibv), "A", 1e-3, "breakdown current (not modelled)"},
    {"eg", offsetof(diode_model, eg), "eV", 1.11, "band gap (not modelled)"},
    {"xti", offsetof(diode_model, xti), "", 3, "IS temperature exponent (not modelled)"},
    {"kf", offsetof(diode_model, kf), "", 0, "flicker noise (not modelled)"},
    {"af", offsetof(diode_model, af), "", 1, "flicker noise (not modelled)"},
    {"fc", offsetof(diode_model, fc), "", 0.5, "depletion cap coefficient (not modelled)"},
    {"tnom", offsetof(diode_model, tnom), "C", 27, "nominal temperature (not modelled)"},
    {NULL, 0, NULL, 0, NULL}};

/* ngspice 39's diode model parameters (devices/dio/dio.c, DIOmPTable) that
 * the table above lacks: accepted with a "not modelled" warning, so that a
 * vendor's model card runs; a key outside both lists is a typo. */
static const char *const ngspice_diode_params[] = {
    "level", "js", "jsw", "tref", "trs", "trs1", "trs2", "ttt1", "ttt2", "cj", "pb", "mj",
    "tm1", "tm2", "cjp", "cjsw", "php", "mjsw", "ikf", "ik", "ikr", "nbv", "area", "pj",
    "tlev", "tlevc", "cta", "ctc", "ctp", "tpb", "tvj", "tphp", "jtun", "jtunsw", "ntun",
    "xtitun", "keg", "fcs", "ib", "tcv", "isr", "nr", "fv_max", "bv_max", "id_max",
    "pd_max", "te_max", "rth0", "cth0", "lm", "lp", "wm", "wp", "xom", "xoi", "xm", "xp",
    "vp", "dres", "dcap", "d", "ns", "tm", NULL};

#define DIODE_VT 0.025864186 /* kT/q at 300.15 K, as SPICE uses at 27 C */

/* The piecewise-linear line of the exponential diode (see the top of this
 * file): the tangent at inom, unless von / ron (not NaN) set it.  Shared with
 * the diode-bridge cell (bridge6.c), so both diodes are the same law. */
void el_diode_line(double is, double n, double rs, double inom, double von, double ron_set,
                   double *vf, double *ron) {
  double nvt = n * DIODE_VT;
  *ron = nvt / (inom + is) + rs;
  *vf = nvt * log1p(inom / is) + rs * inom - *ron * inom;
  if (!isnan(ron_set)) *ron = ron_set;
  if (!isnan(von)) *vf = von;
}

typedef struct diode {
  el_inst h;
  int a, b;
  double vf, gon;
  int on;
  int s_aa, s_ab, s_ba, s_bb;
} diode;

static int d_parse(el_inst *e, el_build *b) {
  diode *d = (diode *)e;
  if (el_read_node(b, &d->a) || el_read_node(b, &d->b)) return -1;
  const nl_model *m = el_read_model(b, "d");
  if (!m) return -1;
  diode_model p;
  if (el_model_params_spice(b, m, &p, diode_model_params, ngspice_diode_params)) return -1;
  double area = 1.0;
  el_maybe_number(b, &area);
  if (el_accept_word(b, "off")) d->on = 0;
  const char *key;
  double v;
  int got;
  double mult = 1.0;
  while ((got = el_read_kv(b, &key, &v)) > 0) {
    if (!strcmp(key, "area")) area = v;
    else if (!strcmp(key, "m")) mult = v; /* m parallel diodes, as ngspice */
    else if (strcmp(key, "ic") && strcmp(key, "temp") && strcmp(key, "dtemp"))
      return el_err(b, b->pos - 3, "unknown diode parameter");
  }
  if (!(mult > 0)) return el_err(b, -1, "m must be positive");
  area *= mult;
  if (got < 0) return -1;
  if (!(area > 0)) return el_err(b, -1, "area must be positive");
  if (!(p.is > 0) || !(p.n > 0) || p.rs < 0 || !(p.inom > 0))
    return diag_error(b->d, &m->loc, "model %s: IS, N and INOM must be positive, RS >= 0", m->name);
  double vf, ron;
  el_diode_line(p.is * area, p.n, p.rs / area, p.inom * area, p.von, isnan(p.ron) ? p.ron : p.ron / area,
                &vf, &ron);
  if (!(ron > 0)) return diag_error(b->d, &m->loc, "model %s: on resistance must be positive", m->name);
  d->vf = vf;
  d->gon = 1.0 / ron;
  return 0;
}

static int d_stamp(el_inst *e, ckt *k) {
  diode *d = (diode *)e;
  ckt_entry(k, d->a, d->a, &d->s_aa);
  ckt_entry(k, d->a, d->b, &d->s_ab);
  ckt_entry(k, d->b, d->a, &d->s_ba);
  ckt_entry(k, d->b, d->b, &d->s_bb);
  return 0;
}

static void d_residual(el_inst *e, const ckt_eval *ev) {
  diode *d = (diode *)e;
  double v = ev->y[d->a] - ev->y[d->b];
  double i = d->on ? (v - d->vf) * d->gon : v * ev->gmin;
  ev->F[d->a] += i;
  ev->F[d->b] -= i;
}

static void d_jacobian(el_inst *e, const ckt_eval *ev) {
  diode *d = (diode *)e;
  double g = d->on ? d->gon : ev->gmin;
  ev->G[d->s_aa] += g;
  ev->G[d->s_ab] -= g;
  ev->G[d->s_ba] -= g;
  ev->G[d->s_bb] += g;
}

static int d_nroots(const el_inst *e) {
  (void)e;
  return 1;
}

/* Positive while the state is consistent (on: v above Vf, i.e. forward
 * current; off: v below Vf); see switch.c for the margin.  10 nV is above
 * the roundoff of a re-solved kV node voltage and 8 uA at Ron = 1.26 mOhm. */
static double d_margin(const diode *d, const ckt_eval *ev) {
  const double eps = 1e-8;
  double v = ev->y[d->a] - ev->y[d->b] - d->vf;
  return d->on ? v + eps : eps - v;
}

static void d_roots(el_inst *e, const ckt_eval *ev, double *g) {
  g[0] = d_margin((diode *)e, ev);
}

static int d_settle(el_inst *e, const ckt_eval *ev) {
  diode *d = (diode *)e;
  if (!(d_margin(d, ev) < 0)) return 0;
  d->on = !d->on;
  return 1;
}

/* Terminals for the topology checks (el_ops.terminals). */
static int diode_terminals(const el_inst *e, int *nodes, char *kinds) {
  const diode *s = (const diode *)e;
  nodes[0] = s->a;
  kinds[0] = 'r';
  nodes[1] = s->b;
  kinds[1] = 'r';
  return 2;
}

const el_ops el_diode = {
    .kind = "diode",
    .terminals = diode_terminals,
    .letter = 'd',
    .n_nodes = 2,
    .size = sizeof(diode),
    .syntax = "Dname n+ n- model [area] [off]",
    .params = diode_model_params,
    .parse = d_parse,
    .stamp = d_stamp,
    .residual = d_residual,
    .jacobian = d_jacobian,
    .nroots = d_nroots,
    .roots = d_roots,
    .settle = d_settle,
};
