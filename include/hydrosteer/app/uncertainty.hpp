#pragma once
/// \file
/// The comparison over the uncertainty set U as one pipeline (issue 24; docs/experiments.md,
/// "Robust control over U"): U is a campaign file (scenarios/campaigns/realistic_uncertainty.toml
/// by default). Its controllers (labels, starting gains: what the design model knows) are
/// tuned on its own draws, the tuning sample (tune_robust with the budget rule, common random
/// numbers); the held-out sample is the same file with another campaign seed and more draws,
/// each run with every held-out noise seed. Then each tuned controller runs on the issue's
/// one-change-at-a-time rigs around U's base. No printing, no files written.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "hydrosteer/analysis/uncertainty_comparison.hpp"
#include "hydrosteer/io/atomic_file.hpp"

namespace hydrosteer::app {

/// The shipped uncertainty set, relative to the source or install tree's scenarios/ folder.
inline constexpr std::string_view kUncertaintyCampaign = "campaigns/realistic_uncertainty.toml";

struct UncertaintyRequest {
  std::filesystem::path campaign;              ///< the uncertainty set's campaign file
  std::size_t heldout_draws = 200;             ///< rigs of the held-out sample
  std::uint64_t heldout_campaign_seed = 2424;  ///< its draws (the file's own seed: the tuning)
  std::vector<std::uint64_t> heldout_seeds{3001, 3002, 3003};  ///< noise seeds per rig
  /// One-change-at-a-time table: its seeds (the review used 2001-2003).
  std::vector<std::uint64_t> change_seeds{2001, 2002, 2003};
  analysis::UncertaintySettings settings;
  /// Smoke test: 2 evaluations per gain, 2 tuning draws, 2 held-out rigs with one seed, one
  /// change seed, runs of 2 s.
  bool quick = false;
};

struct UncertaintyResult {
  analysis::UncertaintyComparison comparison;
  std::vector<analysis::ChangeRow> changes;
  std::string campaign_name;
  std::vector<std::string> parameter_keys;  ///< the sampled keys, as the rigs list them
};

/// Throws io::InputError for a campaign file that does not load, std::invalid_argument for
/// settings the comparison refuses.
[[nodiscard]] UncertaintyResult compare_over_uncertainty(
    const UncertaintyRequest& request, const analysis::UncertaintyProgress& progress = {});

/// The replay of each controller's worst held-out run, as files added to `files` under `dir`:
/// `uncertainty/worst_LABEL.toml` (the rig, its noise seed and the tuned controller: a
/// scenario `simulate` runs as it is) and `gains_uncertainty.json` (every controller's tuned
/// gains). Returns, per controller, the command that reruns its worst run.
[[nodiscard]] std::vector<std::string> write_uncertainty_replays(
    const analysis::UncertaintyComparison& comparison, const std::filesystem::path& dir,
    io::AtomicFileSet& files);

}  // namespace hydrosteer::app
