#pragma once
// A one-line progress bar on stderr for the long subcommands (tune, reproduce). Updates may
// come from several worker threads: they are serialised by a mutex and redrawn only when the
// shown percentage of a stage changes. When stderr is not a terminal (a log file, CI), only
// one line per finished stage is written.

#include <unistd.h>

#include <cstdio>
#include <map>
#include <mutex>
#include <string>

namespace hydrosteer::cli {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled)
      : enabled_(enabled), terminal_(isatty(fileno(stderr)) == 1) {}
  ~ProgressBar() { finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void update(const std::string& stage, int done, int total) {
    if (!enabled_ || total <= 0) return;
    const std::lock_guard lock(mutex_);
    if (!terminal_) {
      if (done == total) std::fprintf(stderr, "%s: %d/%d done\n", stage.c_str(), done, total);
      return;
    }
    const int percent = 100 * done / total;
    auto& shown = percent_[stage];
    if (shown == percent + 1) return;  // stored +1 so 0 % is drawn once
    shown = percent + 1;
    constexpr int kWidth = 30;
    const int filled = kWidth * done / total;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r%-22s [%s] %3d%% (%d/%d)   ", stage.c_str(), bar.c_str(), percent,
                 done, total);
    if (done == total) std::fputc('\n', stderr);
    std::fflush(stderr);
    dirty_ = done != total;
  }

  void finish() {
    const std::lock_guard lock(mutex_);
    if (enabled_ && dirty_) std::fputc('\n', stderr);
    dirty_ = false;
  }

 private:
  bool enabled_;
  bool terminal_;
  bool dirty_ = false;
  std::mutex mutex_;
  std::map<std::string, int> percent_;
};

}  // namespace hydrosteer::cli
