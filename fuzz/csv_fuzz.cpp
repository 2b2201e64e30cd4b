// libFuzzer target: the CSV reader (io::parse_csv, then the sampled-profile checks that
// reference and force profiles go through). Any input must end in a table or an
// io::InputError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    hydrosteer::io::CsvTable table = hydrosteer::io::parse_csv(text, "fuzz.csv");
    const std::string column = table.header.back();
    (void)hydrosteer::io::profile_column(std::move(table), "fuzz.csv", column, 1.0e-3, 0.1,
                                         "reference.sample_period_s", "simulation.duration_s");
  } catch (const hydrosteer::io::InputError&) {
    // the expected outcome for invalid input
  }
  return 0;
}
