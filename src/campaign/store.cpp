// The campaign database (include/hydrosteer/io/campaign_store.hpp; schema, durability and
// locking in docs/campaigns.md, "The database"). SQLite through its C API: WAL mode, one
// transaction per store() with one prepared INSERT reused for every row, identifiers quoted,
// every value bound.
#include "hydrosteer/campaign/store.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <unordered_set>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/version.hpp"

namespace hydrosteer::campaign {

namespace {

/// Bumped whenever the tables change shape; resume() refuses any other value.
/// 2: runs.status also takes 'oscillating' (analysis::run_health; issue 24).
constexpr int kSchemaVersion = 2;
/// PRAGMA application_id ("HYDS"): lets `file` and other tools tell a campaign database apart.
constexpr int kApplicationId = 0x48594453;
/// How long a write waits for a lock another connection holds (a reader's checkpoint, a user
/// writing through the sqlite3 CLI) before store() gives up with an io::OutputError.
constexpr int kBusyTimeout_ms = 2000;
/// Every row's status, as the CHECK constraint of runs.status lists them.
constexpr std::array<std::string_view, 5> kStatuses{"completed", "diverged", "faulted", "rejected",
                                                    "oscillating"};
/// The fixed columns of runs around the parameter and metric columns.
constexpr std::array<std::string_view, 4> kLeadingColumns{"run_index", "sample_index",
                                                          "controller", "seed"};
constexpr std::array<std::string_view, 2> kMiddleColumns{"status", "message"};
constexpr std::array<std::string_view, 1> kTrailingColumns{"wall_time_s"};
constexpr std::string_view kCampaignColumns =
    "name, resolved_config, version, git_commit, run_count, parameter_keys, metric_names, "
    "controllers, created_utc, schema_version";

/// "name" -> "\"name\"" with embedded quotes doubled: a column name is user data.
std::string quote_identifier(std::string_view name) {
  std::string quoted = "\"";
  for (const char c : name) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + '"';
}

/// SQLite compares identifiers case-insensitively, ASCII letters only.
std::string fold_ascii(std::string_view name) {
  std::string folded(name);
  for (char& c : folded) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return folded;
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  std::array<char, 32> text{};
  const std::size_t n = std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return std::string(text.data(), n);
}

struct DatabaseCloser {
  void operator()(sqlite3* db) const noexcept { sqlite3_close_v2(db); }
};
using Database = std::unique_ptr<sqlite3, DatabaseCloser>;
struct StatementFinalizer {
  void operator()(sqlite3_stmt* statement) const noexcept { sqlite3_finalize(statement); }
};
using Statement = std::unique_ptr<sqlite3_stmt, StatementFinalizer>;

/// What an SQLite result code means for the user, in words.
std::string describe(sqlite3* db, int code) {
  std::string text = sqlite3_errstr(code);
  if (db != nullptr) {
    const char* detail = sqlite3_errmsg(db);
    if (detail != nullptr && text != detail) text = fmt::format("{}: {}", detail, text);
    const int system_errno = sqlite3_system_errno(db);
    const int primary = code & 0xff;
    if (system_errno != 0 && (primary == SQLITE_IOERR || primary == SQLITE_CANTOPEN)) {
      text += fmt::format(" ({})", std::strerror(system_errno));
    }
  }
  if ((code & 0xff) == SQLITE_FULL || code == SQLITE_IOERR_WRITE || code == SQLITE_IOERR_FSYNC ||
      code == SQLITE_IOERR_TRUNCATE || code == SQLITE_IOERR_SHMSIZE) {
    text += fmt::format(" [SQLite code {}]; is the disk full, or a file size limit reached?", code);
  } else if ((code & 0xff) == SQLITE_IOERR) {
    text += fmt::format(" [SQLite code {}]", code);
  }
  return text;
}

bool is_corruption(int code) {
  const int primary = code & 0xff;
  return primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB;
}

/// The exclusive, advisory writer lock: flock on FILE.lock, which holds the owner's pid. The
/// kernel drops it when its process dies (kill -9 included), so a stale file never blocks a
/// resume. Released by unlinking then closing; an acquirer that locked a file someone unlinked
/// meanwhile sees another inode at the path and tries again.
class WriterLock {
 public:
  WriterLock() = default;
  explicit WriterLock(const std::filesystem::path& database) : path_(database.string() + ".lock") {
    for (int attempt = 0; attempt < 8; ++attempt) {
      const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd < 0) {
        throw io::OutputError(fmt::format("{}: cannot create the campaign's lock file {}: {}",
                                      database.string(), path_, std::strerror(errno)));
      }
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int error = errno;
        std::array<char, 32> owner{};
        const ssize_t n = ::pread(fd, owner.data(), owner.size() - 1, 0);
        ::close(fd);
        if (error != EWOULDBLOCK) {
          throw io::OutputError(fmt::format("{}: cannot lock {}: {}", database.string(), path_,
                                        std::strerror(error)));
        }
        std::string pid = n > 0 ? std::string(owner.data(), static_cast<std::size_t>(n)) : "";
        while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
        throw io::OutputError(fmt::format(
            "{}: the database is locked by another campaign ({}); only one campaign may write "
            "it at a time: wait for it to finish or stop it (readers such as sqlite3 and the "
            "report are not affected)",
            database.string(), pid.empty() ? std::string("pid unknown") : "pid " + pid));
      }
      struct stat held {};
      struct stat named {};
      if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
          held.st_dev == named.st_dev && held.st_ino == named.st_ino) {
        const std::string pid = fmt::format("{}\n", ::getpid());
        if (::ftruncate(fd, 0) != 0 ||
            ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
          // The lock holds without the pid; a contender's message then says "pid unknown".
        }
        fd_ = fd;
        return;
      }
      ::close(fd);  // unlinked by its previous owner after we opened it: take the new one
    }
    throw io::OutputError(fmt::format("{}: cannot lock {}: it keeps being replaced",
                                  database.string(), path_));
  }
  WriterLock(WriterLock&& other) noexcept
      : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)) {}
  WriterLock& operator=(WriterLock&& other) noexcept {
    if (this != &other) {
      release();
      path_ = std::move(other.path_);
      fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
  }
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;
  ~WriterLock() { release(); }

 private:
  void release() noexcept {
    if (fd_ < 0) return;
    ::unlink(path_.c_str());
    ::close(fd_);
    fd_ = -1;
  }
  std::string path_;
  int fd_ = -1;
};

