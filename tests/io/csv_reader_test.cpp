// CSV input: columns by header name, comments and blank lines skipped, errors with file:line.
#include "hydrosteer/io/csv_reader.hpp"

#include <fstream>

#include <gtest/gtest.h>

#include "hydrosteer/io/error.hpp"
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

}  // namespace
}  // namespace hydrosteer::io
