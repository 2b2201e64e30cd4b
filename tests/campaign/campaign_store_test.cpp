// The campaign database (io/campaign_store.hpp, docs/campaigns.md "The database"): its schema
// as documented, read with SQLite's own API; records round trip; every refusal (duplicate run,
// other config, corrupt file, not a campaign, locked, full disk) keeps what was committed; and a
// writer killed with SIGKILL at random moments loses nothing committed and duplicates nothing.
#include "hydrosteer/campaign/store.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "campaign_store_synthetic.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/version.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::campaign {
namespace {

using testing::synthetic_layout;
using testing::synthetic_run;
using testing::kSyntheticConfig;

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

std::string read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<CampaignRunRecord> synthetic_runs(std::size_t begin, std::size_t end) {
  std::vector<CampaignRunRecord> runs;
  for (std::size_t i = begin; i < end; ++i) runs.push_back(synthetic_run(i));
  return runs;
}

/// A raw SQLite connection, as the sqlite3 CLI or Python would open the file.
class RawDatabase {
 public:
  explicit RawDatabase(const std::filesystem::path& file, int flags = SQLITE_OPEN_READONLY) {
    const int rc = sqlite3_open_v2(file.c_str(), &db_, flags, nullptr);
    if (rc != SQLITE_OK) ADD_FAILURE() << "cannot open " << file << ": " << sqlite3_errstr(rc);
    // As docs/campaigns.md tells readers: a reader may meet a brief lock (WAL recovery after a
    // killed writer, a WAL restart), so it waits for it as Python's sqlite3 does by default.
    sqlite3_busy_timeout(db_, 5000);
  }
  ~RawDatabase() { sqlite3_close_v2(db_); }
  RawDatabase(const RawDatabase&) = delete;
  RawDatabase& operator=(const RawDatabase&) = delete;
  sqlite3* get() const { return db_; }

  /// Every row of `sql`, each column as text ("NULL" for NULL).
  std::vector<std::vector<std::string>> rows(const std::string& sql) const {
    sqlite3_stmt* statement = nullptr;
    std::vector<std::vector<std::string>> result;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &statement, nullptr) != SQLITE_OK) {
      ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db_);
      return result;
    }
    int rc = SQLITE_OK;
    while ((rc = sqlite3_step(statement)) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int c = 0; c < sqlite3_column_count(statement); ++c) {
        const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(statement, c));
        row.emplace_back(text != nullptr ? text : "NULL");
      }
      result.push_back(std::move(row));
    }
    if (rc != SQLITE_DONE) ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db_);
    sqlite3_finalize(statement);
    return result;
  }
  std::string value(const std::string& sql) const {
    const auto all = rows(sql);
    return all.empty() || all[0].empty() ? std::string("<no row>") : all[0][0];
  }
  int exec(const std::string& sql) const {
    return sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  }

 private:
  sqlite3* db_ = nullptr;
};

/// Whether stored run `run` is exactly synthetic_run(run.run_index), NaN and inf read as NaN.
void expect_synthetic(const CampaignRunRecord& run) {
  const CampaignRunRecord want = synthetic_run(run.run_index);
  EXPECT_EQ(run.sample_index, want.sample_index);
  EXPECT_EQ(run.controller_index, want.controller_index);
  EXPECT_EQ(run.seed, want.seed);
  EXPECT_EQ(run.parameters, want.parameters);
  EXPECT_EQ(run.status, want.status);
  EXPECT_EQ(run.message, want.message);
  ASSERT_EQ(run.metrics.size(), want.metrics.size());
  for (std::size_t m = 0; m < want.metrics.size(); ++m) {
    if (std::isfinite(want.metrics[m])) {
      EXPECT_EQ(run.metrics[m], want.metrics[m]) << "run " << run.run_index << " metric " << m;
    } else {
      EXPECT_TRUE(std::isnan(run.metrics[m])) << "run " << run.run_index << " metric " << m;
    }
  }
  EXPECT_EQ(run.wall_time_s, want.wall_time_s);
}

