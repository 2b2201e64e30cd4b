#include "hydrosteer/rt/key_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <string_view>

#include <fmt/format.h>
#include <sodium.h>

namespace hydrosteer::rt {

namespace {

constexpr std::string_view kKeyFilePrefix = "hydrosteer-psk-v1 ";
constexpr std::size_t kHexDigits = 2 * sizeof(PreSharedKey::bytes);
/// The longest file read: prefix, hex, newline; one byte more tells a longer file apart.
constexpr std::size_t kMaxKeyFileBytes = kKeyFilePrefix.size() + kHexDigits + 1;

void ensure_sodium() {
  if (sodium_init() < 0) throw KeyFileError("libsodium could not be initialised");
}

/// Closes a descriptor when it goes out of scope.
struct FileDescriptor {
  int fd = -1;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

std::string errno_text() { return std::strerror(errno); }

}  // namespace

PreSharedKey generate_key() {
  ensure_sodium();
  PreSharedKey key;
  randombytes_buf(key.bytes.data(), key.bytes.size());
  return key;
}

void write_key_file(const std::filesystem::path& path, const PreSharedKey& key,
                    KeyOverwrite overwrite) {
  ensure_sodium();
  const std::filesystem::path directory =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::string temporary =
      (directory / fmt::format(".{}.tmp.XXXXXX", path.filename().string())).string();
  FileDescriptor file{::mkstemp(temporary.data())};  // mode 0600, whatever the umask
  if (file.fd < 0) {
    throw KeyFileError(fmt::format("cannot create a key file in '{}': {}", directory.string(),
                                   errno_text()));
  }
  std::array<char, kHexDigits + 1> hex{};
  sodium_bin2hex(hex.data(), hex.size(), key.bytes.data(), key.bytes.size());
  const std::string line = fmt::format("{}{}\n", kKeyFilePrefix, hex.data());
  sodium_memzero(hex.data(), hex.size());
  const auto fail = [&](const std::string& what) {
    const std::string reason = errno_text();
    ::unlink(temporary.c_str());
    throw KeyFileError(fmt::format("cannot write key file '{}': {}: {}", path.string(), what,
                                   reason));
  };
  if (::fchmod(file.fd, S_IRUSR | S_IWUSR) != 0) fail("chmod 0600");
  if (::write(file.fd, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
    fail("write");
  }
  if (::fsync(file.fd) != 0) fail("fsync");
  if (overwrite == KeyOverwrite::kRefuse) {
    // link(2) fails with EEXIST if the destination exists: the check and the creation are one
    // atomic step, so a key written meanwhile by someone else is not replaced either.
    if (::link(temporary.c_str(), path.c_str()) != 0) {
      const int error = errno;
      ::unlink(temporary.c_str());
      if (error == EEXIST) {
        throw KeyFileError(fmt::format(
            "key file '{}' already exists; it was not changed (pass --force to replace it, "
            "and give the new key to both sides)",
            path.string()));
      }
      errno = error;
      throw KeyFileError(fmt::format("cannot write key file '{}': {}", path.string(),
                                     errno_text()));
    }
    ::unlink(temporary.c_str());
  } else if (::rename(temporary.c_str(), path.c_str()) != 0) {
    fail("rename");
  }
  // Make the new directory entry durable too.
  FileDescriptor dir{::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  if (dir.fd >= 0) (void)::fsync(dir.fd);
}

PreSharedKey read_key_file(const std::filesystem::path& path) {
  ensure_sodium();
  // O_NOFOLLOW: a symbolic link is refused, never followed (whoever can replace the link
  // chooses the key; ssh refuses such key files too).
  FileDescriptor file{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW)};
  if (file.fd < 0 && errno == ELOOP) {
    throw KeyFileError(fmt::format(
        "key file '{}' is a symbolic link; refusing to use it (give the key file itself)",
        path.string()));
  }
  if (file.fd < 0) {
    throw KeyFileError(fmt::format("cannot open key file '{}': {} (create one with "
                                   "`hydrosteer keygen --out {}`)",
                                   path.string(), errno_text(), path.string()));
  }
  struct stat info {};
  if (::fstat(file.fd, &info) != 0) {
    throw KeyFileError(fmt::format("cannot stat key file '{}': {}", path.string(), errno_text()));
  }
  if (!S_ISREG(info.st_mode)) {
    throw KeyFileError(fmt::format("key file '{}' is not a regular file", path.string()));
  }
  if (info.st_uid != ::geteuid()) {
    throw KeyFileError(fmt::format("key file '{}' is owned by uid {}, not by this user (uid {}); "
                                   "refusing to use it",
                                   path.string(), info.st_uid, ::geteuid()));
  }
  if ((info.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    throw KeyFileError(fmt::format(
        "permissions {:04o} for key file '{}' are too open: a pre-shared key must not be "
        "accessible by group or others; refusing to use it (run `chmod 600 {}`)",
        info.st_mode & 07777, path.string(), path.string()));
  }
  std::array<char, kMaxKeyFileBytes + 1> text{};
  std::size_t size = 0;
  while (size < text.size()) {
    const ssize_t n = ::read(file.fd, text.data() + size, text.size() - size);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw KeyFileError(fmt::format("cannot read key file '{}': {}", path.string(), errno_text()));
    }
    if (n == 0) break;
    size += static_cast<std::size_t>(n);
  }
  const std::string_view content(text.data(), size);
  const auto malformed = [&] {
    return KeyFileError(fmt::format("key file '{}' is malformed: expected one line '{}' followed "
                                    "by {} hex digits (as `hydrosteer keygen` writes)",
                                    path.string(), kKeyFilePrefix, kHexDigits));
  };
  std::string_view hex = content;
  if (!hex.starts_with(kKeyFilePrefix)) throw malformed();
  hex.remove_prefix(kKeyFilePrefix.size());
  if (hex.ends_with('\n')) hex.remove_suffix(1);
  if (hex.size() != kHexDigits) throw malformed();
  PreSharedKey key;
  std::size_t decoded = 0;
  if (sodium_hex2bin(key.bytes.data(), key.bytes.size(), hex.data(), hex.size(), nullptr,
                     &decoded, nullptr) != 0 ||
      decoded != key.bytes.size()) {
    throw malformed();
  }
  sodium_memzero(text.data(), text.size());
  // A key whose 32 bytes are all one value (all zero, say) is a placeholder, not a key: a
  // random one is that with probability 2^-248.
  bool uniform = true;
  for (const std::uint8_t b : key.bytes) uniform = uniform && b == key.bytes[0];
  if (uniform) {
    sodium_memzero(key.bytes.data(), key.bytes.size());
    throw KeyFileError(fmt::format(
        "key file '{}' holds a key whose 32 bytes are all the same value: not a secret; "
        "refusing to use it (create a key with `hydrosteer keygen --out {}`)",
        path.string(), path.string()));
  }
  return key;
}

}  // namespace hydrosteer::rt
