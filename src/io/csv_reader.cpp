#include "hydrosteer/io/csv_reader.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/input_file.hpp"
#include "hydrosteer/analysis/preflight.hpp"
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

namespace {

std::string missing_column_message(std::string_view column,
                                   const std::vector<std::string>& header) {
  std::vector<std::string> shown;
  for (const auto& h : header) shown.push_back(printable(h));
  const std::vector<std::string_view> names(shown.begin(), shown.end());
  std::string message = fmt::format("no column '{}'", printable(column));
  if (const auto near = detail::closest(column, names); !near.empty()) {
    message += fmt::format("; did you mean '{}'?", near);
  }
  return message + " columns: " + detail::join(names);
}

/// Builds a CsvTable from lines handed over one at a time (from a text or a stream), keeping
/// the columns asked for and counting their memory against the budget.
class CsvBuilder {
 public:
  CsvBuilder(std::string source, const CsvReadOptions& options, std::uintmax_t file_bytes)
      : source_(std::move(source)),
        options_(options),
        file_bytes_(file_bytes),
        max_bytes_(options.max_bytes > 0.0 ? options.max_bytes : analysis::trace_memory_budget_bytes()) {}

  void line(std::string_view line, std::uint32_t number, std::uintmax_t consumed) {
    last_line_number_ = number;
    if (ignorable(line)) return;
    if (!have_header_) {
      header(line, number);
      header_consumed_ = consumed;
      return;
    }
    row(line, number, consumed);
  }

  CsvTable finish() {
    if (!have_header_) throw InputError({source_}, "", "empty CSV file: expected a header row");
    if (table_.columns.empty() || table_.row_lines.empty()) {
      throw InputError({source_, last_line_number_}, "", "no data rows after the header");
    }
    return std::move(table_);
  }

 private:
  void header(std::string_view line, std::uint32_t number) {
    if (looks_like_toml(line)) {
      throw InputError({source_, number}, "",
                       fmt::format("not a CSV file: this looks like TOML ('{}'); a CSV file "
                                   "starts with a header row of comma-separated column names",
                                   printable(trimmed(line))));
    }
    split(line, cells_);
    if (cells_.size() > kMaxCsvColumns) {
      throw InputError({source_, number}, "",
                       fmt::format("{} columns in the header row; at most {} are read",
                                   cells_.size(), kMaxCsvColumns));
    }
    std::vector<std::string> names;
    for (const auto& cell : cells_) {
      if (cell.text.empty()) {
        throw InputError({source_, number, cell.column}, "", "empty column name in the header row");
      }
      for (const auto& earlier : names) {
        if (earlier == cell.text) {
          throw InputError({source_, number, cell.column}, "",
                           fmt::format("column '{}' appears twice in the header row",
                                       printable(cell.text)));
        }
      }
      names.emplace_back(cell.text);
    }
    for (const auto& wanted : options_.columns) {
      bool present = false;
      for (const auto& name : names) present = present || name == wanted;
      if (!present) throw InputError({source_, number}, "", missing_column_message(wanted, names));
    }
    if (!options_.time_column.empty()) {
      bool present = false;
      for (const auto& name : names) present = present || name == options_.time_column;
      if (!present) {
        throw InputError({source_, number}, "", missing_column_message(options_.time_column, names));
      }
    }
    time_index_ = names.size();
    if (!options_.time_column.empty()) {
      for (std::size_t i = 0; i < names.size(); ++i) {
        if (names[i] == options_.time_column) time_index_ = i;
      }
    } else {
      for (const auto candidate : kTimeColumnNames) {
        for (std::size_t i = 0; i < names.size() && time_index_ == names.size(); ++i) {
          if (names[i] == candidate) time_index_ = i;
        }
      }
    }
    slot_.assign(names.size(), kNotKept);
    for (std::size_t i = 0; i < names.size(); ++i) {
      bool keep = options_.columns.empty() || i == time_index_;
      for (const auto& wanted : options_.columns) keep = keep || names[i] == wanted;
      if (keep) {
        slot_[i] = table_.header.size();
        table_.header.push_back(names[i]);
      }
    }
    names_ = std::move(names);
    table_.columns.resize(table_.header.size());
    table_.header_line = number;
    row_bytes_ = csv_table_bytes(1.0, static_cast<double>(table_.header.size())) +
                 options_.derived_bytes_per_row;
    have_header_ = true;
  }

  void row(std::string_view line, std::uint32_t number, std::uintmax_t consumed) {
    split(line, cells_);
    if (cells_.size() != names_.size()) {
      throw InputError({source_, number}, "",
                       fmt::format("expected {} comma-separated values (one per header column), "
                                   "got {}",
                                   names_.size(), cells_.size()));
    }
    const double rows = static_cast<double>(table_.row_lines.size()) + 1.0;
    if (rows * row_bytes_ > max_bytes_) throw over_budget(number, rows, "by this row");
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      const auto cell = cells_[i].text;
      if (slot_[i] == kNotKept && i != time_index_) continue;
      if (cell.empty()) {
        throw InputError({source_, number, cells_[i].column}, names_[i],
                         "empty cell: every row needs a finite number in every column");
      }
      double value = 0.0;
      const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (error != std::errc{} || end != cell.data() + cell.size() || !std::isfinite(value)) {
        throw InputError({source_, number, cells_[i].column}, names_[i],
                         fmt::format("'{}' is not a finite number", printable(cell)));
      }
      if (i == time_index_) {
        if (have_time_ && !(value > last_time_)) {
          throw InputError({source_, number, cells_[i].column}, names_[i],
                           fmt::format("time must increase strictly from row to row: {:g} s "
                                       "follows {:g} s",
                                       value, last_time_));
        }
        last_time_ = value;
        have_time_ = true;
      }
      if (slot_[i] != kNotKept) table_.columns[slot_[i]].push_back(value);
    }
    table_.last_line = number;
    table_.row_lines.push_back(number);
    if (table_.row_lines.size() == kRowsToEstimate) reserve_from_file_size(number, consumed);
  }

