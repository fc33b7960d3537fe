/* nl_parse.c — files to a tree: .include/.lib expansion, then .subckt/.ends
 * structure (definitions may nest and may come after their use, so bodies
 * are kept as raw cards and evaluated only by the flattener).
 *
 * Include recursion is caught by a stack of canonical paths (plus the .lib
 * section, because a library legitimately includes another section of itself).
 */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "nl_internal.h"

int nl_is_dot(const nl_rcard *c, const char *name) {
  return c->ntok > 0 && c->tok[0].kind == RT_WORD && c->tok[0].text[0] == '.' &&
         strcmp(c->tok[0].text + 1, name) == 0;
}

/* Read a whole deck file.  An include must be a regular file: /dev/zero or
 * /dev/urandom would be read until memory runs out, a FIFO or a terminal
 * would block.  (The top deck may also be a pipe, `ipsim <(gen)`.)  At most
 * `limit` bytes are read, so a runaway generated file is refused by name
 * rather than by the kernel's OOM killer.  O_NONBLOCK only for the open, so
 * that opening a FIFO does not wait for a writer before it is refused. */
static char *slurp(const char *path, int include, size_t limit, const char **why, int *err) {
  *why = NULL;
  int fd = open(path, O_RDONLY | O_CLOEXEC | (include ? O_NONBLOCK : 0));
  if (fd < 0) {
    *err = errno;
    return NULL;
  }
  struct stat st;
  if (fstat(fd, &st) != 0 || (include && !S_ISREG(st.st_mode)) || S_ISDIR(st.st_mode)) {
    *err = 0;
    *why = S_ISDIR(st.st_mode) ? "is a directory" : "is not a regular file";
    close(fd);
    return NULL;
  }
  if (include) fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  FILE *f = fdopen(fd, "rb");
  if (!f) {
    *err = errno;
    close(fd);
    return NULL;
  }
  size_t cap = 1 << 14, n = 0;
  char *buf = malloc(cap);
  while (buf) {
    size_t k = fread(buf + n, 1, cap - n - 1, f);
    n += k;
    if (n > limit) {
      *why = "is larger than the netlist limit";
      break;
    }
    if (n + 1 < cap) break;
    char *nb = realloc(buf, cap * 2);
    if (!nb) {
      free(buf);
      buf = NULL;
      break;
    }
    buf = nb;
    cap *= 2;
  }
  *err = *why ? 0 : ferror(f) ? EIO : buf ? 0 : ENOMEM;
  fclose(f);
  if (*err || *why) {
    free(buf);
    return NULL;
  }
  buf[n] = 0;
  /* A UTF-8 byte-order mark (editors on Windows write one) is not text;
   * in an included file it would be glued to the first card's name. */
  if ((unsigned char)buf[0] == 0xEF && (unsigned char)buf[1] == 0xBB &&
      (unsigned char)buf[2] == 0xBF)
    memmove(buf, buf + 3, n - 2);
  return buf;
}

/* Next argument of an .include/.lib line: quoted or up to a blank. */
static char *next_arg(const char **sp) {
  const char *s = *sp;
  while (isspace((unsigned char)*s)) s++;
  if (!*s) return NULL;
  const char *b = s, *e;
  if (*s == '"' || *s == '\'') {
    char q = *s++;
    b = s;
    while (*s && *s != q) s++;
    e = s;
    if (*s) s++;
  } else {
    while (*s && !isspace((unsigned char)*s)) s++;
    e = s;
  }
  *sp = s;
  return nl_strndup(b, (size_t)(e - b));
}

/* Resolve name relative to the directory of file (cwd when dir_of is NULL). */
static char *resolve(const char *dir_of, const char *name) {
  if (name[0] == '/' || !dir_of) return nl_strdup(name);
  const char *slash = strrchr(dir_of, '/');
  if (!slash) return nl_strdup(name);
  size_t n = (size_t)(slash - dir_of) + 1;
  char *r = malloc(n + strlen(name) + 1);
  if (!r) return NULL;
  memcpy(r, dir_of, n);
  strcpy(r + n, name);
  return r;
}

static void lower(char *s) {
  for (; s && *s; s++) *s = (char)tolower((unsigned char)*s);
}

/* stat, not fopen: opening a FIFO would wait for a writer (slurp then
 * refuses what is not a regular file, by name). */
static int file_exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}

