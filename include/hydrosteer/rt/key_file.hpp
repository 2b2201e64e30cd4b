#pragma once
/// \file
/// The HIL link's pre-shared key and its file. The file is one line,
/// `hydrosteer-psk-v1 <64 hex digits>`, mode 0600. As ssh does with private keys, a key file
/// that its group or others may read (or write) is refused, and so is one owned by another user,
/// a symbolic link (never followed) and a key whose bytes are all one value (all zero).
/// `write_key_file` writes atomically (a temporary in the same directory, then a link or rename),
/// so a reader never sees half a key and an existing key is never replaced unless asked.

#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

namespace hydrosteer::rt {

/// 256-bit key of the XChaCha20-Poly1305 AEAD (secure_link.hpp).
struct PreSharedKey {
  std::array<std::uint8_t, 32> bytes{};
};

/// A key file that cannot be used: missing, unreadable, too open, malformed. `what()` says which
/// and what to do.
class KeyFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A fresh key from libsodium's CSPRNG.
[[nodiscard]] PreSharedKey generate_key();

enum class KeyOverwrite { kRefuse, kReplace };

/// Writes `key` to `path` with mode 0600, atomically. kRefuse: an existing `path` is an error
/// (checked atomically with link(2), no race). Throws KeyFileError.
void write_key_file(const std::filesystem::path& path, const PreSharedKey& key,
                    KeyOverwrite overwrite = KeyOverwrite::kRefuse);

/// Reads and checks a key file (regular file, owned by this user, no group/other permission
/// bits, exact format). Throws KeyFileError.
[[nodiscard]] PreSharedKey read_key_file(const std::filesystem::path& path);

}  // namespace hydrosteer::rt
