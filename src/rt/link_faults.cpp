#include "hydrosteer/rt/link_faults.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace hydrosteer::rt {

void validate(const LinkFaultSpec& spec, double control_period_s) {
  const auto bad = [](const char* key, const std::string& what) {
    return std::invalid_argument(fmt::format("faults.{}: {}", key, what));
  };
  if (spec.loss_start_tick < -1) throw bad("packet_loss_start_tick", "must be -1 (none) or >= 0");
  if (spec.loss_ticks < 0) throw bad("packet_loss_ticks", "must be >= 0");
  if (spec.loss_start_tick >= 0 && spec.loss_ticks == 0) {
    throw bad("packet_loss_ticks", "must be >= 1 when packet_loss_start_tick is set");
  }
  if (spec.corrupt_tick < -1) throw bad("corrupt_packet_tick", "must be -1 (none) or >= 0");
  if (spec.replay_tick < -1 || spec.replay_tick == 0) {
    throw bad("replay_packet_tick", "must be -1 (none) or >= 1 (it resends the tick before)");
  }
  if (spec.delay_tick < -1) throw bad("delay_spike_tick", "must be -1 (none) or >= 0");
  if (!(spec.loss_probability >= 0.0 && spec.loss_probability < 1.0)) {
    throw bad("packet_loss_probability", "must lie in [0, 1)");
  }
  if (!(spec.delay_s >= 0.0) || !std::isfinite(spec.delay_s)) {
    throw bad("delay_spike_s", "must be finite and >= 0 s");
  }
  if (spec.delay_tick >= 0) {
    // Two datagrams per tick at most (one plus a replay) are held during the spike.
    const double held = 2.0 * spec.delay_s / control_period_s;
    if (!(spec.delay_s > 0.0) || held > static_cast<double>(FaultyTransmitter::kMaxDelayed)) {
      throw bad("delay_spike_s",
                fmt::format("must lie in (0, {:g}] s at T_c = {:g} s (the held datagrams are "
                            "preallocated)",
                            static_cast<double>(FaultyTransmitter::kMaxDelayed) / 2.0 *
                                control_period_s,
                            control_period_s));
    }
  }
}

}  // namespace hydrosteer::rt
