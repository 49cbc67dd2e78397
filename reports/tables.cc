#include "reports/tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <tuple>

#include "core/numeric.h"
#include "reports/object_names.h"

namespace bopeval {
namespace {

// Key of a value at the printed precision (equal keys print equally).
std::optional<long long> RoundedKey(const TableCell& c, int decimals, double scale) {
  if (!c.value || !std::isfinite(*c.value)) return std::nullopt;
  if (c.integer) return std::llround(*c.value);
  return std::llround(*c.value * scale * std::pow(10.0, decimals));
}

void RankGroup(const std::vector<std::pair<TableCell, int*>>& cells, Better better, int decimals,
               double scale) {
  if (better == Better::kNone) return;
  std::set<long long> distinct;
  for (const auto& [c, r] : cells)
    if (auto k = RoundedKey(c, decimals, scale)) distinct.insert(*k);
  if (distinct.size() < 2) return;
  std::vector<long long> order(distinct.begin(), distinct.end());
  if (better == Better::kHigher) std::reverse(order.begin(), order.end());
  for (const auto& [c, r] : cells) {
    const auto k = RoundedKey(c, decimals, scale);
    if (!k) continue;
    if (*k == order[0]) *r = 1;
    if (*k == order[1]) *r = 2;
  }
}

std::string Mathrm(const std::string& s) { return "\\mathrm{" + s + "}"; }

// "AR_VSD" -> $\mathrm{AR}_{\text{VSD}}$ (\text: "ADD-S" keeps a hyphen, not a math minus;
// amsmath), "mAP_MSSD" likewise; other labels escaped.
std::string LatexLabel(const std::string& label) {
  for (const char* head : {"AR", "mAP"}) {
    const std::string h = std::string(head) + "_";
    if (label.rfind(h, 0) == 0) {
      std::string sub = label.substr(h.size()), rest;
      if (const size_t sp = sub.find(' '); sp != std::string::npos) {
        rest = EscapeLatex(sub.substr(sp));
        sub = sub.substr(0, sp);
      }
      return "$" + Mathrm(head) + "_{\\text{" + EscapeLatex(sub) + "}}$" + rest;
    }
  }
  return EscapeLatex(label);
}

TableColumn Col(const std::string& text) { return {text, LatexLabel(text)}; }

// "lmo-test" -> "_lmo_test" (table ids), "" for a report of one dataset.
std::string IdSuffix(const std::string& key, bool several) {
  if (!several) return "";
  std::string s = "_" + key;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

std::string TitleSuffix(const std::string& key, bool several) {
  return several ? " (" + key + ")" : "";
}

std::string DataKey(const EvalRun& r) {
  return r.name.dataset + "-" + r.name.split +
         (r.name.split_type.empty() ? "" : "-" + r.name.split_type);
}

bool IsPaperFile(const std::string& f) { return f.rfind("scores_paper", 0) == 0; }
bool IsBop24File(const std::string& f) { return f == "scores_bop24.json"; }

// The scores_paper*.json files of these runs, sorted (scores_paper.json first).
std::vector<std::string> PaperFiles(const std::vector<const EvalRun*>& runs) {
  std::set<std::string> files;
  for (const EvalRun* r : runs)
    for (const ExtraScoreFile& x : r->extra_files)
      if (IsPaperFile(x.file_name)) files.insert(x.file_name);
  return {files.begin(), files.end()};
}

// "scores_paper_gdrnpp_bopsym.json" -> "gdrnpp_bopsym", "" for scores_paper.json.
std::string PaperVariant(const std::string& f) {
  std::string stem = f.substr(0, f.rfind('.'));
  return stem.size() > 12 ? stem.substr(13) : "";
}

std::string PaperVariantText(const std::string& variant) {
  std::string t = variant.find("gdrnpp") != std::string::npos
                      ? "GDRNPP AUC (mean recall at 1-10 cm)"
                      : "VOCap AUC up to 10 cm";
  if (variant.find("bopsym") != std::string::npos) t += ", bop_toolkit's symmetric objects";
  if (variant.find("customsym") != std::string::npos) t += ", custom symmetric objects";
  return t;
}

bool IsBop19Type(ErrorType t) {
  return t == ErrorType::kVsd || t == ErrorType::kMssd || t == ErrorType::kMspd;
}

Table Bop19Table(const std::vector<EvalRun>& runs, const std::vector<std::string>& labels,
                 const std::vector<ErrorType>& types, const EvalRun* baseline,
                 const std::string& baseline_label) {
  Table t;
  t.id = "bop19";
  t.title = "BOP'19 average recalls";
  t.fractions = true;
  t.label_column = {"Method", "Method"};
  t.rank_axis = RankAxis::kColumns;
  std::vector<ErrorType> cols;
  for (ErrorType ty : types)
    if (IsBop19Type(ty)) cols.push_back(ty);
  bool any_ar = false;
  for (const EvalRun& r : runs) any_ar |= r.bop19_ar.has_value();
  if (cols.empty()) return t;
  for (ErrorType c : cols) t.columns.push_back(Col(ErrorTypeLabel(c)));
  if (any_ar) t.columns.push_back({"AR", "$" + Mathrm("AR") + "$"});
  t.column_better.assign(t.columns.size(), Better::kHigher);
  for (size_t i = 0; i < runs.size(); ++i) {
    TableRow row{labels[i], {}, Better::kHigher};
    for (ErrorType c : cols) {
      const ErrorTypeRun* e = runs[i].Find(c);
      row.cells.push_back(e ? TableCell::Number(e->average_recall) : TableCell::Missing());
    }
    if (any_ar)
      row.cells.push_back(runs[i].bop19_ar ? TableCell::Number(*runs[i].bop19_ar)
                                           : TableCell::Missing());
    if (baseline && any_ar)
      row.cells.push_back(runs[i].bop19_ar && baseline->bop19_ar
                              ? TableCell::Number(*runs[i].bop19_ar - *baseline->bop19_ar)
                              : TableCell::Missing());
    t.rows.push_back(std::move(row));
  }
  t.note = "AR is the mean of AR_VSD, AR_MSSD and AR_MSPD (scores_bop19.json).";
  if (baseline && any_ar) {
    t.columns.push_back({"ΔAR", "$\\Delta\\mathrm{AR}$"});
    t.column_better.push_back(Better::kNone);
    t.note += " ΔAR: AR minus the AR of " + baseline_label + " (the baseline).";
  }
  return t;
}

Table OtherTypesTable(const std::vector<EvalRun>& runs, const std::vector<std::string>& labels,
                      const std::vector<ErrorType>& types) {
  Table t;
  t.id = "other_errors";
  t.title = "Average recalls of the other error types";
  t.fractions = true;
  t.label_column = {"Method", "Method"};
  t.rank_axis = RankAxis::kColumns;
  std::vector<ErrorType> ar_cols, at01_cols;
  for (ErrorType ty : types) {
    if (IsBop19Type(ty)) continue;
    ar_cols.push_back(ty);
    bool any = false;
    for (const EvalRun& r : runs)
      if (const ErrorTypeRun* e = r.Find(ty)) any |= e->recall_at_01d.has_value();
    if (any) at01_cols.push_back(ty);
  }
  if (ar_cols.empty()) return t;
  for (ErrorType c : ar_cols) t.columns.push_back(Col(ErrorTypeLabel(c)));
  for (ErrorType c : at01_cols) t.columns.push_back(Col(RecallAt01dLabel(c)));
  t.column_better.assign(t.columns.size(), Better::kHigher);
  for (size_t i = 0; i < runs.size(); ++i) {
    TableRow row{labels[i], {}, Better::kHigher};
    for (ErrorType c : ar_cols) {
      const ErrorTypeRun* e = runs[i].Find(c);
      row.cells.push_back(e ? TableCell::Number(e->average_recall) : TableCell::Missing());
    }
    for (ErrorType c : at01_cols) {
      const ErrorTypeRun* e = runs[i].Find(c);
      row.cells.push_back(e && e->recall_at_01d ? TableCell::Number(*e->recall_at_01d)
                                                : TableCell::Missing());
    }
    t.rows.push_back(std::move(row));
  }
  t.note =
      "AR: mean recall over the thresholds 0.05-0.5 of the diameter (re/te/proj: their single "
      "threshold); 0.1d: recall at 0.1 of the diameter (the classic ADD(-S) metric).";
  return t;
}

Table CountsTable(const std::vector<EvalRun>& runs, const std::vector<std::string>& labels,
                  const std::vector<ErrorType>& types) {
  Table t;
  t.id = "counts";
  t.title = "Targets, estimates and matches at the loosest threshold";
  t.label_column = {runs.size() > 1 ? "Method / error" : "Error", ""};
  t.label_column.latex = EscapeLatex(t.label_column.text);
  for (const char* c : {"targets", "estimates", "true positives", "misses", "false positives"})
    t.columns.push_back(Col(c));
  t.column_better.assign(t.columns.size(), Better::kNone);
  for (size_t i = 0; i < runs.size(); ++i) {
    for (ErrorType ty : types) {
      const ErrorTypeRun* e = runs[i].Find(ty);
      if (!e) continue;
      TableRow row;
      row.label = runs.size() > 1 ? labels[i] + " / " + ErrorTypeName(ty) : ErrorTypeName(ty);
      row.better = Better::kNone;
      auto opt_count = [](long v) { return v < 0 ? TableCell::Missing() : TableCell::Count(v); };
      row.cells = {TableCell::Count(e->targets), opt_count(e->estimates),
                   TableCell::Count(e->true_positives), TableCell::Count(e->misses),
                   opt_count(e->false_positives)};
      t.rows.push_back(std::move(row));
    }
  }
  t.note =
      "targets: valid GT instances (at most inst_count per target); estimates: the evaluated "
      "ones (records of errors_*.json, top n per target); true positives: matched targets; "
      "misses = targets - true positives; false positives = estimates - true positives; all at "
      "the last (loosest) threshold of the type (vsd: tau = theta = 0.5).";
  return t;
}

// One metric column of a per-object / per-scene table: its header and its value of a run at
// a key (object or scene id), if any.
struct KeyMetric {
  std::string text;
  std::function<std::optional<double>(const EvalRun&, int)> get;
};

std::optional<double> KeyAr(const EvalRun& r, ErrorType type, int key, bool objects) {
  const ErrorTypeRun* e = r.Find(type);
  if (!e) return std::nullopt;
  const auto& ar = objects ? e->obj_ar : e->scene_ar;
  const auto& targets = objects ? e->obj_targets : e->scene_targets;
  auto f = ar.find(key);
  // Without targets the recall is 0 by convention: shown as missing.
  if (f == ar.end() || (!targets.empty() && targets.count(key) == 0)) return std::nullopt;
  return f->second;
}

// Rows = objects (with names) or scenes, columns = metrics (x methods when there are several,
// ranked within each metric), then a mean row over the listed keys.
Table PerKeyTable(const std::vector<const EvalRun*>& runs, const std::vector<std::string>& labels,
                  const std::vector<KeyMetric>& metrics, bool objects) {
  Table t;
  t.label_column = {objects ? "Object" : "Scene", objects ? "Object" : "Scene"};
  t.fractions = true;
  t.rank_axis = RankAxis::kRows;
  const bool several = runs.size() > 1;
  for (size_t m = 0; m < metrics.size(); ++m)
    for (size_t i = 0; i < runs.size(); ++i) {
      const std::string text = several ? metrics[m].text + " (" + labels[i] + ")" : metrics[m].text;
      t.columns.push_back(several ? TableColumn{text, LatexLabel(metrics[m].text) + " (" +
                                                          EscapeLatex(labels[i]) + ")"}
                                  : Col(text));
      t.column_groups.push_back(static_cast<int>(m));
    }
  std::set<int> keys;
  std::map<int, std::string> names;
  for (const EvalRun* r : runs) {
    for (const ErrorTypeRun& e : r->types)
      for (const auto& [k, v] : objects ? e.obj_ar : e.scene_ar) keys.insert(k);
    if (objects)
      for (const ExtraScoreFile& x : r->extra_files)
        if (IsPaperFile(x.file_name))
          for (const ExtraScoreFile::Value& v : x.values)
            if (v.key.rfind("objects.", 0) == 0) {
              const std::string rest = v.key.substr(8);
              try {
                keys.insert(std::stoi(rest.substr(0, rest.find('.'))));
              } catch (const std::exception&) {
              }
            }
  }
  std::vector<std::vector<double>> column_values(t.columns.size());
  for (int k : keys) {
    std::string label = fmt::format("scene {}", k);
    if (objects) {  // the runs of one table share the dataset
      std::map<int, std::string> info_names;
      for (const EvalRun* r : runs)
        info_names.insert(r->models_info_names.begin(), r->models_info_names.end());
      label = ObjectDisplayName(runs.front()->name.dataset, k, info_names);
    }
    TableRow row{label, {}, Better::kHigher};
    for (const KeyMetric& m : metrics)
      for (const EvalRun* r : runs) {
        const std::optional<double> v = m.get(*r, k);
        row.cells.push_back(v ? TableCell::Number(*v) : TableCell::Missing());
      }
    bool any = false;
    for (const TableCell& c : row.cells) any |= c.value.has_value();
    if (!any) continue;  // no run has a target there
    for (size_t c = 0; c < row.cells.size(); ++c)
      if (row.cells[c].value) column_values[c].push_back(*row.cells[c].value);
    t.rows.push_back(std::move(row));
  }
  if (t.rows.size() > 1) {
    TableRow mean{objects ? "mean over objects" : "mean over scenes", {}, Better::kHigher};
    for (const std::vector<double>& v : column_values)
      mean.cells.push_back(v.empty() ? TableCell::Missing() : TableCell::Number(NumpyMean(v)));
    t.rows.push_back(std::move(mean));
  }
  return t;
}

std::vector<Table> PerKeyTables(const std::vector<const EvalRun*>& runs,
                                const std::vector<std::string>& labels,
                                const std::vector<ErrorType>& types, const std::string& id_suffix,
                                const std::string& title_suffix) {
  std::vector<Table> out;
  const std::vector<std::string> paper_files = PaperFiles(runs);
  for (const bool objects : {true, false}) {
    std::vector<KeyMetric> main, other;
    bool all_bop19 = true;
    for (ErrorType ty : {ErrorType::kVsd, ErrorType::kMssd, ErrorType::kMspd})
      all_bop19 &= std::find(types.begin(), types.end(), ty) != types.end();
    for (ErrorType ty : types) {
      KeyMetric m{ErrorTypeLabel(ty),
                  [ty, objects](const EvalRun& r, int k) { return KeyAr(r, ty, k, objects); }};
      (IsBop19Type(ty) ? main : other).push_back(std::move(m));
    }
    if (all_bop19)
      main.push_back({"AR", [objects](const EvalRun& r, int k) -> std::optional<double> {
                        std::vector<double> v;
                        for (ErrorType ty : {ErrorType::kVsd, ErrorType::kMssd, ErrorType::kMspd})
                          if (auto a = KeyAr(r, ty, k, objects)) v.push_back(*a);
                        if (v.size() != 3) return std::nullopt;
                        return NumpyMean(v);
                      }});
    std::string paper_note;
    if (objects && !paper_files.empty()) {
      const std::string f = paper_files.front();
      for (const auto& [text, key] :
           std::vector<std::pair<std::string, std::string>>{{"ADD(-S)", "recall_add_s"},
                                                            {"AUC ADD-S", "auc_adds"},
                                                            {"AUC ADD(-S)", "auc_add_s"}})
        main.push_back({text, [f, key = key](const EvalRun& r, int k) {
                          return r.ExtraValue(f, fmt::format("objects.{}.{}", k, key));
                        }});
      paper_note = fmt::format(" ADD(-S): recall at 0.1 d; AUC ADD-S, AUC ADD(-S): {} ({}).",
                               PaperVariantText(PaperVariant(f)), f);
    }
    const std::string what = objects ? "object" : "scene";
    if (!main.empty()) {
      Table t = PerKeyTable(runs, labels, main, objects);
      t.id = (objects ? "objects" : "scenes") + id_suffix;
      t.title = std::string("Per-") + what + " results" + title_suffix;
      const bool any_ar = main.size() > (paper_note.empty() ? 0u : 3u);
      std::string note;
      if (any_ar)
        note = std::string("AR_X: mean ") + (objects ? "obj_recalls" : "scene_recalls") +
               " over every threshold setting of error type X" +
               (all_bop19 ? "; AR: the mean of AR_VSD, AR_MSSD and AR_MSPD." : ".");
      note += paper_note;
      note += " '-' where the " + what + " has no target; the mean row averages the " + what +
              "s listed (the overall numbers pool the instances instead).";
      t.note = note.front() == ' ' ? note.substr(1) : note;
      out.push_back(std::move(t));
    }
    if (!other.empty()) {
      Table t = PerKeyTable(runs, labels, other, objects);
      t.id = (objects ? "objects_other" : "scenes_other") + id_suffix;
      t.title = std::string("Per-") + what + " recalls of the other error types" + title_suffix;
      t.note = std::string("Mean ") + (objects ? "obj_recalls" : "scene_recalls") +
               " over every threshold setting of the type; '-' where the " + what +
               " has no target.";
      out.push_back(std::move(t));
    }
  }
  return out;
}

// The paper metrics (ADD(-S) recall at 0.1 d, AUC; mean over objects) of every
// scores_paper*.json: rows = methods.
std::vector<Table> PaperTables(const std::vector<const EvalRun*>& runs,
                               const std::vector<std::string>& labels, const std::string& id_suffix,
                               const std::string& title_suffix) {
  std::vector<Table> out;
  for (const std::string& f : PaperFiles(runs)) {
    const std::string variant = PaperVariant(f);
    Table t;
    t.id = "paper" + (variant.empty() ? "" : "_" + variant) + id_suffix;
    t.title = "ADD(-S) and AUC" + title_suffix;
    t.label_column = {"Method", "Method"};
    t.rank_axis = RankAxis::kColumns;
    t.fractions = true;
    const std::vector<std::pair<std::string, std::string>> cols = {
        {"ADD(-S)", "recall_add_s"},  {"ADD-S", "recall_adds"},  {"ADD", "recall_add"},
        {"AUC ADD(-S)", "auc_add_s"}, {"AUC ADD-S", "auc_adds"}, {"AUC ADD", "auc_add"}};
    for (const auto& [text, key] : cols) t.columns.push_back(Col(text));
    t.column_better.assign(t.columns.size(), Better::kHigher);
    t.columns.push_back(Col("instances"));
    t.column_better.push_back(Better::kNone);
    for (size_t i = 0; i < runs.size(); ++i) {
      if (!runs[i]->FindExtra(f)) continue;
      TableRow row{labels[i], {}, Better::kHigher};
      for (const auto& [text, key] : cols) {
        const auto v = runs[i]->ExtraValue(f, "mean_over_objects." + key);
        row.cells.push_back(v ? TableCell::Number(*v) : TableCell::Missing());
      }
      const auto n = runs[i]->ExtraValue(f, "mean_over_objects.n_instances");
      row.cells.push_back(n ? TableCell::Count(std::llround(*n)) : TableCell::Missing());
      t.rows.push_back(std::move(row));
    }
    t.note =
        "Means over the objects (" + f +
        "): ADD, ADD-S, ADD(-S) recall at 0.1 of the diameter; AUC: " + PaperVariantText(variant) +
        "; ADD(-S) = ADD-S for the symmetric objects, ADD otherwise; instances: GT instances "
        "counted.";
    out.push_back(std::move(t));
  }
  return out;
}

// BOP'24 6D detection (scores_bop24.json): rows = methods.
Table Bop24Table(const std::vector<const EvalRun*>& runs, const std::vector<std::string>& labels,
                 const std::string& id_suffix, const std::string& title_suffix) {
  Table t;
  t.id = "bop24" + id_suffix;
  t.title = "BOP'24 6D detection" + title_suffix;
  t.label_column = {"Method", "Method"};
  t.rank_axis = RankAxis::kColumns;
  t.fractions = true;
  const std::string f = "scores_bop24.json";
  const std::vector<std::pair<std::string, std::string>> cols = {
      {"mAP_MSSD", "bop24_mAP_mssd"},
      {"mAP_MSPD", "bop24_mAP_mspd"},
      {"mAP", "bop24_mAP"},
      {"mAP_MSSD (mm)", "bop24_mAP_mssd_mm"}};
  std::vector<std::pair<std::string, std::string>> used;
  for (const auto& c : cols) {
    bool any = false;
    for (const EvalRun* r : runs) any |= r->ExtraValue(f, c.second).has_value();
    if (any) used.push_back(c);
  }
  for (const auto& [text, key] : used) t.columns.push_back(Col(text));
  t.column_better.assign(t.columns.size(), Better::kHigher);
  for (size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i]->FindExtra(f)) continue;
    TableRow row{labels[i], {}, Better::kHigher};
    for (const auto& [text, key] : used) {
      const auto v = runs[i]->ExtraValue(f, key);
      row.cells.push_back(v ? TableCell::Number(*v) : TableCell::Missing());
    }
    t.rows.push_back(std::move(row));
  }
  t.note =
      "mAP_X: COCO-style mean average precision of the X error over its thresholds "
      "(scores_bop24.json); mAP: the mean of mAP_MSSD and mAP_MSPD; (mm): MSSD thresholds in "
      "mm.";
  return t;
}

bool IsInteger(const std::string& s) {
  return !s.empty() && s.size() < 10 &&
         std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// "objects.3.auc_add" -> ("objects", 3, "auc_add"): the first integer component followed by
// more; false for keys without one.
bool SplitIdKey(const std::string& key, std::string* prefix, int* id, std::string* metric) {
  std::vector<std::string> parts;
  size_t s = 0;
  for (size_t c = key.find('.'); c != std::string::npos; c = key.find('.', s)) {
    parts.push_back(key.substr(s, c - s));
    s = c + 1;
  }
  parts.push_back(key.substr(s));
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!IsInteger(parts[i])) continue;
    *prefix = "";
    for (size_t k = 0; k < i; ++k) *prefix += (k ? "." : "") + parts[k];
    *id = std::stoi(parts[i]);
    *metric = "";
    for (size_t k = i + 1; k < parts.size(); ++k) *metric += (k > i + 1 ? "." : "") + parts[k];
    return true;
  }
  return false;
}

