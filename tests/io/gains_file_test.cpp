// The gains JSON reader (io/gains_file.hpp) meets the TOML loader's standard: every error names
// file:line:column, the key path and what would be valid, with bounds and units read from the
// gains' Describe<> tables (issue 9, "Inputs"; issue 8, "one assembly").
#include "hydrosteer/io/gains_file.hpp"

#include <fstream>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/input_file.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

constexpr double kPeriod_s = 1.0e-3;

/// The InputError `text` raises (none: a test failure).
std::optional<InputError> error_of(const std::string& text,
                                   GainsLayout layout = GainsLayout::kList) {
  try {
    (void)parse_gains_json(text, "g.json", kPeriod_s, layout);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return std::nullopt;
}

void expect_at(const std::optional<InputError>& e, std::uint32_t line, std::uint32_t column,
               const std::string& key) {
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->where().file, "g.json") << e->what();
  EXPECT_EQ(e->where().line, line) << e->what();
  EXPECT_EQ(e->where().column, column) << e->what();
  EXPECT_EQ(e->key(), key) << e->what();
}

TEST(GainsFile, RoundTripsWhatGainsJsonWrites) {
  control::PidGains pid;
  pid.proportional_V_per_m = 1234.5;
  pid.anti_windup = control::AntiWindup::kConditional;
  control::AbsmcDoGains absmc;
  absmc.beta2 = 777.0;
  absmc.observer_substeps = 3;
  const std::vector<control::ControllerConfig> gains{pid, control::AbcGains{}, absmc};
  const std::string text = analysis::gains_json(gains);
  const auto back = parse_gains_json(text, "g.json", kPeriod_s);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(analysis::gains_json(back), text);
  EXPECT_DOUBLE_EQ(std::get<control::PidGains>(back[0]).proportional_V_per_m, 1234.5);
  EXPECT_EQ(std::get<control::PidGains>(back[0]).anti_windup, control::AntiWindup::kConditional);
  EXPECT_EQ(std::get<control::AbsmcDoGains>(back[2]).observer_substeps, 3);
}

TEST(GainsFile, KeysNotGivenKeepTheStructDefaults) {
  const auto back = parse_gains_json(R"({"controllers": [{"type": "abc", "k1_per_s": 7}]})",
                                     "g.json", kPeriod_s);
  ASSERT_EQ(back.size(), 1u);
  control::AbcGains expected;
  expected.k1_per_s = 7.0;
  EXPECT_EQ(analysis::gains_json(back), analysis::gains_json({expected}));
}

TEST(GainsFile, WrongTypeNamesLineColumnKeyAndUnit) {
  const auto e = error_of(
      "{\n"
      "  \"controllers\": [\n"
      "    {\"type\": \"pid\",\n"
      "     \"proportional_V_per_m\": \"fast\"}\n"
      "  ]\n"
      "}\n");
  expect_at(e, 4, 30, "controllers[0].proportional_V_per_m");
  EXPECT_NE(e->message().find("expected a number in V/m, got a string"), std::string::npos)
      << e->what();
  EXPECT_EQ(std::string(e->what()).rfind("g.json:4:30: controllers[0].proportional_V_per_m: ", 0), 0u)
      << e->what();
}

TEST(GainsFile, OutOfRangeQuotesTheTableBoundsAndUnit) {
  const auto e = error_of(
      "{\"controllers\": [\n"
      "  {\"type\": \"pid\"},\n"
      "  {\"type\": \"absmc-do\",\n"
      "   \"k1_per_s\": -1}\n"
      "]}\n");
  expect_at(e, 4, 16, "controllers[1].k1_per_s");
  constexpr const auto& row = row_of<control::AbsmcDoGains, "k1_per_s">();
  EXPECT_NE(e->message().find("must be a finite value in " + row.bounds.describe() + " " +
                              std::string(row.unit)),
            std::string::npos)
      << e->what();
}

TEST(GainsFile, IntegerFieldsTakeIntegersWithinTheirRows) {
  constexpr const auto& row = row_of<control::AbsmcDoGains, "observer_substeps">();
  const auto beyond = error_of(R"({"controllers": [{"type": "absmc-do", "observer_substeps": )" +
                               std::to_string(row.upper + 1) + "}]}");
  expect_at(beyond, 1, 60, "controllers[0].observer_substeps");
  EXPECT_NE(beyond->message().find(fmt::format("[{}, {}]", row.lower, row.upper)),
            std::string::npos)
      << beyond->what();
  const auto fraction =
      error_of(R"({"controllers": [{"type": "absmc-do", "observer_substeps": 2.5}]})");
  EXPECT_NE(fraction->message().find("expected an integer"), std::string::npos)
      << fraction->what();
  // Beyond int64 (nlohmann hands it over as an unsigned integer): out of range, not wrapped.
  const auto huge = error_of(
      R"({"controllers": [{"type": "absmc-do", "observer_substeps": 18446744073709551615}]})");
  EXPECT_NE(huge->message().find("out of range"), std::string::npos) << huge->what();
}

