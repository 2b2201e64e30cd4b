#include "hydrosteer/rt/hil_backend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace hydrosteer::rt {

namespace {
constexpr double kNanosecondsPerSecond = 1e9;
/// Applied voltages remembered: the whole run, up to this many ticks (8 MB; beyond it the ring
/// keeps the newest, which a log reads within a few ticks).
constexpr std::size_t kMaxAppliedRing = std::size_t{1} << 20;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::int64_t to_ns(double seconds) noexcept {
  return static_cast<std::int64_t>(std::llround(seconds * kNanosecondsPerSecond));
}

void validate(const HilBackendOptions& o) {
  const auto positive = [](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(fmt::format("hil: {} must be finite and > 0 s", what));
    }
  };
  positive(o.control_period_s, "the control period");
  positive(o.connect_timeout_s, "the connect timeout");
  positive(o.lockstep_reply_timeout_s, "the lockstep reply timeout");
  if (o.period_count < 1) throw std::invalid_argument("hil: the run needs at least one period");
  if (o.max_stale_ticks < 1) {
    throw std::invalid_argument("hil: max_stale_ticks must be >= 1 (ticks a measurement is held)");
  }
  if (!std::isfinite(o.safe_voltage_V)) throw std::invalid_argument("hil: safe voltage not finite");
  if (o.round_trip_capacity < 1) throw std::invalid_argument("hil: round_trip_capacity >= 1");
  rt::validate(o.faults, o.control_period_s);
}
}  // namespace

HilBackend::HilBackend(const PreSharedKey& key, const HilBackendOptions& options)
    : options_((validate(options), options)),
      link_(key),
      transmitter_(options.faults),
      round_trips_(options.round_trip_capacity, 0),
      applied_(std::min(static_cast<std::size_t>(options.period_count) + 2, kMaxAppliedRing), kNaN) {
  last_.tick = -1;
}

void HilBackend::configure() {
  if (!socket_) socket_.emplace(UdpSocket::connect(options_.plant));
}

void HilBackend::activate() {
  if (!socket_) throw std::logic_error("hil: activate() before configure()");
  const HilBackendOptions& options = options_;
  link_.begin_session(SecureLink::random_session(), 0);
  HelloPayload hello;
  hello.mode = options.mode;
  hello.control_period_ns = to_ns(options.control_period_s);
  hello.period_count = options.period_count;
  std::array<std::uint8_t, kMaxWireSize> out{};
  const std::int64_t deadline = monotonic_now_ns() + to_ns(options.connect_timeout_s);
  // The hello is resent every 100 ms (a plant-server started a moment later still answers),
  // in the same session with a fresh sequence number, so the plant never sees a replay.
  constexpr std::int64_t kHelloRetryNs = 100'000'000;
  std::int64_t next_hello = 0;
  while (newest_tick_ < 0) {
    const std::int64_t now = monotonic_now_ns();
    if (now >= deadline) {
      throw std::runtime_error(fmt::format(
          "hil: no plant-server answered at {} within {:g} s (is it running, with the same key "
          "file and a scenario with T_c = {:g} s? {} packets were rejected)",
          options.plant.describe(), options.connect_timeout_s, options.control_period_s,
          link_.counters().rejected_total()));
    }
    if (now >= next_hello) {
      const std::size_t size = link_.seal(PacketType::kHello, hello, out);
      link_.count_send(socket_->send(std::span<const std::uint8_t>(out.data(), size)));
      next_hello = now + kHelloRetryNs;
    }
    if (socket_->wait_readable(std::min(deadline, next_hello) - now)) {
      (void)drain(monotonic_now_ns());
    }
  }
}

HilBackend::~HilBackend() { close(); }

double HilBackend::applied_voltage(std::int64_t tick) const noexcept {
  if (tick < 0) return kNaN;
  return applied_[static_cast<std::size_t>(tick) % applied_.size()];
}

void HilBackend::accept(const MeasurementPayload& m, std::int64_t now_ns) noexcept {
  if (m.tick <= newest_tick_) return;  // an older instant than one already held
  // The measurement of instant k carries the D/A output of command k-1.
  if (m.tick >= 1) applied_[static_cast<std::size_t>(m.tick - 1) % applied_.size()] = m.applied_voltage_V;
  if (m.echoed_command_time_ns != 0 && m.echoed_command_time_ns != last_echoed_command_time_ns_) {
    last_echoed_command_time_ns_ = m.echoed_command_time_ns;
    const std::int64_t round_trip = now_ns - m.echoed_command_time_ns - m.echoed_command_hold_ns;
    round_trips_[round_trip_count_ % round_trips_.size()] = round_trip;
    ++round_trip_count_;
  }
  if ((m.plant_flags & kPlantRunComplete) != 0) plant_complete_ = true;
  if ((m.plant_flags & kPlantRunStopped) != 0) plant_stopped_ = true;
  // The final packet (after the last command) has no new sample: keep the last measurement.
  if ((m.plant_flags & kPlantRunComplete) != 0 && m.tick > options_.period_count) return;
  last_ = m;
  newest_tick_ = m.tick;
}

