/* fuzz_netlist.c — libFuzzer target for the netlist front end and the
 * element parsers.
 *
 * The input bytes are a deck: nl_read_string() with the element shape
 * callback (el_card_shape), diagnostics silent; if that succeeds,
 * an_read_directives() and an_build() (every card parsed into an element,
 * unknowns set up, pattern declared) and everything freed.  Nothing is
 * solved.  Built only with clang (cmake -DIPSIM_FUZZ=ON); see README.md.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "analysis/runner.h"
#include "elements/el.h"
#include "netlist/nl.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  /* the front end reads a C string: stop at the first NUL */
  char *text = malloc(size + 1);
  if (!text) return 0;
  memcpy(text, data, size);
  text[size] = 0;
  /* .include of a device or pseudo-file (/dev/zero, /dev/stdin, /proc/...)
   * would block or read forever: a property of the input, not a bug */
  if (strstr(text, "/dev") || strstr(text, "/proc") || strstr(text, "/sys")) {
    free(text);
    return 0;
  }

  diag d;
  diag_init(&d, NULL);
  d.quiet = 1;
  nl_options nlo = {.shape = el_card_shape};
  nl_deck *deck = nl_read_string(text, "fuzz.cir", &nlo, &d);
  if (deck) {
    an_settings s;
    memset(&s, 0, sizeof s);
    if (an_read_directives(deck, &s, &d) == 0) {
      ckt *k = an_build(deck, &s, &d);
      ckt_free(k);
      /* the measurement, .four and .step parsers, and the vector expressions of the
       * .control lines (on an empty plot: lookups fail, parsing runs) */
      an_meas_set ms;
      memset(&ms, 0, sizeof ms);
      for (int i = 0; i < s.nmeas; i++) an_meas_add(&ms, s.meas[i], &s.meas_loc[i], &d);
      double one[64] = {0};
      if (ms.nvar <= 64) an_meas_point(&ms, 0, one), an_meas_point(&ms, 1, one);
      an_meas_free(&ms);
      for (int i = 0; i < s.nfour; i++) {
        an_four f;
        if (an_four_parse(&f, s.four[i], 1.0, &s.four_loc[i], &d) == 0) an_four_free(&f);
      }
      an_step st;
      if (s.step && an_step_parse(&st, s.step, deck, &s.step_loc, &d) == 0) an_step_free(&st);
      an_plot p = {0};
      for (int i = 0; i < deck->nctl; i++) {
        double *v = NULL;
        long n = 0;
        const char *eq = strchr(deck->ctl[i].text, '=');
        if (eq && an_vec_eval(&p, eq + 1, NULL, NULL, &deck->ctl[i].loc, &d, &v, &n) == 0) free(v);
      }
    }
    an_settings_free(&s);
    nl_deck_free(deck);
  }
  free(text);
  return 0;
}
