// libFuzzer target: the scenario TOML loader (io::parse_scenario), as `simulate --config` and
// `check --config` call it. Any input must end in a scenario or an io::InputError; anything
// else (a crash, another exception, a sanitizer report, a hang) is a bug. Relative CSV paths
// resolve against tests/io/data, so the seeds' CSV references load real files.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto scenario = hydrosteer::io::parse_scenario(text, "fuzz.toml", HYDROSTEER_FUZZ_DATA_DIR);
    (void)scenario;
  } catch (const hydrosteer::io::InputError&) {
    // the expected outcome for invalid input
  }
  return 0;
}
