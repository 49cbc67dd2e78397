#include "reports/html.h"

#include <fmt/format.h>

namespace bopeval {
namespace {

constexpr const char* kCss = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 24px auto;
       max-width: 1280px; padding: 0 16px; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; padding-bottom: 3px; margin-top: 1.8em; }
h3 { font-size: 1.05em; margin: 1.2em 0 0.4em; }
p.subtitle { color: #555; margin-top: 0; }
p.timestamp { color: #777; font-size: 0.85em; }
p.note { color: #555; font-size: 0.85em; max-width: 60em; margin-top: 0.3em; }
nav ul { padding-left: 1.2em; columns: 2; max-width: 40em; }
table { border-collapse: collapse; margin: 0.4em 0; font-size: 0.9em; }
th, td { padding: 3px 10px; border-bottom: 1px solid #e4e4e4; }
th { border-bottom: 2px solid #444; text-align: right; font-weight: 600; }
th:first-child, td:first-child { text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.text { text-align: right; }
tr:last-child td { border-bottom: 2px solid #444; }
figure { margin: 0.8em 0; }
figure.plot svg { max-width: 100%; height: auto; }
figcaption { font-size: 0.85em; color: #444; }
div.gallery { display: flex; flex-wrap: wrap; gap: 16px; }
div.gallery figure { max-width: 620px; }
div.gallery img { max-width: 100%; height: auto; border: 1px solid #ccc; }
a { color: #1f77b4; }
)";

std::string Cell(const TableCell& c, int rank, const std::string& missing, int decimals,
                 double scale) {
  std::string v;
  std::string cls = "num";
  if (c.value) {
    v = EscapeHtml(FormatCellNumber(c, decimals, scale));
  } else {
    v = EscapeHtml(c.text.empty() ? missing : c.text);
    cls = c.text.empty() ? "num" : "text";
  }
  if (rank == 1) v = "<strong>" + v + "</strong>";
  if (rank == 2) v = "<u>" + v + "</u>";
  return "<td class=\"" + cls + "\">" + v + "</td>";
}

std::string FigureHtml(const HtmlFigure& f) {
  std::string s = "<figure class=\"plot\" id=\"" + EscapeHtml(f.id) + "\">\n" + f.svg + "\n";
  s += "<figcaption>" + EscapeHtml(f.title);
  for (const auto& [text, path] : f.links)
    s += " &middot; <a href=\"" + EscapeHtml(path) + "\">" + EscapeHtml(text) + "</a>";
  s += "</figcaption>\n";
  return s + "</figure>\n";
}

std::string Images(const std::vector<HtmlImage>& images) {
  std::string s = "<div class=\"gallery\">\n";
  for (const HtmlImage& im : images) {
    s += "<figure><img src=\"" + EscapeHtml(im.path) + "\" alt=\"" + EscapeHtml(im.alt) +
         "\">\n<figcaption>";
    for (size_t i = 0; i < im.caption_lines.size(); ++i)
      s += (i ? "<br>" : "") + EscapeHtml(im.caption_lines[i]);
    s += "</figcaption></figure>\n";
  }
  return s + "</div>\n";
}

}  // namespace

std::string EscapeHtml(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string HtmlTable(const Table& t, const TableFormatOptions& opt) {
  const auto [scale, decimals] = NumberFormat(t, opt, opt.html_decimals);
  const auto ranks = CellRanks(t, decimals, scale);
  std::string s = "<h3 id=\"tab-" + EscapeHtml(t.id) + "\">" +
                  EscapeHtml(t.title + (scale != 1.0 ? " (%)" : "")) + "</h3>\n";
  s += "<table>\n<thead><tr><th>" + EscapeHtml(t.label_column.text) + "</th>";
  for (const TableColumn& c : t.columns) s += "<th>" + EscapeHtml(c.text) + "</th>";
  s += "</tr></thead>\n<tbody>\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    s += "<tr><td>" + EscapeHtml(t.rows[r].label) + "</td>";
    for (size_t c = 0; c < t.columns.size(); ++c) {
      const TableCell cell = c < t.rows[r].cells.size() ? t.rows[r].cells[c] : TableCell::Missing();
      s += Cell(cell, ranks[r][c], opt.missing, decimals, scale);
    }
    s += "</tr>\n";
  }
  s += "</tbody>\n</table>\n";
  if (!t.note.empty()) s += "<p class=\"note\">" + EscapeHtml(t.note) + "</p>\n";
  return s;
}

std::string RenderHtml(const HtmlPage& page, const TableFormatOptions& opt) {
  std::string s = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  s += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  s += "<title>" + EscapeHtml(page.title) + "</title>\n<style>" + kCss + "</style>\n</head>\n";
  s += "<body>\n<h1>" + EscapeHtml(page.title) + "</h1>\n";
  if (!page.subtitle.empty()) s += "<p class=\"subtitle\">" + EscapeHtml(page.subtitle) + "</p>\n";
  if (!page.timestamp.empty())
    s += "<p class=\"timestamp\">" + EscapeHtml(page.timestamp) + "</p>\n";
  s += "<nav><ul>\n";
  for (const HtmlSection& sec : page.sections)
    s += "<li><a href=\"#" + EscapeHtml(sec.id) + "\">" + EscapeHtml(sec.title) + "</a></li>\n";
  s += "</ul></nav>\n";
  for (const HtmlSection& sec : page.sections) {
    s += "<section id=\"" + EscapeHtml(sec.id) + "\">\n<h2>" + EscapeHtml(sec.title) + "</h2>\n";
    for (const HtmlBlock& b : sec.blocks) {
      switch (b.kind) {
        case HtmlBlock::Kind::kParagraph:
          s += "<p class=\"note\">" + EscapeHtml(b.text) + "</p>\n";
          break;
        case HtmlBlock::Kind::kTable:
          s += HtmlTable(b.table, opt);
          break;
        case HtmlBlock::Kind::kFigure:
          s += FigureHtml(b.figure);
          break;
        case HtmlBlock::Kind::kImages:
          s += Images(b.images);
          break;
      }
    }
    s += "</section>\n";
  }
  return s + "</body>\n</html>\n";
}

}  // namespace bopeval