std::uint32_t HilBackend::drain(std::int64_t now_ns) noexcept {
  std::uint32_t flags = kHardwareOk;
  std::array<std::uint8_t, kMaxWireSize + 1> buffer{};
  while (const auto size = socket_->receive(buffer)) {
    const auto opened = link_.open(std::span<const std::uint8_t>(
        buffer.data(), std::min(*size, buffer.size())));
    if (!opened) {
      flags |= kPacketRejected;
      continue;
    }
    if (opened->header.type != PacketType::kMeasurement) {
      link_.count_rejection(RejectReason::kUnexpectedType);
      flags |= kPacketRejected;
      continue;
    }
    const auto m = decode_measurement(opened->payload());
    if (!m) {
      link_.count_rejection(RejectReason::kMalformedPayload);
      flags |= kPacketRejected;
      continue;
    }
    accept(*m, now_ns);
  }
  return flags;
}

ReadResult HilBackend::result_for(std::int64_t tick, bool fresh, std::uint32_t flags) noexcept {
  (void)tick;
  ReadResult r;
  r.measurement.time_s = last_.time_s;
  r.measurement.position_m = last_.position_m;
  r.measurement.pressure1_Pa = last_.pressure1_Pa;
  r.measurement.pressure2_Pa = last_.pressure2_Pa;
  r.measurement.true_velocity_m_per_s = last_.true_velocity_m_per_s;
  r.measurement.true_acceleration_m_per_s2 = last_.true_acceleration_m_per_s2;
  if (fresh) {
    stale_ticks_ = 0;
    consumed_tick_ = newest_tick_;
    consumed_ = last_;
  } else {
    ++stale_ticks_;
    flags |= kMeasurementStale;
  }
  if (stale_ticks_ > options_.max_stale_ticks) flags |= kLinkLost;
  if (plant_stopped_) flags |= kPlantStopped;
  r.flags = flags;
  r.stale_ticks = stale_ticks_;
  return r;
}

ReadResult HilBackend::read(std::int64_t tick) noexcept {
  std::uint32_t flags = transmitter_.flush(monotonic_now_ns(), [this](auto d) noexcept {
    return socket_->send(d);
  }) ? kHardwareOk : kWriteFailed;
  flags |= drain(monotonic_now_ns()) | pending_read_flags_;
  pending_read_flags_ = kHardwareOk;
  if (options_.mode == HilMode::kLockstep && newest_tick_ < tick && !plant_complete_ &&
      !plant_stopped_) {
    const std::int64_t deadline = monotonic_now_ns() + to_ns(options_.lockstep_reply_timeout_s);
    for (;;) {
      const std::int64_t now = monotonic_now_ns();
      if (newest_tick_ >= tick || now >= deadline) break;
      if (socket_->wait_readable(deadline - now)) flags |= drain(monotonic_now_ns());
    }
  }
  return result_for(tick, newest_tick_ > consumed_tick_, flags);
}

WriteResult HilBackend::write(std::int64_t tick, double voltage_V) noexcept {
  CommandPayload command;
  command.tick = tick;
  command.echoed_measurement_tick = consumed_tick_;
  command.voltage_V = voltage_V;
  command.controller_send_time_ns = monotonic_now_ns();
  std::array<std::uint8_t, kMaxWireSize> out{};
  const std::size_t size = link_.seal(PacketType::kCommand, command, out);
  last_written_tick_ = tick;
  if (size == 0) {
    link_.count_send(false);
    return {kWriteFailed};
  }
  const bool ok = transmitter_.send(tick, std::span<const std::uint8_t>(out.data(), size),
                                    command.controller_send_time_ns,
                                    [this](auto d) noexcept { return socket_->send(d); });
  link_.count_send(ok);
  if (options_.mode == HilMode::kLockstep && ok) {
    // Wait for the plant's answer to this command (measurement tick+1, or the final packet).
    const std::int64_t deadline = monotonic_now_ns() + to_ns(options_.lockstep_reply_timeout_s);
    while (newest_tick_ <= tick && !plant_complete_ && !plant_stopped_) {
      const std::int64_t now = monotonic_now_ns();
      if (now >= deadline) break;
      // What this wait saw (a rejected packet) is reported by the next read.
      if (socket_->wait_readable(deadline - now)) pending_read_flags_ |= drain(monotonic_now_ns());
    }
  }
  return {ok ? kHardwareOk : kWriteFailed};
}

