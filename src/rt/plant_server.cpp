#include "hydrosteer/rt/plant_server.hpp"

#include <arpa/inet.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/rt/clock.hpp"
#include "hydrosteer/sim/assembly.hpp"

namespace hydrosteer::rt {

namespace {
/// serve() looks at its stop flag at least this often.
constexpr std::int64_t kStopPollNs = 50'000'000;
}  // namespace

sim::Simulator make_plant_simulator(const sim::Scenario& scenario,
                                    const sim::LoadedInputs& inputs) {
  // The one assembly (sim/assembly.hpp), as `simulate` builds its run. No CVODE factory: the
  // real-time layer links control and sim only, and a served plant must step in bounded time.
  return sim::Assembly(scenario, inputs).simulator();
}

PlantServer::PlantServer(sim::Simulator& simulator, const PreSharedKey& key,
                         const PlantServerOptions& options)
    : simulator_(simulator),
      socket_(UdpSocket::bind(options.listen)),
      link_(key),
      options_(options),
      transmitter_(options.faults),
      control_period_ns_(seconds_to_ns(simulator.settings().control_period_s)),
      stepper_(simulator, 0, model::PlantState{}) {
  if (!(options.session_idle_timeout_s > 0.0) || !std::isfinite(options.session_idle_timeout_s)) {
    throw std::invalid_argument("plant-server: the session idle timeout must be finite and > 0 s");
  }
  if (options.max_sessions < 0) throw std::invalid_argument("plant-server: max_sessions >= 0");
  validate(options.faults, simulator.settings().control_period_s);
  feed_.period_s = simulator.settings().control_period_s;
}

void PlantServer::serve(const std::atomic<bool>& stop) {
  std::array<std::uint8_t, kMaxWireSize + 1> buffer{};
  const std::int64_t idle_ns = seconds_to_ns(options_.session_idle_timeout_s);
  while (!stop.load(std::memory_order_relaxed)) {
    if (options_.max_sessions > 0 && phase_ == Phase::kIdle &&
        stats_.sessions >= static_cast<std::uint64_t>(options_.max_sessions)) {
      return;
    }
    std::int64_t now = monotonic_now_ns();
    // Wake at the next free-running instant, or to look at the stop flag.
    std::int64_t wait = kStopPollNs;
    if (phase_ == Phase::kFree) wait = std::min(wait, next_free_due_ns() - now);
    if (wait > 0 && socket_.wait_readable(wait)) {
      UdpEndpoint from;
      while (const auto size = socket_.receive(buffer, &from)) {
        handle_datagram(std::span<const std::uint8_t>(buffer.data(), std::min(*size, buffer.size())),
                        from, monotonic_now_ns());
        if (*size > buffer.size()) link_.count_rejection(RejectReason::kOversized);
      }
    }
    now = monotonic_now_ns();
    (void)transmitter_.flush(now, [this](std::span<const std::uint8_t> d) noexcept {
      return socket_.send_to(d, peer_);
    });
    // Every instant that is due (several after a stall: the schedule is absolute, no drift).
    while (phase_ == Phase::kFree && now >= next_free_due_ns()) free_tick(now);
    if (phase_ != Phase::kIdle && now - last_activity_ns_ > idle_ns) end_session();
    publish_feed();
  }
  publish_feed();
}

void PlantServer::publish_feed() noexcept {
  constexpr auto relaxed = std::memory_order_relaxed;
  const PlantSessionState state = phase_ == Phase::kLockstep ? PlantSessionState::kLockstep
                                  : phase_ == Phase::kFree   ? PlantSessionState::kFree
                                  : phase_ == Phase::kComplete ? PlantSessionState::kComplete
                                                               : PlantSessionState::kIdle;
  feed_.session_state.store(static_cast<std::uint8_t>(state), relaxed);
  feed_.peer_ipv4.store(ntohl(peer_.address.sin_addr.s_addr), relaxed);
  feed_.peer_port.store(ntohs(peer_.address.sin_port), relaxed);
  feed_.sessions.store(stats_.sessions, relaxed);
  feed_.tick.store(tick_, relaxed);
  feed_.period_count.store(period_count_, relaxed);
  const model::PlantState& x = stepper_.state();
  feed_.position_m.store(x.position(), relaxed);
  feed_.velocity_m_per_s.store(x.velocity(), relaxed);
  feed_.pressure1_Pa.store(x.pressure1(), relaxed);
  feed_.pressure2_Pa.store(x.pressure2(), relaxed);
  feed_.applied_voltage_V.store(held_voltage_V_, relaxed);
  feed_.load_force_N.store(sample_.disturbance.force_N, relaxed);
  const PacketCounters& packets = link_.counters();
  feed_.packets_received.store(packets.accepted, relaxed);
  feed_.packets_sent.store(packets.sent, relaxed);
  feed_.packets_rejected.store(packets.rejected_total(), relaxed);
  feed_.packets_dropped.store(transmitter_.counters().dropped, relaxed);
  feed_.commands_applied.store(stats_.commands_applied, relaxed);
  feed_.commands_late.store(stats_.commands_late, relaxed);
  feed_.periods_without_command.store(stats_.periods_without_command, relaxed);
  feed_.periods_stepped.store(stats_.periods_stepped, relaxed);
  feed_.plant_stops.store(stats_.plant_stops, relaxed);
}

std::int64_t PlantServer::next_free_due_ns() const noexcept {
  if (!free_aligned_) return std::numeric_limits<std::int64_t>::max();
  // Half a period before the controller's tick: the measurement is there when it reads.
  return free_t0_ns_ + (tick_ + 1) * control_period_ns_ - control_period_ns_ / 2;
}

void PlantServer::handle_datagram(std::span<const std::uint8_t> datagram, const UdpEndpoint& from,
                                  std::int64_t now_ns) {
  // Route by the (unauthenticated) header; each path authenticates before using anything.
  const auto header = decode_header(datagram);
  if (header && SecureLink::is_handshake(header->type)) {
    const auto opened = link_.open_handshake(datagram);
    if (!opened) return;
    if (opened->header.type == PacketType::kHello) {
      const auto hello = decode_hello(opened->payload());
      if (!hello) {
        link_.count_rejection(RejectReason::kMalformedPayload);
        return;
      }
      on_hello(*opened, *hello, from, now_ns);
    } else if (opened->header.type == PacketType::kConfirm) {
      const auto confirm = decode_confirm(opened->payload());
      if (!confirm) {
        link_.count_rejection(RejectReason::kMalformedPayload);
        return;
      }
      on_confirm(*opened, *confirm, from, now_ns);
    } else {
      link_.count_rejection(RejectReason::kUnexpectedType);  // a challenge is the plant's own
    }
    return;
  }
  if (phase_ == Phase::kIdle) {
    link_.count_rejection(RejectReason::kWrongSession);
    return;
  }
  const auto opened = link_.open(datagram);
  if (!opened) return;
  if (opened->header.type != PacketType::kCommand && opened->header.type != PacketType::kGoodbye) {
    link_.count_rejection(RejectReason::kUnexpectedType);
    return;
  }
  const auto command = decode_command(opened->payload());
  if (!command || !std::isfinite(command->voltage_V)) {
    link_.count_rejection(RejectReason::kMalformedPayload);
    return;
  }
  last_activity_ns_ = now_ns;
  peer_ = from;  // an authentic packet of the session: answer where it came from
  if (opened->header.type == PacketType::kGoodbye) {
    end_session();
    return;
  }
  on_command(*command, now_ns);
}

void PlantServer::on_hello(const OpenedPacket& opened, const HelloPayload& hello,
                           const UdpEndpoint& from, std::int64_t now_ns) {
  // A session is live, the period is not the scenario's, or no instant would be run: refused,
  // and counted as refused (never as accepted). No challenge: nothing to confirm.
  if (phase_ != Phase::kIdle || hello.control_period_ns != control_period_ns_ ||
      hello.period_count < 1) {
    ++stats_.hellos_refused;
    link_.count_rejection(RejectReason::kHelloRefused);
    return;
  }
  // A challenge bound to this hello: fresh plant session and nonce, kept until confirmed or
  // expired. A replayed hello only draws a challenge its sender cannot confirm.
  PendingChallenge& slot = pending_[next_pending_];
  next_pending_ = (next_pending_ + 1) % pending_.size();
  slot.used = false;
  slot.controller_session = opened.header.sender_session;
  slot.plant_session = SecureLink::random_session();
  while (slot.plant_session == slot.controller_session) slot.plant_session = SecureLink::random_session();
  slot.controller_nonce = hello.controller_nonce;
  slot.plant_nonce = SecureLink::random_nonce();
  slot.hello = hello;
  slot.expires_ns = now_ns + seconds_to_ns(kChallengeLifetime_s);
  ChallengePayload challenge{hello.controller_nonce, slot.plant_nonce};
  std::array<std::uint8_t, kMaxWireSize> out{};
  const std::size_t size = link_.seal_handshake(PacketType::kChallenge, challenge,
                                                slot.plant_session, slot.controller_session, out);
  link_.count_send(size > 0 && socket_.send_to(std::span<const std::uint8_t>(out.data(), size), from));
  ++stats_.challenges_sent;
}

void PlantServer::on_confirm(const OpenedPacket& opened, const ConfirmPayload& confirm,
                             const UdpEndpoint& from, std::int64_t now_ns) {
  const PacketHeader& h = opened.header;
  if (phase_ != Phase::kIdle) {
    // The live controller repeats its confirm: the measurement of instant 0 was lost or is on
    // its way. Anything else is refused.
    if (h.sender_session == link_.peer_session() && h.receiver_session == link_.own_session() &&
        tick_ == 0) {
      send_measurement(0, kPlantOk, now_ns);
      return;
    }
    ++stats_.confirms_refused;
    link_.count_rejection(RejectReason::kStaleHandshake);
    return;
  }
  for (PendingChallenge& slot : pending_) {
    if (slot.used || slot.expires_ns < now_ns || slot.controller_session != h.sender_session ||
        slot.plant_session != h.receiver_session || slot.controller_nonce != confirm.controller_nonce ||
        slot.plant_nonce != confirm.plant_nonce) {
      continue;
    }
    slot.used = true;  // once
    link_.count_accepted();
    const SessionKey key = link_.derive_session_key(slot.controller_session, slot.plant_session,
                                                    slot.controller_nonce, slot.plant_nonce);
    link_.begin_session(slot.plant_session, slot.controller_session, key);
    peer_ = from;
    ++stats_.sessions;
    period_count_ = std::min(slot.hello.period_count, simulator_.period_count());
    tick_ = 0;
    stepper_ = sim::Stepper(simulator_);
    sample_ = stepper_.sample();
    held_voltage_V_ = 0.0;
    step_history_V_.fill(std::numeric_limits<double>::quiet_NaN());
    pending_voltage_V_ = 0.0;
    pending_tick_ = -1;
    fresh_command_ = false;
    last_command_time_ns_ = 0;
    last_command_arrival_ns_ = now_ns;
    last_activity_ns_ = now_ns;
    free_aligned_ = false;
    free_t0_ns_ = 0;
    stopped_ = false;
    phase_ = slot.hello.mode == HilMode::kLockstep ? Phase::kLockstep : Phase::kFree;
    send_measurement(0, kPlantOk, now_ns);
    return;
  }
  ++stats_.confirms_refused;
  link_.count_rejection(RejectReason::kStaleHandshake);
}

void PlantServer::end_session() noexcept {
  phase_ = Phase::kIdle;
  link_.end_session();  // nothing is accepted until the next handshake
}

bool PlantServer::step_period(double voltage_V) noexcept {
  for (std::size_t i = step_history_V_.size() - 1; i > 0; --i) step_history_V_[i] = step_history_V_[i - 1];
  step_history_V_[0] = voltage_V;
  stepper_.hold(voltage_V);
  const sim::RunStatus status = stepper_.advance();
  ++stats_.periods_stepped;
  ++tick_;
  if (status != sim::RunStatus::kCompleted) {
    ++stats_.plant_stops;
    sample_.time_s = static_cast<double>(tick_) * simulator_.settings().control_period_s;
    return false;
  }
  sample_ = stepper_.sample();
  return true;
}

void PlantServer::on_command(const CommandPayload& command, std::int64_t now_ns) noexcept {
  if (phase_ == Phase::kComplete) {  // the plant stopped or ran to its end
    if (!stopped_ && command.tick == period_count_) {
      // The command of the last instant (free mode): no step after it; report its D/A output.
      held_voltage_V_ = simulator_.actuate_command(command.voltage_V);
      ++stats_.commands_applied;
      send_measurement(period_count_ + 1, kPlantRunComplete, now_ns);
      return;
    }
    ++stats_.commands_late;
    return;
  }
  if (phase_ == Phase::kFree) {
    // When the controller's tick 0 was due, as this clock sees it; the earliest estimate is the
    // least delayed one.
    const std::int64_t t0 = now_ns - command.tick * control_period_ns_ - command.send_lateness_ns;
    if (!free_aligned_ || t0 < free_t0_ns_) free_t0_ns_ = t0;
    free_aligned_ = true;
    if (command.tick >= pending_tick_) {  // the newest command wins
      pending_tick_ = command.tick;
      pending_voltage_V_ = simulator_.actuate_command(command.voltage_V);
      last_command_time_ns_ = command.controller_send_time_ns;
      last_command_arrival_ns_ = now_ns;
      fresh_command_ = true;
      ++stats_.commands_applied;
    } else {
      ++stats_.commands_late;
    }
    return;
  }
  // Lockstep.
  if (command.tick < tick_) {
    ++stats_.commands_late;
    return;
  }
  last_command_time_ns_ = command.controller_send_time_ns;
  last_command_arrival_ns_ = now_ns;
  const double voltage = simulator_.actuate_command(command.voltage_V);
  if (tick_ >= period_count_) {
    // The command of the last instant: no step after it; report its D/A output.
    // The session stays open for the controller's goodbye (or ends when idle).
    if (command.tick == tick_) {
      held_voltage_V_ = voltage;
      ++stats_.commands_applied;
    } else {
      ++stats_.commands_late;
    }
    send_measurement(tick_ + 1, kPlantRunComplete, now_ns);
    return;
  }
  // Periods whose commands were lost: the valve holds its last input.
  while (tick_ < command.tick && tick_ < period_count_) {
    ++stats_.periods_without_command;
    if (!step_period(held_voltage_V_)) {
      send_measurement(tick_, kPlantRunStopped, now_ns);
      phase_ = Phase::kComplete;
      stopped_ = true;
      return;
    }
  }
  if (tick_ >= period_count_) {
    send_measurement(tick_, kPlantRunComplete | kPlantCommandMissed, now_ns);
    return;
  }
  held_voltage_V_ = voltage;
  ++stats_.commands_applied;
  if (!step_period(voltage)) {
    send_measurement(tick_, kPlantRunStopped, now_ns);
    phase_ = Phase::kComplete;
    stopped_ = true;
    return;
  }
  send_measurement(tick_, kPlantOk, monotonic_now_ns());
}

void PlantServer::free_tick(std::int64_t now_ns) noexcept {
  std::uint32_t flags = kPlantOk;
  if (fresh_command_) {
    held_voltage_V_ = pending_voltage_V_;
    fresh_command_ = false;
  } else {
    flags |= kPlantCommandMissed;
    ++stats_.periods_without_command;
  }
  if (!step_period(held_voltage_V_)) {
    send_measurement(tick_, flags | kPlantRunStopped, now_ns);
    phase_ = Phase::kComplete;
    stopped_ = true;
    return;
  }
  if (tick_ >= period_count_) {
    flags |= kPlantRunComplete;
    phase_ = Phase::kComplete;  // no more ticks; the goodbye (or the idle timeout) ends it
  }
  send_measurement(tick_, flags, now_ns);
}

void PlantServer::send_measurement(std::int64_t tick, std::uint32_t flags,
                                   std::int64_t now_ns) noexcept {
  MeasurementPayload m;
  m.tick = tick;
  m.plant_send_time_ns = monotonic_now_ns();
  m.echoed_command_time_ns = last_command_time_ns_;
  m.echoed_command_hold_ns = last_command_time_ns_ == 0 ? 0 : m.plant_send_time_ns - last_command_arrival_ns_;
  const bool sampled = (flags & kPlantRunStopped) == 0 && tick <= period_count_;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  m.time_s = sample_.time_s;
  m.position_m = sampled ? sample_.measurement.position_m : kNaN;
  m.pressure1_Pa = sampled ? sample_.measurement.pressure1_Pa : kNaN;
  m.pressure2_Pa = sampled ? sample_.measurement.pressure2_Pa : kNaN;
  m.true_velocity_m_per_s = sample_.measurement.true_velocity_m_per_s;
  m.true_acceleration_m_per_s2 = sample_.measurement.true_acceleration_m_per_s2;
  for (int i = 0; i < model::PlantState::kSize; ++i) m.true_state[static_cast<std::size_t>(i)] = stepper_.state()[i];
  m.external_force_N = sample_.disturbance.force_N;
  m.external_force_rate_N_per_s = sample_.disturbance.rate_N_per_s;
  m.applied_voltage_V = held_voltage_V_;
  // Periods before the one applied_voltage_V reports: a measurement of instant j reports
  // [j-1, j], the last step's; the final packet (after the last instant) the command of K.
  const std::size_t skip = tick > tick_ ? 0 : 1;
  for (std::size_t i = 0; i < m.earlier_applied_V.size(); ++i) {
    m.earlier_applied_V[i] = step_history_V_[i + skip];
  }
  if (transmitter_.spec().any() && (tick == transmitter_.spec().corrupt_tick ||
                                    tick == transmitter_.spec().replay_tick ||
                                    tick == transmitter_.spec().delay_tick ||
                                    transmitter_.spec().randomly_lost(tick) ||
                                    (tick >= transmitter_.spec().loss_start_tick &&
                                     tick < transmitter_.spec().loss_start_tick +
                                                transmitter_.spec().loss_ticks))) {
    m.plant_flags |= kPlantInjectedFault;
  }
  m.plant_flags |= flags;
  std::array<std::uint8_t, kMaxWireSize> out{};
  const std::size_t size = link_.seal(PacketType::kMeasurement, m, out);
  if (size == 0) {
    link_.count_send(false);
    return;
  }
  const bool ok = transmitter_.send(
      tick, std::span<const std::uint8_t>(out.data(), size), now_ns,
      [this](std::span<const std::uint8_t> d) noexcept { return socket_.send_to(d, peer_); });
  link_.count_send(ok);
}

}  // namespace hydrosteer::rt
