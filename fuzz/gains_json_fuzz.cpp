// libFuzzer target: the gains JSON reader (io::parse_gains_json, what `reproduce --gains FILE`
// and `ctl set-gains FILE` read), in both of its layouts. Any input must end in gains or the
// reader's documented error, io::InputError with file:line.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const auto layout : {hydrosteer::io::GainsLayout::kList,
                            hydrosteer::io::GainsLayout::kListOrSingle}) {
    try {
      (void)hydrosteer::io::parse_gains_json(text, "fuzz.json", 1.0e-3, layout);
    } catch (const hydrosteer::io::InputError&) {
      // the expected outcome for invalid input
    }
  }
  return 0;
}
