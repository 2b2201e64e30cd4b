// The trace and summary files are complete and readable: CSV read back with the io CSV reader,
// .mat read back with matio, JSON parsed with nlohmann-json; failures leave no file.
#include <matio.h>

#include <fstream>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/app/scenario_runner.hpp"
#include "hydrosteer/io/atomic_file.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/run_outputs.hpp"
#include "hydrosteer/io/summary.hpp"
#include "io_test_support.hpp"
#include "mat_file.hpp"  // src/io: the plug-in's value tree

namespace hydrosteer::io {
namespace {

/// A short nominal run (0.1 s): enough rows to compare, fast under sanitizers.
struct ShortRun {
  sim::Scenario scenario = [] {
    sim::Scenario s = builtin_scenario("nominal");
    s.simulation.duration_s = 0.1;
    return s;
  }();
  analysis::RunOutcome outcome = app::run_scenario(scenario);
};

TEST(TraceCsv, ReadsBackBitForBit) {
  testing::TempDir dir;
  const ShortRun run;
  ASSERT_TRUE(run.outcome.result.ok());
  const auto file = dir.path() / "trace.csv";
  write_trace_csv(file, *run.outcome.trace);
  const CsvTable table = read_csv(file);
  ASSERT_EQ(table.header, run.outcome.trace->column_names());
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    const auto column = run.outcome.trace->column(c);
    ASSERT_EQ(table.columns[c].size(), column.size());
    for (std::size_t r = 0; r < column.size(); ++r) {
      ASSERT_EQ(table.columns[c][r], column[r]) << table.header[c] << " row " << r;
    }
  }
}

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};

void expect_mat_equals_trace(const std::filesystem::path& file, const sim::TraceRecorder& trace) {
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
  ASSERT_TRUE(mat) << file;
  std::unique_ptr<matvar_t, VarFreer> record(Mat_VarRead(mat.get(), "trace"));
  ASSERT_TRUE(record);
  ASSERT_EQ(record->class_type, MAT_C_STRUCT);
  EXPECT_EQ(Mat_VarGetNumberOfFields(record.get()), trace.column_count());
  for (std::size_t c = 0; c < trace.column_count(); ++c) {
    const std::string& name = trace.column_names()[c];
    matvar_t* field = Mat_VarGetStructFieldByName(record.get(), name.c_str(), 0);
    ASSERT_NE(field, nullptr) << name;
    ASSERT_EQ(field->class_type, MAT_C_DOUBLE) << name;
    ASSERT_EQ(field->dims[0], trace.rows()) << name;
    ASSERT_EQ(field->dims[1], 1u) << name;
    const auto* data = static_cast<const double*>(field->data);
    const auto column = trace.column(c);
    for (std::size_t r = 0; r < trace.rows(); ++r) ASSERT_EQ(data[r], column[r]) << name;
  }
}

TEST(TraceMat, Version5ReadsBackWithMatio) {
  testing::TempDir dir;
  const ShortRun run;
  const auto file = dir.path() / "trace.mat";
  write_trace_mat(file, *run.outcome.trace, MatVersion::kV5);
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
  ASSERT_TRUE(mat);
  EXPECT_EQ(Mat_GetVersion(mat.get()), MAT_FT_MAT5);
  mat.reset();
  expect_mat_equals_trace(file, *run.outcome.trace);
}

TEST(TraceMat, Version73ReadsBackWithMatio) {
  testing::TempDir dir;
  const ShortRun run;
  const auto file = dir.path() / "trace73.mat";
  write_trace_mat(file, *run.outcome.trace, MatVersion::kV73);  // Debian's matio has HDF5
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
  ASSERT_TRUE(mat);
  EXPECT_EQ(Mat_GetVersion(mat.get()), MAT_FT_MAT73);
  mat.reset();
  expect_mat_equals_trace(file, *run.outcome.trace);
}

