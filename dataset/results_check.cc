#include "dataset/results_check.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "dataset/dataset_params.h"
#include "dataset/json_io.h"

namespace bopeval {
namespace {

bool Contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// "1-15" or "1,5,8" for a message.
std::string IdList(const std::vector<int>& ids) {
  std::vector<int> s = ids;
  std::sort(s.begin(), s.end());
  bool range = !s.empty();
  for (size_t i = 1; i < s.size(); ++i) range = range && s[i] == s[i - 1] + 1;
  if (range && s.size() > 2) return fmt::format("{}-{}", s.front(), s.back());
  return fmt::format("{}", fmt::join(s, ","));
}

}  // namespace

void CheckResultFileName(const std::string& file, const std::string& dataset,
                         std::vector<InputError>* problems) {
  try {
    const ResultFileName name = ParseResultFileName(file);
    if (!dataset.empty() && name.dataset != dataset)
      problems->emplace_back(
          file, 0, "file name",
          fmt::format("names dataset '{}', not '{}' (--dataset)", name.dataset, dataset));
  } catch (const InputError& e) {
    problems->push_back(e);
  }
}

ResultsCheckReport CheckResultsCsvText(const std::string& text, const std::string& file,
                                       const ResultsCheckOptions& opt) {
  ResultsCheckReport rep;
  std::vector<InputError>& P = rep.problems;
  CheckResultFileName(file, opt.dataset, &P);
  std::vector<InputError> row_problems;
  const std::vector<Estimate> ests = ParseResultsCsv(text, file, opt.csv, &row_problems);
  // Rows: every line but a header on line 1 and the empty rest after a final newline.
  for (size_t p = 0, line = 1; p < text.size(); ++line) {
    const size_t nl = text.find('\n', p);
    const std::string_view l(text.data() + p, (nl == std::string::npos ? text.size() : nl) - p);
    if (!(line == 1 && l.find("scene_id,im_id,obj_id,score,R,t,time") != std::string::npos))
      ++rep.rows;
    p = nl == std::string::npos ? text.size() : nl + 1;
  }
  // The value checks of the parsed rows, merged with the parse problems in line order.
  std::vector<InputError> value_problems;
  using PoseKey = std::tuple<int, int, int, std::array<double, 12>>;
  std::map<PoseKey, int> first_line;
  std::map<std::pair<int, int>, std::pair<double, int>> image_time;  // first time, its line
  bool any_time = false, any_no_time = false;
  for (const Estimate& e : ests) {
    auto bad = [&](const char* field, const std::string& what) {
      value_problems.emplace_back(file, e.line, field, what);
    };
    bool ok = true;
    if (e.scene_id < 0) ok = false, bad("scene_id", fmt::format("negative id {}", e.scene_id));
    if (e.im_id < 0) ok = false, bad("im_id", fmt::format("negative id {}", e.im_id));
    if (e.obj_id < 0) ok = false, bad("obj_id", fmt::format("negative id {}", e.obj_id));
    if (e.obj_id >= 0 && opt.obj_ids && !Contains(*opt.obj_ids, e.obj_id))
      ok = false, bad("obj_id", fmt::format("unknown object {} (dataset '{}' has objects {})",
                                            e.obj_id, opt.dataset, IdList(*opt.obj_ids)));
    if (e.scene_id >= 0 && opt.scene_ids && !opt.scene_ids->empty() &&
        !Contains(*opt.scene_ids, e.scene_id))
      ok = false, bad("scene_id", fmt::format("scene {} is not in the split (scenes {})",
                                              e.scene_id, IdList(*opt.scene_ids)));
    std::array<double, 12> pose;
    for (int i = 0; i < 9; ++i) pose[i] = e.cam_from_model.R(i / 3, i % 3);
    for (int i = 0; i < 3; ++i) pose[9 + i] = e.cam_from_model.t[i];
    const auto [it, fresh] =
        first_line.emplace(PoseKey{e.scene_id, e.im_id, e.obj_id, pose}, e.line);
    if (!fresh)
      ok = false,
      bad("", fmt::format("repeats line {} (the same scene, image, object and pose)", it->second));
    if (e.time < 0) {
      any_no_time = true;
    } else {
      any_time = true;
      const auto [t, first] =
          image_time.emplace(std::make_pair(e.scene_id, e.im_id), std::make_pair(e.time, e.line));
      if (!first && std::abs(t->second.first - e.time) > 0.001)
        ok = false,
        bad("time", fmt::format("{} s for scene {} image {}, but line {} gives {} s "
                                "(the time is per image; bop_toolkit allows 0.001 s)",
                                e.time, e.scene_id, e.im_id, t->second.second, t->second.first));
    }
    if (ok) ++rep.estimates;
  }
  std::set<std::pair<int, int>> images;
  for (const Estimate& e : ests) images.insert({e.scene_id, e.im_id});
  rep.images = static_cast<long>(images.size());
  row_problems.insert(row_problems.end(), value_problems.begin(), value_problems.end());
  std::stable_sort(row_problems.begin(), row_problems.end(),
                   [](const InputError& a, const InputError& b) { return a.line() < b.line(); });
  P.insert(P.end(), row_problems.begin(), row_problems.end());
  if (rep.rows == 0)
    P.emplace_back(file, 1, "", "no estimates (an empty or header-only results file)");
  if (any_time && any_no_time)
    rep.notes.push_back(
        "some rows have a time and some have none (-1): bop_toolkit then reports no average "
        "time per image");
  else if (any_no_time)
    rep.notes.push_back("no row has a time (-1): no average time per image will be reported");
  return rep;
}

ResultsCheckReport CheckResultsCsvFile(const std::filesystem::path& path,
                                       const ResultsCheckOptions& opt) {
  return CheckResultsCsvText(ReadFileText(path), path.string(), opt);
}

}  // namespace bopeval
