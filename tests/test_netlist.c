/* test_netlist.c — the netlist front end through its public API only:
 * numbers, tokens, expressions, .param scoping, subcircuit flattening, models,
 * .include/.lib, .control, and a corpus of malformed decks whose messages must
 * name the exact file:line:col.  Runs with working directory tests/.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "netlist/nl.h"

typedef struct tally {
  int pass, fail;
} tally;

#define CHECK(T, cond, ...)                                        \
  do {                                                             \
    if (cond) {                                                    \
      (T)->pass++;                                                 \
    } else {                                                       \
      (T)->fail++;                                                 \
      printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);      \
      printf(__VA_ARGS__);                                         \
      printf("\n");                                                \
    }                                                              \
  } while (0)

static int near_eq(double a, double b) { return fabs(a - b) <= 1e-12 * fmax(1.0, fabs(b)); }

static nl_deck *parse(const char *text, diag *d) {
  diag_init(d, NULL);
  return nl_read_string(text, "t.cir", NULL, d);
}

static const nl_card *card(const nl_deck *k, const char *name) {
  for (int i = 0; k && i < k->ncards; i++)
    if (strcmp(k->cards[i].name, name) == 0) return &k->cards[i];
  return NULL;
}

/* "a b 10k" rendering of a card's tokens, numbers as %g */
static const char *toks(const nl_card *c) {
  static char buf[512];
  buf[0] = 0;
  for (int i = 0; c && i < c->ntok; i++) {
    char one[64];
    if (c->tok[i].kind == NL_NUMBER) snprintf(one, sizeof one, "%s%g", i ? " " : "", c->tok[i].num);
    else snprintf(one, sizeof one, "%s%s", i ? " " : "", c->tok[i].text);
    strncat(buf, one, sizeof buf - strlen(buf) - 1);
  }
  return c ? buf : "(no card)";
}

static void test_numbers(tally *T) {
  static const struct {
    const char *s;
    double v;
  } ok[] = {
      {"10k", 1e4},       {"1meg", 1e6},  {"1MEG", 1e6},    {"1m", 1e-3},      {"1mil", 25.4e-6},
      {"10uF", 1e-5},     {"5V", 5},      {"1kohm", 1e3},   {"2.5e-3", 2.5e-3}, {".5", 0.5},
      {"-5", -5},         {"+2.5e-3", 2.5e-3}, {"1e3", 1e3}, {"2n3904", 2e-9}, {"1f", 1e-15},
      {"3p", 3e-12},      {"4g", 4e9},    {"2t", 2e12},     {"1.5MegOhm", 1.5e6}, {"47n", 47e-9},
      {"0", 0},           {"1E-3", 1e-3}, {"3.3v", 3.3},    {"2.2u", 2.2e-6},  {"100mA", 0.1},
  };
  for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
    double v = -999;
    int rc = nl_parse_number(ok[i].s, &v);
    CHECK(T, rc == 0 && near_eq(v, ok[i].v), "'%s' -> rc %d, %g (want %g)", ok[i].s, rc, v, ok[i].v);
  }
  static const char *bad[] = {"abc", "1.2.3", "1e400", "", "-", ".", "k1", "5%", "1e-", "1.5.3k", "--1"};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    double v = 0;
    CHECK(T, nl_parse_number(bad[i], &v) == -1, "'%s' should not be a number", bad[i]);
  }
}

/* B sources in a subcircuit: parameters become values, v() nodes and i()
 * elements are renamed as the card's own, and the lexer's splits at '='
 * (">=", "==") are joined again from the columns. */
static void test_bsource_flatten(tally *T) {
  diag d;
  nl_deck *k = parse("t\n.param g=2\n"
                     ".subckt cmp in out params: k=3\n"
                     "Vs in m 0\nRm m 0 1\n"
                     "B1 out 0 V = (k*v(in) >= g) ? i(Vs) : v(in, 0) == 1\n"
                     "B2 out 0 I={k} * V( in )\n"
                     ".ends\n"
                     "X1 a b cmp k=5\n"
                     "B3 b 0 v = pwl(time, 0,0, 1m,{g})\n",
                     &d);
  CHECK(T, k != NULL, "deck: %s", d.last);
  if (!k) return;
  CHECK(T, strcmp(toks(card(k, "x1.b1")), "b 0 v = ((5)*v(a) >= (2)) ? i(x1.vs) : v(a,0) == 1") == 0,
        "x1.b1: %s", toks(card(k, "x1.b1")));
  CHECK(T, strcmp(toks(card(k, "x1.b2")), "b 0 i = ((5)) * v(a)") == 0, "x1.b2: %s", toks(card(k, "x1.b2")));
  CHECK(T, strcmp(toks(card(k, "b3")), "b 0 v = pwl(time, 0,0, 1m,((2)))") == 0, "b3: %s", toks(card(k, "b3")));
  nl_deck_free(k);
  k = parse("t\nB1 a 0 x=1\n", &d);
  CHECK(T, !k && strstr(d.last, "'Bname n+ n- V=expression'"), "B without V=/I=: %s", d.last);
  nl_deck_free(k);
}

