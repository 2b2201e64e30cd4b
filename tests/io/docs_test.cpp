// docs/configuration.md carries the parameter tables exactly as `hydrosteer params --markdown`
// prints them, so the documentation cannot drift from the Describe<> tables.
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "hydrosteer/analysis/metrics.hpp"
#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/io/parameter_docs.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

std::string read_all(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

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

// The controller types live in control::ControllerConfig (controller_type_names()). Every list
// of them a reader sees (README, docs, the shipped scenarios' generated comment, headers and
// sources: "a, b, c", "a|b|c", "`a`, `b` or `c`") names all of them in that order: a run of four
// or more type names, or of three starting with the first type, is such a list. (Three names
// from "pid" on are the paper's controllers, a subset on purpose.)
TEST(ConfigurationDocs, EveryListOfControllerTypesIsTheOneList) {
  const auto names = control::controller_type_names();
  std::string alternatives;
  for (const auto name : names) {
    if (!alternatives.empty()) alternatives += '|';
    alternatives += name;
  }
  std::string token = "[`'\"]?\\b(?:";
  token += alternatives;
  token += ")\\b[`'\"]?";
  const std::string separator = "(?:, or |, and |, | or | and |\\||/)";
  const std::regex run(token + "(?:" + separator + token + ")+");
  const std::regex one("(?:" + alternatives + ")");
  const std::vector<std::string> full(names.begin(), names.end());

  const auto root = testing::source_dir();
  std::vector<std::filesystem::path> files{root / "README.md"};
  for (const char* folder : {"docs", "scenarios", "include", "src", "apps"}) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root / folder)) {
      const auto ext = entry.path().extension();
      if (ext == ".md" || ext == ".toml" || ext == ".hpp" || ext == ".cpp" || ext == ".py") {
        files.push_back(entry.path());
      }
    }
  }
  int lists = 0;
  for (const auto& file : files) {
    const auto lines = lines_of(read_all(file));
    for (std::size_t n = 0; n < lines.size(); ++n) {
      const std::string& line = lines[n];
      for (std::sregex_iterator m(line.begin(), line.end(), run), end; m != end; ++m) {
        std::vector<std::string> listed;
        const std::string text = m->str();
        for (std::sregex_iterator t(text.begin(), text.end(), one); t != end; ++t) {
          listed.push_back(t->str());
        }
        if (listed.size() < 3 || (listed.size() == 3 && listed.front() != full.front())) continue;
        ++lists;
        EXPECT_EQ(listed, full) << file << ":" << n + 1 << ": " << line;
      }
    }
  }
  EXPECT_GE(lists, 12);  // the 8 shipped scenarios' comments and the docs' lists at least
}

// The metric lists of docs/campaigns.md (stored columns, with units) and docs/python.md (the
// metrics dicts) are Describe<analysis::TrackingMetrics>'s rows.
TEST(ConfigurationDocs, MetricListsAreTheTrackingMetricsRows) {
  std::vector<std::pair<std::string, std::string>> stored;
  std::vector<std::string> all;
  for_each_field<analysis::TrackingMetrics>([&](const auto& row) {
    all.emplace_back(row.key);
    if (row.role == MeasureRole::kMetric) stored.emplace_back(row.key, row.unit);
  });

  const std::string campaigns = read_all(testing::source_dir() / "docs" / "campaigns.md");
  const auto begin = campaigns.find("The stored metrics");
  ASSERT_NE(begin, std::string::npos);
  const std::string paragraph = campaigns.substr(begin, campaigns.find("\n\n", begin) - begin);
  const std::regex with_unit("`(\\w+)`\\s+\\(([^)]*)\\)");
  std::vector<std::pair<std::string, std::string>> documented;
  for (std::sregex_iterator m(paragraph.begin(), paragraph.end(), with_unit), end; m != end; ++m) {
    documented.emplace_back((*m)[1].str(), (*m)[2].str());
  }
  EXPECT_EQ(documented, stored) << paragraph;

  const std::string python = read_all(testing::source_dir() / "docs" / "python.md");
  const auto row = python.find("| `metrics`, `metrics_after_transient` |");
  ASSERT_NE(row, std::string::npos);
  const auto from = python.find("knows", row);
  const std::string listed_text = python.substr(from, python.find(';', from) - from);
  const std::regex key("`(\\w+)`");
  std::vector<std::string> listed;
  for (std::sregex_iterator m(listed_text.begin(), listed_text.end(), key), end; m != end; ++m) {
    listed.push_back((*m)[1].str());
  }
  EXPECT_EQ(listed, all) << listed_text;
}

}  // namespace
}  // namespace hydrosteer::io
