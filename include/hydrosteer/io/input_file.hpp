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
#include <filesystem>
#include <string>
#include <string_view>

namespace hydrosteer::io {

/// Size limits of the inputs (docs/cli.md, "Guarantees"). A scenario is a page of TOML; a
/// sampled profile of 10^6 rows with a few columns is about 30 MB.
inline constexpr std::size_t kMaxScenarioFileBytes = std::size_t{4} << 20;  // 4 MiB
inline constexpr std::size_t kMaxCsvFileBytes = std::size_t{64} << 20;      // 64 MiB
inline constexpr std::size_t kMaxGainsFileBytes = std::size_t{1} << 20;     // 1 MiB

/// The whole content of `file`, after the checks above; `what` names the format in messages
/// ("scenario file", "CSV file", "gains file").
[[nodiscard]] std::string read_text_file(const std::filesystem::path& file, std::string_view what,
                                         std::size_t max_bytes);

/// Checks that `content` is UTF-8 text; otherwise throws InputError naming what it looks like
/// (`source` is the file name for the message). Used by read_text_file, and by parsers given
/// text directly (fuzz targets, tests).
void require_text(std::string_view content, const std::string& source, std::string_view what);

/// `text` made safe to quote in a message: at most `max_chars` characters, anything that is
/// not printable ASCII written as `\xNN`, an ellipsis when cut.
[[nodiscard]] std::string printable(std::string_view text, std::size_t max_chars = 40);

}  // namespace hydrosteer::io
