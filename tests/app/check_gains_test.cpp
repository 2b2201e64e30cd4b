// `check gains` over a sample of rigs (issue 24 item 6): the sampled-loop analysis at each rig
// of a campaign, stated as stability only, and the gains line for ARC-LESO as for the others.
#include "hydrosteer/app/check_gains.hpp"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "io_test_support.hpp"

namespace hydrosteer::app {
namespace {

/// The shipped uncertainty set U with a 3-rig sample (the same rigs' first draws).
std::filesystem::path small_uncertainty_set(const std::filesystem::path& dir) {
  std::ifstream in(testing::source_dir() / "scenarios" / "campaigns" /
                   "realistic_uncertainty.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string runs = "runs = 24";
  const auto at = s.find(runs);
  EXPECT_NE(at, std::string::npos);
  s.replace(at, runs.size(), "runs = 3");
  const auto file = dir / "u3.toml";
  std::ofstream(file) << s;
  return file;
}

TEST(CheckGainsOverASample, ArcLesoMarginsAtEveryRigStatedAsStabilityOnly) {
  testing::TempDir dir;
  CheckGainsRequest request;
  request.scenario.config = "realistic_uncertainty_base";
  request.scenario.controller = "arc-leso";
  request.campaign = small_uncertainty_set(dir.path());
  request.certificate.sampled.operating_points = 4;
  const CheckGainsResult result = check_gains(request);
  ASSERT_TRUE(result.over_sample.has_value());
  EXPECT_EQ(result.over_sample->rigs.size(), 3u);
  const std::string& text = result.certificate.text;
  EXPECT_NE(text.find("Gains: position_gain_per_s = "), std::string::npos) << text;
  EXPECT_NE(text.find("over 3 rigs (stability only"), std::string::npos) << text;
  for (std::size_t i = 0; i < result.over_sample->rigs.size(); ++i) {
    EXPECT_TRUE(result.over_sample->rigs[i].analysed)
        << i << ": " << result.over_sample->rigs[i].not_analysed_reason;
  }
  // The exit code follows the rigs: any unstable frozen loop fails the check.
  if (!result.over_sample->unstable_rigs.empty()) {
    EXPECT_EQ(result.code, ExitCode::kRunFailed);
  }
  // No astronomically large figure is printed as a number.
  EXPECT_EQ(text.find("e+1"), std::string::npos) << text;
}

}  // namespace
}  // namespace hydrosteer::app
