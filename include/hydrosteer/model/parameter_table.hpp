#pragma once
/// \file
/// Self-describing parameter structs.
///
/// Every numeric parameter of hydrosteer is a plain `double` member of a plain struct, and each
/// struct publishes one table of `FieldInfo` rows: the configuration key, the SI unit, the
/// admissible interval and a doc string that cites its source. The default is the struct's own
/// member initialiser, read as `Struct{}.*member` (written once, in the struct). That single table
/// drives validation, the TOML loader's error messages, `--help` texts and the parameter tables
/// in docs/ (in the spirit of Drake's declared parameters).
///
/// Validation happens once, at load or construction (`validate_fields`), never in a step.

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace hydrosteer {

/// An admissible interval for one parameter. Infinite ends mean "unbounded".
struct Bounds {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  bool lower_open = false;  ///< true: value must be strictly greater than `lower`
  bool upper_open = false;  ///< true: value must be strictly less than `upper`

  [[nodiscard]] constexpr bool contains(double value) const noexcept {
    if (!(value == value)) return false;  // NaN is never admissible
    const bool above = lower_open ? value > lower : value >= lower;
    const bool below = upper_open ? value < upper : value <= upper;
    return above && below;
  }

  /// "(0, inf)", "[0, 1]" and so on: used in error messages and docs.
  [[nodiscard]] std::string describe() const;
};

/// Strictly positive: (0, inf).
inline constexpr Bounds kPositive{0.0, std::numeric_limits<double>::infinity(), true, false};
/// Non-negative: [0, inf).
inline constexpr Bounds kNonNegative{0.0, std::numeric_limits<double>::infinity(), false, false};
/// Any finite value.
inline constexpr Bounds kFinite{};

/// One row of a parameter table.
template <class Struct>
struct FieldInfo {
  std::string_view key;   ///< configuration key, e.g. "supply_pressure_Pa"
  std::string_view unit;  ///< SI unit, e.g. "Pa"; "1" for dimensionless
  double Struct::*member;  ///< its default is Struct{}.*member (never repeated here)
  Bounds bounds;
  std::string_view doc;  ///< meaning and source of the default
};

/// An integer-valued parameter (counts, bits, seeds), with inclusive bounds.
template <class Struct, class Int = int>
struct IntFieldInfo {
  std::string_view key;
  std::string_view unit;  ///< "1" for counts, "bit" for converter widths
  Int Struct::*member;
  Int lower;
  Int upper;
  std::string_view doc;
};

/// A parameter that takes one of a few named values (an enum). `names[i]` is the spelling of
/// the enum value whose underlying integer is `i`.
template <class Struct, class Enum, std::size_t N>
struct ChoiceFieldInfo {
  std::string_view key;
  Enum Struct::*member;
  std::array<std::string_view, N> names;
  std::string_view doc;
};

/// An on/off switch (e.g. "ideal sensors").
template <class Struct>
struct BoolFieldInfo {
  std::string_view key;
  bool Struct::*member;
  std::string_view doc;
};

/// A text parameter (file paths, column names). `must_be_non_empty` rejects "".
template <class Struct>
struct StringFieldInfo {
  std::string_view key;
  std::string Struct::*member;
  bool must_be_non_empty;
  std::string_view doc;
};

/// Description of a configurable struct, specialised next to each struct:
/// \code
///   template <> struct Describe<S> {
///     static constexpr std::string_view section = "...";    // TOML table name
///     static constexpr auto fields = std::array<FieldInfo<S>, N>{...};       // doubles
///     static constexpr auto int_fields = std::array<IntFieldInfo<S>, M>{...};  // optional
///     static constexpr auto choices = std::tuple{ChoiceFieldInfo<S, E, K>{...}, ...};  // optional
///     static constexpr auto bool_fields = std::array<BoolFieldInfo<S>, B>{...};      // optional
///     static constexpr auto string_fields = std::array<StringFieldInfo<S>, T>{...};  // optional
///   };
/// \endcode
/// `int_fields` may also be a std::tuple when its rows mix integer types (int and uint64 seeds).
/// The io layer loads, validates and documents any struct that has one.
template <class Struct>
struct Describe;

/// Calls f(row) for every row of a std::array or std::tuple of table rows.
template <class Rows, class F>
void for_each_row(const Rows& rows, F&& f) {
  std::apply([&](const auto&... row) { (f(row), ...); }, rows);
}

/// True when every row of `rows` has a key and a member. A std::array declared with more rows
/// than it is given value-initialises the rest (empty key, null member pointer), and
/// dereferencing such a row is undefined behaviour; for_each_table refuses it at compile time.
template <class Rows>
[[nodiscard]] constexpr bool rows_complete(const Rows& rows) {
  return std::apply(
      [](const auto&... row) { return ((!row.key.empty() && row.member != nullptr) && ...); },
      rows);
}

/// Calls f(rows) for each row container `Describe<S>` has (fields, then the optional int_fields,
/// choices, bool_fields and string_fields): the one walk every loader, writer and doc generator
/// shares.
template <class S, class F>
void for_each_table(F&& f) {
  using D = Describe<S>;
  static_assert(rows_complete(D::fields), "a fields row without key or member: array too long?");
  f(D::fields);
  if constexpr (requires { D::int_fields; }) {
    static_assert(rows_complete(D::int_fields), "an int_fields row without key or member");
    f(D::int_fields);
  }
  if constexpr (requires { D::choices; }) {
    static_assert(rows_complete(D::choices), "a choices row without key or member");
    f(D::choices);
  }
  if constexpr (requires { D::bool_fields; }) {
    static_assert(rows_complete(D::bool_fields), "a bool_fields row without key or member");
    f(D::bool_fields);
  }
  if constexpr (requires { D::string_fields; }) {
    static_assert(rows_complete(D::string_fields), "a string_fields row without key or member");
    f(D::string_fields);
  }
}

/// The spelling that selects variant alternative T: T::kTypeName (controllers) or
/// Describe<T>::kind (reference and force kinds).
template <class T>
[[nodiscard]] constexpr std::string_view variant_name() {
  if constexpr (requires { T::kTypeName; }) {
    return T::kTypeName;
  } else {
    return Describe<T>::kind;
  }
}

/// One failed check, reported with the key that failed and what would be valid.
struct FieldError {
  std::string key;
  double value;
  std::string message;
};

/// Checks every field of `object` against its table; returns all failures (empty: valid).
template <class Struct, std::size_t N>
[[nodiscard]] std::vector<FieldError> validate_fields(
    const Struct& object, const std::array<FieldInfo<Struct>, N>& table) {
  std::vector<FieldError> errors;
  for (const auto& row : table) {
    const double value = object.*(row.member);
    if (!row.bounds.contains(value)) {
      errors.push_back({std::string(row.key), value,
                        std::string(row.key) + " must lie in " + row.bounds.describe() + " " +
                            std::string(row.unit)});
    }
  }
  return errors;
}

}  // namespace hydrosteer
