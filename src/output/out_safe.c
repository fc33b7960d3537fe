/* out_safe.c — a rawfile that is valid on disk at every instant, even when
 * the process is killed (SIGKILL, a crash) in the middle of a write.
 *
 * Why two files: ngspice 39 reads exactly "No. Points:" points after
 * "Binary:" and refuses the whole file both when the data ends early ("bad
 * rawfile ... load aborted") and when anything but NUL-led lines follows the
 * counted points ("strange line in rawfile").  The count sits in the header
 * and the new points at the end, so no order of the two writes keeps one file
 * valid in between (checked with ngspice 39: count 100 of 10001 points on
 * disk and a file cut 5 bytes into a point are both refused; ngspice 39 also
 * ignores a var line's dims= option, so the count cannot be narrowed there).
 *
 * So the visible file is never written to.  Its twin, PATH.part in the same
 * directory, is brought up to date (the points the visible file got at the
 * last commit, then the new ones), gets its count patched (and is
 * fdatasync'ed at the once-a-second commits, for power loss),
 * and the two names are swapped by one renameat2(RENAME_EXCHANGE), which is
 * atomic: PATH names either the old complete file or the new complete one.
 * After a kill PATH holds every committed point (out_flush() commits about
 * once a second) and PATH.part is left over; a clean close removes it.
 *
 * Where the exchange cannot work (PATH is a device such as /dev/null, or a
 * filesystem without RENAME_EXCHANGE) the writer falls back to one file:
 * points appended, then the count patched, which leaves a short window in
 * which a kill leaves a file whose count trails its data.
 *
 * Disk full (or a file size limit): the twin is deleted (freeing its blocks)
 * and the pending points are appended to the visible file directly; the
 * whole points that fit are counted and a torn last one is cut off, so what
 * was computed is kept as far as the disk holds it.
 */
#define _GNU_SOURCE /* renameat2 */
#include "out_safe.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct out_safe {
  int fd_vis, fd_hid; /* the file PATH names now, and its twin (or -1) */
  char *path, *part;  /* PATH (a symlink resolved) and PATH.part */
  long npoints_pos;   /* offset of the padded count field */
  off_t vis_end;      /* bytes in the visible file */
  char *prev;         /* bytes the visible file has and the twin lacks */
  size_t nprev, maxprev;
};

/* pwrite all of buf at off; -1 with errno on failure (a short write is
 * retried, so ENOSPC comes back as an error, not as a silent short file). */
static int put_all(int fd, const void *buf, size_t n, off_t off) {
  const char *p = buf;
  while (n > 0) {
    ssize_t k = pwrite(fd, p, n, off);
    if (k < 0) {
      if (errno == EINTR) continue;
      return -1;
    }
    if (k == 0) {
      errno = ENOSPC;
      return -1;
    }
    p += k, n -= (size_t)k, off += k;
  }
  return 0;
}

static int put_count(int fd, long pos, long npoints) {
  char f[OUT_RAW_NPOINTS_WIDTH + 1];
  snprintf(f, sizeof f, "%-*ld", OUT_RAW_NPOINTS_WIDTH, npoints);
  return put_all(fd, f, OUT_RAW_NPOINTS_WIDTH, pos);
}

static int exchange(const out_safe *s) {
  return renameat2(AT_FDCWD, s->part, AT_FDCWD, s->path, RENAME_EXCHANGE);
}

static void drop_twin(out_safe *s) {
  if (s->fd_hid < 0) return;
  close(s->fd_hid);
  unlink(s->part);
  s->fd_hid = -1;
  free(s->prev);
  s->prev = NULL;
  s->nprev = s->maxprev = 0;
}

