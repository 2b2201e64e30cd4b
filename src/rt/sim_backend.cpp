#include "hydrosteer/rt/sim_backend.hpp"

namespace hydrosteer::rt {

SimBackend::SimBackend(sim::Simulator simulator, std::optional<sim::Simulator> supply_loss)
    : simulator_(std::move(simulator)), supply_loss_(std::move(supply_loss)) {
  state_ = simulator_.start();
}

ReadResult SimBackend::read(std::int64_t tick) noexcept {
  ReadResult result;
  while (status_ == sim::RunStatus::kCompleted && plant_tick_ < tick) {
    if (supply_lost_ && supply_loss_) {
      // The twin integrates with the delay lines and taps of the run this simulator samples.
      supply_loss_->take_step_memory(simulator_);
      status_ = supply_loss_->step(state_, plant_tick_, held_V_);
      simulator_.take_step_memory(*supply_loss_);
    } else {
      status_ = simulator_.step(state_, plant_tick_, held_V_);
    }
    ++plant_tick_;
  }
  if (status_ != sim::RunStatus::kCompleted) {
    result.measurement = last_measurement_;
    result.flags = kPlantStopped | kMeasurementStale;
    result.stale_ticks = static_cast<std::uint32_t>(std::max<std::int64_t>(1, tick - plant_tick_));
    return result;
  }
  const sim::Simulator::Sample s = simulator_.sample(tick, state_);
  result.measurement = s.measurement;
  last_measurement_ = s.measurement;
  truth_ = PlantTruth{true,
                      state_.position(),
                      state_.velocity(),
                      s.acceleration_m_per_s2,
                      state_.pressure1(),
                      state_.pressure2(),
                      state_.spool_position(),
                      state_.spool_velocity(),
                      s.disturbance.force_N,
                      s.disturbance.rate_N_per_s};
  return result;
}

WriteResult SimBackend::write(std::int64_t, double voltage_V) noexcept {
  held_V_ = simulator_.actuate_command(voltage_V);
  return {};
}

bool SimBackend::accepts_fault(const FaultKind& kind) const noexcept {
  return std::holds_alternative<SupplyLossFault>(kind) && supply_loss_.has_value();
}

void SimBackend::set_fault(std::size_t, const FaultKind& kind, bool active) noexcept {
  if (std::holds_alternative<SupplyLossFault>(kind)) supply_lost_ = active;
}

}  // namespace hydrosteer::rt
