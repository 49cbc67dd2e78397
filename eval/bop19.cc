#include "eval/bop19.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "core/input_error.h"
#include "core/numeric.h"
#include "dataset/json_io.h"
#include "eval/errors_stage.h"
#include "render/renderer.h"

namespace bopeval {
namespace {

double ResolveVsdDelta(const DatasetData& data, const EvalOptions& opt) {
  if (opt.vsd_delta) return *opt.vsd_delta;
  if (data.params.vsd_delta) return *data.params.vsd_delta;
  throw std::invalid_argument(fmt::format(
      "dataset '{}' has no VSD delta in bop_toolkit's table; give --vsd-delta or leave vsd out "
      "of --errors",
      data.params.name));
}

bool NeedsMeshes(const std::vector<ErrorType>& types) { return !types.empty(); }

DatasetData LoadForResults(const ResultFileName& name, const EvalOptions& opt, bool meshes) {
  opt.Check();
  // An error type the dataset does not support fails before anything is read.
  const DatasetParams params =
      GetDatasetParams(name.dataset, name.split, name.split_type, opt.input.overrides);
  for (ErrorType t : opt.errors) params.CheckErrorType(ErrorTypeName(t));
  DatasetOptions input = opt.input;
  input.load_meshes = meshes;
  return LoadDatasetData(name.dataset, name.split, name.split_type, input);
}

// The scores of one error type, before its folders are scored.
ErrorTypeScores NewTypeScores(ErrorType type, const std::vector<double>& taus) {
  ErrorTypeScores ts;
  ts.type = type;
  ts.taus = taus;
  ts.thresholds = DefaultThresholds(type);
  return ts;
}

// The scores of one error folder, one entry per threshold of its type.
struct FolderScores {
  std::vector<double> recalls;
  std::vector<LocalizationScores> scores;
};

// The files ScoreErrorFolder writes per threshold: matches (when written) and scores.
size_t FilesPerThreshold(const EvalOptions& opt) { return opt.write_matches ? 2 : 1; }

// Scores one error folder for all thresholds of its type, the thresholds in parallel; writes
// the matches/scores files into the places first, first + 1, ... reserved in *files (files:
// null = none).
FolderScores ScoreErrorFolder(const ErrorFolder& folder, const DatasetData& data,
                              const EvalOptions& opt, const GtValidity& valid,
                              const std::vector<double>& thresholds, StagedOutput* files,
                              size_t first) {
  const ErrorSet norm = NormalizedErrors(folder.set, data);
  FolderScores out;
  out.recalls.resize(thresholds.size());
  out.scores.resize(thresholds.size());
  const size_t per_threshold = FilesPerThreshold(opt);
  tbb::parallel_for(size_t(0), thresholds.size(), [&](size_t k) {
    const double th = thresholds[k];
    const std::vector<MatchRecord> matches = MatchErrors(norm, data, valid, {th}, opt.n_top);
    const LocalizationScores s = CalcLocalizationScores(matches, data, opt.n_top);
    const std::string sig = ScoreSignature(th, opt.visib_gt_min);
    if (files) {
      size_t place = first + k * per_threshold;
      if (opt.write_matches)
        files->AddAt(place++, folder.dir / fmt::format("matches_{}.json", sig),
                     MatchesFileText(matches));
      files->AddAt(place, folder.dir / fmt::format("scores_{}.json", sig), ScoresFileText(s));
    }
    out.recalls[k] = s.recall;
    out.scores[k] = s;
  });
  return out;
}

void AppendFolderScores(FolderScores&& f, ErrorTypeScores* ts) {
  ts->recalls.insert(ts->recalls.end(), f.recalls.begin(), f.recalls.end());
  for (LocalizationScores& s : f.scores) ts->scores.push_back(std::move(s));
}

GtValidity ValidGt(const DatasetData& data, const EvalOptions& opt) {
  ScoresOptions so;
  so.visib_gt_min = opt.visib_gt_min;
  so.n_top = opt.n_top;
  return ComputeGtValidity(data, so);
}

// The errors of one type, with the renderer (made once, on first use) for VSD.
ErrorSet ComputeTypeErrors(const DatasetData& data, const ResultsData& results, ErrorType type,
                           const EvalOptions& opt, std::optional<Renderer>* renderer) {
  ErrorsOptions eo;
  eo.n_top = opt.n_top;
  eo.quiet = opt.quiet;
  if (type == ErrorType::kVsd) {
    eo.vsd_delta = ResolveVsdDelta(data, opt);
    if (!*renderer) {
      renderer->emplace();
      for (const auto& [id, m] : data.models) (*renderer)->AddModel(m);
    }
    eo.renderer = &**renderer;
  }
  return ComputeErrors(data, results, type, eo);
}

// The errors of one type: from the parts of a sharded run when given, else computed.
ErrorSet TypeErrors(const DatasetData& data, const ResultsData& results, ErrorType type,
                    const EvalOptions& opt, std::optional<Renderer>* renderer,
                    const std::optional<PartSet>& parts) {
  if (parts) return LoadMergedErrors(*parts, ErrorTypeName(type), type, opt.n_top, data, results);
  return ComputeTypeErrors(data, results, type, opt, renderer);
}

// The parts folder of a merge, checked against the results CSV and the targets.
std::optional<PartSet> MergeParts(const EvalOptions& opt, const std::filesystem::path& csv,
                                  const DatasetData& data) {
  if (!opt.merge_parts) return std::nullopt;
  PartSet parts = LoadPartSet(*opt.merge_parts);
  CheckPartResults(parts, csv, data.targets);
  return parts;
}

// A shard of eval / errors: the errors of its target images, written as its part.
std::filesystem::path WriteErrorsPart(DatasetData data, const ResultsData& results,
                                      const std::filesystem::path& results_csv,
                                      const ResultFileName& name, const EvalOptions& opt) {
  const ShardUnits units = ShardUnitsOf(data.targets, opt.shard->shard);
  data.targets = ShardTargets(data.targets, opt.shard->shard);
  const std::filesystem::path part_dir =
      PartsDir(opt.out_dir, name.result_name) / ShardPartName(opt.shard->shard);
  RefuseLinkedFolders(opt.out_dir, part_dir);
  StagedOutput files(opt.out_dir);
  PartWriter part(&files, part_dir);
  std::optional<Renderer> renderer;
  for (ErrorType t : opt.errors) {
    if (t == ErrorType::kVsd) ResolveVsdDelta(data, opt);
    StagePartErrors(&part, ErrorTypeName(t), ComputeTypeErrors(data, results, t, opt, &renderer));
  }
  part.AddManifest(*opt.shard, results_csv, units);
  std::filesystem::remove_all(part_dir);  // an earlier try of this shard
  files.Commit();
  return part_dir;
}

// VSD's taus (its folders), empty for the other types.
std::vector<double> TausOf(ErrorType type) {
  return type == ErrorType::kVsd ? ErrorsOptions{}.vsd_taus : std::vector<double>{};
}

// The error folders of a type: one per tau for VSD, else one.
size_t FolderCount(ErrorType type) { return type == ErrorType::kVsd ? TausOf(type).size() : 1; }

// Stages the error folders of one type's set (VSD: one per tau) in parallel, each a copy of
// the records while it is used (so as many copies as threads at most). Folder i's places in
// *files (files: null = none) are its error files, then extra_per_folder more for
// then(folder, i, first place after its error files); the files keep the serial order.
template <typename Then>
void StageErrorFolders(const ErrorSet& set, const std::filesystem::path& result_dir, double delta,
                       StagedOutput* files, size_t extra_per_folder, Then then) {
  const size_t num_folders = FolderCount(set.type);
  const size_t per_folder = set.scene_order.size() + extra_per_folder;
  const size_t first = files ? files->Reserve(num_folders * per_folder) : 0;
  tbb::parallel_for(size_t(0), num_folders, [&](size_t i) {
    const ErrorFolder f = ErrorFolderOf(set, result_dir, i, TausOf(set.type), delta);
    size_t place = first + i * per_folder;
    if (files)
      for (const OutputFile& o : ErrorFolderFiles(f)) files->AddAt(place++, o.path, o.text);
    then(f, i, place);
  });
}

}  // namespace

const ErrorTypeScores* EvalSummary::Find(ErrorType t) const {
  for (const auto& s : types)
    if (s.type == t) return &s;
  return nullptr;
}

Json EvalSummary::Bop19Json() const {
  Json j = Json::object();
  const ErrorTypeScores* vsd = Find(ErrorType::kVsd);
  const ErrorTypeScores* mssd = Find(ErrorType::kMssd);
  const ErrorTypeScores* mspd = Find(ErrorType::kMspd);
  if (vsd && mssd && mspd) {
    j["bop19_average_recall"] =
        NumpyMean({vsd->average_recall, mssd->average_recall, mspd->average_recall});
  }
  if (mspd) j["bop19_average_recall_mspd"] = mspd->average_recall;
  if (mssd) j["bop19_average_recall_mssd"] = mssd->average_recall;
  if (vsd) j["bop19_average_recall_vsd"] = vsd->average_recall;
  j["bop19_average_time_per_image"] = average_time_per_image;
  return j;
}

Json EvalSummary::SummaryJson() const {
  Json j = Json::object();
  j["result_name"] = result_name;
  j["bopeval_version"] = BOPEVAL_VERSION;
  Json avg = Json::object(), rec = Json::object(), at01 = Json::object();
  for (const ErrorTypeScores& t : types) {
    const std::string name = ErrorTypeName(t.type);
    avg[name] = t.average_recall;
    Json r = Json::object();
    r["thresholds"] = t.thresholds;
    if (!t.taus.empty()) r["taus"] = t.taus;
    r["recall"] = t.recalls;
    Json per_obj = Json::array();
    for (const LocalizationScores& s : t.scores) per_obj.push_back(ScoresJson(s));
    r["scores"] = per_obj;
    rec[name] = r;
    if (t.type == ErrorType::kAd || t.type == ErrorType::kAdd || t.type == ErrorType::kAdi) {
      for (size_t i = 0; i < t.thresholds.size(); ++i)
        if (t.thresholds[i] == 0.1) at01[name] = t.recalls[i];
    }
  }
  j["average_recall"] = avg;
  j["recalls"] = rec;
  if (!at01.empty()) j["recall_at_0.1d"] = at01;
  j["scores_bop19"] = Bop19Json();
  return j;
}

void EvalOptions::Check() const {
  input.Check();
  if (errors.empty()) throw std::invalid_argument("--errors: no error type");
  if (n_top < -1) throw std::invalid_argument(fmt::format("--n-top: {} is below -1", n_top));
  if (!(visib_gt_min == -1 || (visib_gt_min >= 0 && visib_gt_min <= 1)))
    throw std::invalid_argument(
        fmt::format("--visib-gt-min: {} is neither -1 nor in [0, 1]", visib_gt_min));
  if (vsd_delta && !(std::isfinite(*vsd_delta) && *vsd_delta > 0))
    throw std::invalid_argument(
        fmt::format("--vsd-delta: {} mm is not a finite value > 0", *vsd_delta));
}

std::vector<std::filesystem::path> RunErrors(const std::filesystem::path& results_csv,
                                             const EvalOptions& opt) {
  const ResultFileName name = ParseResultFileName(results_csv);
  if (opt.shard && opt.merge_parts) throw std::invalid_argument("--shard: not with a merge");
  DatasetData data = LoadForResults(name, opt, NeedsMeshes(opt.errors) && !opt.merge_parts);
  const ResultsData results = LoadResults(results_csv, data, opt.input.csv);
  if (opt.shard) return {WriteErrorsPart(std::move(data), results, results_csv, name, opt)};
  const std::optional<PartSet> parts = MergeParts(opt, results_csv, data);
  const std::filesystem::path result_dir = opt.out_dir / name.result_name;
  std::optional<Renderer> renderer;
  StagedOutput files(opt.out_dir);  // moved into place once everything is computed
  std::vector<std::filesystem::path> dirs;
  for (ErrorType t : opt.errors) {
    const ErrorSet set = TypeErrors(data, results, t, opt, &renderer, parts);
    const double delta = t == ErrorType::kVsd ? ResolveVsdDelta(data, opt) : 0;
    StageErrorFolders(set, result_dir, delta, &files, 0, [](const ErrorFolder&, size_t, size_t) {});
    for (const auto& dir : ErrorFolderPaths(result_dir, t, set.n_top, TausOf(t), delta))
      dirs.push_back(dir);
  }
  files.Commit();
  return dirs;
}

EvalSummary EvaluateBop19(const DatasetData& data, const ResultsData& results,
                          const EvalOptions& opt, StagedOutput* files,
                          const std::optional<PartSet>& parts) {
  opt.Check();
  EvalSummary summary;
  summary.result_name = results.name.result_name;
  summary.result_dir = opt.out_dir / results.name.result_name;
  summary.average_time_per_image = results.timing.average_per_image;
  std::optional<Renderer> renderer;
  const GtValidity valid = ValidGt(data, opt);
  for (ErrorType t : opt.errors) {
    const ErrorSet set = TypeErrors(data, results, t, opt, &renderer, parts);
    const double delta = t == ErrorType::kVsd ? ResolveVsdDelta(data, opt) : 0;
    ErrorTypeScores ts = NewTypeScores(t, TausOf(t));
    std::vector<FolderScores> folder_scores(FolderCount(t));
    StageErrorFolders(
        set, summary.result_dir, delta, files, ts.thresholds.size() * FilesPerThreshold(opt),
        [&](const ErrorFolder& f, size_t i, size_t place) {
          folder_scores[i] = ScoreErrorFolder(f, data, opt, valid, ts.thresholds, files, place);
        });
    for (FolderScores& fs : folder_scores) AppendFolderScores(std::move(fs), &ts);
    ts.average_recall = NumpyMean(ts.recalls);
    summary.types.push_back(std::move(ts));
  }
  if (files) {
    files->Add(summary.result_dir / "scores_bop19.json", BopJsonText(summary.Bop19Json()));
    files->Add(summary.result_dir / "bopeval_summary.json", BopJsonText(summary.SummaryJson()));
  }
  return summary;
}

EvalSummary RunEval(const std::filesystem::path& results_csv, const EvalOptions& opt) {
  if (opt.shard) throw std::invalid_argument("--shard: RunEval writes no part (RunErrors does)");
  const ResultFileName name = ParseResultFileName(results_csv);
  const DatasetData data = LoadForResults(name, opt, NeedsMeshes(opt.errors) && !opt.merge_parts);
  const ResultsData results = LoadResults(results_csv, data, opt.input.csv);
  const std::optional<PartSet> parts = MergeParts(opt, results_csv, data);
  StagedOutput files(opt.out_dir);  // moved into place once everything is computed
  EvalSummary summary = EvaluateBop19(data, results, opt, &files, parts);
  files.Commit();
  return summary;
}

EvalSummary RunScores(const std::filesystem::path& result_dir_in, const EvalOptions& opt) {
  std::filesystem::path result_dir = result_dir_in;
  if (result_dir.filename().empty()) result_dir = result_dir.parent_path();
  const ResultFileName name = ParseResultFileName(result_dir.filename().string() + ".csv");
  const DatasetData data = LoadForResults(name, opt, false);
  EvalSummary summary;
  summary.result_name = name.result_name;
  // The score files go beside the error files, or under <scores_out_dir>/<result_name>/ (as
  // bop_toolkit's eval_calc_scores.py --eval_path), in the same layout.
  summary.result_dir = opt.scores_out_dir ? *opt.scores_out_dir / name.result_name : result_dir;
  StagedOutput files(summary.result_dir);
  const GtValidity valid = ValidGt(data, opt);
  for (ErrorType t : opt.errors) {
    const double delta = t == ErrorType::kVsd ? ResolveVsdDelta(data, opt) : 0;
    ErrorTypeScores ts = NewTypeScores(t, TausOf(t));
    for (const auto& dir : ErrorFolderPaths(result_dir, t, opt.n_top, TausOf(t), delta)) {
      const size_t first = files.Reserve(ts.thresholds.size() * FilesPerThreshold(opt));
      AppendFolderScores(ScoreErrorFolder({summary.result_dir / dir.lexically_relative(result_dir),
                                           LoadErrorDir(dir, t, opt.n_top, data)},
                                          data, opt, valid, ts.thresholds, &files, first),
                         &ts);
    }
    ts.average_recall = NumpyMean(ts.recalls);
    summary.types.push_back(std::move(ts));
  }
  // Times are not in error files; bop_toolkit reads them from the CSV.
  summary.average_time_per_image = -1;
  if (opt.times_csv) {
    summary.average_time_per_image =
        CheckTimings(LoadResultsCsv(*opt.times_csv, opt.input.csv), opt.times_csv->string())
            .average_per_image;
  }
  files.Add(summary.result_dir / "scores_bop19.json", BopJsonText(summary.Bop19Json()));
  files.Add(summary.result_dir / "bopeval_summary.json", BopJsonText(summary.SummaryJson()));
  files.Commit();
  return summary;
}

}  // namespace bopeval
