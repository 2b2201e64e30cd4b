/// One controller update, fed the measurements and references of a recorded nominal run in a
/// cycle (realistic values: every branch and the observers' states evolve as in a run, and the
/// compiler cannot fold anything). allocs/iter must be 0.

#include <benchmark/benchmark.h>

#include <vector>

#include "hydrosteer/control/abc.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/control/arc_leso.hpp"
#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/control/proportional.hpp"
#include "support/allocation_meter.hpp"
#include "support/nominal.hpp"

namespace hydrosteer::bench {
namespace {

struct RecordedInputs {
  std::vector<control::Measurement> measurements;
  std::vector<control::ReferenceSample> references;
  void on_tick(const sim::TickRecord& record, std::span<const double>) {
    measurements.push_back(record.measurement);
    references.push_back(record.reference);
  }
};

/// The controller inputs of the nominal 6 s run (proportional loop), recorded once.
const RecordedInputs& recorded_inputs() {
  static const RecordedInputs inputs = [] {
    sim::Simulator simulator = make_nominal_simulator({});
    auto controller = nominal_controller<control::Proportional>(control::ProportionalGains{});
    RecordedInputs recorded;
    (void)simulator.run(controller, recorded);
    return recorded;
  }();
  return inputs;
}

template <class Controller>
void controller_update(benchmark::State& state, Controller controller) {
  const RecordedInputs& inputs = recorded_inputs();
  const std::size_t n = inputs.measurements.size();
  std::size_t i = 0;
  double checksum = 0.0;
  const AllocationMeter meter;
  for (auto _ : state) {
    const control::Command command = controller.update(inputs.measurements[i], inputs.references[i]);
    benchmark::DoNotOptimize(command);
    checksum += command.voltage_V;
    i = i + 1 == n ? 0 : i + 1;
  }
  benchmark::DoNotOptimize(checksum);
  state.counters["allocs/iter"] = benchmark::Counter(static_cast<double>(meter.allocations()),
                                                     benchmark::Counter::kAvgIterations);
}

void BM_ControllerUpdate_Proportional(benchmark::State& state) {
  controller_update(state, nominal_controller<control::Proportional>(control::ProportionalGains{}));
}
BENCHMARK(BM_ControllerUpdate_Proportional);

void BM_ControllerUpdate_Pid(benchmark::State& state) {
  controller_update(state, nominal_controller<control::Pid>(control::PidGains{}));
}
BENCHMARK(BM_ControllerUpdate_Pid);

void BM_ControllerUpdate_Abc(benchmark::State& state) {
  controller_update(state, nominal_controller<control::Abc>(control::AbcGains{}));
}
BENCHMARK(BM_ControllerUpdate_Abc);

void BM_ControllerUpdate_AbsmcDo(benchmark::State& state) {
  controller_update(state, nominal_controller<control::AbsmcDo>(control::AbsmcDoGains{}));
}
BENCHMARK(BM_ControllerUpdate_AbsmcDo);

// ARC-LESO with the realistic rig's one-period latency (the prediction loop runs once).
void BM_ControllerUpdate_ArcLeso(benchmark::State& state) {
  controller_update(state, nominal_controller<control::ArcLeso>(control::ArcLesoGains{}));
}
BENCHMARK(BM_ControllerUpdate_ArcLeso);

}  // namespace
}  // namespace hydrosteer::bench
