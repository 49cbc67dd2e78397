#include "ablation/ablation.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "ablation/training.h"
#include "core/input_error.h"
#include "core/names.h"
#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "model_runner/registry.h"
#include "reports/tables.h"
#include "synth/synth.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const fs::path& file, const std::string& field, const std::string& what) {
  throw InputError(file.string(), 0, field, what);
}

void CheckKeys(const Json& obj, const std::set<std::string>& allowed, const fs::path& file,
               const std::string& prefix) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (allowed.count(it.key())) continue;
    std::string known;
    for (const std::string& k : allowed) {
      if (!known.empty()) known += ", ";
      known += k;
    }
    Fail(file, prefix + it.key(), fmt::format("unknown key (known: {})", known));
  }
}

const Json* Find(const Json& obj, const std::string& key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

std::string RequiredString(const Json& obj, const std::string& key, const fs::path& file,
                           const std::string& field) {
  const Json* v = Find(obj, key);
  if (!v) Fail(file, field, "missing");
  if (!v->is_string() || v->get<std::string>().empty())
    Fail(file, field, "expected a non-empty string");
  return v->get<std::string>();
}

std::string OptionalString(const Json& obj, const std::string& key, const fs::path& file,
                           const std::string& field, const std::string& fallback) {
  const Json* v = Find(obj, key);
  if (!v) return fallback;
  if (!v->is_string()) Fail(file, field, "expected a string");
  return v->get<std::string>();
}

bool OptionalBool(const Json& obj, const std::string& key, const fs::path& file,
                  const std::string& field, bool fallback) {
  const Json* v = Find(obj, key);
  if (!v) return fallback;
  if (v->is_boolean()) return v->get<bool>();
  if (v->is_string() && (*v == "on" || *v == "off")) return *v == "on";
  Fail(file, field, "expected true / false (or \"on\" / \"off\")");
}

fs::path Resolve(const fs::path& base_dir, const std::string& p) {
  const fs::path path(p);
  return path.is_absolute() || base_dir.empty() ? path : base_dir / path;
}

// Builtins plus the variant's plugin (a fresh registry per variant, so that two plugins may
// register the same runner name for different variants).
RunnerRegistry VariantRegistry(const AblationVariant& v) {
  RunnerRegistry registry;
  RegisterBuiltinRunners(&registry);
  if (!v.plugin.empty()) LoadRunnerPlugin(v.plugin, &registry);
  return registry;
}

void CheckVariantRunner(const AblationVariant& v, const RunnerRegistry& registry,
                        const fs::path& file, const std::string& prefix) {
  if (registry.Has(v.runner)) return;
  std::string known;
  for (const std::string& n : registry.Names()) {
    if (!known.empty()) known += ", ";
    known += n;
  }
  Fail(file, prefix + ".runner", fmt::format("unknown runner '{}' (known: {})", v.runner, known));
}

AblationVariant ParseVariant(const Json& j, size_t index, const fs::path& file,
                             const fs::path& base_dir, const Json& training_defaults) {
  const std::string prefix = fmt::format("variants[{}]", index);
  if (!j.is_object()) Fail(file, prefix, "expected an object");
  CheckKeys(j, {"name", "runner", "model", "tta", "options", "plugin", "train", "seeds"}, file,
            prefix + ".");
  AblationVariant v;
  v.name = RequiredString(j, "name", file, prefix + ".name");
  CheckNamePart(v.name, file.string(), prefix + ".name");
  if (v.name.find('_') != std::string::npos)
    Fail(file, prefix + ".name",
         fmt::format("'{}': the name is the METHOD part of METHOD_DATASET-SPLIT.csv and may "
                     "not hold '_'",
                     v.name));
  v.runner = RequiredString(j, "runner", file, prefix + ".runner");
  const std::string model = OptionalString(j, "model", file, prefix + ".model", "");
  if (!model.empty()) v.model = Resolve(base_dir, model);
  v.tta = OptionalBool(j, "tta", file, prefix + ".tta", true);
  if (const Json* opts = Find(j, "options")) {
    if (!opts->is_object()) Fail(file, prefix + ".options", "expected an object {key: value}");
    for (auto it = opts->begin(); it != opts->end(); ++it) {
      const std::string field = prefix + ".options." + it.key();
      if (it.key().empty()) Fail(file, prefix + ".options", "empty key");
      if (it->is_string())
        v.options[it.key()] = it->get<std::string>();
      else if (it->is_number_integer() || it->is_boolean())
        v.options[it.key()] = it->dump();
      else if (it->is_number())
        v.options[it.key()] = PyFloatRepr(it->get<double>());
      else
        Fail(file, field, "expected a string, number or boolean");
    }
  }
  const std::string plugin = OptionalString(j, "plugin", file, prefix + ".plugin", "");
  if (!plugin.empty()) {
    v.plugin = Resolve(base_dir, plugin);
    if (!fs::is_regular_file(v.plugin))
      Fail(file, prefix + ".plugin", fmt::format("no such file: {}", v.plugin.string()));
  }
  if (const Json* t = Find(j, "train")) {
    if (v.runner != "mrcnet") Fail(file, prefix + ".runner", "a trained variant runs mrcnet");
    if (!model.empty()) Fail(file, prefix + ".model", "a trained variant's model is its training");
    v.train = ResolveTrainingConfig(training_defaults, *t, file, prefix + ".train");
  }
  if (const Json* sd = Find(j, "seeds")) {
    if (v.train.is_null())
      Fail(file, prefix + ".seeds", "seeds are training seeds: needs \"train\"");
    if (!sd->is_array() || sd->empty()) Fail(file, prefix + ".seeds", "expected [1, 2, ...]");
    std::set<int> seen;
    for (const Json& e : *sd) {
      if (!e.is_number_integer() || e.get<long long>() < 1 || e.get<long long>() > 1000000000 ||
          !seen.insert(e.get<int>()).second)
        Fail(file, prefix + ".seeds", "expected distinct positive integers");
      v.seeds.push_back(e.get<int>());
    }
  } else if (!v.train.is_null()) {
    v.seeds = {1};
  }
  // A plugin's runners are known only once it is loaded, and it is loaded (its constructors
  // run) only after the whole config is valid: at the end of ParseAblationConfig.
  if (v.plugin.empty()) CheckVariantRunner(v, VariantRegistry(v), file, prefix);
  return v;
}

}  // namespace

