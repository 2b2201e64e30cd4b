// docs/configuration.md carries the parameter tables exactly as `hydrosteer params --markdown`
// prints them, so the documentation cannot drift from the Describe<> tables.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "hydrosteer/io/parameter_docs.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

TEST(ConfigurationDocs, ParameterSectionEqualsTheGeneratedTables) {
  const auto file = testing::source_dir() / "docs" / "configuration.md";
  std::ifstream in(file);
  ASSERT_TRUE(in) << file;
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const auto begin = doc.find(kParametersBeginMarker);
  const auto end = doc.find(kParametersEndMarker);
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  // The marker line, a blank line, then the generated text up to the end marker.
  const auto start = begin + kParametersBeginMarker.size() + 2;
  ASSERT_LE(start, end);
  EXPECT_EQ(doc.substr(start, end - start), parameter_markdown())
      << "regenerate: build/bin/hydrosteer params --markdown (see docs/configuration.md)";
}

TEST(ConfigurationDocs, EveryKeyHasAUnitAndADoc) {
  const std::string markdown = parameter_markdown();
  std::istringstream lines(markdown);
  std::string line;
  int rows = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    ++rows;
    // | `key` | unit | default | admissible | doc |: no empty cell
    EXPECT_EQ(line.find("|  |"), std::string::npos) << line;
    EXPECT_EQ(line.find("| |"), std::string::npos) << line;
  }
  EXPECT_GT(rows, 50);
}

}  // namespace
}  // namespace hydrosteer::io
