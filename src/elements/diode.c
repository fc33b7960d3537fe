/* diode.c — D n+ n- model [area] [off]: the SPICE diode as a multi-segment
 * piecewise-linear curve (SIMPLIS style).
 *
 * ngspice's junction is i = IS (exp(vj / (N Vt)) - 1) behind RS, i.e.
 *   v(i) = N Vt ln(1 + i/IS) + RS i.
 * ipsim draws that curve as a polyline through points of v(i) at currents
 * i_k = 1 uA * r^k (times the area) up to 1e5 A (times the area), each
 * lifted by half the chord's sag so that the error is +-DIODE_ERR (8 mV) at
 * most, at every current from 1 uA up; r is the widest ratio that allows it,
 * capped at 10 (N = 1: r = 9.99, 11 segments; N = 2: r = 4.95, 16 segments).
 * So the drop is within 1 % or 10 mV of ngspice at every current from 1 uA
 * to 10 kA with the model's own IS, N, RS, no tuning.  Segment 0 runs from
 * zero current (at v0, ~20 mV below v(1 uA)) to the second point; the last
 * one goes on beyond 1e5 A.
 *
 *   state "on, segment s":  i = ik[s] + gk[s] (v - vk[s])   vk[s] <= v <= vk[s+1]
 *   state "off":            i = gmin v                        v <= v0
 *
 * Each segment is a switching state like on/off: two root functions (the
 * segment's two ends), so the matrix stays constant between events and the
 * solver's event machinery (location, settle, restart) handles a segment
 * change as it handles a turn-on.  Measured on netlists/rail.cir (0.2 s):
 * 4,144 -> 7,364 events; IDA 29,966 -> 36,521 steps, 0.14 -> 0.20 s CPU;
 * TR-BDF2 5,950 -> 9,597 steps, 0.09 -> 0.20 s (686 -> 3,611 fresh
 * factorizations: each combination of segments is a new matrix).  The
 * new events are real: the rectifier's diodes now pass their segments as
 * the commutation ramps their current, and the H-bridges' freewheeling
 * diodes, across switches of 1 mOhm carrying 400 A, conduct their milliamps
 * from 0.36 V as ngspice's do (with one line from 0.8 V they never
 * conducted).
 * Tried and rejected: the segment picked from v inside Newton (a nonlinear
 * element, no events): IDA's modified Newton keeps its Jacobian over steps,
 * and a diode in series with an inductor whose current grows by more than
 * 2x since the Jacobian diverges -- the rail stopped at 3e-11 s; the same
 * with the diode's current as the unknown diverges the other way (a diode
 * across a closed switch) in the consistent initialization.  And settling
 * a segment change at the step's end without restarting IDA (a scratch
 * solver): the same number of steps -- the kinks set them, not the
 * restarts -- and the rail's dc current 0.8 % off.
 *
 * The single line of earlier ipsim stays when the model gives VON, RON or
 * INOM (ipsim parameters; ngspice ignores them with a warning): one segment,
 *   Ron = N*Vt/(INOM + IS) + RS,   Vf = v(INOM) - Ron*INOM
 * (the tangent at INOM), VON / RON setting it directly.  The bridge6 cell
 * uses that line (el_diode_line).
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
    {"inom", offsetof(diode_model, inom), "A", NAN,
     "ipsim: one line, the tangent of the exponential at this current (default: the curve)"},
    {"von", offsetof(diode_model, von), "V", NAN, "ipsim: one line with this forward drop (overrides IS/N)"},
    {"ron", offsetof(diode_model, ron), "ohm", NAN, "ipsim: one line with this on resistance"},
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

/* The curve's points: currents from DIODE_I0 (times the area) by a ratio
 * chosen from N (diode_ratio) up to at least DIODE_I1 (times the area). */
#define DIODE_I0 1e-6
#define DIODE_I1 1e5
#define DIODE_NPTS 64
/* Largest error of the polyline against v(i), each way (see diode_ratio). */
#define DIODE_ERR 8e-3

typedef struct diode {
  el_inst h;
  int a, b;
  int on;
  int seg;   /* the on state's segment (a switching state, like on) */
  int nseg;  /* segments of the on state (1: the explicit line) */
  double v0; /* the on state's zero-current voltage (the on/off threshold) */
  /* segment s: i = ik[s] + gk[s] (v - vk[s]); it holds vk[s] <= v <= vk[s+1]
   * (segment 0 from v0, the last one without an upper end) */
  double vk[DIODE_NPTS], ik[DIODE_NPTS], gk[DIODE_NPTS];
  int s_aa, s_ab, s_ba, s_bb;
} diode;

/* Below-ness of the chord of ln over [1, r]: its largest distance below ln
 * (at x = (r-1)/ln r), in units of N Vt. */
static double chord_err(double r) {
  double x = (r - 1) / log(r);
  return log(x) - (x - 1) * log(r) / (r - 1);
}

/* The widest point ratio whose chords, lifted by half their error, stay
 * within DIODE_ERR of v(i) both ways: N = 1 gives 10 (the cap), N = 2 about
 * 4.95.  Wider segments are fewer events (see the top). */
static double diode_ratio(double nvt, double *lift) {
  double lo = 1.05, hi = 10.0;
  if (chord_err(hi) * nvt > 2 * DIODE_ERR)
    for (int it = 0; it < 60; it++) {
      double mid = 0.5 * (lo + hi);
      if (chord_err(mid) * nvt > 2 * DIODE_ERR) hi = mid;
      else lo = mid;
    }
  *lift = 0.5 * chord_err(hi) * nvt;
  return hi;
}

