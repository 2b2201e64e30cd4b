#include "hydrosteer/io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <system_error>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"

namespace hydrosteer::io {

namespace {
// Unique within the process (counter) and across processes (pid).
std::string temporary_name(const std::filesystem::path& destination) {
  static std::atomic<unsigned> counter{0};
  return fmt::format(".{}.tmp-{}-{}", destination.filename().string(), ::getpid(),
                     counter.fetch_add(1));
}
}  // namespace

AtomicFileSet::~AtomicFileSet() {
  if (!committed_) discard();
}

std::filesystem::path AtomicFileSet::add(const std::filesystem::path& destination) {
  const auto directory = destination.parent_path().empty() ? std::filesystem::path(".")
                                                           : destination.parent_path();
  Entry entry{directory / temporary_name(destination), destination};
  entries_.push_back(entry);
  return entry.temporary;
}

void AtomicFileSet::commit() {
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    std::error_code ec;
    std::filesystem::rename(entries_[i].temporary, entries_[i].destination, ec);
    if (ec) {
      // All or nothing: take back the files of this set already renamed into place.
      for (std::size_t j = 0; j < entries_.size(); ++j) {
        std::error_code ignored;
        std::filesystem::remove(j < i ? entries_[j].destination : entries_[j].temporary, ignored);
      }
      committed_ = true;
      throw OutputError(fmt::format("cannot write {}: {}", entries_[i].destination.string(),
                                    ec.message()));
    }
  }
  committed_ = true;
}

void AtomicFileSet::discard() noexcept {
  for (const auto& entry : entries_) {
    std::error_code ignored;
    std::filesystem::remove(entry.temporary, ignored);
  }
  entries_.clear();
}

}  // namespace hydrosteer::io
