// `hydrosteer keygen`'s key file: mode 0600, atomic, no silent overwrite, and refused when group
// or others may read it (as ssh refuses such private keys).
#include "hydrosteer/rt/key_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>

#include "../io/io_test_support.hpp"

namespace hydrosteer::rt {
namespace {

using hydrosteer::testing::TempDir;

mode_t mode_of(const std::filesystem::path& p) {
  struct stat info {};
  EXPECT_EQ(::stat(p.c_str(), &info), 0);
  return info.st_mode & 07777;
}

TEST(KeyFile, WritesMode0600AndReadsTheSameKeyBack) {
  TempDir dir;
  const auto path = dir.path() / "link.key";
  const mode_t old_umask = ::umask(0);  // even a permissive umask must not widen the mode
  const PreSharedKey key = generate_key();
  write_key_file(path, key);
  ::umask(old_umask);
  EXPECT_EQ(mode_of(path), 0600);
  EXPECT_EQ(read_key_file(path).bytes, key.bytes);
  // Only the key file is left: no temporary beside it.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(KeyFile, TwoGeneratedKeysDiffer) {
  EXPECT_NE(generate_key().bytes, generate_key().bytes);
}

TEST(KeyFile, RefusesToOverwriteUnlessAskedAndThenReplaces) {
  TempDir dir;
  const auto path = dir.path() / "link.key";
  const PreSharedKey first = generate_key();
  write_key_file(path, first);
  const PreSharedKey second = generate_key();
  EXPECT_THROW(write_key_file(path, second), KeyFileError);
  EXPECT_EQ(read_key_file(path).bytes, first.bytes);  // untouched
  write_key_file(path, second, KeyOverwrite::kReplace);
  EXPECT_EQ(read_key_file(path).bytes, second.bytes);
  EXPECT_EQ(mode_of(path), 0600);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(KeyFile, AKeyGroupOrOthersCanAccessIsRefusedAsSshDoes) {
  TempDir dir;
  const auto path = dir.path() / "link.key";
  write_key_file(path, generate_key());
  for (const mode_t mode : {0640, 0604, 0660, 0610, 0644}) {
    ASSERT_EQ(::chmod(path.c_str(), mode), 0);
    try {
      (void)read_key_file(path);
      ADD_FAILURE() << "mode " << std::oct << mode << " accepted";
    } catch (const KeyFileError& e) {
      EXPECT_NE(std::string(e.what()).find("too open"), std::string::npos) << e.what();
    }
  }
  ASSERT_EQ(::chmod(path.c_str(), 0400), 0);  // read-only for the owner is fine
  EXPECT_NO_THROW((void)read_key_file(path));
}

TEST(KeyFile, MissingOrMalformedFilesAreClearErrors) {
  TempDir dir;
  try {
    (void)read_key_file(dir.path() / "absent.key");
    ADD_FAILURE();
  } catch (const KeyFileError& e) {
    EXPECT_NE(std::string(e.what()).find("hydrosteer keygen"), std::string::npos) << e.what();
  }
  const auto write = [&](const std::string& name, const std::string& text) {
    const auto p = dir.path() / name;
    std::ofstream(p) << text;
    ::chmod(p.c_str(), 0600);
    return p;
  };
  std::string hex;
  for (int i = 0; i < 4; ++i) hex += "0123456789abcdef";
  EXPECT_NO_THROW((void)read_key_file(write("ok.key", "hydrosteer-psk-v1 " + hex + "\n")));
  EXPECT_THROW((void)read_key_file(write("short.key", "hydrosteer-psk-v1 " + hex.substr(2) + "\n")),
               KeyFileError);
  EXPECT_THROW((void)read_key_file(write("long.key", "hydrosteer-psk-v1 " + hex + "aa\n")),
               KeyFileError);
  EXPECT_THROW((void)read_key_file(write("prefix.key", "other-v1 " + hex + "\n")), KeyFileError);
  EXPECT_THROW((void)read_key_file(write("nonhex.key", "hydrosteer-psk-v1 " + std::string(64, 'z') + "\n")),
               KeyFileError);
  EXPECT_THROW((void)read_key_file(dir.path()), KeyFileError);  // a directory
}

TEST(KeyFile, ASymbolicLinkToAKeyFileIsRefusedNeverFollowed) {
  TempDir dir;
  const auto real = dir.path() / "real.key";
  write_key_file(real, generate_key());
  const auto link = dir.path() / "link.key";
  std::filesystem::create_symlink(real, link);
  EXPECT_NO_THROW((void)read_key_file(real));
  try {
    (void)read_key_file(link);
    ADD_FAILURE() << "a symlinked key file was accepted";
  } catch (const KeyFileError& e) {
    EXPECT_NE(std::string(e.what()).find("symbolic link"), std::string::npos) << e.what();
  }
}

TEST(KeyFile, AnAllZeroOrUniformKeyIsRefused) {
  TempDir dir;
  for (const char digit : {'0', 'f', 'a'}) {
    const auto p = dir.path() / (std::string("uniform_") + digit + ".key");
    std::ofstream(p) << "hydrosteer-psk-v1 " << std::string(64, digit) << "\n";
    ::chmod(p.c_str(), 0600);
    try {
      (void)read_key_file(p);
      ADD_FAILURE() << "the key of all " << digit << " digits was accepted";
    } catch (const KeyFileError& e) {
      EXPECT_NE(std::string(e.what()).find("all the same value"), std::string::npos) << e.what();
    }
  }
  PreSharedKey zero;  // all zero
  EXPECT_NO_THROW(write_key_file(dir.path() / "zero.key", zero));  // writing is not the check
  EXPECT_THROW((void)read_key_file(dir.path() / "zero.key"), KeyFileError);
}

}  // namespace
}  // namespace hydrosteer::rt
