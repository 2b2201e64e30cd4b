#pragma once
/// \file
/// Self-describing structs: every field declared once, read by everything.
///
/// Every configurable struct of hydrosteer (and every result struct that is written out, such
/// as analysis::TrackingMetrics) publishes one list of its fields, in the style of Drake's
/// `Serialize(Archive*)` with `DRAKE_NVP`: a specialisation of `Describe<S>` whose `fields` is a
/// std::tuple of rows, one `HYDROSTEER_FIELD` (a parameter) or `HYDROSTEER_MEASURE` (a result)
/// line per member, in the one order every reader visits them:
/// \code
///   template <> struct Describe<model::FluidParameters> {
///     using S = model::FluidParameters;  // the rows' struct: HYDROSTEER_FIELD reads `S`
///     static constexpr auto fields = std::tuple{
///         HYDROSTEER_FIELD(supply_pressure_Pa, "Pa", {0.0, 100.0e6, true, false},
///                          "Supply pressure p_s (Table 1)."),
///         HYDROSTEER_FIELD(dynamics, {"static", "second_order"}, "Spool model: ..."),
///     };
///   };
/// \endcode
/// A row's key is its member's name (which carries the SI unit as its suffix, so the key in a
/// file is the name in the code), and its kind follows from the member's type: a `double`
/// takes a unit, `Bounds` and a doc; an integer a unit, inclusive lower and upper bounds and a
/// doc; an enum the spelling of each value and a doc; a `bool` a doc; a `std::string` a
/// `TextRule` and a doc. The default is the struct's own member initialiser, read as
/// `S{}.*member`, never repeated in the row. Nothing counts the rows: adding a field is one line.
///
/// `for_each_field<S>(f)` is the one walk: the TOML loader and its messages, the JSON and TOML
/// writers, `hydrosteer params` and docs/configuration.md, the campaign's sampled keys and
/// metric columns, metrics.json and the Python module all call it. The rows are constexpr, so
/// a walk is unrolled at compile time (the real-time gain check `gains_within_bounds` allocates
/// nothing and loops over nothing), and `row_of<S, "key">()` finds a row at compile time.
///
/// Validation happens once, at load or construction (`validate_fields`), never in a step.

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>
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

// --- the kinds of row ------------------------------------------------------------------------

/// A real-valued parameter.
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

/// What a text parameter must hold.
enum class TextRule : std::uint8_t {
  kAny,       ///< any text, "" included
  kNonEmpty,  ///< "" is refused (file paths, column names)
};

/// A text parameter (file paths, column names).
template <class Struct>
struct StringFieldInfo {
  std::string_view key;
  std::string Struct::*member;
  bool must_be_non_empty;
  std::string_view doc;
};

/// What a measure of a result struct is.
enum class MeasureRole : std::uint8_t {
  kMetric,  ///< a figure of the run (stored per run by campaigns)
  kWindow,  ///< where the figures were taken (a window's first or last time): the same for
            ///< every run of a campaign, so written with the metrics but not stored per run
};

/// A value a result struct reports (a metric): written, never read from a file.
template <class Struct, class T>
struct MeasureInfo {
  std::string_view key;   ///< e.g. "rmse_m"
  std::string_view unit;  ///< SI unit; "1" for counts and ratios
  T Struct::*member;
  MeasureRole role;
  std::string_view doc;
};

// --- row builders (what HYDROSTEER_FIELD and HYDROSTEER_MEASURE expand to) -------------------

/// The row of member `member` of S (declared in S or in a base C of S), its kind chosen by the
/// member's type. Each overload takes what its kind needs; a braced list converts to Bounds
/// ({lower, upper, lower_open, upper_open}) or to the enum's spellings ({"a", "b"}).
template <class S, class C>
  requires std::derived_from<S, C>
constexpr FieldInfo<S> field_row(std::string_view key, double C::*member, std::string_view unit,
                                 Bounds bounds, std::string_view doc) {
  return {key, unit, member, bounds, doc};
}

