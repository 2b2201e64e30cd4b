#pragma once
// The progress line of `hydrosteer campaign` (stderr): a redrawn bar with rate and ETA on a
// terminal, otherwise a plain line at most every 10 % of the runs (and at the end), so logs
// stay short. Fed by app::CampaignRequest::progress after each stored batch.

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include <fmt/format.h>

namespace hydrosteer::cli {

inline std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const auto s = static_cast<long long>(std::llround(seconds));
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{:02}:{:02}", s / 60, s % 60);
}

/// Progress with rate and ETA (see the file comment).
class CampaignProgressPrinter {
 public:
  explicit CampaignProgressPrinter(bool quiet)
      : quiet_(quiet), terminal_(isatty(fileno(stderr)) == 1) {}
  ~CampaignProgressPrinter() {
    if (drawn_) std::fputc('\n', stderr);
  }
  CampaignProgressPrinter(const CampaignProgressPrinter&) = delete;
  CampaignProgressPrinter& operator=(const CampaignProgressPrinter&) = delete;

  void operator()(std::size_t stored, std::size_t total, std::size_t stored_now, double elapsed_s) {
    if (quiet_ || total == 0) return;
    const double rate = elapsed_s > 0 ? static_cast<double>(stored_now) / elapsed_s : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - stored) / rate
                               : std::numeric_limits<double>::quiet_NaN();
    const int percent = static_cast<int>(100 * stored / total);
    if (terminal_) {
      constexpr int kWidth = 30;
      std::string bar(static_cast<std::size_t>(kWidth * stored / total), '#');
      bar.resize(kWidth, '.');
      std::fprintf(stderr, "\rcampaign [%s] %3d%% %zu/%zu  %.0f runs/s  ETA %s   ", bar.c_str(),
                   percent, stored, total, rate, format_duration(eta).c_str());
      std::fflush(stderr);
      drawn_ = true;
      return;
    }
    if (percent / 10 == last_decile_ && stored != total) return;
    last_decile_ = percent / 10;
    std::fprintf(stderr, "campaign: %zu/%zu runs stored (%d%%), %.0f runs/s, ETA %s\n", stored,
                 total, percent, rate, format_duration(eta).c_str());
  }

 private:
  bool quiet_;
  bool terminal_;
  bool drawn_ = false;
  int last_decile_ = -1;
};

}  // namespace hydrosteer::cli
