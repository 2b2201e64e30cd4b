#include "load_context.hpp"

#include "hydrosteer/model/key_suggestion.hpp"

#include <algorithm>
#include <numeric>

#include <fmt/format.h>

namespace hydrosteer::io::detail {

namespace {
SourcePosition from_region(const std::string& file, const toml::source_region& region) {
  // A node or key from another source than the document (a `--set` override merged into it)
  // is named by that source alone: its line and column count in text the user did not write.
  if (region.path && !region.path->empty() && *region.path != file) return {*region.path, 0, 0};
  return {file, region.begin.line, region.begin.column};
}
}  // namespace

SourcePosition LoadContext::position(const toml::node& node) const {
  return from_region(file(), node.source());
}

SourcePosition LoadContext::position(const toml::key& key) const {
  return from_region(file(), key.source());
}

void LoadContext::fail(SourcePosition where, const std::string& key,
                       const std::string& message) const {
  throw InputError(std::move(where), key, message);
}

std::string_view type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

std::string_view closest(std::string_view key, std::span<const std::string_view> candidates) {
  return closest_key(key, candidates);  // one did-you-mean for every layer
}

std::string join(std::span<const std::string_view> items) {
  std::string text;
  for (const auto item : items) {
    if (!text.empty()) text += ", ";
    text += item;
  }
  return text;
}

std::string unknown_name_message(std::string_view name, std::span<const std::string_view> valid,
                                 std::string_view what) {
  const auto near = closest(name, valid);
  return fmt::format("'{}' is not {}{} valid: {}", name, what,
                     near.empty() ? std::string(";") : fmt::format("; did you mean '{}'?", near),
                     join(valid));
}

InputValue input_value(const toml::node& node) {
  InputValue v;
  v.type_name = type_name(node);
  if (const auto* f = node.as_floating_point()) {
    v.kind = InputValue::Kind::kFloat;
    v.number = f->get();
  } else if (const auto* i = node.as_integer()) {
    v.kind = InputValue::Kind::kInteger;
    v.integer = i->get();
    v.number = static_cast<double>(v.integer);
  } else if (const auto* b = node.as_boolean()) {
    v.kind = InputValue::Kind::kBoolean;
    v.boolean = b->get();
  } else if (const auto* s = node.as_string()) {
    v.kind = InputValue::Kind::kString;
    v.text = s->get();
  }
  return v;
}

std::string unknown_key_message(std::string_view key, std::span<const std::string_view> valid,
                                std::string_view what) {
  std::string text = "unknown " + std::string(what);
  if (const auto near = closest(key, valid); !near.empty()) {
    text += "; did you mean '" + std::string(near) + "'?";
  }
  text += valid.empty() ? std::string(" (this table takes no keys)")
                        : " valid: " + join(valid);
  return text;
}

toml::table parse_toml(std::string_view toml_text, const std::string& source_name) {
  try {
    return toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    throw InputError({source_name, e.source().begin.line, e.source().begin.column}, "",
                     fmt::format("TOML syntax error: {}", e.description()));
  }
}

}  // namespace hydrosteer::io::detail
