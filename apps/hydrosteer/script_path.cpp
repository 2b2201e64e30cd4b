#include "script_path.hpp"

#include <stdexcept>

#ifndef HYDROSTEER_SCRIPT_DIR_FROM_BIN
#error "HYDROSTEER_SCRIPT_DIR_FROM_BIN: set by apps/hydrosteer/CMakeLists.txt"
#endif

namespace hydrosteer::cli {

std::filesystem::path script_dir() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    throw std::runtime_error("cannot locate the hydrosteer executable (/proc/self/exe: " +
                         error.message() + "); give the script directory explicitly");
  }
  return (exe.parent_path() / HYDROSTEER_SCRIPT_DIR_FROM_BIN).lexically_normal();
}

std::filesystem::path script_path(const std::string& name, const std::filesystem::path& dir) {
  const std::filesystem::path path = (dir.empty() ? script_dir() : dir) / name;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::runtime_error("script " + name + " not found: looked at " + path.string() +
                         " (installed: <prefix>/share/hydrosteer/python/; build tree: "
                         "<build>/share/hydrosteer/python/, made by cmake's configure step)");
  }
  return path;
}

}  // namespace hydrosteer::cli
