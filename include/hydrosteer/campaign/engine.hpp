#pragma once
/// \file
/// Runs a campaign's pending runs into its database, on threads of this machine
/// (analysis::run_batch, TBB) or on the ranks of an MPI job (campaign_mpi.hpp). Both engines
/// store the same records: run i's record depends only on i (CampaignRunner).
///
/// The loop, per batch of pending runs (ascending run index):
///   1. stop requested (SIGINT/SIGTERM set the flag)? return, interrupted;
///   2. compute the batch's records (threads, or the ranks);
///   3. store them in one transaction (CampaignStore::store), then report progress.
/// So an interrupt or a crash loses at most the batch in flight, and `--resume` continues with
/// the runs that are not stored. Memory is one batch of records, whatever the run count.

#include <atomic>
#include <cstddef>
#include <functional>

#include "hydrosteer/campaign/runner.hpp"
#include "hydrosteer/campaign/store.hpp"

namespace hydrosteer::campaign {

/// Progress after each stored batch: runs stored in total, the campaign's run count, runs this
/// invocation stored, seconds since it started.
using CampaignProgress =
    std::function<void(std::size_t stored, std::size_t total, std::size_t stored_now,
                       double elapsed_s)>;

struct CampaignEngineOptions {
  int threads = 0;             ///< 0: one per hardware thread
  std::size_t batch_runs = 0;  ///< runs per transaction; 0: 64 per thread
  const std::atomic<bool>* stop = nullptr;  ///< checked between batches
  CampaignProgress progress = {};
};

struct CampaignEngineResult {
  std::size_t stored_now = 0;    ///< runs this invocation stored
  std::size_t stored_total = 0;  ///< runs in the database now
  bool interrupted = false;      ///< stopped by the flag before every run was stored
};

/// Runs every run `store` does not hold yet, on threads.
[[nodiscard]] CampaignEngineResult run_campaign(const CampaignRunner& runner,
                                                CampaignStore& store,
                                                const CampaignEngineOptions& options);

/// Batch size the engines use for `options` (runs per transaction).
[[nodiscard]] std::size_t campaign_batch_runs(const CampaignEngineOptions& options) noexcept;

}  // namespace hydrosteer::campaign