static void test_tokens(tally *T) {
  diag d;
  nl_deck *k = parse("Title Line Is Not A Card R1 a b\n"
                     "V1 IN gnd SIN(0 10 60)\n"
                     "C1 a 0 1u IC=5\n"
                     "\tR2\ta$b  0\t1k $ comment\n"
                     "R3 a 0 2k ; comment\n"
                     "* R4 a 0 1\n"
                     "\n"
                     "R5 a\n"
                     "* a comment between card and continuation\n"
                     "+ 0\n"
                     "+   3.3k\n"
                     "E1 a 0 c d {2*3}\n"
                     "B1 a 0 v=v(c)*2\n"
                     ".ic v(n1)=2 V(GND)=0\n"
                     ".OPTION reltol=1e-4\n"
                     ".opt abstol=1n\n"
                     ".probe i(r1)\n"
                     ".tran 1u 10m\n",
                     &d);
  CHECK(T, k != NULL, "deck: %s", d.last);
  if (!k) return;
  CHECK(T, strcmp(k->title, "Title Line Is Not A Card R1 a b") == 0, "title '%s'", k->title);
  CHECK(T, k->ncards == 7, "ncards %d", k->ncards);
  const nl_card *c = card(k, "v1");
  CHECK(T, c && strcmp(toks(c), "in 0 sin ( 0 10 60 )") == 0, "v1: %s", toks(c));
  CHECK(T, c && c->letter == 'v' && c->loc.line == 2 && c->loc.col == 1, "v1 loc");
  CHECK(T, c && c->tok[2].kind == NL_WORD && c->tok[3].kind == NL_LPAREN &&
               c->tok[4].kind == NL_NUMBER && c->tok[7].kind == NL_RPAREN, "v1 kinds");
  CHECK(T, c && c->tok[2].loc.line == 2 && c->tok[2].loc.col == 11, "sin col %d", c ? c->tok[2].loc.col : 0);
  c = card(k, "c1");
  CHECK(T, c && strcmp(toks(c), "a 0 1e-06 ic = 5") == 0, "c1: %s", toks(c));
  CHECK(T, c && c->tok[3].kind == NL_WORD && c->tok[4].kind == NL_EQUALS, "c1 kinds");
  c = card(k, "r2");
  CHECK(T, c && strcmp(toks(c), "a$b 0 1000") == 0, "r2 ($ inside a word is not a comment): %s", toks(c));
  CHECK(T, c && c->loc.col == 2 && c->tok[0].loc.col == 5, "tab columns %d %d", c ? c->loc.col : 0,
        c ? c->tok[0].loc.col : 0);
  CHECK(T, strcmp(toks(card(k, "r3")), "a 0 2000") == 0, "r3: %s", toks(card(k, "r3")));
  c = card(k, "r5");
  CHECK(T, c && strcmp(toks(c), "a 0 3300") == 0, "r5 continuation: %s", toks(c));
  CHECK(T, c && c->tok[1].loc.line == 10 && c->tok[1].loc.col == 3 && c->tok[2].loc.line == 11 &&
               c->tok[2].loc.col == 5, "continuation locations");
  c = card(k, "e1");
  CHECK(T, c && strcmp(toks(c), "a 0 c d 6") == 0 && strcmp(c->tok[4].text, "2*3") == 0,
        "e1 expression token: %s", toks(c));
  /* a B source's expression is one word, rebuilt as written (the element compiles it) */
  CHECK(T, strcmp(toks(card(k, "b1")), "a 0 v = v(c)*2") == 0, "b1: %s", toks(card(k, "b1")));
  CHECK(T, card(k, "r4") == NULL, "comment line is not a card");
  CHECK(T, k->ndirs == 5, "ndirs %d", k->ndirs);
  if (k->ndirs == 5) {
    const nl_directive *dv = &k->dirs[0];
    CHECK(T, strcmp(dv->name, "ic") == 0 && dv->ntok == 12, "ic %s %d", dv->name, dv->ntok);
    CHECK(T, dv->ntok == 12 && strcmp(dv->tok[0].text, "v") == 0 && dv->tok[1].kind == NL_LPAREN &&
                 strcmp(dv->tok[2].text, "n1") == 0 && dv->tok[4].kind == NL_EQUALS &&
                 dv->tok[5].kind == NL_NUMBER && dv->tok[5].num == 2 && strcmp(dv->tok[8].text, "0") == 0,
          ".ic tokens");
    CHECK(T, strcmp(k->dirs[1].name, "options") == 0 && strcmp(k->dirs[2].name, "options") == 0,
          "options names %s %s", k->dirs[1].name, k->dirs[2].name);
    CHECK(T, k->dirs[2].ntok == 3 && near_eq(k->dirs[2].tok[2].num, 1e-9), "abstol");
    CHECK(T, strcmp(k->dirs[3].name, "probe") == 0 && strcmp(k->dirs[4].name, "tran") == 0, "probe/tran");
    CHECK(T, k->dirs[4].ntok == 2 && near_eq(k->dirs[4].tok[1].num, 10e-3), "tran 10m");
  }
  nl_deck_free(k);
}

