#include "hydrosteer/campaign/engine.hpp"

#include <algorithm>
#include <chrono>
#include <vector>

#include "hydrosteer/analysis/batch.hpp"

namespace hydrosteer::campaign {

std::size_t campaign_batch_runs(const CampaignEngineOptions& options) noexcept {
  if (options.batch_runs > 0) return options.batch_runs;
  // 64 runs per thread: a few hundred ms per transaction for the paper's 6 s runs, so a stop
  // is honoured quickly and the commit's cost (one fsync-free WAL append) is amortised.
  constexpr std::size_t kRunsPerThread = 64;
  const int threads = options.threads > 0 ? options.threads : analysis::hardware_threads();
  return kRunsPerThread * static_cast<std::size_t>(std::max(threads, 1));
}

CampaignEngineResult run_campaign(const CampaignRunner& runner, CampaignStore& store,
                                  const CampaignEngineOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::size_t> pending = store.pending_runs();
  const std::size_t total = runner.run_count();
  const std::size_t batch = campaign_batch_runs(options);
  CampaignEngineResult result;
  result.stored_total = total - pending.size();
  const analysis::BatchOptions threads{.threads = options.threads};
  for (std::size_t first = 0; first < pending.size(); first += batch) {
    if (options.stop != nullptr && options.stop->load(std::memory_order_relaxed)) {
      result.interrupted = true;
      return result;
    }
    const std::size_t count = std::min(batch, pending.size() - first);
    // The batch's seed is unused: a run's randomness comes from its campaign index alone.
    const std::vector<CampaignRunRecord> records = analysis::run_batch(
        count, 0, [&](std::size_t i, analysis::SplitMix64&) { return pending[first + i]; },
        [&](std::size_t run_index) { return runner.run(run_index); }, threads);
    store.store(records);
    result.stored_now += count;
    result.stored_total += count;
    if (options.progress) {
      options.progress(result.stored_total, total, result.stored_now,
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                           .count());
    }
  }
  return result;
}

}  // namespace hydrosteer::campaign
