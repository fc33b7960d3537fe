/* units.c — see units.h. */
#include "units.h"

#include <string.h>
#include <strings.h>

#include "../elements/el.h"

/* Strip the wrappers the stochastic and --compare files put around a
 * vector's name; returns a pointer into name and the length of the core. */
static const char *core(const char *name, size_t *len) {
  size_t n = strlen(name);
  for (;;) {
    if (n > 6 && (!strncasecmp(name, "mean(", 5) || !strncasecmp(name, "std(", 4)) && name[n - 1] == ')') {
      size_t k = name[0] == 'm' || name[0] == 'M' ? 5 : 4;
      name += k, n -= k + 1;
    } else if (!strncmp(name, "avm.", 4) || !strncmp(name, "sw.", 3) || !strncmp(name, "diff.", 5)) {
      size_t k = name[0] == 'a' ? 4 : name[0] == 's' ? 3 : 5;
      name += k, n -= k;
    } else
      break;
  }
  *len = n;
  return name;
}

int an_vector_unit(const char *name, const char **quantity, const char **unit) {
  size_t n;
  const char *s = core(name, &n);
  if (n == 4 && !strncasecmp(s, "time", 4)) return *quantity = "time", *unit = "s", 1;
  if (n == 9 && !strncasecmp(s, "frequency", 9)) return *quantity = "frequency", *unit = "Hz", 1;
  if (n > 3 && s[1] == '(' && s[n - 1] == ')') {
    if (s[0] == 'v' || s[0] == 'V') return *quantity = "voltage", *unit = "V", 1;
    if (s[0] == 'i' || s[0] == 'I') return *quantity = "current", *unit = "A", 1;
  }
  const char *lb = memchr(s, '[', n);
  if (s[0] != '@' || !lb || s[n - 1] != ']') return 0;
  const char *sig = lb + 1;
  size_t sn = (size_t)(s + n - 1 - sig);
  const el_signal_unit *found = NULL;
  for (int i = 0; i < el_count(); i++) {
    const el_ops *o = el_at(i);
    if (!o->signals || !o->signal_units) continue;
    for (int j = 0; o->signals[j]; j++) {
      if (strlen(o->signals[j]) != sn || strncasecmp(o->signals[j], sig, sn)) continue;
      const el_signal_unit *u = &o->signal_units[j];
      if (found && strcmp(found->unit, u->unit)) return 0; /* kinds disagree */
      if (!found || strcmp(found->quantity, u->quantity)) {
        /* same unit, different words: keep the first kind's, shorter is safer */
        if (!found || strlen(u->quantity) < strlen(found->quantity)) found = u;
      }
    }
  }
  if (!found) return 0;
  *quantity = found->quantity;
  *unit = found->unit;
  return 1;
}
