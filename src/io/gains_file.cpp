// The gains JSON reader. nlohmann::json has no source positions, so the text goes through its
// SAX interface with an input iterator that records how far the lexer has read: every value
// and key then gets the byte offset where it starts (the first character after the previous
// event that is not whitespace, ',' or ':'), and errors name file:line:column. The values are
// assigned through the gains' Describe<> rows (field_reader.hpp), as the TOML loader does.
#include "hydrosteer/io/gains_file.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <optional>
#include <unordered_map>
#include <utility>
#include <variant>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "field_reader.hpp"
#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/input_file.hpp"

namespace hydrosteer::io {
namespace {

using detail::InputValue;

/// A JSON value and the byte offset where it starts; a member of an object also keeps its key
/// and where the key starts.
struct JsonNode {
  enum class Type : std::uint8_t {
    kNull, kBoolean, kInteger, kUnsigned, kFloat, kString, kArray, kObject
  };
  Type type = Type::kNull;
  std::size_t offset = 0;
  bool boolean = false;
  std::int64_t integer = 0;
  std::uint64_t unsigned_integer = 0;
  double floating = 0.0;
  std::string text;          ///< kString
  std::string key;           ///< a member of an object: its key
  std::size_t key_offset = 0;
  std::vector<JsonNode> items;  ///< kArray elements, kObject members, in file order
};

JsonNode node_of(JsonNode::Type type, std::size_t offset = 0) {
  JsonNode n;
  n.type = type;
  n.offset = offset;
  return n;
}

/// The deepest container the format has: the document object (1), its "controllers" array
/// (2), a controller object (3). Deeper containers are kept empty (whatever they hold, they
/// are an error where they stand), so nesting costs neither memory nor time.
constexpr std::size_t kMaxKeptDepth = 3;

std::string_view type_name(const JsonNode& node) {
  switch (node.type) {
    case JsonNode::Type::kNull: return "null";
    case JsonNode::Type::kBoolean: return "a boolean";
    case JsonNode::Type::kInteger:
    case JsonNode::Type::kUnsigned: return "an integer";
    case JsonNode::Type::kFloat: return "a floating-point number";
    case JsonNode::Type::kString: return "a string";
    case JsonNode::Type::kArray: return "an array";
    case JsonNode::Type::kObject: return "an object";
  }
  return "a value";
}

/// file:line:column of byte `offset` (line and column 1-based; the column counts UTF-8
/// characters).
SourcePosition position_of(std::string_view text, std::size_t offset, const std::string& file) {
  offset = std::min(offset, text.size());
  const std::string_view before = text.substr(0, offset);
  const auto line = 1 + std::count(before.begin(), before.end(), '\n');
  const std::size_t newline = before.rfind('\n');
  const std::size_t line_start = newline == std::string_view::npos ? 0 : newline + 1;
  const auto column =
      1 + std::count_if(before.begin() + static_cast<std::ptrdiff_t>(line_start), before.end(),
                        [](char c) { return (static_cast<unsigned char>(c) & 0xC0U) != 0x80U; });
  return {file, static_cast<std::uint32_t>(line), static_cast<std::uint32_t>(column)};
}

/// What the lexer reads, one character at a time: each step records how far it has got.
class CountingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  CountingIterator(const char* at, const char** consumed) : at_(at), consumed_(consumed) {}
  reference operator*() const { return *at_; }
  CountingIterator& operator++() {
    *consumed_ = ++at_;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator before = *this;
    ++*this;
    return before;
  }
  friend bool operator==(const CountingIterator& a, const CountingIterator& b) {
    return a.at_ == b.at_;
  }

 private:
  const char* at_;
  const char** consumed_;
};

/// A syntax error, a duplicate key or a number beyond a double, found while parsing.
struct ParseFailure {
  std::size_t offset = 0;
  std::string key;  ///< key path, when known
  std::string message;
};

/// Builds the JsonNode tree from nlohmann's SAX events.
class TreeBuilder {
 public:
  using json = nlohmann::json;