/// The runs table's rows, compared column by column with what synthetic_run wrote; returns the
/// stored indices. Reads with a raw connection (one query, fast for thousands of rows).
std::vector<std::size_t> check_every_stored_row(const std::filesystem::path& file) {
  RawDatabase db(file);
  EXPECT_EQ(db.value("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(db.value("SELECT count(*) = count(DISTINCT run_index) FROM runs"), "1");
  std::vector<std::size_t> stored;
  sqlite3_stmt* statement = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db.get(),
                               "SELECT run_index, sample_index, controller, seed, "
                               "\"plant.load.mass_kg\", \"valve \"\"bandwidth\"\" Hz\", "
                               "\"select\", status, message, after_transient_rmse_m, "
                               "whole_run_peak_abs_error_m, wall_time_s FROM runs "
                               "ORDER BY run_index",
                               -1, &statement, nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(db.get());
  const std::array<const char*, 2> labels{"ctrl-a", "ctrl-b"};
  std::size_t mismatches = 0;
  while (sqlite3_step(statement) == SQLITE_ROW) {
    const auto index = static_cast<std::size_t>(sqlite3_column_int64(statement, 0));
    stored.push_back(index);
    const CampaignRunRecord want = synthetic_run(index);
    const auto text = [&](int c) {
      const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(statement, c));
      return t != nullptr ? std::string(t) : std::string("NULL");
    };
    const auto real_equals = [&](int c, double expected) {
      if (!std::isfinite(expected)) return sqlite3_column_type(statement, c) == SQLITE_NULL;
      return sqlite3_column_type(statement, c) == SQLITE_FLOAT &&
             sqlite3_column_double(statement, c) == expected;
    };
    const bool same =
        static_cast<std::size_t>(sqlite3_column_int64(statement, 1)) == want.sample_index &&
        text(2) == labels[want.controller_index] && text(3) == std::to_string(want.seed) &&
        real_equals(4, want.parameters[0]) && real_equals(5, want.parameters[1]) &&
        real_equals(6, want.parameters[2]) && text(7) == want.status &&
        text(8) == (want.message.empty() ? "NULL" : want.message) &&
        real_equals(9, want.metrics[0]) && real_equals(10, want.metrics[1]) &&
        real_equals(11, want.wall_time_s);
    if (!same && ++mismatches <= 5) ADD_FAILURE() << "run " << index << " differs";
  }
  sqlite3_finalize(statement);
  EXPECT_EQ(mismatches, 0U);
  return stored;
}

CampaignStore make_store(const std::filesystem::path& file, std::size_t run_count = 100) {
  return CampaignStore::create(file, kSyntheticConfig, synthetic_layout(run_count));
}

template <class F>
std::string error_of(F&& action) {
  try {
    action();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no exception>";
}

// --- the schema, as docs/campaigns.md states it -----------------------------------------------

TEST(CampaignStore, SchemaIsAsDocumented) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  {
    CampaignStore store = make_store(file);
    store.store(synthetic_runs(0, 8));
    // While the store is open, its journal is the WAL.
    RawDatabase reader(file);
    EXPECT_EQ(reader.value("PRAGMA journal_mode"), "wal");
  }
  RawDatabase db(file);
  // table campaign: name, type, notnull for each column, in order.
  const std::vector<std::vector<std::string>> campaign_columns = {
      {"name", "TEXT"},          {"resolved_config", "TEXT"}, {"version", "TEXT"},
      {"git_commit", "TEXT"},    {"run_count", "INTEGER"},    {"parameter_keys", "TEXT"},
      {"metric_names", "TEXT"},  {"controllers", "TEXT"},     {"created_utc", "TEXT"},
      {"schema_version", "INTEGER"}};
  EXPECT_EQ(db.rows("SELECT name, type FROM pragma_table_info('campaign') ORDER BY cid"),
            campaign_columns);
  const auto row = db.rows("SELECT * FROM campaign");
  ASSERT_EQ(row.size(), 1U);
  EXPECT_EQ(row[0][0], "synthetic");
  EXPECT_EQ(row[0][1], kSyntheticConfig);
  EXPECT_EQ(row[0][2], hydrosteer::version());
  EXPECT_EQ(row[0][3], hydrosteer::git_commit());
  EXPECT_EQ(row[0][4], "100");
  EXPECT_EQ(nlohmann::json::parse(row[0][5]),
            nlohmann::json({"plant.load.mass_kg", "valve \"bandwidth\" Hz", "select"}));
  EXPECT_EQ(nlohmann::json::parse(row[0][6]),
            nlohmann::json({"after_transient_rmse_m", "whole_run_peak_abs_error_m"}));
  EXPECT_EQ(nlohmann::json::parse(row[0][7]), nlohmann::json({"ctrl-a", "ctrl-b"}));
  EXPECT_TRUE(std::regex_match(row[0][8], std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")))
      << row[0][8];
  EXPECT_EQ(row[0][9], "2");

  // table runs: name, declared type, NOT NULL, primary key.
  const std::vector<std::vector<std::string>> runs_columns = {
      {"run_index", "INTEGER", "0", "1"},
      {"sample_index", "INTEGER", "1", "0"},
      {"controller", "TEXT", "1", "0"},
      {"seed", "TEXT", "1", "0"},
      {"plant.load.mass_kg", "REAL", "0", "0"},
      {"valve \"bandwidth\" Hz", "REAL", "0", "0"},
      {"select", "REAL", "0", "0"},
      {"status", "TEXT", "1", "0"},
      {"message", "TEXT", "0", "0"},
      {"after_transient_rmse_m", "REAL", "0", "0"},
      {"whole_run_peak_abs_error_m", "REAL", "0", "0"},
      {"wall_time_s", "REAL", "0", "0"}};
  EXPECT_EQ(db.rows("SELECT name, type, \"notnull\", pk FROM pragma_table_info('runs') "
                    "ORDER BY cid"),
            runs_columns);
  EXPECT_EQ(db.rows("SELECT name FROM pragma_index_list('runs')"),
            (std::vector<std::vector<std::string>>{{"runs_by_controller_status"}}));
  EXPECT_EQ(db.rows("SELECT name FROM pragma_index_info('runs_by_controller_status')"),
            (std::vector<std::vector<std::string>>{{"controller"}, {"status"}}));
  // The status CHECK, enforced by SQLite itself (a writable raw connection).
  RawDatabase writer(file, SQLITE_OPEN_READWRITE);
  EXPECT_EQ(writer.exec("INSERT INTO runs (run_index, sample_index, controller, seed, status) "
                        "VALUES (99, 0, 'ctrl-a', '1', 'exploded')") &
                0xff,
            SQLITE_CONSTRAINT);
  EXPECT_EQ(writer.exec("INSERT INTO runs (run_index, sample_index, controller, seed, status) "
                        "VALUES (99, 0, 'ctrl-a', '1', 'faulted')"),
            SQLITE_OK);
  EXPECT_EQ(db.value("PRAGMA application_id"), std::to_string(0x48594453));
}

TEST(CampaignStore, RecordsRoundTripWithNullForNonFiniteAndSeedsAbove2To63) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  CampaignStore store = make_store(file);
  std::vector<CampaignRunRecord> runs = synthetic_runs(0, 24);
  runs[1].seed = std::numeric_limits<std::uint64_t>::max();
  runs[2].seed = (std::uint64_t{1} << 63) + 1;
  runs[3].metrics = {-std::numeric_limits<double>::infinity(), 0.0};
  runs[3].wall_time_s = std::numeric_limits<double>::quiet_NaN();
  runs[4].message = "it's \"quoted\"; DROP TABLE runs; --";
  store.store(runs);
  EXPECT_EQ(store.stored_runs(), 24U);
  for (std::size_t i = 5; i < runs.size(); ++i) expect_synthetic(store.load_run(i));
  const CampaignRunRecord max_seed = store.load_run(1);
  EXPECT_EQ(max_seed.seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(store.load_run(2).seed, (std::uint64_t{1} << 63) + 1);
  const CampaignRunRecord infinite = store.load_run(3);
  EXPECT_TRUE(std::isnan(infinite.metrics[0]));
  EXPECT_EQ(infinite.metrics[1], 0.0);
  EXPECT_TRUE(std::isnan(infinite.wall_time_s));
  EXPECT_EQ(store.load_run(4).message, runs[4].message);

  RawDatabase db(file);
  EXPECT_EQ(db.value("SELECT seed FROM runs WHERE run_index = 1"), "18446744073709551615");
  EXPECT_EQ(db.value("SELECT seed FROM runs WHERE run_index = 2"), "9223372036854775809");
  EXPECT_EQ(db.value("SELECT typeof(after_transient_rmse_m) FROM runs WHERE run_index = 0"),
            "null");  // NaN
  EXPECT_EQ(db.value("SELECT typeof(after_transient_rmse_m) FROM runs WHERE run_index = 3"),
            "null");  // -inf
  EXPECT_EQ(db.value("SELECT typeof(whole_run_peak_abs_error_m) FROM runs WHERE run_index = 11"),
            "null");  // +inf
  EXPECT_EQ(db.value("SELECT typeof(after_transient_rmse_m) FROM runs WHERE run_index = 5"),
            "real");
  EXPECT_EQ(db.value("SELECT message FROM runs WHERE run_index = 0"), "NULL");  // completed
  EXPECT_EQ(db.value("SELECT count(*) FROM runs"), "24");  // the message dropped nothing

  EXPECT_TRUE(contains(error_of([&] { (void)store.load_run(50); }), "run 50 is not stored"));
}

TEST(CampaignStore, PendingRunsAreTheGapsAscending) {
  testing::TempDir dir;
  CampaignStore store = make_store(dir.path() / "campaign.sqlite", 10);
  EXPECT_EQ(store.pending_runs(), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  store.store(std::vector{synthetic_run(7), synthetic_run(2), synthetic_run(0)});
  store.store(std::vector{synthetic_run(9)});
  EXPECT_EQ(store.pending_runs(), (std::vector<std::size_t>{1, 3, 4, 5, 6, 8}));
  EXPECT_EQ(store.stored_runs(), 4U);
  std::vector<CampaignRunRecord> rest;
  for (const std::size_t index : store.pending_runs()) rest.push_back(synthetic_run(index));
  store.store(rest);
  EXPECT_TRUE(store.pending_runs().empty());
}

// --- refusals keep what was committed ------------------------------------------------------

TEST(CampaignStore, DuplicateOrOutOfRangeRunIsRefusedAndNothingIsLost) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  CampaignStore store = make_store(file, 20);
  store.store(synthetic_runs(0, 10));
  // Run 5 again, after two new ones: the whole batch is rolled back.
  std::vector<CampaignRunRecord> batch = synthetic_runs(10, 12);
  batch.push_back(synthetic_run(5));
  batch.back().status = "faulted";
  const std::string duplicate = error_of([&] { store.store(batch); });
  EXPECT_TRUE(contains(duplicate, "run 5 is stored already")) << duplicate;
  EXPECT_THROW(store.store(batch), std::invalid_argument);
  EXPECT_EQ(store.stored_runs(), 10U);
  EXPECT_EQ(store.load_run(5).status, synthetic_run(5).status);  // not overwritten
  // Twice in one batch.
  EXPECT_THROW(store.store(std::vector{synthetic_run(12), synthetic_run(12)}),
               std::invalid_argument);
  // Out of range, wrong widths, unknown status or controller: refused before any write.
  const std::string out_of_range = error_of([&] { store.store(std::vector{synthetic_run(20)}); });
  EXPECT_TRUE(contains(out_of_range, "run 20: run index out of range [0, 20)")) << out_of_range;
  CampaignRunRecord narrow = synthetic_run(13);
  narrow.parameters.pop_back();
  EXPECT_THROW(store.store(std::vector{synthetic_run(14), narrow}), std::invalid_argument);
  CampaignRunRecord metrics = synthetic_run(13);
  metrics.metrics.push_back(1.0);
  EXPECT_THROW(store.store(std::vector{metrics}), std::invalid_argument);
  CampaignRunRecord status = synthetic_run(13);
  status.status = "Completed";
  EXPECT_THROW(store.store(std::vector{status}), std::invalid_argument);
  CampaignRunRecord controller = synthetic_run(13);
  controller.controller_index = 2;
  EXPECT_THROW(store.store(std::vector{controller}), std::invalid_argument);
  EXPECT_EQ(store.stored_runs(), 10U);
  EXPECT_EQ(check_every_stored_row(file).size(), 10U);
  // The store still works: the refused runs can be stored now.
  store.store(synthetic_runs(10, 20));
  EXPECT_EQ(store.stored_runs(), 20U);
  EXPECT_EQ(check_every_stored_row(file).size(), 20U);
}

TEST(CampaignStore, CreateRefusesAnExistingFileAndOverwritesNothing) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  { make_store(file).store(synthetic_runs(0, 3)); }
  const std::string before = read_bytes(file);
  const std::string error = error_of([&] { (void)make_store(file); });
  EXPECT_TRUE(contains(error, file.string() + ": a campaign database exists already")) << error;
  EXPECT_TRUE(contains(error, "--resume")) << error;
  EXPECT_EQ(read_bytes(file), before);
  EXPECT_THROW((void)make_store(file), io::InputError);
  // Nothing left behind: no staging file, no lock file.
  EXPECT_EQ(dir.entries(), 1U);
  // A layout SQLite could not hold apart is refused, and creates no file.
  CampaignLayout clash = synthetic_layout(4);
  clash.metric_names.push_back("Plant.Load.Mass_kg");
  EXPECT_THROW((void)CampaignStore::create(dir.path() / "clash.sqlite", kSyntheticConfig, clash),
               std::invalid_argument);
  CampaignLayout fixed = synthetic_layout(4);
  fixed.parameter_keys.push_back("seed");
  EXPECT_THROW((void)CampaignStore::create(dir.path() / "clash.sqlite", kSyntheticConfig, fixed),
               std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "clash.sqlite"));
}

TEST(CampaignStore, ResumeContinuesAndRefusesAnotherConfig) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  { make_store(file, 10).store(synthetic_runs(0, 4)); }
  {
    CampaignStore resumed = CampaignStore::resume(file, kSyntheticConfig);
    EXPECT_EQ(resumed.stored_runs(), 4U);
    EXPECT_EQ(resumed.layout().run_count, 10U);
    EXPECT_EQ(resumed.layout().parameter_keys, synthetic_layout(10).parameter_keys);
    EXPECT_EQ(resumed.layout().controllers, synthetic_layout(10).controllers);
    EXPECT_EQ(resumed.resolved_config(), kSyntheticConfig);
    EXPECT_EQ(resumed.pending_runs(), (std::vector<std::size_t>{4, 5, 6, 7, 8, 9}));
    resumed.store(synthetic_runs(4, 6));
  }
  std::string other(kSyntheticConfig);
  other.replace(other.find("seed = 7"), 8, "seed = 8");
  const std::string error = error_of([&] { (void)CampaignStore::resume(file, other); });
  EXPECT_TRUE(contains(error, "started with another configuration")) << error;
  EXPECT_TRUE(contains(error, "first differ at line 6 (stored: 'seed = 7', now: 'seed = 8')"))
      << error;
  EXPECT_THROW((void)CampaignStore::resume(file, other), io::InputError);
  const std::string missing =
      error_of([&] { (void)CampaignStore::resume(dir.path() / "none.sqlite", kSyntheticConfig); });
  EXPECT_TRUE(contains(missing, "without --resume")) << missing;
  EXPECT_EQ(check_every_stored_row(file).size(), 6U);
}

