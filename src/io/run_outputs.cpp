#include "hydrosteer/io/run_outputs.hpp"

#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "hydrosteer/io/atomic_file.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/summary.hpp"

namespace hydrosteer::io {

std::vector<std::filesystem::path> write_run_outputs(const std::filesystem::path& directory,
                                                     const sim::Scenario& scenario,
                                                     const RunOutcome& outcome,
                                                     MatVersion mat_version,
                                                     const std::vector<ExtraOutput>& extra) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) {
    throw OutputError(fmt::format("cannot create directory {}: {}", directory.string(),
                                  ec.message()));
  }
  std::vector<std::filesystem::path> files{directory / "trace.csv", directory / "trace.mat",
                                           directory / "summary.json"};
  AtomicFileSet set;
  if (!outcome.trace) throw std::logic_error("write_run_outputs: the run recorded no trace");
  write_trace_csv(set.add(files[0]), *outcome.trace);
  write_trace_mat(set.add(files[1]), *outcome.trace, mat_version);
  write_summary_json(set.add(files[2]), scenario, outcome);
  for (const auto& e : extra) {
    files.push_back(directory / e.file_name);
    const auto temporary = set.add(files.back());
    std::ofstream out(temporary, std::ios::binary);
    out << e.content;
    out.close();
    if (!out) throw OutputError(fmt::format("cannot write {}", files.back().string()));
  }
  set.commit();
  return files;
}

}  // namespace hydrosteer::io