AblationConfig ParseAblationConfig(const Json& j, const fs::path& file, const fs::path& base_dir) {
  if (!j.is_object()) Fail(file, "", "expected a JSON object");
  CheckKeys(j,
            {"datasets_path", "dataset", "split", "split_type", "detections", "errors",
             "skip_other_objects", "variants", "synth", "training", "cache", "baseline"},
            file, "");
  AblationConfig c;
  c.file = file;
  if (const Json* sy = Find(j, "synth")) {
    if (!sy->is_object()) Fail(file, "synth", "expected {\"seed\": 1, \"scenes\": 4, ...}");
    CheckKeys(*sy, {"seed", "scenes", "images", "objects", "poses"}, file, "synth.");
    c.synth = Json{{"seed", 1}, {"scenes", 4}, {"images", 5}, {"objects", 6}};
    for (auto it = sy->begin(); it != sy->end(); ++it) {
      if (it.key() == "poses") {
        if (*it != "uniform" && *it != "resting")
          Fail(file, "synth.poses", "expected \"uniform\" or \"resting\"");
      } else if (!it->is_number_integer() || it->get<long long>() < 1 ||
                 it->get<long long>() > 100000) {
        Fail(file, "synth." + it.key(), "expected a positive integer");
      }
      c.synth[it.key()] = *it;
    }
    for (const char* k : {"datasets_path", "dataset", "detections"})
      if (Find(j, k)) Fail(file, k, "not with \"synth\" (the test set is OUT/data/synth)");
    c.run.dataset = "synth";
  } else {
    c.run.datasets_path =
        Resolve(base_dir, RequiredString(j, "datasets_path", file, "datasets_path"));
    c.run.dataset = RequiredString(j, "dataset", file, "dataset");
  }
  const Json* training = Find(j, "training");
  if (training && !training->is_object()) Fail(file, "training", "expected an object");
  c.cache_dir = Resolve(base_dir, OptionalString(j, "cache", file, "cache", ""));
  if (OptionalString(j, "cache", file, "cache", "").empty()) c.cache_dir.clear();
  c.run.split = OptionalString(j, "split", file, "split", "test");
  CheckNamePart(c.run.split, file.string(), "split");
  CheckNamePart(c.run.dataset, file.string(), "dataset");
  c.run.split_type = OptionalString(j, "split_type", file, "split_type", "");
  if (c.synth.is_null())
    c.run.detections = Resolve(base_dir, RequiredString(j, "detections", file, "detections"));
  if (const Json* e = Find(j, "errors")) {
    std::string list;
    if (e->is_string()) {
      list = e->get<std::string>();
    } else if (e->is_array()) {
      for (const Json& t : *e) {
        if (!t.is_string()) Fail(file, "errors", "expected error type names");
        if (!list.empty()) list += ',';
        list += t.get<std::string>();
      }
    } else {
      Fail(file, "errors", "expected \"vsd,mssd,mspd\" or [\"vsd\", \"mssd\", \"mspd\"]");
    }
    try {
      c.errors = ParseErrorTypes(list);
    } catch (const std::invalid_argument& ex) {
      Fail(file, "errors", ex.what());
    }
    if (c.errors.empty()) Fail(file, "errors", "no error type");
  }
  c.run.skip_other_objects =
      OptionalBool(j, "skip_other_objects", file, "skip_other_objects", false);
  const Json* vs = Find(j, "variants");
  if (!vs) Fail(file, "variants", "missing");
  if (!vs->is_array() || vs->empty()) Fail(file, "variants", "expected a non-empty array");
  std::set<std::string> names;
  for (size_t i = 0; i < vs->size(); ++i) {
    c.variants.push_back(ParseVariant((*vs)[i], i, file, base_dir, training ? *training : Json()));
    const AblationVariant& v = c.variants.back();
    std::vector<std::string> rows = {v.name};
    if (v.seeds.size() > 1) {
      rows.clear();
      for (int seed : v.seeds) rows.push_back(fmt::format("{}-s{}", v.name, seed));
    }
    for (const std::string& row : rows)
      if (!names.insert(row).second)
        Fail(file, fmt::format("variants[{}].name", i),
             fmt::format("duplicate variant name '{}'", row));
  }
  c.baseline = OptionalString(j, "baseline", file, "baseline", c.variants.front().name);
  bool found = false;
  for (const AblationVariant& v : c.variants) found = found || v.name == c.baseline;
  if (!found) Fail(file, "baseline", fmt::format("no variant is named '{}'", c.baseline));
  if (c.synth.is_null()) {
    if (!fs::is_directory(c.run.datasets_path))
      Fail(file, "datasets_path", fmt::format("no such folder: {}", c.run.datasets_path.string()));
    if (!fs::is_regular_file(c.run.detections))
      Fail(file, "detections", fmt::format("no such file: {}", c.run.detections.string()));
  }
  // Last: the plugins' runners, once nothing else in the config can fail.
  for (size_t i = 0; i < c.variants.size(); ++i)
    if (!c.variants[i].plugin.empty())
      CheckVariantRunner(c.variants[i], VariantRegistry(c.variants[i]), file,
                         fmt::format("variants[{}]", i));
  return c;
}

