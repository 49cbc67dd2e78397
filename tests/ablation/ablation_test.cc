// The ablation driver (ablation/ablation.h) on a small `bopeval synth` dataset: csv
// variants (the synthetic predictions and a noisier copy) and the MRC-Net fixture networks
// with TTA on and off, scored and reported side by side; determinism; bad configs.
#include "ablation/ablation.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "ablation/training.h"
#include "cli/command.h"
#include "core/input_error.h"
#include "dataset/detections.h"
#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "synth/synth.h"
#include "tests/test_support.h"

namespace bopeval {
namespace {

namespace fs = std::filesystem;
using test_support::kMrcnetFixture;

// Written once per test binary: ROOT/datasets/synth, ROOT/preds/{low,high}_synth-test.csv,
// ROOT/detections.json (the detections of objects 1 and 5, the fixture's decoders),
// ROOT/mrcnet (the fixture's split model, exported "for" dataset synth).
// One folder per process (ctest -j runs the tests as parallel processes), removed at exit.
fs::path Root() {
  static const test_support::TempDir temp("ablation_test");
  static const fs::path root = [] {
    const fs::path r = temp.path();
    SynthOptions so;
    so.seed = 7;
    so.num_objects = 6;
    so.num_scenes = 2;
    so.images_per_scene = 2;
    so.min_instances = 3;
    so.max_instances = 4;
    WriteSynthDataset(r / "datasets", "synth", so);
    SynthPredictionOptions low;
    low.method = "low";
    WriteSynthPredictions(r / "datasets", "synth", r / "preds", low);
    SynthPredictionOptions high = low;
    high.method = "high";
    high.seed = 2;
    high.miss_prob = 0.3;
    high.gross_prob = 0.2;
    for (SynthNoiseLevel& n : high.noise_levels) {
      n.rot_deg *= 4;
      n.trans_mm *= 4;
    }
    WriteSynthPredictions(r / "datasets", "synth", r / "preds", high);
    const SynthDetectionFile det = WriteSynthDetections(r / "datasets", "synth", r / "det");
    Json all = LoadJsonFile(det.path), kept = Json::array();
    for (const Json& d : all) {
      const int obj = d["category_id"].get<int>();
      if (obj == 1 || obj == 5) kept.push_back(d);
    }
    WriteFileAtomic(r / "detections.json", kept.dump());
    fs::copy(kMrcnetFixture / "split", r / "mrcnet", fs::copy_options::recursive);
    std::string model = ReadFileText(r / "mrcnet/model.json");
    const std::string from = "\"dataset\": \"lmo\"";
    model.replace(model.find(from), from.size(), "\"dataset\": \"synth\"");
    WriteFileAtomic(r / "mrcnet/model.json", model);
    return r;
  }();
  return root;
}

Json CsvVariant(const std::string& name, const std::string& csv) {
  return Json{{"name", name}, {"runner", "csv"}, {"model", "preds/" + csv}};
}

Json BaseConfig() {
  Json c = {{"datasets_path", "datasets"},
            {"dataset", "synth"},
            {"split", "test"},
            {"detections", "detections.json"},
            {"errors", "vsd,mssd,mspd"}};
  c["variants"] = Json::array(
      {CsvVariant("low", "low_synth-test.csv"), CsvVariant("high", "high_synth-test.csv")});
  return c;
}

fs::path WriteConfig(const Json& c, const std::string& name) {
  const fs::path p = Root() / name;
  WriteFileAtomic(p, c.dump(2));
  return p;
}

AblationResult RunConfig(const fs::path& config, const fs::path& out) {
  fs::remove_all(out);
  AblationOptions o;
  o.out_dir = out;
  o.quiet = true;
  o.no_timestamp = true;
  o.threads = 2;
  o.report.formats = {ReportFormat::kMarkdown, ReportFormat::kLatex, ReportFormat::kJson};
  o.report.plot_formats = {};
  return RunAblation(LoadAblationConfig(config), o);
}

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  std::getline(ss, cell, '|');  // before the first '|'
  while (std::getline(ss, cell, '|')) {
    const size_t b = cell.find_first_not_of(" *_");
    const size_t e = cell.find_last_not_of(" *_");
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!cells.empty() && cells.back().empty()) cells.pop_back();
  return cells;
}

// The Markdown table whose header holds AR_VSD: header cells and body rows.
std::vector<std::vector<std::string>> ArTable(const std::string& md,
                                              std::vector<std::string>* header) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream ss(md);
  std::string line;
  bool in = false;
  while (std::getline(ss, line)) {
    std::erase(line, '\\');
    if (!in) {
      if (line.rfind('|', 0) == 0 && line.find("AR_VSD") != std::string::npos &&
          line.find("AR_MSPD") != std::string::npos) {
        *header = SplitCells(line);
        in = true;
        std::getline(ss, line);  // | --- |
      }
      continue;
    }
    if (line.rfind('|', 0) != 0) break;
    rows.push_back(SplitCells(line));
  }
  return rows;
}

