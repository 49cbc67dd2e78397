#include "eval/eval_data.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <stdexcept>

#include "core/input_error.h"

namespace bopeval {

namespace {

void CheckIds(const std::optional<std::vector<int>>& ids, const char* option) {
  if (!ids) return;
  std::vector<int> sorted = *ids;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < sorted.size(); ++i) {
    if (sorted[i] < 0)
      throw std::invalid_argument(fmt::format("{}: id {} is negative", option, sorted[i]));
    if (i && sorted[i] == sorted[i - 1])
      throw std::invalid_argument(fmt::format("{}: id {} is given twice", option, sorted[i]));
  }
}

}  // namespace

void DatasetOptions::Check() const {
  if (datasets_path.empty()) throw std::invalid_argument("--datasets-path: not set");
  if (targets_filename.empty()) throw std::invalid_argument("--targets-filename: empty");
  csv.Check();
  if (!(symmetry.max_sym_disc_step > 0 && symmetry.max_sym_disc_step <= std::numbers::pi))
    throw std::invalid_argument(
        fmt::format("--max-sym-disc-step: {} rad is not in (0, pi]", symmetry.max_sym_disc_step));
  if (overrides.im_width && *overrides.im_width <= 0)
    throw std::invalid_argument(fmt::format("--im-width: {} is not positive", *overrides.im_width));
  if (overrides.im_height && *overrides.im_height <= 0)
    throw std::invalid_argument(
        fmt::format("--im-height: {} is not positive", *overrides.im_height));
  if (overrides.vsd_delta && !(std::isfinite(*overrides.vsd_delta) && *overrides.vsd_delta > 0))
    throw std::invalid_argument(
        fmt::format("--vsd-delta: {} mm is not a finite value > 0", *overrides.vsd_delta));
  CheckIds(overrides.symmetric_obj_ids, "--sym-obj-ids");
  CheckIds(overrides.obj_ids, "--obj-ids");
  CheckIds(overrides.scene_ids, "scene ids");
}

DatasetData LoadDatasetData(const std::string& dataset, const std::string& split,
                            const std::string& split_type, const DatasetOptions& opt) {
  opt.Check();
  DatasetData d;
  d.datasets_path = opt.datasets_path;
  d.params = GetDatasetParams(dataset, split, split_type, opt.overrides, opt.datasets_path);
  const BopPaths paths = d.paths();
  if (!std::filesystem::is_directory(paths.DatasetDir())) {
    throw InputError(paths.DatasetDir().string(), 0, "",
                     "dataset folder not found (check --datasets-path)");
  }
  d.models_info = LoadModelsInfo(paths.ModelsInfo());
  for (int obj_id : d.params.obj_ids) {
    if (!d.models_info.count(obj_id)) {
      throw InputError(paths.ModelsInfo().string(), 0, std::to_string(obj_id),
                       fmt::format("object {} of dataset '{}' has no entry", obj_id, dataset));
    }
    d.symmetries[obj_id] = SymmetryTransformations(d.models_info[obj_id], opt.symmetry);
  }
  if (opt.load_meshes) {
    std::vector<int> ids = d.params.obj_ids;
    std::vector<ObjectModel> models(ids.size());
    tbb::parallel_for(size_t(0), ids.size(),
                      [&](size_t i) { models[i] = LoadPlyModel(paths.Model(ids[i]), ids[i]); });
    for (size_t i = 0; i < ids.size(); ++i) d.models[ids[i]] = std::move(models[i]);
  }
  const bool localization = opt.targets_filename.find("bop19") != std::string::npos;
  const std::vector<Target> targets =
      LoadTargets(paths.Targets(opt.targets_filename), localization);
  d.targets = OrganizeTargets(targets);
  for (const SceneTargets& st : d.targets) {
    const std::filesystem::path dir = paths.SceneDir(st.scene_id);
    if (!std::filesystem::is_directory(dir)) {
      throw InputError(paths.Targets(opt.targets_filename).string(), 0, "scene_id",
                       fmt::format("target scene {} has no folder {}", st.scene_id, dir.string()));
    }
    SceneData sd;
    sd.camera = LoadSceneCamera(paths.SceneCamera(st.scene_id));
    sd.gt = LoadSceneGt(paths.SceneGt(st.scene_id));
    sd.gt_info = LoadSceneGtInfo(paths.SceneGtInfo(st.scene_id));
    for (const ImageTargets& it : st.images) {
      if (!sd.gt.count(it.im_id))
        throw InputError(
            paths.SceneGt(st.scene_id).string(), 0, std::to_string(it.im_id),
            fmt::format("target image {} of scene {} has no GT", it.im_id, st.scene_id));
      if (!sd.camera.count(it.im_id))
        throw InputError(paths.SceneCamera(st.scene_id).string(), 0, std::to_string(it.im_id),
                         "target image has no camera entry");
      if (!sd.gt_info.count(it.im_id) || sd.gt_info[it.im_id].size() != sd.gt[it.im_id].size())
        throw InputError(paths.SceneGtInfo(st.scene_id).string(), 0, std::to_string(it.im_id),
                         "target image's GT info is missing or does not match scene_gt.json "
                         "(run `bopeval gt-info`)");
      for (const GtInstance& g : sd.gt[it.im_id]) {
        if (!d.models_info.count(g.obj_id))
          throw InputError(paths.SceneGt(st.scene_id).string(), 0,
                           fmt::format("{}.obj_id", it.im_id),
                           fmt::format("GT object {} is not in models_info.json", g.obj_id));
      }
    }
    d.scenes[st.scene_id] = std::move(sd);
  }
  return d;
}

