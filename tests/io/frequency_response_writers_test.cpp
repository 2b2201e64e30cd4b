// freqresp.csv/json and the linearised loop's .json/.mat: complete and readable (JSON parsed,
// .mat read back with matio: matrices in MATLAB's column-major order, names as cell arrays).
#include "hydrosteer/io/frequency_response_writers.hpp"

#include <matio.h>

#include <memory>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/step_response.hpp"
#include "hydrosteer/io/summary.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

struct MatFree {
  void operator()(mat_t* m) const { Mat_Close(m); }
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};

/// A small response: the proportional loop of the nominal scenario, 3 points, two amplitudes.
const analysis::FrequencyResponse& response() {
  static const analysis::FrequencyResponse r = [] {
    analysis::FrequencyResponseRequest q;
    q.what = analysis::ResponseKind::kClosedLoop;
    q.amplitudes = {0.01, 0.05};
    q.from_Hz = 1.0;
    q.to_Hz = 100.0;  // above the loop's -3 dB and -90 degree points: both found
    q.points = 5;
    q.threads = 1;
    return analysis::measure_frequency_response(analysis::make_experiment(sim::Scenario{}),
                                                nullptr, q);
  }();
  return r;
}

TEST(FrequencyResponseFiles, JsonHasEveryCurveItsFeaturesInHzAndNullForTheUndetermined) {
  const auto& r = response();
  const auto j = nlohmann::json::parse(analysis::frequency_response_json(r, "nominal"));
  EXPECT_EQ(j["format"], "hydrosteer-freqresp-1");
  EXPECT_EQ(j["what"], "closed-loop");
  ASSERT_EQ(j["curves"].size(), 2u);
  const auto& f = j["curves"][0]["features"];
  EXPECT_DOUBLE_EQ(f["minus_3dB_Hz"].get<double>(), r.curves[0].features.minus_3dB_Hz);
  EXPECT_DOUBLE_EQ(f["minus_90deg_Hz"].get<double>(), r.curves[0].features.minus_90deg_Hz);
  EXPECT_TRUE(f["natural_frequency_Hz"].is_null());  // actuator only
  EXPECT_EQ(j["curves"][0]["points"].size(), r.curves[0].points.size());
  EXPECT_TRUE(j["curves"][0]["points"][0]["coherence"].is_null());  // simulated: none
  ASSERT_EQ(j["amplitude_effects"].size(), 1u);
  EXPECT_TRUE(j["linearised"]["available"].get<bool>());
  EXPECT_EQ(j["linearised"]["curve"]["points"].size(), r.curves[0].points.size());
}

TEST(FrequencyResponseFiles, CsvHasTheDocumentedColumnsAndARowPerPointAndCurve) {
  const auto& r = response();
  std::istringstream text(frequency_response_csv(r));
  std::string header;
  std::getline(text, header);
  std::string expected;
  for (const auto c : kFrequencyResponseCsvColumns) {
    if (!expected.empty()) expected += ',';
    expected += c;
  }
  EXPECT_EQ(header, expected);
  std::size_t rows = 0;
  for (std::string line; std::getline(text, line);) ++rows;
  std::size_t points = r.linearised_curve ? r.linearised_curve->points.size() : 0;
  for (const auto& c : r.curves) points += c.points.size();
  EXPECT_EQ(rows, points);
}

