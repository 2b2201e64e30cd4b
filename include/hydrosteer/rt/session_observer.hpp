#pragma once
/// \file
/// A non-real-time observer of a running session (the browser panel, rt/panel.hpp): what it
/// may read and the one way it may act. It reads the loop's published counters (LoopControl's
/// atomics), the writer's statistics and events, and a tap of the log records the writer thread
/// fills (every stride-th record, lock-free); it acts only through `request`, the session's
/// control handler, the very path `hydrosteer ctl` takes (set-gains is validated there, clear-
/// fault, stop and trigger-fault are the same requests). The loop never sees the observer.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hydrosteer/rt/faults.hpp"
#include "hydrosteer/rt/log_writer.hpp"
#include "hydrosteer/rt/loop.hpp"
#include "hydrosteer/rt/spsc_ring.hpp"
#include "hydrosteer/rt/tick_record.hpp"

namespace hydrosteer::rt {

struct SessionView {
  const LoopControl& control;
  const LogWriter& writer;
  /// Every `scope_stride`-th record, from the writer thread (the observer is its consumer).
  SpscRing<LogRecord>& scope;
  std::int64_t scope_stride = 1;
  double period_s = 0.0;
  std::int64_t last_tick = -1;  ///< -1: until stopped
  const std::vector<FaultSpec>& faults;
  /// The control handler: one request line of JSON in, one reply line out (control_server.hpp).
  std::function<std::string(const std::string&)> request;
};

class SessionObserver {
 public:
  virtual ~SessionObserver() = default;
  /// Records a second the observer wants in its tap (the writer's stride follows from it).
  [[nodiscard]] virtual double scope_rate_Hz() const noexcept = 0;
  /// Called once the log writer runs, before the loop starts; may throw std::runtime_error
  /// (the session then ends before its first tick, the backend made safe).
  virtual void start(const SessionView& view) = 0;
  /// Called after the loop ended, before the log is finished; idempotent.
  virtual void stop() noexcept = 0;
};

/// Records the observer's tap holds (20 s at 200 records/s: a viewer thread the host delays
/// by seconds loses none).
inline constexpr std::size_t kScopeTapRecords = 4096;

}  // namespace hydrosteer::rt