/* value of {expr} on a resistor card */
static int eval(const char *expr, double *v, diag *d) {
  char buf[512];
  snprintf(buf, sizeof buf, "t\n.param p1=2 p2=3\nR1 a 0 %s\n", expr);
  nl_deck *k = parse(buf, d);
  if (!k) return -1;
  *v = k->ncards == 1 && k->cards[0].ntok == 3 ? k->cards[0].tok[2].num : NAN;
  nl_deck_free(k);
  return 0;
}

static void test_expr(tally *T) {
  static const struct {
    const char *e;
    double v;
  } ok[] = {
      {"{1+2*3}", 7},           {"{(1+2)*3}", 9},       {"{2^3^2}", 512},       {"{2**3**2}", 512},
      {"{2**3}", 8},            {"{-2^2}", -4},         {"{2^-1}", 0.5},        {"{10/4/5}", 0.5},
      {"{10-4-3}", 3},          {"{-(3)}", -3},         {"{+3 - -2}", 5},       {"{sqrt(16)}", 4},
      {"{max(1,5)}", 5},        {"{min(3, 2)}", 2},     {"{atan2(1,1)*4}", 3.14159265358979323846},
      {"{pi}", 3.14159265358979323846}, {"{log(exp(2))}", 2}, {"{ln(1)}", 0}, {"{log10(1000)}", 3},
      {"{abs(-3)}", 3},         {"{pow(2,10)}", 1024},  {"{floor(2.7)}", 2},    {"{ceil(2.1)}", 3},
      {"{1k*2}", 2000},         {"{2meg}", 2e6},        {"{1m}", 1e-3},         {"{sin(0)+cos(0)}", 1},
      {"{tan(0)+atan(0)}", 0},  {"{p1*p2}", 6},         {"{P1 ^ P2}", 8},       {"'p1+p2'", 5},
      {"{ 2 * ( p1 + 1 ) }", 6}, {"{1<2 ? 10 : 20}", 10}, {"{10uF*2}", 20e-6},  {"{1e3}", 1000},
      {"{.5*4}", 2},            {"{3*2^2}", 12},        {"{2*-3}", -6},
  };
  for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
    diag d;
    double v = NAN;
    int rc = eval(ok[i].e, &v, &d);
    CHECK(T, rc == 0 && near_eq(v, ok[i].v), "%s -> %g (want %g) %s", ok[i].e, v, ok[i].v, d.last);
  }
  /* errors: exact column (line 3, "R1 a 0 " is 7 columns) and message fragment */
  static const struct {
    const char *e;
    int col;
    const char *msg;
  } bad[] = {
      {"{1/0}", 10, "division by zero"},
      {"{sqrt(-1)}", 9, "domain error in 'sqrt'"},
      {"{log(0)}", 9, "domain error in 'log'"},
      {"{log10(-1)}", 9, "domain error in 'log10'"},
      {"{foo+1}", 9, "unknown identifier 'foo' near 'foo'"},
      {"{1+sqr(2)}", 11, "unknown function 'sqr'"},
      {"{sqrt(1,2)}", 9, "function 'sqrt' takes 1 argument, got 2"},
      {"{atan2(1)}", 9, "function 'atan2' takes 2 arguments, got 1"},
      {"{1+}", 11, "unexpected end of expression"},
      {"{(1+2}", 13, "expected ')'"},
      {"{1 2}", 11, "syntax error in expression near '2'"},
      {"{}", 9, "empty expression"},
      {"{1e300*1e300}", 14, "number out of range"},
      {"{1e400}", 9, "number out of range"},
      {"{2.5.1}", 9, "malformed number near '2.5.1'"},
      {"{3 # 4}", 11, "syntax error"},
      {"{\"x\"}", 9, "unexpected character"},
      {"{10^400}", 11, "number out of range"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    diag d;
    double v;
    char want[64];
    int rc = eval(bad[i].e, &v, &d);
    snprintf(want, sizeof want, "t.cir:3:%d: error: ", bad[i].col);
    CHECK(T, rc == -1 && strncmp(d.last, want, strlen(want)) == 0 && strstr(d.last, bad[i].msg),
          "%s: got '%s', want '%s...%s'", bad[i].e, d.last, want, bad[i].msg);
  }
}

