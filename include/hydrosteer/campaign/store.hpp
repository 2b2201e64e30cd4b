#pragma once
/// \file
/// A campaign's database: DIR/campaign.sqlite (SQLite, WAL mode; schema in docs/campaigns.md).
///
///   table campaign  one row: name, the resolved config (TOML), version, git commit, run count,
///                   parameter keys, metric names, controllers, created time
///   table runs      one row per finished run, PRIMARY KEY run_index: sample_index, controller,
///                   seed, one REAL column per sampled parameter, status, message, one REAL
///                   column per metric (NULL where not finite), wall time
///
/// Durability: `store` writes a batch in one transaction, so a crash (kill -9 included) loses
/// at most the batch in flight, and what was committed stays. The run index is unique, so a
/// resumed campaign that stored a run again is refused, never duplicated. A database that is
/// locked (another campaign writing), corrupt or not a campaign's, or a full disk gives an
/// io::OutputError / io::InputError naming the file; committed runs are never touched.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/io/error.hpp"

namespace hydrosteer::campaign {

/// What the runs table holds besides the fixed columns.
struct CampaignLayout {
  std::string name;
  std::size_t run_count = 0;
  std::vector<std::string> parameter_keys;  ///< one column each ("plant.load.mass_kg")
  std::vector<std::string> metric_names;    ///< one column each (campaign::metric_columns)
  std::vector<std::string> controllers;     ///< labels, in controller-index order
};

/// One finished run, as stored.
struct CampaignRunRecord {
  std::size_t run_index = 0;
  std::size_t sample_index = 0;
  std::size_t controller_index = 0;
  std::uint64_t seed = 0;
  std::vector<double> parameters;  ///< parallel to CampaignLayout::parameter_keys
  std::string status;              ///< "completed", "diverged", "faulted", "rejected"
  std::string message;             ///< why, for a run that did not complete ("" otherwise)
  std::vector<double> metrics;     ///< parallel to CampaignLayout::metric_names
  double wall_time_s = 0.0;
};

/// Rolls back the hot journal (FILE-journal) a process killed inside a rollback-mode write
/// transaction left, so read-only connections (the report's Python, sqlite3 -readonly) can read
/// FILE; nothing when there is none or its writer still runs. Needs write access to FILE and
/// its directory: without it, io::InputError says so. open_read_only calls it.
void roll_back_interrupted_write(const std::filesystem::path& file);

class CampaignStore {
 public:
  /// Creates `file` with its schema. Refuses (io::InputError) a file that exists: resume it or
  /// choose another directory; nothing is overwritten.
  [[nodiscard]] static CampaignStore create(const std::filesystem::path& file,
                                            std::string_view resolved_config,
                                            const CampaignLayout& layout);
  /// Opens an existing campaign to continue it. Refuses a file that is not a campaign's,
  /// corrupt, locked, read-only for this user (io::OutputError, before any run), or whose
  /// resolved config differs from `resolved_config`.
  [[nodiscard]] static CampaignStore resume(const std::filesystem::path& file,
                                            std::string_view resolved_config);
  /// Opens read-only (replay, report): the stored resolved config and layout. A hot journal
  /// that a killed writer left (FILE-journal) is rolled back first, which needs write access;
  /// without it, an io::InputError says so.
  [[nodiscard]] static CampaignStore open_read_only(const std::filesystem::path& file);

  CampaignStore(CampaignStore&&) noexcept;
  CampaignStore& operator=(CampaignStore&&) noexcept;
  ~CampaignStore();

  [[nodiscard]] const CampaignLayout& layout() const noexcept;
  [[nodiscard]] const std::string& resolved_config() const noexcept;
  /// Run indices in [0, run_count) not stored yet, ascending.
  [[nodiscard]] std::vector<std::size_t> pending_runs() const;
  /// Number of stored runs.
  [[nodiscard]] std::size_t stored_runs() const;
  /// Stores `runs` in one transaction (all or none). Throws io::OutputError (disk full, I/O
  /// error, locked) or std::invalid_argument (a run index stored already or out of range, a
  /// record of the wrong width); the database keeps every earlier commit.
  void store(std::span<const CampaignRunRecord> runs);
  /// Reads one stored run back (replay checks its metrics); throws io::InputError if absent.
  [[nodiscard]] CampaignRunRecord load_run(std::size_t run_index) const;

 private:
  friend void roll_back_interrupted_write(const std::filesystem::path& file);
  struct Impl;
  explicit CampaignStore(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hydrosteer::campaign