/// Leaves `copy` as a kill -9 inside a rollback-mode write transaction leaves a database: the
/// file and its hot journal (the journal's header and the original pages written, no lock
/// held). The transaction deletes every run, so a reader that skipped the journal would see
/// none; `original` is rolled back and unchanged.
void copy_with_hot_journal(const std::filesystem::path& original,
                           const std::filesystem::path& copy) {
  RawDatabase writer(original, SQLITE_OPEN_READWRITE);
  ASSERT_EQ(writer.value("PRAGMA journal_mode = DELETE"), "delete");
  ASSERT_EQ(writer.exec("PRAGMA cache_size = 1"), SQLITE_OK);  // spill: the file changes too
  ASSERT_EQ(writer.exec("BEGIN IMMEDIATE"), SQLITE_OK);
  ASSERT_EQ(writer.exec("DELETE FROM runs"), SQLITE_OK);
  ASSERT_EQ(writer.exec("UPDATE campaign SET name = 'half written'"), SQLITE_OK);
  const std::string journal = original.string() + "-journal";
  ASSERT_TRUE(std::filesystem::exists(journal));
  ASSERT_GT(std::filesystem::file_size(journal), 0U);
  std::filesystem::copy_file(original, copy);
  std::filesystem::copy_file(journal, copy.string() + "-journal");
  ASSERT_EQ(writer.exec("ROLLBACK"), SQLITE_OK);
}

