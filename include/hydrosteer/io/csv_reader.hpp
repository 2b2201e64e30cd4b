#pragma once
/// \file
/// Reads numeric CSV files (sampled references, force profiles, traces written by
/// csv_writer.hpp). Format: a header row of column names, then rows of finite numbers separated
/// by commas; blank lines and lines starting with '#' are ignored. Any problem throws
/// io::InputError naming file:line:column and what is wrong.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace hydrosteer::io {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  ///< columns[i] belongs to header[i]
  std::uint32_t header_line = 0;             ///< 1-based line of the header row
  /// The column called `name`, or nullptr.
  [[nodiscard]] const std::vector<double>* find(std::string_view name) const noexcept;
};

/// Reads every column of `file`.
[[nodiscard]] CsvTable read_csv(const std::filesystem::path& file);

/// Reads the column called `column`; an unknown name is an error that lists the header (and
/// suggests the nearest name).
[[nodiscard]] std::vector<double> read_csv_column(const std::filesystem::path& file,
                                                  std::string_view column);

}  // namespace hydrosteer::io
