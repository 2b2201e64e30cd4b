#pragma once
/// \file
/// The bare platform probe: a thread that only sleeps with clock_nanosleep(TIMER_ABSTIME) on
/// the absolute schedule t0 + k T and measures how late it wakes. It does what the loop does
/// minus the tick's work, so probe and runtime measured side by side show what the runtime
/// adds to the platform's own latency (`hydrosteer run --probe`, bench/rt_latency_bench.cpp).

#include <cstdint>

#include "hydrosteer/rt/latency_histogram.hpp"
#include "hydrosteer/rt/realtime_setup.hpp"

namespace hydrosteer::rt {

struct ProbeResult {
  Percentiles wakeup_latency;
  Percentiles period_jitter;
  RealtimeReport realtime;
};

/// Runs `ticks` wake-ups at `period_s` on the calling thread after applying `options`.
[[nodiscard]] ProbeResult run_probe(double period_s, std::int64_t ticks,
                                    const RealtimeOptions& options = {});

}  // namespace hydrosteer::rt
