#include "fft.hpp"

#include <fftw3.h>

#include <algorithm>
#include <mutex>
#include <new>
#include <stdexcept>

namespace hydrosteer::analysis::detail {

namespace {
/// FFTW's planner and its plan destruction are not thread-safe (its manual, "Thread safety");
/// fftw_execute is.
std::mutex& planner_mutex() {
  static std::mutex mutex;
  return mutex;
}
}  // namespace

RealDft::RealDft(std::size_t length) : length_(length) {
  if (length == 0) throw std::invalid_argument("RealDft: empty record");
  in_ = fftw_alloc_real(length);
  auto* out = fftw_alloc_complex(length / 2 + 1);
  out_ = out;
  if (in_ == nullptr || out == nullptr) {
    fftw_free(in_);
    fftw_free(out);
    throw std::bad_alloc();
  }
  const std::lock_guard lock(planner_mutex());
  // FFTW_ESTIMATE: no timing runs, deterministic plans (the same bits on every run).
  plan_ = fftw_plan_dft_r2c_1d(static_cast<int>(length), in_, out, FFTW_ESTIMATE);
  if (plan_ == nullptr) {
    fftw_free(in_);
    fftw_free(out);
    throw std::runtime_error("FFTW could not plan a transform");
  }
}

RealDft::~RealDft() {
  {
    const std::lock_guard lock(planner_mutex());
    fftw_destroy_plan(static_cast<fftw_plan>(plan_));
  }
  fftw_free(in_);
  fftw_free(out_);
}

void RealDft::execute(std::span<const double> x, std::vector<std::complex<double>>& out) {
  if (x.size() != length_) throw std::invalid_argument("RealDft: wrong record length");
  std::copy(x.begin(), x.end(), in_);
  fftw_execute(static_cast<fftw_plan>(plan_));
  const auto* result = static_cast<const fftw_complex*>(out_);
  out.resize(length_ / 2 + 1);
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = {result[k][0], result[k][1]};
}

std::vector<std::complex<double>> real_dft(std::span<const double> x) {
  RealDft transform(x.size());
  std::vector<std::complex<double>> out;
  transform.execute(x, out);
  return out;
}

}  // namespace hydrosteer::analysis::detail
