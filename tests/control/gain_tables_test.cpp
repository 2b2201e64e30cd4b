// The gains tables of the laws (Describe<> next to each gains struct): the rows the backstepping
// laws share are one declaration (BacksteppingRows), and the real-time bounds check allocates
// nothing.
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/control/gain_validation.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::control {
namespace {

TEST(SharedRows, TheBacksteppingLawsReadTheSameRowsForTheSharedGains) {
  // BacksteppingRows is written once; each law's table holds its rows, typed for the law.
  std::vector<std::string> abc_docs;
  std::vector<std::string> absmc_docs;
  const auto shared = [](std::string_view key) {
    return key == "k1_per_s" || key == "k2_per_s" || key == "min_radicand_fraction" ||
           key == "differentiator_lipschitz_m_per_s2" || key == "observer_bandwidth_rad_per_s" ||
           key == "output_limit_V" || key == "state_acquisition";
  };
  for_each_field<AbcGains>([&](const auto& row) {
    if (shared(row.key)) {
      abc_docs.emplace_back(std::string(row.key) + ": " + std::string(row.doc));
    }
  });
  for_each_field<AbsmcDoGains>([&](const auto& row) {
    if (shared(row.key)) {
      absmc_docs.emplace_back(std::string(row.key) + ": " + std::string(row.doc));
    }
  });
  EXPECT_EQ(abc_docs.size(), 7u);
  EXPECT_EQ(abc_docs, absmc_docs);
}

TEST(GainTables, TheRealTimeBoundsCheckAllocatesNothing) {
  const AbsmcDoGains absmc;
  const AbcGains abc;
  const ArcLesoGains arc;
  bool ok = true;
  const testing::AllocationScope counter;
  for (int i = 0; i < 100; ++i) {
    ok = ok && gains_within_bounds(absmc) && gains_within_bounds(abc) && gains_within_bounds(arc);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(ok);
  static_assert(row_of<AbsmcDoGains, "observer_substeps">().upper == 64);
}

}  // namespace
}  // namespace hydrosteer::control
