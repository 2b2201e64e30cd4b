// A campaign writer for the store's crash tests (campaign_store_test.cpp): creates FILE (or
// resumes it when it exists) and stores the synthetic runs still pending, BATCH per
// transaction, until all RUN_COUNT are stored. After its first commit it writes one byte to
// stdout, so a test knows it is under way before it kills it.
//
//   campaign_store_writer FILE RUN_COUNT BATCH                    exit 0 when all are stored
//   campaign_store_writer FILE RUN_COUNT BATCH --file-size-limit BYTES
//       limits every file it writes to BYTES (RLIMIT_FSIZE, SIGXFSZ ignored: write() fails with
//       EFBIG as on a full disk) and stores all pending runs in ONE batch: exits 3 after an
//       io::OutputError (message on stderr) if the store still holds exactly what it held
//       before, 4 if it does not, 0 if the batch fitted.
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "campaign_store_synthetic.hpp"
#include "hydrosteer/campaign/store.hpp"
#include "hydrosteer/io/error.hpp"

namespace {

using hydrosteer::campaign::CampaignRunRecord;
using hydrosteer::campaign::CampaignStore;

int limited_single_batch(CampaignStore& store, const std::vector<std::size_t>& pending,
                         rlim_t limit_bytes) {
  std::vector<CampaignRunRecord> batch;
  batch.reserve(pending.size());
  for (const std::size_t index : pending) batch.push_back(hydrosteer::testing::synthetic_run(index));
  const std::size_t stored_before = store.stored_runs();
  ::signal(SIGXFSZ, SIG_IGN);
  const rlimit limit{limit_bytes, limit_bytes};
  if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) {
    std::perror("setrlimit");
    return 5;
  }
  try {
    store.store(batch);
  } catch (const hydrosteer::io::OutputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    const std::size_t stored_after = store.stored_runs();
    if (stored_after != stored_before) {
      std::fprintf(stderr, "stored runs changed from %zu to %zu\n", stored_before, stored_after);
      return 4;
    }
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 6) {
    std::fprintf(stderr,
                 "usage: campaign_store_writer FILE RUN_COUNT BATCH [--file-size-limit BYTES]\n");
    return 2;
  }
  try {
    const std::filesystem::path file = argv[1];
    const std::size_t run_count = std::stoull(argv[2]);
    const std::size_t batch_size = std::stoull(argv[3]);
    CampaignStore store =
        std::filesystem::exists(file)
            ? CampaignStore::resume(file, hydrosteer::testing::kSyntheticConfig)
            : CampaignStore::create(file, hydrosteer::testing::kSyntheticConfig,
                                    hydrosteer::testing::synthetic_layout(run_count));
    const std::vector<std::size_t> pending = store.pending_runs();
    if (argc == 6) {
      return limited_single_batch(store, pending, static_cast<rlim_t>(std::stoull(argv[5])));
    }
    std::vector<CampaignRunRecord> batch;
    bool announced = false;
    for (std::size_t begin = 0; begin < pending.size(); begin += batch_size) {
      batch.clear();
      for (std::size_t i = begin; i < pending.size() && i < begin + batch_size; ++i) {
        batch.push_back(hydrosteer::testing::synthetic_run(pending[i]));
      }
      store.store(batch);
      if (!announced) {
        announced = ::write(STDOUT_FILENO, "+", 1) == 1;
      }
    }
    if (!announced && ::write(STDOUT_FILENO, "+", 1) != 1) return 1;
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "campaign_store_writer: %s\n", e.what());
    return 1;
  }
}