TEST(GainsFile, UnknownKeysAreErrorsWithDidYouMean) {
  const auto inner = error_of(
      "{\"controllers\": [\n"
      "  {\"type\": \"absmc-do\", \"k1_per_sec\": 200}\n"
      "]}");
  expect_at(inner, 2, 24, "controllers[0].k1_per_sec");
  EXPECT_NE(inner->message().find("did you mean 'k1_per_s'?"), std::string::npos)
      << inner->what();
  EXPECT_NE(inner->message().find("valid: type, k1_per_s"), std::string::npos) << inner->what();

  const auto top = error_of("{\"controllers\": [{\"type\": \"pid\"}],\n \"controler\": 1}");
  expect_at(top, 2, 2, "controler");
  EXPECT_NE(top->message().find("did you mean 'controllers'?"), std::string::npos)
      << top->what();
}

TEST(GainsFile, MissingRequiredKeys) {
  const auto no_type = error_of(
      "{\"controllers\": [\n"
      "  {\"type\": \"pid\"},\n"
      "    {\"k1_per_s\": 1}\n"
      "]}");
  expect_at(no_type, 3, 5, "controllers[1].type");
  EXPECT_NE(no_type->message().find("missing"), std::string::npos) << no_type->what();
  EXPECT_NE(no_type->message().find("pid, abc, absmc-do"), std::string::npos) << no_type->what();

  const auto no_list = error_of("\n  {}");
  expect_at(no_list, 2, 3, "controllers");
  EXPECT_NE(no_list->message().find("missing"), std::string::npos) << no_list->what();

  const auto empty = error_of("{\"controllers\": []}");
  expect_at(empty, 1, 17, "controllers");
}

TEST(GainsFile, DuplicateKeysAreErrors) {
  // nlohmann keeps the last of two equal keys without a word: the reader refuses them.
  const auto e = error_of(
      "{\"controllers\": [{\"type\": \"absmc-do\",\n"
      "  \"k1_per_s\": 200,\n"
      "  \"k1_per_s\": 250}]}");
  expect_at(e, 3, 3, "controllers[0].k1_per_s");
  EXPECT_NE(e->message().find("duplicate key (first given at line 2, column 3)"),
            std::string::npos)
      << e->what();
  const auto top = error_of("{\"controllers\": [{\"type\": \"pid\"}], \"controllers\": []}");
  expect_at(top, 1, 36, "controllers");
}

TEST(GainsFile, AControllerTypeThatDoesNotExist) {
  const auto e = error_of("{\"controllers\": [\n  {\"type\": \"absmc_do\"}]}");
  expect_at(e, 2, 12, "controllers[0].type");
  EXPECT_NE(e->message().find("'absmc_do' is not a known type; did you mean 'absmc-do'?"),
            std::string::npos)
      << e->what();
  EXPECT_NE(e->message().find("valid: proportional, pid, abc, absmc-do"), std::string::npos)
      << e->what();
  const auto not_string = error_of("{\"controllers\": [{\"type\": 3}]}");
  expect_at(not_string, 1, 27, "controllers[0].type");
  // A choice inside the gains: the same did-you-mean as TOML.
  const auto choice =
      error_of(R"({"controllers": [{"type": "pid", "anti_windup": "back-calculation"}]})");
  EXPECT_NE(choice->message().find("did you mean 'back_calculation'?"), std::string::npos)
      << choice->what();
}

TEST(GainsFile, RulesBetweenFieldsAreReportedAtTheirKey) {
  // control::validate, as the controllers' constructors check it, at the period the gains run.
  const auto pid = error_of(
      "{\"controllers\": [\n"
      "  {\"type\": \"pid\",\n"
      "   \"tracking_time_constant_s\": 1e-4}]}");
  expect_at(pid, 3, 32, "controllers[0].tracking_time_constant_s");
  EXPECT_NE(pid->message().find("control period"), std::string::npos) << pid->what();
  const auto abc = error_of(
      "{\"controllers\": [{\"type\": \"abc\", \"min_input_gain_ratio\": 0.5,\n"
      " \"max_input_gain_ratio\": 0.4}]}");
  expect_at(abc, 2, 26, "controllers[0].max_input_gain_ratio");
  // The rule names a key the file does not set: reported at the controller object.
  const auto by_default =
      error_of("{\"controllers\": [{\"type\": \"abc\", \"min_input_gain_ratio\": 3}]}");
  expect_at(by_default, 1, 18, "controllers[0].max_input_gain_ratio");
  EXPECT_NE(by_default->message().find("(not given: its default 2)"), std::string::npos)
      << by_default->what();
  // The period matters: the same PID gains are valid at a 50 us period.
  EXPECT_NO_THROW((void)parse_gains_json(
      R"({"controllers": [{"type": "pid", "tracking_time_constant_s": 1e-4}]})", "g.json", 5e-5));
}

