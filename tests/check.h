/* check.h — the assertion shared by the C tests: count passes and failures,
 * print each failure with its place and a message; main() ends with
 * CHECK_SUMMARY(), which prints "N passed, N failed" and gives the exit code. */
#ifndef IPSIM_TEST_CHECK_H
#define IPSIM_TEST_CHECK_H

#include <stdio.h>

static int npass, nfail;

#define CHECK(cond, ...)                                    \
  do {                                                      \
    if (cond) {                                             \
      npass++;                                              \
    } else {                                                \
      nfail++;                                              \
      printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond); \
      printf(__VA_ARGS__);                                  \
      printf("\n");                                         \
      fflush(stdout);                                       \
    }                                                       \
  } while (0)

#define CHECK_SUMMARY() (printf("%d passed, %d failed\n", npass, nfail), nfail ? 1 : 0)

#endif
