// Errors raised on bad input: each names the file, the line (0 when the
// format has no lines, e.g. a binary file) and the field.
#pragma once

#include <stdexcept>
#include <string>

namespace bopeval {

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string field, const std::string& what);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  int line_;
  std::string field_;
};

// "FILE:LINE: field 'F': WHAT" (LINE and field omitted when 0 / empty).
std::string FormatInputError(const std::string& file, int line, const std::string& field,
                             const std::string& what);

}  // namespace bopeval
