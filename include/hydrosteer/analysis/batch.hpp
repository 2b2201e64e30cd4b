#pragma once
/// \file
/// Many independent runs (Monte Carlo, sweeps, tuning), in parallel, reproducibly.
///
///   results = run_batch(count, batch_seed, make_config, evaluate, {.threads = 2});
///
/// For each run index i in [0, count):
///   1. rng = SplitMix64(run_seed(batch_seed, i))           (a generator owned by run i only)
///   2. config = make_config(i, rng)                         (draws run i's parameters and seeds)
///   3. results[i] = evaluate(config)                        (the run itself)
///
/// Why it is reproducible:
///  - run i's randomness depends only on (batch_seed, i), never on the thread that runs it or
///    on the order runs are scheduled, so any run can be replayed alone (`replay_run`);
///  - results are stored by index, so the output order is the index order whatever the
///    scheduling, and a batch on N threads is bit-identical to the serial loop;
///  - the two callables get no shared mutable state from this API. They must not share any
///    themselves (each run builds its own simulator and controller): they are called
///    concurrently from several threads.
///
/// Threads: `threads` workers in a dedicated tbb::task_arena (0: one per hardware thread).
/// threads == 1 runs the plain serial loop on the calling thread. An exception thrown by a run
/// cancels the batch and is rethrown to the caller (TBB's exception propagation).

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

namespace hydrosteer::analysis {

/// SplitMix64's output function (Steele, Lea & Flood 2014): a bijective mix of 64 bits whose
/// outputs for consecutive inputs are statistically independent enough to seed generators.
[[nodiscard]] constexpr std::uint64_t splitmix64_mix(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31U);
}

/// SplitMix64's increment: 2^64 / golden ratio, odd, so the state visits all 2^64 values.
inline constexpr std::uint64_t kSplitMix64Gamma = 0x9e3779b97f4a7c15ULL;

/// Seed of run `index` in a batch seeded with `batch_seed`: output (index + 1) of the
/// SplitMix64 stream that starts at `batch_seed`. Computed directly (no stream to walk), so
/// run i's seed does not depend on any other run.
[[nodiscard]] constexpr std::uint64_t run_seed(std::uint64_t batch_seed,
                                               std::uint64_t index) noexcept {
  return splitmix64_mix(batch_seed + (index + 1U) * kSplitMix64Gamma);
}

/// SplitMix64 as a UniformRandomBitGenerator, for the `<random>` distributions in make_config.
/// 8 bytes of state, no allocation.
class SplitMix64 {
 public:
  using result_type = std::uint64_t;
  constexpr explicit SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}
  [[nodiscard]] static constexpr result_type min() noexcept { return 0; }
  [[nodiscard]] static constexpr result_type max() noexcept {
    return std::numeric_limits<result_type>::max();
  }
  constexpr result_type operator()() noexcept {
    state_ += kSplitMix64Gamma;
    return splitmix64_mix(state_);
  }

 private:
  std::uint64_t state_;
};

struct BatchOptions {
  int threads = 0;  ///< worker threads; 0 = one per hardware thread, 1 = serial loop
};

/// Hardware threads TBB would use by default (>= 1).
[[nodiscard]] int hardware_threads() noexcept;

namespace detail {
/// Calls body(context, i) for every i in [0, count), on `threads` workers of a task arena
/// (threads >= 2; validated by the caller). Type-erased so TBB stays out of this header.
void parallel_for_index(std::size_t count, int threads, void (*body)(void*, std::size_t),
                        void* context);
/// Throws std::invalid_argument for a negative thread count.
[[nodiscard]] int resolve_threads(const BatchOptions& options);
}  // namespace detail

/// The configuration make_config returns for a run.
template <class MakeConfig>
using BatchConfig =
    std::remove_cvref_t<std::invoke_result_t<MakeConfig&, std::size_t, SplitMix64&>>;

/// The result evaluate returns for a run.
template <class MakeConfig, class Evaluate>
using BatchResult =
    std::remove_cvref_t<std::invoke_result_t<Evaluate&, const BatchConfig<MakeConfig>&>>;

/// Run `index` of a batch, alone: bit-identical to run_batch(...)[index].
template <class MakeConfig, class Evaluate>
[[nodiscard]] BatchResult<MakeConfig, Evaluate> replay_run(std::size_t index,
                                                           std::uint64_t batch_seed,
                                                           MakeConfig& make_config,
                                                           Evaluate& evaluate) {
  SplitMix64 rng(run_seed(batch_seed, index));
  const BatchConfig<MakeConfig> config = make_config(index, rng);
  return evaluate(config);
}

/// `count` runs (see the file comment); results[i] belongs to run i.
template <class MakeConfig, class Evaluate>
[[nodiscard]] std::vector<BatchResult<MakeConfig, Evaluate>> run_batch(
    std::size_t count, std::uint64_t batch_seed, MakeConfig make_config, Evaluate evaluate,
    const BatchOptions& options = {}) {
  using Result = BatchResult<MakeConfig, Evaluate>;
  static_assert(std::default_initializable<Result> && std::movable<Result>,
                "a batch result must be default-constructible and movable: results are "
                "stored in a vector sized up front and filled by index");
  const int threads = detail::resolve_threads(options);
  std::vector<Result> results(count);
  if (threads == 1 || count < 2) {
    for (std::size_t i = 0; i < count; ++i) {
      results[i] = replay_run(i, batch_seed, make_config, evaluate);
    }
    return results;
  }
  struct Context {
    std::uint64_t batch_seed;
    MakeConfig* make_config;
    Evaluate* evaluate;
    Result* results;
  } context{batch_seed, &make_config, &evaluate, results.data()};
  // Each index writes only its own slot: no two tasks touch the same memory.
  detail::parallel_for_index(
      count, threads,
      [](void* opaque, std::size_t i) {
        auto& c = *static_cast<Context*>(opaque);
        c.results[i] = replay_run(i, c.batch_seed, *c.make_config, *c.evaluate);
      },
      &context);
  return results;
}

}  // namespace hydrosteer::analysis