// Checks that a printed number equals v to its printed precision.
void ExpectPrinted(const std::string& cell, double v, const std::string& what) {
  SCOPED_TRACE(what + ": '" + cell + "'");
  ASSERT_FALSE(cell.empty());
  const double printed = std::stod(cell);
  const size_t dot = cell.find('.');
  const int digits = dot == std::string::npos ? 0 : static_cast<int>(cell.size() - dot - 1);
  // Percent or fraction: accept either scale.
  const double scale = std::abs(printed - v) <= std::abs(printed - 100 * v) ? 1.0 : 100.0;
  EXPECT_LE(std::abs(printed - scale * v), 0.5 * std::pow(10.0, -digits) + 1e-12) << v;
}

TEST(Ablation, FourVariantsScoredAndReported) {
  Json c = BaseConfig();
  c["variants"].push_back(Json{{"name", "mrcnet"},
                               {"runner", "mrcnet"},
                               {"model", "mrcnet"},
                               {"tta", true},
                               {"options", Json{{"fov_mode", "official"}}}});
  c["variants"].push_back(
      Json{{"name", "mrcnet-ttaoff"}, {"runner", "mrcnet"}, {"model", "mrcnet"}, {"tta", false}});
  const fs::path out = Root() / "out4";
  const AblationResult r = RunConfig(WriteConfig(c, "four.json"), out);
  ASSERT_EQ(r.variants.size(), 4u);
  const int num_dets = static_cast<int>(LoadDetections(Root() / "detections.json").size());
  ASSERT_GT(num_dets, 0);

  std::map<std::string, Json> scores;
  for (const AblationVariantResult& v : r.variants) {
    SCOPED_TRACE(v.name);
    EXPECT_EQ(v.csv, out / "results" / (v.name + "_synth-test.csv"));
    ASSERT_TRUE(fs::is_regular_file(v.csv));
    EXPECT_EQ(v.eval_dir, out / "eval" / (v.name + "_synth-test"));
    const auto ests = LoadResultsCsv(v.csv);
    EXPECT_EQ(static_cast<int>(ests.size()), v.num_estimates);
    EXPECT_GT(v.num_estimates, 0);
    const Json s = LoadJsonFile(v.eval_dir / "scores_bop19.json");
    for (const char* k : {"bop19_average_recall", "bop19_average_recall_vsd",
                          "bop19_average_recall_mssd", "bop19_average_recall_mspd"})
      ASSERT_TRUE(s.contains(k)) << k;
    EXPECT_DOUBLE_EQ(s["bop19_average_recall"].get<double>(),
                     v.eval.Bop19Json()["bop19_average_recall"].get<double>());
    scores[v.name] = s;
  }
  // MRC-Net: one pose per detection, with and without TTA.
  EXPECT_EQ(r.variants[2].num_estimates, num_dets);
  EXPECT_EQ(r.variants[3].num_estimates, num_dets);
  // The noisier copy scores lower.
  const double ar_low = scores["low"]["bop19_average_recall"].get<double>();
  const double ar_high = scores["high"]["bop19_average_recall"].get<double>();
  std::printf("AR low %.4f high %.4f mrcnet %.4f mrcnet-ttaoff %.4f\n", ar_low, ar_high,
              scores["mrcnet"]["bop19_average_recall"].get<double>(),
              scores["mrcnet-ttaoff"]["bop19_average_recall"].get<double>());
  EXPECT_GT(ar_low, 0.5);
  EXPECT_LT(ar_high, ar_low - 0.05);

  // The report's AR table: one row per variant, numbers = scores_bop19.json.
  const std::string md = ReadFileText(out / "report/report.md");
  std::vector<std::string> header;
  const auto rows = ArTable(md, &header);
  ASSERT_EQ(rows.size(), 4u) << md;
  const std::map<std::string, std::string> columns = {{"AR_VSD", "bop19_average_recall_vsd"},
                                                      {"AR_MSSD", "bop19_average_recall_mssd"},
                                                      {"AR_MSPD", "bop19_average_recall_mspd"},
                                                      {"AR", "bop19_average_recall"}};
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string& name = r.variants[i].name;
    ASSERT_EQ(rows[i].size(), header.size());
    EXPECT_EQ(rows[i][0], name);  // rows labelled by the variant
    int checked = 0;
    for (size_t col = 1; col < header.size(); ++col) {
      auto it = columns.find(header[col]);
      if (it == columns.end()) continue;
      ExpectPrinted(rows[i][col], scores[name][it->second].get<double>(), name + " " + header[col]);
      ++checked;
    }
    EXPECT_EQ(checked, 4);
    // ΔAR against the first variant (the baseline).
    const auto d = std::find(header.begin(), header.end(), "ΔAR");
    ASSERT_NE(d, header.end()) << md;
    ExpectPrinted(rows[i][d - header.begin()],
                  scores[name]["bop19_average_recall"].get<double>() -
                      scores[r.variants[0].name]["bop19_average_recall"].get<double>(),
                  name + " ΔAR");
  }
  // What each variant ran.
  const size_t vt = md.find("### Ablation variants");
  ASSERT_NE(vt, std::string::npos) << md;
  const std::string variants_md = md.substr(vt, md.find("\n\n", md.find("| :---", vt)) - vt);
  EXPECT_NE(variants_md.find("| mrcnet-ttaoff | mrcnet | mrcnet | off |"), std::string::npos)
      << variants_md;
  EXPECT_NE(variants_md.find("| mrcnet | mrcnet | mrcnet | on |"), std::string::npos)
      << variants_md;
  const std::string tex = ReadFileText(out / "report/report.tex");
  for (const AblationVariantResult& v : r.variants)
    EXPECT_NE(tex.find(v.name), std::string::npos) << v.name;

  // The seeds table: one row per variant (no seeds here), AR in points, ΔAR against the
  // first variant.
  ASSERT_EQ(r.table_files.size(), 3u);
  const Json table = LoadJsonFile(out / "report/ablation.json");
  ASSERT_EQ(table["variants"].size(), 4u);
  EXPECT_EQ(table["baseline"], r.variants[0].name);
  const double base = r.variants[0].eval.Bop19Json()["bop19_average_recall"].get<double>();
  for (size_t i = 0; i < 4; ++i) {
    const Json& row = table["variants"][i];
    const double ar = r.variants[i].eval.Bop19Json()["bop19_average_recall"].get<double>();
    EXPECT_EQ(row["variant"], r.variants[i].name);
    EXPECT_DOUBLE_EQ(row["bop19_average_recall"]["mean"].get<double>(), ar);
    EXPECT_DOUBLE_EQ(row["delta_ar"].get<double>(), ar - base);
  }
  const std::string table_md = ReadFileText(out / "report/ablation.md");
  EXPECT_NE(table_md.find("| 0 (baseline) |"), std::string::npos) << table_md;
  EXPECT_NE(
      table_md.find(fmt::format(
          "| {:+.1f} |",
          100.0 * (r.variants[1].eval.Bop19Json()["bop19_average_recall"].get<double>() - base))),
      std::string::npos)
      << table_md;
}

