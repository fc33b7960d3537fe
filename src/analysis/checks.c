/* checks.c — topology checks before any solving (see checks.h).
 *
 * Every element lists its terminals with a kind (el_ops.terminals):
 * 'r' conductive, 'c' capacitive, 'l' inductive, 'v' voltage-source branch,
 * 'i' current source, 's' sensing only.  An element without the op is taken
 * as conductive between all the nodes its card named and ground (a
 * behavioral device never causes a false error).  Diodes and switches are
 * conductive: off, they still conduct (gmin, ROFF), as in ngspice.
 *
 * Three union-finds over the nodes, each linear in the circuit size:
 *   T  (transient): linked by r, l, v and c terminals.  A node not connected
 *      to ground here has an undetermined voltage at every instant (only
 *      current sources or control inputs reach it) -> always an error.
 *   D  (DC): linked by r, l, v terminals, plus the .ic nodes (held at the DC
 *      solve).  Without uic, a node grounded in T but not in D is reached
 *      only through capacitors (and current sources): the DC operating point
 *      leaves it undetermined -> an error (ngspice prints "singular matrix:
 *      check node" and returns a gmin-dependent answer; PSpice stops with
 *      "node is floating").  With uic there is no DC solve and such decks
 *      are well posed.
 *   VL (sources): branches of V, E, H outputs, then inductors.  A branch
 *      joining two nodes already connected closes a loop: of voltage
 *      sources only -> always an error (over-determined); with an inductor
 *      -> an error without uic (the DC solve shorts inductors).  The loop is
 *      named by the path in the spanning forest (a breadth-first search per
 *      reported loop).
 */
#include "checks.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../elements/el.h"

#define MAX_REPORTS 12 /* messages before "... more" */
#define MAX_NAMES 4    /* elements named per message */

typedef struct topo {
  ckt *k;
  diag *d;
  int n;     /* nodes + branch/state unknowns; node indices are <= n */
  int *off;  /* [nel+1]: terminals of element i at off[i] .. off[i+1]-1 */
  int *tn;   /* terminal nodes */
  char *tk;  /* terminal kinds */
  int nreports, nmore;
} topo;

static int uf_find(int *p, int x) {
  while (p[x] != x) {
    p[x] = p[p[x]];
    x = p[x];
  }
  return x;
}

/* Returns 1 if a and b were in different sets (now joined), 0 if already one. */
static int uf_union(int *p, int *sz, int a, int b) {
  a = uf_find(p, a);
  b = uf_find(p, b);
  if (a == b) return 0;
  if (sz[a] < sz[b]) {
    int t = a;
    a = b;
    b = t;
  }
  p[b] = a;
  sz[a] += sz[b];
  return 1;
}

static void uf_init(int *p, int *sz, int n) {
  for (int i = 0; i <= n; i++) {
    p[i] = i;
    sz[i] = 1;
  }
}

/* Link each element's terminals whose kind is in `kinds`. */
static void link_kinds(const topo *t, int *p, int *sz, const char *kinds) {
  for (int i = 0; i < t->k->nel; i++) {
    int anchor = -1;
    for (int j = t->off[i]; j < t->off[i + 1]; j++) {
      if (!strchr(kinds, t->tk[j])) continue;
      if (anchor < 0) anchor = t->tn[j];
      else uf_union(p, sz, anchor, t->tn[j]);
    }
  }
}

static const char *node_name(const topo *t, int node) {
  return node == 0 ? "0" : t->k->unk[node].name;
}

