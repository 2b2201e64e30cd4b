// `hydrosteer campaign`: Monte Carlo, sweeps and Latin hypercubes over a base scenario, stored
// in DIR/campaign.sqlite (docs/campaigns.md), and `campaign replay`, which reproduces one run's
// trace. `campaign report` registers itself on the subcommand this file creates
// (cmd_campaign_report.cpp), as `check gains` does on `check`.

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/campaign/sampling.hpp"
#include "hydrosteer/campaign/config.hpp"
#include "hydrosteer/campaign/engine.hpp"
#include "hydrosteer/campaign/mpi.hpp"
#include "hydrosteer/campaign/runner.hpp"
#include "hydrosteer/campaign/store.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/run_outputs.hpp"

namespace hydrosteer::cli {
namespace {

namespace fs = std::filesystem;

/// Exit codes of an interrupted campaign: the shell's 128 + signal number (docs/cli.md).
constexpr int kExitInterrupted = 130;

std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_campaign_stop_signal(int) {
  g_stop_requested.store(true, std::memory_order_relaxed);
}

/// SIGINT and SIGTERM ask the engine to stop after the batch in flight (stored: nothing lost);
/// the previous handlers come back when the campaign ends.
class StopOnSignals {
 public:
  StopOnSignals() {
    g_stop_requested.store(false);
    struct sigaction action {};
    action.sa_handler = on_campaign_stop_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const auto s = static_cast<long long>(std::llround(seconds));
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{:02}:{:02}", s / 60, s % 60);
}

/// Progress with rate and ETA: a redrawn bar on a terminal, otherwise a plain line at most
/// every 10 % of the runs (and at the end), so logs stay short.
class CampaignProgressPrinter {
 public:
  explicit CampaignProgressPrinter(bool quiet)
      : quiet_(quiet), terminal_(isatty(fileno(stderr)) == 1) {}
  ~CampaignProgressPrinter() {
    if (drawn_) std::fputc('\n', stderr);
  }
  CampaignProgressPrinter(const CampaignProgressPrinter&) = delete;
  CampaignProgressPrinter& operator=(const CampaignProgressPrinter&) = delete;

  void operator()(std::size_t stored, std::size_t total, std::size_t stored_now, double elapsed_s) {
    if (quiet_ || total == 0) return;
    const double rate = elapsed_s > 0 ? static_cast<double>(stored_now) / elapsed_s : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - stored) / rate
                               : std::numeric_limits<double>::quiet_NaN();
    const int percent = static_cast<int>(100 * stored / total);
    if (terminal_) {
      constexpr int kWidth = 30;
      std::string bar(static_cast<std::size_t>(kWidth * stored / total), '#');
      bar.resize(kWidth, '.');
      std::fprintf(stderr, "\rcampaign [%s] %3d%% %zu/%zu  %.0f runs/s  ETA %s   ", bar.c_str(),
                   percent, stored, total, rate, format_duration(eta).c_str());
      std::fflush(stderr);
      drawn_ = true;
      return;
    }
    if (percent / 10 == last_decile_ && stored != total) return;
    last_decile_ = percent / 10;
    std::fprintf(stderr, "campaign: %zu/%zu runs stored (%d%%), %.0f runs/s, ETA %s\n", stored,
                 total, percent, rate, format_duration(eta).c_str());
  }

