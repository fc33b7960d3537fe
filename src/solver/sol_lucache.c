/* sol_lucache.c — a bounded store of KLU factorizations keyed on what the
 * matrix is: for a piecewise-linear circuit, its switch configuration and
 * the step's cj.
 *
 * Why: switch configurations recur (a PWM drive cycles through the same few
 * hundred; 87 % of a rail's events land on one seen before, 96-98 % of the
 * ship's).  With a one-step integrator whose step sizes come from a short
 * ladder (sol_trbdf2.c), the matrix G + cj C of a configuration seen before
 * is one already factored, and the event costs a solve instead of a
 * refactorization.  The key is a fingerprint of the matrix's own values
 * (two independent 64-bit hashes), so nothing has to know what an element's
 * "state" is, and a collision would take two 64-bit hashes agreeing by
 * chance.  Memory is bounded (budget); the least recently used go first.
 */
#include "sol_lucache.h"

#include <stdlib.h>
#include <string.h>

static uint64_t rotl(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

/* Four independent multiply-rotate chains (a serial chain is latency-bound:
 * on the ship's 6,184 values it was 8 % of a switching run) folded into lane
 * a at the end; lane b, the position-weighted sum of the words, is the
 * second, independent fingerprint. */
sol_key sol_key_mix(sol_key k, const double *v, long n) {
  const uint64_t M1 = 0x9E3779B97F4A7C15ull, M2 = 0xC2B2AE3D27D4EB4Full;
  uint64_t a0 = k.a, a1 = k.a ^ M1, a2 = k.a ^ M2, a3 = k.a + M1, b = k.b;
  long i = 0;
  for (; i + 4 <= n; i += 4) {
    uint64_t x0, x1, x2, x3;
    memcpy(&x0, &v[i], 8);
    memcpy(&x1, &v[i + 1], 8);
    memcpy(&x2, &v[i + 2], 8);
    memcpy(&x3, &v[i + 3], 8);
    a0 = rotl(a0 ^ (x0 * M1), 27) * M2;
    a1 = rotl(a1 ^ (x1 * M1), 27) * M2;
    a2 = rotl(a2 ^ (x2 * M1), 27) * M2;
    a3 = rotl(a3 ^ (x3 * M1), 27) * M2;
    b += x0 * (uint64_t)(2 * i + 1) + x1 * (uint64_t)(2 * i + 3) + x2 * (uint64_t)(2 * i + 5) +
         x3 * (uint64_t)(2 * i + 7);
  }
  for (; i < n; i++) {
    uint64_t x;
    memcpy(&x, &v[i], 8);
    a0 = rotl(a0 ^ (x * M1), 27) * M2;
    b += x * (uint64_t)(2 * i + 1);
  }
  uint64_t a = a0;
  a = rotl(a ^ a1, 31) * M1;
  a = rotl(a ^ a2, 31) * M1;
  a = rotl(a ^ a3, 31) * M1;
  a ^= (uint64_t)n * M2;
  k.a = a ^ (a >> 29);
  k.b = b ^ (b >> 32);
  return k;
}

int sol_lucache_init(sol_lucache *c, ckt *k, size_t budget) {
  memset(c, 0, sizeof *c);
  c->d = k->d;
  c->n = k->n;
  c->colptr = k->colptr;
  c->rowind = k->rowind;
  c->budget = budget;
  klu_l_defaults(&c->common);
  c->sym = klu_l_analyze(c->n, c->colptr, c->rowind, &c->common);
  if (!c->sym) return diag_error(k->d, NULL, "KLU analysis failed (status %ld)", (long)c->common.status);
  c->cap = 64;
  c->nbucket = 256;
  c->ent = calloc((size_t)c->cap, sizeof *c->ent);
  c->bucket = malloc((size_t)c->nbucket * sizeof *c->bucket);
  if (!c->ent || !c->bucket) return diag_error(k->d, NULL, "out of memory");
  for (int i = 0; i < c->nbucket; i++) c->bucket[i] = -1;
  return 0;
}

void sol_lucache_free(sol_lucache *c) {
  for (int i = 0; i < c->cap && c->ent; i++)
    if (c->ent[i].used) klu_l_free_numeric(&c->ent[i].num, &c->common);
  if (c->sym) klu_l_free_symbolic(&c->sym, &c->common);
  free(c->ent);
  free(c->bucket);
  memset(c, 0, sizeof *c);
}

static int bucket_of(const sol_lucache *c, sol_key key) {
  return (int)(key.a & (uint64_t)(c->nbucket - 1));
}

static size_t numeric_bytes(const klu_l_numeric *num, long n) {
  return (size_t)(num->lnz + num->unz + num->nzoff + n) * (sizeof(double) + sizeof(long)) +
         (size_t)n * 8 * sizeof(long);
}

static void unlink_entry(sol_lucache *c, int e) {
  int *p = &c->bucket[bucket_of(c, c->ent[e].key)];
  while (*p >= 0 && *p != e) p = &c->ent[*p].next;
  if (*p == e) *p = c->ent[e].next;
}

/* Grow the entry table and rehash (buckets stay twice the entries). */
static int grow(sol_lucache *c) {
  int ncap = 2 * c->cap, nb = 2 * c->nbucket;
  sol_lucache_entry *ne = realloc(c->ent, (size_t)ncap * sizeof *ne);
  if (!ne) return -1;
  memset(ne + c->cap, 0, (size_t)(ncap - c->cap) * sizeof *ne);
  c->ent = ne;
  int *bk = realloc(c->bucket, (size_t)nb * sizeof *bk);
  if (!bk) return -1;
  c->bucket = bk;
  c->cap = ncap;
  c->nbucket = nb;
  for (int i = 0; i < nb; i++) c->bucket[i] = -1;
  for (int i = 0; i < c->cap; i++)
    if (c->ent[i].used) {
      int b = bucket_of(c, c->ent[i].key);
      c->ent[i].next = c->bucket[b];
      c->bucket[b] = i;
    }
  return 0;
}

klu_l_numeric *sol_lucache_find(sol_lucache *c, sol_key key) {
  c->tick++;
  for (int e = c->bucket[bucket_of(c, key)]; e >= 0; e = c->ent[e].next)
    if (c->ent[e].key.a == key.a && c->ent[e].key.b == key.b) {
      c->ent[e].last_use = c->tick;
      c->hits++;
      return c->ent[e].num;
    }
  return NULL;
}

/* A miss at the budget takes the least recently used entry's numeric object
 * and refactors it with the new values in that entry's pivot order
 * (klu_refactor: a third of a fresh factorization on the ship's matrix,
 * and no allocation), re-pivoting only when its condition estimate falls
 * far below the one of a fresh factorization (as sol_klu.c does). */
#define RCOND_DROP 1e-3

/* A fresh factorization; *bytes gets what it keeps allocated (KLU's own
 * count of its memory in use, before and after). */
static klu_l_numeric *fresh(sol_lucache *c, const double *values, double *rcond, size_t *bytes) {
  c->common.scale = 2; /* row scaling for the pivot choice (see sol_klu.c) */
  size_t before = c->common.memusage;
  klu_l_numeric *num = klu_l_factor(c->colptr, c->rowind, (double *)values, c->sym, &c->common);
  if (!num) {
    c->singular++;
    return NULL;
  }
  *bytes = c->common.memusage > before ? c->common.memusage - before : numeric_bytes(num, c->n);
  *rcond = klu_l_rcond(c->sym, num, &c->common) ? c->common.rcond : 0.0;
  return num;
}

static int lru(const sol_lucache *c) {
  int worst = -1;
  for (int i = 0; i < c->cap; i++)
    if (c->ent[i].used && (worst < 0 || c->ent[i].last_use < c->ent[worst].last_use)) worst = i;
  return worst;
}

static void link_entry(sol_lucache *c, int e, sol_key key) {
  sol_lucache_entry *en = &c->ent[e];
  en->key = key;
  en->last_use = c->tick;
  en->used = 1;
  int b = bucket_of(c, key);
  en->next = c->bucket[b];
  c->bucket[b] = e;
}

klu_l_numeric *sol_lucache_put(sol_lucache *c, sol_key key, const double *values) {
  c->misses++;
  if (c->nused > 0 && c->bytes >= c->budget) {
    int e = lru(c);
    sol_lucache_entry *en = &c->ent[e];
    unlink_entry(c, e);
    en->used = 0;
    c->evictions++;
    c->common.scale = 2;
    int ok = klu_l_refactor(c->colptr, c->rowind, (double *)values, c->sym, en->num, &c->common);
    double rc = ok && klu_l_rcond(c->sym, en->num, &c->common) ? c->common.rcond : 0.0;
    if (ok && rc >= RCOND_DROP * en->rcond) {
      c->refactors++;
      link_entry(c, e, key);
      return en->num;
    }
    klu_l_free_numeric(&en->num, &c->common);
    c->bytes -= en->bytes;
    c->nused--;
    double rcf = 0;
    size_t nb = 0;
    klu_l_numeric *num = fresh(c, values, &rcf, &nb);
    if (!num) return NULL;
    en->num = num;
    en->rcond = rcf;
    en->bytes = nb;
    c->bytes += en->bytes;
    c->nused++;
    link_entry(c, e, key);
    return num;
  }
  double rcf = 0;
  size_t nb = 0;
  klu_l_numeric *num = fresh(c, values, &rcf, &nb);
  if (!num) return NULL;
  if (c->nused == c->cap && grow(c)) {
    klu_l_free_numeric(&num, &c->common); /* out of memory for the table */
    return NULL;
  }
  int e = 0;
  while (e < c->cap && c->ent[e].used) e++;
  sol_lucache_entry *en = &c->ent[e];
  en->num = num;
  en->rcond = rcf;
  en->bytes = nb;
  c->nused++;
  c->bytes += en->bytes;
  link_entry(c, e, key);
  return num;
}

int sol_lucache_solve(sol_lucache *c, klu_l_numeric *num, double *b) {
  return klu_l_solve(c->sym, num, c->n, 1, b, &c->common) ? 0 : -1;
}
