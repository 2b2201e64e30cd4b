#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::io {

namespace {
/// The text is written in chunks of about this size, so writing a long trace needs constant
/// memory beyond the trace itself (docs/cli.md, "Guarantees"); a 6 s trace (2 MB) takes two.
constexpr std::size_t kChunkBytes = std::size_t{1} << 20;
/// The longest shortest-round-trip double: "-2.2250738585072014e-308" is 24 characters.
constexpr std::size_t kMaxNumberChars = 32;
}  // namespace

void write_trace_csv(const std::filesystem::path& file, const sim::TraceRecorder& trace,
                     std::string_view comment) {
  std::FILE* raw = std::fopen(file.c_str(), "w");
  if (raw == nullptr) {
    throw OutputError(fmt::format("cannot create {}: {}", file.string(), std::strerror(errno)));
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(raw, &std::fclose);
  const auto fail = [&file](int error) {
    return OutputError(fmt::format("cannot write {}: {}", file.string(), std::strerror(error)));
  };
  for (std::size_t from = 0; from < comment.size();) {  // "# " lines before the header
    const std::size_t to = std::min(comment.find('\n', from), comment.size());
    const std::string line = fmt::format("# {}\n", comment.substr(from, to - from));
    if (std::fwrite(line.data(), 1, line.size(), out.get()) != line.size()) throw fail(errno);
    from = to + 1;
  }
  const auto& names = trace.column_names();
  std::vector<const double*> columns;
  columns.reserve(names.size());
  for (std::size_t c = 0; c < names.size(); ++c) columns.push_back(trace.column(c).data());
  // One row at most: every column's number and its separator.
  const std::size_t row_bytes = names.size() * (kMaxNumberChars + 1) + 1;
  std::size_t header_bytes = 1;
  for (const auto& name : names) header_bytes += name.size() + 1;
  std::vector<char> buffer(kChunkBytes + std::max(row_bytes, header_bytes));
  char* const begin = buffer.data();
  char* const end = begin + buffer.size();
  char* at = begin;
  const auto flush = [&] {
    const auto size = static_cast<std::size_t>(at - begin);
    if (std::fwrite(begin, 1, size, out.get()) != size) throw fail(errno);
    at = begin;
  };
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (c != 0) *at++ = ',';
    at = std::copy(names[c].begin(), names[c].end(), at);
  }
  *at++ = '\n';
  for (std::size_t r = 0; r < trace.rows(); ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c != 0) *at++ = ',';
      // Without a format, to_chars writes the shortest text that reads back to the same
      // double (fixed or scientific, whichever is shorter); "inf", "nan" for the others.
      at = std::to_chars(at, end, columns[c][r]).ptr;
    }
    *at++ = '\n';
    if (static_cast<std::size_t>(at - begin) >= kChunkBytes) flush();
  }
  flush();
  // fclose reports what the last buffered write met (a full disk, a file size limit).
  if (std::fclose(out.release()) != 0) throw fail(errno);
}

}  // namespace hydrosteer::io
