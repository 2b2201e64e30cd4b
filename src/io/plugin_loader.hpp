#pragma once
// Private to the io layer: finds and dlopen's one of io's plug-ins (the matio writer, the MPI
// transport), the same way for each, so an installed program and one in the build tree find
// theirs alike (docs/architecture.md, "Plug-ins").

#include <string>
#include <vector>

namespace hydrosteer::io::detail {

/// Where a plug-in may be, and how to recognise it.
struct PluginSearch {
  const char* environment_variable;  ///< names the file explicitly when set (then only there)
  const char* file_name;             ///< "libhydrosteer_matio.so"
  const char* relative_dir;          ///< from the executable's directory: "../lib/hydrosteer"
  const char* install_dir;           ///< the configured install directory
  const char* build_dir;             ///< the build tree's directory
  const char* abi_symbol;            ///< int (*)(void) returning the plug-in's ABI number
  int abi;                           ///< the number this io expects
};

/// The candidates, in order: $ENV when set (then only it); <exe dir>/<relative_dir>/<file>;
/// the bare file name (LD_LIBRARY_PATH, RUNPATH); install_dir; build_dir.
[[nodiscard]] std::vector<std::string> plugin_candidates(const PluginSearch& search);

/// The first candidate that loads and reports the expected ABI: its handle (never closed, like
/// a linked library) and, in `where`, its path. nullptr if none: `tried` lists each candidate
/// with why it was refused.
[[nodiscard]] void* open_plugin(const PluginSearch& search, std::string& where,
                                std::string& tried);

}  // namespace hydrosteer::io::detail
