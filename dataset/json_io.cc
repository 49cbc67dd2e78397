#include "dataset/json_io.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>
#include <vector>

#include "core/input_error.h"

namespace bopeval {
namespace {

constexpr const char* kInf = "__bopeval_Infinity__";
constexpr const char* kNegInf = "__bopeval_-Infinity__";
constexpr const char* kNan = "__bopeval_NaN__";

// Replaces the bare tokens Infinity, -Infinity, NaN (outside strings) with
// sentinel strings that nlohmann can parse.
std::string ReplaceNonFiniteTokens(const std::string& in) {
  std::string out;
  out.reserve(in.size() + 16);
  bool in_string = false;
  for (size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    if (in_string) {
      out.push_back(c);
      if (c == '\\' && i + 1 < in.size()) {
        out.push_back(in[++i]);
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      out.push_back(c);
    } else if (in.compare(i, 8, "Infinity") == 0) {
      out += fmt::format("\"{}\"", kInf);
      i += 7;
    } else if (in.compare(i, 9, "-Infinity") == 0) {
      out += fmt::format("\"{}\"", kNegInf);
      i += 8;
    } else if (in.compare(i, 3, "NaN") == 0) {
      out += fmt::format("\"{}\"", kNan);
      i += 2;
    } else {
      out.push_back(c);
    }
  }
  return out;
}

void RestoreNonFinite(Json& j) {
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s == kInf) {
      j = std::numeric_limits<double>::infinity();
    } else if (s == kNegInf) {
      j = -std::numeric_limits<double>::infinity();
    } else if (s == kNan) {
      j = std::numeric_limits<double>::quiet_NaN();
    }
  } else if (j.is_array() || j.is_object()) {
    for (auto& v : j) RestoreNonFinite(v);
  }
}

bool ParseIntKey(const std::string& s, long long* v) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto r = std::from_chars(b, e, *v);
  return r.ec == std::errc() && r.ptr == e;
}

void DumpTo(const Json& v, std::string& out);

// Keys in Python's sorted() order: numeric when every key is an integer
// (bop_toolkit's dicts keyed by int ids), lexicographic otherwise.
std::vector<std::pair<std::string, const Json*>> SortedItems(const Json& v) {
  std::vector<std::pair<std::string, const Json*>> items;
  items.reserve(v.size());
  bool all_int = true;
  for (auto it = v.begin(); it != v.end(); ++it) {
    long long k;
    if (!ParseIntKey(it.key(), &k)) all_int = false;
    items.emplace_back(it.key(), &it.value());
  }
  std::stable_sort(items.begin(), items.end(), [all_int](const auto& a, const auto& b) {
    if (all_int) {
      long long ka = 0, kb = 0;
      ParseIntKey(a.first, &ka);
      ParseIntKey(b.first, &kb);
      return ka < kb;
    }
    return a.first < b.first;
  });
  return items;
}

void DumpObject(const Json& v, std::string& out) {
  const auto items = SortedItems(v);
  out.push_back('{');
  for (size_t i = 0; i < items.size(); ++i) {
    if (i) out += ", ";
    DumpTo(Json(items[i].first), out);
    out += ": ";
    DumpTo(*items[i].second, out);
  }
  out.push_back('}');
}

void DumpTo(const Json& v, std::string& out) {
  switch (v.type()) {
    case Json::value_t::null:
      out += "null";
      break;
    case Json::value_t::boolean:
      out += v.get<bool>() ? "true" : "false";
      break;
    case Json::value_t::number_integer:
      out += std::to_string(v.get<long long>());
      break;
    case Json::value_t::number_unsigned:
      out += std::to_string(v.get<unsigned long long>());
      break;
    case Json::value_t::number_float:
      out += PyFloatRepr(v.get<double>());
      break;
    case Json::value_t::string:
      // ensure_ascii=True in Python; bop files hold ASCII keys and values.
      out += v.dump(-1, ' ', true);
      break;
    case Json::value_t::array: {
      out.push_back('[');
      bool first = true;
      for (const auto& e : v) {
        if (!first) out += ", ";
        first = false;
        DumpTo(e, out);
      }
      out.push_back(']');
      break;
    }
    case Json::value_t::object:
      DumpObject(v, out);
      break;
    default:
      throw std::logic_error("PyDumps: unsupported JSON value type");
  }
}