TEST(Ablation, SameConfigSameBytes) {
  Json c = BaseConfig();
  c["variants"].push_back(Json{{"name", "low-opt"},
                               {"runner", "csv"},
                               {"model", "preds/low_synth-test.csv"},
                               {"tta", false}});
  const fs::path config = WriteConfig(c, "three.json");
  const fs::path out = Root() / "out3";
  std::map<fs::path, std::string> first;
  const auto collect = [&](std::map<fs::path, std::string>* files) {
    for (const auto& e : fs::recursive_directory_iterator(out))
      if (e.is_regular_file()) (*files)[fs::relative(e.path(), out)] = ReadFileText(e.path());
  };
  RunConfig(config, out);
  collect(&first);
  std::map<fs::path, std::string> second;
  RunConfig(config, out);
  collect(&second);
  ASSERT_EQ(first.size(), second.size());
  EXPECT_TRUE(first.count("report/report.md"));
  EXPECT_TRUE(first.count("report/report.json"));
  for (const auto& [p, text] : first) {
    ASSERT_TRUE(second.count(p)) << p;
    EXPECT_TRUE(second[p] == text) << p;
  }
  // Same predictions under another name: the same scores.
  EXPECT_EQ(ReadFileText(out / "eval/low_synth-test/scores_bop19.json"),
            ReadFileText(out / "eval/low-opt_synth-test/scores_bop19.json"));
}

