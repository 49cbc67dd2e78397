// bopeval's own PLY reader (it replaced assimp, which crashed, hung or allocated without bound
// on malformed headers that fuzzing found). Reads what bop_toolkit's inout.load_ply reads:
// the vertex element's x, y, z (float64, from the text in ASCII files) and the face element's
// vertex_indices, in file order; other properties and elements are skipped.
//
// Everything is checked before it is used: the header (known keywords and types, element
// counts below 2^31 that the file can hold), every list length, every index and every
// number, so that memory stays bounded by the file's size.
#include "dataset/ply_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "dataset/json_io.h"

namespace bopeval {
namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool ParseType(const std::string& t, PlyType* out) {
  static const std::pair<const char*, PlyType> kTypes[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [name, type] : kTypes)
    if (t == name) {
      *out = type;
      return true;
    }
  return false;
}

int TypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool IsInteger(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

struct Property {
  std::string name;
  bool is_list = false;
  PlyType type = PlyType::kFloat32;      // the value type (a list's items)
  PlyType count_type = PlyType::kUint8;  // a list's length
};

struct Element {
  std::string name;
  long long count = 0;
  int line = 0;  // header line
  std::vector<Property> properties;
  long long min_bytes() const {  // per instance in a binary file
    long long n = 0;
    for (const Property& p : properties) n += TypeSize(p.is_list ? p.count_type : p.type);
    return n;
  }
};

enum class Format { kAscii, kBinaryLittle, kBinaryBig };

struct Header {
  Format format = Format::kAscii;
  std::vector<Element> elements;
  size_t body_offset = 0;  // bytes of the header, end_header's newline included
  int lines = 0;
};

// The line of bytes at *pos, without its '\n', into *line; *pos moves past it. False at the
// end of the bytes.
bool TakeLine(const std::string& bytes, size_t* pos, std::string* line) {
  if (*pos >= bytes.size()) return false;
  const size_t end = std::min(bytes.find('\n', *pos), bytes.size());
  line->assign(bytes, *pos, end - *pos);
  *pos = std::min(end + 1, bytes.size());
  return true;
}

Header ParseHeader(const std::string& bytes, const std::string& file) {
  constexpr size_t kMaxHeader = 64 * 1024;
  Header h;
  size_t pos = 0;
  int line_no = 0;
  std::string line;
  auto next = [&]() -> bool {
    if (pos > kMaxHeader || !TakeLine(bytes, &pos, &line)) return false;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find('\0') != std::string::npos)
      throw InputError(file, line_no, "", "NUL byte in the PLY header");
    return true;
  };
  if (!next() || line != "ply") throw InputError(file, 1, "", "not a PLY file (no 'ply' line)");
  bool have_format = false, end = false;
  while (next()) {
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    std::string extra;
    if (kw == "end_header") {
      end = true;
      break;
    } else if (kw.empty() || kw == "comment" || kw == "obj_info") {
      continue;
    } else if (kw == "format") {
      std::string name, version;
      ls >> name >> version;
      if (have_format) throw InputError(file, line_no, "format", "a second format line");
      have_format = true;
      if (name == "ascii")
        h.format = Format::kAscii;
      else if (name == "binary_little_endian")
        h.format = Format::kBinaryLittle;
      else if (name == "binary_big_endian")
        h.format = Format::kBinaryBig;
      else
        throw InputError(file, line_no, "format", "unknown PLY format '" + name + "'");
    } else if (kw == "element") {
      Element e;
      std::string count;
      ls >> e.name >> count;
      e.line = line_no;
      long long v = -1;
      const auto r = std::from_chars(count.data(), count.data() + count.size(), v);
      if (e.name.empty() || r.ec != std::errc() || r.ptr != count.data() + count.size() || v < 0 ||
          v > std::numeric_limits<int>::max() || (ls >> extra))
        throw InputError(file, line_no, "element " + e.name,
                         fmt::format("element count '{}' is not an integer in [0, 2^31)", count));
      for (const Element& o : h.elements)
        if (o.name == e.name)
          throw InputError(file, line_no, "element " + e.name, "a second element of that name");
      e.count = v;
      h.elements.push_back(e);
    } else if (kw == "property") {
      if (h.elements.empty())
        throw InputError(file, line_no, "property", "property before any element");
      Property p;
      std::string type;
      ls >> type;
      bool ok = true;
      if (type == "list") {
        std::string count_type, item_type;
        ls >> count_type >> item_type >> p.name;
        p.is_list = true;
        ok = ParseType(count_type, &p.count_type) && IsInteger(p.count_type) &&
             ParseType(item_type, &p.type);
      } else {
        ls >> p.name;
        ok = ParseType(type, &p.type);
      }
      if (!ok)
        throw InputError(file, line_no, "property",
                         p.is_list ? "unknown list types in '" + line + "'"
                                   : "unknown property type '" + type + "'");
      if (p.name.empty() || (ls >> extra))
        throw InputError(file, line_no, "property", "malformed property line '" + line + "'");
      h.elements.back().properties.push_back(p);
    } else {
      throw InputError(file, line_no, "",
                       "unknown PLY header line '" + line.substr(0, 40) + "' (before end_header)");
    }
  }
  if (!end) throw InputError(file, 0, "end_header", "no end_header line in the first 64 KB");
  if (!have_format) throw InputError(file, 0, "format", "no format line in the PLY header");
  for (const Element& e : h.elements)  // nothing to read, but as many iterations as it says
    if (e.count > 0 && e.properties.empty())
      throw InputError(file, e.line, "element " + e.name, "element without properties");
  h.body_offset = pos;
  h.lines = line_no;
  return h;
}

// ---- ASCII body: one element instance per non-empty line

struct AsciiBody {
  const std::string& bytes;
  const std::string& file;
  size_t pos;
  int line_no;
  std::string line;
  const char* p = nullptr;

