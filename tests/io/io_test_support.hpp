#pragma once
// Shared by the io tests: where the test data lives and a self-removing temporary directory.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "hydrosteer/app/simulate.hpp"

namespace hydrosteer::testing {

/// The source tree (CTest passes HYDROSTEER_SOURCE_DIR; see tests/CMakeLists.txt).
inline std::filesystem::path source_dir() {
  const char* dir = std::getenv("HYDROSTEER_SOURCE_DIR");
  return dir != nullptr ? std::filesystem::path(dir) : std::filesystem::path(HYDROSTEER_SOURCE_DIR_FALLBACK);
}

inline std::filesystem::path io_data(const std::string& name) {
  return source_dir() / "tests" / "io" / "data" / name;
}

/// A fresh empty directory, removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name = std::string("hydrosteer-") + (info ? info->name() : "test") + "-" +
                             std::to_string(::getpid());
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// Number of entries (files, directories) directly inside.
  [[nodiscard]] std::size_t entries() const {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(path_)) ++n;
    return n;
  }

 private:
  std::filesystem::path path_;
};

/// A simulate run as the CLI reports it: its exit status, and what it prints (the summary, or
/// the error).
struct SimulateOutcome {
  int exit_code = 0;
  std::string text;
  std::string warnings;
  std::optional<app::SimulateResult> result;  ///< empty for invalid input
};

/// The request for scenario `config` (file, built-in name or "" for the default) into `out`.
inline app::SimulateRequest simulate_request(std::string config, std::filesystem::path out,
                                             std::string controller = {}) {
  app::SimulateRequest request;
  request.scenario.config = std::move(config);
  request.scenario.controller = std::move(controller);
  request.out_dir = std::move(out);
  return request;
}

/// app::simulate as the CLI calls and prints it (app::guarded; "error: " for invalid input,
/// "internal error: " for anything else).
inline SimulateOutcome simulate_as_cli(const app::SimulateRequest& request) {
  auto g = app::guarded([&] { return app::simulate(request); });
  std::string text =
      g.result ? app::simulate_text(*g.result)
               : (g.code == app::ExitCode::kInvalidInput ? "error: " : "internal error: ") +
                     g.error + "\n";
  return {app::exit_status(g.code), std::move(text), g.result ? g.result->warnings : "",
          std::move(g.result)};
}

/// app::simulate writing every trace file (trace.csv, trace.mat, summary.json): the tests that
/// cover all outputs of a run (the CLI's default writes trace.mat only).
inline SimulateOutcome simulate_all(app::SimulateRequest request) {
  request.traces = io::TraceFormat::kAll;
  return simulate_as_cli(request);
}

}  // namespace hydrosteer::testing
