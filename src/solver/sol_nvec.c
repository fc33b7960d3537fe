/* sol_nvec.c — ipsim's own loops for the serial N_Vector operations IDA
 * calls, put into the operation table of the transient's vectors (IDA
 * clones all its work vectors from y, and a clone copies the table).
 *
 * Why: the SUNDIALS shared libraries this is built against (Debian/Ubuntu's
 * libsundials-ida6 6.4.1) are compiled without optimization -- every loop of
 * NVECTOR_SERIAL keeps its index and sum on the stack, ~21 instructions per
 * element of a weighted norm -- and the vector operations were a quarter of
 * the switching ship run (ddg51_switching: 454 unknowns, ~5 norms and ~20
 * linear combinations per step).  Compiled here they are the same
 * arithmetic: each element gets the same operations in the same order as
 * in NVECTOR_SERIAL (its special cases of a linear sum included: c (x + y)
 * is not c x + c y in floating point), and the sums run in index order, so
 * the results are bit for bit those of the library's own loops. */
#include "sol_nvec.h"

#include <math.h>

#include <nvector/nvector_serial.h>

#define LEN(v) NV_LENGTH_S(v)
#define DAT(v) NV_DATA_S(v)

static void lin_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x), *yd = DAT(y);
  realtype *zd = DAT(z);
  /* a == b and a == -b are computed as c (x +- y) by NVECTOR_SERIAL; every
   * other case of its dispatch is a x + b y exactly (products by +-1 are
   * exact, and so is the order of two addends) */
  if (a == b && !(a == 1.0 || (a == -1.0))) {
    for (sunindextype i = 0; i < n; i++) zd[i] = a * (xd[i] + yd[i]);
  } else if (a == -b && !(a == 1.0 || a == -1.0)) {
    for (sunindextype i = 0; i < n; i++) zd[i] = a * (xd[i] - yd[i]);
  } else if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; i++) zd[i] = xd[i] + yd[i];
  } else if (a == -1.0 && b == -1.0) {
    /* NVECTOR_SERIAL: a == b == -1 is its VLin2 case, -1 * x - y */
    for (sunindextype i = 0; i < n; i++) zd[i] = -xd[i] - yd[i];
  } else {
    for (sunindextype i = 0; i < n; i++) zd[i] = a * xd[i] + b * yd[i];
  }
}

static void v_const(realtype c, N_Vector z) {
  sunindextype n = LEN(z);
  realtype *zd = DAT(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = c;
}

static void v_prod(N_Vector x, N_Vector y, N_Vector z) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x), *yd = DAT(y);
  realtype *zd = DAT(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = xd[i] * yd[i];
}

static void v_div(N_Vector x, N_Vector y, N_Vector z) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x), *yd = DAT(y);
  realtype *zd = DAT(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = xd[i] / yd[i];
}

static void v_scale(realtype c, N_Vector x, N_Vector z) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x);
  realtype *zd = DAT(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = c * xd[i];
}

static void v_abs(N_Vector x, N_Vector z) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x);
  realtype *zd = DAT(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = fabs(xd[i]);
}

static void v_inv(N_Vector x, N_Vector z) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x);
  realtype *zd = DAT(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = 1.0 / xd[i];
}

static void v_addconst(N_Vector x, realtype b, N_Vector z) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x);
  realtype *zd = DAT(z);
  for (sunindextype i = 0; i < n; i++) zd[i] = xd[i] + b;
}

static realtype v_maxnorm(N_Vector x) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x);
  realtype m = 0.0;
  for (sunindextype i = 0; i < n; i++)
    if (fabs(xd[i]) > m) m = fabs(xd[i]);
  return m;
}

static realtype v_min(N_Vector x) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x);
  realtype m = xd[0];
  for (sunindextype i = 1; i < n; i++)
    if (xd[i] < m) m = xd[i];
  return m;
}

static realtype wsqrsum(N_Vector x, N_Vector w) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x), *wd = DAT(w);
  realtype s = 0.0;
  for (sunindextype i = 0; i < n; i++) {
    realtype p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}

static realtype wsqrsum_mask(N_Vector x, N_Vector w, N_Vector id) {
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x), *wd = DAT(w), *idd = DAT(id);
  realtype s = 0.0;
  for (sunindextype i = 0; i < n; i++)
    if (idd[i] > 0.0) {
      realtype p = xd[i] * wd[i];
      s += p * p;
    }
  return s;
}

