/* Private to the io layer: the C interface between the campaign's MPI engine (campaign_mpi.cpp,
 * linked into every program) and the MPI plug-in libhydrosteer_mpi.so (mpi_plugin.cpp, the only
 * code that calls MPI), which io loads with dlopen when a campaign runs under mpirun. Open MPI
 * brings hwloc, libevent, PMIx and more: a program that runs no MPI campaign never loads them
 * (the start-up budget of docs/cli.md), as with the matio plug-in.
 *
 * A message transport and nothing else: byte messages between ranks of MPI_COMM_WORLD, with
 * tags. Every function returns 0 on success, else an MPI error code. Bump
 * HYDROSTEER_MPI_PLUGIN_ABI whenever a signature here changes; io refuses another number. */
#ifndef HYDROSTEER_IO_MPI_PLUGIN_ABI_H
#define HYDROSTEER_IO_MPI_PLUGIN_ABI_H

#include <stddef.h>

#define HYDROSTEER_MPI_PLUGIN_ABI 1
#define HYDROSTEER_MPI_PLUGIN_ABI_SYMBOL "hydrosteer_mpi_plugin_abi"
#define HYDROSTEER_MPI_PLUGIN_API_SYMBOL "hydrosteer_mpi_plugin_api"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct hydrosteer_mpi_api {
  /* MPI_Init (MPI_THREAD_FUNNELED: only the calling thread talks MPI); rank and size of
   * MPI_COMM_WORLD. */
  int (*init)(int* rank, int* size);
  int (*finalize)(void);
  /* Blocking standard-mode send of `bytes` bytes to `destination` with `tag`. */
  int (*send)(const void* data, size_t bytes, int destination, int tag);
  /* Probes for a message from any source with any tag; blocking != 0 waits for one. `found`
   * is 1 when a message is there (then source, tag and bytes describe it), else 0. */
  int (*probe)(int blocking, int* found, int* source, int* tag, size_t* bytes);
  /* Receives the message `probe` described (exactly `bytes` bytes from `source` with `tag`). */
  int (*receive)(void* data, size_t bytes, int source, int tag);
  /* MPI_Bcast of `bytes` bytes from `root`. */
  int (*broadcast)(void* data, size_t bytes, int root);
  /* MPI_Abort(MPI_COMM_WORLD, code): ends every rank. */
  void (*abort)(int code);
} hydrosteer_mpi_api;

typedef int (*hydrosteer_mpi_plugin_abi_fn)(void);
typedef const hydrosteer_mpi_api* (*hydrosteer_mpi_plugin_api_fn)(void);

#ifdef __cplusplus
}
#endif

#endif