TableCell ExtraCell(const ExtraScoreFile::Value& v) {
  return v.integer ? TableCell::Count(std::llround(v.value)) : TableCell::Number(v.value);
}

template <typename T>
void AddUnique(std::vector<T>* v, const T& x) {
  if (std::find(v->begin(), v->end(), x) == v->end()) v->push_back(x);
}

// One table of the file's scalar numbers (rows = keys, columns = methods) and, for keys with
// an integer component (per-object results such as objects.<id>.<metric>), one table per
// prefix with rows = ids and columns = metrics (x methods).
std::vector<Table> ExtraTables(const std::vector<EvalRun>& runs,
                               const std::vector<std::string>& labels) {
  std::vector<std::string> files;
  for (const EvalRun& r : runs)
    for (const ExtraScoreFile& x : r.extra_files)
      if (!IsPaperFile(x.file_name) && !IsBop24File(x.file_name)) AddUnique(&files, x.file_name);
  std::sort(files.begin(), files.end());
  std::vector<Table> out;
  for (const std::string& f : files) {
    std::string stem = f.substr(0, f.rfind('.'));
    for (char& c : stem)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    std::vector<std::string> keys;
    std::vector<std::map<std::string, ExtraScoreFile::Value>> values(runs.size());
    // prefix -> ids, metrics (first-seen order); values by (prefix, id, metric) per run.
    std::vector<std::string> prefixes;
    std::map<std::string, std::vector<int>> ids;
    std::map<std::string, std::vector<std::string>> metrics;
    std::vector<std::map<std::tuple<std::string, int, std::string>, ExtraScoreFile::Value>> grouped(
        runs.size());
    long omitted = 0;
    for (size_t i = 0; i < runs.size(); ++i)
      for (const ExtraScoreFile& x : runs[i].extra_files) {
        if (x.file_name != f) continue;
        omitted = std::max(omitted, x.omitted_values);
        for (const ExtraScoreFile::Value& v : x.values) {
          const std::string& k = v.key;
          std::string prefix, metric;
          int id = 0;
          if (SplitIdKey(k, &prefix, &id, &metric)) {
            AddUnique(&prefixes, prefix);
            AddUnique(&ids[prefix], id);
            AddUnique(&metrics[prefix], metric);
            grouped[i][{prefix, id, metric}] = v;
          } else {
            AddUnique(&keys, k);
            values[i][k] = v;
          }
        }
      }
    Table t;
    t.id = "extra_" + stem;
    t.title = "Scores of " + f;
    t.label_column = {"Key", "Key"};
    for (const std::string& l : labels) t.columns.push_back({l, EscapeLatex(l)});
    for (const std::string& k : keys) {
      TableRow row{k, {}, Better::kNone};
      for (size_t i = 0; i < runs.size(); ++i) {
        auto it = values[i].find(k);
        row.cells.push_back(it == values[i].end() ? TableCell::Missing() : ExtraCell(it->second));
      }
      t.rows.push_back(std::move(row));
    }
    t.note = "The numbers of the file, as found in the eval folder";
    if (!prefixes.empty()) t.note += " (per-id numbers in the tables that follow)";
    t.note += ".";
    if (omitted > 0)
      t.note += fmt::format(
          " {} numbers in lists (longer than {}, or of lists or objects) are not listed.", omitted,
          ExtraScoreFile::kMaxArray);
    out.push_back(std::move(t));
    for (const std::string& prefix : prefixes) {
      Table g;
      std::string pid = prefix;
      for (char& c : pid)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      g.id = "extra_" + stem + "_" + (pid.empty() ? "ids" : pid);
      g.title = f + ": " + (prefix.empty() ? "per id" : prefix);
      g.label_column = {"Id", "Id"};
      std::vector<std::pair<std::string, size_t>> cols;  // metric, run
      for (const std::string& m : metrics[prefix])
        for (size_t i = 0; i < runs.size(); ++i) {
          const std::string text = runs.size() > 1 ? m + " (" + labels[i] + ")" : m;
          g.columns.push_back({text, EscapeLatex(text)});
          cols.emplace_back(m, i);
        }
      std::vector<int> sorted_ids = ids[prefix];
      std::sort(sorted_ids.begin(), sorted_ids.end());
      for (int id : sorted_ids) {
        TableRow row{std::to_string(id), {}, Better::kNone};
        for (const auto& [m, i] : cols) {
          auto it = grouped[i].find({prefix, id, m});
          row.cells.push_back(it == grouped[i].end() ? TableCell::Missing()
                                                     : ExtraCell(it->second));
        }
        g.rows.push_back(std::move(row));
      }
      out.push_back(std::move(g));
    }
  }
  return out;
}

