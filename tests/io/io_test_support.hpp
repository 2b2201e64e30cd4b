#pragma once
// Shared by the io tests: where the test data lives and a self-removing temporary directory.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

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

/// app::simulate writing every trace file (trace.csv, trace.mat, summary.json): the tests that
/// cover all outputs of a run (the CLI's default writes trace.mat only).
inline app::SimulateReport simulate_all(app::SimulateRequest request) {
  request.traces = io::TraceFormat::kAll;
  return app::simulate(request);
}

}  // namespace hydrosteer::testing