  TreeBuilder(std::string_view text, const char* const* consumed)
      : text_(text), consumed_(consumed) {}

  // --- nlohmann::json_sax interface -----------------------------------------------------------
  bool null() { return scalar(JsonNode{}); }
  bool boolean(bool value) {
    JsonNode n = node_of(JsonNode::Type::kBoolean);
    n.boolean = value;
    return scalar(std::move(n));
  }
  bool number_integer(json::number_integer_t value) {
    JsonNode n = node_of(JsonNode::Type::kInteger);
    n.integer = value;
    return scalar(std::move(n));
  }
  bool number_unsigned(json::number_unsigned_t value) {
    JsonNode n = node_of(JsonNode::Type::kUnsigned);
    n.unsigned_integer = value;
    return scalar(std::move(n));
  }
  bool number_float(json::number_float_t value, const json::string_t& /*text*/) {
    JsonNode n = node_of(JsonNode::Type::kFloat);
    n.floating = value;
    return scalar(std::move(n));
  }
  bool string(json::string_t& value) {
    JsonNode n = node_of(JsonNode::Type::kString);
    n.text = std::move(value);
    return scalar(std::move(n));
  }
  // Binary values are not produced by JSON text.
  bool binary(json::binary_t& /*value*/) { return scalar(JsonNode{}); }
  bool start_object(std::size_t /*elements*/) { return open(JsonNode::Type::kObject); }
  bool start_array(std::size_t /*elements*/) { return open(JsonNode::Type::kArray); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(json::string_t& key) {
    const std::size_t at = token_start();
    if (skip_depth_ > 0) return true;
    Frame& frame = frames_.back();
    const auto [first, inserted] = frame.keys.try_emplace(key, at);
    if (!inserted) {
      const SourcePosition earlier = position_of(text_, first->second, "");
      failure_ = ParseFailure{
          at, member_path(frame, key),
          fmt::format("duplicate key (first given at line {}, column {}); each key may be "
                      "given once",
                      earlier.line, earlier.column)};
      return false;
    }
    pending_key_ = std::move(key);
    pending_key_offset_ = at;
    return true;
  }
  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const nlohmann::detail::exception& error) {
    ParseFailure f;
    if (error.id == 406) {  // out_of_range.406: a number beyond a double, e.g. 4e444
      f.offset = token_start();
      if (skip_depth_ == 0 && !frames_.empty()) {
        const Frame& frame = frames_.back();
        f.key = frame.node->type == JsonNode::Type::kObject
                    ? member_path(frame, pending_key_)
                    : fmt::format("{}[{}]", frame.path, frame.node->items.size());
      }
      f.message = fmt::format(
          "{} is beyond the range of a double (magnitude at most {:g})",
          printable(number_text(f.offset), 40), std::numeric_limits<double>::max());
    } else {
      f.offset = position > 0 ? position - 1 : 0;
      f.message = "JSON syntax error: " + printable(strip_prefix(error.what()), 200);
    }
    failure_ = std::move(f);
    return false;
  }

  [[nodiscard]] const JsonNode& root() const { return root_; }
  [[nodiscard]] const std::optional<ParseFailure>& failure() const { return failure_; }

 private:
  struct Frame {
    JsonNode* node;
    std::string path;  ///< key path of the container ("", "controllers", "controllers[1]")
    std::unordered_map<std::string, std::size_t> keys;  ///< object: key -> offset
  };

  /// Offset of the token of the current event; moves the scan past it.
  std::size_t token_start() {
    std::size_t at = scanned_;
    if (at == 0 && text_.starts_with("\xEF\xBB\xBF")) at = 3;  // the lexer skips a BOM
    while (at < text_.size() && (text_[at] == ' ' || text_[at] == '\t' || text_[at] == '\n' ||
                                 text_[at] == '\r' || text_[at] == ',' || text_[at] == ':')) {
      ++at;
    }
    scanned_ = static_cast<std::size_t>(*consumed_ - text_.data());
    return at;
  }