void ExpectBadConfig(const Json& c, const std::string& field, const std::string& what = "") {
  SCOPED_TRACE(field);
  const fs::path p = WriteConfig(c, "bad.json");
  try {
    LoadAblationConfig(p);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(Ablation, BadConfigNamesTheField) {
  Json c = BaseConfig();
  c.erase("detections");
  ExpectBadConfig(c, "detections", "missing");
  c = BaseConfig();
  c["variants"][1]["runner"] = "nope";
  ExpectBadConfig(c, "variants[1].runner", "unknown runner 'nope'");
  c = BaseConfig();
  c["variants"][1].erase("runner");
  ExpectBadConfig(c, "variants[1].runner", "missing");
  c = BaseConfig();
  c["variants"][0]["name"] = "soft_labels";
  ExpectBadConfig(c, "variants[0].name", "'_'");
  c = BaseConfig();
  c["variants"][1]["name"] = "low";
  ExpectBadConfig(c, "variants[1].name", "duplicate");
  c = BaseConfig();
  c["variants"][0]["tta"] = "maybe";
  ExpectBadConfig(c, "variants[0].tta");
  c = BaseConfig();
  c["variants"][0]["option"] = Json::object();
  ExpectBadConfig(c, "variants[0].option", "unknown key");
  c = BaseConfig();
  c["errors"] = "vsd,nope";
  ExpectBadConfig(c, "errors");
  c = BaseConfig();
  c["variants"] = Json::array();
  ExpectBadConfig(c, "variants");
  c = BaseConfig();
  c["datasets_path"] = "no_such_folder";
  ExpectBadConfig(c, "datasets_path", "no such folder");
  c = BaseConfig();
  c["variants"][0]["plugin"] = "no_such_plugin.so";
  ExpectBadConfig(c, "variants[0].plugin", "no such file");
}

// Names that become file names cannot lead out of the output folder.
TEST(Ablation, NamesThatLeaveTheOutputFolderAreRefused) {
  Json c = BaseConfig();
  c["variants"][0]["name"] = "..";
  ExpectBadConfig(c, "variants[0].name", "out of the folder");
  c = BaseConfig();
  c["variants"][1]["name"] = "a/b";
  ExpectBadConfig(c, "variants[1].name", "may not hold");
  c = BaseConfig();
  c["split"] = "../../escaped";
  ExpectBadConfig(c, "split", "may not hold");
  c = BaseConfig();
  c["split"] = "..";
  ExpectBadConfig(c, "split", "out of the folder");
  c = BaseConfig();
  c["split"] = "";
  ExpectBadConfig(c, "split", "non-empty");
}

// A plugin named in a config is loaded (its constructors run) only once the whole config is
// valid: the marker plugin's constructor creates a file; an error in a later variant must
// come before it.
TEST(Ablation, PluginsAreLoadedOnlyFromAValidConfig) {
  const test_support::TempDir tmp("ablation_marker");
  const fs::path marker = tmp.path() / "loaded";
  setenv("BOPEVAL_TEST_PLUGIN_MARKER", marker.c_str(), 1);
  Json c = BaseConfig();
  c["variants"][0] =
      Json{{"name", "plug"}, {"runner", "marker"}, {"plugin", BOPEVAL_TEST_MARKER_PLUGIN}};
  c["variants"][1]["runner"] = "nope";
  ExpectBadConfig(c, "variants[1].runner", "unknown runner 'nope'");
  EXPECT_FALSE(fs::exists(marker));
  c = BaseConfig();
  c["variants"][0] =
      Json{{"name", "plug"}, {"runner", "marker"}, {"plugin", BOPEVAL_TEST_MARKER_PLUGIN}};
  c["detections"] = "no_such_detections.json";
  ExpectBadConfig(c, "detections", "no such file");
  EXPECT_FALSE(fs::exists(marker));
  // The plugin's runner name is checked once it is loaded.
  c = BaseConfig();
  c["variants"][1] = Json{
      {"name", "plug"}, {"runner", "not-in-the-plugin"}, {"plugin", BOPEVAL_TEST_MARKER_PLUGIN}};
  ExpectBadConfig(c, "variants[1].runner", "unknown runner 'not-in-the-plugin'");
  // A valid config loads it (so the checks above can fail).
  c = BaseConfig();
  c["variants"][1] =
      Json{{"name", "plug"}, {"runner", "marker"}, {"plugin", BOPEVAL_TEST_MARKER_PLUGIN}};
  const AblationConfig config = LoadAblationConfig(WriteConfig(c, "plugin.json"));
  EXPECT_EQ(config.variants[1].runner, "marker");
  EXPECT_TRUE(fs::exists(marker));
  unsetenv("BOPEVAL_TEST_PLUGIN_MARKER");
}

// "train", "seeds", "training", "synth" and "cache" (ablation/training.h): parsed with every
// default filled in, bad values named by field, before anything runs.
TEST(Ablation, TrainedVariantsParseAndBadTrainingNamesTheField) {
  Json c = BaseConfig();
  c["training"] = {{"steps", 50}, {"data", {{"scenes", 2}}}};
  c["variants"].push_back(
      {{"name", "soft"}, {"runner", "mrcnet"}, {"train", {{"K", 1944}}}, {"seeds", {1, 2}}});
  c["variants"].push_back({{"name", "hard"},
                           {"runner", "mrcnet"},
                           {"tta", false},
                           {"train", {{"labels", "hard"}, {"persp_correction", false}}}});
  const AblationConfig a = LoadAblationConfig(WriteConfig(c, "trained.json"));
  const AblationVariant& soft = a.variants[a.variants.size() - 2];
  const AblationVariant& hard = a.variants.back();
  EXPECT_EQ(soft.seeds, (std::vector<int>{1, 2}));
  EXPECT_EQ(soft.train["K"], 1944);
  EXPECT_EQ(soft.train["labels"], "soft");
  EXPECT_EQ(soft.train["steps"], 50);            // the config's "training"
  EXPECT_EQ(soft.train["data"]["scenes"], 2);    // merged into the data defaults
  EXPECT_EQ(soft.train["data"]["images"], 20);   // default
  EXPECT_EQ(soft.train["input_size"], 64);       // default
  EXPECT_EQ(hard.seeds, (std::vector<int>{1}));  // one seed when none is given
  EXPECT_EQ(hard.train["K"], 576);
  EXPECT_EQ(hard.train["persp_correction"], false);
  EXPECT_TRUE(a.variants[0].train.is_null());

  auto bad = [&](auto edit, const std::string& field, const std::string& what) {
    Json b = c;
    edit(b);
    ExpectBadConfig(b, field, what);
  };
  const size_t last = c["variants"].size() - 1;
  const std::string v = "variants[" + std::to_string(last) + "]";
  bad([&](Json& b) { b["variants"][last]["train"]["K"] = 1000; }, v + ".train.K",
      "576, 1944 or 4608");
  bad([&](Json& b) { b["variants"][last]["train"]["labels"] = "fuzzy"; }, v + ".train.labels",
      "soft");
  bad([&](Json& b) { b["variants"][last]["train"]["epochs"] = 3; }, v + ".train.epochs",
      "unknown key");
  bad(
      [&](Json& b) {
        b["variants"][last]["train"]["data"] = {{"scenes", 0}};
      },
      v + ".train.data.scenes", "positive integer");
  bad([&](Json& b) { b["variants"][last]["train"]["input_size"] = 48; }, v + ".train.input_size",
      "multiple of 32");
  bad([&](Json& b) { b["variants"][last]["seeds"] = {1, 1}; }, v + ".seeds", "distinct");
  bad([&](Json& b) { b["variants"][0]["seeds"] = {1}; }, "variants[0].seeds", "needs \"train\"");
  bad([&](Json& b) { b["variants"][last]["runner"] = "csv"; }, v + ".runner", "runs mrcnet");
  bad([&](Json& b) { b["variants"][last]["model"] = "x"; }, v + ".model", "its training");
  bad([&](Json& b) { b["training"]["lr"] = -1; }, "training.lr", "positive number");
  bad(
      [&](Json& b) {
        b["variants"][last]["name"] = "soft-s1";
        b["variants"][last - 1]["name"] = "soft";
      },
      v + ".name", "duplicate");
  bad([&](Json& b) { b["synth"] = {{"seed", 1}}; }, "datasets_path", "not with \"synth\"");
  bad(
      [&](Json& b) {
        b.erase("datasets_path");
        b.erase("dataset");
        b.erase("detections");
        b["synth"] = {{"scenes", -1}};
      },
      "synth.scenes", "positive integer");
  bad([&](Json& b) { b["baseline"] = "nope"; }, "baseline", "no variant is named 'nope'");
  // The cache key is FNV-1a 64 (stable across runs and machines).
  EXPECT_EQ(HashText(""), "cbf29ce484222325");
  EXPECT_EQ(HashText("a"), "af63dc4c8601ec8c");
}

// Trained variants through Python (Debian's python3-torch and python3-onnx, installed by
// .ci/setup): three tiny trainings one after another and two side by side give the same
// models (same ONNX bytes) and the same scores.
TEST(Ablation, TrainingsSideBySideGiveTheSameModels) {
  Json c = BaseConfig();
  c["training"] = {{"steps", 2},
                   {"batch", 2},
                   {"warmup", 1},
                   {"threads", 1},
                   {"data", {{"scenes", 1}, {"images", 3}, {"poses", "resting"}}}};
  c["variants"] = Json::array();
  c["variants"].push_back(
      {{"name", "soft"}, {"runner", "mrcnet"}, {"train", Json::object()}, {"seeds", {1, 2}}});
  c["variants"].push_back(
      {{"name", "hard"}, {"runner", "mrcnet"}, {"tta", false}, {"train", {{"labels", "hard"}}}});
  const fs::path config = WriteConfig(c, "side_by_side.json");
  auto run = [&](int jobs, const std::string& out) {
    fs::remove_all(Root() / out);
    AblationOptions o;
    o.out_dir = Root() / out;
    o.quiet = true;
    o.no_timestamp = true;
    o.threads = 2;
    o.train_jobs = jobs;
    o.report.formats = {ReportFormat::kJson};
    o.report.plot_formats = {};
    AblationConfig a = LoadAblationConfig(config);
    a.cache_dir = Root() / out / "cache";
    return RunAblation(a, o);
  };
  const AblationResult one = run(1, "jobs1");
  const AblationResult two = run(2, "jobs2");
  ASSERT_EQ(one.variants.size(), 3u);
  ASSERT_EQ(two.variants.size(), 3u);
  int models = 0;
  for (const auto& e : fs::directory_iterator(Root() / "jobs1" / "cache")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("model-", 0) != 0) continue;
    ++models;
    const fs::path other = Root() / "jobs2" / "cache" / name;
    ASSERT_TRUE(fs::exists(other / "export" / "done")) << name;
    for (const auto& f : fs::directory_iterator(e.path() / "export")) {
      if (f.path().extension() == ".onnx") {
        EXPECT_EQ(ReadFileText(f.path()), ReadFileText(other / "export" / f.path().filename()))
            << f.path();
      }
    }
  }
  EXPECT_EQ(models, 3);  // soft seeds 1 and 2, hard seed 1
  // The same poses (the CSVs without their wall-clock time column).
  auto poses = [](const fs::path& csv) {
    std::stringstream in(ReadFileText(csv)), out;
    std::string line;
    while (std::getline(in, line)) out << line.substr(0, line.rfind(',')) << "\n";
    return out.str();
  };
  for (size_t i = 0; i < one.variants.size(); ++i) {
    EXPECT_EQ(one.variants[i].name, two.variants[i].name);
    EXPECT_GT(one.variants[i].num_estimates, 0);
    EXPECT_EQ(poses(one.variants[i].csv), poses(two.variants[i].csv));
  }
}

TEST(Ablation, RunnerOptionErrorNamesTheVariant) {
  Json c = BaseConfig();
  c["variants"][1] = Json{{"name", "cmd"}, {"runner", "command"}};  // no command option
  const fs::path p = WriteConfig(c, "badrun.json");
  try {
    RunConfig(p, Root() / "outbad");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.field(), "variants[1]");
    EXPECT_NE(std::string(e.what()).find("variant 'cmd': runner command"), std::string::npos)
        << e.what();
  }
  // Every variant is configured before the first runs: not even variant 0's files.
  EXPECT_FALSE(fs::exists(Root() / "outbad/results"));
  EXPECT_FALSE(fs::exists(Root() / "outbad/eval"));
}

