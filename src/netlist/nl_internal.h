/* nl_internal.h — private types shared by the netlist front end files.
 *
 * The front end works in three stages, each with its own file:
 *   nl_lex.c     physical lines -> raw cards (comments, continuation, tokens)
 *   nl_parse.c   raw cards of every file (.include/.lib expanded) -> a tree of
 *                subcircuit definitions whose bodies are raw cards
 *   nl_flatten.c the tree -> the flat nl_deck (params, models, instances)
 * Raw tokens keep what the public nl_tok cannot: unevaluated {expressions} and
 * words that start like a number but are not one (legal as node names, an
 * error as values), so that the decision is made where the meaning is known.
 */
#ifndef IPSIM_NL_INTERNAL_H
#define IPSIM_NL_INTERNAL_H

#include <stddef.h>

#include "nl.h"

typedef enum nl_rkind {
  RT_WORD,
  RT_NUMBER,
  RT_BADNUM, /* starts like a number, is not one: err = -1 malformed, -2 range */
  RT_LPAREN,
  RT_RPAREN,
  RT_EQUALS,
  RT_COMMA,
  RT_EXPR    /* {expr} or 'expr': text is the expression, loc is the brace */
} nl_rkind;

typedef struct nl_rtok {
  nl_rkind kind;
  int err;
  double num;
  char *text;
  nl_loc loc;
} nl_rtok;

typedef struct nl_rcard {
  int ntok, cap;
  nl_rtok *tok;
  char *rawargs; /* .include/.lib: rest of the line as written (file names keep case) */
} nl_rcard;

typedef struct nl_rlist {
  int n, cap;
  nl_rcard *v;
} nl_rlist;

/* One `key=value` of .param, a .subckt header or an X card; val points into
 * the raw card that owns the tokens. */
typedef struct nl_kv {
  const char *key;
  const nl_rtok *val;
  int nval;
  nl_loc loc;
} nl_kv;

typedef struct nl_sub nl_sub;
struct nl_sub {
  const char *name; /* NULL for the top level */
  nl_loc loc;
  int nports;
  const char **ports;
  int nparams;
  nl_kv *params;
  int nitems;
  const nl_rcard **items; /* element cards and directives, in order */
  int nsubs;
  nl_sub **subs;          /* definitions local to this one */
  nl_sub *parent;
};

/* State of one nl_read_* call. */
typedef struct nl_reader {
  nl_deck *deck;
  diag *d;
  const nl_options *opt;
  int max_depth;
  int depth;
  int nstack, capstack;
  char **stack; /* canonical path|section of the files being read */
} nl_reader;

/* --- nl_deck.c: allocation helpers */
int nl_grow(void **p, int *cap, int need, size_t elt);
char *nl_strdup(const char *s);
char *nl_strndup(const char *s, size_t n);
char *nl_concat(const char *a, const char *b);
const char *nl_intern_file(nl_deck *deck, const char *name);
void nl_rlist_free(nl_rlist *l);
void nl_rcard_free(nl_rcard *c);
/* diag_error with Lua-style " near 'tok'" appended when near is not NULL */
int nl_err(diag *d, const nl_loc *loc, const char *near, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* --- nl_number.c */
/* Scan an unsigned number with suffix at s (letters after it are the suffix
 * and unit).  Returns the length consumed, 0 if s does not start with one;
 * *range is set when the value overflows. */
size_t nl_scan_number(const char *s, double *out, int *range);
/* A whole token: 0 ok, -1 not a number, -2 out of range. */
int nl_number_token(const char *text, double *out);
int nl_starts_number(const char *s);

/* --- nl_lex.c */
/* Split text into raw cards; has_title: the first line is the deck title. */
int nl_lex_text(nl_reader *r, const char *text, const char *file, int has_title,
                nl_rlist *out);

/* --- nl_expr.c */
typedef int (*nl_lookup_fn)(void *ctx, const char *name, double *out);
/* Evaluate text.  Column of text[i] is col0+i when exact, else base->col. */
int nl_eval(const char *text, const nl_loc *base, int col0, int exact, nl_lookup_fn look,
            void *ctx, diag *d, double *out);
/* The same with the deck's .func definitions callable. */
int nl_eval_fn(const char *text, const nl_loc *base, int col0, int exact, nl_lookup_fn look,
               void *ctx, const nl_func *funcs, int nfuncs, diag *d, double *out);

/* --- nl_parse.c */
int nl_read_source(nl_reader *r, const char *path, const char *section, const nl_loc *at,
                   int top, const char *text, nl_rlist *out);
nl_sub *nl_build_tree(nl_reader *r, const nl_rlist *cards);
void nl_sub_free(nl_sub *s);
/* Parse `k=v k=v ...` from tok[from..ntok) (value: tokens up to the next `word =`). */
int nl_parse_kvs(diag *d, const nl_rtok *tok, int ntok, int from, nl_kv **out, int *nout);
int nl_is_dot(const nl_rcard *c, const char *name);

/* --- nl_flatten.c */
int nl_flatten(nl_reader *r, const nl_sub *top);

#endif
