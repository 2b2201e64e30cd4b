#include "hydrosteer/io/series_csv.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace hydrosteer::io {

void write_series_csv(std::ostream& out, std::span<const std::string_view> names,
                      std::span<const std::span<const double>> columns) {
  if (names.size() != columns.size()) {
    throw std::invalid_argument("write_series_csv: one name per column");
  }
  for (const auto& column : columns) {
    if (column.size() != columns.front().size()) {
      throw std::invalid_argument("write_series_csv: the columns differ in length");
    }
  }
  for (std::size_t c = 0; c < names.size(); ++c) out << (c == 0 ? "" : ",") << names[c];
  out << '\n';
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c != 0) out << ',';
      out << fmt::format("{}", columns[c][r]);  // shortest text that reads back the same double
    }
    out << '\n';
  }
}

}  // namespace hydrosteer::io
