#pragma once
/// \file
/// The campaign pipelines (docs/campaigns.md): run or resume a campaign into
/// DIR/campaign.sqlite (on this machine's threads, or over the ranks of an MPI job), replay one
/// stored run with its trace, and the report of a database (python/campaign_report.py).

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/app/exit_code.hpp"
#include "hydrosteer/app/python_script.hpp"
#include "hydrosteer/campaign/engine.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::app {

/// DIR/campaign.sqlite: where a campaign's runs are stored.
[[nodiscard]] std::filesystem::path campaign_database(const std::filesystem::path& dir);

/// What is known when the runs start (the CLI prints it then).
struct CampaignStart {
  std::string name;
  std::size_t runs = 0;         ///< the campaign's run count
  std::size_t samples = 0;
  std::size_t controllers = 0;
  std::size_t stored_before = 0;  ///< runs the database held already (resume)
  int ranks = 0;                  ///< MPI ranks, 0 without MPI
};

struct CampaignRequest {
  std::filesystem::path config;  ///< the campaign file; empty with `resume`: the stored one
  std::filesystem::path out_dir;  ///< gets campaign.sqlite
  std::optional<std::size_t> runs;  ///< random draws per grid point (replaces [campaign] runs)
  int threads = 0;           ///< 0: one per hardware thread
  std::size_t batch = 0;     ///< runs per transaction; 0: 64 per thread
  bool resume = false;       ///< continue the campaign in out_dir
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to stop after the batch
  /// Called once on rank 0 before the first run.
  std::function<void(const CampaignStart&)> on_start = {};
  campaign::CampaignProgress progress = {};  ///< after each stored batch (rank 0)
  /// Under MPI, an error after the runs started ends every rank (MPI_Abort): this is called
  /// with its message on rank 0 first.
  std::function<void(const std::string&)> on_abort = {};
};

struct CampaignResult {
  /// kOk every run stored; kInterrupted stopped by `stop` (resumable); kInvalidInput on a rank
  /// other than 0 when rank 0 refused the campaign (rank 0 threw the error).
  ExitCode code = ExitCode::kOk;
  bool root = true;  ///< false on MPI ranks other than 0 (they store and report nothing)
  CampaignStart start;
  campaign::CampaignEngineResult engine;
  double elapsed_s = 0.0;
  std::filesystem::path database;
};

/// Runs every run the database does not hold yet. Under mpirun (campaign::started_by_mpi)
/// every rank calls it: rank 0 owns the database. Throws io::InputError / io::OutputError on
/// rank 0 (a bad file, an existing or foreign database, too little disk); an output error
/// after runs were stored names how many are kept and how to resume.
[[nodiscard]] CampaignResult run_campaign(const CampaignRequest& request);

struct ReplayRequest {
  std::filesystem::path dir;  ///< the campaign's directory
  std::size_t run = 0;        ///< run index (the runs table's run_index)
  std::filesystem::path out_dir;
  io::TraceFormat traces = io::TraceFormat::kAll;
};

struct ReplayResult {
  /// kOk: the replayed metrics equal the stored ones bit for bit; kRunFailed: they differ.
  ExitCode code = ExitCode::kOk;
  std::size_t sample = 0;
  std::string controller;      ///< the controller's label
  std::string status;          ///< the replay's status ("completed", ...)
  std::string stored_status;
  std::size_t metric_count = 0;
  std::string campaign_source;  ///< the stored config's name, for a difference's message
  std::vector<std::filesystem::path> files;
  analysis::RunOutcome outcome;
};

/// Runs one stored run again with its trace and writes it as `simulate` would. Throws
/// io::InputError / io::OutputError.
[[nodiscard]] ReplayResult replay_campaign_run(const ReplayRequest& request);

struct CampaignReportRequest {
  std::filesystem::path dir;  ///< the campaign's directory
  std::filesystem::path out;  ///< empty: DIR/report.md
  std::vector<std::string> thresholds;  ///< "METRIC=VALUE"
  int worst = 10;
  bool svg = false;
  PythonScripts scripts;
};

struct CampaignReportResult {
  ExitCode code = ExitCode::kOk;  ///< the script's exit status, as script_exit_code reads it
  int script_status = 0;          ///< what the script returned (-1: not started, a signal)
  std::filesystem::path script;   ///< python/campaign_report.py as found
};

/// Draws the report with python/campaign_report.py (the script reads the database, computes
/// the statistics and writes report.md and its figures; refusals are its own, exit 2). Throws
/// io::InputError when DIR is not a campaign's directory or the script is not there.
[[nodiscard]] CampaignReportResult campaign_report(const CampaignReportRequest& request);

}  // namespace hydrosteer::app
