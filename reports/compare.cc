#include "reports/compare.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

namespace bopeval {
namespace {

std::string Status(const MetricDiff& d) {
  if (!d.base) return "new";
  if (!d.candidate) return "MISSING";
  if (d.failed) return "DROP";
  return "ok";
}

}  // namespace

std::vector<std::string> CompareResult::FailedMetrics() const {
  std::vector<std::string> out;
  for (const MetricDiff& d : diffs)
    if (d.failed) out.push_back(d.metric);
  return out;
}

Table CompareResult::AsTable() const {
  Table t;
  t.id = "compare";
  t.title = fmt::format("{} (base) vs {} (candidate)", base_name, candidate_name);
  t.label_column = {"metric", "Metric"};
  for (const char* c : {"base", "candidate", "delta", "status"}) t.columns.push_back({c, c});
  t.column_better.assign(t.columns.size(), Better::kNone);
  for (const MetricDiff& d : diffs) {
    TableRow row{d.metric, {}, Better::kNone};
    row.cells.push_back(d.base ? TableCell::Number(*d.base) : TableCell::Missing());
    row.cells.push_back(d.candidate ? TableCell::Number(*d.candidate) : TableCell::Missing());
    row.cells.push_back(d.base && d.candidate ? TableCell::Number(d.delta) : TableCell::Missing());
    row.cells.push_back(TableCell::Text(Status(d)));
    t.rows.push_back(std::move(row));
  }
  t.note = fmt::format("A metric fails when it drops by more than {} or is missing.", max_drop);
  return t;
}

std::string CompareResult::Text() const {
  size_t w = 6;
  for (const MetricDiff& d : diffs) w = std::max(w, d.metric.size());
  auto num = [](const std::optional<double>& v) {
    return v ? fmt::format("{:.6f}", *v) : std::string("-");
  };
  std::string s = fmt::format("base:      {}\ncandidate: {}\n", base_name, candidate_name);
  for (const std::string& n : notes) s += "note: " + n + "\n";
  s += fmt::format("{:<{}}  {:>10}  {:>10}  {:>10}  {}\n", "metric", w, "base", "candidate",
                   "delta", "status");
  for (const MetricDiff& d : diffs) {
    const std::string delta = d.base && d.candidate ? fmt::format("{:+.6f}", d.delta) : "-";
    s += fmt::format("{:<{}}  {:>10}  {:>10}  {:>10}  {}\n", d.metric, w, num(d.base),
                     num(d.candidate), delta, Status(d));
  }
  const std::vector<std::string> failed_metrics = FailedMetrics();
  if (!failed) {
    s += fmt::format("PASS: no metric dropped by more than {} ({} compared)\n", max_drop,
                     diffs.size());
  } else {
    std::string list;
    for (const MetricDiff& d : diffs) {
      if (!d.failed) continue;
      if (!list.empty()) list += ", ";
      list +=
          d.candidate ? fmt::format("{} ({:+.6f})", d.metric, d.delta) : d.metric + " (missing)";
    }
    s += fmt::format("FAIL: {} of {} metrics dropped by more than {}: {}\n", failed_metrics.size(),
                     diffs.size(), max_drop, list);
  }
  return s;
}

CompareResult Compare(const std::filesystem::path& base_dir,
                      const std::filesystem::path& candidate_dir, const CompareOptions& opt) {
  LoadRunOptions lo;
  lo.load_errors = false;
  const EvalRun base = LoadEvalRun(base_dir, lo);
  const EvalRun cand = LoadEvalRun(candidate_dir, lo);
  CompareResult r;
  r.base_name = base.result_name;
  r.candidate_name = cand.result_name;
  r.max_drop = opt.max_drop;
  if (base.name.dataset != cand.name.dataset || base.name.split != cand.name.split ||
      base.name.split_type != cand.name.split_type)
    r.notes.push_back(fmt::format("the runs are of different datasets/splits ({}-{} vs {}-{})",
                                  base.name.dataset, base.name.split, cand.name.dataset,
                                  cand.name.split));
  auto add = [&](const std::string& metric, std::optional<double> b, std::optional<double> c) {
    if (!b && !c) return;
    MetricDiff d;
    d.metric = metric;
    d.base = b;
    d.candidate = c;
    if (b && c) d.delta = *c - *b;
    // A tiny tolerance keeps a drop of exactly max_drop (up to rounding) a pass.
    d.failed = b && (!c || d.delta < -opt.max_drop - 1e-12);
    r.failed |= d.failed;
    r.diffs.push_back(std::move(d));
  };
  add("AR", base.bop19_ar, cand.bop19_ar);
  const std::vector<ErrorType> types = ErrorTypesOf(std::vector<const EvalRun*>{&base, &cand});
  auto type_value = [](const EvalRun& run, ErrorType type, auto&& get) {
    const ErrorTypeRun* t = run.Find(type);
    return t ? get(*t) : std::optional<double>();
  };
  for (ErrorType ty : types)
    add(ErrorTypeLabel(ty),
        type_value(base, ty, [](const ErrorTypeRun& t) { return std::optional(t.average_recall); }),
        type_value(cand, ty,
                   [](const ErrorTypeRun& t) { return std::optional(t.average_recall); }));
  for (ErrorType ty : types)
    add(RecallAt01dLabel(ty),
        type_value(base, ty, [](const ErrorTypeRun& t) { return t.recall_at_01d; }),
        type_value(cand, ty, [](const ErrorTypeRun& t) { return t.recall_at_01d; }));
  if (opt.per_object) {
    for (ErrorType ty : types) {
      std::set<int> objs;
      for (const EvalRun* run : {&base, &cand})
        if (const ErrorTypeRun* t = run->Find(ty))
          for (const auto& [o, v] : t->obj_ar) objs.insert(o);
      for (int o : objs) {
        auto get = [o](const ErrorTypeRun& t) {
          auto it = t.obj_ar.find(o);
          return it == t.obj_ar.end() ? std::optional<double>() : std::optional(it->second);
        };
        add(fmt::format("{} obj {}", ErrorTypeLabel(ty), o), type_value(base, ty, get),
            type_value(cand, ty, get));
      }
    }
  }
  return r;
}

}  // namespace bopeval