 private:
  bool quiet_;
  bool terminal_;
  bool drawn_ = false;
  int last_decile_ = -1;
};

struct RunOptions {
  std::string config;
  fs::path out_dir;
  std::optional<std::size_t> runs;
  int threads = 0;
  std::size_t batch = 0;
  bool resume = false;
  bool quiet = false;
};

fs::path database_path(const fs::path& dir) { return dir / "campaign.sqlite"; }

/// Bytes a stored run takes in the database, estimated from its columns: SQLite stores a REAL
/// in 8 bytes plus a header byte, the run's fixed columns (indices, seed text, status, label)
/// take about 64 bytes, and b-tree pages are about 3/4 full; the primary-key index is the
/// table itself (INTEGER PRIMARY KEY), the (controller, status) index adds about 24 bytes.
std::uintmax_t estimated_run_bytes(const campaign::CampaignRunner& runner) {
  const std::size_t reals = runner.layout().parameter_keys.size() +
                            runner.layout().metric_names.size() + 1;
  constexpr std::size_t kFixedColumnBytes = 64;
  constexpr std::size_t kIndexBytes = 24;
  return (kFixedColumnBytes + 9 * reals) * 4 / 3 + kIndexBytes;
}

/// Refuses, before any run, a campaign whose database would not fit on the disk that holds it:
/// better than failing hours later (which would lose nothing, but waste the hours).
void require_disk_space(const campaign::CampaignRunner& runner, std::size_t pending,
                        const fs::path& dir) {
  std::error_code ec;
  const fs::space_info space = fs::space(dir, ec);
  if (ec) return;  // unknown: the store reports a full disk if it happens
  const std::uintmax_t needed = estimated_run_bytes(runner) * pending;
  if (needed > space.available) {
    throw io::OutputError(fmt::format(
        "{}: the {} runs to store need about {:.3g} MB, but only {:.3g} MB are free there; "
        "free space, choose another --out, or fewer --runs",
        dir.string(), pending, static_cast<double>(needed) / 1e6,
        static_cast<double>(space.available) / 1e6));
  }
}

/// The campaign to run: the file (with --runs), or, on --resume without --config, the one the
/// database holds.
campaign::Campaign load_for_run(const RunOptions& o) {
  if (!o.config.empty()) return campaign::load_campaign(o.config, {.draws = o.runs});
  const campaign::CampaignStore stored = campaign::CampaignStore::open_read_only(database_path(o.out_dir));
  return campaign::parse_campaign(stored.resolved_config(),
                            database_path(o.out_dir).string() + " (stored config)", ".",
                            {.draws = o.runs});
}

/// Opens (--resume) or creates the database; throws InputError / OutputError.
campaign::CampaignStore open_store(const RunOptions& o, const campaign::Campaign& campaign) {
  const fs::path db = database_path(o.out_dir);
  const campaign::CampaignRunner runner(campaign);
  if (o.resume) {
    campaign::CampaignStore store = campaign::CampaignStore::resume(db, campaign.resolved_toml);
    require_disk_space(runner, runner.run_count() - store.stored_runs(), o.out_dir);
    return store;
  }
  // The nearest existing ancestor holds the space the new directory will use.
  fs::path existing = fs::absolute(o.out_dir);
  while (!existing.empty() && !fs::exists(existing) && existing != existing.parent_path()) {
    existing = existing.parent_path();
  }
  require_disk_space(runner, runner.run_count(), existing);
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    throw io::OutputError(
        fmt::format("{}: cannot create the directory: {}", o.out_dir.string(), ec.message()));
  }
  return campaign::CampaignStore::create(db, campaign.resolved_toml, runner.layout());
}

int run_campaign_command(const RunOptions& o) {
  // Under mpirun every rank loads the campaign (the same file gives the same runs); rank 0
  // alone opens the database and prints.
  std::optional<campaign::MpiWorld> world;
  if (campaign::started_by_mpi()) {
    try {
      world.emplace(campaign::MpiWorld::start());
    } catch (const io::OutputError& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return kExitInvalidInput;
    }
  }
  const bool root = !world || world->rank() == 0;
  auto say_error = [&](const char* what) {
    if (root) std::fprintf(stderr, "error: %s\n", what);
  };
  if (o.config.empty() && !o.resume) {
    say_error("campaign needs --config FILE (or --resume --out DIR)");
    return kExitInvalidInput;
  }
  std::optional<campaign::Campaign> campaign;
  std::optional<campaign::CampaignStore> store;
  bool opened = true;
  try {
    campaign.emplace(load_for_run(o));
    if (root) store.emplace(open_store(o, *campaign));
  } catch (const io::InputError& e) {
    say_error(e.what());
    opened = false;
  } catch (const io::OutputError& e) {
    say_error(e.what());
    opened = false;
  }
  if (world && !world->agree(opened)) return kExitInvalidInput;
  if (!opened) return kExitInvalidInput;
  const campaign::CampaignRunner runner(*campaign);
  if (root) {
    std::printf("campaign   %s: %zu runs (%zu samples x %zu controllers), %zu stored already%s\n",
                campaign->name.c_str(), runner.run_count(), campaign->plan.sample_count(),
                campaign->controllers.size(), store->stored_runs(),
                world ? fmt::format("; {} MPI ranks", world->size()).c_str() : "");
    std::fflush(stdout);
  }
  campaign::CampaignEngineResult result;
  double elapsed_s = 0;
  {
    const StopOnSignals signals;
    CampaignProgressPrinter printer(o.quiet || !root);
    campaign::CampaignEngineOptions engine{.threads = o.threads,
                                     .batch_runs = o.batch,
                                     .stop = &g_stop_requested,
                                     .progress = [&](std::size_t s, std::size_t t, std::size_t n,
                                                     double e) {
                                       elapsed_s = e;
                                       printer(s, t, n, e);
                                     }};
    try {
      result = world ? campaign::run_campaign_mpi(*world, runner, root ? &*store : nullptr, engine)
                     : campaign::run_campaign(runner, *store, engine);
    } catch (const io::OutputError& e) {
      std::fprintf(stderr, "\nerror: %s\n", e.what());
      if (root) {
        std::fprintf(stderr, "the %zu runs stored before are kept; continue with --resume --out %s\n",
                     store->stored_runs(), o.out_dir.c_str());
      }
      if (world) world->abort(kExitInvalidInput);  // the other ranks wait for work otherwise
      return kExitInvalidInput;
    }
  }
  if (!root) return kExitOk;
  std::printf("stored     %zu runs now (%zu of %zu in the database) in %.3g s%s\n",
              result.stored_now, result.stored_total, runner.run_count(), elapsed_s,
              result.stored_now > 0 && elapsed_s > 0
                  ? fmt::format(", {:.0f} runs/s", static_cast<double>(result.stored_now) /
                                                       elapsed_s)
                        .c_str()
                  : "");
  std::printf("database   %s\n", database_path(o.out_dir).c_str());
  if (result.interrupted) {
    std::fprintf(stderr,
                 "interrupted: %zu of %zu runs stored; continue with `hydrosteer campaign "
                 "--resume --out %s`\n",
                 result.stored_total, runner.run_count(), o.out_dir.c_str());
    return kExitInterrupted;
  }
  return kExitOk;
}

struct ReplayOptions {
  fs::path dir;
  std::size_t run = 0;
  fs::path out_dir;
  std::string trace = "all";
};

/// Bit-for-bit equality of two metric rows (a NaN, stored as NULL, equals a NaN).
bool same_metrics(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool both_nan = std::isnan(a[i]) && std::isnan(b[i]);
    if (!both_nan && a[i] != b[i]) return false;
  }
  return true;
}