Table MetadataTable(const std::vector<EvalRun>& runs, const std::vector<std::string>& labels) {
  Table t;
  t.id = "metadata";
  t.title = "Run metadata";
  t.label_column = {"", ""};
  for (const std::string& l : labels) t.columns.push_back({l, EscapeLatex(l)});
  auto text_row = [&](const std::string& label, auto&& get) {
    TableRow row{label, {}, Better::kNone};
    for (const EvalRun& r : runs) {
      const std::string v = get(r);
      row.cells.push_back(v.empty() ? TableCell::Missing() : TableCell::Text(v));
    }
    t.rows.push_back(std::move(row));
  };
  text_row("result name", [](const EvalRun& r) { return r.result_name; });
  text_row("method", [](const EvalRun& r) { return r.name.method; });
  text_row("dataset", [](const EvalRun& r) { return r.name.dataset; });
  text_row("split", [](const EvalRun& r) {
    return r.name.split + (r.name.split_type.empty() ? "" : "-" + r.name.split_type);
  });
  text_row("bopeval version", [](const EvalRun& r) { return r.bopeval_version; });
  text_row("error types", [](const EvalRun& r) {
    std::string s;
    for (const ErrorTypeRun& e : r.types) {
      if (!s.empty()) s += ',';
      s += ErrorTypeName(e.type);
    }
    return s;
  });
  TableRow time{"time per image (s)", {}, Better::kNone};
  for (const EvalRun& r : runs)
    time.cells.push_back(r.time_per_image ? TableCell::Number(*r.time_per_image)
                                          : TableCell::Missing());
  t.rows.push_back(std::move(time));
  text_row("eval folder", [](const EvalRun& r) { return r.dir.string(); });
  return t;
}

