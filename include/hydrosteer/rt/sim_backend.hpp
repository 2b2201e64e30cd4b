#pragma once
/// \file
/// The sim backend: the plant integrated in-process, tick by tick, by a sim::Stepper (the one
/// way to drive a simulator, sim/simulator.hpp), so a run without faults and without skipped
/// ticks records exactly what `hydrosteer simulate` records for the same scenario. The loop
/// paces it in real time (for demos and soak tests).
///
/// The plant keeps moving when the loop falls behind: `read(k)` first advances the plant from
/// the instant it stands at to t_k with the last applied voltage (the held D/A output), so
/// skipped ticks cost plant time as they would on the rig. The supply_loss fault switches the
/// integration to a second simulator whose plant has the reduced supply pressure (the sensors,
/// the reference and the time stay the primary simulator's).
///
/// Lifecycle (hardware.hpp): configure checks the two simulators agree; activate puts the
/// plant at rest at instant 0 (sensors re-seeded); deactivate does nothing (no device).

#include <optional>

#include "hydrosteer/model/plant_state.hpp"
#include "hydrosteer/rt/faults.hpp"
#include "hydrosteer/rt/hardware.hpp"
#include "hydrosteer/rt/tick_record.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::rt {

class SimBackend {
 public:
  /// `supply_loss`, when given, is the same rig with the supply pressure of the supply_loss
  /// fault (build it with the same settings); without it that fault kind is refused.
  explicit SimBackend(sim::Simulator simulator,
                      std::optional<sim::Simulator> supply_loss = std::nullopt);
  // The stepper refers to the simulators held here.
  SimBackend(const SimBackend&) = delete;
  SimBackend& operator=(const SimBackend&) = delete;

  /// Throws std::invalid_argument if the supply-loss plant runs at another control period.
  void configure();
  /// The plant at rest at instant 0, 0 V held.
  void activate();
  void deactivate() noexcept {}

  [[nodiscard]] ReadResult read(std::int64_t tick) noexcept;
  [[nodiscard]] WriteResult write(std::int64_t tick, double voltage_V) noexcept;
  /// The critically centred valve is closed at 0 V.
  [[nodiscard]] double safe_voltage() const noexcept { return 0.0; }

  /// The true plant at the instant of the last read, and the voltage the D/A applied last.
  [[nodiscard]] const PlantTruth& truth() const noexcept { return truth_; }
  [[nodiscard]] double applied_voltage() const noexcept { return stepper_.held_voltage_V(); }
  /// Why the plant stopped (kCompleted while it runs).
  [[nodiscard]] sim::RunStatus plant_status() const noexcept { return stepper_.status(); }
  [[nodiscard]] const model::PlantState& state() const noexcept { return stepper_.state(); }
  [[nodiscard]] const sim::Simulator& simulator() const noexcept { return simulator_; }

  [[nodiscard]] bool accepts_fault(const FaultKind& kind) const noexcept;
  void set_fault(std::size_t index, const FaultKind& kind, bool active) noexcept;

 private:
  sim::Simulator simulator_;
  std::optional<sim::Simulator> supply_loss_;
  bool supply_lost_ = false;
  sim::Stepper stepper_;  ///< the plant at the instant it stands at
  control::Measurement last_measurement_{};
  PlantTruth truth_{};
};
static_assert(HardwareInterface<SimBackend>);
static_assert(FaultAwareBackend<SimBackend>);

}  // namespace hydrosteer::rt
