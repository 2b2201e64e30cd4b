// CSV input: columns by header name, comments and blank lines skipped, errors with file:line.
#include "hydrosteer/io/csv_reader.hpp"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <fstream>
#include <iomanip>

#include <gtest/gtest.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/input_file.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

std::filesystem::path write(const testing::TempDir& dir, const std::string& text) {
  const auto file = dir.path() / "input.csv";
  std::ofstream(file) << text;
  return file;
}

std::string error_of(const std::filesystem::path& file, std::string_view column = "b") {
  try {
    (void)read_csv_column(file, column);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(CsvReader, ReadsAColumnByNameSkippingCommentsAndBlankLines) {
  testing::TempDir dir;
  const auto file = write(dir, "# comment\n a , b\n1, 2.5\n\n3,-4e-3\r\n");
  EXPECT_EQ(read_csv_column(file, "b"), (std::vector<double>{2.5, -4e-3}));
  EXPECT_EQ(read_csv(file).header_line, 2u);
}

TEST(CsvReader, ErrorsNameFileLineAndWhatIsWrong) {
  testing::TempDir dir;
  const std::string name = (dir.path() / "input.csv").string();
  EXPECT_EQ(error_of(write(dir, "a,b\n1,2\n3\n")),
            name + ":3: expected 2 comma-separated values (one per header column), got 1");
  EXPECT_EQ(error_of(write(dir, "a,b\n1,2\n3,x1\n")), name + ":3:3: b: 'x1' is not a finite number");
  EXPECT_EQ(error_of(write(dir, "a,b\n1,nan\n")), name + ":2:3: b: 'nan' is not a finite number");
  EXPECT_EQ(error_of(write(dir, "a,b\n")), name + ":1: no data rows after the header");
  EXPECT_EQ(error_of(write(dir, "")), name + ": empty CSV file: expected a header row");
  EXPECT_EQ(error_of(write(dir, "a,bb\n1,2\n"), "bc"),
            name + ":1: no column 'bc'; did you mean 'bb'? columns: a, bb");
  EXPECT_EQ(error_of(dir.path() / "missing.csv"),
            (dir.path() / "missing.csv").string() + ": cannot read CSV file: no such file");
}

// --- issue 9: inputs that are not what they claim, never end, or do not fit the run --------

std::filesystem::path write_bytes(const testing::TempDir& dir, std::string_view bytes,
                                  const char* name = "input.csv") {
  const auto file = dir.path() / name;
  std::ofstream(file, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return file;
}

TEST(CsvReader, TimeColumnMustIncreaseStrictly) {
  testing::TempDir dir;
  const std::string name = (dir.path() / "input.csv").string();
  EXPECT_EQ(error_of(write(dir, "time_s,b\n0,1\n0.002,2\n0.001,3\n")),
            name + ":4:1: time_s: time must increase strictly from row to row: 0.001 s follows "
                   "0.002 s");
  EXPECT_EQ(error_of(write(dir, "time_s,b\n0,1\n0,2\n")),
            name + ":3:1: time_s: time must increase strictly from row to row: 0 s follows 0 s");
  EXPECT_EQ(error_of(write(dir, "b,time_s\n1,0\n2,inf\n")),
            name + ":3:3: time_s: 'inf' is not a finite number");
  // Another column may go anywhere.
  EXPECT_EQ(read_csv_column(write(dir, "time_s,b\n0,3\n1,-2\n"), "b"), (std::vector<double>{3, -2}));
}

TEST(CsvReader, BinaryAndMislabelledContentIsNamedNotEchoed) {
  testing::TempDir dir;
  const auto has = [](const std::string& text, std::string_view part) {
    return text.find(part) != std::string::npos;
  };
  using namespace std::string_literals;
  std::string e = error_of(write_bytes(dir, "\xFF\xFEt\0i\0m\0e\0"s));
  EXPECT_TRUE(has(e, "UTF-16 text")) << e;
  e = error_of(write_bytes(dir, "t\0i\0m\0e\0_\0s\0,\0b\0\n\0"s));
  EXPECT_TRUE(has(e, "UTF-16 text")) << e;
  e = error_of(write_bytes(dir, "a,b\n1,2\n3,\0\0\x01\x02"s));
  EXPECT_TRUE(has(e, "binary data (a NUL byte")) << e;
  EXPECT_TRUE(has(e, ":3:3:")) << e;
  e = error_of(write_bytes(dir, "\x7F" "ELF\x02\x01\x01"s));
  EXPECT_TRUE(has(e, "ELF executable")) << e;
  e = error_of(write_bytes(dir, "a,b\n1,\xC3\x28\n"s));
  EXPECT_TRUE(has(e, "not UTF-8 text (byte 0xC3)")) << e;
  e = error_of(write(dir, "[simulation]\nduration_s = 1.0\n"));
  EXPECT_TRUE(has(e, "not a CSV file: this looks like TOML ('[simulation]')")) << e;
  // A cell with a control character is quoted escaped, never raw.
  e = error_of(write_bytes(dir, "a,b\n1,2\xE2\x80\xAE" "x\n"s));
  EXPECT_TRUE(has(e, "'2\\xE2\\x80\\xAEx' is not a finite number")) << e;
  for (const char ch : e) EXPECT_TRUE(ch >= 0x20 && ch < 0x7F) << e;
}

TEST(CsvReader, InputThatNeverEndsIsRefusedBeforeReading) {
  testing::TempDir dir;
  const auto has = [](const std::string& text, std::string_view part) {
    return text.find(part) != std::string::npos;
  };
  std::string e = error_of("/dev/zero");
  EXPECT_TRUE(has(e, "/dev/zero: cannot read CSV file: it is a character device")) << e;
  e = error_of("/dev/urandom");
  EXPECT_TRUE(has(e, "character device")) << e;
  const auto fifo = dir.path() / "pipe.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  e = error_of(fifo);  // would block forever (no writer) if it were opened for reading
  EXPECT_TRUE(has(e, "it is a FIFO")) << e;
  e = error_of(dir.path());
  EXPECT_TRUE(has(e, "it is a directory")) << e;
  // A sparse file of 1 GiB, NUL bytes after a comment and a header: refused as binary at its
  // third line, after one 64 KiB block, never read whole.
  const auto huge = dir.path() / "huge.csv";
  std::ofstream(huge) << "# " << std::string(398, '-') << "\na,b\n";
  std::filesystem::resize_file(huge, std::uintmax_t{1} << 30);
  e = error_of(huge);
  EXPECT_TRUE(has(e, "huge.csv:3:1: not a CSV file: binary data (a NUL byte at byte offset 405)"))
      << e;
  // One endless line (no line break) is refused once it passes the line limit.
  const auto endless = dir.path() / "endless.csv";
  std::ofstream(endless) << std::string(kMaxTextLineBytes + 10, '1');
  e = error_of(endless);
  EXPECT_TRUE(has(e, "endless.csv:1: not a CSV file: a line longer than 1 MiB")) << e;
  // A unix socket.
  const auto socket_path = dir.path() / "s.csv";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof address.sun_path, "%s", socket_path.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  e = error_of(socket_path);
  ::close(fd);
  EXPECT_TRUE(has(e, "cannot read CSV file")) << e;
}

// --- issue 22 item 22: a CSV is a stream; memory, not the file's size, is what is bounded ------

TEST(CsvStream, AFileLargerThanTheFormer64MiBCapIsReadWhole) {
  testing::TempDir dir;
  const auto file = dir.path() / "long.csv";
  constexpr int kRows = 5'000'000;  // about 70 MB: beyond the 64 MiB the reader used to refuse
  {
    std::ofstream out(file);
    out << "# a long log\ntime_s,a,b\n";
    // Rows of one length (as a logger writes them), so the first rows tell the file's length.
    for (int i = 0; i < kRows; ++i) {
      out << std::setw(7) << std::setfill('0') << i << ',' << (i % 7) << ".5," << -(i % 3) << '\n';
    }
  }
  ASSERT_GT(std::filesystem::file_size(file), std::uintmax_t{64} << 20);
  CsvReadOptions options;
  options.columns = {"b"};  // the time column is kept with it
  const CsvTable table = read_csv(file, options);
  ASSERT_EQ(table.header, (std::vector<std::string>{"time_s", "b"}));
  ASSERT_EQ(table.columns[0].size(), static_cast<std::size_t>(kRows));
  EXPECT_EQ(table.columns[0].back(), kRows - 1.0);
  EXPECT_EQ(table.columns[1][kRows - 1], -((kRows - 1) % 3) + 0.0);
  EXPECT_EQ(table.row_lines.back(), static_cast<std::uint32_t>(kRows + 2));
  // Reserved once from the file's size: not a doubling's slack.
  EXPECT_LT(static_cast<double>(table.columns[0].capacity()), 1.03 * kRows);
}

TEST(CsvStream, MemoryBudgetRefusesFromTheFileSizeBeforeReadingItAll) {
  testing::TempDir dir;
  const auto file = dir.path() / "log.csv";
  {
    std::ofstream out(file);
    out << "t_s,x\n";
    for (int i = 0; i < 100'000; ++i) out << i * 1e-3 << ",0.25\n";
  }
  CsvReadOptions options;
  options.max_bytes = 200'000.0;  // 100 000 rows x 2 columns need 2 MB
  try {
    (void)read_csv(file, options);
    FAIL() << "a table beyond its memory budget was read";
  } catch (const InputError& e) {
    const std::string what = e.what();
    // Refused at data row 1024 (line 1025), from the size: about 100 000 rows.
    EXPECT_NE(what.find("log.csv:1025: keeping 2 column(s) of "), std::string::npos) << what;
    EXPECT_NE(what.find("rows for the file's size needs 2."), std::string::npos) << what;
    EXPECT_NE(what.find("more than the budget of 195 KiB"), std::string::npos) << what;
  }
  // The same budget reached by the rows themselves (text: no size to estimate from).
  std::string text = "t_s,x\n";
  for (int i = 0; i < 20'000; ++i) text += std::to_string(i) + ",1\n";
  try {
    (void)parse_csv(text, "text.csv", options);
    FAIL() << "a table beyond its memory budget was parsed";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("keeping 2 column(s) of"), std::string::npos) << what;
  }
  options.max_bytes = 3.0e6;
  EXPECT_EQ(read_csv(file, options).columns[1].size(), 100'000u);
}

TEST(CsvStream, KeepsOnlyTheNamedColumnsAndChecksTheNamedTimeColumn) {
  testing::TempDir dir;
  const std::string name = (dir.path() / "input.csv").string();
  CsvReadOptions options;
  options.columns = {"p"};
  options.time_column = "clock";
  // A column not kept is not parsed (a log may carry text columns beside the numbers).
  const CsvTable table = read_csv(write(dir, "clock,status,p\n0,ok,1\n0.5,late,2\n"), options);
  EXPECT_EQ(table.header, (std::vector<std::string>{"clock", "p"}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{1, 2}));
  const auto message = [&](const std::string& text) {
    try {
      (void)read_csv(write(dir, text), options);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("clock,p\n0,1\n0,2\n"),
            name + ":3:1: clock: time must increase strictly from row to row: 0 s follows 0 s");
  EXPECT_EQ(message("clock,p\n0,1\n1,\n"),
            name + ":3:3: p: empty cell: every row needs a finite number in every column");
  EXPECT_EQ(message("time,p\n0,1\n"), name + ":1: no column 'clock' columns: time, p");
  EXPECT_EQ(message("clock,q\n0,1\n"),
            name + ":1: no column 'p'; did you mean 'q'? columns: clock, q");
}

TEST(CsvReader, ProfileMustCoverTheRunOnItsDeclaredGrid) {
  testing::TempDir dir;
  const auto file = write(dir, "time_s,b\n0,1\n0.001,2\n0.002,3\n");
  const std::string name = file.string();
  const auto profile = [&](double period, double span) {
    try {
      (void)read_csv_profile(file, "b", period, span, "reference.sample_period_s",
                             "simulation.duration_s");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(profile(1e-3, 0.002), "no error");
  EXPECT_EQ(profile(1e-3, 0.003),
            name + ":4: b: 3 samples every 0.001 s cover 0.002 s, shorter than the run "
                   "(simulation.duration_s = 0.003 s): add samples up to 0.003 s or shorten "
                   "simulation.duration_s");
  EXPECT_EQ(profile(2e-3, 0.002),
            name + ":3: time_s: sample 1 is at 0.001 s, but reference.sample_period_s = 0.002 s "
                   "puts it at 0.002 s: set reference.sample_period_s to the file's sample "
                   "spacing (0.001 s here)");
}

TEST(CsvReader, ScenarioWithAShortCsvIsRefusedAtLoad) {
  testing::TempDir dir;
  std::filesystem::copy_file(testing::io_data("reference.csv"), dir.path() / "reference.csv");
  const auto scenario = dir.path() / "s.toml";
  std::ofstream(scenario) << "[simulation]\nduration_s = 0.3\n[reference]\nkind = 'csv'\n"
                             "path = 'reference.csv'\ncolumn = 'position_m'\n";
  try {
    (void)load_scenario(scenario);
    FAIL() << "a 0.2 s profile was accepted for a 0.3 s run";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("s.toml:5:1: reference.path:"), std::string::npos) << what;
    EXPECT_NE(what.find("cover 0.2 s, shorter than the run (simulation.duration_s = 0.3 s)"),
              std::string::npos)
        << what;
  }
}

TEST(ScenarioFile, NonRegularOrBinaryScenarioFilesAreRefused) {
  testing::TempDir dir;
  const auto message = [](const std::filesystem::path& file) {
    try {
      (void)load_scenario(file);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("/dev/zero").find("character device"), std::string::npos);
  const auto fifo = dir.path() / "pipe.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(message(fifo).find("it is a FIFO"), std::string::npos);
  using namespace std::string_literals;
  const auto utf16 = write_bytes(dir, "\xFF\xFE[\0s\0i\0m\0"s, "u16.toml");
  EXPECT_EQ(message(utf16),
            utf16.string() + ": not a scenario file: this is UTF-16 text (byte-order mark); save "
                             "it as UTF-8");
  const auto big = dir.path() / "big.toml";
  std::ofstream(big) << "#";
  std::filesystem::resize_file(big, kMaxScenarioFileBytes + 1);
  EXPECT_NE(message(big).find("scenario file is too large"), std::string::npos) << message(big);
}

}  // namespace
}  // namespace hydrosteer::io