// The plug-in's value kinds (mat_file.hpp), which a settings struct is made of: nested structs,
// double rows and columns, an empty [], logicals and text, in both versions.
TEST(MatPlugin, WritesEveryValueKindAndReadsBackWithMatio) {
  for (const MatVersion version : {MatVersion::kV5, MatVersion::kV73}) {
    testing::TempDir dir;
    const auto file = dir.path() / "values.mat";
    const std::vector<double> column = {1.5, -2.25, 1e-300};
    using detail::MatStruct;
    detail::write_mat_file(
        file, version,
        {{"settings",
          MatStruct{{"gain", detail::MatRow{0.7}},
                    {"empty", detail::MatRow{}},
                    {"enabled", true},
                    {"name", std::string("paper_4_2_1")},
                    {"inner", MatStruct{{"values", detail::MatRow{1.0, 2.0, 3.0}}}}}},
         {"column", detail::MatColumn{column}}});
    std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
    ASSERT_TRUE(mat) << file;
    std::unique_ptr<matvar_t, VarFreer> settings(Mat_VarRead(mat.get(), "settings"));
    ASSERT_TRUE(settings);
    ASSERT_EQ(settings->class_type, MAT_C_STRUCT);
    const matvar_t* gain = Mat_VarGetStructFieldByName(settings.get(), "gain", 0);
    ASSERT_NE(gain, nullptr);
    EXPECT_EQ(gain->dims[0] * gain->dims[1], 1u);
    EXPECT_EQ(static_cast<const double*>(gain->data)[0], 0.7);
    const matvar_t* empty = Mat_VarGetStructFieldByName(settings.get(), "empty", 0);
    ASSERT_NE(empty, nullptr);
    EXPECT_EQ(empty->dims[0] * empty->dims[1], 0u);
    const matvar_t* enabled = Mat_VarGetStructFieldByName(settings.get(), "enabled", 0);
    ASSERT_NE(enabled, nullptr);
    EXPECT_TRUE(enabled->isLogical);
    EXPECT_EQ(static_cast<const unsigned char*>(enabled->data)[0], 1);
    const matvar_t* name = Mat_VarGetStructFieldByName(settings.get(), "name", 0);
    ASSERT_NE(name, nullptr);
    ASSERT_EQ(name->class_type, MAT_C_CHAR);
    EXPECT_EQ(name->dims[1], std::string("paper_4_2_1").size());
    matvar_t* inner = Mat_VarGetStructFieldByName(settings.get(), "inner", 0);
    ASSERT_NE(inner, nullptr);
    const matvar_t* values = Mat_VarGetStructFieldByName(inner, "values", 0);
    ASSERT_NE(values, nullptr);
    EXPECT_EQ(values->dims[0], 1u);
    ASSERT_EQ(values->dims[1], 3u);
    EXPECT_EQ(static_cast<const double*>(values->data)[2], 3.0);
    std::unique_ptr<matvar_t, VarFreer> back(Mat_VarRead(mat.get(), "column"));
    ASSERT_TRUE(back);
    ASSERT_EQ(back->dims[0], 3u);
    EXPECT_EQ(back->dims[1], 1u);
    for (std::size_t i = 0; i < column.size(); ++i) {
      EXPECT_EQ(static_cast<const double*>(back->data)[i], column[i]);
    }
  }
}

TEST(MatPlugin, IsFoundNextToTheBuildTreesPrograms) {
  // The test binary lives in <build>/bin; the plug-in in <build>/lib/hydrosteer (the install
  // layout), found relative to the executable, not through a search path.
  const std::filesystem::path loaded = detail::mat_plugin_path();
  EXPECT_EQ(loaded.filename(), "libhydrosteer_matio.so");
  EXPECT_EQ(loaded.parent_path().filename(), "hydrosteer");
}

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

