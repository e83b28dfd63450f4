#include "io/formats/json/json_checks.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <iterator>
#include <set>

namespace relrad {

using nlohmann::json;

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Optimal string alignment: Levenshtein plus swaps of neighbours, the commonest typo.
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::string nearest_name(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::string::npos;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) best_distance = d, best = c;
  }
  if (best.empty()) return "";
  const std::size_t longer = std::max(word.size(), best.size());
  const bool prefix = !word.empty() && (best.starts_with(word) || word.starts_with(best));
  if (best_distance >= longer) return "";  // nothing in common
  if (prefix || best_distance <= std::max<std::size_t>(1, longer / 3)) return best;
  return "";
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string best = nearest_name(word, candidates);
  return best.empty() ? "" : "; did you mean \"" + best + "\"?";
}

std::string line_column(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line, column = 1;
    } else {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

std::string pointer_append(const std::string& pointer, std::string_view key) {
  std::string out = pointer + "/";
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string pointer_append(const std::string& pointer, std::size_t index) {
  return pointer + "/" + std::to_string(index);
}

namespace {

/// Thrown by the parser callback when the nesting passes max_json_depth.
struct TooDeep {};

/// A char pointer that publishes how far the parser has read, so that the parser callback can
/// say where a too-deep value starts (the callback is given no position).
struct CountingIterator {
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  const char* at = nullptr;
  const char** read_to = nullptr;
  reference operator*() const { return *at; }
  CountingIterator& operator++() {
    *read_to = ++at;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator before = *this;
    ++*this;
    return before;
  }
  bool operator==(const CountingIterator& other) const { return at == other.at; }
};

// Tracks where the parser is, to report duplicate keys (which nlohmann silently overwrites) by
// JSON pointer, and stops it past max_json_depth: each level keeps its pointer, so an unbounded
// depth would cost memory quadratic in it (a 200 kB file of brackets took 10 GB).
class DuplicateKeyFinder {
 public:
  DuplicateKeyFinder(const std::string& file, Diagnostics& diagnostics)
      : m_file(file), m_diagnostics(diagnostics) {}

  bool operator()(int depth, json::parse_event_t event, json& parsed) {
    if ((event == json::parse_event_t::object_start ||
         event == json::parse_event_t::array_start) && depth >= max_json_depth)
      throw TooDeep{};
    switch (event) {
      case json::parse_event_t::object_start: m_frames.push_back({true, element_pointer(), {}, {}, 0}); break;
      case json::parse_event_t::array_start: m_frames.push_back({false, element_pointer(), {}, {}, 0}); break;
      case json::parse_event_t::key: on_key(parsed.get<std::string>()); break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!m_frames.empty()) m_frames.pop_back();
        end_element();
        break;
      case json::parse_event_t::value: end_element(); break;
    }
    return true;
  }

 private:
  struct Frame {
    bool object;
    std::string pointer;
    std::set<std::string> keys;
    std::string key;
    std::size_t index = 0;
  };

  std::string element_pointer() const {
    if (m_frames.empty()) return "";
    const Frame& f = m_frames.back();
    return f.object ? pointer_append(f.pointer, f.key) : pointer_append(f.pointer, f.index);
  }
  void on_key(const std::string& key) {
    if (m_frames.empty()) return;
    Frame& f = m_frames.back();
    f.key = key;
    if (!f.keys.insert(key).second)
      m_diagnostics.error(m_file, pointer_append(f.pointer, key),
                          "duplicate key \"" + key + "\" (only the last value would be used)");
  }
  void end_element() {
    if (!m_frames.empty() && !m_frames.back().object) ++m_frames.back().index;
  }

  const std::string& m_file;
  Diagnostics& m_diagnostics;
  std::vector<Frame> m_frames;
};

// Bytes outside printable ASCII as \\xNN, so that a binary file gives a readable message.
std::string printable(const std::string& text) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char c : text) {
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

}  // namespace

std::optional<json> parse_json_text(std::string_view text, const std::string& file,
                                    Diagnostics& diagnostics) {
  Diagnostics duplicates;
  DuplicateKeyFinder finder(file, duplicates);
  const char* read_to = text.data();
  const CountingIterator first{text.data(), &read_to}, last{text.data() + text.size(), &read_to};
  try {
    json value = json::parse(first, last, std::ref(finder), true, true);
    for (const Diagnostic& d : duplicates.all()) diagnostics.error(d.file, d.place, d.message);
    return value;
  } catch (const TooDeep&) {
    // The parser has just read the opening bracket of the level too many.
    const std::size_t offset = static_cast<std::size_t>(read_to - text.data());
    diagnostics.error(file, line_column(text, offset == 0 ? 0 : offset - 1),
                      "JSON nested deeper than " + std::to_string(max_json_depth) +
                          " levels of arrays and objects (relrad's files need fewer than ten)");
    return std::nullopt;
  } catch (const json::parse_error& e) {
    // e.byte is 1-based and names the last character read, where the error was seen.
    const std::size_t offset = e.byte == 0 ? 0 : e.byte - 1;
    std::string message = e.what();
    const std::size_t at = message.find("parse error");
    const std::size_t colon = message.find(": ", at == std::string::npos ? 0 : at);
    if (colon != std::string::npos) message = message.substr(colon + 2);
    message = printable(message);
    diagnostics.error(file, line_column(text, offset), "JSON " + message);
    return std::nullopt;
  } catch (const json::out_of_range& e) {
    // "number overflow parsing '1e999'": no position given, so find the number in the text.
    std::string message = printable(e.what());
    const std::size_t open = message.find('\''), close = message.rfind('\'');
    std::string place;
    if (open != std::string::npos && close > open) {
      // The first occurrence in value position (after ':', ',' or '['), not in a comment.
      const std::string number = message.substr(open + 1, close - open - 1);
      for (std::size_t at = text.find(number); at != std::string_view::npos && place.empty();
           at = text.find(number, at + 1)) {
        const std::size_t before = text.find_last_not_of(" \t\r\n", at == 0 ? 0 : at - 1);
        if (at > 0 && before != std::string_view::npos && std::strchr(":,[", text[before]))
          place = line_column(text, at);
      }
    }
    const std::size_t bracket = message.find("] ");
    if (bracket != std::string::npos) message = message.substr(bracket + 2);
    diagnostics.error(file, place, "JSON " + message + " (too large for a double)");
    return std::nullopt;
  }
}

bool NumberBounds::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (min && (min_inclusive ? x < *min : x <= *min)) return false;
  if (max && (max_inclusive ? x > *max : x >= *max)) return false;
  return true;
}

