#include "hydrosteer/model/valve.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hydrosteer/model/plant.hpp"

namespace hydrosteer::model {
namespace {

TEST(Valve, EdgeFlowIsOddAndFollowsTheOrificeLawAboveTransition) {
  const double gain = 3.0e-7;
  const double transition = 1.0e5;
  for (double dp : {2.0e5, 1.0e6, 7.5e6}) {
    EXPECT_DOUBLE_EQ(valve::edge_flow(gain, dp, transition), gain * std::sqrt(dp));
    EXPECT_DOUBLE_EQ(valve::edge_flow(gain, -dp, transition), -gain * std::sqrt(dp));
  }
}

TEST(Valve, LaminarRegionMatchesValueAndSlopeAtTransition) {
  const double gain = 1.0;
  const double transition = 1.0e5;
  const double below = valve::edge_flow(gain, transition * (1.0 - 1e-9), transition);
  EXPECT_NEAR(below, std::sqrt(transition), 1e-6);
  const double d = 1e-3;
  const double slope_below = (valve::edge_flow(gain, transition - d, transition) -
                              valve::edge_flow(gain, transition - 2 * d, transition)) / d;
  const double slope_turbulent = 0.5 / std::sqrt(transition);
  EXPECT_NEAR(slope_below / slope_turbulent, 1.0, 1e-4);
  EXPECT_EQ(valve::edge_flow(gain, 0.0, transition), 0.0);
}

}  // namespace
}  // namespace hydrosteer::model
