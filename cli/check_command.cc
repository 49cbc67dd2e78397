// `bopeval check RESULTS.csv|json... [--dataset NAME]`: every problem of a results file listed
// as FILE:LINE: field 'F': what, without a dataset folder (dataset/results_check.h for the
// pose CSVs, dataset/coco.h for BOP's COCO files); the dataset's object and scene ids come from
// bop_toolkit's table when its name is known.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"
#include "dataset/coco.h"
#include "dataset/dataset_params.h"
#include "dataset/results_check.h"

namespace bopeval {
namespace {

class CheckCommand : public Command {
 public:
  explicit CheckCommand(CLI::App* parent)
      : Command(parent, "check",
                "List every problem of results files (format, ids, rotations, times, "
                "duplicates); no dataset folder needed; exit 2 if any") {
    app_->add_option("results", files_,
                     "Results files: METHOD_DATASET-SPLIT.csv (6D poses) or .json (BOP's COCO "
                     "detections / segmentations)")
        ->required()
        ->check(CLI::ExistingFile);
    app_->add_option("--dataset", dataset_,
                     "Dataset whose object and scene ids to check against (default: the file "
                     "name's)");
    app_->add_option("--obj-ids", obj_ids_,
                     "Comma-separated object ids (replaces the dataset table's; required for "
                     "the ids check of a dataset not in the table)");
    app_->add_option("--rotation-tolerance", csv_.rotation_tolerance,
                     "Max |R^T R - I| element accepted as a rotation")
        ->capture_default_str();
    app_->add_option("--ann-type", ann_type_,
                     "COCO files: bbox (a bbox in every element), segm (a segmentation in every "
                     "element) or any")
        ->capture_default_str()
        ->check(CLI::IsMember({"any", "bbox", "segm"}));
    app_->add_flag("--quiet,-q", quiet_, "Print the problems only (no OK lines or notes)");
  }

 private:
  int Execute() override {
    csv_.Check();
    const std::vector<int> obj_ids = ParseIdList(obj_ids_, "--obj-ids");
    long total = 0;
    for (const std::string& file : files_) {
      ResultsCheckOptions o;
      o.csv = csv_;
      std::string dataset = dataset_, split, split_type;
      try {
        const ResultFileName name = ParseResultFileName(file);
        if (dataset.empty()) dataset = name.dataset;
        split = name.split;
        split_type = name.split_type;
      } catch (const InputError&) {
        // Listed by the check itself.
      }
      o.dataset = dataset;
      std::vector<std::string> notes;
      if (!dataset.empty()) {
        try {
          const DatasetParams p =
              GetDatasetParams(dataset, split.empty() ? "test" : split, split_type, {});
          if (p.known) {
            o.obj_ids = p.obj_ids;
            if (!split.empty()) o.scene_ids = p.scene_ids;
          }
        } catch (const std::invalid_argument&) {
        }
        if (!o.obj_ids && obj_ids.empty())
          notes.push_back(
              fmt::format("dataset '{}' is not in bop_toolkit's table: object ids "
                          "not checked (give --obj-ids)",
                          dataset));
      }
      if (!obj_ids.empty()) o.obj_ids = obj_ids;
      const ResultsCheckReport r = IsJson(file) ? CheckCoco(file, o) : CheckResultsCsvFile(file, o);
      for (const InputError& e : r.problems) std::printf("%s\n", e.what());
      notes.insert(notes.end(), r.notes.begin(), r.notes.end());
      if (!quiet_) {
        for (const std::string& n : notes) std::printf("%s: note: %s\n", file.c_str(), n.c_str());
        if (r.problems.empty())
          std::printf("%s: OK: %ld estimates, %ld images\n", file.c_str(), r.estimates, r.images);
        else
          std::printf("%s: %zu problem%s in %ld rows (%ld rows fine)\n", file.c_str(),
                      r.problems.size(), r.problems.size() == 1 ? "" : "s", r.rows, r.estimates);
      }
      total += static_cast<long>(r.problems.size());
    }
    return total ? 2 : 0;
  }

  static bool IsJson(const std::string& file) {
    return file.size() >= 5 && file.compare(file.size() - 5, 5, ".json") == 0;
  }

  // A COCO results file: the file name, then every problem of CheckCocoResults.
  ResultsCheckReport CheckCoco(const std::string& file, const ResultsCheckOptions& o) const {
    ResultsCheckReport r;
    CheckResultFileName(file, o.dataset, &r.problems);
    const CocoAnnType type = ann_type_ == "any" ? CocoAnnType::kAny : ParseCocoAnnType(ann_type_);
    const std::vector<CocoProblem> problems =
        CheckCocoResults(file, o.obj_ids ? *o.obj_ids : std::vector<int>{}, type);
    for (const CocoProblem& p : problems)
      r.problems.emplace_back(file, p.line, p.Pointer(), p.message);
    if (problems.empty()) {
      const std::vector<CocoResult> results =
          LoadCocoResults(file, o.obj_ids ? *o.obj_ids : std::vector<int>{}, type);
      std::set<std::pair<int, int>> images;
      for (const CocoResult& c : results) images.insert({c.scene_id, c.image_id});
      r.rows = r.estimates = static_cast<long>(results.size());
      r.images = static_cast<long>(images.size());
    }
    return r;
  }

  std::vector<std::string> files_;
  std::string dataset_, obj_ids_, ann_type_ = "any";
  CsvOptions csv_;
};

}  // namespace

void AddCheckCommand(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<CheckCommand>(app));
}

}  // namespace bopeval
