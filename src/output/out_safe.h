/* out_safe.h — the rawfile's crash-safe commit (out_safe.c): PATH is a valid
 * rawfile at every instant, its point count always equal to the points on
 * disk.  Used by out.c only. */
#ifndef IPSIM_OUT_SAFE_H
#define IPSIM_OUT_SAFE_H

#include <stddef.h>

#include "out.h"

typedef struct out_safe out_safe;

/* Create PATH (and its twin PATH.part when PATH is or will be a regular file)
 * holding the header hdr[0..nhdr); npoints_pos is the offset of the padded
 * count field in it.  NULL with errno set on failure. */
out_safe *out_safe_open(const char *path, const char *hdr, size_t nhdr, long npoints_pos);
/* Append buf[0..n), nends whole points
 * ending at offsets ends[0..nends) of buf, and make PATH say npoints (the
 * total).  0 ok; -1 with errno, e.g. ENOSPC, when the points that fitted
 * were kept and counted and the rest is lost.  sync: fdatasync before the
 * switch, so that a power loss cannot leave a count without its data. */
int out_safe_commit(out_safe *s, const char *buf, size_t n, long npoints, const size_t *ends,
                    long nends, int sync);
/* Remove the twin and close.  The last commit is what PATH holds. */
int out_safe_close(out_safe *s);

#endif
