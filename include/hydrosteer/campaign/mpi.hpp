#pragma once
/// \file
/// The MPI engine: `mpirun -np K hydrosteer campaign ...` spreads a campaign's runs over K ranks
/// (processes, on one machine or many). MPI itself lives in a plug-in, libhydrosteer_mpi.so,
/// loaded only when the process is a rank of an MPI job (src/io/mpi_plugin_abi.h), so the CLI
/// starts without Open MPI's libraries otherwise. The plug-in is built when CMake finds MPI.
///
/// Rank 0 owns the database; the others never open it. The runs are handed out dynamically:
///   - rank 0 sends each worker two chunks of pending run indices to start with, and one more
///     for each chunk of results it gets back (so a worker always has the next chunk queued);
///   - between its own runs (rank 0 computes too: on a 2-core machine, 2 ranks are 2 workers)
///     it receives results, buffers them and stores them one transaction per batch;
///   - when no runs are left (or a stop is requested) every worker gets an empty chunk, and
///     rank 0 waits for the chunks still out.
/// A run's record depends only on its index (CampaignRunner), so the database holds the same
/// values for any rank count, as for any thread count. Each rank runs one run at a time: start
/// one rank per core.

#include <memory>

#include "hydrosteer/campaign/engine.hpp"

namespace hydrosteer::campaign {

/// True when this process is a rank of an MPI job: mpirun/mpiexec (Open MPI, or a PMI-based
/// launcher) set OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_RANK.
[[nodiscard]] bool started_by_mpi() noexcept;

/// MPI_COMM_WORLD, through the plug-in: MPI_Init when created, MPI_Finalize when destroyed.
class MpiWorld {
 public:
  /// Loads the plug-in and initialises MPI. Throws io::OutputError if the plug-in is missing (a
  /// build without MPI) or MPI fails to start.
  [[nodiscard]] static MpiWorld start();
  MpiWorld(MpiWorld&&) noexcept;
  MpiWorld& operator=(MpiWorld&&) noexcept;
  ~MpiWorld();

  [[nodiscard]] int rank() const noexcept;
  [[nodiscard]] int size() const noexcept;
  /// Rank 0's `ok` on every rank (a broadcast): whether rank 0 could open its database.
  [[nodiscard]] bool agree(bool ok_on_root) const;
  /// Ends every rank with `code` (MPI_Abort): for an error after the runs started.
  [[noreturn]] void abort(int code) const noexcept;

  struct Impl;

 private:
  explicit MpiWorld(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
  friend CampaignEngineResult run_campaign_mpi(const MpiWorld&, const CampaignRunner&,
                                               CampaignStore*, const CampaignEngineOptions&);
};

/// Runs every pending run over the ranks of `world`. On rank 0 `store` is the database (the
/// result, progress and stop flag are rank 0's); on the other ranks it is nullptr and the
/// result is the count of runs this rank computed. Called by every rank.
[[nodiscard]] CampaignEngineResult run_campaign_mpi(const MpiWorld& world,
                                                    const CampaignRunner& runner,
                                                    CampaignStore* store,
                                                    const CampaignEngineOptions& options);

}  // namespace hydrosteer::campaign