static int report(topo *t, const nl_loc *loc, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int report(topo *t, const nl_loc *loc, const char *fmt, ...) {
  if (t->nreports >= MAX_REPORTS) {
    t->nmore++;
    return -1;
  }
  t->nreports++;
  va_list ap;
  va_start(ap, fmt);
  diag_verror(t->d, loc, fmt, ap);
  va_end(ap);
  return -1;
}

/* "r1 at f.cir:3, c2 at f.cir:4 and 3 more" into buf. */
static void name_list(const topo *t, const int *els, int nels, int total, char *buf,
                      size_t size) {
  /* the message's own file (its first element's) is "line N", others file:N */
  const char *file = nels > 0 ? t->k->el[els[0]]->loc.file : NULL;
  size_t used = 0;
  buf[0] = 0;
  for (int i = 0; i < nels && used < size; i++) {
    const el_inst *e = t->k->el[els[i]];
    int w;
    if (e->loc.line > 0 && e->loc.file == file)
      w = snprintf(buf + used, size - used, "%s%s at line %d", i ? ", " : "", e->name,
                   e->loc.line);
    else if (e->loc.file && e->loc.line > 0)
      w = snprintf(buf + used, size - used, "%s%s at %s:%d", i ? ", " : "", e->name,
                   e->loc.file, e->loc.line);
    else
      w = snprintf(buf + used, size - used, "%s%s", i ? ", " : "", e->name);
    if (w < 0) return;
    used += (size_t)w;
  }
  if (total > nels && used < size) snprintf(buf + used, size - used, " and %d more", total - nels);
}

/* --- loops of voltage sources and inductors -------------------------------- */

typedef struct edge {
  int a, b, el;
} edge;

/* The two branch nodes of element i if both are of kind `kind`. */
static int branch_nodes(const topo *t, int i, char kind, int *a, int *b) {
  int j = t->off[i];
  if (t->off[i + 1] - j < 2 || t->tk[j] != kind || t->tk[j + 1] != kind) return 0;
  *a = t->tn[j];
  *b = t->tn[j + 1];
  return 1;
}

/* Report the loop closed by edge x: the forest path from x.a to x.b. */
static void report_loop(topo *t, const edge *x, const int *adj_off, const int *adj,
                        const edge *tree, int *prev_edge, int *queue, int *mark, int stamp) {
  int els[MAX_NAMES], nels = 0, total = 1, has_l = 0;
  els[nels++] = x->el;
  if (t->tk[t->off[x->el]] == 'l') has_l = 1;
  if (x->a != x->b) {
    int head = 0, tail = 0;
    queue[tail++] = x->a;
    mark[x->a] = stamp;
    prev_edge[x->a] = -1;
    while (head < tail && mark[x->b] != stamp) {
      int u = queue[head++];
      for (int q = adj_off[u]; q < adj_off[u + 1]; q++) {
        const edge *g = &tree[adj[q]];
        int v = g->a == u ? g->b : g->a;
        if (mark[v] == stamp) continue;
        mark[v] = stamp;
        prev_edge[v] = adj[q];
        queue[tail++] = v;
      }
    }
    for (int v = x->b; mark[v] == stamp && prev_edge[v] >= 0;) {
      const edge *g = &tree[prev_edge[v]];
      if (nels < MAX_NAMES) els[nels++] = g->el;
      total++;
      if (t->tk[t->off[g->el]] == 'l') has_l = 1;
      v = g->a == v ? g->b : g->a;
    }
  }
  char list[640];
  name_list(t, els, nels, total, list, sizeof list);
  const el_inst *e = t->k->el[x->el];
  if (x->a == x->b)
    report(t, &e->loc,
           "%s: both terminals on node '%s': %s", e->name, node_name(t, x->a),
           has_l ? "an inductor shorted on itself has an undetermined current at the DC "
                   "operating point (use .tran ... uic, or remove it)"
                 : "a voltage source shorted on itself (over-determined)");
  else if (has_l)
    report(t, &e->loc,
           "%s closes a loop of voltage sources and inductors (%s): at the DC operating "
           "point the inductors are shorts and the loop current is undetermined; add a series "
           "resistance or use .tran ... uic",
           e->name, list);
  else
    report(t, &e->loc,
           "%s closes a loop of voltage sources (%s): the loop's voltages are "
           "over-determined (two sources in parallel?); add a series resistance",
           e->name, list);
}

static int check_loops(topo *t, int uic) {
  ckt *k = t->k;
  int n = t->n, nel = k->nel;
  int *p = malloc(((size_t)n + 1) * sizeof *p), *sz = malloc(((size_t)n + 1) * sizeof *sz);
  edge *tree = malloc(((size_t)nel + 1) * sizeof *tree),
       *closing = malloc(((size_t)nel + 1) * sizeof *closing);
  if (!p || !sz || !tree || !closing) {
    free(p), free(sz), free(tree), free(closing);
    return diag_error(t->d, NULL, "out of memory");
  }
  uf_init(p, sz, n);
  int ntree = 0, nclosing = 0;
  /* voltage-source branches first: their loops are errors with or without
   * uic; then (without uic) the inductors, each closing loop containing one */
  for (int pass = 0; pass < (uic ? 1 : 2); pass++) {
    char kind = pass ? 'l' : 'v';
    for (int i = 0; i < nel; i++) {
      int a, b;
      if (!branch_nodes(t, i, kind, &a, &b)) continue;
      if (uf_union(p, sz, a, b)) tree[ntree++] = (edge){a, b, i};
      else closing[nclosing++] = (edge){a, b, i};
    }
  }
  int rc = 0;
  if (nclosing) {
    rc = -1;
    /* adjacency of the spanning forest, then one BFS per reported loop */
    int *adj_off = calloc((size_t)n + 2, sizeof *adj_off);
    int *adj = malloc(((size_t)2 * ntree + 1) * sizeof *adj);
    int *prev = malloc(((size_t)n + 1) * sizeof *prev), *queue = malloc(((size_t)n + 1) * sizeof *queue);
    int *mark = calloc((size_t)n + 1, sizeof *mark);
    if (!adj_off || !adj || !prev || !queue || !mark) {
      diag_error(t->d, NULL, "out of memory");
    } else {
      for (int q = 0; q < ntree; q++) {
        adj_off[tree[q].a + 1]++;
        adj_off[tree[q].b + 1]++;
      }
      for (int u = 0; u <= n; u++) adj_off[u + 1] += adj_off[u];
      int *fill = prev; /* borrowed as a cursor */
      for (int u = 0; u <= n; u++) fill[u] = adj_off[u];
      for (int q = 0; q < ntree; q++) {
        adj[fill[tree[q].a]++] = q;
        adj[fill[tree[q].b]++] = q;
      }
      for (int c = 0; c < nclosing; c++) {
        if (t->nreports >= MAX_REPORTS) {
          t->nmore += nclosing - c;
          break;
        }
        report_loop(t, &closing[c], adj_off, adj, tree, prev, queue, mark, c + 1);
      }
    }
    free(adj_off), free(adj), free(prev), free(queue), free(mark);
  }
  free(p), free(sz), free(tree), free(closing);
  return rc;
}

/* --- nodes without a path to ground ---------------------------------------- */

typedef struct comp {
  int node, nnodes;
  int reach[MAX_NAMES], nreach, treach; /* elements reaching it by a non-linking terminal */
  int in[MAX_NAMES], nin, tin;          /* elements linking inside it */
  int last_el, has_isrc, has_sense;
} comp;

/* Components of p not holding ground (and, if `grounded` is given, holding
 * a node grounded there), each reported once: DC = 0 for the transient
 * graph (linked by `linking`), 1 for the DC graph. */
static int report_floating(topo *t, int *p, const char *linking, int *grounded, int dc) {
  ckt *k = t->k;
  int n = t->n;
  int g0 = uf_find(p, 0), gg0 = grounded ? uf_find(grounded, 0) : -1;
  int *cid = malloc(((size_t)n + 1) * sizeof *cid);
  if (!cid) return diag_error(t->d, NULL, "out of memory");
  for (int i = 0; i <= n; i++) cid[i] = -1;
  int ncomp = 0, cap = 0;
  comp *cs = NULL;
  for (int u = 1; u <= n; u++) {
    /* a phasor network's imaginary-part nodes mirror their real nodes,
     * which are checked */
    if (k->unk[u].kind != CKT_NODE || k->unk[u].im < 0) continue;
    int r = uf_find(p, u);
    if (r == g0) continue;
    if (grounded && uf_find(grounded, u) != gg0) continue; /* reported already */
    if (cid[r] < 0) {
      if (ncomp == cap) {
        int nc = cap ? 2 * cap : 16;
        comp *q = realloc(cs, (size_t)nc * sizeof *q);
        if (!q) {
          free(cs), free(cid);
          return diag_error(t->d, NULL, "out of memory");
        }
        cs = q;
        cap = nc;
      }
      cid[r] = ncomp;
      cs[ncomp++] = (comp){.node = u, .last_el = -1};
    }
    cs[cid[r]].nnodes++;
  }
  if (!ncomp) {
    free(cid);
    return 0;
  }
  for (int i = 0; i < k->nel; i++)
    for (int j = t->off[i]; j < t->off[i + 1]; j++) {
      int c = cid[uf_find(p, t->tn[j])];
      if (t->tn[j] == 0 || c < 0 || cs[c].last_el == i) continue;
      comp *q = &cs[c];
      q->last_el = i;
      if (!strchr(linking, t->tk[j])) {
        if (q->nreach < MAX_NAMES) q->reach[q->nreach++] = i;
        q->treach++;
        if (t->tk[j] == 'i') q->has_isrc = 1;
        if (t->tk[j] == 's') q->has_sense = 1;
      } else {
        if (q->nin < MAX_NAMES) q->in[q->nin++] = i;
        q->tin++;
      }
    }
  for (int c = 0; c < ncomp; c++) {
    comp *q = &cs[c];
    if (t->nreports >= MAX_REPORTS) {
      t->nmore += ncomp - c;
      break;
    }
    char list[640], more[64] = "";
    int *els = q->nreach ? q->reach : q->in;
    name_list(t, els, q->nreach ? q->nreach : q->nin, q->nreach ? q->treach : q->tin, list,
              sizeof list);
    const nl_loc *loc = q->nreach || q->nin ? &k->el[els[0]]->loc : NULL;
    if (q->nnodes > 1)
      snprintf(more, sizeof more, " (and %d node%s connected to it)", q->nnodes - 1,
               q->nnodes > 2 ? "s" : "");
    const char *name = node_name(t, q->node);
    if (dc)
      report(t, loc,
             "node '%s'%s has no DC path to ground (only capacitors/current sources reach it: "
             "%s): the DC operating point cannot determine its voltage%s; add a resistor to "
             "ground (e.g. 1G), a .ic for it, or use .tran ... uic",
             name, more, list,
             q->has_isrc ? " (a cut-set of current sources and capacitors)" : "");
    else if (!q->nreach)
      report(t, loc, "node '%s'%s has no path to ground: it is connected only through %s",
             name, more, list);
    else
      report(t, loc,
             "node '%s'%s has no path to ground (only %s reach it: %s): its voltage is "
             "undetermined%s",
             name, more,
             q->has_isrc && q->has_sense ? "current sources and control inputs"
             : q->has_isrc               ? "current sources"
                                         : "control inputs",
             list,
             q->has_isrc ? " (a cut-set of current sources, or a current source in series "
                           "with an open)"
                         : "");
  }
  free(cs);
  free(cid);
  return -1;
}

static int check_floating(topo *t, const an_settings *s) {
  int n = t->n, rc = 0;
  int *pt = malloc(((size_t)n + 1) * sizeof *pt), *pd = malloc(((size_t)n + 1) * sizeof *pd),
      *sz = malloc(((size_t)n + 1) * sizeof *sz);
  if (!pt || !pd || !sz) {
    free(pt), free(pd), free(sz);
    return diag_error(t->d, NULL, "out of memory");
  }
  uf_init(pt, sz, n);
  link_kinds(t, pt, sz, "rlvc");
  if (report_floating(t, pt, "rlvc", NULL, 0)) rc = -1;
  if (!s->tran.uic) {
    uf_init(pd, sz, n);
    link_kinds(t, pd, sz, "rlv");
    for (int i = 0; i < s->nic; i++) {
      int u = ckt_find_node(t->k, s->ic[i].node);
      if (u > 0) uf_union(pd, sz, u, 0); /* held during the DC solve */
    }
    if (report_floating(t, pd, "rlv", pt, 1)) rc = -1;
  }
  free(pt), free(pd), free(sz);
  return rc;
}

int an_check_topology(ckt *k, const an_settings *s, diag *d) {
  topo t = {.k = k, .d = d, .n = k->n};
  int nel = k->nel, cap = 0, ok_nodes = 1;
  t.off = malloc(((size_t)nel + 1) * sizeof *t.off);
  t.tn = malloc(((size_t)nel * (EL_MAX_TERMINALS + 1) + 1) * sizeof *t.tn);
  t.tk = malloc((size_t)nel * (EL_MAX_TERMINALS + 1) + 1);
  if (!t.off || !t.tn || !t.tk) {
    free(t.off), free(t.tn), free(t.tk);
    return diag_error(d, NULL, "out of memory");
  }
  for (int i = 0; i < nel; i++) {
    const el_inst *e = k->el[i];
    t.off[i] = cap;
    int m;
    if (e->ops->terminals) {
      m = e->ops->terminals(e, t.tn + cap, t.tk + cap);
      if (m > EL_MAX_TERMINALS) m = EL_MAX_TERMINALS;
    } else {
      /* behavioral: conductive between its nodes and ground */
      m = e->nterm_seen < EL_MAX_TERMINALS ? e->nterm_seen : EL_MAX_TERMINALS;
      if (e->nterm_seen > EL_MAX_TERMINALS) ok_nodes = 0;
      for (int j = 0; j < m; j++) {
        t.tn[cap + j] = e->term_seen[j];
        t.tk[cap + j] = 'r';
      }
      t.tn[cap + m] = 0;
      t.tk[cap + m] = 'r';
      m++;
    }
    for (int j = 0; j < m; j++)
      if (t.tn[cap + j] < 0 || t.tn[cap + j] > k->n) t.tn[cap + j] = 0;
    cap += m;
  }
  t.off[nel] = cap;
  int rc = 0;
  if (check_loops(&t, s->tran.uic)) rc = -1;
  /* an element with more nodes than it could record: its unrecorded nodes
   * would look floating, so the node checks are skipped */
  if (ok_nodes && check_floating(&t, s)) rc = -1;
  if (t.nmore)
    diag_error(d, NULL, "%d more topology error%s not shown", t.nmore, t.nmore > 1 ? "s" : "");
  free(t.off), free(t.tn), free(t.tk);
  return rc;
}
