#include "hydrosteer/io/error.hpp"

#include <fmt/format.h>

namespace hydrosteer::io {

std::string SourcePosition::describe() const {
  if (line == 0) return file;
  if (column == 0) return fmt::format("{}:{}", file, line);
  return fmt::format("{}:{}:{}", file, line, column);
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

}  // namespace hydrosteer::io
