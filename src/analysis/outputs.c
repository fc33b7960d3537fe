/* outputs.c — the output columns of a run (see outputs.h).  Names follow
 * ngspice: v(node), i(source), and @element[signal] for internal signals. */
#include "outputs.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../elements/el.h"

static int nsignals(const el_inst *e) {
  int n = 0;
  if (e->ops->signals && e->ops->signal_values)
    while (e->ops->signals[n]) n++;
  return n;
}

static int add(an_outputs *o, int *cap, const char *name, const char *type, an_column c) {
  if (o->nvars == *cap) {
    int nc = *cap * 2;
    out_var *v = realloc(o->vars, (size_t)nc * sizeof *v);
    if (!v) return -1;
    o->vars = v;
    an_column *cc = realloc(o->col, (size_t)nc * sizeof *cc);
    if (!cc) return -1;
    o->col = cc;
    *cap = nc;
  }
  char *nm = malloc(strlen(name) + 1);
  if (!nm) return -1;
  strcpy(nm, name);
  o->vars[o->nvars].name = nm;
  o->vars[o->nvars].type = type;
  o->col[o->nvars - 1] = c;
  o->nvars++;
  return 0;
}

static void unknown_name(const ckt *k, int i, char *buf, size_t n) {
  snprintf(buf, n, "%s(%s)", k->unk[i].kind == CKT_NODE ? "v" : "i", k->unk[i].name);
}

/* ngspice names a subcircuit element's current i(v.x1.vs): letter, path,
 * name.  ipsim's name is x1.vs; accept ngspice's spelling in .save. */
static const char *ngspice_alias(const char *want, char *buf, size_t n) {
  size_t len = strlen(want);
  if (len < 7 || strncmp(want, "i(", 2) || want[3] != '.' || want[len - 1] != ')') return NULL;
  const char *last = strrchr(want, '.');
  if (!last || last[1] != want[2]) return NULL; /* the element's own letter */
  snprintf(buf, n, "i(%.*s)", (int)(len - 5), want + 4);
  return buf;
}

/* The unknown of node `name` (0 for ground), or -1. */
static int node_unknown(ckt *k, const char *name) {
  if (!strcmp(name, "0") || !strcmp(name, "gnd")) return 0;
  char want[640], buf[600];
  snprintf(want, sizeof want, "v(%s)", name);
  for (int i = 1; i <= k->n; i++) {
    if (k->unk[i].kind != CKT_NODE) continue;
    unknown_name(k, i, buf, sizeof buf);
    if (!strcmp(buf, want)) return i;
  }
  return -1;
}

/* Find the column a .save name asks for; 0 if found (c set). */
static int lookup(ckt *k, const char *want, an_column *c, const char **type) {
  char buf[600], alias[600];
  const char *comma = strchr(want, ',');
  if (!strncmp(want, "v(", 2) && comma) { /* v(a,b) */
    char a[600], b[600];
    snprintf(a, sizeof a, "%.*s", (int)(comma - want - 2), want + 2);
    snprintf(b, sizeof b, "%.*s", (int)(strlen(comma + 1) - 1), comma + 1);
    int ia = node_unknown(k, a), ib = node_unknown(k, b);
    if (ia < 0 || ib < 0) return -1;
    *c = (an_column){.unknown = ia, .minus = ib, .diff = 1};
    *type = "voltage";
    return 0;
  }
  const char *alt = ngspice_alias(want, alias, sizeof alias);
  for (int i = 1; i <= k->n; i++) {
    if (k->unk[i].kind == CKT_STATE) continue;
    unknown_name(k, i, buf, sizeof buf);
    if (!strcmp(buf, want) || (alt && !strcmp(buf, alt))) {
      *c = (an_column){.unknown = i};
      *type = k->unk[i].kind == CKT_NODE ? "voltage" : "current";
      return 0;
    }
  }
  for (int e = 0; e < k->nel; e++)
    for (int j = 0; j < nsignals(k->el[e]); j++) {
      snprintf(buf, sizeof buf, "@%s[%s]", k->el[e]->name, k->el[e]->ops->signals[j]);
      if (!strcmp(buf, want)) {
        *c = (an_column){.el = e, .sig = j};
        *type = "signal";
        return 0;
      }
    }
  return -1;
}

