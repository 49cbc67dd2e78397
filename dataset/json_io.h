// JSON as bop_toolkit reads and writes it.
//
// Reading accepts Python's non-standard tokens Infinity, -Infinity and NaN
// (bop_toolkit writes them for non-finite errors). Writing reproduces
// bop_toolkit's inout.save_json byte for byte: a top-level list gets one
// element per line, a top-level dict one key per line, nested values are
// json.dumps(sort_keys=True) with ", " and ": " separators, floats use
// Python's repr (shortest round-trip) and integer-like keys sort
// numerically, as Python sorts the int keys bop_toolkit uses.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace bopeval {

using Json = nlohmann::ordered_json;

// Parses a JSON file; Infinity/-Infinity/NaN become doubles. Throws
// InputError naming the file and line on a missing file, bad syntax, a number beyond the
// double range or arrays/objects nested deeper than kMaxJsonDepth.
inline constexpr int kMaxJsonDepth = 256;
Json LoadJsonFile(const std::filesystem::path& path);
Json ParseJsonText(const std::string& text, const std::string& source_name);

// Python repr() of a double: "0.1", "1.0", "1e-05", "Infinity", "NaN".
std::string PyFloatRepr(double v);

// json.dumps(v, sort_keys=True).
std::string PyDumps(const Json& v);

// inout.save_json layout (see above).
std::string BopJsonText(const Json& content);

// The same layout for a list built one item at a time (a Json of a whole list of records
// costs far more memory than its text): "[\n  ITEM,\n  ITEM\n]", item_text(i) giving item i.
// The text is reserved at bytes_per_item per item (a file grows to megabytes; growing it by
// doubling copied it and touched fresh pages at every step).
std::string BopJsonListText(size_t count, size_t bytes_per_item,
                            const std::function<std::string(size_t)>& item_text);

// Writes text to path atomically: a temporary file in the same folder, created exclusively
// (O_EXCL, never following a symlink planted at its name), then renamed over path. Creates
// parent folders; the temporary is removed on every failure.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& text);

// The name of a staging folder of this process (StagedOutput, eval/error_records.h):
// ".bopeval-staging-<host>-<pid>-<n>".
std::string StagingFolderName(long n);

// Removes what killed bopeval runs left in `dir` (not below it): staging folders of this host
// whose process no longer runs, and WriteFileAtomic temporaries ("NAME.tmp<pid>.<n>") of
// processes that no longer run here and older than 10 minutes (another machine sharing the
// folder may be writing one under the same pid). Returns how many were removed; a folder that
// does not exist has none.
int RemoveStaleTemporaries(const std::filesystem::path& dir);

// Reads a whole file; InputError when it cannot be read.
std::string ReadFileText(const std::filesystem::path& path);

// Helpers that validate and name the field on failure.
double JsonNumber(const Json& j, const std::string& file, const std::string& field);
int JsonInt(const Json& j, const std::string& file, const std::string& field);
const Json& JsonMember(const Json& obj, const std::string& key, const std::string& file,
                       const std::string& context);

}  // namespace bopeval
