#include "hydrosteer/analysis/stability_report.hpp"

#include "hydrosteer/analysis/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/control/gain_validation.hpp"

namespace hydrosteer::analysis {

std::string_view to_string(Verdict verdict) noexcept {
  switch (verdict) {
    case Verdict::kPass: return "PASS";
    case Verdict::kFail: return "FAIL";
    case Verdict::kNotChecked: return "NOT CHECKED";
  }
  return "NOT CHECKED";
}

namespace {

Verdict pass_if(bool condition) { return condition ? Verdict::kPass : Verdict::kFail; }

std::string db(double value) {
  if (std::isinf(value)) return value > 0 ? "> +60 dB" : "< -60 dB";
  return fmt::format("{:+.2f} dB", value);
}

std::string line_text(const CertificateLine& l) {
  return fmt::format("  [{}] {}: {}\n", to_string(l.verdict), l.condition, l.detail);
}

/// rho from a noise-free run of the scenario with the controller: the true compound
/// disturbance along it (compound_disturbance) and its rate bound, as the report computes them.
std::optional<double> scenario_rate_bound(const sim::Assembly& quiet,
                                          const control::ControllerConfig& config,
                                          std::string& origin) {
  RunOptions options;
  options.record_trace = true;
  const RunOutcome outcome = run(quiet, config, options);
  if (!outcome.result.ok()) {
    origin = fmt::format("none: the noise-free run of '{}' stopped at t = {:g} s ({})",
                         quiet.scenario().name, outcome.result.stop_time_s,
                         sim::to_string(outcome.result.status));
    return std::nullopt;
  }
  origin = fmt::format(
      "99th percentile of |dD/dt| of the true compound disturbance along a noise-free run of "
      "'{}' (override: --disturbance-rate-bound)",
      quiet.scenario().name);
  return disturbance_rate_bound(outcome.compound_disturbance_m_per_s3,
                                quiet.scenario().simulation.control_period_s);
}

/// A bound as printed: "unbounded" for one no physical loop reaches (beyond 1e12 in its SI
/// unit, or not finite: the frozen observer error grows without limit), else 4 digits.
std::string bound_text(double x) {
  constexpr double kUnbounded = 1.0e12;
  if (!std::isfinite(x) || std::abs(x) > kUnbounded) return "unbounded";
  return fmt::format("{:.4g}", x);
}

/// "Gains: key = value, ..." of the gains a tuning searches (every law has some).
std::string gains_line(const control::ControllerConfig& config) {
  const std::vector<SearchDimension> space = search_space(config, {});
  const std::vector<double> point = point_of(config, {});
  std::string text = "Gains:";
  for (std::size_t i = 0; i < space.size(); ++i) {
    text += fmt::format("{} {} = {:g}", i == 0 ? "" : ",", space[i].key, point[i]);
  }
  return text + "\n\n";
}

void absmc_do_lines(const control::AbsmcDoGains& g, GainCertificate& c, std::string& text) {
  c.lyapunov = control::certify(g, c.disturbance_rate_bound_m_per_s4.value_or(0.0));
  const control::StabilityCertificate& l = *c.lyapunov;
  text += fmt::format(
      "Gains: k1 = {:g}, k2 = {:g}, k3 = {:g} 1/s; c1 = {:g} 1/s^2, c2 = {:g} 1/s; eps = {:g} "
      "m/s^3; beta1 = {:g}, beta2 = {:g}, a = {:g}, delta = {:g}\n\n",
      g.k1_per_s, g.k2_per_s, g.k3_per_s, g.c1_per_s2, g.c2_per_s, g.switching_gain_m_per_s3,
      g.beta1_per_s, g.beta2, g.fal_exponent, g.fal_linear_width_m_per_s2);
  text += "Continuous-time conditions (paper Section 3.3, corrected; docs/controllers.md)\n";
  text += "  V = e1^2/2 + e2^2/2 + s^2/2, s = c1 e1 + c2 e2 + e3;  V' = -e^T Q e - eps|s| + s(D - z2)\n";
  text += "  Q (corrected eq. 33: c1^2 and c2^2 on the diagonal):\n";
  for (int i = 0; i < 3; ++i) {
    text += fmt::format("    [{:12.4f} {:12.4f} {:12.4f}]\n", l.q(i, 0), l.q(i, 1), l.q(i, 2));
  }
  text += fmt::format("  eigenvalues        {:.4f}  {:.4f}  {:.4f}\n", l.eigenvalues[0],
                      l.eigenvalues[1], l.eigenvalues[2]);
  std::vector<CertificateLine> lines;
  lines.push_back({"Q positive definite (eq. 33)", pass_if(l.positive_definite),
                   fmt::format("lambda_min(Q) = {:.4f}", l.lambda_min)});
  lines.push_back({"condition (30), corrected: k1 k2 k3 + k1 k3 c2 - (k1 + k3 c1^2)/4 > 0",
                   pass_if(l.condition30_holds),
                   fmt::format("{:.6g} (= det Q {:.6g})", l.condition30, l.determinant)});
  const auto& o = l.observer;
  const std::string covers = fmt::format("eps = {:g} m/s^3 covers |D'| <= {:.4g} m/s^4",
                                         g.switching_gain_m_per_s3,
                                         o.max_covered_disturbance_rate_m_per_s4);
  if (c.disturbance_rate_bound_m_per_s4) {
    lines.push_back(
        {"switching gain eps > |D - z2| (steady observer error, eqs. 25-28 corrected)",
         pass_if(o.switching_gain_sufficient),
         fmt::format(
             "{}; rho = {:.4g} m/s^4 gives |z1 - s| = {} m/s^2 ({} zone of fal), "
             "|z2 - D| = {} m/s^3",
             covers, *c.disturbance_rate_bound_m_per_s4, bound_text(o.sliding_error_m_per_s2),
             o.in_linear_zone ? "linear" : "nonlinear", bound_text(o.disturbance_error_m_per_s3))});
  } else {
    lines.push_back({"switching gain eps > |D - z2| (steady observer error, eqs. 25-28 corrected)",
                     Verdict::kNotChecked,
                     fmt::format("not checked without rho ({}); {}", c.rho_origin, covers)});
  }
  for (const auto& line : lines) text += line_text(line);
  text += fmt::format("  rho: {}\n\n", c.disturbance_rate_bound_m_per_s4
                                          ? fmt::format("{:.4g} m/s^4, {}",
                                                        *c.disturbance_rate_bound_m_per_s4,
                                                        c.rho_origin)
                                          : c.rho_origin);

  text += "Ultimate bound implied by rho (continuous time; ESO error -> |s| -> |e1|)\n";
  if (c.disturbance_rate_bound_m_per_s4) {
    c.ultimate = control::ultimate_bound(g, *c.disturbance_rate_bound_m_per_s4);
    const auto& u = *c.ultimate;
    text += fmt::format(
        "  |z1 - s| <= {} m/s^2, |z2 - D| <= {} m/s^3 (L1 gains {} s^2, {} s of "
        "the linear-zone ESO error)\n"
        "  |s| <= max(0, |z2 - D| - eps)/k3 = {} m/s^2;  |e1| <= {} s^2 * |s| = {} m\n",
        bound_text(u.sliding_error_bound_m_per_s2), bound_text(u.disturbance_error_bound_m_per_s3),
        bound_text(u.observer_sliding_gain_s2), bound_text(u.observer_disturbance_gain_s),
        bound_text(u.surface_bound_m_per_s2), bound_text(u.position_gain_s2),
        bound_text(u.position_error_bound_m));
    CertificateLine bound{
        "the bound's observer assumption |z1 - s| <= delta (fal's linear zone)",
        u.in_linear_zone ? Verdict::kPass : Verdict::kFail,
        u.in_linear_zone
            ? fmt::format("{} <= delta = {:g} m/s^2: |e1| <= {} m",
                          bound_text(u.sliding_error_bound_m_per_s2), g.fal_linear_width_m_per_s2,
                          bound_text(u.position_error_bound_m))
            : fmt::format("{} > delta = {:g} m/s^2: outside the linear "
                          "zone the bound above does not hold (fal's gain "
                          "falls, the error grows)",
                          bound_text(u.sliding_error_bound_m_per_s2), g.fal_linear_width_m_per_s2)};
    text += line_text(bound);
    lines.push_back(bound);
  } else {
    CertificateLine bound{"ultimate bound on |e1|", Verdict::kNotChecked,
                          "needs rho, a bound on |D'|"};
    text += line_text(bound);
    lines.push_back(bound);
  }
  text += "\n";
  for (auto& line : lines) c.lines.push_back(std::move(line));
}

std::string points_text(const SampledLoopAnalysis& a) {
  std::string t = "    t (s)    rho(J)      gain margin (dB)       delay margin\n";
  for (const auto& p : a.points) {
    if (p.command_saturated) {
      t += fmt::format("    {:7.3f}  {:9.6f}   (command saturated: loop open, left out)\n",
                       p.time_s, p.spectral_radius);
      continue;
    }
    if (!(p.spectral_radius < 1.0)) {
      t += fmt::format("    {:7.3f}  {:9.6f}   unstable\n", p.time_s, p.spectral_radius);
      continue;
    }
    const std::string delay =
        p.delay_margin_periods >= a.max_added_delay_periods
            ? fmt::format(">= {} periods", p.delay_margin_periods)
            : fmt::format("{} periods", p.delay_margin_periods);
    t += fmt::format("    {:7.3f}  {:9.6f}   {:>9} / {:<9}  {}\n", p.time_s, p.spectral_radius,
                     db(p.gain_margin_upper_dB), db(p.gain_margin_lower_dB), delay);
  }
  return t;
}

void sampled_lines(const CertificateOptions& options, GainCertificate& c, std::string& text) {
  const SampledLoopAnalysis& a = c.sampled;
  text += fmt::format(
      "Sampled-loop analysis (the code's one-period map at T = {:g} ms, sensor delay {:g} "
      "period(s){}, {} valve; noise and quantisation off; analysis/sampled_loop.hpp)\n",
      a.control_period_s * 1e3, a.sensor_delay_periods,
      a.actuator_delay_periods > 0.0
          ? fmt::format(", actuator delay {:g} period(s)", a.actuator_delay_periods)
          : std::string(),
      a.dynamic_valve ? "second-order" : "static");
  std::vector<CertificateLine> lines;
  const std::string conditions[3] = {
      "spectral radius of the frozen one-period Jacobian < 1 at every operating point",
      fmt::format("gain margin >= {:g} dB at every operating point", options.min_gain_margin_dB),
      fmt::format("delay margin >= {} added period(s) at every operating point",
                  options.min_delay_margin_periods)};
  if (!a.analysed) {
    text += fmt::format("  not analysed: {}\n", a.not_analysed_reason);
    for (const auto& cond : conditions) lines.push_back({cond, Verdict::kNotChecked, a.not_analysed_reason});
  } else {
    text += fmt::format(
        "  state: {} plant + {} sensor + {} controller ({} inert dropped); {} operating points "
        "of a noise-free run ({} at t = {:g} s)\n",
        a.plant_states, a.sensor_states, a.controller_states, a.inert_states, a.points.size(),
        sim::to_string(a.run_status), a.run_stop_time_s);
    if (a.frozen_parameter_states > 0) {
      text += fmt::format(
          "  {} state(s) held as parameters (adaptive estimates and constants the loop reads: a "
          "frozen-parameter linearisation, their eigenvalue 1 is not a mode)\n",
          a.frozen_parameter_states);
    }
    text += a.held_switching.empty()
                ? "  no discontinuous term held\n"
                : fmt::format("  held at its operating-point value while differencing: {} "
                              "(its effect: the ultimate bound above)\n",
                              a.held_switching);
    text += points_text(a);
    const std::size_t used = a.points.size() - a.saturated_points;
    if (used == 0) {
      const std::string why = "the command was saturated at every operating point (loop open)";
      for (const auto& cond : conditions) lines.push_back({cond, Verdict::kNotChecked, why});
    } else {
      const bool run_ok = a.run_status == sim::RunStatus::kCompleted;
      std::string detail = fmt::format("worst {:.6f} at t = {:.3f} s; {} of {} unsaturated points "
                                       "unstable",
                                       a.worst_spectral_radius, a.worst_time_s, a.unstable_points,
                                       used);
      if (!run_ok) {
        detail += fmt::format("; the noise-free run itself stopped at t = {:g} s ({})",
                              a.run_stop_time_s, sim::to_string(a.run_status));
      }
      lines.push_back({conditions[0], pass_if(a.stable()), detail});
      if (a.unstable_points > 0) {
        lines.push_back({conditions[1], Verdict::kFail, "no margin: the loop is unstable at K = 1"});
        lines.push_back({conditions[2], Verdict::kFail, "no margin: the loop is unstable without added delay"});
      } else {
        lines.push_back(
            {conditions[1], pass_if(a.min_gain_margin_upper_dB >= options.min_gain_margin_dB),
             fmt::format("worst {} (gain up), {} (gain down)", db(a.min_gain_margin_upper_dB),
                         db(a.max_gain_margin_lower_dB))});
        lines.push_back(
            {conditions[2], pass_if(a.min_delay_margin_periods >= options.min_delay_margin_periods),
             fmt::format("worst {}{} whole period(s) = {:g} ms",
                         a.min_delay_margin_periods >= a.max_added_delay_periods ? ">= " : "",
                         a.min_delay_margin_periods,
                         a.min_delay_margin_periods * a.control_period_s * 1e3)});
      }
    }
  }
  for (const auto& line : lines) text += line_text(line);
  text += fmt::format("  caveat: {}\n\n", kFrozenTimeCaveat);
  for (auto& line : lines) c.lines.push_back(std::move(line));
}

void assumption_lines(const GainCertificate& c, std::vector<CertificateLine>& out) {
  if (c.lyapunov) {
    out.push_back({"the continuous-time conditions apply to this loop", Verdict::kNotChecked,
                   "they assume continuous time, the true state, exact g0 and a static valve; "
                   "the sampled-loop analysis, not they, covers the period, latency, estimator "
                   "and valve",
                   true});
    out.push_back({"chattering of eps sgn(s) in the sampled loop", Verdict::kNotChecked,
                   "the linearisation holds the switching term; its sampled chattering "
                   "(amplitude of order eps T) is not bounded here",
                   true});
  }
  out.push_back({"stability for large errors and along other references", Verdict::kNotChecked,
                 "the analysis is local, at points of this scenario's noise-free run", true});
  out.push_back({"stability of the time-varying loop between the operating points",
                 Verdict::kNotChecked, "frozen-time linearisation (see the caveat)", true});
  out.push_back({"measurement noise and A/D, D/A quantisation", Verdict::kNotChecked,
                 "switched off for the linearisation", true});
}

}  // namespace

GainCertificate certify_gains(const sim::Assembly& experiment,
                              const control::ControllerConfig& config, std::string_view source,
                              const CertificateOptions& options) {
  std::visit([](const auto& g) { control::require_gains_within_bounds(g); }, config);
  if (options.disturbance_rate_bound_m_per_s4 &&
      !(*options.disturbance_rate_bound_m_per_s4 >= 0.0 &&
        std::isfinite(*options.disturbance_rate_bound_m_per_s4))) {
    throw std::invalid_argument("--disturbance-rate-bound must be finite and >= 0 m/s^4");
  }
  GainCertificate c;
  c.controller = std::string(control::type_name(config));
  c.source = std::string(source);
  c.scenario = experiment.scenario().name;
  c.control_period_s = experiment.scenario().simulation.control_period_s;
  const sim::Assembly quiet(experiment, noise_free(experiment.scenario()));
  std::string text = fmt::format("Gain certificate: {} ({}) on scenario '{}'\n\n", c.controller,
                                 c.source, c.scenario);
  if (const auto* g = std::get_if<control::AbsmcDoGains>(&config)) {
    if (options.disturbance_rate_bound_m_per_s4) {
      c.disturbance_rate_bound_m_per_s4 = options.disturbance_rate_bound_m_per_s4;
      c.rho_origin = "given (--disturbance-rate-bound)";
    } else {
      c.disturbance_rate_bound_m_per_s4 = scenario_rate_bound(quiet, config, c.rho_origin);
    }
    absmc_do_lines(*g, c, text);
  } else {
    text += gains_line(config);
    text += "Continuous-time conditions: none for this law in hydrosteer (the paper's proof is "
            "for ABSMC-DO)\n\n";
  }
  c.sampled = analyse_sampled_loop(experiment, config, options.sampled);
  sampled_lines(options, c, text);

  std::vector<CertificateLine> assumptions;
  assumption_lines(c, assumptions);
  text += "Assumptions no line above checks\n";
  for (const auto& line : assumptions) text += line_text(line);
  for (auto& line : assumptions) c.lines.push_back(std::move(line));

  std::size_t failed = 0, unchecked = 0, passed = 0, assumed = 0;
  for (const auto& line : c.lines) {
    if (line.assumption) {
      ++assumed;
      continue;
    }
    if (line.verdict == Verdict::kFail) ++failed;
    if (line.verdict == Verdict::kNotChecked) ++unchecked;
    if (line.verdict == Verdict::kPass) ++passed;
  }
  c.result = failed > 0 ? Verdict::kFail : (unchecked > 0 ? Verdict::kNotChecked : Verdict::kPass);
  text += fmt::format(
      "\nResult: {} ({} condition(s) passed, {} failed, {} not checked; {} assumption(s) not "
      "checked)\n",
      to_string(c.result), passed, failed, unchecked, assumed);
  c.text = std::move(text);
  return c;
}

SampleStability analyse_over_sample(std::span<const sim::Assembly> rigs,
                                    const control::ControllerConfig& config,
                                    const SampledLoopSettings& settings, int threads) {
  SampleStability out;
  out.rigs = run_batch(
      rigs.size(), 1, [](std::size_t i, SplitMix64&) { return i; },
      [&](std::size_t i) { return analyse_sampled_loop(rigs[i], config, settings); },
      BatchOptions{threads});
  std::vector<double> gain, delay;
  for (std::size_t i = 0; i < out.rigs.size(); ++i) {
    const SampledLoopAnalysis& a = out.rigs[i];
    if (!a.stable()) {
      out.unstable_rigs.push_back(i);
      continue;
    }
    gain.push_back(a.min_gain_margin_upper_dB);
    delay.push_back(static_cast<double>(a.min_delay_margin_periods));
  }
  const auto spread = [](std::vector<double> v) {
    std::array<double, 3> s{std::nan(""), std::nan(""), std::nan("")};
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    const double mid = 0.5 * static_cast<double>(v.size() - 1);
    s = {v.front(),
         0.5 * (v[static_cast<std::size_t>(std::floor(mid))] +
                v[static_cast<std::size_t>(std::ceil(mid))]),
         v.back()};
    return s;
  };
  out.gain_margin_dB = spread(gain);
  out.delay_margin_periods = spread(delay);
  const auto db = [](double x) {
    return std::isinf(x) ? std::string(x > 0 ? "inf" : "-inf") : fmt::format("{:+.1f}", x);
  };
  std::string list;
  for (std::size_t k = 0; k < out.unstable_rigs.size(); ++k) {
    list += fmt::format("{}{}", k == 0 ? "" : ", ", out.unstable_rigs[k]);
  }
  out.text = fmt::format(
      "Sampled-loop analysis over {} rigs (stability only: the frozen one-period loop at each "
      "rig's operating points, no tracking bound)\n"
      "  stable at every operating point: {} of {} rigs{}\n",
      rigs.size(), rigs.size() - out.unstable_rigs.size(), rigs.size(),
      out.unstable_rigs.empty() ? "" : "; unstable: rig " + list);
  if (!gain.empty()) {
    out.text += fmt::format(
        "  smallest gain margin (up) per rig: min {} dB, median {} dB, max {} dB\n"
        "  smallest delay margin per rig: min {:g}, median {:g}, max {:g} period(s)\n",
        db(out.gain_margin_dB[0]), db(out.gain_margin_dB[1]), db(out.gain_margin_dB[2]),
        out.delay_margin_periods[0], out.delay_margin_periods[1], out.delay_margin_periods[2]);
  }
  return out;
}

}  // namespace hydrosteer::analysis
