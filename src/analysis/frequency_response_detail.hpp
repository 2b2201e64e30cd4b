#pragma once
// Private to the analysis layer: the parts of frequency_response.cpp that the multisine
// (frequency_response_multisine.cpp) shares: the test signal's runs and their signals.

#include <complex>
#include <cstdint>
#include <numbers>
#include <optional>
#include <vector>

#include "hydrosteer/analysis/frequency_response.hpp"
#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/sim/assembly.hpp"

namespace hydrosteer::analysis::detail {

/// A test input: a sum of sines a_i sin(2 pi f_i t + phi_i) in the kind's input units.
struct TestSignal {
  std::vector<sim::MultiSineReference::Component> components;
};

/// One sample of the run, as the kind reads it.
struct KindSample {
  double input = 0.0;
  double output = 0.0;
  bool saturated = false;
};

/// The hold of the D/A as the valve sees it: the fundamental of a staircase of samples
/// u_k = Re{U e^{j w k T}} is U (1 - e^{-j w T}) / (j w T).
[[nodiscard]] inline std::complex<double> hold_factor(double frequency_Hz, double period_s) {
  const double wt = 2.0 * std::numbers::pi * frequency_Hz * period_s;
  if (wt == 0.0) return 1.0;
  return (1.0 - std::polar(1.0, -wt)) / std::complex<double>(0.0, wt);
}

/// True when the kind's input is a held voltage (valve, actuator).
[[nodiscard]] inline bool held_input(ResponseKind kind) noexcept {
  return kind == ResponseKind::kValve || kind == ResponseKind::kActuator;
}
/// True when the kind's output is held as well (a static valve's spool is the held command).
[[nodiscard]] bool held_output(ResponseKind kind, const sim::Scenario& scenario) noexcept;

/// Runs `signal` on the kind's loop for `ticks` control periods (a duration of ticks * T),
/// calling `sink(k, sample)` at every tick until it returns false. Returns false when the run
/// failed (diverged) before the sink stopped it.
using SampleSink = bool (*)(void* context, std::int64_t k, const KindSample& sample);
bool run_test_signal(const sim::Assembly& experiment, const control::AnyController* controller,
                     ResponseKind kind, const TestSignal& signal, std::int64_t ticks,
                     SampleSink sink, void* context);

}  // namespace hydrosteer::analysis::detail
