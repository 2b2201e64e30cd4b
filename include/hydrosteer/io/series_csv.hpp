#pragma once
/// \file
/// A CSV of equal-length numeric columns: the header row of names, then one row per index,
/// each number in fmt's shortest round-trip form ("{}"). What `reproduce` writes for each run's
/// compound disturbance and for the cutting-load record (scenarios/paper_4_2_4_cutting_load.csv
/// was written this way). Traces have their own writer (trace_writers.hpp).

#include <ostream>
#include <span>
#include <string_view>
#include <vector>

namespace hydrosteer::io {

/// Throws std::invalid_argument when the columns differ in length or do not match the names.
/// The stream's state says whether the writes succeeded (the caller names the file).
void write_series_csv(std::ostream& out, std::span<const std::string_view> names,
                      std::span<const std::span<const double>> columns);

}  // namespace hydrosteer::io
