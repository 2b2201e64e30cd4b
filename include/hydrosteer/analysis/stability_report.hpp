#pragma once
/// \file
/// The gain certificate: what `hydrosteer check gains` prints and what the report's certificate
/// table (metrics.json, reproduction_json.cpp) shows, computed in ONE place, `certify_gains`.
///
/// For a controller on a scenario it gathers
///   - ABSMC-DO's continuous-time conditions of the paper as corrected (Section 3.3; Q of
///     eq. 33, condition 30, the switching gain against the observer's steady error,
///     control/stability_certificate.hpp);
///   - the ultimate bound that the disturbance-rate bound rho implies (ESO error -> |s| -> |e1|);
///   - the sampled-loop analysis of the loop as it runs on the scenario (period, latency,
///     valve, estimator and observer; analysis/sampled_loop.hpp) with its spectral radius, gain
///     margin and delay margin;
/// as lines that are each PASS, FAIL or NOT CHECKED with the reason. Nothing that was not
/// checked is ever PASS; the assumptions no line checks are listed as NOT CHECKED too.
///
/// rho defaults to the scenario's own: the 99th percentile of |dD/dt| of the true compound
/// disturbance (analysis::compound_disturbance, the report's computation) along a noise-free
/// run of the scenario with the controller; an explicit value overrides it.

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/analysis/sampled_loop.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/control/stability_certificate.hpp"
#include "hydrosteer/sim/assembly.hpp"

namespace hydrosteer::analysis {

enum class Verdict { kPass, kFail, kNotChecked };
/// "PASS", "FAIL", "NOT CHECKED".
[[nodiscard]] std::string_view to_string(Verdict verdict) noexcept;

struct CertificateLine {
  std::string condition;  ///< what is checked, e.g. "spectral radius < 1 at every operating point"
  Verdict verdict = Verdict::kNotChecked;
  std::string detail;     ///< the figures, or why it was not checked and what it would need
  /// An assumption no computation here checks (always NOT CHECKED; not counted in `result`).
  bool assumption = false;
};

struct CertificateOptions {
  /// rho, m/s^4; absent: the scenario's (see the file comment).
  std::optional<double> disturbance_rate_bound_m_per_s4;
  double min_gain_margin_dB = 6.0;    ///< required upper gain margin (the classical 6 dB)
  int min_delay_margin_periods = 1;   ///< required added delay, whole control periods
  SampledLoopSettings sampled;
};

struct GainCertificate {
  std::string controller;   ///< the gains' type name ("absmc-do", ...)
  std::string source;       ///< where the gains came from ("the paper's gains", "from FILE")
  std::string scenario;     ///< the scenario's name
  double control_period_s = 0.0;
  /// ABSMC-DO only: the continuous-time Lyapunov certificate and the ultimate bound.
  std::optional<control::StabilityCertificate> lyapunov;
  std::optional<control::UltimateBound> ultimate;
  std::optional<double> disturbance_rate_bound_m_per_s4;  ///< rho used, if any
  std::string rho_origin;   ///< where rho came from, or why there is none
  SampledLoopAnalysis sampled;
  std::vector<CertificateLine> lines;        ///< every condition checked or not
  /// FAIL if a condition failed; else NOT CHECKED if one could not be checked; else PASS
  /// (every condition passed; the assumption lines stay NOT CHECKED).
  Verdict result = Verdict::kNotChecked;
  std::string text;                          ///< the rendered certificate
};

/// Certifies `config` on `experiment`'s scenario. Throws std::invalid_argument for gains
/// outside their table's bounds (naming the key) or a negative rho.
[[nodiscard]] GainCertificate certify_gains(const sim::Assembly& experiment,
                                            const control::ControllerConfig& config,
                                            std::string_view source,
                                            const CertificateOptions& options = {});

/// The sampled-loop analysis of one controller at each rig of a sample (`check gains` over a
/// campaign such as the uncertainty set U): a stability statement only -- whether each rig's
/// frozen one-period loop is stable at its operating points, and its gain and delay margins
/// there -- no tracking bound.
struct SampleStability {
  std::vector<SampledLoopAnalysis> rigs;   ///< per rig, in the sample's order
  std::vector<std::size_t> unstable_rigs;  ///< rigs whose frozen loop is unstable somewhere
  /// Over the rigs whose loop is stable: the distribution (min, median, max) of the smallest
  /// upward gain margin (dB) and of the smallest delay margin (periods).
  std::array<double, 3> gain_margin_dB{};
  std::array<double, 3> delay_margin_periods{};
  std::string text;  ///< what `check gains --campaign` prints
};

/// Runs analyse_sampled_loop for `config` on every experiment (in parallel on `threads`).
[[nodiscard]] SampleStability analyse_over_sample(std::span<const sim::Assembly> rigs,
                                                  const control::ControllerConfig& config,
                                                  const SampledLoopSettings& settings = {},
                                                  int threads = 0);

}  // namespace hydrosteer::analysis
