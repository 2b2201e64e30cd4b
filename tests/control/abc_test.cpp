#include "hydrosteer/control/abc.hpp"

#include <gtest/gtest.h>

#include "closed_loop_support.hpp"

namespace hydrosteer::control {
namespace {

TEST(Abc, EstimatesStayInTheirProjectionBoxesUnderAHardScenario) {
  // +20 kg (paper 4.2.2) and a 1000 N random load force (paper 4.2.3) at once, with adaptation
  // gains 100x the defaults (theta3's, 0 by default, set to 100) so that the unprojected laws
  // would leave any physical range.
  AbcGains gains;
  gains.theta2_adaptation_per_m2 *= 100.0;
  gains.theta3_adaptation_s2_per_m2 = 100.0;
  gains.disturbance_adaptation_per_s2 *= 100.0;
  gains.input_gain_adaptation_s4_per_m2 *= 100.0;
  testing::RunOptions o;
  o.plant.load.mass_kg += 20.0;
  o.disturbance.profile = sim::RandomForce::make(1000.0, 0.5, 5.0, 8, 7, 1.5, 4.5);
  o.disturbance.on_s = 1.5;
  o.disturbance.off_s = 4.5;
  o.duration_s = 5.0;
  o.record = true;
  o.settle_s = 0.0;
  const auto stats = testing::run_tracking(gains, o);
  ASSERT_TRUE(std::isfinite(stats.max_abs_error_m));

  const Abc reference(gains, model::PlantParameters{}, 1.0e-3);  // for the boxes
  const ProjectionBox boxes[] = {reference.theta2_box(), reference.theta3_box(),
                                 reference.disturbance_box(), reference.input_gain_box()};
  bool touched_a_face = false;
  for (const auto& tick : stats.signals) {
    for (int i = 0; i < 4; ++i) {
      const double estimate = tick[3 + i];  // theta2, theta3, d, b in kSignalNames order
      ASSERT_GE(estimate, boxes[i].lower) << Abc::kSignalNames[3 + i];
      ASSERT_LE(estimate, boxes[i].upper) << Abc::kSignalNames[3 + i];
      touched_a_face |= estimate == boxes[i].lower || estimate == boxes[i].upper;
    }
  }
  EXPECT_TRUE(touched_a_face) << "the projection was never exercised: the test proves nothing";
}

TEST(Abc, StaysWithinThePaperPeakErrorUnderALoadStep) {
  // A 1000 N load step at 2 s (paper 4.2.3 uses a random 1000 N force): the observer's bias
  // state and d^ absorb it; the peak error must stay below the paper's ABC figure with +20 kg
  // (3.7 mm; its external-force figure is 9.1 mm).
  testing::RunOptions o;
  o.disturbance.profile = sim::ConstantForce{1000.0};
  o.disturbance.on_s = 2.0;
  const auto stats = testing::run_tracking(AbcGains{}, o);
  EXPECT_LT(stats.max_abs_error_m, 3.7e-3);  // paper's ABC peak with +20 kg; external: 9.1 mm
}

TEST(Abc, GainReplacementKeepsEstimatesAndRejectsBoxChanges) {
  Abc controller(AbcGains{}, model::PlantParameters{}, 1.0e-3);
  AbcGains other;
  other.k3_per_s = 80.0;
  EXPECT_TRUE(controller.set_gains(other));
  other.parameter_bound_ratio = 5.0;
  EXPECT_FALSE(controller.set_gains(other));
  EXPECT_EQ(controller.estimates().input_gain_ratio, 1.0);
}

}  // namespace
}  // namespace hydrosteer::control
