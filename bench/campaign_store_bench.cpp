/// The campaign database (campaign::CampaignStore, docs/campaigns.md "The database"): rows stored per
/// second, one store() (one transaction; synchronous = NORMAL: no fsync per commit, one per
/// checkpoint) per batch.
///
///   BM_CampaignStore/batch:N   stores batches of N runs shaped like a real campaign's rows:
///                              7 sampled parameters, every metric of campaign::metric_columns()
///                              (22), 3 controllers; items_per_second = rows stored per second
///
/// The file lives in the temporary directory (on this machine the same disk as the build);
/// WAL checkpoints happen inside the timed loop as they would in a campaign.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "hydrosteer/campaign/sampling.hpp"
#include "hydrosteer/campaign/store.hpp"

namespace hydrosteer::bench {
namespace {

campaign::CampaignLayout bench_layout() {
  campaign::CampaignLayout layout;
  layout.name = "bench";
  layout.run_count = std::size_t{1} << 40;  // never the limit: indices only grow
  layout.parameter_keys = {"plant.load.mass_kg",       "plant.fluid.bulk_modulus_Pa",
                           "plant.valve.bandwidth_Hz", "plant.supply.pressure_Pa",
                           "plant.friction.viscous_Ns_per_m",
                           "plant.cylinder.internal_leakage_m3_per_s_Pa",
                           "sensors.position.offset_m"};
  for (const auto& column : campaign::metric_columns()) {
    layout.metric_names.emplace_back(column.name);
  }
  layout.controllers = {"pid", "abc", "absmc-do"};
  return layout;
}

void BM_CampaignStore(benchmark::State& state) {
  const auto batch_size = static_cast<std::size_t>(state.range(0));
  const campaign::CampaignLayout layout = bench_layout();
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("hydrosteer-bench-store-" + std::to_string(::getpid()) +
                                      ".sqlite");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
  std::vector<campaign::CampaignRunRecord> batch(batch_size);
  for (std::size_t i = 0; i < batch_size; ++i) {
    campaign::CampaignRunRecord& run = batch[i];
    run.controller_index = i % 3;
    run.seed = 0x9E3779B97F4A7C15ULL * (i + 1);
    for (std::size_t p = 0; p < layout.parameter_keys.size(); ++p) {
      run.parameters.push_back(1.0 + 1e-3 * static_cast<double>(i + p));
    }
    run.status = i % 50 == 0 ? "diverged" : "completed";
    if (run.status != "completed") run.message = "position left the stroke at t = 2.317 s";
    for (std::size_t m = 0; m < layout.metric_names.size(); ++m) {
      run.metrics.push_back(1e-4 * static_cast<double>(i + 3 * m + 1));
    }
    run.wall_time_s = 2.9e-3;
  }
  std::size_t next = 0;
  {
    campaign::CampaignStore store = campaign::CampaignStore::create(file, "[campaign]\n", layout);
    for (auto _ : state) {
      state.PauseTiming();
      for (auto& run : batch) {
        run.run_index = next;
        run.sample_index = next / 3;
        ++next;
      }
      state.ResumeTiming();
      store.store(batch);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(next));
  }
  // Closed: the WAL is checkpointed into the file, which now holds every row once.
  state.counters["bytes_per_row"] =
      static_cast<double>(std::filesystem::file_size(file)) / static_cast<double>(next);
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
}
BENCHMARK(BM_CampaignStore)->ArgName("batch")->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hydrosteer::bench