int an_outputs_build(an_outputs *o, ckt *k, const an_settings *s, diag *d) {
  memset(o, 0, sizeof *o);
  int cap = 64;
  o->vars = malloc((size_t)cap * sizeof *o->vars);
  o->col = malloc((size_t)cap * sizeof *o->col);
  o->sigoff = malloc(((size_t)k->nel + 1) * sizeof *o->sigoff);
  o->used = calloc((size_t)k->nel + 1, 1);
  if (!o->vars || !o->col || !o->sigoff || !o->used) return diag_error(d, NULL, "out of memory");
  o->vars[0].name = "time";
  o->vars[0].type = "time";
  o->nvars = 1;
  char buf[600];
  if (s->nsave == 0 || s->save_all) {
    for (int i = 1; i <= k->n; i++) {
      /* a phasor network's imaginary parts are folded into the real
       * unknown's instantaneous value (an_outputs_eval) */
      if (k->unk[i].kind == CKT_STATE || k->unk[i].im < 0) continue;
      unknown_name(k, i, buf, sizeof buf);
      if (add(o, &cap, buf, k->unk[i].kind == CKT_NODE ? "voltage" : "current",
              (an_column){.unknown = i}))
        return diag_error(d, NULL, "out of memory");
    }
    for (int e = 0; e < k->nel; e++)
      for (int j = 0; j < nsignals(k->el[e]); j++) {
        snprintf(buf, sizeof buf, "@%s[%s]", k->el[e]->name, k->el[e]->ops->signals[j]);
        if (add(o, &cap, buf, "signal", (an_column){.el = e, .sig = j}))
          return diag_error(d, NULL, "out of memory");
      }
  }
  for (int j = 0; j < s->nsave; j++) {
    an_column c;
    const char *type;
    if (lookup(k, s->save[j].name, &c, &type))
      return diag_error(d, &s->save[j].loc,
                        "%s: no such vector '%s' (nodes are v(name), currents of V, L, E, H "
                        "elements i(name), element signals @name[signal]; ipsim --help-element "
                        "lists a kind's signals)",
                        s->save_label ? s->save_label : ".save", s->save[j].name);
    int dup = 0;
    for (int i = 1; i < o->nvars && !dup; i++) dup = !strcmp(o->vars[i].name, s->save[j].name);
    if ((!dup || s->save_keep_dups) && add(o, &cap, s->save[j].name, type, c))
      return diag_error(d, NULL, "out of memory");
  }
  int off = 0;
  for (int i = 0; i < o->nvars - 1; i++)
    if (!o->col[i].unknown && !o->col[i].diff) o->used[o->col[i].el] = 1;
  for (int e = 0; e < k->nel; e++) {
    o->sigoff[e] = o->used[e] ? off : -1;
    if (o->used[e]) off += nsignals(k->el[e]);
  }
  o->sigbuf = calloc((size_t)off + 1, sizeof *o->sigbuf);
  if (!o->sigbuf) return diag_error(d, NULL, "out of memory");
  return 0;
}

/* Unknown i's instantaneous value: in a phasor network the real unknown
 * stands for the envelope re + j im, whose value is Re{X e^{j w0 t}}. */
static double value_at(const ckt *k, int i, double c, double s, const double *y) {
  if (i <= 0) return 0.0;
  int im = ckt_im(k, i);
  return im ? ckt_envelope_at(y[i - 1], y[im - 1], c, s) : y[i - 1];
}

void an_outputs_eval(an_outputs *o, ckt *k, double t, const double *y, const double *yp,
                     double *row) {
  double cs = cos(k->phasor_w * t), sn = sin(k->phasor_w * t);
  for (int e = 0; e < k->nel; e++)
    if (o->used[e]) ckt_element_signals(k, k->el[e], t, y, yp, o->sigbuf + o->sigoff[e]);
  row[0] = t;
  for (int i = 0; i < o->nvars - 1; i++) {
    const an_column *c = &o->col[i];
    if (c->diff)
      row[i + 1] = value_at(k, c->unknown, cs, sn, y) - value_at(k, c->minus, cs, sn, y);
    else
      row[i + 1] = c->unknown ? value_at(k, c->unknown, cs, sn, y)
                              : o->sigbuf[o->sigoff[c->el] + c->sig];
  }
}

void an_outputs_free(an_outputs *o) {
  if (o->vars)
    for (int i = 1; i < o->nvars; i++) free((char *)o->vars[i].name);
  free(o->vars);
  free(o->col);
  free(o->sigoff);
  free(o->used);
  free(o->sigbuf);
  memset(o, 0, sizeof *o);
}