TEST(Ablation, AVariantFailingAtRunTimeLeavesTheEarlierOnesComplete) {
  Json c = BaseConfig();
  // Configures (the option is there), fails when it runs on the first image.
  c["variants"][1] =
      Json{{"name", "cmd"}, {"runner", "command"}, {"options", {{"command", "exit 3"}}}};
  const fs::path p = WriteConfig(c, "failrun.json");
  testing::internal::CaptureStderr();
  EXPECT_ANY_THROW(RunConfig(p, Root() / "outfail"));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("ablate: variant 'cmd' failed; 1 run before it is complete (low: CSVs in "),
            std::string::npos)
      << err;
  EXPECT_TRUE(fs::exists(Root() / "outfail/results/low_synth-test.csv"));
  EXPECT_TRUE(fs::exists(Root() / "outfail/eval/low_synth-test/scores_bop19.json"));
  EXPECT_FALSE(fs::exists(Root() / "outfail/results/cmd_synth-test.csv"));
  EXPECT_FALSE(fs::exists(Root() / "outfail/report"));
}

TEST(Ablation, Command) {
  const fs::path config = WriteConfig(BaseConfig(), "cli.json");
  const fs::path out = Root() / "outcli";
  fs::remove_all(out);
  ASSERT_EQ(BopevalMain({"ablate", config.string(), "--out", out.string(), "--threads", "2",
                         "--quiet", "--no-timestamp", "--format", "md"}),
            0);
  EXPECT_TRUE(fs::is_regular_file(out / "results/low_synth-test.csv"));
  EXPECT_TRUE(fs::is_regular_file(out / "eval/high_synth-test/scores_bop19.json"));
  EXPECT_TRUE(fs::is_regular_file(out / "report/report.md"));
  Json bad = BaseConfig();
  bad["variants"][0]["runner"] = "nope";
  EXPECT_EQ(BopevalMain({"ablate", WriteConfig(bad, "clibad.json").string(), "--quiet"}), 2);
  EXPECT_EQ(BopevalMain({"ablate", (Root() / "missing.json").string()}), 2);
}

}  // namespace
}  // namespace bopeval
