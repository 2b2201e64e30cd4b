#include "hydrosteer/io/error.hpp"

#include "hydrosteer/io/name_suggestion.hpp"
#include "hydrosteer/model/key_suggestion.hpp"

#include <fmt/format.h>

namespace hydrosteer::io {

std::string SourcePosition::describe() const {
  if (line == 0) return file;
  if (column == 0) return fmt::format("{}:{}", file, line);
  return fmt::format("{}:{}:{}", file, line, column);
}

void KeyPositions::remember(const std::string& path, SourcePosition where) {
  positions_.insert_or_assign(path, std::move(where));
}

SourcePosition KeyPositions::locate(std::string_view path) const {
  std::string_view probe = path;
  while (!probe.empty()) {
    if (const auto it = positions_.find(probe); it != positions_.end()) return it->second;
    const auto dot = probe.rfind('.');
    if (dot == std::string_view::npos) break;
    probe = probe.substr(0, dot);
  }
  return {file_, 0, 0};
}

namespace {
std::string compose(const SourcePosition& where, const std::string& key,
                    const std::string& message) {
  std::string text = where.describe();
  if (!text.empty()) text += ": ";
  if (!key.empty()) text += key + ": ";
  return text + message;
}
}  // namespace

InputError::InputError(SourcePosition where, std::string key, std::string message)
    : std::runtime_error(compose(where, key, message)),
      where_(std::move(where)),
      key_(std::move(key)),
      message_(std::move(message)) {}

std::string nearest_name(std::string_view word, std::span<const std::string_view> candidates) {
  return std::string(closest_key(word, candidates));
}

}  // namespace hydrosteer::io
