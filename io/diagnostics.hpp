// Errors and warnings about input files, collected so that all of them are reported at once.
#pragma once

#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

namespace relrad {

/// One finding about an input: file, place ("12:5" for line:column, "/materials/lamp" for a JSON
/// pointer, empty when the whole file is meant) and what is wrong.
struct Diagnostic {
  enum class Severity { Error, Warning };
  Severity severity = Severity::Error;
  std::string file;
  std::string place;
  std::string message;
  /// "Error: scene.json:/materials/lamp/emission/temperature_k: must be > 0, got -5"
  std::string format() const;
};

/// Collects diagnostics in input order. Loading goes on after an error wherever it can, so that a
/// user sees every problem of a file in one run.
class Diagnostics {
 public:
  void error(const std::string& file, const std::string& place, const std::string& message);
  void warning(const std::string& file, const std::string& place, const std::string& message);
  bool has_errors() const { return m_error_count > 0; }
  int error_count() const { return m_error_count; }
  const std::vector<Diagnostic>& all() const { return m_items; }
  /// Print every diagnostic, one per line.
  void print(std::ostream& out) const;

 private:
  std::vector<Diagnostic> m_items;
  int m_error_count = 0;
};

/// Thrown by loaders when a file cannot be used; carries every diagnostic found. The CLI prints
/// them and exits with code 1.
class InputError : public std::runtime_error {
 public:
  explicit InputError(Diagnostics diagnostics);
  const Diagnostics& diagnostics() const { return m_diagnostics; }

 private:
  Diagnostics m_diagnostics;
};

}  // namespace relrad