static void test_params(tally *T) {
  diag d;
  nl_deck *k = parse("params\n"
                     ".param a=1 b={a*2}\n"
                     ".param c = 3  d = {c+b}\n"
                     ".PARAM e=a*10 f = c * 2\n"
                     ".subckt s p q params: a=5 g={a*3}\n"
                     ".param h={a+g}\n"
                     "R1 p q {a}\n"
                     "R2 p q {g}\n"
                     "R3 p q {h}\n"
                     "R4 p q {b}\n"
                     ".ends s\n"
                     ".subckt s2 p q a=9\n"
                     "R1 p q {a}\n"
                     ".ends\n"
                     "X1 1 2 s\n"
                     "X2 1 2 s a=7\n"
                     "X3 1 2 s params: g={d*100}\n"
                     "X4 1 2 s2\n"
                     "R1 1 2 {a}\n"
                     "R2 1 2 {d}\n"
                     "R3 1 2 {e}\n"
                     "R4 1 2 {f}\n",
                     &d);
  CHECK(T, k != NULL, "deck: %s", d.last);
  if (!k) return;
  static const struct {
    const char *name;
    double v;
  } want[] = {
      {"x1.r1", 5},  {"x1.r2", 15}, {"x1.r3", 20}, {"x1.r4", 2}, {"x2.r1", 7}, {"x2.r2", 21},
      {"x2.r3", 28}, {"x3.r1", 5},  {"x3.r2", 500}, {"x4.r1", 9}, {"r1", 1},   {"r2", 5},
      {"r3", 10},    {"r4", 6},
  };
  for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
    const nl_card *c = card(k, want[i].name);
    CHECK(T, c && c->ntok == 3 && near_eq(c->tok[2].num, want[i].v), "%s = %s (want %g)", want[i].name,
          toks(c), want[i].v);
  }
  nl_deck_free(k);
  /* parameters are evaluated in order: a use before the definition is an error */
  k = parse("t\n.param b={a} a=1\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:2:11: error: unknown identifier 'a'"), "order: %s", d.last);
  k = parse("t\n.subckt s p\nR1 p 0 1\n.ends\nX1 n s zz=1\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:5:8: error: unknown parameter 'zz' for subcircuit 's'"), "%s", d.last);
  k = parse("t\n.param a\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:2:8: error: expected 'name=value' near 'a'"), "%s", d.last);
  k = parse("t\n.param a=\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:2:9: error: missing value for 'a'"), "%s", d.last);
}