int LineOfByte(const std::string& text, size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + byte, '\n'));
}

}  // namespace

std::string PyFloatRepr(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  if (v == 0.0) return std::signbit(v) ? "-0.0" : "0.0";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::scientific);
  std::string s(buf, r.ptr);
  // s = [-]d[.ddd]e(+|-)XX
  bool neg = false;
  if (s[0] == '-') {
    neg = true;
    s.erase(0, 1);
  }
  const size_t epos = s.find('e');
  const int exp10 = std::stoi(s.substr(epos + 1));
  std::string mant = s.substr(0, epos);
  std::string digits;
  for (char c : mant)
    if (c != '.') digits.push_back(c);
  const int decpt = exp10 + 1;  // position of the decimal point in digits
  std::string res;
  if (decpt > -4 && decpt <= 16) {
    if (decpt <= 0) {
      res = "0." + std::string(-decpt, '0') + digits;
    } else if (decpt >= static_cast<int>(digits.size())) {
      res = digits + std::string(decpt - digits.size(), '0') + ".0";
    } else {
      res = digits.substr(0, decpt) + "." + digits.substr(decpt);
    }
  } else {
    res = digits.substr(0, 1);
    if (digits.size() > 1) res += "." + digits.substr(1);
    const int e = decpt - 1;
    res += fmt::format("e{}{:02d}", e < 0 ? '-' : '+', std::abs(e));
  }
  return neg ? "-" + res : res;
}

std::string PyDumps(const Json& v) {
  std::string out;
  DumpTo(v, out);
  return out;
}

std::string BopJsonListText(size_t count, size_t bytes_per_item,
                            const std::function<std::string(size_t)>& item_text) {
  std::string out = "[\n";
  out.reserve(bytes_per_item * count + 4);
  for (size_t i = 0; i < count; ++i) {
    out += "  ";
    out += item_text(i);
    out += i + 1 != count ? ",\n" : "\n";
  }
  out += ']';
  return out;
}

std::string BopJsonText(const Json& content) {
  std::string out;
  if (content.is_object()) {
    const auto items = SortedItems(content);
    out += "{\n";
    for (size_t i = 0; i < items.size(); ++i) {
      out += fmt::format("  \"{}\": {}", items[i].first, PyDumps(*items[i].second));
      if (i + 1 != items.size()) out += ",";
      out += "\n";
    }
    out += "}";
  } else if (content.is_array()) {
    out = BopJsonListText(content.size(), 64, [&](size_t i) { return PyDumps(content[i]); });
  } else {
    out = PyDumps(content);
  }
  return out;
}

// Throws InputError when arrays/objects nest deeper than kMaxJsonDepth (outside strings):
// the readers and RestoreNonFinite recurse, so a hostile file must not reach them.
void CheckJsonDepth(const std::string& text, const std::string& source_name) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw InputError(source_name, LineOfByte(text, i + 1), "",
                         fmt::format("JSON nested deeper than {} levels", kMaxJsonDepth));
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

Json ParseJsonText(const std::string& text, const std::string& source_name) {
  CheckJsonDepth(text, source_name);
  const std::string prepared = ReplaceNonFiniteTokens(text);
  Json j;
  try {
    j = Json::parse(prepared);
  } catch (const nlohmann::json::parse_error& e) {
    std::string msg = e.what();
    const size_t p = msg.find("parse error");
    if (p != std::string::npos) msg = msg.substr(p);
    throw InputError(source_name, LineOfByte(prepared, e.byte), "", "malformed JSON: " + msg);
  } catch (const nlohmann::json::exception& e) {
    // e.g. out_of_range 406 for a number beyond the double range (1e999).
    std::string msg = e.what();
    const size_t p = msg.find("] ");
    if (p != std::string::npos) msg = msg.substr(p + 2);
    throw InputError(source_name, 0, "", "malformed JSON: " + msg);
  }
  RestoreNonFinite(j);
  return j;
}