template <class S, class C, class Int>
  requires std::derived_from<S, C> && std::integral<Int> && (!std::same_as<Int, bool>)
constexpr IntFieldInfo<S, Int> field_row(std::string_view key, Int C::*member,
                                         std::string_view unit, std::type_identity_t<Int> lower,
                                         std::type_identity_t<Int> upper, std::string_view doc) {
  return {key, unit, member, lower, upper, doc};
}

template <class S, class C, class Enum, std::size_t N>
  requires std::derived_from<S, C> && std::is_enum_v<Enum>
constexpr ChoiceFieldInfo<S, Enum, N> field_row(std::string_view key, Enum C::*member,
                                                const std::string_view (&names)[N],
                                                std::string_view doc) {
  std::array<std::string_view, N> spelled{};
  std::copy(names, names + N, spelled.begin());
  return {key, member, spelled, doc};
}

template <class S, class C, class Enum, std::size_t N>
  requires std::derived_from<S, C> && std::is_enum_v<Enum>
constexpr ChoiceFieldInfo<S, Enum, N> field_row(std::string_view key, Enum C::*member,
                                                const std::array<std::string_view, N>& names,
                                                std::string_view doc) {
  return {key, member, names, doc};
}

template <class S, class C>
  requires std::derived_from<S, C>
constexpr BoolFieldInfo<S> field_row(std::string_view key, bool C::*member,
                                     std::string_view doc) {
  return {key, member, doc};
}

template <class S, class C>
  requires std::derived_from<S, C>
constexpr StringFieldInfo<S> field_row(std::string_view key, std::string C::*member,
                                       TextRule rule, std::string_view doc) {
  return {key, member, rule == TextRule::kNonEmpty, doc};
}

template <class S, class C, class T>
  requires std::derived_from<S, C>
constexpr MeasureInfo<S, T> measure_row(std::string_view key, T C::*member,
                                        std::string_view unit, MeasureRole role,
                                        std::string_view doc) {
  return {key, unit, member, role, doc};
}

/// One parameter row of `S` (an alias the enclosing Describe<> declares): the key is the
/// member's name, the rest are the kind's arguments (see field_row).
#define HYDROSTEER_FIELD(member, ...) \
  ::hydrosteer::field_row<S>(#member, &S::member, __VA_ARGS__)

/// One result row of `S`: key = the member's name, then unit, MeasureRole and doc.
#define HYDROSTEER_MEASURE(member, ...) \
  ::hydrosteer::measure_row<S>(#member, &S::member, __VA_ARGS__)

/// Description of a described struct: specialised next to each struct with
///   `static constexpr auto fields = std::tuple{HYDROSTEER_FIELD(...), ...};`
/// and, for an alternative of a variant selected by `kind`, `static constexpr
/// std::string_view kind`. The io layer loads, validates and documents any struct that has one.
template <class Struct>
struct Describe;

// --- the walk --------------------------------------------------------------------------------

/// True when every row of `rows` has a key and a member (a row written by hand without the
/// macro could lack either; dereferencing a null member pointer is undefined behaviour).
template <class Rows>
[[nodiscard]] constexpr bool rows_complete(const Rows& rows) {
  return std::apply(
      [](const auto&... row) { return ((!row.key.empty() && row.member != nullptr) && ...); },
      rows);
}

/// The keys of `rows`, in order.
template <class Rows>
[[nodiscard]] constexpr auto row_keys(const Rows& rows) {
  return std::apply(
      [](const auto&... row) { return std::array<std::string_view, sizeof...(row)>{row.key...}; },
      rows);
}

/// True when no two rows of `rows` share a key (a shared group of rows spliced in twice, or a
/// key copied and not renamed, would make the second row unreachable).
template <class Rows>
[[nodiscard]] constexpr bool keys_unique(const Rows& rows) {
  const auto keys = row_keys(rows);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    for (std::size_t j = i + 1; j < keys.size(); ++j) {
      if (keys[i] == keys[j]) return false;
    }
  }
  return true;
}

/// The rows of S, checked once at compile time.
template <class S>
[[nodiscard]] constexpr const auto& fields_of() noexcept {
  static_assert(rows_complete(Describe<S>::fields), "a row without key or member");
  static_assert(keys_unique(Describe<S>::fields), "two rows with the same key");
  return Describe<S>::fields;
}

/// Calls f(row) for every row of S, in declaration order: the one walk every loader, writer
/// and doc generator shares.
template <class S, class F>
constexpr void for_each_field(F&& f) {
  std::apply([&](const auto&... row) { (f(row), ...); }, fields_of<S>());
}

/// A string literal as a template argument (row_of<S, "key">).
template <std::size_t N>
struct FieldKey {
  char text[N]{};
  constexpr FieldKey(const char (&key)[N]) { std::copy(key, key + N, text); }  // NOLINT
  [[nodiscard]] constexpr std::string_view view() const { return {text, N - 1}; }
};

/// Index of the row of S with key `key`; a key S does not have does not compile.
template <class S>
[[nodiscard]] consteval std::size_t field_index(std::string_view key) {
  const auto keys = row_keys(fields_of<S>());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] == key) return i;
  }
  throw "no row of this struct has that key";  // not a constant expression: a compile error
}