/// The runs table's columns, in order.
std::vector<std::string> runs_columns(const CampaignLayout& layout) {
  std::vector<std::string> columns(kLeadingColumns.begin(), kLeadingColumns.end());
  columns.insert(columns.end(), layout.parameter_keys.begin(), layout.parameter_keys.end());
  columns.insert(columns.end(), kMiddleColumns.begin(), kMiddleColumns.end());
  columns.insert(columns.end(), layout.metric_names.begin(), layout.metric_names.end());
  columns.insert(columns.end(), kTrailingColumns.begin(), kTrailingColumns.end());
  return columns;
}

std::string column_list(const CampaignLayout& layout) {
  std::string list;
  for (const auto& column : runs_columns(layout)) {
    if (!list.empty()) list += ", ";
    list += quote_identifier(column);
  }
  return list;
}

/// A layout whose columns SQLite could not hold apart (SQLite folds ASCII case in names) or
/// whose sizes do not fit its integers is a caller's mistake: std::invalid_argument.
void check_layout(const CampaignLayout& layout) {
  if (layout.run_count > static_cast<std::size_t>(std::numeric_limits<std::int64_t>::max())) {
    throw std::invalid_argument(
        fmt::format("campaign layout: run_count {} does not fit a 64-bit signed integer",
                    layout.run_count));
  }
  if (layout.controllers.empty()) {
    throw std::invalid_argument("campaign layout: no controllers");
  }
  std::unordered_set<std::string> labels;
  for (const auto& label : layout.controllers) {
    if (!labels.insert(label).second) {
      throw std::invalid_argument(
          fmt::format("campaign layout: controller label '{}' appears twice", label));
    }
  }
  std::unordered_set<std::string> names;
  for (const auto& column : runs_columns(layout)) {
    if (column.empty() || column.find('\0') != std::string::npos) {
      throw std::invalid_argument(
          fmt::format("campaign layout: column name '{}' is empty or holds a NUL", column));
    }
    if (!names.insert(fold_ascii(column)).second) {
      throw std::invalid_argument(fmt::format(
          "campaign layout: column '{}' appears twice in the runs table (names are compared "
          "ignoring ASCII case)",
          column));
    }
  }
}

std::string json_array(const std::vector<std::string>& values) {
  return nlohmann::json(values).dump();
}

}  // namespace

struct CampaignStore::Impl {
  std::filesystem::path file;
  std::string resolved_config;
  CampaignLayout layout;
  bool read_only = false;
  Database db;
  Statement insert;  ///< the one INSERT every store() reuses (write mode only)
  WriterLock lock;

