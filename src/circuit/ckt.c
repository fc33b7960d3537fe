/* ckt.c — unknowns, element list, pattern compression and evaluation loops.
 * See ckt.h for the numbering and slot conventions. */
#include "ckt.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../elements/el.h"

static char *dupstr(const char *s) {
  size_t n = strlen(s) + 1;
  char *p = malloc(n);
  if (p) memcpy(p, s, n);
  return p;
}

ckt *ckt_new(diag *d) {
  ckt *k = calloc(1, sizeof *k);
  if (!k) return NULL;
  k->d = d;
  k->cap = 64;
  k->unk = calloc((size_t)k->cap, sizeof *k->unk);
  k->unk[0].name = dupstr("0");
  k->unk[0].kind = CKT_NODE;
  k->unk[0].quantity = "voltage";
  k->gmin = 1e-12;
  k->tau_reg = 1e-12;
  return k;
}

void ckt_free(ckt *k) {
  if (!k) return;
  for (int i = 0; i <= k->n; i++) free(k->unk[i].name);
  free(k->unk);
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (e->ops->destroy) e->ops->destroy(e);
    free(e->name);
    free(e);
  }
  free(k->el);
  strmap_free(&k->node_index);
  strmap_free(&k->el_index);
  free(k->warned);
  free(k->req);
  free(k->colptr);
  free(k->rowind);
  free(k->G);
  free(k->C);
  free(k->Gnl);
  free(k->Cnl);
  free(k->diag);
  free(k->yx);
  free(k->ypx);
  free(k->Fx);
  free(k);
}

/* Node lookup is linear over the unknowns at parse time only (decks have at
 * most a few thousand nodes; setup is not on the hot path). */
int ckt_find_node(const ckt *k, const char *name) {
  if (!strcmp(name, "0") || !strcmp(name, "gnd")) return 0;
  return strmap_get(&k->node_index, name);
}

static int grow_unknowns(ckt *k) {
  if (k->n + 1 < k->cap) return 0;
  int nc = k->cap * 2;
  ckt_unknown *u = realloc(k->unk, (size_t)nc * sizeof *u);
  if (!u) return -1;
  /* every field of a new unknown starts at zero (a field added later, such
   * as scale, must not read whatever the heap held: it made a run's result
   * depend on what the process had freed before it, e.g. -j 1 vs -j 2) */
  memset(u + k->cap, 0, (size_t)(nc - k->cap) * sizeof *u);
  k->unk = u;
  k->cap = nc;
  return 0;
}

int ckt_node(ckt *k, const char *name) {
  int i = ckt_find_node(k, name);
  if (i >= 0) return i;
  if (grow_unknowns(k)) return -1;
  i = ++k->n;
  k->unk[i].name = dupstr(name);
  k->unk[i].kind = CKT_NODE;
  k->unk[i].differential = 0;
  k->unk[i].quantity = "voltage";
  k->unk[i].scale = 0;
  if (!k->unk[i].name || strmap_put(&k->node_index, k->unk[i].name, i)) return -1;
  return i;
}

int ckt_add_unknown(ckt *k, const char *owner, ckt_unk_kind kind, int differential,
                    const char *quantity) {
  if (grow_unknowns(k)) return -1;
  int i = ++k->n;
  k->unk[i].name = dupstr(owner);
  k->unk[i].kind = kind;
  k->unk[i].differential = differential;
  k->unk[i].quantity = quantity;
  k->unk[i].scale = 0;
  k->unk[i].tol_ref = 0;
  return i;
}

int ckt_add_unknown_pair(ckt *k, const char *owner, ckt_unk_kind kind, int differential,
                         const char *quantity) {
  char buf[600];
  int re = ckt_add_unknown(k, owner, kind, differential, quantity);
  if (re < 0) return -1;
  snprintf(buf, sizeof buf, "%s#im", owner);
  int im = ckt_add_unknown(k, buf, kind, differential, quantity);
  if (im < 0) return -1;
  k->unk[re].im = im;
  k->unk[im].im = -re;
  k->unk[re].phasor_ss = k->unk[im].phasor_ss = differential;
  return re;
}

