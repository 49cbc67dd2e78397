// The errors stage (bop_toolkit's eval_calc_errors.py, spec §4).
#pragma once

#include "eval/error_records.h"
#include "eval/eval_data.h"

namespace bopeval {

class Renderer;

struct ErrorsOptions {
  // -1: top inst_count estimates per target (BOP'19); 0: all; k > 0: top k.
  int n_top = -1;
  // VSD (only used for ErrorType::kVsd).
  std::vector<double> vsd_taus = Bop19Fractions();
  bool vsd_normalized_by_diameter = true;
  std::optional<double> vsd_delta;     // default: the dataset's delta
  const Renderer* renderer = nullptr;  // required for VSD
  // bop_toolkit's precheck: mssd, ad, add and adi are +inf when ||t_e - t_g|| >= diameter.
  // false computes them anyway (the paper metrics' VOCap AUC runs up to 10 cm).
  bool precheck = true;
  bool quiet = false;
};

// One estimate to evaluate: the target (scene, image, object), the row in
// results.estimates and its est_id (position among the rows of that target).
struct ErrorJob {
  int scene_id = 0, im_id = 0, obj_id = 0;
  int est_index = 0;
  int est_id = 0;
};

// The estimates bop_toolkit evaluates, in its processing order: scenes and
// images in target order, objects in target order, per target the top
// n_top (-1: inst_count, 0: all) by stable descending score.
std::vector<ErrorJob> ListErrorJobs(const DatasetData& data, const ResultsData& results, int n_top);

// Computes the errors of the top estimates of every target against every GT
// instance of the same object in the image. Runs in parallel; the result
// does not depend on the number of threads.
ErrorSet ComputeErrors(const DatasetData& data, const ResultsData& results, ErrorType type,
                       const ErrorsOptions& opt = {});

// Writes errors_<scene>.json files under eval_dir/<result_name>/<signature>/
// (ten folders for VSD, one per tau). Returns the folders written.
std::vector<std::filesystem::path> WriteErrorSet(const ErrorSet& set,
                                                 const std::filesystem::path& result_dir,
                                                 const ErrorsOptions& opt, double vsd_delta);

}  // namespace bopeval
