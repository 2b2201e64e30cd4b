#pragma once
/// \file
/// The hardware interface of the real-time loop: one concept, three backends (sim, hil,
/// comedi), split into read and write as ros2_control splits hardware access, with the
/// explicit lifecycle of a ros2_control hardware component.
///
/// Lifecycle, in this order (rt::run_session drives it; docs/realtime.md "Backends"):
///   constructed    the options are held; nothing is opened, nothing moves
///   configure()    opens and checks what the backend needs (the plant, the socket, the
///                  device, the channel map); throws std::invalid_argument (a setting) or
///                  std::runtime_error (a device, a peer) with a message saying what to do
///   activate()     the last step before the first tick: the plant at rest (sim), the
///                  handshake with the plant server (hil), the safe voltage written (comedi);
///                  throws as configure does. Nothing is written to the outputs before it
///                  succeeded, so a run refused here leaves nothing behind
///   read / write   once per tick (below); noexcept, flags only, never an error by throwing
///   deactivate()   after the last tick (the loop has written the safe command): closes the
///                  session or the device's output; noexcept, idempotent (destructors call it)
///
/// Per tick the loop calls:
///   1. `read(tick)`   -> the measurements of instant t_k (non-blocking, bounded time)
///   2. controller.update(measurement, reference)
///   3. supervisor (may replace the command by the safe command)
///   4. `write(tick, voltage_V)` -> the valve command for [t_k, t_k+1]
/// Both calls are noexcept, allocate nothing, lock nothing and report trouble through flags.

#include <concepts>
#include <cstdint>

#include "hydrosteer/control/types.hpp"

namespace hydrosteer::rt {

/// Bit flags a backend raises on a read or a write. The supervisor decides what they mean.
enum HardwareFlag : std::uint32_t {
  kHardwareOk = 0,
  kMeasurementStale = 1u << 0,    ///< no new sample this tick: the last one is held
  kLinkLost = 1u << 1,            ///< the link has delivered nothing for too many ticks
  kPacketRejected = 1u << 2,      ///< a packet failed authentication, was replayed or reordered
  kDeviceError = 1u << 3,         ///< an A/D or D/A call failed
  kPlantStopped = 1u << 4,        ///< the simulated plant stopped (non-finite or diverged state)
  kWriteFailed = 1u << 5,         ///< the command could not be delivered
};

/// The result of `read`: the measurement of instant t_k plus what the backend noticed.
struct ReadResult {
  control::Measurement measurement;
  std::uint32_t flags = kHardwareOk;
  /// Ticks since the last fresh sample (0: fresh this tick).
  std::uint32_t stale_ticks = 0;
};

/// The result of `write`.
struct WriteResult {
  std::uint32_t flags = kHardwareOk;
};

/// A backend of the real-time loop.
template <class H>
concept HardwareInterface = requires(H& hardware, std::int64_t tick, double voltage_V) {
  { hardware.configure() };
  { hardware.activate() };
  { hardware.deactivate() } noexcept;
  { hardware.read(tick) } noexcept -> std::same_as<ReadResult>;
  { hardware.write(tick, voltage_V) } noexcept -> std::same_as<WriteResult>;
  /// The command that makes the valve safe (null for the critically centred valve).
  { hardware.safe_voltage() } noexcept -> std::convertible_to<double>;
};

/// Configures and activates a backend as rt::run_session does (for a caller that drives the
/// loop or the backend itself: tests, benchmarks). Throws what they throw.
template <HardwareInterface H>
void bring_up(H& hardware) {
  hardware.configure();
  hardware.activate();
}

}  // namespace hydrosteer::rt