int ckt_make_phasor_node(ckt *k, int i) {
  if (i <= 0 || k->unk[i].im) return 0;
  char buf[600];
  snprintf(buf, sizeof buf, "%s#im", k->unk[i].name);
  int j = ckt_node(k, buf);
  if (j < 0) return -1;
  k->unk[i].im = j;
  k->unk[j].im = -i;
  return 0;
}

int ckt_add_element(ckt *k, el_inst *e) {
  if (k->nel == k->elcap) {
    int nc = k->elcap ? 2 * k->elcap : 64;
    el_inst **p = realloc(k->el, (size_t)nc * sizeof *p);
    if (!p) return -1;
    k->el = p;
    k->elcap = nc;
  }
  if (strmap_put(&k->el_index, e->name, k->nel)) return -1;
  k->el[k->nel++] = e;
  return 0;
}

el_inst *ckt_find_element(const ckt *k, const char *name) {
  int i = strmap_get(&k->el_index, name);
  return i >= 0 ? k->el[i] : NULL;
}

void ckt_entry(ckt *k, int row, int col, int *where) {
  *where = 0;
  if (row <= 0 || col <= 0) return;
  if (k->nreq == k->reqcap) {
    int nc = k->reqcap ? 2 * k->reqcap : 256;
    ckt_entry_req *p = realloc(k->req, (size_t)nc * sizeof *p);
    if (!p) { /* the slot stays scratch; ckt_compress reports it */
      k->req_oom = 1;
      return;
    }
    k->req = p;
    k->reqcap = nc;
  }
  k->req[k->nreq].row = row;
  k->req[k->nreq].col = col;
  k->req[k->nreq].where = where;
  k->nreq++;
}

static int cmp_req(const void *a, const void *b) {
  const ckt_entry_req *x = a, *y = b;
  if (x->col != y->col) return x->col - y->col;
  return x->row - y->row;
}

int ckt_compress(ckt *k) {
  int n = k->n;
  /* every diagonal, so that gmin and cj terms always have a place */
  k->diag = calloc((size_t)n + 1, sizeof *k->diag);
  if (!k->diag) return diag_error(k->d, NULL, "out of memory");
  for (int i = 1; i <= n; i++) ckt_entry(k, i, i, &k->diag[i]);
  if (k->req_oom) return diag_error(k->d, NULL, "out of memory");
  qsort(k->req, (size_t)k->nreq, sizeof *k->req, cmp_req);
  k->colptr = calloc((size_t)n + 1, sizeof *k->colptr);
  k->rowind = malloc(((size_t)k->nreq + 1) * sizeof *k->rowind);
  if (!k->colptr || !k->rowind) return diag_error(k->d, NULL, "out of memory");
  int nnz = 0;
  for (int r = 0; r < k->nreq; r++) {
    ckt_entry_req *q = &k->req[r];
    if (nnz == 0 || q->col != k->req[r - 1].col || q->row != k->req[r - 1].row) {
      k->rowind[nnz] = q->row - 1;
      k->colptr[q->col]++; /* count; prefix-summed below */
      nnz++;
    }
    *q->where = nnz; /* slot = 1-based CSC position */
  }
  for (int j = 1; j <= n; j++) k->colptr[j] += k->colptr[j - 1];
  k->nnz = nnz;
  k->G = calloc((size_t)nnz + 1, sizeof *k->G);
  k->C = calloc((size_t)nnz + 1, sizeof *k->C);
  k->Gnl = calloc((size_t)nnz + 1, sizeof *k->Gnl);
  k->Cnl = calloc((size_t)nnz + 1, sizeof *k->Cnl);
  k->nl_valid = 0;
  k->yx = calloc((size_t)n + 1, sizeof(double));
  k->ypx = calloc((size_t)n + 1, sizeof(double));
  k->Fx = calloc((size_t)n + 1, sizeof(double));
  if (!k->G || !k->C || !k->Gnl || !k->Cnl || !k->yx || !k->ypx || !k->Fx)
    return diag_error(k->d, NULL, "out of memory");
  for (int i = 0; i < k->nel; i++)
    if (k->el[i]->ops->nonlinear || k->el[i]->nonlinear) k->nonlinear = 1;
  free(k->req);
  k->req = NULL;
  k->nreq = k->reqcap = 0;
  return 0;
}

