// The trace as a .mat: the value tree is built here, the matio plug-in writes it (mat_file.hpp).
#include <vector>

#include "hydrosteer/io/trace_writers.hpp"
#include "mat_file.hpp"

namespace hydrosteer::io {

void write_trace_mat(const std::filesystem::path& file, const sim::TraceRecorder& trace,
                     MatVersion version) {
  detail::MatStruct columns;
  const auto& names = trace.column_names();
  columns.reserve(names.size());
  for (std::size_t c = 0; c < names.size(); ++c) {
    columns.push_back({names[c], detail::MatColumn{trace.column(c)}});
  }
  detail::write_mat_file(file, version, {{"trace", std::move(columns)}});
}

}  // namespace hydrosteer::io