std::string ReadFileText(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path.string(), 0, "", "cannot open file (missing or unreadable)");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Json LoadJsonFile(const std::filesystem::path& path) {
  return ParseJsonText(ReadFileText(path), path.string());
}

void WriteFileAtomic(const std::filesystem::path& path, const std::string& text) {
  namespace fs = std::filesystem;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  // The temporary is created with O_EXCL beside the target: a name planted there (a file or a
  // symlink, by another user of a shared folder) is never opened or followed; the next free
  // name is taken instead. Mode 0666 less the umask, as for any file the user creates.
  static std::atomic<unsigned> counter{0};
  fs::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 1000 && fd < 0; ++attempt) {
    tmp = path.string() + fmt::format(".tmp{}.{}", static_cast<long>(::getpid()), counter++);
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0)
    throw fs::filesystem_error("cannot write", tmp,
                               std::error_code(errno, std::generic_category()));
  size_t done = 0;
  int err = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    done += static_cast<size_t>(n);
  }
  // No fsync: the rename makes the file appear whole or not at all for readers and after a
  // crash of bopeval; durability on power loss is the file system's.
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw fs::filesystem_error("cannot write", tmp, std::error_code(err, std::generic_category()));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw fs::filesystem_error("cannot write", path, ec);
  }
}

namespace {

std::string HostName() {
  char host[256] = "host";
  ::gethostname(host, sizeof host - 1);
  host[sizeof host - 1] = '\0';
  return host;
}

// True when pid names no process on this machine.
bool ProcessGone(long pid) {
  return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// The decimal number at s[pos...] up to `end` (a char that must follow), or -1.
long NumberAt(const std::string& s, size_t pos, char end) {
  size_t i = pos;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
  if (i == pos || i > pos + 18 || i >= s.size() || s[i] != end) return -1;
  return std::stol(s.substr(pos, i - pos));
}

}  // namespace

std::string StagingFolderName(long n) {
  return fmt::format(".bopeval-staging-{}-{}-{}", HostName(), static_cast<long>(::getpid()), n);
}

int RemoveStaleTemporaries(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  const std::string staging = ".bopeval-staging-" + HostName() + "-";
  const auto now = fs::file_time_type::clock::now();
  int removed = 0;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    bool stale = false;
    if (name.rfind(staging, 0) == 0) {
      stale = e.is_directory(ec) && ProcessGone(NumberAt(name, staging.size(), '-'));
    } else if (const size_t t = name.rfind(".tmp"); t != std::string::npos && t > 0) {
      const long pid = NumberAt(name, t + 4, '.');
      const std::string tail = name.substr(name.find('.', t + 4) + 1);
      const bool counter = !tail.empty() && std::all_of(tail.begin(), tail.end(), ::isdigit);
      stale = pid > 0 && counter && e.is_regular_file(ec) && ProcessGone(pid) &&
              now - e.last_write_time(ec) > std::chrono::minutes(10);
    }
    if (stale) removed += fs::remove_all(e.path(), ec) > 0;
  }
  return removed;
}

double JsonNumber(const Json& j, const std::string& file, const std::string& field) {
  if (!j.is_number()) throw InputError(file, 0, field, "expected a number, got " + j.dump());
  return j.get<double>();
}

int JsonInt(const Json& j, const std::string& file, const std::string& field) {
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    if (v <= static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      return static_cast<int>(v);
  } else if (j.is_number_integer()) {
    const auto v = j.get<std::int64_t>();
    if (v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max())
      return static_cast<int>(v);
  }
  if (j.is_number_float()) {
    const double d = j.get<double>();
    if (std::floor(d) == d && std::abs(d) < 2e9) return static_cast<int>(d);
  }
  throw InputError(file, 0, field, "expected an integer, got " + j.dump());
}

const Json& JsonMember(const Json& obj, const std::string& key, const std::string& file,
                       const std::string& context) {
  if (!obj.is_object()) throw InputError(file, 0, context, "expected a JSON object");
  auto it = obj.find(key);
  if (it == obj.end())
    throw InputError(file, 0, context.empty() ? key : context + "." + key, "missing field");
  return *it;
}

}  // namespace bopeval
