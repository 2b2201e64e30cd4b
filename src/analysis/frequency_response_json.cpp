#include "hydrosteer/analysis/frequency_response.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "hydrosteer/version.hpp"

namespace hydrosteer::analysis {

namespace {

using nlohmann::json;

json number(double value) { return std::isfinite(value) ? json(value) : json(); }

json features_json(const ResponseFeatures& f) {
  return {{"low_frequency_gain_dB", number(f.low_frequency_gain_dB)},
          {"minus_3dB_Hz", number(f.minus_3dB_Hz)},
          {"minus_90deg_Hz", number(f.minus_90deg_Hz)},
          {"peak_gain_dB", number(f.peak_gain_dB)},
          {"peak_Hz", number(f.peak_Hz)},
          {"resonance_peak_dB", number(f.resonance_peak_dB)},
          {"natural_frequency_Hz", number(f.natural_frequency_Hz)},
          {"damping_ratio", number(f.damping_ratio)}};
}

json curve_json(const ResponseCurve& c) {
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

}  // namespace

std::string frequency_response_json(const FrequencyResponse& r, std::string_view scenario_name) {
  json out;
  out["format"] = "hydrosteer-freqresp-1";
  out["version"] = std::string(hydrosteer::version());
  out["git_commit"] = std::string(hydrosteer::git_commit());
  out["scenario"] = std::string(scenario_name);
  out["what"] = std::string(to_string(r.what));
  out["excitation"] = std::string(to_string(r.excitation));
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
  if (r.model_vs_log) {
    const LogAgreement& a = *r.model_vs_log;
    out["model_vs_log"] = {{"min_coherence", a.min_coherence},
                           {"lines", a.lines},
                           {"from_Hz", number(a.from_Hz)},
                           {"to_Hz", number(a.to_Hz)},
                           {"max_gain_difference_dB", number(a.max_gain_difference_dB)},
                           {"max_phase_difference_deg", number(a.max_phase_difference_deg)},
                           {"rms_gain_difference_dB", number(a.rms_gain_difference_dB)},
                           {"rms_phase_difference_deg", number(a.rms_phase_difference_deg)}};
  }
  out["notes"] = r.notes;
  return out.dump(2) + "\n";
}

}  // namespace hydrosteer::analysis