out_safe *out_safe_open(const char *path, const char *hdr, size_t nhdr, long npoints_pos) {
  out_safe *s = calloc(1, sizeof *s);
  if (!s) return NULL;
  s->fd_vis = s->fd_hid = -1;
  s->npoints_pos = npoints_pos;
  /* A symlink is followed: the exchange would otherwise swap the link
   * itself away and delete it at close. */
  struct stat st;
  int regular = 1;
  if (lstat(path, &st) == 0) {
    if (S_ISLNK(st.st_mode)) {
      s->path = realpath(path, NULL);
      if (!s->path || stat(s->path, &st) != 0 || !S_ISREG(st.st_mode)) regular = 0;
    } else if (!S_ISREG(st.st_mode)) regular = 0;
  }
  if (!s->path) s->path = strdup(path);
  if (!s->path) goto fail;
  size_t np = strlen(s->path);
  s->part = malloc(np + 6);
  if (!s->part) goto fail;
  memcpy(s->part, s->path, np);
  memcpy(s->part + np, ".part", 6);
  /* The header goes in under the twin's name and is renamed into place, so
   * that PATH is never an empty or half-written file either.  A directory
   * where PATH may be written but no file created: one file, as before. */
  if (regular) {
    s->fd_vis = open(s->part, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (s->fd_vis < 0) regular = 0;
  }
  if (!regular) {
    s->fd_vis = open(s->path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (s->fd_vis < 0) goto fail;
    /* A pipe: no count to patch on a stream, so refuse ("must be a seekable
     * file"); /dev/null and the like are fine. */
    if (lseek(s->fd_vis, 0, SEEK_END) < 0) goto fail;
    if (put_all(s->fd_vis, hdr, nhdr, 0) < 0) goto fail;
    s->vis_end = (off_t)nhdr;
    return s;
  }
  if (put_all(s->fd_vis, hdr, nhdr, 0) < 0 || rename(s->part, s->path) != 0) {
    int e = errno;
    unlink(s->part);
    errno = e;
    goto fail;
  }
  s->vis_end = (off_t)nhdr;
  s->fd_hid = open(s->part, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (s->fd_hid < 0 || put_all(s->fd_hid, hdr, nhdr, 0) < 0) {
    drop_twin(s); /* single-file mode rather than no output */
    return s;
  }
  /* Both hold the same header, so one trial exchange is harmless and tells
   * whether this filesystem can do it. */
  if (exchange(s) != 0) {
    drop_twin(s);
    return s;
  }
  int t = s->fd_vis;
  s->fd_vis = s->fd_hid;
  s->fd_hid = t;
  return s;
fail:;
  int e = errno;
  if (s->fd_vis >= 0) close(s->fd_vis);
  drop_twin(s);
  free(s->path);
  free(s->part);
  free(s);
  errno = e;
  return NULL;
}

/* The fallback and the disk-full path: append to the visible file, count.
 * When only part of the chunk goes in (a full disk, a file size limit), the
 * whole points that made it are kept and counted and the torn one is cut off
 * again (a partial point behind the counted ones would make ngspice refuse
 * the file; shrinking needs no space). */
static int commit_direct(out_safe *s, const char *buf, size_t n, long npoints,
                         const size_t *ends, long nends) {
  size_t done = 0;
  int rc = 0, e = 0;
  while (done < n) {
    ssize_t k = pwrite(s->fd_vis, buf + done, n - done, s->vis_end + (off_t)done);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      e = k < 0 ? errno : ENOSPC;
      rc = -1;
      break;
    }
    done += (size_t)k;
  }
  long kept = nends;
  if (rc < 0) {
    kept = 0;
    while (kept < nends && ends[kept] <= done) kept++;
    size_t keep = kept > 0 ? ends[kept - 1] : 0;
    if (ftruncate(s->fd_vis, s->vis_end + (off_t)keep) != 0) { /* a device */
    }
    done = keep;
  }
  s->vis_end += (off_t)done;
  if (kept > 0 && put_count(s->fd_vis, s->npoints_pos, npoints - (nends - kept)) < 0 && rc == 0) {
    e = errno;
    rc = -1;
  }
  if (rc < 0) errno = e;
  return rc;
}

int out_safe_commit(out_safe *s, const char *buf, size_t n, long npoints, const size_t *ends,
                    long nends, int sync) {
  if (s->fd_hid < 0) return commit_direct(s, buf, n, npoints, ends, nends);
  /* the copy the twin will need after the exchange, made first so that
   * running out of memory changes nothing on disk */
  if (n > s->maxprev) {
    char *p = realloc(s->prev, n);
    if (!p) return -1;
    s->prev = p;
    s->maxprev = n;
  }
  off_t hid_end = s->vis_end - (off_t)s->nprev;
  int rc = put_all(s->fd_hid, s->prev, s->nprev, hid_end);
  if (rc == 0) rc = put_all(s->fd_hid, buf, n, s->vis_end);
  if (rc == 0) rc = put_count(s->fd_hid, s->npoints_pos, npoints);
  /* Power loss: the exchange must not reach the disk before the data.  The
   * caller asks for this at its once-a-second commits, not at the last one
   * (a clean exit is no worse off than any program's output) nor at the
   * size-triggered ones of a fast run, where it would double the wall time
   * (rail.cir, 9.4 MB in 0.5 s: 0.35 s more). */
  if (rc == 0 && sync) rc = fdatasync(s->fd_hid);
  if (rc == 0) rc = exchange(s);
  if (rc != 0) {
    /* From here on one file: the twin's blocks are free again, so on a full
     * disk the pending points (or as many as fit) still go in. */
    int e = errno;
    drop_twin(s);
    rc = commit_direct(s, buf, n, npoints, ends, nends);
    if (rc == 0) errno = e; /* report the first failure all the same */
    return -1;
  }
  int t = s->fd_vis;
  s->fd_vis = s->fd_hid;
  s->fd_hid = t;
  s->vis_end += (off_t)n;
  if (n) memcpy(s->prev, buf, n);
  s->nprev = n;
  return 0;
}

int out_safe_close(out_safe *s) {
  if (!s) return 0;
  int rc = 0;
  drop_twin(s);
  if (close(s->fd_vis) != 0) rc = -1;
  free(s->path);
  free(s->part);
  free(s);
  return rc;
}
