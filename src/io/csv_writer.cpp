#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::io {

void write_trace_csv(const std::filesystem::path& file, const sim::TraceRecorder& trace) {
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(std::fopen(file.c_str(), "w"),
                                                           &std::fclose);
  if (!out) throw OutputError(fmt::format("cannot create {}", file.string()));
  const auto& names = trace.column_names();
  fmt::memory_buffer buffer;
  for (std::size_t c = 0; c < names.size(); ++c) {
    fmt::format_to(std::back_inserter(buffer), "{}{}", c == 0 ? "" : ",", names[c]);
  }
  buffer.push_back('\n');
  for (std::size_t r = 0; r < trace.rows(); ++r) {
    for (std::size_t c = 0; c < names.size(); ++c) {
      // "{}" is the shortest representation that round-trips (fmt's Dragonbox).
      fmt::format_to(std::back_inserter(buffer), "{}{}", c == 0 ? "" : ",", trace.column(c)[r]);
    }
    buffer.push_back('\n');
  }
  if (std::fwrite(buffer.data(), 1, buffer.size(), out.get()) != buffer.size() ||
      std::fflush(out.get()) != 0) {
    throw OutputError(fmt::format("cannot write {}", file.string()));
  }
}

}  // namespace hydrosteer::io
