/* nl_number.c — SPICE numbers with engineering suffixes ("10k", "1meg", "2.5uF").
 *
 * The mantissa syntax is checked here and only the checked text is given to
 * strtod, so that C-only forms ("0x1p3", "inf", "nan") are never numbers.
 */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "nl_internal.h"

static double suffix_scale(const char *s, size_t n) {
  char a = n > 0 ? (char)tolower((unsigned char)s[0]) : 0;
  char b = n > 1 ? (char)tolower((unsigned char)s[1]) : 0;
  char c = n > 2 ? (char)tolower((unsigned char)s[2]) : 0;
  /* "meg" and "mil" before 'm': 1meg is 1e6 but 1m is 1e-3 */
  if (a == 'm' && b == 'e' && c == 'g') return 1e6;
  if (a == 'm' && b == 'i' && c == 'l') return 25.4e-6;
  switch (a) {
  case 'f': return 1e-15;
  case 'p': return 1e-12;
  case 'n': return 1e-9;
  case 'u': return 1e-6;
  case 'm': return 1e-3;
  case 'k': return 1e3;
  case 'g': return 1e9;
  case 't': return 1e12;
  default: return 1.0; /* a unit ("5v", "1ohm"): ignored */
  }
}

size_t nl_scan_number(const char *s, double *out, int *range) {
  const char *p = s;
  size_t nd = 0;
  char buf[128];
  *range = 0;
  while (isdigit((unsigned char)*p)) p++, nd++;
  if (*p == '.') {
    p++;
    while (isdigit((unsigned char)*p)) p++, nd++;
  }
  if (nd == 0) return 0;
  if ((*p == 'e' || *p == 'E') &&
      (isdigit((unsigned char)p[1]) ||
       ((p[1] == '+' || p[1] == '-') && isdigit((unsigned char)p[2])))) {
    p += 2;
    while (isdigit((unsigned char)*p)) p++;
  }
  size_t mlen = (size_t)(p - s);
  if (mlen >= sizeof buf) {
    *range = 1; /* absurdly long digit strings: refuse rather than guess */
    *out = 0;
    return mlen;
  }
  memcpy(buf, s, mlen);
  buf[mlen] = 0;
  double v = strtod(buf, NULL);
  const char *q = p;
  while (isalpha((unsigned char)*q)) q++;
  v *= suffix_scale(p, (size_t)(q - p));
  if (!isfinite(v)) *range = 1;
  *out = v;
  return (size_t)(q - s);
}

int nl_starts_number(const char *s) {
  if (*s == '+' || *s == '-') s++;
  if (isdigit((unsigned char)*s)) return 1;
  return *s == '.' && isdigit((unsigned char)s[1]);
}

int nl_number_token(const char *text, double *out) {
  const char *p = text;
  double sign = 1, v;
  int range;
  if (*p == '+' || *p == '-') sign = *p++ == '-' ? -1 : 1;
  size_t n = nl_scan_number(p, &v, &range);
  if (n == 0) return -1;
  const char *rest = p + n;
  /* Trailing text after the suffix letters is ignored as SPICE does ("2n3904"),
   * but only when letters were seen; "1.2.3" or "5%" is not a number. */
  if (*rest) {
    if (n == 0 || !isalpha((unsigned char)rest[-1])) return -1;
    for (const char *q = rest; *q; q++)
      if (!isalnum((unsigned char)*q) && *q != '_') return -1;
  }
  if (range) return -2;
  *out = sign * v;
  return 0;
}

int nl_parse_number(const char *text, double *out) {
  double v;
  if (!text || !out || nl_number_token(text, &v) != 0) return -1;
  *out = v;
  return 0;
}
