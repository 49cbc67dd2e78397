#include "cli/command.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "core/input_error.h"
#include "core/progress.h"
#include "core/shard.h"
#include "symmetry/symmetry.h"

namespace bopeval {
namespace {

const char* Nl() { return ProgressLineOpen() ? "\n" : ""; }

std::vector<std::string>& CurrentArgs() {
  static std::vector<std::string> args;
  return args;
}

// `args` without the options named (each "--name VALUE" or "--name=VALUE"; flags: "--name").
std::vector<std::string> WithoutOptions(const std::vector<std::string>& args,
                                        const std::vector<std::string>& with_value,
                                        const std::vector<std::string>& flags) {
  std::vector<std::string> out;
  for (size_t i = 0; i < args.size(); ++i) {
    bool drop = false;
    for (const std::string& o : with_value) {
      if (args[i] == o) {
        drop = true;
        ++i;  // and its value
      } else if (args[i].rfind(o + "=", 0) == 0) {
        drop = true;
      }
      if (drop) break;
    }
    for (const std::string& f : flags) drop = drop || args[i] == f;
    if (!drop) out.push_back(args[i]);
  }
  return out;
}

}  // namespace

Command::Command(CLI::App* parent, const std::string& name, const std::string& description)
    : app_(parent->add_subcommand(name, description)) {}

void Command::AddThreadsAndQuiet(const std::string& quiet_help) {
  app_->add_option("--threads", threads_, "Worker threads (0 = all cores)")->capture_default_str();
  app_->add_flag("--quiet,-q", quiet_, quiet_help);
}

void Command::AddShardOptions() {
  app_->add_option("--shard", shard_,
                   "K/N: compute shard K (0-based) of N and write its part (merge the parts "
                   "with `bopeval merge`)");
  app_->add_option("--merge-parts", merge_parts_,
                   "Take the results from the parts folder of a sharded run (`bopeval merge` "
                   "sets it)")
      ->group("");  // hidden
}

bool Command::Given(const std::string& option) const {
  const CLI::Option* o = app_->get_option_no_throw(option);
  return o && o->count() > 0;
}

std::optional<ShardRun> Command::ShardRunOf() const {
  // Given empty (`--shard ''`) is an error (ParseShard), not an unsharded run.
  if (shard_.empty() && !Given("--shard")) return std::nullopt;
  ShardRun r;
  r.shard = ParseShard(shard_);
  if (!merge_parts_.empty()) throw std::invalid_argument("--shard: not with --merge-parts");
  const std::vector<std::string> args = WithoutOptions(
      InvocationArgs(), {"--shard", "--threads", "--merge-parts"}, {"--quiet", "-q"});
  const std::string cwd = std::filesystem::current_path().string();
  std::uint64_t h = Fnv1a64(cwd);
  for (const std::string& a : args) h = Fnv1a64(a + '\0', h);
  r.manifest["command"] = app_->get_name();
  r.manifest["args"] = args;
  r.manifest["cwd"] = cwd;
  r.manifest["fingerprint"] = Fnv1a64Hex(h);
  return r;
}

std::optional<std::filesystem::path> Command::MergeParts() const {
  if (merge_parts_.empty()) {
    if (Given("--merge-parts"))
      throw std::invalid_argument("--merge-parts: empty (the parts folder of a sharded run)");
    return std::nullopt;
  }
  return std::filesystem::path(merge_parts_);
}

void Command::CheckOneResultsFile(size_t n) const {
  if (n != 1 && (Given("--shard") || Given("--merge-parts")))
    throw std::invalid_argument(fmt::format(
        "--shard: takes one --results file (got {}); shard each result file on its own", n));
}

const std::vector<std::string>& InvocationArgs() { return CurrentArgs(); }

int Command::Run() {
  std::unique_ptr<tbb::global_control> limit;
  if (threads_ > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  threads_);
  try {
    return Execute();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%sbopeval: error: %s\n", Nl(), e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%sbopeval: error: %s\n", Nl(), e.what());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // An output folder that cannot be made or written (a file in the way, no permission, a
    // full disk): the user's to fix, so exit 2 with the path, not an internal error.
    std::fprintf(stderr, "%sbopeval: error: %s: %s\n", Nl(), e.path1().c_str(),
                 e.code().message().c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%sbopeval: internal error: %s\n", Nl(), e.what());
    return 3;
  }
}

std::vector<int> ParseIdList(const std::string& text, const std::string& option) {
  std::vector<int> ids;
  size_t p = 0;
  while (p <= text.size()) {
    const size_t c = text.find(',', p);
    std::string tok = text.substr(p, c == std::string::npos ? std::string::npos : c - p);
    const size_t b = tok.find_first_not_of(" \t");
    tok =
        b == std::string::npos ? std::string() : tok.substr(b, tok.find_last_not_of(" \t") - b + 1);
    if (!tok.empty()) {
      errno = 0;
      char* end = nullptr;
      const long v = std::strtol(tok.c_str(), &end, 10);
      if (end != tok.c_str() + tok.size() || errno == ERANGE || v < INT_MIN || v > INT_MAX)
        throw std::invalid_argument(fmt::format("{}: '{}' is not an integer", option, tok));
      ids.push_back(static_cast<int>(v));
    }
    if (c == std::string::npos) break;
    p = c + 1;
  }
  return ids;
}

DatasetOptions DatasetArgs::Resolve() const {
  DatasetOptions o = input;
  o.overrides.im_width = im_width;
  o.overrides.im_height = im_height;
  if (!split_type.empty()) o.overrides.split_type = split_type;
  if (!obj_ids.empty()) o.overrides.obj_ids = ParseIdList(obj_ids, "--obj-ids");
  if (!sym_obj_ids.empty())
    o.overrides.symmetric_obj_ids = ParseIdList(sym_obj_ids, "--sym-obj-ids");
  if (const std::string p = SymmetryStepProblem(o.symmetry.max_sym_disc_step); !p.empty())
    throw std::invalid_argument("--max-sym-disc-step: " + p);
  return o;
}

void AddDatasetOptions(CLI::App* app, DatasetArgs* a, const DatasetOptionSet& set) {
  AddDatasetsPathOption(app, &a->input.datasets_path);
  a->input.targets_filename = set.targets_default;
  app->add_option(set.targets_flag, a->input.targets_filename, set.targets_help)
      ->capture_default_str();
  app->add_option("--rotation-tolerance", a->input.csv.rotation_tolerance,
                  "Max |R^T R - I| element accepted as a rotation")
      ->capture_default_str();
  if (set.symmetry)
    app->add_option("--max-sym-disc-step", a->input.symmetry.max_sym_disc_step,
                    "Discretisation step of continuous symmetries (rad)")
        ->capture_default_str();
  app->add_option("--im-width", a->im_width, "Image width override (unknown datasets)");
  app->add_option("--im-height", a->im_height, "Image height override (unknown datasets)");
  app->add_option("--split-type", a->split_type, "Split type override (e.g. primesense)");
  app->add_option("--obj-ids", a->obj_ids,
                  "Comma-separated object ids replacing the dataset's list (partial datasets)");
  app->add_flag("--skip-other-objects", a->input.csv.skip_other_objects,
                "Drop results rows of objects not in the dataset's (or --obj-ids') list instead "
                "of refusing the file");
  if (set.sym_obj_ids)
    app->add_option("--sym-obj-ids", a->sym_obj_ids,
                    "Comma-separated symmetric object ids for 'ad' (override)");
}

void ForEachResultsFile(const std::vector<std::string>& files, const DatasetOptions& input,
                        const std::function<void(const std::string&)>& run) {
  if (files.size() > 1)
    ValidateResultsFiles(std::vector<std::filesystem::path>(files.begin(), files.end()), input);
  for (size_t i = 0; i < files.size(); ++i) {
    try {
      run(files[i]);
    } catch (...) {
      if (i > 0)
        std::fprintf(stderr,
                     "%sbopeval: note: %s: failed; the %zu results file%s before it (%s) "
                     "%s complete, the %zu after it not run\n",
                     Nl(), files[i].c_str(), i, i == 1 ? "" : "s",
                     fmt::format("{}", fmt::join(files.begin(), files.begin() + i, ", ")).c_str(),
                     i == 1 ? "is" : "are", files.size() - i - 1);
      throw;
    }
  }
}

CLI::Validator DatasetsPathValidator() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        if (std::filesystem::is_directory(v)) return "";
        const char* env = std::getenv("BOP_PATH");
        return fmt::format(
            "'{}' is not a folder{}", v,
            env && v == env ? " (from $BOP_PATH; give --datasets-path or fix it)" : "");
      },
      "DIR");
}

