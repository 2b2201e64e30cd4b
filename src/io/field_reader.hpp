#pragma once
// Private to the io layer: one value of an input file, whatever its format (a TOML node, a JSON
// value), checked against one Describe<> row and stored in its struct. The TOML loader
// (table_loader.hpp) and the gains JSON reader (gains_file.cpp) both assign through here, so
// both accept the same values and word the same errors; each adds file:line:column and the
// key path itself. No heavy includes: no toml++, no nlohmann.

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::io::detail {

/// The candidate nearest to `key` by edit distance, if it is a plausible misspelling
/// (distance at most a third of the key's length, at least 1, at most 3); empty otherwise.
[[nodiscard]] std::string_view closest(std::string_view key,
                                       std::span<const std::string_view> candidates);

/// "unknown key; did you mean 'x'? valid keys: a, b, c".
[[nodiscard]] std::string unknown_key_message(std::string_view key,
                                              std::span<const std::string_view> valid,
                                              std::string_view what = "key");

/// "a, b, c".
[[nodiscard]] std::string join(std::span<const std::string_view> items);

/// "'x' is not a valid choice; did you mean 'y'? valid: a, b" (what: "a valid choice", ...).
[[nodiscard]] std::string unknown_name_message(std::string_view name,
                                               std::span<const std::string_view> valid,
                                               std::string_view what);

/// Every key S accepts, in table order.
template <class S>
[[nodiscard]] std::vector<std::string_view> keys_of() {
  std::vector<std::string_view> keys;
  for_each_field<S>([&](const auto& row) { keys.push_back(row.key); });
  return keys;
}

/// A scalar read from an input file, as far as a table row needs to know it.
struct InputValue {
  enum class Kind : std::uint8_t { kFloat, kInteger, kBoolean, kString, kOther };
  Kind kind = Kind::kOther;
  double number = 0.0;         ///< kFloat, and kInteger as a double
  std::int64_t integer = 0;    ///< kInteger
  bool integer_fits = true;    ///< false: an integer beyond int64 (JSON); `number` holds it
  bool boolean = false;        ///< kBoolean
  std::string_view text;       ///< kString
  std::string_view type_name;  ///< "a string", "an array", ... for messages
};

/// Each assign() stores `value` in `out` and returns "", or returns what is wrong with it
/// (the caller adds where and which key).
template <class S>
[[nodiscard]] std::string assign(const FieldInfo<S>& row, const InputValue& value, S& out) {
  if (value.kind != InputValue::Kind::kFloat && value.kind != InputValue::Kind::kInteger) {
    return fmt::format("expected a number in {}, got {}", row.unit, value.type_name);
  }
  if (!std::isfinite(value.number) || !row.bounds.contains(value.number)) {
    return fmt::format("{:g} is out of range: must be a finite value in {} {}", value.number,
                       row.bounds.describe(), row.unit);
  }
  out.*(row.member) = value.number;
  return {};
}

template <class S, class Int>
[[nodiscard]] std::string assign(const IntFieldInfo<S, Int>& row, const InputValue& value,
                                 S& out) {
  if (value.kind != InputValue::Kind::kInteger) {
    return fmt::format("expected an integer ({}), got {}", row.unit, value.type_name);
  }
  if (!value.integer_fits || std::cmp_less(value.integer, row.lower) ||
      std::cmp_greater(value.integer, row.upper)) {
    return value.integer_fits
               ? fmt::format("{} is out of range: must be an integer in [{}, {}]", value.integer,
                             row.lower, row.upper)
               : fmt::format("{:.0f} is out of range: must be an integer in [{}, {}]",
                             value.number, row.lower, row.upper);
  }
  out.*(row.member) = static_cast<Int>(value.integer);
  return {};
}

template <class S, class Enum, std::size_t N>
[[nodiscard]] std::string assign(const ChoiceFieldInfo<S, Enum, N>& row, const InputValue& value,
                                 S& out) {
  const std::span<const std::string_view> names(row.names);
  if (value.kind != InputValue::Kind::kString) {
    return fmt::format("expected a string, one of: {}; got {}", join(names), value.type_name);
  }
  for (std::size_t k = 0; k < N; ++k) {
    if (row.names[k] == value.text) {
      out.*(row.member) = static_cast<Enum>(k);
      return {};
    }
  }
  return unknown_name_message(value.text, names, "a valid choice");
}

template <class S>
[[nodiscard]] std::string assign(const BoolFieldInfo<S>& row, const InputValue& value, S& out) {
  if (value.kind != InputValue::Kind::kBoolean) {
    return fmt::format("expected a boolean (true or false), got {}", value.type_name);
  }
  out.*(row.member) = value.boolean;
  return {};
}

template <class S>
[[nodiscard]] std::string assign(const StringFieldInfo<S>& row, const InputValue& value, S& out) {
  if (value.kind != InputValue::Kind::kString) {
    return fmt::format("expected a string, got {}", value.type_name);
  }
  if (row.must_be_non_empty && value.text.empty()) return "must not be empty";
  out.*(row.member) = std::string(value.text);
  return {};
}

}  // namespace hydrosteer::io::detail
