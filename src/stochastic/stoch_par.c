/* stoch_par.c — see stoch_par.h.  Samples are dealt to ranks round-robin
 * (sample s on rank s mod size), each rank sends its results to rank 0 and
 * rank 0 computes every statistic in sample order, so the numbers are the
 * same bits for any number of ranks and jobs. */
#include "stoch_par.h"

#include <stdio.h>
#include <stdlib.h>

#ifdef IPSIM_MPI
#include <mpi.h>
static int started;
#endif

static const char *launcher_size(void) {
  const char *s = getenv("OMPI_COMM_WORLD_SIZE");
  if (!s) s = getenv("PMI_SIZE");
  if (!s) s = getenv("PMIX_SIZE");
  return s;
}

int par_start(int *rank, int *size, char *err, int nerr) {
  *rank = 0;
  *size = 1;
  const char *ls = launcher_size();
#ifdef IPSIM_MPI
  (void)err;
  (void)nerr;
  if (!ls && !getenv("PMIX_RANK")) return 0;
  if (!started) {
    int init = 0;
    MPI_Initialized(&init);
    if (!init && MPI_Init(NULL, NULL) != MPI_SUCCESS) {
      snprintf(err, (size_t)nerr, "MPI_Init failed");
      return -1;
    }
    started = 1;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, rank);
  MPI_Comm_size(MPI_COMM_WORLD, size);
  return 0;
#else
  if (ls && atoi(ls) > 1) {
    snprintf(err, (size_t)nerr, "started by an MPI launcher with %s processes, but this ipsim "
             "was built without MPI (cmake -DIPSIM_MPI=ON); use -j N for local cores", ls);
    return -1;
  }
  return 0;
#endif
}

void par_end(void) {
#ifdef IPSIM_MPI
  if (started) MPI_Finalize();
  started = 0;
#endif
}

void par_abort(int code) {
#ifdef IPSIM_MPI
  if (started) MPI_Abort(MPI_COMM_WORLD, code);
#else
  (void)code;
#endif
}

int par_send(const long *hdr, const double *data) {
  /* fixed tags: MPI keeps the order of the messages between two ranks, so
   * a sample's data follows its header from the same source */
#ifdef IPSIM_MPI
  if (MPI_Send(hdr, 4, MPI_LONG, 0, 0, MPI_COMM_WORLD) != MPI_SUCCESS) return -1;
  if (hdr[0] == 0 &&
      MPI_Send(data, (int)(hdr[1] * hdr[2]), MPI_DOUBLE, 0, 1, MPI_COMM_WORLD) != MPI_SUCCESS)
    return -1;
  return 0;
#else
  (void)hdr, (void)data;
  return -1;
#endif
}

int par_recv(long *hdr, double **data) {
  *data = NULL;
#ifdef IPSIM_MPI
  MPI_Status st;
  if (MPI_Recv(hdr, 4, MPI_LONG, MPI_ANY_SOURCE, 0, MPI_COMM_WORLD, &st) != MPI_SUCCESS) return -1;
  if (hdr[0] != 0) return 0;
  if (hdr[1] < 1 || hdr[2] < 1 || hdr[1] * hdr[2] > 0x7fffffffL) return -1;
  *data = malloc((size_t)(hdr[1] * hdr[2]) * sizeof **data);
  if (!*data) return -1;
  if (MPI_Recv(*data, (int)(hdr[1] * hdr[2]), MPI_DOUBLE, st.MPI_SOURCE, 1, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE) != MPI_SUCCESS)
    return -1;
  return 0;
#else
  (void)hdr;
  return -1;
#endif
}