  void NextRow(const Element& e, long long i) {
    while (true) {
      if (!TakeLine(bytes, &pos, &line))
        throw InputError(file, line_no, e.name,
                         fmt::format("the file ends at {} {} of {}", e.name, i, e.count));
      ++line_no;
      if (line.find_first_not_of(" \t\r") != std::string::npos) break;
    }
    p = line.c_str();
  }
  double Number(const Element& e, const Property& prop, PlyType type) {
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (*p == '+' && (std::isdigit(static_cast<unsigned char>(p[1])) || p[1] == '.')) ++p;
    const char* end = p;
    while (*end && *end != ' ' && *end != '\t' && *end != '\r') ++end;
    double v = 0;
    const auto r = std::from_chars(p, end, v);
    if (p == end || r.ec != std::errc() || r.ptr != end || !std::isfinite(v) ||
        (IsInteger(type) && v != std::floor(v)))
      throw InputError(file, line_no, e.name + "." + prop.name,
                       fmt::format("'{}' is not {}", std::string(p, end),
                                   IsInteger(type) ? "an integer" : "a finite number"));
    p = end;
    return v;
  }
  void EndRow(const Element& e) {
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (*p) throw InputError(file, line_no, e.name, "more values on the line than properties");
  }
};

// ---- binary body

template <typename T>
double As(const unsigned char* b) {
  T x;
  std::memcpy(&x, b, sizeof(T));
  return static_cast<double>(x);
}

struct BinaryBody {
  const std::string& bytes;
  const std::string& file;
  size_t pos;
  bool big_endian;

  double Number(const Element& e, long long i, const Property& prop, PlyType type) {
    const int n = TypeSize(type);
    if (pos + n > bytes.size())
      throw InputError(file, 0, e.name + "." + prop.name,
                       fmt::format("the file ends inside {} {} of {}", e.name, i, e.count));
    unsigned char b[8];
    std::memcpy(b, bytes.data() + pos, n);
    pos += n;
    if (big_endian) std::reverse(b, b + n);  // to little-endian, the host order (x86, ARM)
    switch (type) {
      case PlyType::kInt8:
        return As<std::int8_t>(b);
      case PlyType::kUint8:
        return As<std::uint8_t>(b);
      case PlyType::kInt16:
        return As<std::int16_t>(b);
      case PlyType::kUint16:
        return As<std::uint16_t>(b);
      case PlyType::kInt32:
        return As<std::int32_t>(b);
      case PlyType::kUint32:
        return As<std::uint32_t>(b);
      case PlyType::kFloat32:
        return As<float>(b);
      case PlyType::kFloat64:
        return As<double>(b);
    }
    return 0;
  }
};

}  // namespace

