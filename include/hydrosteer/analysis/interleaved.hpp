#pragma once
/// \file
/// Several independent runs interleaved on one core: K closed loops stepped in lockstep, tick
/// k of run 0, tick k of run 1, ..., then tick k + 1 of each, with the RK4 stages of the K
/// plant steps taken together (stage 1 of every run, then stage 2, ...). The runs have no
/// dependency between them, so the core may overlap one run's dependency chains (the
/// divisions and square roots of each RK4 stage) with another's work.
///
/// What it gains is measured, not assumed (bench/README.md, "Campaigns":
/// BM_CampaignRunInterleaved against BM_CampaignRun): on this project's 2-vCPU machine the
/// nominal run already retires about 2 instructions per cycle (callgrind counts ~3 500
/// instructions per tick), so a single run is bound by instruction throughput rather than by
/// latency, and K runs in lockstep gain only 1.1-1.2x over K single runs. It is kept as the way to run
/// groups (correct, allocation-free, bit-identical), and as the place where SIMD lanes over
/// the K runs would go.
///
/// Every run is a sim::Stepper taken through the steps `Simulator::run` itself takes
/// (close_loop, then the plant step); the plant steps of the group are taken together, stage by
/// stage (Stepper::advance_together), which is where the overlap comes from. Run i's outcome is
/// bit-identical to running it alone (tests/analysis/interleaved_test.cpp). A run that ends
/// earlier (shorter, diverged) drops out of the lockstep; the others go on.
///
/// Use it where runs come in groups: a campaign or batch can hand each worker thread groups
/// of runs (run_interleaved below) instead of one run per task.

#include <array>
#include <cstddef>
#include <optional>
#include <type_traits>
#include <span>
#include <variant>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::analysis {

/// Default group size of run_interleaved (results do not depend on it).
inline constexpr std::size_t kDefaultInterleave = 4;

/// Steps simulators[i] closed around controllers[i] into observers[i], all in lockstep, and
/// writes run i's result to results[i]. The spans have one size (std::invalid_argument
/// otherwise, before any run starts; so is a controller built for another control period).
/// Allocates nothing once started; each run is bit-identical to
/// sim::run_closed_loop(simulators[i], controllers[i], observers[i]).
template <class Controller, class Observer>
void run_lockstep(std::span<sim::Simulator> simulators, std::span<Controller> controllers,
                  std::span<Observer> observers, std::span<sim::RunResult> results);

/// Runs each experiment's own controller (metrics, no trace), interleaved in groups of
/// `interleave` runs on the calling thread; outcome i is bit-identical to
/// run(experiments[i], options). A scenario that is open loop, or options asking for a trace,
/// run alone (run(experiment, options)), in their place in the output.
[[nodiscard]] std::vector<RunOutcome> run_interleaved(std::span<const Experiment> experiments,
                                                      const RunOptions& options = {},
                                                      std::size_t interleave = kDefaultInterleave);

// --- implementation ---------------------------------------------------------------------------

namespace detail {
void require_same_sizes(std::size_t simulators, std::size_t controllers, std::size_t observers,
                        std::size_t results);

template <class Controller>
decltype(auto) visit_controller(Controller& controller, auto&& body) {
  if constexpr (std::is_same_v<Controller, control::AnyController>) {
    return std::visit(body, controller);
  } else {
    return body(controller);
  }
}
}  // namespace detail

template <class Controller, class Observer>
void run_lockstep(std::span<sim::Simulator> simulators, std::span<Controller> controllers,
                  std::span<Observer> observers, std::span<sim::RunResult> results) {
  detail::require_same_sizes(simulators.size(), controllers.size(), observers.size(),
                             results.size());
  const std::size_t count = simulators.size();
  // Per-run bookkeeping: fixed arrays for the group sizes a core overlaps (up to
  // kMaxLockstepRuns), vectors allocated before the first tick beyond that.
  constexpr std::size_t kOnStack = sim::Simulator::kMaxLockstepRuns;
  std::array<std::optional<sim::Stepper>, kOnStack> steppers_on_stack;
  std::array<sim::Stepper*, kOnStack> stepping_on_stack;
  std::vector<std::optional<sim::Stepper>> steppers_on_heap;
  std::vector<sim::Stepper*> stepping_on_heap;
  std::optional<sim::Stepper>* steppers = steppers_on_stack.data();
  sim::Stepper** stepping = stepping_on_stack.data();
  if (count > kOnStack) {
    steppers_on_heap.resize(count);
    stepping_on_heap.resize(count);
    steppers = steppers_on_heap.data();
    stepping = stepping_on_heap.data();
  }
  for (std::size_t i = 0; i < count; ++i) {
    steppers[i].emplace(detail::visit_controller(
        controllers[i], [&](auto& c) { return simulators[i].begin_run(c); }));
  }
  for (;;) {
    // Steps 1-5 of this tick for every run still going (Stepper::close_loop) ...
    std::size_t going = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const bool step_next = detail::visit_controller(controllers[i], [&](auto& c) {
        return steppers[i]->close_loop(c, observers[i]);
      });
      if (step_next) stepping[going++] = &*steppers[i];
    }
    if (going == 0) break;
    // ... then their plant steps together (steps 6-7), kMaxLockstepRuns at a time.
    for (std::size_t first = 0; first < going; first += kOnStack) {
      const std::size_t n = going - first < kOnStack ? going - first : kOnStack;
      sim::Stepper::advance_together(std::span(stepping + first, n));
    }
  }
  for (std::size_t i = 0; i < count; ++i) results[i] = steppers[i]->result();
}

}  // namespace hydrosteer::analysis
