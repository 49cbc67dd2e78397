// `bopeval gt-info`: scene_gt_info.json, mask/ and mask_visib/ of a dataset
// split from its GT poses and test depth (bop_toolkit's calc_gt_info.py and
// calc_gt_masks.py).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

namespace bopeval {

struct GtInfoCommand;

// Registers the subcommand; the returned object holds its options.
std::shared_ptr<GtInfoCommand> AddGtInfoCommand(CLI::App& app);
// Runs it if it was selected; returns the exit code, or -1 if not selected.
int RunGtInfoCommand(const GtInfoCommand& cmd);

}  // namespace bopeval