static void test_subckt(tally *T) {
  diag d;
  nl_deck *k = parse("nesting\n"
                     "X1 in out outer\n"
                     "Vs in GND 1\n"
                     ".subckt outer a b\n"
                     "X1 a m inner\n"
                     "X2 m b inner r=5\n"
                     "C1 m 0 1u\n"
                     "V1 m sense 0\n"
                     "F1 b gnd V1 2\n"
                     "H1 b 0 v1 3\n"
                     "L1 a 0 1m\n"
                     "L2 b 0 1m\n"
                     "K1 L1 L2 0.9\n"
                     "W1 a b v1 wmod\n"
                     "S1 a b m 0 swm\n"
                     "D1 a m dmod\n"
                     ".model swm sw ron=1m roff=1meg\n"
                     ".ends outer\n"
                     ".subckt inner p q r=2\n"
                     ".model dmod d is=1e-14 n={r}\n"
                     "R1 p mid {r*1k}\n"
                     "D1 mid q dmod\n"
                     "S1 mid q p q swm\n"
                     "R2 mid q 1 swm=3\n"
                     ".ends\n"
                     ".model dmod d (is=2e-14)\n"
                     ".model wmod csw (it=1)\n"
                     ".model swm sw (vt=1)\n"
                     "D9 out 0 dmod\n",
                     &d);
  CHECK(T, k != NULL, "deck: %s", d.last);
  if (!k) return;
  static const struct {
    const char *name, *toks;
  } want[] = {
      {"x1.x1.r1", "in x1.x1.mid 2000"},
      {"x1.x1.d1", "x1.x1.mid x1.m x1.x1.dmod"},
      {"x1.x1.s1", "x1.x1.mid x1.m in x1.m x1.swm"},
      {"x1.x1.r2", "x1.x1.mid x1.m 1 swm = 3"},
      {"x1.x2.r1", "x1.m x1.x2.mid 5000"},
      {"x1.x2.d1", "x1.x2.mid out x1.x2.dmod"},
      {"x1.c1", "x1.m 0 1e-06"},
      {"x1.v1", "x1.m x1.sense 0"},
      {"x1.f1", "out 0 x1.v1 2"},
      {"x1.h1", "out 0 x1.v1 3"},
      {"x1.k1", "x1.l1 x1.l2 0.9"},
      {"x1.w1", "in out x1.v1 wmod"},
      {"x1.s1", "in out x1.m 0 x1.swm"},
      {"x1.d1", "in x1.m dmod"},
      {"vs", "in 0 1"},
      {"d9", "out 0 dmod"},
  };
  CHECK(T, k->ncards == 20, "ncards %d", k->ncards);
  for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
    const nl_card *c = card(k, want[i].name);
    CHECK(T, c && strcmp(toks(c), want[i].toks) == 0, "%s: '%s' (want '%s')", want[i].name, toks(c),
          want[i].toks);
  }
  const nl_card *c = card(k, "x1.x2.r1");
  CHECK(T, c && c->letter == 'r' && c->loc.line == 21 && c->loc.col == 1, "x1.x2.r1 loc");
  c = card(k, "x1.k1");
  CHECK(T, c && c->letter == 'k', "letter of x1.k1");
  const nl_model *m = nl_find_model(k, "x1.x2.dmod");
  CHECK(T, m && strcmp(m->type, "d") == 0 && m->nparam == 2 && near_eq(m->param[1].num, 5) &&
               strcmp(m->param[1].key, "n") == 0, "x1.x2.dmod");
  m = nl_find_model(k, "x1.x1.dmod");
  CHECK(T, m && near_eq(m->param[1].num, 2), "x1.x1.dmod n=2");
  m = nl_find_model(k, "dmod");
  CHECK(T, m && m->nparam == 1 && near_eq(m->param[0].num, 2e-14), "global dmod");
  m = nl_find_model(k, "x1.swm");
  CHECK(T, m && strcmp(m->type, "sw") == 0 && m->nparam == 2 && near_eq(m->param[1].num, 1e6),
        "x1.swm");
  CHECK(T, nl_find_model(k, "wmod") && nl_find_model(k, "swm") && !nl_find_model(k, "x1.dmod"),
        "model names");
  CHECK(T, k->nmodels == 6, "nmodels %d", k->nmodels);
  nl_deck_free(k);

  /* definitions local to a .subckt are visible only inside it */
  k = parse("scoped\n.subckt outer a b\n.subckt loc p q\nR1 p q 1\n.ends loc\nX1 a b loc\n.ends outer\n"
            "X1 1 2 outer\n",
            &d);
  CHECK(T, k && card(k, "x1.x1.r1") && strcmp(toks(card(k, "x1.x1.r1")), "1 2 1") == 0, "local def: %s",
        k ? toks(card(k, "x1.x1.r1")) : d.last);
  nl_deck_free(k);
  k = parse("scoped\n.subckt outer a b\n.subckt loc p q\nR1 p q 1\n.ends loc\n.ends outer\nX1 1 2 loc\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:7:8: error: unknown subcircuit 'loc'"), "%s", d.last);
  /* direct recursion */
  k = parse("rec\n.subckt s a\nX1 a s\n.ends\nX1 n s\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:3:1: error: recursive subcircuit 's'"), "%s", d.last);
  k = parse("t\n.subckt s a\n.ends t\n", &d); /* ngspice closes s: a warning */
  CHECK(T, k && d.nwarnings == 1 && d.nerrors == 0, "'.ends t' closing s: %d warnings", d.nwarnings);
  nl_deck_free(k);
  k = parse("t\nR1 a 0 1\n.ends\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:3:1: error: '.ends' without '.subckt'"), "%s", d.last);
  k = parse("t\n.model m d is=1\n.model M d is=2\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:3:8: error: duplicate model 'm'"), "%s", d.last);
  k = parse("t\n.subckt s a\n.ends\n.subckt S b\n.ends\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:4:9: error: duplicate subcircuit 's'"), "%s", d.last);
  k = parse("t\nX1 a b s\nX1 c d s\n.subckt s p q\n.ends\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:3:1: error: duplicate element name 'x1'"), "%s", d.last);
  k = parse("t\nR1 a\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:2:1: error: element 'r1' needs 2 nodes"), "%s", d.last);
  k = parse("t\nR1 a {1} 2\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:2:6: error: expected a node name"), "%s", d.last);
  k = parse("t\n.global vdd\n.subckt s a\nR1 a vdd 1\n.ends\nX1 n s\n", &d);
  CHECK(T, k && strcmp(toks(card(k, "x1.r1")), "n vdd 1") == 0, ".global: %s", k ? toks(card(k, "x1.r1")) : d.last);
  nl_deck_free(k);
  /* continuation inside .subckt and X lines, gnd as an actual node, .end in a string */
  k = parse("t\n.subckt s a b\n+ params: r=1\nR1 a b {r}\n.ends\nX1 gnd out\n+ s\n+ r=4\n.end\nX2 junk\n", &d);
  CHECK(T, k && k->ncards == 1 && strcmp(toks(card(k, "x1.r1")), "0 out 4") == 0, "%s",
        k ? toks(card(k, "x1.r1")) : d.last);
  nl_deck_free(k);
}

