#include "dataset/results_csv.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <charconv>
#include <cmath>
#include <map>
#include <stdexcept>

#include "core/input_error.h"
#include "core/numeric.h"
#include "dataset/json_io.h"

namespace bopeval {

void CsvOptions::Check() const {
  if (!std::isfinite(rotation_tolerance) || rotation_tolerance < 0)
    throw std::invalid_argument(
        fmt::format("--rotation-tolerance: {} is not a finite value >= 0", rotation_tolerance));
}
namespace {

std::string_view Trim(std::string_view s) {
  const char* ws = " \t\r\n\v\f";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  const size_t e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

int ParseInt(std::string_view raw, const std::string& file, int line, const char* field) {
  const std::string_view s = Trim(raw);
  int v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw InputError(file, line, field, fmt::format("'{}' is not an integer", raw));
  return v;
}

double ParseDouble(std::string_view raw, const std::string& file, int line,
                   const std::string& field) {
  std::string_view s = Trim(raw);
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  double v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    // from_chars also reads "inf"/"nan": report those as non-finite below.
    throw InputError(file, line, field, fmt::format("'{}' is not a number", raw));
  }
  if (!std::isfinite(v))
    throw InputError(file, line, field, fmt::format("non-finite value '{}'", raw));
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> ParseVector(std::string_view s, const std::string& file, int line,
                                        const char* field) {
  Eigen::Matrix<double, N, 1> v;
  int n = 0;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i >= s.size()) break;
    size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (n >= N)
      throw InputError(file, line, field, fmt::format("expected {} numbers, found more", N));
    v[n] = ParseDouble(s.substr(i, j - i), file, line, fmt::format("{}[{}]", field, n));
    ++n;
    i = j;
  }
  if (n != N)
    throw InputError(file, line, field,
                     fmt::format("expected {} space-separated numbers, found {}", N, n));
  return v;
}

}  // namespace

std::vector<Estimate> ParseResultsCsv(const std::string& text, const std::string& file,
                                      const CsvOptions& opt, std::vector<InputError>* problems) {
  static const std::string kHeader = "scene_id,im_id,obj_id,score,R,t,time";
  std::vector<Estimate> out;
  size_t pos = 0;
  int line_no = 0;
  // Runs one check; without `problems` its InputError propagates (the first problem ends the
  // parse), with it the problem is kept and false returned (the row is then dropped).
  auto check = [&](auto&& fn) -> bool {
    if (!problems) {
      fn();
      return true;
    }
    try {
      fn();
      return true;
    } catch (const InputError& e) {
      problems->push_back(e);
      return false;
    }
  };
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    const bool last = nl == std::string::npos;
    std::string_view line(text.data() + pos, (last ? text.size() : nl) - pos);
    pos = last ? text.size() : nl + 1;
    ++line_no;
    if (line_no == 1 && line.find(kHeader) != std::string_view::npos) continue;
    std::vector<std::string_view> f;
    size_t s = 0;
    while (true) {
      const size_t c = line.find(',', s);
      f.push_back(line.substr(s, c == std::string_view::npos ? std::string_view::npos : c - s));
      if (c == std::string_view::npos) break;
      s = c + 1;
    }
    const bool shape_ok = check([&] {
      if (Trim(line).empty())
        throw InputError(file, line_no, "", "blank line (bop_toolkit rejects the file)");
      if (f.size() != 7)
        throw InputError(file, line_no, "",
                         fmt::format("expected 7 comma-separated fields "
                                     "(scene_id,im_id,obj_id,score,R,t,time), found {}",
                                     f.size()));
    });
    if (!shape_ok) continue;
    Estimate e;
    e.line = line_no;
    Eigen::Matrix<double, 9, 1> r;
    bool ok = check([&] { e.scene_id = ParseInt(f[0], file, line_no, "scene_id"); });
    ok &= check([&] { e.im_id = ParseInt(f[1], file, line_no, "im_id"); });
    ok &= check([&] { e.obj_id = ParseInt(f[2], file, line_no, "obj_id"); });
    ok &= check([&] { e.score = ParseDouble(f[3], file, line_no, "score"); });
    const bool r_ok = check([&] { r = ParseVector<9>(f[4], file, line_no, "R"); });
    ok &= check([&] { e.cam_from_model.t = ParseVector<3>(f[5], file, line_no, "t"); });
    ok &= check([&] { e.time = ParseDouble(f[6], file, line_no, "time"); });
    Eigen::Matrix3d& R = e.cam_from_model.R;
    if (r_ok) {
      R << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
      ok &= check([&] { CheckRotation(R, opt.rotation_tolerance, file, line_no, "R"); });
    }
    if (ok && r_ok) out.push_back(e);
  }
  return out;
}

