#pragma once
/// \file
/// Lossless logging of the real-time loop. The loop pushes each tick's record (and rare
/// events) into preallocated lock-free rings (spsc_ring.hpp); the writer thread drains them
/// and streams them to a binary log file, and keeps the run's statistics (wake-up latency,
/// period jitter, TET: log-linear histograms). It never touches the loop's thread: a slow disk
/// only fills the ring, and a full ring is counted by the loop as lost records (must be 0).
///
/// Durability. The writer drains the rings every kLogDrainInterval when they are empty and
/// hands what it wrote to the kernel (fflush: write(2)) at least every kLogFlushInterval, so a
/// process killed outright (SIGKILL, a crash) loses at most the records of the last
/// kLogFlushInterval + kLogDrainInterval (about 52 ms; docs/realtime.md states 100 ms for a
/// writer thread the host delays); a stop by SIGINT, SIGTERM or `ctl stop` loses none (the
/// loop ends, the writer drains everything and closes the file).
///
/// Log file layout (little-endian, this machine's struct layout; read back only by
/// `read_log` at the end of the same run):
///   "HSRTLOG1" | u32 record_size | u32 event_size | u32 header_size | header (JSON text:
///   version, resolved config, controller signal names) | frames...
///   frame: u8 tag ('R' record | 'E' event) | the struct's bytes.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hydrosteer/rt/latency_histogram.hpp"
#include "hydrosteer/rt/spsc_ring.hpp"
#include "hydrosteer/rt/tick_record.hpp"

namespace hydrosteer::rt {

/// The run's timing statistics as the writer saw the records.
struct RunStatistics {
  Percentiles wakeup_latency;   ///< wake - due
  Percentiles period_jitter;    ///< |(wake_k - wake_j) - (k - j) T| for consecutive records
  Percentiles tet;              ///< wake .. end of write (the whole tick)
  Percentiles controller_tet;   ///< controller update + supervisor
  std::uint64_t records_written = 0;
  std::uint64_t events_written = 0;
  std::int64_t last_tick = -1;
  LinkCounters link;            ///< as of the last record
  std::uint8_t supervisor_state = 0;
  std::uint32_t supervisor_reasons = 0;
};

/// The writer's rhythm (the durability bound above).
inline constexpr std::chrono::milliseconds kLogDrainInterval{2};
inline constexpr std::chrono::milliseconds kLogFlushInterval{50};

class LogWriter {
 public:
  /// Creates `file` and writes the header; throws std::runtime_error if it cannot.
  LogWriter(std::filesystem::path file, const std::string& header_json,
            SpscRing<LogRecord>& records, SpscRing<LogEvent>& events, double period_s);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Hands every `stride`-th record (tick % stride == 0) to `tap` as well, for a live view
  /// (the browser panel): a full tap refuses the record and only the view misses it. Call
  /// before start(); the tap's consumer is the viewer's thread.
  void set_record_tap(SpscRing<LogRecord>& tap, std::int64_t stride) noexcept {
    tap_ = &tap;
    tap_stride_ = stride < 1 ? 1 : stride;
  }

  /// Starts the writer thread.
  void start();
  /// Call after the producer has stopped: drains both rings, flushes and closes the file,
  /// joins the thread. Returns false if a write failed (`error()` says why).
  bool finish();

  /// A consistent snapshot, callable from any thread while the writer runs.
  [[nodiscard]] RunStatistics statistics() const;
  /// Every event written so far (copy).
  [[nodiscard]] std::vector<LogEvent> events() const;
  /// The events written after the first `first` of them (copy): a viewer's increment.
  [[nodiscard]] std::vector<LogEvent> events_since(std::size_t first) const;
  [[nodiscard]] std::string error() const;
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  void run();
  std::size_t drain();
  void write_frame(char tag, const void* data, std::size_t size);

  std::filesystem::path path_;
  SpscRing<LogRecord>& records_;
  SpscRing<LogEvent>& events_;
  std::int64_t period_ns_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::thread thread_;
  std::atomic<bool> finishing_{false};
  SpscRing<LogRecord>* tap_ = nullptr;
  std::int64_t tap_stride_ = 1;

  mutable std::mutex mutex_;  // guards everything below (the writer is not real-time)
  LatencyHistogram wakeup_, jitter_, tet_, controller_;
  RunStatistics counters_;
  std::vector<LogEvent> event_list_;
  std::int64_t previous_wake_ns_ = 0;
  std::int64_t previous_tick_ = -1;
  std::string error_;
};

/// What a log file holds, read back at the end of the run.
struct LogContents {
  std::string header_json;
  std::vector<LogRecord> records;
  std::vector<LogEvent> events;
  std::size_t cut_tail_bytes = 0;  ///< kMayBeCut: bytes of a last frame the writer never finished
};

/// kComplete: a log its run finished (a cut frame is an error). kMayBeCut: a log whose process
/// was killed while writing (the records up to the cut are returned).
enum class LogTail { kComplete, kMayBeCut };

/// Reads a log written by LogWriter; throws std::runtime_error for a malformed file. A record
/// whose D/A output was not known when it was logged (a free-running HIL plant applies a command
/// after its tick) gets it from the plant's later report (LogRecord::reported_applied, the
/// kAppliedVoltage event of the final command).
[[nodiscard]] LogContents read_log(const std::filesystem::path& file,
                                   LogTail tail = LogTail::kComplete);

}  // namespace hydrosteer::rt
