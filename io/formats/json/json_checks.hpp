// Checked access to parsed JSON: every error names the file and the JSON pointer of the value,
// unknown keys get a "did you mean" suggestion, and reading goes on after an error so that one
// run reports every problem of a file.
#pragma once

#include <array>
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/diagnostics.hpp"

namespace relrad {

/// Edit distance between a and b: insertions, deletions, substitutions and swaps of adjacent
/// characters each count 1 (Levenshtein with transpositions, optimal string alignment).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate nearest to word, if it is near enough to be a plausible typo (distance at most
/// a third of the longer word, at least 1, or one is a prefix of the other); empty otherwise.
std::string nearest_name(std::string_view word, const std::vector<std::string>& candidates);

/// " did you mean \"x\"?" for the nearest candidate, or "" when none is close.
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

/// "line:column" (both 1-based) of the byte at offset in text; offsets past the end give the
/// position just after the last character.
std::string line_column(std::string_view text, std::size_t offset);

/// pointer + "/" + key with the RFC 6901 escapes (~ as ~0, / as ~1).
std::string pointer_append(const std::string& pointer, std::string_view key);
std::string pointer_append(const std::string& pointer, std::size_t index);

/// Deepest nesting of arrays and objects parse_json_text accepts. Scene, observer and path files
/// nest at most six levels; deeper input is refused while parsing, before it costs memory.
inline constexpr int max_json_depth = 64;

/// Parse JSON text with // and /* */ comments allowed. A syntax error, or nesting deeper than
/// max_json_depth, is reported as file:line:column and gives nullopt; duplicate keys are
/// reported by JSON pointer.
std::optional<nlohmann::json> parse_json_text(std::string_view text, const std::string& file,
                                              Diagnostics& diagnostics);

/// One JSON value and where it is.
struct JsonNode {
  const nlohmann::json* value = nullptr;
  std::string pointer;  ///< "" for the document root
  const nlohmann::json& operator*() const { return *value; }
  const nlohmann::json* operator->() const { return value; }
};

/// Bounds on a number; each end open or closed. Formats as "> 0", ">= 0", "in [0, 1)".
struct NumberBounds {
  std::optional<double> min, max;
  bool min_inclusive = true, max_inclusive = true;
  bool contains(double x) const;
  std::string describe() const;
};
NumberBounds positive();
NumberBounds non_negative();
NumberBounds at_least(double min);
NumberBounds between(double min, double max, bool max_inclusive = true);
inline NumberBounds any_number() { return {}; }

/// Reads values of one JSON file, reporting every problem to diagnostics with the file name and
/// the JSON pointer of the value concerned. Getters return nullopt after reporting an error.
class JsonChecker {
 public:
  JsonChecker(std::string file, Diagnostics& diagnostics)
      : m_file(std::move(file)), m_diagnostics(&diagnostics) {}

  const std::string& file() const { return m_file; }
  Diagnostics& diagnostics() const { return *m_diagnostics; }
  void error(const std::string& pointer, const std::string& message) const;
  void warning(const std::string& pointer, const std::string& message) const;

  /// Report (as "must be an object, got ...") unless node is an object.
  bool expect_object(const JsonNode& node) const;
  /// Report each key of object not in allowed as unknown, suggesting the nearest allowed key.
  void check_keys(const JsonNode& object, std::initializer_list<std::string_view> allowed) const;
  /// The member key of object, or nullopt; a missing required key is reported.
  std::optional<JsonNode> member(const JsonNode& object, std::string_view key,
                                 bool required) const;

  /// Typed getters of the member key of object. A missing key is an error only when required.
  std::optional<double> number(const JsonNode& object, std::string_view key, bool required,
                               const NumberBounds& bounds = {}) const;
  std::optional<int> integer(const JsonNode& object, std::string_view key, bool required,
                             const NumberBounds& bounds = {}) const;
  std::optional<bool> boolean(const JsonNode& object, std::string_view key, bool required) const;
  std::optional<std::string> string(const JsonNode& object, std::string_view key,
                                    bool required) const;
  /// A string that must be one of choices; otherwise the error lists them.
  std::optional<std::string> choice(const JsonNode& object, std::string_view key, bool required,
                                    const std::vector<std::string>& choices) const;
  /// A 3-vector of finite numbers, [x, y, z].
  std::optional<std::array<double, 3>> vec3(const JsonNode& object, std::string_view key,
                                            bool required) const;
  /// An array of finite numbers (any length >= 1).
  std::optional<std::vector<double>> numbers(const JsonNode& object, std::string_view key,
                                             bool required) const;

  /// The value of node itself as a number / 3-vector (for arrays and mixed-type members).
  std::optional<double> as_number(const JsonNode& node, const NumberBounds& bounds = {}) const;
  std::optional<std::array<double, 3>> as_vec3(const JsonNode& node) const;

 private:
  std::string m_file;
  Diagnostics* m_diagnostics;
};

/// "an object", "a string", "the number 3", ... for "must be X, got Y" messages.
std::string json_type_phrase(const nlohmann::json& value);

/// Shortest round-trip text of x ("0.9", "-5", "1e-12").
std::string format_number(double x);

}  // namespace relrad
