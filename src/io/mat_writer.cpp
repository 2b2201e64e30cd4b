// The trace as a .mat: the value tree is built here, the matio plug-in writes it (mat_file.hpp).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hydrosteer/io/trace_writers.hpp"
#include "hydrosteer/version.hpp"
#include "mat_file.hpp"

namespace hydrosteer::io {

namespace {

/// A JSON value as a MAT value: object -> struct (fields in key order), number -> double,
/// boolean -> logical, string -> char row, array of numbers -> row vector (any other array:
/// its JSON text), null -> [].
detail::MatValue from_json(std::string name, const nlohmann::json& value) {
  if (value.is_object()) {
    detail::MatStruct fields;
    for (const auto& item : value.items()) fields.push_back(from_json(item.key(), item.value()));
    return {std::move(name), std::move(fields)};
  }
  if (value.is_boolean()) return {std::move(name), value.get<bool>()};
  if (value.is_number()) return {std::move(name), detail::MatRow{value.get<double>()}};
  if (value.is_string()) return {std::move(name), value.get<std::string>()};
  if (value.is_array()) {
    detail::MatRow numbers;
    for (const auto& v : value) {
      if (!v.is_number()) return {std::move(name), value.dump()};
      numbers.push_back(v.get<double>());
    }
    return {std::move(name), std::move(numbers)};
  }
  return {std::move(name), detail::MatRow{}};
}

}  // namespace

std::string_view to_string(TraceFormat format) noexcept {
  switch (format) {
    case TraceFormat::kNone: return "none";
    case TraceFormat::kCsv: return "csv";
    case TraceFormat::kMat: return "mat";
    case TraceFormat::kAll: return "all";
  }
  return "all";
}

std::optional<TraceFormat> trace_format_named(std::string_view name) noexcept {
  for (const TraceFormat format : kTraceFormats) {
    if (to_string(format) == name) return format;
  }
  return std::nullopt;
}

std::vector<std::string> trace_format_names() {
  std::vector<std::string> names;
  for (const TraceFormat format : kTraceFormats) names.emplace_back(to_string(format));
  return names;
}

void write_trace_mat(const std::filesystem::path& file, const sim::TraceRecorder& trace,
                     MatVersion version, std::string_view settings_json) {
  detail::MatStruct columns;
  const auto& names = trace.column_names();
  columns.reserve(names.size());
  for (std::size_t c = 0; c < names.size(); ++c) {
    columns.push_back({names[c], detail::MatColumn{trace.column(c)}});
  }
  std::vector<detail::MatValue> variables{{"trace", std::move(columns)}};
  if (!settings_json.empty()) {
    variables.push_back(from_json("settings", nlohmann::json::parse(settings_json)));
    variables.push_back({"hydrosteer", detail::MatStruct{
                                           {"version", std::string(hydrosteer::version())},
                                           {"git_commit", std::string(hydrosteer::git_commit())}}});
  }
  detail::write_mat_file(file, version, variables);
}

}  // namespace hydrosteer::io
