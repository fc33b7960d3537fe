/* nl_lex.c — physical lines to raw cards: title, comments, `+` continuation,
 * .control lines (kept as text for the analysis layer), .title, .end, and tokens with the line/column they were written at.
 *
 * .control blocks are set aside line by line *before* tokenizing because they
 * hold ngspice script text that is not SPICE syntax (unbalanced quotes etc.).
 */
#include <ctype.h>
#include <stdlib.h>
#include <string.h>

#include "nl_internal.h"

/* ngspice: ';' always starts a comment, '$' only at the start or after blanks */
static void strip_comment(char *s) {
  for (char *p = s; *p; p++) {
    if (*p == ';' || (*p == '$' && (p == s || p[-1] == ' ' || p[-1] == '\t'))) {
      *p = 0;
      return;
    }
  }
}

static int is_sep(int c) {
  return c == 0 || c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v' ||
         c == '(' || c == ')' || c == '=' || c == ',' || c == '{' || c == '}' ||
         c == '\'' || c == '"';
}

static void lower(char *s) {
  for (; *s; s++) *s = (char)tolower((unsigned char)*s);
}

static int push_tok(nl_reader *r, nl_rcard *c, nl_rkind k, char *text, nl_loc loc) {
  if (!text || nl_grow((void **)&c->tok, &c->cap, c->ntok + 1, sizeof *c->tok)) {
    free(text);
    return diag_error(r->d, &loc, "out of memory");
  }
  nl_rtok *t = &c->tok[c->ntok++];
  memset(t, 0, sizeof *t);
  t->kind = k;
  t->text = text;
  t->loc = loc;
  if (k == RT_WORD && nl_starts_number(text)) {
    int rc = nl_number_token(text, &t->num);
    t->kind = rc == 0 ? RT_NUMBER : RT_BADNUM;
    t->err = rc;
  }
  return 0;
}

/* Tokenize s (one physical line, comment already cut) onto card c; col0 is the
 * column of s[0].  max: stop after that many tokens (-1 = all). */
static int tokenize(nl_reader *r, const char *s, int col0, nl_loc base, nl_rcard *c,
                    int max) {
  size_t i = 0;
  int count = 0;
  while (s[i] && (max < 0 || count < max)) {
    int ch = (unsigned char)s[i];
    nl_loc loc = base;
    loc.col = col0 + (int)i;
    if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\f' || ch == '\v') {
      i++;
      continue;
    }
    count++;
    if (ch == '(' || ch == ')' || ch == '=' || ch == ',') {
      nl_rkind k = ch == '(' ? RT_LPAREN : ch == ')' ? RT_RPAREN : ch == '=' ? RT_EQUALS
                                                                            : RT_COMMA;
      if (push_tok(r, c, k, nl_strndup(s + i, 1), loc)) return -1;
      i++;
    } else if (ch == '{' || ch == '\'') {
      size_t j = i + 1;
      int depth = 1;
      for (; s[j]; j++) {
        if (ch == '\'') {
          if (s[j] == '\'') break;
        } else if (s[j] == '{') {
          depth++;
        } else if (s[j] == '}' && --depth == 0) {
          break;
        }
      }
      if (!s[j])
        return nl_err(r->d, &loc, s + i, ch == '{' ? "unbalanced '{'" : "unterminated quote");
      char *t = nl_strndup(s + i + 1, j - i - 1);
      if (t) lower(t);
      if (push_tok(r, c, RT_EXPR, t, loc)) return -1;
      i = j + 1;
    } else if (ch == '}') {
      return nl_err(r->d, &loc, "}", "unexpected '}'");
    } else if (ch == '"') {
      /* a string (file name of a source, ...): kept as one word, case kept */
      size_t j = i + 1;
      while (s[j] && s[j] != '"') j++;
      if (!s[j]) return nl_err(r->d, &loc, s + i, "unterminated string");
      if (push_tok(r, c, RT_WORD, nl_strndup(s + i + 1, j - i - 1), loc)) return -1;
      i = j + 1;
    } else {
      size_t j = i;
      while (!is_sep((unsigned char)s[j])) j++;
      char *t = nl_strndup(s + i, j - i);
      if (t) lower(t);
      if (push_tok(r, c, RT_WORD, t, loc)) return -1;
      i = j;
    }
  }
  return 0;
}

/* A .control line for the deck: lower-cased outside double quotes (file
 * names and echo text keep their case inside quotes), trailing blanks cut. */
