#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::io {

namespace {
/// The text is written in chunks of about this size, so writing a long trace needs constant
/// memory beyond the trace itself (docs/cli.md, "Guarantees").
constexpr std::size_t kChunkBytes = std::size_t{1} << 20;
}  // namespace

void write_trace_csv(const std::filesystem::path& file, const sim::TraceRecorder& trace) {
  std::FILE* raw = std::fopen(file.c_str(), "w");
  if (raw == nullptr) {
    throw OutputError(fmt::format("cannot create {}: {}", file.string(), std::strerror(errno)));
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(raw, &std::fclose);
  const auto fail = [&file](int error) {
    return OutputError(fmt::format("cannot write {}: {}", file.string(), std::strerror(error)));
  };
  fmt::memory_buffer buffer;
  const auto flush = [&] {
    if (std::fwrite(buffer.data(), 1, buffer.size(), out.get()) != buffer.size()) {
      throw fail(errno);
    }
    buffer.clear();
  };
  const auto& names = trace.column_names();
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
    if (buffer.size() >= kChunkBytes) flush();
  }
  flush();
  // fclose reports what the last buffered write met (a full disk, a file size limit).
  if (std::fclose(out.release()) != 0) throw fail(errno);
}

}  // namespace hydrosteer::io
