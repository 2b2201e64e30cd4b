#pragma once
// Private to the analysis layer: the discrete Fourier transform of a real record, by FFTW
// (libfftw3, Debian's libfftw3-dev). No FFTW type or header leaves src/analysis.

#include <complex>
#include <span>
#include <vector>

namespace hydrosteer::analysis::detail {

/// X_k = sum_n x_n exp(-j 2 pi k n / N) for k = 0 .. N/2 (the non-negative frequencies of a
/// real record of length N; the others are their conjugates). Thread-safe: FFTW's planner,
/// which is not, is serialised inside.
[[nodiscard]] std::vector<std::complex<double>> real_dft(std::span<const double> x);

/// A transform of one fixed length, planned once and executed many times (Welch's segments).
/// Not copyable; execute() may run concurrently on distinct objects.
class RealDft {
 public:
  explicit RealDft(std::size_t length);
  RealDft(const RealDft&) = delete;
  RealDft& operator=(const RealDft&) = delete;
  ~RealDft();
  [[nodiscard]] std::size_t length() const noexcept { return length_; }
  /// `x` has length() entries; `out` gets length()/2 + 1.
  void execute(std::span<const double> x, std::vector<std::complex<double>>& out);

 private:
  std::size_t length_;
  double* in_ = nullptr;
  void* out_ = nullptr;   // fftw_complex*
  void* plan_ = nullptr;  // fftw_plan
};

}  // namespace hydrosteer::analysis::detail