  /// Once kRowsToEstimate rows show how long a row is, the file's size tells about how many
  /// rows follow: reserve them (one allocation instead of doublings that would briefly hold
  /// three times the data), or refuse now if they cannot fit the budget.
  void reserve_from_file_size(std::uint32_t number, std::uintmax_t consumed) {
    if (file_bytes_ == 0 || consumed <= header_consumed_) return;
    const double bytes_per_row =
        static_cast<double>(consumed - header_consumed_) / static_cast<double>(kRowsToEstimate);
    const double expected_rows =
        static_cast<double>(file_bytes_ - header_consumed_) / bytes_per_row;
    // The estimate is the first rows' length: later rows of another length (a sign, more
    // digits) put it a few per cent off (rig A's valid log: 20 420 rows for 20 001). Only a
    // file clearly beyond the budget is refused now; one near it is read, and refused at the
    // row that reaches the budget if one does.
    constexpr double kEstimateMargin = 1.1;
    if (expected_rows * row_bytes_ > kEstimateMargin * max_bytes_) {
      throw over_budget(number, expected_rows, "for the file's size");
    }
    const auto rows = static_cast<std::size_t>(
        std::min(expected_rows * 1.01 + 16.0, std::floor(max_bytes_ / row_bytes_) + 1.0));
    for (auto& column : table_.columns) column.reserve(rows);
    table_.row_lines.reserve(rows);
  }

  InputError over_budget(std::uint32_t number, double rows, std::string_view when) const {
    const double kept = csv_table_bytes(1.0, static_cast<double>(table_.header.size()));
    const std::string derived =
        options_.derived_bytes_per_row > 0.0
            ? fmt::format(" ({:.0f} bytes a row for the values kept and {:.0f} for {})", kept,
                          options_.derived_bytes_per_row, options_.derived)
            : "";
    return InputError(
        {source_, number}, "",
        fmt::format("keeping {} column(s) of {:.0f} rows {} needs {} of memory{}, more than the "
                    "budget of {} (min(2 GiB, half the physical memory)): at most {:.0f} rows "
                    "fit; read fewer columns or split the file",
                    table_.header.size(), rows, when, sim::describe_bytes(rows * row_bytes_),
                    derived, sim::describe_bytes(max_bytes_), std::floor(max_bytes_ / row_bytes_)));
  }

  static constexpr std::size_t kNotKept = static_cast<std::size_t>(-1);
  static constexpr std::size_t kRowsToEstimate = 1024;

  std::string source_;
  const CsvReadOptions& options_;
  std::uintmax_t file_bytes_;
  double max_bytes_;
  CsvTable table_;
  std::vector<std::string> names_;  // every column of the header
  std::vector<std::size_t> slot_;   // names_[i] -> its index in table_.columns, or kNotKept
  std::vector<Cell> cells_;
  std::size_t time_index_ = 0;      // in names_; names_.size(): no time column
  double row_bytes_ = 0.0;
  double last_time_ = 0.0;
  bool have_time_ = false;
  bool have_header_ = false;
  std::uint32_t last_line_number_ = 0;
  std::uintmax_t header_consumed_ = 0;
};

}  // namespace

CsvTable parse_csv(std::string_view text, const std::string& name, const CsvReadOptions& options) {
  require_text(text, name, "CSV file");
  CsvBuilder builder(name, options, text.size());
  std::uint32_t line_number = 0;
  std::size_t position = 0;
  while (position < text.size()) {
    const std::size_t newline = text.find('\n', position);
    const std::string_view line =
        text.substr(position, newline == std::string_view::npos ? text.size() - position
                                                                : newline - position);
    position = newline == std::string_view::npos ? text.size() : newline + 1;
    builder.line(line, ++line_number, position);
  }
  return builder.finish();
}

CsvTable read_csv(const std::filesystem::path& file, const CsvReadOptions& options) {
  TextLineReader reader(file, "CSV file");
  CsvBuilder builder(file.string(), options, reader.file_bytes());
  std::string_view line;
  while (reader.next(line)) builder.line(line, reader.line_number(), reader.bytes_consumed());
  return builder.finish();
}

namespace {
std::vector<double> take_column(CsvTable& table, const std::string& source,
                                std::string_view column) {
  for (std::size_t i = 0; i < table.header.size(); ++i) {
    if (table.header[i] == column) return std::move(table.columns[i]);
  }
  throw InputError({source, table.header_line}, "", missing_column_message(column, table.header));
}
}  // namespace

std::vector<double> read_csv_column(const std::filesystem::path& file, std::string_view column) {
  CsvReadOptions options;
  options.columns.emplace_back(column);
  CsvTable table = read_csv(file, options);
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
  CsvReadOptions options;
  options.columns.emplace_back(column);
  return profile_column(read_csv(file, options), file.string(), column, sample_period_s, required_span_s,
                        period_key, span_key);
}

}  // namespace hydrosteer::io
