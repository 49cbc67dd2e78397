#include "model_runner/runner_options.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace bopeval {

void CheckRunnerOptionKeys(const std::string& runner,
                           const std::map<std::string, std::string>& options,
                           std::vector<std::string> known) {
  std::sort(known.begin(), known.end());
  for (const auto& [key, value] : options) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    if (known.empty())
      throw std::invalid_argument(
          fmt::format("runner {}: unknown option '{}' (the runner has no options)", runner, key));
    throw std::invalid_argument(fmt::format("runner {}: unknown option '{}' (known: {})", runner,
                                            key, fmt::join(known, ", ")));
  }
}

bool ParseRunnerOnOff(const std::string& runner, const std::string& key, const std::string& value) {
  if (value == "on" || value == "true" || value == "1") return true;
  if (value == "off" || value == "false" || value == "0") return false;
  throw std::invalid_argument(
      fmt::format("runner {}: {} must be on or off, got '{}'", runner, key, value));
}

int ParseRunnerInt(const std::string& runner, const std::string& key, const std::string& value,
                   int min, int max) {
  const auto fail = [&] {
    return std::invalid_argument(fmt::format(
        "runner {}: {} must be an integer in [{}, {}], got '{}'", runner, key, min, max, value));
  };
  size_t i = (!value.empty() && (value[0] == '-' || value[0] == '+')) ? 1 : 0;
  if (i == value.size()) throw fail();
  for (size_t j = i; j < value.size(); ++j)
    if (value[j] < '0' || value[j] > '9') throw fail();
  errno = 0;
  const long long v = std::strtoll(value.c_str(), nullptr, 10);
  if (errno == ERANGE || v < min || v > max) throw fail();
  return static_cast<int>(v);
}

double ParseRunnerNumber(const std::string& runner, const std::string& key,
                         const std::string& value) {
  const char* s = value.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (value.empty() || end != s + value.size() || errno == ERANGE || !std::isfinite(v) ||
      value.find_first_of(" \t\n") != std::string::npos)
    throw std::invalid_argument(
        fmt::format("runner {}: {} must be a number, got '{}'", runner, key, value));
  return v;
}

}  // namespace bopeval