int replay_command(const ReplayOptions& o) {
  const std::map<std::string, io::TraceFormat> traces{{"none", io::TraceFormat::kNone},
                                                      {"csv", io::TraceFormat::kCsv},
                                                      {"mat", io::TraceFormat::kMat},
                                                      {"all", io::TraceFormat::kAll}};
  try {
    io::check_output_directory(o.out_dir, io::run_output_names(traces.at(o.trace)));
    const campaign::CampaignStore store = campaign::CampaignStore::open_read_only(database_path(o.dir));
    const campaign::Campaign campaign = campaign::parse_campaign(
        store.resolved_config(), database_path(o.dir).string() + " (stored config)");
    const campaign::CampaignRunner runner(campaign);
    if (o.run >= runner.run_count()) {
      throw io::InputError({}, "--run",
                           fmt::format("run {} is not in the campaign: it has runs 0 to {}",
                                       o.run, runner.run_count() - 1));
    }
    const campaign::CampaignRunRecord stored = store.load_run(o.run);
    const analysis::RunOutcome outcome = runner.replay(o.run);
    const campaign::CampaignRunRecord again = campaign::make_run_record(runner, o.run, outcome);
    const auto files = io::write_run_outputs(o.out_dir, runner.scenario(o.run), outcome,
                                             io::MatVersion::kV5, {}, nullptr, traces.at(o.trace));
    std::printf("replayed   run %zu (sample %zu, controller %s): %s\n", o.run,
                runner.sample_of(o.run),
                campaign.controllers[runner.controller_of(o.run)].label.c_str(),
                again.status.c_str());
    for (const auto& f : files) std::printf("wrote      %s\n", f.c_str());
    if (again.status != stored.status || !same_metrics(again.metrics, stored.metrics)) {
      std::fprintf(stderr, "error: the replay differs from the stored run (status %s vs %s): "
                           "was the database written by another build? (%s)\n",
                   again.status.c_str(), stored.status.c_str(), campaign.source_name.c_str());
      return kExitRunFailed;
    }
    std::printf("metrics    bit-identical to the stored run (%zu values)\n",
                again.metrics.size());
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitInvalidInput;
  } catch (const io::OutputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitInvalidInput;
  }
  return kExitOk;
}

}  // namespace

