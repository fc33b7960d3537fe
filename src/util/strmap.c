/* strmap.c — see strmap.h. */
#include "strmap.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint32_t hash(const char *s) {
  uint32_t h = 2166136261u;
  for (; *s; s++) h = (h ^ (unsigned char)*s) * 16777619u;
  return h;
}

int strmap_get(const strmap *m, const char *key) {
  if (!m->cap) return -1;
  for (uint32_t i = hash(key) & (uint32_t)(m->cap - 1);; i = (i + 1) & (uint32_t)(m->cap - 1)) {
    if (!m->keys[i]) return -1;
    if (!strcmp(m->keys[i], key)) return m->vals[i];
  }
}

static int grow(strmap *m) {
  int nc = m->cap ? 2 * m->cap : 64;
  const char **k = calloc((size_t)nc, sizeof *k);
  int *v = malloc((size_t)nc * sizeof *v);
  if (!k || !v) {
    free(k);
    free(v);
    return -1;
  }
  for (int j = 0; j < m->cap; j++)
    if (m->keys[j]) {
      uint32_t i = hash(m->keys[j]) & (uint32_t)(nc - 1);
      while (k[i]) i = (i + 1) & (uint32_t)(nc - 1);
      k[i] = m->keys[j];
      v[i] = m->vals[j];
    }
  free(m->keys);
  free(m->vals);
  m->keys = k;
  m->vals = v;
  m->cap = nc;
  return 0;
}

int strmap_put(strmap *m, const char *key, int val) {
  if (2 * (m->n + 1) > m->cap && grow(m)) return -1; /* load factor <= 1/2 */
  uint32_t i = hash(key) & (uint32_t)(m->cap - 1);
  while (m->keys[i] && strcmp(m->keys[i], key)) i = (i + 1) & (uint32_t)(m->cap - 1);
  if (!m->keys[i]) m->n++;
  m->keys[i] = key;
  m->vals[i] = val;
  return 0;
}

void strmap_free(strmap *m) {
  free(m->keys);
  free(m->vals);
  memset(m, 0, sizeof *m);
}
