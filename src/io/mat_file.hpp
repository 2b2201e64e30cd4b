#pragma once
// Private to the io layer: a .mat file as a tree of named values, written by the matio plug-in
// (mat_plugin_abi.h), which this loads on first use. mat_writer.cpp builds the trees.

#include <filesystem>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::io::detail {

struct MatValue;
/// A MATLAB struct (1 x 1): its fields in order.
using MatStruct = std::vector<MatValue>;
/// A rows x 1 double column, not copied: it must outlive write_mat_file.
struct MatColumn {
  std::span<const double> values;
};
/// A 1 x n double row (a scalar: one value; empty: []).
using MatRow = std::vector<double>;
/// A rows x cols double matrix, column-major (MATLAB's order).
struct MatMatrix {
  std::size_t rows = 0, cols = 0;
  std::vector<double> column_major;
};
/// An n x 1 cell array of char rows (e.g. names: MATLAB's cellstr).
struct MatTextList {
  std::vector<std::string> items;
};

struct MatValue {
  std::string name;  ///< a MATLAB identifier
  /// bool: a 1 x 1 logical; std::string: a char row.
  std::variant<MatColumn, MatRow, bool, std::string, MatStruct, MatMatrix, MatTextList> value;
};

/// Writes the variables to `file`. Throws io::OutputError if the plug-in cannot be loaded (the
/// message names every place looked in) or the file cannot be written completely.
void write_mat_file(const std::filesystem::path& file, MatVersion version,
                    const std::vector<MatValue>& variables);

/// Where the plug-in was loaded from (loading it if needed); throws like write_mat_file.
[[nodiscard]] std::filesystem::path mat_plugin_path();

}  // namespace hydrosteer::io::detail
