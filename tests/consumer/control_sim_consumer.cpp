// Links hydrosteer::control and hydrosteer::sim only: a PID loop on the nominal plant.
#include <cmath>
#include <cstdio>

#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/sim/simulator.hpp"

int main() {
  using namespace hydrosteer;
  sim::SimulationSettings settings;
  settings.duration_s = 1.0;
  sim::Simulator simulator(model::Plant{model::PlantParameters{}}, sim::SineReference{},
                           sim::Disturbance{}, sim::SensorParameters{}, sim::ActuatorParameters{},
                           settings);
  control::Pid controller(control::PidGains{}, settings.control_period_s);
  const sim::RunResult result = simulator.run(controller);
  std::printf("control+sim consumer: %s, %lld ticks, final position %.6g m\n",
              sim::to_string(result.status), static_cast<long long>(result.ticks_recorded),
              result.final_state.position());
  return result.ok() && std::isfinite(result.final_state.position()) ? 0 : 1;
}