/* Handle one .include/.lib card of file `path`; *marker gets a section name
 * when the card is a `.lib name` section start instead of an inclusion. */
static int include_card(nl_reader *r, const nl_rcard *c, const char *dir_of, nl_rlist *out,
                        char **marker) {
  const nl_loc *at = &c->tok[0].loc;
  const char *s = c->rawargs ? c->rawargs : "";
  int islib = nl_is_dot(c, "lib");
  char *a1 = next_arg(&s), *a2 = next_arg(&s);
  int rc = 0;
  *marker = NULL;
  if (!a1) {
    rc = nl_err(r->d, at, c->tok[0].text, "missing file name");
  } else if (islib && !a2) {
    char *p = resolve(dir_of, a1);
    if (p && file_exists(p)) {
      rc = nl_read_source(r, p, NULL, at, 0, NULL, out); /* LTspice-style `.lib file` */
    } else {
      lower(a1);
      *marker = a1;
      a1 = NULL;
    }
    free(p);
  } else {
    char *p = resolve(dir_of, a1);
    if (!p) rc = diag_error(r->d, at, "out of memory");
    lower(a2);
    if (p) rc = nl_read_source(r, p, islib ? a2 : NULL, at, 0, NULL, out);
    free(p);
  }
  free(a1);
  free(a2);
  return rc;
}

static int lex_and_expand(nl_reader *r, const char *path, const char *section,
                          const nl_loc *at, int top, const char *text, const char *dir_of,
                          nl_rlist *out) {
  nl_rlist local = {0};
  const char *file = nl_intern_file(r->deck, path);
  if (!file) return diag_error(r->d, at, "out of memory");
  int rc = nl_lex_text(r, text, file, top, &local);
  /* in_sec: inside the wanted section of a library; skip: inside another section */
  int in_sec = 0, found = 0, skip = 0;
  for (int i = 0; i < local.n && rc == 0; i++) {
    nl_rcard *c = &local.v[i];
    int active = section ? in_sec : !skip;
    if (nl_is_dot(c, "endl")) {
      if (section) in_sec = 0;
      skip = 0;
      continue;
    }
    if (nl_is_dot(c, "include") || nl_is_dot(c, "inc") || nl_is_dot(c, "lib")) {
      if (!active && !nl_is_dot(c, "lib")) continue;
      if (!active) {
        /* only section starts matter while skipping */
        const char *s = c->rawargs ? c->rawargs : "";
        char *a1 = next_arg(&s), *a2 = next_arg(&s);
        if (a1 && !a2 && section) {
          lower(a1);
          if (strcmp(a1, section) == 0) in_sec = found = 1;
        }
        free(a1);
        free(a2);
        continue;
      }
      char *marker = NULL;
      rc = include_card(r, c, dir_of, out, &marker);
      if (marker) {
        /* a section start met while reading: another section is not included */
        if (!section) skip = 1;
        else if (strcmp(marker, section) != 0) in_sec = 0;
      }
      free(marker);
      continue;
    }
    if (!active) continue;
    if (nl_grow((void **)&out->v, &out->cap, out->n + 1, sizeof *out->v)) {
      rc = diag_error(r->d, at, "out of memory");
      break;
    }
    out->v[out->n++] = *c;
    memset(c, 0, sizeof *c);
  }
  if (rc == 0 && section && !found)
    rc = nl_err(r->d, at, section, "section '%s' not found in '%s'", section, path);
  nl_rlist_free(&local);
  return rc;
}

