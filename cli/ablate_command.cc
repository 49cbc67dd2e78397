#include "cli/ablate_command.h"

#include <fmt/format.h>

#include <cstdio>

#include "ablation/ablation.h"
#include "cli/cli_util.h"
#include "dataset/json_io.h"

namespace bopeval {

CLI::App* AddAblateCommand(CLI::App* app, AblateCommandArgs* a) {
  CLI::App* cmd = app->add_subcommand(
      "ablate", "Run, score and report the variants of an ablation config side by side");
  cmd->add_option("config", a->config, "Ablation config JSON (data_specs/ablation.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Output folder (results/, eval/, report/)")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->capture_default_str();
  cmd->add_flag("--quiet,-q", a->quiet, "No progress lines on stderr");
  cmd->add_flag("--no-timestamp", a->no_timestamp,
                "Leave the \"Generated ...\" line out of the report (byte-identical reruns)");
  cmd->add_option("--format", a->formats, "Report formats: html,md,tex,json")
      ->capture_default_str();
  return cmd;
}

namespace {

std::string Cell(const Json& j, const std::string& key) {
  return j.contains(key) ? fmt::format("{:.4f}", j[key].get<double>()) : std::string("-");
}

int RunImpl(const AblateCommandArgs& a) {
  const auto limit = LimitThreads(a.threads);
  const AblationConfig config = LoadAblationConfig(a.config);
  AblationOptions o;
  o.out_dir = a.out;
  o.threads = a.threads;
  o.quiet = a.quiet;
  o.no_timestamp = a.no_timestamp;
  o.report.formats = ParseReportFormats(a.formats);
  const AblationResult r = RunAblation(config, o);
  std::printf("%-24s %8s %8s %8s %8s\n", "variant", "AR_VSD", "AR_MSSD", "AR_MSPD", "AR");
  for (const AblationVariantResult& v : r.variants) {
    const Json j = v.eval.Bop19Json();
    std::printf(
        "%-24s %8s %8s %8s %8s\n", v.name.c_str(), Cell(j, "bop19_average_recall_vsd").c_str(),
        Cell(j, "bop19_average_recall_mssd").c_str(), Cell(j, "bop19_average_recall_mspd").c_str(),
        Cell(j, "bop19_average_recall").c_str());
  }
  std::printf("  -> %s\n", (o.out_dir / "report").c_str());
  return 0;
}

}  // namespace

int RunAblateCommand(const AblateCommandArgs& a) {
  return GuardedRun([&] { return RunImpl(a); });
}

}  // namespace bopeval