// Issue 22 item 10: a kill -9 while a campaign switched to WAL left a hot journal, and every
// read-only open (replay, report, --resume without --config) failed with "attempt to write a
// readonly database".
TEST(CampaignStore, ReadOnlyOpenRollsBackAHotJournalAKilledWriterLeft) {
  testing::TempDir dir;
  const auto original = dir.path() / "original.sqlite";
  { make_store(original, 10).store(synthetic_runs(0, 4)); }
  const auto file = dir.path() / "campaign.sqlite";
  copy_with_hot_journal(original, file);
  {
    const CampaignStore store = CampaignStore::open_read_only(file);
    EXPECT_EQ(store.stored_runs(), 4U);
    EXPECT_EQ(store.layout().name, synthetic_layout(10).name);
    EXPECT_EQ(store.pending_runs(), (std::vector<std::size_t>{4, 5, 6, 7, 8, 9}));
  }
  EXPECT_FALSE(std::filesystem::exists(file.string() + "-journal"));
  EXPECT_EQ(check_every_stored_row(file).size(), 4U);
  // And the writer continues it.
  {
    CampaignStore resumed = CampaignStore::resume(file, kSyntheticConfig);
    resumed.store(synthetic_runs(4, 10));
  }
  EXPECT_EQ(check_every_stored_row(file).size(), 10U);
}

