#include "hydrosteer/io/csv_reader.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/input_file.hpp"
#include "load_context.hpp"

namespace hydrosteer::io {

namespace {

struct Cell {
  std::string_view text;
  std::uint32_t column;  // 1-based character position in the line
};

void split(std::string_view line, std::vector<Cell>& cells) {
  cells.clear();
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
}

bool ignorable(std::string_view line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string_view::npos || line[first] == '#';
}

std::string_view trimmed(std::string_view line) {
  const auto first = line.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = line.find_last_not_of(" \t\r");
  return line.substr(first, last - first + 1);
}

/// A TOML table header or key/value line given where a CSV header should be.
bool looks_like_toml(std::string_view line) {
  const auto t = trimmed(line);
  if (t.size() >= 2 && t.front() == '[' && t.back() == ']') return true;
  const auto equals = t.find('=');
  return equals != std::string_view::npos && t.find(',') == std::string_view::npos;
}

constexpr std::string_view kTimeColumnNames[] = {"time_s", "time", "t_s", "t"};

}  // namespace

const std::vector<double>* CsvTable::find(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return &columns[i];
  }
  return nullptr;
}

std::size_t CsvTable::time_column() const noexcept {
  for (const auto name : kTimeColumnNames) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
  }
  return header.size();
}

CsvTable parse_csv(std::string_view text, const std::string& name) {
  require_text(text, name, "CSV file");
  CsvTable table;
  std::vector<Cell> cells;
  std::uint32_t line_number = 0;
  bool have_header = false;
  std::size_t time_index = 0;
  std::size_t position = 0;
  while (position < text.size()) {
    const std::size_t newline = text.find('\n', position);
    const std::string_view line =
        text.substr(position, newline == std::string_view::npos ? text.size() - position
                                                                : newline - position);
    position = newline == std::string_view::npos ? text.size() : newline + 1;
    ++line_number;
    if (ignorable(line)) continue;
    if (!have_header) {
      if (looks_like_toml(line)) {
        throw InputError({name, line_number}, "",
                         fmt::format("not a CSV file: this looks like TOML ('{}'); a CSV file "
                                     "starts with a header row of comma-separated column names",
                                     printable(trimmed(line))));
      }
      split(line, cells);
      if (cells.size() > kMaxCsvColumns) {
        throw InputError({name, line_number}, "",
                         fmt::format("{} columns in the header row; at most {} are read",
                                     cells.size(), kMaxCsvColumns));
      }
      for (const auto& cell : cells) {
        if (cell.text.empty()) {
          throw InputError({name, line_number, cell.column}, "",
                           "empty column name in the header row");
        }
        for (const auto& earlier : table.header) {
          if (earlier == cell.text) {
            throw InputError({name, line_number, cell.column}, "",
                             fmt::format("column '{}' appears twice in the header row",
                                         printable(cell.text)));
          }
        }
        table.header.emplace_back(cell.text);
      }
      table.columns.resize(table.header.size());
      table.header_line = line_number;
      time_index = table.time_column();
      have_header = true;
      continue;
    }
    split(line, cells);
    if (cells.size() != table.header.size()) {
      throw InputError({name, line_number}, "",
                       fmt::format("expected {} comma-separated values (one per header column), "
                                   "got {}",
                                   table.header.size(), cells.size()));
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const auto cell = cells[i].text;
      double value = 0.0;
      const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (error != std::errc{} || end != cell.data() + cell.size() || !std::isfinite(value)) {
        throw InputError({name, line_number, cells[i].column}, table.header[i],
                         fmt::format("'{}' is not a finite number", printable(cell)));
      }
      auto& column = table.columns[i];
      if (i == time_index && !column.empty() && !(value > column.back())) {
        throw InputError({name, line_number, cells[i].column}, table.header[i],
                         fmt::format("time must increase strictly from row to row: {:g} s "
                                     "follows {:g} s",
                                     value, column.back()));
      }
      column.push_back(value);
    }
    table.last_line = line_number;
    table.row_lines.push_back(line_number);
  }
  if (!have_header) throw InputError({name}, "", "empty CSV file: expected a header row");
  if (table.columns.empty() || table.columns.front().empty()) {
    throw InputError({name, line_number}, "", "no data rows after the header");
  }
  return table;
}

CsvTable read_csv(const std::filesystem::path& file) {
  return parse_csv(read_text_file(file, "CSV file", kMaxCsvFileBytes), file.string());
}

namespace {
std::vector<double> take_column(CsvTable& table, const std::string& source,
                                std::string_view column) {
  for (std::size_t i = 0; i < table.header.size(); ++i) {
    if (table.header[i] == column) return std::move(table.columns[i]);
  }
  std::vector<std::string> shown;
  for (const auto& h : table.header) shown.push_back(printable(h));
  const std::vector<std::string_view> names(shown.begin(), shown.end());
  std::string message = fmt::format("no column '{}'", printable(column));
  if (const auto near = detail::closest(column, names); !near.empty()) {
    message += fmt::format("; did you mean '{}'?", near);
  }
  throw InputError({source, table.header_line}, "", message + " columns: " + detail::join(names));
}
}  // namespace

std::vector<double> read_csv_column(const std::filesystem::path& file, std::string_view column) {
  CsvTable table = read_csv(file);
  return take_column(table, file.string(), column);
}

std::vector<double> profile_column(CsvTable table, const std::string& source,
                                   std::string_view column, double sample_period_s,
                                   double required_span_s, std::string_view period_key,
                                   std::string_view span_key) {
  constexpr double kRelativeTolerance = 1.0e-6;
  const std::size_t time_index = table.time_column();
  if (time_index < table.header.size()) {
    const auto& times = table.columns[time_index];
    const std::string& time_name = table.header[time_index];
    if (std::abs(times.front()) > kRelativeTolerance * sample_period_s) {
      throw InputError({source, table.header_line}, time_name,
                       fmt::format("the profile is read on the grid t_i = i * {} from 0 s; the "
                                   "time column starts at {:g} s",
                                   period_key, times.front()));
    }
    for (std::size_t i = 1; i < times.size(); ++i) {
      const double expected = static_cast<double>(i) * sample_period_s;
      if (std::abs(times[i] - expected) > kRelativeTolerance * sample_period_s) {
        const std::uint32_t line = i < table.row_lines.size() ? table.row_lines[i] : 0;
        throw InputError({source, line}, time_name,
                         fmt::format("sample {} is at {:g} s, but {} = {:g} s puts it at {:g} s: "
                                     "set {} to the file's sample spacing ({:g} s here)",
                                     i, times[i], period_key, sample_period_s, expected,
                                     period_key, times[i] - times[i - 1]));
      }
    }
  }
  std::vector<double> values = take_column(table, source, column);
  const double span = static_cast<double>(values.size() - 1) * sample_period_s;
  if (span < required_span_s * (1.0 - kRelativeTolerance)) {
    throw InputError({source, table.last_line}, std::string(column),
                     fmt::format("{} samples every {:g} s cover {:g} s, shorter than the run "
                                 "({} = {:g} s): add samples up to {:g} s or shorten {}",
                                 values.size(), sample_period_s, span, span_key, required_span_s,
                                 required_span_s, span_key));
  }
  return values;
}

std::vector<double> read_csv_profile(const std::filesystem::path& file, std::string_view column,
                                     double sample_period_s, double required_span_s,
                                     std::string_view period_key, std::string_view span_key) {
  return profile_column(read_csv(file), file.string(), column, sample_period_s, required_span_s,
                        period_key, span_key);
}

}  // namespace hydrosteer::io