  // Finalises the statement and closes the database (its closing checkpoint included) before
  // the members go, the lock among them: no other writer may start until the file is closed.
  ~Impl() {
    insert.reset();
    db.reset();
  }

  [[noreturn]] void fail_output(int code, std::string_view what) const {
    throw io::OutputError(fmt::format("{}: {}: {}", file.string(), what, describe(db.get(), code)));
  }
  [[noreturn]] void fail_input(std::string_view what) const {
    throw io::InputError(io::SourcePosition{file.string(), 0, 0}, "", std::string(what));
  }
  [[noreturn]] void not_a_campaign(std::string_view why) const {
    fail_input(fmt::format("not a hydrosteer campaign database ({})", why));
  }
  /// Corruption is the file's fault (io::InputError); anything else an output failure.
  [[noreturn]] void fail(int code, std::string_view what) const {
    if (is_corruption(code)) {
      fail_input(fmt::format("{}: the database is corrupt or not a SQLite file ({})", what,
                             describe(db.get(), code)));
    }
    if ((code & 0xff) == SQLITE_NOMEM) throw std::bad_alloc();
    fail_output(code, what);
  }

  void exec(const char* sql, std::string_view what) const {
    const int rc = sqlite3_exec(db.get(), sql, nullptr, nullptr, nullptr);
    if (rc != SQLITE_OK) fail(rc, what);
  }

  Statement prepare(const std::string& sql, std::string_view what) const {
    sqlite3_stmt* raw = nullptr;
    const int rc = sqlite3_prepare_v3(db.get(), sql.c_str(), static_cast<int>(sql.size() + 1),
                                      SQLITE_PREPARE_PERSISTENT, &raw, nullptr);
    Statement statement(raw);
    if (rc != SQLITE_OK) fail(rc, what);
    return statement;
  }

  /// Runs a statement that returns one integer.
  std::int64_t query_integer(const std::string& sql, std::string_view what) const {
    const Statement statement = prepare(sql, what);
    const int rc = sqlite3_step(statement.get());
    if (rc != SQLITE_ROW) fail(rc, what);
    return sqlite3_column_int64(statement.get(), 0);
  }

  void open(int flags) {
    sqlite3* raw = nullptr;
    const int rc = sqlite3_open_v2(file.c_str(), &raw, flags | SQLITE_OPEN_EXRESCODE, nullptr);
    db.reset(raw);
    if (rc != SQLITE_OK) {
      if (raw == nullptr) throw std::bad_alloc();
      fail(rc, "cannot open the campaign database");
    }
    sqlite3_busy_timeout(db.get(), kBusyTimeout_ms);
  }

  /// WAL: readers (sqlite3, Python, the report) never block the campaign and see only
  /// committed batches. synchronous = NORMAL: a commit is durable once written to the WAL
  /// (process crash, kill -9), not against power loss, where the last batches may be lost
  /// (never half a batch, never corruption) and a resume computes them again; docs/campaigns.md.
  void configure_for_writing() {
    configure_journal();
    std::string marks = "?";
    for (std::size_t i = 1; i < runs_columns(layout).size(); ++i) marks += ", ?";
    insert = prepare(fmt::format("INSERT INTO runs ({}) VALUES ({})", column_list(layout), marks),
                     "cannot prepare the insert of runs");
  }

  void configure_journal() const {
    const Statement mode = prepare("PRAGMA journal_mode = WAL", "cannot switch to WAL mode");
    const int rc = sqlite3_step(mode.get());
    if (rc != SQLITE_ROW) fail(rc, "cannot switch to WAL mode");
    const auto* journal = reinterpret_cast<const char*>(sqlite3_column_text(mode.get(), 0));
    if (journal == nullptr || fold_ascii(journal) != "wal") {
      throw io::OutputError(fmt::format(
          "{}: cannot use WAL mode (the journal mode stays '{}'; is the directory on a file "
          "system without shared memory, such as NFS?)",
          file.string(), journal != nullptr ? journal : "?"));
    }
    exec("PRAGMA synchronous = NORMAL", "cannot set synchronous");
  }

  /// Refuses (before any run is computed) a database this process can only read: SQLite
  /// opens a write-protected file read-only without a word, and the first store() would fail
  /// after a whole batch of runs.
  void require_writable() const {
    if (sqlite3_db_readonly(db.get(), "main") != 1) return;
    std::error_code ec;
    const auto permissions = std::filesystem::status(file, ec).permissions();
    throw io::OutputError(fmt::format(
        "{}: the campaign database is read-only for this user (mode {:04o}), so no run could be "
        "stored; make it writable (chmod u+w {}) and resume again (nothing was computed)",
        file.string(), ec ? 0U : static_cast<unsigned>(permissions) & 07777U, file.string()));
  }