// Issue 22 item 11: --resume of a database the user cannot write computed a batch of 128 runs
// before its first store() failed. Run as another user when the test runs as root (root writes
// a 0444 file).
TEST(CampaignStore, ResumeRefusesAReadOnlyDatabaseBeforeAnyRun) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  { make_store(file, 10).store(synthetic_runs(0, 4)); }
  std::filesystem::permissions(file, std::filesystem::perms::owner_read |
                                         std::filesystem::perms::group_read |
                                         std::filesystem::perms::others_read);
  std::filesystem::permissions(dir.path(), std::filesystem::perms::all);  // the lock file
  const auto message_file = dir.path() / "message.txt";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    constexpr uid_t kNobody = 65534;
    if (::geteuid() == 0 && (::setgid(kNobody) != 0 || ::setuid(kNobody) != 0)) ::_exit(5);
    int code = 4;  // no error at all
    std::string message = "<no exception>";
    try {
      (void)CampaignStore::resume(file, kSyntheticConfig);
    } catch (const io::OutputError& e) {
      message = e.what();
      code = 0;
    } catch (const std::exception& e) {
      message = e.what();
      code = 3;  // another error
    }
    std::FILE* out = std::fopen(message_file.c_str(), "w");
    if (out != nullptr) {
      std::fputs(message.c_str(), out);
      std::fclose(out);
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string message = read_bytes(message_file);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0) << message;
  EXPECT_TRUE(contains(message, "read-only for this user (mode 0444)")) << message;
  EXPECT_TRUE(contains(message, "chmod u+w")) << message;
  std::filesystem::permissions(file, std::filesystem::perms::owner_write,
                               std::filesystem::perm_options::add);
  EXPECT_EQ(check_every_stored_row(file).size(), 4U);
}

