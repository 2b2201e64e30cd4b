#include "hydrosteer/rt/probe.hpp"

#include "hydrosteer/rt/clock.hpp"

namespace hydrosteer::rt {

ProbeResult run_probe(double period_s, std::int64_t ticks, const RealtimeOptions& options) {
  ProbeResult result;
  result.realtime = apply_realtime_options(options);
  const auto period_ns = seconds_to_ns(period_s);
  LatencyHistogram wakeup;
  LatencyHistogram jitter;
  const std::int64_t t0 = monotonic_now_ns() + period_ns;
  std::int64_t previous_wake = 0;
  for (std::int64_t k = 0; k < ticks; ++k) {
    const std::int64_t due = t0 + k * period_ns;
    sleep_until_ns(due);
    const std::int64_t wake = monotonic_now_ns();
    wakeup.add(wake - due);
    if (k > 0) {
      const std::int64_t deviation = wake - previous_wake - period_ns;
      jitter.add(deviation < 0 ? -deviation : deviation);
    }
    previous_wake = wake;
  }
  result.wakeup_latency = wakeup.percentiles();
  result.period_jitter = jitter.percentiles();
  return result;
}

}  // namespace hydrosteer::rt