std::string NumberBounds::describe() const {
  if (min && max)
    return "in " + std::string(min_inclusive ? "[" : "(") + format_number(*min) + ", " +
           format_number(*max) + (max_inclusive ? "]" : ")");
  if (min) return (min_inclusive ? ">= " : "> ") + format_number(*min);
  if (max) return (max_inclusive ? "<= " : "< ") + format_number(*max);
  return "finite";
}

NumberBounds positive() { return {0.0, std::nullopt, false, true}; }
NumberBounds non_negative() { return {0.0, std::nullopt, true, true}; }
NumberBounds at_least(double min) { return {min, std::nullopt, true, true}; }
NumberBounds between(double min, double max, bool max_inclusive) {
  return {min, max, true, max_inclusive};
}

std::string format_number(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "Inf" : "-Inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

std::string json_type_phrase(const json& value) {
  switch (value.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array of " + std::to_string(value.size());
    case json::value_t::string: return "the string " + value.dump();
    case json::value_t::boolean: return value.get<bool>() ? "true" : "false";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "the number " + value.dump();
    default: return "a value of another kind";
  }
}

void JsonChecker::error(const std::string& pointer, const std::string& message) const {
  m_diagnostics->error(m_file, pointer, message);
}

void JsonChecker::warning(const std::string& pointer, const std::string& message) const {
  m_diagnostics->warning(m_file, pointer, message);
}

bool JsonChecker::expect_object(const JsonNode& node) const {
  if (node->is_object()) return true;
  error(node.pointer, "must be an object, got " + json_type_phrase(*node));
  return false;
}

void JsonChecker::check_keys(const JsonNode& object,
                             std::initializer_list<std::string_view> allowed) const {
  if (!object->is_object()) return;
  const std::vector<std::string> names(allowed.begin(), allowed.end());
  for (const auto& [key, value] : object->items()) {
    if (std::find(names.begin(), names.end(), key) != names.end()) continue;
    error(pointer_append(object.pointer, key),
          "unknown key \"" + key + "\"" + did_you_mean(key, names));
  }
}

std::optional<JsonNode> JsonChecker::member(const JsonNode& object, std::string_view key,
                                            bool required) const {
  if (!object->is_object()) return std::nullopt;
  const auto it = object->find(key);
  if (it == object->end()) {
    if (required) error(object.pointer, "missing key \"" + std::string(key) + "\"");
    return std::nullopt;
  }
  return JsonNode{&*it, pointer_append(object.pointer, key)};
}

std::optional<double> JsonChecker::as_number(const JsonNode& node,
                                             const NumberBounds& bounds) const {
  if (!node->is_number()) {
    error(node.pointer, "must be a number, got " + json_type_phrase(*node));
    return std::nullopt;
  }
  const double x = node->get<double>();
  if (!bounds.contains(x)) {
    error(node.pointer, "must be " + bounds.describe() + ", got " + node->dump());
    return std::nullopt;
  }
  return x;
}

std::optional<double> JsonChecker::number(const JsonNode& object, std::string_view key,
                                          bool required, const NumberBounds& bounds) const {
  const auto node = member(object, key, required);
  return node ? as_number(*node, bounds) : std::nullopt;
}

std::optional<int> JsonChecker::integer(const JsonNode& object, std::string_view key,
                                        bool required, const NumberBounds& bounds) const {
  const auto node = member(object, key, required);
  if (!node) return std::nullopt;
  if (!(*node)->is_number_integer()) {
    error(node->pointer, "must be an integer, got " + json_type_phrase(**node));
    return std::nullopt;
  }
  const auto x = (*node)->get<long long>();
  if (!bounds.contains(static_cast<double>(x)) || x < INT32_MIN || x > INT32_MAX) {
    error(node->pointer, "must be " + bounds.describe() + ", got " + (*node)->dump());
    return std::nullopt;
  }
  return static_cast<int>(x);
}

std::optional<bool> JsonChecker::boolean(const JsonNode& object, std::string_view key,
                                         bool required) const {
  const auto node = member(object, key, required);
  if (!node) return std::nullopt;
  if (!(*node)->is_boolean()) {
    error(node->pointer, "must be true or false, got " + json_type_phrase(**node));
    return std::nullopt;
  }
  return (*node)->get<bool>();
}

std::optional<std::string> JsonChecker::string(const JsonNode& object, std::string_view key,
                                               bool required) const {
  const auto node = member(object, key, required);
  if (!node) return std::nullopt;
  if (!(*node)->is_string()) {
    error(node->pointer, "must be a string, got " + json_type_phrase(**node));
    return std::nullopt;
  }
  return (*node)->get<std::string>();
}

std::optional<std::string> JsonChecker::choice(const JsonNode& object, std::string_view key,
                                               bool required,
                                               const std::vector<std::string>& choices) const {
  const auto value = string(object, key, required);
  if (!value) return std::nullopt;
  if (std::find(choices.begin(), choices.end(), *value) != choices.end()) return value;
  std::string list;
  for (const std::string& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
  error(pointer_append(object.pointer, key),
        "must be one of " + list + ", got \"" + *value + "\"" + did_you_mean(*value, choices));
  return std::nullopt;
}

std::optional<std::array<double, 3>> JsonChecker::as_vec3(const JsonNode& node) const {
  if (!node->is_array() || node->size() != 3) {
    error(node.pointer, "must be an array of 3 numbers [x, y, z], got " + json_type_phrase(*node));
    return std::nullopt;
  }
  std::array<double, 3> v{};
  bool ok = true;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto x = as_number({&(*node)[i], pointer_append(node.pointer, i)});
    ok = ok && x.has_value();
    v[i] = x.value_or(0.0);
  }
  return ok ? std::optional(v) : std::nullopt;
}

std::optional<std::array<double, 3>> JsonChecker::vec3(const JsonNode& object,
                                                       std::string_view key,
                                                       bool required) const {
  const auto node = member(object, key, required);
  return node ? as_vec3(*node) : std::nullopt;
}

std::optional<std::vector<double>> JsonChecker::numbers(const JsonNode& object,
                                                        std::string_view key,
                                                        bool required) const {
  const auto node = member(object, key, required);
  if (!node) return std::nullopt;
  if (!(*node)->is_array() || (*node)->empty()) {
    error(node->pointer, "must be a non-empty array of numbers, got " + json_type_phrase(**node));
    return std::nullopt;
  }
  std::vector<double> values;
  bool ok = true;
  for (std::size_t i = 0; i < (*node)->size(); ++i) {
    const auto x = as_number({&(**node)[i], pointer_append(node->pointer, i)});
    ok = ok && x.has_value();
    values.push_back(x.value_or(0.0));
  }
  return ok ? std::optional(std::move(values)) : std::nullopt;
}

}  // namespace relrad