static void load_state(ckt *k, ckt_eval *ev, double t, const double *y, const double *yp) {
  k->yx[0] = 0.0;
  k->ypx[0] = 0.0;
  memcpy(k->yx + 1, y, (size_t)k->n * sizeof(double));
  if (yp)
    memcpy(k->ypx + 1, yp, (size_t)k->n * sizeof(double));
  else
    memset(k->ypx + 1, 0, (size_t)k->n * sizeof(double));
  ev->t = t;
  ev->y = k->yx;
  ev->yp = k->ypx;
  ev->F = k->Fx;
  ev->G = k->G;
  ev->C = k->C;
  ev->gmin = k->gmin;
  ev->tau_reg = k->tau_reg;
}

void ckt_residual(ckt *k, double t, const double *y, const double *yp, double *F) {
  ckt_eval ev;
  load_state(k, &ev, t, y, yp);
  memset(k->Fx, 0, ((size_t)k->n + 1) * sizeof(double));
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (e->ops->residual) e->ops->residual(e, &ev);
  }
  memcpy(F, k->Fx + 1, (size_t)k->n * sizeof(double));
  k->nres++;
}

int ckt_predict(ckt *k, double t, double *y) {
  int n = 0;
  k->yx[0] = 0.0;
  memcpy(k->yx + 1, y, (size_t)k->n * sizeof(double));
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (e->ops->predict) n += e->ops->predict(e, t, k->yx);
  }
  memcpy(y, k->yx + 1, (size_t)k->n * sizeof(double));
  return n;
}

static int el_nonlinear(const el_inst *e) { return e->ops->nonlinear || e->nonlinear; }

/* The nonlinear elements first, their sum kept for ckt_jacobian_pwl, then
 * the others added on top. */
void ckt_jacobian(ckt *k, double t, const double *y, const double *yp) {
  ckt_eval ev;
  load_state(k, &ev, t, y, yp);
  size_t sz = ((size_t)k->nnz + 1) * sizeof(double);
  memset(k->G, 0, sz);
  memset(k->C, 0, sz);
  for (int pass = 0; pass < 2; pass++) {
    for (int i = 0; i < k->nel; i++) {
      el_inst *e = k->el[i];
      if (e->ops->jacobian && el_nonlinear(e) == !pass) e->ops->jacobian(e, &ev);
    }
    if (pass == 0 && k->nonlinear) {
      memcpy(k->Gnl, k->G, sz);
      memcpy(k->Cnl, k->C, sz);
      k->nl_valid = 1;
    }
  }
  k->njac++;
}

int ckt_jacobian_pwl(ckt *k, double t, const double *y, const double *yp) {
  if (!k->nl_valid) return -1;
  ckt_eval ev;
  load_state(k, &ev, t, y, yp);
  size_t sz = ((size_t)k->nnz + 1) * sizeof(double);
  memcpy(k->G, k->Gnl, sz);
  memcpy(k->C, k->Cnl, sz);
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (e->ops->jacobian && !el_nonlinear(e)) e->ops->jacobian(e, &ev);
  }
  return 0;
}

void ckt_roots(ckt *k, double t, const double *y, const double *yp, double *g) {
  ckt_eval ev;
  load_state(k, &ev, t, y, yp);
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (e->ops->roots) e->ops->roots(e, &ev, g + e->root0);
  }
}

