// Bad logs and bad rig files (issue 23, "Done when"): each is refused with the file, the line or
// column and what is wrong, exit 2 and nothing written; a constant command ends with exit 1
// and the identifiability finding, nothing written either.
#include <cmath>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "hydrosteer/app/identify.hpp"
#include "hydrosteer/io/error.hpp"
#include "identify_support.hpp"

namespace hydrosteer::testing {
namespace {

constexpr std::size_t kHeaderLine = 1;  // 0-based: line 0 is the '#' comment of rig A's logs
constexpr std::size_t kRows = 2000;     // 2 s of rig A's training log

/// The first kRows rows of rig A's training log, `edit` applied to the cells of data row i
/// (0-based) at file line i + 3.
template <class Edit>
std::filesystem::path cut_log(const TempDir& dir, Edit&& edit, std::size_t rows = kRows) {
  auto lines = read_lines(rig_a_log("train"));
  lines.resize(kHeaderLine + 1 + rows);
  for (std::size_t i = 0; i < rows; ++i) {
    auto cells = cells_of(lines[kHeaderLine + 1 + i]);
    edit(i, cells);
    lines[kHeaderLine + 1 + i] = line_of(cells);
  }
  return write_lines(dir.path() / "log.csv", lines);
}

struct Outcome {
  std::string error;  ///< the InputError's text, empty when none was thrown
  app::ExitCode code = app::ExitCode::kOk;
  std::string text;
  std::size_t files_in_out = 0;
};

Outcome identify(const TempDir& dir, const std::filesystem::path& log,
                 std::vector<io::ScenarioOverride> overrides = {}) {
  app::IdentifyRequest request;
  request.log = log;
  request.rig = rig_a_file().string();
  request.out_dir = dir.path() / "out";
  request.overrides = std::move(overrides);
  Outcome out;
  try {
    const auto result = app::identify(request);
    out.code = result.exit_code;
    out.text = result.text;
  } catch (const io::InputError& e) {
    out.error = e.what();
    out.code = app::exit_code_for(e);
  }
  // Nothing written: not even the directory (an existing one would count its entries + 1).
  out.files_in_out = std::filesystem::exists(request.out_dir)
                         ? 1 + static_cast<std::size_t>(std::distance(
                                   std::filesystem::directory_iterator(request.out_dir),
                                   std::filesystem::directory_iterator{}))
                         : 0;
  return out;
}

/// Refused as invalid input, the message holding `where` and `what`, --out never created.
void expect_refused(const Outcome& o, const std::string& where, const std::string& what) {
  EXPECT_EQ(o.code, app::ExitCode::kInvalidInput) << o.error << o.text;
  EXPECT_NE(o.error.find(where), std::string::npos) << o.error;
  EXPECT_NE(o.error.find(what), std::string::npos) << o.error;
  EXPECT_EQ(o.files_in_out, 0u) << "an output directory was created or written";
}

TEST(BadLog, NanAndEmptyCellsNameTheLineAndColumn) {
  TempDir dir;
  const auto nan_log = cut_log(dir, [](std::size_t i, auto& c) { if (i == 500) c[4] = "nan"; });
  expect_refused(identify(dir, nan_log), nan_log.string() + ":503:",
                 "p1_Pa: 'nan' is not a finite number");
  const auto empty = cut_log(dir, [](std::size_t i, auto& c) { if (i == 700) c[2] = ""; });
  expect_refused(identify(dir, empty), empty.string() + ":703:",
                 "command_V: empty cell: every row needs a finite number in every column");
}

TEST(BadLog, TimeMustIncreaseOnTheControlPeriodWithoutGaps) {
  TempDir dir;
  const auto backwards = cut_log(dir, [](std::size_t i, auto& c) { if (i == 900) c[0] = "0.898"; });
  expect_refused(identify(dir, backwards), backwards.string() + ":903:1: t_s:",
                 "time must increase strictly from row to row: 0.898 s follows 0.899 s");
  const auto gap = cut_log(dir, [](std::size_t i, auto& c) {
    if (i >= 1200) c[0] = fmt::format("{:.3f}", 0.001 * static_cast<double>(i + 1));
  });
  expect_refused(identify(dir, gap), gap.string() + ":1203: t_s:",
                 "irregular time: 1.201 s follows 1.199 s (a step of 0.002 s)");
}

TEST(BadLog, AMissingColumnIsNamedWithTheHeader) {
  TempDir dir;
  auto lines = read_lines(rig_a_log("train"));
  lines.resize(kHeaderLine + 1 + kRows);
  lines[kHeaderLine] = "t_s,reference_m,command_V,position_m,p1_Pa,pressure_2";
  const auto log = write_lines(dir.path() / "log.csv", lines);
  expect_refused(identify(dir, log), log.string() + ":2:",
                 "no column 'p2_Pa'; did you mean 'p1_Pa'? columns: t_s, reference_m, "
                 "command_V, position_m, p1_Pa, pressure_2");
}

TEST(BadLog, ALogShorterThanItsExperimentOrThanTwoSegments) {
  TempDir dir;
  const auto log = cut_log(dir, [](std::size_t, auto&) {});
  expect_refused(identify(dir, log, {io::parse_override("identify.duration_s=30")}),
                 log.string() + ":2002: t_s:",
                 "the log covers 1.999 s (2000 rows), shorter than its experiment "
                 "(identify.duration_s = 30 s): was the run cut short?");
  const auto tiny = cut_log(dir, [](std::size_t, auto&) {}, 150);
  expect_refused(identify(dir, tiny), tiny.string(),
                 "the log's 150 rows hold 1 segment(s) of 100 samples (identify.segment_s = "
                 "0.1 s); the fit needs at least 2");
}

TEST(BadLog, PressuresInBarDeclaredAsPascalAreOutOfAnyPlausibleRange) {
  TempDir dir;
  const auto log = cut_log(dir, [](std::size_t, auto& c) {
    c[4] = fmt::format("{:.5f}", std::stod(c[4]) / 1.0e5);
    c[5] = fmt::format("{:.5f}", std::stod(c[5]) / 1.0e5);
  });
  const Outcome o = identify(dir, log);
  expect_refused(o, log.string() + ":3: p1_Pa:", "these pressures cannot be the rig's");
  EXPECT_NE(o.error.find("is the column's unit right ([identify.units] pressure1 = 'Pa'"),
            std::string::npos)
      << o.error;
  // The same file with the unit stated is read: it gets past the check (into the fit, which
  // this test does not wait for: a duration the log cannot cover stops it right after).
  const Outcome bar = identify(dir, log, {io::parse_override("identify.units.pressure1=bar"),
                                          io::parse_override("identify.units.pressure2=bar"),
                                          io::parse_override("identify.duration_s=5")});
  EXPECT_NE(bar.error.find("shorter than its experiment"), std::string::npos) << bar.error;
}

TEST(BadLog, ACommandSaturatedForMostOfTheLogIsRefused) {
  TempDir dir;
  const auto log = cut_log(dir, [](std::size_t i, auto& c) { if (i % 3 != 0) c[2] = "10.0"; });
  expect_refused(identify(dir, log), log.string() + ":2: command_V:",
                 "the command is at its limit (+-10 V) in 67 % of the rows, more than 50 %");
}

TEST(BadLog, AConstantCommandEndsWithTheIdentifiabilityFindingAndNoOutput) {
  TempDir dir;
  const auto log = cut_log(dir, [](std::size_t, auto& c) { c[2] = "0.25"; });
  const Outcome o = identify(dir, log);
  EXPECT_TRUE(o.error.empty()) << o.error;
  EXPECT_EQ(o.code, app::ExitCode::kRunFailed);
  EXPECT_NE(o.text.find("the command is constant (0.25 V in all 2000 rows): nothing excites the "
                        "plant, so no parameter can be identified from this log"),
            std::string::npos)
      << o.text;
  EXPECT_EQ(o.files_in_out, 0u);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
}

TEST(BadRigFile, FreeParametersAreCheckedAtLoadWithTheirKey) {
  TempDir dir;
  const auto log = cut_log(dir, [](std::size_t, auto&) {});
  expect_refused(identify(dir, log, {app::free_override("plant.load.mas_kg")}),
                 "--free plant.load.mas_kg", "did you mean 'plant.load.mass_kg'?");
  expect_refused(identify(dir, log, {app::free_override("plant.load.mass_kg=140:60")}),
                 "--free plant.load.mass_kg=140:60",
                 "the interval [140, 60] kg must be finite with lower < upper");
  expect_refused(identify(dir, log, {app::free_override("plant.load.mass_kg=150:200")}),
                 "--free plant.load.mass_kg=150:200",
                 "the rig file's value 100 kg (where the fit starts) lies outside the interval "
                 "[150, 200]");
  expect_refused(identify(dir, log, {app::free_override("plant.load.end_stop_damping_N_s_per_m")}),
                 "--free plant.load.end_stop_damping_N_s_per_m",
                 "has no default interval: give its bounds");
  expect_refused(identify(dir, log, {io::parse_override("identify.colums.time=t")}),
                 "--set identify.colums.time=t", "unknown key");
}

}  // namespace
}  // namespace hydrosteer::testing