/* a shape callback as the element layer would write it: knows 'q' (3 nodes), not 'r' */
static int shape(void *ctx, char letter, const nl_card *c, int *nn, int *nr) {
  (void)c;
  ++*(int *)ctx;
  *nr = 0;
  if (letter == 'q') return *nn = 3, 0;
  if (letter == 'v') return *nn = 2, 0;
  if (letter == 'y') return *nn = -1, 0;
  return -1;
}

static void test_shape(tally *T) {
  diag d;
  int calls = 0;
  nl_options o = {.shape = shape, .shape_ctx = &calls};
  diag_init(&d, NULL);
  nl_deck *k = nl_read_string("t\n.subckt s a b c\nQ1 a b c qm\n.model qm npn bf=100\n.ends\n"
                              "X1 1 2 3 s\nV1 1 0 1\nY1 a b c k=1 2\n",
                              "t.cir", &o, &d);
  CHECK(T, k && calls == 3, "shape: %s calls %d", d.last, calls);
  CHECK(T, k && strcmp(toks(card(k, "x1.q1")), "1 2 3 x1.qm") == 0, "q: %s", k ? toks(card(k, "x1.q1")) : "");
  CHECK(T, k && strcmp(toks(card(k, "y1")), "a b c k = 1 2") == 0, "y: %s", k ? toks(card(k, "y1")) : "");
  nl_deck_free(k);
  /* variable node count: all leading words but the last, which is the model */
  k = nl_read_string("t\n.subckt s p q\nY1 p mid q ym k=2\n.model ym dev\n.ends\nX1 1 2 s\n", "t.cir",
                     &o, &d);
  CHECK(T, k && strcmp(toks(card(k, "x1.y1")), "1 x1.mid 2 x1.ym k = 2") == 0, "y in subckt: %s",
        k ? toks(card(k, "x1.y1")) : d.last);
  nl_deck_free(k);
  k = nl_read_string("t\nR1 a 0 1\n", "t.cir", &o, &d);
  CHECK(T, !k && strstr(d.last, "t.cir:2:1: error: unknown element type 'r' near 'r1'"), "%s", d.last);
  k = parse("t\nM1 d g s b nmos\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:2:1: error: unknown element type 'm'"), "%s", d.last);
}

