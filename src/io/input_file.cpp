#include "hydrosteer/io/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"

namespace hydrosteer::io {

namespace {

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) noexcept : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  [[nodiscard]] int get() const noexcept { return fd_; }
  [[nodiscard]] int release() noexcept {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_;
};

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe): its content has no end to check";
  if (S_ISCHR(mode)) return "a character device (such as /dev/zero or /dev/urandom)";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string size_text(std::size_t bytes) {
  if (bytes >= (std::size_t{1} << 20)) return fmt::format("{:g} MiB", static_cast<double>(bytes) / 1048576.0);
  if (bytes >= 1024) return fmt::format("{:g} KiB", static_cast<double>(bytes) / 1024.0);
  return fmt::format("{} bytes", bytes);
}

/// 1-based line and column of byte `offset`.
SourcePosition position_of(std::string_view content, std::size_t offset, const std::string& file) {
  std::uint32_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < content.size(); ++i) {
    if (content[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {file, line, column};
}

bool starts_with(std::string_view content, std::string_view magic) {
  return content.substr(0, magic.size()) == magic;
}

/// What well-known binary content this is, or empty.
std::string_view known_binary(std::string_view c) {
  using namespace std::string_view_literals;
  if (starts_with(c, "\xFF\xFE\x00\x00"sv) || starts_with(c, "\x00\x00\xFE\xFF"sv)) {
    return "UTF-32 text (byte-order mark); save it as UTF-8";
  }
  if (starts_with(c, "\xFF\xFE"sv) || starts_with(c, "\xFE\xFF"sv)) {
    return "UTF-16 text (byte-order mark); save it as UTF-8";
  }
  if (starts_with(c, "\x7F" "ELF"sv)) return "an ELF executable or library";
  if (starts_with(c, "MATLAB 5.0 MAT-file"sv)) return "a MATLAB MAT-file (binary)";
  if (starts_with(c, "\x89HDF\r\n\x1A\n"sv) ||
      (c.size() > 520 && c.substr(512, 8) == "\x89HDF\r\n\x1A\n"sv)) {
    return "an HDF5 file (e.g. a MATLAB 7.3 MAT-file)";
  }
  if (starts_with(c, "\x1F\x8B"sv)) return "gzip-compressed data";
  if (starts_with(c, "PK\x03\x04"sv)) {
    return "a zip archive (a spreadsheet such as .xlsx is one: export it as CSV)";
  }
  if (starts_with(c, "%PDF"sv)) return "a PDF document";
  return {};
}

/// Without a byte-order mark, UTF-16 of mostly-ASCII text has a NUL in every other byte.
bool looks_like_utf16(std::string_view c) {
  const std::size_t n = std::min<std::size_t>(c.size(), 512) & ~std::size_t{1};
  if (n < 4) return false;
  std::size_t even_nul = 0, odd_nul = 0;
  for (std::size_t i = 0; i < n; i += 2) {
    even_nul += c[i] == '\0';
    odd_nul += c[i + 1] == '\0';
  }
  const std::size_t pairs = n / 2;
  return 4 * even_nul >= 3 * pairs || 4 * odd_nul >= 3 * pairs;
}

/// Length of the valid UTF-8 sequence starting at `i`, or 0 if it is not one.
std::size_t utf8_sequence(std::string_view c, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(c[k]); };
  const unsigned char b = byte(i);
  std::size_t length = 0;
  std::uint32_t min = 0, code = 0;
  if (b < 0x80) return 1;
  if ((b & 0xE0) == 0xC0) {
    length = 2, min = 0x80, code = b & 0x1F;
  } else if ((b & 0xF0) == 0xE0) {
    length = 3, min = 0x800, code = b & 0x0F;
  } else if ((b & 0xF8) == 0xF0) {
    length = 4, min = 0x10000, code = b & 0x07;
  } else {
    return 0;
  }
  if (i + length > c.size()) return 0;
  for (std::size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    code = (code << 6) | (byte(i + k) & 0x3F);
  }
  if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return 0;
  return length;
}

}  // namespace

