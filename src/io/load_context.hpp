#pragma once
// Private to the io layer: where each loaded key came from, so that errors found after loading
// (cross-field rules) still point at file:line:column.

#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "field_reader.hpp"
#include "hydrosteer/io/error.hpp"

namespace hydrosteer::io::detail {

class LoadContext {
 public:
  explicit LoadContext(std::string file) : positions_(std::move(file)) {}

  [[nodiscard]] const std::string& file() const noexcept { return positions_.file(); }

  /// Position of a TOML node in this file.
  [[nodiscard]] SourcePosition position(const toml::node& node) const;
  [[nodiscard]] SourcePosition position(const toml::key& key) const;

  /// Remembers where the dotted key `path` ("plant.cylinder.stroke_m") was written.
  void remember(const std::string& path, SourcePosition where) {
    positions_.remember(path, std::move(where));
  }

  /// Best known position of `path`: the key itself, else its closest enclosing table, else the
  /// file alone.
  [[nodiscard]] SourcePosition locate(std::string_view path) const {
    return positions_.locate(path);
  }

  /// Every key remembered so far (for rules checked after loading).
  [[nodiscard]] const KeyPositions& positions() const noexcept { return positions_; }

  [[noreturn]] void fail(SourcePosition where, const std::string& key,
                         const std::string& message) const;
  [[noreturn]] void fail_at(std::string_view path, const std::string& message) const {
    fail(locate(path), std::string(path), message);
  }

 private:
  KeyPositions positions_;
};

/// "table", "string", "integer", ... for error messages.
[[nodiscard]] std::string_view type_name(const toml::node& node);

/// A TOML node as a table row sees it (field_reader.hpp).
[[nodiscard]] InputValue input_value(const toml::node& node);

/// Parses TOML text; a syntax error throws InputError at its file:line:column. Every TOML
/// input (scenario, runtime tables, comedi rig) is parsed here.
[[nodiscard]] toml::table parse_toml(std::string_view toml_text, const std::string& source_name);

}  // namespace hydrosteer::io::detail