TEST(LinearisedLoopFiles, MatHoldsBothSystemsColumnMajorWithTheirNames) {
  const auto& loop = response().linearised;
  ASSERT_TRUE(loop.linearised);
  for (const MatVersion version : {MatVersion::kV5, MatVersion::kV73}) {
    testing::TempDir dir;
    const auto file = dir.path() / "linearised_loop.mat";
    write_linearised_loop_mat(file, loop, version);
    std::unique_ptr<mat_t, MatFree> mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
    ASSERT_TRUE(mat);
    std::unique_ptr<matvar_t, MatFree> closed(Mat_VarRead(mat.get(), "closed_loop"));
    ASSERT_TRUE(closed);
    const matvar_t* a = Mat_VarGetStructFieldByName(closed.get(), "A", 0);
    ASSERT_NE(a, nullptr);
    const auto& m = loop.closed_loop;
    ASSERT_EQ(a->dims[0], static_cast<std::size_t>(m.a.rows()));
    ASSERT_EQ(a->dims[1], static_cast<std::size_t>(m.a.cols()));
    const auto* data = static_cast<const double*>(a->data);
    EXPECT_EQ(data[1], m.a(1, 0));  // column-major: the second entry is row 2, column 1
    EXPECT_EQ(data[a->dims[0]], m.a(0, 1));
    const matvar_t* b = Mat_VarGetStructFieldByName(closed.get(), "B", 0);
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(b->dims[1], m.input_names.size());
    const matvar_t* ts = Mat_VarGetStructFieldByName(closed.get(), "Ts", 0);
    ASSERT_NE(ts, nullptr);
    EXPECT_EQ(static_cast<const double*>(ts->data)[0], m.sample_time_s);
    matvar_t* names = Mat_VarGetStructFieldByName(closed.get(), "input_names", 0);
    ASSERT_NE(names, nullptr);
    ASSERT_EQ(names->class_type, MAT_C_CELL);
    ASSERT_EQ(names->dims[0], m.input_names.size());
    for (std::size_t i = 0; i < m.input_names.size(); ++i) {
      const matvar_t* item = Mat_VarGetCell(names, static_cast<int>(i));
      ASSERT_NE(item, nullptr);
      ASSERT_EQ(item->class_type, MAT_C_CHAR);
      // matio reads text back as 8- or 16-bit characters, by version (ASCII names either way).
      std::string got;
      const auto* bytes = static_cast<const unsigned char*>(item->data);
      for (std::size_t c = 0; c < item->dims[1]; ++c) {
        got += static_cast<char>(bytes[c * static_cast<std::size_t>(item->data_size)]);
      }
      EXPECT_EQ(got, m.input_names[i]);
    }
    std::unique_ptr<matvar_t, MatFree> open(Mat_VarRead(mat.get(), "open_loop_at_command"));
    ASSERT_TRUE(open);
  }
}

TEST(LinearisedLoopFiles, JsonHoldsTheMatricesAsRows) {
  const auto& loop = response().linearised;
  const auto j = nlohmann::json::parse(linearised_loop_json(loop));
  EXPECT_EQ(j["format"], "hydrosteer-state-space-1");
  const auto& a = j["closed_loop"]["A"];
  ASSERT_EQ(a.size(), static_cast<std::size_t>(loop.closed_loop.a.rows()));
  EXPECT_DOUBLE_EQ(a[1][0].get<double>(), loop.closed_loop.a(1, 0));
  EXPECT_EQ(j["closed_loop"]["state_names"].size(), loop.closed_loop.state_names.size());
  EXPECT_DOUBLE_EQ(j["open_loop_at_command"]["sample_time_s"].get<double>(), 1e-3);
}

}  // namespace
}  // namespace hydrosteer::io

namespace hydrosteer::io {
namespace {

// A smooth-step reference's summary carries the step-response metrics of the true position
// (analysis::step_metrics, tested against analytic responses in tests/analysis); any other
// reference's summary has no step_response.
TEST(Summary, AStepReferenceHasItsStepResponseMetrics) {
  sim::Scenario s;
  s.simulation.duration_s = 2.0;
  s.reference = sim::SmoothStepReference{0.005, 0.2, 0.005, 0.0};
  analysis::RunOptions options;
  options.record_trace = true;
  const auto outcome = analysis::run(analysis::make_experiment(s), options);
  const auto j = nlohmann::json::parse(summary_json(s, outcome));
  const auto& step = j["step_response"];
  ASSERT_TRUE(step.is_object()) << step;
  const auto trace = outcome.trace->column("position_m");
  const auto time = outcome.trace->column("time_s");
  const auto m = analysis::step_metrics(
      time, trace, analysis::step_spec(std::get<sim::SmoothStepReference>(s.reference), 2.0));
  EXPECT_DOUBLE_EQ(step["rise_time_s"].get<double>(), m.rise_time_s);
  EXPECT_DOUBLE_EQ(step["settling_time_s"].get<double>(), m.settling_time_s);
  EXPECT_DOUBLE_EQ(step["reference"]["final_m"].get<double>(), 0.005);
  EXPECT_GT(m.rise_time_s, 0.0);
  EXPECT_TRUE(step["settled"].get<bool>());
  s.reference = sim::SineReference{};
  const auto sine = analysis::run(analysis::make_experiment(s), options);
  EXPECT_FALSE(nlohmann::json::parse(summary_json(s, sine)).contains("step_response"));
}

}  // namespace
}  // namespace hydrosteer::io
