#pragma once
// Shared by the identification tests: the rig A data and rig file, logs cut from it.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io_test_support.hpp"

namespace hydrosteer::testing {

inline std::filesystem::path rig_a_file() { return source_dir() / "rigs" / "hopsan_rigA.toml"; }
inline std::filesystem::path rig_a_log(const std::string& which) {
  return source_dir() / "tests" / "identify" / "data" / ("rigA_" + which + ".csv");
}

/// The lines of a text file.
inline std::vector<std::string> read_lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// Writes `lines` to `file` (each followed by a line break).
inline std::filesystem::path write_lines(const std::filesystem::path& file,
                                         const std::vector<std::string>& lines) {
  std::ofstream out(file);
  for (const auto& line : lines) out << line << '\n';
  return file;
}

/// The comma-separated cells of a line, and a line from cells.
inline std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}
inline std::string line_of(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + cells[i];
  return line;
}

}  // namespace hydrosteer::testing
