// Issue 9: no input the schema admits may crash, hang, exhaust memory, or destroy earlier
// results. Runs `simulate` in process, and the CLI as a child process where a signal or a
// resource limit must hit it.
#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/app/simulate.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

std::string read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Every entry of a directory: regular files by content, anything else by its kind.
std::map<std::string, std::string> snapshot(const std::filesystem::path& dir) {
  std::map<std::string, std::string> entries;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const auto name = e.path().filename().string();
    // Size and hash, not the bytes: a failure message stays readable.
    const std::string bytes = e.is_regular_file() ? read_bytes(e.path()) : std::string();
    entries[name] = e.is_regular_file()
                        ? fmt::format("{} bytes, hash {:x}", bytes.size(),
                                      std::hash<std::string>{}(bytes))
                        : fmt::format("<type {}>", static_cast<int>(e.status().type()));
  }
  return entries;
}

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

/// A short closed-loop scenario (0.2 s) with `extra` TOML appended.
std::filesystem::path scenario_file(const testing::TempDir& dir, const std::string& name,
                                    const std::string& toml) {
  const auto file = dir.path() / name;
  write_text(file, toml);
  return file;
}

// --- 1. products, not only values ------------------------------------------------------------

TEST(RunBudgetGuarantee, TheCombinationThatCrashedWithSigsegvIsRefused) {
  testing::TempDir dir;
  const auto config = scenario_file(dir, "segv.toml",
                                    "[simulation]\nduration_s = 729444.1739130436\n"
                                    "control_period_s = 9.094947017729282e-13\n");
  const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(config.string(), dir.path() / "out", ""));
  EXPECT_EQ(report.exit_code, 2) << report.text;
  EXPECT_TRUE(contains(report.text, "segv.toml:3:1: simulation.control_period_s: duration_s / "
                                    "control_period_s = 8.02e+17 periods, more than 2^53"))
      << report.text;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
}

TEST(RunBudgetGuarantee, TheLargestAdmissibleDurationIsRefusedNotAnInternalError) {
  testing::TempDir dir;
  const auto config = scenario_file(dir, "long.toml", "[simulation]\nduration_s = 1.0e6\n");
  const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(config.string(), dir.path() / "out", ""));
  EXPECT_EQ(report.exit_code, 2) << report.text;  // was 3: internal error: std::bad_alloc
  EXPECT_TRUE(contains(report.text, "long.toml:2:1: simulation.duration_s: a traced run of 1e+06 s"))
      << report.text;
  EXPECT_TRUE(contains(report.text, "shorten simulation.duration_s to at most")) << report.text;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
}

TEST(RunBudgetGuarantee, TheRefusalNamesTheLineOfTheKey) {
  // The budget is checked after loading: the loader's key positions still point at the line.
  testing::TempDir dir;
  const std::string toml =
      "# a long run\n"
      "[simulation]\n"
      "control_period_s = 1.0e-3\n"
      "\n"
      "   duration_s = 5.0e5   # too long to trace in memory\n";
  const auto config = scenario_file(dir, "far.toml", toml);
  const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(config.string(), dir.path() / "out", ""));
  EXPECT_EQ(report.exit_code, 2) << report.text;
  EXPECT_TRUE(contains(report.text, "error: " + config.string() + ":5:4: simulation.duration_s: "))
      << report.text;
  // `check` prints the same refusal with the same position.
  KeyPositions where;
  sim::LoadedInputs inputs;
  const sim::Scenario scenario = parse_scenario(toml, "far.toml", ".", &inputs, &where);
  const std::string lines =
      app::describe_budget(analysis::scenario_budget(sim::Assembly(scenario, inputs)), &where);
  EXPECT_TRUE(contains(lines, "REFUSED by simulate: far.toml:5:4: simulation.duration_s: "))
      << lines;
  // A key the file does not set is located at its table.
  const sim::Scenario fine_period = parse_scenario(
      "\n[simulation]\ncontrol_period_s = 1.0e-8\n", "fine.toml", ".", nullptr, &where);
  try {
    app::require_budget(analysis::scenario_budget(sim::Assembly(fine_period)), where);
    ADD_FAILURE() << "6 s at 10 ns fits the trace budget?";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 2u) << e.what();
    EXPECT_EQ(e.key(), "simulation.duration_s") << e.what();
  }
}

