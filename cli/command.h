// The spine of every bopeval subcommand: one Command interface (options registered on
// construction, Run() after parsing), the shared dataset/input options of the protocols and
// one checked parser of id lists.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eval/bop19.h"
#include "eval/eval_data.h"
#include "eval/shard_parts.h"

namespace bopeval {

class Command {
 public:
  virtual ~Command() = default;
  CLI::App* app() const { return app_; }
  bool selected() const { return app_->parsed(); }
  // Execute() with TBB limited to --threads. Bad input (InputError, std::invalid_argument)
  // prints one line "bopeval: error: ..." and returns 2; any other failure prints
  // "bopeval: internal error: ..." and returns 3.
  int Run();

 protected:
  Command(CLI::App* parent, const std::string& name, const std::string& description);
  // The work; returns the exit code (0, or 1 for a failed gate).
  virtual int Execute() = 0;
  // --threads N (0 = all cores) and --quiet/-q, into threads_ and quiet_.
  void AddThreadsAndQuiet(const std::string& quiet_help = "No progress line on stderr");
  // --shard K/N (write shard K's part for `bopeval merge`) and the hidden --merge-parts DIR
  // that `bopeval merge` replays the command with.
  void AddShardOptions();
  // The shard of --shard with its manifest: the command, its arguments as given (less --shard,
  // --threads, --quiet), the working folder and their FNV-1a; nullopt without --shard.
  std::optional<ShardRun> ShardRunOf() const;
  // --merge-parts, or nullopt.
  std::optional<std::filesystem::path> MergeParts() const;
  // The shard or merge modes accept one results CSV (each CSV has its own parts).
  void CheckOneResultsFile(size_t n) const;
  // Whether the option (registered or not) was given, also with an empty value.
  bool Given(const std::string& option) const;

  CLI::App* app_ = nullptr;
  int threads_ = 0;
  bool quiet_ = false;
  std::string shard_, merge_parts_;
};

using CommandList = std::vector<std::unique_ptr<Command>>;

// Comma-separated integers ("1,5, 8"; empty items are skipped). Throws std::invalid_argument
// "OPTION: 'a' is not an integer" for an item that is not one (or is outside int's range).
std::vector<int> ParseIdList(const std::string& text, const std::string& option);

// Which of the dataset options a subcommand offers.
struct DatasetOptionSet {
  std::string targets_flag = "--targets-filename";
  std::string targets_default = "test_targets_bop19.json";
  std::string targets_help = "Targets file in the dataset folder";
  bool symmetry = true;     // --max-sym-disc-step
  bool sym_obj_ids = true;  // --sym-obj-ids as the dataset override (ad, BOP'24)
};

// The dataset/input options as given on the command line; ids stay text until Resolve().
struct DatasetArgs {
  DatasetOptions input;
  std::optional<int> im_width, im_height;
  std::string split_type, obj_ids, sym_obj_ids;
  // The options with the ids parsed and the overrides set (checked by the protocol, before
  // any file is read: DatasetOptions::Check()).
  DatasetOptions Resolve() const;
};

// --datasets-path DIR, defaulting to $BOP_PATH (bop_toolkit's variable) when that is set;
// required unless `required` is false. Its value, given or from the environment, must be a
// folder.
CLI::Validator DatasetsPathValidator();  // an existing folder; names $BOP_PATH when it is that
template <typename PathLike>
CLI::Option* AddDatasetsPathOption(CLI::App* app, PathLike* path, bool required = true,
                                   const std::string& help = "Folder holding the BOP datasets") {
  CLI::Option* o = app->add_option("--datasets-path", *path, help + " (default: $BOP_PATH)")
                       ->envname("BOP_PATH")
                       ->check(DatasetsPathValidator());
  if (required) o->required();
  return o;
}

// --datasets-path (required, or $BOP_PATH), the targets file, --rotation-tolerance,
// --max-sym-disc-step,
// --im-width, --im-height, --split-type, --obj-ids and --sym-obj-ids, as `set` says.
void AddDatasetOptions(CLI::App* app, DatasetArgs* args, const DatasetOptionSet& set = {});

// The subcommands, each file registering its own (cli/*_command(s).cc).
void AddEvalCommands(CLI::App* app, CommandList* commands);          // eval, errors, scores
void AddPaperCommands(CLI::App* app, CommandList* commands);         // bop24, paper
void AddGtInfoCommand(CLI::App* app, CommandList* commands);         // gt-info
void AddSynthCommand(CLI::App* app, CommandList* commands);          // synth
void AddReportCommands(CLI::App* app, CommandList* commands);        // report, compare, vis
void AddRunCommand(CLI::App* app, CommandList* commands);            // run
void AddAblateCommand(CLI::App* app, CommandList* commands);         // ablate
void AddMrcNetSamplesCommand(CLI::App* app, CommandList* commands);  // mrcnet-samples
void AddMergeCommand(CLI::App* app, CommandList* commands);          // merge
void AddCheckCommand(CLI::App* app, CommandList* commands);          // check
void AddCocoCommand(CLI::App* app, CommandList* commands);           // coco

// A number for the console: at most 5 significant digits ("0.81215", "0.65"); files keep
// full precision.
std::string ConsoleNumber(double v);

// Edit distance (insertions, deletions, substitutions) between two strings.
size_t EditDistance(const std::string& a, const std::string& b);

// The candidate closest to `word` by edit distance, when it is close enough to be a typo
// (distance <= max(2, |word| / 3)); "" otherwise.
std::string ClosestMatch(const std::string& word, const std::vector<std::string>& candidates);

// Checks the subcommand name and the --long options of args against the app before CLI11
// parses them. Returns "" when they are fine, else the error message (without "bopeval:
// error: "): an unknown subcommand or option with "did you mean ...", or bop_toolkit's
// spelling of an option (--datasets_path, --result_filenames, ...) with ours.
std::string CheckArguments(CLI::App* app, const std::vector<std::string>& args);

// A multi-file command (`--results A.csv B.csv ...`): every file's input is checked first
// (ValidateResultsFiles: file names, dataset, rows), so that a bad file stops the run before
// anything is written; then `run(csv)` runs and writes each file in turn. A file that fails
// at run time leaves the files before it complete, and a note on stderr names them.
void ForEachResultsFile(const std::vector<std::string>& files, const DatasetOptions& input,
                        const std::function<void(const std::string&)>& run);

// The console summary of a BOP'19 run (AR per error type, AR, the scores file).
void PrintEvalSummary(const EvalSummary& summary);

// The bopeval program: registers every subcommand, parses the arguments (without the
// program name) and runs the selected subcommand. Returns the exit code (2 for a usage
// error).
int BopevalMain(const std::vector<std::string>& args);

// The arguments of the innermost BopevalMain call in progress (without the program name).
const std::vector<std::string>& InvocationArgs();

}  // namespace bopeval