static void test_files(tally *T) {
  diag d;
  diag_init(&d, NULL);
  nl_deck *k = nl_read_file("netlist/inc_top.cir", NULL, &d);
  CHECK(T, k != NULL, "inc_top: %s", d.last);
  if (k) {
    CHECK(T, strcmp(k->title, "Include test: files relative to the including file") == 0, "title");
    const nl_card *c = card(k, "rc");
    CHECK(T, c && near_eq(c->tok[2].num, 3000), "rc uses the top's .param: %s", toks(c));
    CHECK(T, c && c->loc.line == 1 && strstr(c->loc.file, "inc_c.inc"), "rc loc %s:%d",
          c ? c->loc.file : "", c ? c->loc.line : 0);
    c = card(k, "ra");
    CHECK(T, c && strcmp(c->loc.file, "netlist/sub/inc_a.inc") == 0 && c->loc.line == 2, "ra loc");
    c = card(k, "d1");
    CHECK(T, c && strcmp(toks(c), "b 0 dm") == 0, "d1 %s", toks(c));
    CHECK(T, k->ncards == 4 && nl_find_model(k, "dm"), "ncards %d", k->ncards);
    nl_deck_free(k);
  }
  k = nl_read_file("netlist/lib_top.cir", NULL, &d);
  CHECK(T, k != NULL, "lib_top: %s", d.last);
  if (k) {
    CHECK(T, nl_find_model(k, "dfast") && nl_find_model(k, "dslow") && nl_find_model(k, "dcommon"),
          "lib models");
    CHECK(T, !nl_find_model(k, "dunused") && !card(k, "r99") && k->nmodels == 3 && k->ncards == 4,
          "only the named sections: %d models %d cards", k->nmodels, k->ncards);
    nl_deck_free(k);
  }
  k = nl_read_string("t\n.lib netlist/models.lib nosuch\n", "t.cir", NULL, &d);
  CHECK(T, !k && strstr(d.last, "t.cir:2:1: error: section 'nosuch' not found"), "%s", d.last);

  diag_init(&d, NULL);
  k = nl_read_file("netlist/control.cir", NULL, &d);
  CHECK(T, k && d.nwarnings == 0 && d.nerrors == 0, "control: %s warnings %d", d.last, d.nwarnings);
  CHECK(T, k && k->ncards == 2 && card(k, "r1") && !card(k, "r2") && k->ndirs == 1, "control cards");
  /* the block's lines are kept for the analysis layer, comments cut, lower-cased */
  CHECK(T, k && k->nctl == 4 && !strcmp(k->ctl[0].text, "run") &&
            !strcmp(k->ctl[1].text, "let x = v(in) * 2") && !strcmp(k->ctl[3].text, "quit") &&
            k->ctl[3].loc.line == 10,
        "control lines: %d '%s'", k ? k->nctl : -1, k && k->nctl > 1 ? k->ctl[1].text : "");
  nl_deck_free(k);

  k = nl_read_file("netlist/nothere.cir", NULL, &d);
  CHECK(T, !k && strstr(d.last, "cannot open 'netlist/nothere.cir'"), "%s", d.last);

  nl_options o1 = {.max_include_depth = 1};
  k = nl_read_file("netlist/inc_top.cir", &o1, &d);
  CHECK(T, !k && strstr(d.last, "netlist/sub/inc_a.inc:3:1: error: include nesting deeper than 1"), "%s",
        d.last);
  o1.max_include_depth = 2;
  k = nl_read_file("netlist/inc_top.cir", &o1, &d);
  CHECK(T, k != NULL, "depth 2 is enough: %s", d.last);
  nl_deck_free(k);
  /* strings: includes relative to the current directory; quotes; LTspice `.lib file` */
  k = nl_read_string("t\n.include 'netlist/sub/inc_b.inc'\n.lib netlist/inc_c.inc\n.param g=2\n", "s.cir",
                     NULL, &d);
  CHECK(T, k && card(k, "d1") && card(k, "rc") && near_eq(card(k, "rc")->tok[2].num, 2000), "%s",
        k ? toks(card(k, "rc")) : d.last);
  nl_deck_free(k);
  nl_options o = {.max_include_depth = 3};
  k = nl_read_file("netlist/bad/rec_top.cir", &o, &d);
  CHECK(T, !k && strstr(d.last, "recursive .include"), "depth 3: %s", d.last);

  /* a byte-order mark at the top of an included file is not part of a name */
  diag_init(&d, NULL);
  k = nl_read_file("netlist/bom/bom_top.cir", NULL, &d);
  CHECK(T, k && card(k, "r2") && card(k, "c1") && near_eq(card(k, "r2")->tok[2].num, 2000), "BOM include: %s",
        d.last);
  nl_deck_free(k);
  k = nl_read_string("\357\273\277bom title\nr1 a 0 1\n", "b.cir", NULL, &d);
  CHECK(T, k && strcmp(k->title, "bom title") == 0, "BOM string deck: title '%s'", k ? k->title : d.last);
  nl_deck_free(k);
  /* what a file may hold is bounded: the deck is 120 bytes, its include 71 */
  nl_options ob = {.max_file_bytes = 120};
  k = nl_read_file("netlist/bom/bom_top.cir", &ob, &d);
  CHECK(T, k != NULL, "120-byte bound: %s", d.last);
  nl_deck_free(k);
  ob.max_file_bytes = 60;
  k = nl_read_string("t\n.include netlist/bom/bom_a.inc\n", "s.cir", &ob, &d);
  CHECK(T, !k && strstr(d.last, "s.cir:2:1: error: 'netlist/bom/bom_a.inc' is larger than 60 bytes"),
        "60-byte bound: %s", d.last);
  k = nl_read_string("t\n.include /dev/zero\n", "z.cir", NULL, &d);
  CHECK(T, !k && strstr(d.last, "z.cir:2:1: error: '/dev/zero' is not a regular file"), "%s", d.last);
}

/* The malformed corpus under tests/netlist/bad/: exact place and message. */
/* The ngspice dialect of issue 16: .title, .func, model parameters without
 * '=', bare .param names as values, stray ':' lines, XSPICE A cards. */