int nl_read_source(nl_reader *r, const char *path, const char *section, const nl_loc *at,
                   int top, const char *text, nl_rlist *out) {
  if (r->depth > r->max_depth) /* depth counts the top file: max levels of .include below it */
    return nl_err(r->d, at, path, "include nesting deeper than %d (recursive .include?)",
                  r->max_depth);
  int err = 0;
  char *buf = NULL;
  if (!text) {
    const char *why = NULL;
    size_t limit = r->opt->max_file_bytes > 0 ? r->opt->max_file_bytes : NL_MAX_FILE_BYTES;
    buf = slurp(path, at != NULL, limit, &why, &err);
    if (!buf && why && strcmp(why, "is larger than the netlist limit") == 0)
      return nl_err(r->d, at, NULL, "'%s' is larger than %zu bytes: refusing to read it as a netlist",
                    path, limit);
    if (!buf && why) return nl_err(r->d, at, NULL, "'%s' %s: refusing to read it as a netlist", path, why);
    if (!buf) {
      if (at) return nl_err(r->d, at, NULL, "cannot open include file '%s': %s", path, strerror(err));
      return diag_error(r->d, NULL, "cannot open '%s': %s", path, strerror(err));
    }
  } else if (top && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
             (unsigned char)text[2] == 0xBF) {
    text += 3; /* a string deck led by a byte-order mark: as a file */
  }
  /* identity of a file is its device and inode: "a.cir" and "./a.cir" are one */
  char canon[64];
  const char *key = path;
  struct stat st;
  if (!text && stat(path, &st) == 0) {
    snprintf(canon, sizeof canon, "%llu:%llu", (unsigned long long)st.st_dev,
             (unsigned long long)st.st_ino);
    key = canon;
  }
  char *k1 = nl_concat(key, "|"), *k = k1 ? nl_concat(k1, section ? section : "") : NULL;
  free(k1);
  for (int i = 0; k && i < r->nstack; i++) {
    if (strcmp(r->stack[i], k) == 0) {
      free(k);
      free(buf);
      return nl_err(r->d, at, NULL, "recursive .include of '%s'", path);
    }
  }
  if (!k || nl_grow((void **)&r->stack, &r->capstack, r->nstack + 1, sizeof *r->stack)) {
    free(k);
    free(buf);
    return diag_error(r->d, at, "out of memory");
  }
  r->stack[r->nstack++] = k;
  r->depth++;
  int rc = lex_and_expand(r, path, section, at, top, text ? text : buf,
                          text ? NULL : path /* strings: relative to cwd */, out);
  r->depth--;
  free(r->stack[--r->nstack]);
  free(buf);
  return rc;
}

/* ---- tree of subcircuit definitions */

static int is_name(const nl_rtok *t) {
  return t->kind == RT_WORD || t->kind == RT_NUMBER || t->kind == RT_BADNUM;
}

static int parse_kvs(diag *d, const nl_rtok *tok, int ntok, int from, nl_kv **out,
                     int *nout) {
  int cap = 0;
  *out = NULL;
  *nout = 0;
  for (int i = from; i < ntok;) {
    if (tok[i].kind == RT_COMMA) {
      i++;
      continue;
    }
    if (tok[i].kind != RT_WORD || i + 1 >= ntok || tok[i + 1].kind != RT_EQUALS)
      return nl_err(d, &tok[i].loc, tok[i].text, "expected 'name=value'");
    const char *key = tok[i].text;
    if (strncmp(key, "params:", 7) == 0) key += 7;
    int j = i + 2, depth = 0;
    while (j < ntok) {
      if (depth == 0 && tok[j].kind == RT_COMMA) break;
      if (depth == 0 && tok[j].kind == RT_WORD && j + 1 < ntok && tok[j + 1].kind == RT_EQUALS)
        break;
      if (tok[j].kind == RT_LPAREN) depth++;
      if (tok[j].kind == RT_RPAREN) depth--;
      j++;
    }
    if (j == i + 2) return nl_err(d, &tok[i + 1].loc, key, "missing value for '%s'", key);
    if (nl_grow((void **)out, &cap, *nout + 1, sizeof **out)) return diag_error(d, NULL, "out of memory");
    nl_kv *kv = &(*out)[(*nout)++];
    kv->key = key;
    kv->val = &tok[i + 2];
    kv->nval = j - i - 2;
    kv->loc = tok[i].loc;
    i = j;
  }
  return 0;
}

int nl_parse_kvs(diag *d, const nl_rtok *tok, int ntok, int from, nl_kv **out, int *nout) {
  if (parse_kvs(d, tok, ntok, from, out, nout) == 0) return 0;
  free(*out);
  *out = NULL;
  *nout = 0;
  return -1;
}

void nl_sub_free(nl_sub *s) {
  if (!s) return;
  for (int i = 0; i < s->nsubs; i++) nl_sub_free(s->subs[i]);
  free(s->subs);
  free(s->items);
  free(s->ports);
  free(s->params);
  free(s);
}

static int add_item(nl_reader *r, nl_sub *s, const nl_rcard *c, int *cap) {
  if (nl_grow((void **)&s->items, cap, s->nitems + 1, sizeof *s->items))
    return diag_error(r->d, &c->tok[0].loc, "out of memory");
  s->items[s->nitems++] = c;
  return 0;
}

