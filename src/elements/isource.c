/* isource.c — I n+ n- [DC i | SIN | PULSE | PWL | EXP]: the current flows
 * from n+ through the source to n- (it leaves n+ ... into n-, SPICE sign). */
#include "waveform.h"

typedef struct isource {
  el_inst h;
  int a, b;
  waveform w;
} isource;

static int i_parse(el_inst *e, el_build *b) {
  isource *s = (isource *)e;
  if (el_read_node(b, &s->a) || el_read_node(b, &s->b)) return -1;
  return wf_parse(&s->w, b, b->tstep, b->tstop);
}

static void i_residual(el_inst *e, const ckt_eval *ev) {
  isource *s = (isource *)e;
  double i = wf_eval(&s->w, ev->t);
  ev->F[s->a] += i;
  ev->F[s->b] -= i;
}

/* F[a] += I, F[b] -= I: the excitation enters b as -I at a, +I at b. */
static int i_ac(const el_inst *e, int *rows, double *re, double *im) {
  const isource *s = (const isource *)e;
  if (!s->w.has_ac) return 0;
  wf_ac(&s->w, &re[0], &im[0]);
  rows[0] = s->a;
  rows[1] = s->b;
  re[1] = re[0];
  im[1] = im[0];
  re[0] = -re[0];
  im[0] = -im[0];
  return 2;
}

static double i_break(el_inst *e, double t) { return wf_next_break(&((isource *)e)->w, t); }
static double i_step_hint(const el_inst *e) { return e->phasor ? 0.0 : wf_step_hint(&((const isource *)e)->w); }
static void i_destroy(el_inst *e) { wf_free(&((isource *)e)->w); }

/* Terminals for the topology checks (el_ops.terminals). */
static int isource_terminals(const el_inst *e, int *nodes, char *kinds) {
  const isource *s = (const isource *)e;
  nodes[0] = s->a;
  kinds[0] = 'i';
  nodes[1] = s->b;
  kinds[1] = 'i';
  return 2;
}

const el_ops el_isource = {
    .kind = "current source",
    .terminals = isource_terminals,
    .letter = 'i',
    .n_nodes = 2,
    .size = sizeof(isource),
    .syntax = "Iname n+ n- [DC] i | SIN(..) | PULSE(..) | PWL(..) | EXP(..) [AC mag [phase]]",
    .parse = i_parse,
    .residual = i_residual,
    .next_break = i_break,
    .step_hint = i_step_hint,
    .destroy = i_destroy,
    .ac_excite = i_ac,
};
