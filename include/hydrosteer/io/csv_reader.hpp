#pragma once
/// \file
/// Reads numeric CSV files (sampled references, force profiles, traces written by
/// csv_writer.hpp). Format: a header row of distinct column names, then rows of finite numbers
/// separated by commas; blank lines and lines starting with '#' are ignored. A time column
/// (named `time_s`, `time`, `t_s` or `t`) must increase strictly. The file is read through
/// io::read_text_file: a regular UTF-8 file of at most kMaxCsvFileBytes; anything else (a
/// FIFO, /dev/zero, UTF-16, a binary, a TOML file given as CSV) is reported as what it is and
/// never echoed raw. Any problem throws io::InputError naming file:line:column, the column and
/// what would be valid.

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

/// Parses CSV text; `source` names it in errors. Checks the content is text (require_text).
[[nodiscard]] CsvTable parse_csv(std::string_view text, const std::string& source);

/// Reads every column of `file`.
[[nodiscard]] CsvTable read_csv(const std::filesystem::path& file);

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
