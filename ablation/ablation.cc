#include "ablation/ablation.h"

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <set>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "model_runner/registry.h"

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

AblationVariant ParseVariant(const Json& j, size_t index, const fs::path& file,
                             const fs::path& base_dir) {
  const std::string prefix = fmt::format("variants[{}]", index);
  if (!j.is_object()) Fail(file, prefix, "expected an object");
  CheckKeys(j, {"name", "runner", "model", "tta", "options", "plugin"}, file, prefix + ".");
  AblationVariant v;
  v.name = RequiredString(j, "name", file, prefix + ".name");
  for (char c : v.name) {
    if (c == '_' || c == '/' || c == '\\' || c == ' ' || c == '\t' || c == '\n')
      Fail(file, prefix + ".name",
           fmt::format("'{}': the name is the METHOD part of METHOD_DATASET-SPLIT.csv and may "
                       "not hold '_', '/', '\\' or white space",
                       v.name));
  }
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
  const RunnerRegistry registry = VariantRegistry(v);
  if (!registry.Has(v.runner)) {
    std::string known;
    for (const std::string& n : registry.Names()) {
      if (!known.empty()) known += ", ";
      known += n;
    }
    Fail(file, prefix + ".runner", fmt::format("unknown runner '{}' (known: {})", v.runner, known));
  }
  return v;
}

}  // namespace

AblationConfig ParseAblationConfig(const Json& j, const fs::path& file, const fs::path& base_dir) {
  if (!j.is_object()) Fail(file, "", "expected a JSON object");
  CheckKeys(j,
            {"datasets_path", "dataset", "split", "split_type", "detections", "errors",
             "skip_other_objects", "variants"},
            file, "");
  AblationConfig c;
  c.file = file;
  c.run.datasets_path =
      Resolve(base_dir, RequiredString(j, "datasets_path", file, "datasets_path"));
  c.run.dataset = RequiredString(j, "dataset", file, "dataset");
  c.run.split = OptionalString(j, "split", file, "split", "test");
  if (c.run.split.empty()) Fail(file, "split", "expected a non-empty string");
  c.run.split_type = OptionalString(j, "split_type", file, "split_type", "");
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
    c.variants.push_back(ParseVariant((*vs)[i], i, file, base_dir));
    if (!names.insert(c.variants.back().name).second)
      Fail(file, fmt::format("variants[{}].name", i),
           fmt::format("duplicate variant name '{}'", c.variants.back().name));
  }
  if (!fs::is_directory(c.run.datasets_path))
    Fail(file, "datasets_path", fmt::format("no such folder: {}", c.run.datasets_path.string()));
  if (!fs::is_regular_file(c.run.detections))
    Fail(file, "detections", fmt::format("no such file: {}", c.run.detections.string()));
  return c;
}

AblationConfig LoadAblationConfig(const fs::path& file) {
  const Json j = LoadJsonFile(file);
  return ParseAblationConfig(j, file, file.parent_path());
}

AblationResult RunAblation(const AblationConfig& config, const AblationOptions& options) {
  if (config.variants.empty()) Fail(config.file, "variants", "expected a non-empty array");
  const fs::path results_dir = options.out_dir / "results";
  const fs::path eval_root = options.out_dir / "eval";
  AblationResult result;
  std::vector<fs::path> eval_dirs;
  for (size_t i = 0; i < config.variants.size(); ++i) {
    const AblationVariant& v = config.variants[i];
    const std::string field = fmt::format("variants[{}]", i);
    RunOptions ro = config.run;
    ro.model = v.model;
    ro.tta = v.tta;
    ro.options = v.options;
    ro.threads = options.threads;
    ro.quiet = options.quiet;

    AblationVariantResult vr;
    vr.name = v.name;
    const std::string result_name =
        fmt::format("{}_{}-{}", v.name, config.run.dataset, config.run.split);
    vr.csv = results_dir / (result_name + ".csv");
    RunSummary s;
    try {
      const RunnerRegistry registry = VariantRegistry(v);
      std::unique_ptr<PoseRunner> runner = registry.Create(v.runner);
      s = RunPoseRunner(runner.get(), ro);
    } catch (const std::invalid_argument& e) {
      Fail(config.file, field, fmt::format("variant '{}': {}", v.name, e.what()));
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
      std::fprintf(stderr, "ablate: %s: %d estimates, %d images%s\n", v.name.c_str(),
                   vr.num_estimates, vr.num_images,
                   j.contains("bop19_average_recall")
                       ? fmt::format(", AR {:.4f}", j["bop19_average_recall"].get<double>()).c_str()
                       : "");
    }
    result.variants.push_back(std::move(vr));
  }

  ReportOptions ro = options.report;
  ro.out_dir = options.out_dir / "report";
  ro.no_timestamp = ro.no_timestamp || options.no_timestamp;
  if (!ro.datasets_path) ro.datasets_path = config.run.datasets_path;
  if (!config.run.split_type.empty() && !ro.overrides.split_type)
    ro.overrides.split_type = config.run.split_type;
  if (ro.overlays > 0 && ro.results_csvs.empty())
    for (const AblationVariantResult& vr : result.variants) ro.results_csvs.push_back(vr.csv);
  result.report = WriteReport(eval_dirs, ro);
  return result;
}

}  // namespace bopeval