static int keep_control_line(nl_reader *r, const char *s, nl_loc loc) {
  nl_deck *dk = r->deck;
  nl_ctl_line *v = realloc(dk->ctl, (size_t)(dk->nctl + 1) * sizeof *v);
  if (!v) return diag_error(r->d, &loc, "out of memory");
  dk->ctl = v;
  char *t = nl_strdup(s);
  if (!t) return diag_error(r->d, &loc, "out of memory");
  int q = 0;
  for (char *p = t; *p; p++) {
    if (*p == '"') q = !q;
    else if (!q) *p = (char)tolower((unsigned char)*p);
  }
  size_t n = strlen(t);
  while (n && isspace((unsigned char)t[n - 1])) t[--n] = 0;
  dk->ctl[dk->nctl].text = t;
  dk->ctl[dk->nctl++].loc = loc;
  return 0;
}

/* ngspice replaces a line that starts with one of these by a comment (with
 * a warning): a stray ':' left from an editor is common in published decks. */
static int unusual_lead(int c) { return c && strchr("=[]?()&%\"!:,", c) != NULL; }

/* First word of s lower-cased into w (truncated), for line-level decisions. */
static void first_word(const char *s, char *w, size_t n) {
  size_t k = 0;
  while (*s && !isspace((unsigned char)*s) && k + 1 < n) w[k++] = (char)tolower((unsigned char)*s++);
  w[k] = 0;
}

int nl_lex_text(nl_reader *r, const char *text, const char *file, int has_title,
                nl_rlist *out) {
  const char *p = text;
  int lineno = 0, in_control = 0, first = out->n;
  char *buf = NULL;
  size_t bufcap = 0;
  int rc = 0;
  while (*p && rc == 0) {
    const char *eol = strchr(p, '\n');
    size_t len = eol ? (size_t)(eol - p) : strlen(p);
    lineno++;
    if (len + 1 > bufcap) {
      char *nb = realloc(buf, len + 1);
      if (!nb) {
        rc = diag_error(r->d, NULL, "out of memory");
        break;
      }
      buf = nb;
      bufcap = len + 1;
    }
    memcpy(buf, p, len);
    buf[len] = 0;
    p = eol ? eol + 1 : p + len;
    if (len && buf[len - 1] == '\r') buf[--len] = 0;
    if (lineno == 1 && has_title) {
      free(r->deck->title);
      r->deck->title = nl_strdup(buf);
      continue;
    }
    char *s = buf;
    while (*s == ' ' || *s == '\t') s++;
    int col0 = (int)(s - buf) + 1;
    char w[16];
    first_word(s, w, sizeof w);
    nl_loc loc = {file, lineno, col0};
    if (in_control) {
      if (strcmp(w, ".endc") == 0) {
        in_control = 0;
        continue;
      }
      if (*s == '*' || *s == '#' || *s == 0) continue;
      strip_comment(s);
      if (*s) rc = keep_control_line(r, s, loc);
      continue;
    }
    if (*s == '*' || *s == 0) continue;
    strip_comment(s);
    first_word(s, w, sizeof w);
    if (*s == 0) continue;
    if (unusual_lead((unsigned char)*s)) {
      diag_warn(r->d, &loc, "line starts with '%c': treated as a comment, as ngspice does", *s);
      continue;
    }
    if (strcmp(w, ".control") == 0) {
      in_control = 1;
      continue;
    }
    if (strcmp(w, ".title") == 0) { /* KiCad exports: the title as a card */
      const char *t = s + 6;
      while (*t == ' ' || *t == '\t') t++;
      free(r->deck->title);
      r->deck->title = nl_strdup(t);
      if (!r->deck->title) rc = diag_error(r->d, &loc, "out of memory");
      continue;
    }
    if (strcmp(w, ".endc") == 0) continue;
    if (strcmp(w, ".end") == 0) break; /* the rest of the file is not read */
    if (*s == '+') {
      if (out->n == first) {
        rc = nl_err(r->d, &loc, "+", "continuation line without a card before it");
        break;
      }
      rc = tokenize(r, s + 1, col0 + 1, loc, &out->v[out->n - 1], -1);
      continue;
    }
    if (nl_grow((void **)&out->v, &out->cap, out->n + 1, sizeof *out->v)) {
      rc = diag_error(r->d, &loc, "out of memory");
      break;
    }
    nl_rcard *c = &out->v[out->n++];
    memset(c, 0, sizeof *c);
    if (strcmp(w, ".include") == 0 || strcmp(w, ".inc") == 0 || strcmp(w, ".lib") == 0) {
      /* file names keep their case and may hold any character: keep the text */
      rc = tokenize(r, s, col0, loc, c, 1);
      size_t wl = strlen(w);
      while (s[wl] && !isspace((unsigned char)s[wl])) wl++;
      c->rawargs = nl_strdup(s + wl);
      if (!c->rawargs && rc == 0) rc = diag_error(r->d, &loc, "out of memory");
    } else {
      rc = tokenize(r, s, col0, loc, c, -1);
    }
  }
  /* a .control block left open runs to the end of the file, as in ngspice */
  free(buf);
  return rc;
}