TEST(CampaignStore, CorruptFileIsRefused) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  {
    CampaignStore store = make_store(file, 2000);
    store.store(synthetic_runs(0, 2000));  // dozens of pages
  }
  const std::string good = read_bytes(file);
  ASSERT_GT(good.size(), 16U * 4096U);
  // Garbage over pages of the runs table, in a copy (the header and schema on page 1 intact).
  const auto damaged = dir.path() / "damaged.sqlite";
  std::string bytes = good;
  std::mt19937 garbage(12);
  for (std::size_t i = 4 * 4096; i < 12 * 4096; ++i) bytes[i] = static_cast<char>(garbage());
  std::ofstream(damaged, std::ios::binary) << bytes;
  const std::string error = error_of([&] { (void)CampaignStore::resume(damaged, kSyntheticConfig); });
  EXPECT_TRUE(contains(error, damaged.string() + ": ")) << error;
  EXPECT_TRUE(contains(error, "corrupt")) << error;
  EXPECT_THROW((void)CampaignStore::resume(damaged, kSyntheticConfig), io::InputError);
  // A file of garbage from its first byte: not a SQLite file at all.
  const auto noise = dir.path() / "noise.sqlite";
  std::string random(8192, '\0');
  for (char& c : random) c = static_cast<char>(garbage());
  std::ofstream(noise, std::ios::binary) << random;
  const std::string not_sqlite = error_of([&] { (void)CampaignStore::resume(noise, kSyntheticConfig); });
  EXPECT_TRUE(contains(not_sqlite, "corrupt or not a SQLite file")) << not_sqlite;
  EXPECT_THROW((void)CampaignStore::open_read_only(noise), io::InputError);
  // The original is untouched and still resumes.
  EXPECT_EQ(read_bytes(file), good);
  EXPECT_EQ(CampaignStore::resume(file, kSyntheticConfig).stored_runs(), 2000U);
}

