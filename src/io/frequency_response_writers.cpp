#include "hydrosteer/io/frequency_response_writers.hpp"

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/version.hpp"
#include "mat_file.hpp"

namespace hydrosteer::io {

namespace {

using nlohmann::json;

json number(double value) { return std::isfinite(value) ? json(value) : json(); }

json matrix_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(number(m(r, c)));
    rows.push_back(std::move(row));
  }
  return rows;
}

json system_json(const analysis::StateSpaceModel& s) {
  return {{"sample_time_s", s.sample_time_s}, {"A", matrix_json(s.a)},
          {"B", matrix_json(s.b)},            {"C", matrix_json(s.c)},
          {"D", matrix_json(s.d)},            {"state_names", s.state_names},
          {"input_names", s.input_names},     {"output_names", s.output_names}};
}

std::string csv_value(double value) {
  return std::isfinite(value) ? fmt::format("{:.10g}", value) : std::string();
}

detail::MatValue matrix_value(std::string name, const Eigen::MatrixXd& m) {
  detail::MatMatrix out;
  out.rows = static_cast<std::size_t>(m.rows());
  out.cols = static_cast<std::size_t>(m.cols());
  out.column_major.assign(m.data(), m.data() + m.size());  // Eigen's default is column-major
  return {std::move(name), std::move(out)};
}

detail::MatValue system_value(std::string name, const analysis::StateSpaceModel& s) {
  return {std::move(name),
          detail::MatStruct{matrix_value("A", s.a), matrix_value("B", s.b), matrix_value("C", s.c),
                            matrix_value("D", s.d), {"Ts", detail::MatRow{s.sample_time_s}},
                            {"state_names", detail::MatTextList{s.state_names}},
                            {"input_names", detail::MatTextList{s.input_names}},
                            {"output_names", detail::MatTextList{s.output_names}}}};
}

}  // namespace

std::string frequency_response_csv(const analysis::FrequencyResponse& r) {
  std::string text;
  for (std::size_t i = 0; i < kFrequencyResponseCsvColumns.size(); ++i) {
    if (i > 0) text += ',';
    text += kFrequencyResponseCsvColumns[i];
  }
  text += "\n";
  const auto rows = [&](const analysis::ResponseCurve& c, std::size_t index) {
    for (const auto& p : c.points) {
      text += fmt::format("{},\"{}\",{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", index, c.label,
                          c.linearised ? "" : csv_value(c.amplitude_fraction), c.linearised ? 1 : 0,
                          csv_value(p.frequency_Hz), csv_value(p.gain), csv_value(p.gain_dB),
                          csv_value(p.phase_deg), csv_value(p.distortion), csv_value(p.coherence),
                          p.settled ? 1 : 0, p.refinement ? 1 : 0, csv_value(p.saturated_fraction),
                          csv_value(p.input_amplitude), csv_value(p.output_amplitude),
                          csv_value(p.settle_change));
    }
  };
  for (std::size_t i = 0; i < r.curves.size(); ++i) rows(r.curves[i], i);
  if (r.linearised_curve) rows(*r.linearised_curve, r.curves.size());
  return text;
}

std::string linearised_loop_json(const analysis::LinearisedLoop& loop) {
  json out;
  out["format"] = "hydrosteer-state-space-1";
  out["version"] = std::string(hydrosteer::version());
  out["git_commit"] = std::string(hydrosteer::git_commit());
  out["operating_point"] = {{"tick", loop.tick},
                            {"time_s", loop.time_s},
                            {"description", loop.operating_point},
                            {"held_switching", loop.held_switching},
                            {"command_saturated", loop.command_saturated},
                            {"gain_margin_dB", number(loop.gain_margin_dB)}};
  out["closed_loop"] = system_json(loop.closed_loop);
  out["open_loop_at_command"] = system_json(loop.open_loop_at_command);
  return out.dump(2) + "\n";
}

void write_linearised_loop_mat(const std::filesystem::path& file,
                               const analysis::LinearisedLoop& loop, MatVersion version) {
  std::vector<detail::MatValue> variables{
      system_value("closed_loop", loop.closed_loop),
      system_value("open_loop_at_command", loop.open_loop_at_command),
      {"operating_point",
       detail::MatStruct{{"tick", detail::MatRow{static_cast<double>(loop.tick)}},
                         {"time_s", detail::MatRow{loop.time_s}},
                         {"description", loop.operating_point},
                         {"held_switching", loop.held_switching},
                         {"command_saturated", loop.command_saturated},
                         {"gain_margin_dB", detail::MatRow{loop.gain_margin_dB}}}},
      {"hydrosteer", detail::MatStruct{{"version", std::string(hydrosteer::version())},
                                       {"git_commit", std::string(hydrosteer::git_commit())}}}};
  detail::write_mat_file(file, version, variables);
}

}  // namespace hydrosteer::io
