// The multisine measurement of analysis/frequency_response.hpp: one periodic sum of sines,
// transformed period by period (FFTW), the periods averaged.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "fft.hpp"
#include "frequency_response_detail.hpp"

namespace hydrosteer::analysis::detail {

namespace {

struct Record {
  std::int64_t start = 0;
  std::int64_t length = 0;
  std::vector<double> input, output;
  std::int64_t saturated = 0;
  bool add(std::int64_t k, const KindSample& s) {
    if (k < start) return true;
    input.push_back(s.input);
    output.push_back(s.output);
    if (s.saturated) ++saturated;
    return static_cast<std::int64_t>(input.size()) < length;
  }
};

/// Bins k_i of the lines: each frequency's nearest bin of a period of `samples` samples, moved
/// up past the previous line's so that the bins are distinct.
std::vector<std::int64_t> line_bins(const std::vector<double>& frequencies_Hz, std::int64_t samples,
                                    double period_s) {
  const double resolution = 1.0 / (static_cast<double>(samples) * period_s);
  std::vector<std::int64_t> bins;
  for (const double f : frequencies_Hz) {
    std::int64_t k = std::max<std::int64_t>(1, std::llround(f / resolution));
    if (!bins.empty()) k = std::max(k, bins.back() + 1);
    bins.push_back(k);
  }
  if (bins.back() >= samples / 2) {
    throw std::invalid_argument("multisine: the highest line lies at or above the Nyquist frequency");
  }
  return bins;
}

}  // namespace

std::vector<ResponsePoint> measure_multisine(const sim::Assembly& experiment,
                                             const control::AnyController* controller,
                                             ResponseKind kind, double amplitude,
                                             const std::vector<double>& frequencies_Hz,
                                             const MultisineSettings& settings) {
  const sim::Scenario& scenario = experiment.scenario();
  const double period = scenario.simulation.control_period_s;
  // The period: fine enough to separate the two closest lines and to hold the lowest.
  double spacing = frequencies_Hz.front();
  for (std::size_t i = 1; i < frequencies_Hz.size(); ++i) {
    spacing = std::min(spacing, frequencies_Hz[i] - frequencies_Hz[i - 1]);
  }
  const auto samples = static_cast<std::int64_t>(
      std::ceil(std::max(1, settings.resolution_factor) / (spacing * period)));
  const std::vector<std::int64_t> bins = line_bins(frequencies_Hz, samples, period);
  const double resolution = 1.0 / (static_cast<double>(samples) * period);

  // Schroeder's phases (a low crest factor for equal amplitudes), scaled to the peak.
  const std::size_t lines = bins.size();
  std::vector<double> phase(lines);
  for (std::size_t i = 0; i < lines; ++i) {
    phase[i] = -std::numbers::pi * static_cast<double>(i) * static_cast<double>(i + 1) /
               static_cast<double>(lines);
  }
  double peak = 0.0;
  for (std::int64_t n = 0; n < samples; ++n) {
    double sum = 0.0;
    for (std::size_t i = 0; i < lines; ++i) {
      sum += std::sin(2.0 * std::numbers::pi * static_cast<double>(bins[i] * n % samples) /
                          static_cast<double>(samples) + phase[i]);
    }
    peak = std::max(peak, std::abs(sum));
  }
  TestSignal signal;
  for (std::size_t i = 0; i < lines; ++i) {
    signal.components.push_back({amplitude / peak, static_cast<double>(bins[i]) * resolution, phase[i]});
  }

  const int periods = std::max(2, settings.measured_periods);
  Record record;
  record.start = static_cast<std::int64_t>(std::ceil(settings.settle_time_s / period));
  record.length = periods * samples;
  record.input.reserve(static_cast<std::size_t>(record.length));
  record.output.reserve(static_cast<std::size_t>(record.length));
  const bool ok = run_test_signal(
      experiment, controller, kind, signal, record.start + record.length + 1,
      [](void* context, std::int64_t k, const KindSample& s) {
        return static_cast<Record*>(context)->add(k, s);
      },
      &record);

  std::vector<ResponsePoint> points(lines);
  for (std::size_t i = 0; i < lines; ++i) points[i].frequency_Hz = static_cast<double>(bins[i]) * resolution;
  if (!ok || static_cast<std::int64_t>(record.input.size()) < record.length) return points;

  // Spectra of each period; the average and the last two periods' responses.
  RealDft transform(static_cast<std::size_t>(samples));
  const std::size_t half = static_cast<std::size_t>(samples) / 2 + 1;
  std::vector<std::complex<double>> u_sum(half), y_sum(half), u, y;
  std::vector<std::complex<double>> last(lines), previous(lines);
  const bool held_in = held_input(kind);
  const bool held_out = held_output(kind, scenario);
  const auto line_response = [&](const std::vector<std::complex<double>>& uu,
                                 const std::vector<std::complex<double>>& yy, std::size_t i) {
    const auto k = static_cast<std::size_t>(bins[i]);
    const double f = points[i].frequency_Hz;
    std::complex<double> in = uu[k], out = yy[k];
    if (held_in) in *= hold_factor(f, period);
    if (held_out) out *= hold_factor(f, period);
    return out / in;
  };
  for (int p = 0; p < periods; ++p) {
    const auto offset = static_cast<std::size_t>(p * samples);
    transform.execute(std::span<const double>(record.input).subspan(offset, static_cast<std::size_t>(samples)), u);
    transform.execute(std::span<const double>(record.output).subspan(offset, static_cast<std::size_t>(samples)), y);
    for (std::size_t k = 0; k < half; ++k) {
      u_sum[k] += u[k];
      y_sum[k] += y[k];
    }
    for (std::size_t i = 0; i < lines; ++i) {
      previous[i] = last[i];
      last[i] = line_response(u, y, i);
    }
  }
  std::vector<bool> excited(half, false);
  for (const auto k : bins) excited[static_cast<std::size_t>(k)] = true;
  const double scale = 2.0 / (static_cast<double>(samples) * periods);
  const double saturated = static_cast<double>(record.saturated) / static_cast<double>(record.length);
  for (std::size_t i = 0; i < lines; ++i) {
    ResponsePoint& point = points[i];
    const auto k = static_cast<std::size_t>(bins[i]);
    point.response = line_response(u_sum, y_sum, i);
    point.input_amplitude = scale * std::abs(u_sum[k]);
    point.output_amplitude = scale * std::abs(y_sum[k]);
    point.saturated_fraction = saturated;
    point.blocks = periods;
    point.settle_change = std::abs(last[i] - previous[i]) / std::abs(last[i]);
    point.settled = point.settle_change < settings.settle_tolerance;
    double sum = 0.0;
    int count = 0;
    for (const std::size_t j : {k - 1, k + 1}) {
      if (j >= 1 && j < half && !excited[j]) {
        sum += std::norm(y_sum[j]);
        ++count;
      }
    }
    point.distortion = count > 0 ? std::sqrt(sum / count) / std::abs(y_sum[k])
                                 : std::numeric_limits<double>::quiet_NaN();
  }
  return points;
}

}  // namespace hydrosteer::analysis::detail