TEST(CampaignStore, NotACampaignIsRefused) {
  testing::TempDir dir;
  const auto refusal = [&](const std::string& name, const std::string& sql) {
    const auto file = dir.path() / name;
    if (!sql.empty()) {
      RawDatabase db(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
      EXPECT_EQ(db.exec(sql), SQLITE_OK) << sqlite3_errmsg(db.get());
    } else {
      std::ofstream(file, std::ios::binary).flush();  // an empty file is an empty database
    }
    const std::string error = error_of([&] { (void)CampaignStore::resume(file, kSyntheticConfig); });
    EXPECT_THROW((void)CampaignStore::open_read_only(file), io::InputError) << name;
    return error;
  };
  EXPECT_TRUE(contains(refusal("empty.sqlite", ""),
                       "not a hydrosteer campaign database (no such table: campaign)"));
  EXPECT_TRUE(contains(refusal("other.sqlite", "CREATE TABLE samples (x REAL)"),
                       "not a hydrosteer campaign database (no such table: campaign)"));
  // A real campaign, then changed: another schema version, a missing column, an extra row.
  const auto real = [&](const std::string& name, const std::string& sql) {
    const auto file = dir.path() / name;
    { make_store(file, 10).store(synthetic_runs(0, 2)); }
    RawDatabase db(file, SQLITE_OPEN_READWRITE);
    EXPECT_EQ(db.exec(sql), SQLITE_OK) << sqlite3_errmsg(db.get());
    return error_of([&] { (void)CampaignStore::resume(file, kSyntheticConfig); });
  };
  const std::string version = real("v3.sqlite", "UPDATE campaign SET schema_version = 3");
  EXPECT_TRUE(contains(version, "campaign.schema_version is '3', this hydrosteer reads 2"))
      << version;
  const std::string column = real("column.sqlite", "ALTER TABLE runs DROP COLUMN \"select\"");
  EXPECT_TRUE(contains(column, "column 7 is 'status', expected 'select'")) << column;
  const std::string rows = real("rows.sqlite", "INSERT INTO campaign SELECT * FROM campaign");
  EXPECT_TRUE(contains(rows, "more than one row")) << rows;
  const std::string keys = real("keys.sqlite", "UPDATE campaign SET parameter_keys = '{'");
  EXPECT_TRUE(contains(keys, "campaign.parameter_keys is not a JSON array")) << keys;
}

TEST(CampaignStore, SecondWriterIsRefusedWhileReadersRead) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  CampaignStore writer = make_store(file, 10);
  writer.store(synthetic_runs(0, 3));
  const std::string error = error_of([&] { (void)CampaignStore::resume(file, kSyntheticConfig); });
  EXPECT_TRUE(contains(error, fmt::format("locked by another campaign (pid {})", ::getpid())))
      << error;
  EXPECT_THROW((void)CampaignStore::resume(file, kSyntheticConfig), io::OutputError);
  // Readers are not writers: the read-only store and a raw connection read while it is held.
  CampaignStore reader = CampaignStore::open_read_only(file);
  EXPECT_EQ(reader.stored_runs(), 3U);
  writer.store(synthetic_runs(3, 5));
  EXPECT_EQ(reader.stored_runs(), 5U);
  expect_synthetic(reader.load_run(4));
  EXPECT_EQ(RawDatabase(file).value("SELECT count(*) FROM runs"), "5");
  EXPECT_THROW(reader.store(synthetic_runs(5, 6)), std::logic_error);
  // Released with the writer (the lock file goes with it).
  { CampaignStore gone = std::move(writer); }
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".lock"));
  EXPECT_EQ(CampaignStore::resume(file, kSyntheticConfig).stored_runs(), 5U);
}

// --- child processes: the writer of campaign_store_writer.cpp ------------------------------

struct Child {
  pid_t pid = -1;
  int stdout_fd = -1;  ///< read end of the child's stdout
};