std::string printable(std::string_view text, std::size_t max_chars) {
  std::string out;
  std::size_t shown = 0;
  for (const char ch : text) {
    if (shown == max_chars) {
      out += "...";
      break;
    }
    const auto byte = static_cast<unsigned char>(ch);
    if (byte >= 0x20 && byte < 0x7F) {
      out += ch;
    } else {
      out += fmt::format("\\x{:02X}", byte);
    }
    ++shown;
  }
  return out;
}

namespace {

/// The checks on a file's beginning: well-known binary formats and UTF-16 without a mark.
void require_not_binary(std::string_view content, const std::string& source,
                        std::string_view what) {
  if (const auto binary = known_binary(content); !binary.empty()) {
    throw InputError({source}, "", fmt::format("not a {}: this is {}", what, binary));
  }
  if (content.find('\0') != std::string_view::npos && looks_like_utf16(content)) {
    throw InputError({source}, "",
                     fmt::format("not a {}: this is UTF-16 text (NUL in every other byte); save "
                                 "it as UTF-8",
                                 what));
  }
}

/// Every byte of `content` is UTF-8 text without control bytes; `first_line` is the line
/// `content` starts on and `first_offset` its byte offset in the file (for the messages).
void require_text_bytes(std::string_view content, const std::string& source,
                        std::string_view what, std::uint32_t first_line,
                        std::uintmax_t first_offset) {
  const auto where = [&](std::size_t i) {
    SourcePosition at = position_of(content, i, source);
    at.line += first_line - 1;
    return at;
  };
  for (std::size_t i = 0; i < content.size();) {
    const auto byte = static_cast<unsigned char>(content[i]);
    if (byte == 0) {
      throw InputError(where(i), "",
                       fmt::format("not a {}: binary data (a NUL byte at byte offset {})", what,
                                   first_offset + i));
    }
    if (byte < 0x20 && byte != '\t' && byte != '\n' && byte != '\r' && byte != '\f' &&
        byte != '\v') {
      throw InputError(where(i), "",
                       fmt::format("not a {}: binary data (control byte 0x{:02X})", what, byte));
    }
    const std::size_t length = utf8_sequence(content, i);
    if (length == 0) {
      throw InputError(where(i), "",
                       fmt::format("not a {}: not UTF-8 text (byte 0x{:02X}); save it as UTF-8",
                                   what, byte));
    }
    i += length;
  }
}

/// Opens `file` for reading after checking it is a regular file; returns the descriptor and
/// its size.
int open_regular_file(const std::filesystem::path& file, std::string_view what,
                      std::uintmax_t& size) {
  const std::string name = file.string();
  // O_NONBLOCK: opening a FIFO must not wait for a writer; the type is checked right after.
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    if (error == ENOENT) throw InputError({name}, "", fmt::format("cannot read {}: no such file", what));
    throw InputError({name}, "", fmt::format("cannot read {}: {}", what, std::strerror(error)));
  }
  FileDescriptor guard(fd);
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    throw InputError({name}, "", fmt::format("cannot read {}: {}", what, std::strerror(errno)));
  }
  if (!S_ISREG(info.st_mode)) {
    throw InputError({name}, "",
                     fmt::format("cannot read {}: it is {}; give a regular file", what,
                                 kind_of(info.st_mode)));
  }
  size = static_cast<std::uintmax_t>(info.st_size);
  return guard.release();
}

/// read(2) that retries on EINTR; throws InputError on failure.
std::size_t read_some(int fd, char* into, std::size_t bytes, const std::string& name,
                      std::string_view what) {
  while (true) {
    const ssize_t got = ::read(fd, into, bytes);
    if (got >= 0) return static_cast<std::size_t>(got);
    if (errno == EINTR) continue;
    throw InputError({name}, "", fmt::format("cannot read {}: {}", what, std::strerror(errno)));
  }
}

}  // namespace

void require_text(std::string_view content, const std::string& source, std::string_view what) {
  require_not_binary(content, source, what);
  require_text_bytes(content, source, what, 1, 0);
}