double HilBackend::last_applied_voltage() const noexcept {
  if (options_.mode != HilMode::kLockstep || last_written_tick_ < 0) return kNaN;
  return applied_voltage(last_written_tick_);
}

PlantTruth HilBackend::truth() const noexcept {
  PlantTruth t;
  if (consumed_.tick < 0) return t;
  t.available = true;
  t.position_m = consumed_.true_state[0];
  t.velocity_m_per_s = consumed_.true_state[1];
  t.pressure1_Pa = consumed_.true_state[2];
  t.pressure2_Pa = consumed_.true_state[3];
  t.spool_position_m = consumed_.true_state[4];
  t.spool_velocity_m_per_s = consumed_.true_state[5];
  t.acceleration_m_per_s2 = consumed_.true_acceleration_m_per_s2;
  t.external_force_N = consumed_.external_force_N;
  t.external_force_rate_N_per_s = consumed_.external_force_rate_N_per_s;
  return t;
}

LinkCounters HilBackend::link_counters() const noexcept {
  const PacketCounters& c = link_.counters();
  const auto n = [&c](RejectReason r) { return c.rejected_for(r); };
  LinkCounters out;
  out.sent = c.sent;
  out.received = c.accepted;
  out.rejected_authentication = n(RejectReason::kAuthenticationFailed);
  // A packet of an earlier session is a replay of it, and so is one older than the window.
  out.rejected_replay = n(RejectReason::kReplayed) + n(RejectReason::kWrongSession) +
                        n(RejectReason::kTooOld);
  out.rejected_reorder = n(RejectReason::kReordered);
  out.rejected_malformed = n(RejectReason::kTruncated) + n(RejectReason::kOversized) +
                           n(RejectReason::kMalformedHeader) + n(RejectReason::kMalformedPayload) +
                           n(RejectReason::kUnexpectedType);
  out.lost = link_.packets_missing();
  if (round_trip_count_ > round_trips_logged_) {
    out.round_trip_ns = round_trips_[(round_trip_count_ - 1) % round_trips_.size()];
    round_trips_logged_ = round_trip_count_;
  }
  return out;
}

void HilBackend::set_fault(std::size_t, const FaultKind& kind, bool active) noexcept {
  if (std::holds_alternative<PacketLossFault>(kind)) transmitter_.set_drop(active);
  if (std::holds_alternative<CorruptPacketFault>(kind) && active) transmitter_.corrupt_next();
  if (std::holds_alternative<ReplayPacketFault>(kind) && active) transmitter_.replay_next();
  if (std::holds_alternative<DelaySpikeFault>(kind)) transmitter_.set_hold(active);
}

bool HilBackend::await_measurement(double timeout_s) noexcept {
  const std::int64_t before = newest_tick_;
  const std::int64_t deadline = monotonic_now_ns() + to_ns(timeout_s);
  while (newest_tick_ == before) {
    const std::int64_t now = monotonic_now_ns();
    if (now >= deadline) return false;
    if (socket_->wait_readable(deadline - now)) (void)drain(monotonic_now_ns());
  }
  return true;
}

void HilBackend::close() noexcept {
  if (closed_ || !socket_ || newest_tick_ < 0) return;
  closed_ = true;
  if (options_.mode == HilMode::kLockstep && last_written_tick_ >= options_.period_count) {
    // Wait (bounded) for the final packet with the last command's applied voltage.
    const std::int64_t deadline = monotonic_now_ns() + to_ns(options_.lockstep_reply_timeout_s);
    while (!plant_complete_ && !plant_stopped_) {
      const std::int64_t now = monotonic_now_ns();
      if (now >= deadline) break;
      if (socket_->wait_readable(deadline - now)) (void)drain(monotonic_now_ns());
    }
  }
  (void)transmitter_.flush(std::numeric_limits<std::int64_t>::max(),
                           [this](auto d) noexcept { return socket_->send(d); });
  CommandPayload bye;
  bye.tick = last_written_tick_;
  bye.voltage_V = options_.safe_voltage_V;
  bye.controller_send_time_ns = monotonic_now_ns();
  std::array<std::uint8_t, kMaxWireSize> out{};
  const std::size_t size = link_.seal(PacketType::kGoodbye, bye, out);
  if (size > 0) link_.count_send(socket_->send(std::span<const std::uint8_t>(out.data(), size)));
}

}  // namespace hydrosteer::rt
