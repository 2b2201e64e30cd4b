#pragma once
/// \file
/// Reading an input file safely, for every text format hydrosteer reads (scenario TOML, CSV,
/// gains JSON). The file must be a regular file (a FIFO, a device such as /dev/zero or
/// /dev/urandom, a socket or a directory is refused before anything is read), at most
/// `max_bytes` long (checked from its size and again while reading, so a file that grows or a
/// file system that lies cannot make it unbounded), and UTF-8 text: content that is something
/// else is named for what it looks like (UTF-16 text, a MAT-file, an ELF binary, gzip or zip
/// data, binary data with a NUL byte) and never echoed raw. Errors are io::InputError with the
/// file and, where it helps, line and column.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace hydrosteer::io {

/// Size limits of the inputs read whole (docs/cli.md, "Guarantees"). A scenario is a page of
/// TOML. CSV files have no size limit: they are read as a stream (TextLineReader), and what
/// they may cost is the memory of the values kept (io/csv_reader.hpp).
inline constexpr std::size_t kMaxScenarioFileBytes = std::size_t{4} << 20;  // 4 MiB
inline constexpr std::size_t kMaxGainsFileBytes = std::size_t{1} << 20;     // 1 MiB
/// Longest line a streamed text file may have: a CSV row of kMaxCsvColumns values is far
/// shorter; a longer "line" is binary data or a file without line breaks.
inline constexpr std::size_t kMaxTextLineBytes = std::size_t{1} << 20;  // 1 MiB

/// The whole content of `file`, after the checks above; `what` names the format in messages
/// ("scenario file", "CSV file", "gains file").
[[nodiscard]] std::string read_text_file(const std::filesystem::path& file, std::string_view what,
                                         std::size_t max_bytes);

/// Checks that `content` is UTF-8 text; otherwise throws InputError naming what it looks like
/// (`source` is the file name for the message). Used by read_text_file, and by parsers given
/// text directly (fuzz targets, tests).
void require_text(std::string_view content, const std::string& source, std::string_view what);

/// A text file read line by line with read_text_file's checks, holding one block of the file
/// (64 KiB) and one line in memory whatever the file's length (logs of hours): a regular file
/// (checked before a byte is read), not known binary content or UTF-16 (checked on the first
/// block), every line UTF-8 text without control bytes (checked as it is read, reported with
/// its line and column), no line longer than kMaxTextLineBytes. A UTF-8 byte-order mark is
/// skipped. Errors are io::InputError.
class TextLineReader {
 public:
  TextLineReader(const std::filesystem::path& file, std::string_view what);
  ~TextLineReader();
  TextLineReader(const TextLineReader&) = delete;
  TextLineReader& operator=(const TextLineReader&) = delete;

  /// The next line without its line feed (a carriage return before it is kept); false at the
  /// end of the file. The view is valid until the next call.
  [[nodiscard]] bool next(std::string_view& line);
  /// 1-based number of the line `next` returned last.
  [[nodiscard]] std::uint32_t line_number() const noexcept { return line_number_; }
  /// The file's size when it was opened, and the bytes consumed so far.
  [[nodiscard]] std::uintmax_t file_bytes() const noexcept { return file_bytes_; }
  [[nodiscard]] std::uintmax_t bytes_consumed() const noexcept { return consumed_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  bool fill();
  std::string name_;
  std::string what_;
  int fd_ = -1;
  std::string buffer_;     // unconsumed bytes of the file
  std::size_t start_ = 0;  // first unconsumed byte of buffer_
  bool end_of_file_ = false;
  bool first_block_ = true;
  std::uint32_t line_number_ = 0;
  std::uintmax_t file_bytes_ = 0;
  std::uintmax_t consumed_ = 0;
};

/// `text` made safe to quote in a message: at most `max_chars` characters, anything that is
/// not printable ASCII written as `\xNN`, an ellipsis when cut.
[[nodiscard]] std::string printable(std::string_view text, std::size_t max_chars = 40);

}  // namespace hydrosteer::io
