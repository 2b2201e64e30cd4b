#include "hydrosteer/rt/hil_backend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/rt/clock.hpp"

namespace hydrosteer::rt {

namespace {
/// Applied voltages remembered: the whole run, up to this many ticks (8 MB; beyond it the ring
/// keeps the newest, which a log reads within a few ticks).
constexpr std::size_t kMaxAppliedRing = std::size_t{1} << 20;
/// Measurements kept by tick: a controller that stalls this many ticks still finds each
/// instant's measurement when it catches up (1024 ticks: 1 s at 1 kHz; 168 kB).
constexpr std::size_t kMeasurementRing = 1024;
/// The hello is resent this often until the challenge comes (a plant-server started a moment
/// later still answers); the confirm too, until the measurement of instant 0 comes.
constexpr std::int64_t kHandshakeRetryNs = 100'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// D/A reports kept that came after their tick left the log records' window (preallocated;
/// 64 Ki ticks: a minute of a 1 kHz free-running link with every report late).
constexpr std::size_t kLateReports = std::size_t{1} << 16;

void validate(const HilBackendOptions& o) {
  const auto positive = [](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(fmt::format("hil: {} must be finite and > 0", what));
    }
  };
  positive(o.control_period_s, "the control period (s)");
  positive(o.connect_timeout_s, "the connect timeout (s)");
  positive(o.reply_window_periods, "the reply window (control periods)");
  if (o.reply_window_periods > 1.0e6) {
    throw std::invalid_argument("hil: the reply window must be at most 1e6 control periods");
  }
  if (o.period_count < 1) throw std::invalid_argument("hil: the run needs at least one period");
  if (o.max_stale_ticks < 1) {
    throw std::invalid_argument("hil: max_stale_ticks must be >= 1 (ticks a measurement is held)");
  }
  if (!std::isfinite(o.safe_voltage_V)) throw std::invalid_argument("hil: safe voltage not finite");
  if (o.round_trip_capacity < 1) throw std::invalid_argument("hil: round_trip_capacity >= 1");
  rt::validate(o.faults, o.control_period_s);
}

MeasurementPayload no_measurement() noexcept {
  MeasurementPayload m;
  m.tick = -1;
  return m;
}
}  // namespace

HilBackend::HilBackend(const PreSharedKey& key, const HilBackendOptions& options)
    : options_((validate(options), options)),
      link_(key),
      transmitter_(options.faults),
      period_ns_(seconds_to_ns(options.control_period_s)),
      reply_window_ns_(seconds_to_ns(options.reply_window_periods * options.control_period_s)),
      ring_(kMeasurementRing, no_measurement()),
      newest_(no_measurement()),
      consumed_(no_measurement()),
      round_trips_(options.round_trip_capacity, 0),
      applied_(std::min(static_cast<std::size_t>(options.period_count) + 2, kMaxAppliedRing), kNaN),
      late_reports_(kLateReports, 0) {}

void HilBackend::configure() {
  if (!socket_) socket_.emplace(UdpSocket::connect(options_.plant));
}

void HilBackend::activate() {
  if (!socket_) throw std::logic_error("hil: activate() before configure()");
  handshake(monotonic_now_ns() + seconds_to_ns(options_.connect_timeout_s));
  active_ = true;
}

void HilBackend::handshake(std::int64_t deadline) {
  session_ = SecureLink::random_session();
  nonce_ = SecureLink::random_nonce();
  HelloPayload hello;
  hello.mode = options_.mode;
  hello.control_period_ns = period_ns_;
  hello.period_count = options_.period_count;
  hello.controller_nonce = nonce_;
  std::array<std::uint8_t, kMaxWireSize> out{};
  std::array<std::uint8_t, kMaxWireSize + 1> buffer{};
  std::uint64_t plant_session = 0;  // 0: no challenge yet
  ConfirmPayload confirm;
  confirm.controller_nonce = nonce_;
  std::int64_t next_send = 0;
  while (newest_tick_ < 0) {
    const std::int64_t now = monotonic_now_ns();
    if (now >= deadline) {
      throw std::runtime_error(fmt::format(
          "hil: no plant-server {} at {} within {:g} s (is it running, with the same key file "
          "and a scenario with T_c = {:g} s? {} packets were rejected)",
          plant_session == 0 ? "answered the hello" : "completed the handshake",
          options_.plant.describe(), options_.connect_timeout_s, options_.control_period_s,
          link_.counters().rejected_total()));
    }
    if (now >= next_send) {
      // Resent with a fresh sequence number each time, so the plant never sees a replay.
      const std::size_t size =
          plant_session == 0
              ? link_.seal_handshake(PacketType::kHello, hello, session_, 0, out)
              : link_.seal_handshake(PacketType::kConfirm, confirm, session_, plant_session, out);
      link_.count_send(size > 0 && socket_->send(std::span<const std::uint8_t>(out.data(), size)));
      next_send = now + kHandshakeRetryNs;
    }
    if (!socket_->wait_readable(std::min(deadline, next_send) - now)) continue;
    while (const auto size = socket_->receive(buffer)) {
      const std::span<const std::uint8_t> datagram(buffer.data(), std::min(*size, buffer.size()));
      const auto header = decode_header(datagram);
      if (header && header->type == PacketType::kChallenge) {
        const auto opened = link_.open_handshake(datagram);
        if (!opened) continue;
        const auto challenge = decode_challenge(opened->payload());
        // Only the challenge to this hello: addressed to this session, echoing this nonce.
        if (!challenge || opened->header.receiver_session != session_ ||
            challenge->controller_nonce != nonce_) {
          link_.count_rejection(RejectReason::kStaleHandshake);
          continue;
        }
        if (plant_session != 0) continue;  // a second challenge (our hello was resent)
        link_.count_accepted();
        plant_session = opened->header.sender_session;
        confirm.plant_nonce = challenge->plant_nonce;
        link_.begin_session(session_, plant_session,
                            link_.derive_session_key(session_, plant_session, nonce_,
                                                     challenge->plant_nonce));
        next_send = 0;  // the confirm goes out now
        continue;
      }
      if (!link_.in_session()) {
        link_.count_rejection(RejectReason::kWrongSession);
        continue;
      }
      const auto opened = link_.open(datagram);
      if (!opened) continue;
      if (opened->header.type != PacketType::kMeasurement) {
        link_.count_rejection(RejectReason::kUnexpectedType);
        continue;
      }
      const auto m = decode_measurement(opened->payload());
      if (!m) {
        link_.count_rejection(RejectReason::kMalformedPayload);
        continue;
      }
      accept(*m, monotonic_now_ns());
    }
  }
}

HilBackend::~HilBackend() { close(); }

void HilBackend::on_schedule(std::int64_t t0_ns, std::int64_t period_ns) noexcept {
  has_schedule_ = true;
  t0_ns_ = t0_ns;
  period_ns_ = period_ns;
}

double HilBackend::applied_voltage(std::int64_t tick) const noexcept {
  if (tick < 0) return kNaN;
  return applied_[static_cast<std::size_t>(tick) % applied_.size()];
}

void HilBackend::learn_applied(std::int64_t tick, double voltage_V, bool overwrite) noexcept {
  if (tick < 0 || std::isnan(voltage_V)) return;
  double& known = applied_[static_cast<std::size_t>(tick) % applied_.size()];
  const bool was_unknown = std::isnan(known);
  if (!was_unknown && !overwrite) return;
  known = voltage_V;
  // Older than the window the next log record reports (reported_applied): keep the tick, so the
  // session logs it at the end (late_applied_reports).
  if (was_unknown && tick + static_cast<std::int64_t>(AppliedReport::kTicks) <= read_tick_ + 1) {
    if (late_report_count_ < late_reports_.size()) {
      late_reports_[late_report_count_++] = tick;
    } else {
      ++late_reports_dropped_;
    }
  }
}

bool HilBackend::have(std::int64_t tick) const noexcept {
  return tick >= 0 && ring_[static_cast<std::size_t>(tick) % ring_.size()].tick == tick;
}

void HilBackend::accept(const MeasurementPayload& m, std::int64_t now_ns) noexcept {
  // The measurement of instant k carries the D/A output of command k-1.
  if (m.tick >= 1) learn_applied(m.tick - 1, m.applied_voltage_V, true);
  // The periods before, as far as this measurement knows them (a lost measurement's report).
  for (std::size_t i = 0; i < m.earlier_applied_V.size(); ++i) {
    learn_applied(m.tick - 2 - static_cast<std::int64_t>(i), m.earlier_applied_V[i], false);
  }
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
  if (m.tick <= read_tick_) ++late_;  // its tick was read without it
  ring_[static_cast<std::size_t>(m.tick) % ring_.size()] = m;
  if (m.tick > newest_tick_) {
    newest_ = m;
    newest_tick_ = m.tick;
  }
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

std::int64_t HilBackend::deadline_for(std::int64_t tick, std::int64_t now_ns) const noexcept {
  const std::int64_t due = has_schedule_ ? t0_ns_ + tick * period_ns_ : now_ns;
  return std::max(due + reply_window_ns_, now_ns + reply_window_ns_ / 2);
}

std::uint32_t HilBackend::wait_for(std::int64_t tick, std::int64_t deadline_ns) noexcept {
  std::uint32_t flags = kHardwareOk;
  while (!have(tick) && !plant_complete_ && !plant_stopped_) {
    const std::int64_t now = monotonic_now_ns();
    if (now >= deadline_ns) break;
    if (socket_->wait_readable(deadline_ns - now)) flags |= drain(monotonic_now_ns());
  }
  return flags;
}

ReadResult HilBackend::read(std::int64_t tick) noexcept {
  const std::int64_t start = monotonic_now_ns();
  tick_deadline_ns_ = deadline_for(tick, start);
  std::uint32_t flags = transmitter_.flush(start, [this](auto d) noexcept {
    return socket_->send(d);
  }) ? kHardwareOk : kWriteFailed;
  flags |= drain(start) | pending_read_flags_;
  pending_read_flags_ = kHardwareOk;
  // Both modes wait, until the tick's deadline, for the measurement of its instant: lockstep's
  // comes as the answer to the last command, free mode's at the plant's own instant.
  flags |= wait_for(tick, tick_deadline_ns_);
  read_tick_ = tick;
  ReadResult r;
  if (have(tick)) {
    consumed_ = ring_[static_cast<std::size_t>(tick) % ring_.size()];
    consumed_tick_ = tick;
    stale_ticks_ = 0;
  } else {
    // Hold the newest measurement older than this instant (a newer one is never used early).
    for (std::int64_t j = tick - 1; j > consumed_tick_ && tick - j < static_cast<std::int64_t>(ring_.size());
         --j) {
      if (have(j)) {
        consumed_ = ring_[static_cast<std::size_t>(j) % ring_.size()];
        consumed_tick_ = j;
        break;
      }
    }
    ++stale_ticks_;
    ++stale_reads_;
    flags |= kMeasurementStale;
  }
  r.measurement.time_s = consumed_.time_s;
  r.measurement.position_m = consumed_.position_m;
  r.measurement.pressure1_Pa = consumed_.pressure1_Pa;
  r.measurement.pressure2_Pa = consumed_.pressure2_Pa;
  r.measurement.true_velocity_m_per_s = consumed_.true_velocity_m_per_s;
  r.measurement.true_acceleration_m_per_s2 = consumed_.true_acceleration_m_per_s2;
  if (stale_ticks_ > options_.max_stale_ticks) flags |= kLinkLost;
  if (plant_stopped_) flags |= kPlantStopped;
  r.flags = flags;
  r.stale_ticks = stale_ticks_;
  return r;
}

WriteResult HilBackend::write(std::int64_t tick, double voltage_V) noexcept {
  CommandPayload command;
  command.tick = tick;
  command.echoed_measurement_tick = consumed_tick_;
  command.voltage_V = voltage_V;
  command.controller_send_time_ns = monotonic_now_ns();
  command.send_lateness_ns =
      has_schedule_ ? command.controller_send_time_ns - (t0_ns_ + tick * period_ns_) : 0;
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
  if (options_.mode == HilMode::kLockstep && ok && tick >= read_tick_) {
    // Wait for the plant's answer to this command (measurement tick+1, or the final packet),
    // until the tick's deadline; what this wait saw (a rejected packet) the next read reports.
    pending_read_flags_ |= wait_for(tick + 1, tick_deadline_ns_);
  }
  return {ok ? kHardwareOk : kWriteFailed};
}

double HilBackend::applied_voltage() const noexcept {
  if (options_.mode != HilMode::kLockstep || last_written_tick_ < 0) return kNaN;
  return applied_voltage(last_written_tick_);
}

AppliedReport HilBackend::reported_applied() const noexcept {
  AppliedReport report;
  if (read_tick_ < 0) return report;
  report.first_tick = read_tick_ - static_cast<std::int64_t>(AppliedReport::kTicks) + 1;
  for (std::size_t i = 0; i < AppliedReport::kTicks; ++i) {
    report.voltage_V[i] = applied_voltage(report.first_tick + static_cast<std::int64_t>(i));
  }
  return report;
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
                        n(RejectReason::kTooOld) + n(RejectReason::kStaleHandshake);
  out.rejected_reorder = n(RejectReason::kReordered);
  out.rejected_malformed = n(RejectReason::kTruncated) + n(RejectReason::kOversized) +
                           n(RejectReason::kMalformedHeader) + n(RejectReason::kMalformedPayload) +
                           n(RejectReason::kUnexpectedType);
  out.lost = link_.packets_missing();
  out.late = late_;
  out.stale_reads = stale_reads_;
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
  const std::int64_t deadline = monotonic_now_ns() + seconds_to_ns(timeout_s);
  while (newest_tick_ == before) {
    const std::int64_t now = monotonic_now_ns();
    if (now >= deadline) return false;
    if (socket_->wait_readable(deadline - now)) (void)drain(monotonic_now_ns());
  }
  return true;
}

void HilBackend::close() noexcept {
  if (closed_ || !active_) return;
  closed_ = true;
  // The last command the plant applies: the last instant's (the stop write after it is not).
  const std::int64_t last = std::min(last_written_tick_, options_.period_count);
  if (last >= 0) {
    // Wait (bounded) for the packet that reports the last command's applied voltage.
    const std::int64_t deadline =
        monotonic_now_ns() + std::max(reply_window_ns_, seconds_to_ns(kHilCloseWait_s));
    (void)drain(monotonic_now_ns());
    while (std::isnan(applied_voltage(last)) && !plant_stopped_) {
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