std::string read_text_file(const std::filesystem::path& file, std::string_view what,
                           std::size_t max_bytes) {
  const std::string name = file.string();
  std::uintmax_t size = 0;
  const FileDescriptor fd(open_regular_file(file, what, size));
  const auto too_large = [&](std::string_view size_text_) {
    return InputError({name}, "",
                      fmt::format("{} is too large: {}; the limit is {}", what, size_text_,
                                  size_text(max_bytes)));
  };
  if (size > max_bytes) throw too_large(size_text(static_cast<std::size_t>(size)));
  std::string content;
  content.reserve(static_cast<std::size_t>(size));
  char buffer[1 << 16];
  while (true) {
    const std::size_t got = read_some(fd.get(), buffer, sizeof buffer, name, what);
    if (got == 0) break;
    if (content.size() + got > max_bytes) {
      throw too_large("more than the limit (it grew while being read)");
    }
    content.append(buffer, got);
  }
  if (starts_with(content, "\xEF\xBB\xBF")) content.erase(0, 3);  // UTF-8 byte-order mark
  require_text(content, name, what);
  return content;
}

// --- TextLineReader ---------------------------------------------------------------------------

namespace {
constexpr std::size_t kBlockBytes = std::size_t{1} << 16;
}  // namespace

TextLineReader::TextLineReader(const std::filesystem::path& file, std::string_view what)
    : name_(file.string()), what_(what) {
  fd_ = open_regular_file(file, what, file_bytes_);
}

TextLineReader::~TextLineReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool TextLineReader::fill() {
  if (end_of_file_) return false;
  // Keep the unconsumed tail, then append one block.
  buffer_.erase(0, start_);
  start_ = 0;
  const std::size_t old_size = buffer_.size();
  buffer_.resize(old_size + kBlockBytes);
  const std::size_t got = read_some(fd_, buffer_.data() + old_size, kBlockBytes, name_, what_);
  buffer_.resize(old_size + got);
  if (got == 0) {
    end_of_file_ = true;
    return false;
  }
  if (first_block_) {
    first_block_ = false;
    if (starts_with(buffer_, "\xEF\xBB\xBF")) {  // UTF-8 byte-order mark
      start_ = 3;
      consumed_ = 3;
    }
    require_not_binary(std::string_view(buffer_).substr(start_), name_, what_);
  }
  return true;
}

bool TextLineReader::next(std::string_view& line) {
  const auto too_long = [&] {
    return InputError({name_, line_number_ + 1}, "",
                      fmt::format("not a {}: a line longer than {} (binary data or a file "
                                  "without line breaks)",
                                  what_, size_text(kMaxTextLineBytes)));
  };
  // Hands out buffer_[start_, stop) and consumes it up to `next_start`.
  const auto emit = [&](std::size_t stop, std::size_t next_start) {
    if (stop - start_ > kMaxTextLineBytes) throw too_long();
    if (line_number_ == std::numeric_limits<std::uint32_t>::max()) {
      throw InputError({name_, line_number_}, "",
                       fmt::format("{} has more than {} lines", what_, line_number_));
    }
    line = std::string_view(buffer_).substr(start_, stop - start_);
    ++line_number_;
    require_text_bytes(line, name_, what_, line_number_, consumed_);
    consumed_ += next_start - start_;
    start_ = next_start;
    return true;
  };
  std::size_t searched = start_;
  while (true) {
    const std::size_t newline = buffer_.find('\n', searched);
    // A NUL byte is reported where it is, not after a megabyte of binary data without a '\n'.
    const std::size_t stop = newline == std::string::npos ? buffer_.size() : newline;
    if (std::memchr(buffer_.data() + searched, '\0', stop - searched) != nullptr) {
      require_text_bytes(std::string_view(buffer_).substr(start_, stop - start_), name_, what_,
                         line_number_ + 1, consumed_);
    }
    if (newline != std::string::npos) return emit(newline, newline + 1);
    const std::size_t pending = buffer_.size() - start_;
    if (pending > kMaxTextLineBytes) throw too_long();
    if (!fill()) {
      if (buffer_.size() == start_) return false;
      return emit(buffer_.size(), buffer_.size());  // a last line without '\n'
    }
    searched = start_ + pending;  // fill() moved the pending bytes to start_
  }
}

}  // namespace hydrosteer::io
