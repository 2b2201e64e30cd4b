#pragma once
/// \file
/// Errors of the io layer. An input error names where it is (file:line:column), which key, and
/// what would be valid; the CLI prints `what()` and exits with code 2 (invalid input).

#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hydrosteer::io {

/// Where in an input file something is; line/column are 1-based, 0 when unknown.
struct SourcePosition {
  std::string file;
  std::uint32_t line = 0;
  std::uint32_t column = 0;
  /// "file:line:column", "file:line" or "file" depending on what is known.
  [[nodiscard]] std::string describe() const;
};

/// Where each key of a loaded file was written (dotted paths, "plant.cylinder.stroke_m"), so
/// that a rule checked after loading (the run budget) still names file:line:column.
class KeyPositions {
 public:
  explicit KeyPositions(std::string file = {}) : file_(std::move(file)) {}
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  void remember(const std::string& path, SourcePosition where);
  /// Best known position of `path`: the key itself, else its closest enclosing table, else the
  /// file alone.
  [[nodiscard]] SourcePosition locate(std::string_view path) const;

 private:
  std::string file_;
  std::map<std::string, SourcePosition, std::less<>> positions_;
};

/// Invalid input: a configuration or data file that cannot be used as given.
class InputError : public std::runtime_error {
 public:
  /// `key` is the dotted path ("plant.cylinder.stroke_m"); may be empty for file-level errors.
  InputError(SourcePosition where, std::string key, std::string message);
  [[nodiscard]] const SourcePosition& where() const noexcept { return where_; }
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  SourcePosition where_;
  std::string key_;
  std::string message_;
};

/// An output file could not be written (disk full, permissions); nothing partial is left.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hydrosteer::io