TEST(RunBudgetGuarantee, ExtremeAdmissibleCombinationsRunOrAreRefusedNeverCrash) {
  testing::TempDir dir;
  int ran = 0, refused = 0;
  for (const char* duration : {"0.004", "1.0e6"}) {
    for (const char* period : {"1.0e-6", "0.001", "1.0"}) {
      for (const char* substeps : {"1", "10000"}) {
        for (const char* adaptive : {"true", "false"}) {
          const std::string toml = fmt::format(
              "[simulation]\nduration_s = {}\ncontrol_period_s = {}\nplant_substeps = {}\n"
              "max_plant_substeps = 10000\nadaptive_substeps = {}\n",
              duration, period, substeps, adaptive);
          sim::Scenario scenario;
          try {
            scenario = parse_scenario(toml, "extreme.toml");
          } catch (const InputError&) {
            continue;  // e.g. a duration that is not a multiple of the period
          }
          const analysis::ScenarioBudget budget = analysis::scenario_budget(sim::Assembly(scenario));
          // Runs that fit and are short enough for a unit test are run; the others must be
          // refused by the budget, or at least have finite figures.
          if (budget.run.fits() && budget.run.plant_substeps_max <= 2.0e6) {
            const auto config = scenario_file(dir, "extreme.toml", toml);
            const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(config.string(), dir.path() / "out", ""));
            EXPECT_TRUE(report.exit_code == 0 || report.exit_code == 1) << toml << report.text;
            ++ran;
          } else if (!budget.run.fits()) {
            const auto config = scenario_file(dir, "extreme.toml", toml);
            const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(config.string(), dir.path() / "out2", ""));
            EXPECT_EQ(report.exit_code, 2) << toml << report.text;
            ++refused;
          } else {
            EXPECT_TRUE(std::isfinite(budget.estimated_seconds_max)) << toml;
          }
        }
      }
    }
  }
  EXPECT_GT(ran, 0);
  EXPECT_GT(refused, 0);
}

TEST(RunBudgetGuarantee, CheckOfTheLongestAdmissibleScenarioScansABoundedGridAndSaysSo) {
  sim::Scenario scenario = parse_scenario("[simulation]\nduration_s = 1.0e6\n", "longest.toml");
  const auto report = analysis::assess_scenario(sim::Assembly(scenario));
  EXPECT_DOUBLE_EQ(report.scan_step_s, 0.1);  // 10^7 intervals, not 10^10
  bool noted = false;
  for (const auto& line : report.findings) noted = noted || contains(line, "scanned every 100 ms");
  EXPECT_TRUE(noted);
}

// --- 3. outputs never lose data ----------------------------------------------------------------

class EarlierRun : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = scenario_file(dir_, "short.toml", "[simulation]\nduration_s = 0.2\n");
    out_ = dir_.path() / "out";
    const testing::SimulateOutcome first = testing::simulate_all(testing::simulate_request(config_.string(), out_, ""));
    ASSERT_EQ(first.exit_code, 0) << first.text;
    earlier_ = snapshot(out_);
    ASSERT_EQ(earlier_.size(), 3u);
  }
  testing::TempDir dir_;
  std::filesystem::path config_, out_;
  std::map<std::string, std::string> earlier_;
};

TEST_F(EarlierRun, ARefusedRunLeavesTheEarlierOutputsExactlyAsTheyWere) {
  const auto refused = scenario_file(dir_, "refused.toml", "[simulation]\nduration_s = 1.0e6\n");
  EXPECT_EQ(testing::simulate_all(testing::simulate_request(refused.string(), out_, "")).exit_code, 2);
  EXPECT_EQ(testing::simulate_all(testing::simulate_request(testing::io_data("misspelt_key.toml").string(), out_, "")).exit_code, 2);
  EXPECT_EQ(snapshot(out_), earlier_);
}

