/* stoch_par.h — the message layer of the stochastic analysis: Open MPI
 * ranks when ipsim is built with -DIPSIM_MPI=ON and started by mpirun,
 * else a single process (rank 0 of 1). */
#ifndef IPSIM_STOCH_PAR_H
#define IPSIM_STOCH_PAR_H

/* Rank and size; starts MPI only when a launcher started this process.
 * -1 (message in err) when mpirun started several copies of an ipsim built
 * without MPI: each would run every sample and write the same file. */
int par_start(int *rank, int *size, char *err, int nerr);
void par_end(void);
/* Stop every rank (a failure before the gather, which would leave the
 * others blocked in their sends). */
void par_abort(int code);
/* One sample's result to rank 0: hdr[4] = {status, npoints, nvars, sample},
 * then npoints*nvars doubles when status is 0. */
int par_send(const long *hdr, const double *data);
/* On rank 0: the next sample from any rank; *data malloc'ed (NULL when
 * status != 0). */
int par_recv(long *hdr, double **data);

#endif