  static std::string member_path(const Frame& frame, std::string_view key) {
    return frame.path.empty() ? std::string(key) : frame.path + "." + std::string(key);
  }

  /// The characters of the number starting at `offset`.
  [[nodiscard]] std::string_view number_text(std::size_t offset) const {
    std::size_t end = offset;
    while (end < text_.size() && std::string_view("+-.0123456789eE").find(text_[end]) !=
                                     std::string_view::npos) {
      ++end;
    }
    return text_.substr(std::min(offset, text_.size()), end - std::min(offset, end));
  }

  /// "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error ..." ->
  /// "syntax error ..." (the position is given as file:line:column instead).
  static std::string strip_prefix(std::string_view what) {
    if (what.starts_with("[json.exception.")) {
      if (const auto close = what.find("] "); close != std::string_view::npos) {
        what.remove_prefix(close + 2);
      }
    }
    if (what.starts_with("parse error")) {
      if (const auto colon = what.find(": "); colon != std::string_view::npos) {
        what.remove_prefix(colon + 2);
      }
    }
    return std::string(what);
  }

  /// Adds `node` where the parse stands (the root, an array element or an object member).
  JsonNode* add(JsonNode node) {
    if (frames_.empty()) {
      root_ = std::move(node);
      return &root_;
    }
    JsonNode& parent = *frames_.back().node;
    if (parent.type == JsonNode::Type::kObject) {
      node.key = std::move(pending_key_);
      node.key_offset = pending_key_offset_;
    }
    parent.items.push_back(std::move(node));
    return &parent.items.back();
  }

  bool scalar(JsonNode node) {
    node.offset = token_start();
    if (skip_depth_ == 0) (void)add(std::move(node));
    return true;
  }

  bool open(JsonNode::Type type) {
    const std::size_t at = token_start();
    if (skip_depth_ > 0) {
      ++skip_depth_;
      return true;
    }
    std::string path;
    if (!frames_.empty()) {
      const Frame& parent = frames_.back();
      path = parent.node->type == JsonNode::Type::kObject
                 ? member_path(parent, pending_key_)
                 : fmt::format("{}[{}]", parent.path, parent.node->items.size());
    }
    JsonNode* node = add(node_of(type, at));
    if (frames_.size() + 1 > kMaxKeptDepth) {
      skip_depth_ = 1;  // kept empty: an error where it stands, whatever it holds
      return true;
    }
    frames_.push_back({node, std::move(path), {}});
    return true;
  }

  bool close() {
    (void)token_start();
    if (skip_depth_ > 0) {
      --skip_depth_;
    } else {
      frames_.pop_back();
    }
    return true;
  }

  std::string_view text_;
  const char* const* consumed_;
  std::size_t scanned_ = 0;
  JsonNode root_;
  std::vector<Frame> frames_;
  std::size_t skip_depth_ = 0;
  std::string pending_key_;
  std::size_t pending_key_offset_ = 0;
  std::optional<ParseFailure> failure_;
};

InputValue input_value(const JsonNode& node) {
  InputValue v;
  v.type_name = type_name(node);
  switch (node.type) {
    case JsonNode::Type::kBoolean:
      v.kind = InputValue::Kind::kBoolean;
      v.boolean = node.boolean;
      break;
    case JsonNode::Type::kInteger:
      v.kind = InputValue::Kind::kInteger;
      v.integer = node.integer;
      v.number = static_cast<double>(node.integer);
      break;
    case JsonNode::Type::kUnsigned:
      v.kind = InputValue::Kind::kInteger;
      v.integer_fits =
          node.unsigned_integer <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
      v.integer = v.integer_fits ? static_cast<std::int64_t>(node.unsigned_integer) : 0;
      v.number = static_cast<double>(node.unsigned_integer);
      break;
    case JsonNode::Type::kFloat:
      v.kind = InputValue::Kind::kFloat;
      v.number = node.floating;
      break;
    case JsonNode::Type::kString:
      v.kind = InputValue::Kind::kString;
      v.text = node.text;
      break;
    default:
      break;
  }
  return v;
}

constexpr std::string_view kTypeKey = "type";
constexpr std::string_view kControllersKey = "controllers";

/// Checks the JsonNode tree against the format and the gains' tables.
class GainsReader {
 public:
  GainsReader(std::string_view text, const std::string& source, double control_period_s)
      : text_(text), source_(source), period_s_(control_period_s) {}

