/// Campaign sampling, per run: what a campaign pays before a run starts.
///
///   BM_SamplingPlanSample/method:M   one sample of 8 random parameters (M = 0 Monte Carlo,
///                                    1 Latin hypercube over 10000 draws) on a 2-axis grid
///   BM_SampleScenario                campaign::sample_scenario of robustness_20pct.toml (8
///                                    parameters): the base copied, the values set, the noise
///                                    re-seeded
/// Items per second are samples per second.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <vector>

#include "hydrosteer/campaign/sampling.hpp"
#include "hydrosteer/campaign/config.hpp"

namespace hydrosteer::bench {
namespace {

void BM_SamplingPlanSample(benchmark::State& state) {
  campaign::SamplingPlan plan;
  plan.method = static_cast<campaign::SamplingMethod>(state.range(0));
  plan.seed = 7;
  plan.draws = 10000;
  plan.grid = {{"g0", {1.0, 2.0, 3.0}}, {"g1", {0.5, 0.7}}};
  const campaign::Distribution kinds[] = {
      {.kind = campaign::DistributionKind::uniform, .lower = 80.0, .upper = 120.0},
      {.kind = campaign::DistributionKind::log_uniform, .lower = 50.0, .upper = 600.0},
      {.kind = campaign::DistributionKind::normal, .mean = 0.0, .std_dev = 1.0e4},
      {.kind = campaign::DistributionKind::truncated_normal, .mean = 7e8, .std_dev = 1e8,
       .lower = 5e8, .upper = 9e8}};
  for (int j = 0; j < 8; ++j) plan.random.push_back({"p", kinds[j % 4]});
  std::vector<double> values(plan.grid.size() + plan.random.size());
  std::size_t index = 0;
  for (auto _ : state) {
    plan.sample(index, values);
    benchmark::DoNotOptimize(values.data());
    index = (index + 7919) % plan.sample_count();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SamplingPlanSample)->ArgName("method")->Arg(0)->Arg(1);

void BM_SampleScenario(benchmark::State& state) {
  const auto file = std::filesystem::path(HYDROSTEER_BENCH_SOURCE_DIR) / "scenarios" /
                    "campaigns" / "robustness_20pct.toml";
  const campaign::Campaign campaign = campaign::load_campaign(file);
  std::size_t index = 0;
  for (auto _ : state) {
    sim::Scenario s = campaign::sample_scenario(campaign, index);
    benchmark::DoNotOptimize(&s);
    index = (index + 1) % campaign.plan.sample_count();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SampleScenario);

}  // namespace
}  // namespace hydrosteer::bench