TEST(Summary, HoldsScenarioSettingsStatusFinalStateAndMetrics) {
  testing::TempDir dir;
  const ShortRun run;
  const auto files = write_run_outputs(dir.path(), run.scenario, run.outcome);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(dir.entries(), 3u);  // no temporaries left
  const auto j = read_json(dir.path() / "summary.json");
  EXPECT_EQ(j["scenario"]["name"], "nominal");
  EXPECT_EQ(j["run"]["status"], "completed");
  EXPECT_EQ(j["run"]["ok"], true);
  EXPECT_EQ(j["run"]["rows"], run.outcome.trace->rows());
  EXPECT_EQ(j["run"]["stop_time_s"].get<double>(), run.outcome.result.stop_time_s);
  EXPECT_EQ(j["settings"]["plant"]["cylinder"]["stroke_m"].get<double>(),
            run.scenario.plant.cylinder.stroke_m);
  EXPECT_EQ(j["settings"]["simulation"]["integrator"], "rk4");
  EXPECT_EQ(j["settings"]["controller"]["type"], "proportional");
  EXPECT_EQ(j["settings"]["reference"]["kind"], "sine");
  EXPECT_TRUE(j["settings"]["disturbance"]["on_s"].is_null());  // "always": -inf
  EXPECT_EQ(j["final_state"]["position_m"].get<double>(),
            run.outcome.result.final_state.position());
  // Metrics recomputed here from the trace columns, by their definition.
  const auto y = run.outcome.trace->column("position_m");
  const auto r = run.outcome.trace->column("reference_position_m");
  double peak = 0.0;
  double squares = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    peak = std::max(peak, std::abs(y[k] - r[k]));
    squares += (y[k] - r[k]) * (y[k] - r[k]);
  }
  EXPECT_DOUBLE_EQ(j["metrics"]["peak_abs_tracking_error_m"].get<double>(), peak);
  EXPECT_DOUBLE_EQ(j["metrics"]["rms_tracking_error_m"].get<double>(),
                   std::sqrt(squares / static_cast<double>(y.size())));
  EXPECT_GT(peak, 0.0);
  // The command is the voltage that reaches the valve (after the D/A), as in every other
  // metric hydrosteer reports (analysis/metrics.hpp), not the controller's raw output.
  const auto u = run.outcome.trace->column("applied_voltage_V");
  double peak_u = 0.0;
  for (const double v : u) peak_u = std::max(peak_u, std::abs(v));
  EXPECT_DOUBLE_EQ(j["metrics"]["peak_abs_command_V"].get<double>(), peak_u);
  EXPECT_EQ(j["metrics"]["peak_abs_command_V"].get<double>(),
            run.outcome.metrics.whole_run.peak_abs_command_V);
}

TEST(Summary, ADivergedRunIsWrittenWithItsFailureStatus) {
  testing::TempDir dir;
  ShortRun run;
  run.outcome.result.status = sim::RunStatus::kDiverged;  // as the simulator reports it
  write_run_outputs(dir.path(), run.scenario, run.outcome);
  const auto j = read_json(dir.path() / "summary.json");
  EXPECT_EQ(j["run"]["status"], "diverged");
  EXPECT_EQ(j["run"]["ok"], false);
  EXPECT_EQ(read_csv(dir.path() / "trace.csv").columns.front().size(), run.outcome.trace->rows());
}

TEST(AtomicOutput, NothingIsLeftWhenTheSetIsNotCommitted) {
  testing::TempDir dir;
  {
    AtomicFileSet set;
    std::ofstream(set.add(dir.path() / "a.txt")) << "partial";
    std::ofstream(set.add(dir.path() / "b.txt")) << "partial";
    EXPECT_EQ(dir.entries(), 2u);  // the temporaries exist while writing
  }  // e.g. an exception unwinds here
  EXPECT_EQ(dir.entries(), 0u);
}

TEST(AtomicOutput, AFailedRenameTakesBackTheWholeSet) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir.path() / "b.txt" / "occupied");  // rename onto it fails
  AtomicFileSet set;
  std::ofstream(set.add(dir.path() / "a.txt")) << "one";
  std::ofstream(set.add(dir.path() / "b.txt")) << "two";
  EXPECT_THROW(set.commit(), OutputError);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "a.txt"));
  EXPECT_EQ(dir.entries(), 1u);  // only the obstacle we made
}

TEST(AtomicOutput, AnUnwritableDirectoryGivesAnOutputErrorAndNoFiles) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "plain_file") << "x";
  const ShortRun run;
  EXPECT_THROW(write_run_outputs(dir.path() / "plain_file" / "out", run.scenario, run.outcome),
               OutputError);
  EXPECT_EQ(dir.entries(), 1u);
}

}  // namespace
}  // namespace hydrosteer::io
