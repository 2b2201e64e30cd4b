// Loads the matio plug-in (mat_plugin_abi.h) on the first .mat and hands it the value trees.
#include "mat_file.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <string_view>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "mat_plugin_abi.h"

#ifndef HYDROSTEER_MAT_PLUGIN_FILE
#error "HYDROSTEER_MAT_PLUGIN_FILE (the plug-in's file name) is set by src/io/CMakeLists.txt"
#endif

namespace hydrosteer::io::detail {

namespace {

struct Plugin {
  std::filesystem::path path;
  hydrosteer_mat_write_fn write = nullptr;
};

/// The directory of the running executable (/proc/self/exe), or empty.
std::filesystem::path executable_directory() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path{} : exe.parent_path();
}

/// Where to look, in order (docs/architecture.md, "The matio plug-in"):
///  1. $HYDROSTEER_MATIO_PLUGIN, a file, when set (and then only there);
///  2. next to the executable's lib dir: <bin>/../lib/hydrosteer/ (the installed CLI, and every
///     program of the build tree, whose bin/ and lib/hydrosteer/ mirror the install);
///  3. the bare file name: LD_LIBRARY_PATH and the program's RUNPATH (a program linking the
///     installed hydrosteer::io gets <prefix>/lib/hydrosteer there from the exported target);
///  4. the configured install directory, then the build tree's (programs elsewhere, e.g. a
///     Python interpreter loading an extension).
std::vector<std::string> candidates() {
  if (const char* explicit_file = std::getenv("HYDROSTEER_MATIO_PLUGIN");
      explicit_file != nullptr && *explicit_file != '\0') {
    return {explicit_file};
  }
  std::vector<std::string> out;
  if (const auto bin = executable_directory(); !bin.empty()) {
    out.push_back((bin / HYDROSTEER_MAT_PLUGIN_RELATIVE_DIR / HYDROSTEER_MAT_PLUGIN_FILE)
                      .lexically_normal()
                      .string());
  }
  out.emplace_back(HYDROSTEER_MAT_PLUGIN_FILE);
  out.push_back(std::string(HYDROSTEER_MAT_PLUGIN_INSTALL_DIR "/") + HYDROSTEER_MAT_PLUGIN_FILE);
  out.push_back(std::string(HYDROSTEER_MAT_PLUGIN_BUILD_DIR "/") + HYDROSTEER_MAT_PLUGIN_FILE);
  return out;
}

Plugin load_plugin() {
  std::string tried;
  for (const auto& candidate : candidates()) {
    void* handle = ::dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* error = ::dlerror();
      std::string_view why = error != nullptr ? error : "not loadable";
      if (why.starts_with(candidate + ": ")) why.remove_prefix(candidate.size() + 2);
      tried += fmt::format("\n  {}: {}", candidate, why);
      continue;
    }
    // Never dlclose'd: it stays loaded for the rest of the process, like a linked library.
    const auto abi = reinterpret_cast<hydrosteer_mat_plugin_abi_fn>(
        ::dlsym(handle, HYDROSTEER_MAT_PLUGIN_ABI_SYMBOL));
    const auto write = reinterpret_cast<hydrosteer_mat_write_fn>(
        ::dlsym(handle, HYDROSTEER_MAT_PLUGIN_WRITE_SYMBOL));
    if (abi == nullptr || write == nullptr || abi() != HYDROSTEER_MAT_PLUGIN_ABI) {
      tried += fmt::format("\n  {}: not a hydrosteer matio plug-in of ABI {}", candidate,
                           HYDROSTEER_MAT_PLUGIN_ABI);
      ::dlclose(handle);
      continue;
    }
    Dl_info info{};
    std::filesystem::path where = candidate;
    if (::dladdr(reinterpret_cast<void*>(write), &info) != 0 && info.dli_fname != nullptr) {
      where = info.dli_fname;
    }
    return {where, write};
  }
  throw OutputError(fmt::format(
      "cannot write .mat files: the matio plug-in {} could not be loaded (it is installed in "
      "<prefix>/lib/hydrosteer/; HYDROSTEER_MATIO_PLUGIN=FILE names it explicitly); looked "
      "in:{}",
      HYDROSTEER_MAT_PLUGIN_FILE, tried));
}

/// Loaded once per process; a failed load is retried on the next .mat (and fails the same way
/// unless the file appeared).
const Plugin& plugin() {
  static std::mutex mutex;
  static std::optional<Plugin> loaded;
  const std::lock_guard lock(mutex);
  if (!loaded) loaded = load_plugin();
  return *loaded;
}

/// The C view of one value; `storage` keeps the children's arrays alive.
hydrosteer_mat_value to_c(const MatValue& value,
                          std::vector<std::vector<hydrosteer_mat_value>>& storage) {
  hydrosteer_mat_value out{};
  out.name = value.name.c_str();
  if (const auto* column = std::get_if<MatColumn>(&value.value)) {
    out.kind = HYDROSTEER_MAT_DOUBLE;
    out.data = column->values.data();
    out.rows = column->values.size();
    out.cols = 1;
  } else if (const auto* row = std::get_if<MatRow>(&value.value)) {
    out.kind = HYDROSTEER_MAT_DOUBLE;
    out.data = row->data();
    out.rows = row->empty() ? 0 : 1;
    out.cols = row->size();
  } else if (const auto* flag = std::get_if<bool>(&value.value)) {
    out.kind = HYDROSTEER_MAT_LOGICAL;
    out.logical = *flag ? 1 : 0;
  } else if (const auto* text = std::get_if<std::string>(&value.value)) {
    out.kind = HYDROSTEER_MAT_TEXT;
    out.text = text->c_str();
  } else {
    const auto& fields = std::get<MatStruct>(value.value);
    std::vector<hydrosteer_mat_value> children;
    children.reserve(fields.size());
    for (const auto& field : fields) children.push_back(to_c(field, storage));
    storage.push_back(std::move(children));
    out.kind = HYDROSTEER_MAT_STRUCT;
    out.fields = storage.back().data();
    out.field_count = storage.back().size();
  }
  return out;
}

}  // namespace

std::filesystem::path mat_plugin_path() { return plugin().path; }

void write_mat_file(const std::filesystem::path& file, MatVersion version,
                    const std::vector<MatValue>& variables) {
  const Plugin& matio = plugin();
  // A struct's fields live in `storage`; when it grows, the inner vectors move and keep their
  // buffers, so the pointers handed out stay valid.
  std::vector<std::vector<hydrosteer_mat_value>> storage;
  std::vector<hydrosteer_mat_value> top;
  top.reserve(variables.size());
  for (const auto& variable : variables) top.push_back(to_c(variable, storage));
  std::array<char, 512> error{};
  if (matio.write(file.c_str(), version == MatVersion::kV73 ? 1 : 0, top.data(), top.size(),
                  error.data(), error.size()) != 0) {
    throw OutputError(error.data());
  }
}

}  // namespace hydrosteer::io::detail
