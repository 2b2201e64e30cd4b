/// System identification (docs/identification.md, "Performance"): wall time of the pipelines on
/// rig A's logs (tests/identify/data), as `hydrosteer identify` and `identify validate` run them
/// without the figures (the Python plotting is not the method's time).
///
///   BM_IdentifyRigA   identify on the 30 s training log (30 000 rows, the rig file's 8 free
///                     parameters, 2 threads): issue 23 asks for at most 30 s on 2 cores
///   BM_ValidateRigA   the identified model replayed on the 20 s validation log: under 1 s
///
/// Wall time (UseRealTime): the least squares runs on Ceres' threads, not the benchmark's.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <unistd.h>

#include "hydrosteer/app/identify.hpp"

namespace hydrosteer::bench {
namespace {

std::filesystem::path source(const std::string& relative) {
  return std::filesystem::path(HYDROSTEER_BENCH_SOURCE_DIR) / relative;
}

std::filesystem::path scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("hydrosteer_bench_" + name + "_" + std::to_string(::getpid()));
}

app::IdentifyRequest rig_a_request(const std::filesystem::path& out) {
  app::IdentifyRequest request;
  request.log = source("tests/identify/data/rigA_train.csv");
  request.rig = source("rigs/hopsan_rigA.toml").string();
  request.out_dir = out;
  request.figures = false;
  request.settings.threads = 2;
  return request;
}

void BM_IdentifyRigA(benchmark::State& state) {
  const std::filesystem::path out = scratch("identify");
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    const app::IdentifyResult result = app::identify(rig_a_request(out));
    if (result.exit_code != app::ExitCode::kOk) state.SkipWithError("identify failed");
  }
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_IdentifyRigA)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_ValidateRigA(benchmark::State& state) {
  const std::filesystem::path identified = scratch("identified");
  std::filesystem::remove_all(identified);
  if (app::identify(rig_a_request(identified)).exit_code != app::ExitCode::kOk) {
    state.SkipWithError("identify failed");
    return;
  }
  app::ValidateRequest request;
  request.model = (identified / app::kIdentifiedScenarioFile).string();
  request.log = source("tests/identify/data/rigA_valid.csv");
  request.out_dir = scratch("validate");
  request.figures = false;
  for (auto _ : state) {
    std::filesystem::remove_all(request.out_dir);
    const app::ValidateResult result = app::validate_model(request);
    if (result.exit_code != app::ExitCode::kOk) state.SkipWithError("validate failed");
  }
  std::filesystem::remove_all(request.out_dir);
  std::filesystem::remove_all(identified);
}
BENCHMARK(BM_ValidateRigA)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

}  // namespace
}  // namespace hydrosteer::bench