std::string ConsoleNumber(double v) { return fmt::format("{:.5g}", v); }

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string ClosestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const size_t d = EditDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

namespace {

// bop_toolkit's option spellings (scripts/eval_*.py, vis_est_poses.py) and bopeval's.
const std::map<std::string, std::string>& BopToolkitOptions() {
  static const std::map<std::string, std::string> m = {
      {"--datasets_path", "--datasets-path"},
      {"--result_filenames", "--results"},
      {"--result_filename", "--results"},
      {"--results_path", "--results"},
      {"--eval_path", "--out"},
      {"--targets_filename", "--targets-filename"},
      {"--num_workers", "--threads"},
      {"--error_type", "--errors"},
      {"--n_top", "--n-top"},
      {"--vsd_deltas", "--vsd-delta"},
      {"--split_type", "--split-type"},
      {"--max_sym_disc_step", "--max-sym-disc-step"},
      {"--obj_ids", "--obj-ids"},
      {"--scene_ids", "--scene"},
      {"--im_ids", "--images"},
      {"--vis_path", "--out"},
      {"--output_path", "--out"},
  };
  return m;
}

std::vector<std::string> LongOptionNames(const CLI::App* app) {
  std::vector<std::string> names;
  for (const CLI::Option* o : app->get_options())
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
  return names;
}

}  // namespace