template <typename CellFn>
std::string JoinCells(const Table& t, const TableRow& row, const std::vector<int>& ranks,
                      const std::string& sep, CellFn&& fn) {
  std::string s;
  for (size_t c = 0; c < t.columns.size(); ++c) {
    const TableCell cell = c < row.cells.size() ? row.cells[c] : TableCell::Missing();
    s += sep + fn(cell, c < ranks.size() ? ranks[c] : 0);
  }
  return s;
}

}  // namespace

std::vector<std::vector<int>> CellRanks(const Table& t, int decimals, double scale) {
  std::vector<std::vector<int>> ranks(t.rows.size(), std::vector<int>(t.columns.size(), 0));
  if (t.rank_axis == RankAxis::kColumns) {
    for (size_t c = 0; c < t.columns.size(); ++c) {
      std::vector<std::pair<TableCell, int*>> cells;
      for (size_t r = 0; r < t.rows.size(); ++r)
        if (c < t.rows[r].cells.size()) cells.emplace_back(t.rows[r].cells[c], &ranks[r][c]);
      RankGroup(cells, c < t.column_better.size() ? t.column_better[c] : Better::kNone, decimals,
                scale);
    }
  } else if (t.rank_axis == RankAxis::kRows) {
    std::set<int> groups;
    for (size_t c = 0; c < t.columns.size(); ++c)
      groups.insert(c < t.column_groups.size() ? t.column_groups[c] : 0);
    for (size_t r = 0; r < t.rows.size(); ++r)
      for (int g : groups) {
        std::vector<std::pair<TableCell, int*>> cells;
        for (size_t c = 0; c < t.rows[r].cells.size() && c < t.columns.size(); ++c)
          if ((c < t.column_groups.size() ? t.column_groups[c] : 0) == g)
            cells.emplace_back(t.rows[r].cells[c], &ranks[r][c]);
        RankGroup(cells, t.rows[r].better, decimals, scale);
      }
  }
  return ranks;
}

