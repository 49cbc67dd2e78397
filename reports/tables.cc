#include "reports/tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace bopeval {
namespace {

// Key of a value at the printed precision (equal keys print equally).
std::optional<long long> RoundedKey(const TableCell& c, int decimals) {
  if (!c.value || !std::isfinite(*c.value)) return std::nullopt;
  if (c.integer) return std::llround(*c.value);
  return std::llround(*c.value * std::pow(10.0, decimals));
}

void RankGroup(const std::vector<std::pair<TableCell, int*>>& cells, Better better, int decimals) {
  if (better == Better::kNone) return;
  std::set<long long> distinct;
  for (const auto& [c, r] : cells)
    if (auto k = RoundedKey(c, decimals)) distinct.insert(*k);
  if (distinct.size() < 2) return;
  std::vector<long long> order(distinct.begin(), distinct.end());
  if (better == Better::kHigher) std::reverse(order.begin(), order.end());
  for (const auto& [c, r] : cells) {
    const auto k = RoundedKey(c, decimals);
    if (!k) continue;
    if (*k == order[0]) *r = 1;
    if (*k == order[1]) *r = 2;
  }
}

std::string Mathrm(const std::string& s) { return "\\mathrm{" + s + "}"; }

// "AR_VSD" -> $\mathrm{AR}_{\mathrm{VSD}}$; other labels escaped.
std::string LatexLabel(const std::string& label) {
  if (label.rfind("AR_", 0) == 0) return "$" + Mathrm("AR") + "_{" + Mathrm(label.substr(3)) + "}$";
  return EscapeLatex(label);
}

TableColumn Col(const std::string& text) { return {text, LatexLabel(text)}; }

bool IsBop19Type(ErrorType t) {
  return t == ErrorType::kVsd || t == ErrorType::kMssd || t == ErrorType::kMspd;
}

Table Bop19Table(const std::vector<EvalRun>& runs, const std::vector<std::string>& labels,
                 const std::vector<ErrorType>& types) {
  Table t;
  t.id = "bop19";
  t.title = "BOP'19 average recalls";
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
    t.rows.push_back(std::move(row));
  }
  t.note = "AR is the mean of AR_VSD, AR_MSSD and AR_MSPD (scores_bop19.json).";
  return t;
}