void register_campaign(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "campaign", "Run a campaign of many runs (Monte Carlo, grid, Latin hypercube) into "
                  "DIR/campaign.sqlite; `campaign replay` and `campaign report` read it back");
  cmd->footer(fmt::format("{} An interrupted campaign (SIGINT, SIGTERM) stores the batch in "
                          "flight and exits with 130; --resume continues it.",
                          kExitCodeHelp));
  cmd->require_subcommand(0, 1);
  auto options = std::make_shared<RunOptions>();
  cmd->add_option("--config", options->config, "Campaign file (TOML; docs/campaigns.md)");
  cmd->add_option("--out", options->out_dir, "Output directory (gets campaign.sqlite)");
  cmd->add_option("--runs", options->runs,
                  "Random draws per grid point: replaces the file's [campaign] runs")
      ->check(CLI::Range(std::size_t{1}, std::size_t{100'000'000}));
  cmd->add_option("--threads", options->threads, "Worker threads (0: one per hardware thread)")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--batch", options->batch,
                  "Runs per database transaction (0: 64 per thread)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1'000'000}));
  cmd->add_flag("--resume", options->resume,
                "Continue the campaign in --out (its stored config unless --config is given, "
                "which must then resolve to the same campaign)");
  cmd->add_flag("--quiet", options->quiet, "No progress output");
  cmd->callback([cmd, options] {
    if (!cmd->get_subcommands().empty()) return;  // `campaign replay|report` ran instead
    if (options->out_dir.empty()) {
      std::fprintf(stderr, "error: campaign needs --out DIR\n");
      finish(kExitInvalidInput);
    }
    finish(run_campaign_command(*options));
  });

  CLI::App* replay = cmd->add_subcommand(
      "replay", "Run one run of a stored campaign again and write its trace and summary.json "
                "(as simulate); checks that its metrics equal the stored ones bit for bit");
  auto replay_options = std::make_shared<ReplayOptions>();
  replay->add_option("dir", replay_options->dir, "The campaign's directory")->required();
  replay->add_option("--run", replay_options->run, "Run index (the runs table's run_index)")
      ->required();
  replay->add_option("--out", replay_options->out_dir, "Output directory")->required();
  replay->add_option("--trace", replay_options->trace, "Trace files: none, csv, mat or all")
      ->check(CLI::IsMember({"none", "csv", "mat", "all"}));
  replay->callback([replay_options] { finish(replay_command(*replay_options)); });
}

}  // namespace hydrosteer::cli
