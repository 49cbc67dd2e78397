// `bopeval report` and `bopeval compare` (reports/): registered on the main CLI11 app.
//
//   bopeval report EVAL_DIR... [--out DIR] [--format html,md,tex,json] [--overlays N]
//                  [--datasets-path D] [--results CSV...] [--plots png,pdf,svg] [--no-timestamp]
//   bopeval compare BASE_DIR CAND_DIR [--max-drop 0.005] [--per-object]
//
// Exit codes: report 0 = written, 2 = bad input; compare 0 = no metric dropped by more than
// --max-drop, 1 = some did (the printed table names them), 2 = bad input. Bad input prints
// one line naming the file; 3 = internal error.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>

namespace bopeval {

struct ReportCommands;

// Adds the two subcommands to app; keep the returned object alive until RunReportCommands.
std::shared_ptr<ReportCommands> AddReportCommands(CLI::App* app);

// After app.parse: the exit code when `report` or `compare` was given, nullopt otherwise.
std::optional<int> RunReportCommands(const ReportCommands& commands);

}  // namespace bopeval