Child spawn_writer(const std::vector<std::string>& arguments,
                   const std::filesystem::path& stderr_file) {
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe");
  std::vector<std::string> args{HYDROSTEER_CAMPAIGN_STORE_WRITER};
  args.insert(args.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    const int err = ::open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (err >= 0) ::dup2(err, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  return {pid, pipe_fds[0]};
}

/// Waits (bounded) for the writer's first commit; false if it ended first.
bool wait_until_under_way(const Child& child) {
  pollfd ready{child.stdout_fd, POLLIN, 0};
  if (::poll(&ready, 1, 20000) != 1) return false;
  char byte = 0;
  return ::read(child.stdout_fd, &byte, 1) == 1;
}

int wait_for(Child& child) {
  int status = 0;
  ::waitpid(child.pid, &status, 0);
  ::close(child.stdout_fd);
  child.pid = -1;
  return status;
}

TEST(CampaignStoreCrash, KillNineAtRandomMomentsLosesNothingCommittedAndDuplicatesNothing) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  constexpr std::size_t kRuns = 12000;
  constexpr int kKills = 6;
  std::mt19937 rng(20261216);  // fixed: the same kill moments on every run of the test
  std::uniform_int_distribution<int> delay_us(0, 10000);
  std::size_t stored_before = 0;
  int killed_mid_campaign = 0;
  for (int kill = 0; kill < kKills; ++kill) {
    Child child = spawn_writer({file.string(), std::to_string(kRuns), "100"},
                               dir.path() / "writer.err");
    // The first kill may land anywhere in create(); the others after a first commit.
    if (kill == 0) {
      std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng) / 5));
    } else if (wait_until_under_way(child)) {
      // While it writes: another campaign is refused with the writer's pid, and a reader
      // reads committed runs.
      const std::string locked =
          error_of([&] { (void)CampaignStore::resume(file, kSyntheticConfig); });
      EXPECT_TRUE(contains(locked, fmt::format("locked by another campaign (pid {})", child.pid)))
          << locked;
      EXPECT_GE(std::stoul(RawDatabase(file).value("SELECT count(*) FROM runs")), stored_before);
      std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    }
    ::kill(child.pid, SIGKILL);
    const int status = wait_for(child);
    ASSERT_TRUE((WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) ||
                (WIFEXITED(status) && WEXITSTATUS(status) == 0))
        << "status " << status << ": " << read_bytes(dir.path() / "writer.err");
    if (!std::filesystem::exists(file)) continue;  // killed inside create(): nothing to lose
    const std::vector<std::size_t> stored = check_every_stored_row(file);
    EXPECT_GE(stored.size(), stored_before) << "kill " << kill << " lost committed runs";
    stored_before = stored.size();
    if (stored.size() < kRuns) ++killed_mid_campaign;
    // What is pending is exactly what is not stored.
    const std::vector<std::size_t> pending = CampaignStore::open_read_only(file).pending_runs();
    EXPECT_EQ(pending.size() + stored.size(), kRuns);
    std::vector<std::size_t> all;
    std::merge(stored.begin(), stored.end(), pending.begin(), pending.end(),
               std::back_inserter(all));
    for (std::size_t i = 0; i < all.size(); ++i) ASSERT_EQ(all[i], i);
  }
  EXPECT_GE(killed_mid_campaign, kKills / 2) << "the kills came too late to test anything";
  // Uninterrupted, the campaign completes: every run exactly once.
  Child last = spawn_writer({file.string(), std::to_string(kRuns), "100"}, dir.path() / "writer.err");
  const int status = wait_for(last);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << read_bytes(dir.path() / "writer.err");
  const std::vector<std::size_t> stored = check_every_stored_row(file);
  EXPECT_EQ(stored.size(), kRuns);
  EXPECT_TRUE(CampaignStore::open_read_only(file).pending_runs().empty());
}

TEST(CampaignStoreCrash, FullDiskIsAnOutputErrorAndKeepsCommittedRuns) {
  testing::TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  constexpr std::size_t kRuns = 5000;
  { make_store(file, kRuns).store(synthetic_runs(0, 300)); }
  // The writer may grow no file past the database's size plus 64 KiB; its one batch of 4700
  // runs needs about 500 KiB of WAL.
  const auto limit = std::filesystem::file_size(file) + 64 * 1024;
  Child child = spawn_writer(
      {file.string(), std::to_string(kRuns), "0", "--file-size-limit", std::to_string(limit)},
      dir.path() / "writer.err");
  const int status = wait_for(child);
  const std::string message = read_bytes(dir.path() / "writer.err");
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 3) << "3: io::OutputError with the store intact\n" << message;
  EXPECT_TRUE(contains(message, file.string() + ": cannot store 4700 runs (run 300 to 4999)"))
      << message;
  EXPECT_TRUE(contains(message, "rolled back and every run committed before is kept")) << message;
  EXPECT_TRUE(contains(message, "is the disk full, or a file size limit reached?")) << message;
  // Every committed run intact; the campaign resumes and completes once there is room.
  EXPECT_EQ(check_every_stored_row(file).size(), 300U);
  CampaignStore store = CampaignStore::resume(file, kSyntheticConfig);
  EXPECT_EQ(store.stored_runs(), 300U);
  store.store(synthetic_runs(300, kRuns));
  EXPECT_EQ(check_every_stored_row(file).size(), kRuns);
}

}  // namespace
}  // namespace hydrosteer::campaign
