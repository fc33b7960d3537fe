/* sol_nvec.h — optimized serial N_Vector operations (see sol_nvec.c). */
#ifndef IPSIM_SOL_NVEC_H
#define IPSIM_SOL_NVEC_H

#include <sundials/sundials_nvector.h>

/* Put ipsim's loops into v's operation table (its clones inherit them);
 * call after N_VEnableFusedOps_Serial. */
void sol_nvec_fast(N_Vector v);

#endif
