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

json features_json(const analysis::ResponseFeatures& f) {
  return {{"low_frequency_gain_dB", number(f.low_frequency_gain_dB)},
          {"minus_3dB_Hz", number(f.minus_3dB_Hz)},
          {"minus_90deg_Hz", number(f.minus_90deg_Hz)},
          {"peak_gain_dB", number(f.peak_gain_dB)},
          {"peak_Hz", number(f.peak_Hz)},
          {"resonance_peak_dB", number(f.resonance_peak_dB)},
          {"natural_frequency_Hz", number(f.natural_frequency_Hz)},
          {"damping_ratio", number(f.damping_ratio)}};
}

json curve_json(const analysis::ResponseCurve& c) {
  json points = json::array();
  for (const auto& p : c.points) {
    points.push_back({{"frequency_Hz", number(p.frequency_Hz)},
                      {"gain", number(p.gain)},
                      {"gain_dB", number(p.gain_dB)},
                      {"phase_deg", number(p.phase_deg)},
                      {"distortion", number(p.distortion)},
                      {"coherence", number(p.coherence)},
                      {"input_amplitude", number(p.input_amplitude)},
                      {"output_amplitude", number(p.output_amplitude)},
                      {"saturated_fraction", number(p.saturated_fraction)},
                      {"settled", p.settled},
                      {"blocks", p.blocks},
                      {"settle_change", number(p.settle_change)},
                      {"refinement", p.refinement}});
  }
  return {{"label", c.label},
          {"amplitude_fraction", number(c.linearised ? std::nan("") : c.amplitude_fraction)},
          {"amplitude", number(c.linearised ? std::nan("") : c.amplitude)},
          {"linearised", c.linearised},
          {"features", features_json(c.features)},
          {"points", std::move(points)}};
}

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

std::string frequency_response_json(const analysis::FrequencyResponse& r,
                                    std::string_view scenario_name) {
  json out;
  out["format"] = "hydrosteer-freqresp-1";
  out["version"] = std::string(hydrosteer::version());
  out["git_commit"] = std::string(hydrosteer::git_commit());
  out["scenario"] = std::string(scenario_name);
  out["what"] = std::string(analysis::to_string(r.what));
  out["excitation"] = std::string(analysis::to_string(r.excitation));
  out["controller"] = r.controller;
  out["control_period_s"] = r.control_period_s;
  out["input"] = {{"name", r.signals.input}, {"unit", r.signals.input_unit},
                  {"rated", number(r.signals.rated_input)}};
  out["output"] = {{"name", r.signals.output}, {"unit", r.signals.output_unit}};
  out["gain_unit"] = r.signals.gain_unit;
  out["zero_dB_gain"] = number(r.signals.reference_gain);
  out["zero_dB_is"] = r.signals.reference_gain_text;
  json curves = json::array();
  for (const auto& c : r.curves) curves.push_back(curve_json(c));
  out["curves"] = std::move(curves);
  json effects = json::array();
  for (const auto& e : r.amplitude_effects) {
    effects.push_back({{"label", e.label},
                       {"max_gain_change_dB", number(e.max_gain_change_dB)},
                       {"gain_change_at_minus_3dB_dB", number(e.gain_change_at_minus_3dB_dB)},
                       {"minus_3dB_shift_percent", number(e.minus_3dB_shift_percent)},
                       {"minus_90deg_shift_percent", number(e.minus_90deg_shift_percent)}});
  }
  out["amplitude_effects"] = std::move(effects);
  json linear = {{"available", r.linearised_curve.has_value()},
                 {"reason", r.linearised.not_linearised_reason},
                 {"operating_point", r.linearised.operating_point},
                 {"max_gain_difference_dB", number(r.linear_max_gain_difference_dB)},
                 {"max_phase_difference_deg", number(r.linear_max_phase_difference_deg)}};
  if (r.linearised_curve) linear["curve"] = curve_json(*r.linearised_curve);
  out["linearised"] = std::move(linear);
  out["notes"] = r.notes;
  return out.dump(2) + "\n";
}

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
                            {"command_saturated", loop.command_saturated}};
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
                         {"command_saturated", loop.command_saturated}}},
      {"hydrosteer", detail::MatStruct{{"version", std::string(hydrosteer::version())},
                                       {"git_commit", std::string(hydrosteer::git_commit())}}}};
  detail::write_mat_file(file, version, variables);
}

}  // namespace hydrosteer::io
