#include "plugin_loader.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <string_view>

#include <fmt/format.h>

namespace hydrosteer::io::detail {
namespace {

/// The directory of the running executable (/proc/self/exe), or empty.
std::filesystem::path executable_directory() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path{} : exe.parent_path();
}

}  // namespace

std::vector<std::string> plugin_candidates(const PluginSearch& search) {
  if (const char* explicit_file = std::getenv(search.environment_variable);
      explicit_file != nullptr && *explicit_file != '\0') {
    return {explicit_file};
  }
  std::vector<std::string> out;
  if (const auto bin = executable_directory(); !bin.empty()) {
    out.push_back((bin / search.relative_dir / search.file_name).lexically_normal().string());
  }
  out.emplace_back(search.file_name);
  out.push_back(std::string(search.install_dir) + "/" + search.file_name);
  out.push_back(std::string(search.build_dir) + "/" + search.file_name);
  return out;
}

void* open_plugin(const PluginSearch& search, std::string& where, std::string& tried) {
  using AbiFunction = int (*)();
  for (const auto& candidate : plugin_candidates(search)) {
    void* handle = ::dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* error = ::dlerror();
      std::string_view why = error != nullptr ? error : "not loadable";
      if (why.starts_with(candidate + ": ")) why.remove_prefix(candidate.size() + 2);
      tried += fmt::format("\n  {}: {}", candidate, why);
      continue;
    }
    const auto abi = reinterpret_cast<AbiFunction>(::dlsym(handle, search.abi_symbol));
    if (abi == nullptr || abi() != search.abi) {
      tried += fmt::format("\n  {}: not a hydrosteer plug-in of ABI {}", candidate, search.abi);
      ::dlclose(handle);
      continue;
    }
    where = candidate;
    Dl_info info{};
    if (::dladdr(reinterpret_cast<void*>(abi), &info) != 0 && info.dli_fname != nullptr) {
      where = info.dli_fname;
    }
    return handle;
  }
  return nullptr;
}

}  // namespace hydrosteer::io::detail
