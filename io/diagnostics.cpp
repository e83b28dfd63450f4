#include "io/diagnostics.hpp"

#include <ostream>

namespace relrad {

std::string Diagnostic::format() const {
  std::string text = severity == Severity::Error ? "Error: " : "Warning: ";
  text += file;
  if (!place.empty()) text += ":" + place;
  if (!file.empty() || !place.empty()) text += ": ";
  return text + message;
}

void Diagnostics::error(const std::string& file, const std::string& place,
                        const std::string& message) {
  m_items.push_back({Diagnostic::Severity::Error, file, place, message});
  ++m_error_count;
}

void Diagnostics::warning(const std::string& file, const std::string& place,
                          const std::string& message) {
  m_items.push_back({Diagnostic::Severity::Warning, file, place, message});
}

void Diagnostics::print(std::ostream& out) const {
  for (const Diagnostic& d : m_items) out << d.format() << '\n';
}

static std::string first_error(const Diagnostics& diagnostics) {
  for (const Diagnostic& d : diagnostics.all())
    if (d.severity == Diagnostic::Severity::Error) return d.format();
  return "input error";
}

InputError::InputError(Diagnostics diagnostics)
    : std::runtime_error(first_error(diagnostics)), m_diagnostics(std::move(diagnostics)) {}

}  // namespace relrad
