#include "hydrosteer/analysis/batch.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::analysis {
namespace {

TEST(SplitMix64, MatchesTheReferenceSequence) {
  // First outputs of the reference implementation (Vigna, splitmix64.c) for seed 1234567.
  SplitMix64 generator(1234567);
  const std::array<std::uint64_t, 5> expected{6457827717110365317ULL, 3203168211198807973ULL,
                                              9817491932198370423ULL, 4593380528125082431ULL,
                                              16408922859458223821ULL};
  for (const std::uint64_t value : expected) EXPECT_EQ(generator(), value);
}

TEST(RunSeed, IsTheStreamOfTheBatchSeedAndDistinctPerRun) {
  // run_seed(s, i) is output i + 1 of the SplitMix64 stream started at s.
  SplitMix64 stream(42);
  std::set<std::uint64_t> seen;
  for (std::uint64_t i = 0; i < 10000; ++i) {
    const std::uint64_t seed = run_seed(42, i);
    EXPECT_EQ(seed, stream());
    seen.insert(seed);
  }
  EXPECT_EQ(seen.size(), 10000U);
  EXPECT_NE(run_seed(42, 0), run_seed(43, 0));
}

/// What one Monte-Carlo run of the test batch varies.
struct RunConfig {
  double mass_kg;
  double bulk_modulus_Pa;
  std::uint64_t sensor_seed;
};

/// What it reports: enough of the trajectory that any numerical difference shows.
struct BatchOutcome {
  double peak_abs_error_m = 0.0;
  double sum_squared_error_m2 = 0.0;
  std::array<double, model::PlantState::kSize> final_state{};
  bool ok = false;
};

bool bit_identical(const BatchOutcome& a, const BatchOutcome& b) {
  return a.ok == b.ok && std::memcmp(&a.peak_abs_error_m, &b.peak_abs_error_m, sizeof(double)) == 0 &&
         std::memcmp(&a.sum_squared_error_m2, &b.sum_squared_error_m2, sizeof(double)) == 0 &&
         std::memcmp(a.final_state.data(), b.final_state.data(), sizeof(a.final_state)) == 0;
}

RunConfig make_config(std::size_t, SplitMix64& rng) {
  // +-10 % on mass and bulk modulus, and the sensor-noise seed: a typical robustness study.
  std::uniform_real_distribution<double> scale(0.9, 1.1);
  const model::PlantParameters nominal;
  RunConfig c{};
  c.mass_kg = nominal.load.mass_kg * scale(rng);
  c.bulk_modulus_Pa = nominal.fluid.bulk_modulus_Pa * scale(rng);
  c.sensor_seed = rng();
  return c;
}

BatchOutcome evaluate(const RunConfig& c) {
  model::PlantParameters p;
  p.load.mass_kg = c.mass_kg;
  p.fluid.bulk_modulus_Pa = c.bulk_modulus_Pa;
  p.valve.dynamics = model::ValveDynamics::kSecondOrder;
  sim::SensorParameters sensors;  // noisy: the seed matters
  sensors.seed = c.sensor_seed;
  sim::SimulationSettings settings;
  settings.duration_s = 0.2;  // short: the test is about reproducibility, not the physics
  sim::Simulator simulator(model::Plant{p}, sim::SineReference{0.01, 2.0, 0.0, 0.0},
                           sim::Disturbance{}, sensors, sim::ActuatorParameters{}, settings);
  control::Proportional controller(control::ProportionalGains{}, simulator.settings().control_period_s);
  struct ErrorObserver {
    BatchOutcome* out;
    void on_tick(const sim::TickRecord& r, std::span<const double>) noexcept {
      const double e = r.reference.position_m - r.state.position();
      out->peak_abs_error_m = std::max(out->peak_abs_error_m, std::abs(e));
      out->sum_squared_error_m2 += e * e;
    }
  };
  BatchOutcome outcome;
  ErrorObserver observer{&outcome};
  const sim::RunResult result = simulator.run(controller, observer);
  outcome.ok = result.ok();
  for (int i = 0; i < model::PlantState::kSize; ++i) outcome.final_state[i] = result.final_state[i];
  return outcome;
}

constexpr std::size_t kRuns = 12;
constexpr std::uint64_t kBatchSeed = 2021;

TEST(RunBatch, TwoThreadsGiveBitIdenticalResultsToTheSerialLoop) {
  const auto serial = run_batch(kRuns, kBatchSeed, make_config, evaluate, {.threads = 1});
  const auto parallel = run_batch(kRuns, kBatchSeed, make_config, evaluate, {.threads = 2});
  ASSERT_EQ(serial.size(), kRuns);
  ASSERT_EQ(parallel.size(), kRuns);
  for (std::size_t i = 0; i < kRuns; ++i) {
    EXPECT_TRUE(serial[i].ok) << "run " << i;
    EXPECT_TRUE(bit_identical(serial[i], parallel[i])) << "run " << i;
  }
  // The runs really differ (mass, bulk modulus and noise seed reach the simulation), so the
  // comparison above could fail if results were stored out of order.
  std::set<double> distinct;
  for (const auto& r : serial) distinct.insert(r.sum_squared_error_m2);
  EXPECT_EQ(distinct.size(), kRuns);
}

TEST(RunBatch, ReplayingOneRunAloneReproducesItsResult) {
  const auto results = run_batch(kRuns, kBatchSeed, make_config, evaluate, {.threads = 2});
  auto make = make_config;
  auto run = evaluate;
  for (const std::size_t i : {std::size_t{0}, std::size_t{5}, kRuns - 1}) {
    EXPECT_TRUE(bit_identical(replay_run(i, kBatchSeed, make, run), results[i])) << "run " << i;
  }
}

TEST(RunBatch, EachRunSeesOnlyItsOwnIndexAndSeed) {
  std::vector<std::uint64_t> seeds_seen(64, 0);
  const auto indices = run_batch(
      64, 99,
      [&seeds_seen](std::size_t i, SplitMix64& rng) {
        seeds_seen[i] = rng();  // first draw of run i's generator; slot i only
        return i;
      },
      [](std::size_t i) { return i; }, {.threads = 2});
  for (std::size_t i = 0; i < 64; ++i) {
    EXPECT_EQ(indices[i], i);
    SplitMix64 expected(run_seed(99, i));
    EXPECT_EQ(seeds_seen[i], expected());
  }
}

TEST(RunBatch, RejectsANegativeThreadCountAndPropagatesExceptions) {
  const auto identity = [](std::size_t i, SplitMix64&) { return i; };
  const auto echo = [](std::size_t i) { return i; };
  EXPECT_THROW((void)run_batch(4, 1, identity, echo, {.threads = -1}), std::invalid_argument);
  const auto failing = [](std::size_t i) -> std::size_t {
    if (i == 3) throw std::runtime_error("run 3 failed");
    return i;
  };
  EXPECT_THROW((void)run_batch(8, 1, identity, failing, {.threads = 2}), std::runtime_error);
  EXPECT_TRUE(run_batch(0, 1, identity, echo).empty());
  EXPECT_GE(hardware_threads(), 1);
}

}  // namespace
}  // namespace hydrosteer::analysis