  /// A process killed inside a write transaction in rollback-journal mode (a database made by
  /// an older hydrosteer while it switched to WAL, or by a user's sqlite3 session) leaves a
  /// hot journal, FILE-journal. SQLite rolls it back at the first read, which a read-only
  /// connection cannot do ("attempt to write a readonly database"). This opens the file
  /// read-write once and reads it, so SQLite restores the last committed state; a running
  /// writer holds its lock, and then the journal is not hot and nothing happens.
  static void roll_back_hot_journal(const std::filesystem::path& file) {
    std::error_code ec;
    if (!std::filesystem::exists(file.string() + "-journal", ec)) return;
    Impl recovery;
    recovery.file = file;
    recovery.open(SQLITE_OPEN_READWRITE);
    if (sqlite3_db_readonly(recovery.db.get(), "main") == 1) {
      recovery.fail_input(fmt::format(
          "a process was killed while it wrote this database and left {}-journal, which must be "
          "rolled back before the database can be read; that needs write access to the file "
          "and its directory (nothing was changed)",
          file.string()));
    }
    (void)recovery.query_integer("PRAGMA schema_version",
                                 "cannot roll back the interrupted transaction");
  }

  /// PRAGMA quick_check: every page and index entry is well formed (O(size), no full index
  /// cross-check); the first problems it lists go into the error.
  void check_not_corrupt() const {
    const Statement check = prepare("PRAGMA quick_check(3)", "cannot check the database");
    std::string problems;
    int rc = SQLITE_OK;
    while ((rc = sqlite3_step(check.get())) == SQLITE_ROW) {
      const auto* line = reinterpret_cast<const char*>(sqlite3_column_text(check.get(), 0));
      const std::string text = line != nullptr ? line : "";
      if (text == "ok") return;
      problems += problems.empty() ? text : "; " + text;
    }
    if (rc != SQLITE_DONE) fail(rc, "cannot check the database");
    fail_input(fmt::format("the database is corrupt (PRAGMA quick_check: {}); its runs cannot "
                           "be trusted: start the campaign again in another directory",
                           problems));
  }

  /// Reads the campaign row and checks that the runs table has exactly the columns it implies.
  void load_campaign() {
    sqlite3_stmt* raw = nullptr;
    const std::string sql = fmt::format("SELECT {} FROM campaign", kCampaignColumns);
    int rc = sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &raw, nullptr);
    const Statement row(raw);
    if (rc != SQLITE_OK) {
      if (is_corruption(rc) || (rc & 0xff) != SQLITE_ERROR) fail(rc, "cannot read the campaign");
      not_a_campaign(sqlite3_errmsg(db.get()));
    }
    rc = sqlite3_step(row.get());
    if (rc == SQLITE_DONE) not_a_campaign("the table campaign is empty");
    if (rc != SQLITE_ROW) fail(rc, "cannot read the campaign");
    const auto text = [&](int column) {
      const auto* value = reinterpret_cast<const char*>(sqlite3_column_text(row.get(), column));
      return value != nullptr
                 ? std::string(value, static_cast<std::size_t>(sqlite3_column_bytes(row.get(), column)))
                 : std::string();
    };
    const std::int64_t schema = sqlite3_column_int64(row.get(), 9);
    if (sqlite3_column_type(row.get(), 9) != SQLITE_INTEGER || schema != kSchemaVersion) {
      not_a_campaign(fmt::format("campaign.schema_version is '{}', this hydrosteer reads {}",
                                 text(9), kSchemaVersion));
    }
    layout.name = text(0);
    resolved_config = text(1);
    const std::int64_t run_count = sqlite3_column_int64(row.get(), 4);
    if (sqlite3_column_type(row.get(), 4) != SQLITE_INTEGER || run_count < 0) {
      not_a_campaign("campaign.run_count is not a count");
    }
    layout.run_count = static_cast<std::size_t>(run_count);
    const auto string_array = [&](int column, const char* name) {
      try {
        return nlohmann::json::parse(text(column)).get<std::vector<std::string>>();
      } catch (const nlohmann::json::exception&) {
        not_a_campaign(fmt::format("campaign.{} is not a JSON array of strings", name));
      }
    };
    layout.parameter_keys = string_array(5, "parameter_keys");
    layout.metric_names = string_array(6, "metric_names");
    layout.controllers = string_array(7, "controllers");
    if (sqlite3_step(row.get()) != SQLITE_DONE) not_a_campaign("the table campaign has more than one row");