/// The row of S with key `Key`, found at compile time:
/// `row_of<control::PidGains, "output_limit_V">()`.
template <class S, FieldKey Key>
[[nodiscard]] constexpr const auto& row_of() noexcept {
  return std::get<field_index<S>(Key.view())>(fields_of<S>());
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

/// The spellings of every alternative of a described variant, in the variant's order: the one
/// list of a variant's names (controller types, reference and force kinds) that messages,
/// docs and bindings print.
template <class Variant>
[[nodiscard]] constexpr auto variant_names() {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<std::string_view, sizeof...(I)>{
        variant_name<std::variant_alternative_t<I, Variant>>()...};
  }(std::make_index_sequence<std::variant_size_v<Variant>>{});
}

/// The spelling of the alternative `value` holds.
template <class Variant>
[[nodiscard]] constexpr std::string_view variant_name_of(const Variant& value) noexcept {
  return variant_names<Variant>()[value.index()];
}

// --- validation ------------------------------------------------------------------------------

/// One failed check, reported with the key that failed and what would be valid.
struct FieldError {
  std::string key;
  double value;
  std::string message;
};

/// True when every real and integer field of `object` lies within its row's bounds (choices,
/// switches and texts are valid by their type). noexcept and allocation-free: the real-time
/// path's gain check.
template <class S>
[[nodiscard]] constexpr bool fields_within_bounds(const S& object) noexcept {
  bool ok = true;
  for_each_field<S>([&](const auto& row) {
    if constexpr (requires { row.bounds; }) {
      ok = ok && row.bounds.contains(object.*(row.member));
    } else if constexpr (requires { row.lower; }) {
      const auto value = object.*(row.member);
      ok = ok && !(value < row.lower || value > row.upper);
    }
  });
  return ok;
}

/// Checks every real and integer field of `object` against its row; returns all failures in
/// row order (empty: valid). Messages: "key must lie in (0, inf) unit" for reals, "key must lie
/// in [1, 64]" for integers.
template <class S>
[[nodiscard]] std::vector<FieldError> validate_fields(const S& object) {
  std::vector<FieldError> errors;
  for_each_field<S>([&](const auto& row) {
    if constexpr (requires { row.bounds; }) {
      const double value = object.*(row.member);
      if (!row.bounds.contains(value)) {
        errors.push_back({std::string(row.key), value,
                          std::string(row.key) + " must lie in " + row.bounds.describe() + " " +
                              std::string(row.unit)});
      }
    } else if constexpr (requires { row.lower; }) {
      const auto value = object.*(row.member);
      if (value < row.lower || value > row.upper) {
        errors.push_back({std::string(row.key), static_cast<double>(value),
                          std::string(row.key) + " must lie in [" + std::to_string(row.lower) +
                              ", " + std::to_string(row.upper) + "]"});
      }
    }
  });
  return errors;
}

}  // namespace hydrosteer