AblationConfig LoadAblationConfig(const fs::path& file) {
  const Json j = LoadJsonFile(file);
  return ParseAblationConfig(j, file, file.parent_path());
}

namespace {

// OUT/data/synth and its detections, unless already written with the same options.
void PrepareSynthTestSet(const Json& synth, const fs::path& datasets_path, bool quiet) {
  const fs::path marker = datasets_path / "bopeval_ablation_synth.json";
  const std::string want = synth.dump() + "\n";
  if (fs::exists(marker)) {
    std::ifstream in(marker);
    std::string have((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (have == want) return;
  }
  if (!quiet) std::fprintf(stderr, "ablate: synthetic test set %s\n", datasets_path.c_str());
  SynthOptions so;
  so.seed = synth["seed"].get<std::uint64_t>();
  so.num_scenes = synth["scenes"].get<int>();
  so.images_per_scene = synth["images"].get<int>();
  so.num_objects = synth["objects"].get<int>();
  if (synth.contains("poses")) so.poses = synth["poses"].get<std::string>();
  WriteSynthDataset(datasets_path, "synth", so);
  SynthDetectionOptions dopt;
  dopt.seed = so.seed;
  WriteSynthDetections(datasets_path, "synth", datasets_path / "detections", dopt);
  WriteFileAtomic(marker, want);
}

struct Stat {
  double mean = 0, std = 0;
  int n = 0;
};
Stat MeanStd(const std::vector<double>& v) {
  Stat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(ss / (s.n - 1));  // sample standard deviation
  }
  return s;
}

// The seeds table: one row per config variant, mean ± std over its rows.
std::vector<fs::path> WriteSeedTable(const AblationConfig& config,
                                     const std::vector<AblationVariantResult>& rows,
                                     const fs::path& dir) {
  struct Column {
    const char* key;
    const char* md;
    const char* tex;
  };
  const std::vector<Column> cols = {{"bop19_average_recall_vsd", "AR_VSD", "AR$_{VSD}$"},
                                    {"bop19_average_recall_mssd", "AR_MSSD", "AR$_{MSSD}$"},
                                    {"bop19_average_recall_mspd", "AR_MSPD", "AR$_{MSPD}$"},
                                    {"bop19_average_recall", "AR", "AR"}};
  Json out = Json::object();
  out["dataset"] = config.run.dataset;
  out["split"] = config.run.split;
  out["std"] = "sample standard deviation over the seeds (n - 1); 0 for one seed";
  Json list = Json::array();
  std::string md = "| variant | seeds | ";
  std::string tex =
      "\\begin{tabular}{lc" + std::string(cols.size(), 'c') + "rrr}\n\\hline\nVariant & Seeds";
  for (const Column& c : cols) {
    md += std::string(c.md) + " | ";
    tex += std::string(" & ") + c.tex;
  }
  md += "ΔAR | train (s) | run (s) |\n|---|---|";
  for (size_t i = 0; i < cols.size(); ++i) md += "---|";
  md += "---|---|---|\n";
  tex += " & $\\Delta$AR & Train (s) & Run (s) \\\\\n\\hline\n";
  // Mean ± std of a scores_bop19.json key over the rows of a variant.
  auto stat = [&](const std::string& variant, const char* key) {
    std::vector<double> vals;
    for (const AblationVariantResult& r : rows) {
      if (r.group != variant) continue;
      const Json j = r.eval.Bop19Json();
      if (j.contains(key) && j[key].is_number()) vals.push_back(j[key].get<double>());
    }
    return MeanStd(vals);
  };
  const Stat base = stat(config.baseline, "bop19_average_recall");
  out["baseline"] = config.baseline;
  for (const AblationVariant& v : config.variants) {
    std::vector<const AblationVariantResult*> mine;
    for (const AblationVariantResult& r : rows)
      if (r.group == v.name) mine.push_back(&r);
    Json row = Json::object();
    row["variant"] = v.name;
    Json seeds = Json::array();
    for (const auto* r : mine) seeds.push_back(r->seed);
    row["seeds"] = seeds;
    row["rows"] = Json::array();
    for (const auto* r : mine) row["rows"].push_back(r->name);
    std::string seed_text;
    for (const auto* r : mine) {
      if (!seed_text.empty()) seed_text += ',';
      seed_text += std::to_string(r->seed);
    }
    if (v.train.is_null()) seed_text = "-";
    md += "| " + v.name + " | " + seed_text + " | ";
    tex += EscapeLatex(v.name) + " & " + seed_text;
    for (const Column& c : cols) {
      const Stat st = stat(v.name, c.key);
      row[c.key] = {{"mean", st.mean}, {"std", st.std}, {"n", st.n}};
      const std::string cell =
          st.n == 0   ? std::string("-")
          : st.n == 1 ? fmt::format("{:.1f}", 100.0 * st.mean)
                      : fmt::format("{:.1f} ± {:.1f}", 100.0 * st.mean, 100.0 * st.std);
      md += cell + " | ";
      std::string tcell = cell;
      if (const size_t pm = tcell.find("±"); pm != std::string::npos)
        tcell.replace(pm, std::string("±").size(), "$\\pm$");
      tex += " & " + tcell;
    }
    std::vector<double> times, run_times;
    for (const auto* r : mine) {
      times.push_back(r->train_s);
      run_times.push_back(r->total_time_s);
    }
    const Stat tt = MeanStd(times), rt = MeanStd(run_times);
    row["train_s"] = {{"mean", tt.mean}, {"std", tt.std}};
    row["run_s"] = {{"mean", rt.mean}, {"std", rt.std}};
    const std::string tcell = v.train.is_null() ? "-" : fmt::format("{:.0f}", tt.mean);
    const Stat ar = stat(v.name, "bop19_average_recall");
    std::string delta = "-";
    if (ar.n > 0 && base.n > 0) {
      const double d = 100.0 * (ar.mean - base.mean);
      row["delta_ar"] = ar.mean - base.mean;
      delta = v.name == config.baseline ? "0 (baseline)" : fmt::format("{:+.1f}", d);
    }
    md += delta + " | " + tcell + " | " + fmt::format("{:.1f}", rt.mean) + " |\n";
    tex += " & " + delta + " & " + tcell + " & " + fmt::format("{:.1f}", rt.mean) + " \\\\\n";
    if (!v.train.is_null()) row["train"] = v.train;
    list.push_back(row);
  }
  tex += "\\hline\n\\end{tabular}\n";
  out["variants"] = list;
  md = "AR in %, mean ± sample std over the training seeds; ΔAR = mean AR minus the baseline's "
       "(" +
       config.baseline +
       "), in points; train = mean training wall time; run = mean "
       "inference time (the CSV's per-image times summed).\n\n" +
       md;
  const std::vector<fs::path> files = {dir / "ablation.md", dir / "ablation.tex",
                                       dir / "ablation.json"};
  WriteFileAtomic(files[0], md);
  WriteFileAtomic(files[1], tex);
  WriteFileAtomic(files[2], BopJsonText(out));
  return files;
}

}  // namespace

namespace {

// One row per report row: the variant's runner, model, TTA, options and training seed.
Table VariantsTable(const AblationConfig& config, const std::vector<AblationVariantResult>& rows) {
  Table t;
  t.id = "variants";
  t.title = "Ablation variants";
  t.label_column = {"Variant", "Variant"};
  for (const char* c : {"runner", "model", "TTA", "options", "seed"})
    t.columns.push_back({c, EscapeLatex(c)});
  t.column_better.assign(t.columns.size(), Better::kNone);
  for (const AblationVariantResult& r : rows) {
    const AblationVariant* v = nullptr;
    for (const AblationVariant& c : config.variants)
      if (c.name == r.group) v = &c;
    if (!v) continue;
    std::string options;
    for (const auto& [k, val] : v->options)
      options += (options.empty() ? "" : ", ") + k + "=" + val;
    std::string model = v->model.empty() ? "" : v->model.filename().string();
    if (!v->train.is_null()) model = "trained (" + (model.empty() ? "train config" : model) + ")";
    TableRow row{r.name, {}, Better::kNone};
    row.cells = {TableCell::Text(v->runner), TableCell::Text(model),
                 TableCell::Text(v->tta ? "on" : "off"), TableCell::Text(options),
                 r.seed ? TableCell::Count(r.seed) : TableCell::Missing()};
    t.rows.push_back(std::move(row));
  }
  t.note = "What each row ran (data_specs/ablation.md); ΔAR in the BOP'19 table is against " +
           config.baseline + " (the config's baseline, else its first variant).";
  return t;
}

}  // namespace

AblationResult RunAblation(const AblationConfig& config_in, const AblationOptions& options) {
  if (config_in.variants.empty()) Fail(config_in.file, "variants", "expected a non-empty array");
  AblationConfig config = config_in;
  if (!config.synth.is_null()) {
    config.run.datasets_path = options.out_dir / "data";
    config.run.detections = config.run.datasets_path / "detections" /
                            fmt::format("synth_synth-{}.json", config.run.split);
    PrepareSynthTestSet(config.synth, config.run.datasets_path, options.quiet);
  }
  const fs::path cache_dir =
      config.cache_dir.empty() ? options.out_dir / "cache" : config.cache_dir;
  const fs::path results_dir = options.out_dir / "results";
  const fs::path eval_root = options.out_dir / "eval";
  AblationResult result;
  std::vector<fs::path> eval_dirs;
  // The run options of variant v (its trained model, if any, replaces `model` later).
  auto variant_run = [&](const AblationVariant& v) {
    RunOptions ro = config.run;
    ro.model = v.model;
    ro.tta = v.tta;
    ro.options = v.options;
    ro.threads = options.threads;
    ro.quiet = options.quiet;
    return ro;
  };
  // Every variant whose model exists now (not trained by this run) is configured once before
  // any variant runs, so that a bad model folder or runner option of a later variant stops the
  // ablation before the first file is written.
  for (size_t i = 0; i < config.variants.size(); ++i) {
    const AblationVariant& v = config.variants[i];
    if (!v.train.is_null()) continue;
    RunOptions ro = variant_run(v);
    ro.quiet = true;
    try {
      const RunnerRegistry registry = VariantRegistry(v);
      registry.Create(v.runner)->CheckConfig(MakeRunnerConfig(ro));
    } catch (const std::invalid_argument& e) {
      Fail(config.file, fmt::format("variants[{}]", i),
           fmt::format("variant '{}': {}", v.name, e.what()));
    }
  }
  // A variant failing at run time leaves the earlier ones complete: say which.
  auto note_done = [&](const std::string& failed) {
    std::vector<std::string> done;
    for (const AblationVariantResult& vr : result.variants) done.push_back(vr.name);
    std::fprintf(stderr,
                 "ablate: variant '%s' failed; %zu run%s before it %s complete (%s: CSVs in %s, "
                 "scores in %s), no report written\n",
                 failed.c_str(), done.size(), done.size() == 1 ? "" : "s",
                 done.size() == 1 ? "is" : "are", fmt::format("{}", fmt::join(done, ", ")).c_str(),
                 results_dir.c_str(), eval_root.c_str());
  };
  // Side by side: every distinct (training config, seed) trained before the variants run.
  std::map<std::string, TrainedModel> pretrained;
  auto train_key = [](const Json& train, int seed) {
    return train.dump() + "#" + std::to_string(seed);
  };
  if (options.train_jobs > 1) {
    std::vector<std::pair<const AblationVariant*, int>> jobs;
    std::set<std::string> keys;
    for (const AblationVariant& v : config.variants) {
      if (v.train.is_null()) continue;
      for (int seed : v.seeds)
        if (keys.insert(train_key(v.train, seed)).second) jobs.push_back({&v, seed});
    }
    for (const auto& [v, seed] : jobs) TrainMrcNet(v->train, seed, cache_dir, options.quiet, true);
    std::mutex mu;
    size_t next = 0;
    std::string failure;
    auto worker = [&]() {
      while (true) {
        size_t j;
        {
          std::lock_guard<std::mutex> lock(mu);
          if (next >= jobs.size() || !failure.empty()) return;
          j = next++;
        }
        const auto& [v, seed] = jobs[j];
        try {
          TrainedModel tm = TrainMrcNet(v->train, seed, cache_dir, options.quiet, false, true);
          std::lock_guard<std::mutex> lock(mu);
          if (!options.quiet)
            std::fprintf(stderr, "ablate: trained %s seed %d (%zu of %zu, %.0f s)\n",
                         v->name.c_str(), seed, pretrained.size() + 1, jobs.size(), tm.train_s);
          pretrained[train_key(v->train, seed)] = tm;
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mu);
          if (failure.empty())
            failure = fmt::format("{}: variant '{}' seed {}: {}", config.file.string(), v->name,
                                  seed, e.what());
        }
      }
    };
    std::vector<std::thread> threads;
    for (int t = 0; t < std::min<int>(options.train_jobs, static_cast<int>(jobs.size())); ++t)
      threads.emplace_back(worker);
    for (std::thread& t : threads) t.join();
    if (!failure.empty()) throw std::runtime_error(failure);
  }
  for (size_t i = 0; i < config.variants.size(); ++i) {
    const AblationVariant& v = config.variants[i];
    const std::string field = fmt::format("variants[{}]", i);
    try {
      const std::vector<int> seeds = v.seeds.empty() ? std::vector<int>{0} : v.seeds;
      for (int seed : seeds) {
        RunOptions ro = variant_run(v);

        AblationVariantResult vr;
        vr.group = v.name;
        vr.seed = seed;
        vr.name = seeds.size() > 1 ? fmt::format("{}-s{}", v.name, seed) : v.name;
        if (!v.train.is_null()) {
          TrainedModel tm;
          try {
            auto pre = pretrained.find(train_key(v.train, seed));
            tm = pre != pretrained.end() ? pre->second
                                         : TrainMrcNet(v.train, seed, cache_dir, options.quiet);
          } catch (const std::runtime_error& e) {
            if (dynamic_cast<const InputError*>(&e)) throw;
            throw std::runtime_error(
                fmt::format("{}: variant '{}': {}", config.file.string(), vr.name, e.what()));
          }
          ro.model = tm.export_dir;
          vr.cached_model = tm.cached;
          vr.train_s = tm.train_s;
          vr.prepare_s = tm.data_s + tm.samples_s + tm.export_s;
        }
        const std::string result_name =
            fmt::format("{}_{}-{}", vr.name, config.run.dataset, config.run.split);
        vr.csv = results_dir / (result_name + ".csv");
        RunSummary s;
        try {
          const RunnerRegistry registry = VariantRegistry(v);
          std::unique_ptr<PoseRunner> runner = registry.Create(v.runner);
          s = RunPoseRunner(runner.get(), ro);
        } catch (const std::invalid_argument& e) {
          Fail(config.file, field, fmt::format("variant '{}': {}", vr.name, e.what()));
        }
        WriteFileAtomic(vr.csv, ResultsCsvText(s.estimates));
        vr.num_images = s.num_images;
        vr.num_detections = s.num_detections;
        vr.num_estimates = static_cast<int>(s.estimates.size());
        vr.total_time_s = s.total_time_s;

        EvalOptions eo;
        eo.input.datasets_path = config.run.datasets_path;
        eo.out_dir = eval_root;
        eo.errors = config.errors;
        eo.quiet = options.quiet;
        if (!config.run.split_type.empty()) eo.input.overrides.split_type = config.run.split_type;
        vr.eval = RunEval(vr.csv, eo);
        vr.eval_dir = vr.eval.result_dir;
        eval_dirs.push_back(vr.eval_dir);
        if (!options.quiet) {
          const Json j = vr.eval.Bop19Json();
          std::fprintf(
              stderr, "ablate: %s: %d estimates, %d images%s\n", vr.name.c_str(), vr.num_estimates,
              vr.num_images,
              j.contains("bop19_average_recall")
                  ? fmt::format(", AR {:.4f}", j["bop19_average_recall"].get<double>()).c_str()
                  : "");
        }
        result.variants.push_back(std::move(vr));
      }
    } catch (...) {
      if (!result.variants.empty()) note_done(v.name);
      throw;
    }
  }

  ReportOptions ro = options.report;
  ro.out_dir = options.out_dir / "report";
  ro.no_timestamp = ro.no_timestamp || options.no_timestamp;
  if (!ro.datasets_path) ro.datasets_path = config.run.datasets_path;
  if (!config.run.split_type.empty() && !ro.overrides.split_type)
    ro.overrides.split_type = config.run.split_type;
  if (ro.overlays > 0 && ro.results_csvs.empty())
    for (const AblationVariantResult& vr : result.variants) ro.results_csvs.push_back(vr.csv);
  // Rows are the variants (their CSVs are named <row>_<dataset>-<split>.csv); ΔAR against the
  // baseline's first row; a table of what each row ran.
  ro.labels.clear();
  for (const AblationVariantResult& vr : result.variants) ro.labels.push_back(vr.name);
  for (const AblationVariantResult& vr : result.variants)
    if (vr.group == config.baseline) {
      ro.baseline = vr.name;
      break;
    }
  ro.extra_tables.push_back(VariantsTable(config, result.variants));
  result.report = WriteReport(eval_dirs, ro);
  result.table_files = WriteSeedTable(config, result.variants, ro.out_dir);
  return result;
}

}  // namespace bopeval
