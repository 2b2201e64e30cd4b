#include "hydrosteer/io/runtime_config.hpp"

#include <gtest/gtest.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"

namespace hydrosteer::io {
namespace {

TEST(RuntimeConfig, ReadsRuntimeSupervisorAndFaultTables) {
  const RuntimeConfig c = parse_runtime_config(R"(
[runtime]
fifo_priority = 80
overrun_policy = "skip"
[supervisor]
stuck_ticks = 25
safe_ramp_V_per_s = 200.0
[faults.p1_nan]
kind = "sensor_nan"
channel = "pressure1"
start_s = 1.5
duration_s = 0.2
[faults.valve]
kind = "stuck_valve"
voltage_V = 4.0
start_s = 3.0
)", "test.toml");
  EXPECT_EQ(c.runtime.fifo_priority, 80);
  EXPECT_EQ(c.runtime.overrun_policy, rt::OverrunPolicy::kSkip);
  EXPECT_EQ(c.supervisor.stuck_ticks, 25);
  EXPECT_EQ(c.supervisor.safe_ramp_V_per_s, 200.0);
  ASSERT_EQ(c.faults.size(), 2u);
  EXPECT_EQ(c.faults[0].name, "p1_nan");
  EXPECT_EQ(std::get<rt::SensorNanFault>(c.faults[0].kind).channel, rt::SensorChannel::kPressure1);
  EXPECT_EQ(c.faults[0].start_s, 1.5);
  EXPECT_EQ(c.faults[0].duration_s, 0.2);
  EXPECT_EQ(std::get<rt::StuckValveFault>(c.faults[1].kind).voltage_V, 4.0);
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_runtime_config(text, "bad.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RuntimeConfig, ErrorsNameTheLineTheKeyAndWhatIsValid) {
  const std::string kind = error_of("[faults.x]\nkind = \"sensor_nann\"\n");
  EXPECT_NE(kind.find("bad.toml:2"), std::string::npos) << kind;
  EXPECT_NE(kind.find("sensor_nan"), std::string::npos) << kind;
  const std::string key = error_of("[faults.x]\nkind = \"sensor_nan\"\nchanel = \"position\"\n");
  EXPECT_NE(key.find("faults.x.chanel"), std::string::npos) << key;
  const std::string channel = error_of("[faults.x]\nkind = \"sensor_nan\"\nchannel = \"speed\"\n");
  EXPECT_NE(channel.find("position"), std::string::npos) << channel;
  EXPECT_NE(error_of("[supervisor]\nmax_stall_s = 0\n").find("supervisor.max_stall_s"),
            std::string::npos);
  EXPECT_NE(error_of("[runtime]\nfifo_priority = 100\n").find("runtime.fifo_priority"),
            std::string::npos);
  EXPECT_NE(error_of("[supervisor]\nenvelope_margin_m = 0.5\n").find("half the stroke"),
            std::string::npos);
  EXPECT_NE(error_of("[faults.x]\nchannel = \"position\"\n").find("needs kind"), std::string::npos);
}

TEST(RuntimeConfig, SimulateAcceptsAndValidatesTheRuntimeTablesToo) {
  EXPECT_NO_THROW((void)parse_scenario("[supervisor]\nstuck_ticks = 5\n", "s.toml"));
  EXPECT_THROW((void)parse_scenario("[supervisor]\nstuck = 5\n", "s.toml"), InputError);
}

TEST(RuntimeConfig, GainsAndOutputLimitsThatCannotBeRightAreRefused) {
  // Issue 22 item 9: gains of 1e300 and output_limit_V = 1e6 were accepted.
  const std::string huge_gain =
      error_of("[controller]\ntype = \"absmc-do\"\nk1_per_s = 1e300\n");
  EXPECT_NE(huge_gain.find("k1_per_s"), std::string::npos) << huge_gain;
  EXPECT_NE(huge_gain.find("at most 1e+12"), std::string::npos) << huge_gain;
  const std::string huge_pid = error_of("[controller]\ntype = \"pid\"\nproportional_V_per_m = 1e300\n");
  EXPECT_NE(huge_pid.find("proportional_V_per_m"), std::string::npos) << huge_pid;
  const std::string limit = error_of("[controller]\ntype = \"pid\"\noutput_limit_V = 1e6\n");
  EXPECT_NE(limit.find("controller.output_limit_V"), std::string::npos) << limit;
  EXPECT_NE(limit.find("D/A's range"), std::string::npos) << limit;
  // What can be right still loads: the paper's gains, a limit inside the D/A's range.
  EXPECT_EQ(error_of("[controller]\ntype = \"pid\"\noutput_limit_V = 8.0\n"), "");
  EXPECT_EQ(error_of("[controller]\ntype = \"absmc-do\"\nk1_per_s = 1e6\n"), "");
}

TEST(RuntimeConfig, CommandLineFaultsUseTheSameLoader) {
  const rt::FaultSpec f =
      parse_fault_option("sensor_offset:channel=position,offset=0.002,start_s=2", "cli_1");
  EXPECT_EQ(f.name, "cli_1");
  EXPECT_EQ(std::get<rt::SensorOffsetFault>(f.kind).offset, 0.002);
  EXPECT_EQ(f.start_s, 2.0);
  EXPECT_NO_THROW((void)parse_fault_option("supply_loss", "cli_2"));
  EXPECT_THROW((void)parse_fault_option("sensor_nan:channel", "cli_3"), InputError);
  EXPECT_THROW((void)parse_fault_option("warp_core_breach", "cli_4"), InputError);
  EXPECT_THROW((void)parse_fault_option("sensor_nan:start_s=-1", "cli_5"), InputError);
}

}  // namespace
}  // namespace hydrosteer::io
