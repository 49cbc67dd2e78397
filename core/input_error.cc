#include "core/input_error.h"

#include <fmt/format.h>

namespace bopeval {

std::string FormatInputError(const std::string& file, int line, const std::string& field,
                             const std::string& what) {
  const std::string where = line > 0 ? fmt::format("{}:{}", file, line) : file;
  if (field.empty()) return fmt::format("{}: {}", where, what);
  return fmt::format("{}: field '{}': {}", where, field, what);
}

InputError::InputError(std::string file, int line, std::string field, const std::string& what)
    : std::runtime_error(FormatInputError(file, line, field, what)),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)) {}

}  // namespace bopeval