  [[noreturn]] void fail(std::size_t offset, const std::string& key,
                         const std::string& message) const {
    throw InputError(position_of(text_, offset, source_), key, message);
  }

  std::vector<control::ControllerConfig> document(const JsonNode& root, GainsLayout layout) const {
    const auto has = [&](std::string_view key) {
      return std::any_of(root.items.begin(), root.items.end(),
                         [&](const JsonNode& m) { return m.key == key; });
    };
    if (layout == GainsLayout::kListOrSingle && root.type == JsonNode::Type::kObject &&
        has(kTypeKey) && !has(kControllersKey)) {
      return {controller(root, "")};
    }
    if (root.type != JsonNode::Type::kObject) {
      fail(root.offset, "",
           fmt::format("expected an object {{\"controllers\": [...]}}, got {}", type_name(root)));
    }
    const JsonNode* list = nullptr;
    for (const JsonNode& member : root.items) {
      if (member.key == kControllersKey) {
        list = &member;
        continue;
      }
      const std::string_view valid[] = {kControllersKey};
      fail(member.key_offset, member.key, detail::unknown_key_message(member.key, valid));
    }
    if (list == nullptr) {
      fail(root.offset, std::string(kControllersKey),
           "missing: a gains file is {\"controllers\": [{\"type\": ..., ...}, ...]}");
    }
    if (list->type != JsonNode::Type::kArray) {
      fail(list->offset, std::string(kControllersKey),
           fmt::format("expected an array of controller objects, got {}", type_name(*list)));
    }
    if (list->items.empty()) {
      fail(list->offset, std::string(kControllersKey),
           "empty: give at least one controller {\"type\": ..., ...}");
    }
    std::vector<control::ControllerConfig> out;
    for (std::size_t i = 0; i < list->items.size(); ++i) {
      out.push_back(controller(list->items[i], fmt::format("{}[{}]", kControllersKey, i)));
    }
    return out;
  }

 private:
  static std::string member_path(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
  }

  control::ControllerConfig controller(const JsonNode& object, const std::string& path) const {
    constexpr auto names = control::controller_type_names();
    if (object.type != JsonNode::Type::kObject) {
      fail(object.offset, path,
           fmt::format("expected a controller object {{\"type\": ..., ...}}, got {}",
                       type_name(object)));
    }
    const auto type = std::find_if(object.items.begin(), object.items.end(),
                                   [](const JsonNode& m) { return m.key == kTypeKey; });
    const std::string type_path = member_path(path, kTypeKey);
    if (type == object.items.end()) {
      fail(object.offset, type_path,
           "missing: each controller names its law, one of: " + detail::join(names));
    }
    if (type->type != JsonNode::Type::kString) {
      fail(type->offset, type_path,
           fmt::format("expected a string, one of: {}; got {}", detail::join(names),
                       type_name(*type)));
    }
    std::optional<control::ControllerConfig> config;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      const auto try_one = [&]<std::size_t K>(std::integral_constant<std::size_t, K>) {
        using G = std::variant_alternative_t<K, control::ControllerConfig>;
        if (!config && type->text == G::kTypeName) config = gains<G>(object, path);
      };
      (try_one(std::integral_constant<std::size_t, I>{}), ...);
    }(std::make_index_sequence<std::variant_size_v<control::ControllerConfig>>{});
    if (!config) {
      fail(type->offset, type_path, detail::unknown_name_message(type->text, names, "a known type"));
    }
    // The rules between fields and the control period (control::validate, what the
    // controller's constructor checks): reported at the key they name, or at the object when
    // the file does not set that key.
    for (const FieldError& error : control::validate(*config, period_s_)) {
      const auto given = std::find_if(object.items.begin(), object.items.end(),
                                      [&](const JsonNode& m) { return m.key == error.key; });
      if (given != object.items.end()) {
        fail(given->offset, member_path(path, error.key), error.message);
      }
      fail(object.offset, member_path(path, error.key),
           fmt::format("{} (not given: its default {:g})", error.message, error.value));
    }
    return *config;
  }

