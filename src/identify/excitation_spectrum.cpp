#include "excitation_spectrum.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <fftw3.h>

namespace hydrosteer::identify::detail {

double excitation_bandwidth_Hz(std::span<const double> command, double period_s) {
  const std::size_t n = command.size();
  if (n < 4) return 0.0;
  double mean = 0.0;
  for (const double u : command) mean += u / static_cast<double>(n);
  std::vector<double> windowed(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double hann =
        0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n - 1));
    windowed[i] = (command[i] - mean) * hann;
  }
  std::vector<fftw_complex> spectrum(n / 2 + 1);
  // FFTW_ESTIMATE: no timing runs, so the plan (and the result) does not depend on the machine's
  // load; the transform is done once per fit.
  fftw_plan plan = fftw_plan_dft_r2c_1d(static_cast<int>(n), windowed.data(), spectrum.data(),
                                        FFTW_ESTIMATE);
  fftw_execute(plan);
  fftw_destroy_plan(plan);
  double largest = 0.0;
  std::vector<double> power(spectrum.size());
  for (std::size_t k = 1; k < spectrum.size(); ++k) {
    power[k] = spectrum[k][0] * spectrum[k][0] + spectrum[k][1] * spectrum[k][1];
    largest = std::max(largest, power[k]);
  }
  if (!(largest > 0.0)) return 0.0;
  std::size_t highest = 0;
  for (std::size_t k = 1; k < power.size(); ++k) {
    if (power[k] >= kSignificantPower * largest) highest = k;
  }
  return static_cast<double>(highest) / (static_cast<double>(n) * period_s);
}

}  // namespace hydrosteer::identify::detail
