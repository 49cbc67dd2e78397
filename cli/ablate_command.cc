// `bopeval ablate`: runs every variant of an ablation config (ablation/ablation.h,
// data_specs/ablation.md), scores each with the BOP'19 protocol and writes one report with
// the variants side by side: DIR/results/<variant>_<dataset>-<split>.csv,
// DIR/eval/<variant>_<dataset>-<split>/ and DIR/report/. Prints one line per variant
// (AR_VSD, AR_MSSD, AR_MSPD, AR) and the report folder.
#include <fmt/format.h>

#include <cstdio>
#include <string>

#include "ablation/ablation.h"
#include "cli/command.h"
#include "dataset/json_io.h"

namespace bopeval {
namespace {

std::string Cell(const Json& j, const std::string& key) {
  return j.contains(key) ? fmt::format("{:.4f}", j[key].get<double>()) : std::string("-");
}

struct AblateArgs {
  std::string config;
  std::string out = "ablation";
  bool no_timestamp = false;
  std::string formats = "html,md,tex,json";
  int train_jobs = 1;
};

class AblateCommand : public Command {
 public:
  explicit AblateCommand(CLI::App* parent)
      : Command(parent, "ablate",
                "Run, score and report the variants of an ablation config side by side") {
    app_->add_option("config", a_.config, "Ablation config JSON (data_specs/ablation.md)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--out", a_.out, "Output folder (results/, eval/, report/)")
        ->capture_default_str();
    AddThreadsAndQuiet("No progress lines on stderr");
    app_->add_flag("--no-timestamp", a_.no_timestamp,
                   "Leave the \"Generated ...\" line out of the report (byte-identical reruns)");
    app_->add_option("--format", a_.formats, "Report formats: html,md,tex,json")
        ->capture_default_str();
    app_->add_option("--train-jobs", a_.train_jobs,
                     "Trainings side by side (each with the config's training threads)")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
  }

 private:
  int Execute() override {
    const AblationConfig config = LoadAblationConfig(a_.config);
    AblationOptions o;
    o.out_dir = a_.out;
    o.threads = threads_;
    o.quiet = quiet_;
    o.no_timestamp = a_.no_timestamp;
    o.train_jobs = a_.train_jobs;
    o.report.formats = ParseReportFormats(a_.formats);
    const AblationResult r = RunAblation(config, o);
    std::printf("%-24s %8s %8s %8s %8s\n", "variant", "AR_VSD", "AR_MSSD", "AR_MSPD", "AR");
    for (const AblationVariantResult& v : r.variants) {
      const Json j = v.eval.Bop19Json();
      std::printf(
          "%-24s %8s %8s %8s %8s\n", v.name.c_str(), Cell(j, "bop19_average_recall_vsd").c_str(),
          Cell(j, "bop19_average_recall_mssd").c_str(),
          Cell(j, "bop19_average_recall_mspd").c_str(), Cell(j, "bop19_average_recall").c_str());
    }
    std::printf("  -> %s\n", (o.out_dir / "report").c_str());
    return 0;
  }

  AblateArgs a_;
};

}  // namespace

void AddAblateCommand(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<AblateCommand>(app));
}

}  // namespace bopeval