TEST(GainsFile, SyntaxErrorsAndTrailingGarbageHaveLineAndColumn) {
  const auto syntax = error_of(
      "{\"controllers\": [\n"
      "  {\"type\": \"pid\",\n"
      "   \"output_limit_V\": tru}\n"
      "]}");
  expect_at(syntax, 3, 25, "");  // where the literal goes wrong
  EXPECT_NE(syntax->message().find("JSON syntax error"), std::string::npos) << syntax->what();
  EXPECT_EQ(syntax->message().find("[json.exception"), std::string::npos) << syntax->what();

  const auto trailing = error_of("{\"controllers\": [{\"type\": \"pid\"}]}\n\n  x");
  expect_at(trailing, 3, 3, "");
  EXPECT_NE(trailing->message().find("expected end of input"), std::string::npos)
      << trailing->what();

  const auto cut = error_of("{\"controllers\": [\n  {\"type\": \"pid\",");
  ASSERT_TRUE(cut.has_value());
  EXPECT_EQ(cut->where().line, 2u) << cut->what();
}

TEST(GainsFile, ANumberBeyondADoubleIsAnInputErrorAtItsKey) {
  // fuzz_gains_json crash c4aa95f3 (issue 9): nlohmann's out_of_range escaped the reader.
  const auto fuzz = error_of("{\n  \"cotrol\": [\n   4e444s");
  expect_at(fuzz, 3, 4, "cotrol[0]");
  const auto e = error_of(
      "{\"controllers\": [{\"type\": \"pid\",\n"
      "  \"proportional_V_per_m\": 1e999}]}");
  expect_at(e, 2, 27, "controllers[0].proportional_V_per_m");
  EXPECT_NE(e->message().find("1e999 is beyond the range of a double"), std::string::npos)
      << e->what();
}

TEST(GainsFile, WrongShapes) {
  expect_at(error_of("[1, 2]"), 1, 1, "");
  expect_at(error_of("{\"controllers\": {\"type\": \"pid\"}}"), 1, 17, "controllers");
  expect_at(error_of("{\"controllers\": [\"pid\"]}"), 1, 18, "controllers[0]");
  // A value nested deeper than the format goes is kept empty and refused where it stands.
  const auto nested = error_of(
      R"({"controllers": [{"type": "pid", "output_limit_V": [[[[[1, {"a": 1, "a": 2}]]]]]}]})");
  expect_at(nested, 1, 52, "controllers[0].output_limit_V");
  EXPECT_NE(nested->message().find("got an array"), std::string::npos) << nested->what();
  // Deep nesting costs neither recursion nor memory.
  const std::string deep(500000, '[');
  ASSERT_TRUE(error_of(deep).has_value());
}

TEST(GainsFile, ColumnsCountCharactersNotBytes) {
  // The second "é" starts at character 42 (byte 43).
  const auto e = error_of("{\"controllers\": [{\"type\": \"pid\", \"é\": 1, \"é\": 2}]}");
  expect_at(e, 1, 42, "controllers[0].é");
}

TEST(GainsFile, OneControllerObjectOnlyWhereTheLayoutAllowsIt) {
  const std::string one = R"({"type": "pid", "proportional_V_per_m": 900})";
  const auto back = parse_gains_json(one, "g.json", kPeriod_s, GainsLayout::kListOrSingle);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_DOUBLE_EQ(std::get<control::PidGains>(back[0]).proportional_V_per_m, 900.0);
  expect_at(error_of(one), 1, 2, "type");  // the list layout takes no bare controller
  const auto e = error_of("{\"type\": \"pid\",\n \"kp\": 1}", GainsLayout::kListOrSingle);
  expect_at(e, 2, 2, "kp");
}

TEST(GainsFile, FilesKeepTheSizeCapAndContentSniffing) {
  const testing::TempDir dir;
  const auto gz = dir.path() / "gains.json";
  {
    std::ofstream f(gz, std::ios::binary);
    f << "\x1f\x8b\x08" << std::string(64, '\0');
  }
  try {
    (void)load_gains_file(gz, kPeriod_s);
    ADD_FAILURE() << "gzip data accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gzip"), std::string::npos) << e.what();
  }
  const auto big = dir.path() / "big.json";
  {
    std::ofstream f(big, std::ios::binary);
    f << std::string(kMaxGainsFileBytes + 1, ' ');
  }
  EXPECT_THROW((void)load_gains_file(big, kPeriod_s), InputError);
  EXPECT_THROW((void)parse_gains_json(std::string(kMaxGainsFileBytes + 1, ' '), "g.json",
                                      kPeriod_s),
               InputError);
  const auto binary = error_of(std::string("{\"controllers\": [\0]}", 20));
  ASSERT_TRUE(binary.has_value());
  EXPECT_EQ(std::string(binary->what()).find('\0'), std::string::npos);
  const auto dev = std::filesystem::path("/dev/zero");
  EXPECT_THROW((void)load_gains_file(dev, kPeriod_s), InputError);
}

}  // namespace
}  // namespace hydrosteer::io