TEST_F(EarlierRun, AnOutputThatCannotBeReplacedKeepsTheWholeEarlierSet) {
  // Before issue 9 the new trace.csv was renamed over the old one, the trace.mat rename
  // failed, and the new trace.csv was removed: the earlier trace was lost.
  std::filesystem::remove(out_ / "trace.mat");
  std::filesystem::create_directories(out_ / "trace.mat" / "occupied");
  earlier_ = snapshot(out_);
  const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(config_.string(), out_, ""));
  EXPECT_EQ(report.exit_code, 2);
  EXPECT_TRUE(contains(report.text, "trace.mat: it is a directory, not a regular file"))
      << report.text;
  EXPECT_EQ(snapshot(out_), earlier_);
}

TEST_F(EarlierRun, OutputsAreNeverWrittenOverFifosSocketsOrDevices) {
  std::filesystem::remove(out_ / "trace.csv");
  ASSERT_EQ(::mkfifo((out_ / "trace.csv").c_str(), 0600), 0);
  std::filesystem::remove(out_ / "summary.json");
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof address.sun_path, "%s", (out_ / "summary.json").c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  const bool have_device = ::geteuid() == 0 &&
                           (std::filesystem::remove(out_ / "trace.mat"),
                            ::mknod((out_ / "trace.mat").c_str(), S_IFCHR | 0600, makedev(1, 3)) == 0);
  const auto before = snapshot(out_);
  testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(config_.string(), out_, ""));
  EXPECT_EQ(report.exit_code, 2);
  EXPECT_TRUE(contains(report.text, "trace.csv: it is a FIFO (named pipe), not a regular file"))
      << report.text;
  std::filesystem::remove(out_ / "trace.csv");
  if (have_device) {
    report = testing::simulate_all(testing::simulate_request(config_.string(), out_, ""));
    EXPECT_TRUE(contains(report.text, "trace.mat: it is a character device")) << report.text;
    std::filesystem::remove(out_ / "trace.mat");
  }
  report = testing::simulate_all(testing::simulate_request(config_.string(), out_, ""));
  EXPECT_TRUE(contains(report.text, "summary.json: it is a socket")) << report.text;
  ::close(fd);
  EXPECT_EQ(std::filesystem::status(out_ / "summary.json").type(),
            std::filesystem::file_type::socket);
  if (!have_device) GTEST_SKIP() << "device node part skipped: mknod needs root";
  (void)before;
}

// Issue 22 item 15: a run with fewer trace files than the earlier run in the same directory
// left the earlier traces there, and `plot DIR` drew them under the new summary's title.
TEST_F(EarlierRun, ARunWithFewerTracesRemovesTheEarlierRunsTraces) {
  for (const auto& [traces, kept] :
       {std::pair{io::TraceFormat::kCsv, "trace.csv"}, std::pair{io::TraceFormat::kNone, ""},
        std::pair{io::TraceFormat::kMat, "trace.mat"}}) {
    app::SimulateRequest request = testing::simulate_request(config_.string(), out_, "pid");
    request.traces = traces;
    const testing::SimulateOutcome report = testing::simulate_as_cli(request);
    ASSERT_EQ(report.exit_code, 0) << report.text;
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(out_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    std::vector<std::string> expected{"summary.json"};
    if (*kept != '\0') expected.push_back(kept);  // sorted: summary.json first
    EXPECT_EQ(names, expected) << "after --trace " << (*kept != '\0' ? kept : "none");
  }
}

// Issue 22 item 20: an --out that is a symbolic-link loop said "cannot create directory ...:
// File exists" after the run.
TEST(OutputGuarantee, ASymbolicLinkLoopOrADanglingLinkIsNamedBeforeAnyWork) {
  testing::TempDir dir;
  const auto loop = dir.path() / "loop";
  std::filesystem::create_symlink("loop", loop);
  const auto dangling = dir.path() / "dangling";
  std::filesystem::create_symlink("nowhere", dangling);
  for (const auto& out : {loop, loop / "sub", dangling}) {
    const testing::SimulateOutcome report =
        testing::simulate_all(testing::simulate_request("", out, ""));
    EXPECT_EQ(report.exit_code, 2) << out;
    EXPECT_FALSE(report.result.has_value()) << out << ": it ran";
    const std::string what = out == dangling ? "is a symbolic link to nowhere, which does not exist"
                                             : "is a symbolic-link loop";
    EXPECT_TRUE(contains(report.text, "cannot write to --out " + out.string() + ": ")) << report.text;
    EXPECT_TRUE(contains(report.text, what)) << report.text;
    EXPECT_FALSE(contains(report.text, "File exists")) << report.text;
  }
  EXPECT_EQ(dir.entries(), 2U);
}

TEST(OutputGuarantee, OutIsCheckedBeforeAnyWork) {
  testing::TempDir dir;
  const auto fifo = dir.path() / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // A long refused scenario would be an input error; the --out error comes first.
  const auto refused = scenario_file(dir, "refused.toml", "[simulation]\nduration_s = 1.0e6\n");
  testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(refused.string(), fifo, ""));
  EXPECT_EQ(report.exit_code, 2);
  EXPECT_TRUE(contains(report.text, "cannot write to --out")) << report.text;
  EXPECT_TRUE(contains(report.text, "is a FIFO (named pipe), not a directory")) << report.text;
  write_text(dir.path() / "file", "x");
  report = testing::simulate_all(testing::simulate_request("", dir.path() / "file" / "sub", ""));
  EXPECT_TRUE(contains(report.text, "is a file, not a directory")) << report.text;
  EXPECT_EQ(read_bytes(dir.path() / "file"), "x");
}

