/* strmap.h — string -> int map (open addressing, FNV-1a), for the node and
 * element names of a circuit: building a 80,000-element deck was 28 s of
 * linear lookups.  Keys are not copied: they must outlive the map. */
#ifndef IPSIM_STRMAP_H
#define IPSIM_STRMAP_H

typedef struct strmap {
  int cap, n;        /* cap is a power of two, or 0 */
  const char **keys; /* cap slots, NULL = empty */
  int *vals;
} strmap;

/* The value for key, or -1. */
int strmap_get(const strmap *m, const char *key);
/* Insert or replace; 0 ok, -1 out of memory. */
int strmap_put(strmap *m, const char *key, int val);
void strmap_free(strmap *m);

#endif
