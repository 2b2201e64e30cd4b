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
  // Compared line by line so a failure names the first stale line, not two whole documents.
  std::istringstream documented(doc.substr(start, end - start));
  std::istringstream generated(parameter_markdown());
  std::string want;
  std::string have;
  int line = 0;
  while (true) {
    const bool more_generated = static_cast<bool>(std::getline(generated, want));
    const bool more_documented = static_cast<bool>(std::getline(documented, have));
    ++line;
    if (!more_generated && !more_documented) break;
    ASSERT_EQ(have, want) << "docs/configuration.md is stale at line " << line
                          << " of the parameter section; regenerate it: "
                             "scripts/update_parameter_docs.py (see docs/configuration.md)";
  }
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