static void test_dialect(tally *T) {
  diag d;
  nl_deck *k = parse("* comment line as title\n.title KiCad schematic\n"
                     ".func sq(x) {x*x}\n.func hyp(a, b) = sqrt(sq(a) + sq(b))\n"
                     ".param vdd=3 r={hyp(3, 4)*1k}\n"
                     "R1 a 0 {r}\nV1 a 0 PULSE(0 vdd 1n 1n 1n 5n 10n)\n"
                     ":\n"
                     ".model swm SW( RON 0.001 ROFF=1meg vt {vdd/2} )\n", &d);
  CHECK(T, k && !strcmp(k->title, "KiCad schematic"), "title '%s'", k ? k->title : d.last);
  CHECK(T, k && near_eq(card(k, "r1")->tok[2].num, 5000), ".func: %s", toks(card(k, "r1")));
  CHECK(T, k && !strcmp(toks(card(k, "v1")), "a 0 pulse ( 0 3 1e-09 1e-09 1e-09 5e-09 1e-08 )"),
        "bare .param in PULSE: %s", toks(card(k, "v1")));
  const nl_model *m = k ? nl_find_model(k, "swm") : NULL;
  CHECK(T, m && m->nparam == 3 && !strcmp(m->param[0].key, "ron") && near_eq(m->param[0].num, 1e-3) &&
            near_eq(m->param[1].num, 1e6) && near_eq(m->param[2].num, 1.5),
        "model without '=': %d params", m ? m->nparam : -1);
  CHECK(T, k && d.nwarnings == 1 && d.nerrors == 0, "':' line warned once: %d", d.nwarnings);
  nl_deck_free(k);
  k = parse("t\n.func f(x) {f(x)}\n.param p={f(1)}\n", &d);
  CHECK(T, !k && strstr(d.last, "calls itself too deeply"), "recursive .func: %s", d.last);
  k = parse("t\n.func f(x, y) {x+y}\n.param p={f(1)}\n", &d);
  CHECK(T, !k && strstr(d.last, "takes 2 arguments, got 1"), ".func arity: %s", d.last);
  k = parse("t\nA1 in out amp\n", &d);
  CHECK(T, !k && strstr(d.last, "t.cir:2:1: error: 'a1' is an XSPICE code-model device"), "XSPICE: %s", d.last);
}

static void test_bad(tally *T) {
  static const struct {
    const char *file, *where, *msg;
  } bad[] = {
      {"suffix.cir", "netlist/bad/suffix.cir:3:8", "malformed number near '1.5.3k'"},
      {"expr_suffix.cir", "netlist/bad/expr_suffix.cir:2:13", "malformed number near '2.5.1'"},
      {"nonnum.cir", "netlist/bad/nonnum.cir:3:9", "unknown identifier 'rlaod'"},
      {"func.cir", "netlist/bad/func.cir:2:13", "unknown function 'sqr' near 'sqr'"},
      {"unterminated.cir", "netlist/bad/unterminated.cir:4:3", "unterminated subcircuit 'half'"},
      {"rec_self.cir", "netlist/bad/rec_self.cir:3:1", "recursive .include of 'netlist/bad/rec_self.cir'"},
      {"rec_top.cir", "netlist/bad/rec_b.inc:2:3", "recursive .include of 'netlist/bad/rec_a.inc'"},
      {"rec_subckt.cir", "netlist/bad/rec_subckt.cir:7:1", "recursive subcircuit 'a'"},
      {"unknown_sub.cir", "netlist/bad/unknown_sub.cir:5:11", "unknown subcircuit 'bukc'"},
      {"xnodes.cir", "netlist/bad/xnodes.cir:6:1", "'x1' connects 2 nodes but subcircuit 'buck' has 3 ports"},
      {"letter.cir", "netlist/bad/letter.cir:3:1", "unknown element type 'q' near 'q1'"},
      {"missing_inc.cir", "netlist/bad/missing_inc.cir:3:1",
       "cannot open include file 'netlist/bad/models/nothere.inc'"},
      {"range.cir", "netlist/bad/range.cir:3:8", "number out of range near '1e400'"},
      {"paren.cir", "netlist/bad/paren.cir:2:15", "expected ')'"},
      {"brace.cir", "netlist/bad/brace.cir:2:8", "unbalanced '{'"},
      {"close_brace.cir", "netlist/bad/close_brace.cir:2:9", "unexpected '}'"},
      {"dup.cir", "netlist/bad/dup.cir:8:1",
       "duplicate element name 'r1' (first defined at netlist/bad/dup.cir:6:1)"},
      {"divzero.cir", "netlist/bad/divzero.cir:3:7", "division by zero"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    char path[128], want[160];
    diag d;
    diag_init(&d, NULL);
    snprintf(path, sizeof path, "netlist/bad/%s", bad[i].file);
    snprintf(want, sizeof want, "%s: error: ", bad[i].where);
    nl_deck *k = nl_read_file(path, NULL, &d);
    CHECK(T, !k && d.nerrors == 1 && strncmp(d.last, want, strlen(want)) == 0 && strstr(d.last, bad[i].msg),
          "%s: got '%s', want '%s%s'", bad[i].file, d.last, want, bad[i].msg);
    nl_deck_free(k);
  }
}

int main(void) {
  tally T = {0, 0};
  test_numbers(&T);
  test_tokens(&T);
  test_bsource_flatten(&T);
  test_expr(&T);
  test_params(&T);
  test_subckt(&T);
  test_shape(&T);
  test_files(&T);
  test_dialect(&T);
  test_bad(&T);
  printf("%d passed, %d failed\n", T.pass, T.fail);
  return T.fail != 0;
}
