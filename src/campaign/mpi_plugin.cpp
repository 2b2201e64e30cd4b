// The MPI plug-in (mpi_plugin_abi.h): a byte-message transport over MPI_COMM_WORLD, the only
// code of hydrosteer that calls MPI. Built when CMake finds MPI (Debian's Open MPI).
#include <mpi.h>

#include <climits>

#include "mpi_plugin_abi.h"

namespace {

int init(int* rank, int* size) {
  int provided = 0;
  int rc = MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  if (rc != MPI_SUCCESS) return rc;
  // Errors come back as codes (the engine turns them into messages), never as an abort.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  rc = MPI_Comm_rank(MPI_COMM_WORLD, rank);
  if (rc != MPI_SUCCESS) return rc;
  return MPI_Comm_size(MPI_COMM_WORLD, size);
}

int finalize() { return MPI_Finalize(); }

int send(const void* data, size_t bytes, int destination, int tag) {
  if (bytes > static_cast<size_t>(INT_MAX)) return MPI_ERR_COUNT;
  return MPI_Send(data, static_cast<int>(bytes), MPI_BYTE, destination, tag, MPI_COMM_WORLD);
}

int probe(int blocking, int* found, int* source, int* tag, size_t* bytes) {
  MPI_Status status{};
  int rc = MPI_SUCCESS;
  if (blocking != 0) {
    rc = MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    *found = 1;
  } else {
    rc = MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, found, &status);
  }
  if (rc != MPI_SUCCESS || *found == 0) return rc;
  int count = 0;
  rc = MPI_Get_count(&status, MPI_BYTE, &count);
  *source = status.MPI_SOURCE;
  *tag = status.MPI_TAG;
  *bytes = static_cast<size_t>(count);
  return rc;
}

int receive(void* data, size_t bytes, int source, int tag) {
  if (bytes > static_cast<size_t>(INT_MAX)) return MPI_ERR_COUNT;
  return MPI_Recv(data, static_cast<int>(bytes), MPI_BYTE, source, tag, MPI_COMM_WORLD,
                  MPI_STATUS_IGNORE);
}

int broadcast(void* data, size_t bytes, int root) {
  if (bytes > static_cast<size_t>(INT_MAX)) return MPI_ERR_COUNT;
  return MPI_Bcast(data, static_cast<int>(bytes), MPI_BYTE, root, MPI_COMM_WORLD);
}

void abort_all(int code) { MPI_Abort(MPI_COMM_WORLD, code); }

constexpr hydrosteer_mpi_api kApi{init, finalize, send, probe, receive, broadcast, abort_all};

}  // namespace

extern "C" __attribute__((visibility("default"))) int hydrosteer_mpi_plugin_abi(void) {
  return HYDROSTEER_MPI_PLUGIN_ABI;
}

extern "C" __attribute__((visibility("default"))) const hydrosteer_mpi_api*
hydrosteer_mpi_plugin_api(void) {
  return &kApi;
}
