#pragma once
/// \file
/// All-or-nothing output files. Each output is first written to a hidden temporary file in the
/// destination's directory (same file system, so the final rename is atomic), and renamed into
/// place only when every file of the set has been written. If anything fails, or the set is
/// destroyed without `commit()`, the temporaries are removed: no partial output file is left,
/// and the destinations keep their earlier contents.
///
/// `commit()` first checks every destination (absent, or a regular file: never a directory,
/// FIFO, socket or device node), flushes each temporary to disk (fsync: a full disk is reported
/// here, not discovered later), keeps a hard-linked backup of each destination that exists, and
/// renames; if any rename fails, the backups are put back, so the earlier set is restored whole.
///
/// SIGINT, SIGTERM and SIGHUP: the first AtomicFileSet installs handlers (where the
/// disposition is the default) that remove every live temporary and then end the process as
/// the signal would have; a signal that arrives during commit() is held until the renames are
/// done (or undone), so an interrupted run leaves either the earlier set or the new one.

#include <filesystem>
#include <string>
#include <vector>

namespace hydrosteer::io {

class AtomicFileSet {
 public:
  AtomicFileSet() = default;
  ~AtomicFileSet();
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;

  /// Reserves the temporary path to write `destination`'s content to.
  [[nodiscard]] std::filesystem::path add(const std::filesystem::path& destination);

  /// Renames every temporary onto its destination; throws io::OutputError on failure, after
  /// restoring the destinations' earlier contents and removing the temporaries (all or nothing).
  void commit();

  /// Removes the temporaries (also done by the destructor if not committed).
  void discard() noexcept;

 private:
  struct Entry {
    std::filesystem::path temporary;
    std::filesystem::path destination;
    int slot;  ///< index in the signal handler's list of live temporaries, -1 if none
  };
  std::vector<Entry> entries_;
  bool committed_ = false;
};

/// Why `path` may not be written over ("a FIFO", "a directory", ...), or empty if it is absent
/// or a regular file (a symbolic link is judged by what it points to).
[[nodiscard]] std::string unwritable_kind(const std::filesystem::path& path);

}  // namespace hydrosteer::io