Table OtherTypesTable(const std::vector<EvalRun>& runs, const std::vector<std::string>& labels,
                      const std::vector<ErrorType>& types) {
  Table t;
  t.id = "other_errors";
  t.title = "Average recalls of the other error types";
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

// Rows = objects or scenes, columns = methods.
Table PerKeyTable(const std::vector<EvalRun>& runs, const std::vector<std::string>& labels,
                  ErrorType type, bool objects) {
  Table t;
  t.id = (objects ? "obj_" : "scene_") + ErrorTypeName(type);
  t.title = std::string("Per-") + (objects ? "object " : "scene ") + ErrorTypeLabel(type);
  t.label_column = {objects ? "Object" : "Scene", objects ? "Object" : "Scene"};
  t.rank_axis = RankAxis::kRows;
  for (const std::string& l : labels) t.columns.push_back({l, EscapeLatex(l)});
  std::set<int> keys;
  for (const EvalRun& r : runs)
    if (const ErrorTypeRun* e = r.Find(type))
      for (const auto& [k, v] : objects ? e->obj_ar : e->scene_ar) keys.insert(k);
  for (int k : keys) {
    TableRow row{fmt::format("{} {}", objects ? "obj" : "scene", k), {}, Better::kHigher};
    for (const EvalRun& r : runs) {
      const ErrorTypeRun* e = r.Find(type);
      if (!e) {
        row.cells.push_back(TableCell::Missing());
        continue;
      }
      const auto& ar = objects ? e->obj_ar : e->scene_ar;
      const auto& targets = objects ? e->obj_targets : e->scene_targets;
      auto f = ar.find(k);
      // Without targets the recall is 0 by convention: shown as missing.
      const bool no_targets = !targets.empty() && targets.count(k) == 0;
      row.cells.push_back(f == ar.end() || no_targets ? TableCell::Missing()
                                                      : TableCell::Number(f->second));
    }
    // Left out when no run has a target there (e.g. scenes of the split without targets).
    bool any = false;
    for (const TableCell& c : row.cells) any |= c.value.has_value();
    if (any) t.rows.push_back(std::move(row));
  }
  t.note = std::string("Mean ") + (objects ? "obj_recalls" : "scene_recalls") +
           " over every threshold setting of the type; '-' where the " +
           (objects ? "object" : "scene") + " has no target (rows without any are left out).";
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
    for (const ExtraScoreFile& x : r.extra_files) AddUnique(&files, x.file_name);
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

std::vector<std::vector<int>> CellRanks(const Table& t, int decimals) {
  std::vector<std::vector<int>> ranks(t.rows.size(), std::vector<int>(t.columns.size(), 0));
  if (t.rank_axis == RankAxis::kColumns) {
    for (size_t c = 0; c < t.columns.size(); ++c) {
      std::vector<std::pair<TableCell, int*>> cells;
      for (size_t r = 0; r < t.rows.size(); ++r)
        if (c < t.rows[r].cells.size()) cells.emplace_back(t.rows[r].cells[c], &ranks[r][c]);
      RankGroup(cells, c < t.column_better.size() ? t.column_better[c] : Better::kNone, decimals);
    }
  } else if (t.rank_axis == RankAxis::kRows) {
    for (size_t r = 0; r < t.rows.size(); ++r) {
      std::vector<std::pair<TableCell, int*>> cells;
      for (size_t c = 0; c < t.rows[r].cells.size() && c < t.columns.size(); ++c)
        cells.emplace_back(t.rows[r].cells[c], &ranks[r][c]);
      RankGroup(cells, t.rows[r].better, decimals);
    }
  }
  return ranks;
}

std::string FormatCellNumber(const TableCell& c, int decimals) {
  if (!c.value) return "";
  const double v = *c.value;
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (c.integer) return fmt::format("{}", std::llround(v));
  return fmt::format("{:.{}f}", v, decimals);
}

std::string EscapeLatex(const std::string& s) {
  std::string o;
  for (char c : s) {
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
  const auto ranks = CellRanks(t, opt.markdown_decimals);
  std::string s = "### " + EscapeMarkdown(t.title) + "\n\n";
  s += "| " + EscapeMarkdown(t.label_column.text);
  for (const TableColumn& c : t.columns) s += " | " + EscapeMarkdown(c.text);
  s += " |\n| :---";
  for (size_t c = 0; c < t.columns.size(); ++c) s += " | ---:";
  s += " |\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    s += "| " + EscapeMarkdown(t.rows[r].label);
    s += JoinCells(t, t.rows[r], ranks[r], " | ", [&](const TableCell& c, int rank) {
      std::string v = c.value ? FormatCellNumber(c, opt.markdown_decimals)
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

std::string PlainTextTable(const Table& t, int decimals, const std::string& missing) {
  std::vector<std::vector<std::string>> grid;
  std::vector<std::string> head{t.label_column.text};
  for (const TableColumn& c : t.columns) head.push_back(c.text);
  grid.push_back(head);
  for (const TableRow& r : t.rows) {
    std::vector<std::string> line{r.label};
    for (size_t c = 0; c < t.columns.size(); ++c) {
      const TableCell cell = c < r.cells.size() ? r.cells[c] : TableCell::Missing();
      line.push_back(cell.value ? FormatCellNumber(cell, decimals)
                                : (cell.text.empty() ? missing : cell.text));
    }
    grid.push_back(line);
  }
  std::vector<size_t> width(head.size(), 0);
  for (const auto& line : grid)
    for (size_t c = 0; c < line.size(); ++c) width[c] = std::max(width[c], line[c].size());
  std::string s = t.title + "\n";
  for (const auto& line : grid) {
    std::string l = fmt::format("  {:<{}}", line[0], width[0]);
    for (size_t c = 1; c < line.size(); ++c) l += fmt::format("  {:>{}}", line[c], width[c]);
    while (!l.empty() && l.back() == ' ') l.pop_back();
    s += l + "\n";
  }
  return s;
}

std::string LatexTable(const Table& t, const TableFormatOptions& opt) {
  const auto ranks = CellRanks(t, opt.latex_decimals);
  const bool wide = t.columns.size() > 8;
  std::string s = "\\begin{table}[htbp]\n  \\centering\n";
  s += "  \\caption{" + EscapeLatex(t.title) + (t.note.empty() ? "" : ". " + EscapeLatex(t.note)) +
       "}\n";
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
      std::string v = c.value ? FormatCellNumber(c, opt.latex_decimals)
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

std::vector<std::string> MethodLabels(const std::vector<EvalRun>& runs) {
  std::map<std::string, int> count;
  for (const EvalRun& r : runs) ++count[r.result_name];
  std::vector<std::string> out;
  std::map<std::string, int> seen;
  for (const EvalRun& r : runs) {
    std::string l = r.result_name;
    if (count[r.result_name] > 1) {
      const std::string parent = r.dir.parent_path().filename().string();
      l += " (" + (parent.empty() ? std::to_string(seen[r.result_name] + 1) : parent) + ")";
    }
    ++seen[r.result_name];
    out.push_back(l);
  }
  // Still equal (same parent folder names): number them.
  std::map<std::string, int> dup;
  for (const std::string& l : out) ++dup[l];
  std::map<std::string, int> k;
  for (std::string& l : out)
    if (dup[l] > 1) l += " #" + std::to_string(++k[l]);
  return out;
}

std::vector<Table> BuildTables(const std::vector<EvalRun>& runs) {
  const std::vector<std::string> labels = MethodLabels(runs);
  const std::vector<ErrorType> types = ErrorTypesOf(runs);
  std::vector<Table> out;
  auto add = [&](Table t) {
    if (!t.rows.empty() && !t.columns.empty()) out.push_back(std::move(t));
  };
  add(Bop19Table(runs, labels, types));
  add(OtherTypesTable(runs, labels, types));
  add(CountsTable(runs, labels, types));
  for (ErrorType ty : types) add(PerKeyTable(runs, labels, ty, true));
  for (ErrorType ty : types) add(PerKeyTable(runs, labels, ty, false));
  for (Table& t : ExtraTables(runs, labels)) add(std::move(t));
  add(MetadataTable(runs, labels));
  return out;
}

}  // namespace bopeval
