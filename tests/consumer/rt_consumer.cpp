// Links hydrosteer::rt, hydrosteer::hil and hydrosteer::comedi only: 100 ticks of the
// real-time loop on the sim backend (PID, nominal plant), a pre-shared key from libsodium, and
// the comedi backend refusing a device that does not exist.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/rt/comedi_backend.hpp"
#include "hydrosteer/rt/key_file.hpp"
#include "hydrosteer/rt/loop.hpp"
#include "hydrosteer/rt/sim_backend.hpp"

int main() {
  using namespace hydrosteer;
  constexpr double kPeriod_s = 1.0e-3;
  constexpr std::int64_t kLastTick = 100;
  sim::SimulationSettings settings;
  settings.duration_s = 1.0;
  auto make_simulator = [&] {
    return sim::Simulator(model::Plant{model::PlantParameters{}}, sim::SineReference{},
                          sim::Disturbance{}, sim::SensorParameters{}, sim::ActuatorParameters{},
                          settings);
  };
  rt::SimBackend backend(make_simulator());
  rt::bring_up(backend);
  control::Pid controller(control::PidGains{}, kPeriod_s);
  rt::SupervisorSettings supervisor_settings;
  supervisor_settings.max_stall_s = 100.0;  // a loaded build machine must not latch the loop
  rt::Supervisor supervisor(supervisor_settings, rt::SupervisorPlant{}, kPeriod_s, 0.0);
  rt::SpscRing<rt::LogRecord> records(256);
  rt::SpscRing<rt::LogEvent> events(16);
  rt::LoopControl control;
  const rt::LoopResult loop =
      rt::run_loop(backend, controller, sim::Reference(sim::SineReference{}), supervisor,
                   rt::LogSink{records, events}, control, {kPeriod_s, kLastTick, {}});

  const rt::PreSharedKey key = rt::generate_key();
  bool any_key_byte_set = false;
  for (const auto byte : key.bytes) any_key_byte_set |= byte != 0;

  bool comedi_refused = false;
  try {
    rt::ComediRig rig;
    rig.device = "/nonexistent/comedi0";
    rt::ComediBackend daq(rig, kPeriod_s);
    rt::bring_up(daq);
  } catch (const std::runtime_error&) {
    comedi_refused = true;
  }
  std::printf("rt consumer: %lld ticks, %lld lost, key %s, comedi %s, final position %.6g m\n",
              static_cast<long long>(loop.ticks_run), static_cast<long long>(loop.records_lost),
              any_key_byte_set ? "generated" : "ALL ZERO",
              comedi_refused ? "refused the missing device" : "DID NOT REFUSE",
              backend.truth().position_m);
  return loop.ticks_run == kLastTick + 1 && loop.records_lost == 0 && any_key_byte_set &&
                 comedi_refused && std::isfinite(backend.truth().position_m)
             ? 0
             : 1;
}