std::string FormatCellNumber(const TableCell& c, int decimals, double scale) {
  if (!c.value) return "";
  const double v = *c.value;
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (c.integer) return fmt::format("{}", std::llround(v));
  return fmt::format("{:.{}f}", v * scale, decimals);
}

std::pair<double, int> NumberFormat(const Table& t, const TableFormatOptions& opt, int decimals) {
  if (opt.percent && t.fractions) return {100.0, std::max(0, decimals - 2)};
  return {1.0, decimals};
}

std::string EscapeLatex(const std::string& s_in) {
  // The few non-ASCII characters of the reports' texts, for pdflatex without extra packages.
  std::string s = s_in;
  for (const auto& [from, to] :
       std::vector<std::pair<std::string, std::string>>{{"Δ", "\001Delta\002"},
                                                        {"±", "\001pm\002"},
                                                        {"×", "\001times\002"},
                                                        {"·", "\001cdot\002"},
                                                        {"τ", "\001tau\002"},
                                                        {"θ", "\001theta\002"},
                                                        {"≤", "\001leq\002"},
                                                        {"≥", "\001geq\002"}})
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
      s.replace(p, from.size(), to);
  for (size_t p = s.find("–"); p != std::string::npos; p = s.find("–")) s.replace(p, 3, "--");
  std::string o;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '\001') {  // a math symbol from the list above: $\name$
      const size_t e = s.find('\002', i);
      o += "$\\" + s.substr(i + 1, e - i - 1) + "$";
      i = e;
      continue;
    }
    switch (c) {
      case '\\':
        o += "\\textbackslash{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        o += '\\';
        o += c;
        break;
      case '~':
        o += "\\textasciitilde{}";
        break;
      case '^':
        o += "\\textasciicircum{}";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string EscapeMarkdown(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|' || c == '*' || c == '_' || c == '\\' || c == '`') o += '\\';
    o += c;
  }
  return o;
}

std::string MarkdownTable(const Table& t, const TableFormatOptions& opt) {
  // Plain variables, not a structured binding: the cells' lambda captures them (clang 14,
  // the sanitizer build's compiler, cannot capture bindings).
  const std::pair<double, int> number_format = NumberFormat(t, opt, opt.markdown_decimals);
  const double scale = number_format.first;
  const int decimals = number_format.second;
  const auto ranks = CellRanks(t, decimals, scale);
  std::string s = "### " + EscapeMarkdown(t.title + (scale != 1.0 ? " (%)" : "")) + "\n\n";
  s += "| " + EscapeMarkdown(t.label_column.text);
  for (const TableColumn& c : t.columns) s += " | " + EscapeMarkdown(c.text);
  s += " |\n| :---";
  for (size_t c = 0; c < t.columns.size(); ++c) s += " | ---:";
  s += " |\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    s += "| " + EscapeMarkdown(t.rows[r].label);
    s += JoinCells(t, t.rows[r], ranks[r], " | ", [&](const TableCell& c, int rank) {
      std::string v = c.value ? FormatCellNumber(c, decimals, scale)
                              : (c.text.empty() ? opt.missing : EscapeMarkdown(c.text));
      if (rank == 1) return "**" + v + "**";
      if (rank == 2) return "_" + v + "_";
      return v;
    });
    s += " |\n";
  }
  if (!t.note.empty()) s += "\n" + EscapeMarkdown(t.note) + "\n";
  return s + "\n";
}

std::string PlainTextTable(const Table& t, int decimals, const std::string& missing, double scale) {
  if (!t.fractions) scale = 1.0;
  std::vector<std::vector<std::string>> grid;
  std::vector<std::string> head{t.label_column.text};
  for (const TableColumn& c : t.columns) head.push_back(c.text);
  grid.push_back(head);
  for (const TableRow& r : t.rows) {
    std::vector<std::string> line{r.label};
    for (size_t c = 0; c < t.columns.size(); ++c) {
      const TableCell cell = c < r.cells.size() ? r.cells[c] : TableCell::Missing();
      line.push_back(cell.value ? FormatCellNumber(cell, decimals, scale)
                                : (cell.text.empty() ? missing : cell.text));
    }
    grid.push_back(line);
  }
  std::vector<size_t> width(head.size(), 0);
  for (const auto& line : grid)
    for (size_t c = 0; c < line.size(); ++c) width[c] = std::max(width[c], line[c].size());
  std::string s = t.title + (scale != 1.0 ? " (%)" : "") + "\n";
  for (const auto& line : grid) {
    std::string l = fmt::format("  {:<{}}", line[0], width[0]);
    for (size_t c = 1; c < line.size(); ++c) l += fmt::format("  {:>{}}", line[c], width[c]);
    while (!l.empty() && l.back() == ' ') l.pop_back();
    s += l + "\n";
  }
  return s;
}

std::string LatexTable(const Table& t, const TableFormatOptions& opt) {
  // Not a structured binding: see MarkdownTable.
  const std::pair<double, int> number_format = NumberFormat(t, opt, opt.latex_decimals);
  const double scale = number_format.first;
  const int decimals = number_format.second;
  const auto ranks = CellRanks(t, decimals, scale);
  const bool wide = t.columns.size() > 8;
  std::string s = "\\begin{table}[htbp]\n  \\centering\n";
  s += "  \\caption{" + EscapeLatex(t.title + (scale != 1.0 ? " (%)" : "")) +
       (t.note.empty() ? "" : ". " + EscapeLatex(t.note)) + "}\n";
  s += "  \\label{tab:" + t.id + "}\n";
  if (wide) s += "  \\resizebox{\\linewidth}{!}{%\n";
  s += "  \\begin{tabular}{l" + std::string(t.columns.size(), 'r') + "}\n    \\toprule\n";
  auto head = [](const TableColumn& c) { return c.latex.empty() ? EscapeLatex(c.text) : c.latex; };
  s += "    " + head(t.label_column);
  for (const TableColumn& c : t.columns) s += " & " + head(c);
  s += " \\\\\n    \\midrule\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    s += "    " + EscapeLatex(t.rows[r].label);
    s += JoinCells(t, t.rows[r], ranks[r], " & ", [&](const TableCell& c, int rank) {
      std::string v = c.value ? FormatCellNumber(c, decimals, scale)
                              : (c.text.empty() ? opt.missing : EscapeLatex(c.text));
      if (rank == 1) return "\\textbf{" + v + "}";
      if (rank == 2) return "\\underline{" + v + "}";
      return v;
    });
    s += " \\\\\n";
  }
  s += "    \\bottomrule\n  \\end{tabular}";
  if (wide) s += "}";
  s += "\n\\end{table}\n";
  return s;
}

Json TableJson(const Table& t) {
  Json j = Json::object();
  j["id"] = t.id;
  j["title"] = t.title;
  j["note"] = t.note;
  Json cols = Json::array();
  cols.push_back(t.label_column.text);
  for (const TableColumn& c : t.columns) cols.push_back(c.text);
  j["columns"] = cols;
  Json rows = Json::array();
  for (const TableRow& r : t.rows) {
    Json row = Json::object();
    row["label"] = r.label;
    Json vals = Json::array();
    for (size_t c = 0; c < t.columns.size(); ++c) {
      const TableCell cell = c < r.cells.size() ? r.cells[c] : TableCell::Missing();
      if (cell.value && cell.integer)
        vals.push_back(std::llround(*cell.value));
      else if (cell.value)
        vals.push_back(*cell.value);
      else if (!cell.text.empty())
        vals.push_back(cell.text);
      else
        vals.push_back(nullptr);
    }
    row["values"] = vals;
    rows.push_back(row);
  }
  j["rows"] = rows;
  return j;
}

std::vector<std::string> MethodLabels(const std::vector<EvalRun>& runs,
                                      const std::vector<std::string>& overrides) {
  std::vector<std::string> out;
  for (size_t i = 0; i < runs.size(); ++i) {
    const EvalRun& r = runs[i];
    std::string l = i < overrides.size() && !overrides[i].empty() ? overrides[i] : r.name.method;
    out.push_back(l.empty() ? r.result_name : l);
  }
  // Shared names: the dataset and split where those tell the runs apart, else the parent
  // folder, else a number.
  auto shared = [&](size_t i) { return std::count(out.begin(), out.end(), out[i]) > 1; };
  std::vector<std::string> step = out;
  for (size_t i = 0; i < runs.size(); ++i) {
    if (!shared(i)) continue;
    bool same_data = false;
    for (size_t j = 0; j < runs.size(); ++j)
      same_data |= j != i && out[j] == out[i] && DataKey(runs[j]) == DataKey(runs[i]);
    if (!same_data) {
      step[i] = out[i] + " (" + DataKey(runs[i]) + ")";
    } else {
      const std::string parent = runs[i].dir.parent_path().filename().string();
      step[i] = out[i] + " (" + (parent.empty() ? runs[i].result_name : parent) + ")";
    }
  }
  out = step;
  std::map<std::string, int> dup;
  for (const std::string& l : out) ++dup[l];
  std::map<std::string, int> k;
  for (std::string& l : out)
    if (dup[l] > 1) l += " #" + std::to_string(++k[l]);
  return out;
}

std::vector<std::pair<std::string, std::vector<size_t>>> DatasetGroups(
    const std::vector<EvalRun>& runs) {
  std::vector<std::pair<std::string, std::vector<size_t>>> groups;
  for (size_t i = 0; i < runs.size(); ++i) {
    const std::string key = DataKey(runs[i]);
    auto it =
        std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == key; });
    if (it == groups.end()) {
      groups.push_back({key, {}});
      it = groups.end() - 1;
    }
    it->second.push_back(i);
  }
  return groups;
}

namespace {

// Methods x datasets: the AR of each (the BOP'24 mAP for a dataset without BOP'19 runs), best
// and second best per dataset, and the mean over the datasets for methods that have them all.
Table Leaderboard(const std::vector<EvalRun>& runs, const std::vector<std::string>& names,
                  const std::vector<std::pair<std::string, std::vector<size_t>>>& groups) {
  Table t;
  t.id = "leaderboard";
  t.title = "Methods x datasets";
  t.label_column = {"Method", "Method"};
  t.rank_axis = RankAxis::kColumns;
  t.fractions = true;
  std::vector<std::string> rows;
  for (const std::string& n : names) AddUnique(&rows, n);
  std::vector<bool> use_ar;
  std::vector<std::string> note_parts;
  for (const auto& [key, idx] : groups) {
    bool ar = false;
    for (size_t i : idx) ar |= runs[i].bop19_ar.has_value();
    use_ar.push_back(ar);
    t.columns.push_back({key + (ar ? " AR" : " mAP"), EscapeLatex(key) + (ar ? " AR" : " mAP")});
  }
  t.columns.push_back({"mean", "mean"});
  t.column_better.assign(t.columns.size(), Better::kHigher);
  for (const std::string& name : rows) {
    TableRow row{name, {}, Better::kHigher};
    std::vector<double> all;
    for (size_t g = 0; g < groups.size(); ++g) {
      std::optional<double> v;
      for (size_t i : groups[g].second)
        if (names[i] == name && !v)
          v = use_ar[g] ? runs[i].bop19_ar : runs[i].ExtraValue("scores_bop24.json", "bop24_mAP");
      row.cells.push_back(v ? TableCell::Number(*v) : TableCell::Missing());
      if (v) all.push_back(*v);
    }
    row.cells.push_back(all.size() == groups.size() ? TableCell::Number(NumpyMean(all))
                                                    : TableCell::Missing());
    t.rows.push_back(std::move(row));
  }
  t.note =
      "AR: the BOP'19 average recall (mean of AR_VSD, AR_MSSD, AR_MSPD) per dataset and split; "
      "mAP: the BOP'24 6D detection mAP where a dataset has no BOP'19 run; mean: over the "
      "datasets, for methods evaluated on all of them. Best and second best per dataset.";
  return t;
}

}  // namespace

std::vector<Table> BuildTables(const std::vector<EvalRun>& runs, const TableBuildOptions& opt) {
  const std::vector<std::string> labels =
      opt.labels.size() == runs.size() ? opt.labels : MethodLabels(runs);
  const auto groups = DatasetGroups(runs);
  const bool several = groups.size() > 1;
  std::vector<Table> out;
  auto add = [&](Table t) {
    if (!t.rows.empty() && !t.columns.empty()) out.push_back(std::move(t));
  };
  if (several) {
    // Row names: the method (or --label) without the dataset added to tell runs apart.
    std::vector<std::string> names = MethodLabels(runs);
    for (size_t i = 0; i < runs.size(); ++i) {
      const std::string suffix = " (" + DataKey(runs[i]) + ")";
      names[i] = labels[i];
      if (names[i].size() > suffix.size() &&
          names[i].compare(names[i].size() - suffix.size(), suffix.size(), suffix) == 0)
        names[i].resize(names[i].size() - suffix.size());
    }
    add(Leaderboard(runs, names, groups));
  }
  for (const auto& [key, idx] : groups) {
    std::vector<EvalRun> group_runs;  // copies keep the table builders' signatures simple
    std::vector<const EvalRun*> ptrs;
    std::vector<std::string> group_labels;
    const EvalRun* baseline = nullptr;
    std::string baseline_label;
    for (size_t i : idx) {
      ptrs.push_back(&runs[i]);
      group_labels.push_back(labels[i]);
      if (static_cast<int>(i) == opt.baseline) {
        baseline = &runs[i];
        baseline_label = labels[i];
      }
    }
    for (size_t i : idx) group_runs.push_back(runs[i]);
    const std::vector<ErrorType> types = ErrorTypesOf(ptrs);
    const std::string ids = IdSuffix(key, several), titles = TitleSuffix(key, several);
    auto suffixed = [&](Table t) {
      t.id += ids;
      t.title += titles;
      return t;
    };
    add(suffixed(Bop19Table(group_runs, group_labels, types, baseline, baseline_label)));
    add(Bop24Table(ptrs, group_labels, ids, titles));
    for (Table& t : PaperTables(ptrs, group_labels, ids, titles)) add(std::move(t));
    add(suffixed(OtherTypesTable(group_runs, group_labels, types)));
    add(suffixed(CountsTable(group_runs, group_labels, types)));
    for (Table& t : PerKeyTables(ptrs, group_labels, types, ids, titles)) add(std::move(t));
  }
  for (Table& t : ExtraTables(runs, labels)) add(std::move(t));
  add(MetadataTable(runs, labels));
  return out;
}

}  // namespace bopeval