ResultsData LoadResults(const std::filesystem::path& csv, const DatasetData& data,
                        const CsvOptions& csv_opt) {
  const ResultFileName name = ParseResultFileName(csv);
  std::vector<Estimate> estimates = LoadResultsCsv(csv, csv_opt);
  if (csv_opt.skip_other_objects && !estimates.empty()) {
    const std::set<int> ids(data.params.obj_ids.begin(), data.params.obj_ids.end());
    std::set<int> skipped_ids;
    std::vector<Estimate> kept;
    for (Estimate& e : estimates) {
      if (ids.count(e.obj_id) && data.models_info.count(e.obj_id))
        kept.push_back(std::move(e));
      else
        skipped_ids.insert(e.obj_id);
    }
    if (!skipped_ids.empty()) {
      std::fprintf(stderr,
                   "bopeval: note: %s: skipped %zu of %zu estimates, of objects %s (not "
                   "in dataset '%s'; --skip-other-objects)\n",
                   csv.string().c_str(), estimates.size() - kept.size(), estimates.size(),
                   fmt::format("{}", fmt::join(skipped_ids, ",")).c_str(),
                   data.params.name.c_str());
      if (kept.empty())
        throw InputError(csv.string(), 0, "obj_id",
                         fmt::format("no estimate of the dataset's objects ({}) is left after "
                                     "--skip-other-objects",
                                     fmt::join(data.params.obj_ids, ",")));
    }
    estimates = std::move(kept);
  }
  // bop_toolkit scores such a file as if every GT instance were missed (AR 0), which is what
  // a crashed or misconfigured model run leaves behind: refuse it.
  if (estimates.empty())
    throw InputError(csv.string(), 1, "",
                     "no estimates (an empty or header-only results file): nothing to score");
  ResultsData r = MakeResults(std::move(estimates), csv.string(), data);
  r.name = name;
  return r;
}

void ValidateResultsFiles(const std::vector<std::filesystem::path>& csvs,
                          const DatasetOptions& opt) {
  std::map<std::tuple<std::string, std::string, std::string>, std::vector<size_t>> by_dataset;
  for (size_t i = 0; i < csvs.size(); ++i) {
    const ResultFileName n = ParseResultFileName(csvs[i]);
    by_dataset[{n.dataset, n.split, n.split_type}].push_back(i);
  }
  for (const auto& [key, files] : by_dataset) {
    const DatasetData data =
        LoadDatasetData(std::get<0>(key), std::get<1>(key), std::get<2>(key), opt);
    for (size_t i : files) LoadResults(csvs[i], data, opt.csv);
  }
}

ResultsData MakeResults(std::vector<Estimate> estimates, const std::string& file,
                        const DatasetData& data) {
  ResultsData r;
  r.path = file;
  r.estimates = std::move(estimates);
  r.timing = CheckTimings(r.estimates, file);
  const BopPaths paths = data.paths();
  std::map<int, std::optional<SceneGt>> other_scenes;  // scenes without targets
  for (size_t i = 0; i < r.estimates.size(); ++i) {
    const Estimate& e = r.estimates[i];
    if (!data.models_info.count(e.obj_id) ||
        std::find(data.params.obj_ids.begin(), data.params.obj_ids.end(), e.obj_id) ==
            data.params.obj_ids.end()) {
      throw InputError(
          file, e.line, "obj_id",
          fmt::format("unknown object {} (dataset '{}' has objects {}; "
                      "--skip-other-objects drops such rows)",
                      e.obj_id, data.params.name, fmt::join(data.params.obj_ids, ",")));
    }
    const SceneGt* gt = nullptr;
    auto sit = data.scenes.find(e.scene_id);
    if (sit != data.scenes.end()) {
      gt = &sit->second.gt;
    } else {
      auto& cached = other_scenes[e.scene_id];
      if (!cached) {
        const auto p = paths.SceneGt(e.scene_id);
        if (std::filesystem::exists(p)) {
          cached = LoadSceneGt(p);
        } else if (std::filesystem::is_directory(paths.SceneDir(e.scene_id))) {
          cached = SceneGt{};  // a scene without GT: images cannot be checked
        } else {
          throw InputError(
              file, e.line, "scene_id",
              fmt::format("scene {} is not in {}", e.scene_id, paths.SplitDir().string()));
        }
      }
      gt = &*cached;
    }
    if (!gt->empty() && !gt->count(e.im_id)) {
      throw InputError(file, e.line, "im_id",
                       fmt::format("image {} is not in scene {}", e.im_id, e.scene_id));
    }
    r.groups[{e.scene_id, e.im_id, e.obj_id}].push_back(static_cast<int>(i));
  }
  return r;
}

}  // namespace bopeval
