#include "hydrosteer/rt/log_writer.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <fstream>
#include <stdexcept>

#include "hydrosteer/rt/clock.hpp"

namespace hydrosteer::rt {

namespace {
constexpr char kMagic[8] = {'H', 'S', 'R', 'T', 'L', 'O', 'G', '1'};
constexpr char kRecordTag = 'R';
constexpr char kEventTag = 'E';
constexpr std::size_t kFileBufferBytes = std::size_t{1} << 20;
}  // namespace

LogWriter::LogWriter(std::filesystem::path file, const std::string& header_json,
                     SpscRing<LogRecord>& records, SpscRing<LogEvent>& events, double period_s)
    : path_(std::move(file)),
      records_(records),
      events_(events),
      period_ns_(seconds_to_ns(period_s)),
      buffer_(kFileBufferBytes) {
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot create log file " + path_.string() + ": " +
                             std::strerror(errno));
  }
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
  const std::uint32_t sizes[3] = {static_cast<std::uint32_t>(sizeof(LogRecord)),
                                  static_cast<std::uint32_t>(sizeof(LogEvent)),
                                  static_cast<std::uint32_t>(header_json.size())};
  const bool ok = std::fwrite(kMagic, 1, sizeof(kMagic), file_) == sizeof(kMagic) &&
                  std::fwrite(sizes, sizeof(sizes), 1, file_) == 1 &&
                  std::fwrite(header_json.data(), 1, header_json.size(), file_) ==
                      header_json.size();
  if (!ok) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error("cannot write log file " + path_.string());
  }
}

LogWriter::~LogWriter() {
  if (thread_.joinable()) {
    finishing_.store(true, std::memory_order_release);
    thread_.join();
  }
  if (file_ != nullptr) std::fclose(file_);
}

void LogWriter::start() { thread_ = std::thread([this] { run(); }); }

void LogWriter::write_frame(char tag, const void* data, std::size_t size) {
  if (std::fputc(tag, file_) == EOF || std::fwrite(data, 1, size, file_) != size) {
    if (error_.empty()) error_ = "write to " + path_.string() + " failed: " + std::strerror(errno);
  }
}

std::size_t LogWriter::drain() {
  std::size_t moved = 0;
  LogRecord record;
  LogEvent event;
  std::lock_guard lock(mutex_);
  while (events_.try_pop(event)) {
    write_frame(kEventTag, &event, sizeof(event));
    event_list_.push_back(event);
    ++counters_.events_written;
    ++moved;
  }
  while (records_.try_pop(record)) {
    write_frame(kRecordTag, &record, sizeof(record));
    if (tap_ != nullptr && record.tick % tap_stride_ == 0) (void)tap_->try_push(record);
    wakeup_.add(record.wake_ns - record.due_ns);
    tet_.add(record.end_ns - record.wake_ns);
    controller_.add(record.controller_ns);
    if (previous_tick_ >= 0) {
      const std::int64_t expected = (record.tick - previous_tick_) * period_ns_;
      const std::int64_t actual = record.wake_ns - previous_wake_ns_;
      jitter_.add(actual > expected ? actual - expected : expected - actual);
    }
    previous_tick_ = record.tick;
    previous_wake_ns_ = record.wake_ns;
    ++counters_.records_written;
    counters_.last_tick = record.tick;
    counters_.link = record.link;
    counters_.supervisor_state = record.supervisor_state;
    counters_.supervisor_reasons = record.supervisor_reasons;
    ++moved;
    // Drain events between records too, so the event list stays in time order with them.
    while (events_.try_pop(event)) {
      write_frame(kEventTag, &event, sizeof(event));
      event_list_.push_back(event);
      ++counters_.events_written;
    }
  }
  return moved;
}

void LogWriter::run() {
  auto last_flush = std::chrono::steady_clock::now();
  while (!finishing_.load(std::memory_order_acquire)) {
    const bool idle = drain() == 0;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_flush >= kLogFlushInterval) {
      // To the kernel: what a killed process wrote so far survives it.
      std::lock_guard lock(mutex_);
      if (std::fflush(file_) != 0 && error_.empty()) {
        error_ = "write to " + path_.string() + " failed: " + std::strerror(errno);
      }
      last_flush = now;
    }
    if (idle) std::this_thread::sleep_for(kLogDrainInterval);
  }
  drain();  // what the producer pushed before finish()
}