static nl_sub *new_sub(nl_reader *r, nl_sub *parent, const nl_rcard *c) {
  const nl_rtok *t = c->tok;
  if (c->ntok < 2 || !is_name(&t[1])) {
    nl_err(r->d, &t[0].loc, t[0].text, "missing subcircuit name");
    return NULL;
  }
  for (int i = 0; i < parent->nsubs; i++) {
    if (strcmp(parent->subs[i]->name, t[1].text) == 0) {
      const nl_loc *p = &parent->subs[i]->loc;
      nl_err(r->d, &t[1].loc, t[1].text, "duplicate subcircuit '%s' (first defined at %s:%d)",
             t[1].text, p->file, p->line);
      return NULL;
    }
  }
  nl_sub *s = calloc(1, sizeof *s);
  if (!s) return NULL;
  s->name = t[1].text;
  s->loc = t[0].loc;
  s->parent = parent;
  int j = 2, cap = 0;
  for (; j < c->ntok; j++) {
    if (!is_name(&t[j]) || (j + 1 < c->ntok && t[j + 1].kind == RT_EQUALS) ||
        strncmp(t[j].text, "params:", 7) == 0)
      break;
    if (nl_grow((void **)&s->ports, &cap, s->nports + 1, sizeof *s->ports)) goto fail;
    s->ports[s->nports++] = t[j].text;
  }
  if (j < c->ntok && strcmp(t[j].text, "params:") == 0) j++;
  if (nl_parse_kvs(r->d, t, c->ntok, j, &s->params, &s->nparams)) goto fail;
  cap = parent->nsubs; /* no capacity kept for subs: nl_grow reallocates each time */
  if (nl_grow((void **)&parent->subs, &cap, parent->nsubs + 1, sizeof *parent->subs)) goto fail;
  parent->subs[parent->nsubs++] = s;
  return s;
fail:
  nl_sub_free(s);
  return NULL;
}

nl_sub *nl_build_tree(nl_reader *r, const nl_rlist *cards) {
  nl_sub *root = calloc(1, sizeof *root), *cur = root;
  int *caps = NULL, ncaps = 0, capcaps = 0, rc = 0;
  if (!root) {
    diag_error(r->d, NULL, "out of memory");
    return NULL;
  }
  /* item capacities per open definition, innermost last */
  if (nl_grow((void **)&caps, &capcaps, 1, sizeof *caps)) rc = -1;
  else caps[ncaps++] = 0;
  for (int i = 0; i < cards->n && rc == 0; i++) {
    const nl_rcard *c = &cards->v[i];
    if (c->ntok == 0) continue;
    const nl_rtok *t0 = &c->tok[0];
    if (nl_is_dot(c, "subckt")) {
      if (ncaps > 200) { /* definition nesting is recursion when freeing and flattening */
        rc = nl_err(r->d, &t0->loc, t0->text, "subcircuit definitions nested deeper than 200");
        break;
      }
      nl_sub *s = new_sub(r, cur, c);
      if (!s || nl_grow((void **)&caps, &capcaps, ncaps + 1, sizeof *caps)) {
        rc = -1;
        break;
      }
      caps[ncaps++] = 0;
      cur = s;
    } else if (nl_is_dot(c, "ends")) {
      if (cur == root) {
        rc = nl_err(r->d, &t0->loc, t0->text, "'.ends' without '.subckt'");
      } else {
        /* ngspice closes the innermost definition whatever name follows .ends */
        if (c->ntok > 1 && strcmp(c->tok[1].text, cur->name) != 0)
          diag_warn(r->d, &c->tok[1].loc, "'.ends %s' does not match '.subckt %s': it closes "
                    "'%s', as in ngspice", c->tok[1].text, cur->name, cur->name);
        cur = cur->parent;
        ncaps--;
      }
    } else if (t0->kind == RT_WORD && (t0->text[0] == '.' || isalpha((unsigned char)t0->text[0]))) {
      rc = add_item(r, cur, c, &caps[ncaps - 1]);
    } else {
      rc = nl_err(r->d, &t0->loc, t0->text, "expected an element name or a directive");
    }
  }
  if (rc == 0 && cur != root)
    rc = nl_err(r->d, &cur->loc, ".subckt", "unterminated subcircuit '%s' (missing .ends)",
                cur->name);
  free(caps);
  if (rc != 0) {
    if (r->d->nerrors == 0) diag_error(r->d, NULL, "out of memory");
    nl_sub_free(root);
    return NULL;
  }
  return root;
}
