#include "hydrosteer/app/campaign.hpp"

#include <exception>
#include <cmath>

#include <fmt/format.h>

#include "hydrosteer/campaign/config.hpp"
#include "hydrosteer/campaign/mpi.hpp"
#include "hydrosteer/campaign/runner.hpp"
#include "hydrosteer/campaign/store.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/run_outputs.hpp"

namespace hydrosteer::app {

namespace fs = std::filesystem;

namespace {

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
campaign::Campaign load_for_run(const CampaignRequest& r) {
  if (!r.config.empty()) return campaign::load_campaign(r.config, {.draws = r.runs});
  const campaign::CampaignStore stored =
      campaign::CampaignStore::open_read_only(campaign_database(r.out_dir));
  return campaign::parse_campaign(stored.resolved_config(),
                                  campaign_database(r.out_dir).string() + " (stored config)", ".",
                                  {.draws = r.runs});
}

/// Opens (--resume) or creates the database; throws InputError / OutputError.
campaign::CampaignStore open_store(const CampaignRequest& r, const campaign::Campaign& c) {
  const fs::path db = campaign_database(r.out_dir);
  const campaign::CampaignRunner runner(c);
  if (r.resume) {
    campaign::CampaignStore store = campaign::CampaignStore::resume(db, c.resolved_toml);
    require_disk_space(runner, runner.run_count() - store.stored_runs(), r.out_dir);
    return store;
  }
  // The nearest existing ancestor holds the space the new directory will use.
  fs::path existing = fs::absolute(r.out_dir);
  while (!existing.empty() && !fs::exists(existing) && existing != existing.parent_path()) {
    existing = existing.parent_path();
  }
  require_disk_space(runner, runner.run_count(), existing);
  std::error_code ec;
  fs::create_directories(r.out_dir, ec);
  if (ec) {
    throw io::OutputError(
        fmt::format("{}: cannot create the directory: {}", r.out_dir.string(), ec.message()));
  }
  return campaign::CampaignStore::create(db, c.resolved_toml, runner.layout());
}

/// Bit-for-bit equality of two metric rows (a NaN, stored as NULL, equals a NaN).
bool same_metrics(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool both_nan = std::isnan(a[i]) && std::isnan(b[i]);
    if (!both_nan && a[i] != b[i]) return false;
  }
  return true;
}

}  // namespace

fs::path campaign_database(const fs::path& dir) { return dir / "campaign.sqlite"; }

CampaignResult run_campaign(const CampaignRequest& request) {
  // Under mpirun every rank loads the campaign (the same file gives the same runs); rank 0
  // alone opens the database.
  if (request.out_dir.empty()) throw io::InputError({}, "", "campaign needs --out DIR");
  std::optional<campaign::MpiWorld> world;
  if (campaign::started_by_mpi()) world.emplace(campaign::MpiWorld::start());
  CampaignResult result;
  result.root = !world || world->rank() == 0;
  result.database = campaign_database(request.out_dir);
  std::optional<campaign::Campaign> loaded;
  std::optional<campaign::CampaignStore> store;
  std::exception_ptr refused;  // rank 0 throws it; the other ranks end quietly
  try {
    if (request.config.empty() && !request.resume) {
      throw io::InputError({}, "", "campaign needs --config FILE (or --resume --out DIR)");
    }
    loaded.emplace(load_for_run(request));
    if (result.root) store.emplace(open_store(request, *loaded));
  } catch (const io::InputError&) {
    refused = std::current_exception();
  } catch (const io::OutputError&) {
    refused = std::current_exception();
  }
  const bool opened = refused == nullptr;
  if (!(world ? world->agree(opened) : opened) || !opened) {
    if (result.root && refused) std::rethrow_exception(refused);
    result.code = ExitCode::kInvalidInput;
    return result;
  }
  const campaign::CampaignRunner runner(*loaded);
  result.start = {loaded->name, runner.run_count(), loaded->plan.sample_count(),
                  loaded->controllers.size(), result.root ? store->stored_runs() : 0,
                  world ? world->size() : 0};
  if (result.root && request.on_start) request.on_start(result.start);
  campaign::CampaignEngineOptions engine{
      .threads = request.threads,
      .batch_runs = request.batch,
      .stop = request.stop,
      .progress = [&](std::size_t s, std::size_t t, std::size_t n, double e) {
        result.elapsed_s = e;
        if (request.progress) request.progress(s, t, n, e);
      }};
  try {
    result.engine = world ? campaign::run_campaign_mpi(*world, runner,
                                                       result.root ? &*store : nullptr, engine)
                          : campaign::run_campaign(runner, *store, engine);
  } catch (const io::OutputError& e) {
    const std::string message =
        result.root ? fmt::format("{}\nthe {} runs stored before are kept; continue with "
                                  "--resume --out {}",
                                  e.what(), store->stored_runs(), request.out_dir.string())
                    : std::string(e.what());
    if (world) {
      if (result.root && request.on_abort) request.on_abort(message);
      world->abort(exit_status(ExitCode::kInvalidInput));  // the other ranks wait for work
    }
    throw io::OutputError(message);
  }
  if (result.root && result.engine.interrupted) result.code = ExitCode::kInterrupted;
  return result;
}

