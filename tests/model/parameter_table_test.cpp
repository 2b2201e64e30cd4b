// The field visitor (model/parameter_table.hpp): one declaration per struct, its rows typed by
// their members, its checks at compile time, its walks allocation-free.
#include "hydrosteer/model/parameter_table.hpp"

#include <cstdint>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "hydrosteer/model/parameters.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer {
namespace {

enum class Colour : std::uint8_t { kRed, kGreen };

struct Base {
  double shared_m = 1.0;
};

struct Example : Base {
  double length_m = 2.0;
  int count = 3;
  std::uint64_t seed = 4;
  Colour colour = Colour::kGreen;
  bool on = true;
  std::string path = "a.csv";
};

}  // namespace

template <>
struct Describe<Example> {
  using S = Example;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(length_m, "m", kPositive, "A length."),
      HYDROSTEER_FIELD(shared_m, "m", {0.0, 10.0}, "A member of the base."),
      HYDROSTEER_FIELD(count, "1", 1, 5, "A count."),
      HYDROSTEER_FIELD(seed, "1", 0, 99, "A seed."),
      HYDROSTEER_FIELD(colour, {"red", "green"}, "A choice."),
      HYDROSTEER_FIELD(on, "A switch."),
      HYDROSTEER_FIELD(path, TextRule::kNonEmpty, "A file."),
  };
};

namespace {

TEST(FieldVisitor, EachRowsKindFollowsFromItsMember) {
  constexpr const auto& rows = Describe<Example>::fields;
  static_assert(std::tuple_size_v<std::decay_t<decltype(rows)>> == 7);
  static_assert(std::is_same_v<std::decay_t<decltype(std::get<0>(rows))>, FieldInfo<Example>>);
  // A member of a base class gives a row of the derived struct (rows shared between laws).
  static_assert(std::is_same_v<std::decay_t<decltype(std::get<1>(rows))>, FieldInfo<Example>>);
  static_assert(std::is_same_v<std::decay_t<decltype(std::get<2>(rows))>, IntFieldInfo<Example>>);
  static_assert(std::is_same_v<std::decay_t<decltype(std::get<3>(rows))>,
                               IntFieldInfo<Example, std::uint64_t>>);
  static_assert(std::is_same_v<std::decay_t<decltype(std::get<4>(rows))>,
                               ChoiceFieldInfo<Example, Colour, 2>>);
  static_assert(std::is_same_v<std::decay_t<decltype(std::get<5>(rows))>, BoolFieldInfo<Example>>);
  static_assert(std::is_same_v<std::decay_t<decltype(std::get<6>(rows))>,
                               StringFieldInfo<Example>>);
  // The key is the member's name; a row reads the member it names.
  static_assert(std::get<1>(rows).key == "shared_m");
  static_assert(std::get<4>(rows).names[1] == "green");
  static_assert(std::get<6>(rows).must_be_non_empty);
  Example e;
  e.shared_m = 7.5;
  EXPECT_EQ(e.*(std::get<1>(rows).member), 7.5);
}

TEST(FieldVisitor, VisitsEveryRowOnceInDeclarationOrder) {
  std::vector<std::string> keys;
  for_each_field<Example>([&](const auto& row) { keys.emplace_back(row.key); });
  EXPECT_EQ(keys, (std::vector<std::string>{"length_m", "shared_m", "count", "seed", "colour",
                                             "on", "path"}));
}

TEST(FieldVisitor, FindsARowByKeyAtCompileTime) {
  static_assert(field_index<Example>("seed") == 3);
  static_assert(row_of<Example, "count">().upper == 5);
  static_assert(row_of<model::ValveParameters, "damping_ratio">().unit == "1");
}

TEST(FieldVisitor, CompileTimeChecksRefuseIncompleteAndRepeatedRows) {
  using S = Example;
  constexpr auto good = std::tuple{HYDROSTEER_FIELD(length_m, "m", kPositive, "x"),
                                   HYDROSTEER_FIELD(count, "1", 1, 5, "y")};
  static_assert(rows_complete(good) && keys_unique(good));
  // A row spliced in twice (the way a shared group of rows could be): refused by fields_of<S>.
  constexpr auto twice = std::tuple_cat(good, std::tuple{std::get<0>(good)});
  static_assert(!keys_unique(twice));
  // A row written by hand without a member (what a too-long std::array used to hold).
  constexpr auto hollow = std::tuple{FieldInfo<S>{"length_m", "m", nullptr, kPositive, "x"}};
  static_assert(!rows_complete(hollow));
  constexpr auto keyless = std::tuple{FieldInfo<S>{"", "m", &S::length_m, kPositive, "x"}};
  static_assert(!rows_complete(keyless));
}

TEST(FieldVisitor, ValidatesRealAndIntegerRowsInOrder) {
  Example e;
  EXPECT_TRUE(fields_within_bounds(e));
  EXPECT_TRUE(validate_fields(e).empty());
  e.length_m = -1.0;
  e.count = 9;
  EXPECT_FALSE(fields_within_bounds(e));
  const auto errors = validate_fields(e);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0].key, "length_m");
  EXPECT_EQ(errors[0].message, "length_m must lie in (0, inf) m");
  EXPECT_EQ(errors[1].key, "count");
  EXPECT_EQ(errors[1].message, "count must lie in [1, 5]");
}

TEST(FieldVisitor, TheRealTimeBoundsCheckAllocatesNothing) {
  const Example example;
  const model::ValveParameters valve;
  bool ok = true;
  const testing::AllocationScope counter;
  for (int i = 0; i < 100; ++i) ok = ok && fields_within_bounds(example) && fields_within_bounds(valve);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(ok);
}

}  // namespace
}  // namespace hydrosteer