/* The polyline through v(i) at the points i_k = i0 r^k (see the top). */
static void diode_curve(diode *d, double is, double n, double rs, double area) {
  double nvt = n * DIODE_VT, lift, r = diode_ratio(nvt, &lift), i = DIODE_I0 * area;
  int np = 0;
  while (np < DIODE_NPTS && (np < 2 || d->ik[np - 1] < DIODE_I1 * area)) {
    d->ik[np] = i;
    d->vk[np] = nvt * log1p(i / is) + rs * i + lift;
    np++;
    i *= r;
  }
  d->nseg = np - 1;
  for (int s = 0; s < d->nseg; s++) d->gk[s] = (d->ik[s + 1] - d->ik[s]) / (d->vk[s + 1] - d->vk[s]);
  d->v0 = d->vk[0] - d->ik[0] / d->gk[0];
  d->vk[0] = d->v0; /* segment 0 starts at zero current */
  d->ik[0] = 0;
}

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
  int line = !isnan(p.inom) || !isnan(p.von) || !isnan(p.ron);
  if (isnan(p.inom)) p.inom = 100.0;
  if (!(p.is > 0) || !(p.n > 0) || p.rs < 0 || !(p.inom > 0))
    return diag_error(b->d, &m->loc, "model %s: IS, N and INOM must be positive, RS >= 0", m->name);
  if (!line) {
    diode_curve(d, p.is * area, p.n, p.rs / area, area);
    return 0;
  }
  double vf, ron;
  el_diode_line(p.is * area, p.n, p.rs / area, p.inom * area, p.von, isnan(p.ron) ? p.ron : p.ron / area,
                &vf, &ron);
  if (!(ron > 0)) return diag_error(b->d, &m->loc, "model %s: on resistance must be positive", m->name);
  d->nseg = 1;
  d->vk[0] = d->v0 = vf;
  d->ik[0] = 0;
  d->gk[0] = 1.0 / ron;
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
  int s = d->seg;
  double i = d->on ? d->ik[s] + d->gk[s] * (v - d->vk[s]) : v * ev->gmin;
  ev->F[d->a] += i;
  ev->F[d->b] -= i;
}

static void d_jacobian(el_inst *e, const ckt_eval *ev) {
  diode *d = (diode *)e;
  double g = d->on ? d->gk[d->seg] : ev->gmin;
  ev->G[d->s_aa] += g;
  ev->G[d->s_ab] -= g;
  ev->G[d->s_ba] -= g;
  ev->G[d->s_bb] += g;
}

/* The single line has one root function, the curve two (below). */
static int d_nroots(const el_inst *e) { return ((const diode *)e)->nseg > 1 ? 2 : 1; }

/* Root functions, positive while the state is consistent.  The curve: g[0]
 * the lower end of the present range (off: none; on: v above v0 -- forward
 * current -- or above the segment's first point), g[1] the upper end (off:
 * v below v0; on: below the segment's last point; the last segment has
 * none).  The line: one function, v - v0 on, v0 - v off.  The margin 10 nV
 * (see switch.c) is above the roundoff of a re-solved kV node voltage. */
#define D_EPS 1e-8
static void d_margins(const diode *d, double v, double *g) {
  if (!d->on) {
    g[0] = 1.0;
    g[1] = d->v0 + D_EPS - v;
  } else {
    g[0] = v - d->vk[d->seg] + D_EPS;
    g[1] = d->seg + 1 < d->nseg ? d->vk[d->seg + 1] + D_EPS - v : 1.0;
  }
}

static void d_roots(el_inst *e, const ckt_eval *ev, double *g) {
  diode *d = (diode *)e;
  double m[2];
  d_margins(d, ev->y[d->a] - ev->y[d->b], m);
  if (d->nseg > 1) {
    g[0] = m[0];
    g[1] = m[1];
  } else {
    g[0] = d->on ? m[0] : m[1];
  }
}

/* The segment holding voltage v / current i of the curve. */
static int seg_of_v(const diode *d, double v) {
  int s = 0;
  while (s + 1 < d->nseg && v > d->vk[s + 1]) s++;
  return s;
}
static int seg_of_i(const diode *d, double i) {
  int s = 0;
  while (s + 1 < d->nseg && i > d->ik[s + 1]) s++;
  return s;
}

/* A state that the solution contradicts moves: off <-> on at v0, and along
 * the segments.  The next segment is judged from the present line's
 * current when that is forward (an inductor forces it: the right segment in
 * one pass), else from the voltage (a closed switch across the diode forces
 * that); the solver repeats the passes until every state is consistent. */
static int d_settle(el_inst *e, const ckt_eval *ev) {
  diode *d = (diode *)e;
  double v = ev->y[d->a] - ev->y[d->b], g[2];
  d_margins(d, v, g);
  if (!(g[0] < 0) && !(g[1] < 0)) return 0;
  if (!d->on) { /* the segment of its voltage: consistent with this solution */
    d->on = 1;
    d->seg = seg_of_v(d, v);
    return 1;
  }
  if (g[0] < 0 && (d->seg == 0 || v < d->v0)) { /* below the curve: reverse current */
    d->on = 0;
    return 1;
  }
  double i = d->ik[d->seg] + d->gk[d->seg] * (v - d->vk[d->seg]);
  int s = i > 0 ? seg_of_i(d, i) : seg_of_v(d, v);
  if (s == d->seg) s += g[1] < 0 ? 1 : -1; /* at least one step the way the root points */
  if (s < 0) s = 0;
  if (s >= d->nseg) s = d->nseg - 1;
  d->seg = s;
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
