// Checks and parsers for RunnerConfig::options (`--option key=value`, ablation configs'
// "options") shared by the built-in runners. Every error is a std::invalid_argument whose
// text starts with "runner NAME: ".
#pragma once

#include <map>
#include <string>
#include <vector>

namespace bopeval {

// Throws "runner NAME: unknown option 'KEY' (known: a, b, c)" for the first key of options
// (in key order) that is not in known; known is listed sorted.
void CheckRunnerOptionKeys(const std::string& runner,
                           const std::map<std::string, std::string>& options,
                           std::vector<std::string> known);

// on|off, also true|false and 1|0 (ablation configs write JSON booleans as true/false and
// numbers as 1/0). Throws "runner NAME: KEY must be on or off, got 'VALUE'".
bool ParseRunnerOnOff(const std::string& runner, const std::string& key, const std::string& value);

// A whole decimal integer (optional sign, digits only) within [min, max]. Throws "runner NAME:
// KEY must be an integer in [min, max], got 'VALUE'".
int ParseRunnerInt(const std::string& runner, const std::string& key, const std::string& value,
                   int min, int max);

// A finite decimal number. Throws "runner NAME: KEY must be a number, got 'VALUE'".
double ParseRunnerNumber(const std::string& runner, const std::string& key,
                         const std::string& value);

}  // namespace bopeval
