#include "grasplab/error.hpp"

#include <sstream>

namespace grasplab {

std::string Diagnostic::format() const {
  std::ostringstream out;
  if (!where.file.empty()) {
    out << where.file;
    if (where.line > 0) {
      out << ':' << where.line;
      if (where.column > 0) out << ':' << where.column;
    }
    out << ": ";
  }
  if (!where.element.empty()) out << where.element << ": ";
  out << message;
  return out.str();
}

namespace {
std::string joinDiagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::string text;
  for (const Diagnostic& d : diagnostics) {
    if (!text.empty()) text += '\n';
    text += d.format();
  }
  return text;
}
}  // namespace

InputError::InputError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(joinDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

InputError::InputError(SourceLocation where, const std::string& message)
    : InputError(std::vector<Diagnostic>{Diagnostic{std::move(where), message}}) {}

void DiagnosticList::add(SourceLocation where, std::string message) {
  items_.push_back(Diagnostic{std::move(where), std::move(message)});
}

void DiagnosticList::throwIfAny() const {
  if (!items_.empty()) throw InputError(items_);
}

void checkFailed(const char* condition, const char* file, int line, const std::string& note) {
  std::ostringstream out;
  out << "GraspLab internal check failed: " << condition << " at " << file << ':' << line;
  if (!note.empty()) out << " (" << note << ')';
  throw std::logic_error(out.str());
}

}  // namespace grasplab
