#pragma once
/// \file
/// The hardware interface of the real-time loop: one concept, three backends (sim, hil,
/// comedi), split into read and write as ros2_control splits hardware access.
///
/// Per tick the loop calls, in this order:
///   1. `read(tick)`   -> the measurements of instant t_k (non-blocking, bounded time)
///   2. controller.update(measurement, reference)
///   3. supervisor (may replace the command by the safe command)
///   4. `write(tick, voltage_V)` -> the valve command for [t_k, t_k+1]
/// Both calls are noexcept, allocate nothing, lock nothing and report trouble through flags,
/// never by throwing. `configure` work (opening devices, sockets, building the plant) happens
/// in the backend's constructor, which may throw std::runtime_error / std::invalid_argument with
/// a clear message before anything moves.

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
  { hardware.read(tick) } noexcept -> std::same_as<ReadResult>;
  { hardware.write(tick, voltage_V) } noexcept -> std::same_as<WriteResult>;
  /// The command that makes the valve safe (null for the critically centred valve).
  { hardware.safe_voltage() } noexcept -> std::convertible_to<double>;
};

}  // namespace hydrosteer::rt
