#pragma once
/// \file
/// Campaign files (TOML; layout in docs/campaigns.md): a base scenario (a path, a built-in name
/// or an inline [scenario] table), the controllers with their gains, the sampling plan and
/// what to store. Validated once, here, like scenarios: unknown keys, types, a distribution a
/// parameter cannot take (its support outside the key's bounds: a normal on a mass), inverted
/// bounds, an empty grid, and what the values imply together (run count, database size).
/// Every problem throws io::InputError with file:line:column, the key and what would be valid.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/campaign/sampling.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/scenario_fields.hpp"

namespace hydrosteer::campaign {

/// One controller of a campaign: every sample runs once with each.
struct CampaignController {
  std::string label;                ///< unique in the campaign; the runs table's `controller`
  control::ControllerConfig config;  ///< its type and gains (a gains file, or the paper's)
  std::string gains_file;           ///< as resolved (absolute), or "" for the paper's gains
};

/// A loaded, validated campaign.
struct Campaign {
  std::string source_name;  ///< the file (for messages)
  /// The campaign as one self-contained TOML document: the base scenario inlined as
  /// [scenario] (scenario_to_toml), gains inlined, every default explicit, --runs applied.
  /// Stored in the database; parse_campaign of it gives this same campaign (resume, replay).
  std::string resolved_toml;
  std::string name;  ///< [campaign] name
  sim::Scenario base;
  sim::LoadedInputs inputs;  ///< the base scenario's CSV samples
  std::vector<CampaignController> controllers;
  campaign::SamplingPlan plan;
  /// Resolved fields, parallel to plan.parameter_keys().
  std::vector<sim::ScenarioField> fields;
  /// A key that moves with a sampled one (`also_scales`): it takes the same factor of its own
  /// base value, key = base_key * value / base_of_the_sampled_key. Not stored (it follows).
  struct Follower {
    std::size_t lead = 0;  ///< index into fields
    sim::ScenarioField field;
    double ratio = 1.0;  ///< base value of this key / base value of the lead
  };
  std::vector<Follower> followers;
  double transient_s = 0.5;  ///< metrics "after transient" start here, s
  /// true: each sample re-seeds the scenario's noise and random force from its sample_seed
  /// (sensor channels and random force get distinct seeds derived from it); false: the base
  /// scenario's seeds for every sample.
  bool reseed_noise = true;
  /// What each run stores ([store] metrics), in campaign::metric_columns() order; all of them
  /// unless the file names some.
  std::vector<campaign::MetricColumn> metrics;

  [[nodiscard]] std::size_t run_count() const noexcept {
    return plan.sample_count() * controllers.size();
  }
};

/// The streams of a sample seed that sample_scenario derives the noise seeds from:
/// analysis::run_seed(plan.sample_seed(i), stream) (the top bit cleared: a TOML integer).
inline constexpr std::uint64_t kSensorNoiseStream = 0;  ///< sensors.seed (all three channels)
inline constexpr std::uint64_t kRandomForceStream = 1;  ///< disturbance seed (kind = "random")

struct CampaignLoadOptions {
  std::optional<std::size_t> draws{};  ///< `--runs N`: replaces [campaign] runs
  /// Replaces [campaign] seed: other draws and noise of the same uncertainty set (a held-out
  /// sample of a tuning campaign).
  std::optional<std::uint64_t> seed{};
};

[[nodiscard]] Campaign load_campaign(const std::filesystem::path& file,
                                     const CampaignLoadOptions& options = {});
/// Same, from text; `base_dir` resolves relative paths (scenario, gains, CSV).
[[nodiscard]] Campaign parse_campaign(std::string_view toml_text, const std::string& source_name,
                                      const std::filesystem::path& base_dir = ".",
                                      const CampaignLoadOptions& options = {});

/// The scenario of sample `sample_index`: the base with the sampled values set (and, with
/// reseed_noise, its seeds derived from the sample seed). Not validated: the caller runs
/// sim::validate, since a sample can break a cross-field rule.
[[nodiscard]] sim::Scenario sample_scenario(const Campaign& campaign, std::size_t sample_index);

}  // namespace hydrosteer::campaign