ReplayResult replay_campaign_run(const ReplayRequest& request) {
  io::check_output_directory(request.out_dir, io::run_output_names(request.traces));
  const fs::path db = campaign_database(request.dir);
  const campaign::CampaignStore store = campaign::CampaignStore::open_read_only(db);
  const campaign::Campaign stored_campaign =
      campaign::parse_campaign(store.resolved_config(), db.string() + " (stored config)");
  const campaign::CampaignRunner runner(stored_campaign);
  if (request.run >= runner.run_count()) {
    throw io::InputError({}, "--run",
                         fmt::format("run {} is not in the campaign: it has runs 0 to {}",
                                     request.run, runner.run_count() - 1));
  }
  const campaign::CampaignRunRecord stored = store.load_run(request.run);
  ReplayResult result;
  result.outcome = runner.replay(request.run);
  const campaign::CampaignRunRecord again =
      campaign::make_run_record(runner, request.run, result.outcome);
  result.files = io::write_run_outputs(request.out_dir, runner.scenario(request.run),
                                       result.outcome, io::MatVersion::kV5, {}, nullptr,
                                       request.traces);
  result.sample = runner.sample_of(request.run);
  result.controller = stored_campaign.controllers[runner.controller_of(request.run)].label;
  result.status = again.status;
  result.stored_status = stored.status;
  result.metric_count = again.metrics.size();
  result.campaign_source = stored_campaign.source_name;
  if (again.status != stored.status || !same_metrics(again.metrics, stored.metrics)) {
    result.code = ExitCode::kRunFailed;
  }
  return result;
}

CampaignReportResult campaign_report(const CampaignReportRequest& request) {
  if (!fs::is_directory(request.dir)) {
    throw io::InputError({}, "", request.dir.string() + " is not a directory");
  }
  if (!fs::is_regular_file(campaign_database(request.dir))) {
    throw io::InputError({}, "",
                         request.dir.string() + " has no campaign.sqlite (not the output "
                                                "directory of `hydrosteer campaign`)");
  }
  // A hot journal a killed writer left is rolled back first: the script's read-only
  // connection cannot.
  campaign::roll_back_interrupted_write(campaign_database(request.dir));
  CampaignReportResult result;
  result.script = script_path("campaign_report.py", request.scripts.dir);
  std::vector<std::string> args{request.dir.string(), "--worst", std::to_string(request.worst)};
  if (!request.out.empty()) args.insert(args.end(), {"--out", request.out.string()});
  for (const auto& t : request.thresholds) args.insert(args.end(), {"--threshold", t});
  if (request.svg) args.emplace_back("--svg");
  result.script_status = run_python_script(request.scripts.python, result.script, args);
  result.code = script_exit_code(result.script_status);
  return result;
}

}  // namespace hydrosteer::app
