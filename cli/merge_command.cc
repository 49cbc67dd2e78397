// `bopeval merge PARTS`: the outputs of a sharded run (`--shard K/N` of run, eval, errors,
// bop24 or paper) from its parts folder, byte for byte those of the unsharded run. The parts
// are checked (eval/shard_parts.h: all N present, their files as listed, one run, the same
// input file, the run's units, the run's records) and the command is replayed from the
// manifest — same arguments, same working folder — with its results taken from the parts
// instead of computed. The outputs go where the merge's own command line says (--out, by
// default beside the parts folder), never where the manifest says, and no plugin of the
// manifest is loaded.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"
#include "core/input_error.h"
#include "eval/shard_parts.h"

namespace bopeval {
namespace {

// `args` (the manifest's command line) without the options that choose what the merge runs
// or where it writes — those come from the merge's own command line — or that the merge sets.
std::vector<std::string> ReplayArgs(const std::vector<std::string>& args, bool* eval) {
  const std::vector<std::string> with_value = {"--out",   "--eval-out", "--plugin",
                                               "--shard", "--threads",  "--merge-parts"};
  std::vector<std::string> out;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    bool drop = a == "--quiet" || a == "-q";
    for (const std::string& o : with_value) {
      if (a == o) {
        drop = true;
        ++i;  // and its value
        break;
      }
      if (a.rfind(o + "=", 0) == 0) drop = true;
    }
    if (a == "--eval") *eval = true;
    if (!drop) out.push_back(a);
  }
  return out;
}

class MergeCommand : public Command {
 public:
  explicit MergeCommand(CLI::App* parent)
      : Command(parent, "merge",
                "Merge the parts of a sharded run (--shard K/N) into the unsharded outputs") {
    app_->add_option("parts", parts_,
                     "Parts folder: <out>/<result_name>.parts (eval, errors, bop24, paper) or "
                     "<out.csv>.parts (run), holding K-of-N folders")
        ->required();
    app_->add_option("--out", out_,
                     "Output as the command's --out (default: where the parts folder lies: its "
                     "parent folder, or for run the CSV the parts folder is named after)");
    app_->add_option("--eval-out", eval_out_,
                     "run --eval: the output folder of the evaluation (default: eval)");
    AddThreadsAndQuiet();
  }

 private:
  int Execute() override {
    namespace fs = std::filesystem;
    fs::path parts = fs::absolute(parts_).lexically_normal();
    if (parts.filename().empty()) parts = parts.parent_path();  // a trailing '/'
    const PartSet set = LoadPartSet(parts);                     // the manifests' fields checked
    const Json& m = set.manifests.front();
    const std::string file = set.ManifestFile(0);
    const std::string command = m["command"].get<std::string>();
    const std::string cwd = m["cwd"].get<std::string>();
    const std::vector<std::string> known = {"run", "eval", "errors", "bop24", "paper"};
    if (std::find(known.begin(), known.end(), command) == known.end())
      throw InputError(file, 0, "command",
                       fmt::format("'{}' is not a shardable command (run, eval, errors, bop24, "
                                   "paper)",
                                   command));
    // Where the merge writes: its own --out, else where the parts folder is. Never the
    // manifest's --out (a data file does not choose output places), nor its plugins (the
    // merge runs no runner).
    fs::path out;
    if (!out_.empty()) {
      out = fs::absolute(out_);
    } else if (command == "run") {
      const std::string name = parts.filename().string();
      if (name.size() <= 6 || name.compare(name.size() - 6, 6, ".parts") != 0)
        throw InputError(parts.string(), 0, "",
                         "a run's parts folder is named OUT.csv.parts; give --out OUT.csv");
      out = parts.parent_path() / name.substr(0, name.size() - 6);
    } else {
      out = parts.parent_path();
    }
    bool eval = false;
    std::vector<std::string> args = ReplayArgs(m["args"].get<std::vector<std::string>>(), &eval);
    args.push_back("--out");
    args.push_back(out.string());
    if (command == "run" && eval) {
      args.push_back("--eval-out");
      args.push_back(fs::absolute(eval_out_.empty() ? "eval" : eval_out_).string());
    } else if (!eval_out_.empty()) {
      throw std::invalid_argument("--eval-out: only for the merge of a `run --eval`");
    }
    args.push_back("--merge-parts");
    args.push_back(parts.string());
    if (quiet_) args.push_back("--quiet");
    if (threads_ > 0) args.push_back(fmt::format("--threads={}", threads_));
    if (!fs::is_directory(cwd))
      throw InputError(file, 0, "cwd",
                       fmt::format("the shards' working folder {} is not here", cwd));
    fs::current_path(cwd);  // the arguments' relative paths are the shards'
    if (!quiet_)
      std::fprintf(stderr, "merge: %zu parts of `bopeval %s`\n", set.parts.size(), command.c_str());
    return BopevalMain(args);
  }

  std::string parts_, out_, eval_out_;
};

}  // namespace

void AddMergeCommand(CLI::App* app, CommandList* commands) {
  commands->push_back(std::make_unique<MergeCommand>(app));
}

}  // namespace bopeval
