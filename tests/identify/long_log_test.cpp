// Long logs (issue 23, "a 3-hour log read within the run budget"): what identify and validate
// hold per row is one rule (app::kLogDerivedBytesPerRow, with the log's values), counted against
// the memory budget before the log is read, so a log that cannot fit is refused from its size
// after its first 1024 rows, with the file, the line, the bound and how many rows would fit.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "hydrosteer/analysis/preflight.hpp"
#include "hydrosteer/app/identify.hpp"
#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"
#include "identify_support.hpp"

namespace hydrosteer::testing {
namespace {

/// The columns identify keeps of rig A's log: time, command, position, reference, p1, p2.
constexpr double kRigAKeptColumns = 6.0;

double long_log_row_bytes() {
  return io::csv_table_bytes(1.0, kRigAKeptColumns) + app::kLogDerivedBytesPerRow;
}

/// Writes a log of `rows` rows at 1 kHz: rig A's training rows over and over, the time column
/// rewritten (t = i ms), streamed to the file in blocks.
std::filesystem::path write_long_log(const std::filesystem::path& file, std::size_t rows) {
  const std::vector<std::string> lines = read_lines(rig_a_log("train"));
  std::vector<std::string> tails;  // each data row after its time cell, comma included
  std::string header;
  for (const auto& line : lines) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = line;
      continue;
    }
    tails.push_back(line.substr(line.find(',')));
  }
  std::FILE* out = std::fopen(file.c_str(), "wb");
  if (out == nullptr) throw std::runtime_error("cannot write " + file.string());
  fmt::memory_buffer block;
  fmt::format_to(std::back_inserter(block), "{}\n", header);
  for (std::size_t i = 0; i < rows; ++i) {
    fmt::format_to(std::back_inserter(block), "{}.{:03d}{}\n", i / 1000, i % 1000,
                   tails[i % tails.size()]);
    if (block.size() > (1u << 20)) {
      std::fwrite(block.data(), 1, block.size(), out);
      block.clear();
    }
  }
  std::fwrite(block.data(), 1, block.size(), out);
  std::fclose(out);
  return file;
}

TEST(LongLog, AThreeHourLogIsRefusedUpFrontNamingTheFileAndTheBound) {
  TempDir dir;
  constexpr std::size_t kThreeHoursAt1kHz = 3 * 3600 * 1000 + 1;  // 10.8 M rows
  const auto log = write_long_log(dir.path() / "three_hours.csv", kThreeHoursAt1kHz);
  ASSERT_GT(std::filesystem::file_size(log), 500'000'000u);
  const double budget = analysis::trace_memory_budget_bytes();
  const double fitting_rows = std::floor(budget / long_log_row_bytes());
  ASSERT_LT(fitting_rows, static_cast<double>(kThreeHoursAt1kHz));  // 2 GiB: 6.4 M rows fit

  app::IdentifyRequest identify;
  identify.log = log;
  identify.rig = rig_a_file().string();
  identify.overrides = {{"identify.duration_s", "0", "test"}};
  identify.out_dir = dir.path() / "identified";
  identify.figures = false;
  app::ValidateRequest validate;
  validate.model = rig_a_file().string();
  validate.log = log;
  validate.overrides = identify.overrides;
  validate.out_dir = dir.path() / "validated";
  validate.figures = false;
  const auto expect_refusal = [&](const auto& run, const std::filesystem::path& out_dir) {
    try {
      run();
      ADD_FAILURE() << "a 3-hour log was accepted";
    } catch (const io::InputError& e) {
      const std::string what = e.what();
      // Refused from the file's size once 1024 rows show a row's length (line 1025: the
      // header and 1024 rows), not after reading 10.8 M rows.
      EXPECT_NE(what.find(log.string() + ":1025:"), std::string::npos) << what;
      EXPECT_NE(what.find(fmt::format("at most {:.0f} rows fit", fitting_rows)), std::string::npos)
          << what;
      EXPECT_NE(what.find("app::kLogDerivedBytesPerRow"), std::string::npos) << what;
      EXPECT_NE(what.find("more than the budget of"), std::string::npos) << what;
    }
    EXPECT_FALSE(std::filesystem::exists(out_dir));  // nothing written
  };
  expect_refusal([&] { (void)app::identify(identify); }, identify.out_dir);
  expect_refusal([&] { (void)app::validate_model(validate); }, validate.out_dir);
}

TEST(LongLog, TheRowsTheRefusalNamesAreAccepted) {
  // Rig A's valid log (20 001 rows) under a budget of that many rows less one is refused with
  // "at most 20000 rows fit"; the budget of its rows accepts it: the message says what would
  // be valid.
  TempDir dir;
  constexpr double kValidRows = 20001.0;
  app::ValidateRequest validate;
  validate.model = rig_a_file().string();
  validate.log = rig_a_log("valid");
  validate.figures = false;
  validate.out_dir = dir.path() / "short";
  validate.log_memory_budget_bytes = (kValidRows - 1.0) * long_log_row_bytes();
  try {
    (void)app::validate_model(validate);
    ADD_FAILURE() << "a log over its budget was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 20000 rows fit"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(validate.out_dir));
  validate.out_dir = dir.path() / "enough";
  validate.log_memory_budget_bytes = kValidRows * long_log_row_bytes();
  const app::ValidateResult validated = app::validate_model(validate);
  EXPECT_EQ(validated.exit_code, app::ExitCode::kOk);
}

}  // namespace
}  // namespace hydrosteer::testing
