#include "hydrosteer/io/atomic_file.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstring>
#include <mutex>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"

namespace hydrosteer::io {

namespace {

// --- what the signal handler may touch: fixed storage, atomics, async-signal-safe calls ------

constexpr std::size_t kMaxLiveTemporaries = 64;
struct LiveTemporary {
  std::atomic<bool> used{false};
  char path[PATH_MAX]{};
};
// constinit: zeros in .bss, no start-up code (a dynamic initialiser here touched all 64 pages of
// 4 KiB at every start of every program, about 1 % of a `simulate`).
constinit std::array<LiveTemporary, kMaxLiveTemporaries> g_live{};
std::atomic<bool> g_committing{false};
std::atomic<int> g_pending_signal{0};
constexpr std::array<int, 3> kCleanupSignals{SIGINT, SIGTERM, SIGHUP};

void remove_live_temporaries() noexcept {
  for (auto& live : g_live) {
    if (live.used.load(std::memory_order_acquire)) ::unlink(live.path);
  }
}

[[noreturn]] void die_by(int signal_number) noexcept {
  remove_live_temporaries();
  std::signal(signal_number, SIG_DFL);
  // Inside the handler the signal is blocked: unblock it, or raise would only make it pending.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, signal_number);
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  std::raise(signal_number);
  ::_exit(128 + signal_number);  // not reached: the default action ends the process
}

extern "C" void on_cleanup_signal(int signal_number) {
  if (g_committing.load(std::memory_order_acquire)) {
    g_pending_signal.store(signal_number, std::memory_order_release);  // after the renames
    return;
  }
  die_by(signal_number);
}

void install_signal_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int s : kCleanupSignals) {
      struct sigaction current {};
      if (::sigaction(s, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) continue;
      struct sigaction action {};
      action.sa_handler = &on_cleanup_signal;
      sigemptyset(&action.sa_mask);
      action.sa_flags = SA_RESTART;
      ::sigaction(s, &action, nullptr);
    }
  });
}

int register_live(const std::filesystem::path& temporary) noexcept {
  const std::string& text = temporary.native();
  if (text.size() >= PATH_MAX) return -1;
  static std::mutex mutex;  // registering is not done by the handler; the handler only reads
  const std::lock_guard lock(mutex);
  for (std::size_t i = 0; i < g_live.size(); ++i) {
    if (!g_live[i].used.load(std::memory_order_relaxed)) {
      std::memcpy(g_live[i].path, text.c_str(), text.size() + 1);
      g_live[i].used.store(true, std::memory_order_release);
      return static_cast<int>(i);
    }
  }
  return -1;  // more live temporaries than slots: still all-or-nothing, just not on a signal
}

void unregister_live(int slot) noexcept {
  if (slot >= 0) g_live[static_cast<std::size_t>(slot)].used.store(false, std::memory_order_release);
}

/// Holds signals for the renames of a commit; delivers a held one at the end.
class CommitGuard {
 public:
  CommitGuard() noexcept { g_committing.store(true, std::memory_order_release); }
  ~CommitGuard() {
    g_committing.store(false, std::memory_order_release);
    if (const int s = g_pending_signal.exchange(0); s != 0) die_by(s);
  }
  CommitGuard(const CommitGuard&) = delete;
  CommitGuard& operator=(const CommitGuard&) = delete;
};

// Unique within the process (counter) and across processes (pid).
std::string temporary_name(const std::filesystem::path& destination, std::string_view kind) {
  static std::atomic<unsigned> counter{0};
  return fmt::format(".{}.{}-{}-{}", destination.filename().string(), kind, ::getpid(),
                     counter.fetch_add(1));
}

/// Flushes a written temporary to the disk, so a full disk fails here, before any rename.
void flush_to_disk(const std::filesystem::path& temporary, const std::filesystem::path& shown) {
  const int fd = ::open(temporary.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw OutputError(fmt::format("cannot write {}: {}", shown.string(), std::strerror(errno)));
  }
  const int result = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (result != 0) {
    throw OutputError(fmt::format("cannot write {}: {}", shown.string(), std::strerror(error)));
  }
}

}  // namespace

std::string unwritable_kind(const std::filesystem::path& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return {};  // absent (or a dangling link: replaced)
  if (S_ISREG(info.st_mode)) return {};
  if (S_ISDIR(info.st_mode)) return "a directory";
  if (S_ISFIFO(info.st_mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(info.st_mode)) return "a socket";
  if (S_ISCHR(info.st_mode)) return "a character device";
  if (S_ISBLK(info.st_mode)) return "a block device";
  return "not a regular file";
}

AtomicFileSet::~AtomicFileSet() {
  if (!committed_) discard();
}

std::filesystem::path AtomicFileSet::add(const std::filesystem::path& destination) {
  install_signal_handlers();
  const auto directory = destination.parent_path().empty() ? std::filesystem::path(".")
                                                           : destination.parent_path();
  const auto temporary = directory / temporary_name(destination, "tmp");
  entries_.push_back({temporary, destination, register_live(temporary)});
  return temporary;
}

void AtomicFileSet::commit() {
  try {
    for (const auto& entry : entries_) {
      if (const auto kind = unwritable_kind(entry.destination); !kind.empty()) {
        throw OutputError(fmt::format("refusing to write {}: it is {}, not a regular file",
                                      entry.destination.string(), kind));
      }
      flush_to_disk(entry.temporary, entry.destination);
    }
  } catch (const OutputError&) {
    discard();
    committed_ = true;
    throw;
  }
  const CommitGuard guard;
  // Backups of the destinations that exist, as hard links: the destination never disappears.
  std::vector<std::filesystem::path> backups(entries_.size());
  const auto restore = [&](std::size_t renamed) noexcept {
    for (std::size_t j = 0; j < entries_.size(); ++j) {
      std::error_code ignored;
      if (j < renamed) {
        if (backups[j].empty()) {
          std::filesystem::remove(entries_[j].destination, ignored);
        } else {
          std::filesystem::rename(backups[j], entries_[j].destination, ignored);
        }
      } else {
        std::filesystem::remove(entries_[j].temporary, ignored);
        if (!backups[j].empty()) std::filesystem::remove(backups[j], ignored);
      }
      unregister_live(entries_[j].slot);
    }
    committed_ = true;
  };
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    struct stat info {};
    if (::lstat(entries_[i].destination.c_str(), &info) != 0) continue;
    const auto backup = entries_[i].destination.parent_path() /
                        temporary_name(entries_[i].destination, "previous");
    if (::link(entries_[i].destination.c_str(), backup.c_str()) != 0) {
      const int error = errno;
      restore(0);
      throw OutputError(fmt::format("cannot keep the earlier {} while replacing it: {}",
                                    entries_[i].destination.string(), std::strerror(error)));
    }
    backups[i] = backup;
  }
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    std::error_code ec;
    std::filesystem::rename(entries_[i].temporary, entries_[i].destination, ec);
    if (ec) {
      restore(i);
      throw OutputError(fmt::format("cannot write {}: {}", entries_[i].destination.string(),
                                    ec.message()));
    }
    unregister_live(entries_[i].slot);
  }
  for (const auto& backup : backups) {
    std::error_code ignored;
    if (!backup.empty()) std::filesystem::remove(backup, ignored);
  }
  committed_ = true;
}

void AtomicFileSet::discard() noexcept {
  for (const auto& entry : entries_) {
    std::error_code ignored;
    std::filesystem::remove(entry.temporary, ignored);
    unregister_live(entry.slot);
  }
  entries_.clear();
}

}  // namespace hydrosteer::io
