// Errors that bad input produces: values carrying a location, reported to the user as
// "FILE:LINE:COLUMN: element: message". Programming errors use GRASPLAB_CHECK instead.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace grasplab {

// Where a problem was found. line and column are 1-based; 0 means unknown.
struct SourceLocation {
  std::string file;     // path as the user gave it (or as resolved)
  int line = 0;
  int column = 0;
  std::string element;  // e.g. "link 'wam_link3'" or "joint 'j1' <origin>"; may be empty
};

struct Diagnostic {
  SourceLocation where;
  std::string message;
  // "FILE:LINE:COLUMN: element: message" (missing parts are left out).
  std::string format() const;
};

// Thrown for input the user can fix (malformed files, missing meshes, unphysical values).
// Carries one or more diagnostics; what() is all of them formatted, one per line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diagnostics);
  InputError(SourceLocation where, const std::string& message);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

// Collects problems so that a validator can report all of them at once.
class DiagnosticList {
 public:
  void add(SourceLocation where, std::string message);
  bool empty() const { return items_.empty(); }
  const std::vector<Diagnostic>& items() const { return items_; }
  // Throws InputError with every collected diagnostic when there is any.
  void throwIfAny() const;

 private:
  std::vector<Diagnostic> items_;
};

// Internal invariant check that is never compiled out; throws std::logic_error naming the
// condition, file and line.
[[noreturn]] void checkFailed(const char* condition, const char* file, int line, const std::string& note);

}  // namespace grasplab

#define GRASPLAB_CHECK(cond, note)                                        \
  do {                                                                    \
    if (!(cond)) ::grasplab::checkFailed(#cond, __FILE__, __LINE__, note); \
  } while (false)
