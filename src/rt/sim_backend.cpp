#include "hydrosteer/rt/sim_backend.hpp"

#include <stdexcept>

namespace hydrosteer::rt {

SimBackend::SimBackend(sim::Simulator simulator, std::optional<sim::Simulator> supply_loss)
    : simulator_(std::move(simulator)), supply_loss_(std::move(supply_loss)),
      stepper_(simulator_, 0, model::PlantState{}) {}

void SimBackend::configure() {
  if (supply_loss_ && supply_loss_->settings().control_period_s !=
                          simulator_.settings().control_period_s) {
    throw std::invalid_argument(
        "sim backend: the supply-loss plant must run at the scenario's control period");
  }
}

void SimBackend::activate() {
  stepper_ = sim::Stepper(simulator_);
  supply_lost_ = false;
  last_measurement_ = {};
  truth_ = {};
}

ReadResult SimBackend::read(std::int64_t tick) noexcept {
  ReadResult result;
  while (!stepper_.stopped() && stepper_.tick() < tick) {
    (void)stepper_.advance(supply_lost_ && supply_loss_ ? *supply_loss_ : simulator_);
  }
  if (stepper_.stopped()) {
    result.measurement = last_measurement_;
    result.flags = kPlantStopped | kMeasurementStale;
    result.stale_ticks =
        static_cast<std::uint32_t>(std::max<std::int64_t>(1, tick - stepper_.tick()));
    return result;
  }
  const sim::Simulator::Sample s = stepper_.sample();
  const model::PlantState& state = stepper_.state();
  result.measurement = s.measurement;
  last_measurement_ = s.measurement;
  truth_ = PlantTruth{true,
                      state.position(),
                      state.velocity(),
                      s.acceleration_m_per_s2,
                      state.pressure1(),
                      state.pressure2(),
                      state.spool_position(),
                      state.spool_velocity(),
                      s.disturbance.force_N,
                      s.disturbance.rate_N_per_s};
  return result;
}

WriteResult SimBackend::write(std::int64_t, double voltage_V) noexcept {
  (void)stepper_.actuate(voltage_V);
  return {};
}

bool SimBackend::accepts_fault(const FaultKind& kind) const noexcept {
  return std::holds_alternative<SupplyLossFault>(kind) && supply_loss_.has_value();
}

void SimBackend::set_fault(std::size_t, const FaultKind& kind, bool active) noexcept {
  if (std::holds_alternative<SupplyLossFault>(kind)) supply_lost_ = active;
}

}  // namespace hydrosteer::rt
