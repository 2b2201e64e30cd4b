#pragma once
/// \file
/// All-or-nothing output files. Each output is first written to a hidden temporary file in the
/// destination's directory (same file system, so the final rename is atomic), and renamed into
/// place only when every file of the set has been written. If anything fails, or the set is
/// destroyed without `commit()`, the temporaries are removed: no partial output file is left.

#include <filesystem>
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
  /// removing the set's files renamed so far and the remaining temporaries (all or nothing).
  void commit();

  /// Removes the temporaries (also done by the destructor if not committed).
  void discard() noexcept;

 private:
  struct Entry {
    std::filesystem::path temporary;
    std::filesystem::path destination;
  };
  std::vector<Entry> entries_;
  bool committed_ = false;
};

}  // namespace hydrosteer::io