    const Statement info =
        prepare("SELECT name FROM pragma_table_info('runs') ORDER BY cid", "cannot read runs");
    std::vector<std::string> columns;
    while ((rc = sqlite3_step(info.get())) == SQLITE_ROW) {
      const auto* name = reinterpret_cast<const char*>(sqlite3_column_text(info.get(), 0));
      columns.emplace_back(name != nullptr ? name : "");
    }
    if (rc != SQLITE_DONE) fail(rc, "cannot read the columns of runs");
    if (columns.empty()) not_a_campaign("no table runs");
    const std::vector<std::string> expected = runs_columns(layout);
    if (columns != expected) {
      std::size_t i = 0;
      while (i < columns.size() && i < expected.size() && columns[i] == expected[i]) ++i;
      not_a_campaign(fmt::format(
          "the table runs does not have the columns its campaign row implies: column {} is "
          "'{}', expected '{}'",
          i + 1, i < columns.size() ? columns[i] : "(none)",
          i < expected.size() ? expected[i] : "(none)"));
    }
  }

  void create_schema(std::string_view config) const {
    std::string runs = "CREATE TABLE runs (\n  run_index INTEGER PRIMARY KEY,\n"
                       "  sample_index INTEGER NOT NULL,\n  controller TEXT NOT NULL,\n"
                       "  seed TEXT NOT NULL";
    for (const auto& key : layout.parameter_keys) runs += ",\n  " + quote_identifier(key) + " REAL";
    runs += ",\n  status TEXT NOT NULL CHECK (status IN (";
    for (std::size_t i = 0; i < kStatuses.size(); ++i) {
      runs += fmt::format("{}'{}'", i == 0 ? "" : ", ", kStatuses[i]);
    }
    runs += ")),\n  message TEXT";
    for (const auto& name : layout.metric_names) runs += ",\n  " + quote_identifier(name) + " REAL";
    runs += ",\n  wall_time_s REAL\n)";

    exec("BEGIN IMMEDIATE", "cannot create the schema");
    exec(fmt::format("PRAGMA application_id = {}", kApplicationId).c_str(),
         "cannot create the schema");
    exec("CREATE TABLE campaign (name TEXT NOT NULL, resolved_config TEXT NOT NULL, "
         "version TEXT NOT NULL, git_commit TEXT NOT NULL, run_count INTEGER NOT NULL, "
         "parameter_keys TEXT NOT NULL, metric_names TEXT NOT NULL, controllers TEXT NOT NULL, "
         "created_utc TEXT NOT NULL, schema_version INTEGER NOT NULL)",
         "cannot create the schema");
    exec(runs.c_str(), "cannot create the schema");
    exec("CREATE INDEX runs_by_controller_status ON runs (controller, status)",
         "cannot create the schema");
    const Statement row = prepare(
        fmt::format("INSERT INTO campaign ({}) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    kCampaignColumns),
        "cannot create the schema");
    const auto bind_text = [&](int index, std::string_view value) {
      sqlite3_bind_text64(row.get(), index, value.data(), value.size(), SQLITE_TRANSIENT,
                          SQLITE_UTF8);
    };
    bind_text(1, layout.name);
    bind_text(2, config);
    bind_text(3, hydrosteer::version());
    bind_text(4, hydrosteer::git_commit());
    sqlite3_bind_int64(row.get(), 5, static_cast<sqlite3_int64>(layout.run_count));
    bind_text(6, json_array(layout.parameter_keys));
    bind_text(7, json_array(layout.metric_names));
    bind_text(8, json_array(layout.controllers));
    bind_text(9, utc_now_iso8601());
    sqlite3_bind_int(row.get(), 10, kSchemaVersion);
    const int rc = sqlite3_step(row.get());
    if (rc != SQLITE_DONE) fail(rc, "cannot create the schema");
    exec("COMMIT", "cannot create the schema");
  }

  void rollback_if_open() const noexcept {
    if (sqlite3_get_autocommit(db.get()) == 0) {
      sqlite3_exec(db.get(), "ROLLBACK", nullptr, nullptr, nullptr);
    }
  }

  void check_record(const CampaignRunRecord& run) const {
    const auto refuse = [&](const std::string& why) {
      throw std::invalid_argument(
          fmt::format("{}: run {}: {}; nothing of this batch was stored", file.string(),
                      run.run_index, why));
    };
    if (run.run_index >= layout.run_count) {
      refuse(fmt::format("run index out of range [0, {})", layout.run_count));
    }
    if (run.sample_index > static_cast<std::size_t>(std::numeric_limits<std::int64_t>::max())) {
      refuse("sample index does not fit a 64-bit signed integer");
    }
    if (run.controller_index >= layout.controllers.size()) {
      refuse(fmt::format("controller index {} out of range [0, {})", run.controller_index,
                         layout.controllers.size()));
    }
    if (run.parameters.size() != layout.parameter_keys.size()) {
      refuse(fmt::format("{} parameter values for {} parameter columns", run.parameters.size(),
                         layout.parameter_keys.size()));
    }
    if (run.metrics.size() != layout.metric_names.size()) {
      refuse(fmt::format("{} metric values for {} metric columns", run.metrics.size(),
                         layout.metric_names.size()));
    }
    bool known = false;
    for (const auto status : kStatuses) known = known || run.status == status;
    if (!known) {
      refuse(fmt::format("status '{}' is not one of completed, diverged, faulted, rejected",
                         run.status));
    }
  }

  /// Binds one record to the INSERT: non-finite reals become NULL, the seed decimal text.
  void bind(const CampaignRunRecord& run) const {
    sqlite3_stmt* statement = insert.get();
    sqlite3_reset(statement);
    int column = 1;
    const auto bind_real = [&](double value) {
      if (std::isfinite(value)) {
        sqlite3_bind_double(statement, column++, value);
      } else {
        sqlite3_bind_null(statement, column++);
      }
    };
    const auto bind_text = [&](std::string_view value) {
      sqlite3_bind_text64(statement, column++, value.data(), value.size(), SQLITE_STATIC,
                          SQLITE_UTF8);
    };
    sqlite3_bind_int64(statement, column++, static_cast<sqlite3_int64>(run.run_index));
    sqlite3_bind_int64(statement, column++, static_cast<sqlite3_int64>(run.sample_index));
    bind_text(layout.controllers[run.controller_index]);
    std::array<char, 24> seed{};
    const auto end = std::to_chars(seed.data(), seed.data() + seed.size(), run.seed).ptr;
    sqlite3_bind_text64(statement, column++, seed.data(),
                        static_cast<sqlite3_uint64>(end - seed.data()), SQLITE_TRANSIENT,
                        SQLITE_UTF8);
    for (const double value : run.parameters) bind_real(value);
    bind_text(run.status);
    if (run.message.empty()) {
      sqlite3_bind_null(statement, column++);
    } else {
      bind_text(run.message);
    }
    for (const double value : run.metrics) bind_real(value);
    bind_real(run.wall_time_s);
  }

  void store(std::span<const CampaignRunRecord> runs) {
    if (read_only) {
      throw std::logic_error(file.string() + ": the campaign database was opened read-only");
    }
    for (const auto& run : runs) check_record(run);
    if (runs.empty()) return;
    const auto batch = [&] {
      return fmt::format("cannot store {} run{} (run {} to {}); the batch was rolled back and "
                         "every run committed before is kept",
                         runs.size(), runs.size() == 1 ? "" : "s", runs.front().run_index,
                         runs.back().run_index);
    };
    int rc = sqlite3_exec(db.get(), "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    if (rc != SQLITE_OK) fail(rc, batch());
    for (const auto& run : runs) {
      bind(run);
      rc = sqlite3_step(insert.get());
      if (rc != SQLITE_DONE) {
        const std::string why = describe(db.get(), rc);
        sqlite3_reset(insert.get());
        rollback_if_open();
        if (rc == SQLITE_CONSTRAINT_PRIMARYKEY) {
          throw std::invalid_argument(fmt::format(
              "{}: run {} is stored already (or twice in this batch); nothing of this batch "
              "was stored",
              file.string(), run.run_index));
        }
        throw_after_rollback(rc, why, batch());
      }
    }
    sqlite3_reset(insert.get());
    sqlite3_clear_bindings(insert.get());
    rc = sqlite3_exec(db.get(), "COMMIT", nullptr, nullptr, nullptr);
    if (rc != SQLITE_OK) {
      const std::string why = describe(db.get(), rc);
      rollback_if_open();
      throw_after_rollback(rc, why, batch());
    }
  }

  [[noreturn]] void throw_after_rollback(int code, const std::string& why,
                                         const std::string& what) const {
    if (is_corruption(code)) {
      fail_input(fmt::format("{}: the database is corrupt ({})", what, why));
    }
    if ((code & 0xff) == SQLITE_NOMEM) throw std::bad_alloc();
    throw io::OutputError(fmt::format("{}: {}: {}", file.string(), what, why));
  }
};

CampaignStore::CampaignStore(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
CampaignStore::CampaignStore(CampaignStore&&) noexcept = default;
CampaignStore& CampaignStore::operator=(CampaignStore&&) noexcept = default;
CampaignStore::~CampaignStore() = default;

CampaignStore CampaignStore::create(const std::filesystem::path& file,
                                    std::string_view resolved_config,
                                    const CampaignLayout& layout) {
  check_layout(layout);
  const std::filesystem::path directory =
      file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  std::error_code error;
  if (!std::filesystem::is_directory(directory, error)) {
    throw io::OutputError(fmt::format("{}: cannot create the campaign database: {} is not a directory",
                                  file.string(), directory.string()));
  }
  auto impl = std::make_unique<Impl>();
  impl->file = file;
  impl->resolved_config = std::string(resolved_config);
  impl->layout = layout;
  impl->lock = WriterLock(file);
  if (std::filesystem::exists(std::filesystem::symlink_status(file, error))) {
    impl->fail_input(
        "a campaign database exists already; continue it with --resume, or choose another "
        "--out directory (nothing was overwritten)");
  }
  // The schema and the campaign row are written to FILE.new and renamed into place, so FILE
  // never exists half made; a FILE.new a killed create() left is ours to replace (we hold the
  // lock).
  const std::filesystem::path staging = file.string() + ".new";
  const auto remove_staging = [&] {
    for (const char* suffix : {"", "-journal", "-wal", "-shm"}) {
      std::filesystem::remove(staging.string() + suffix, error);
    }
  };
  remove_staging();
  {
    Impl staged;
    staged.file = staging;
    staged.layout = layout;
    try {
      staged.open(SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
      staged.create_schema(resolved_config);
      // WAL before the rename (the mode is kept in the file's header): FILE is never in
      // rollback mode, so no kill can leave FILE with a hot journal that read-only opens
      // (replay, report, --resume without --config) could not roll back.
      staged.configure_journal();
      staged.db.reset();  // closes it (checkpointed); the rollback journal is gone after COMMIT
    } catch (...) {
      staged.db.reset();
      remove_staging();
      throw;
    }
  }
  std::filesystem::rename(staging, file, error);
  if (error) {
    remove_staging();
    throw io::OutputError(fmt::format("{}: cannot create the campaign database: {}", file.string(),
                                  error.message()));
  }
  impl->open(SQLITE_OPEN_READWRITE);
  impl->configure_for_writing();
  return CampaignStore(std::move(impl));
}

CampaignStore CampaignStore::resume(const std::filesystem::path& file,
                                    std::string_view resolved_config) {
  auto impl = std::make_unique<Impl>();
  impl->file = file;
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    impl->fail_input(
        "no campaign database to resume here; start the campaign without --resume");
  }
  impl->lock = WriterLock(file);
  impl->open(SQLITE_OPEN_READWRITE);
  impl->require_writable();
  impl->check_not_corrupt();
  impl->load_campaign();
  if (impl->resolved_config != resolved_config) {
    // Name the first line that differs, so the user sees what changed.
    std::size_t line = 1;
    std::size_t at = 0;
    const std::string& stored = impl->resolved_config;
    while (at < stored.size() && at < resolved_config.size() && stored[at] == resolved_config[at]) {
      if (stored[at] == '\n') ++line;
      ++at;
    }
    const auto line_at = [&](std::string_view text) {
      const std::size_t begin = text.rfind('\n', at == 0 ? 0 : at - 1);
      const std::size_t from = begin == std::string_view::npos || at == 0 ? 0 : begin + 1;
      const std::size_t end = text.find('\n', from);
      constexpr std::size_t kShown = 120;  // a line of a resolved config is short; a blob is not
      const std::size_t length = std::min(end == std::string_view::npos ? text.size() - from
                                                                        : end - from, kShown);
      return std::string(text.substr(from, length));
    };
    impl->fail_input(fmt::format(
        "this campaign was started with another configuration, so its runs would not be "
        "comparable: the resolved configurations first differ at line {} (stored: '{}', now: "
        "'{}'); resume with the original file, or start a new campaign in another directory",
        line, line_at(stored), line_at(resolved_config)));
  }
  impl->configure_for_writing();
  return CampaignStore(std::move(impl));
}

void roll_back_interrupted_write(const std::filesystem::path& file) {
  CampaignStore::Impl::roll_back_hot_journal(file);
}

CampaignStore CampaignStore::open_read_only(const std::filesystem::path& file) {
  auto impl = std::make_unique<Impl>();
  impl->file = file;
  impl->read_only = true;
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    impl->fail_input("no campaign database here");
  }
  roll_back_interrupted_write(file);
  impl->open(SQLITE_OPEN_READONLY);
  impl->load_campaign();
  return CampaignStore(std::move(impl));
}

const CampaignLayout& CampaignStore::layout() const noexcept { return impl_->layout; }

const std::string& CampaignStore::resolved_config() const noexcept {
  return impl_->resolved_config;
}

std::vector<std::size_t> CampaignStore::pending_runs() const {
  // Streams the stored indices in primary-key order and keeps only the gaps: memory is the
  // answer's size, not the table's.
  const Statement stored =
      impl_->prepare("SELECT run_index FROM runs ORDER BY run_index", "cannot list runs");
  std::vector<std::size_t> pending;
  std::size_t next = 0;
  int rc = SQLITE_OK;
  while ((rc = sqlite3_step(stored.get())) == SQLITE_ROW) {
    const std::int64_t index = sqlite3_column_int64(stored.get(), 0);
    if (index < 0) continue;
    const auto done = static_cast<std::size_t>(index);
    for (; next < done && next < impl_->layout.run_count; ++next) pending.push_back(next);
    next = std::max(next, done + 1);
  }
  if (rc != SQLITE_DONE) impl_->fail(rc, "cannot list runs");
  for (; next < impl_->layout.run_count; ++next) pending.push_back(next);
  return pending;
}

std::size_t CampaignStore::stored_runs() const {
  return static_cast<std::size_t>(impl_->query_integer("SELECT count(*) FROM runs",
                                                       "cannot count runs"));
}

void CampaignStore::store(std::span<const CampaignRunRecord> runs) { impl_->store(runs); }

CampaignRunRecord CampaignStore::load_run(std::size_t run_index) const {
  const Impl& impl = *impl_;
  const Statement select = impl.prepare(
      fmt::format("SELECT {} FROM runs WHERE run_index = ?", column_list(impl.layout)),
      "cannot read a run");
  if (run_index > static_cast<std::size_t>(std::numeric_limits<std::int64_t>::max())) {
    impl.fail_input(fmt::format("run {} is not stored", run_index));
  }
  sqlite3_bind_int64(select.get(), 1, static_cast<sqlite3_int64>(run_index));
  const int rc = sqlite3_step(select.get());
  if (rc == SQLITE_DONE) {
    impl.fail_input(fmt::format("run {} is not stored (the campaign has {} of {} runs)",
                                run_index, stored_runs(), impl.layout.run_count));
  }
  if (rc != SQLITE_ROW) impl.fail(rc, "cannot read a run");
  sqlite3_stmt* row = select.get();
  int column = 0;
  const auto text = [&] {
    const auto* value = reinterpret_cast<const char*>(sqlite3_column_text(row, column));
    const auto bytes = static_cast<std::size_t>(sqlite3_column_bytes(row, column));
    ++column;
    return value != nullptr ? std::string(value, bytes) : std::string();
  };
  const auto real = [&] {
    const bool null = sqlite3_column_type(row, column) == SQLITE_NULL;
    const double value = sqlite3_column_double(row, column);
    ++column;
    return null ? std::numeric_limits<double>::quiet_NaN() : value;
  };
  const auto bad_row = [&](const std::string& why) {
    impl.fail_input(fmt::format("run {}: {}", run_index, why));
  };
  CampaignRunRecord run;
  run.run_index = static_cast<std::size_t>(sqlite3_column_int64(row, column++));
  run.sample_index = static_cast<std::size_t>(sqlite3_column_int64(row, column++));
  const std::string controller = text();
  const auto found =
      std::find(impl.layout.controllers.begin(), impl.layout.controllers.end(), controller);
  if (found == impl.layout.controllers.end()) {
    bad_row(fmt::format("controller '{}' is not one of the campaign's", controller));
  }
  run.controller_index = static_cast<std::size_t>(found - impl.layout.controllers.begin());
  const std::string seed = text();
  const auto [end, error] = std::from_chars(seed.data(), seed.data() + seed.size(), run.seed);
  if (error != std::errc() || end != seed.data() + seed.size() || seed.empty()) {
    bad_row(fmt::format("seed '{}' is not a decimal unsigned 64-bit integer", seed));
  }
  run.parameters.resize(impl.layout.parameter_keys.size());
  for (double& value : run.parameters) value = real();
  run.status = text();
  run.message = text();
  run.metrics.resize(impl.layout.metric_names.size());
  for (double& value : run.metrics) value = real();
  run.wall_time_s = real();
  return run;
}

}  // namespace hydrosteer::campaign