int ckt_settle(ckt *k, double t, const double *y, const double *yp, unsigned char *lock) {
  ckt_eval ev;
  load_state(k, &ev, t, y, yp);
  int changed = 0;
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (!e->ops->settle || (lock && lock[i] == 2)) continue;
    if (e->ops->settle(e, &ev)) {
      changed++;
      if (lock) lock[i] = 1;
      if (el_nonlinear(e)) k->nl_valid = 0; /* its Jacobian's form changed */
    }
  }
  return changed;
}

double ckt_step_hint(const ckt *k) {
  double h = INFINITY;
  for (int i = 0; i < k->nel; i++) {
    const el_inst *e = k->el[i];
    double x = e->ops->step_hint ? e->ops->step_hint(e) : 0.0;
    if (x > 0 && x < h) h = x;
  }
  return h;
}

double ckt_next_break(ckt *k, double t, double *t_loud) {
  double tb = INFINITY, tl = INFINITY;
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (e->ops->next_break) {
      double b = e->ops->next_break(e, t);
      if (b < tb) tb = b;
      if (!e->quiet_breaks && b < tl) tl = b;
    }
  }
  if (t_loud) *t_loud = tl;
  return tb;
}

/* A voltage source whose branch row is, in the Jacobian's pattern taken as
 * an undirected graph, not connected to any differential unknown can only
 * drive algebraic quantities: a PWM carrier feeding comparators.  Its
 * corners need a stop (no step straddles them) but not an IDA restart.
 * The test is structural, so it holds for every switch state. */
void ckt_mark_quiet_breaks(ckt *k) {
  int n = k->n;
  int *comp = malloc(((size_t)n + 1) * sizeof *comp), *stack = malloc(((size_t)n + 1) * sizeof *stack);
  long *rp = calloc((size_t)n + 2, sizeof *rp), *ci = malloc(((size_t)k->nnz + 1) * sizeof *ci);
  if (!comp || !stack || !rp || !ci) goto done; /* all stay loud */
  /* columns of each row (the CSC gives the rows of each column) */
  for (int p = 0; p < k->nnz; p++) rp[k->rowind[p] + 2]++;
  for (int i = 2; i <= n + 1; i++) rp[i] += rp[i - 1];
  for (int j = 0; j < n; j++)
    for (long p = k->colptr[j]; p < k->colptr[j + 1]; p++) ci[rp[k->rowind[p] + 1]++] = j;
  for (int i = 0; i < n; i++) comp[i] = -1;
  for (int s0 = 0, nc = 0; s0 < n; s0++, nc++) {
    if (comp[s0] >= 0) continue;
    int top = 0;
    stack[top++] = s0;
    comp[s0] = nc;
    while (top) {
      int u = stack[--top];
      for (long p = k->colptr[u]; p < k->colptr[u + 1]; p++) { /* rows of column u */
        int v = (int)k->rowind[p];
        if (comp[v] < 0) comp[v] = nc, stack[top++] = v;
      }
      for (long p = rp[u]; p < rp[u + 1]; p++) { /* columns of row u */
        int v = (int)ci[p];
        if (comp[v] < 0) comp[v] = nc, stack[top++] = v;
      }
    }
  }
  for (int i = 0; i < k->nel; i++) {
    el_inst *e = k->el[i];
    if (e->ops->breaks_quiet) {
      e->quiet_breaks = 1;
      continue;
    }
    if (!e->ops->next_break || !e->ops->branch || !e->ops->branch(e)) continue;
    int c = comp[e->ops->branch(e) - 1], dyn = 0;
    for (int j = 1; j <= n && !dyn; j++) dyn = comp[j - 1] == c && k->unk[j].differential;
    e->quiet_breaks = !dyn;
  }
done:
  free(comp);
  free(stack);
  free(rp);
  free(ci);
}

void ckt_element_signals(ckt *k, el_inst *e, double t, const double *y, const double *yp,
                         double *out) {
  ckt_eval ev;
  load_state(k, &ev, t, y, yp);
  e->ops->signal_values(e, &ev, out);
}
