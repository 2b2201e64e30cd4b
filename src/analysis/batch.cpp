#include "hydrosteer/analysis/batch.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

#include <stdexcept>
#include <string>

namespace hydrosteer::analysis {

int hardware_threads() noexcept {
  const int n = oneapi::tbb::info::default_concurrency();
  return n > 0 ? n : 1;
}

namespace detail {

int resolve_threads(const BatchOptions& options) {
  if (options.threads < 0) {
    throw std::invalid_argument("batch threads must be >= 0 (0 = one per hardware thread), got " +
                                std::to_string(options.threads));
  }
  return options.threads == 0 ? hardware_threads() : options.threads;
}

void parallel_for_index(std::size_t count, int threads, void (*body)(void*, std::size_t),
                        void* context) {
  oneapi::tbb::task_arena arena(threads);
  arena.execute([&] {
    // One run per task: a run takes milliseconds, so the scheduling cost (~1 us per task) is
    // negligible, and fine-grained tasks balance runs of unequal length across the workers.
    oneapi::tbb::parallel_for(
        oneapi::tbb::blocked_range<std::size_t>(0, count, 1),
        [&](const oneapi::tbb::blocked_range<std::size_t>& range) {
          for (std::size_t i = range.begin(); i != range.end(); ++i) body(context, i);
        },
        oneapi::tbb::simple_partitioner{});
  });
}

}  // namespace detail
}  // namespace hydrosteer::analysis