/// A tmpfs of `bytes` mounted on a fresh directory for the test, unmounted at the end.
class SmallFileSystem {
 public:
  SmallFileSystem(const std::filesystem::path& at, std::size_t bytes) : at_(at) {
    std::filesystem::create_directories(at_);
    const std::string options = "size=" + std::to_string(bytes);
    mounted_ = ::mount("tmpfs", at_.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  ~SmallFileSystem() {
    if (mounted_) ::umount2(at_.c_str(), MNT_DETACH);
  }
  SmallFileSystem(const SmallFileSystem&) = delete;
  SmallFileSystem& operator=(const SmallFileSystem&) = delete;
  [[nodiscard]] bool mounted() const { return mounted_; }

 private:
  std::filesystem::path at_;
  bool mounted_ = false;
};

TEST(OutputGuarantee, AFullDiskGivesAClearErrorAndLeavesTheEarlierContents) {
  testing::TempDir dir;
  const SmallFileSystem disk(dir.path() / "disk", 64 * 1024);  // the 0.2 s run needs ~130 KB
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root / CAP_SYS_ADMIN)";
  const auto out = dir.path() / "disk" / "out";
  std::filesystem::create_directories(out);
  write_text(out / "trace.csv", "earlier trace\n");
  write_text(out / "summary.json", "{\"earlier\": true}\n");
  const auto before = snapshot(out);
  const auto config = scenario_file(dir, "short.toml", "[simulation]\nduration_s = 0.2\n");
  const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(config.string(), out, ""));
  EXPECT_EQ(report.exit_code, 2);
  EXPECT_TRUE(contains(report.text, "No space left on device")) << report.text;
  EXPECT_TRUE(contains(report.text, (out / "trace").string())) << report.text;
  EXPECT_EQ(snapshot(out), before);
  // A fresh --out on the full disk is not left behind either.
  const testing::SimulateOutcome fresh = testing::simulate_all(testing::simulate_request(config.string(), dir.path() / "disk" / "new" / "out", ""));
  EXPECT_EQ(fresh.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "disk" / "new"));
}

// --- the CLI as a child process: signals and a file size limit ---------------------------------

pid_t start_cli(const std::vector<std::string>& args, rlim_t file_size_limit = RLIM_INFINITY) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (file_size_limit != RLIM_INFINITY) {
      const rlimit limit{file_size_limit, file_size_limit};
      ::setrlimit(RLIMIT_FSIZE, &limit);
      ::signal(SIGXFSZ, SIG_IGN);  // writes past the limit fail with EFBIG instead
    }
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    std::vector<char*> argv;
    std::string cli = HYDROSTEER_CLI_PATH;
    argv.push_back(cli.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(cli.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

bool has_temporary(const std::filesystem::path& dir) {
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().filename().string().front() == '.') return true;
  }
  return false;
}

class SignalDuringWriting : public EarlierRun, public ::testing::WithParamInterface<int> {};