static realtype wrms(N_Vector x, N_Vector w) { return sqrt(wsqrsum(x, w) / (realtype)LEN(x)); }

static realtype wrms_mask(N_Vector x, N_Vector w, N_Vector id) {
  return sqrt(wsqrsum_mask(x, w, id) / (realtype)LEN(x));
}

/* z = sum c[i] X[i], accumulated from X[0] on (NVECTOR_SERIAL's order) */
static int lin_comb(int nvec, realtype *c, N_Vector *X, N_Vector z) {
  if (nvec == 1) {
    v_scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    lin_sum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  sunindextype n = LEN(z);
  realtype *zd = DAT(z);
  if (X[0] != z) {
    const realtype *xd = DAT(X[0]);
    for (sunindextype j = 0; j < n; j++) zd[j] = c[0] * xd[j];
  } else if (c[0] != 1.0) {
    for (sunindextype j = 0; j < n; j++) zd[j] *= c[0];
  }
  for (int i = 1; i < nvec; i++) {
    const realtype *xd = DAT(X[i]);
    realtype ci = c[i];
    for (sunindextype j = 0; j < n; j++) zd[j] += ci * xd[j];
  }
  return 0;
}

/* Z[i] = a[i] x + Y[i] */
static int scale_add_multi(int nvec, realtype *a, N_Vector x, N_Vector *Y, N_Vector *Z) {
  if (nvec == 1) {
    lin_sum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  sunindextype n = LEN(x);
  const realtype *xd = DAT(x);
  for (int i = 0; i < nvec; i++) {
    const realtype *yd = DAT(Y[i]);
    realtype *zd = DAT(Z[i]), ai = a[i];
    for (sunindextype j = 0; j < n; j++) zd[j] = ai * xd[j] + yd[j];
  }
  return 0;
}

static int lin_sum_array(int nvec, realtype a, N_Vector *X, realtype b, N_Vector *Y, N_Vector *Z) {
  for (int i = 0; i < nvec; i++) lin_sum(a, X[i], b, Y[i], Z[i]);
  return 0;
}

static int scale_array(int nvec, realtype *c, N_Vector *X, N_Vector *Z) {
  for (int i = 0; i < nvec; i++) v_scale(c[i], X[i], Z[i]);
  return 0;
}

static int const_array(int nvec, realtype c, N_Vector *Z) {
  for (int i = 0; i < nvec; i++) v_const(c, Z[i]);
  return 0;
}

static int wrms_array(int nvec, N_Vector *X, N_Vector *W, realtype *nrm) {
  for (int i = 0; i < nvec; i++) nrm[i] = wrms(X[i], W[i]);
  return 0;
}

static int wrms_mask_array(int nvec, N_Vector *X, N_Vector *W, N_Vector id, realtype *nrm) {
  for (int i = 0; i < nvec; i++) nrm[i] = wrms_mask(X[i], W[i], id);
  return 0;
}

void sol_nvec_fast(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = lin_sum;
  o->nvconst = v_const;
  o->nvprod = v_prod;
  o->nvdiv = v_div;
  o->nvscale = v_scale;
  o->nvabs = v_abs;
  o->nvinv = v_inv;
  o->nvaddconst = v_addconst;
  o->nvmaxnorm = v_maxnorm;
  o->nvmaxnormlocal = v_maxnorm;
  o->nvmin = v_min;
  o->nvminlocal = v_min;
  o->nvwrmsnorm = wrms;
  o->nvwrmsnormmask = wrms_mask;
  o->nvwsqrsumlocal = wsqrsum;
  o->nvwsqrsummasklocal = wsqrsum_mask;
  /* the fused and array operations only where enabled (N_VEnableFusedOps) */
  if (o->nvlinearcombination) o->nvlinearcombination = lin_comb;
  if (o->nvscaleaddmulti) o->nvscaleaddmulti = scale_add_multi;
  if (o->nvlinearsumvectorarray) o->nvlinearsumvectorarray = lin_sum_array;
  if (o->nvscalevectorarray) o->nvscalevectorarray = scale_array;
  if (o->nvconstvectorarray) o->nvconstvectorarray = const_array;
  if (o->nvwrmsnormvectorarray) o->nvwrmsnormvectorarray = wrms_array;
  if (o->nvwrmsnormmaskvectorarray) o->nvwrmsnormmaskvectorarray = wrms_mask_array;
}