PlyMesh ReadPlyMesh(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string bytes = ReadFileText(path);
  const Header h = ParseHeader(bytes, file);
  // Binary: the fixed part of every element must fit the file before anything is allocated.
  if (h.format != Format::kAscii) {
    long long need = 0;
    for (const Element& e : h.elements) need += e.count * e.min_bytes();
    const long long body = static_cast<long long>(bytes.size() - h.body_offset);
    if (need > body)
      throw InputError(file, 0, "element",
                       fmt::format("the header's elements need at least {} bytes, the file has "
                                   "{} after the header",
                                   need, body));
  } else {
    long long rows = 0, declared = 0;
    for (size_t i = h.body_offset; i < bytes.size();) {
      const size_t nl = std::min(bytes.find('\n', i), bytes.size());
      if (bytes.find_first_not_of(" \t\r", i) < nl) ++rows;
      i = nl + 1;
    }
    std::string parts;
    for (const Element& e : h.elements) {
      declared += e.count;
      parts += fmt::format("{}{} {}", parts.empty() ? "" : " + ", e.count, e.name);
    }
    if (rows != declared)
      throw InputError(
          file, 0, "element",
          fmt::format("the header declares {} = {} rows, the file has {}", parts, declared, rows));
  }

  PlyMesh mesh;
  AsciiBody ascii{bytes, file, h.body_offset, h.lines, {}, nullptr};
  BinaryBody binary{bytes, file, h.body_offset, h.format == Format::kBinaryBig};
  const bool is_ascii = h.format == Format::kAscii;
  const auto line = [&] { return is_ascii ? ascii.line_no : 0; };  // binary files: no lines
  bool have_vertex = false;
  for (const Element& e : h.elements) {
    const bool vertex = e.name == "vertex", face = e.name == "face";
    // Per property: the vertex coordinate it holds (0, 1, 2 for x, y, z; -1 none), and
    // whether it is the face's index list.
    std::vector<int> axis(e.properties.size(), -1);
    int iface = -1;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (vertex && !p.is_list && (p.name == "x" || p.name == "y" || p.name == "z"))
        axis[k] = p.name[0] - 'x';
      if (face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index"))
        iface = static_cast<int>(k);
    }
    if (vertex) {
      for (int c = 0; c < 3; ++c)
        if (std::find(axis.begin(), axis.end(), c) == axis.end())
          throw InputError(file, e.line, "element vertex", "vertex element without x, y and z");
      have_vertex = true;
      mesh.vertices.resize(3, e.count);
    }
    if (face && iface < 0)
      throw InputError(file, e.line, "element face", "face element without vertex_indices");
    if (face) mesh.faces.resize(3, e.count);  // every face a triangle, or an error below
    for (long long i = 0; i < e.count; ++i) {
      if (is_ascii) ascii.NextRow(e, i);
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        auto number = [&](PlyType t) {
          return is_ascii ? ascii.Number(e, p, t) : binary.Number(e, i, p, t);
        };
        if (!p.is_list) {
          const double v = number(p.type);
          if (axis[k] >= 0) {
            if (!std::isfinite(v))
              throw InputError(file, line(), fmt::format("vertex {}", i), "non-finite coordinate");
            mesh.vertices(axis[k], i) = v;
          }
          continue;
        }
        const double n = number(p.count_type);
        if (n < 0 || n > 1e6)
          throw InputError(file, line(), fmt::format("{} {}.{}", e.name, i, p.name),
                           fmt::format("list length {} is outside [0, 10^6]", n));
        const bool indices = static_cast<int>(k) == iface;
        if (indices && n != 3)
          throw InputError(file, line(), fmt::format("face {}", i),
                           fmt::format("only triangles are supported, found {} indices", n));
        for (int j = 0; j < static_cast<int>(n); ++j) {
          const double v = number(p.type);
          if (!indices) continue;
          if (!(v >= 0 && v < 2147483648.0) || v != std::floor(v))
            throw InputError(file, line(), fmt::format("face {}", i),
                             fmt::format("vertex index {} is not a non-negative integer", v));
          mesh.faces(j, i) = static_cast<int>(v);
        }
      }
      if (is_ascii) ascii.EndRow(e);
    }
  }
  if (!have_vertex) throw InputError(file, 0, "vertex", "no vertex element");
  // The vertex element may follow the faces: the indices are checked once both are read.
  for (long f = 0; f < mesh.faces.cols(); ++f)
    for (int c = 0; c < 3; ++c)
      if (mesh.faces(c, f) >= mesh.vertices.cols())
        throw InputError(file, 0, fmt::format("face {}", f),
                         fmt::format("vertex index {} out of range (the model has {} vertices)",
                                     mesh.faces(c, f), mesh.vertices.cols()));
  return mesh;
}

}  // namespace bopeval