TEST_P(SignalDuringWriting, LeavesNoTemporaryAndNoPartialSet) {
  // 60 s at 1 kHz: a 26 MB trace.csv, so the signal lands while it is written.
  const auto config = scenario_file(dir_, "long.toml", "[simulation]\nduration_s = 60.0\n");
  const pid_t pid = start_cli({"simulate", "--config", config.string(), "--trace", "all", "--out", out_.string()});
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool writing = false;
  while (!writing && std::chrono::steady_clock::now() < deadline) {
    writing = has_temporary(out_);
    if (!writing) std::this_thread::sleep_for(std::chrono::microseconds(200));
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) FAIL() << "the run ended before it wrote";
  }
  ASSERT_TRUE(writing) << "no temporary appeared within 120 s";
  ::kill(pid, GetParam());
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_FALSE(has_temporary(out_));
  if (WIFSIGNALED(status)) {
    EXPECT_EQ(WTERMSIG(status), GetParam());
    EXPECT_EQ(snapshot(out_), earlier_);  // interrupted: the earlier set, byte for byte
  } else {
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    // The signal came during the renames and was held: the new set is complete.
    const auto now = snapshot(out_);
    EXPECT_EQ(now.size(), 3u);
    EXPECT_NE(now.at("trace.csv"), earlier_.at("trace.csv"));
  }
}

INSTANTIATE_TEST_SUITE_P(Io, SignalDuringWriting, ::testing::Values(SIGINT, SIGTERM));

TEST_F(EarlierRun, AFileSizeLimitGivesAClearErrorAndLeavesTheEarlierSet) {
  const pid_t pid = start_cli({"simulate", "--config", config_.string(), "--trace", "all", "--out", out_.string()},
                              64 * 1024);
  ASSERT_GT(pid, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_EQ(snapshot(out_), earlier_);
}

// --- 4. simulate warns about an infeasible reference --------------------------------------------

TEST(FeasibilityWarning, SimulateWarnsBeforeTheRunWithCheckFindingsAndStillRuns) {
  testing::TempDir dir;
  // The paper's reference, 0.1 m at 1 Hz: about 2.4 times the valve's flow (docs/cli.md).
  const auto config = scenario_file(dir, "paper_reference.toml",
                                    "[simulation]\nduration_s = 0.2\n[reference]\nkind = 'sine'\n"
                                    "amplitude_m = 0.1\nfrequency_Hz = 1.0\n");
  const auto out = dir.path() / "out";
  bool out_empty_when_warned = false;
  std::string warned;
  app::SimulateRequest request = testing::simulate_request(config.string(), out, "");
  request.warn = [&](const std::string& w) {
    if (!warned.empty()) return;  // the first: the feasibility warning, before the run
    warned = w;
    out_empty_when_warned = !std::filesystem::exists(out);
  };
  const testing::SimulateOutcome report = testing::simulate_as_cli(request);
  EXPECT_TRUE(report.exit_code == 0 || report.exit_code == 1) << report.text;
  EXPECT_TRUE(contains(warned, "warning: the reference is INFEASIBLE")) << warned;
  EXPECT_TRUE(contains(warned, "FAIL: valve utilisation")) << warned;
  EXPECT_TRUE(out_empty_when_warned);
  // Every warning of the run, the feasibility one (handed over before the run) first.
  EXPECT_EQ(report.warnings.rfind(warned, 0), 0u) << report.warnings;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["feasibility"]["feasible"], false);
  // The same findings as `check --config` (one implementation).
  sim::LoadedInputs inputs;
  const sim::Scenario loaded = load_scenario(config, &inputs);
  const auto expected = analysis::assess_scenario(sim::Assembly(loaded, inputs)).findings;
  EXPECT_EQ(j["feasibility"]["findings"].get<std::vector<std::string>>(), expected);
}

TEST(FeasibilityWarning, AFeasibleReferenceGivesNoWarning) {
  testing::TempDir dir;
  const auto config = scenario_file(dir, "short.toml", "[simulation]\nduration_s = 0.2\n");
  const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(config.string(), dir.path() / "out", ""));
  EXPECT_EQ(report.exit_code, 0);
  EXPECT_TRUE(report.warnings.empty()) << report.warnings;
}

}  // namespace
}  // namespace hydrosteer::io
