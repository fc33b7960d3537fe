/* sol_lucache.h — KLU factorizations kept by key (sol_lucache.c). */
#ifndef IPSIM_SOL_LUCACHE_H
#define IPSIM_SOL_LUCACHE_H

#include <stdint.h>

#include <klu.h>

#include "../circuit/ckt.h"

/* A 128-bit fingerprint of a matrix (or of anything else). */
typedef struct sol_key {
  uint64_t a, b;
} sol_key;

/* Fold n doubles into a key (bit patterns: -0.0 and 0.0 differ, which only
 * costs a miss). */
sol_key sol_key_mix(sol_key k, const double *v, long n);

typedef struct sol_lucache_entry {
  sol_key key;
  klu_l_numeric *num;
  size_t bytes;
  double rcond; /* KLU's rcond after its last fresh factorization */
  long last_use;
  int next;  /* chain of its hash bucket, -1 ends */
  int used;
} sol_lucache_entry;

typedef struct sol_lucache {
  diag *d;
  long n;
  long *colptr, *rowind; /* the circuit's pattern (not owned) */
  klu_l_symbolic *sym;
  klu_l_common common;
  sol_lucache_entry *ent;
  int cap;      /* entries */
  int *bucket;  /* size nbucket, head entry or -1 */
  int nbucket;
  int nused;
  size_t bytes, budget;
  long tick;
  long hits, misses, evictions, singular;
  long refactors; /* misses served by refactoring an evicted entry */
} sol_lucache;

/* budget: bytes of factorizations kept at most (least recently used go). */
int sol_lucache_init(sol_lucache *c, ckt *k, size_t budget);
void sol_lucache_free(sol_lucache *c);
/* The factorization stored under key, or NULL (a miss). */
klu_l_numeric *sol_lucache_find(sol_lucache *c, sol_key key);
/* values (CSC, the circuit's pattern) factored fresh and stored under key.
 * NULL if singular (c->common.status says so) or out of memory. */
klu_l_numeric *sol_lucache_put(sol_lucache *c, sol_key key, const double *values);
int sol_lucache_solve(sol_lucache *c, klu_l_numeric *num, double *b);

#endif
