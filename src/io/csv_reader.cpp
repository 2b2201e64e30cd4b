#include "hydrosteer/io/csv_reader.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "load_context.hpp"

namespace hydrosteer::io {

namespace {

struct Cell {
  std::string_view text;
  std::uint32_t column;  // 1-based character position in the line
};

std::vector<Cell> split(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::string_view cell = line.substr(start, comma == std::string_view::npos ? line.size() - start
                                                                              : comma - start);
    std::size_t offset = start;
    while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) {
      cell.remove_prefix(1);
      ++offset;
    }
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r')) {
      cell.remove_suffix(1);
    }
    if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') {
      cell = cell.substr(1, cell.size() - 2);
      ++offset;
    }
    cells.push_back({cell, static_cast<std::uint32_t>(offset + 1)});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

bool ignorable(std::string_view line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string_view::npos || line[first] == '#';
}

}  // namespace

const std::vector<double>* CsvTable::find(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return &columns[i];
  }
  return nullptr;
}

CsvTable read_csv(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    throw InputError({name}, "", "cannot read CSV file: no such file");
  }
  if (std::filesystem::is_directory(file, ec)) {
    throw InputError({name}, "", "cannot read CSV file: it is a directory");
  }
  std::ifstream in(file);
  if (!in) throw InputError({name}, "", "cannot read CSV file: permission denied or unreadable");

  CsvTable table;
  std::string line;
  std::uint32_t line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (ignorable(line)) continue;
    const auto cells = split(line);
    if (!have_header) {
      for (const auto& cell : cells) {
        if (cell.text.empty()) {
          throw InputError({name, line_number, cell.column}, "",
                           "empty column name in the header row");
        }
        table.header.emplace_back(cell.text);
      }
      table.columns.resize(table.header.size());
      table.header_line = line_number;
      have_header = true;
      continue;
    }
    if (cells.size() != table.header.size()) {
      throw InputError({name, line_number}, "",
                       fmt::format("expected {} comma-separated values (one per header column), "
                                   "got {}",
                                   table.header.size(), cells.size()));
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const auto text = cells[i].text;
      double value = 0.0;
      const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (error != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) {
        throw InputError({name, line_number, cells[i].column}, table.header[i],
                         fmt::format("'{}' is not a finite number", text));
      }
      table.columns[i].push_back(value);
    }
  }
  if (in.bad()) throw InputError({name, line_number}, "", "read error");
  if (!have_header) throw InputError({name}, "", "empty CSV file: expected a header row");
  if (table.columns.empty() || table.columns.front().empty()) {
    throw InputError({name, line_number}, "", "no data rows after the header");
  }
  return table;
}

std::vector<double> read_csv_column(const std::filesystem::path& file, std::string_view column) {
  CsvTable table = read_csv(file);
  for (std::size_t i = 0; i < table.header.size(); ++i) {
    if (table.header[i] == column) return std::move(table.columns[i]);
  }
  const std::vector<std::string_view> names(table.header.begin(), table.header.end());
  std::string message = fmt::format("no column '{}'", column);
  if (const auto near = detail::closest(column, names); !near.empty()) {
    message += fmt::format("; did you mean '{}'?", near);
  }
  throw InputError({file.string(), table.header_line}, "", message + " columns: " + detail::join(names));
}

}  // namespace hydrosteer::io
