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
#include "plugin_loader.hpp"

#ifndef HYDROSTEER_MAT_PLUGIN_FILE
#error "HYDROSTEER_MAT_PLUGIN_FILE (the plug-in's file name) is set by src/io/CMakeLists.txt"
#endif

namespace hydrosteer::io::detail {

namespace {

struct Plugin {
  std::filesystem::path path;
  hydrosteer_mat_write_fn write = nullptr;
};

Plugin load_plugin() {
  // Where to look (docs/architecture.md, "Plug-ins"): $HYDROSTEER_MATIO_PLUGIN when set; the
  // executable's <bin>/../lib/hydrosteer/ (the installed CLI, and every program of the build
  // tree); LD_LIBRARY_PATH and RUNPATH (a program linking the installed hydrosteer::io); the
  // install directory, then the build tree's (e.g. a Python interpreter loading an extension).
  const PluginSearch search{"HYDROSTEER_MATIO_PLUGIN",        HYDROSTEER_MAT_PLUGIN_FILE,
                            HYDROSTEER_MAT_PLUGIN_RELATIVE_DIR, HYDROSTEER_MAT_PLUGIN_INSTALL_DIR,
                            HYDROSTEER_MAT_PLUGIN_BUILD_DIR,  HYDROSTEER_MAT_PLUGIN_ABI_SYMBOL,
                            HYDROSTEER_MAT_PLUGIN_ABI};
  std::string where;
  std::string tried;
  if (void* handle = open_plugin(search, where, tried); handle != nullptr) {
    const auto write = reinterpret_cast<hydrosteer_mat_write_fn>(
        ::dlsym(handle, HYDROSTEER_MAT_PLUGIN_WRITE_SYMBOL));
    if (write != nullptr) return {where, write};
    tried += fmt::format("\n  {}: has no {}", where, HYDROSTEER_MAT_PLUGIN_WRITE_SYMBOL);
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
  } else if (const auto* matrix = std::get_if<MatMatrix>(&value.value)) {
    out.kind = HYDROSTEER_MAT_DOUBLE;
    out.data = matrix->column_major.data();
    out.rows = matrix->rows;
    out.cols = matrix->cols;
  } else if (const auto* list = std::get_if<MatTextList>(&value.value)) {
    std::vector<hydrosteer_mat_value> items;
    items.reserve(list->items.size());
    for (const auto& item : list->items) {
      hydrosteer_mat_value v{};
      v.name = value.name.c_str();
      v.kind = HYDROSTEER_MAT_TEXT;
      v.text = item.c_str();
      items.push_back(v);
    }
    storage.push_back(std::move(items));
    out.kind = HYDROSTEER_MAT_TEXT_CELL;
    out.fields = storage.back().data();
    out.field_count = storage.back().size();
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