bool LogWriter::finish() {
  finishing_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  drain();
  std::lock_guard lock(mutex_);
  if (file_ != nullptr) {
    if (std::fflush(file_) != 0 && error_.empty()) error_ = "flush of " + path_.string() + " failed";
    if (std::fclose(file_) != 0 && error_.empty()) error_ = "close of " + path_.string() + " failed";
    file_ = nullptr;
  }
  return error_.empty();
}

RunStatistics LogWriter::statistics() const {
  std::lock_guard lock(mutex_);
  RunStatistics s = counters_;
  s.wakeup_latency = wakeup_.percentiles();
  s.period_jitter = jitter_.percentiles();
  s.tet = tet_.percentiles();
  s.controller_tet = controller_.percentiles();
  return s;
}

std::vector<LogEvent> LogWriter::events() const {
  std::lock_guard lock(mutex_);
  return event_list_;
}

std::vector<LogEvent> LogWriter::events_since(std::size_t first) const {
  std::lock_guard lock(mutex_);
  if (first >= event_list_.size()) return {};
  return {event_list_.begin() + static_cast<std::ptrdiff_t>(first), event_list_.end()};
}

std::string LogWriter::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

namespace {
/// Puts each plant-reported D/A output where it belongs (read_log's comment).
void resolve_applied_voltages(LogContents& log) {
  if (log.records.empty()) return;
  const std::int64_t first = log.records.front().tick;
  const std::int64_t last = log.records.back().tick;
  if (last < first) return;
  std::vector<double> reported(static_cast<std::size_t>(last - first + 1),
                               std::numeric_limits<double>::quiet_NaN());
  const auto put = [&](std::int64_t tick, double v) {
    if (tick >= first && tick <= last) reported[static_cast<std::size_t>(tick - first)] = v;
  };
  for (const LogRecord& r : log.records) {
    if (r.reported_applied.first_tick < 0) continue;
    for (std::size_t i = 0; i < AppliedReport::kTicks; ++i) {
      const double v = r.reported_applied.voltage_V[i];
      if (!std::isnan(v)) put(r.reported_applied.first_tick + static_cast<std::int64_t>(i), v);
    }
  }
  for (const LogEvent& e : log.events) {
    if (e.kind == EventKind::kAppliedVoltage) put(e.tick, std::bit_cast<double>(e.detail));
  }
  for (LogRecord& r : log.records) {
    if (std::isnan(r.applied_V) && r.tick >= first && r.tick <= last) {
      r.applied_V = reported[static_cast<std::size_t>(r.tick - first)];
    }
  }
}
}  // namespace

LogContents read_log(const std::filesystem::path& file, LogTail tail) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read log file " + file.string());
  char magic[8];
  std::uint32_t sizes[3];
  in.read(magic, sizeof(magic));
  in.read(reinterpret_cast<char*>(sizes), sizeof(sizes));
  if (!in || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0 || sizes[0] != sizeof(LogRecord) ||
      sizes[1] != sizeof(LogEvent)) {
    throw std::runtime_error(file.string() + " is not a log of this hydrosteer build");
  }
  LogContents contents;
  contents.header_json.resize(sizes[2]);
  in.read(contents.header_json.data(), static_cast<std::streamsize>(sizes[2]));
  const auto size = std::filesystem::file_size(file);
  contents.records.reserve(static_cast<std::size_t>(size / (sizeof(LogRecord) + 1)));
  if (!in) {
    if (tail == LogTail::kMayBeCut) return contents;  // killed before the header was flushed
    throw std::runtime_error(file.string() + ": truncated header");
  }
  char tag = 0;
  const auto cut = [&](const char* what) {
    if (tail != LogTail::kMayBeCut) throw std::runtime_error(file.string() + ": truncated " + what);
    contents.cut_tail_bytes = static_cast<std::size_t>(in.gcount()) + 1;
  };
  while (in.get(tag)) {
    if (tag == kRecordTag) {
      LogRecord r;
      in.read(reinterpret_cast<char*>(&r), sizeof(r));
      if (!in) {
        cut("record");
        break;
      }
      contents.records.push_back(r);
    } else if (tag == kEventTag) {
      LogEvent e;
      in.read(reinterpret_cast<char*>(&e), sizeof(e));
      if (!in) {
        cut("event");
        break;
      }
      contents.events.push_back(e);
    } else {
      throw std::runtime_error(file.string() + ": unknown frame tag");
    }
  }
  resolve_applied_voltages(contents);
  return contents;
}

}  // namespace hydrosteer::rt