std::string CheckArguments(CLI::App* app, const std::vector<std::string>& args) {
  if (args.empty() || args[0].empty() || args[0][0] == '-') return "";
  std::vector<std::string> names;
  CLI::App* sub = nullptr;
  for (CLI::App* s : app->get_subcommands([](const CLI::App*) { return true; })) {
    names.push_back(s->get_name());
    if (s->get_name() == args[0]) sub = s;
  }
  if (!sub) {
    const std::string near = ClosestMatch(args[0], names);
    return fmt::format("unknown subcommand '{}'{} (bopeval --help lists them)", args[0],
                       near.empty() ? "" : "; did you mean '" + near + "'?");
  }
  const std::vector<std::string> known = LongOptionNames(sub);
  const std::string cmd = sub->get_name();
  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--") break;
    if (a.size() < 3 || a.rfind("--", 0) != 0) continue;
    const std::string name = a.substr(0, a.find('='));
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    auto has = [&](const std::string& o) {
      return std::find(known.begin(), known.end(), o) != known.end();
    };
    const auto bt = BopToolkitOptions().find(name);
    std::string ours = bt != BopToolkitOptions().end() ? bt->second : "";
    if (ours.empty() || !has(ours)) {  // another snake_case spelling of one of ours
      std::string dashed = name;
      std::replace(dashed.begin() + 2, dashed.end(), '_', '-');
      ours = dashed != name && has(dashed) ? dashed : "";
    }
    if (!ours.empty()) {
      if (ours == "--results" && name != "--result_filename")
        return fmt::format(
            "{}: '{}' is bop_toolkit's option; bopeval {} takes '--results' with the paths of "
            "the CSVs (several allowed: --results A.csv B.csv)",
            cmd, name, cmd);
      return fmt::format("{}: '{}' is bop_toolkit's spelling; bopeval's is '{}'", cmd, name, ours);
    }
    const std::string near = ClosestMatch(name, known);
    return fmt::format("{}: unknown option '{}'{}", cmd, name,
                       near.empty() ? fmt::format(" (bopeval {} --help lists the options)", cmd)
                                    : "; did you mean '" + near + "'?");
  }
  return "";
}

int BopevalMain(const std::vector<std::string>& args) {
  CLI::App app{"bopeval: BOP 6D pose evaluation, numerically identical to bop_toolkit", "bopeval"};
  app.set_version_flag("--version", std::string(BOPEVAL_VERSION));
  app.require_subcommand(1);
  CommandList commands;
  AddEvalCommands(&app, &commands);
  AddGtInfoCommand(&app, &commands);
  AddPaperCommands(&app, &commands);
  AddSynthCommand(&app, &commands);
  AddReportCommands(&app, &commands);
  AddRunCommand(&app, &commands);
  AddAblateCommand(&app, &commands);
  AddMrcNetSamplesCommand(&app, &commands);
  AddMergeCommand(&app, &commands);
  AddCheckCommand(&app, &commands);
  AddCocoCommand(&app, &commands);
  struct Restore {  // the arguments of this call while it runs (merge nests a call)
    std::vector<std::string> saved = CurrentArgs();
    ~Restore() { CurrentArgs() = saved; }
  } restore;
  CurrentArgs() = args;
  if (const std::string problem = CheckArguments(&app, args); !problem.empty()) {
    std::fprintf(stderr, "bopeval: error: %s\n", problem.c_str());
    return 2;
  }
  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them reversed
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    // --help and --version print and exit 0; a usage error is one line like every other.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "bopeval: error: %s (see --help)\n", e.what());
    return 2;
  }
  for (const auto& c : commands)
    if (c->selected()) return c->Run();
  return 2;
}

}  // namespace bopeval