  template <class G>
  G gains(const JsonNode& object, const std::string& path) const {
    G out{};
    for (const JsonNode& member : object.items) {
      if (member.key == kTypeKey) continue;
      bool found = false;
      for_each_field<G>([&](const auto& row) {
        if (found || row.key != member.key) return;
        found = true;
        if (const std::string error = detail::assign(row, input_value(member), out);
            !error.empty()) {
          fail(member.offset, member_path(path, member.key), error);
        }
      });
      if (!found) {
        std::vector<std::string_view> valid{kTypeKey};
        const auto keys = detail::keys_of<G>();
        valid.insert(valid.end(), keys.begin(), keys.end());
        fail(member.key_offset, member_path(path, member.key),
             detail::unknown_key_message(member.key, valid,
                                         fmt::format("key for type '{}'", G::kTypeName)));
      }
    }
    return out;
  }

  std::string_view text_;
  const std::string& source_;
  double period_s_;
};

}  // namespace

std::vector<control::ControllerConfig> parse_gains_json(std::string_view text,
                                                        const std::string& source,
                                                        double control_period_s,
                                                        GainsLayout layout) {
  // Text handed over directly (ctl set-gains through the socket, tests, the fuzz target) gets
  // the checks read_text_file makes of a file: size cap, and content that is not text named.
  if (text.size() > kMaxGainsFileBytes) {
    throw InputError({source}, "", fmt::format("a gains file is at most {} bytes, this is {}",
                                               kMaxGainsFileBytes, text.size()));
  }
  require_text(text, source, "gains file");
  const char* consumed = text.data();
  TreeBuilder builder(text, &consumed);
  const bool parsed = nlohmann::json::sax_parse(CountingIterator(text.data(), &consumed),
                                                CountingIterator(text.data() + text.size(), &consumed),
                                                &builder);
  const GainsReader reader(text, source, control_period_s);
  if (const auto& failure = builder.failure()) {
    reader.fail(failure->offset, failure->key, failure->message);
  }
  if (!parsed) reader.fail(text.size(), "", "JSON syntax error");  // no event said why
  return reader.document(builder.root(), layout);
}

std::vector<control::ControllerConfig> load_gains_file(const std::filesystem::path& file,
                                                       double control_period_s,
                                                       GainsLayout layout) {
  return parse_gains_json(read_text_file(file, "gains file", kMaxGainsFileBytes), file.string(),
                          control_period_s, layout);
}

void apply_gains_file(sim::Scenario& scenario, const std::filesystem::path& file) {
  const auto gains = load_gains_file(file, scenario.simulation.control_period_s);
  const auto type = [](const control::ControllerConfig& c) {
    return std::string(control::type_name(c));
  };
  if (gains.size() == 1) {
    scenario.controller = gains.front();
    scenario.open_loop = false;
    return;
  }
  std::vector<std::string> types;
  for (const auto& g : gains) {
    types.push_back(type(g));
    if (!scenario.open_loop && g.index() == scenario.controller.index()) {
      scenario.controller = g;
      return;
    }
  }
  throw InputError({file.string()}, "controllers",
                   fmt::format("no controller of type '{}' in the file (it has: {}); choose one "
                               "with --controller",
                               scenario.open_loop ? std::string("(open loop)")
                                                  : type(scenario.controller),
                               fmt::join(types, ", ")));
}


}  // namespace hydrosteer::io