void CheckRotation(const Eigen::Matrix3d& R, double tolerance, const std::string& file, int line,
                   const std::string& field) {
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  // Written so that NaN fails too.
  if (!(orth <= tolerance && std::abs(det - 1.0) <= tolerance)) {
    throw InputError(file, line, field,
                     fmt::format("not a rotation matrix: max|R^T R - I| = {:.3g}, det = {:.6g} "
                                 "(tolerance {:g})",
                                 orth, det, tolerance));
  }
}

void ValidateEstimates(const std::vector<Estimate>& ests, const std::string& source,
                       const CsvOptions& opt) {
  for (const Estimate& e : ests) {
    auto finite = [&](double v, const std::string& field) {
      if (!std::isfinite(v))
        throw InputError(source, e.line, field, fmt::format("non-finite value {}", v));
    };
    finite(e.score, "score");
    for (int i = 0; i < 9; ++i) finite(e.cam_from_model.R(i / 3, i % 3), fmt::format("R[{}]", i));
    for (int i = 0; i < 3; ++i) finite(e.cam_from_model.t[i], fmt::format("t[{}]", i));
    finite(e.time, "time");
    CheckRotation(e.cam_from_model.R, opt.rotation_tolerance, source, e.line, "R");
  }
}

std::vector<Estimate> LoadResultsCsv(const std::filesystem::path& path, const CsvOptions& opt) {
  return ParseResultsCsv(ReadFileText(path), path.string(), opt);
}

std::string ResultsCsvText(const std::vector<Estimate>& ests) {
  std::string out = "scene_id,im_id,obj_id,score,R,t,time\n";
  for (const Estimate& e : ests) {
    std::string r, t;
    for (int i = 0; i < 9; ++i) {
      if (i) r.push_back(' ');
      r.append(PyFloatRepr(e.cam_from_model.R(i / 3, i % 3)));
    }
    for (int i = 0; i < 3; ++i) {
      if (i) t.push_back(' ');
      t.append(PyFloatRepr(e.cam_from_model.t[i]));
    }
    out.append(fmt::format("{},{},{},{},{},{},{}\n", e.scene_id, e.im_id, e.obj_id,
                           PyFloatRepr(e.score), r, t, PyFloatRepr(e.time)));
  }
  return out;
}

TimingInfo CheckTimings(const std::vector<Estimate>& ests, const std::string& file) {
  TimingInfo info;
  std::map<std::pair<int, int>, size_t> index;
  std::vector<double> times;
  for (const Estimate& e : ests) {
    if (e.time < 0) {
      info.available = false;
      continue;
    }
    const auto key = std::make_pair(e.scene_id, e.im_id);
    auto it = index.find(key);
    if (it == index.end()) {
      index.emplace(key, times.size());
      times.push_back(e.time);
    } else if (std::abs(times[it->second] - e.time) > 0.001) {
      throw InputError(file, e.line, "time",
                       fmt::format("time {} for scene {} image {} differs from the image's "
                                   "first time {} by more than 0.001 s (the time is per image)",
                                   e.time, e.scene_id, e.im_id, times[it->second]));
    }
  }
  info.average_per_image = info.available ? NumpyMean(times) : -1.0;
  return info;
}

}  // namespace bopeval
