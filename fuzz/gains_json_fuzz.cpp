// libFuzzer target: the gains JSON reader (analysis::parse_gains_json, what
// `reproduce --gains FILE` reads). Any input must end in gains or the reader's documented
// error (std::invalid_argument or io::InputError).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/io/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)hydrosteer::analysis::parse_gains_json(text, "fuzz.json");
  } catch (const std::invalid_argument&) {
    // the expected outcome for invalid input
  } catch (const hydrosteer::io::InputError&) {
    // the same, once the reader reports file:line
  }
  return 0;
}
