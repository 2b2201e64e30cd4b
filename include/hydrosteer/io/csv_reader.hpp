#pragma once
/// \file
/// Reads numeric CSV files (sampled references, force profiles, traces written by
/// csv_writer.hpp). Format: a header row of distinct column names, then rows of finite numbers
/// separated by commas; blank lines and lines starting with '#' are ignored. A time column
/// (named `time_s`, `time`, `t_s` or `t`, or the one CsvReadOptions names) must increase
/// strictly. A file is read as a stream (io::TextLineReader: a regular UTF-8 file; anything
/// else, a FIFO, /dev/zero, UTF-16, a binary, a TOML file given as CSV, is reported as what it
/// is and never echoed raw), so its length is not limited: what is limited is the memory of the
/// values kept, 8 bytes per value and 4 per row (the row's line number), against a budget
/// (by default the trace memory budget, min(2 GiB, half the physical memory): a rig log of
/// three hours at 1 kHz with six columns is 10.8 million rows, 562 MB). Any problem throws
/// io::InputError naming file:line:column, the column and what would be valid.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace hydrosteer::io {

/// At most this many columns (a profile has a handful; the bound keeps a one-line file of
/// commas from costing a vector per comma).
inline constexpr std::size_t kMaxCsvColumns = 1024;

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  ///< columns[i] belongs to header[i]
  std::uint32_t header_line = 0;             ///< 1-based line of the header row
  std::uint32_t last_line = 0;               ///< 1-based line of the last data row
  std::vector<std::uint32_t> row_lines;      ///< 1-based line of each data row
  /// The column called `name`, or nullptr.
  [[nodiscard]] const std::vector<double>* find(std::string_view name) const noexcept;
  /// Index of the time column (time_s, time, t_s, t), or header.size() if there is none.
  [[nodiscard]] std::size_t time_column() const noexcept;
};

/// What a read keeps and may cost.
struct CsvReadOptions {
  /// Keep only these columns (empty: every column), each of which must be in the header (an
  /// unknown name is an error that lists the header and suggests the nearest name), and the
  /// time column.
  std::vector<std::string> columns;
  /// The column whose values must increase strictly; empty: the first of time_s, time, t_s, t
  /// in the header. Checked whether it is kept or not.
  std::string time_column;
  /// Memory the kept values may take, bytes (8 per value, 4 per row); 0: the trace memory
  /// budget (analysis::trace_memory_budget_bytes). A file that needs more is refused at the row
  /// that reaches the budget, or earlier, from its size, once 1024 rows show the row length.
  double max_bytes = 0.0;
  /// Memory the caller will hold per row beyond the kept values (what it derives from each
  /// row: a replay, an output's text), bytes, counted against the same budget; `derived` says
  /// what it is, for the message.
  double derived_bytes_per_row = 0.0;
  std::string derived;
};

/// Parses CSV text; `source` names it in errors. Checks the content is text (require_text).
[[nodiscard]] CsvTable parse_csv(std::string_view text, const std::string& source,
                                 const CsvReadOptions& options = {});

/// Reads `file` as a stream (every column, or those `options` names).
[[nodiscard]] CsvTable read_csv(const std::filesystem::path& file,
                                const CsvReadOptions& options = {});

/// 8 bytes per kept value and 4 per row: what a table of `rows` x `columns` costs here.
[[nodiscard]] constexpr double csv_table_bytes(double rows, double columns) noexcept {
  return rows * (8.0 * columns + 4.0);
}

/// Reads the column called `column`; an unknown name is an error that lists the header (and
/// suggests the nearest name).
[[nodiscard]] std::vector<double> read_csv_column(const std::filesystem::path& file,
                                                  std::string_view column);

/// A profile sampled on the uniform grid t_i = i * sample_period_s (how sampled references and
/// forces are read). Beyond read_csv_column: if the file has a time column, it must start at
/// 0 s and step by sample_period_s (relative 1e-6); and the samples must cover `required_span_s`
/// ((n - 1) * sample_period_s >= required_span_s): a profile shorter than the run is refused,
/// never extended. `period_key` and `span_key` are the TOML keys named in those messages.
[[nodiscard]] std::vector<double> read_csv_profile(const std::filesystem::path& file,
                                                   std::string_view column, double sample_period_s,
                                                   double required_span_s,
                                                   std::string_view period_key,
                                                   std::string_view span_key);

/// Same checks on an already parsed table (fuzz targets and tests use it on text).
[[nodiscard]] std::vector<double> profile_column(CsvTable table, const std::string& source,
                                                 std::string_view column, double sample_period_s,
                                                 double required_span_s,
                                                 std::string_view period_key,
                                                 std::string_view span_key);

}  // namespace hydrosteer::io
